//! The paper's six signal-timing methods. A controller is called at each data-period boundary
//! with only what the detectors report (per approach, FIR and FOR of every past period) and
//! its own signal timing; it returns the plan for the coming period outright, or a search: a
//! set of candidate splits for the batch engine to evaluate on the controller's own internal
//! model, after which the least-delay candidate wins.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::sync::Arc;

use crate::arrivals::{generate_approach, through_lane_shares};
use crate::day::{initial_state, period_job};
use crate::engine::Batch;
use crate::error::{Error, Result};
use crate::fuzzy::RuleBase;
use crate::layout::*;
use crate::scenario::{Approach, Scenario};
use crate::signal::{phase_ratios, round_green, webster_cycle, webster_split, SignalPlan};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// One plan all day, equal greens.
    Fixed,
    /// One Webster split all day from the day's historical flows.
    Pretimed,
    /// A Webster split per time-of-day segment.
    Segmented,
    /// Eq. 2 densities through the 625-rule fuzzy base.
    Fuzzy,
    /// Every feasible split evaluated on the internal model.
    Realtime,
    /// The fuzzy split, then the real-time search within ±window s of it.
    FuzzyReal,
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::Fixed,
        Method::Pretimed,
        Method::Segmented,
        Method::Fuzzy,
        Method::Realtime,
        Method::FuzzyReal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Fixed => "fixed",
            Method::Pretimed => "pretimed",
            Method::Segmented => "segmented",
            Method::Fuzzy => "fuzzy",
            Method::Realtime => "realtime",
            Method::FuzzyReal => "fuzzy-real",
        }
    }

    pub fn needs_rules(self) -> bool {
        matches!(self, Method::Fuzzy | Method::FuzzyReal)
    }
}

/// How a controller predicts the coming period's arrivals per approach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Prediction {
    /// The last period's FIR (the scenario's profile before any data has come in).
    Persistence,
    /// The scenario's expected arrivals for the period.
    Historical,
    /// The number of vehicles that will really arrive (an upper bound on prediction).
    Oracle,
}

#[derive(Clone, Debug)]
pub struct Settings {
    pub prediction: Prediction,
    /// Replications of the internal model per candidate split.
    pub internal_reps: usize,
    /// Half-width of the fuzzy-real search window, seconds.
    pub window_s: u32,
    /// `pretimed`/`segmented`: use Webster's optimal cycle C0 instead of the scenario's cycle.
    pub webster_cycle: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { prediction: Prediction::Persistence, internal_reps: 10, window_s: 5, webster_cycle: false }
    }
}

/// Webster's C0 is clamped to this range (a cycle outside it is not a credible plan).
pub const WEBSTER_CYCLE_RANGE: std::ops::RangeInclusive<u32> = 40..=180;

/// Detector counts of one period, per approach.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Vehicles that entered (upstream detector), FIR.
    pub fir: [u32; APPROACHES],
    /// Vehicles that left (stop-line detector), FOR.
    pub exits: [u32; APPROACHES],
}

/// All a controller knows at a period boundary.
pub struct Observation<'a> {
    /// The coming period.
    pub period: usize,
    /// Detector counts of every past period.
    pub history: &'a [Counts],
    /// Its own signal: position in the cycle in progress, and that cycle's plan.
    pub cycle_pos: u32,
    pub plan_in_progress: SignalPlan,
    /// Seed of the controller's internal model (independent of the plant's arrivals).
    pub model_seed: u64,
    /// Only under `Prediction::Oracle`: the true arrivals of the coming period.
    pub oracle_next: Option<[u32; APPROACHES]>,
}

impl Observation<'_> {
    /// Eq. 1: QR = cumulative FIR - cumulative FOR, per approach.
    pub fn queues(&self) -> [u32; APPROACHES] {
        std::array::from_fn(|i| {
            let (fir, exits) = self
                .history
                .iter()
                .fold((0u64, 0u64), |(a, b), c| (a + c.fir[i] as u64, b + c.exits[i] as u64));
            fir.saturating_sub(exits) as u32
        })
    }
}

/// What a controller answers at a boundary.
pub enum Proposal {
    Plan(SignalPlan),
    Search(Search),
}

enum Policy {
    /// A plan for every period, fixed in advance (fixed, pretimed, segmented).
    Schedule(Vec<SignalPlan>),
    Fuzzy(Arc<RuleBase>),
    Realtime,
    FuzzyReal(Arc<RuleBase>),
}

pub struct Controller {
    pub label: String,
    policy: Policy,
    settings: Settings,
}

impl Controller {
    pub fn new(
        method: Method,
        scn: &Scenario,
        settings: &Settings,
        rules: Option<Arc<RuleBase>>,
    ) -> Result<Controller> {
        let rules = || {
            rules.clone().ok_or_else(|| {
                Error::Usage(format!("method {} needs a rule base (--rules FILE)", method.name()))
            })
        };
        let policy = match method {
            Method::Fixed => Policy::Schedule(vec![scn.balanced_plan(); scn.periods]),
            Method::Pretimed => {
                let plan = webster_plan(scn, 0..scn.periods, settings.webster_cycle);
                Policy::Schedule(vec![plan; scn.periods])
            }
            Method::Segmented => Policy::Schedule(segment_plans(scn, settings.webster_cycle)),
            Method::Fuzzy => Policy::Fuzzy(rules()?),
            Method::Realtime => Policy::Realtime,
            Method::FuzzyReal => Policy::FuzzyReal(rules()?),
        };
        Ok(Controller { label: method.name().to_string(), policy, settings: settings.clone() })
    }

    /// A controller that runs the given plan every period.
    pub fn constant(label: &str, plan: SignalPlan, periods: usize) -> Controller {
        Controller::schedule(label, vec![plan; periods])
    }

    pub fn schedule(label: &str, plans: Vec<SignalPlan>) -> Controller {
        Controller {
            label: label.to_string(),
            policy: Policy::Schedule(plans),
            settings: Settings::default(),
        }
    }

    /// Whether the runner must hand this controller the true coming arrivals.
    pub fn wants_oracle(&self) -> bool {
        self.settings.prediction == Prediction::Oracle
    }

    pub fn propose(&self, scn: &Scenario, obs: &Observation) -> Proposal {
        match &self.policy {
            Policy::Schedule(plans) => Proposal::Plan(plans[obs.period]),
            Policy::Fuzzy(rules) => Proposal::Plan(self.fuzzy_plan(scn, obs, rules)),
            Policy::Realtime => {
                let greens = scn.feasible_greens(scn.cycle).collect();
                Proposal::Search(self.search(scn, obs, greens))
            }
            Policy::FuzzyReal(rules) => {
                let centre = self.fuzzy_plan(scn, obs, rules).green_a;
                let feasible = scn.feasible_greens(scn.cycle);
                let lo = centre.saturating_sub(self.settings.window_s).max(*feasible.start());
                let hi = (centre + self.settings.window_s).min(*feasible.end());
                Proposal::Search(self.search(scn, obs, (lo..=hi).collect()))
            }
        }
    }

    /// The coming period's expected arrivals per approach.
    pub fn predict(&self, scn: &Scenario, obs: &Observation) -> [f64; APPROACHES] {
        let historical = std::array::from_fn(|i| scn.approaches[i].arrivals[obs.period]);
        match self.settings.prediction {
            Prediction::Historical => historical,
            Prediction::Persistence => obs.history.last().map_or(historical, |c| c.fir.map(f64::from)),
            Prediction::Oracle => obs.oracle_next.map_or(historical, |n| n.map(f64::from)),
        }
    }

    /// Eq. 2: DeR = (q_w QR + FIR) / CR, with the predicted arrivals standing in for FIR
    /// (under persistence they are the last FIR, as in the paper).
    pub fn densities(&self, scn: &Scenario, obs: &Observation) -> [f64; APPROACHES] {
        let predicted = self.predict(scn, obs);
        let queues = obs.queues();
        let (qw, cr) = (scn.cycles_per_period(), scn.lane_capacity_per_period());
        std::array::from_fn(|i| (qw * queues[i] as f64 + predicted[i]) / cr)
    }

    fn fuzzy_plan(&self, scn: &Scenario, obs: &Observation, rules: &RuleBase) -> SignalPlan {
        let green = rules.infer(self.densities(scn, obs));
        SignalPlan { cycle: scn.cycle, green_a: round_green(green, scn.feasible_greens(scn.cycle)) }
    }

    /// The internal model: the estimated queue and the predicted arrivals, replicated with the
    /// controller's own seeded randomness, walked by every candidate split.
    fn search(&self, scn: &Scenario, obs: &Observation, greens: Vec<u32>) -> Search {
        let predicted = self.predict(scn, obs);
        let queues = obs.queues();
        let reps = (0..self.settings.internal_reps.max(1))
            .map(|rep| model_table(scn, obs.period, &queues, &predicted, obs.model_seed, rep))
            .collect();
        let mut start = initial_state(obs.plan_in_progress.cycle);
        start.cycle_pos = obs.cycle_pos;
        start.green_a = obs.plan_in_progress.green_a;
        Search {
            greens,
            cycle: scn.cycle,
            balanced: scn.balanced_plan().green_a,
            start,
            reps,
            horizon: scn.period_s,
        }
    }
}

/// Webster plan from the scenario's historical flows over `periods`.
fn webster_plan(scn: &Scenario, periods: std::ops::Range<usize>, use_c0: bool) -> SignalPlan {
    let ratios = phase_ratios(&scn.demand(periods), scn.saturation_headway);
    let cycle = if use_c0 {
        let c0 = webster_cycle((2 * scn.yellow) as f64, ratios[0] + ratios[1]);
        let (lo, hi) = (*WEBSTER_CYCLE_RANGE.start(), *WEBSTER_CYCLE_RANGE.end());
        c0.map_or(hi, |c| (c.ceil() as u32).clamp(lo, hi)).max(2 * scn.yellow + 2 * scn.min_green)
    } else {
        scn.cycle
    };
    webster_split(ratios, cycle, scn.yellow, scn.feasible_greens(cycle))
}

/// One Webster plan per time-of-day segment, repeated for each of its periods.
fn segment_plans(scn: &Scenario, use_c0: bool) -> Vec<SignalPlan> {
    (0..scn.periods)
        .map(|k| {
            let seg = scn.segment_of[k];
            let first = scn.segment_of.iter().position(|&s| s == seg).unwrap_or(k);
            let last = scn.segment_of.iter().rposition(|&s| s == seg).unwrap_or(k);
            webster_plan(scn, first..last + 1, use_c0)
        })
        .collect()
}

/// Seeded stream `stream` of replication `rep` of the internal model at `period`.
fn model_rng(seed: u64, period: usize, rep: usize, stream: u64) -> ChaCha8Rng {
    // Mixed so that internal-model streams never coincide with the plant's day streams.
    let key = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (period as u64 + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)
        ^ 0x5EED_1A7E;
    let mut rng = ChaCha8Rng::seed_from_u64(key);
    rng.set_stream((rep as u64) * 8 + stream);
    rng
}

/// One replication of the internal model: per lane, the estimated queue (time-0 vehicles,
/// spread over the lanes by the expected lane shares) followed by one period of arrivals at
/// the predicted rate, with the scenario's turning shares and headway model.
pub fn model_table(
    scn: &Scenario,
    period: usize,
    queues: &[u32; APPROACHES],
    predicted: &[f64; APPROACHES],
    seed: u64,
    rep: usize,
) -> ModelRep {
    let mut lanes = vec![Vec::new(); LANES];
    let mut queued = [0; LANES];
    let mut queue_rng = model_rng(seed, period, rep, APPROACHES as u64);
    for (i, a) in scn.approaches.iter().enumerate() {
        let (l, t, r) = (a.left[period], a.through[period], a.right[period]);
        let s = through_lane_shares(l, t, r);
        let share = [l + t * s[0], t * s[1], r + t * s[2]];
        let q = queues[i];
        let n_l = ((q as f64 * share[0]).round() as u32).min(q);
        let n_r = ((q as f64 * share[2]).round() as u32).min(q - n_l);
        let counts = [n_l, q - n_l - n_r, n_r];
        for (lane, &n) in counts.iter().enumerate() {
            queued[lane_index(i, lane)] = n;
            // The turning vehicles' share of this lane's traffic.
            let turning = match lane {
                LANE_L if share[0] > 0.0 => l / share[0],
                LANE_R if share[2] > 0.0 => r / share[2],
                _ => 0.0,
            };
            let movement = if lane == LANE_L { LEFT } else { RIGHT };
            lanes[lane_index(i, lane)].extend((0..n).map(|_| {
                pack_arrival(0, if queue_rng.random::<f64>() < turning { movement } else { THROUGH })
            }));
        }
        let one_period = Approach {
            name: a.name.clone(),
            arrivals: vec![predicted[i].max(0.0)],
            left: vec![l],
            through: vec![t],
            right: vec![r],
        };
        generate_approach(scn, &one_period, i, &mut model_rng(seed, period, rep, i as u64), &mut lanes);
    }
    ModelRep { lanes, queued }
}

/// Candidate splits, each simulated over every replication of the internal model.
pub struct Search {
    pub greens: Vec<u32>,
    cycle: u32,
    balanced: u32,
    start: PlantState,
    reps: Vec<ModelRep>,
    horizon: u32,
}

/// One replication of the internal model.
pub struct ModelRep {
    /// Per lane: the queued vehicles (time 0), then the period's arrivals.
    pub lanes: Vec<Vec<u32>>,
    /// How many of each lane's first entries are the queue.
    pub queued: [u32; LANES],
}

/// The outcome of a search: the chosen plan and each candidate's total delay over the reps.
#[derive(Clone, Debug, Serialize)]
pub struct SearchOutcome {
    pub plan: SignalPlan,
    pub delays_veh_s: Vec<u64>,
}

impl Search {
    /// Jobs this search adds to a batch: one per candidate and replication.
    pub fn jobs(&self) -> usize {
        self.greens.len() * self.reps.len()
    }

    /// Append the jobs table by table (every candidate on the first replication, then on the
    /// next ...): the order the GPU walks them in, so the batch goes up as it is.
    pub fn push_jobs(&self, batch: &mut Batch) {
        for rep in &self.reps {
            let table = batch.add_table(|l| &rep.lanes[l]);
            let start = PlantState { queue: rep.queued, ..self.start };
            for &green_a in &self.greens {
                let plan = SignalPlan { cycle: self.cycle, green_a };
                batch.jobs.push(period_job(start, plan, table, self.horizon));
            }
        }
    }

    /// Least total delay wins; ties go to the split nearer the balanced one, then the shorter.
    pub fn pick(&self, results: &[JobResult]) -> SearchOutcome {
        let mut delays_veh_s = vec![0u64; self.greens.len()];
        for rep in results.chunks(self.greens.len()) {
            for (total, r) in delays_veh_s.iter_mut().zip(rep) {
                *total += r.total_delay();
            }
        }
        let best = (0..self.greens.len())
            .min_by_key(|&k| (delays_veh_s[k], self.greens[k].abs_diff(self.balanced), self.greens[k]))
            .expect("a search has at least one candidate");
        SearchOutcome { plan: SignalPlan { cycle: self.cycle, green_a: self.greens[best] }, delays_veh_s }
    }
}
