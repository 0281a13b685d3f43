//! Properties of the plant (SPEC.md, "The intersection model").

mod common;

use common::{random_batch, trace};
use sifrc::engine::{initial_state, Batch};
use sifrc::layout::*;
use sifrc::plant::run_job;

fn params() -> PlantParams {
    PlantParams {
        yellow: 4,
        saturation_headway: 2,
        left_gap: 3,
        sneakers: 2,
        vehicle_spacing: 7,
        detector_distance: 150,
        ..PlantParams::default()
    }
}

/// A batch with one table built from `(lane, time, movement)` vehicles and one job.
fn one_job(
    params: PlantParams,
    vehicles: &[(usize, u32, u32)],
    cycle: u32,
    green_a: u32,
    horizon: u32,
) -> (Batch, Vec<Vec<u32>>, Job) {
    let mut lanes = vec![Vec::new(); LANES];
    for &(l, t, m) in vehicles {
        lanes[l].push(pack_arrival(t, m));
    }
    for lane in &mut lanes {
        lane.sort_by_key(|&e| arrival_time(e)); // stable: same-second vehicles keep their order
    }
    let mut batch = Batch::new(params);
    let table = batch.add_table(|l| &lanes[l]);
    let mut state = initial_state(cycle);
    state.green_a = green_a;
    let job = Job { table, horizon, next_cycle: cycle, next_green_a: green_a, state };
    batch.jobs.push(job);
    (batch, lanes, job)
}

#[test]
fn vehicles_are_conserved_every_second() {
    for seed in 0..6 {
        let case = random_batch(seed, 3, 2, 150);
        for job in &case.batch.jobs {
            let lanes = &case.lanes[job.table as usize];
            let carried: u32 = job.state.queue.iter().sum();
            let mut departed = 0;
            for (t, s) in trace(&case.batch, lanes, job).iter().enumerate() {
                departed += s.departed.iter().sum::<u32>();
                let queued: u32 = s.queue.iter().sum();
                let arrived = s.admitted.iter().sum::<u32>() - carried;
                assert_eq!(carried + arrived, departed + queued, "seed {seed}, second {t}");
            }
        }
    }
}

#[test]
fn only_sneakers_leave_on_yellow_and_nobody_on_red() {
    for seed in 10..16 {
        let case = random_batch(seed, 3, 2, 300);
        let p = case.batch.params;
        for job in &case.batch.jobs {
            let lanes = &case.lanes[job.table as usize];
            let mut sneaked = [0u32; APPROACHES];
            for s in trace(&case.batch, lanes, job) {
                for l in 0..LANES {
                    let i = l / LANES_PER_APPROACH;
                    let served = (i as u32 & 1) == s.stage.phase;
                    if s.departed[l] == 0 {
                        continue;
                    }
                    assert!(served, "lane {l} discharged on red");
                    assert_eq!(s.departed[l], 1, "at most one vehicle per lane per second");
                    if !s.stage.green {
                        assert_eq!(l % LANES_PER_APPROACH, LANE_L, "only lane L moves on yellow");
                        let e = lanes[l][s.first_index[l] as usize];
                        assert_eq!(arrival_movement(e), LEFT, "only left-turners sneak");
                        sneaked[i] += 1;
                    }
                }
                for (i, n) in sneaked.iter_mut().enumerate() {
                    if s.stage.green && (i as u32 & 1) == s.stage.phase {
                        *n = 0;
                    }
                    // The job may start inside a yellow that already let some through.
                    assert!(*n <= p.sneakers, "more than {} sneakers", p.sneakers);
                }
            }
        }
    }
}

#[test]
fn no_lane_beats_its_saturation_headway_on_green() {
    for seed in 20..26 {
        let case = random_batch(seed, 3, 2, 300);
        let h = case.batch.params.saturation_headway as usize;
        for job in &case.batch.jobs {
            let lanes = &case.lanes[job.table as usize];
            let mut last = [None::<usize>; LANES];
            for (t, s) in trace(&case.batch, lanes, job).iter().enumerate() {
                for (l, last) in last.iter_mut().enumerate() {
                    if s.departed[l] > 0 && s.stage.green {
                        if let Some(prev) = *last {
                            assert!(t - prev >= h, "lane {l}: departures at {prev} and {t}, headway {h}");
                        }
                        *last = Some(t);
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
    let mut v = vec![(n_l, 0, LEFT)];
    v.extend((0..5).map(|_| (s_m, 0, THROUGH)));
    let (batch, lanes, job) = one_job(params(), &v, 120, 60, 40);
    let tr = trace(&batch, &lanes, &job);
    let left_went = tr.iter().position(|s| s.departed[n_l] > 0).expect("the left-turner leaves");
    let last_opposing = tr.iter().rposition(|s| s.departed[s_m] > 0).unwrap();
    assert_eq!(last_opposing, 8, "5 vehicles at 2 s headway: 0, 2, 4, 6, 8");
    assert!(tr[..left_went].iter().all(|s| s.queue[n_l] == 1), "it waits while the queue discharges");
    // The gap rule: no opposing crossing in the last 3 s, so the earliest second is 8 + 3 + 1.
    assert_eq!(left_went, last_opposing + 3 + 1);
}

#[test]
fn blocked_left_turner_holds_back_the_through_vehicles_behind_it() {
    let n_l = lane_index(0, LANE_L);
    let s_m = lane_index(2, LANE_M);
    // Street 3 keeps a vehicle queued in lane M all through the green (one arrival a second):
    // the left-turner of street 1 can never go, and the two through vehicles behind it wait.
    let mut v = vec![(n_l, 0, LEFT), (n_l, 0, THROUGH), (n_l, 1, THROUGH)];
    v.extend((0..60).map(|t| (s_m, t, THROUGH)));
    let (batch, lanes, job) = one_job(params(), &v, 120, 50, 50);
    let tr = trace(&batch, &lanes, &job);
    assert!(tr.iter().all(|s| s.departed[n_l] == 0), "lane L is blocked");
    assert_eq!(tr.last().unwrap().queue[n_l], 3);
    // Through vehicles in lane M of street 1, by contrast, are not affected.
    let n_m = lane_index(0, LANE_M);
    let mut v2 = v.clone();
    v2.push((n_m, 0, THROUGH));
    let (batch, lanes, job) = one_job(params(), &v2, 120, 50, 50);
    assert_eq!(trace(&batch, &lanes, &job)[0].departed[n_m], 1);
    // Once the opposing stream ends (last arrival at 59, gone by 59; green of A ends at 50),
    // sneakers: at the yellow (50..54) the left-turner at the head clears.
    let (batch, lanes, job) = one_job(params(), &v, 120, 50, 60);
    let tr = trace(&batch, &lanes, &job);
    assert_eq!(tr[50].departed[n_l], 1, "the blocked left sneaks at the start of yellow");
}

#[test]
fn delay_is_the_area_under_the_queue() {
    for seed in 30..34 {
        let case = random_batch(seed, 2, 2, 200);
        for job in &case.batch.jobs {
            let lanes = &case.lanes[job.table as usize];
            let r = run_job(&case.batch.params, &case.batch.tables, &case.batch.entries, job);
            let tr = trace(&case.batch, lanes, job);
            for l in 0..LANES {
                let area: u32 = tr.iter().map(|s| s.queue[l]).sum();
                assert_eq!(r.delay[l], area, "seed {seed}, lane {l}");
            }
            let max_sqs = tr.iter().map(|s| s.queue.iter().sum::<u32>()).max().unwrap();
            assert_eq!(r.max_sqs, max_sqs);
            for i in 0..APPROACHES {
                let q = |s: &common::Second| s.queue[i * 3] + s.queue[i * 3 + 1] + s.queue[i * 3 + 2];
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
    let n_m = lane_index(0, LANE_M);
    let (batch, _, job) = one_job(params(), &[(n_m, 10, THROUGH)], 120, 60, 30);
    let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
    assert_eq!((r.departed[0], r.delay[n_m]), (1, 0));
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
        let p = PlantParams { saturation_headway: h, ..params() };
        let red = cycle - green_a; // yellow of A, green and yellow of B
        let n = red.div_ceil(a - h);
        assert!(red + n * h <= cycle, "case must be undersaturated");
        let expected = n * red - (a - h) * n * (n - 1) / 2;
        let cycles = 8;
        let n_m = lane_index(0, LANE_M);
        // Arrivals every a seconds starting at the first second of red; cycle divisible by a.
        assert_eq!(cycle % a, 0);
        let v: Vec<_> = (0..cycles * cycle / a).map(|k| (n_m, green_a + k * a, THROUGH)).collect();
        let (batch, _, job) = one_job(p, &v, cycle, green_a, green_a + cycles * cycle);
        let r = run_job(&batch.params, &batch.tables, &batch.entries, &job);
        assert_eq!(r.delay[n_m], cycles * expected, "C={cycle} g={green_a} a={a} h={h}");
    }
}
