// The intersection plant on the GPU: one invocation per job. This is the WGSL twin of
// src/engine/plant.rs: the same functions, in the same order, with the same names; one of the
// plant's three twins (with the lockstep kernel, tests/twins.rs), each keeping every rule of a
// second in one file, and so longer than the 500 lines of any other file. The buffer
// structs and constants are those of src/engine/layout.rs, under the same names (all u32, so storage
// layout = repr(C)); tests/shader_layout.rs checks them against it with naga.
//
// WGSL differs from Rust where it matters here:
// - no 64-bit integers: every sum is u32; the delay running sum wraps modulo 2^32 exactly as
//   the Rust side's wrapping_add/wrapping_sub do, and its final value fits;
// - u32 arithmetic wraps silently (Rust's release builds wrap too, debug builds would panic):
//   the plant never relies on wrapping except in the delay sum above, and ages are capped;
// - division by zero yields the dividend instead of panicking: the divisions are by
//   LANES_PER_APPROACH and by vehicle_spacing, which scenario validation keeps >= 1;
// - shifts take the shift count modulo 32; ours are at most TIME_SHIFT (6);
// - there is no saturating_sub: select() spells it out.
//
// Candidates of one decision share one arrival table. A workgroup takes jobs of one table
// (the host groups them), so the admission events, identical for all of them, are streamed
// once into workgroup memory and read from there by every invocation. The few jobs a table
// leaves over go to mixed workgroups, whose invocations read their own tables from storage.

const APPROACHES: u32 = 4u;
const LANES_PER_APPROACH: u32 = 3u;
const LANES: u32 = 12u;
const LANE_L: u32 = 0u;
const LANE_M: u32 = 1u;
const LANE_R: u32 = 2u;
const MOST_GROUP_LANES: u32 = 4u;
const THROUGH: u32 = 0u;
const LEFT: u32 = 1u;
const RIGHT: u32 = 2u;
const MOVEMENT_BITS: u32 = 2u;
const LANE_SHIFT: u32 = 2u;
const APPROACH_SHIFT: u32 = 4u;
const TIME_SHIFT: u32 = 6u;
const LANE_CHOICE_FIXED: u32 = 0u;
const LANE_CHOICE_SHORTEST: u32 = 1u;
const LANE_CHOICE_SHARED: u32 = 2u;
const LANE_CHOICE_CHANGING: u32 = 3u;
const MODE_PLAN: u32 = 0u;
const MODE_ACTUATED: u32 = 1u;
const MODE_MAX_PRESSURE: u32 = 2u;
const MODE_FIELD: u32 = 3u;
const MEASURE_STOPS: u32 = 1u;
const MEASURE_PER_SECOND: u32 = 2u;
const FIELD_FLOW_SHIFT: u32 = 8u;
const FIELD_CLEARING_SHIFT: u32 = 16u;
const FIELD_PHASE_MASK: u32 = 0xffu;
const FIELD_CYCLE_ENDS: u32 = 0x1000000u; // 1 << 24
const PHASES: u32 = 8u;
const RINGS: u32 = 2u;
const SIDES: u32 = 2u;
const PHASES_PER_SIDE: u32 = 2u;
const SEQUENCE: u32 = 8u;
const NO_PHASE: u32 = 0u;
const PHASE_SLOTS: u32 = 9u;
const AT_BARRIER: u32 = 4u;
const CYCLE_SLOTS: u32 = 64u;
const CYCLE_WORDS: u32 = 128u;
const CYCLE_QUEUE_CAP: u32 = 0xffffu;
const AGE_CAP: u32 = 1048576u; // 1 << 20
// Ticks of the lane discharge clocks and headways per second.
const TICKS_PER_S: u32 = 100u;
const NEVER: u32 = 0xffffffffu;
const UNBOUNDED: u32 = 0xffffffffu;
const MIXED: u32 = 0xffffffffu;

const WORKGROUP: u32 = 32u;
const EVENT_CACHE: u32 = 2048u;
// Refill the event cache when fewer than this many cached events are left.
const CACHE_MARGIN: u32 = 256u;

struct PlantParams {
    sequence: array<u32, SEQUENCE>,
    through_phases: array<u32, APPROACHES>,
    left_protected: array<u32, APPROACHES>,
    left_permitted: array<u32, APPROACHES>,
    clearance: array<u32, 2>,
    start_lost: array<u32, 2>,
    extension: array<u32, 2>,
    lanes: array<u32, LANES>,
    carries: array<u32, LANES>,
    saturation_headway: array<u32, LANES>,
    left_gap: u32,
    sneakers: array<u32, APPROACHES>,
    lefts_in_junction: u32,
    vehicle_spacing: u32,
    detector_distance: u32,
    lane_choice: u32,
    critical_gap: u32,
    follow_up: array<u32, APPROACHES>,
    detector_phase: array<u32, LANES>,
    entry_phase: array<u32, APPROACHES>,
    min_green: array<u32, PHASES>,
    walk_min_green: array<u32, PHASES>,
    max_green: array<u32, PHASES>,
    passage: u32,
    recall: u32,
    dual_entry: u32,
    walk_phases: u32,
    simultaneous_gap_out: u32,
    pressure_slot: u32,
    pressure_min_green: array<u32, PHASES>,
    storage: array<u32, LANES>,
    beside: array<u32, LANES>,
    entrance: array<u32, LANES>,
    stop_bar_zone: array<u32, LANES>,
    advance_at: array<u32, LANES>,
    advance_len: array<u32, LANES>,
}

struct ArrivalTable {
    conflicts: array<u32, APPROACHES>,
    lane_l: array<u32, APPROACHES>,
    vehicles: array<u32, APPROACHES>,
    events: u32,
    events_len: u32,
    pedestrians: u32,
    pedestrians_len: u32,
    signal: u32,
    signal_len: u32,
}

struct PlantState {
    cycle_pos: u32,
    cycle: u32,
    green: array<u32, PHASES>,
    walk: u32,
    queue: array<u32, LANES>,
    lefts: array<u32, APPROACHES>,
    wait: array<u32, LANES>,
    cross_age: array<u32, APPROACHES>,
    sneaked: array<u32, APPROACHES>,
    side: u32,
    side_pos: u32,
    ring_interval: array<u32, RINGS>,
    ring_pos: array<u32, RINGS>,
    ring_gap: array<u32, RINGS>,
    cycle_max: array<u32, APPROACHES>,
    entry: array<u32, APPROACHES>,
    lane_l_lefts: array<u32, 8>,
}

struct Job {
    table: u32,
    horizon: u32,
    next_cycle: u32,
    next_green: array<u32, PHASES>,
    mode: u32,
    measures: u32,
    state: PlantState,
}

struct JobResult {
    delay: array<u32, LANES>,
    entry_delay: array<u32, APPROACHES>,
    max_queue: array<u32, APPROACHES>,
    arrived: array<u32, APPROACHES>,
    departed: array<u32, APPROACHES>,
    lane_departed: array<u32, LANES>,
    critical: array<u32, APPROACHES>,
    max_sqs: u32,
    cycles: u32,
    cycle_queues: array<u32, CYCLE_WORDS>,
    green: array<u32, PHASES>,
    effective_green: array<u32, PHASES>,
    left_blocked: array<u32, APPROACHES>,
    stops: array<u32, APPROACHES>,
    lane_changes: array<u32, APPROACHES>,
    seconds: u32,
    end: PlantState,
}

// As layout::Workgroup: jobs jobs[first .. first + count] share table `table` (the first has the
// longest horizon), or, in a mixed group (table == MIXED), jobs jobs[slots[first + k]] each
// read their own table, jobs[..].table - table_base.
struct Workgroup {
    first: u32,
    count: u32,
    table: u32,
    horizon: u32,
    table_base: u32,
}

@group(0) @binding(0) var<storage, read> params: PlantParams;
@group(0) @binding(1) var<storage, read> tables: array<ArrivalTable>;
@group(0) @binding(2) var<storage, read> entries: array<u32>;
@group(0) @binding(3) var<storage, read> jobs: array<Job>;
@group(0) @binding(4) var<storage, read> groups: array<Workgroup>;
@group(0) @binding(5) var<storage, read_write> results: array<JobResult>;
@group(0) @binding(6) var<storage, read> slots: array<u32>;

var<workgroup> cache: array<u32, EVENT_CACHE>;
var<workgroup> wg_cursor: u32;

// The Walk of src/engine/plant.rs, one per invocation.
var<private> table: ArrivalTable;
var<private> s: PlantState;
var<private> measures: u32;
var<private> head: array<u32, LANES>;
var<private> event: u32;
var<private> next: u32;
var<private> conflict: array<u32, APPROACHES>;
var<private> free_at: array<u32, LANES>;
var<private> crossed_at: array<u32, APPROACHES>;
var<private> sqs: u32;
var<private> critical_lanes: array<u32, APPROACHES>;
var<private> critical_queue: array<u32, LANES>;
var<private> joined_empty: array<u32, LANES>;
var<private> joined: array<u32, APPROACHES>;
var<private> loop_passed_at: array<u32, LANES>;
var<private> pedestrian: u32;
var<private> pedestrian_next: u32;
var<private> r: JobResult;
// First event index held in `cache` (the same in every invocation of the workgroup).
var<private> cache_base: u32;

fn lane_index(approach: u32, lane: u32) -> u32 {
    return approach * LANES_PER_APPROACH + lane;
}

fn vehicle_time(v: u32) -> u32 {
    return v >> TIME_SHIFT;
}

fn vehicle_approach(v: u32) -> u32 {
    return (v >> APPROACH_SHIFT) & 3u;
}

fn vehicle_lane(v: u32) -> u32 {
    return (v >> LANE_SHIFT) & 3u;
}

fn vehicle_movement(v: u32) -> u32 {
    return v & ((1u << MOVEMENT_BITS) - 1u);
}

// Barrier side in progress; per NEMA phase (bit phase - 1) green shown, effective green, and
// the rest of the intergreen.
struct Stage {
    green: u32,
    flow: u32,
    clearing: u32,
}

fn sequence_index(ring: u32, side: u32, k: u32) -> u32 {
    return (ring * SIDES + side) * PHASES_PER_SIDE + k;
}

fn phase_bit(phase: u32) -> u32 {
    return 1u << (phase - 1u);
}

fn signal_stage(mode: u32) -> Stage {
    if mode != MODE_PLAN {
        return ring_stage();
    }
    return plan_stage();
}

fn join(a: Stage, b: Stage) -> Stage {
    return Stage(a.green | b.green, a.flow | b.flow, a.clearing | b.clearing);
}

fn ring_stage() -> Stage {
    let side = s.side;
    var stage = Stage(0u, 0u, 0u);
    for (var ring = 0u; ring < RINGS; ring++) {
        let at = s.ring_interval[ring];
        if at != AT_BARRIER {
            let phase = ring_phase(ring, side, at);
            let shown = interval_stage(side, at % 2u == 0u, s.ring_pos[ring], phase_bit(phase));
            stage = join(stage, shown);
        }
    }
    return stage;
}

fn ring_phase(ring: u32, side: u32, at: u32) -> u32 {
    return params.sequence[sequence_index(ring, side, at / 2u)];
}

fn next_green(ring: u32, side: u32, k: u32, phases: u32) -> u32 {
    // A loop of fixed bounds with no early exit, which the driver unrolls: llvmpipe ends a
    // shader's loops after 65,535 iterations in all (see discharge).
    var next = AT_BARRIER;
    for (var place = 0u; place < PHASES_PER_SIDE; place++) {
        let phase = params.sequence[sequence_index(ring, side, place)];
        if next == AT_BARRIER && place >= k && phase != NO_PHASE && (phases & phase_bit(phase)) != 0u {
            next = 2u * place;
        }
    }
    return next;
}

fn side_phases(side: u32) -> u32 {
    var phases = 0u;
    for (var ring = 0u; ring < RINGS; ring++) {
        for (var k = 0u; k < PHASES_PER_SIDE; k++) {
            let phase = params.sequence[sequence_index(ring, side, k)];
            if phase != NO_PHASE {
                phases |= phase_bit(phase);
            }
        }
    }
    return phases;
}

fn interval_stage(side: u32, green: bool, pos: u32, phases: u32) -> Stage {
    var flow: bool;
    if green {
        flow = pos >= params.start_lost[side];
    } else {
        flow = pos < params.extension[side];
    }
    return Stage(select(0u, phases, green), select(0u, phases, flow), select(0u, phases, !green && !flow));
}

fn side_length(side: u32) -> u32 {
    var longest = 0u;
    for (var ring = 0u; ring < RINGS; ring++) {
        var length = 0u;
        for (var k = 0u; k < PHASES_PER_SIDE; k++) {
            let phase = params.sequence[sequence_index(ring, side, k)];
            if phase != NO_PHASE {
                length += s.green[phase - 1u] + params.clearance[side];
            }
        }
        longest = max(longest, length);
    }
    return longest;
}

fn plan_stage() -> Stage {
    let barrier = side_length(0u);
    let side = select(0u, 1u, s.cycle_pos >= barrier);
    let pos = select(s.cycle_pos, s.cycle_pos - barrier, side == 1u);
    var stage = Stage(0u, 0u, 0u);
    for (var ring = 0u; ring < RINGS; ring++) {
        var start = 0u;
        for (var k = 0u; k < PHASES_PER_SIDE; k++) {
            let phase = params.sequence[sequence_index(ring, side, k)];
            if phase != NO_PHASE {
                let green = s.green[phase - 1u];
                let end = start + green + params.clearance[side];
                if pos >= start && pos < end {
                    let at = pos - start;
                    let shown = select(at - green, at, at < green);
                    stage = join(stage, interval_stage(side, at < green, shown, phase_bit(phase)));
                }
                start = end;
            }
        }
    }
    return stage;
}

fn field_stage(word: u32) -> Stage {
    let green = word & FIELD_PHASE_MASK;
    let flow = (word >> FIELD_FLOW_SHIFT) & FIELD_PHASE_MASK;
    let clearing = (word >> FIELD_CLEARING_SHIFT) & FIELD_PHASE_MASK;
    return Stage(green, flow, clearing);
}

fn pedestrian_time_at(index: u32) -> u32 {
    if index < table.pedestrians_len {
        return entries[table.pedestrians + index] >> 1u;
    }
    return NEVER;
}

fn lane_detected(l: u32, q: u32) -> u32 {
    let zone = min(q, params.stop_bar_zone[l]);
    if q > params.advance_at[l] {
        return max(zone, params.advance_at[l] + min(q - params.advance_at[l], params.advance_len[l]));
    }
    return zone;
}

fn passes_loop(l: u32, q: u32) -> bool {
    return params.advance_at[l] != UNBOUNDED && q >= params.stop_bar_zone[l] && q < params.advance_at[l];
}

fn fewer_per_lane(a: u32, qa: u32, b: u32, qb: u32) -> bool {
    return params.lanes[b] == 0u || qa * params.lanes[b] < qb * params.lanes[a];
}

fn carries_throughs(l: u32) -> bool {
    return (params.carries[l] & (1u << THROUGH)) != 0u;
}

fn may_discharge(clock: u32, t: u32) -> bool {
    return t * TICKS_PER_S >= clock;
}

fn next_free(clock: u32, t: u32, headway: u32) -> u32 {
    let now = t * TICKS_PER_S;
    return select(now, clock, now - clock < TICKS_PER_S) + headway; // wraps like Rust's wrapping_sub
}

fn drawn_lanes() -> bool {
    return params.lane_choice == LANE_CHOICE_FIXED || params.lane_choice == LANE_CHOICE_CHANGING;
}

fn lane_l_ordered() -> bool {
    return params.lane_choice == LANE_CHOICE_SHARED || params.lane_choice == LANE_CHOICE_CHANGING;
}

fn lefts_overflow() -> bool {
    return !lane_l_ordered();
}

fn head_is_left(i: u32) -> bool {
    if !carries_throughs(lane_index(i, LANE_L)) {
        return true;
    }
    if params.lane_choice == LANE_CHOICE_FIXED {
        let l = lane_index(i, LANE_L);
        return entries[table.lane_l[i] + head[l]] == LEFT;
    }
    if params.lane_choice == LANE_CHOICE_SHORTEST {
        return s.queue[lane_index(i, LANE_L)] == s.lefts[i];
    }
    return (s.lane_l_lefts[2u * i] & 1u) == 1u;
}

// Event `index` of the table, from the workgroup cache when it holds it.
fn event_entry(index: u32) -> u32 {
    let k = index - cache_base;
    if index >= cache_base && k < EVENT_CACHE {
        return cache[k];
    }
    return entries[table.events + index];
}

fn event_at(index: u32) -> u32 {
    if index < table.events_len {
        return vehicle_time(event_entry(index));
    }
    return NEVER;
}

fn queue_changed(l: u32, grew: bool) {
    let q = s.queue[l];
    let i = l / LANES_PER_APPROACH;
    if grew && q == critical_queue[l] + 1u {
        critical_lanes[i] += 1u;
    } else if !grew && q == critical_queue[l] {
        critical_lanes[i] -= 1u;
    }
}

fn join_lane(v: u32) -> u32 {
    let i = vehicle_approach(v);
    let movement = vehicle_movement(v);
    if drawn_lanes() {
        return vehicle_lane(v);
    }
    if movement == LEFT {
        return LANE_L;
    }
    if movement == RIGHT {
        return LANE_R;
    }
    let b = lane_index(i, 0u);
    var lane = LANE_M;
    if carries_throughs(b + LANE_R) && fewer_per_lane(b + LANE_R, s.queue[b + LANE_R], b + LANE_M, s.queue[b + LANE_M]) {
        lane = LANE_R;
    }
    let shared_l = params.lane_choice == LANE_CHOICE_SHARED;
    let free_l = s.lefts[i] == 0u || shared_l;
    if carries_throughs(b + LANE_L) && free_l && fewer_per_lane(b + LANE_L, s.queue[b + LANE_L], b + lane, s.queue[b + lane]) {
        lane = LANE_L;
    }
    return lane;
}

fn mark_left(i: u32, k: u32) {
    if lane_l_ordered() && carries_throughs(lane_index(i, LANE_L)) {
        s.lane_l_lefts[2u * i + k / 32u] |= 1u << (k % 32u);
    }
}

fn lane_l_moves_up(i: u32, ahead: u32) {
    if lane_l_ordered() {
        let lo = s.lane_l_lefts[2u * i];
        let hi = s.lane_l_lefts[2u * i + 1u];
        s.lane_l_lefts[2u * i] = (lo & ahead) | ((lo >> 1u) & ~ahead) | (hi << 31u);
        s.lane_l_lefts[2u * i + 1u] = hi >> 1u;
    }
}

fn entry_head(i: u32) -> u32 {
    return entries[table.vehicles[i] + joined[i]];
}

fn has_room(i: u32, l: u32, left: bool) -> bool {
    let overflows = left && lefts_overflow() && params.entrance[l] == UNBOUNDED;
    let beside = lane_index(i, params.beside[l]);
    return (s.queue[l] < params.storage[l] || overflows) && s.queue[beside] <= params.entrance[l];
}

fn enter_lane(i: u32, v: u32, t: u32, horizon: u32, arriving: bool) -> bool {
    let l = lane_index(i, join_lane(v));
    if !has_room(i, l, vehicle_movement(v) == LEFT) {
        return false;
    }
    r.delay[l] = r.delay[l] + (horizon - t); // wraps like Rust's wrapping_add
    if arriving && (measures & MEASURE_STOPS) != 0u && s.queue[l] == 0u {
        joined_empty[l] = t;
    }
    if passes_loop(l, s.queue[l]) {
        loop_passed_at[l] = t;
    }
    if vehicle_movement(v) == LEFT {
        s.lefts[i] += 1u;
        mark_left(i, s.queue[l]);
    }
    s.queue[l] += 1u;
    queue_changed(l, true);
    joined[i] += 1u;
    return true;
}

fn admit_arrivals(t: u32, horizon: u32) {
    // Unrolled: see discharge.
    admit_entry_queue(0u, t, horizon);
    admit_entry_queue(1u, t, horizon);
    admit_entry_queue(2u, t, horizon);
    admit_entry_queue(3u, t, horizon);
    while next <= t {
        let v = event_entry(event);
        let i = vehicle_approach(v);
        r.stops[i] += select(0u, 1u, (measures & MEASURE_STOPS) != 0u);
        sqs += 1u;
        if s.entry[i] > 0u || !enter_lane(i, v, t, horizon, true) {
            s.entry[i] += 1u;
            r.entry_delay[i] = r.entry_delay[i] + (horizon - t);
        }
        event += 1u;
        next = event_at(event);
    }
}

fn admit_entry_queue(i: u32, t: u32, horizon: u32) {
    while s.entry[i] > 0u && enter_lane(i, entry_head(i), t, horizon, false) {
        s.entry[i] -= 1u;
        r.entry_delay[i] = r.entry_delay[i] - (horizon - t); // wraps like Rust's wrapping_sub
    }
}

fn admit_pedestrians(t: u32) {
    while pedestrian_next <= t {
        let p = entries[table.pedestrians + pedestrian];
        s.walk |= 1u << (p & 1u);
        pedestrian += 1u;
        pedestrian_next = pedestrian_time_at(pedestrian);
    }
}

fn next_conflict(o: u32, t: u32) -> u32 {
    let list = table.conflicts[o];
    while entries[list + conflict[o]] <= t {
        conflict[o] += 1u;
    }
    return entries[list + conflict[o]];
}

fn left_clear(stage: Stage, i: u32, t: u32) -> bool {
    let o = i ^ 2u;
    let opposed = (stage.flow & params.through_phases[o]) != 0u;
    let waiting = s.queue[lane_index(o, LANE_M)] > 0u
        || s.queue[lane_index(o, LANE_R)] > 0u
        || (s.queue[lane_index(o, LANE_L)] > 0u && !head_is_left(o));
    return t + AGE_CAP - crossed_at[o] > params.left_gap
        && !(opposed && (waiting || next_conflict(o, t) < t + params.critical_gap));
}

fn depart(i: u32, lane: u32, left_headway: u32, t: u32, horizon: u32) {
    let l = lane_index(i, lane);
    let left = lane == LANE_L && head_is_left(i);
    if joined_empty[l] == t {
        r.stops[i] -= 1u;
    }
    let headway = select(params.saturation_headway[l], left_headway, left);
    leave(i, lane, 0u, left, headway, t, horizon);
}

fn leave(i: u32, lane: u32, ahead: u32, left: bool, headway: u32, t: u32, horizon: u32) {
    let l = lane_index(i, lane);
    r.delay[l] = r.delay[l] - (horizon - t); // wraps like Rust's wrapping_sub
    head[l] += 1u;
    s.queue[l] -= 1u;
    sqs -= 1u;
    queue_changed(l, false);
    if lane == LANE_L {
        lane_l_moves_up(i, ahead);
    }
    free_at[l] = next_free(free_at[l], t, headway);
    if left {
        s.lefts[i] -= 1u;
    } else {
        crossed_at[i] = t + AGE_CAP;
    }
}

fn pass_waiting_left(i: u32, t: u32, horizon: u32) -> bool {
    let l = lane_index(i, LANE_L);
    let through_behind = s.queue[l] > 1u && (s.lane_l_lefts[2u * i] & 2u) == 0u;
    if params.lefts_in_junction == 0u || !lane_l_ordered() || !carries_throughs(l) || !through_behind {
        return false;
    }
    leave(i, LANE_L, 1u, false, params.saturation_headway[l], t, horizon);
    return true;
}

fn change_out_of_lane_l(i: u32, t: u32, horizon: u32) {
    let l = lane_index(i, LANE_L);
    let m = lane_index(i, LANE_M);
    let lo = s.lane_l_lefts[2u * i];
    let q = s.queue[l];
    let through = ~lo & (lo + 1u);
    let in_queue = through != 0u && (q >= 32u || through < (1u << q));
    if params.lane_choice != LANE_CHOICE_CHANGING || !carries_throughs(l) || !in_queue || s.queue[m] >= params.storage[m] {
        return;
    }
    r.delay[l] = r.delay[l] - (horizon - t);
    r.delay[m] = r.delay[m] + (horizon - t);
    s.queue[l] -= 1u;
    queue_changed(l, false);
    s.queue[m] += 1u;
    queue_changed(m, true);
    r.lane_changes[i] += 1u;
    lane_l_moves_up(i, through - 1u);
}

fn left_blocked(stage: Stage, i: u32, t: u32) -> bool {
    let l = lane_index(i, LANE_L);
    let permitted = (stage.flow & params.left_permitted[i]) != 0u;
    let arrow = (stage.flow & params.left_protected[i]) != 0u;
    return permitted
        && !arrow
        && s.queue[l] > 0u
        && may_discharge(free_at[l], t)
        && head_is_left(i)
        && !left_clear(stage, i, t);
}

fn discharge(stage: Stage, t: u32, horizon: u32) {
    // Judged on the queues before anyone moves, so approach and lane order do not matter.
    let blocked = array<bool, APPROACHES>(
        left_blocked(stage, 0u, t),
        left_blocked(stage, 1u, t),
        left_blocked(stage, 2u, t),
        left_blocked(stage, 3u, t),
    );
    // Approach by approach, unrolled: llvmpipe ends a shader's loops after 65,535 iterations
    // in all (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS), so the seconds' loops are kept few.
    discharge_approach(stage, 0u, blocked[0], t, horizon);
    discharge_approach(stage, 1u, blocked[1], t, horizon);
    discharge_approach(stage, 2u, blocked[2], t, horizon);
    discharge_approach(stage, 3u, blocked[3], t, horizon);
}

fn discharge_approach(stage: Stage, i: u32, gapless: bool, t: u32, horizon: u32) {
    let through = (stage.flow & params.through_phases[i]) != 0u;
    let arrow = (stage.flow & params.left_protected[i]) != 0u;
    let left = arrow || (stage.flow & params.left_permitted[i]) != 0u;
    if through || left {
        s.sneaked[i] = 0u;
        let left_headway = select(params.follow_up[i], params.saturation_headway[lane_index(i, LANE_L)], arrow);
        let moves = vec2<bool>(through, left && !gapless);
        discharge_group(i, LANE_L, moves, left_headway, t, horizon);
        discharge_group(i, LANE_M, moves, left_headway, t, horizon);
        discharge_group(i, LANE_R, moves, left_headway, t, horizon);
        // Lane L lost the second unless a through went past the waiting left-turner.
        let passed = gapless && pass_waiting_left(i, t, horizon);
        r.left_blocked[i] += select(0u, 1u, gapless && !passed);
        if gapless {
            change_out_of_lane_l(i, t, horizon);
        }
    } else if (stage.clearing & params.left_permitted[i]) != 0u {
        let l = lane_index(i, LANE_L);
        for (var k = 0u; k < params.lanes[l]; k++) {
            if s.queue[l] > 0u && head_is_left(i) && s.sneaked[i] < params.sneakers[i] {
                s.sneaked[i] += 1u;
                depart(i, LANE_L, params.follow_up[i], t, horizon);
            }
        }
    }
}

fn discharge_group(i: u32, lane: u32, moves: vec2<bool>, left_headway: u32, t: u32, horizon: u32) {
    let l = lane_index(i, lane);
    for (var k = 0u; k < params.lanes[l]; k++) {
        if s.queue[l] > 0u && may_discharge(free_at[l], t) {
            var goes = moves.x;
            if lane == LANE_L && head_is_left(i) {
                goes = moves.y;
            }
            if goes {
                depart(i, lane, left_headway, t, horizon);
            }
        }
    }
}

fn measure(stage: Stage) {
    // Unrolled: see discharge.
    measure_approach(0u);
    measure_approach(1u);
    measure_approach(2u);
    measure_approach(3u);
    r.max_sqs = max(r.max_sqs, sqs);
    count_green(0u, stage);
    count_green(1u, stage);
    count_green(2u, stage);
    count_green(3u, stage);
    count_green(4u, stage);
    count_green(5u, stage);
    count_green(6u, stage);
    count_green(7u, stage);
}

fn measure_approach(i: u32) {
    let q = approach_queue(i);
    r.max_queue[i] = max(r.max_queue[i], q);
    s.cycle_max[i] = max(s.cycle_max[i], q);
    r.critical[i] += select(0u, 1u, critical_lanes[i] > 0u);
}

fn count_green(p: u32, stage: Stage) {
    r.green[p] += (stage.green >> p) & 1u;
    r.effective_green[p] += (stage.flow >> p) & 1u;
}

fn approach_queue(i: u32) -> u32 {
    let b = i * LANES_PER_APPROACH;
    return s.queue[b] + s.queue[b + 1u] + s.queue[b + 2u] + s.entry[i];
}

fn lane_seen(l: u32, t: u32) -> u32 {
    if params.stop_bar_zone[0] == UNBOUNDED {
        return s.queue[l];
    }
    return lane_detected(l, s.queue[l]) + select(0u, 1u, loop_passed_at[l] == t);
}

fn approach_seen(seen: ptr<function, array<u32, PHASE_SLOTS>>, i: u32, t: u32) {
    // Lane by lane, unrolled: see discharge.
    let b = lane_index(i, 0u);
    (*seen)[params.detector_phase[b]] += lane_seen(b, t);
    (*seen)[params.detector_phase[b + 1u]] += lane_seen(b + 1u, t);
    (*seen)[params.detector_phase[b + 2u]] += lane_seen(b + 2u, t);
    if params.stop_bar_zone[0] == UNBOUNDED {
        (*seen)[params.entry_phase[i]] += s.entry[i];
    }
}

fn phase_seen(t: u32) -> array<u32, PHASE_SLOTS> {
    var seen: array<u32, PHASE_SLOTS>;
    approach_seen(&seen, 0u, t);
    approach_seen(&seen, 1u, t);
    approach_seen(&seen, 2u, t);
    approach_seen(&seen, 3u, t);
    return seen;
}

fn calls(seen: array<u32, PHASE_SLOTS>) -> u32 {
    var calls = params.recall;
    for (var phase = 1u; phase <= PHASES; phase++) {
        calls |= select(0u, 1u, seen[phase] > 0u) << (phase - 1u);
    }
    for (var side = 0u; side < SIDES; side++) {
        if ((s.walk >> side) & 1u) == 1u {
            calls |= side_phases(side) & params.walk_phases;
        }
    }
    return calls;
}

fn read_detectors(t: u32) {
    let seen = phase_seen(t);
    for (var ring = 0u; ring < RINGS; ring++) {
        let at = s.ring_interval[ring];
        if at != AT_BARRIER {
            let phase = ring_phase(ring, s.side, at);
            s.ring_gap[ring] = select(min(s.ring_gap[ring] + 1u, AGE_CAP), 0u, seen[phase] > 0u);
        }
    }
}

fn gaps_or_maxes_out(ring: u32, phase: u32) -> bool {
    let q = phase - 1u;
    let pos = s.ring_pos[ring];
    let walks = ((s.walk >> (2u + s.side)) & 1u) == 1u;
    let min_green = select(params.min_green[q], params.walk_min_green[q], walks);
    return pos >= min_green && (s.ring_gap[ring] >= params.passage || pos >= params.max_green[q]);
}

fn greens_end(mode: u32, seen: array<u32, PHASE_SLOTS>, calls: u32) -> array<bool, RINGS> {
    let side = s.side;
    let at_slot = mode == MODE_MAX_PRESSURE && s.side_pos % params.pressure_slot == 0u;
    let across = (calls & side_phases(1u - side)) != 0u;
    var ends = array<bool, RINGS>(false, false);
    var last = array<bool, RINGS>(false, false);
    var ready = true;
    var own = 0u;
    var best = 0u;
    for (var ring = 0u; ring < RINGS; ring++) {
        best += best_pressure(ring, 1u - side, seen);
        // Branches, not continue: a loop the driver unrolls (see next_green).
        let at = s.ring_interval[ring];
        if at != AT_BARRIER && at % 2u == 1u {
            ready = false;
        } else if at != AT_BARRIER {
            let phase = ring_phase(ring, side, at);
            own += seen[phase];
            let next = next_green(ring, side, at / 2u + 1u, calls);
            let ran_min = s.ring_pos[ring] >= params.pressure_min_green[phase - 1u];
            if next != AT_BARRIER {
                ready = false;
                if mode == MODE_ACTUATED {
                    ends[ring] = gaps_or_maxes_out(ring, phase);
                } else {
                    ends[ring] = at_slot && ran_min && seen[ring_phase(ring, side, next)] > seen[phase];
                }
            } else if mode == MODE_ACTUATED {
                last[ring] = true;
                let gapped = across && gaps_or_maxes_out(ring, phase);
                ready = ready && gapped;
                ends[ring] = gapped && params.simultaneous_gap_out == 0u;
            } else {
                last[ring] = true;
                ready = ready && ran_min;
            }
        }
    }
    let crosses = ready && (mode == MODE_ACTUATED || (at_slot && best > own));
    for (var ring = 0u; ring < RINGS; ring++) {
        ends[ring] = ends[ring] || (last[ring] && crosses);
    }
    return ends;
}

fn best_pressure(ring: u32, side: u32, seen: array<u32, PHASE_SLOTS>) -> u32 {
    var best = 0u;
    for (var k = 0u; k < PHASES_PER_SIDE; k++) {
        let phase = params.sequence[sequence_index(ring, side, k)];
        best = max(best, seen[phase] * select(0u, 1u, phase != NO_PHASE));
    }
    return best;
}

fn advance_ring(ring: u32, green_ends: bool, calls: u32) {
    let side = s.side;
    let clearance = params.clearance[side];
    let at = s.ring_interval[ring];
    var ends: bool;
    if at % 2u == 0u {
        ends = green_ends;
    } else {
        ends = s.ring_pos[ring] >= clearance;
    }
    if at != AT_BARRIER && ends {
        var next = at + 1u + select(0u, 1u, at % 2u == 0u && clearance == 0u);
        if next % 2u == 0u {
            next = next_green(ring, side, next / 2u, calls);
        }
        s.ring_interval[ring] = next;
        s.ring_pos[ring] = 0u;
        s.ring_gap[ring] = 0u;
    }
}

fn cross_barrier(calls: u32) -> bool {
    let side = 1u - s.side;
    s.side = side;
    s.side_pos = 0u;
    for (var ring = 0u; ring < RINGS; ring++) {
        let called = next_green(ring, side, 0u, calls);
        s.ring_interval[ring] = select(next_green(ring, side, 0u, params.dual_entry), called, called != AT_BARRIER);
        s.ring_pos[ring] = 0u;
        s.ring_gap[ring] = 0u;
    }
    start_walk();
    if side == 0u {
        s.cycle_pos = 0u;
    }
    return side == 0u;
}

fn advance_plan(job: Job) -> bool {
    s.cycle_pos += 1u;
    if s.cycle_pos >= s.cycle {
        s.cycle_pos = 0u;
        s.cycle = job.next_cycle;
        s.green = job.next_green;
        return true;
    }
    return false;
}

fn field_second(t: u32) -> u32 {
    return entries[table.signal + t];
}

fn advance_field(t: u32) -> bool {
    s.cycle_pos += 1u;
    let ended = (field_second(t) & FIELD_CYCLE_ENDS) != 0u;
    if ended {
        s.cycle_pos = 0u;
    }
    return ended;
}

fn advance_rings(mode: u32, t: u32) -> bool {
    s.cycle_pos += 1u;
    s.side_pos += 1u;
    for (var ring = 0u; ring < RINGS; ring++) {
        s.ring_pos[ring] += 1u;
    }
    let seen = phase_seen(t);
    let calls = calls(seen);
    let ends = greens_end(mode, seen, calls);
    for (var ring = 0u; ring < RINGS; ring++) {
        advance_ring(ring, ends[ring], calls);
    }
    return s.ring_interval[0] == AT_BARRIER && s.ring_interval[1] == AT_BARRIER && cross_barrier(calls);
}

fn start_walk() {
    let side = s.side;
    let called = (s.walk >> side) & 1u;
    s.walk = (s.walk & ~(5u << side)) | (called << (2u + side));
}

fn pack_cycle_queues(q: array<u32, APPROACHES>) -> vec2<u32> {
    let c = min(vec4<u32>(q[0], q[1], q[2], q[3]), vec4<u32>(CYCLE_QUEUE_CAP));
    return vec2<u32>(c.x | (c.y << 16u), c.z | (c.w << 16u));
}

fn record_cycle() {
    let k = r.cycles;
    if k < CYCLE_SLOTS {
        let words = pack_cycle_queues(s.cycle_max);
        r.cycle_queues[2u * k] = words.x;
        r.cycle_queues[2u * k + 1u] = words.y;
    }
    r.cycles += 1u;
    s.cycle_max = array<u32, APPROACHES>(0u, 0u, 0u, 0u);
}

fn advance_signal(job: Job, t: u32) {
    var cycle_ended: bool;
    if job.mode == MODE_PLAN {
        cycle_ended = advance_plan(job);
    } else if job.mode == MODE_FIELD {
        cycle_ended = advance_field(t);
    } else {
        cycle_ended = advance_rings(job.mode, t);
    }
    if cycle_ended {
        record_cycle();
    }
}

fn begin(horizon: u32) {
    if (measures & MEASURE_PER_SECOND) == 0u {
        // Not measured, so not carried either: every cycle's maxima stay 0.
        s.cycle_max = array<u32, APPROACHES>(0u, 0u, 0u, 0u);
    }
    next = event_at(0u);
    pedestrian = 0u;
    pedestrian_next = pedestrian_time_at(0u);
    for (var l = 0u; l < LANES; l++) {
        free_at[l] = s.wait[l];
        let q = s.queue[l];
        r.delay[l] = q * horizon; // wraps like Rust's wrapping_mul
        sqs += q;
        critical_lanes[l / LANES_PER_APPROACH] += select(0u, 1u, q > critical_queue[l]);
    }
    for (var i = 0u; i < APPROACHES; i++) {
        crossed_at[i] = AGE_CAP - min(s.cross_age[i], AGE_CAP);
        let waiting = s.entry[i];
        r.entry_delay[i] = waiting * horizon; // wraps like Rust's wrapping_mul
        sqs += waiting;
    }
}

fn finish(start: PlantState, horizon: u32) {
    for (var i = 0u; i < APPROACHES; i++) {
        for (var lane = 0u; lane < LANES_PER_APPROACH; lane++) {
            let l = lane_index(i, lane);
            r.departed[i] += head[l];
            r.lane_departed[l] = head[l];
            r.arrived[i] += head[l] + s.queue[l] - start.queue[l];
            let end = horizon * TICKS_PER_S;
            s.wait[l] = select(0u, free_at[l] - end, free_at[l] > end);
        }
        s.cross_age[i] = min(horizon + AGE_CAP - crossed_at[i], AGE_CAP);
        r.arrived[i] += s.entry[i];
        r.arrived[i] -= start.entry[i];
    }
}

// Load events [first, first + EVENT_CACHE) of the table into the cache; every invocation helps.
fn fill_cache(first: u32, lid: u32) {
    for (var k = lid; k < EVENT_CACHE; k += WORKGROUP) {
        let index = first + k;
        if index < table.events_len {
            cache[k] = entries[table.events + index];
        }
    }
}

@compute @workgroup_size(WORKGROUP)
fn run_jobs(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let group_index = wid.x + wid.y * nwg.x;
    if group_index >= arrayLength(&groups) {
        return; // the grid was rounded up
    }
    let g = groups[group_index];
    let mixed = g.table == MIXED;
    // Invocations past the group's jobs walk its first job too (their result is not written),
    // so that every invocation reaches every barrier.
    let live = lid < g.count;
    var job_index = g.first + select(0u, lid, live);
    if mixed {
        job_index = slots[job_index];
    }
    let job = jobs[job_index];
    table = tables[select(g.table, job.table - g.table_base, mixed)];
    s = job.state;
    measures = job.measures;
    let critical_lane = params.detector_distance / params.vehicle_spacing;
    for (var l = 0u; l < LANES; l++) {
        critical_queue[l] = params.lanes[l] * critical_lane;
    }
    joined_empty = array<u32, LANES>(NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER, NEVER);
    loop_passed_at = joined_empty;
    // `base` decides refills in uniform control flow; `cache_base` is its copy that the
    // plant functions read. A mixed group leaves the cache empty: NEVER is past every event.
    var base = NEVER;
    if !mixed {
        base = 0u;
        fill_cache(base, lid);
    }
    cache_base = base;
    workgroupBarrier();
    begin(job.horizon);
    for (var t = 0u; t < g.horizon; t++) {
        // The first invocation has the longest horizon; its event cursor is everybody's.
        if !mixed {
            if lid == 0u {
                wg_cursor = event;
            }
            let cursor = workgroupUniformLoad(&wg_cursor);
            if cursor + CACHE_MARGIN > base + EVENT_CACHE {
                workgroupBarrier();
                base = cursor;
                cache_base = base;
                fill_cache(base, lid);
                workgroupBarrier();
            }
        }
        if t < job.horizon {
            // Counted (the CPU plants set it): a loop ended early shows (GpuBackend::run).
            r.seconds += 1u;
            var stage: Stage;
            if job.mode == MODE_FIELD {
                stage = field_stage(field_second(t));
            } else {
                stage = signal_stage(job.mode);
            }
            admit_arrivals(t, job.horizon);
            if job.mode == MODE_ACTUATED {
                admit_pedestrians(t);
            }
            if job.mode == MODE_ACTUATED || job.mode == MODE_MAX_PRESSURE {
                read_detectors(t);
            }
            discharge(stage, t, job.horizon);
            if (measures & MEASURE_PER_SECOND) != 0u {
                measure(stage);
            }
            advance_signal(job, t);
        }
    }
    finish(job.state, job.horizon);
    r.end = s;
    if live {
        results[job_index] = r;
    }
}
