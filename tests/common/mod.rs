//! Shared test helpers: random batches and a per-second trace of one job.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sifrc::engine::batch::{initial_state, Batch};
use sifrc::engine::layout::*;
use sifrc::engine::plant::{run_job, signal_stage, Stage};

/// Random vehicles of approach `i` at rate `per_s` a second until `horizon`, up to two in one
/// second (to exercise bunching): lefts with share `left_share`, rights a fifth of the rest;
/// fixed lanes: lefts L, rights R, throughs anywhere.
pub fn random_approach(
    rng: &mut ChaCha8Rng,
    i: usize,
    per_s: f64,
    horizon: u32,
    left_share: f64,
) -> Vec<u32> {
    let mut v = Vec::new();
    for t in 0..horizon {
        for _ in 0..2 {
            if rng.random::<f64>() < per_s / 2.0 {
                let m = if rng.random::<f64>() < left_share {
                    LEFT
                } else if rng.random::<f64>() < 0.2 {
                    RIGHT
                } else {
                    THROUGH
                };
                let lane = match m {
                    LEFT => LANE_L,
                    RIGHT => LANE_R,
                    _ => rng.random_range(0..LANES_PER_APPROACH),
                };
                v.push(pack_vehicle(t, i, lane, m));
            }
        }
    }
    v
}

pub struct RandomCase {
    pub batch: Batch,
    /// Each table's vehicles per approach, as given to the batch.
    pub tables: Vec<Vec<Vec<u32>>>,
}

/// Random plant parameters: either lane choice, with or without a look-ahead gap, and
/// random actuated and max-pressure timings.
pub fn random_params(rng: &mut ChaCha8Rng) -> PlantParams {
    let min_green = rng.random_range(1..=12);
    PlantParams {
        min_green,
        passage: rng.random_range(1..=5),
        max_green_a: rng.random_range(min_green..=60),
        max_green_b: rng.random_range(min_green..=60),
        pressure_slot: rng.random_range(1..=15),
        pressure_min_green: rng.random_range(1..=20),
        yellow: rng.random_range(2..=5),
        saturation_headway: rng.random_range(1..=3),
        left_gap: rng.random_range(0..=4),
        sneakers: rng.random_range(0..=3),
        vehicle_spacing: rng.random_range(5..=8),
        detector_distance: rng.random_range(50..=150),
        lane_choice: rng.random_range(LANE_CHOICE_FIXED..=LANE_CHOICE_SHORTEST),
        critical_gap: if rng.random::<bool>() { 0 } else { rng.random_range(1..=7) },
        follow_up: rng.random_range(1..=4),
        ..PlantParams::default()
    }
}

/// A random batch: random plant parameters, tables (some oversaturated, some with long
/// left-turn blockages), start states (queues carried in), plans and horizons.
pub fn random_batch(seed: u64, tables: usize, jobs_per_table: usize, max_horizon: u32) -> RandomCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let params = random_params(&mut rng);
    let yellow = params.yellow;
    let mut batch = Batch::new(params);
    let mut all = Vec::new();
    for _ in 0..tables {
        let horizon = rng.random_range(1..=max_horizon);
        let oversaturated = rng.random::<f64>() < 0.3;
        let left_share = if rng.random::<f64>() < 0.3 { 0.9 } else { rng.random_range(0.0..0.4) };
        let mut state = random_queues(&mut rng, params.lane_choice, left_share);
        let vehicles: Vec<Vec<u32>> = (0..APPROACHES)
            .map(|i| {
                let rate =
                    if oversaturated { rng.random_range(0.6..2.0) } else { rng.random_range(0.0..0.6) };
                random_approach(&mut rng, i, rate, horizon, left_share)
            })
            .collect();
        let table = batch.add_queued_table(&state.1, &vehicles);
        let cycle = rng.random_range(2 * yellow + 10..=150);
        let s = &mut state.0;
        s.cycle = cycle;
        s.cycle_pos = rng.random_range(0..cycle);
        s.green_a = rng.random_range(5..=cycle - 2 * yellow - 5);
        for wait in &mut s.wait {
            *wait = rng.random_range(0..=params.saturation_headway.max(params.follow_up));
        }
        for i in 0..APPROACHES {
            s.cross_age[i] = rng.random_range(0..=AGE_CAP);
            s.sneaked[i] = rng.random_range(0..=params.sneakers);
            s.cycle_max[i] = rng.random_range(0..60);
        }
        // Where an actuated or max-pressure signal may stand at the job start.
        s.interval = rng.random_range(GREEN_A..=YELLOW_B);
        s.interval_pos =
            if s.interval % 2 == 1 { rng.random_range(0..yellow) } else { rng.random_range(0..70) };
        s.gap = rng.random_range(0..8);
        for _ in 0..jobs_per_table {
            let next_cycle =
                if rng.random::<bool>() { cycle } else { rng.random_range(2 * yellow + 10..=150) };
            batch.jobs.push(Job {
                table,
                horizon,
                next_cycle,
                next_green_a: rng.random_range(5..=next_cycle - 2 * yellow - 5),
                mode: rng.random_range(MODE_PLAN..=MODE_MAX_PRESSURE),
                state: state.0,
            });
        }
        all.push(vehicles);
    }
    RandomCase { batch, tables: all }
}

/// Random queues carried into a job, as the plant leaves them: under the shortest-queue choice
/// lane L holds throughs ahead of its lefts; under the fixed assignment any mix, listed.
fn random_queues(rng: &mut ChaCha8Rng, lane_choice: u32, left_share: f64) -> (PlantState, Vec<Vec<u32>>) {
    let mut s = initial_state(60);
    let mut lane_l = vec![Vec::new(); APPROACHES];
    for l in 0..LANES {
        if rng.random::<f64>() < 0.5 {
            s.queue[l] = rng.random_range(0..40);
        }
    }
    for i in 0..APPROACHES {
        let q = s.queue[lane_index(i, LANE_L)];
        if lane_choice == LANE_CHOICE_FIXED {
            lane_l[i] =
                (0..q).map(|_| if rng.random::<f64>() < left_share { LEFT } else { THROUGH }).collect();
            s.lefts[i] = lane_l[i].iter().filter(|&&m| m == LEFT).count() as u32;
        } else {
            s.lefts[i] = rng.random_range(0..=q);
        }
    }
    (s, lane_l)
}

/// What happened in one second of a job.
pub struct Second {
    pub stage: Stage,
    /// Vehicles that joined and left each lane in this second.
    pub joined: [u32; LANES],
    pub departed: [u32; LANES],
    /// Left-turners that left each approach in this second.
    pub lefts_departed: [u32; APPROACHES],
    /// Queues after departures.
    pub queue: [u32; LANES],
    /// The plant state after the second.
    pub end: PlantState,
}

/// The lane rule as the model states it (docs/model.md), independently of the plant's code:
/// the fixed lane, or lefts L, rights R, throughs the shortest of M, R, L (L only with no left
/// waiting in it), ties in that order.
pub fn rule_lane(params: &PlantParams, queue: &[u32; LANES], lefts: &[u32; APPROACHES], v: u32) -> usize {
    let i = vehicle_approach(v);
    if params.lane_choice == LANE_CHOICE_FIXED {
        return vehicle_lane(v);
    }
    match vehicle_movement(v) {
        LEFT => LANE_L,
        RIGHT => LANE_R,
        _ => {
            let q = |lane| queue[lane_index(i, lane)];
            let mut candidates = vec![LANE_M, LANE_R];
            if lefts[i] == 0 {
                candidates.push(LANE_L);
            }
            // min_by_key keeps the first of equals: the order M, R, L.
            candidates.into_iter().min_by_key(|&lane| q(lane)).unwrap()
        }
    }
}

/// Per-second history of `job`, obtained by re-running it with horizons 1..=H (the plant has
/// no per-second output, so this only uses its public interface). Each second's joins follow
/// `rule_lane` on the state before it, so departures that the rule cannot explain show up as
/// an arithmetic failure here.
pub fn trace(batch: &Batch, vehicles: &[Vec<u32>], job: &Job) -> Vec<Second> {
    let p = &batch.params;
    let mut arrivals: Vec<u32> = vehicles.iter().flatten().copied().collect();
    arrivals.sort_by_key(|&v| vehicle_time(v));
    let mut out = Vec::new();
    let mut state = job.state;
    for h in 1..=job.horizon {
        let stage = signal_stage(&state, p.yellow, job.mode);
        let r = run_job(p, &batch.tables, &batch.entries, &Job { horizon: h, ..*job });
        let (mut queue, mut lefts) = (state.queue, state.lefts);
        let mut joined = [0; LANES];
        for &v in arrivals.iter().filter(|&&v| vehicle_time(v) == h - 1) {
            let i = vehicle_approach(v);
            let l = lane_index(i, rule_lane(p, &queue, &lefts, v));
            queue[l] += 1;
            joined[l] += 1;
            lefts[i] += (vehicle_movement(v) == LEFT) as u32;
        }
        let departed: [u32; LANES] = std::array::from_fn(|l| {
            queue[l]
                .checked_sub(r.end.queue[l])
                .unwrap_or_else(|| panic!("second {}: lane {l} grew beyond its joins", h - 1))
        });
        let lefts_departed = std::array::from_fn(|i| lefts[i] - r.end.lefts[i]);
        out.push(Second { stage, joined, departed, lefts_departed, queue: r.end.queue, end: r.end });
        state = r.end;
    }
    out
}

/// A batch with one table built from `(approach, lane, time, movement)` vehicles (the lane is
/// the fixed one) and one job from the empty intersection.
pub fn one_job(
    params: PlantParams,
    vehicles: &[(usize, usize, u32, u32)],
    cycle: u32,
    green_a: u32,
    horizon: u32,
) -> (Batch, Vec<Vec<u32>>, Job) {
    let mut per_approach = vec![Vec::new(); APPROACHES];
    for &(i, lane, t, m) in vehicles {
        per_approach[i].push(pack_vehicle(t, i, lane, m));
    }
    for v in &mut per_approach {
        v.sort_by_key(|&v| vehicle_time(v)); // stable: same-second vehicles keep their order
    }
    let mut batch = Batch::new(params);
    let table = batch.add_table(&per_approach);
    let mut state = initial_state(cycle);
    state.green_a = green_a;
    let job = Job { table, horizon, next_cycle: cycle, next_green_a: green_a, mode: MODE_PLAN, state };
    batch.jobs.push(job);
    (batch, per_approach, job)
}

/// An output (a folder's files, or one file) with the wall-clock compute times left out:
/// `compute_s` fields of JSON and columns of CSV. Everything else is kept byte for byte.
pub fn outputs_without_compute_times(path: &std::path::Path) -> std::collections::BTreeMap<String, String> {
    let strip = |name: &str, text: String| -> String {
        if name.ends_with(".json") {
            let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
            fn blank(v: &mut serde_json::Value) {
                match v {
                    serde_json::Value::Object(m) => {
                        m.remove("compute_s");
                        m.values_mut().for_each(blank);
                    }
                    serde_json::Value::Array(a) => a.iter_mut().for_each(blank),
                    _ => {}
                }
            }
            blank(&mut v);
            v.to_string()
        } else if name.ends_with(".csv") && text.contains("compute_s") {
            let mut rows = text.lines().map(|l| l.split(',').collect::<Vec<_>>());
            let header = rows.next().unwrap();
            let k = header.iter().position(|h| *h == "compute_s").unwrap();
            std::iter::once(header)
                .chain(rows)
                .map(|r| [&r[..k], &r[k + 1..]].concat().join(","))
                .collect::<Vec<_>>()
                .join("\n")
        } else {
            text
        }
    };
    if path.is_file() {
        return std::collections::BTreeMap::from([(String::new(), std::fs::read_to_string(path).unwrap())]);
    }
    std::fs::read_dir(path)
        .unwrap()
        .map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            let text = std::fs::read_to_string(path.join(&name)).unwrap();
            (name.clone(), strip(&name, text))
        })
        .collect()
}

/// `outputs_without_compute_times` of two outputs are equal; else the first file and line
/// where they differ.
pub fn assert_same_outputs(got: &std::path::Path, expected: &std::path::Path) {
    let (a, b) = (outputs_without_compute_times(got), outputs_without_compute_times(expected));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{got:?} against {expected:?}");
    for (name, text) in &a {
        if let Some((k, (x, y))) = text.lines().zip(b[name].lines()).enumerate().find(|(_, (x, y))| x != y) {
            panic!("{name} line {}: {got:?} has\n{x}\n{expected:?} has\n{y}", k + 1);
        }
        assert_eq!(text.lines().count(), b[name].lines().count(), "{name}: lines");
    }
}

/// A scenario of three periods (the checkpoint corpus's small one).
pub const SMALL_SCENARIO: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/bad/checkpoints/small.toml");

/// A new folder with the small scenario in it as `small.toml`.
pub fn small_scenario_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(SMALL_SCENARIO, dir.path().join("small.toml")).unwrap();
    dir
}
