//! The signal modes that decide in the plant (docs/model.md, "Plan modes"): the fully actuated
//! controller and max-pressure, and the per-cycle queue maxima that every mode records. Each
//! rule is re-derived here from a per-second trace of the job (`common::trace`), not from the
//! plant's code.

mod common;

use common::{one_job, random_batch, trace, Second};
use sifrc::engine::batch::{Batch, Carried};
use sifrc::engine::layout::*;
use sifrc::engine::plant::run_job;

/// Shortest-queue lanes, 4-s yellows, 2-s headways; actuated min 10 s, passage 3 s, max 30 s
/// (A) and 20 s (B); max-pressure slots of 10 s.
fn params() -> PlantParams {
    PlantParams {
        left_gap: 1,
        lane_choice: LANE_CHOICE_SHORTEST,
        critical_gap: 3,
        follow_up: [2 * TICKS_PER_S; APPROACHES],
        min_green: [10, 10],
        walk_min_green: [10, 10],
        passage: 3,
        max_green_a: 30,
        max_green_b: 20,
        pressure_slot: 10,
        pressure_min_green: [10, 10],
        ..common::fixed_lane_plant()
    }
}

/// The per-second trace of one job of `mode` over `(approach, time)` through vehicles, from
/// green A at second 0.
fn traced(mode: u32, vehicles: &[(usize, u32)], horizon: u32) -> Vec<Second> {
    let v: Vec<_> = vehicles.iter().map(|&(i, t)| (i, LANE_M, t, THROUGH)).collect();
    let (batch, table, job) = one_job(params(), &v, 120, 56, horizon);
    trace(&batch, &table, &Job { mode, ..job })
}

/// As `traced`, with plant `p` and the pedestrians' `pushes` in the table.
fn traced_with(
    p: PlantParams,
    mode: u32,
    vehicles: &[(usize, u32)],
    pushes: &[u32],
    horizon: u32,
) -> Vec<Second> {
    let v: Vec<_> = vehicles.iter().map(|&(i, t)| (i, LANE_M, t, THROUGH)).collect();
    let (_, table, job) = one_job(p, &v, 120, 56, horizon);
    let mut batch = Batch::new(p);
    let t = batch.add_queued_table(&Carried::default(), &table, pushes);
    trace(&batch, &table, &Job { mode, table: t, ..job })
}

/// Each of `intervals`' seconds shows its stage, as (phase, green).
fn shows(tr: &[Second], intervals: &[(std::ops::Range<usize>, (u32, bool))]) {
    for (range, stage) in intervals {
        for t in range.clone() {
            assert_eq!((tr[t].stage.side, tr[t].stage.green != 0), *stage, "second {t}");
        }
    }
}

/// Stages as (phase, green).
const A_GREEN: (u32, bool) = (0, true);
const A_YELLOW: (u32, bool) = (0, false);
const B_GREEN: (u32, bool) = (1, true);
const B_YELLOW: (u32, bool) = (1, false);

#[test]
fn actuated_gaps_out_the_passage_time_after_the_last_actuation() {
    // A call on phase B from the start; phase A's vehicles reach its stop bar every 2 s up to
    // 14 s, each leaving at once (gaps of 1 s, shorter than the passage time): the detectors
    // are clear from 15 s, and the green ends after the third clear second (17).
    let mut v: Vec<(usize, u32)> = (0..=14).step_by(2).map(|t| (0, t)).collect();
    v.push((1, 0));
    let tr = traced(MODE_ACTUATED, &v, 40);
    shows(&tr, &[(0..18, A_GREEN), (18..22, A_YELLOW), (22..23, B_GREEN)]);
    // Without the vehicle at 14 s it gaps out two seconds earlier.
    v.retain(|&(i, t)| !(i == 0 && t == 14));
    let tr = traced(MODE_ACTUATED, &v, 40);
    shows(&tr, &[(0..16, A_GREEN), (16..20, A_YELLOW)]);
}

#[test]
fn actuated_never_ends_a_green_before_its_minimum_and_rests_without_a_call() {
    // Phase A has nothing until 20 s, phase B a queue: A still gets its 10-s minimum.
    let mut v: Vec<(usize, u32)> = (0..30).map(|_| (1, 0)).collect();
    v.push((0, 20));
    let tr = traced(MODE_ACTUATED, &v, 40);
    shows(&tr, &[(0..10, A_GREEN), (10..14, A_YELLOW)]);
    // 30 vehicles on 3 lanes at 2 s hold B's detectors to its 20-s maximum (A calls from 20 s).
    shows(&tr, &[(14..34, B_GREEN), (34..38, B_YELLOW)]);
    // With no call on phase B, phase A rests in green although its detectors are clear.
    let tr = traced(MODE_ACTUATED, &[(0, 5)], 200);
    shows(&tr, &[(0..200, A_GREEN)]);
}

#[test]
fn actuated_times_the_walk_only_for_a_pedestrian_who_pushed() {
    // Phase B's walk needs 25 s, its vehicles 10. A has no vehicle until 20 s, B one at 0:
    // A 0-10, B 14-24 (no pedestrian: 10 s), A from 28. A pedestrian pushing B's button at
    // 30 s calls B although no vehicle does, and B's next green times the walk: 42-67.
    let p = PlantParams { walk_min_green: [10, 25], ..params() };
    let v = [(1, 0), (0, 20), (0, 50)];
    let tr = traced_with(p, MODE_ACTUATED, &v, &[pack_pedestrian(30, 1)], 90);
    shows(
        &tr,
        &[(0..10, A_GREEN), (14..24, B_GREEN), (28..38, A_GREEN), (42..67, B_GREEN), (67..71, B_YELLOW)],
    );
    // Without the pedestrian, nothing calls B after 28 s: A rests in green.
    let tr = traced_with(p, MODE_ACTUATED, &v, &[], 90);
    shows(&tr, &[(28..90, A_GREEN)]);
    // A push during B's own green waits for B's next green: this one still ends at 24 s.
    let tr = traced_with(p, MODE_ACTUATED, &v, &[pack_pedestrian(16, 1)], 90);
    shows(&tr, &[(14..24, B_GREEN), (24..28, B_YELLOW), (28..38, A_GREEN), (42..67, B_GREEN)]);
}

#[test]
fn actuated_maxes_out_under_a_continuous_stream() {
    // A vehicle on approach 1 every second keeps phase A's detectors occupied: the green runs
    // to its 30-s maximum; phase B's one vehicle gets B's minimum, then A maxes out again.
    let mut v: Vec<(usize, u32)> = (0..300).map(|t| (0, t)).collect();
    v.push((1, 0));
    let tr = traced(MODE_ACTUATED, &v, 120);
    shows(
        &tr,
        &[(0..30, A_GREEN), (30..34, A_YELLOW), (34..44, B_GREEN), (44..48, B_YELLOW), (48..78, A_GREEN)],
    );
    // Phase A has no call waiting against it now (B is empty): it rests past its maximum.
    shows(&tr, &[(78..120, A_GREEN)]);
}

#[test]
fn max_pressure_passes_the_green_to_the_longer_queue_at_a_slot_boundary() {
    // Phase A: a vehicle every 3 s (its queue stays short); phase B: 12 vehicles at 15 s.
    // At the 10-s boundary B holds nothing, so A keeps the green; at 20 s B holds more.
    let mut v: Vec<(usize, u32)> = (0..100).step_by(3).map(|t| (0, t)).collect();
    v.extend((0..12).map(|_| (1, 15)));
    let tr = traced(MODE_MAX_PRESSURE, &v, 60);
    shows(
        &tr,
        &[
            (0..20, A_GREEN),
            (20..24, A_YELLOW),
            (24..34, B_GREEN), // one slot, then phase A's queue from the red is longer
            (34..38, B_YELLOW),
            (38..39, A_GREEN),
        ],
    );
}

/// What the detectors of `phase` saw in this second, of lane group queues `queue`: under
/// whole-queue detection every vehicle (entry queues included); else per lane of a group
/// (whose vehicles spread evenly over its lanes) those on the stop-bar zone, the whole queue
/// up to the advance loop's far end once it reaches the loop, and one more where a vehicle
/// joined between the zone and the loop (it drove over the loop).
fn seen(p: &PlantParams, s: &Second, phase: u32, queue: impl Fn(usize) -> u32) -> u32 {
    let approaches = [phase as usize, phase as usize + 2];
    if p.stop_bar_zone[0] == UNBOUNDED {
        return approaches
            .iter()
            .map(|&i| (0..3).map(|k| queue(lane_index(i, k))).sum::<u32>() + s.end.entry[i])
            .sum();
    }
    let lane = |l: usize| {
        let (q, lanes) = (queue(l), p.lanes[l]);
        if lanes == 0 {
            return 0;
        }
        // One lane's positions: the group's are scaled by its lanes.
        let one = |x: u32| if x == UNBOUNDED { x } else { x / lanes };
        let (zone, at, len) = (one(p.stop_bar_zone[l]), one(p.advance_at[l]), one(p.advance_len[l]));
        let in_lane = |q: u32| {
            let mut n = q.min(zone);
            if at != UNBOUNDED && q > at {
                n = n.max(q.min(at + len));
            }
            n
        };
        let n: u32 = (0..lanes).map(|k| in_lane(q / lanes + (k < q % lanes) as u32)).sum();
        // The queue the second's joiners found, and their places behind it, in lane positions.
        let found = s.queue[l] + s.departed[l] - s.joined[l];
        let passed = (found..found + s.joined[l]).any(|k| k / lanes >= zone && k / lanes < at);
        n + (at != UNBOUNDED && passed) as u32
    };
    approaches.iter().map(|&i| (0..3).map(|k| lane(lane_index(i, k))).sum::<u32>()).sum()
}

/// Whether the detectors of `phase` were occupied in this second: they saw a vehicle after
/// the second's arrivals (queued after departures, or departed).
fn occupied(p: &PlantParams, s: &Second, phase: u32) -> bool {
    seen(p, s, phase, |l| s.queue[l] + s.departed[l]) > 0
}

/// The queue the detectors of `phase` saw at the end of the second, after departures.
fn phase_queue(p: &PlantParams, s: &Second, phase: u32) -> u32 {
    seen(p, s, phase, |l| s.queue[l])
}

/// Replays a job's trace against the rules of its mode: the interval sequence, the yellow on
/// every change, when a green may and must end, and (actuated) the pedestrians' calls: a push
/// waits for its phase's next green, which then times the walk's minimum and no other does.
fn check_rules(p: &PlantParams, job: &Job, tr: &[Second], pushes: &[u32]) {
    let mut walk = job.state.walk;
    // (phase, green shown); whether it is effective green is the plant's lost-time rule.
    let (mut stage, mut elapsed, mut gap) = (
        (job.state.interval / 2, job.state.interval.is_multiple_of(2)),
        job.state.interval_pos,
        job.state.gap,
    );
    for (t, s) in tr.iter().enumerate() {
        assert_eq!((s.stage.side, s.stage.green != 0), stage, "second {t}");
        if job.mode == MODE_ACTUATED {
            for &push in pushes.iter().filter(|&&push| pedestrian_time(push) == t as u32) {
                walk |= 1 << pedestrian_phase(push);
            }
        }
        let (phase, green) = stage;
        let pos = elapsed;
        let flow =
            if green { pos >= p.start_lost[phase as usize] } else { pos < p.extension[phase as usize] };
        assert_eq!(s.stage.flow != 0, flow, "second {t}: effective green");
        elapsed += 1;
        let ends = if !green {
            elapsed >= p.clearance[phase as usize]
        } else {
            gap = if occupied(p, s, phase) { 0 } else { gap + 1 };
            let other = phase_queue(p, s, 1 - phase);
            let own = phase_queue(p, s, phase);
            if job.mode == MODE_ACTUATED {
                let max = if phase == 0 { p.max_green_a } else { p.max_green_b };
                let min =
                    if walk & (4 << phase) != 0 { p.walk_min_green } else { p.min_green }[phase as usize];
                let called = other > 0 || walk & (1 << (1 - phase)) != 0;
                called && elapsed >= min && (gap >= p.passage || elapsed >= max)
            } else {
                elapsed >= p.pressure_min_green[phase as usize]
                    && elapsed % p.pressure_slot == 0
                    && other > own
            }
        };
        if ends {
            // Green p is followed by the change interval of p, that by green of the other phase.
            stage = if green { (phase, false) } else { (1 - phase, true) };
            if !stage.1 && p.clearance[stage.0 as usize] == 0 {
                stage = (1 - stage.0, true);
            }
            if stage.1 {
                let q = stage.0;
                walk = (walk & !(5 << q)) | ((walk >> q) & 1) << (2 + q);
            }
            elapsed = 0;
            gap = 0;
        }
        assert_eq!(s.end.walk, walk, "second {t}: the pedestrians' calls and walks");
    }
}

/// The pedestrians' pushes of a job's table.
fn pushes(batch: &Batch, job: &Job) -> Vec<u32> {
    let table = &batch.tables[job.table as usize];
    batch.entries[table.pedestrians as usize..][..table.pedestrians_len as usize].to_vec()
}

#[test]
fn random_actuated_and_max_pressure_jobs_follow_their_rules() {
    let mut checked = [0; 3];
    for seed in 0..40 {
        let case = random_batch(500 + seed, 2, 2, 400);
        for job in case.batch.jobs.iter().filter(|j| j.mode != MODE_PLAN) {
            let tr = trace(&case.batch, &case.tables[job.table as usize], job);
            check_rules(&case.batch.params, job, &tr, &pushes(&case.batch, job));
            checked[job.mode as usize] += 1;
        }
    }
    assert!(checked[1] >= 10 && checked[2] >= 10, "{checked:?}");
}

#[test]
fn every_mode_records_each_cycles_maximum_queues_and_its_greens() {
    let mut cycles = 0;
    for seed in 0..90 {
        let case = random_batch(900 + seed, 2, 3, 600);
        for job in &case.batch.jobs {
            let tr = trace(&case.batch, &case.tables[job.table as usize], job);
            let (mut running, mut expect, mut green) = (job.state.cycle_max, Vec::new(), [0u32; PHASES]);
            for s in &tr {
                for (i, m) in running.iter_mut().enumerate() {
                    *m = (*m).max((0..3).map(|k| s.queue[lane_index(i, k)]).sum::<u32>() + s.end.entry[i]);
                }
                for (p, g) in green.iter_mut().enumerate() {
                    *g += (s.stage.green >> p) & 1;
                }
                // A cycle starts with phase A's green: the plant is then at second 0 of it.
                if s.end.cycle_pos == 0 {
                    expect.push(running);
                    running = [0; APPROACHES];
                }
            }
            let r = run_job(&case.batch.params, &case.batch.tables, &case.batch.entries, job);
            assert_eq!(r.cycles as usize, expect.len(), "seed {seed}");
            let recorded: Vec<_> = r.cycle_maxima().collect();
            assert_eq!(recorded, expect[..expect.len().min(CYCLE_SLOTS)], "seed {seed}, mode {}", job.mode);
            assert_eq!(r.end.cycle_max, running, "seed {seed}: the cycle in progress");
            assert_eq!(r.green, green, "seed {seed}");
            cycles += expect.len();
        }
    }
    assert!(cycles > 200, "{cycles} cycles");
}
