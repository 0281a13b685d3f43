//! Simulated days out, in other tools' formats.

pub mod atspm;
pub mod gmns;
pub mod sumo;
