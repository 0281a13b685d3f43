//! Buffer layouts and constants shared by the CPU plant and the WGSL plant, declared once.
//!
//! Every struct here is `#[repr(C)]`, made only of `u32` scalars, `u32` arrays and other
//! structs of this file, so that the same bytes are a valid WGSL storage-buffer struct (stride
//! 4, no implicit padding). The CPU backend reads these structs directly; the GPU backend
//! uploads them with `bytemuck`. `shaders/plant.wgsl` declares the same structs and constants
//! under the same names; `tests/shader_layout.rs` parses the shader with naga and checks every
//! struct it binds (size, field names, offsets, types) and every constant it declares against
//! `MIRRORED` and `SHADER_CONSTANTS` below.

use crate::engine::mirrored::mirrored;
pub use crate::engine::mirrored::{Field, Mirrored};

/// Approaches 1..4 (N, E, S, W) are indices 0..3; approach `i` is opposed by `i ^ 2`.
pub const APPROACHES: usize = 4;
/// Lane groups per approach (the plant's "lanes"): L (its left lanes: a shared left-through
/// lane, the paper's, or 1-2 exclusive left lanes), M (its through lanes), R (its right lanes:
/// a shared through-right lane, the paper's, or 1-2 exclusive right lanes).
pub const LANES_PER_APPROACH: usize = 3;
/// The most lanes of one group (four through lanes).
pub const MOST_GROUP_LANES: u32 = 4;
pub const LANES: usize = APPROACHES * LANES_PER_APPROACH;
pub const LANE_L: usize = 0;
pub const LANE_M: usize = 1;
pub const LANE_R: usize = 2;

/// Movement codes stored in the low bits of a vehicle.
pub const THROUGH: u32 = 0;
pub const LEFT: u32 = 1;
pub const RIGHT: u32 = 2;
/// A vehicle packed into one u32: `time << TIME_SHIFT | approach << APPROACH_SHIFT |
/// lane << LANE_SHIFT | movement`, two bits each (the lane is the one `lane_choice = "fixed"`
/// assigns; the shortest-queue choice ignores it).
pub const MOVEMENT_BITS: u32 = 2;
pub const LANE_SHIFT: u32 = 2;
pub const APPROACH_SHIFT: u32 = 4;
pub const TIME_SHIFT: u32 = 6;

/// `PlantParams::lane_choice`: throughs keep the lane drawn with the arrival, or join the
/// shortest permitted lane on arrival.
pub const LANE_CHOICE_FIXED: u32 = 0;
pub const LANE_CHOICE_SHORTEST: u32 = 1;
/// Throughs take the shortest lane, lane L even behind its left-turners (`"shared"`): lane L's
/// order is then kept in `PlantState::lane_l_lefts`, so its lanes hold at most
/// `SHARED_LANE_STORAGE` vehicles.
pub const LANE_CHOICE_SHARED: u32 = 2;
/// Throughs keep their drawn lane, and the first one behind a blocked left-turner in lane L
/// changes to lane M (`"changing"`): lane L's order is kept as under `"shared"`.
pub const LANE_CHOICE_CHANGING: u32 = 3;
pub const SHARED_LANE_STORAGE: u32 = 64;

/// `Job::mode`: how the signal decides, second by second. A fixed plan runs the job's cycle
/// and split; the actuated controller and max-pressure decide from what the plant's stop-bar
/// detectors see; a field timing replays the signal a real controller showed, second by
/// second from its table (docs/model.md, "Plan modes").
pub const MODE_PLAN: u32 = 0;
pub const MODE_ACTUATED: u32 = 1;
pub const MODE_MAX_PRESSURE: u32 = 2;
pub const MODE_FIELD: u32 = 3;

/// `Job::measures` bits (docs/model.md, "What a job measures"; every job measures its delay):
/// its stops, and what `measure` takes each second (queue maxima, critical and green seconds).
pub const MEASURE_STOPS: u32 = 1;
pub const MEASURE_PER_SECOND: u32 = 2;
/// What a day's plant jobs take (a decision's candidates what their objective reads).
pub const MEASURE_ALL: u32 = MEASURE_STOPS | MEASURE_PER_SECOND;
/// One second of a field timing (`ArrivalTable::signal`, `pack_field_second`): the phases
/// green in bits 0-7, those discharging as on effective green in bits 8-15, those in the rest
/// of their intergreen in bits 16-23, and FIELD_CYCLE_ENDS where a cycle ends with the second.
pub const FIELD_FLOW_SHIFT: u32 = 8;
pub const FIELD_CLEARING_SHIFT: u32 = 16;
pub const FIELD_PHASE_MASK: u32 = 0xff;
pub const FIELD_CYCLE_ENDS: u32 = 1 << 24;
/// NEMA phases 1..8, as the plant indexes them (`phase - 1`), and the ring-barrier sequence
/// `PlantParams::sequence` holds: per ring, per barrier side, two places (leading, lagging).
pub const PHASES: usize = 8;
pub const RINGS: usize = 2;
pub const SIDES: usize = 2;
pub const PHASES_PER_SIDE: usize = 2;
pub const SEQUENCE: usize = RINGS * SIDES * PHASES_PER_SIDE;
/// What each phase's detectors see, indexed by phase (`Walk::phase_seen`): slot 0 gathers
/// the lane groups whose detectors call none.
pub const PHASE_SLOTS: usize = PHASES + 1;
/// `PlantParams::sequence` at a place that holds no phase.
pub const NO_PHASE: u32 = 0;
/// What a ring shows in the actuated and max-pressure modes (`PlantState::ring_interval`):
/// `2 k` the green of its k-th place on the barrier side in progress, `2 k + 1` that phase's
/// clearance (yellow and all-red), AT_BARRIER red, its phases on the side done, waiting for
/// the other ring to reach the barrier.
pub const AT_BARRIER: u32 = 2 * PHASES_PER_SIDE as u32;

/// Cycles whose maximum queues one job records (`JobResult::cycle_queues`); scenario
/// validation keeps a period from holding more. Each cycle takes two words: the maxima of
/// approaches 1 and 2, then 3 and 4, 16 bits each (`pack_cycle_queues`).
pub const CYCLE_SLOTS: usize = 64;
pub const CYCLE_WORDS: usize = 2 * CYCLE_SLOTS;
/// Largest queue a cycle record holds (longer queues are recorded as this).
pub const CYCLE_QUEUE_CAP: u32 = 0xffff;

/// Lane discharge clocks (`Walk::free_at`, `PlantState::wait`) and headways count in
/// hundredths of a second, so that a lane's saturation headway can be 2.36 s while the plant
/// steps whole seconds (each departure is rounded up to the next second, the clock is not).
/// The longest day a scenario may have is 2.7e8 ticks (checked in `limits.rs`).
pub const TICKS_PER_S: u32 = 100;
/// Ages are capped so that a long-idle counter never wraps (WGSL u32 arithmetic wraps silently).
pub const AGE_CAP: u32 = 1 << 20;
/// Sentinel "no further arrival" time.
pub const NEVER: u32 = u32::MAX;
/// `PlantParams::storage` of a lane without a bound (the paper's vertical queue).
pub const UNBOUNDED: u32 = u32::MAX;

/// `Workgroup::table` of a mixed group.
pub const MIXED: u32 = u32::MAX;
/// Jobs per GPU workgroup.
pub const WORKGROUP: u32 = 32;
/// Admission events a GPU workgroup holds in its shared cache, and how few cached events may
/// be left before it refills.
pub const EVENT_CACHE: u32 = 2048;
pub const CACHE_MARGIN: u32 = 256;

/// Every constant that `plant.wgsl` declares, with its value here.
pub const SHADER_CONSTANTS: &[(&str, u32)] = &[
    ("APPROACHES", APPROACHES as u32),
    ("LANES_PER_APPROACH", LANES_PER_APPROACH as u32),
    ("LANES", LANES as u32),
    ("LANE_L", LANE_L as u32),
    ("LANE_M", LANE_M as u32),
    ("LANE_R", LANE_R as u32),
    ("MOST_GROUP_LANES", MOST_GROUP_LANES),
    ("THROUGH", THROUGH),
    ("LEFT", LEFT),
    ("RIGHT", RIGHT),
    ("MOVEMENT_BITS", MOVEMENT_BITS),
    ("LANE_SHIFT", LANE_SHIFT),
    ("APPROACH_SHIFT", APPROACH_SHIFT),
    ("TIME_SHIFT", TIME_SHIFT),
    ("LANE_CHOICE_CHANGING", LANE_CHOICE_CHANGING),
    ("LANE_CHOICE_FIXED", LANE_CHOICE_FIXED),
    ("LANE_CHOICE_SHORTEST", LANE_CHOICE_SHORTEST),
    ("LANE_CHOICE_SHARED", LANE_CHOICE_SHARED),
    ("MODE_PLAN", MODE_PLAN),
    ("MODE_ACTUATED", MODE_ACTUATED),
    ("MODE_MAX_PRESSURE", MODE_MAX_PRESSURE),
    ("MODE_FIELD", MODE_FIELD),
    ("MEASURE_STOPS", MEASURE_STOPS),
    ("MEASURE_PER_SECOND", MEASURE_PER_SECOND),
    ("FIELD_FLOW_SHIFT", FIELD_FLOW_SHIFT),
    ("FIELD_CLEARING_SHIFT", FIELD_CLEARING_SHIFT),
    ("FIELD_PHASE_MASK", FIELD_PHASE_MASK),
    ("FIELD_CYCLE_ENDS", FIELD_CYCLE_ENDS),
    ("PHASES", PHASES as u32),
    ("RINGS", RINGS as u32),
    ("SIDES", SIDES as u32),
    ("PHASES_PER_SIDE", PHASES_PER_SIDE as u32),
    ("SEQUENCE", SEQUENCE as u32),
    ("NO_PHASE", NO_PHASE),
    ("PHASE_SLOTS", PHASE_SLOTS as u32),
    ("AT_BARRIER", AT_BARRIER),
    ("CYCLE_SLOTS", CYCLE_SLOTS as u32),
    ("CYCLE_WORDS", CYCLE_WORDS as u32),
    ("CYCLE_QUEUE_CAP", CYCLE_QUEUE_CAP),
    ("AGE_CAP", AGE_CAP),
    ("TICKS_PER_S", TICKS_PER_S),
    ("NEVER", NEVER),
    ("UNBOUNDED", UNBOUNDED),
    ("MIXED", MIXED),
    ("WORKGROUP", WORKGROUP),
    ("EVENT_CACHE", EVENT_CACHE),
    ("CACHE_MARGIN", CACHE_MARGIN),
];

/// Global index of lane `lane` (LANE_L/M/R) of approach `approach`.
pub const fn lane_index(approach: usize, lane: usize) -> usize {
    approach * LANES_PER_APPROACH + lane
}

/// A set of movements (THROUGH, LEFT, RIGHT) as a mask.
pub const fn movement_bit(movement: u32) -> u32 {
    1 << movement
}

/// Place `k` of ring `ring`'s side `side` in `PlantParams::sequence`.
pub const fn sequence_index(ring: usize, side: usize, k: usize) -> usize {
    (ring * SIDES + side) * PHASES_PER_SIDE + k
}

/// A set of NEMA phases as a mask: bit `phase - 1`.
pub const fn phase_bit(phase: u32) -> u32 {
    1 << (phase - 1)
}

/// One vehicle: the second (from the day's or the job's start) at which it joins the stop-line
/// queue, its approach, the lane a fixed assignment gives it, and its movement.
pub const fn pack_vehicle(time: u32, approach: usize, lane: usize, movement: u32) -> u32 {
    (time << TIME_SHIFT) | ((approach as u32) << APPROACH_SHIFT) | ((lane as u32) << LANE_SHIFT) | movement
}
pub const fn vehicle_time(v: u32) -> u32 {
    v >> TIME_SHIFT
}
pub const fn vehicle_approach(v: u32) -> usize {
    ((v >> APPROACH_SHIFT) & 3) as usize
}
pub const fn vehicle_lane(v: u32) -> usize {
    ((v >> LANE_SHIFT) & 3) as usize
}
pub const fn vehicle_movement(v: u32) -> u32 {
    v & ((1 << MOVEMENT_BITS) - 1)
}
/// One pedestrian's push of the button: the second (from the day's or the job's start) and
/// the phase whose walk it calls.
pub const fn pack_pedestrian(time: u32, phase: u32) -> u32 {
    (time << 1) | phase
}
pub const fn pedestrian_time(p: u32) -> u32 {
    p >> 1
}
pub const fn pedestrian_phase(p: u32) -> u32 {
    p & 1
}
/// One second of a field timing: the phases green, on effective green and clearing
/// (`phase_bit` masks), and whether a cycle ends with it.
pub const fn pack_field_second(green: u32, flow: u32, clearing: u32, cycle_ends: bool) -> u32 {
    let ends = if cycle_ends { FIELD_CYCLE_ENDS } else { 0 };
    green | (flow << FIELD_FLOW_SHIFT) | (clearing << FIELD_CLEARING_SHIFT) | ends
}
/// The same vehicle at another time.
pub const fn retimed(v: u32, time: u32) -> u32 {
    (time << TIME_SHIFT) | (v & ((1 << TIME_SHIFT) - 1))
}

mirrored! {
    /// Plant parameters, one set per batch (read-only storage on the GPU: a uniform would
    /// need its arrays padded to 16 bytes).
    pub struct PlantParams {
        /// The ring-barrier sequence: `sequence[sequence_index(ring, side, k)]` is the k-th
        /// phase ring `ring` runs on barrier side `side` (NO_PHASE: none). The paper's: 2 | 4
        /// in ring 1, 6 | 8 in ring 2 (its phase A is side 0, phase B side 1).
        pub sequence: [u32; SEQUENCE],
        /// Per approach, the phases (`phase_bit` masks) under which its throughs and rights
        /// go, under which its lefts go protected, and under which they go permitted
        /// (yielding to the opposing through and right).
        pub through_phases: [u32; APPROACHES],
        pub left_protected: [u32; APPROACHES],
        pub left_permitted: [u32; APPROACHES],
        /// Per barrier side (every phase on it; the paper's phases A, B): the intergreen after
        /// a green (yellow plus all-red); the start-up lost time l1 (the green's first seconds
        /// discharge nothing); the extension e (the intergreen's first seconds still
        /// discharge as green). The paper's model has l1 = e = 0 and no all-red.
        pub clearance: [u32; 2],
        pub start_lost: [u32; 2],
        pub extension: [u32; 2],
        /// Per lane group (`lane_index`), its lanes (0 to MOST_GROUP_LANES) and the movements
        /// it carries (`movement_bit` masks: none where it has no lanes). Its vehicles spread
        /// evenly over its lanes, and it discharges up to one vehicle a second per lane.
        pub lanes: [u32; LANES],
        pub carries: [u32; LANES],
        /// Each lane group's saturation headway: one lane's over the group's lanes, in ticks
        /// (TICKS_PER_S, to the nearest).
        pub saturation_headway: [u32; LANES],
        pub left_gap: u32,
        /// Per approach, the left-turners that clear in the rest of a permitting phase's
        /// intergreen (the sneakers of each of its left lanes).
        pub sneakers: [u32; APPROACHES],
        /// Left-turners of an approach that wait for their gap inside the junction (0 or 1)
        /// rather than at the stop line: behind one, lane L's throughs go on (ordered lane L).
        pub lefts_in_junction: u32,
        pub vehicle_spacing: u32,
        pub detector_distance: u32,
        /// LANE_CHOICE_FIXED, LANE_CHOICE_SHORTEST, LANE_CHOICE_SHARED or LANE_CHOICE_CHANGING.
        pub lane_choice: u32,
        /// A permissive left goes only if no opposing through/right vehicle reaches the stop
        /// line within this many seconds (0: no look ahead).
        pub critical_gap: u32,
        /// Per approach, the headway after a permitted left-turner leaves its lane group L
        /// (instead of the saturation headway): the follow-up over the group's lanes, in ticks.
        pub follow_up: [u32; APPROACHES],
        /// Actuated and max-pressure modes: the phase each lane group's detectors call
        /// (NO_PHASE: none), and under whole-queue detection the phase that sees each
        /// approach's entry queue.
        pub detector_phase: [u32; LANES],
        pub entry_phase: [u32; APPROACHES],
        /// Actuated mode, per phase (`phase - 1`): minimum green, the minimum when its side's
        /// green times the walk (a pedestrian called it), maximum green; passage time (a green
        /// ends this long after its detectors were last occupied).
        pub min_green: [u32; PHASES],
        pub walk_min_green: [u32; PHASES],
        pub max_green: [u32; PHASES],
        pub passage: u32,
        /// Actuated mode, phase masks: on recall (a call always), served on entry to its side
        /// when its ring has no call there (dual entry), called by a pedestrian waiting for
        /// its side (the walk phases). 1: the rings' last greens of a side gap out together
        /// (simultaneous gap-out); 0: each ring's on its own, then waiting at the barrier.
        pub recall: u32,
        pub dual_entry: u32,
        pub walk_phases: u32,
        pub simultaneous_gap_out: u32,
        /// Max-pressure mode: the slot (from the start of a barrier side's greens) at whose
        /// boundaries it decides, and each phase's shortest green.
        pub pressure_slot: u32,
        pub pressure_min_green: [u32; PHASES],
        /// Vehicles each lane group holds (its lanes times their length, the approach's or
        /// the bay's, over the jam spacing; UNBOUNDED: no bound). An arrival whose group is
        /// full waits upstream in its approach's entry queue and holds the vehicles behind it
        /// there: a left-turner at a full bay stands in the through lane at its entrance.
        pub storage: [u32; LANES],
        /// A turn bay's entrance: a vehicle enters group l only while the group beside the
        /// entrance (`beside[l]`, of the same approach) queues at most `entrance[l]` (the
        /// bay's vehicles per lane times that group's lanes); a longer queue covers the
        /// entrance. UNBOUNDED: not a bay.
        pub beside: [u32; LANES],
        pub entrance: [u32; LANES],
        /// What the actuated and max-pressure controllers' detectors see, per lane group in
        /// queue positions from the stop line (a group of n lanes counts n vehicles a
        /// position): the stop-bar presence zone covers the first `stop_bar_zone`
        /// (UNBOUNDED: whole-queue detection, the paper's), the advance loop `advance_len`
        /// from position `advance_at` (UNBOUNDED: none).
        pub stop_bar_zone: [u32; LANES],
        pub advance_at: [u32; LANES],
        pub advance_len: [u32; LANES],
    }
}

mirrored! {
    /// Where one arrival table sits in the batch's flat `entries` buffer, which holds, per
    /// table: per approach the arrival times of its through and right vehicles (the stream
    /// that opposing lefts must gap), each ended by NEVER, from `conflicts[i]`; under
    /// `lane_choice = "fixed"` per approach the movements of the vehicles of lane L in queue
    /// order (those queued at the job start first), from `lane_l[i]`; where some lane's
    /// storage is bounded, per approach its vehicles in arrival order, those waiting in its
    /// entry queue at the job start first, from `vehicles[i]` (the entry queue's head is the
    /// first that has not joined a lane); and the vehicles of all approaches merged in time
    /// order, `entries[events .. events + events_len]`, so that a job finds each second's
    /// arrivals with one comparison; the pedestrians' button pushes in time order (actuated
    /// mode), `entries[pedestrians .. pedestrians + pedestrians_len]`; under MODE_FIELD the
    /// signal shown in each second `t` of the job, `entries[signal + t]` (`pack_field_second`,
    /// `signal_len` of them).
    pub struct ArrivalTable {
        pub conflicts: [u32; APPROACHES],
        pub lane_l: [u32; APPROACHES],
        pub vehicles: [u32; APPROACHES],
        pub events: u32,
        pub events_len: u32,
        pub pedestrians: u32,
        pub pedestrians_len: u32,
        pub signal: u32,
        pub signal_len: u32,
    }
}

mirrored! {
    /// Everything the plant carries from one second to the next (and one job to the next).
    /// Lane L holds its through vehicles ahead of its left-turners under the shortest-queue
    /// choice (no through joins behind a waiting left), so `lefts` says what its head is;
    /// under the fixed assignment the table lists lane L's movements.
    pub struct PlantState {
        /// Seconds into the cycle in progress.
        pub cycle_pos: u32,
        /// Cycle length and each phase's green (`green[phase - 1]`) of the cycle in progress.
        pub cycle: u32,
        pub green: [u32; PHASES],
        /// Actuated mode, per barrier side s: bit s, a pedestrian waits for its walk; bit
        /// 2 + s, its greens in progress time the walk.
        pub walk: u32,
        pub queue: [u32; LANES],
        /// Left-turners queued in lane L, per approach.
        pub lefts: [u32; APPROACHES],
        /// Ticks (TICKS_PER_S) from the job start until the lane may discharge again (0: at
        /// once).
        pub wait: [u32; LANES],
        /// Seconds from the approach's last through/right crossing to the job start (capped).
        pub cross_age: [u32; APPROACHES],
        /// Sneakers already cleared in the current yellow, per approach.
        pub sneaked: [u32; APPROACHES],
        /// Actuated and max-pressure modes: the barrier side in progress and seconds since
        /// its greens began; per ring the interval it shows (AT_BARRIER), seconds into it, and
        /// seconds since its phase's detectors were last occupied (capped at AGE_CAP).
        pub side: u32,
        pub side_pos: u32,
        pub ring_interval: [u32; RINGS],
        pub ring_pos: [u32; RINGS],
        pub ring_gap: [u32; RINGS],
        /// Largest approach queues so far in the cycle in progress.
        pub cycle_max: [u32; APPROACHES],
        /// Vehicles waiting upstream of each approach's full lanes (its entry queue).
        pub entry: [u32; APPROACHES],
        /// Under the shared and changing lane choices, approach i's lane L in words 2i (its first 32 places
        /// from the stop line) and 2i + 1 (the next 32): bit k set, the k-th is a left-turner.
        pub lane_l_lefts: [u32; 2 * APPROACHES],
    }
}

mirrored! {
    /// One job: simulate `horizon` seconds from `state` over arrival table `table`. Under
    /// `MODE_PLAN` the cycle in progress keeps its plan and every cycle that starts later runs
    /// `(next_cycle, next_green)`; the other modes decide as they go.
    pub struct Job {
        pub table: u32,
        pub horizon: u32,
        pub next_cycle: u32,
        pub next_green: [u32; PHASES],
        pub mode: u32,
        /// `MEASURE_*` bits.
        pub measures: u32,
        pub state: PlantState,
    }
}

mirrored! {
    /// What one job measured, and where it left the plant.
    pub struct JobResult {
        /// Area under each lane's queue curve, veh·s, and under each approach's entry queue.
        pub delay: [u32; LANES],
        pub entry_delay: [u32; APPROACHES],
        /// Largest approach queue (sum of its three lanes) seen after departures.
        pub max_queue: [u32; APPROACHES],
        /// Vehicles that joined (FIR) and left (FOR) each approach during the job.
        pub arrived: [u32; APPROACHES],
        pub departed: [u32; APPROACHES],
        /// Vehicles that left each lane (their sum per approach is `departed`).
        pub lane_departed: [u32; LANES],
        /// Seconds in which some lane of the approach was longer than the detector distance.
        pub critical: [u32; APPROACHES],
        /// Largest intersection queue (SQS).
        pub max_sqs: u32,
        /// Cycles that ended in the job (a cycle runs from one start of phase A's green to
        /// the next), the first CYCLE_SLOTS of them with their maximum approach queues.
        pub cycles: u32,
        pub cycle_queues: [u32; CYCLE_WORDS],
        /// Seconds of green shown to each phase (`green[phase - 1]`), and of effective green
        /// (the green after its start-up lost time, and the extension into the yellow).
        pub green: [u32; PHASES],
        pub effective_green: [u32; PHASES],
        /// Seconds of green in which the left-turner at the head of the approach's lane L
        /// could have gone by its headway but found no gap, blocking the lane: capacity lost.
        pub left_blocked: [u32; APPROACHES],
        /// Vehicles that stopped, each once: all that joined the approach but those that left
        /// in the second they arrived.
        pub stops: [u32; APPROACHES],
        /// Through vehicles that changed out of the approach's lane L (`"changing"`).
        pub lane_changes: [u32; APPROACHES],
        /// Seconds simulated: the horizon. The shader counts them, so that a GPU that ended its
        /// loops early shows it (llvmpipe ends a shader's loops after 65,535 iterations in all).
        pub seconds: u32,
        pub end: PlantState,
    }
}

impl JobResult {
    /// Delay of the approach's lanes and of its entry queue.
    pub fn approach_delay(&self, approach: usize) -> u64 {
        let lanes = &self.delay[approach * LANES_PER_APPROACH..][..LANES_PER_APPROACH];
        lanes.iter().map(|&d| d as u64).sum::<u64>() + self.entry_delay[approach] as u64
    }
    pub fn total_delay(&self) -> u64 {
        (0..APPROACHES).map(|i| self.approach_delay(i)).sum()
    }
    /// Maximum queue of each approach in each recorded cycle.
    pub fn cycle_maxima(&self) -> impl Iterator<Item = [u32; APPROACHES]> + '_ {
        let recorded = (self.cycles as usize).min(CYCLE_SLOTS);
        self.cycle_queues[..2 * recorded].chunks(2).map(|w| unpack_cycle_queues(w[0], w[1]))
    }
}

/// A cycle's maximum approach queues, as `JobResult::cycle_queues` holds them.
pub fn pack_cycle_queues(q: [u32; APPROACHES]) -> [u32; 2] {
    let c = q.map(|x| x.min(CYCLE_QUEUE_CAP));
    [c[0] | (c[1] << 16), c[2] | (c[3] << 16)]
}
pub const fn unpack_cycle_queues(lo: u32, hi: u32) -> [u32; APPROACHES] {
    [lo & 0xffff, lo >> 16, hi & 0xffff, hi >> 16]
}

mirrored! {
    /// GPU only: the jobs of one workgroup. A group of one table holds the dispatch's jobs
    /// `first .. first + count`, all reading the dispatch's table `table`, and `horizon` is the
    /// longest of their horizons (the first job's); the workgroup streams that table's events
    /// through its cache. A mixed group (`table == MIXED`) gathers jobs that their tables leave
    /// over (fewer than a workgroup), so that no invocation idles: its jobs are
    /// `slots[first .. first + count]`, each reading its own table without the cache. Jobs keep
    /// the batch's table numbers, so the dispatch's table of a job is `Job::table - table_base`.
    pub struct Workgroup {
        pub first: u32,
        pub count: u32,
        pub table: u32,
        pub horizon: u32,
        pub table_base: u32,
    }
}

/// Every struct the shader binds.
pub const MIRRORED: [Mirrored; 6] = [
    PlantParams::MIRRORED,
    ArrivalTable::MIRRORED,
    PlantState::MIRRORED,
    Job::MIRRORED,
    JobResult::MIRRORED,
    Workgroup::MIRRORED,
];
