//! The engineers' measures of simulated days, and the statistics of many of them.

pub mod compare;
pub mod explain;
pub mod measures;
pub mod stats;
pub mod sweep;
