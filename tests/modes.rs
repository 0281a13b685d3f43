//! The signal modes that decide in the plant (docs/model.md, "Plan modes"): the fully actuated
//! controller and max-pressure, and the per-cycle queue maxima that every mode records. Each
//! rule is re-derived here from a per-second trace of the job (`common::trace`), not from the
//! plant's code.

mod common;

use common::{one_job, random_batch, trace, Second};
use sifrc::engine::batch::{Batch, Carried};
use sifrc::engine::layout::*;
use sifrc::engine::plant::{run_job, side_phases};

/// Shortest-queue lanes, 4-s yellows, 2-s headways; actuated min 10 s, passage 3 s, max 30 s
/// (A) and 20 s (B); max-pressure slots of 10 s.
fn params() -> PlantParams {
    PlantParams {
        left_gap: 1,
        lane_choice: LANE_CHOICE_SHORTEST,
        critical_gap: 3,
        follow_up: [2 * TICKS_PER_S; APPROACHES],
        min_green: [10; PHASES],
        walk_min_green: [10; PHASES],
        passage: 3,
        // Phases 2 and 6 (A), 4 and 8 (B).
        max_green: [0, 30, 0, 20, 0, 30, 0, 20],
        pressure_slot: 10,
        pressure_min_green: [10; PHASES],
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
    let t = batch.add_queued_table(&Carried::default(), &table, pushes, &[]);
    trace(&batch, &table, &Job { mode, table: t, ..job })
}

/// Each of `intervals`' seconds shows its stage, as (paper phase, green).
fn shows(tr: &[Second], intervals: &[(std::ops::Range<usize>, (u32, bool))]) {
    for (range, stage) in intervals {
        for t in range.clone() {
            let st = tr[t].stage;
            let phase_b = (st.green | st.flow | st.clearing) & (phase_bit(4) | phase_bit(8)) != 0;
            assert_eq!((phase_b as u32, st.green != 0), *stage, "second {t}");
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
    let p = PlantParams { walk_min_green: [10, 10, 10, 25, 10, 10, 10, 25], ..params() };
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

/// The protected-left intersection (phases 1, 2 | 4 and 5, 6 | 8; the major street's lefts in
/// bays on phases 1 and 5) with whole-queue detection and the actuated timing of `params`,
/// gap-out per ring (else simultaneous), starting in the last second of phases 4 and 8's
/// change intervals.
fn protected_job(vehicles: &[(usize, usize, u32, u32)], per_ring: bool) -> (Vec<Second>, PlantParams) {
    let scn = sifrc::model::scenario::Scenario::parse(
        include_str!("../configs/abshar-protected.toml"),
        "abshar-protected.toml",
    )
    .unwrap();
    let base = params();
    let p = PlantParams {
        stop_bar_zone: [UNBOUNDED; LANES],
        storage: [UNBOUNDED; LANES],
        min_green: base.min_green,
        walk_min_green: base.walk_min_green,
        max_green: [40; PHASES],
        passage: base.passage,
        simultaneous_gap_out: !per_ring as u32,
        ..scn.plant_params()
    };
    assert_eq!((p.sequence[0], p.sequence[1], p.sequence[4], p.sequence[5]), (1, 2, 5, 6));
    let (batch, table, job) = one_job(p, vehicles, 120, 56, 120);
    let mut state = job.state;
    (state.side, state.ring_interval, state.ring_pos) = (1, [1, 1], [p.clearance[1] - 1; RINGS]);
    (trace(&batch, &table, &Job { mode: MODE_ACTUATED, state, ..job }), p)
}

#[test]
fn dual_ring_actuated_skips_an_uncalled_left_and_each_ring_meets_the_other_at_the_barrier() {
    // North (phase 2) has throughs until 10 s and two left-turners in its bay (phase 5); south
    // (phase 6) throughs every second until 40 s; south's bay (phase 1) is empty; one vehicle
    // waits on the east (phase 4).
    let mut v: Vec<(usize, usize, u32, u32)> = (0..10).map(|t| (0, LANE_M, t, THROUGH)).collect();
    v.extend([(0, LANE_L, 0, LEFT), (0, LANE_L, 0, LEFT), (1, LANE_M, 0, THROUGH)]);
    v.extend((0..40).map(|t| (2, LANE_M, t, THROUGH)));
    let (tr, p) = protected_job(&v, true);
    let green = |t: usize, phase: u32| tr[t].stage.green & phase_bit(phase) != 0;
    let shown = |t: usize, phase: u32| {
        (tr[t].stage.green | tr[t].stage.flow | tr[t].stage.clearing) & phase_bit(phase) != 0
    };
    // Across the barrier: ring 1 skips phase 1 (no call) for phase 2, ring 2 serves its left.
    assert!(green(1, 2) && green(1, 5) && !shown(1, 1));
    // Phase 5 gaps out at its minimum, and phase 6 follows after the change interval.
    let clearance = p.clearance[0] as usize;
    assert!((1..11).all(|t| green(t, 5)) && !green(11, 5));
    assert!(green(11 + clearance, 6) && !green(10 + clearance, 6));
    // Phase 2 gaps out after north's last through; ring 1 then waits red at the barrier while
    // south's stream holds phase 6.
    let end_2 = (1..120).find(|&t| !green(t, 2)).unwrap();
    assert!(end_2 < 30, "phase 2 ran to {end_2}");
    let red = end_2 + clearance;
    assert!((red..40).all(|t| !shown(t, 1) && !shown(t, 2) && green(t, 6)), "ring 1 waits at the barrier");
    // Both rings cross together: phases 4 and 8 start in the same second.
    let start_4 = (1..120).find(|&t| green(t, 4)).unwrap();
    assert_eq!(Some(start_4), (1..120).find(|&t| green(t, 8)));
    assert!(start_4 > 40 && (start_4 - 1..start_4).all(|t| !green(t, 6)));
    // Simultaneous gap-out keeps phase 2 green until phase 6 is ready too.
    let (tr, _) = protected_job(&v, false);
    let green = |t: usize, phase: u32| tr[t].stage.green & phase_bit(phase) != 0;
    let start_6 = (1..120).find(|&t| green(t, 6)).unwrap();
    let end_6 = (start_6..120).find(|&t| !green(t, 6)).unwrap();
    assert!(end_6 > 40 && (1..end_6).all(|t| green(t, 2)) && !green(end_6, 2), "phase 2 ends with phase 6");
}

/// What the detectors of `phase` saw in this second, of lane group queues `queue`: under
/// whole-queue detection every vehicle of the groups whose detectors call it (and the entry
/// queues it sees); else per lane of a group (whose vehicles spread evenly over its lanes)
/// those on the stop-bar zone, the whole queue up to the advance loop's far end once it
/// reaches the loop, and one more where a vehicle joined between the zone and the loop (it
/// drove over the loop).
fn seen(p: &PlantParams, s: &Second, phase: u32, queue: impl Fn(usize) -> u32) -> u32 {
    let groups = (0..LANES).filter(|&l| p.detector_phase[l] == phase);
    if p.stop_bar_zone[0] == UNBOUNDED {
        let entries = (0..APPROACHES).filter(|&i| p.entry_phase[i] == phase).map(|i| s.end.entry[i]);
        return groups.map(queue).sum::<u32>() + entries.sum::<u32>();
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
    groups.map(lane).sum()
}

/// Whether the detectors of `phase` were occupied in this second: they saw a vehicle after
/// the second's arrivals (queued after departures, or departed).
fn occupied(p: &PlantParams, s: &Second, phase: u32) -> bool {
    seen(p, s, phase, |l| s.queue[l] + s.departed[l]) > 0
}

/// The queue the detectors of `phase` saw at the end of the second, after departures: its
/// pressure.
fn pressure(p: &PlantParams, s: &Second, phase: u32) -> u32 {
    seen(p, s, phase, |l| s.queue[l])
}

/// One ring as the rules see it: the place on the side (None: at the barrier), green or
/// not, seconds into the interval, seconds its phase's detectors have been clear.
#[derive(Clone, Copy, Debug)]
struct Ring {
    place: Option<usize>,
    green: bool,
    elapsed: u32,
    gap: u32,
}

/// The controller as the rules see it, second by second: the barrier side and seconds into
/// it, each ring, the pedestrians' calls and walks.
struct Oracle<'a> {
    p: &'a PlantParams,
    mode: u32,
    side: u32,
    side_pos: u32,
    rings: [Ring; RINGS],
    walk: u32,
}

impl Oracle<'_> {
    fn phase_at(&self, ring: usize, side: u32, k: usize) -> u32 {
        self.p.sequence[sequence_index(ring, side as usize, k)]
    }

    /// What shows: each ring's phase in green or in its change interval, effective green by
    /// the lost-time rule.
    fn check_stage(&self, t: usize, s: &Second) {
        let p = self.p;
        let (mut green, mut shown, mut flow) = (0, 0, 0);
        for (r, ring) in self.rings.iter().enumerate() {
            if let Some(k) = ring.place {
                let bit = phase_bit(self.phase_at(r, self.side, k));
                let side = self.side as usize;
                let effective = if ring.green {
                    ring.elapsed >= p.start_lost[side]
                } else {
                    ring.elapsed < p.extension[side]
                };
                shown |= bit;
                green |= if ring.green { bit } else { 0 };
                flow |= if effective { bit } else { 0 };
            }
        }
        assert_eq!(s.stage.green, green, "second {t}: greens");
        assert_eq!(s.stage.green | s.stage.flow | s.stage.clearing, shown, "second {t}: phases shown");
        assert_eq!(s.stage.flow, flow, "second {t}: effective green");
    }

    /// Whether `phase` has a call, given the pressures after departures.
    fn called(&self, pressures: &[u32], phase: u32) -> bool {
        let p = self.p;
        let side = (0..SIDES as u32).find(|&sd| side_phases(p, sd) & phase_bit(phase) != 0);
        let pedestrian =
            p.walk_phases & phase_bit(phase) != 0 && side.is_some_and(|sd| self.walk & (1 << sd) != 0);
        pressures[phase as usize] > 0 || p.recall & phase_bit(phase) != 0 || pedestrian
    }

    /// Ring `r`'s first place on the side from `from` whose phase has a call.
    fn next_called(&self, pressures: &[u32], r: usize, from: usize) -> Option<usize> {
        (from..PHASES_PER_SIDE).find(|&k| {
            let phase = self.phase_at(r, self.side, k);
            phase != NO_PHASE && self.called(pressures, phase)
        })
    }

    fn gaps_out(&self, ring: &Ring, phase: u32) -> bool {
        let (p, q) = (self.p, (phase - 1) as usize);
        let min = if self.walk & (4 << self.side) != 0 { p.walk_min_green[q] } else { p.min_green[q] };
        ring.elapsed >= min && (ring.gap >= p.passage || ring.elapsed >= p.max_green[q])
    }

    /// Which rings' greens end: a green with a later called phase by the mode's own rule; the
    /// last greens when every ring is ready (or at the barrier), under max-pressure at a slot
    /// boundary the best pair across has more pressure, or each ready one on its own where
    /// gap-out is per ring.
    fn greens_end(&self, pressures: &[u32]) -> [bool; RINGS] {
        let (p, side, actuated) = (self.p, self.side, self.mode == MODE_ACTUATED);
        let across = (1..=PHASES as u32)
            .any(|q| side_phases(p, 1 - side) & phase_bit(q) != 0 && self.called(pressures, q));
        let at_slot = self.side_pos.is_multiple_of(p.pressure_slot.max(1));
        let (mut ends, mut last, mut ready) = ([false; RINGS], [false; RINGS], true);
        let (mut own, mut best) = (0, 0);
        for (r, ring) in self.rings.iter().enumerate() {
            let across_phases =
                (0..PHASES_PER_SIDE).map(|k| self.phase_at(r, 1 - side, k)).filter(|&q| q != NO_PHASE);
            best += across_phases.map(|q| pressures[q as usize]).max().unwrap_or(0);
            let Some(k) = ring.place else { continue };
            if !ring.green {
                ready = false;
                continue;
            }
            let phase = self.phase_at(r, side, k);
            own += pressures[phase as usize];
            let ran_min = ring.elapsed >= p.pressure_min_green[(phase - 1) as usize];
            if let Some(next) = self.next_called(pressures, r, k + 1) {
                ready = false;
                let higher = pressures[self.phase_at(r, side, next) as usize] > pressures[phase as usize];
                ends[r] = if actuated { self.gaps_out(ring, phase) } else { at_slot && ran_min && higher };
            } else {
                last[r] = true;
                let done = if actuated { across && self.gaps_out(ring, phase) } else { ran_min };
                ready &= done;
                ends[r] = actuated && done && p.simultaneous_gap_out == 0;
            }
        }
        let crosses = ready && (actuated || (at_slot && best > own));
        std::array::from_fn(|r| ends[r] || (last[r] && crosses))
    }

    /// A green to its change interval (none of 0 s), a change interval that has lasted to the
    /// ring's next called phase, else the barrier; both rings there cross it, each to its first
    /// called phase there, else its dual-entry one, and the side's walk starts if called.
    fn advance(&mut self, pressures: &[u32], ends: [bool; RINGS]) {
        let p = self.p;
        let clearance = p.clearance[self.side as usize];
        for (r, &green_ends) in ends.iter().enumerate() {
            let ring = self.rings[r];
            let Some(k) = ring.place else { continue };
            let cleared = !ring.green && ring.elapsed >= clearance;
            self.rings[r] = if ring.green && green_ends && clearance > 0 {
                Ring { place: Some(k), green: false, elapsed: 0, gap: 0 }
            } else if (ring.green && green_ends) || cleared {
                Ring { place: self.next_called(pressures, r, k + 1), green: true, elapsed: 0, gap: 0 }
            } else {
                ring
            };
        }
        if self.rings.iter().all(|ring| ring.place.is_none()) {
            self.side = 1 - self.side;
            self.side_pos = 0;
            for r in 0..RINGS {
                let dual = (0..PHASES_PER_SIDE).find(|&k| {
                    let phase = self.phase_at(r, self.side, k);
                    phase != NO_PHASE && p.dual_entry & phase_bit(phase) != 0
                });
                let first = self.next_called(pressures, r, 0);
                self.rings[r] = Ring { place: first.or(dual), green: true, elapsed: 0, gap: 0 };
            }
            let side = self.side;
            self.walk = (self.walk & !(5 << side)) | ((self.walk >> side) & 1) << (2 + side);
        }
    }
}

/// Replays a job's trace against the dual-ring rules of its mode (docs/model.md, "Plan
/// modes"): each ring runs its phases of a barrier side in order, skipping those without a
/// call, each green followed by its change interval; a ring's last green of a side waits for
/// the other ring (simultaneous gap-out) or ends on its own and waits red at the barrier; the
/// rings cross the barrier together, each starting its first called phase there, else its
/// dual-entry one; the pedestrians' calls: a push waits for its side's next greens, which
/// then time the walk's minimum and no others do.
fn check_rules(p: &PlantParams, job: &Job, tr: &[Second], pushes: &[u32]) {
    let st = job.state;
    let rings = std::array::from_fn(|r| {
        let at = st.ring_interval[r];
        let place = (at != AT_BARRIER).then_some(at as usize / 2);
        Ring { place, green: at.is_multiple_of(2), elapsed: st.ring_pos[r], gap: st.ring_gap[r] }
    });
    let mut o = Oracle { p, mode: job.mode, side: st.side, side_pos: st.side_pos, rings, walk: st.walk };
    for (t, s) in tr.iter().enumerate() {
        o.check_stage(t, s);
        if job.mode == MODE_ACTUATED {
            for &push in pushes.iter().filter(|&&push| pedestrian_time(push) == t as u32) {
                o.walk |= 1 << pedestrian_phase(push);
            }
        }
        // Each ring's gap on its own phase's detectors.
        for r in 0..RINGS {
            if let Some(k) = o.rings[r].place {
                let occupied = occupied(p, s, o.phase_at(r, o.side, k));
                o.rings[r].gap = if occupied { 0 } else { (o.rings[r].gap + 1).min(AGE_CAP) };
            }
            o.rings[r].elapsed += 1;
        }
        o.side_pos += 1;
        let pressures: Vec<u32> =
            (0..=PHASES as u32).map(|q| if q == 0 { 0 } else { pressure(p, s, q) }).collect();
        let ends = o.greens_end(&pressures);
        o.advance(&pressures, ends);
        assert_eq!(s.end.walk, o.walk, "second {t}: the pedestrians' calls and walks");
        assert_eq!(s.end.side, o.side, "second {t}: the barrier side");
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
        for job in case.batch.jobs.iter().filter(|j| matches!(j.mode, MODE_ACTUATED | MODE_MAX_PRESSURE)) {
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
