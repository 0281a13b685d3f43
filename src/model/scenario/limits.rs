//! What the model means, as bounds on every number of a scenario. They also keep every time,
//! count and sum of the plant within its packed u32 formats with room to spare (vehicle times
//! below 2^26 s). Validation refuses a value outside them (`validate.rs`); the parity tests
//! draw the plant's parameters over them, bounds included.

use std::ops::RangeInclusive;

use crate::engine::layout::TICKS_PER_S;

pub const MAX_CYCLE_S: u32 = 3600;
pub const MAX_YELLOW_S: u32 = 60;
pub const MAX_PERIOD_S: u32 = 86_400;
/// The longest scenario: 31 days.
pub const MAX_DAY_S: u32 = 31 * 86_400;
// Lane clocks count ticks from a job's start: a whole day of them, plus the longest headway,
// stays well inside a u32.
const _: () = assert!((MAX_DAY_S as u64 + 60) * TICKS_PER_S as u64 <= u32::MAX as u64 / 2);
pub const MAX_CV: f64 = 5.0;
/// `[arrivals] scale`.
pub const MAX_DEMAND_SCALE: f64 = 10.0;
/// Cowan's M3 minimum headway.
pub const MIN_HEADWAY_S: std::ops::RangeInclusive<f64> = 0.0..=10.0;
/// Expected arrivals per approach and second: three vehicles a second is six times what three
/// saturated lanes discharge, far past any real demand.
pub const MAX_ARRIVALS_PER_S: f64 = 3.0;

/// Webster's C0 is clamped to this range (a cycle outside it is not a credible plan).
pub const WEBSTER_CYCLE_RANGE: RangeInclusive<u32> = 40..=180;
/// The cycle of the design-hour plan that sets actuated maxima (docs/model.md, "Plan
/// modes"): the longest an isolated intersection usually runs.
pub const DESIGN_HOUR_CYCLE_S: u32 = 120;

pub const PERIOD_S: RangeInclusive<u32> = 1..=MAX_PERIOD_S;
pub const CYCLE_S: RangeInclusive<u32> = 1..=MAX_CYCLE_S;
pub const YELLOW_S: RangeInclusive<u32> = 0..=MAX_YELLOW_S;
pub const ALL_RED_S: RangeInclusive<u32> = 0..=MAX_YELLOW_S;
/// Start-up lost time l1 (the extension e is bounded by its phase's yellow).
pub const START_UP_LOST_S: RangeInclusive<u32> = 0..=30;
/// A crosswalk: its length, its walk interval (MUTCD's minimum is 7 s, 4 s where few walk)
/// and its pedestrian flow.
pub const CROSSWALK_M: RangeInclusive<f64> = 1.0..=100.0;
pub const WALK_S: RangeInclusive<u32> = 1..=120;
pub const PEDESTRIANS_PER_H: RangeInclusive<f64> = 0.0..=10_000.0;
/// A green of either phase, shortest (`signal.min_green_s`; the actuated and max-pressure
/// minimum greens too) and longest (the actuated maximum greens, from the minimum green up).
pub const GREEN_S: RangeInclusive<u32> = 1..=MAX_CYCLE_S;
/// A lane's saturation headway, s (in hundredths: `engine::layout::TICKS_PER_S`).
pub const SATURATION_HEADWAY_S: RangeInclusive<f64> = 1.0..=60.0;
pub const LEFT_GAP_S: RangeInclusive<u32> = 0..=60;
pub const CRITICAL_GAP_S: RangeInclusive<u32> = 0..=60;
pub const FOLLOW_UP_S: RangeInclusive<u32> = 1..=60;
pub const SNEAKERS: RangeInclusive<u32> = 0..=10;
/// SUMO's internal junction lane holds one waiting left-turner (docs/validation.md).
pub const LEFTS_IN_JUNCTION: RangeInclusive<u32> = 0..=1;
pub const VEHICLE_SPACING_M: RangeInclusive<u32> = 1..=100;
pub const DETECTOR_DISTANCE_M: RangeInclusive<u32> = 0..=10_000;
/// A lane's length, and so (over the jam spacing) the vehicles it holds: at least one.
pub const APPROACH_LENGTH_M: RangeInclusive<u32> = 1..=10_000;
pub const STORAGE: RangeInclusive<u32> = 1..=10_000;
/// Detectors: a stop-bar zone, an advance loop's distance and length, metres.
pub const STOP_BAR_ZONE_M: RangeInclusive<u32> = 1..=100;
pub const ADVANCE_LOOP_M: RangeInclusive<u32> = 1..=1000;
pub const ADVANCE_LOOP_LENGTH_M: RangeInclusive<u32> = 1..=50;
pub const PASSAGE_S: RangeInclusive<u32> = 1..=60;
pub const PRESSURE_SLOT_S: RangeInclusive<u32> = 1..=MAX_CYCLE_S;
