//! Webster's method on a ring-barrier plan: each phase's flow ratio from its critical lane,
//! the critical path through the rings, and the effective green of the cycle shared along it
//! in proportion to the flow ratios (docs/model.md, "Phasing"). On the paper's phasing it is
//! the paper's two-phase split, to the second.

use crate::engine::layout::{APPROACHES, LANES_PER_APPROACH};
use crate::model::intersection::phasing::{Phase, RINGS, SIDES};
use crate::model::intersection::ring_plan::{PhaseTimes, RingPlan};
use crate::model::intersection::Intersection;
use crate::model::signal::{webster_cycle, Demand};

/// Each phase's flow ratio y (`[p - 1]`): the largest flow over saturation flow of the lanes
/// it serves (`Intersection::lane_phase`).
pub fn phase_ratios(
    x: &Intersection,
    demand: &[Demand; APPROACHES],
    headways_s: [f64; LANES_PER_APPROACH],
) -> [f64; 8] {
    let mut y = [0.0f64; 8];
    for (i, leg) in x.legs.iter().enumerate() {
        let d = &demand[i];
        let shares = leg.lanes.shares(d.left, d.through, d.right);
        for (lane, share) in leg.lanes.lanes().into_iter().zip(shares) {
            let Some(p) = x.lane_phase(leg, lane) else { continue };
            let ratio = d.flow_veh_h * share / (3600.0 / headways_s[lane.group()]);
            y[p as usize - 1] = y[p as usize - 1].max(ratio);
        }
    }
    y
}

/// The critical ring of each barrier side: the one whose phases' flow ratios sum highest,
/// then the one that loses more time there (a ring with no phase on a side is never critical
/// beside one with phases), ring 1 on a tie; with that sum.
pub fn critical_rings(x: &Intersection, times: &PhaseTimes, y: &[f64; 8]) -> [(usize, f64); SIDES] {
    std::array::from_fn(|s| {
        let phases = |r: usize| x.phasing.rings[r][s].iter().map(|&p| p as usize - 1);
        let sum = |r: usize| phases(r).map(|p| y[p]).sum::<f64>();
        let lost = |r: usize| phases(r).map(|p| times[p].lost_time() + 1).sum::<u32>();
        let better = |a: usize, b: usize| sum(a) > sum(b) || (sum(a) == sum(b) && lost(a) > lost(b));
        let r = (1..RINGS).fold(0, |best, r| if better(r, best) { r } else { best });
        (r, sum(r))
    })
}

/// The lost time of the critical path, s.
pub fn critical_lost_time(x: &Intersection, times: &PhaseTimes, y: &[f64; 8]) -> u32 {
    let rings = critical_rings(x, times, y);
    (0..SIDES)
        .flat_map(|s| x.phasing.rings[rings[s].0][s].iter())
        .map(|&p| times[p as usize - 1].lost_time())
        .sum()
}

/// Webster's split of `cycle`: on the critical path, phase p's effective green is
/// (C - L) y_p / Y (equal shares when Y is 0), shown as G = g + l1 - e in whole seconds,
/// the path's last phase taking the rest of the cycle; the other ring of each side shares
/// that side's length in proportion to its own ratios. Every green at least its minimum
/// (`RingPlan::fitted`). None when the minima do not fit.
pub fn webster(x: &Intersection, times: &PhaseTimes, y: &[f64; 8], cycle: u32) -> Option<RingPlan> {
    let rings = critical_rings(x, times, y);
    let path = (0..SIDES).map(|s| x.phasing.rings[rings[s].0][s].len()).sum::<usize>();
    let effective = cycle.checked_sub(critical_lost_time(x, times, y))? as f64;
    let total: f64 = rings.iter().map(|r| r.1).sum();
    let shown = |p: Phase| {
        let t = times[p as usize - 1];
        let green = if total > 0.0 { effective * y[p as usize - 1] / total } else { effective / path as f64 };
        green + t.start_lost as f64 - t.extension as f64
    };
    let other = |phases: &[Phase], greens: u32| proportional(phases, y, greens);
    RingPlan::fitted(&x.phasing, times, rings.map(|r| r.0), shown, other, cycle)
}

/// Webster's optimal cycle for the flow ratios `y`: C0 on the critical path (`webster_cycle`),
/// none when it is oversaturated.
pub fn optimal_cycle(x: &Intersection, times: &PhaseTimes, y: &[f64; 8]) -> Option<f64> {
    let total: f64 = critical_rings(x, times, y).iter().map(|r| r.1).sum();
    webster_cycle(critical_lost_time(x, times, y) as f64, total)
}

/// `greens` seconds in proportion to the phases' ratios (equal when they are all 0).
fn proportional(phases: &[Phase], y: &[f64; 8], greens: u32) -> Vec<f64> {
    let sum: f64 = phases.iter().map(|&p| y[p as usize - 1]).sum();
    let n = phases.len() as f64;
    phases
        .iter()
        .map(|&p| if sum > 0.0 { greens as f64 * y[p as usize - 1] / sum } else { greens as f64 / n })
        .collect()
}

#[cfg(test)]
mod tests;
