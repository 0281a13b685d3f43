//! Signal plans: a cycle and the green of phase A; phase B gets the rest after the two change
//! intervals (yellow and all-red).
//! Also what plans are computed from: an approach's demand, how it spreads over the lanes, and
//! Webster's method.

use serde::{Deserialize, Serialize};

use crate::engine::layout::{Job, PlantState, LANES_PER_APPROACH, MODE_PLAN, PHASES};
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::intersection::PAPER_THROUGH_PHASES;
use crate::model::phases::PhaseTiming;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SignalPlan {
    pub cycle: u32,
    pub green_a: u32,
}

impl SignalPlan {
    /// The equal split of a cycle whose change intervals take `intergreens` seconds.
    pub fn balanced(cycle: u32, intergreens: u32) -> SignalPlan {
        SignalPlan { cycle, green_a: (cycle - intergreens) / 2 }
    }

    pub fn green_b(&self, intergreens: u32) -> u32 {
        self.cycle - intergreens - self.green_a
    }

    /// The plan on the paper's phasing, as the plant runs it: phase A's green shown by NEMA
    /// phases 2 and 6, phase B's by 4 and 8.
    pub fn ring_plan(&self, intergreens: u32) -> RingPlan {
        let mut green = [0; PHASES];
        for (i, &p) in PAPER_THROUGH_PHASES.iter().enumerate() {
            green[p as usize - 1] = if i % 2 == 0 { self.green_a } else { self.green_b(intergreens) };
        }
        RingPlan { cycle: self.cycle, green }
    }

    /// The paper's plan of the cycle in progress in `state`.
    pub fn in_progress(state: &PlantState) -> SignalPlan {
        SignalPlan { cycle: state.cycle, green_a: state.green[PAPER_THROUGH_PHASES[0] as usize - 1] }
    }
}

/// The job that runs `horizon` seconds from `state` under `plan`. A cycle that starts exactly
/// at the boundary takes the new plan; one in progress finishes under the old one.
pub fn period_job(mut state: PlantState, plan: RingPlan, table: u32, horizon: u32) -> Job {
    if state.cycle_pos == 0 {
        state.cycle = plan.cycle;
        state.green = plan.green;
    }
    Job { table, horizon, next_cycle: plan.cycle, next_green: plan.green, mode: MODE_PLAN, state }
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

/// Probability that a through vehicle takes lane L, M, R: water-filling, so that the expected
/// lane flows (lefts in L, rights in R, throughs anywhere) are as equal as the shares allow.
pub fn through_lane_shares(left: f64, through: f64, right: f64) -> [f64; LANES_PER_APPROACH] {
    if through <= 0.0 {
        return [0.0, 1.0, 0.0];
    }
    let t = water_fill(&[left, 0.0, right], through);
    [t[0], t[1], t[2]]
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

/// Share of the approach's traffic that each lane L, M, R carries: lefts in L, rights in R,
/// throughs by `through_lane_shares`.
pub fn lane_shares(left: f64, through: f64, right: f64) -> [f64; LANES_PER_APPROACH] {
    let t = through_lane_shares(left, through, right);
    [left + through * t[0], through * t[1], right + through * t[2]]
}

/// The critical lane flow ratio of an approach: its busiest lane's flow (lefts in L, rights in
/// R, throughs spread to balance, as the plant assigns them) over that lane's saturation flow,
/// 3600 over its headway (`headways_s`, lanes L, M, R).
pub fn critical_ratio(d: &Demand, headways_s: [f64; LANES_PER_APPROACH]) -> f64 {
    let shares = lane_shares(d.left, d.through, d.right);
    let ratio = |l: usize| d.flow_veh_h * shares[l] / (3600.0 / headways_s[l]);
    (0..LANES_PER_APPROACH).map(ratio).fold(0.0, f64::max)
}

/// Phase flow ratios (y_A, y_B): the larger critical ratio of each phase's two approaches.
pub fn phase_ratios(demand: &[Demand; 4], headways_s: [f64; LANES_PER_APPROACH]) -> [f64; 2] {
    let y = demand.map(|d| critical_ratio(&d, headways_s));
    [y[0].max(y[2]), y[1].max(y[3])]
}

/// Webster's optimal cycle C0 = (1.5 L + 5) / (1 - Y), with L the lost time per cycle.
/// `None` when the intersection is oversaturated (Y >= 1) and no cycle is optimal.
pub fn webster_cycle(lost_s: f64, y_total: f64) -> Option<f64> {
    (y_total < 1.0).then(|| (1.5 * lost_s + 5.0) / (1.0 - y_total))
}

/// Webster's split: the effective green C - L shared in proportion to the phase flow ratios,
/// g_A = (C - L) y_A / (y_A + y_B); phase A shows G_A = g_A + l1 - e, rounded and clamped to
/// the feasible range. (In the paper's model the yellow carries all lost time, its assumption
/// 7, so G = g and g_A = (C - 2Y) y_A / (y_A + y_B).)
pub fn webster_split(
    ratios: [f64; 2],
    cycle: u32,
    phases: &[PhaseTiming; 2],
    feasible: std::ops::RangeInclusive<u32>,
) -> SignalPlan {
    let effective = (cycle - phases[0].lost_time() - phases[1].lost_time()) as f64;
    let total = ratios[0] + ratios[1];
    let green = if total > 0.0 { effective * ratios[0] / total } else { effective / 2.0 };
    let shown = green + phases[0].start_lost as f64 - phases[0].extension as f64;
    SignalPlan { cycle, green_a: round_green(shown, feasible) }
}

/// Round a computed green to whole seconds (half away from zero) within the feasible range.
pub fn round_green(green: f64, feasible: std::ops::RangeInclusive<u32>) -> u32 {
    (green.round().max(0.0) as u32).clamp(*feasible.start(), *feasible.end())
}

/// The candidate plan of least delay: ties go to the split nearer its cycle's equal split,
/// then to the cycle nearer `cycle` (the scenario's), then to the shorter cycle and the
/// shorter green. `delays[k]` belongs to `plans[k]`; returns the index.
pub fn least_delay(delays: &[u64], plans: &[SignalPlan], intergreens: u32, cycle: u32) -> usize {
    (0..plans.len())
        .min_by_key(|&k| {
            let p = plans[k];
            (
                delays[k],
                p.green_a.abs_diff(SignalPlan::balanced(p.cycle, intergreens).green_a),
                p.cycle.abs_diff(cycle),
                p.cycle,
                p.green_a,
            )
        })
        .expect("a search has at least one candidate")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn water_filling_balances_lanes() {
        for f in lane_shares(0.1, 0.8, 0.1) {
            assert!((f - 1.0 / 3.0).abs() < 1e-12, "{f}");
        }
        // Too many lefts to balance: lane L gets no through vehicles.
        let s = through_lane_shares(0.5, 0.4, 0.1);
        assert_eq!(s[0], 0.0);
        assert!((0.4 * s[1] - (0.1 + 0.4 * s[2])).abs() < 1e-12);
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
