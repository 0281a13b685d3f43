//! The paper's six signal-timing methods. A controller is called at each data-period boundary
//! with only what the detectors report (per approach, FIR and FOR of every past period) and
//! its own signal timing; it returns the plan for the coming period outright, or a search: a
//! set of candidate splits for the batch engine to evaluate on the controller's own internal
//! model, after which the least-delay candidate wins.

use rand::Rng;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

use crate::model::arrivals::generate_approach;
use crate::engine::batch::{initial_state, Batch};
use crate::model::signal::period_job;
use crate::error::{Error, Result};
use crate::model::faults::Report;
use crate::control::fuzzy::RuleBase;
use crate::engine::layout::*;
use crate::model::scenario::{Approach, Scenario};
use crate::model::signal::{lane_shares, least_delay, round_green, SignalPlan};
use crate::model::streams;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, Serialize, Deserialize)]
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
    /// Fully actuated control in the plant: minimum green, passage time, gap-out, max-out.
    Actuated,
    /// Max-pressure in the plant: each slot to the phase with more vehicles queued.
    MaxPressure,
    /// Every feasible (cycle, split) pair over --cycles evaluated on the internal model.
    RealtimeCycle,
    /// The fuzzy share of effective green at every cycle of --cycles, searched ±window s.
    FuzzyRealCycle,
}

impl Method {
    pub const ALL: [Method; 10] = [
        Method::Fixed,
        Method::Pretimed,
        Method::Segmented,
        Method::Fuzzy,
        Method::Realtime,
        Method::FuzzyReal,
        Method::Actuated,
        Method::MaxPressure,
        Method::RealtimeCycle,
        Method::FuzzyRealCycle,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Fixed => "fixed",
            Method::Pretimed => "pretimed",
            Method::Segmented => "segmented",
            Method::Fuzzy => "fuzzy",
            Method::Realtime => "realtime",
            Method::FuzzyReal => "fuzzy-real",
            Method::Actuated => "actuated",
            Method::MaxPressure => "max-pressure",
            Method::RealtimeCycle => "realtime-cycle",
            Method::FuzzyRealCycle => "fuzzy-real-cycle",
        }
    }

    /// The fixed-cycle search that a joint cycle-and-split search extends.
    pub fn fixed_cycle_twin(self) -> Option<Method> {
        match self {
            Method::RealtimeCycle => Some(Method::Realtime),
            Method::FuzzyRealCycle => Some(Method::FuzzyReal),
            _ => None,
        }
    }

    pub fn needs_rules(self) -> bool {
        matches!(self, Method::Fuzzy | Method::FuzzyReal | Method::FuzzyRealCycle)
    }

    /// The name of a controller's method, or "plan" for a schedule given outright.
    pub fn label(method: Option<Method>) -> &'static str {
        method.map_or("plan", Method::name)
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

/// How the controllers decide; the defaults here are the command line's.
#[derive(Clone, Debug, clap::Args)]
pub struct Settings {
    /// Prediction of the coming period's arrivals
    #[arg(long, value_enum, default_value_t = Prediction::Persistence)]
    pub prediction: Prediction,
    /// Replications of the controllers' internal model per candidate split
    /// (realtime, fuzzy-real); see docs/model.md for the choice of default
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub internal_reps: usize,
    /// Half-width of the fuzzy-real search window, seconds
    #[arg(long = "window", default_value_t = 5, value_name = "S")]
    pub window_s: u32,
    /// pretimed/segmented: Webster's optimal cycle C0 = (1.5L+5)/(1-Y) instead of the scenario's
    #[arg(long)]
    pub webster_cycle: bool,
    /// Cycle lengths of the joint searches (realtime-cycle, fuzzy-real-cycle), FIRST:LAST:STEP
    /// seconds
    #[arg(long, default_value = "60:180:10", value_name = "A:B:STEP")]
    pub cycles: Cycles,
}

/// `--cycles A:B:STEP`: the cycle lengths A, A + STEP, ... up to B.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cycles {
    pub first: u32,
    pub last: u32,
    pub step: u32,
}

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
}

/// Most cycle lengths one joint search spans.
pub const MAX_CYCLES: usize = 1000;

impl Default for Settings {
    /// The command line's defaults.
    fn default() -> Self {
        use clap::{Args, FromArgMatches};
        let matches = Settings::augment_args(clap::Command::new("settings")).get_matches_from(["settings"]);
        Settings::from_arg_matches(&matches).expect("the defaults parse")
    }
}

/// The methods a command runs, and the rule base of the fuzzy ones.
#[derive(Clone, Debug, clap::Args)]
pub struct Lineup {
    /// Methods to run, comma-separated
    #[arg(long, short = 'm', value_enum, value_delimiter = ',', default_values_t = Method::ALL)]
    pub methods: Vec<Method>,
    /// Rule base of `fuzzy` and `fuzzy-real` (CSV: road1..road4 levels 1-5, green_a).
    /// Default: configs/rulebase-abshar.csv (built in) for the built-in scenario; for another
    /// scenario, build one with `sifrc rulebase --config FILE`
    #[arg(long, value_name = "FILE")]
    pub rules: Option<PathBuf>,
    #[command(flatten)]
    pub settings: Settings,
}

impl Lineup {
    /// The methods in order, each once.
    pub fn methods(&self) -> Vec<Method> {
        let mut methods: Vec<Method> = Vec::new();
        for &m in &self.methods {
            if !methods.contains(&m) {
                methods.push(m);
            }
        }
        methods
    }

    /// One controller per method, sharing the settings and (if any method needs it) the rules.
    pub fn controllers(&self, scn: &Scenario) -> Result<Vec<Controller>> {
        let s = &self.settings;
        if !(1..=MAX_INTERNAL_REPS).contains(&s.internal_reps) {
            return Err(Error::Usage(format!("--internal-reps must be within 1..={MAX_INTERNAL_REPS}")));
        }
        if let Some(c) = s.cycles.lengths().find(|&c| !scn.is_feasible(SignalPlan::balanced(c, scn.yellow))) {
            return Err(Error::Usage(format!(
                "--cycles {}: a {c} s cycle cannot hold two minimum greens of {} s and two yellows of {} s (or is \
                 longer than {} s)",
                s.cycles,
                scn.min_green,
                scn.yellow,
                crate::model::scenario::MAX_CYCLE_S
            )));
        }
        if s.window_s > scn.cycle {
            return Err(Error::Usage(format!(
                "--window {} s is longer than the {} s cycle",
                s.window_s, scn.cycle
            )));
        }
        let methods = self.methods();
        let rules = match methods.iter().any(|m| m.needs_rules()) {
            true => Some(Arc::new(RuleBase::for_scenario(scn, self.rules.as_deref())?)),
            false => None,
        };
        methods.iter().map(|&m| Controller::new(m, scn, &self.settings, rules.clone())).collect()
    }
}

/// Most replications of the internal model per candidate.
pub const MAX_INTERNAL_REPS: usize = 1000;

/// All a controller knows at a period boundary.
pub struct Observation<'a> {
    /// The coming period.
    pub period: usize,
    /// What the detectors reported in every past period.
    pub history: &'a [Report],
    /// What it made of them (`Estimate::of`).
    pub estimate: Estimate,
    /// Its own signal: position in the cycle in progress, and that cycle's plan.
    pub cycle_pos: u32,
    pub plan_in_progress: SignalPlan,
    /// Seed of the controller's internal model (independent of the plant's arrivals).
    pub model_seed: u64,
    /// Only under `Prediction::Oracle`: the true arrivals of the coming period.
    pub oracle_next: Option<[u32; APPROACHES]>,
}

impl Observation<'_> {
    /// The estimated queue per approach (Eq. 1 while the counts are plausible).
    pub fn queues(&self) -> [u32; APPROACHES] {
        self.estimate.queues
    }
}

/// Why a controller distrusts an approach's counts of one period.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DataFault {
    /// A count did not come in.
    Missing,
    /// A count repeated for four periods where the profile varies.
    Stuck,
    /// A count of zero where many vehicles were expected.
    Zero,
    /// More vehicles left than had arrived or were queued (a negative queue estimate).
    ForAboveArrivals,
    /// More vehicles left than the greens the approach had can discharge.
    ForAboveCapacity,
    /// Arrivals more than 40 % above the profile.
    FirImplausible,
}

/// What a controller makes of the counts so far, per approach.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Estimate {
    /// The queue at the boundary.
    pub queues: [u32; APPROACHES],
    /// Why the last period's counts were not trusted, if they were not.
    pub distrusted: [Option<DataFault>; APPROACHES],
}

impl Estimate {
    /// Eq. 1, QR = cumulative FIR - cumulative FOR, over plausible counts. A period whose counts
    /// are implausible (`DataFault`) is replaced by the model: the profile's arrivals and as many
    /// departures as the queue and the approach's greens allow. Once plausible counts return,
    /// the estimate is re-anchored at the first period in which the approach discharged well
    /// below its capacity: it then ended each green with its queue cleared, so at most one
    /// cycle's arrivals wait, and the estimate is cut to that. `plans[j]` is the plan ordered
    /// for period j.
    pub fn of(scn: &Scenario, history: &[Report], plans: &[SignalPlan]) -> Estimate {
        let mut out = Estimate::default();
        for i in 0..APPROACHES {
            let (mut q, mut recovering) = (0.0f64, false);
            for (j, report) in history.iter().enumerate() {
                let expected = scn.approaches[i].arrivals[j];
                let around = j.saturating_sub(1).min(plans.len())..(j + 1).min(plans.len());
                let capacity = approach_capacity(scn, i, &plans[around]);
                let fault = data_fault(scn, history, j, i, q, capacity);
                match (fault, report.fir[i], report.exits[i]) {
                    (None, Some(fir), Some(exits)) => {
                        let next = (q + fir as f64 - exits as f64).max(0.0);
                        q = if recovering && (exits as f64) < 0.8 * capacity {
                            recovering = false;
                            next.min(fir as f64 * scn.cycle as f64 / scn.period_s as f64)
                        } else {
                            next
                        };
                    }
                    _ => {
                        q = (q + expected - capacity.min(q + expected)).max(0.0);
                        recovering = true;
                    }
                }
                out.distrusted[i] = fault;
            }
            out.queues[i] = q.round() as u32;
        }
        out
    }
}

/// The most vehicles approach `i` can discharge in a period whose cycles run `plans` (the
/// period's own, and the previous one's, whose last cycle may reach into it): every cycle
/// that starts in it, each with the longest of those greens on three lanes, and sneakers.
fn approach_capacity(scn: &Scenario, i: usize, plans: &[SignalPlan]) -> f64 {
    if plans.is_empty() {
        return f64::INFINITY;
    }
    let green = |p: &SignalPlan| if i % 2 == 0 { p.green_a } else { p.green_b(scn.yellow) };
    let longest = plans.iter().map(green).max().unwrap_or(0) as f64;
    let shortest_cycle = plans.iter().map(|p| p.cycle).min().unwrap_or(scn.cycle) as f64;
    let cycles = scn.period_s as f64 / shortest_cycle + 1.0;
    let per_green = LANES_PER_APPROACH as f64 * (longest / scn.saturation_headway as f64 + 1.0);
    cycles * (per_green + scn.sneakers as f64)
}

/// Whether approach `i`'s counts of period `j` are implausible, given the queue `q` estimated
/// before it and its `capacity`. Honest counts can repeat (uniform headways, a saturated stop
/// line), so only an upstream count repeated where the profile varies counts as stuck.
fn data_fault(
    scn: &Scenario,
    history: &[Report],
    j: usize,
    i: usize,
    q: f64,
    capacity: f64,
) -> Option<DataFault> {
    let (Some(fir), Some(exits)) = (history[j].fir[i], history[j].exits[i]) else {
        return Some(DataFault::Missing);
    };
    let profile = &scn.approaches[i].arrivals;
    let (fir_f, exits_f) = (fir as f64, exits as f64);
    let repeated = |count: fn(&Report, usize) -> Option<u32>, value: u32| {
        j >= 3 && value > 0 && (1..=3).all(|d| count(&history[j - d], i) == Some(value))
    };
    // A saturated stop line discharges the same count cycle after cycle: not a stuck counter.
    let below_capacity = (exits as f64) < 0.7 * capacity;
    if repeated(|r, i| r.fir[i], fir) || (below_capacity && repeated(|r, i| r.exits[i], exits)) {
        let window = &profile[j - 3..=j];
        let (lo, hi) = window.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        if hi - lo > 2.0 * (window.iter().sum::<f64>() / 4.0).sqrt() + 2.0 {
            return Some(DataFault::Stuck);
        }
    }
    if (fir == 0 && profile[j] >= 20.0) || (exits == 0 && q + fir_f >= 20.0 && capacity >= 20.0) {
        return Some(DataFault::Zero);
    }
    if exits_f > q + fir_f + 2.0 {
        return Some(DataFault::ForAboveArrivals);
    }
    if exits_f > 1.05 * capacity + 3.0 {
        return Some(DataFault::ForAboveCapacity);
    }
    if fir_f > 1.4 * profile[j] + 10.0 {
        return Some(DataFault::FirImplausible);
    }
    None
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
    /// The signal decides in the plant (`Job::mode`); its plan is only the first cycle's.
    InPlant(u32),
    RealtimeCycle,
    FuzzyRealCycle(Arc<RuleBase>),
}

pub struct Controller {
    /// The method, or none for a schedule given outright (`sifrc simulate`).
    pub method: Option<Method>,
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
                let plan = scn.webster_plan(0..scn.periods, settings.webster_cycle);
                Policy::Schedule(vec![plan; scn.periods])
            }
            Method::Segmented => Policy::Schedule(segment_plans(scn, settings.webster_cycle)),
            Method::Fuzzy => Policy::Fuzzy(rules()?),
            Method::Realtime => Policy::Realtime,
            Method::FuzzyReal => Policy::FuzzyReal(rules()?),
            Method::Actuated => Policy::InPlant(MODE_ACTUATED),
            Method::MaxPressure => Policy::InPlant(MODE_MAX_PRESSURE),
            Method::RealtimeCycle => Policy::RealtimeCycle,
            Method::FuzzyRealCycle => Policy::FuzzyRealCycle(rules()?),
        };
        Ok(Controller { method: Some(method), policy, settings: settings.clone() })
    }

    /// A controller that runs the given plan every period.
    pub fn constant(plan: SignalPlan, periods: usize) -> Controller {
        Controller::schedule(vec![plan; periods])
    }

    pub fn schedule(plans: Vec<SignalPlan>) -> Controller {
        Controller { method: None, policy: Policy::Schedule(plans), settings: Settings::default() }
    }

    /// The most candidate plans one decision evaluates (each on every internal replication).
    pub fn candidates(&self, scn: &Scenario) -> usize {
        let window = 2 * self.settings.window_s as usize + 1;
        let feasible = |c: u32| scn.feasible_greens(c).count();
        match self.policy {
            Policy::Schedule(_) | Policy::Fuzzy(_) | Policy::InPlant(_) => 0,
            Policy::Realtime => feasible(scn.cycle),
            Policy::FuzzyReal(_) => feasible(scn.cycle).min(window),
            Policy::RealtimeCycle => self.settings.cycles.lengths().map(feasible).sum(),
            Policy::FuzzyRealCycle(_) => {
                self.settings.cycles.lengths().map(|c| feasible(c).min(window)).sum()
            }
        }
    }

    /// Simulated seconds of each of its candidate evaluations.
    pub fn search_horizon(&self, scn: &Scenario) -> u32 {
        match self.policy {
            Policy::RealtimeCycle | Policy::FuzzyRealCycle(_) => {
                search_horizon(scn, self.settings.cycles.lengths())
            }
            _ => scn.period_s,
        }
    }

    /// How the plant runs this controller's signal (`Job::mode`).
    pub fn mode(&self) -> u32 {
        match self.policy {
            Policy::InPlant(mode) => mode,
            _ => MODE_PLAN,
        }
    }

    /// The digest of the rule base it uses, if it uses one.
    pub fn rules_digest(&self) -> Option<u64> {
        match &self.policy {
            Policy::Fuzzy(rules) | Policy::FuzzyReal(rules) | Policy::FuzzyRealCycle(rules) => {
                Some(rules.digest)
            }
            Policy::Schedule(_) | Policy::Realtime | Policy::InPlant(_) | Policy::RealtimeCycle => None,
        }
    }

    /// The plan of `period` if it is fixed in advance (fixed, pretimed, segmented, schedules).
    pub fn scheduled(&self, period: usize) -> Option<SignalPlan> {
        match &self.policy {
            Policy::Schedule(plans) => plans.get(period).copied(),
            _ => None,
        }
    }

    /// Replications of the internal model per candidate.
    pub fn internal_reps(&self) -> usize {
        self.settings.internal_reps
    }

    /// Whether the runner must hand this controller the true coming arrivals.
    pub fn wants_oracle(&self) -> bool {
        self.settings.prediction == Prediction::Oracle
    }

    pub fn propose(&self, scn: &Scenario, obs: &Observation) -> Proposal {
        match &self.policy {
            Policy::Schedule(plans) => Proposal::Plan(plans[obs.period]),
            Policy::Fuzzy(rules) => Proposal::Plan(self.fuzzy_plan(scn, obs, rules)),
            Policy::InPlant(_) => Proposal::Plan(scn.balanced_plan()),
            Policy::Realtime => Proposal::Search(self.search(scn, obs, all_splits(scn, scn.cycle).collect())),
            Policy::FuzzyReal(rules) => {
                let centre = self.fuzzy_plan(scn, obs, rules).green_a;
                Proposal::Search(self.search(scn, obs, self.window(scn, scn.cycle, centre).collect()))
            }
            Policy::RealtimeCycle => {
                let plans = self.settings.cycles.lengths().flat_map(|c| all_splits(scn, c)).collect();
                Proposal::Search(self.search(scn, obs, plans))
            }
            Policy::FuzzyRealCycle(rules) => {
                // The rule base's share of effective green at the scenario's cycle, carried to
                // each cycle length.
                let share =
                    self.fuzzy_plan(scn, obs, rules).green_a as f64 / (scn.cycle - 2 * scn.yellow) as f64;
                let plans = self
                    .settings
                    .cycles
                    .lengths()
                    .flat_map(|c| {
                        let centre = round_green(share * (c - 2 * scn.yellow) as f64, scn.feasible_greens(c));
                        self.window(scn, c, centre)
                    })
                    .collect();
                Proposal::Search(self.search(scn, obs, plans))
            }
        }
    }

    /// The plans of cycle `cycle` within ±window s of green `centre`, feasible ones only.
    fn window(&self, scn: &Scenario, cycle: u32, centre: u32) -> impl Iterator<Item = SignalPlan> {
        let feasible = scn.feasible_greens(cycle);
        let lo = centre.saturating_sub(self.settings.window_s).max(*feasible.start());
        let hi = centre.saturating_add(self.settings.window_s).min(*feasible.end());
        (lo..=hi).map(move |green_a| SignalPlan { cycle, green_a })
    }

    /// The coming period's expected arrivals per approach.
    pub fn predict(&self, scn: &Scenario, obs: &Observation) -> [f64; APPROACHES] {
        let historical = std::array::from_fn(|i| scn.approaches[i].arrivals[obs.period]);
        match self.settings.prediction {
            Prediction::Historical => historical,
            Prediction::Persistence => match obs.history.last() {
                // An approach whose last counts are not trusted falls back to the profile.
                Some(last) => std::array::from_fn(|i| match (obs.estimate.distrusted[i], last.fir[i]) {
                    (None, Some(fir)) => fir as f64,
                    _ => historical[i],
                }),
                None => historical,
            },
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
    /// controller's own seeded randomness, walked by every candidate plan. Candidates of
    /// different cycle lengths end the period at different points of their cycles, so a joint
    /// search runs every candidate one longest cycle past the period (arrivals predicted at
    /// the same rate): each is then charged for the queue it leaves at the boundary.
    fn search(&self, scn: &Scenario, obs: &Observation, plans: Vec<SignalPlan>) -> Search {
        let predicted = self.predict(scn, obs);
        let queues = obs.queues();
        let horizon = search_horizon(scn, plans.iter().map(|p| p.cycle));
        let periods = horizon.div_ceil(scn.period_s) as usize;
        let reps = (0..self.settings.internal_reps.max(1))
            .map(|rep| model_table(scn, obs.period, &queues, &predicted, obs.model_seed, rep, periods))
            .collect();
        let mut start = initial_state(obs.plan_in_progress.cycle);
        start.cycle_pos = obs.cycle_pos;
        start.green_a = obs.plan_in_progress.green_a;
        Search { plans, yellow: scn.yellow, cycle: scn.cycle, start, reps, horizon }
    }
}

/// How long a search over plans of these cycle lengths simulates: one period, and for a
/// joint search (another cycle than the scenario's among them) one longest cycle more.
fn search_horizon(scn: &Scenario, cycles: impl Iterator<Item = u32> + Clone) -> u32 {
    let joint = cycles.clone().any(|c| c != scn.cycle);
    let longest = cycles.max().unwrap_or(scn.cycle);
    if joint {
        scn.period_s + longest
    } else {
        scn.period_s
    }
}

/// Every feasible split of a cycle.
fn all_splits(scn: &Scenario, cycle: u32) -> impl Iterator<Item = SignalPlan> {
    scn.feasible_greens(cycle).map(move |green_a| SignalPlan { cycle, green_a })
}

/// One Webster plan per time-of-day segment, repeated for each of its periods.
fn segment_plans(scn: &Scenario, use_c0: bool) -> Vec<SignalPlan> {
    (0..scn.periods)
        .map(|k| {
            let seg = scn.segment_of[k];
            let first = scn.segment_of.iter().position(|&s| s == seg).unwrap_or(k);
            let last = scn.segment_of.iter().rposition(|&s| s == seg).unwrap_or(k);
            scn.webster_plan(first..last + 1, use_c0)
        })
        .collect()
}

/// One replication of the internal model: per approach, the estimated queue (time-0 vehicles,
/// given lanes by the expected lane shares, which the shortest-queue choice revises) followed
/// by `periods` periods of arrivals at the predicted rate, with the scenario's turning shares
/// of the coming period and its headway model.
pub fn model_table(
    scn: &Scenario,
    period: usize,
    queues: &[u32; APPROACHES],
    predicted: &[f64; APPROACHES],
    seed: u64,
    rep: usize,
    periods: usize,
) -> Vec<Vec<u32>> {
    let mut queue_rng = streams::internal_model(seed, period, rep, APPROACHES);
    let mut model = Vec::with_capacity(APPROACHES);
    for (i, a) in scn.approaches.iter().enumerate() {
        let (l, t, r) = (a.left[period], a.through[period], a.right[period]);
        let share = lane_shares(l, t, r);
        let q = queues[i];
        let n_l = ((q as f64 * share[0]).round() as u32).min(q);
        let n_r = ((q as f64 * share[2]).round() as u32).min(q - n_l);
        let mut vehicles = Vec::new();
        for (lane, n) in [n_l, q - n_l - n_r, n_r].into_iter().enumerate() {
            // The turning vehicles' share of this lane's traffic.
            let turning = match lane {
                LANE_L if share[0] > 0.0 => l / share[0],
                LANE_R if share[2] > 0.0 => r / share[2],
                _ => 0.0,
            };
            let movement = if lane == LANE_L { LEFT } else { RIGHT };
            vehicles.extend((0..n).map(|_| {
                let m = if queue_rng.random::<f64>() < turning { movement } else { THROUGH };
                pack_vehicle(0, i, lane, m)
            }));
        }
        let n = predicted[i].max(0.0);
        let coming = Approach {
            arrivals: vec![n; periods],
            left: vec![l; periods],
            through: vec![t; periods],
            right: vec![r; periods],
        };
        generate_approach(scn, &coming, i, &mut streams::internal_model(seed, period, rep, i), &mut vehicles);
        model.push(vehicles);
    }
    model
}

/// Candidate plans, each simulated over every replication of the internal model.
pub struct Search {
    pub plans: Vec<SignalPlan>,
    yellow: u32,
    /// The scenario's cycle (ties go to the plan nearest it).
    cycle: u32,
    start: PlantState,
    /// Per replication of the internal model, its vehicles per approach (`model_table`).
    reps: Vec<Vec<Vec<u32>>>,
    horizon: u32,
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
        self.plans.len() * self.reps.len()
    }

    /// Append the jobs table by table (every candidate on the first replication, then on the
    /// next ...): the order the GPU walks them in, so the batch goes up as it is.
    pub fn push_jobs(&self, batch: &mut Batch) {
        for rep in &self.reps {
            let table = batch.add_table(rep);
            for &plan in &self.plans {
                batch.jobs.push(period_job(self.start, plan, table, self.horizon));
            }
        }
    }

    /// Least total delay over the replications wins (`signal::least_delay`).
    pub fn pick(&self, results: &[JobResult]) -> SearchOutcome {
        let mut delays_veh_s = vec![0u64; self.plans.len()];
        for rep in results.chunks(self.plans.len()) {
            for (total, r) in delays_veh_s.iter_mut().zip(rep) {
                *total += r.total_delay();
            }
        }
        let best = least_delay(&delays_veh_s, &self.plans, self.yellow, self.cycle);
        SearchOutcome { plan: self.plans[best], delays_veh_s }
    }
}
