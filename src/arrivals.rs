//! Seeded arrival generation. Each approach draws a stream of vehicles (headway, movement,
//! lane) from its own ChaCha stream, so a day is reproducible from the scenario and the seed
//! and every method sees the same arrivals (common random numbers).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp1, StandardNormal};

use crate::layout::*;
use crate::scenario::{Approach, Headways, Scenario};
use crate::signal::through_lane_shares;
use crate::streams;

/// A day's arrivals per lane, as packed entries with times in seconds from the day's start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DayArrivals {
    pub lanes: Vec<Vec<u32>>,
}

/// Which lane a vehicle of `movement` takes; `u` is uniform in [0, 1).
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

/// A headway in seconds with mean `mean`. Normal headways are redrawn until positive.
fn draw_headway(kind: Headways, mean: f64, cv: f64, rng: &mut ChaCha8Rng) -> f64 {
    match kind {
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
    let mut lanes = vec![Vec::new(); LANES];
    for (i, a) in scn.approaches.iter().enumerate() {
        generate_approach(scn, a, i, &mut streams::approach(seed, i), &mut lanes);
    }
    DayArrivals { lanes }
}

/// Append approach `i`'s vehicles over all of `a`'s periods to `lanes` (times in seconds from
/// the first period's start). The headway in force is the one of the period the previous
/// vehicle arrived in; a period with no expected arrivals is skipped. Headway kind, CV and
/// period length come from `scn`.
pub fn generate_approach(
    scn: &Scenario,
    a: &Approach,
    i: usize,
    rng: &mut ChaCha8Rng,
    lanes: &mut [Vec<u32>],
) {
    let period = scn.period_s as f64;
    let end = a.arrivals.len() as f64 * period;
    // Start the stream at a random (uniform: half) fraction of the first headway.
    let mut t = 0.0;
    let mut first = true;
    while t < end {
        let k = (t / period) as usize;
        if a.arrivals[k] <= 0.0 {
            t = (k + 1) as f64 * period;
            first = true;
            continue;
        }
        let h = draw_headway(scn.headways, period / a.arrivals[k], scn.cv, rng);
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
        let shares = through_lane_shares(a.left[k], a.through[k], a.right[k]);
        let lane = choose_lane(movement, &shares, rng.random());
        lanes[lane_index(i, lane)].push(pack_arrival(t as u32, movement));
        t += h;
    }
}

impl DayArrivals {
    /// Index of the first entry of each lane at or after second `t`.
    pub fn first_at_or_after(&self, lane: usize, t: u32) -> usize {
        self.lanes[lane].partition_point(|&e| arrival_time(e) < t)
    }

    /// Lane `l`'s entries for a window of `len` seconds from `t0`, preceded by the `queued`
    /// vehicles that arrived before it and still wait (their times clamp to 0), with times made
    /// relative to `t0`: the lane of an arrival table for a job that starts at `t0`.
    pub fn window(&self, l: usize, t0: u32, len: u32, queued: u32) -> Vec<u32> {
        let from = self.first_at_or_after(l, t0) - queued as usize;
        let to = self.first_at_or_after(l, t0 + len);
        self.lanes[l][from..to]
            .iter()
            .map(|&e| pack_arrival(arrival_time(e).saturating_sub(t0), arrival_movement(e)))
            .collect()
    }

    /// Vehicles that arrive on approach `i` in seconds [from, to).
    pub fn count(&self, i: usize, from: u32, to: u32) -> usize {
        (0..LANES_PER_APPROACH)
            .map(|l| {
                let lane = lane_index(i, l);
                self.first_at_or_after(lane, to) - self.first_at_or_after(lane, from)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
