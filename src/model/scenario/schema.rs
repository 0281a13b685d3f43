//! The scenario file as written: its TOML tables with their defaults, before validation.

use serde::Deserialize;
use std::collections::BTreeMap;

use crate::engine::layout::{LANES_PER_APPROACH, TICKS_PER_S};
use crate::model::faults::Faults;
use crate::model::field::FieldTiming;
use crate::model::intersection::lanes::LaneGroups;
use crate::model::intersection::phasing::GapOut;
use crate::model::scenario::{Headways, LaneChoice};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub(super) name: String,
    #[serde(default = "default_start")]
    pub(super) start: String,
    #[serde(default = "default_period")]
    pub(super) period_s: u32,
    /// Optional explicit period count; every approach must then have exactly this many.
    pub(super) periods: Option<usize>,
    /// Clock times at which the time-of-day segments of `segmented` begin.
    pub(super) segments: Option<Vec<String>>,
    pub(super) signal: RawSignal,
    pub(super) plant: RawPlant,
    pub(super) arrivals: RawArrivals,
    /// Faulty detectors (none by default).
    pub(super) faults: Option<Faults>,
    #[serde(default)]
    pub(super) controllers: RawControllers,
    pub(super) approach: Vec<RawApproach>,
    /// The in-plant controllers' detectors (none: whole-queue detection, the paper's).
    pub(super) detectors: Option<RawDetectors>,
    /// Marked crosswalks (none by default).
    #[serde(default)]
    pub(super) crosswalk: Vec<RawCrosswalk>,
    /// NEMA dual-ring phasing (none: the paper's phases 2 + 6 | 4 + 8).
    pub(super) phasing: Option<RawPhasing>,
    /// The timing as operated (none: no field method).
    pub(super) field: Option<FieldTiming>,
}

/// `[phasing]`: each ring as its two barrier sides, each side its phases in the order they
/// run.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPhasing {
    pub(super) ring_1: Vec<Vec<u32>>,
    pub(super) ring_2: Vec<Vec<u32>>,
    #[serde(default = "default_gap_out")]
    pub(super) gap_out: GapOut,
}

fn default_gap_out() -> GapOut {
    GapOut::Simultaneous
}

/// `[[approach]] left_turn`.
#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub(super) enum RawLeftTurn {
    #[default]
    Permitted,
    Protected,
    ProtectedPermitted,
}

/// Every lane's detectors: a stop-bar presence zone, and optionally an advance loop.
#[derive(Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDetectors {
    pub(super) stop_bar_zone_m: u32,
    /// Distance from the stop line to the advance loop's near edge, and its length.
    pub(super) advance_loop_m: Option<u32>,
    #[serde(default = "default_loop_length")]
    pub(super) advance_loop_length_m: u32,
}

/// A 6-ft (1.8 m) loop, rounded up.
fn default_loop_length() -> u32 {
    2
}

/// One crosswalk, across the leg of approach `approach` (1..4): served by the phase that runs
/// parallel to it, the other street's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCrosswalk {
    pub(super) approach: u32,
    pub(super) length_m: f64,
    #[serde(default = "default_walk")]
    pub(super) walk_s: u32,
    #[serde(default)]
    pub(super) pedestrians_per_h: f64,
}

/// MUTCD 2009 section 4E.06: a walk interval of at least 7 s.
fn default_walk() -> u32 {
    7
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawControllers {
    #[serde(default)]
    pub(super) actuated: RawActuated,
    #[serde(default)]
    pub(super) max_pressure: RawMaxPressure,
}

/// Defaults: docs/model.md, "Plan modes".
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawActuated {
    #[serde(default = "default_actuated_min_green")]
    pub(super) min_green_s: u32,
    #[serde(default = "default_passage")]
    pub(super) passage_s: u32,
    /// Where the maxima not given come from (docs/model.md, "Plan modes").
    #[serde(default)]
    pub(super) max_green: MaxGreenRule,
    pub(super) max_green_a_s: Option<u32>,
    pub(super) max_green_b_s: Option<u32>,
    /// The phases on minimum recall (none by default).
    #[serde(default)]
    pub(super) recall: Vec<u32>,
    /// Per phase (keyed by its NEMA number), its own minimum and maximum green.
    #[serde(default)]
    pub(super) phase_min_green_s: BTreeMap<String, u32>,
    #[serde(default)]
    pub(super) phase_max_green_s: BTreeMap<String, u32>,
}

/// The rule for the actuated maxima not given as numbers.
#[derive(Deserialize, Clone, Copy, Default, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
pub enum MaxGreenRule {
    /// 1.5 times the phase's green in the whole-day Webster plan at the scenario's cycle
    /// (the paper scenario's).
    #[default]
    WholeDay,
    /// The phase's green in the design hour's Webster split at 120 s.
    DesignHour,
}

impl Default for RawActuated {
    fn default() -> Self {
        RawActuated {
            min_green_s: default_actuated_min_green(),
            passage_s: default_passage(),
            max_green: MaxGreenRule::default(),
            max_green_a_s: None,
            max_green_b_s: None,
            recall: Vec::new(),
            phase_min_green_s: BTreeMap::new(),
            phase_max_green_s: BTreeMap::new(),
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
pub(super) struct RawMaxPressure {
    #[serde(default = "default_slot")]
    pub(super) slot_s: u32,
    #[serde(default = "default_slot")]
    pub(super) min_green_s: u32,
}

impl Default for RawMaxPressure {
    fn default() -> Self {
        RawMaxPressure { slot_s: default_slot(), min_green_s: default_slot() }
    }
}

fn default_slot() -> u32 {
    10
}

fn default_start() -> String {
    "06:00".into()
}
fn default_period() -> u32 {
    900
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSignal {
    pub(super) cycle_s: u32,
    pub(super) yellow_s: PerPhase,
    pub(super) min_green_s: u32,
    /// Lost time in its parts (docs/model.md, "Lost time"); the paper's model has none of
    /// them (all lost time in the yellow).
    #[serde(default)]
    pub(super) all_red_s: PerPhase,
    #[serde(default)]
    pub(super) start_up_lost_s: PerPhase,
    #[serde(default)]
    pub(super) extension_s: PerPhase,
}

/// A time of both phases, or of phase A and phase B.
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged, expecting = "expected whole seconds (a number, or [phase A, phase B])")]
pub(super) enum PerPhase {
    Both(u32),
    Each([u32; 2]),
}

impl Default for PerPhase {
    fn default() -> Self {
        PerPhase::Both(0)
    }
}

impl PerPhase {
    pub(super) fn of(self) -> [u32; 2] {
        match self {
            PerPhase::Both(x) => [x; 2],
            PerPhase::Each(v) => v,
        }
    }

    /// The field `signal.<name>` as the file writes it, for phase `p`'s value: `yellow_s`,
    /// or `yellow_s[0]` (phase A) and `yellow_s[1]` (phase B).
    pub(super) fn field(self, name: &str, p: usize) -> String {
        match self {
            PerPhase::Both(_) => format!("signal.{name}"),
            PerPhase::Each(_) => format!("signal.{name}[{p}]"),
        }
    }
}

/// `s` seconds in ticks (TICKS_PER_S), rounded to the nearest, and whether that was exact.
pub(super) fn ticks(s: f64) -> (u32, bool) {
    let t = s * TICKS_PER_S as f64;
    (t.round() as u32, (t - t.round()).abs() < 1e-6)
}

/// A headway of every lane, or of lanes L, M and R (the same on every approach).
#[derive(Deserialize, Clone, Copy)]
#[serde(untagged, expecting = "expected seconds (a number, or [lane L, lane M, lane R])")]
pub(super) enum PerLane {
    All(f64),
    Each([f64; LANES_PER_APPROACH]),
}

impl PerLane {
    pub(super) fn of(self) -> [f64; LANES_PER_APPROACH] {
        match self {
            PerLane::All(x) => [x; LANES_PER_APPROACH],
            PerLane::Each(v) => v,
        }
    }

    /// In ticks (TICKS_PER_S), each rounded to the nearest.
    pub(super) fn ticks(self) -> [u32; LANES_PER_APPROACH] {
        self.of().map(|s| ticks(s).0)
    }

    /// The field `plant.<name>` as the file writes it, for lane `l`'s value.
    pub(super) fn field(self, name: &str, l: usize) -> String {
        match self {
            PerLane::All(_) => format!("plant.{name}"),
            PerLane::Each(_) => format!("plant.{name}[{l}]"),
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPlant {
    pub(super) saturation_headway_s: PerLane,
    pub(super) left_gap_s: u32,
    #[serde(default = "default_lane_choice")]
    pub(super) lane_choice: LaneChoice,
    #[serde(default = "default_critical_gap")]
    pub(super) critical_gap_s: u32,
    #[serde(default = "default_follow_up")]
    pub(super) follow_up_s: u32,
    pub(super) sneakers: u32,
    /// Left-turners an approach keeps waiting inside the junction; 0: at the stop line (the
    /// paper's and the HCM's plant).
    #[serde(default)]
    pub(super) lefts_in_junction: u32,
    pub(super) vehicle_spacing_m: u32,
    pub(super) detector_distance_m: u32,
    /// Length of every lane from the stop line to the upstream junction; none: a vertical
    /// queue that never fills (the paper's).
    pub(super) approach_length_m: Option<u32>,
}

fn default_lane_choice() -> LaneChoice {
    LaneChoice::Shortest
}
/// The HCM's critical headway (4.5 s: 4 on the 1-s grid) and SUMO 1.28's left-turn capacity
/// (docs/validation.md, "The permitted-left capacity"), with a follow-up of 3 s (the HCM's
/// 2.5 s lies between 2 and 3; SUMO's drivers fit 3).
fn default_critical_gap() -> u32 {
    4
}
fn default_follow_up() -> u32 {
    3
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawArrivals {
    pub(super) headways: Headways,
    #[serde(default = "default_cv")]
    pub(super) cv: f64,
    /// Cowan's M3 headways (`headways = "cowan"`).
    #[serde(default = "default_min_headway")]
    pub(super) min_headway_s: f64,
    #[serde(default = "default_free_share")]
    pub(super) free_share: f64,
    /// Every approach's expected arrivals times this (another demand level of the same day).
    #[serde(default = "default_scale")]
    pub(super) scale: f64,
}

fn default_scale() -> f64 {
    1.0
}

/// Three lanes arriving as one stream: a 1-s minimum headway (docs/model.md, "Arrivals").
fn default_min_headway() -> f64 {
    1.0
}
fn default_free_share() -> f64 {
    0.6
}

fn default_cv() -> f64 {
    0.5
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "expected a share (a number from 0 to 1) or one share per period (an array of numbers)"
)]
pub(super) enum Share {
    Constant(f64),
    PerPeriod(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawApproach {
    pub(super) name: String,
    pub(super) left: Share,
    pub(super) through: Share,
    pub(super) right: Share,
    pub(super) arrivals: Vec<f64>,
    /// Its lane groups (none: the paper's three shared lanes).
    pub(super) lanes: Option<LaneGroups>,
    /// The phase of its through and right movements (none: NEMA 2, 4, 6, 8 for approaches
    /// 1-4, the paper's phases A and B).
    pub(super) through_phase: Option<u32>,
    #[serde(default)]
    pub(super) left_turn: RawLeftTurn,
    pub(super) left_phase: Option<u32>,
    pub(super) left_bay_m: Option<u32>,
    pub(super) right_bay_m: Option<u32>,
}
