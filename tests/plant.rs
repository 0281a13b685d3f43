//! Properties of the plant (docs/model.md, "Plant").

mod common;

use common::{one_job, random_batch, trace};
use sifrc::engine::batch::Batch;
use sifrc::engine::layout::*;
use sifrc::engine::plant::run_job;

/// The plant before lane choice and look-ahead gaps: fixed lanes, a 3-s gap behind the last
/// opposing crossing, lefts at the saturation headway.
fn params() -> PlantParams {
    PlantParams {
        left_gap: 3,
        critical_gap: 0,
        follow_up: [2 * TICKS_PER_S; APPROACHES],
        ..common::fixed_lane_plant()
    }
}

/// The default plant: shortest-queue lane choice, HCM gaps on the 1-s grid.
fn choosing() -> PlantParams {
    PlantParams {
        left_gap: 1,
        lane_choice: LANE_CHOICE_SHORTEST,
        critical_gap: 5,
        follow_up: [3 * TICKS_PER_S; APPROACHES],
        ..params()
    }
}

/// A job that does not take a measure leaves it 0, and measures everything else as a job
/// taking every measure does: what it skips never changes what the plant does.
#[test]
fn a_measure_not_taken_stays_zero_and_changes_nothing_else() {
    let mut skipped = [0; 2];
    for seed in 0..24 {
        let mut case = random_batch(3_000 + seed, 3, 4, 600);
        common::vary_measures(&mut case, seed);
        let run = |job: &Job| run_job(&case.batch.params, &case.batch.tables, &case.batch.entries, job);
        for job in &case.batch.jobs {
            let (r, all) = (run(job), run(&Job { measures: MEASURE_ALL, ..*job }));
            let mut expect = all;
            if job.measures & MEASURE_STOPS == 0 {
                expect.stops = [0; APPROACHES];
                skipped[0] += 1;
            }
            if job.measures & MEASURE_PER_SECOND == 0 {
                let e = &mut expect;
                (e.max_queue, e.critical, e.max_sqs, e.cycle_queues) =
                    ([0; APPROACHES], [0; APPROACHES], 0, [0; CYCLE_WORDS]);
                (e.green, e.effective_green, e.end.cycle_max) = ([0; PHASES], [0; PHASES], [0; APPROACHES]);
                skipped[1] += 1;
            }
            assert_eq!(r, expect, "seed {seed}, measures {}", job.measures);
        }
    }
    assert!(skipped.iter().all(|&n| n > 20), "{skipped:?}");
}

#[test]
fn vehicles_are_conserved_every_second() {
    for seed in 0..8 {
        let case = random_batch(seed, 3, 2, 150);
        for job in &case.batch.jobs {
            let table = &case.tables[job.table as usize];
            let carried: u32 = job.state.queue.iter().chain(&job.state.entry).sum();
            let (mut joined, mut departed) = (0, 0);
            let tr = trace(&case.batch, table, job);
            for (t, s) in tr.iter().enumerate() {
                joined += table.iter().flatten().filter(|&&v| vehicle_time(v) == t as u32).count() as u32;
                departed += s.departed.iter().sum::<u32>();
                let queued: u32 = s.queue.iter().chain(&s.end.entry).sum();
                assert_eq!(carried + joined, departed + queued, "seed {seed}, second {t}");
                for i in 0..APPROACHES {
                    assert!(s.end.lefts[i] <= s.queue[lane_index(i, LANE_L)], "more lefts than lane L holds");
                }
            }
            let r = run_job(&case.batch.params, &case.batch.tables, &case.batch.entries, job);
            assert_eq!(r.arrived.iter().sum::<u32>(), joined, "seed {seed}: FIR");
            assert_eq!(r.departed.iter().sum::<u32>(), departed, "seed {seed}: FOR");
            for l in 0..LANES {
                assert_eq!(r.lane_departed[l], tr.iter().map(|s| s.departed[l]).sum::<u32>(), "lane {l}");
            }
        }
    }
}

#[test]
fn only_sneakers_leave_outside_the_effective_green_and_nobody_on_red() {
    for seed in 10..18 {
        let case = random_batch(seed, 3, 2, 300);
        let p = case.batch.params;
        for job in &case.batch.jobs {
            let table = &case.tables[job.table as usize];
            let mut sneaked = [0u32; APPROACHES];
            for s in trace(&case.batch, table, job) {
                let flows = |phases: u32| s.stage.flow & phases != 0;
                for l in 0..LANES {
                    let i = l / LANES_PER_APPROACH;
                    if s.departed[l] == 0 {
                        continue;
                    }
                    assert!(
                        s.departed[l] <= p.lanes[l],
                        "at most one vehicle per lane of the group a second"
                    );
                    let left = l % LANES_PER_APPROACH == LANE_L && s.lefts_departed[i] > 0;
                    if !left {
                        assert!(flows(p.through_phases[i]), "lane {l}: a through or right left on red");
                    } else if !flows(p.left_protected[i] | p.left_permitted[i]) {
                        let sneaks = s.stage.clearing & p.left_permitted[i] != 0;
                        assert!(
                            sneaks,
                            "lane {l}: a left left outside its phases' effective green and intergreen"
                        );
                        sneaked[i] += s.departed[l];
                    }
                }
                for (i, n) in sneaked.iter_mut().enumerate() {
                    if flows(p.through_phases[i] | p.left_protected[i] | p.left_permitted[i]) {
                        *n = 0;
                    }
                    // The job may start inside a yellow that already let some through.
                    assert!(*n <= p.sneakers[i], "more than {} sneakers", p.sneakers[i]);
                }
            }
        }
    }
}

/// A lane's clock runs on by each departure's headway and the 1-s step only rounds a
/// departure up, so over a run of green departures the k-th comes at least the headways since
/// the j-th, less under a second, after it (whole-second headways: each at least its headway
/// after the one before). A departure off green (a sneaker) starts a new run.
#[test]
fn no_lane_beats_its_saturation_or_follow_up_headway_on_green() {
    for seed in 20..28 {
        let case = random_batch(seed, 3, 2, 300);
        let p = case.batch.params;
        for job in &case.batch.jobs {
            let table = &case.tables[job.table as usize];
            // Per lane: the seconds of the run's departures and the headway each imposed.
            let mut run: [Vec<(usize, u32)>; LANES] = Default::default();
            for (t, s) in trace(&case.batch, table, job).iter().enumerate() {
                for (l, run) in run.iter_mut().enumerate() {
                    if s.departed[l] == 0 {
                        continue;
                    }
                    let i = l / LANES_PER_APPROACH;
                    let left = l % LANES_PER_APPROACH == LANE_L && s.lefts_departed[i] > 0;
                    let phases =
                        if left { p.left_protected[i] | p.left_permitted[i] } else { p.through_phases[i] };
                    if s.stage.flow & phases == 0 {
                        run.clear();
                        continue;
                    }
                    let mut owed = 0;
                    for &(prev, h) in run.iter().rev().take(20) {
                        owed += h;
                        assert!(
                            (t - prev) as u32 * TICKS_PER_S + TICKS_PER_S > owed,
                            "lane {l}: departures at {prev} and {t}, {owed} ticks of headway between"
                        );
                    }
                    let protected = s.stage.flow & p.left_protected[i] != 0;
                    let headway = if left && !protected { p.follow_up[i] } else { p.saturation_headway[l] };
                    // A group's vehicles of one second, each after its headway.
                    for k in 0..s.departed[l] {
                        if k > 0 {
                            assert!(headway < TICKS_PER_S, "lane {l}: two departures at {t}");
                        }
                        run.push((t, headway));
                    }
                }
            }
        }
    }
}

#[test]
fn left_turner_waits_for_the_opposing_queue_then_goes() {
    let n_l = lane_index(0, LANE_L);
    let s_m = lane_index(2, LANE_M);
    // A left-turner of street 1 and five through vehicles queued opposite on street 3, all at
    // second 0 of a cycle whose phase A green is 60 s.
    let mut v = vec![(0, LANE_L, 0, LEFT)];
    v.extend((0..5).map(|_| (2, LANE_M, 0, THROUGH)));
    let (batch, table, job) = one_job(params(), &v, 120, 60, 40);
    let tr = trace(&batch, &table, &job);
    let left_went = tr.iter().position(|s| s.departed[n_l] > 0).expect("the left-turner leaves");
    let last_opposing = tr.iter().rposition(|s| s.departed[s_m] > 0).unwrap();
    assert_eq!(last_opposing, 8, "5 vehicles at 2 s headway: 0, 2, 4, 6, 8");
    assert!(tr[..left_went].iter().all(|s| s.queue[n_l] == 1), "it waits while the queue discharges");
    // The gap rule: no opposing crossing in the last 3 s, so the earliest second is 8 + 3 + 1.
    assert_eq!(left_went, last_opposing + 3 + 1);
}

#[test]
fn left_turner_waits_for_an_opposing_vehicle_within_the_critical_gap() {
    let n_l = lane_index(0, LANE_L);
    // A left-turner at second 10 of a green, an opposing through vehicle arriving `lag` seconds
    // later (it passes at once: its lane is empty).
    for lag in 1..=8 {
        let v = [(0, LANE_L, 10, LEFT), (2, LANE_M, 10 + lag, THROUGH)];
        let (batch, table, job) = one_job(choosing(), &v, 120, 60, 40);
        let tr = trace(&batch, &table, &job);
        let went = tr.iter().position(|s| s.departed[n_l] > 0).expect("the left-turner leaves");
        if lag >= 5 {
            assert_eq!(went, 10, "lag {lag} s: a gap of at least the critical 5 s is taken");
        } else {
            // It waits for the opposing vehicle to pass (at 10 + lag) and the 1-s gap behind it.
            assert_eq!(went as u32, 10 + lag + 1 + 1, "lag {lag} s: the gap is rejected");
        }
    }
}

#[test]
fn consecutive_lefts_follow_at_the_follow_up_headway() {
    let n_l = lane_index(0, LANE_L);
    let v: Vec<_> = (0..4).map(|_| (0, LANE_L, 0, LEFT)).collect();
    for follow_up in [2, 3, 5] {
        let (batch, table, job) = one_job(
            PlantParams { follow_up: [follow_up * TICKS_PER_S; APPROACHES], ..choosing() },
            &v,
            120,
            60,
            40,
        );
        let gone: Vec<usize> = (trace(&batch, &table, &job).iter().enumerate())
            .filter(|(_, s)| s.departed[n_l] > 0)
            .map(|(t, _)| t)
            .collect();
        let f = follow_up as usize;
        assert_eq!(gone, vec![0, f, 2 * f, 3 * f], "follow-up {follow_up} s, no opposing traffic");
    }
}

#[test]
fn blocked_left_turner_holds_back_the_through_vehicles_behind_it() {
    let n_l = lane_index(0, LANE_L);
    // Street 3 keeps a vehicle queued in lane M all through the green (one arrival a second):
    // the left-turner of street 1 can never go, and the two through vehicles behind it wait.
    let mut v = vec![(0, LANE_L, 0, LEFT), (0, LANE_L, 0, THROUGH), (0, LANE_L, 1, THROUGH)];
    v.extend((0..60).map(|t| (2, LANE_M, t, THROUGH)));
    let (batch, table, job) = one_job(params(), &v, 120, 50, 50);
    let tr = trace(&batch, &table, &job);
    assert!(tr.iter().all(|s| s.departed[n_l] == 0), "lane L is blocked");
    assert_eq!(tr.last().unwrap().queue[n_l], 3);
    // Through vehicles in lane M of street 1, by contrast, are not affected.
    let n_m = lane_index(0, LANE_M);
    let mut v2 = v.clone();
    v2.push((0, LANE_M, 0, THROUGH));
    let (batch, table, job) = one_job(params(), &v2, 120, 50, 50);
    assert_eq!(trace(&batch, &table, &job)[0].departed[n_m], 1);
    // Once the opposing stream ends (last arrival at 59, gone by 59; green of A ends at 50),
    // sneakers: at the yellow (50..54) the left-turner at the head clears.
    let (batch, table, job) = one_job(params(), &v, 120, 50, 60);
    let tr = trace(&batch, &table, &job);
    assert_eq!(tr[50].departed[n_l], 1, "the blocked left sneaks at the start of yellow");
}

/// The job of `one_job`, started at second `pos` of the cycle instead.
fn starting_at(
    params: PlantParams,
    vehicles: &[(usize, usize, u32, u32)],
    pos: u32,
    horizon: u32,
) -> (Batch, Vec<Vec<u32>>, Job) {
    let (mut batch, table, mut job) = one_job(params, vehicles, 120, 60, horizon);
    job.state.cycle_pos = pos;
    batch.jobs[0] = job;
    (batch, table, job)
}

#[test]
fn throughs_avoid_a_lane_l_with_a_waiting_left_turner() {
    let joined = |s: &common::Second| [0, 1, 2].map(|k| s.joined[lane_index(0, k)]);
    // On red for street 1 (second 64 of the cycle, phase A's green is 60 s): a left-turner
    // waits in lane L, then six throughs arrive one a second. They share M and R (M first on
    // ties) and never queue behind the left, though L is the shortest.
    let mut v = vec![(0, LANE_L, 0, LEFT)];
    v.extend((1..=6).map(|t| (0, LANE_L, t, THROUGH)));
    let (batch, table, job) = starting_at(choosing(), &v, 64, 8);
    let tr = trace(&batch, &table, &job);
    assert_eq!(joined(&tr[0]), [1, 0, 0], "the left takes L");
    let throughs: Vec<[u32; 3]> = tr[1..7].iter().map(joined).collect();
    assert_eq!(throughs, [[0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]]);
    let end = tr[6].end;
    assert_eq!([0, 1, 2].map(|k| end.queue[lane_index(0, k)]), [1, 3, 3]);
    assert_eq!(end.lefts[0], 1);
    // With no left waiting, a through joins L once it is strictly the shortest: M, R, L, M.
    let v = [(0, LANE_M, 1, THROUGH); 4];
    let (batch, table, job) = starting_at(choosing(), &v, 64, 2);
    assert_eq!(joined(&trace(&batch, &table, &job)[1]), [1, 2, 1]);
    // The same vehicles under the fixed assignment keep their drawn lane M.
    let (batch, table, job) = starting_at(params(), &v, 64, 2);
    assert_eq!(joined(&trace(&batch, &table, &job)[1]), [0, 4, 0]);
}

#[test]
fn shared_lane_l_takes_throughs_behind_its_left_turners_who_hold_them() {
    let joined = |s: &common::Second| [0, 1, 2].map(|k| s.joined[lane_index(0, k)]);
    // The vehicles of the test above under the shared choice: the throughs share all three
    // lanes (M, R, L on ties), lane L's behind the left-turner.
    let shared = PlantParams { lane_choice: LANE_CHOICE_SHARED, storage: [40; LANES], ..choosing() };
    let mut v = vec![(0, LANE_L, 0, LEFT)];
    v.extend((1..=6).map(|t| (0, LANE_L, t, THROUGH)));
    let (batch, table, job) = starting_at(shared, &v, 64, 8);
    let tr = trace(&batch, &table, &job);
    let throughs: Vec<[u32; 3]> = tr[1..7].iter().map(joined).collect();
    assert_eq!(throughs, [[0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1], [1, 0, 0], [0, 1, 0]]);
    assert_eq!(tr[6].end.lane_l_lefts[0], 0b01, "lane L: the left-turner, then a through");
    // On green against a steady opposing stream the left-turner cannot go, and the through
    // that joined lane L behind it (M and R had two each) waits too: lane L discharges
    // nothing while M and R clear.
    let mut v = vec![(0, LANE_L, 0, LEFT)];
    v.extend([(0, LANE_M, 0, THROUGH); 4]);
    v.push((0, LANE_M, 1, THROUGH));
    v.extend((0..60).map(|t| (2, LANE_M, t, THROUGH)));
    // From second 100 of the cycle (phase B's green): phase A's green starts 20 s later.
    let (batch, table, job) = starting_at(shared, &v, 100, 60);
    let tr = trace(&batch, &table, &job);
    let departed_l: u32 = tr.iter().map(|s| s.departed[lane_index(0, LANE_L)]).sum();
    let departed_mr: u32 =
        tr.iter().map(|s| s.departed[lane_index(0, LANE_M)] + s.departed[lane_index(0, LANE_R)]).sum();
    assert_eq!(tr[1].joined[lane_index(0, LANE_L)], 1, "the last through joins lane L");
    assert_eq!((departed_l, departed_mr), (0, 4), "the through behind the left-turner waits");
}

#[test]
fn a_through_behind_a_blocked_left_turner_changes_to_lane_m() {
    let changing = PlantParams { lane_choice: LANE_CHOICE_CHANGING, storage: [40; LANES], ..choosing() };
    let (l, m) = (lane_index(0, LANE_L), lane_index(0, LANE_M));
    // Lane L of approach 0: a left-turner, then three throughs drawn into L; a steady opposing
    // stream, so the left-turner is blocked all through phase A's green (from second 20).
    let mut v = vec![(0, LANE_L, 0, LEFT)];
    v.extend([(0, LANE_L, 0, THROUGH); 3]);
    v.extend((0..60).map(|t| (2, LANE_M, t, THROUGH)));
    let (batch, table, job) = starting_at(changing, &v, 100, 40);
    let tr = trace(&batch, &table, &job);
    let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
    assert_eq!(r.lane_changes[0], 3, "each through changed out of lane L");
    assert_eq!(r.lane_departed[l], 0, "the left-turner never found a gap");
    assert_eq!(r.lane_departed[m], 3, "the throughs left by lane M");
    // One a second, from the green's first second (the cycle's second 0, the job's 20).
    let shrank: Vec<usize> = (1..tr.len()).filter(|&t| tr[t].queue[l] < tr[t - 1].queue[l]).collect();
    assert_eq!(shrank, [20, 21, 22]);
    assert_eq!(tr[39].end.lane_l_lefts[0], 0b1, "lane L: the left-turner alone");
    // The first through behind the head changes, here behind a second left-turner; one a
    // second, the throughs behind it move up.
    let mut v = vec![(0, LANE_L, 0, LEFT), (0, LANE_L, 0, LEFT), (0, LANE_L, 0, THROUGH)];
    v.extend([(0, LANE_L, 0, LEFT), (0, LANE_L, 0, THROUGH)]);
    v.extend((0..60).map(|t| (2, LANE_M, t, THROUGH)));
    let (batch, table, job) = starting_at(changing, &v, 100, 40);
    let tr = trace(&batch, &table, &job);
    assert_eq!(tr[19].end.lane_l_lefts[0], 0b01011, "before the green: L L T L T");
    assert_eq!(tr[20].end.lane_l_lefts[0], 0b0111, "the first through changed: L L L T");
    assert_eq!(tr[21].end.lane_l_lefts[0], 0b111, "then the second: L L L");
    assert_eq!(tr[39].end.queue[l], 3);
}

#[test]
fn throughs_go_past_a_left_turner_waiting_in_the_junction() {
    let junction = PlantParams {
        lane_choice: LANE_CHOICE_SHARED,
        lefts_in_junction: 1,
        storage: [40; LANES],
        ..choosing()
    };
    let l = lane_index(0, LANE_L);
    // Lane L of approach 0 holds left, through, left, through; a steady opposing stream keeps
    // the left-turners from going all through phase A's green (from the job's second 20).
    let v: Vec<_> = (0..60).map(|t| (2, LANE_M, t, THROUGH)).collect();
    let run = |params: PlantParams| {
        let (mut batch, table, mut job) = starting_at(params, &v, 100, 40);
        (job.state.queue[l], job.state.lefts[0], job.state.lane_l_lefts[0]) = (4, 2, 0b0101);
        batch.jobs[0] = job;
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
        (trace(&batch, &table, &job), r)
    };
    let (tr, r) = run(junction);
    let departed: Vec<usize> = (0..tr.len()).filter(|&t| tr[t].departed[l] > 0).collect();
    assert_eq!(departed, [20], "the through behind the first left-turner goes on the green's first second");
    assert_eq!(tr[20].end.lane_l_lefts[0], 0b011, "left-turner, left-turner (at the stop line), through");
    assert_eq!(tr[20].lefts_departed[0], 0, "the left-turner still waits");
    // Lane L lost every second of the green but the first and the through's headway.
    assert_eq!(r.left_blocked[0], 18);
    // Waiting at the stop line, the first left-turner holds the lane the whole green.
    let (tr, r) = run(PlantParams { lefts_in_junction: 0, ..junction });
    assert_eq!(tr.iter().map(|s| s.departed[l]).sum::<u32>(), 0);
    assert_eq!(r.left_blocked[0], 20);
}

#[test]
fn delay_is_the_area_under_the_queue() {
    for seed in 30..36 {
        let case = random_batch(seed, 2, 2, 200);
        for job in &case.batch.jobs {
            let table = &case.tables[job.table as usize];
            let r = run_job(&case.batch.params, &case.batch.tables, &case.batch.entries, job);
            let tr = trace(&case.batch, table, job);
            for l in 0..LANES {
                let area: u32 = tr.iter().map(|s| s.queue[l]).sum();
                assert_eq!(r.delay[l], area, "seed {seed}, lane {l}");
            }
            for i in 0..APPROACHES {
                let area: u32 = tr.iter().map(|s| s.end.entry[i]).sum();
                assert_eq!(r.entry_delay[i], area, "seed {seed}, entry queue {i}");
            }
            // The intersection's and the approaches' queues count the entry queues too.
            let sqs = |s: &common::Second| s.queue.iter().sum::<u32>() + s.end.entry.iter().sum::<u32>();
            assert_eq!(r.max_sqs, tr.iter().map(sqs).max().unwrap());
            for i in 0..APPROACHES {
                let q = |s: &common::Second| {
                    s.queue[i * 3] + s.queue[i * 3 + 1] + s.queue[i * 3 + 2] + s.end.entry[i]
                };
                assert_eq!(r.max_queue[i], tr.iter().map(q).max().unwrap());
                let crit = tr
                    .iter()
                    .filter(|s| {
                        (0..3).any(|k| {
                            s.queue[i * 3 + k] * case.batch.params.vehicle_spacing
                                > case.batch.params.detector_distance
                        })
                    })
                    .count() as u32;
                assert_eq!(r.critical[i], crit, "critical seconds of approach {i}");
            }
        }
    }
}

#[test]
fn a_vehicle_arriving_on_green_at_an_empty_lane_leaves_at_once() {
    for p in [params(), choosing()] {
        let (batch, _, job) = one_job(p, &[(0, LANE_M, 10, THROUGH)], 120, 60, 30);
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
        assert_eq!((r.departed[0], r.total_delay()), (1, 0));
    }
}

/// Undersaturated D/D/1 with uniform arrivals, no turning: one lane, a vehicle every `a`
/// seconds from the start of red. The discrete model's delay per cycle in closed form: vehicle
/// n (n = 0, 1, ...) arrives at n·a and, while a queue remains, leaves at R + n·h (R: red
/// length, h: headway), so it waits R - n(a - h) seconds; the queue is gone after
/// N = ceil(R / (a - h)) vehicles, and the delay is N·R - (a - h)·N(N - 1)/2.
#[test]
fn uniform_undersaturated_delay_matches_the_discrete_triangle() {
    for &(cycle, green_a, a, h) in
        &[(120u32, 60u32, 5u32, 2u32), (90, 60, 6, 2), (100, 70, 4, 1), (60, 26, 6, 2)]
    {
        let red = cycle - green_a; // yellow of A, green and yellow of B
        let n = red.div_ceil(a - h);
        assert!(red + n * h <= cycle, "case must be undersaturated");
        let expected = n * red - (a - h) * n * (n - 1) / 2;
        let cycles = 8;
        // Arrivals every a seconds starting at the first second of red; cycle divisible by a.
        assert_eq!(cycle % a, 0);
        // One lane: through vehicles in lane M under the fixed assignment, right-turners
        // (always lane R) under lane choice, which would spread throughs over three lanes.
        for (base, lane, movement) in [(params(), LANE_M, THROUGH), (choosing(), LANE_R, RIGHT)] {
            let p = PlantParams { saturation_headway: [h * TICKS_PER_S; LANES], ..base };
            let v: Vec<_> = (0..cycles * cycle / a).map(|k| (0, lane, green_a + k * a, movement)).collect();
            let (batch, _, job) = one_job(p, &v, cycle, green_a, green_a + cycles * cycle);
            let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
            assert_eq!(r.delay[lane_index(0, lane)], cycles * expected, "C={cycle} g={green_a} a={a} h={h}");
        }
    }
}

/// A saturated lane discharges s (G - l1 + e) / 3600 vehicles a cycle, s = 3600/h: its
/// effective green over the saturation headway. Through vehicles only, phase A's lane M of
/// approach 1 queued far past what the job can clear; every cycle counted from the job's start.
#[test]
fn a_saturated_lane_discharges_its_effective_green_over_the_headway() {
    for (headway, green, start_lost, extension, all_red) in [
        (2, 20, 0, 0, 0),
        (2, 20, 2, 2, 2),
        (2, 30, 4, 0, 1),
        (3, 27, 3, 3, 0),
        (1, 7, 2, 4, 3),
        (2, 6, 6, 0, 2),
    ] {
        let p = PlantParams {
            clearance: [4 + all_red, 4 + all_red],
            start_lost: [start_lost; 2],
            extension: [extension; 2],
            saturation_headway: [headway * TICKS_PER_S; LANES],
            ..params()
        };
        let cycle = 60 + 2 * all_red;
        let vehicles: Vec<_> = (0..400).map(|_| (0, LANE_M, 0, THROUGH)).collect();
        let cycles = 5;
        let (batch, _, job) = common::one_job(p, &vehicles, cycle, green, cycles * cycle);
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
        let effective = green - start_lost + extension;
        let per_cycle = 3600 / headway * effective / 3600;
        assert_eq!(effective % headway, 0, "a case of whole headways");
        assert_eq!(
            r.lane_departed[lane_index(0, LANE_M)],
            cycles * per_cycle,
            "G {green} l1 {start_lost} e {extension}"
        );
        // Phase A is NEMA 2 (with 6).
        assert_eq!(r.effective_green[1], cycles * effective);
        assert_eq!(r.green[1], cycles * green);
    }
}

/// A lane's own headway, in hundredths of a second: a saturated lane R at 2.36 s (the
/// right-turners' of SUMO's discharge) beside lane M at 2 s. Each green starts the clocks
/// afresh and departures round up to the next second, so an effective green of g s discharges
/// floor((g - 1) / h) + 1 vehicles: g / h where that is whole.
#[test]
fn a_lane_discharges_at_its_own_fractional_headway() {
    let headway = |l: usize| if l % LANES_PER_APPROACH == LANE_R { 236 } else { 200 };
    let p = PlantParams { saturation_headway: std::array::from_fn(headway), ..params() };
    for (cycle, green, per_green_r, per_green_m) in [(60, 20, 9, 10), (160, 118, 50, 59)] {
        let vehicles: Vec<_> =
            (0..300).flat_map(|_| [(0, LANE_R, 0, RIGHT), (0, LANE_M, 0, THROUGH)]).collect();
        let cycles = 4;
        let (batch, _, job) = common::one_job(p, &vehicles, cycle, green, cycles * cycle);
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
        assert_eq!(r.lane_departed[lane_index(0, LANE_R)], cycles * per_green_r, "cycle {cycle}");
        assert_eq!(r.lane_departed[lane_index(0, LANE_M)], cycles * per_green_m, "cycle {cycle}");
    }
}

/// A vehicle stops once unless it leaves in the second it arrives: on effective green at an
/// empty lane. Arriving in the start-up lost time, on red or behind another, it stops.
#[test]
fn a_vehicle_stops_once_unless_it_goes_straight_through() {
    let p = PlantParams { start_lost: [2, 2], extension: [1, 1], clearance: [5, 5], ..params() };
    // Cycle 60, green A 0..20 (lost 0..2, effective 2..20 and 20), intergreen 20..25.
    let vehicles = [
        (0, LANE_M, 0, THROUGH),  // start-up lost time: stops
        (0, LANE_R, 5, RIGHT),    // effective green, empty lane: no stop
        (0, LANE_L, 10, THROUGH), // no stop
        (0, LANE_L, 10, THROUGH), // behind it in the same second: stops
        (0, LANE_M, 20, THROUGH), // the extension, empty lane: no stop
        (0, LANE_M, 22, THROUGH), // yellow after the extension: stops
        (1, LANE_M, 40, THROUGH), // phase B's effective green (27..55): no stop
        (1, LANE_M, 3, THROUGH),  // red for approach 2: stops
        (2, LANE_M, 3, THROUGH),  // approach 3 on phase A's effective green: no stop
    ];
    let (batch, _, job) = common::one_job(p, &vehicles, 60, 20, 120);
    let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
    assert_eq!(r.stops, [3, 1, 0, 0]);
}

/// Street 1's arrivals of the spill-back tests: a left-turner a second, then a through.
const FOUR_LEFTS_THEN_A_THROUGH: [(usize, usize, u32, u32); 5] = [
    (0, LANE_L, 0, LEFT),
    (0, LANE_L, 1, LEFT),
    (0, LANE_L, 2, LEFT),
    (0, LANE_L, 3, LEFT),
    (0, LANE_M, 4, THROUGH),
];

/// A left-turner joins lane L beyond its storage (it stands in the upstream link's left lane)
/// and does not hold the through behind it: with three vehicles a lane, on red for street 1,
/// the fourth left-turner makes lane L's queue 4 and the through joins M; nobody waits upstream.
#[test]
fn a_left_turner_queues_beyond_lane_l_and_the_through_behind_goes_on() {
    let p = PlantParams { storage: [3; LANES], ..choosing() };
    let v = FOUR_LEFTS_THEN_A_THROUGH;
    let (batch, _, job) = starting_at(p, &v, 64, 8);
    let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
    assert_eq!([0, 1, 2].map(|k| r.end.queue[lane_index(0, k)]), [4, 1, 0]);
    assert_eq!(r.end.entry, [0; APPROACHES]);
    assert_eq!(r.entry_delay[0], 0);
    assert_eq!(r.delay[lane_index(0, LANE_L)], 8 + 7 + 6 + 5, "the fourth waits in lane L's delay");
}

/// A full lane blocks the entry where lane L is one ordered queue of throughs and left-turners
/// (`"shared"`): with three vehicles a lane, on red for street 1, three lefts fill lane L; the
/// fourth waits upstream, and the through behind it waits too, though lanes M and R are empty
/// (the lane-L jam). Both count in the delay from their arrival. On green the head left-turner
/// joins lane L as soon as a left leaves it, and the through behind it joins M.
#[test]
fn a_full_lane_blocks_the_entry() {
    let p = PlantParams { storage: [3; LANES], lane_choice: LANE_CHOICE_SHARED, ..choosing() };
    let v = FOUR_LEFTS_THEN_A_THROUGH;
    // Second 64 of the 120-s cycle: phase B's green (A has 60 s and a 4-s yellow) until 116.
    let (batch, table, job) = starting_at(p, &v, 64, 8);
    let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
    assert_eq!([0, 1, 2].map(|k| r.end.queue[lane_index(0, k)]), [3, 0, 0]);
    assert_eq!(r.end.entry, [2, 0, 0, 0]);
    assert_eq!(r.entry_delay[0], (8 - 3) + (8 - 4));
    assert_eq!(r.arrived[0], 5, "the waiting vehicles have arrived");
    assert_eq!(r.max_queue[0], 5, "the approach's queue reaches upstream");
    // From second 116 + 4 = 0 of the next cycle phase A is green: the opposing stream is empty,
    // so the lefts go one per follow-up headway and the entry queue drains behind them.
    let (batch, table2, job) = starting_at(p, &v, 64, 60);
    let tr = trace(&batch, &table2, &job);
    let first_left = tr.iter().position(|s| s.departed[lane_index(0, LANE_L)] > 0).unwrap();
    let drained = (5..tr.len()).find(|&k| tr[k].end.entry[0] == 0).unwrap();
    assert_eq!(drained, first_left + 1, "the entry queue moves in the second after a left leaves");
    let s = &tr[drained];
    assert_eq!(
        [0, 1, 2].map(|k| s.joined[lane_index(0, k)]),
        [1, 1, 0],
        "the left into L, the through into M"
    );
    assert!(tr[..drained].iter().all(|s| s.queue[lane_index(0, LANE_M)] == 0), "M stayed empty until then");
    assert_eq!(table.len(), APPROACHES);
}
