//! Real data in: controller event logs, detector maps, turning-movement counts, and the
//! scenarios made of them.

pub mod detectors;
pub mod eventlog;
pub mod import;
pub mod tmc;
