//! The engineers' measures of simulated days, and the statistics of many of them.

pub mod atspm;
pub mod compare;
pub mod explain;
pub mod measures;
pub mod ring_barrier;
pub mod stats;
pub mod sweep;
pub mod timing;
