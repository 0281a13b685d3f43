//! Simulated days out, in other tools' formats.

pub mod sumo;
