//! The vocabulary of high-resolution controller logs: the codes of the Indiana event
//! enumeration that sifrc reads and writes, and the detector functions of a controller's
//! detector configuration as the atspm package names them.

pub const BEGIN_GREEN: i64 = 1;
pub const GAP_OUT: i64 = 4;
pub const MAX_OUT: i64 = 5;
pub const FORCE_OFF: i64 = 6;
pub const GREEN_TERMINATION: i64 = 7;
pub const BEGIN_YELLOW: i64 = 8;
pub const END_YELLOW: i64 = 9;
pub const BEGIN_RED_CLEARANCE: i64 = 10;
pub const END_RED_CLEARANCE: i64 = 11;
pub const PED_WALK: i64 = 21;
pub const PED_CLEARANCE: i64 = 22;
pub const PED_DONT_WALK: i64 = 23;
pub const PED_CALL: i64 = 45;
pub const DETECTOR_OFF: i64 = 81;
pub const DETECTOR_ON: i64 = 82;
pub const PED_DETECTOR_OFF: i64 = 89;
pub const PED_DETECTOR_ON: i64 = 90;
/// The published enumeration's codes; vendors log others beyond it.
pub const ENUMERATION: std::ops::RangeInclusive<i64> = 0..=255;

/// A vehicle detector's function, as the atspm package's configuration names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Function {
    Advance,
    Presence,
    YellowRed,
}

impl Function {
    pub const fn name(self) -> &'static str {
        match self {
            Function::Advance => "Advance",
            Function::Presence => "Presence",
            Function::YellowRed => "Yellow_Red",
        }
    }
}

/// One row of a detector configuration: detector `detector` on `phase` with `function`.
#[derive(Clone, Copy, Debug)]
pub struct Configured {
    pub detector: i64,
    pub phase: i64,
    pub function: Function,
}
