//! Controllers: each method's policy at a period boundary, from what it knows to the plan
//! for the coming period or a search of candidate plans.

use std::sync::Arc;

use crate::control::estimate::Observation;
use crate::control::fuzzy::RuleBase;
use crate::control::method::{Method, Prediction};
use crate::control::search::{search_horizon, Search};
use crate::control::settings::Settings;
use crate::engine::batch::Mode;
use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::model::intersection::ring_plan::{round_green, RingPlan};
use crate::model::scenario::Scenario;
use crate::model::signal::green_a;

/// What a controller answers at a boundary.
pub enum Proposal {
    Plan(RingPlan),
    Search(Box<Search>),
}

enum Policy {
    /// A plan for every period, fixed in advance (fixed, pretimed, segmented).
    Schedule(Vec<RingPlan>),
    Fuzzy(Arc<RuleBase>),
    /// Every split of the scenario's cycle on a grid of this step, s.
    Realtime(u32),
    FuzzyReal(Arc<RuleBase>),
    /// The signal decides in the plant, or replays the field timing (`Job::mode`); its plan is
    /// only the first cycle's.
    InPlant(Mode),
    /// Every split of each cycle of `--cycles` on a grid of this step, s.
    RealtimeCycle(u32),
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
        let split_step = |cycles: Vec<u32>| scn.split_step(settings.split_step, settings.candidates, &cycles);
        let policy = match method {
            Method::Fixed => Policy::Schedule(vec![scn.fixed_plan(); scn.periods]),
            Method::Pretimed => {
                let plan = scn.webster_plan(0..scn.periods, settings.webster_cycle);
                Policy::Schedule(vec![plan; scn.periods])
            }
            Method::Segmented => Policy::Schedule(segment_plans(scn, settings.webster_cycle)),
            Method::Fuzzy => Policy::Fuzzy(rules()?),
            Method::Realtime => Policy::Realtime(split_step(vec![scn.cycle])),
            Method::FuzzyReal => Policy::FuzzyReal(rules()?),
            Method::Field if scn.field.is_none() => {
                return Err(Error::Usage(format!(
                    "method field replays the timing a real controller operated, and {} records none: \
                     import the controller's event log with `sifrc import atspm` (its phase events give the [field] table)",
                    scn.origin
                )))
            }
            Method::Field => Policy::InPlant(Mode::Field),
            Method::Actuated => Policy::InPlant(Mode::Actuated),
            Method::MaxPressure => Policy::InPlant(Mode::MaxPressure),
            Method::RealtimeCycle => {
                Policy::RealtimeCycle(split_step(settings.cycles.runnable(scn).collect()))
            }
            Method::FuzzyRealCycle => Policy::FuzzyRealCycle(rules()?),
        };
        Ok(Controller { method: Some(method), policy, settings: settings.clone() })
    }

    /// A controller that runs the given plan every period.
    pub fn constant(plan: RingPlan, periods: usize) -> Controller {
        Controller::schedule(vec![plan; periods])
    }

    pub fn schedule(plans: Vec<RingPlan>) -> Controller {
        Controller { method: None, policy: Policy::Schedule(plans), settings: Settings::default() }
    }

    /// The most candidate plans one decision evaluates (each on every internal replication).
    pub fn candidates(&self, scn: &Scenario) -> usize {
        let window = 2 * self.settings.window_s as usize + 1;
        let feasible = |c: u32| scn.feasible_greens(c).count();
        let splits = |c: u32, step: u32| scn.count_splits(c, step) as usize;
        match self.policy {
            Policy::Schedule(_) | Policy::Fuzzy(_) | Policy::InPlant(_) => 0,
            Policy::Realtime(step) => splits(scn.cycle, step),
            Policy::FuzzyReal(_) => feasible(scn.cycle).min(window),
            Policy::RealtimeCycle(step) => self.settings.cycles.runnable(scn).map(|c| splits(c, step)).sum(),
            Policy::FuzzyRealCycle(_) => {
                self.settings.cycles.runnable(scn).map(|c| feasible(c).min(window)).sum()
            }
        }
    }

    /// Simulated seconds of each of its candidate evaluations.
    pub fn search_horizon(&self, scn: &Scenario) -> u32 {
        match self.policy {
            Policy::RealtimeCycle(_) | Policy::FuzzyRealCycle(_) => {
                search_horizon(scn, self.settings.cycles.runnable(scn))
            }
            _ => scn.period_s,
        }
    }

    /// How the plant runs this controller's signal (`Job::mode`).
    pub fn mode(&self) -> Mode {
        match self.policy {
            Policy::InPlant(mode) => mode,
            _ => Mode::Plan,
        }
    }

    /// The digest of the rule base it uses, if it uses one.
    pub fn rules_digest(&self) -> Option<u64> {
        match &self.policy {
            Policy::Fuzzy(rules) | Policy::FuzzyReal(rules) | Policy::FuzzyRealCycle(rules) => {
                Some(rules.digest)
            }
            Policy::Schedule(_) | Policy::Realtime(_) | Policy::InPlant(_) | Policy::RealtimeCycle(_) => None,
        }
    }

    /// The plan of `period` if it is fixed in advance (fixed, pretimed, segmented, schedules).
    pub fn scheduled(&self, period: usize) -> Option<RingPlan> {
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
            Policy::InPlant(_) => Proposal::Plan(scn.fixed_plan()),
            Policy::Realtime(step) => self.search(scn, obs, scn.splits(scn.cycle, *step)),
            Policy::FuzzyReal(rules) => {
                let centre = green_a(&self.fuzzy_plan(scn, obs, rules));
                self.search(scn, obs, self.window(scn, scn.cycle, centre).collect())
            }
            Policy::RealtimeCycle(step) => {
                let plans = self.settings.cycles.runnable(scn).flat_map(|c| scn.splits(c, *step)).collect();
                self.search(scn, obs, plans)
            }
            Policy::FuzzyRealCycle(rules) => {
                // The rule base's share of effective green at the scenario's cycle, carried to
                // each cycle length.
                let share = green_a(&self.fuzzy_plan(scn, obs, rules)) as f64
                    / (scn.cycle - scn.intergreens()) as f64;
                let plans = self
                    .settings
                    .cycles
                    .runnable(scn)
                    .flat_map(|c| {
                        let centre =
                            round_green(share * (c - scn.intergreens()) as f64, scn.feasible_greens(c));
                        self.window(scn, c, centre)
                    })
                    .collect();
                self.search(scn, obs, plans)
            }
        }
    }

    /// The plans of cycle `cycle` within ±window s of green `centre`, feasible ones only.
    fn window<'s>(&self, scn: &'s Scenario, cycle: u32, centre: u32) -> impl Iterator<Item = RingPlan> + 's {
        let feasible = scn.feasible_greens(cycle);
        let lo = centre.saturating_sub(self.settings.window_s).max(*feasible.start());
        let hi = centre.saturating_add(self.settings.window_s).min(*feasible.end());
        (lo..=hi).map(move |green_a| scn.two_phase_plan(cycle, green_a))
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

    fn fuzzy_plan(&self, scn: &Scenario, obs: &Observation, rules: &RuleBase) -> RingPlan {
        let green = rules.infer(self.densities(scn, obs));
        scn.two_phase_plan(scn.cycle, round_green(green, scn.feasible_greens(scn.cycle)))
    }

    /// The search of `plans` on the internal model of this controller's predictions.
    fn search(&self, scn: &Scenario, obs: &Observation, plans: Vec<RingPlan>) -> Proposal {
        let predicted = self.predict(scn, obs);
        let search =
            Search::new(scn, obs, plans, &predicted, self.settings.internal_reps, self.settings.objective);
        Proposal::Search(Box::new(search))
    }
}

/// One Webster plan per time-of-day segment, repeated for each of its periods.
fn segment_plans(scn: &Scenario, use_c0: bool) -> Vec<RingPlan> {
    (0..scn.periods)
        .map(|k| {
            let seg = scn.segment_of[k];
            let first = scn.segment_of.iter().position(|&s| s == seg).unwrap_or(k);
            let last = scn.segment_of.iter().rposition(|&s| s == seg).unwrap_or(k);
            scn.webster_plan(first..last + 1, use_c0)
        })
        .collect()
}
