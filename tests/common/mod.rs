//! Shared test helpers: random batches and a per-second trace of one job.
#![allow(dead_code)]

pub mod tools;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sifrc::engine::batch::{initial_state, Batch, Carried};
use sifrc::engine::layout::*;
use sifrc::engine::plant::{
    field_stage, lane_l_ordered, lefts_overflow, run_job, side_phases, signal_stage, Stage,
};
use sifrc::model::intersection::lanes::LaneGroups;
use sifrc::model::intersection::plant_lanes::{bay_entrance, group_headway, per_group, scaled, Storage};
use sifrc::model::intersection::Intersection;
use sifrc::model::scenario::limits::*;
use sifrc::model::scenario::Detectors;
use sifrc::model::signal::two_phase;
use std::collections::BTreeSet;
use std::ops::RangeInclusive;

/// Random vehicles of approach `i` at rate `per_s` a second until `horizon`, up to two in one
/// second (to exercise bunching): lefts with share `left_share`, rights a fifth of the rest,
/// each where the approach has lanes for it; fixed lanes: lefts L, rights R, throughs any
/// group that carries them.
pub fn random_approach(
    rng: &mut ChaCha8Rng,
    p: &PlantParams,
    i: usize,
    per_s: f64,
    horizon: u32,
    left_share: f64,
) -> Vec<u32> {
    let b = lane_index(i, 0);
    let through_groups: Vec<usize> =
        (0..LANES_PER_APPROACH).filter(|&g| p.carries[b + g] & movement_bit(THROUGH) != 0).collect();
    let mut v = Vec::new();
    for t in 0..horizon {
        for _ in 0..2 {
            if rng.random::<f64>() < per_s / 2.0 {
                let mut m = if rng.random::<f64>() < left_share {
                    LEFT
                } else if rng.random::<f64>() < 0.2 {
                    RIGHT
                } else {
                    THROUGH
                };
                let carried =
                    |m: u32| (0..LANES_PER_APPROACH).any(|g| p.carries[b + g] & movement_bit(m) != 0);
                if !carried(m) {
                    m = [THROUGH, LEFT, RIGHT].into_iter().find(|&m| carried(m)).unwrap();
                }
                let lane = match m {
                    LEFT => LANE_L,
                    RIGHT => LANE_R,
                    _ => through_groups[rng.random_range(0..through_groups.len())],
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
    /// The scenario's minimum green (`signal.min_green_s`) that the plans respect.
    pub min_green: u32,
}

/// A value of `range`, a quarter of the time each: its lower bound, its upper bound, anywhere
/// in it, or anywhere in `usual` (clipped to it: where most scenarios are).
pub fn draw(rng: &mut ChaCha8Rng, range: RangeInclusive<u32>, usual: RangeInclusive<u32>) -> u32 {
    let (lo, hi) = (*range.start(), *range.end());
    match rng.random_range(0..4) {
        0 => lo,
        1 => hi,
        2 => rng.random_range(range),
        _ => rng.random_range((*usual.start()).clamp(lo, hi)..=(*usual.end()).clamp(lo, hi)),
    }
}

/// The saturation headways a scenario accepts, in ticks.
pub fn headway_ticks() -> RangeInclusive<u32> {
    let ticks = |s: f64| (s * TICKS_PER_S as f64).round() as u32;
    ticks(*SATURATION_HEADWAY_S.start())..=ticks(*SATURATION_HEADWAY_S.end())
}

/// The longest change interval a scenario accepts: the longest yellow and all-red.
pub const MAX_CLEARANCE_S: u32 = *YELLOW_S.end() + *ALL_RED_S.end();

/// Plant parameters with nothing set but the paper's intersection: its signal (2 + 6 | 4 + 8,
/// permitted lefts) and its three shared lanes on every approach, unbounded.
pub fn paper_intersection() -> PlantParams {
    let x = Intersection::paper();
    let signal = x.plant_signal();
    let lanes = x.plant_lanes(Storage { approach_m: None, spacing_m: 7 });
    let detectors = x.detector_phases();
    PlantParams {
        sequence: signal.sequence,
        through_phases: signal.through_phases,
        left_protected: signal.left_protected,
        left_permitted: signal.left_permitted,
        detector_phase: detectors.phases,
        entry_phase: detectors.entries,
        dual_entry: signal.walk_phases,
        walk_phases: signal.walk_phases,
        simultaneous_gap_out: 1,
        lanes: lanes.lanes,
        carries: lanes.carries,
        storage: lanes.storage,
        beside: lanes.beside,
        entrance: lanes.entrance,
        ..PlantParams::default()
    }
}

/// The paper's intersection with the plant's usual fixed settings, for the oracle tests: 4-s
/// change intervals, 2-s headways, 7-m spacing, a 150-m detector distance, whole-queue
/// detection, two sneakers, fixed lanes.
pub fn fixed_lane_plant() -> PlantParams {
    PlantParams {
        clearance: [4, 4],
        stop_bar_zone: [UNBOUNDED; LANES],
        advance_at: [UNBOUNDED; LANES],
        advance_len: [1; LANES],
        saturation_headway: [2 * TICKS_PER_S; LANES],
        sneakers: [2; APPROACHES],
        vehicle_spacing: 7,
        detector_distance: 150,
        lane_choice: LANE_CHOICE_FIXED,
        ..paper_intersection()
    }
}

/// A random ring-barrier signal, half the time the paper's: each ring's side 0 to 2
/// phases (at least one on each side), each approach's through on a phase or on none (an
/// absent leg), its lefts permitted with it, protected on another phase, or both.
fn random_signal(rng: &mut ChaCha8Rng, p: &mut PlantParams) {
    let paper = paper_intersection();
    if rng.random::<bool>() {
        (p.sequence, p.through_phases, p.left_protected, p.left_permitted) =
            (paper.sequence, paper.through_phases, paper.left_protected, paper.left_permitted);
        return;
    }
    let mut phases: Vec<u32> = (1..=PHASES as u32).collect();
    for k in (1..phases.len()).rev() {
        phases.swap(k, rng.random_range(0..=k));
    }
    p.sequence = [NO_PHASE; SEQUENCE];
    for side in 0..SIDES {
        for ring in 0..RINGS {
            let least = (ring == 0) as usize;
            for k in 0..rng.random_range(least..=PHASES_PER_SIDE) {
                p.sequence[sequence_index(ring, side, k)] = phases.pop().unwrap();
            }
        }
    }
    let used: Vec<u32> = p.sequence.iter().copied().filter(|&q| q != NO_PHASE).collect();
    let pick = |rng: &mut ChaCha8Rng| phase_bit(used[rng.random_range(0..used.len())]);
    for i in 0..APPROACHES {
        let absent = rng.random_range(0..6) == 0;
        p.through_phases[i] = if absent { 0 } else { pick(rng) };
        let (protected, permitted) = match rng.random_range(0..3) {
            0 => (0, p.through_phases[i]),
            1 => (pick(rng), 0),
            _ => (pick(rng), p.through_phases[i]),
        };
        p.left_protected[i] = protected;
        p.left_permitted[i] = permitted;
    }
}

/// Random plant parameters, each over the whole range a scenario accepts (`limits`), bounds
/// included: either lane choice, any look-ahead gap, any lost time in its parts, any
/// actuated and max-pressure timing.
pub fn random_params(rng: &mut ChaCha8Rng) -> PlantParams {
    let min_green = [(); PHASES].map(|_| draw(rng, GREEN_S, 1..=12));
    let clearance = [(); 2].map(|_| draw(rng, 0..=MAX_CLEARANCE_S, 2..=6));
    let mut p = PlantParams {
        clearance,
        start_lost: [(); 2].map(|_| draw(rng, START_UP_LOST_S, 0..=3)),
        // The extension runs into the yellow, so at most the change interval.
        extension: clearance.map(|c| draw(rng, 0..=c, 0..=c.min(3))),
        min_green,
        walk_min_green: min_green.map(|m| draw(rng, m..=*GREEN_S.end(), m..=m + 25)),
        passage: draw(rng, PASSAGE_S, 1..=5),
        max_green: min_green.map(|m| draw(rng, m..=*GREEN_S.end(), m..=60)),
        simultaneous_gap_out: rng.random_range(0..=1),
        pressure_slot: draw(rng, PRESSURE_SLOT_S, 1..=15),
        pressure_min_green: [(); PHASES].map(|_| draw(rng, GREEN_S, 1..=20)),
        // Any lane's own, whole seconds or not (the paper's 2 s is 200 ticks).
        saturation_headway: std::array::from_fn(|_| draw(rng, headway_ticks(), 100..=300)),
        left_gap: draw(rng, LEFT_GAP_S, 0..=4),
        lefts_in_junction: rng.random_range(LEFTS_IN_JUNCTION),
        vehicle_spacing: draw(rng, VEHICLE_SPACING_M, 5..=8),
        detector_distance: draw(rng, DETECTOR_DISTANCE_M, 50..=150),
        lane_choice: rng.random_range(LANE_CHOICE_FIXED..=LANE_CHOICE_CHANGING),
        critical_gap: draw(rng, CRITICAL_GAP_S, 1..=7),
        storage: random_storage(rng),
        ..PlantParams::default()
    };
    let follow_up = draw(rng, FOLLOW_UP_S, 1..=4) * TICKS_PER_S;
    let sneakers = draw(rng, SNEAKERS, 0..=3);
    // A left-turner waits in the junction only where lane L keeps its order (as validated).
    if !lane_l_ordered(&p) {
        p.lefts_in_junction = 0;
    }
    // The shared and changing choices keep lane L's order for at most SHARED_LANE_STORAGE places.
    if lane_l_ordered(&p) {
        let short = draw(rng, 1..=SHARED_LANE_STORAGE, 2..=30);
        p.storage = p.storage.map(|c| if c == UNBOUNDED { short } else { c.min(SHARED_LANE_STORAGE) });
    }
    random_signal(rng, &mut p);
    random_lanes(rng, &mut p, follow_up, sneakers);
    random_controller(rng, &mut p);
    let d = Detectors::positions(random_detectors(rng), p.vehicle_spacing);
    PlantParams {
        stop_bar_zone: per_group(&p.lanes, d.stop_bar_zone),
        advance_at: per_group(&p.lanes, d.advance_at),
        advance_len: per_group(&p.lanes, d.advance_len),
        ..p
    }
}

/// The in-plant controllers' phases: each lane group's detectors on one of the signal's
/// phases or none, each entry queue seen by one or none, and any phases on recall, dual entry
/// or walking.
fn random_controller(rng: &mut ChaCha8Rng, p: &mut PlantParams) {
    let used: Vec<u32> = p.sequence.iter().copied().filter(|&q| q != NO_PHASE).collect();
    let phase = |rng: &mut ChaCha8Rng| {
        if rng.random_range(0..6) == 0 {
            NO_PHASE
        } else {
            used[rng.random_range(0..used.len())]
        }
    };
    p.detector_phase = std::array::from_fn(|l| if p.lanes[l] > 0 { phase(rng) } else { NO_PHASE });
    p.entry_phase = std::array::from_fn(|_| phase(rng));
    let some = |rng: &mut ChaCha8Rng, one_in: u32| {
        used.iter().filter(|_| rng.random_range(0..one_in) == 0).fold(0, |m, &q| m | phase_bit(q))
    };
    p.recall = some(rng, 6);
    p.dual_entry = some(rng, 2);
    p.walk_phases = some(rng, 2);
}

/// One approach's lane groups L, M, R, a third of the time the paper's: L none, a shared
/// left-through lane or one or two exclusive left lanes; M none to four through lanes; R as
/// L; some group for the throughs, and under the shortest choice one besides lane L (as
/// validated).
fn random_groups(rng: &mut ChaCha8Rng, lane_choice: u32) -> [(u32, u32); LANES_PER_APPROACH] {
    if rng.random_range(0..3) == 0 {
        return LaneGroups::PAPER.plant_groups().unwrap();
    }
    let mut side = |turn: u32| match rng.random_range(0..4) {
        0 => (0, 0),
        1 => (1, movement_bit(turn) | movement_bit(THROUGH)),
        _ => (rng.random_range(1..=2), movement_bit(turn)),
    };
    let (l, r) = (side(LEFT), side(RIGHT));
    let mut m = draw(rng, 0..=MOST_GROUP_LANES, 0..=2);
    let shared = |g: (u32, u32)| g.1 & movement_bit(THROUGH) != 0;
    if m == 0 && !shared(r) && (!shared(l) || lane_choice == LANE_CHOICE_SHORTEST) {
        m = 1;
    }
    [l, (m, if m > 0 { movement_bit(THROUGH) } else { 0 }), r]
}

/// Half the batches on the paper's lane groups (`random_groups` the others, approach by
/// approach): each group's headway, storage, follow-up and sneakers one lane's (drawn)
/// over or times its lanes, as `plant_lanes` makes them, and an exclusive group a bay half
/// the time, entered beside the through lanes (else the lane across).
fn random_lanes(rng: &mut ChaCha8Rng, p: &mut PlantParams, follow_up: u32, sneakers: u32) {
    let paper = rng.random::<bool>();
    for i in 0..APPROACHES {
        let groups =
            if paper { LaneGroups::PAPER.plant_groups().unwrap() } else { random_groups(rng, p.lane_choice) };
        for (g, &(n, carries)) in groups.iter().enumerate() {
            let l = lane_index(i, g);
            (p.lanes[l], p.carries[l], p.beside[l], p.entrance[l]) = (n, carries, g as u32, UNBOUNDED);
            p.saturation_headway[l] = group_headway(p.saturation_headway[l], n);
            p.storage[l] = scaled(p.storage[l], n);
        }
        for g in [LANE_L, LANE_R] {
            let l = lane_index(i, g);
            let exclusive = p.lanes[l] > 0 && p.carries[l] & movement_bit(THROUGH) == 0;
            if exclusive && rng.random::<bool>() {
                let bay = draw(rng, STORAGE, 1..=12);
                p.storage[l] = bay * p.lanes[l];
                (p.beside[l], p.entrance[l]) = bay_entrance(&groups, g, bay);
            }
        }
        let left_lanes = p.lanes[lane_index(i, LANE_L)];
        p.follow_up[i] = group_headway(follow_up, left_lanes);
        p.sneakers[i] = sneakers * left_lanes;
    }
}

/// A third of the batches with whole-queue detection (the paper's), a third with a stop-bar
/// zone alone, a third with an advance loop too, in metres over the accepted ranges.
fn random_detectors(rng: &mut ChaCha8Rng) -> Option<Detectors> {
    let kind = rng.random_range(0..3);
    let stop_bar_zone_m = draw(rng, STOP_BAR_ZONE_M, 5..=30);
    let advance_loop_m =
        (kind == 2).then(|| (draw(rng, ADVANCE_LOOP_M, 20..=150), draw(rng, ADVANCE_LOOP_LENGTH_M, 2..=6)));
    (kind > 0).then_some(Detectors { stop_bar_zone_m, advance_loop_m })
}

/// Half the batches with unbounded lanes (the paper's), half with every lane's storage drawn
/// over the accepted range, short lanes most often so that entry queues form.
fn random_storage(rng: &mut ChaCha8Rng) -> [u32; LANES] {
    if rng.random::<bool>() {
        return [UNBOUNDED; LANES];
    }
    let per_approach = rng.random::<bool>();
    let first = draw(rng, STORAGE, 2..=30);
    [(); LANES].map(|_| if per_approach { first } else { draw(rng, STORAGE, 2..=30) })
}

/// A random plan a scenario of these change intervals (both phases together) and minimum
/// green accepts: a cycle that holds both minimum greens and both change intervals (at that
/// bound too), and a feasible green (at its ends too).
pub fn random_plan(rng: &mut ChaCha8Rng, intergreens: u32, min_green: u32) -> (u32, u32) {
    let shortest = intergreens + 2 * min_green;
    let cycle = draw(rng, shortest..=MAX_CYCLE_S, shortest..=shortest + 140);
    let greens = min_green..=cycle - intergreens - min_green;
    (cycle, draw(rng, greens.clone(), greens))
}

/// A random plan of `params`' signal: on the paper's, `random_plan` (phase A's green on side
/// 1, phase B's on side 2); on another, each phase's green drawn and the cycle the longer
/// ring's per side.
pub fn random_ring_plan(rng: &mut ChaCha8Rng, params: &PlantParams, min_green: u32) -> (u32, [u32; PHASES]) {
    let intergreens = params.clearance[0] + params.clearance[1];
    if params.sequence == paper_intersection().sequence {
        let (cycle, green_a) = random_plan(rng, intergreens, min_green);
        return (cycle, two_phase(cycle, green_a, intergreens).green);
    }
    let mut green = [0; PHASES];
    let mut cycle = 0;
    for side in 0..SIDES {
        let mut longest = 0;
        for ring in 0..RINGS {
            let mut length = 0;
            for k in 0..PHASES_PER_SIDE {
                let phase = params.sequence[sequence_index(ring, side, k)];
                if phase != NO_PHASE {
                    let g = draw(rng, min_green..=90, min_green..=40);
                    green[phase as usize - 1] = g;
                    length += g + params.clearance[side];
                }
            }
            longest = longest.max(length);
        }
        cycle += longest;
    }
    (cycle, green)
}

/// The green of the first phase of `side` in ring 1 (else ring 2): phase A's or B's on the
/// paper's signal.
pub fn side_green(params: &PlantParams, s: &PlantState, side: usize) -> u32 {
    let first = side_phases(params, side as u32).trailing_zeros() as usize;
    s.green[first]
}

/// A random batch: random plant parameters, tables (some oversaturated, some with long
/// left-turn blockages, some approaches without demand), start states (queues carried in),
/// plans and horizons (some a whole number of cycles, most not).
pub fn random_batch(seed: u64, tables: usize, jobs_per_table: usize, max_horizon: u32) -> RandomCase {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let params = random_params(&mut rng);
    let intergreens = params.clearance[0] + params.clearance[1];
    let min_green = draw(&mut rng, 1..=(MAX_CYCLE_S - intergreens) / 2, 1..=10);
    let min_green =
        if params.sequence == paper_intersection().sequence { min_green } else { min_green.min(10) };
    let mut batch = Batch::new(params);
    let mut all = Vec::new();
    for _ in 0..tables {
        let (cycle, green) = random_ring_plan(&mut rng, &params, min_green);
        let mut horizon = draw(&mut rng, 1..=max_horizon, 1..=max_horizon);
        if rng.random::<f64>() < 0.2 && cycle <= max_horizon {
            horizon = cycle * rng.random_range(1..=max_horizon / cycle);
        }
        let oversaturated = rng.random::<f64>() < 0.3;
        let left_share = if rng.random::<f64>() < 0.3 { 0.9 } else { rng.random_range(0.0..0.4) };
        let mut state = random_queues(&mut rng, &params, left_share);
        let vehicles: Vec<Vec<u32>> = (0..APPROACHES)
            .map(|i| {
                let rate = match rng.random_range(0..5) {
                    0 => 0.0,
                    _ if oversaturated => rng.random_range(0.6..2.0),
                    _ => rng.random_range(0.0..0.6),
                };
                random_approach(&mut rng, &params, i, rate, horizon, left_share)
            })
            .collect();
        let pedestrians = random_pedestrians(&mut rng, horizon);
        let signal = random_field_signal(&mut rng, &params, horizon);
        let table = batch.add_queued_table(&state.1, &vehicles, &pedestrians, &signal);
        random_signal_state(&mut rng, &mut state.0, &params, cycle, green);
        for _ in 0..jobs_per_table {
            let (next_cycle, next_green) = if rng.random::<bool>() {
                (cycle, green)
            } else {
                random_ring_plan(&mut rng, &params, min_green)
            };
            batch.jobs.push(Job {
                table,
                horizon,
                next_cycle,
                next_green,
                mode: rng.random_range(MODE_PLAN..=MODE_FIELD),
                measures: MEASURE_ALL,
                state: state.0,
            });
        }
        all.push(vehicles);
    }
    RandomCase { batch, tables: all, min_green }
}

/// The parity batches' jobs each taking a random set of measures (`Job::measures`), drawn from
/// a stream of their own so that the rest of the batch stays as `random_batch` drew it.
pub fn vary_measures(case: &mut RandomCase, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6d65_6173);
    for job in &mut case.batch.jobs {
        job.measures = rng.random_range(0..=MEASURE_ALL);
    }
}

/// Half the tables without pedestrians, half with pushes of either phase's button at a
/// random rate (packed, in time order).
fn random_pedestrians(rng: &mut ChaCha8Rng, horizon: u32) -> Vec<u32> {
    if rng.random::<bool>() {
        return Vec::new();
    }
    let per_s = rng.random_range(0.001..0.1);
    let mut pushes = Vec::new();
    for t in 0..horizon {
        if rng.random::<f64>() < per_s {
            pushes.push(pack_pedestrian(t, rng.random_range(0..2)));
        }
    }
    pushes
}

/// A field timing's signal for `horizon` seconds (`pack_field_second`): each barrier side in
/// turn for a random stretch, some of its phases green, then in their change interval, with
/// the side's start-up lost time and extension (as `FieldTiming` makes them); a cycle ends
/// after each side 2. Phases the phasing lacks never show.
fn random_field_signal(rng: &mut ChaCha8Rng, p: &PlantParams, horizon: u32) -> Vec<u32> {
    let mut out = Vec::with_capacity(horizon as usize);
    let mut side = rng.random_range(0..SIDES as u32);
    while out.len() < horizon as usize {
        let phases = side_phases(p, side);
        let shown = phases & rng.random_range(0..=FIELD_PHASE_MASK);
        let (green, change) = (draw(rng, 1..=90, 1..=20), rng.random_range(0..=8));
        let (lost, extension) = (p.start_lost[side as usize], p.extension[side as usize]);
        let ends = side == 1;
        for t in 0..green + change {
            let flow = if t < green { t >= lost } else { t - green < extension };
            let word = match (t < green, flow) {
                (true, flow) => pack_field_second(shown, if flow { shown } else { 0 }, 0, false),
                (false, true) => pack_field_second(0, shown, 0, false),
                (false, false) => pack_field_second(0, 0, shown, false),
            };
            out.push(word);
        }
        if let Some(last) = out.last_mut().filter(|_| ends) {
            *last |= FIELD_CYCLE_ENDS;
        }
        side = 1 - side;
    }
    out.truncate(horizon as usize);
    out
}

/// Where the signal and the timers may stand at a job start: any second of the cycle in
/// progress, any interval of an actuated or max-pressure signal, headway timers, the last
/// crossing up to its cap.
fn random_signal_state(
    rng: &mut ChaCha8Rng,
    s: &mut PlantState,
    params: &PlantParams,
    cycle: u32,
    green: [u32; PHASES],
) {
    s.cycle = cycle;
    s.cycle_pos = draw(rng, 0..=cycle - 1, 0..=cycle - 1);
    s.green = green;
    for wait in &mut s.wait {
        let longest = params.saturation_headway.into_iter().chain(params.follow_up).max().unwrap_or(0);
        *wait = rng.random_range(0..=longest);
    }
    for i in 0..APPROACHES {
        s.cross_age[i] = draw(rng, 0..=AGE_CAP, 0..=60);
        s.sneaked[i] = rng.random_range(0..=params.sneakers[i]);
        s.cycle_max[i] = rng.random_range(0..60);
    }
    s.walk = rng.random_range(0..16);
    random_interval(rng, s, params);
}

/// Where an actuated or max-pressure signal may stand: either barrier side, each ring in
/// the green or (where it lasts) the change interval of any of its phases there, or at the
/// barrier; any second into it, any time since its detectors were occupied.
pub fn random_interval(rng: &mut ChaCha8Rng, s: &mut PlantState, params: &PlantParams) {
    s.side = rng.random_range(0..SIDES as u32);
    s.side_pos = draw(rng, 0..=90, 0..=30);
    let clearance = params.clearance[s.side as usize];
    for ring in 0..RINGS {
        let mut shown = vec![AT_BARRIER];
        for k in 0..PHASES_PER_SIDE {
            if params.sequence[sequence_index(ring, s.side as usize, k)] != NO_PHASE {
                shown.push(2 * k as u32);
                if clearance > 0 {
                    shown.push(2 * k as u32 + 1);
                }
            }
        }
        let at = shown[rng.random_range(0..shown.len())];
        s.ring_interval[ring] = at;
        s.ring_pos[ring] =
            if at % 2 == 1 { rng.random_range(0..clearance) } else { draw(rng, 0..=70, 0..=20) };
        s.ring_gap[ring] = draw(rng, 0..=AGE_CAP, 0..=8);
    }
}

/// The plant parameters whose accepted range the random batches must cover, bounds included.
fn parameters(p: &PlantParams) -> [(&'static str, u32, RangeInclusive<u32>); 27] {
    [
        ("change interval A", p.clearance[0], 0..=MAX_CLEARANCE_S),
        ("change interval B", p.clearance[1], 0..=MAX_CLEARANCE_S),
        ("start-up lost time A", p.start_lost[0], START_UP_LOST_S),
        ("start-up lost time B", p.start_lost[1], START_UP_LOST_S),
        ("extension A", p.extension[0], 0..=p.clearance[0]),
        ("extension B", p.extension[1], 0..=p.clearance[1]),
        ("saturation headway of lane 1L", p.saturation_headway[0], headway_ticks()),
        ("saturation headway of lane 4R", p.saturation_headway[LANES - 1], headway_ticks()),
        ("left gap", p.left_gap, LEFT_GAP_S),
        ("critical gap", p.critical_gap, CRITICAL_GAP_S),
        ("follow-up", p.follow_up[0] * p.lanes[0].max(1) / TICKS_PER_S, FOLLOW_UP_S),
        ("sneakers", p.sneakers[0] / p.lanes[0].max(1), SNEAKERS),
        ("lanes of a group", p.lanes.into_iter().max().unwrap_or(0), 1..=MOST_GROUP_LANES),
        ("lefts in junction", p.lefts_in_junction, LEFTS_IN_JUNCTION),
        ("vehicle spacing", p.vehicle_spacing, VEHICLE_SPACING_M),
        ("detector distance", p.detector_distance, DETECTOR_DISTANCE_M),
        ("actuated min green of phase 2", p.min_green[1], GREEN_S),
        ("actuated min green of phase 5", p.min_green[4], GREEN_S),
        ("actuated walk min green of phase 2", p.walk_min_green[1], p.min_green[1]..=*GREEN_S.end()),
        ("actuated walk min green of phase 8", p.walk_min_green[7], p.min_green[7]..=*GREEN_S.end()),
        ("actuated max green of phase 1", p.max_green[0], p.min_green[0]..=*GREEN_S.end()),
        ("actuated max green of phase 4", p.max_green[3], p.min_green[3]..=*GREEN_S.end()),
        ("passage", p.passage, PASSAGE_S),
        ("simultaneous gap-out", p.simultaneous_gap_out, 0..=1),
        ("pressure slot", p.pressure_slot, PRESSURE_SLOT_S),
        ("pressure min green of phase 3", p.pressure_min_green[2], GREEN_S),
        ("pressure min green of phase 6", p.pressure_min_green[5], GREEN_S),
    ]
}

/// What else the batches must reach: plans, horizons, tables, lane choices and modes.
const CASES: [&str; 52] = [
    "fixed lanes",
    "shortest-queue lanes",
    "a cycle of two minimum greens and change intervals",
    "the longest cycle",
    "phase A at its minimum green",
    "phase B at its minimum green",
    "a horizon of whole cycles",
    "a horizon of part of a cycle",
    "plan mode",
    "actuated mode",
    "max-pressure mode",
    "an approach without demand",
    "an approach with demand",
    "unbounded lanes",
    "bounded lanes",
    "lane storage at its lower bound",
    "lane storage at its upper bound",
    "an entry queue carried in",
    "whole-queue detection",
    "a stop-bar zone alone",
    "an advance loop",
    "a stop-bar zone of 1 m",
    "the longest stop-bar zone",
    "the farthest advance loop",
    "the longest advance loop",
    "pedestrians pushing the button",
    "a pedestrian waiting at the job start",
    "a walk in progress at the job start",
    "shared lane L",
    "shared lane L at its longest",
    "a lane change out of lane L",
    "changing lane L at its longest",
    "a through going past a left-turner waiting in the junction",
    "a saturation headway of a fraction of a second",
    "a left-turner beyond lane L's storage",
    "the paper's signal",
    "two phases on a ring's barrier side",
    "a ring without a phase on a barrier side",
    "a protected left",
    "a protected-permitted left",
    "a leg without a through phase",
    "exclusive left lanes",
    "exclusive right lanes",
    "two left lanes",
    "a lane group without lanes",
    "no through lanes",
    "a left bay",
    "a right bay",
    "a bay's entrance covered by the queue beside it",
    "field mode",
    "a job measuring its delay alone",
    "a job taking every measure",
];

/// Which bounds of the accepted ranges, and which of `CASES`, a batch reached.
pub fn bounds_reached(case: &RandomCase) -> BTreeSet<String> {
    let p = &case.batch.params;
    let mut hit = BTreeSet::new();
    for (name, v, range) in parameters(p) {
        if v == *range.start() {
            hit.insert(format!("{name} at its lower bound"));
        }
        if v == *range.end() {
            hit.insert(format!("{name} at its upper bound"));
        }
    }
    let mut cases: Vec<(&str, bool)> = vec![
        (CASES[0], p.lane_choice == LANE_CHOICE_FIXED),
        (CASES[1], p.lane_choice == LANE_CHOICE_SHORTEST),
        (CASES[28], p.lane_choice == LANE_CHOICE_SHARED),
        (CASES[29], p.lane_choice == LANE_CHOICE_SHARED && p.storage.contains(&SHARED_LANE_STORAGE)),
        (CASES[31], p.lane_choice == LANE_CHOICE_CHANGING && p.storage.contains(&SHARED_LANE_STORAGE)),
        (CASES[11], case.tables.iter().flatten().any(|v| v.is_empty())),
        (CASES[12], case.tables.iter().flatten().any(|v| !v.is_empty())),
        (CASES[13], p.storage.contains(&UNBOUNDED)),
        (CASES[14], p.storage.iter().any(|&c| c != UNBOUNDED)),
        (CASES[15], p.storage.contains(STORAGE.start())),
        (CASES[16], p.storage.contains(STORAGE.end())),
        (CASES[18], p.stop_bar_zone[0] == UNBOUNDED),
        (CASES[19], p.stop_bar_zone[0] != UNBOUNDED && p.advance_at[0] == UNBOUNDED),
        (CASES[20], p.advance_at[0] != UNBOUNDED),
        (CASES[25], case.batch.tables.iter().any(|t| t.pedestrians_len > 0)),
        (CASES[33], p.saturation_headway.iter().any(|h| h % TICKS_PER_S != 0)),
        (CASES[35], p.sequence == paper_intersection().sequence),
        (CASES[36], (0..RINGS * SIDES).any(|k| p.sequence[k * PHASES_PER_SIDE + 1] != NO_PHASE)),
        (CASES[37], (0..RINGS * SIDES).any(|k| p.sequence[k * PHASES_PER_SIDE] == NO_PHASE)),
        (CASES[38], (0..APPROACHES).any(|i| p.left_protected[i] != 0 && p.left_permitted[i] == 0)),
        (CASES[39], (0..APPROACHES).any(|i| p.left_protected[i] != 0 && p.left_permitted[i] != 0)),
        (CASES[40], p.through_phases.contains(&0)),
    ];
    cases.extend(lane_group_cases(p));
    // The metre bounds, seen through the positions they become.
    let spacing = p.vehicle_spacing;
    let at = |zone_m, loop_m: Option<(u32, u32)>| {
        Detectors::positions(Some(Detectors { stop_bar_zone_m: zone_m, advance_loop_m: loop_m }), spacing)
    };
    let (shortest, longest) = (at(*STOP_BAR_ZONE_M.start(), None), at(*STOP_BAR_ZONE_M.end(), None));
    let farthest = at(1, Some((*ADVANCE_LOOP_M.end(), 1)));
    // Positions of one lane: those of a group of one.
    let one = (0..LANES).find(|&l| p.lanes[l] == 1).unwrap_or(0);
    let (zone, at, len) = (p.stop_bar_zone[one], p.advance_at[one], p.advance_len[one]);
    cases.extend([
        (CASES[21], zone == shortest.stop_bar_zone),
        (CASES[22], zone == longest.stop_bar_zone),
        (CASES[23], at == farthest.advance_at),
        (CASES[24], at != UNBOUNDED && len >= ADVANCE_LOOP_LENGTH_M.end() / spacing),
    ]);
    for job in &case.batch.jobs {
        let (s, g, y) = (&job.state, case.min_green, p.clearance[0] + p.clearance[1]);
        cases.extend([
            (CASES[2], s.cycle == y + 2 * g),
            (CASES[3], s.cycle == MAX_CYCLE_S),
            (CASES[4], side_green(p, s, 0) == g),
            (CASES[5], side_green(p, s, 1) == g),
            (CASES[6], job.horizon % s.cycle == 0),
            (CASES[7], job.horizon % s.cycle != 0),
            (CASES[if job.mode == MODE_FIELD { 49 } else { 8 + job.mode as usize }], true),
            (CASES[17], s.entry.iter().any(|&n| n > 0)),
            (CASES[50], job.measures == 0),
            (CASES[51], job.measures == MEASURE_ALL),
            (CASES[26], job.mode == MODE_ACTUATED && s.walk & 3 != 0),
            (CASES[27], job.mode == MODE_ACTUATED && s.walk & 12 != 0),
        ]);
        cases.extend(run_cases(case, job));
    }
    hit.extend(cases.into_iter().filter(|c| c.1).map(|c| c.0.to_string()));
    hit
}

/// The `CASES` that only a run of `job` shows.
fn run_cases(case: &RandomCase, job: &Job) -> Vec<(&'static str, bool)> {
    let p = &case.batch.params;
    let overflows = lefts_overflow(p) && p.storage.iter().any(|&c| c != UNBOUNDED);
    let bays = p.entrance.iter().any(|&e| e != UNBOUNDED);
    if !(overflows || bays || p.lane_choice == LANE_CHOICE_CHANGING || p.lefts_in_junction > 0) {
        return Vec::new();
    }
    let r = run_job(p, &case.batch.tables, &case.batch.entries, job);
    let mut cases = Vec::new();
    if overflows {
        let beyond =
            (0..APPROACHES).any(|i| r.end.queue[lane_index(i, LANE_L)] > p.storage[lane_index(i, LANE_L)]);
        cases.push((CASES[34], beyond));
    }
    if bays {
        let beside = |l: usize| lane_index(l / LANES_PER_APPROACH, p.beside[l] as usize);
        cases.push((CASES[48], (0..LANES).any(|l| r.end.queue[beside(l)] > p.entrance[l])));
    }
    if p.lane_choice == LANE_CHOICE_CHANGING {
        cases.push((CASES[30], r.lane_changes.iter().any(|&n| n > 0)));
    }
    if p.lefts_in_junction > 0 {
        // Where a through went past, the second is no longer lost to lane L.
        let at_stop_line = PlantParams { lefts_in_junction: 0, ..*p };
        let held = run_job(&at_stop_line, &case.batch.tables, &case.batch.entries, job);
        cases.push((CASES[32], r.left_blocked != held.left_blocked));
    }
    cases
}

/// Which of the lane-group `CASES` a batch's parameters reach.
fn lane_group_cases(p: &PlantParams) -> [(&'static str, bool); 7] {
    let any = |f: &dyn Fn(usize) -> bool| (0..APPROACHES).any(f);
    let group = |i: usize, lane: usize| lane_index(i, lane);
    [
        (CASES[41], any(&|i| p.carries[group(i, LANE_L)] == movement_bit(LEFT))),
        (CASES[42], any(&|i| p.carries[group(i, LANE_R)] == movement_bit(RIGHT))),
        (CASES[43], any(&|i| p.lanes[group(i, LANE_L)] == 2)),
        (CASES[44], p.lanes.contains(&0)),
        (CASES[45], any(&|i| p.lanes[group(i, LANE_M)] == 0)),
        (CASES[46], any(&|i| p.entrance[group(i, LANE_L)] != UNBOUNDED)),
        (CASES[47], any(&|i| p.entrance[group(i, LANE_R)] != UNBOUNDED)),
    ]
}

/// Fails naming every bound and case the random batches never reached.
pub fn assert_every_bound(reached: &BTreeSet<String>) {
    let mut all: BTreeSet<String> = CASES.iter().map(|c| c.to_string()).collect();
    for (name, _, _) in parameters(&PlantParams::default()) {
        all.extend([format!("{name} at its lower bound"), format!("{name} at its upper bound")]);
    }
    let missing: Vec<&String> = all.difference(reached).collect();
    assert!(missing.is_empty(), "the random batches never reached: {missing:?}");
}

/// Random queues carried into a job, as the plant leaves them: under the shortest-queue choice
/// lane L holds throughs ahead of its lefts; under the fixed assignment any mix, listed; no
/// lane over its storage, and where lanes are bounded, entry queues behind them (listed).
fn random_queues(rng: &mut ChaCha8Rng, params: &PlantParams, left_share: f64) -> (PlantState, Carried) {
    let lane_choice = params.lane_choice;
    let mut s = initial_state(60);
    let mut lane_l = vec![Vec::new(); APPROACHES];
    for l in 0..LANES {
        if params.lanes[l] > 0 && rng.random::<f64>() < 0.5 {
            s.queue[l] = rng.random_range(0..40).min(params.storage[l]);
        }
    }
    let mut entry = vec![Vec::new(); APPROACHES];
    if params.storage.iter().any(|&c| c != UNBOUNDED) {
        for (i, waiting) in entry.iter_mut().enumerate() {
            if rng.random::<bool>() {
                let seconds = rng.random_range(1..10);
                *waiting = random_approach(rng, params, i, 2.0, seconds, left_share);
                s.entry[i] = waiting.len() as u32;
            }
        }
    }
    for (i, listed) in lane_l.iter_mut().enumerate() {
        let q = s.queue[lane_index(i, LANE_L)];
        let exclusive = params.carries[lane_index(i, LANE_L)] & movement_bit(THROUGH) == 0;
        if exclusive {
            s.lefts[i] = q;
            if lane_choice == LANE_CHOICE_FIXED {
                *listed = vec![LEFT; q as usize];
            }
        } else if lane_choice == LANE_CHOICE_FIXED {
            *listed = (0..q).map(|_| if rng.random::<f64>() < left_share { LEFT } else { THROUGH }).collect();
            s.lefts[i] = listed.iter().filter(|&&m| m == LEFT).count() as u32;
        } else if lane_l_ordered(params) {
            // Any order: each of its places a left-turner or not.
            for k in (0..q).filter(|_| rng.random::<f64>() < left_share) {
                s.lane_l_lefts[2 * i + (k / 32) as usize] |= 1 << (k % 32);
                s.lefts[i] += 1;
            }
        } else {
            s.lefts[i] = rng.random_range(0..=q);
        }
    }
    (s, Carried { lane_l, entry })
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
/// the fixed lane, or lefts L, rights R, throughs of the groups that carry them the one with
/// the fewest vehicles a lane of M, R, L (L only with no left waiting in it, but for the
/// shared choice), ties in that order.
pub fn rule_lane(params: &PlantParams, queue: &[u32; LANES], lefts: &[u32; APPROACHES], v: u32) -> usize {
    let i = vehicle_approach(v);
    if params.lane_choice == LANE_CHOICE_FIXED || params.lane_choice == LANE_CHOICE_CHANGING {
        return vehicle_lane(v);
    }
    match vehicle_movement(v) {
        LEFT => LANE_L,
        RIGHT => LANE_R,
        _ => {
            let l = |lane| lane_index(i, lane);
            let mut candidates: Vec<usize> = [LANE_M, LANE_R]
                .into_iter()
                .filter(|&g| params.carries[l(g)] & movement_bit(THROUGH) != 0)
                .collect();
            let l_free = lefts[i] == 0 || params.lane_choice == LANE_CHOICE_SHARED;
            if l_free && params.carries[l(LANE_L)] & movement_bit(THROUGH) != 0 {
                candidates.push(LANE_L);
            }
            // Vehicles a lane, as a fraction; min_by keeps the first of equals: the order M, R, L.
            let per_lane = |g: usize| queue[l(g)] as f64 / params.lanes[l(g)] as f64;
            candidates.into_iter().min_by(|&a, &b| per_lane(a).total_cmp(&per_lane(b))).unwrap_or(LANE_M)
        }
    }
}

/// Per-second history of `job`, obtained by re-running it with horizons 1..=H (the plant has
/// no per-second output, so this only uses its public interface). Each second's joins follow
/// the model's rules on the state before it: the entry queues' heads first, in order, each
/// into the lane `rule_lane` gives it while that lane has room (and, for a bay, an entrance
/// clear of the queue beside it), then the second's arrivals,
/// behind a non-empty entry queue or into their lane if it has room. Departures that the rules
/// cannot explain show up as an arithmetic failure here, entry queues unlike the plant's as a
/// failed comparison.
pub fn trace(batch: &Batch, vehicles: &[Vec<u32>], job: &Job) -> Vec<Second> {
    let p = &batch.params;
    let mut arrivals: Vec<u32> = vehicles.iter().flatten().copied().collect();
    arrivals.sort_by_key(|&v| vehicle_time(v));
    let table = &batch.tables[job.table as usize];
    let mut waiting: Vec<std::collections::VecDeque<u32>> = (0..APPROACHES)
        .map(|i| {
            let from = table.vehicles[i] as usize;
            batch.entries[from..from + job.state.entry[i] as usize].iter().copied().collect()
        })
        .collect();
    let mut out = Vec::new();
    let mut state = job.state;
    let mut changes = [0; APPROACHES];
    for h in 1..=job.horizon {
        let stage = match job.mode {
            MODE_FIELD => field_stage(batch.entries[(table.signal + h - 1) as usize]),
            _ => signal_stage(&state, p, job.mode),
        };
        let r = run_job(p, &batch.tables, &batch.entries, &Job { horizon: h, ..*job });
        let (mut queue, mut lefts) = (state.queue, state.lefts);
        let mut joined = [0; LANES];
        let mut join = |v: u32, queue: &mut [u32; LANES], lefts: &mut [u32; APPROACHES]| -> bool {
            let i = vehicle_approach(v);
            let l = lane_index(i, rule_lane(p, queue, lefts, v));
            let bay = p.entrance[l] != UNBOUNDED;
            if queue[l] >= p.storage[l] && !(vehicle_movement(v) == LEFT && lefts_overflow(p) && !bay) {
                return false;
            }
            // A queue beside a bay that reaches past its entrance keeps everyone out.
            if bay && queue[lane_index(i, p.beside[l] as usize)] > p.entrance[l] {
                return false;
            }
            queue[l] += 1;
            joined[l] += 1;
            lefts[i] += (vehicle_movement(v) == LEFT) as u32;
            true
        };
        for w in &mut waiting {
            while w.front().is_some_and(|&v| join(v, &mut queue, &mut lefts)) {
                w.pop_front();
            }
        }
        for &v in arrivals.iter().filter(|&&v| vehicle_time(v) == h - 1) {
            let i = vehicle_approach(v);
            if !waiting[i].is_empty() || !join(v, &mut queue, &mut lefts) {
                waiting[i].push_back(v);
            }
        }
        let entry: Vec<u32> = waiting.iter().map(|w| w.len() as u32).collect();
        assert_eq!(entry, r.end.entry, "second {}: the entry queues", h - 1);
        // A lane change (counted by the plant) moves a through from lane L to the back of M.
        for i in 0..APPROACHES {
            let changed = r.lane_changes[i] - changes[i];
            queue[lane_index(i, LANE_L)] -= changed;
            queue[lane_index(i, LANE_M)] += changed;
        }
        changes = r.lane_changes;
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
    let plan = two_phase(cycle, green_a, params.clearance[0] + params.clearance[1]);
    let mut state = initial_state(cycle);
    state.green = plan.green;
    let job = Job {
        table,
        horizon,
        next_cycle: cycle,
        next_green: plan.green,
        mode: MODE_PLAN,
        measures: MEASURE_ALL,
        state,
    };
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

/// The whole sweep of `spec` with `controllers`, checkpointed at `path` under `fingerprint`.
pub fn run_checkpointed(
    spec: &sifrc::study::sweep::SweepSpec,
    controllers: &[sifrc::control::policy::Controller],
    fingerprint: &str,
    path: &std::path::Path,
    resume: bool,
    backend: &dyn sifrc::engine::batch::Backend,
    on_period: impl FnMut(),
) -> sifrc::error::Result<Vec<sifrc::report::sweep::DayStats>> {
    use sifrc::output::checkpoint::Checkpoint;
    use sifrc::shard::Units;
    use sifrc::study::sweep::{run_sweep, SweepRun};
    let checkpoint = Checkpoint { path: path.to_path_buf(), fingerprint: fingerprint.to_string(), resume };
    let sweep = SweepRun { spec, units: Units::all(spec.units()), controllers, checkpoint };
    run_sweep(&sweep, backend, on_period)
}
