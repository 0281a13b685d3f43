//! Searches: candidate plans simulated on the controller's internal model (the estimated
//! queue and the predicted arrivals, replicated with its own seeded randomness), the least
//! delay winning.

use rand::Rng;
use serde::Serialize;

use crate::control::estimate::Observation;
use crate::control::settings::Objective;
use crate::engine::batch::{initial_state, Batch};
use crate::engine::layout::*;
use crate::model::arrivals::generate_approach;
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::scenario::{Approach, Scenario};
use crate::model::signal::{least_delay, period_job};
use crate::model::streams;

/// How long a search over plans of these cycle lengths simulates: one period, and for a
/// joint search (another cycle than the scenario's among them) one longest cycle more.
pub fn search_horizon(scn: &Scenario, cycles: impl Iterator<Item = u32> + Clone) -> u32 {
    let joint = cycles.clone().any(|c| c != scn.cycle);
    let longest = cycles.max().unwrap_or(scn.cycle);
    if joint {
        scn.period_s + longest
    } else {
        scn.period_s
    }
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
        let share = scn.intersection.legs[i].lanes.group_shares(l, t, r);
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
    pub plans: Vec<RingPlan>,
    /// What the search minimises.
    objective: Objective,
    /// The equal split of each cycle searched (ties go to the candidate nearest it).
    equal: Vec<RingPlan>,
    /// The scenario's cycle (ties go to the plan nearest it).
    cycle: u32,
    start: PlantState,
    /// Per replication of the internal model, its vehicles per approach (`model_table`).
    reps: Vec<Vec<Vec<u32>>>,
    horizon: u32,
}

/// The outcome of a search: the chosen plan and each candidate's cost over the reps (its
/// total delay, veh·s, or its performance index: `Objective`).
#[derive(Clone, Debug, Serialize)]
pub struct SearchOutcome {
    pub plan: RingPlan,
    pub costs: Vec<u64>,
}

impl Search {
    /// The internal model: the estimated queue and the predicted arrivals, replicated with the
    /// controller's own seeded randomness, walked by every candidate plan. Candidates of
    /// different cycle lengths end the period at different points of their cycles, so a joint
    /// search runs every candidate one longest cycle past the period (arrivals predicted at
    /// the same rate): each is then charged for the queue it leaves at the boundary.
    pub fn new(
        scn: &Scenario,
        obs: &Observation,
        plans: Vec<RingPlan>,
        predicted: &[f64; APPROACHES],
        internal_reps: usize,
        objective: Objective,
    ) -> Search {
        let queues = obs.queues();
        let horizon = search_horizon(scn, plans.iter().map(|p| p.cycle));
        let periods = horizon.div_ceil(scn.period_s) as usize;
        let reps = (0..internal_reps.max(1))
            .map(|rep| model_table(scn, obs.period, &queues, predicted, obs.model_seed, rep, periods))
            .collect();
        let mut start = initial_state(obs.plan_in_progress.cycle);
        start.cycle_pos = obs.cycle_pos;
        start.green = obs.plan_in_progress.green;
        let mut cycles: Vec<u32> = plans.iter().map(|p| p.cycle).collect();
        cycles.dedup();
        let equal = cycles.into_iter().filter_map(|c| scn.equal_split(c)).collect();
        Search { plans, objective, equal, cycle: scn.cycle, start, reps, horizon }
    }

    /// Jobs this search adds to a batch: one per candidate and replication.
    pub fn jobs(&self) -> usize {
        self.plans.len() * self.reps.len()
    }

    /// Append the jobs table by table (every candidate on the first replication, then on the
    /// next ...): the order the GPU walks them in, so the batch goes up as it is.
    pub fn push_jobs(&self, batch: &mut Batch) {
        let measures = self.objective.measures();
        for rep in &self.reps {
            let table = batch.add_table(rep);
            for plan in &self.plans {
                batch.jobs.push(Job { measures, ..period_job(self.start, plan, table, self.horizon) });
            }
        }
    }

    /// Least cost over the replications wins (`signal::least_delay` breaks the ties).
    pub fn pick(&self, results: &[JobResult]) -> SearchOutcome {
        let mut costs = vec![0u64; self.plans.len()];
        for rep in results.chunks(self.plans.len()) {
            for (total, r) in costs.iter_mut().zip(rep) {
                *total += self.objective.cost(r);
            }
        }
        let best = least_delay(&costs, &self.plans, &self.equal, self.cycle);
        SearchOutcome { plan: self.plans[best], costs }
    }
}
