//! Scenarios: intersection geometry and timing parameters, and per approach and per data
//! period the expected arrivals and turning shares. Read from TOML and validated before use.

use serde::Deserialize;
use std::path::Path;

use crate::engine::layout::{
    PlantParams, APPROACHES, LANES_PER_APPROACH, LANE_CHOICE_CHANGING, LANE_CHOICE_FIXED, LANE_CHOICE_SHARED,
    LANE_CHOICE_SHORTEST, PHASES, TICKS_PER_S, UNBOUNDED,
};
use crate::error::{Error, Result};
use crate::model::faults::Faults;
use crate::model::field::FieldTiming;
use crate::model::intersection::lanes::LaneKind;
use crate::model::intersection::movement::Turn;
use crate::model::intersection::phasing::{GapOut, Phase};
use crate::model::intersection::plant_lanes::{
    follow_ups, group_headways, per_group, per_left_lane, Storage,
};
use crate::model::intersection::ring_plan::PhaseTimes;
use crate::model::intersection::Intersection;
use crate::model::scenario::limits::MAX_ARRIVALS_PER_S;
use crate::model::signal::Demand;

mod actuated;
mod field;
mod geometry;
pub mod limits;
mod plans;
mod schema;
mod timing;
mod validate;

pub use crate::model::phases::{Crosswalk, PhaseTiming};

/// The built-in default scenario (an imitation of the paper's Abshar intersection).
pub const DEFAULT_NAME: &str = "configs/abshar.toml (built in)";
pub const DEFAULT_TOML: &str = include_str!("../../../configs/abshar.toml");

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Headways {
    /// Normal headways with the configured coefficient of variation (the paper's choice).
    Normal,
    /// Exponential headways (Poisson arrivals).
    Poisson,
    /// Evenly spaced arrivals.
    Uniform,
    /// Cowan's M3 (bunched exponential): a share of free vehicles at a minimum headway plus an
    /// exponential one, the others bunched at the minimum headway.
    Cowan,
}

/// Every lane's detectors (`[detectors]`, metres), as the in-plant controllers read them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detectors {
    pub stop_bar_zone_m: u32,
    /// Near edge and length of the advance loop.
    pub advance_loop_m: Option<(u32, u32)>,
}

/// Detectors in queue positions (`PlantParams::stop_bar_zone`, `advance_at`, `advance_len`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetectorPositions {
    pub stop_bar_zone: u32,
    pub advance_at: u32,
    pub advance_len: u32,
}

impl Detectors {
    /// In queue positions of `spacing_m` (a vehicle at position k stands on [k s, (k + 1) s)
    /// of its lane): a zone covers every position it touches; none at all is whole-queue
    /// detection, no loop is (UNBOUNDED, 1).
    pub fn positions(d: Option<Detectors>, spacing_m: u32) -> DetectorPositions {
        let Some(d) = d else {
            return DetectorPositions { stop_bar_zone: UNBOUNDED, advance_at: UNBOUNDED, advance_len: 1 };
        };
        let (advance_at, advance_len) = match d.advance_loop_m {
            Some((from, length)) => {
                (from / spacing_m, (from + length).div_ceil(spacing_m) - from / spacing_m)
            }
            None => (UNBOUNDED, 1),
        };
        DetectorPositions { stop_bar_zone: d.stop_bar_zone_m.div_ceil(spacing_m), advance_at, advance_len }
    }
}

/// Cowan's M3 headways (`[arrivals] min_headway_s`, `free_share`; docs/model.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bunching {
    /// Minimum headway, s: of bunched vehicles, and the shift of the free ones.
    pub min_headway_s: f64,
    /// Share of free vehicles.
    pub free_share: f64,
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
    /// The shortest of all three, lane L even behind its left-turners, as SUMO's drivers
    /// share it (lanes of at most 64 vehicles).
    Shared,
    /// The drawn lane, as `Fixed`; the through vehicle right behind a left-turner blocked at
    /// the head of lane L changes to lane M, one a second, where M has room (lanes of at most
    /// 64 vehicles).
    Changing,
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
    /// Minimum green of each phase (`phase - 1`).
    pub min_green: [u32; PHASES],
    pub passage: u32,
    /// Maximum green of each phase (`phase - 1`; 0 where none).
    pub max_green: [u32; PHASES],
    /// The phases on recall (a mask): each has a call whether or not a vehicle waits.
    pub recall: u32,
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
    /// Phase A's and phase B's change intervals, lost times and minimum greens.
    pub phases: [PhaseTiming; 2],
    pub crosswalks: Vec<Crosswalk>,
    /// Saturation headway of lanes L, M and R on every approach, in ticks (TICKS_PER_S).
    pub saturation_headway: [u32; LANES_PER_APPROACH],
    pub left_gap: u32,
    pub lane_choice: LaneChoice,
    pub critical_gap: u32,
    pub follow_up: u32,
    pub sneakers: u32,
    /// Left-turners an approach keeps waiting inside the junction (0: at the stop line).
    pub lefts_in_junction: u32,
    pub vehicle_spacing_m: u32,
    pub detector_distance_m: u32,
    /// Every lane's length (none: unbounded storage).
    pub approach_length_m: Option<u32>,
    /// The in-plant controllers' detectors (none: they see the whole queue).
    pub detectors: Option<Detectors>,
    pub headways: Headways,
    pub cv: f64,
    pub bunching: Bunching,
    pub approaches: Vec<Approach>,
    /// The approaches' names, as the file writes them.
    pub approach_names: Vec<String>,
    /// Time-of-day segment of each period (for the `segmented` method).
    pub segment_of: Vec<usize>,
    /// What the detectors get wrong in what the controllers are told.
    pub faults: Faults,
    pub actuated: Actuated,
    pub max_pressure: MaxPressure,
    /// Its lane groups, bays, phasing and left treatments (the paper's by default).
    pub intersection: Intersection,
    /// Each NEMA phase's times (`phase_times[p - 1]`), from its barrier side's.
    pub phase_times: PhaseTimes,
    /// The timing a real controller operated (`[field]`), for the field method.
    pub field: Option<FieldTiming>,
}

/// Time-of-day segments used when a scenario names none: early morning, morning peak,
/// late morning, midday peak, afternoon, evening peak, night.
pub const DEFAULT_SEGMENTS: [&str; 7] = ["00:00", "07:00", "09:30", "12:00", "14:30", "16:30", "19:30"];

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

    /// Refuse `what` (a method or export that models the paper's intersection only) on
    /// another, saying `why`.
    pub fn check_paper(&self, what: &str, why: &str) -> Result<()> {
        if self.intersection.is_paper() {
            return Ok(());
        }
        let msg = format!(
            "{what} runs on the paper's intersection only (three shared lanes L, M, R on every approach, \
             phases 2 + 6 | 4 + 8, permitted lefts): {why}"
        );
        Err(Error::invalid(&self.origin, "phasing", &msg))
    }

    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Scenario::parse(&text, &path.display().to_string())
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
        let detectors = Detectors::positions(self.detectors, self.vehicle_spacing_m);
        let signal = self.intersection.plant_signal();
        let storage = Storage { approach_m: self.approach_length_m, spacing_m: self.vehicle_spacing_m };
        let lanes = self.intersection.plant_lanes(storage);
        let detectors_of = self.intersection.detector_phases();
        PlantParams {
            sequence: signal.sequence,
            through_phases: signal.through_phases,
            left_protected: signal.left_protected,
            left_permitted: signal.left_permitted,
            clearance: self.phases.map(|p| p.clearance()),
            start_lost: self.phases.map(|p| p.start_lost),
            extension: self.phases.map(|p| p.extension),
            lanes: lanes.lanes,
            carries: lanes.carries,
            saturation_headway: group_headways(&lanes.lanes, self.saturation_headway),
            left_gap: self.left_gap,
            lane_choice: match self.lane_choice {
                LaneChoice::Fixed => LANE_CHOICE_FIXED,
                LaneChoice::Shortest => LANE_CHOICE_SHORTEST,
                LaneChoice::Shared => LANE_CHOICE_SHARED,
                LaneChoice::Changing => LANE_CHOICE_CHANGING,
            },
            critical_gap: self.critical_gap,
            follow_up: follow_ups(&lanes.lanes, self.follow_up),
            sneakers: per_left_lane(&lanes.lanes, self.sneakers),
            lefts_in_junction: self.lefts_in_junction,
            vehicle_spacing: self.vehicle_spacing_m,
            detector_distance: self.detector_distance_m,
            detector_phase: detectors_of.phases,
            entry_phase: detectors_of.entries,
            min_green: self.actuated.min_green,
            walk_min_green: self.walk_min_greens(&self.actuated.min_green),
            max_green: self.actuated.max_green,
            passage: self.actuated.passage,
            recall: self.actuated.recall,
            dual_entry: signal.walk_phases,
            walk_phases: signal.walk_phases,
            simultaneous_gap_out: (self.intersection.phasing.gap_out == GapOut::Simultaneous) as u32,
            pressure_slot: self.max_pressure.slot,
            pressure_min_green: self.walk_min_greens(&[self.max_pressure.min_green; PHASES]),
            storage: lanes.storage,
            beside: lanes.beside,
            entrance: lanes.entrance,
            stop_bar_zone: per_group(&lanes.lanes, detectors.stop_bar_zone),
            advance_at: per_group(&lanes.lanes, detectors.advance_at),
            advance_len: per_group(&lanes.lanes, detectors.advance_len),
        }
    }

    /// The two change intervals (yellow and all-red of both phases): the cycle's seconds that
    /// no phase shows green.
    pub fn intergreens(&self) -> u32 {
        self.phases[0].clearance() + self.phases[1].clearance()
    }

    /// Lost time per cycle, L = l1 + l2 of both phases: the cycle less the effective greens.
    pub fn lost_time(&self) -> u32 {
        self.phases[0].lost_time() + self.phases[1].lost_time()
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

    /// Saturation headways of lanes L, M and R, s.
    pub fn lane_headways_s(&self) -> [f64; LANES_PER_APPROACH] {
        self.saturation_headway.map(|h| h as f64 / TICKS_PER_S as f64)
    }

    /// Vehicles approach `i`'s lanes discharge in a second of effective green (the HCM's N s).
    pub fn approach_saturation_per_s(&self, i: usize) -> f64 {
        self.phase_saturation_per_s(i).iter().map(|(_, s)| s).sum()
    }

    /// Per phase that approach `i`'s lanes discharge in (`Intersection::lane_phase`), in NEMA
    /// order, those lanes' vehicles a second of effective green.
    pub fn phase_saturation_per_s(&self, i: usize) -> Vec<(Phase, f64)> {
        let (x, headways) = (&self.intersection, self.lane_headways_s());
        let leg = &x.legs[i];
        let mut served: [Option<f64>; 8] = [None; 8];
        for lane in leg.lanes.lanes() {
            if let Some(p) = x.lane_phase(leg, lane) {
                let s = served[p as usize - 1].get_or_insert(0.0);
                *s += 1.0 / headways[lane.group()];
            }
        }
        (1..=8).zip(served).filter_map(|(p, s)| Some((p, s?))).collect()
    }

    /// Of `arrived` vehicles of approach `i` in period `k`, those each of its phases
    /// discharges, with that phase's saturation (`phase_saturation_per_s`): all of them where
    /// one phase serves the approach; else each movement (the period's turning shares) spread
    /// over the lanes that carry it by their saturation flows, each lane's to its phase.
    pub fn phase_volumes(&self, i: usize, k: usize, arrived: f64) -> Vec<(Phase, f64, f64)> {
        let served = self.phase_saturation_per_s(i);
        if let [(phase, saturation)] = served[..] {
            return vec![(phase, arrived, saturation)];
        }
        let (x, headways, a) = (&self.intersection, self.lane_headways_s(), &self.approaches[i]);
        let leg = &x.legs[i];
        let lanes = leg.lanes.lanes();
        let turns = [(Turn::Left, a.left[k]), (Turn::Through, a.through[k]), (Turn::Right, a.right[k])];
        let flow_in = |phase: Phase, turn: Turn| -> f64 {
            let rate = |l: &&LaneKind| 1.0 / headways[l.group()];
            let carrying = || lanes.iter().filter(move |l| l.carries(turn));
            let here: f64 =
                carrying().filter(|&&l| x.lane_phase(leg, l) == Some(phase)).map(|l| rate(&l)).sum();
            let all: f64 = carrying().map(|l| rate(&l)).sum();
            if all > 0.0 {
                here / all
            } else {
                0.0
            }
        };
        let volume =
            |phase| turns.iter().map(|&(turn, share)| arrived * share * flow_in(phase, turn)).sum::<f64>();
        served.into_iter().map(|(phase, saturation)| (phase, volume(phase), saturation)).collect()
    }

    /// The paper's CR: vehicles one lane (of the approach's mean) discharges in a period of
    /// continuous green (its approaches alike: the first's).
    pub fn lane_capacity_per_period(&self) -> f64 {
        self.period_s as f64 * self.approach_saturation_per_s(0) / LANES_PER_APPROACH as f64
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

/// A number for a message: as it is, or in scientific notation when it is huge or tiny.
pub fn short(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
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
