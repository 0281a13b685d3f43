//! Shared test helpers: random batches and a per-second trace of one job.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sifrc::engine::{initial_state, Batch};
use sifrc::layout::*;
use sifrc::plant::{run_job, signal_stage, Stage};

/// Random lane contents: `carried` time-0 vehicles, then arrivals at rate `per_s` per second
/// until `horizon`. Lane L mixes lefts and throughs, lane R rights and throughs.
pub fn random_lane(
    rng: &mut ChaCha8Rng,
    lane: usize,
    carried: u32,
    per_s: f64,
    horizon: u32,
    left_share: f64,
) -> Vec<u32> {
    let movement = |rng: &mut ChaCha8Rng| match lane {
        LANE_L if rng.random::<f64>() < left_share => LEFT,
        LANE_R if rng.random::<f64>() < 0.5 => RIGHT,
        _ => THROUGH,
    };
    let mut v: Vec<u32> = (0..carried).map(|_| pack_arrival(0, movement(rng))).collect();
    for t in 0..horizon {
        // Up to two arrivals in one second, to exercise bunching.
        for _ in 0..2 {
            if rng.random::<f64>() < per_s / 2.0 {
                v.push(pack_arrival(t, movement(rng)));
            }
        }
    }
    v
}

pub struct RandomCase {
    pub batch: Batch,
    /// Each table's lanes, as given to the batch.
    pub lanes: Vec<Vec<Vec<u32>>>,
}

/// A random batch: random plant parameters, tables (some oversaturated, some with long
/// left-turn blockages), start states, plans and horizons.
pub fn random_batch(seed: u64, tables: usize, jobs_per_table: usize, max_horizon: u32) -> RandomCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let yellow = rng.random_range(2..=5);
    let params = PlantParams {
        yellow,
        saturation_headway: rng.random_range(1..=3),
        left_gap: rng.random_range(0..=4),
        sneakers: rng.random_range(0..=3),
        vehicle_spacing: rng.random_range(5..=8),
        detector_distance: rng.random_range(50..=150),
        ..PlantParams::default()
    };
    let mut batch = Batch::new(params);
    let mut all_lanes = Vec::new();
    for _ in 0..tables {
        let horizon = rng.random_range(1..=max_horizon);
        let oversaturated = rng.random::<f64>() < 0.3;
        let left_share = if rng.random::<f64>() < 0.3 { 0.9 } else { rng.random_range(0.0..0.4) };
        let carried: Vec<u32> =
            (0..LANES).map(|_| if rng.random::<f64>() < 0.5 { rng.random_range(0..40) } else { 0 }).collect();
        let lanes: Vec<Vec<u32>> = (0..LANES)
            .map(|l| {
                let rate =
                    if oversaturated { rng.random_range(0.2..0.7) } else { rng.random_range(0.0..0.2) };
                random_lane(&mut rng, l % LANES_PER_APPROACH, carried[l], rate, horizon, left_share)
            })
            .collect();
        let table = batch.add_table(|l| &lanes[l]);
        let cycle = rng.random_range(2 * yellow + 10..=150);
        let mut state = initial_state(cycle);
        state.cycle_pos = rng.random_range(0..cycle);
        state.green_a = rng.random_range(5..=cycle - 2 * yellow - 5);
        state.queue.copy_from_slice(&carried);
        for wait in &mut state.wait {
            *wait = rng.random_range(0..=params.saturation_headway);
        }
        for i in 0..APPROACHES {
            state.cross_age[i] = rng.random_range(0..=AGE_CAP);
            state.sneaked[i] = rng.random_range(0..=params.sneakers);
        }
        for _ in 0..jobs_per_table {
            let next_cycle =
                if rng.random::<bool>() { cycle } else { rng.random_range(2 * yellow + 10..=150) };
            batch.jobs.push(Job {
                table,
                horizon,
                next_cycle,
                next_green_a: rng.random_range(5..=next_cycle - 2 * yellow - 5),
                state,
            });
        }
        all_lanes.push(lanes);
    }
    RandomCase { batch, lanes: all_lanes }
}

/// What happened in one second of a job.
pub struct Second {
    pub stage: Stage,
    /// Vehicles that left each lane in this second, and the first of them (its index).
    pub departed: [u32; LANES],
    pub first_index: [u32; LANES],
    /// Queues after departures.
    pub queue: [u32; LANES],
    /// Vehicles present in each lane so far (carried + arrived) after admissions.
    pub admitted: [u32; LANES],
}

/// Per-second history of `job`, obtained by re-running it with horizons 1..=H (the plant has
/// no per-second output, so this only uses its public interface).
pub fn trace(batch: &Batch, lanes: &[Vec<u32>], job: &Job) -> Vec<Second> {
    let mut out = Vec::new();
    let mut state = job.state;
    let mut prev_departed = [0u32; LANES];
    for h in 1..=job.horizon {
        let stage = signal_stage(&state, batch.params.yellow);
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &Job { horizon: h, ..*job });
        let mut second = Second {
            stage,
            departed: [0; LANES],
            first_index: prev_departed,
            queue: r.end.queue,
            admitted: [0; LANES],
        };
        for l in 0..LANES {
            let admitted = lanes[l].iter().filter(|&&e| arrival_time(e) < h).count() as u32;
            let departed = admitted - r.end.queue[l];
            second.departed[l] = departed - prev_departed[l];
            second.admitted[l] = admitted;
            prev_departed[l] = departed;
        }
        out.push(second);
        state = r.end;
    }
    out
}
