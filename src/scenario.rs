//! Scenarios: intersection geometry and timing parameters, and per approach and per data
//! period the expected arrivals and turning shares. Read from TOML and validated before use.

use serde::Deserialize;
use std::path::Path;

use crate::error::{line_of, Error, Result};
use crate::layout::{PlantParams, APPROACHES};
use crate::signal::{Demand, SignalPlan};

/// The built-in default scenario (an imitation of the paper's Abshar intersection).
pub const DEFAULT_NAME: &str = "configs/abshar.toml (built in)";
pub const DEFAULT_TOML: &str = include_str!("../configs/abshar.toml");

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

#[derive(Clone, Debug)]
pub struct Approach {
    /// Expected arrivals per period.
    pub arrivals: Vec<f64>,
    /// Turning shares per period; left + through + right = 1.
    pub left: Vec<f64>,
    pub through: Vec<f64>,
    pub right: Vec<f64>,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    /// Where the scenario came from, for error messages.
    pub origin: String,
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
    pub sneakers: u32,
    pub vehicle_spacing_m: u32,
    pub detector_distance_m: u32,
    pub headways: Headways,
    pub cv: f64,
    pub approaches: Vec<Approach>,
    /// Time-of-day segment of each period (for the `segmented` method).
    pub segment_of: Vec<usize>,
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
    approach: Vec<RawApproach>,
}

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
    sneakers: u32,
    vehicle_spacing_m: u32,
    detector_distance_m: u32,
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
#[serde(untagged)]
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
        Scenario::validate(raw, origin)
    }

    fn validate(raw: RawScenario, file: &str) -> Result<Scenario> {
        let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
        let start_min = parse_clock(&raw.start)
            .ok_or_else(|| bad("start", format!("'{}' is not a clock time HH:MM", raw.start)))?;
        if raw.period_s == 0 {
            return Err(bad("period_s", "must be at least 1 second".into()));
        }
        let s = &raw.signal;
        if s.cycle_s == 0 {
            return Err(bad("signal.cycle_s", "must be at least 1 second".into()));
        }
        if 2 * s.yellow_s + 2 * s.min_green_s > s.cycle_s {
            return Err(bad(
                "signal.min_green_s",
                format!(
                    "two phases of {} s green plus two yellows of {} s do not fit the {} s cycle",
                    s.min_green_s, s.yellow_s, s.cycle_s
                ),
            ));
        }
        if raw.plant.saturation_headway_s == 0 {
            return Err(bad("plant.saturation_headway_s", "must be at least 1 second".into()));
        }
        if raw.plant.vehicle_spacing_m == 0 {
            return Err(bad("plant.vehicle_spacing_m", "must be at least 1 m".into()));
        }
        if !(raw.arrivals.cv.is_finite() && raw.arrivals.cv >= 0.0) {
            return Err(bad("arrivals.cv", format!("{} is not a non-negative number", raw.arrivals.cv)));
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
        let periods = raw.periods.unwrap_or(raw.approach[0].arrivals.len());
        if periods == 0 {
            return Err(bad("approach[1].arrivals", "needs at least one period".into()));
        }
        let segment_starts =
            raw.segments.unwrap_or_else(|| DEFAULT_SEGMENTS.iter().map(|s| s.to_string()).collect());
        let segment_of = assign_segments(&segment_starts, start_min, raw.period_s, periods, file)?;
        let mut approaches = Vec::with_capacity(APPROACHES);
        for (i, a) in raw.approach.into_iter().enumerate() {
            approaches.push(validate_approach(a, i, periods, file)?);
        }
        Ok(Scenario {
            origin: file.to_string(),
            name: raw.name,
            start_min,
            period_s: raw.period_s,
            periods,
            cycle: s.cycle_s,
            yellow: s.yellow_s,
            min_green: s.min_green_s,
            saturation_headway: raw.plant.saturation_headway_s,
            left_gap: raw.plant.left_gap_s,
            sneakers: raw.plant.sneakers,
            vehicle_spacing_m: raw.plant.vehicle_spacing_m,
            detector_distance_m: raw.plant.detector_distance_m,
            headways: raw.arrivals.headways,
            cv: raw.arrivals.cv,
            approaches,
            segment_of,
        })
    }

    pub fn plant_params(&self) -> PlantParams {
        PlantParams {
            yellow: self.yellow,
            saturation_headway: self.saturation_headway,
            left_gap: self.left_gap,
            sneakers: self.sneakers,
            vehicle_spacing: self.vehicle_spacing_m,
            detector_distance: self.detector_distance_m,
            ..PlantParams::default()
        }
    }

    /// Phase-A greens that leave both phases at least `min_green` in a cycle of `cycle` s.
    pub fn feasible_greens(&self, cycle: u32) -> std::ops::RangeInclusive<u32> {
        self.min_green..=cycle - 2 * self.yellow - self.min_green
    }

    /// The equal-split plan at the scenario's cycle.
    pub fn balanced_plan(&self) -> SignalPlan {
        SignalPlan { cycle: self.cycle, green_a: (self.cycle - 2 * self.yellow) / 2 }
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

    pub fn day_seconds(&self) -> u64 {
        self.periods as u64 * self.period_s as u64
    }
}

fn validate_approach(a: RawApproach, i: usize, periods: usize, file: &str) -> Result<Approach> {
    let field = |name: &str| format!("approach[{}].{name}", i + 1);
    // Messages name the approach as the file does, e.g. "(N) has 63 periods".
    let bad = |field: String, msg: String| Error::invalid(file, field, format!("({}) {msg}", a.name));
    if a.arrivals.len() != periods {
        return Err(bad(field("arrivals"), format!("has {} periods, expected {periods}", a.arrivals.len())));
    }
    for (k, &n) in a.arrivals.iter().enumerate() {
        if !(n.is_finite() && n >= 0.0) {
            return Err(bad(
                format!("{}[{k}]", field("arrivals")),
                format!("expected arrivals must be a non-negative number, got {n}"),
            ));
        }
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

/// Each period belongs to the last segment that starts at or before its start (the first
/// segment if none does).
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
            let clock = start_min as u64 + k as u64 * period_s as u64 / 60;
            mins.iter().rposition(|&m| m as u64 <= clock).unwrap_or(0)
        })
        .collect())
}

fn parse_clock(s: &str) -> Option<u32> {
    let (h, m) = s.split_once(':')?;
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
