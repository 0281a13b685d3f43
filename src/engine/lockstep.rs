//! The CPU plant for many candidates at once: the jobs of one decision share one arrival table
//! and differ only in their plan (or starting state), so up to 32 of them walk the table
//! together, one per SIMD lane. Every per-candidate decision of `plant.rs` (may this lane
//! discharge, may this left go, which lane does this through vehicle join, does the green end)
//! is a mask here; what all candidates of a table share (the table's arrivals of the second,
//! the opposing streams' next arrivals) is worked out once for them. Once candidates of one
//! cycle all run the plans of their later cycles, a second's stage is read back from the cycle
//! before rather than worked out again. The candidates left over from full vectors of several
//! tables share one vector (`Slot`, `TableCursor`): each table's arrivals then reach only its
//! own lanes.
//!
//! The scalar plant stays the reference (and the mirror of `plant.wgsl`): each candidate starts
//! as a scalar `Walk` (its `begin`), and goes back into one to record a cycle and to finish, so
//! those rules have one home. Only the seconds in between are walked here, function by function
//! in the order of `plant.rs`, and the results are the scalar plant's bit for bit
//! (tests/lockstep.rs).
//!
//! One of the plant's three twins (with `plant.rs` and `shaders/plant.wgsl`, tests/twins.rs):
//! each keeps every rule of a second in one file, and so may be longer than the 500 lines of
//! any other file.

use crate::engine::layout::*;
use crate::engine::plant::{
    carries_throughs, drawn_lanes, event_time, lane_l_ordered, lefts_overflow, next_conflict_after,
    pedestrian_time_at, side_phases, Walk,
};
use crate::engine::simd::{Simd, Vectorized};

/// The widest lockstep kernel, in candidates.
const MAX_WIDTH: usize = 32;

/// Most tables whose jobs share one vector (`cpu::run` packs the leftovers of full vectors).
pub(crate) const MAX_SLOTS: usize = 8;

/// Jobs of one table, and where their results go.
pub(crate) struct Slot<'a, 'o> {
    pub(crate) jobs: &'a [Job],
    pub(crate) out: &'o mut [JobResult],
}

/// Up to one vector of jobs alike (`cpu::walks_with`: one horizon, mode and measures), in
/// slots of one table each (one slot only for a field timing, whose signal is its table's).
pub(crate) struct Candidates<'a, 'o> {
    pub(crate) params: &'a PlantParams,
    pub(crate) tables: &'a [ArrivalTable],
    pub(crate) entries: &'a [u32],
    pub(crate) slots: Vec<Slot<'a, 'o>>,
}

impl Vectorized for Candidates<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn run<S: Simd>(self, s: S) {
        let jobs: Vec<&Job> = self.slots.iter().flat_map(|slot| slot.jobs).collect();
        // Idle SIMD lanes walk a copy of the last job (in the last slot); their results are
        // dropped.
        let job_of = |j: usize| jobs[j.min(jobs.len() - 1)];
        let mut walks: Vec<Walk> =
            (0..S::WIDTH).map(|j| Walk::new(self.params, self.tables, self.entries, job_of(j))).collect();
        let firsts: Vec<usize> = self
            .slots
            .iter()
            .scan(0, |lane, slot| {
                *lane += slot.jobs.len();
                Some(*lane - slot.jobs.len())
            })
            .collect();
        // One kernel per combination of the rules a batch may leave out, so that the paper's
        // plant pays nothing for the entry queues and the lost time it does not have.
        let p = self.params;
        match (p.storage.iter().any(|&c| c != UNBOUNDED), p.start_lost != [0; 2] || p.extension != [0; 2]) {
            (false, false) => walk_all::<S, false, false>(s, &mut walks, &firsts, job_of),
            (false, true) => walk_all::<S, false, true>(s, &mut walks, &firsts, job_of),
            (true, false) => walk_all::<S, true, false>(s, &mut walks, &firsts, job_of),
            (true, true) => walk_all::<S, true, true>(s, &mut walks, &firsts, job_of),
        }
        let out = self.slots.into_iter().flat_map(|slot| slot.out.iter_mut());
        for ((w, job), r) in walks.into_iter().zip(jobs).zip(out) {
            *r = w.end(job);
        }
    }
}

/// The candidates' seconds, from their walks' start to their horizon, back into the walks;
/// `firsts`: the lane of each slot's first job.
#[inline(always)]
fn walk_all<'a, S: Simd, const BOUNDED: bool, const LOST: bool>(
    s: S,
    walks: &mut [Walk<'a>],
    firsts: &[usize],
    job_of: impl Fn(usize) -> &'a Job,
) {
    let mut wide = WideWalk::<S, BOUNDED, LOST>::new(s, walks, firsts, job_of);
    for t in 0..wide.horizon {
        wide.second(t, walks);
    }
    if wide.measures & MEASURE_STOPS != 0 {
        for c in &wide.cursors[..wide.tables] {
            for i in 0..APPROACHES {
                wide.stops[i] = s.add_if(c.lanes, wide.stops[i], s.splat(c.admitted[i]));
            }
        }
    }
    if !LOST {
        // Both count from 0 in a job, and every second of green was effective.
        wide.effective_green = wide.green;
    }
    wide.each_word(|v, word| scatter(s, *v, walks, word));
    wide.each_wide_word(|v, word| scatter(s.wide(), *v, walks, word));
}

/// `q * n` for the lanes `n` of a group (at most MOST_GROUP_LANES): sums, as the vectors have
/// no multiplication.
#[inline(always)]
fn times<S: Simd>(s: S, q: S::V, n: u32) -> S::V {
    // A loop, not a fold: a closure would not take the kernel's target features.
    let mut x = s.splat(0);
    for _ in 0..n {
        x = s.add(x, q);
    }
    x
}

/// A vector of wide words (`Simd::Wide`).
type W<S> = <<S as Simd>::Wide as Simd>::V;

/// Where one per-candidate word lives in a scalar walk.
type Word<'a> = dyn for<'w> Fn(&'w mut Walk<'a>) -> &'w mut u32;

/// Lane j of the vector is `word(walks[j])`.
#[inline(always)]
fn gather<'a, S: Simd>(s: S, walks: &mut [Walk<'a>], word: &Word<'a>) -> S::V {
    let mut words = [0; MAX_WIDTH];
    for (x, w) in words.iter_mut().zip(walks) {
        *x = *word(w);
    }
    s.load(&words)
}

/// Lane j of the vector is `f` of `walks[j]`'s table.
#[inline(always)]
fn of_tables<S: Simd>(s: S, walks: &[Walk], f: impl Fn(&ArrivalTable) -> u32) -> S::V {
    let mut words = [0; MAX_WIDTH];
    for (x, w) in words.iter_mut().zip(walks) {
        *x = f(w.table);
    }
    s.load(&words)
}

/// `word(walks[j])` becomes lane j of `v`.
#[inline(always)]
fn scatter<'a, S: Simd>(s: S, v: S::V, walks: &mut [Walk<'a>], word: &Word<'a>) {
    let mut words = [0; MAX_WIDTH];
    s.store(v, &mut words);
    for (x, w) in words.iter().zip(walks) {
        *word(w) = *x;
    }
}

/// Which of a phase's intervals a ring's test looks for (`WideWalk::ring_at`).
#[derive(Clone, Copy)]
enum Shows {
    Green,
    Clearance,
    Either,
}

/// What the signal shows each candidate this second (`plant::Stage`): per NEMA phase
/// (`phase - 1`) green, effective green, and the rest of the intergreen.
#[derive(Clone, Copy)]
struct Stage<M> {
    green: [M; PHASES],
    flow: [M; PHASES],
    clearing: [M; PHASES],
}

/// Per approach, the candidates in which its movements may move this second: throughs and
/// rights, lefts protected, lefts permitted (on effective green), and the sneakers' seconds.
#[derive(Clone, Copy)]
struct Rights<M> {
    through: [M; APPROACHES],
    /// Lefts on their green arrow (protected).
    arrow: [M; APPROACHES],
    permitted: [M; APPROACHES],
    sneak: [M; APPROACHES],
}

/// What the candidates of one table share: its cursors of `Walk` (the next event, each
/// approach's look-ahead into its conflict list, the next pedestrian and their times), and
/// the vehicles each approach admitted, the same for all of them: each stops unless it leaves
/// unstopped, so `stops` counts the unstopped down from 0 and gets these added at the end.
#[derive(Clone, Copy)]
struct TableCursor<'a, M> {
    table: &'a ArrivalTable,
    /// The table's candidates (and the idle lanes, with the last table).
    lanes: M,
    event: u32,
    next: u32,
    pedestrian: u32,
    pedestrian_next: u32,
    conflict: [u32; APPROACHES],
    /// The time of each `conflict`'s arrival, the first after the last second searched (0
    /// before any search): until that second the search would not move on.
    conflict_at: [u32; APPROACHES],
    admitted: [u32; APPROACHES],
}

impl<'a, M: Copy> TableCursor<'a, M> {
    /// The cursors of the slots whose first jobs walk in lanes `firsts`, as their walks began
    /// (the unused ones copies of the last).
    #[inline(always)]
    fn of_slots<S: Simd<M = M>>(
        s: S,
        walks: &[Walk<'a>],
        firsts: &[usize],
    ) -> [TableCursor<'a, M>; MAX_SLOTS] {
        let lane = s.load(&std::array::from_fn::<u32, MAX_WIDTH, _>(|j| j as u32));
        std::array::from_fn(|k| {
            let k = k.min(firsts.len() - 1);
            let (first, end) = (firsts[k], firsts.get(k + 1).copied().unwrap_or(S::WIDTH));
            let c = &walks[first];
            TableCursor {
                table: c.table,
                lanes: s.mandnot(s.lt(lane, s.splat(end as u32)), s.lt(lane, s.splat(first as u32))),
                event: c.event,
                next: c.next,
                pedestrian: c.pedestrian,
                pedestrian_next: c.pedestrian_next,
                conflict: c.conflict,
                conflict_at: [0; APPROACHES],
                admitted: [0; APPROACHES],
            }
        })
    }
}

/// The walk state of `Walk` for up to 32 candidates, one SIMD lane each, and what all of them
/// (or all of a table's) share. `BOUNDED`: some lane's storage is bounded, so entry queues may
/// form (else their rules are skipped). `LOST`: some phase has a start-up lost time or an
/// extension (else effective green is the green shown, and its rules are skipped).
struct WideWalk<'a, S: Simd, const BOUNDED: bool, const LOST: bool> {
    s: S,
    w: S::Wide,
    params: &'a PlantParams,
    entries: &'a [u32],
    /// The first `tables` are the candidates' (held in the walk, not behind a pointer, so that
    /// they stay in registers between vector writes).
    cursors: [TableCursor<'a, S::M>; MAX_SLOTS],
    tables: usize,
    /// Per approach, where each candidate's table lists lane L's movements and the vehicles.
    lane_l_at: [W<S>; APPROACHES],
    vehicles_at: [W<S>; APPROACHES],
    mode: u32,
    /// The `MEASURE_*` bits, of every candidate (`cpu::run` groups by them).
    measures: u32,
    horizon: u32,
    critical_queue: [u32; LANES],
    /// The phases of each barrier side, and of both (`phase_bit` masks): the others never show.
    side_phases: [u32; SIDES],
    phases: u32,
    /// Per lane, the last second in which some candidate's arrival joined it empty (NEVER
    /// before any): only then may a departure be unstopped, so only then is it checked.
    fresh_at: [u32; LANES],
    // PlantState.
    cycle_pos: S::V,
    cycle: S::V,
    plan_green: [S::V; PHASES],
    walk: S::V,
    side: S::V,
    side_pos: S::V,
    ring_interval: [S::V; RINGS],
    ring_pos: [S::V; RINGS],
    ring_gap: [S::V; RINGS],
    queue: [S::V; LANES],
    lefts: [S::V; APPROACHES],
    sneaked: [S::V; APPROACHES],
    cycle_max: [S::V; APPROACHES],
    entry: [S::V; APPROACHES],
    lane_l_lefts: [W<S>; 2 * APPROACHES],
    // Walk.
    head: [S::V; LANES],
    free_at: [W<S>; LANES],
    crossed_at: [W<S>; APPROACHES],
    joined: [S::V; APPROACHES],
    // Job: the plan of cycles that start later, and, under max-pressure, seconds into the
    // side's greens modulo the slot (the scalar plant's `side_pos % slot`, kept as a counter
    // because vectors have no division).
    next_cycle: S::V,
    next_green: [S::V; PHASES],
    slot_pos: S::V,
    /// Under a plan: the cycle of job 0's later cycles, and, once every candidate runs that
    /// cycle under the plan of its later cycles (`plan_repeats`), the stages of one cycle from
    /// the second after (`repeated_plan_stage`), with this second's place among them.
    later_cycle: u32,
    steady: bool,
    stages: Vec<Stage<S::M>>,
    stage_at: u32,
    // JobResult (`cycles` and the cycle records stay in the walks).
    delay: [W<S>; LANES],
    entry_delay: [W<S>; APPROACHES],
    max_queue: [S::V; APPROACHES],
    critical: [S::V; APPROACHES],
    max_sqs: S::V,
    green: [S::V; PHASES],
    effective_green: [S::V; PHASES],
    left_blocked: [S::V; APPROACHES],
    stops: [S::V; APPROACHES],
    lane_changes: [S::V; APPROACHES],
    joined_empty: [S::V; LANES],
    loop_passed_at: [S::V; LANES],
}

impl<'a, S: Simd, const BOUNDED: bool, const LOST: bool> WideWalk<'a, S, BOUNDED, LOST> {
    /// The candidates as their walks began.
    #[inline(always)]
    fn new(
        s: S,
        walks: &mut [Walk<'a>],
        firsts: &[usize],
        job: impl Fn(usize) -> &'a Job,
    ) -> WideWalk<'a, S, BOUNDED, LOST> {
        let zero = s.splat(0);
        let w = s.wide();
        let wide_zero = w.splat(0);
        let w0 = &walks[0];
        let sides = [0, 1].map(|side| side_phases(w0.params, side));
        let mut wide = WideWalk {
            s,
            w,
            params: w0.params,
            entries: w0.entries,
            cursors: TableCursor::of_slots(s, walks, firsts),
            tables: firsts.len(),
            lane_l_at: std::array::from_fn(|i| of_tables(w, walks, |t| t.lane_l[i])),
            vehicles_at: std::array::from_fn(|i| of_tables(w, walks, |t| t.vehicles[i])),
            mode: job(0).mode,
            measures: job(0).measures,
            horizon: job(0).horizon,
            critical_queue: w0.critical_queue,
            side_phases: sides,
            phases: sides[0] | sides[1],
            fresh_at: [NEVER; LANES],
            cycle_pos: zero,
            cycle: zero,
            plan_green: [zero; PHASES],
            walk: zero,
            side: zero,
            side_pos: zero,
            ring_interval: [zero; RINGS],
            ring_pos: [zero; RINGS],
            ring_gap: [zero; RINGS],
            queue: [zero; LANES],
            lefts: [zero; APPROACHES],
            sneaked: [zero; APPROACHES],
            cycle_max: [zero; APPROACHES],
            entry: [zero; APPROACHES],
            lane_l_lefts: [wide_zero; 2 * APPROACHES],
            head: [zero; LANES],
            free_at: [wide_zero; LANES],
            crossed_at: [wide_zero; APPROACHES],
            joined: [zero; APPROACHES],
            next_cycle: zero,
            next_green: [zero; PHASES],
            slot_pos: zero,
            later_cycle: job(0).next_cycle,
            steady: false,
            stages: Vec::new(),
            stage_at: 0,
            delay: [wide_zero; LANES],
            entry_delay: [wide_zero; APPROACHES],
            max_queue: [zero; APPROACHES],
            critical: [zero; APPROACHES],
            max_sqs: zero,
            green: [zero; PHASES],
            effective_green: [zero; PHASES],
            left_blocked: [zero; APPROACHES],
            stops: [zero; APPROACHES],
            lane_changes: [zero; APPROACHES],
            joined_empty: [zero; LANES],
            loop_passed_at: [zero; LANES],
        };
        wide.each_word(|v, word| *v = gather(s, walks, word));
        wide.each_wide_word(|v, word| *v = gather(s.wide(), walks, word));
        let per_job = |f: &dyn Fn(&Job) -> u32| {
            let mut words = [0; MAX_WIDTH];
            for (j, x) in words.iter_mut().enumerate().take(S::WIDTH) {
                *x = f(job(j));
            }
            s.load(&words)
        };
        wide.next_cycle = per_job(&|j| j.next_cycle);
        for p in wide.shown() {
            wide.next_green[p] = per_job(&|j| j.next_green[p]);
        }
        if wide.mode == MODE_MAX_PRESSURE {
            let slot = wide.params.pressure_slot;
            wide.slot_pos = per_job(&|j| j.state.side_pos % slot);
        }
        wide.steady = wide.mode == MODE_PLAN && wide.plan_repeats();
        wide
    }

    /// Every per-candidate word the batch's rules use, with where it lives in a scalar walk;
    /// the words of rules left out stay as the walk began (and are never read).
    #[inline(always)]
    fn each_word(&mut self, mut f: impl FnMut(&mut S::V, &Word<'a>)) {
        let p = self.params;
        let detectors = p.stop_bar_zone[0] != UNBOUNDED || p.advance_at[0] != UNBOUNDED;
        f(&mut self.cycle_pos, &move |w| &mut w.s.cycle_pos);
        f(&mut self.cycle, &move |w| &mut w.s.cycle);
        for p in self.shown() {
            f(&mut self.plan_green[p], &move |w| &mut w.s.green[p]);
        }
        if self.mode != MODE_PLAN {
            f(&mut self.walk, &move |w| &mut w.s.walk);
            f(&mut self.side, &move |w| &mut w.s.side);
            f(&mut self.side_pos, &move |w| &mut w.s.side_pos);
            for r in 0..RINGS {
                f(&mut self.ring_interval[r], &move |w| &mut w.s.ring_interval[r]);
                f(&mut self.ring_pos[r], &move |w| &mut w.s.ring_pos[r]);
                f(&mut self.ring_gap[r], &move |w| &mut w.s.ring_gap[r]);
            }
        }
        f(&mut self.max_sqs, &move |w| &mut w.r.max_sqs);
        for l in 0..LANES {
            f(&mut self.queue[l], &move |w| &mut w.s.queue[l]);
            f(&mut self.head[l], &move |w| &mut w.head[l]);
            f(&mut self.joined_empty[l], &move |w| &mut w.joined_empty[l]);
            if detectors {
                f(&mut self.loop_passed_at[l], &move |w| &mut w.loop_passed_at[l]);
            }
        }
        for i in 0..APPROACHES {
            f(&mut self.lefts[i], &move |w| &mut w.s.lefts[i]);
            f(&mut self.sneaked[i], &move |w| &mut w.s.sneaked[i]);
            f(&mut self.cycle_max[i], &move |w| &mut w.s.cycle_max[i]);
            f(&mut self.max_queue[i], &move |w| &mut w.r.max_queue[i]);
            f(&mut self.critical[i], &move |w| &mut w.r.critical[i]);
            f(&mut self.left_blocked[i], &move |w| &mut w.r.left_blocked[i]);
            f(&mut self.stops[i], &move |w| &mut w.r.stops[i]);
            if BOUNDED {
                f(&mut self.entry[i], &move |w| &mut w.s.entry[i]);
                f(&mut self.joined[i], &move |w| &mut w.joined[i]);
            }
        }
        if p.lane_choice == LANE_CHOICE_CHANGING {
            for i in 0..APPROACHES {
                f(&mut self.lane_changes[i], &move |w| &mut w.r.lane_changes[i]);
            }
        }
        for p in self.shown() {
            f(&mut self.green[p], &move |w| &mut w.r.green[p]);
            f(&mut self.effective_green[p], &move |w| &mut w.r.effective_green[p]);
        }
    }

    /// `each_word` for the wide words.
    #[inline(always)]
    fn each_wide_word(&mut self, mut f: impl FnMut(&mut W<S>, &Word<'a>)) {
        for l in 0..LANES {
            f(&mut self.free_at[l], &move |w| &mut w.free_at[l]);
            f(&mut self.delay[l], &move |w| &mut w.r.delay[l]);
        }
        for i in 0..APPROACHES {
            f(&mut self.crossed_at[i], &move |w| &mut w.crossed_at[i]);
            if BOUNDED {
                f(&mut self.entry_delay[i], &move |w| &mut w.r.entry_delay[i]);
            }
        }
        if lane_l_ordered(self.params) {
            for k in 0..2 * APPROACHES {
                f(&mut self.lane_l_lefts[k], &move |w| &mut w.s.lane_l_lefts[k]);
            }
        }
    }

    /// The phases that show (`phase - 1`).
    #[inline(always)]
    fn shown(&self) -> impl Iterator<Item = usize> {
        let phases = self.phases;
        (0..PHASES).filter(move |p| (phases >> p) & 1 == 1)
    }

    /// `Walk::second`, for all candidates.
    #[inline(always)]
    fn second(&mut self, t: u32, walks: &mut [Walk<'a>]) {
        let stage = if self.mode == MODE_FIELD {
            self.field_stage(self.field_second(t))
        } else {
            self.signal_stage()
        };
        self.admit_arrivals(t);
        if self.mode == MODE_ACTUATED {
            self.admit_pedestrians(t);
        }
        if self.mode == MODE_ACTUATED || self.mode == MODE_MAX_PRESSURE {
            self.read_detectors(t);
        }
        self.discharge(stage, t);
        if self.measures & MEASURE_PER_SECOND != 0 {
            self.measure(stage);
        }
        self.advance_signal(walks, t);
    }

    /// `signal_stage`.
    #[inline(always)]
    fn signal_stage(&mut self) -> Stage<S::M> {
        if self.mode == MODE_PLAN {
            return self.repeated_plan_stage();
        }
        self.ring_stage()
    }

    /// `plan_stage`, read back from the cycle before once the plan repeats (`steady`): the
    /// stage is then a function of the cycle position alone, which comes round every cycle
    /// in every candidate at once (as they share the cycle).
    #[inline(always)]
    fn repeated_plan_stage(&mut self) -> Stage<S::M> {
        if !self.steady {
            return self.plan_stage();
        }
        let at = self.stage_at as usize;
        self.stage_at = if self.stage_at + 1 == self.later_cycle { 0 } else { self.stage_at + 1 };
        if let Some(&stage) = self.stages.get(at) {
            return stage;
        }
        let stage = self.plan_stage();
        self.stages.push(stage);
        stage
    }

    /// Whether every candidate runs job 0's later cycle under the plan of its later cycles
    /// (which `advance_plan` then never changes).
    #[inline(always)]
    fn plan_repeats(&self) -> bool {
        let s = self.s;
        let later = s.splat(self.later_cycle);
        let mut same = s.mand(s.eq(self.cycle, later), s.eq(self.next_cycle, later));
        for p in self.shown() {
            same = s.mand(same, s.eq(self.plan_green[p], self.next_green[p]));
        }
        !s.any(s.mnot(same))
    }

    /// `plant::ring_stage`: each ring's phase in green or intergreen.
    #[inline(always)]
    fn ring_stage(&self) -> Stage<S::M> {
        let s = self.s;
        let side_b = s.nonzero(self.side);
        let mut stage = self.empty_stage();
        for side in 0..SIDES {
            let on = if side == 0 { s.mnot(side_b) } else { side_b };
            for ring in 0..RINGS {
                for k in 0..PHASES_PER_SIDE {
                    let phase = self.params.sequence[sequence_index(ring, side, k)];
                    if phase == NO_PHASE {
                        continue;
                    }
                    let q = (phase - 1) as usize;
                    let at = self.ring_interval[ring];
                    let green = s.mand(on, s.eq(at, s.splat(2 * k as u32)));
                    let clear = s.mand(on, s.eq(at, s.splat(2 * k as u32 + 1)));
                    let (flow, clearing) = self.interval_stage(s.mask(side == 1), green, self.ring_pos[ring]);
                    stage.green[q] = green;
                    stage.flow[q] = s.mand(s.mor(green, clear), flow);
                    stage.clearing[q] = s.mand(clear, clearing);
                }
            }
        }
        stage
    }

    /// The green of ring `ring`'s first place on side `side` from place `k` on whose phase has
    /// a call (`plant::next_green`), and whether there is one.
    #[inline(always)]
    fn next_green(&self, ring: usize, side: usize, k: usize, calls: &[S::M; PHASES]) -> (S::V, S::M) {
        let s = self.s;
        let (mut next, mut any) = (s.splat(AT_BARRIER), s.mask(false));
        for place in (k..PHASES_PER_SIDE).rev() {
            let phase = self.params.sequence[sequence_index(ring, side, place)];
            if phase != NO_PHASE {
                let called = calls[(phase - 1) as usize];
                next = s.select(called, s.splat(2 * place as u32), next);
                any = s.mor(any, called);
            }
        }
        (next, any)
    }

    /// A stage in which nothing shows.
    #[inline(always)]
    fn empty_stage(&self) -> Stage<S::M> {
        let none = [self.s.mask(false); PHASES];
        Stage { green: none, flow: none, clearing: none }
    }

    /// `plant::interval_stage`: of a green (else intergreen) `pos` seconds in on side 2 (else 1), the
    /// candidates discharging as on green and those in the rest of the intergreen.
    #[inline(always)]
    fn interval_stage(&self, side_b: S::M, green: S::M, pos: S::V) -> (S::M, S::M) {
        let s = self.s;
        if !LOST {
            return (green, s.mnot(green));
        }
        let p = self.params;
        let per_side = |v: [u32; 2]| s.select(side_b, s.splat(v[1]), s.splat(v[0]));
        let started = s.mand(green, s.ge(pos, per_side(p.start_lost)));
        let extended = s.mandnot(s.lt(pos, per_side(p.extension)), green);
        let flow = s.mor(started, extended);
        (flow, s.mnot(s.mor(green, flow)))
    }

    /// `plant::side_length` of side 1: where the barrier falls in the cycle in progress.
    #[inline(always)]
    fn side_length(&self) -> S::V {
        let s = self.s;
        let mut longest = s.splat(0);
        for ring in 0..RINGS {
            let mut length = s.splat(0);
            for k in 0..PHASES_PER_SIDE {
                let phase = self.params.sequence[sequence_index(ring, 0, k)];
                if phase != NO_PHASE {
                    let g = self.plan_green[(phase - 1) as usize];
                    length = s.add(length, s.add(g, s.splat(self.params.clearance[0])));
                }
            }
            longest = s.max(longest, length);
        }
        longest
    }

    /// `plan_stage`: each ring's phase in green or intergreen at the cycle position.
    #[inline(always)]
    fn plan_stage(&self) -> Stage<S::M> {
        let s = self.s;
        let p = self.params;
        let barrier = self.side_length();
        let side_b = s.ge(self.cycle_pos, barrier);
        let pos = s.select(side_b, s.sub(self.cycle_pos, barrier), self.cycle_pos);
        let mut stage = self.empty_stage();
        for side in 0..SIDES {
            let on = if side == 0 { s.mnot(side_b) } else { side_b };
            let side_b = s.mask(side == 1);
            for ring in 0..RINGS {
                let mut start = s.splat(0);
                for k in 0..PHASES_PER_SIDE {
                    let phase = p.sequence[sequence_index(ring, side, k)];
                    if phase == NO_PHASE {
                        continue;
                    }
                    let q = (phase - 1) as usize;
                    let g = self.plan_green[q];
                    let end = s.add(start, s.add(g, s.splat(p.clearance[side])));
                    let within = s.mand(on, s.mandnot(s.lt(pos, end), s.lt(pos, start)));
                    let at = s.sub(pos, start);
                    let green = s.lt(at, g);
                    let shown = s.select(green, at, s.sub(at, g));
                    let (flow, clearing) = self.interval_stage(side_b, green, shown);
                    stage.green[q] = s.mand(within, green);
                    stage.flow[q] = s.mand(within, flow);
                    stage.clearing[q] = s.mand(within, clearing);
                    start = end;
                }
            }
        }
        stage
    }

    /// `plant::field_stage`: the same for every candidate (a field timing shows only the
    /// phasing's phases).
    #[inline(always)]
    fn field_stage(&self, word: u32) -> Stage<S::M> {
        let s = self.s;
        let mut stage = self.empty_stage();
        for p in self.shown() {
            let shows = |shift: u32| s.mask((word >> shift) & (1 << p) != 0);
            stage.green[p] = shows(0);
            stage.flow[p] = shows(FIELD_FLOW_SHIFT);
            stage.clearing[p] = shows(FIELD_CLEARING_SHIFT);
        }
        stage
    }

    /// Per approach, what its movements may do (`Walk::discharge`'s tests of the stage).
    #[inline(always)]
    fn rights(&self, stage: &Stage<S::M>) -> Rights<S::M> {
        let s = self.s;
        let p = self.params;
        let any = |bits: &[S::M; PHASES], phases: u32| {
            let mut m = s.mask(false);
            for (q, &b) in bits.iter().enumerate() {
                if (phases >> q) & 1 == 1 {
                    m = s.mor(m, b);
                }
            }
            m
        };
        Rights {
            through: std::array::from_fn(|i| any(&stage.flow, p.through_phases[i])),
            arrow: std::array::from_fn(|i| any(&stage.flow, p.left_protected[i])),
            permitted: std::array::from_fn(|i| any(&stage.flow, p.left_permitted[i])),
            sneak: std::array::from_fn(|i| any(&stage.clearing, p.left_permitted[i])),
        }
    }

    /// `plant::passes_loop`, for lane group `l`'s queues `q`, where there is an advance loop.
    #[inline(always)]
    fn passes_loop(&self, l: usize, q: S::V) -> S::M {
        let s = self.s;
        let p = self.params;
        s.mandnot(s.lt(q, s.splat(p.advance_at[l])), s.lt(q, s.splat(p.stop_bar_zone[l])))
    }

    /// `plant::fewer_per_lane` of lane groups `a` and `b`, queueing `qa` and `qb`.
    #[inline(always)]
    fn fewer_per_lane(&self, a: usize, qa: S::V, b: usize, qb: S::V) -> S::M {
        let s = self.s;
        let p = self.params;
        if p.lanes[b] == 0 {
            return s.mask(true);
        }
        // Groups of as many lanes compare their queues (most groups: one lane each).
        if p.lanes[a] == p.lanes[b] {
            return s.lt(qa, qb);
        }
        s.lt(times(s, qa, p.lanes[b]), times(s, qb, p.lanes[a]))
    }

    /// `plant::may_discharge`, for lane clocks `free_at`.
    #[inline(always)]
    fn may_discharge(&self, free_at: W<S>, t: u32) -> S::M {
        self.w.ge(self.w.splat(t * TICKS_PER_S), free_at)
    }

    /// `plant::next_free`, for lane clocks `free_at`.
    #[inline(always)]
    fn next_free(&self, free_at: W<S>, t: u32, headway: S::V) -> W<S> {
        let w = self.w;
        let now = w.splat(t * TICKS_PER_S);
        let saturated = w.lt(w.sub(now, free_at), w.splat(TICKS_PER_S));
        w.add(w.select(saturated, free_at, now), self.s.widen(headway))
    }

    /// `Walk::head_is_left`, false where lane L is empty.
    #[inline(always)]
    fn head_is_left(&self, i: usize) -> S::M {
        let s = self.s;
        let l = lane_index(i, LANE_L);
        let queued = s.nonzero(self.queue[l]);
        if !carries_throughs(self.params, l) {
            return queued;
        }
        if lane_l_ordered(self.params) {
            let w = self.w;
            return w.nonzero(w.and(self.lane_l_lefts[2 * i], w.splat(1)));
        }
        if self.params.lane_choice != LANE_CHOICE_FIXED {
            return s.mand(queued, s.eq(self.queue[l], self.lefts[i]));
        }
        if !s.any(queued) {
            return queued;
        }
        let w = self.w;
        let at = w.add(self.lane_l_at[i], s.widen(self.head[l]));
        s.mand(queued, w.eq(w.gather(self.entries, at, queued), w.splat(LEFT)))
    }

    /// Per lane group of approach `i`, the candidates whose vehicle `v` joins it: the drawn
    /// lane, else lane L for a left-turner, R for a right-turner and for a through vehicle the
    /// one of `join_lane` (`Walk::join_lane`). Masks, not a branch on the movement: the
    /// movements come at random, and a mispredicted branch cost more than the masks (5 % of the
    /// rule base: docs/benchmarks.md).
    #[inline(always)]
    fn arrival_lanes(&self, i: usize, v: u32) -> [S::M; LANES_PER_APPROACH] {
        let s = self.s;
        if drawn_lanes(self.params) {
            let mut joins = [s.mask(false); LANES_PER_APPROACH];
            joins[vehicle_lane(v)] = s.mask(true);
            return joins;
        }
        let movement = vehicle_movement(v);
        let (left, right) = (s.mask(movement == LEFT), s.mask(movement == RIGHT));
        let through = s.mnot(s.mor(left, right));
        let choice = self.join_lane(i);
        [
            s.mor(left, s.mand(through, choice[LANE_L])),
            s.mand(through, choice[LANE_M]),
            s.mor(right, s.mand(through, choice[LANE_R])),
        ]
    }

    /// Per lane group of approach `i`, the candidates whose through vehicle joins it
    /// (`Walk::join_lane`): of the groups that carry throughs, the one with the fewest
    /// vehicles a lane of M, R and L (L only while no left-turner waits in it), ties in that
    /// order.
    #[inline(always)]
    fn join_lane(&self, i: usize) -> [S::M; LANES_PER_APPROACH] {
        let s = self.s;
        let p = self.params;
        let b = lane_index(i, 0);
        let q = &self.queue[b..][..LANES_PER_APPROACH];
        // No closure here: a closure does not take the kernel's target features, so its
        // vector compares would be calls.
        let (l, m, r) = (b + LANE_L, b + LANE_M, b + LANE_R);
        let r_fewer_than_m = self.fewer_per_lane(r, q[LANE_R], m, q[LANE_M]);
        let to_r = s.mand(s.mask(carries_throughs(p, r)), r_fewer_than_m);
        let l_fewer_than_r = self.fewer_per_lane(l, q[LANE_L], r, q[LANE_R]);
        let l_fewer_than_m = self.fewer_per_lane(l, q[LANE_L], m, q[LANE_M]);
        let fewer_l = s.mor(s.mand(to_r, l_fewer_than_r), s.mandnot(l_fewer_than_m, to_r));
        let shared = s.mask(p.lane_choice == LANE_CHOICE_SHARED);
        let free = s.mor(s.eq(self.lefts[i], s.splat(0)), shared);
        let to_l = s.mand(s.mand(s.mask(carries_throughs(p, b + LANE_L)), free), fewer_l);
        let to_r = s.mandnot(to_r, to_l);
        let to_m = s.mnot(s.mor(to_l, to_r));
        let mut joins = [to_l; LANES_PER_APPROACH];
        joins[LANE_M] = to_m;
        joins[LANE_R] = to_r;
        joins
    }

    /// `Walk::mark_left` for the candidates `joined`, whose left-turner just joined lane L
    /// (at the place before its new length).
    #[inline(always)]
    fn mark_left(&mut self, i: usize, joined: S::M) {
        if !lane_l_ordered(self.params) || !carries_throughs(self.params, lane_index(i, LANE_L)) {
            return;
        }
        let w = self.w;
        let k = w.sub(self.s.widen(self.queue[lane_index(i, LANE_L)]), w.splat(1));
        let one = w.splat(1);
        // A place k < 32 sets a bit of the low word, k >= 32 of the high one (k - 32 wraps for
        // k < 32, and a shift by 32 or more gives 0).
        self.lane_l_lefts[2 * i] = w.add_if(joined, self.lane_l_lefts[2 * i], w.shl_var(one, k));
        let high = w.shl_var(one, w.sub(k, w.splat(32)));
        self.lane_l_lefts[2 * i + 1] = w.add_if(joined, self.lane_l_lefts[2 * i + 1], high);
    }

    /// `Walk::lane_l_moves_up` for the candidates `goes`, each with its own mask `ahead`.
    #[inline(always)]
    fn lane_l_moves_up(&mut self, i: usize, goes: S::M, ahead: W<S>) {
        if !lane_l_ordered(self.params) {
            return;
        }
        let w = self.w;
        let [lo, hi] = [self.lane_l_lefts[2 * i], self.lane_l_lefts[2 * i + 1]];
        // The three parts are disjoint bits, so their sum is their union.
        let behind = w.and(w.shr1(lo), w.sub(w.splat(!0), ahead));
        let moved = w.add(w.add(w.and(lo, ahead), behind), w.shl31(hi));
        self.lane_l_lefts[2 * i] = w.select(goes, moved, lo);
        self.lane_l_lefts[2 * i + 1] = w.select(goes, w.shr1(hi), hi);
    }

    /// `Walk::entry_head`: for the candidates `has` (a non-empty entry queue of approach
    /// `i`), its head vehicle.
    #[inline(always)]
    fn entry_head(&self, i: usize, has: S::M) -> W<S> {
        let w = self.w;
        w.gather(self.entries, w.add(self.vehicles_at[i], self.s.widen(self.joined[i])), has)
    }

    /// The lanes of approach `i` that each candidate's vehicle `v` takes (`Walk::join_lane`),
    /// for the candidates `has`; every candidate's vehicle may differ.
    #[inline(always)]
    fn lanes_of(&self, i: usize, v: W<S>, has: S::M) -> [S::M; LANES_PER_APPROACH] {
        let (s, w) = (self.s, self.w);
        let is =
            |bits: W<S>, mask: u32, value: u32| s.mand(has, w.eq(w.and(bits, w.splat(mask)), w.splat(value)));
        if drawn_lanes(self.params) {
            let lane = |k: usize| is(v, 3 << LANE_SHIFT, (k as u32) << LANE_SHIFT);
            return [lane(LANE_L), lane(LANE_M), lane(LANE_R)];
        }
        let movement = (1 << MOVEMENT_BITS) - 1;
        let (left, right) = (is(v, movement, LEFT), is(v, movement, RIGHT));
        let through = s.mandnot(s.mandnot(has, left), right);
        let choice = self.join_lane(i);
        [
            s.mor(left, s.mand(through, choice[LANE_L])),
            s.mand(through, choice[LANE_M]),
            s.mor(right, s.mand(through, choice[LANE_R])),
        ]
    }

    /// `Walk::has_room` of lane group `l` of approach `i`, for the candidates whose vehicle
    /// is a left-turner in `left`.
    #[inline(always)]
    fn has_room(&self, i: usize, l: usize, left: S::M) -> S::M {
        let s = self.s;
        let p = self.params;
        let mut room = s.lt(self.queue[l], s.splat(p.storage[l]));
        if lefts_overflow(p) && p.entrance[l] == UNBOUNDED {
            room = s.mor(room, left);
        }
        if p.entrance[l] != UNBOUNDED {
            let beside = self.queue[lane_index(i, p.beside[l] as usize)];
            room = s.mandnot(room, s.lt(s.splat(p.entrance[l]), beside));
        }
        room
    }

    /// `Walk::enter_lane` for the candidates `joins[k]` whose vehicle takes lane k of approach
    /// `i` (`left`: those whose vehicle is a left-turner): those whose lane has room join it;
    /// returns who did, per lane.
    #[inline(always)]
    fn enter_lane(
        &mut self,
        i: usize,
        joins: [S::M; LANES_PER_APPROACH],
        left: S::M,
        t: u32,
        arriving: bool,
    ) -> [S::M; LANES_PER_APPROACH] {
        let (s, w) = (self.s, self.w);
        let waits = w.splat(self.horizon - t);
        let mut entered = joins;
        for (lane, joins) in entered.iter_mut().enumerate() {
            // An entry queue's heads often leave a lane's mask empty; an arrival's lanes are
            // walked without the test, which would branch on its random movement.
            if !arriving && !s.any(*joins) {
                continue;
            }
            let l = lane_index(i, lane);
            if BOUNDED {
                *joins = s.mand(*joins, self.has_room(i, l, left));
            }
            self.delay[l] = w.add_if(*joins, self.delay[l], waits);
            if arriving && self.measures & MEASURE_STOPS != 0 {
                // Where the lane was empty, the vehicle may leave unstopped in this second.
                let empty = s.mand(*joins, s.eq(self.queue[l], s.splat(0)));
                if s.any(empty) {
                    self.joined_empty[l] = s.select(empty, s.splat(t), self.joined_empty[l]);
                    self.fresh_at[l] = t;
                }
            }
            if self.params.advance_at[l] != UNBOUNDED {
                let passes = s.mand(*joins, self.passes_loop(l, self.queue[l]));
                self.loop_passed_at[l] = s.select(passes, s.splat(t), self.loop_passed_at[l]);
            }
            self.queue[l] = s.inc_if(*joins, self.queue[l]);
        }
        if BOUNDED {
            let any = s.mor(s.mor(entered[0], entered[1]), entered[2]);
            self.joined[i] = s.inc_if(any, self.joined[i]);
        }
        entered
    }

    /// `Walk::admit_arrivals`: the second's arrivals are the same for all candidates of a
    /// table; the lane a through vehicle joins (under the shortest-queue choice) and whether
    /// its lane has room or its entry queue holds vehicles are each candidate's own, and so are
    /// the heads of the entry queues.
    #[inline(always)]
    fn admit_arrivals(&mut self, t: u32) {
        if BOUNDED {
            for i in 0..APPROACHES {
                self.admit_entry_queue(i, t);
            }
        }
        // One table's arrivals reach every lane: its masks are constants, which the compiler
        // folds into the lane rules (measured 6 % of the kernel).
        if self.tables == 1 {
            self.admit_table_arrivals::<true>(0, t);
        } else {
            for k in 0..self.tables {
                self.admit_table_arrivals::<false>(k, t);
            }
        }
    }

    /// `admit_arrivals` of the table of cursor `k`, into its lanes (`ALL`: every lane).
    #[inline(always)]
    fn admit_table_arrivals<const ALL: bool>(&mut self, k: usize, t: u32) {
        let s = self.s;
        let lanes = if ALL { s.mask(true) } else { self.cursors[k].lanes };
        while self.cursors[k].next <= t {
            let c = &mut self.cursors[k];
            let v = self.entries[(c.table.events + c.event) as usize];
            let i = vehicle_approach(v);
            c.admitted[i] += 1;
            let mut joins = self.arrival_lanes(i, v).map(|m| s.mand(m, lanes));
            if BOUNDED {
                let waiting = s.nonzero(self.entry[i]);
                joins = joins.map(|m| s.mandnot(m, waiting));
            }
            let entered = self.enter_lane(i, joins, s.mask(vehicle_movement(v) == LEFT), t, true);
            if vehicle_movement(v) == LEFT {
                self.lefts[i] = s.inc_if(entered[LANE_L], self.lefts[i]);
                self.mark_left(i, entered[LANE_L]);
            }
            if BOUNDED {
                let queued = s.mandnot(lanes, s.mor(s.mor(entered[0], entered[1]), entered[2]));
                self.entry[i] = s.inc_if(queued, self.entry[i]);
                let w = self.w;
                self.entry_delay[i] = w.add_if(queued, self.entry_delay[i], w.splat(self.horizon - t));
            }
            let c = &mut self.cursors[k];
            c.event += 1;
            c.next = event_time(c.table, self.entries, c.event);
        }
    }

    /// `Walk::admit_entry_queue`.
    #[inline(always)]
    fn admit_entry_queue(&mut self, i: usize, t: u32) {
        let s = self.s;
        loop {
            let has = s.nonzero(self.entry[i]);
            if !s.any(has) {
                return;
            }
            let v = self.entry_head(i, has);
            let lanes = self.lanes_of(i, v, has);
            let w = self.w;
            let left = w.eq(w.and(v, w.splat((1 << MOVEMENT_BITS) - 1)), w.splat(LEFT));
            let entered = self.enter_lane(i, lanes, left, t, false);
            let goes = s.mor(s.mor(entered[0], entered[1]), entered[2]);
            if !s.any(goes) {
                return;
            }
            self.lefts[i] = s.inc_if(s.mand(goes, left), self.lefts[i]);
            self.mark_left(i, s.mand(entered[LANE_L], left));
            self.entry[i] = s.dec_if(goes, self.entry[i]);
            self.entry_delay[i] = w.sub_if(goes, self.entry_delay[i], w.splat(self.horizon - t));
        }
    }

    /// `Walk::admit_pedestrians`: the same pushes for every candidate of a table.
    #[inline(always)]
    fn admit_pedestrians(&mut self, t: u32) {
        let s = self.s;
        for c in &mut self.cursors[..self.tables] {
            while c.pedestrian_next <= t {
                let p = self.entries[(c.table.pedestrians + c.pedestrian) as usize];
                let bit = s.splat(1 << pedestrian_phase(p));
                let unset = s.mandnot(c.lanes, s.nonzero(s.and(self.walk, bit)));
                self.walk = s.add_if(unset, self.walk, bit);
                c.pedestrian += 1;
                c.pedestrian_next = pedestrian_time_at(c.table, self.entries, c.pedestrian);
            }
        }
    }

    /// `Walk::depart` of lane `l`'s head in the candidates `goes`, the lane next free after
    /// `headway`.
    #[inline(always)]
    fn depart(&mut self, l: usize, goes: S::M, headway: S::V, t: u32) {
        let s = self.s;
        if self.fresh_at[l] == t {
            let unstopped = s.mand(goes, s.eq(self.joined_empty[l], s.splat(t)));
            let i = l / LANES_PER_APPROACH;
            self.stops[i] = s.dec_if(unstopped, self.stops[i]);
        }
        self.leave(l, goes, headway, t);
    }

    /// `Walk::leave` of lane `l`'s vehicle in the candidates `goes`, the lane next free after
    /// `headway` (lane L's order and the crossing are their callers').
    #[inline(always)]
    fn leave(&mut self, l: usize, goes: S::M, headway: S::V, t: u32) {
        let (s, w) = (self.s, self.w);
        self.delay[l] = w.sub_if(goes, self.delay[l], w.splat(self.horizon - t));
        self.head[l] = s.inc_if(goes, self.head[l]);
        self.queue[l] = s.dec_if(goes, self.queue[l]);
        self.free_at[l] = w.select(goes, self.next_free(self.free_at[l], t, headway), self.free_at[l]);
    }

    /// `Walk::pass_waiting_left` for the candidates `blocked`; returns those whose through went.
    #[inline(always)]
    fn pass_waiting_left(&mut self, i: usize, blocked: S::M, t: u32) -> S::M {
        let s = self.s;
        let l = lane_index(i, LANE_L);
        let p = self.params;
        if p.lefts_in_junction == 0 || !lane_l_ordered(p) || !carries_throughs(p, l) || !s.any(blocked) {
            return s.mask(false);
        }
        let w = self.w;
        let second = w.nonzero(w.and(self.lane_l_lefts[2 * i], w.splat(2)));
        let goes = s.mand(blocked, s.mandnot(s.lt(s.splat(1), self.queue[l]), second));
        self.leave(l, goes, s.splat(self.params.saturation_headway[l]), t);
        self.lane_l_moves_up(i, goes, w.splat(1));
        self.crossed_at[i] = w.select(goes, w.splat(t + AGE_CAP), self.crossed_at[i]);
        goes
    }

    /// `Walk::change_out_of_lane_l` for the candidates `blocked`.
    #[inline(always)]
    fn change_out_of_lane_l(&mut self, i: usize, blocked: S::M, t: u32) {
        let p = self.params;
        if p.lane_choice != LANE_CHOICE_CHANGING || !carries_throughs(p, lane_index(i, LANE_L)) {
            return;
        }
        let (s, w) = (self.s, self.w);
        let (l, m) = (lane_index(i, LANE_L), lane_index(i, LANE_M));
        let (lo, q) = (self.lane_l_lefts[2 * i], self.queue[l]);
        let through = w.and(w.sub(w.splat(!0), lo), w.add(lo, w.splat(1)));
        // A shift by 32 or more gives 0.
        let within = s.mor(w.lt(through, w.shl_var(w.splat(1), s.widen(q))), s.ge(q, s.splat(32)));
        let mut changes = s.mand(blocked, s.mand(w.nonzero(through), within));
        if BOUNDED {
            changes = s.mand(changes, s.lt(self.queue[m], s.splat(self.params.storage[m])));
        }
        if !s.any(changes) {
            return;
        }
        let waits = w.splat(self.horizon - t);
        self.delay[l] = w.sub_if(changes, self.delay[l], waits);
        self.delay[m] = w.add_if(changes, self.delay[m], waits);
        self.queue[l] = s.dec_if(changes, self.queue[l]);
        self.queue[m] = s.inc_if(changes, self.queue[m]);
        self.lane_changes[i] = s.inc_if(changes, self.lane_changes[i]);
        self.lane_l_moves_up(i, changes, w.sub(through, w.splat(1)));
    }

    /// `Walk::left_blocked` for the candidates `permitted` (approach `i`'s left permitted and
    /// not protected), the opposing throughs on effective green in `opposed`.
    #[inline(always)]
    fn left_blocked(
        &mut self,
        i: usize,
        permitted: S::M,
        opposed: S::M,
        head_left: &[S::M; APPROACHES],
        t: u32,
    ) -> S::M {
        let s = self.s;
        let (l, o) = (lane_index(i, LANE_L), i ^ 2);
        let may_go = s.mand(permitted, s.mand(head_left[i], self.may_discharge(self.free_at[l], t)));
        if !s.any(may_go) {
            return may_go;
        }
        let queued = |lane| s.nonzero(self.queue[lane_index(o, lane)]);
        let waiting = s.mor(s.mor(queued(LANE_M), queued(LANE_R)), s.mandnot(queued(LANE_L), head_left[o]));
        let w = self.w;
        let since = w.sub(w.splat(t + AGE_CAP), self.crossed_at[o]);
        let gap_ok = w.lt(w.splat(self.params.left_gap), since);
        // The opposing stream is the same for every candidate of a table: one search for all
        // of them.
        let mut stream_ok = s.mask(false);
        for c in &mut self.cursors[..self.tables] {
            if c.conflict_at[o] <= t {
                c.conflict_at[o] = next_conflict_after(c.table, self.entries, &mut c.conflict[o], o, t);
            }
            if c.conflict_at[o] >= t + self.params.critical_gap {
                // One table's: a constant, as in `admit_arrivals`.
                stream_ok = if self.tables == 1 { s.mask(true) } else { s.mor(stream_ok, c.lanes) };
            }
        }
        let stream_blocks = s.mand(opposed, s.mor(waiting, s.mnot(stream_ok)));
        let clear = s.mandnot(gap_ok, stream_blocks);
        s.mandnot(may_go, clear)
    }

    /// `Walk::discharge`. An approach none of whose movements may move is skipped.
    #[inline(always)]
    fn discharge(&mut self, stage: Stage<S::M>, t: u32) {
        let s = self.s;
        let rights = self.rights(&stage);
        let active: [S::M; APPROACHES] = std::array::from_fn(|i| {
            s.mor(s.mor(rights.through[i], rights.arrow[i]), s.mor(rights.permitted[i], rights.sneak[i]))
        });
        let head_left: [S::M; APPROACHES] =
            std::array::from_fn(|i| if s.any(active[i]) { self.head_is_left(i) } else { s.mask(false) });
        // Judged on the queues before anyone moves, as in the scalar plant.
        let mut blocked = [s.mask(false); APPROACHES];
        for (i, b) in blocked.iter_mut().enumerate() {
            let permitted = s.mandnot(rights.permitted[i], rights.arrow[i]);
            if s.any(permitted) {
                *b = self.left_blocked(i, permitted, rights.through[i ^ 2], &head_left, t);
            }
        }
        // Written out per approach, not looped: with the approach a constant in each copy, its
        // lanes' words and parameters sit at fixed places (less lost on a loaded host, the same
        // on a quiet one: docs/benchmarks.md); the left-blocked loop above, written out alike, 0.7x.
        const _: () = assert!(APPROACHES == 4);
        macro_rules! discharge_each {
            ($($i:literal),*) => {$(
                if s.any(active[$i]) {
                    self.discharge_approach($i, &rights, blocked[$i], head_left[$i], t);
                    self.change_out_of_lane_l($i, blocked[$i], t);
                }
            )*};
        }
        discharge_each!(0, 1, 2, 3);
    }

    /// Approach `i`'s lanes: on effective green of their movements, or sneakers in the rest of
    /// a permitting phase's intergreen.
    #[inline(always)]
    fn discharge_approach(
        &mut self,
        i: usize,
        rights: &Rights<S::M>,
        blocked: S::M,
        head_left: S::M,
        t: u32,
    ) {
        let s = self.s;
        let (through, arrow) = (rights.through[i], rights.arrow[i]);
        let left = s.mor(arrow, rights.permitted[i]);
        let moving = s.mor(through, left);
        let lane = |k| lane_index(i, k);
        self.sneaked[i] = s.select(moving, s.splat(0), self.sneaked[i]);
        let queued = s.mor(
            s.nonzero(self.queue[lane(LANE_L)]),
            s.nonzero(s.add(self.queue[lane(LANE_M)], self.queue[lane(LANE_R)])),
        );
        let served = s.mor(moving, rights.sneak[i]);
        if !s.any(s.mand(served, queued)) {
            return; // nothing to discharge (and so nothing blocked)
        }
        let yellow = s.mandnot(rights.sneak[i], moving);
        let mut sneaks = s.mask(false);
        if s.any(yellow) {
            sneaks =
                s.mand(s.mand(yellow, head_left), s.lt(self.sneaked[i], s.splat(self.params.sneakers[i])));
            self.sneaked[i] = s.inc_if(sneaks, self.sneaked[i]);
        }
        let may = |l: usize| s.mand(s.nonzero(self.queue[l]), self.may_discharge(self.free_at[l], t));
        let l_goes = s.mor(s.mand(head_left, s.mandnot(left, blocked)), s.mandnot(through, head_left));
        let goes_l = s.mor(s.mand(l_goes, may(lane(LANE_L))), sneaks);
        let goes_m = s.mand(through, may(lane(LANE_M)));
        let goes_r = s.mand(through, may(lane(LANE_R)));
        let left_goes = s.mand(goes_l, head_left);
        let params = self.params;
        let saturation = |l: usize| s.splat(params.saturation_headway[l]);
        let left_headway = s.select(arrow, saturation(lane(LANE_L)), s.splat(params.follow_up[i]));
        self.depart(lane(LANE_L), goes_l, s.select(head_left, left_headway, saturation(lane(LANE_L))), t);
        self.lane_l_moves_up(i, goes_l, self.w.splat(0));
        self.depart(lane(LANE_M), goes_m, saturation(lane(LANE_M)), t);
        self.depart(lane(LANE_R), goes_r, saturation(lane(LANE_R)), t);
        self.lefts[i] = s.dec_if(left_goes, self.lefts[i]);
        let crossing = s.mor(s.mandnot(goes_l, left_goes), s.mor(goes_m, goes_r));
        let w = self.w;
        self.crossed_at[i] = w.select(crossing, w.splat(t + AGE_CAP), self.crossed_at[i]);
        let unblocked = s.mandnot(left, blocked);
        for k in 1..MOST_GROUP_LANES {
            self.discharge_further_lanes(i, k, [through, unblocked, yellow], left_headway, t);
        }
        let passed = self.pass_waiting_left(i, blocked, t);
        self.left_blocked[i] = s.inc_if(s.mandnot(blocked, passed), self.left_blocked[i]);
    }

    /// The `k`-th vehicle of the second (k > 0) of approach `i`'s lane groups with more than
    /// k lanes (`Walk::discharge`'s loop over a group's lanes), for the candidates whose
    /// throughs, unblocked lefts and sneakers may go (`moves`). Only an exclusive group L has
    /// more than one lane, so all its vehicles are left-turners.
    #[inline(always)]
    fn discharge_further_lanes(&mut self, i: usize, k: u32, moves: [S::M; 3], left_headway: S::V, t: u32) {
        let s = self.s;
        let p = self.params;
        let [through, left, yellow] = moves;
        let may = |w: &Self, l: usize| s.mand(s.nonzero(w.queue[l]), w.may_discharge(w.free_at[l], t));
        let l = lane_index(i, LANE_L);
        if p.lanes[l] > k {
            let queued = s.nonzero(self.queue[l]);
            let sneaks = s.mand(s.mand(yellow, queued), s.lt(self.sneaked[i], s.splat(p.sneakers[i])));
            self.sneaked[i] = s.inc_if(sneaks, self.sneaked[i]);
            let goes = s.mor(s.mand(left, may(self, l)), sneaks);
            self.depart(l, goes, left_headway, t);
            self.lane_l_moves_up(i, goes, self.w.splat(0));
            self.lefts[i] = s.dec_if(goes, self.lefts[i]);
        }
        for lane in [LANE_M, LANE_R] {
            let l = lane_index(i, lane);
            if p.lanes[l] > k {
                let goes = s.mand(through, may(self, l));
                self.depart(l, goes, s.splat(p.saturation_headway[l]), t);
                self.crossed_at[i] = self.w.select(goes, self.w.splat(t + AGE_CAP), self.crossed_at[i]);
            }
        }
    }

    /// `Walk::measure`. A lane is critical when its queue exceeds
    /// the detector distance, and the intersection queue (SQS) is the sum of the approaches':
    /// both recomputed here rather than kept up to date as the scalar plant does.
    #[inline(always)]
    fn measure(&mut self, stage: Stage<S::M>) {
        let s = self.s;
        let queued: [S::V; APPROACHES] = std::array::from_fn(|i| {
            let sum = self.approach_queue(i);
            self.max_queue[i] = s.max(self.max_queue[i], sum);
            self.cycle_max[i] = s.max(self.cycle_max[i], sum);
            let beyond = |lane: usize| {
                let l = lane_index(i, lane);
                s.lt(s.splat(self.critical_queue[l]), self.queue[l])
            };
            let critical = s.mor(s.mor(beyond(0), beyond(1)), beyond(2));
            self.critical[i] = s.inc_if(critical, self.critical[i]);
            sum
        });
        let sqs = s.add(s.add(queued[0], queued[1]), s.add(queued[2], queued[3]));
        self.max_sqs = s.max(self.max_sqs, sqs);
        for p in self.shown() {
            self.green[p] = s.inc_if(stage.green[p], self.green[p]);
            // Without lost time in parts effective green is the green shown (`walk_all` copies it).
            if LOST {
                self.effective_green[p] = s.inc_if(stage.flow[p], self.effective_green[p]);
            }
        }
    }

    /// `Walk::approach_queue`.
    #[inline(always)]
    fn approach_queue(&self, i: usize) -> S::V {
        let s = self.s;
        let q = &self.queue[lane_index(i, 0)..][..LANES_PER_APPROACH];
        let lanes = s.add(s.add(q[0], q[1]), q[2]);
        if BOUNDED {
            s.add(lanes, self.entry[i])
        } else {
            lanes
        }
    }

    /// `Walk::lane_seen`: `plant::lane_detected` and one that passed its loop in second `t` (a
    /// wrapped q - advance_at is never selected).
    #[inline(always)]
    fn lane_seen(&self, l: usize, t: u32) -> S::V {
        let s = self.s;
        let p = self.params;
        if p.stop_bar_zone[0] == UNBOUNDED {
            return self.queue[l];
        }
        let (zone, at, len) =
            (s.splat(p.stop_bar_zone[l]), s.splat(p.advance_at[l]), s.splat(p.advance_len[l]));
        let q = self.queue[l];
        let on_zone = s.min(q, zone);
        let to_loop_end = s.add(at, s.min(s.sub(q, at), len));
        let standing = s.select(s.lt(at, q), s.max(on_zone, to_loop_end), on_zone);
        s.inc_if(s.eq(self.loop_passed_at[l], s.splat(t)), standing)
    }

    /// `Walk::phase_seen`.
    #[inline(always)]
    fn phase_seen(&self, t: u32) -> [S::V; PHASE_SLOTS] {
        let s = self.s;
        let p = self.params;
        let mut seen = [s.splat(0); PHASE_SLOTS];
        for l in 0..LANES {
            let phase = p.detector_phase[l] as usize;
            seen[phase] = s.add(seen[phase], self.lane_seen(l, t));
        }
        if p.stop_bar_zone[0] == UNBOUNDED && BOUNDED {
            for i in 0..APPROACHES {
                let phase = p.entry_phase[i] as usize;
                seen[phase] = s.add(seen[phase], self.entry[i]);
            }
        }
        seen
    }

    /// `Walk::calls`, a mask per phase (`phase - 1`).
    #[inline(always)]
    fn calls(&self, seen: &[S::V; PHASE_SLOTS]) -> [S::M; PHASES] {
        let s = self.s;
        let p = self.params;
        let mut calls = [s.mask(false); PHASES];
        for side in 0..SIDES {
            let waits = s.nonzero(s.and(self.walk, s.splat(1 << side)));
            for q in 0..PHASES {
                if (self.side_phases[side] >> q) & 1 == 1 {
                    let walks = if (p.walk_phases >> q) & 1 == 1 { waits } else { s.mask(false) };
                    let recall = s.mask((p.recall >> q) & 1 == 1);
                    calls[q] = s.mor(s.mor(recall, s.nonzero(seen[q + 1])), walks);
                }
            }
        }
        calls
    }

    /// Whether ring `ring` shows phase `phase` at place `k` of side `side` (in `at`: its green,
    /// its clearance, or either).
    #[inline(always)]
    fn ring_at(&self, ring: usize, side: usize, k: usize, at: Shows) -> S::M {
        let s = self.s;
        let on = s.eq(self.side, s.splat(side as u32));
        let interval = self.ring_interval[ring];
        let place = s.splat(2 * k as u32);
        let shows = match at {
            Shows::Green => s.eq(interval, place),
            Shows::Clearance => s.eq(interval, s.add(place, s.splat(1))),
            Shows::Either => s.eq(s.shr1(interval), s.splat(k as u32)),
        };
        s.mand(on, s.mandnot(shows, s.eq(interval, s.splat(AT_BARRIER))))
    }

    /// `Walk::read_detectors`.
    #[inline(always)]
    fn read_detectors(&mut self, t: u32) {
        let s = self.s;
        let seen = self.phase_seen(t);
        for ring in 0..RINGS {
            let mut occupied = s.mask(false);
            for (side, k, phase) in self.places(ring) {
                let here = self.ring_at(ring, side, k, Shows::Either);
                occupied = s.mor(occupied, s.mand(here, s.nonzero(seen[phase as usize])));
            }
            let at_barrier = s.eq(self.ring_interval[ring], s.splat(AT_BARRIER));
            let clear_for = s.min(s.add(self.ring_gap[ring], s.splat(1)), s.splat(AGE_CAP));
            let gap = s.select(occupied, s.splat(0), clear_for);
            self.ring_gap[ring] = s.select(at_barrier, self.ring_gap[ring], gap);
        }
    }

    /// Ring `ring`'s places that hold a phase: (side, place, phase).
    #[inline(always)]
    fn places(&self, ring: usize) -> impl Iterator<Item = (usize, usize, u32)> {
        let sequence = self.params.sequence;
        (0..SIDES).flat_map(move |side| {
            (0..PHASES_PER_SIDE).filter_map(move |k| {
                let phase = sequence[sequence_index(ring, side, k)];
                (phase != NO_PHASE).then_some((side, k, phase))
            })
        })
    }

    /// `Walk::gaps_or_maxes_out` of ring `ring`'s green of `phase` on side `side`.
    #[inline(always)]
    fn gaps_or_maxes_out(&self, ring: usize, side: usize, phase: u32) -> S::M {
        let s = self.s;
        let p = self.params;
        let q = (phase - 1) as usize;
        let pos = self.ring_pos[ring];
        let walks = s.nonzero(s.and(self.walk, s.splat(4 << side)));
        let min_green = s.select(walks, s.splat(p.walk_min_green[q]), s.splat(p.min_green[q]));
        let ends = s.mor(s.ge(self.ring_gap[ring], s.splat(p.passage)), s.ge(pos, s.splat(p.max_green[q])));
        s.mand(s.ge(pos, min_green), ends)
    }

    /// `Walk::greens_end`.
    #[inline(always)]
    fn greens_end(&self, seen: &[S::V; PHASE_SLOTS], calls: &[S::M; PHASES]) -> [S::M; RINGS] {
        let s = self.s;
        let p = self.params;
        let actuated = self.mode == MODE_ACTUATED;
        let at_slot = s.mask(!actuated);
        let at_slot = s.mand(at_slot, s.eq(self.slot_pos, s.splat(0)));
        let side_b = s.nonzero(self.side);
        let across = [self.any_call(1, calls), self.any_call(0, calls)];
        let mut ends = [s.mask(false); RINGS];
        let mut last = [s.mask(false); RINGS];
        let mut ready = s.mask(true);
        let (mut own, mut best) = (s.splat(0), s.splat(0));
        for ring in 0..RINGS {
            let [best_a, best_b] = [0, 1].map(|side| self.best_pressure(ring, side, seen));
            best = s.add(best, s.select(side_b, best_a, best_b));
            let at = self.ring_interval[ring];
            let mut ring_ready = s.eq(at, s.splat(AT_BARRIER));
            for (side, k, phase) in self.places(ring) {
                let here = self.ring_at(ring, side, k, Shows::Green);
                let own_seen = seen[phase as usize];
                own = s.add(own, s.select(here, own_seen, s.splat(0)));
                let (next, later) = self.next_green(ring, side, k + 1, calls);
                let ran_min = s.ge(self.ring_pos[ring], s.splat(p.pressure_min_green[(phase - 1) as usize]));
                let (by_rule, gapped) = if actuated {
                    let out = self.gaps_or_maxes_out(ring, side, phase);
                    (out, s.mand(across[side], out))
                } else {
                    let mut next_seen = s.splat(0);
                    for (side_n, k_n, phase_n) in self.places(ring) {
                        if side_n == side && k_n > k {
                            let goes = s.eq(next, s.splat(2 * k_n as u32));
                            next_seen = s.select(goes, seen[phase_n as usize], next_seen);
                        }
                    }
                    (s.mand(s.mand(at_slot, ran_min), s.lt(own_seen, next_seen)), ran_min)
                };
                let is_last = s.mandnot(here, later);
                ends[ring] = s.mor(ends[ring], s.mand(s.mand(here, later), by_rule));
                if actuated && p.simultaneous_gap_out == 0 {
                    ends[ring] = s.mor(ends[ring], s.mand(is_last, gapped));
                }
                last[ring] = s.mor(last[ring], is_last);
                ring_ready = s.mor(ring_ready, s.mand(is_last, gapped));
            }
            ready = s.mand(ready, ring_ready);
        }
        let crosses = if actuated { ready } else { s.mand(s.mand(ready, at_slot), s.lt(own, best)) };
        for ring in 0..RINGS {
            ends[ring] = s.mor(ends[ring], s.mand(last[ring], crosses));
        }
        ends
    }

    /// `Walk::best_pressure` of ring `ring` on side `side`.
    #[inline(always)]
    fn best_pressure(&self, ring: usize, side: usize, seen: &[S::V; PHASE_SLOTS]) -> S::V {
        let mut best = self.s.splat(0);
        for k in 0..PHASES_PER_SIDE {
            let phase = self.params.sequence[sequence_index(ring, side, k)];
            if phase != NO_PHASE {
                best = self.s.max(best, seen[phase as usize]);
            }
        }
        best
    }

    /// Whether some phase of side `side` has a call.
    #[inline(always)]
    fn any_call(&self, side: usize, calls: &[S::M; PHASES]) -> S::M {
        let mut any = self.s.mask(false);
        for (q, &called) in calls.iter().enumerate() {
            if (self.side_phases[side] >> q) & 1 == 1 {
                any = self.s.mor(any, called);
            }
        }
        any
    }

    /// `Walk::advance_ring`.
    #[inline(always)]
    fn advance_ring(&mut self, ring: usize, green_ends: S::M, calls: &[S::M; PHASES]) {
        let s = self.s;
        let clearance = self.params.clearance;
        let at = self.ring_interval[ring];
        let mut ends = s.mask(false);
        let mut next = at;
        for (side, k, _) in self.places(ring) {
            let green = self.ring_at(ring, side, k, Shows::Green);
            let clear = self.ring_at(ring, side, k, Shows::Clearance);
            let cleared = s.mand(clear, s.ge(self.ring_pos[ring], s.splat(clearance[side])));
            let (after, _) = self.next_green(ring, side, k + 1, calls);
            let to_clearance = if clearance[side] == 0 { after } else { s.splat(2 * k as u32 + 1) };
            next = s.select(s.mand(green, green_ends), to_clearance, next);
            next = s.select(cleared, after, next);
            ends = s.mor(ends, s.mor(s.mand(green, green_ends), cleared));
        }
        self.ring_interval[ring] = next;
        self.ring_pos[ring] = s.select(ends, s.splat(0), self.ring_pos[ring]);
        self.ring_gap[ring] = s.select(ends, s.splat(0), self.ring_gap[ring]);
    }

    /// `Walk::cross_barrier` for the candidates `crossing`; returns those whose cycle ended.
    #[inline(always)]
    fn cross_barrier(&mut self, crossing: S::M, calls: &[S::M; PHASES]) -> S::M {
        let s = self.s;
        let p = self.params;
        let to_b = s.mandnot(crossing, s.nonzero(self.side));
        let zero = s.splat(0);
        self.side = s.select(crossing, s.select(to_b, s.splat(1), zero), self.side);
        self.side_pos = s.select(crossing, zero, self.side_pos);
        self.slot_pos = s.select(crossing, zero, self.slot_pos);
        for ring in 0..RINGS {
            let [entered_a, entered_b] = [0, 1].map(|side| {
                let (called, any) = self.next_green(ring, side, 0, calls);
                let dual = (0..PHASES_PER_SIDE).find(|&k| {
                    let phase = p.sequence[sequence_index(ring, side, k)];
                    phase != NO_PHASE && (p.dual_entry >> (phase - 1)) & 1 == 1
                });
                let dual = dual.map_or(AT_BARRIER, |k| 2 * k as u32);
                s.select(any, called, s.splat(dual))
            });
            let entered = s.select(to_b, entered_b, entered_a);
            self.ring_interval[ring] = s.select(crossing, entered, self.ring_interval[ring]);
            self.ring_pos[ring] = s.select(crossing, zero, self.ring_pos[ring]);
            self.ring_gap[ring] = s.select(crossing, zero, self.ring_gap[ring]);
        }
        self.start_walk(crossing);
        let ended = s.mandnot(crossing, to_b);
        self.cycle_pos = s.select(ended, zero, self.cycle_pos);
        ended
    }

    /// `Walk::advance_plan`; returns the candidates whose cycle ended.
    #[inline(always)]
    fn advance_plan(&mut self) -> S::M {
        let s = self.s;
        self.cycle_pos = s.add(self.cycle_pos, s.splat(1));
        let ended = s.ge(self.cycle_pos, self.cycle);
        self.cycle_pos = s.select(ended, s.splat(0), self.cycle_pos);
        self.cycle = s.select(ended, self.next_cycle, self.cycle);
        for p in self.shown() {
            self.plan_green[p] = s.select(ended, self.next_green[p], self.plan_green[p]);
        }
        if !self.steady && s.any(ended) {
            self.steady = self.plan_repeats();
        }
        ended
    }

    /// `Walk::field_second`: the table's signal in second `t` (a field timing's candidates
    /// are of one table).
    #[inline(always)]
    fn field_second(&self, t: u32) -> u32 {
        self.entries[(self.cursors[0].table.signal + t) as usize]
    }

    /// `Walk::advance_field`; returns the candidates whose cycle ended (all or none).
    #[inline(always)]
    fn advance_field(&mut self, t: u32) -> S::M {
        let s = self.s;
        self.cycle_pos = s.add(self.cycle_pos, s.splat(1));
        let ended = s.mask(self.field_second(t) & FIELD_CYCLE_ENDS != 0);
        self.cycle_pos = s.select(ended, s.splat(0), self.cycle_pos);
        ended
    }

    /// `Walk::advance_rings`; returns the candidates whose cycle ended.
    #[inline(always)]
    fn advance_rings(&mut self, t: u32) -> S::M {
        let s = self.s;
        let one = s.splat(1);
        self.cycle_pos = s.add(self.cycle_pos, one);
        self.side_pos = s.add(self.side_pos, one);
        for ring in 0..RINGS {
            self.ring_pos[ring] = s.add(self.ring_pos[ring], one);
        }
        if self.mode == MODE_MAX_PRESSURE {
            let pos = s.add(self.slot_pos, one);
            self.slot_pos = s.select(s.eq(pos, s.splat(self.params.pressure_slot)), s.splat(0), pos);
        }
        let seen = self.phase_seen(t);
        let calls = self.calls(&seen);
        let ends = self.greens_end(&seen, &calls);
        for (ring, &green_ends) in ends.iter().enumerate() {
            self.advance_ring(ring, green_ends, &calls);
        }
        let mut crossing = s.mask(true);
        for ring in 0..RINGS {
            crossing = s.mand(crossing, s.eq(self.ring_interval[ring], s.splat(AT_BARRIER)));
        }
        if !s.any(crossing) {
            return crossing;
        }
        self.cross_barrier(crossing, &calls)
    }

    /// `Walk::start_walk` for the candidates `crossing` (their side's greens just began).
    #[inline(always)]
    fn start_walk(&mut self, crossing: S::M) {
        let s = self.s;
        for side in 0..SIDES as u32 {
            let starts = s.mand(crossing, s.eq(self.side, s.splat(side)));
            let called = s.nonzero(s.and(self.walk, s.splat(1 << side)));
            let kept = s.and(self.walk, s.splat(!(5 << side)));
            let walk = s.select(called, s.add(kept, s.splat(4 << side)), kept);
            self.walk = s.select(starts, walk, self.walk);
        }
    }

    /// `Walk::advance_signal`: a candidate whose cycle ended records it in its walk.
    #[inline(always)]
    fn advance_signal(&mut self, walks: &mut [Walk<'a>], t: u32) {
        let s = self.s;
        let ended = match self.mode {
            MODE_PLAN => self.advance_plan(),
            MODE_FIELD => self.advance_field(t),
            _ => self.advance_rings(t),
        };
        if !s.any(ended) {
            return;
        }
        let bits = s.bits(ended);
        for i in 0..APPROACHES {
            scatter(s, self.cycle_max[i], walks, &move |w| &mut w.s.cycle_max[i]);
            self.cycle_max[i] = s.select(ended, s.splat(0), self.cycle_max[i]);
        }
        for (j, w) in walks.iter_mut().enumerate() {
            if bits >> j & 1 == 1 {
                w.record_cycle();
            }
        }
    }
}
