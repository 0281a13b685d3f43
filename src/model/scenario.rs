//! Scenarios: intersection geometry and timing parameters, and per approach and per data
//! period the expected arrivals and turning shares. Read from TOML and validated before use.

use serde::Deserialize;
use std::ops::RangeInclusive;
use std::path::Path;

use crate::error::{line_of, Error, Result};
use crate::model::faults::Faults;
use crate::engine::layout::{PlantParams, APPROACHES, CYCLE_SLOTS, LANE_CHOICE_FIXED, LANE_CHOICE_SHORTEST};
use crate::output::digest::digest;
use crate::model::signal::{phase_ratios, webster_cycle, webster_split, Demand, SignalPlan};

/// Bounds of what the model means. They also keep every time, count and sum of the plant
/// within its packed u32 formats with room to spare (vehicle times below 2^26 s).
pub const MAX_CYCLE_S: u32 = 3600;
pub const MAX_YELLOW_S: u32 = 60;
pub const MAX_PERIOD_S: u32 = 86_400;
/// The longest scenario: 31 days.
pub const MAX_DAY_S: u32 = 31 * 86_400;
pub const MAX_CV: f64 = 5.0;
/// Expected arrivals per approach and second: three vehicles a second is six times what three
/// saturated lanes discharge, far past any real demand.
pub const MAX_ARRIVALS_PER_S: f64 = 3.0;

/// Webster's C0 is clamped to this range (a cycle outside it is not a credible plan).
pub const WEBSTER_CYCLE_RANGE: RangeInclusive<u32> = 40..=180;

/// The built-in default scenario (an imitation of the paper's Abshar intersection).
pub const DEFAULT_NAME: &str = "configs/abshar.toml (built in)";
pub const DEFAULT_TOML: &str = include_str!("../../configs/abshar.toml");

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Headways {
    /// Normal headways with the configured coefficient of variation (the paper's choice).
    Normal,
    /// Exponential headways (Poisson arrivals).
    Poisson,
    /// Evenly spaced arrivals.
    Uniform,
}

/// How a through vehicle picks its lane (`[plant] lane_choice`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LaneChoice {
    /// The lane drawn on arrival with fixed probabilities (water-filling of the lane flows).
    Fixed,
    /// The permitted lane with the shortest queue on arrival (lane L only while no
    /// left-turner waits in it).
    Shortest,
}

#[derive(Clone, Debug)]
pub struct Approach {
    /// Expected arrivals per period.
    pub arrivals: Vec<f64>,
    /// Turning shares per period; left + through + right = 1.
    pub left: Vec<f64>,
    pub through: Vec<f64>,
    pub right: Vec<f64>,
}

/// The fully actuated controller's timing (`[controllers.actuated]`, docs/model.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Actuated {
    pub min_green: u32,
    pub passage: u32,
    /// Maximum green of phase A and of phase B.
    pub max_green: [u32; 2],
}

/// The max-pressure controller's timing (`[controllers.max_pressure]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaxPressure {
    pub slot: u32,
    pub min_green: u32,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    /// Where the scenario came from, for error messages.
    pub origin: String,
    /// `output::digest` of its text, for the fingerprints of checkpoints.
    pub digest: u64,
    pub name: String,
    /// Clock time of the first period, minutes after midnight.
    pub start_min: u32,
    pub period_s: u32,
    pub periods: usize,
    pub cycle: u32,
    pub yellow: u32,
    pub min_green: u32,
    pub saturation_headway: u32,
    pub left_gap: u32,
    pub lane_choice: LaneChoice,
    pub critical_gap: u32,
    pub follow_up: u32,
    pub sneakers: u32,
    pub vehicle_spacing_m: u32,
    pub detector_distance_m: u32,
    pub headways: Headways,
    pub cv: f64,
    pub approaches: Vec<Approach>,
    /// Time-of-day segment of each period (for the `segmented` method).
    pub segment_of: Vec<usize>,
    /// What the detectors get wrong in what the controllers are told.
    pub faults: Faults,
    pub actuated: Actuated,
    pub max_pressure: MaxPressure,
}

/// Time-of-day segments used when a scenario names none: early morning, morning peak,
/// late morning, midday peak, afternoon, evening peak, night.
pub const DEFAULT_SEGMENTS: [&str; 7] = ["00:00", "07:00", "09:30", "12:00", "14:30", "16:30", "19:30"];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default = "default_start")]
    start: String,
    #[serde(default = "default_period")]
    period_s: u32,
    /// Optional explicit period count; every approach must then have exactly this many.
    periods: Option<usize>,
    /// Clock times at which the time-of-day segments of `segmented` begin.
    segments: Option<Vec<String>>,
    signal: RawSignal,
    plant: RawPlant,
    arrivals: RawArrivals,
    /// Faulty detectors (none by default).
    faults: Option<Faults>,
    #[serde(default)]
    controllers: RawControllers,
    approach: Vec<RawApproach>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawControllers {
    #[serde(default)]
    actuated: RawActuated,
    #[serde(default)]
    max_pressure: RawMaxPressure,
}

/// Defaults: docs/model.md, "Plan modes".
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawActuated {
    #[serde(default = "default_actuated_min_green")]
    min_green_s: u32,
    #[serde(default = "default_passage")]
    passage_s: u32,
    /// Default: 1.5 times the phase's green in the whole-day Webster plan at the cycle.
    max_green_a_s: Option<u32>,
    max_green_b_s: Option<u32>,
}

impl Default for RawActuated {
    fn default() -> Self {
        RawActuated {
            min_green_s: default_actuated_min_green(),
            passage_s: default_passage(),
            max_green_a_s: None,
            max_green_b_s: None,
        }
    }
}

fn default_actuated_min_green() -> u32 {
    10
}
fn default_passage() -> u32 {
    2
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaxPressure {
    #[serde(default = "default_slot")]
    slot_s: u32,
    #[serde(default = "default_slot")]
    min_green_s: u32,
}

impl Default for RawMaxPressure {
    fn default() -> Self {
        RawMaxPressure { slot_s: default_slot(), min_green_s: default_slot() }
    }
}

fn default_slot() -> u32 {
    10
}

/// The factor on the whole-day Webster greens that gives the default maximum greens.
const MAX_GREEN_FACTOR: f64 = 1.5;

fn default_start() -> String {
    "06:00".into()
}
fn default_period() -> u32 {
    900
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSignal {
    cycle_s: u32,
    yellow_s: u32,
    min_green_s: u32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    saturation_headway_s: u32,
    left_gap_s: u32,
    #[serde(default = "default_lane_choice")]
    lane_choice: LaneChoice,
    #[serde(default = "default_critical_gap")]
    critical_gap_s: u32,
    #[serde(default = "default_follow_up")]
    follow_up_s: u32,
    sneakers: u32,
    vehicle_spacing_m: u32,
    detector_distance_m: u32,
}

fn default_lane_choice() -> LaneChoice {
    LaneChoice::Shortest
}
/// Calibrated against SUMO 1.28 on three of the eight validation states (docs/validation.md);
/// the HCM's permitted-left values (4.5 s and 2.5 s: 5 and 3 on the 1-s grid) are stricter
/// than SUMO's drivers (docs/model.md).
fn default_critical_gap() -> u32 {
    3
}
fn default_follow_up() -> u32 {
    2
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArrivals {
    headways: Headways,
    #[serde(default = "default_cv")]
    cv: f64,
}

fn default_cv() -> f64 {
    0.5
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "expected a share (a number from 0 to 1) or one share per period (an array of numbers)"
)]
enum Share {
    Constant(f64),
    PerPeriod(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawApproach {
    name: String,
    left: Share,
    through: Share,
    right: Share,
    arrivals: Vec<f64>,
}

impl Approach {
    /// An approach of one period: `expected` arrivals with these turning shares.
    pub fn one_period(expected: f64, left: f64, through: f64, right: f64) -> Approach {
        Approach { arrivals: vec![expected], left: vec![left], through: vec![through], right: vec![right] }
    }
}

impl Scenario {
    pub fn builtin() -> Scenario {
        Scenario::parse(DEFAULT_TOML, DEFAULT_NAME).expect("the built-in scenario is valid")
    }

    /// The given file, or the built-in default.
    pub fn load_or_default(path: Option<&Path>) -> Result<Scenario> {
        match path {
            Some(p) => Scenario::load(p),
            None => Ok(Scenario::builtin()),
        }
    }

    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Scenario::parse(&text, &path.display().to_string())
    }

    pub fn parse(text: &str, origin: &str) -> Result<Scenario> {
        let raw: RawScenario = toml::from_str(text).map_err(|e| Error::Parse {
            file: origin.to_string(),
            line: e.span().map_or(1, |s| line_of(text, s.start)),
            msg: e.message().trim().replace('\n', " "),
        })?;
        let mut scn = Scenario::validate(raw, origin)?;
        scn.digest = digest(text.as_bytes());
        Ok(scn)
    }

    fn validate(raw: RawScenario, file: &str) -> Result<Scenario> {
        let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
        let within = |field: &str, value: u32, range: RangeInclusive<u32>, unit: &str| {
            if range.contains(&value) {
                Ok(())
            } else {
                Err(bad(
                    field,
                    format!("{value} {unit} is outside {}..={} {unit}", range.start(), range.end()),
                ))
            }
        };
        if raw.name.is_empty() || raw.name.chars().count() > 200 || raw.name.chars().any(char::is_control) {
            return Err(bad("name", "must be 1 to 200 characters with no control characters".into()));
        }
        let start_min = parse_clock(&raw.start).ok_or_else(|| {
            bad("start", format!("'{}' is not a clock time HH:MM", raw.start.escape_debug()))
        })?;
        within("period_s", raw.period_s, 1..=MAX_PERIOD_S, "s")?;
        let s = &raw.signal;
        within("signal.cycle_s", s.cycle_s, 1..=MAX_CYCLE_S, "s")?;
        within("signal.yellow_s", s.yellow_s, 0..=MAX_YELLOW_S, "s")?;
        within("signal.min_green_s", s.min_green_s, 1..=MAX_CYCLE_S, "s")?;
        // In u64: no sum of u32 fields may wrap.
        if 2 * (s.yellow_s as u64 + s.min_green_s as u64) > s.cycle_s as u64 {
            return Err(bad(
                "signal.min_green_s",
                format!(
                    "two phases of {} s green plus two yellows of {} s do not fit the {} s cycle",
                    s.min_green_s, s.yellow_s, s.cycle_s
                ),
            ));
        }
        let p = &raw.plant;
        within("plant.saturation_headway_s", p.saturation_headway_s, 1..=60, "s")?;
        within("plant.left_gap_s", p.left_gap_s, 0..=60, "s")?;
        within("plant.critical_gap_s", p.critical_gap_s, 0..=60, "s")?;
        within("plant.follow_up_s", p.follow_up_s, 1..=60, "s")?;
        within("plant.sneakers", p.sneakers, 0..=10, "vehicles")?;
        within("plant.vehicle_spacing_m", p.vehicle_spacing_m, 1..=100, "m")?;
        within("plant.detector_distance_m", p.detector_distance_m, 0..=10_000, "m")?;
        let c = &raw.controllers;
        within("controllers.actuated.min_green_s", c.actuated.min_green_s, 1..=MAX_CYCLE_S, "s")?;
        within("controllers.actuated.passage_s", c.actuated.passage_s, 1..=60, "s")?;
        for (field, max) in
            [("max_green_a_s", c.actuated.max_green_a_s), ("max_green_b_s", c.actuated.max_green_b_s)]
        {
            if let Some(max) = max {
                within(
                    &format!("controllers.actuated.{field}"),
                    max,
                    c.actuated.min_green_s..=MAX_CYCLE_S,
                    "s",
                )?;
            }
        }
        within("controllers.max_pressure.slot_s", c.max_pressure.slot_s, 1..=MAX_CYCLE_S, "s")?;
        within("controllers.max_pressure.min_green_s", c.max_pressure.min_green_s, 1..=MAX_CYCLE_S, "s")?;
        if !(raw.arrivals.cv.is_finite() && (0.0..=MAX_CV).contains(&raw.arrivals.cv)) {
            return Err(bad(
                "arrivals.cv",
                format!("{} is not a number within 0..={MAX_CV}", raw.arrivals.cv),
            ));
        }
        if raw.approach.len() != APPROACHES {
            return Err(bad(
                "approach",
                format!(
                    "expected {APPROACHES} [[approach]] tables (N, E, S, W), found {}",
                    raw.approach.len()
                ),
            ));
        }
        let faults = raw.faults.unwrap_or(Faults::NONE);
        faults.check().map_err(|msg| bad("faults", msg))?;
        let max_periods = (MAX_DAY_S / raw.period_s) as usize;
        let periods = match raw.periods {
            Some(0) => return Err(bad("periods", "must be at least 1".into())),
            Some(n) if n > max_periods => {
                return Err(bad(
                    "periods",
                    format!("{n} periods of {} s exceed the longest day, {MAX_DAY_S} s", raw.period_s),
                ))
            }
            Some(n) => n,
            None => raw.approach[0].arrivals.len(),
        };
        // Lengths first, so that nothing is allocated for a period count the arrays belie.
        for (i, a) in raw.approach.iter().enumerate() {
            a.check_length(i, periods, max_periods, raw.period_s, file)?;
        }
        let segment_starts =
            raw.segments.unwrap_or_else(|| DEFAULT_SEGMENTS.iter().map(|s| s.to_string()).collect());
        let segment_of = assign_segments(&segment_starts, start_min, raw.period_s, periods, file)?;
        let mut approaches = Vec::with_capacity(APPROACHES);
        for (i, a) in raw.approach.into_iter().enumerate() {
            approaches.push(validate_approach(a, i, periods, raw.period_s, file)?);
        }
        let mut scn = Scenario {
            origin: file.to_string(),
            digest: 0,
            name: raw.name,
            start_min,
            period_s: raw.period_s,
            periods,
            cycle: s.cycle_s,
            yellow: s.yellow_s,
            min_green: s.min_green_s,
            saturation_headway: raw.plant.saturation_headway_s,
            left_gap: raw.plant.left_gap_s,
            lane_choice: raw.plant.lane_choice,
            critical_gap: raw.plant.critical_gap_s,
            follow_up: raw.plant.follow_up_s,
            sneakers: raw.plant.sneakers,
            vehicle_spacing_m: raw.plant.vehicle_spacing_m,
            detector_distance_m: raw.plant.detector_distance_m,
            headways: raw.arrivals.headways,
            cv: raw.arrivals.cv,
            approaches,
            segment_of,
            faults,
            // The maximum greens' defaults come from the scenario's own Webster plan, below.
            actuated: Actuated {
                min_green: raw.controllers.actuated.min_green_s,
                passage: raw.controllers.actuated.passage_s,
                max_green: [0; 2],
            },
            max_pressure: MaxPressure {
                slot: raw.controllers.max_pressure.slot_s,
                min_green: raw.controllers.max_pressure.min_green_s,
            },
        };
        let a = &raw.controllers.actuated;
        let webster = scn.webster_plan(0..scn.periods, false);
        let default_max = |green: u32| ((MAX_GREEN_FACTOR * green as f64).round() as u32).max(a.min_green_s);
        scn.actuated.max_green = [
            a.max_green_a_s.unwrap_or_else(|| default_max(webster.green_a)),
            a.max_green_b_s.unwrap_or_else(|| default_max(webster.green_b(scn.yellow))),
        ];
        scn.check_delay_fits().map_err(|(field, msg)| bad(&field, msg))?;
        scn.check_cycle_slots().map_err(|(field, msg)| bad(field, msg))?;
        Ok(scn)
    }

    /// A job records the maximum queues of at most `CYCLE_SLOTS` cycles: no period may hold
    /// more of the shortest cycle any mode can run (two minimum greens and two yellows).
    fn check_cycle_slots(&self) -> std::result::Result<(), (&'static str, String)> {
        let mp = &self.max_pressure;
        // Max-pressure greens last whole slots.
        let mp_green = mp.min_green.max(1).div_ceil(mp.slot) * mp.slot;
        let modes = [
            ("signal.min_green_s", "plan", self.min_green),
            ("controllers.actuated.min_green_s", "actuated", self.actuated.min_green),
            ("controllers.max_pressure.min_green_s", "max-pressure", mp_green),
        ];
        for (field, mode, green) in modes {
            let shortest = 2 * (green as u64 + self.yellow as u64);
            if self.period_s as u64 / shortest + 1 > CYCLE_SLOTS as u64 {
                return Err((
                    field,
                    format!(
                        "a {} s period could hold more than {CYCLE_SLOTS} {mode} cycles of {shortest} s, more than \
                         the plant records; use longer minimum greens or shorter periods",
                        self.period_s
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Webster plan from the scenario's historical flows over `periods`, at the scenario's
    /// cycle or at Webster's C0.
    pub fn webster_plan(&self, periods: std::ops::Range<usize>, use_c0: bool) -> SignalPlan {
        let ratios = phase_ratios(&self.demand(periods), self.saturation_headway);
        let cycle = if use_c0 {
            let c0 = webster_cycle((2 * self.yellow) as f64, ratios[0] + ratios[1]);
            let (lo, hi) = (*WEBSTER_CYCLE_RANGE.start(), *WEBSTER_CYCLE_RANGE.end());
            c0.map_or(hi, |c| (c.ceil() as u32).clamp(lo, hi)).max(2 * self.yellow + 2 * self.min_green)
        } else {
            self.cycle
        };
        webster_split(ratios, cycle, self.yellow, self.feasible_greens(cycle))
    }

    /// The plant sums a lane's delay over a period in u32: even if every vehicle an approach
    /// expects in the day (twice over, for chance) waited the whole period, it must fit.
    fn check_delay_fits(&self) -> std::result::Result<(), (String, String)> {
        for (i, a) in self.approaches.iter().enumerate() {
            let vehicles: f64 = a.arrivals.iter().sum();
            if (2.0 * vehicles + 1000.0) * self.period_s as f64 > u32::MAX as f64 {
                return Err((
                    format!("approach[{}].arrivals", i + 1),
                    format!(
                        "{vehicles:.0} vehicles a day with {} s periods: a period's delay could overflow the plant's \
                         32-bit sums; use shorter periods or fewer vehicles",
                        self.period_s
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The scenario with every expected arrival count multiplied by `scale` (plant and history
    /// alike: another demand level of the same intersection), checked as a fresh one would be.
    pub fn scaled(&self, scale: f64) -> Result<Scenario> {
        let mut s = self.clone();
        for (i, a) in s.approaches.iter_mut().enumerate() {
            for (k, n) in a.arrivals.iter_mut().enumerate() {
                *n *= scale;
                check_arrivals(*n, self.period_s).map_err(|msg| {
                    Error::Usage(format!(
                        "--demand-scale {}: approach {} period {k}: {msg}",
                        short(scale),
                        i + 1
                    ))
                })?;
            }
        }
        s.check_delay_fits().map_err(|(field, msg)| {
            Error::Usage(format!("--demand-scale {}: {field}: {msg}", short(scale)))
        })?;
        Ok(s)
    }

    pub fn plant_params(&self) -> PlantParams {
        PlantParams {
            yellow: self.yellow,
            saturation_headway: self.saturation_headway,
            left_gap: self.left_gap,
            lane_choice: match self.lane_choice {
                LaneChoice::Fixed => LANE_CHOICE_FIXED,
                LaneChoice::Shortest => LANE_CHOICE_SHORTEST,
            },
            critical_gap: self.critical_gap,
            follow_up: self.follow_up,
            sneakers: self.sneakers,
            vehicle_spacing: self.vehicle_spacing_m,
            detector_distance: self.detector_distance_m,
            min_green: self.actuated.min_green,
            passage: self.actuated.passage,
            max_green_a: self.actuated.max_green[0],
            max_green_b: self.actuated.max_green[1],
            pressure_slot: self.max_pressure.slot,
            pressure_min_green: self.max_pressure.min_green,
            ..PlantParams::default()
        }
    }

    /// Phase-A greens that leave both phases at least `min_green` in a cycle of `cycle` s.
    pub fn feasible_greens(&self, cycle: u32) -> std::ops::RangeInclusive<u32> {
        self.min_green..=cycle - 2 * self.yellow - self.min_green
    }

    /// The equal-split plan at the scenario's cycle.
    pub fn balanced_plan(&self) -> SignalPlan {
        SignalPlan::balanced(self.cycle, self.yellow)
    }

    /// Whether `plan` is one this scenario can run: a cycle that fits two minimum greens and two
    /// yellows (and at most `MAX_CYCLE_S`), and a feasible green.
    pub fn is_feasible(&self, plan: SignalPlan) -> bool {
        let shortest = 2 * (self.yellow + self.min_green);
        (shortest..=MAX_CYCLE_S).contains(&plan.cycle)
            && self.feasible_greens(plan.cycle).contains(&plan.green_a)
    }

    /// `--plan`: `fixed` (the equal split) or a phase-A green in whole seconds.
    pub fn parse_plan(&self, plan: &str) -> Result<SignalPlan> {
        if plan == "fixed" {
            return Ok(self.balanced_plan());
        }
        let green: u32 = plan.parse().map_err(|_| {
            Error::Usage(format!("--plan: '{plan}' is neither `fixed` nor a whole number of seconds"))
        })?;
        self.check_green(green)
    }

    /// Checks a user-given phase-A green against the feasible range.
    pub fn check_green(&self, green_a: u32) -> Result<SignalPlan> {
        let range = self.feasible_greens(self.cycle);
        if !range.contains(&green_a) {
            return Err(Error::Usage(format!(
                "green of phase A {green_a} s is outside the feasible range {}..={} s of {}",
                range.start(),
                range.end(),
                self.origin
            )));
        }
        Ok(SignalPlan { cycle: self.cycle, green_a })
    }

    /// Clock label "HH:MM" of the start of period `k`.
    pub fn period_label(&self, k: usize) -> String {
        let min = self.start_min as u64 + (k as u64 * self.period_s as u64) / 60;
        format!("{:02}:{:02}", (min / 60) % 24, min % 60)
    }

    /// Flow-weighted mean demand of each approach over `periods`.
    pub fn demand(&self, periods: impl Iterator<Item = usize> + Clone) -> [Demand; APPROACHES] {
        let hours = self.period_s as f64 / 3600.0;
        std::array::from_fn(|i| {
            let a = &self.approaches[i];
            let (mut n, mut count, mut l, mut t, mut r) = (0.0, 0usize, 0.0, 0.0, 0.0);
            for k in periods.clone() {
                let v = a.arrivals[k];
                n += v;
                count += 1;
                l += v * a.left[k];
                t += v * a.through[k];
                r += v * a.right[k];
            }
            let flow_veh_h = if count > 0 { n / count as f64 / hours } else { 0.0 };
            let share = |x: f64| if n > 0.0 { x / n } else { 0.0 };
            let (left, right) = (share(l), share(r));
            let through = if n > 0.0 { share(t) } else { 1.0 };
            Demand { flow_veh_h, left, through, right }
        })
    }

    /// The paper's CR: vehicles one lane discharges in a period of continuous green.
    pub fn lane_capacity_per_period(&self) -> f64 {
        self.period_s as f64 / self.saturation_headway as f64
    }

    /// The paper's 7.5: cycles per data period.
    pub fn cycles_per_period(&self) -> f64 {
        self.period_s as f64 / self.cycle as f64
    }

    /// Vehicles the scenario expects in its whole day, all approaches.
    pub fn expected_vehicles(&self) -> f64 {
        self.approaches.iter().flat_map(|a| a.arrivals.iter()).sum()
    }

    pub fn day_seconds(&self) -> u64 {
        self.periods as u64 * self.period_s as u64
    }
}

impl RawApproach {
    /// The arrival array has `periods` entries (of at most `max_periods`).
    fn check_length(
        &self,
        i: usize,
        periods: usize,
        max_periods: usize,
        period_s: u32,
        file: &str,
    ) -> Result<()> {
        let n = self.arrivals.len();
        let msg = match n {
            0 => "needs at least one period".to_string(),
            _ if n > max_periods => {
                format!("{n} periods of {period_s} s exceed the longest day, {MAX_DAY_S} s")
            }
            _ if n != periods => format!("has {n} periods, expected {periods}"),
            _ => return Ok(()),
        };
        Err(Error::invalid(file, format!("approach[{}].arrivals", i + 1), format!("({}) {msg}", self.name)))
    }
}

/// Expected arrivals of one approach in one period of `period_s` seconds: a number from 0 to
/// `MAX_ARRIVALS_PER_S` a second, or why not.
pub fn check_arrivals(n: f64, period_s: u32) -> std::result::Result<(), String> {
    let max = MAX_ARRIVALS_PER_S * period_s as f64;
    if n.is_finite() && (0.0..=max).contains(&n) {
        Ok(())
    } else {
        Err(format!(
            "expected arrivals must be a number within 0..={max} ({MAX_ARRIVALS_PER_S} a second), got {}",
            short(n)
        ))
    }
}

fn validate_approach(
    a: RawApproach,
    i: usize,
    periods: usize,
    period_s: u32,
    file: &str,
) -> Result<Approach> {
    let field = |name: &str| format!("approach[{}].{name}", i + 1);
    // Messages name the approach as the file does, e.g. "(N) has 63 periods".
    let bad = |field: String, msg: String| Error::invalid(file, field, format!("({}) {msg}", a.name));
    for (k, &n) in a.arrivals.iter().enumerate() {
        check_arrivals(n, period_s).map_err(|msg| bad(format!("{}[{k}]", field("arrivals")), msg))?;
    }
    let expand = |name: &str, s: Share| -> Result<Vec<f64>> {
        let v = match s {
            Share::Constant(x) => vec![x; periods],
            Share::PerPeriod(v) if v.len() == periods => v,
            Share::PerPeriod(v) => {
                return Err(bad(field(name), format!("has {} periods, expected {periods}", v.len())))
            }
        };
        if let Some(x) = v.iter().find(|x| !(x.is_finite() && (0.0..=1.0).contains(*x))) {
            return Err(bad(field(name), format!("share {x} is not within 0..1")));
        }
        Ok(v)
    };
    let left = expand("left", a.left)?;
    let through = expand("through", a.through)?;
    let right = expand("right", a.right)?;
    for k in 0..periods {
        let sum = left[k] + through[k] + right[k];
        if (sum - 1.0).abs() > 1e-6 {
            return Err(bad(
                field("left/through/right"),
                format!("turning shares of period {k} sum to {sum}, not 1"),
            ));
        }
    }
    Ok(Approach { arrivals: a.arrivals, left, through, right })
}

/// Each period belongs to the last segment that starts at or before its clock time of day (the
/// first segment if none does); a scenario of several days repeats the segments each day.
fn assign_segments(
    starts: &[String],
    start_min: u32,
    period_s: u32,
    periods: usize,
    file: &str,
) -> Result<Vec<usize>> {
    let mut mins = Vec::with_capacity(starts.len());
    for (k, s) in starts.iter().enumerate() {
        let m = parse_clock(s).ok_or_else(|| {
            Error::invalid(file, format!("segments[{k}]"), format!("'{s}' is not a clock time HH:MM"))
        })?;
        if mins.last().is_some_and(|&prev| m <= prev) {
            return Err(Error::invalid(
                file,
                format!("segments[{k}]"),
                "segment starts must increase".to_string(),
            ));
        }
        mins.push(m);
    }
    if mins.is_empty() {
        return Err(Error::invalid(file, "segments", "needs at least one segment start"));
    }
    Ok((0..periods)
        .map(|k| {
            let clock = (start_min as u64 + k as u64 * period_s as u64 / 60) % (24 * 60);
            mins.iter().rposition(|&m| m as u64 <= clock).unwrap_or(0)
        })
        .collect())
}

/// A number for a message: as it is, or in scientific notation when it is huge or tiny.
pub fn short(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
}

/// "HH:MM" (or "H:MM"), digits only, 00:00 to 23:59.
fn parse_clock(s: &str) -> Option<u32> {
    let (h, m) = s.split_once(':')?;
    let digits =
        |x: &str, max_len: usize| (1..=max_len).contains(&x.len()) && x.bytes().all(|b| b.is_ascii_digit());
    if !(digits(h, 2) && digits(m, 2) && m.len() == 2) {
        return None;
    }
    let (h, m): (u32, u32) = (h.parse().ok()?, m.parse().ok()?);
    (h < 24 && m < 60).then_some(h * 60 + m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_scenario_matches_the_paper_day() {
        let s = Scenario::builtin();
        assert_eq!(s.periods, 64);
        assert_eq!(s.period_label(0), "06:00");
        assert_eq!(s.period_label(63), "21:45");
        assert_eq!(s.feasible_greens(120).count(), 103);
    }
}
