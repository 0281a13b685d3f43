//! Seeded arrival generation. Each approach draws a stream of vehicles (headway, movement,
//! lane) from its own ChaCha stream, so a day is reproducible from the scenario and the seed
//! and every method sees the same arrivals (common random numbers).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp1, StandardNormal};

use crate::engine::layout::*;
use crate::model::scenario::{Approach, Bunching, Headways, Scenario};
use crate::model::streams;

/// A day's vehicles per approach in arrival order, packed (`layout::pack_vehicle`) with
/// times in seconds from the day's start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DayArrivals {
    pub approaches: Vec<Vec<u32>>,
    /// The pedestrians' pushes of the walk buttons of all crosswalks in time order, packed
    /// (`layout::pack_pedestrian`) with times in seconds from the day's start.
    pub pedestrians: Vec<u32>,
}

/// Which lane a vehicle of `movement` takes under the fixed assignment; `u` is uniform in
/// [0, 1). (It is drawn under the shortest-queue choice too, so that both see the same
/// vehicles.)
pub fn choose_lane(movement: u32, through_shares: &[f64; 3], u: f64) -> usize {
    match movement {
        LEFT => LANE_L,
        RIGHT => LANE_R,
        _ if u < through_shares[0] => LANE_L,
        _ if u < through_shares[0] + through_shares[1] => LANE_M,
        _ => LANE_R,
    }
}

pub fn choose_movement(left: f64, right: f64, u: f64) -> u32 {
    if u < left {
        LEFT
    } else if u < left + right {
        RIGHT
    } else {
        THROUGH
    }
}

/// A headway in seconds with mean `mean`. Normal headways are redrawn until positive. Cowan's
/// M3: a free vehicle (share φ) follows at Δ plus an exponential headway of mean (mean - Δ)/φ,
/// a bunched one at Δ; at flows whose mean headway is not above Δ, every vehicle at `mean`.
pub fn draw_headway(scn: &Scenario, mean: f64, rng: &mut ChaCha8Rng) -> f64 {
    let (kind, cv) = (scn.headways, scn.cv);
    match kind {
        Headways::Cowan => {
            let Bunching { min_headway_s: delta, free_share } = scn.bunching;
            if mean <= delta {
                return mean;
            }
            if rng.random::<f64>() < free_share {
                let e: f64 = Exp1.sample(rng);
                delta + (mean - delta) / free_share * e
            } else {
                delta
            }
        }
        Headways::Uniform => mean,
        Headways::Poisson => {
            let e: f64 = Exp1.sample(rng);
            mean * e
        }
        Headways::Normal => loop {
            let z: f64 = StandardNormal.sample(rng);
            let h = mean * (1.0 + cv * z);
            if h > 0.0 {
                break h;
            }
        },
    }
}

/// Generate a whole day of arrivals.
pub fn generate_day(scn: &Scenario, seed: u64) -> DayArrivals {
    let approaches = (scn.approaches.iter().enumerate())
        .map(|(i, a)| {
            let mut vehicles = Vec::new();
            generate_approach(scn, a, i, &mut streams::approach(seed, i), &mut vehicles);
            vehicles
        })
        .collect();
    DayArrivals { approaches, pedestrians: generate_pedestrians(scn, seed) }
}

/// Every crosswalk's pedestrians over the day (`crosswalk_pedestrians`), each pushing its walk
/// button on arrival, merged in time order.
fn generate_pedestrians(scn: &Scenario, seed: u64) -> Vec<u32> {
    let mut pushes: Vec<u32> = (scn.crosswalks.iter().enumerate())
        .flat_map(|(k, c)| {
            crosswalk_pedestrians(scn, seed, k).into_iter().map(|t| pack_pedestrian(t, c.phase() as u32))
        })
        .collect();
    pushes.sort_by_key(|&p| pedestrian_time(p));
    pushes
}

/// The arrival seconds of crosswalk `k`'s pedestrians over the day: Poisson at its
/// `pedestrians_per_h`, from its own seeded stream.
pub fn crosswalk_pedestrians(scn: &Scenario, seed: u64, k: usize) -> Vec<u32> {
    let c = &scn.crosswalks[k];
    if c.pedestrians_per_h <= 0.0 {
        return Vec::new();
    }
    let end = (scn.periods as u32 * scn.period_s) as f64;
    let rng = &mut streams::pedestrians(seed, k);
    let mean = 3600.0 / c.pedestrians_per_h;
    let mut gap = || {
        let e: f64 = Exp1.sample(rng);
        mean * e
    };
    let mut times = Vec::new();
    let mut t = gap();
    while t < end {
        times.push(t as u32);
        t += gap();
    }
    times
}

/// Append approach `i`'s vehicles over all of `a`'s periods to `vehicles` (times in seconds from
/// the first period's start). The headway in force is the one of the period the previous
/// vehicle arrived in; a period with no expected arrivals is skipped. Headway kind, CV and
/// period length come from `scn`.
pub fn generate_approach(
    scn: &Scenario,
    a: &Approach,
    i: usize,
    rng: &mut ChaCha8Rng,
    vehicles: &mut Vec<u32>,
) {
    let period = scn.period_s as f64;
    let end = a.arrivals.len() as f64 * period;
    // Start the stream at a random (uniform: half) fraction of the first headway.
    let mut t = 0.0;
    let mut first = true;
    // The lane groups' shares of the throughs change only with the period: worked out once
    // per period, not per vehicle.
    let mut shares_of: Option<(usize, [f64; 3])> = None;
    while t < end {
        let k = (t / period) as usize;
        if a.arrivals[k] <= 0.0 {
            t = (k + 1) as f64 * period;
            first = true;
            continue;
        }
        let h = draw_headway(scn, period / a.arrivals[k], rng);
        if first {
            let frac = match scn.headways {
                Headways::Uniform => 0.5,
                _ => rng.random::<f64>(),
            };
            t += frac * h;
            first = false;
            // The fraction may land in a later, empty period: re-check.
            if t >= end || a.arrivals[(t / period) as usize] <= 0.0 {
                continue;
            }
        }
        let k = (t / period) as usize;
        let movement = choose_movement(a.left[k], a.right[k], rng.random());
        let shares = match shares_of {
            Some((at, shares)) if at == k => shares,
            _ => {
                let shares =
                    scn.intersection.legs[i].lanes.through_groups(a.left[k], a.through[k], a.right[k]);
                shares_of.insert((k, shares)).1
            }
        };
        let lane = choose_lane(movement, &shares, rng.random());
        vehicles.push(pack_vehicle(t as u32, i, lane, movement));
        t += h;
    }
}

impl DayArrivals {
    /// Index of approach `i`'s first vehicle at or after second `t`.
    pub fn first_at_or_after(&self, i: usize, t: u32) -> usize {
        self.approaches[i].partition_point(|&v| vehicle_time(v) < t)
    }

    /// Approach `i`'s vehicles in the `len` seconds from `t0`, times made relative to `t0`.
    pub fn window(&self, i: usize, t0: u32, len: u32) -> Vec<u32> {
        let vehicles =
            &self.approaches[i][self.first_at_or_after(i, t0)..self.first_at_or_after(i, t0 + len)];
        vehicles.iter().map(|&v| retimed(v, vehicle_time(v) - t0)).collect()
    }

    /// Every approach's `window`: the vehicles of an arrival table for a job from `t0`.
    pub fn windows(&self, t0: u32, len: u32) -> Vec<Vec<u32>> {
        (0..self.approaches.len()).map(|i| self.window(i, t0, len)).collect()
    }

    /// The pedestrians of the `len` seconds from `t0`, times made relative to `t0`.
    pub fn pedestrian_window(&self, t0: u32, len: u32) -> Vec<u32> {
        let at = |t: u32| self.pedestrians.partition_point(|&p| pedestrian_time(p) < t);
        let pushes = &self.pedestrians[at(t0)..at(t0 + len)];
        pushes.iter().map(|&p| pack_pedestrian(pedestrian_time(p) - t0, pedestrian_phase(p))).collect()
    }

    /// Under the fixed lane assignment: the movements of the `queued` vehicles still waiting in
    /// approach `i`'s lane L at second `t0` (the last ones to join it before `t0`, which are
    /// not among the `waiting` of its entry queue), in order.
    pub fn lane_l_queue(&self, i: usize, t0: u32, queued: u32, waiting: u32) -> Vec<u32> {
        let before = &self.approaches[i][..self.first_at_or_after(i, t0) - waiting as usize];
        let mut queue: Vec<u32> = (before.iter().rev())
            .filter(|&&v| vehicle_lane(v) == LANE_L)
            .take(queued as usize)
            .map(|&v| vehicle_movement(v))
            .collect();
        queue.reverse();
        queue
    }

    /// The `waiting` vehicles of approach `i`'s entry queue at second `t0`: its last arrivals
    /// before `t0` (the queue is first in, first out), head first.
    pub fn entry_queue(&self, i: usize, t0: u32, waiting: u32) -> Vec<u32> {
        let end = self.first_at_or_after(i, t0);
        self.approaches[i][end - waiting as usize..end].to_vec()
    }

    /// Vehicles that arrive on approach `i` in seconds [from, to).
    pub fn count(&self, i: usize, from: u32, to: u32) -> usize {
        self.first_at_or_after(i, to) - self.first_at_or_after(i, from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Cowan's M3 before rounding to the plant's seconds: the bunched share is 1 - φ, the free
    /// headways less Δ pass a Kolmogorov-Smirnov test (1 % level) against the exponential of
    /// mean (m - Δ)/φ, and the mean headway is m.
    #[test]
    fn cowan_headways_are_bunched_and_free_as_parameterised() {
        let mut scn = Scenario::builtin();
        scn.headways = Headways::Cowan;
        for (delta, phi, mean) in [(1.0, 0.6, 6.0), (2.0, 0.3, 2.5), (0.5, 1.0, 10.0)] {
            scn.bunching = Bunching { min_headway_s: delta, free_share: phi };
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let n = 20_000;
            let h: Vec<f64> = (0..n).map(|_| draw_headway(&scn, mean, &mut rng)).collect();
            let mut free: Vec<f64> = h.iter().filter(|&&x| x > delta).map(|x| x - delta).collect();
            let bunched = (n - free.len()) as f64 / n as f64;
            let sd = (phi * (1.0 - phi) / n as f64).sqrt();
            assert!(
                (bunched - (1.0 - phi)).abs() <= 4.0 * sd + 1e-12,
                "Δ {delta} φ {phi}: bunched {bunched}"
            );
            free.sort_by(f64::total_cmp);
            let scale = (mean - delta) / phi;
            let m = free.len() as f64;
            let d = (free.iter().enumerate())
                .map(|(k, &x)| {
                    let f = 1.0 - (-x / scale).exp();
                    (f - k as f64 / m).abs().max(((k + 1) as f64 / m - f).abs())
                })
                .fold(0.0, f64::max);
            assert!(d < 1.63 / m.sqrt(), "Δ {delta} φ {phi}: KS D = {d}");
            let observed = h.iter().sum::<f64>() / n as f64;
            assert!((observed - mean).abs() < 0.03 * mean, "mean headway {observed}");
        }
    }

    #[test]
    fn uniform_arrivals_are_evenly_spaced_and_counted() {
        let mut scn = Scenario::builtin();
        scn.headways = Headways::Uniform;
        let day = generate_day(&scn, 1);
        for (i, a) in scn.approaches.iter().enumerate() {
            let n = day.count(i, 0, scn.period_s) as f64;
            assert!((n - a.arrivals[0]).abs() <= 1.0, "approach {i}: {n} vs {}", a.arrivals[0]);
        }
    }
}
