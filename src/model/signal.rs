//! Signal plans as the paper's two-phase methods see them (a cycle and the green of phase A),
//! the job that runs a plan, and what plans are computed from: an approach's demand, how it
//! spreads over the lanes, and Webster's cycle.

use crate::engine::layout::{Job, PlantState, MEASURE_ALL, MODE_PLAN};
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::intersection::PAPER_THROUGH_PHASES;

/// The paper's plan of cycle `cycle` whose change intervals take `intergreens` seconds: phase
/// A's green `green_a` shown by NEMA phases 2 and 6, phase B's (the rest) by 4 and 8.
pub fn two_phase(cycle: u32, green_a: u32, intergreens: u32) -> RingPlan {
    let mut green = [0; 8];
    for (i, &p) in PAPER_THROUGH_PHASES.iter().enumerate() {
        green[p as usize - 1] = if i % 2 == 0 { green_a } else { cycle - intergreens - green_a };
    }
    RingPlan { cycle, green }
}

/// Phase A's green in a plan of the paper's phasing (NEMA 2's).
pub fn green_a(plan: &RingPlan) -> u32 {
    plan.green[PAPER_THROUGH_PHASES[0] as usize - 1]
}

/// The plan of the cycle in progress in `state`.
pub fn in_progress(state: &PlantState) -> RingPlan {
    RingPlan { cycle: state.cycle, green: state.green }
}

/// The job that runs `horizon` seconds from `state` under `plan`. A cycle that starts exactly
/// at the boundary takes the new plan; one in progress finishes under the old one.
pub fn period_job(mut state: PlantState, plan: &RingPlan, table: u32, horizon: u32) -> Job {
    if state.cycle_pos == 0 {
        state.cycle = plan.cycle;
        state.green = plan.green;
    }
    Job {
        table,
        horizon,
        next_cycle: plan.cycle,
        next_green: plan.green,
        mode: MODE_PLAN,
        measures: MEASURE_ALL,
        state,
    }
}

/// Demand of one approach over some periods: flow and turning shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Demand {
    /// Vehicles per hour.
    pub flow_veh_h: f64,
    pub left: f64,
    pub through: f64,
    pub right: f64,
}

/// The share of `through` each lane takes over the turning flows `fixed` it already carries,
/// so that the lanes' flows are as equal as they can be: the level T with
/// sum(max(0, T - fixed_j)) = through, as shares of `through` (which must be positive).
pub fn water_fill(fixed: &[f64], through: f64) -> Vec<f64> {
    let mut sorted = fixed.to_vec();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let mut level = 0.0;
    for n in (1..=fixed.len()).rev() {
        level = (through + sorted[..n].iter().sum::<f64>()) / n as f64;
        if level >= sorted[n - 1] {
            break;
        }
    }
    fixed.iter().map(|f| (level - f).max(0.0) / through).collect()
}

/// Webster's optimal cycle C0 = (1.5 L + 5) / (1 - Y), with L the lost time per cycle.
/// `None` when the intersection is oversaturated (Y >= 1) and no cycle is optimal.
pub fn webster_cycle(lost_s: f64, y_total: f64) -> Option<f64> {
    (y_total < 1.0).then(|| (1.5 * lost_s + 5.0) / (1.0 - y_total))
}

/// The candidate plan of least cost: ties go to the plan nearer its cycle's equal split
/// (`equal`, one a cycle: `RingPlan::equal`; the distance summed over the phases), then to the cycle nearer
/// `cycle` (the scenario's), then to the shorter cycle and the greens in phase order.
/// `costs[k]` belongs to `plans[k]`; returns the index.
pub fn least_delay(costs: &[u64], plans: &[RingPlan], equal: &[RingPlan], cycle: u32) -> usize {
    let distance = |p: &RingPlan| {
        let f = equal.iter().find(|f| f.cycle == p.cycle);
        f.map_or(0, |f| p.green.iter().zip(&f.green).map(|(a, b)| a.abs_diff(*b)).sum::<u32>())
    };
    (0..plans.len())
        .min_by_key(|&k| {
            let p = &plans[k];
            (costs[k], distance(p), p.cycle.abs_diff(cycle), p.cycle, p.green)
        })
        .expect("a search has at least one candidate")
}
