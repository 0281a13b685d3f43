//! Real data in: controller event logs and their tally per detector and period, detector
//! maps, the timing a controller operated, turning-movement counts, and the demand and
//! scenario made of them.

pub mod atspm;
pub mod demand;
pub mod detector_map;
pub mod eventlog;
pub mod indiana;
pub mod phase_events;
pub mod tally;
pub mod tmc;
