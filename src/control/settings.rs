//! How the controllers decide: plain settings, with the defaults the command line shows.

use crate::control::method::Prediction;
use crate::engine::layout::{JobResult, MEASURE_STOPS};
use crate::model::scenario::Scenario;

/// How the controllers decide.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Prediction of the coming period's arrivals.
    pub prediction: Prediction,
    /// Replications of the internal model per candidate plan (the searching methods); see
    /// docs/model.md for the choice of default.
    pub internal_reps: usize,
    /// Half-width of the fuzzy-real search window, seconds.
    pub window_s: u32,
    /// pretimed and segmented: Webster's optimal cycle C0 instead of the scenario's.
    pub webster_cycle: bool,
    /// Cycle lengths of the joint searches (realtime-cycle, fuzzy-real-cycle).
    pub cycles: Cycles,
    /// What the searches minimise.
    pub objective: Objective,
    /// Grid step of the splits realtime and realtime-cycle weigh, s (none: the smallest
    /// within `candidates`).
    pub split_step: Option<u32>,
    /// The most candidate plans one realtime or realtime-cycle decision weighs, where
    /// `split_step` is not given.
    pub candidates: u64,
}

/// The default of `Settings::candidates`: a decision of tens of thousands of candidates is a
/// batch a GPU walks in well under a second (docs/benchmarks.md); on the paper's phasing every
/// split of a cycle is far fewer.
pub const DEFAULT_CANDIDATES: u64 = 20_000;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            prediction: Prediction::Persistence,
            internal_reps: 10,
            window_s: 5,
            webster_cycle: false,
            cycles: Cycles { first: 60, last: 180, step: 10 },
            objective: Objective::Delay,
            split_step: None,
            candidates: DEFAULT_CANDIDATES,
        }
    }
}

/// What a search minimises over its candidates (`--objective`); the rule base stays on delay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// Total delay, veh·s (the paper's).
    Delay,
    /// TRANSYT's performance index: delay plus K seconds of delay per stop.
    PerformanceIndex(u32),
}

/// The largest K of `pi:K`: an hour of delay per stop.
pub const MAX_STOP_PENALTY_S: u32 = 3600;

impl Objective {
    /// What a candidate's job measures besides its delay: what `cost` reads.
    pub fn measures(self) -> u32 {
        match self {
            Objective::Delay => 0,
            Objective::PerformanceIndex(_) => MEASURE_STOPS,
        }
    }

    /// A candidate's cost in one job.
    pub fn cost(self, r: &JobResult) -> u64 {
        match self {
            Objective::Delay => r.total_delay(),
            Objective::PerformanceIndex(k) => {
                r.total_delay() + k as u64 * r.stops.iter().map(|&s| s as u64).sum::<u64>()
            }
        }
    }
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Objective, String> {
        if text == "delay" {
            return Ok(Objective::Delay);
        }
        let bad = || {
            format!("'{text}' is neither `delay` nor `pi:K` with K whole seconds of delay per stop, 0..={MAX_STOP_PENALTY_S}")
        };
        let k = text.strip_prefix("pi:").ok_or_else(bad)?.parse::<u32>().map_err(|_| bad())?;
        if k > MAX_STOP_PENALTY_S {
            return Err(bad());
        }
        Ok(Objective::PerformanceIndex(k))
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Objective::Delay => write!(f, "delay"),
            Objective::PerformanceIndex(k) => write!(f, "pi:{k}"),
        }
    }
}

/// Most replications of the internal model per candidate.
pub const MAX_INTERNAL_REPS: usize = 1000;

/// `--cycles A:B:STEP`: the cycle lengths A, A + STEP, ... up to B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cycles {
    pub first: u32,
    pub last: u32,
    pub step: u32,
}

/// Most cycle lengths one joint search spans.
pub const MAX_CYCLES: usize = 1000;

impl std::str::FromStr for Cycles {
    type Err = String;
    fn from_str(text: &str) -> std::result::Result<Cycles, String> {
        let bad = || format!("'{text}' is not FIRST:LAST:STEP in whole seconds, e.g. 60:180:10");
        let parts: Vec<u32> = text
            .split(':')
            .map(|p| p.trim().parse().map_err(|_| bad()))
            .collect::<std::result::Result<_, _>>()?;
        let [first, last, step] = parts[..] else { return Err(bad()) };
        if step == 0 || first > last {
            return Err(format!("'{text}': STEP must be at least 1 and FIRST at most LAST"));
        }
        if (last - first) / step >= MAX_CYCLES as u32 {
            return Err(format!("'{text}' gives more than {MAX_CYCLES} cycle lengths"));
        }
        Ok(Cycles { first, last, step })
    }
}

impl std::fmt::Display for Cycles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.first, self.last, self.step)
    }
}

impl Cycles {
    pub fn lengths(&self) -> impl Iterator<Item = u32> + Clone {
        (self.first..=self.last).step_by(self.step as usize)
    }

    /// The lengths a scenario can run: those too short for its minimum greens (its
    /// pedestrians') and change intervals, or too long, are skipped.
    pub fn runnable<'s>(&self, scn: &'s Scenario) -> impl Iterator<Item = u32> + Clone + 's {
        self.lengths().filter(|&c| scn.runs_cycle(c))
    }
}
