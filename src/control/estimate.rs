//! What a controller knows at a period boundary: what the detectors reported, and the queue
//! it estimates from them (Eq. 1), distrusting counts that cannot be right.

use serde::{Deserialize, Serialize};

use crate::engine::layout::APPROACHES;
use crate::model::faults::Counts;
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::scenario::Scenario;

/// All a controller knows at a period boundary.
pub struct Observation<'a> {
    /// The coming period.
    pub period: usize,
    /// What the detectors reported in every past period.
    pub history: &'a [Counts],
    /// What it made of them (`Estimate::of`).
    pub estimate: Estimate,
    /// Its own signal: position in the cycle in progress, and that cycle's plan.
    pub cycle_pos: u32,
    pub plan_in_progress: RingPlan,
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
    pub fn of(scn: &Scenario, history: &[Counts], plans: &[RingPlan]) -> Estimate {
        let mut out = Estimate::default();
        for i in 0..APPROACHES {
            let (mut q, mut recovering) = (0.0f64, false);
            let saturation = scn.approach_saturation_per_s(i);
            for (j, report) in history.iter().enumerate() {
                let expected = scn.approaches[i].arrivals[j];
                let around = j.saturating_sub(1).min(plans.len())..(j + 1).min(plans.len());
                let capacity = approach_capacity(scn, i, saturation, &plans[around]);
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
/// that starts in it, each with the longest of those greens (its through phase's and its
/// protected left's) on all its lanes (`saturation` vehicles a second), and sneakers.
fn approach_capacity(scn: &Scenario, i: usize, saturation: f64, plans: &[RingPlan]) -> f64 {
    if plans.is_empty() {
        return f64::INFINITY;
    }
    let leg = &scn.intersection.legs[i];
    let phases = [leg.through_phase, leg.left.phase()];
    let green = |p: &RingPlan| phases.iter().flatten().map(|&ph| p.green[ph as usize - 1]).sum::<u32>();
    let longest = plans.iter().map(green).max().unwrap_or(0) as f64;
    let shortest_cycle = plans.iter().map(|p| p.cycle).min().unwrap_or(scn.cycle) as f64;
    let cycles = scn.period_s as f64 / shortest_cycle + 1.0;
    let lanes = leg.lanes.total() as f64;
    let per_green = longest * saturation + lanes;
    cycles * (per_green + scn.sneakers as f64)
}

/// Whether approach `i`'s counts of period `j` are implausible, given the queue `q` estimated
/// before it and its `capacity`. Honest counts can repeat (uniform headways, a saturated stop
/// line), so only an upstream count repeated where the profile varies counts as stuck.
fn data_fault(
    scn: &Scenario,
    history: &[Counts],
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
    let repeated = |count: fn(&Counts, usize) -> Option<u32>, value: u32| {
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
