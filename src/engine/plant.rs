//! The intersection plant: an integer, 1-second, vertical-queue model (docs/model.md, "The
//! intersection model"). This is the Rust mirror of `shaders/plant.wgsl`: the same functions,
//! in the same order, with the same names, so the two can be read side by side. One of the
//! plant's three twins (with `lockstep.rs` and the shader, tests/twins.rs): each keeps every
//! rule of a second in one file, and so may be longer than the 500 lines of any other file.
//!
//! Within one second: admit arrivals, read the stop-bar detectors, discharge (on effective
//! green), measure, advance the signal. The signal runs a plan (cycle and split) or decides as it goes
//! (actuated, max-pressure: `Job::mode`).
//!
//! The model is per second, but the bookkeeping is by event, which is what makes it fast:
//! timers are stored as the second at which they expire (not counted down every second),
//! and delay is summed per vehicle.
//!
//! Delay: a vehicle queued from second a to its departure d (or the horizon H) adds one to the
//! queue after departures in seconds a..d-1, so the area under the queue is the sum of
//! (d - a) over vehicles. It is kept as "admitted: + (H - t), departed: - (H - t)", which
//! needs no pass over the remaining queue at the end. The running sum may exceed u32 in a
//! long job; it is kept modulo 2^32 (wrapping, as WGSL's u32 does) and the final value,
//! which fits, is exact.

// `x % 2 == 0` as the WGSL twin writes it (WGSL has no is_multiple_of).
#![allow(clippy::manual_is_multiple_of)]

use crate::engine::layout::*;

/// What the signal shows this second, per NEMA phase
/// (`phase_bit` masks) the phases that show green, those that discharge as on green (the green
/// after its start-up lost time, and the intergreen's extension: the effective green
/// g = G - l1 + e), and those in the rest of their intergreen (where sneakers clear).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stage {
    pub green: u32,
    pub flow: u32,
    pub clearing: u32,
}

/// The stage under a plan from the position in the cycle; in the other modes from the
/// interval each ring shows.
pub fn signal_stage(s: &PlantState, params: &PlantParams, mode: u32) -> Stage {
    if mode != MODE_PLAN {
        return ring_stage(s, params);
    }
    plan_stage(s, params)
}

impl Stage {
    /// This stage with ring `other`'s phases shown too.
    fn join(self, other: Stage) -> Stage {
        let (green, flow, clearing) =
            (self.green | other.green, self.flow | other.flow, self.clearing | other.clearing);
        Stage { green, flow, clearing }
    }
}

/// Actuated and max-pressure: each ring's phase in green or intergreen (none at the barrier).
fn ring_stage(s: &PlantState, params: &PlantParams) -> Stage {
    let side = s.side;
    let mut stage = Stage { green: 0, flow: 0, clearing: 0 };
    for ring in 0..RINGS {
        let at = s.ring_interval[ring];
        if at != AT_BARRIER {
            let phase = ring_phase(params, ring, side, at);
            let shown = interval_stage(params, side, at % 2 == 0, s.ring_pos[ring], phase_bit(phase));
            stage = stage.join(shown);
        }
    }
    stage
}

/// The phase of ring `ring`'s interval `at` (not AT_BARRIER) on side `side`.
pub fn ring_phase(params: &PlantParams, ring: usize, side: u32, at: u32) -> u32 {
    params.sequence[sequence_index(ring, side as usize, (at / 2) as usize)]
}

/// The green of ring `ring`'s first place on side `side` from place `k` on whose phase is in
/// `phases`; AT_BARRIER where none is.
fn next_green(params: &PlantParams, ring: usize, side: u32, k: u32, phases: u32) -> u32 {
    for place in k as usize..PHASES_PER_SIDE {
        let phase = params.sequence[sequence_index(ring, side as usize, place)];
        if phase != NO_PHASE && phases & phase_bit(phase) != 0 {
            return 2 * place as u32;
        }
    }
    AT_BARRIER
}

/// Each ring's interval as a controller begins a day: its first phase on side 0.
pub fn first_intervals(params: &PlantParams) -> [u32; RINGS] {
    std::array::from_fn(|ring| next_green(params, ring, 0, 0, u32::MAX))
}

/// The phases of barrier side `side`, as a mask.
pub fn side_phases(params: &PlantParams, side: u32) -> u32 {
    let mut phases = 0;
    for ring in 0..RINGS {
        for k in 0..PHASES_PER_SIDE {
            let phase = params.sequence[sequence_index(ring, side as usize, k)];
            if phase != NO_PHASE {
                phases |= phase_bit(phase);
            }
        }
    }
    phases
}

/// The stage of `phases` of side `side`, `pos` seconds into their green (else intergreen).
fn interval_stage(params: &PlantParams, side: u32, green: bool, pos: u32, phases: u32) -> Stage {
    let flow =
        if green { pos >= params.start_lost[side as usize] } else { pos < params.extension[side as usize] };
    let mask = |on: bool| if on { phases } else { 0 };
    Stage { green: mask(green), flow: mask(flow), clearing: mask(!green && !flow) }
}

/// Seconds the rings take on barrier side `side` of the cycle in progress: the longer ring's
/// greens and intergreens (both rings cross the barrier together).
fn side_length(s: &PlantState, params: &PlantParams, side: usize) -> u32 {
    let mut longest = 0;
    for ring in 0..RINGS {
        let mut length = 0;
        for k in 0..PHASES_PER_SIDE {
            let phase = params.sequence[sequence_index(ring, side, k)];
            if phase != NO_PHASE {
                length += s.green[(phase - 1) as usize] + params.clearance[side];
            }
        }
        longest = longest.max(length);
    }
    longest
}

/// Under a plan: the side the cycle position is on, and in each ring the phase whose green or
/// intergreen it falls in (none where the ring's phases there have ended).
fn plan_stage(s: &PlantState, params: &PlantParams) -> Stage {
    let barrier = side_length(s, params, 0);
    let side = (s.cycle_pos >= barrier) as u32;
    let pos = if side == 0 { s.cycle_pos } else { s.cycle_pos - barrier };
    let mut stage = Stage { green: 0, flow: 0, clearing: 0 };
    for ring in 0..RINGS {
        let mut start = 0;
        for k in 0..PHASES_PER_SIDE {
            let phase = params.sequence[sequence_index(ring, side as usize, k)];
            if phase == NO_PHASE {
                continue;
            }
            let green = s.green[(phase - 1) as usize];
            let end = start + green + params.clearance[side as usize];
            if pos >= start && pos < end {
                let at = pos - start;
                let shown = if at < green { at } else { at - green };
                stage = stage.join(interval_stage(params, side, at < green, shown, phase_bit(phase)));
            }
            start = end;
        }
    }
    stage
}

/// A field timing's second (`pack_field_second`): the stage it shows.
pub fn field_stage(word: u32) -> Stage {
    let green = word & FIELD_PHASE_MASK;
    let flow = (word >> FIELD_FLOW_SHIFT) & FIELD_PHASE_MASK;
    let clearing = (word >> FIELD_CLEARING_SHIFT) & FIELD_PHASE_MASK;
    Stage { green, flow, clearing }
}

/// Time of `table`'s event `index`, or NEVER past the last one (`Walk::event_at`; the lockstep
/// plant reads the same events for all its candidates).
pub(crate) fn event_time(table: &ArrivalTable, entries: &[u32], index: u32) -> u32 {
    if index < table.events_len {
        vehicle_time(entries[(table.events + index) as usize])
    } else {
        NEVER
    }
}

/// Time of `table`'s pedestrian `index`, or NEVER past the last one.
pub(crate) fn pedestrian_time_at(table: &ArrivalTable, entries: &[u32], index: u32) -> u32 {
    if index < table.pedestrians_len {
        pedestrian_time(entries[(table.pedestrians + index) as usize])
    } else {
        NEVER
    }
}

/// Time of approach `o`'s first through/right arrival after second `t` (NEVER if none); `cursor`
/// is the index in its conflict list that the search starts from and moves on
/// (`Walk::next_conflict`).
pub(crate) fn next_conflict_after(
    table: &ArrivalTable,
    entries: &[u32],
    cursor: &mut u32,
    o: usize,
    t: u32,
) -> u32 {
    let list = table.conflicts[o] as usize;
    while entries[list + *cursor as usize] <= t {
        *cursor += 1;
    }
    entries[list + *cursor as usize]
}

/// Of lane group `l`'s queue of `q` vehicles, those its detectors see: the positions of the
/// stop-bar zone it fills, or, where it reaches the advance loop, up to the loop's far end
/// (positions past the loop are unseen, and so is an entry queue). Over a group's evenly
/// filled lanes this is the sum of what each lane's detectors see, as its positions are
/// scaled by its lanes.
pub(crate) fn lane_detected(p: &PlantParams, l: usize, q: u32) -> u32 {
    let zone = q.min(p.stop_bar_zone[l]);
    if q > p.advance_at[l] {
        zone.max(p.advance_at[l] + (q - p.advance_at[l]).min(p.advance_len[l]))
    } else {
        zone
    }
}

/// Whether a vehicle joining lane group `l`'s queue of `q` drives over the advance loop and
/// stops where no detector sees it (short of the loop, past the stop-bar zone).
pub(crate) fn passes_loop(p: &PlantParams, l: usize, q: u32) -> bool {
    p.advance_at[l] != UNBOUNDED && q >= p.stop_bar_zone[l] && q < p.advance_at[l]
}

/// Whether lane group `a`, queueing `qa`, holds fewer vehicles a lane than group `b`, queueing
/// `qb` (a group with no lanes holds infinitely many).
pub(crate) fn fewer_per_lane(p: &PlantParams, a: usize, qa: u32, b: usize, qb: u32) -> bool {
    p.lanes[b] == 0 || qa * p.lanes[b] < qb * p.lanes[a]
}

/// Whether through vehicles may join lane group `l`.
pub(crate) fn carries_throughs(p: &PlantParams, l: usize) -> bool {
    p.carries[l] & movement_bit(THROUGH) != 0
}

/// Whether a lane whose discharge clock reads `free_at` (ticks) may discharge at second `t`.
pub(crate) fn may_discharge(free_at: u32, t: u32) -> bool {
    t * TICKS_PER_S >= free_at
}

/// A lane's discharge clock after a vehicle left it at second `t` with `headway` (ticks): it
/// runs on from where the previous headway ended when that was within the last second, so a
/// saturated lane keeps its fractional headway and the 1-s step only rounds each departure
/// up; else (an idle or blocked lane, or a sneaker leaving before the clock) it starts at `t`.
pub(crate) fn next_free(free_at: u32, t: u32, headway: u32) -> u32 {
    let now = t * TICKS_PER_S;
    (if now.wrapping_sub(free_at) < TICKS_PER_S { free_at } else { now }) + headway
}

/// Whether throughs keep the lane drawn with their arrival (`"fixed"`, `"changing"`).
pub fn drawn_lanes(p: &PlantParams) -> bool {
    p.lane_choice == LANE_CHOICE_FIXED || p.lane_choice == LANE_CHOICE_CHANGING
}

/// Whether lane L's order is kept as a bit per place (`PlantState::lane_l_lefts`).
pub fn lane_l_ordered(p: &PlantParams) -> bool {
    p.lane_choice == LANE_CHOICE_SHARED || p.lane_choice == LANE_CHOICE_CHANGING
}

/// Whether a left-turner joins lane L even at its storage: where lane L is not ordered. The
/// left-turners beyond it stand in the upstream link's left lane, and the throughs and rights
/// behind them go on (as SUMO's drivers do; docs/model.md, "Spill-back"). An ordered lane L is
/// one queue of throughs and left-turners that holds no more than its storage.
pub fn lefts_overflow(p: &PlantParams) -> bool {
    !lane_l_ordered(p)
}

/// One job in flight. The WGSL kernel keeps the same fields in private variables.
pub struct Walk<'a> {
    pub(crate) params: &'a PlantParams,
    pub(crate) table: &'a ArrivalTable,
    pub(crate) entries: &'a [u32],
    pub(crate) s: PlantState,
    /// The job's `MEASURE_*` bits.
    pub(crate) measures: u32,
    /// Vehicles that left each lane in this job (under the fixed assignment, also the index of
    /// lane L's head in its movement list).
    pub(crate) head: [u32; LANES],
    /// Next vehicle of the table's events, and its time (NEVER when none is left).
    pub(crate) event: u32,
    pub(crate) next: u32,
    /// Per approach, the index of its first conflicting (through/right) arrival not yet
    /// admitted, in its conflict list.
    pub(crate) conflict: [u32; APPROACHES],
    /// Second from which each lane may discharge again (saturation or follow-up headway).
    pub(crate) free_at: [u32; LANES],
    /// Second of each approach's last through/right crossing, shifted by AGE_CAP so that a
    /// crossing before the job stays non-negative.
    pub(crate) crossed_at: [u32; APPROACHES],
    /// Vehicles queued at the intersection (SQS), kept up to date by admissions/departures.
    pub(crate) sqs: u32,
    /// Lanes per approach whose queue is longer than the detector distance.
    pub(crate) critical_lanes: [u32; APPROACHES],
    /// Queue length above which a lane group is critical (some lane of it is longer than the
    /// detector distance).
    pub(crate) critical_queue: [u32; LANES],
    /// Second at which a vehicle last joined each lane while it was empty (NEVER before
    /// any): the head leaving in that second never stopped.
    pub(crate) joined_empty: [u32; LANES],
    /// Vehicles of each approach that joined a lane in this job: the index of its entry
    /// queue's head in the table's list of its vehicles.
    pub(crate) joined: [u32; APPROACHES],
    /// Next pedestrian of the table's pushes, and its time (NEVER when none is left).
    pub(crate) pedestrian: u32,
    pub(crate) pedestrian_next: u32,
    /// Second at which a vehicle last drove over each lane's advance loop to stand short of
    /// it and off the stop-bar zone (NEVER before any): the loop saw it in that second.
    pub(crate) loop_passed_at: [u32; LANES],
    pub(crate) r: JobResult,
}

impl<'a> Walk<'a> {
    /// Whether the head of approach `i`'s (non-empty) lane L is a left-turner.
    fn head_is_left(&self, i: usize) -> bool {
        if !carries_throughs(self.params, lane_index(i, LANE_L)) {
            return true;
        }
        match self.params.lane_choice {
            LANE_CHOICE_FIXED => {
                let l = lane_index(i, LANE_L);
                self.entries[(self.table.lane_l[i] + self.head[l]) as usize] == LEFT
            }
            LANE_CHOICE_SHORTEST => self.s.queue[lane_index(i, LANE_L)] == self.s.lefts[i],
            _ => self.s.lane_l_lefts[2 * i] & 1 == 1,
        }
    }

    /// Table event `index`: a vehicle.
    fn event_entry(&self, index: u32) -> u32 {
        self.entries[(self.table.events + index) as usize]
    }

    /// Time of table event `index`, or NEVER past the last one.
    fn event_at(&self, index: u32) -> u32 {
        event_time(self.table, self.entries, index)
    }

    /// A lane's queue grew or shrank by one: keep the critical-lane counts in step.
    fn queue_changed(&mut self, l: usize, grew: bool) {
        let q = self.s.queue[l];
        let i = l / LANES_PER_APPROACH;
        if grew && q == self.critical_queue[l] + 1 {
            self.critical_lanes[i] += 1;
        } else if !grew && q == self.critical_queue[l] {
            self.critical_lanes[i] -= 1;
        }
    }

    /// The lane group an arriving vehicle joins: its drawn one under the fixed and changing
    /// choices; else lefts take L, rights R, and a through vehicle, of the groups that carry
    /// throughs, the one with the fewest vehicles a lane of M, R and L (L only while no
    /// left-turner waits in it), ties in that order.
    fn join_lane(&self, v: u32) -> usize {
        let i = vehicle_approach(v);
        let movement = vehicle_movement(v);
        if drawn_lanes(self.params) {
            return vehicle_lane(v);
        }
        if movement == LEFT {
            return LANE_L;
        }
        if movement == RIGHT {
            return LANE_R;
        }
        let p = self.params;
        let b = lane_index(i, 0);
        let q = &self.s.queue[b..][..LANES_PER_APPROACH];
        let fewer = |x: usize, y: usize| fewer_per_lane(p, b + x, q[x], b + y, q[y]);
        let mut lane = LANE_M;
        if carries_throughs(p, b + LANE_R) && fewer(LANE_R, LANE_M) {
            lane = LANE_R;
        }
        let shared = p.lane_choice == LANE_CHOICE_SHARED;
        if carries_throughs(p, b + LANE_L) && (self.s.lefts[i] == 0 || shared) && fewer(LANE_L, lane) {
            lane = LANE_L;
        }
        lane
    }

    /// Where lane L is ordered: the vehicle joining approach `i`'s lane L at place `k` from
    /// the stop line is a left-turner.
    fn mark_left(&mut self, i: usize, k: u32) {
        // An exclusive lane L holds only left-turners: it keeps no order (and may hold more).
        if lane_l_ordered(self.params) && carries_throughs(self.params, lane_index(i, LANE_L)) {
            self.s.lane_l_lefts[2 * i + (k / 32) as usize] |= 1 << (k % 32);
        }
    }

    /// Where lane L is ordered: a vehicle left approach `i`'s lane L, the places `ahead` of it
    /// (a mask of the low word: 0 for the head) stay, those behind it move up one.
    fn lane_l_moves_up(&mut self, i: usize, ahead: u32) {
        if lane_l_ordered(self.params) {
            let [lo, hi] = [self.s.lane_l_lefts[2 * i], self.s.lane_l_lefts[2 * i + 1]];
            self.s.lane_l_lefts[2 * i] = (lo & ahead) | ((lo >> 1) & !ahead) | (hi << 31);
            self.s.lane_l_lefts[2 * i + 1] = hi >> 1;
        }
    }

    /// The head of approach `i`'s entry queue (which must not be empty).
    fn entry_head(&self, i: usize) -> u32 {
        self.entries[(self.table.vehicles[i] + self.joined[i]) as usize]
    }

    /// Whether lane group `l` of approach `i` has room for one more: below its storage (a
    /// left-turner always is, where `lefts_overflow` and lane L is no bay), and, for a bay, its
    /// entrance clear.
    fn has_room(&self, i: usize, l: usize, left: bool) -> bool {
        let p = self.params;
        let overflows = left && lefts_overflow(p) && p.entrance[l] == UNBOUNDED;
        let beside = lane_index(i, p.beside[l] as usize);
        (self.s.queue[l] < p.storage[l] || overflows) && self.s.queue[beside] <= p.entrance[l]
    }

    /// Vehicle `v` of approach `i` joins the back of the lane group it takes at second `t`, if
    /// that group has room (`has_room`); returns whether it did. `arriving`: it arrives now
    /// (else it comes from the entry queue, and has stopped).
    fn enter_lane(&mut self, i: usize, v: u32, t: u32, horizon: u32, arriving: bool) -> bool {
        let l = lane_index(i, self.join_lane(v));
        if !self.has_room(i, l, vehicle_movement(v) == LEFT) {
            return false;
        }
        self.r.delay[l] = self.r.delay[l].wrapping_add(horizon - t);
        if arriving && self.measures & MEASURE_STOPS != 0 && self.s.queue[l] == 0 {
            self.joined_empty[l] = t;
        }
        if passes_loop(self.params, l, self.s.queue[l]) {
            self.loop_passed_at[l] = t;
        }
        if vehicle_movement(v) == LEFT {
            self.s.lefts[i] += 1;
            self.mark_left(i, self.s.queue[l]);
        }
        self.s.queue[l] += 1;
        self.queue_changed(l, true);
        self.joined[i] += 1;
        true
    }

    /// The entry queues' heads move into lanes with room, in order; then the vehicles whose
    /// time has come join the back of their lane's queue, or of their approach's entry queue
    /// when it already holds vehicles or their lane is full.
    fn admit_arrivals(&mut self, t: u32, horizon: u32) {
        for i in 0..APPROACHES {
            self.admit_entry_queue(i, t, horizon);
        }
        while self.next <= t {
            let v = self.event_entry(self.event);
            let i = vehicle_approach(v);
            self.r.stops[i] += (self.measures & MEASURE_STOPS != 0) as u32;
            self.sqs += 1;
            if self.s.entry[i] > 0 || !self.enter_lane(i, v, t, horizon, true) {
                self.s.entry[i] += 1;
                self.r.entry_delay[i] = self.r.entry_delay[i].wrapping_add(horizon - t);
            }
            self.event += 1;
            self.next = self.event_at(self.event);
        }
    }

    /// The heads of approach `i`'s entry queue move into lanes with room, in order.
    fn admit_entry_queue(&mut self, i: usize, t: u32, horizon: u32) {
        while self.s.entry[i] > 0 && self.enter_lane(i, self.entry_head(i), t, horizon, false) {
            self.s.entry[i] -= 1;
            self.r.entry_delay[i] = self.r.entry_delay[i].wrapping_sub(horizon - t);
        }
    }

    /// Actuated: the pedestrians whose time has come push the button of their phase's walk.
    fn admit_pedestrians(&mut self, t: u32) {
        while self.pedestrian_next <= t {
            let p = self.entries[(self.table.pedestrians + self.pedestrian) as usize];
            self.s.walk |= 1 << pedestrian_phase(p);
            self.pedestrian += 1;
            self.pedestrian_next = pedestrian_time_at(self.table, self.entries, self.pedestrian);
        }
    }

    /// Time of approach `o`'s first through/right arrival after second `t` (NEVER if none).
    fn next_conflict(&mut self, o: usize, t: u32) -> u32 {
        next_conflict_after(self.table, self.entries, &mut self.conflict[o], o, t)
    }

    /// A permitted left of approach `i` may go when no opposing through/right vehicle crossed
    /// within the last `left_gap` seconds and, while the opposing throughs have their green,
    /// none waits at the stop line and none arrives within the next `critical_gap`. An opposing
    /// left-turner at the head of its lane L does not block (the two go together).
    fn left_clear(&mut self, stage: Stage, i: usize, t: u32) -> bool {
        let o = i ^ 2;
        let opposed = stage.flow & self.params.through_phases[o] != 0;
        let waiting = self.s.queue[lane_index(o, LANE_M)] > 0
            || self.s.queue[lane_index(o, LANE_R)] > 0
            || (self.s.queue[lane_index(o, LANE_L)] > 0 && !self.head_is_left(o));
        t + AGE_CAP - self.crossed_at[o] > self.params.left_gap
            && !(opposed && (waiting || self.next_conflict(o, t) < t + self.params.critical_gap))
    }

    /// The head vehicle of lane `lane` of approach `i` leaves at second `t`, so it stops adding
    /// to the delay from now to the horizon; a left-turner holds the lane for `left_headway`.
    fn depart(&mut self, i: usize, lane: usize, left_headway: u32, t: u32, horizon: u32) {
        let l = lane_index(i, lane);
        let left = lane == LANE_L && self.head_is_left(i);
        if self.joined_empty[l] == t {
            self.r.stops[i] -= 1;
        }
        let headway = if left { left_headway } else { self.params.saturation_headway[l] };
        self.leave(i, lane, 0, left, headway, t, horizon);
    }

    /// A vehicle of lane `lane` of approach `i` leaves at second `t`: its head, or in lane L the
    /// one behind the places `ahead` (a mask of its low word), holding the lane for `headway`.
    /// Anyone but a left-turner crosses the opposing left-turners' path.
    #[allow(clippy::too_many_arguments)] // as its WGSL twin, which has no structs of arguments
    fn leave(&mut self, i: usize, lane: usize, ahead: u32, left: bool, headway: u32, t: u32, horizon: u32) {
        let l = lane_index(i, lane);
        self.r.delay[l] = self.r.delay[l].wrapping_sub(horizon - t);
        self.head[l] += 1;
        self.s.queue[l] -= 1;
        self.sqs -= 1;
        self.queue_changed(l, false);
        if lane == LANE_L {
            self.lane_l_moves_up(i, ahead);
        }
        self.free_at[l] = next_free(self.free_at[l], t, headway);
        if left {
            self.s.lefts[i] -= 1;
        } else {
            self.crossed_at[i] = t + AGE_CAP;
        }
    }

    /// With approach `i`'s left-turner blocked at the head of lane L and waiting inside the
    /// junction (`lefts_in_junction`, ordered lane L): the through behind it goes at the
    /// saturation headway, as it does in SUMO (docs/model.md); a left-turner behind it waits at
    /// the stop line. Returns whether it went.
    fn pass_waiting_left(&mut self, i: usize, t: u32, horizon: u32) -> bool {
        let l = lane_index(i, LANE_L);
        let through_behind = self.s.queue[l] > 1 && self.s.lane_l_lefts[2 * i] & 2 == 0;
        let p = self.params;
        if p.lefts_in_junction == 0 || !lane_l_ordered(p) || !carries_throughs(p, l) || !through_behind {
            return false;
        }
        // It never joined an empty lane, so it stopped (unlike the head in `depart`).
        self.leave(i, LANE_L, 1, false, self.params.saturation_headway[l], t, horizon);
        true
    }

    /// Under the changing choice, with approach `i`'s left-turner blocked at the head of lane L:
    /// the first through vehicle behind it, within its first 32 places, changes to the back of
    /// lane M if M has room (one a second: SUMO's drivers leave a lane stopped behind a
    /// left-turner; docs/model.md).
    fn change_out_of_lane_l(&mut self, i: usize, t: u32, horizon: u32) {
        let (l, m) = (lane_index(i, LANE_L), lane_index(i, LANE_M));
        let (lo, q) = (self.s.lane_l_lefts[2 * i], self.s.queue[l]);
        // The lowest clear bit of the low word (bit 0, the head, is set): the first through.
        let through = !lo & lo.wrapping_add(1);
        let in_queue = through != 0 && (q >= 32 || through < 1 << q);
        if self.params.lane_choice != LANE_CHOICE_CHANGING
            || !carries_throughs(self.params, l)
            || !in_queue
            || self.s.queue[m] >= self.params.storage[m]
        {
            return;
        }
        // Its delay so far stays with lane L; from now on it waits in M.
        self.r.delay[l] = self.r.delay[l].wrapping_sub(horizon - t);
        self.r.delay[m] = self.r.delay[m].wrapping_add(horizon - t);
        self.s.queue[l] -= 1;
        self.queue_changed(l, false);
        self.s.queue[m] += 1;
        self.queue_changed(m, true);
        self.r.lane_changes[i] += 1;
        self.lane_l_moves_up(i, through - 1);
    }

    /// Whether the head of approach `i`'s lane L is a left-turner that its headway would let go
    /// at `t`, permitted and not protected, that finds no gap.
    fn left_blocked(&mut self, stage: Stage, i: usize, t: u32) -> bool {
        let l = lane_index(i, LANE_L);
        let permitted = stage.flow & self.params.left_permitted[i] != 0;
        // On its green arrow: protected.
        let arrow = stage.flow & self.params.left_protected[i] != 0;
        permitted
            && !arrow
            && self.s.queue[l] > 0
            && may_discharge(self.free_at[l], t)
            && self.head_is_left(i)
            && !self.left_clear(stage, i, t)
    }

    /// Each lane of an approach whose movements have effective green discharges one vehicle if
    /// its headway allows: throughs and rights on their phase's flow, a left-turner at the
    /// head of lane L on its protected phase's (at the saturation headway) or on its permitted
    /// phase's if the opposing stream is clear (else it blocks the lane). In the rest of a
    /// permitting phase's intergreen only sneakers (left-turners at the head of lane L) clear.
    /// In a green's start-up lost time nobody moves.
    fn discharge(&mut self, stage: Stage, t: u32, horizon: u32) {
        // Judged on the queues before anyone moves, so approach and lane order do not matter.
        let mut blocked = [false; APPROACHES];
        for (i, b) in blocked.iter_mut().enumerate() {
            *b = self.left_blocked(stage, i, t);
        }
        for (i, &left_blocked) in blocked.iter().enumerate() {
            self.discharge_approach(stage, i, left_blocked, t, horizon);
        }
    }

    /// Approach `i`'s lane groups (`discharge`), its left-turner at the head of lane L blocked
    /// for want of a gap in `left_blocked`.
    fn discharge_approach(&mut self, stage: Stage, i: usize, left_blocked: bool, t: u32, horizon: u32) {
        let p = self.params;
        let through = stage.flow & p.through_phases[i] != 0;
        let arrow = stage.flow & p.left_protected[i] != 0;
        let left = arrow || stage.flow & p.left_permitted[i] != 0;
        if through || left {
            self.s.sneaked[i] = 0;
            let left_headway =
                if arrow { p.saturation_headway[lane_index(i, LANE_L)] } else { p.follow_up[i] };
            for lane in 0..LANES_PER_APPROACH {
                let moves = [through, left && !left_blocked];
                self.discharge_group(i, lane, moves, left_headway, t, horizon);
            }
            // Lane L lost the second unless a through went past the waiting left-turner.
            let passed = left_blocked && self.pass_waiting_left(i, t, horizon);
            self.r.left_blocked[i] += (left_blocked && !passed) as u32;
            if left_blocked {
                self.change_out_of_lane_l(i, t, horizon);
            }
        } else if stage.clearing & p.left_permitted[i] != 0 {
            let l = lane_index(i, LANE_L);
            for _ in 0..p.lanes[l] {
                if self.s.queue[l] > 0 && self.head_is_left(i) && self.s.sneaked[i] < p.sneakers[i] {
                    self.s.sneaked[i] += 1;
                    self.depart(i, LANE_L, p.follow_up[i], t, horizon);
                }
            }
        }
    }

    /// Lane group `lane` of approach `i`: one vehicle a lane at most, each when the group's
    /// clock allows, a left-turner at its head if the lefts move, anyone else if the throughs
    /// do (`moves`: throughs, lefts).
    fn discharge_group(
        &mut self,
        i: usize,
        lane: usize,
        moves: [bool; 2],
        left_headway: u32,
        t: u32,
        horizon: u32,
    ) {
        let l = lane_index(i, lane);
        for _ in 0..self.params.lanes[l] {
            if self.s.queue[l] > 0 && may_discharge(self.free_at[l], t) {
                let goes = if lane == LANE_L && self.head_is_left(i) { moves[1] } else { moves[0] };
                if goes {
                    self.depart(i, lane, left_headway, t, horizon);
                }
            }
        }
    }

    /// Queues after departures: maxima (of the job and of the cycle), critical seconds, and
    /// seconds of green (shown and effective). (Branch-free: a test per approach for "did it grow" costs more in
    /// mispredictions than the sums it would save.)
    fn measure(&mut self, stage: Stage) {
        for i in 0..APPROACHES {
            let q = self.approach_queue(i);
            self.r.max_queue[i] = self.r.max_queue[i].max(q);
            self.s.cycle_max[i] = self.s.cycle_max[i].max(q);
            self.r.critical[i] += (self.critical_lanes[i] > 0) as u32;
        }
        self.r.max_sqs = self.r.max_sqs.max(self.sqs);
        for p in 0..PHASES {
            self.r.green[p] += (stage.green >> p) & 1;
            self.r.effective_green[p] += (stage.flow >> p) & 1;
        }
    }

    /// Vehicles queued on approach `i`: in its lanes and upstream of them.
    fn approach_queue(&self, i: usize) -> u32 {
        let b = i * LANES_PER_APPROACH;
        self.s.queue[b] + self.s.queue[b + 1] + self.s.queue[b + 2] + self.s.entry[i]
    }

    /// What lane group `l`'s detectors see: all of its queue under whole-queue detection, else
    /// `lane_detected` and one that passed its loop in second `t`.
    fn lane_seen(&self, l: usize, t: u32) -> u32 {
        let q = self.s.queue[l];
        if self.params.stop_bar_zone[0] == UNBOUNDED {
            return q;
        }
        lane_detected(self.params, l, q) + (self.loop_passed_at[l] == t) as u32
    }

    /// Vehicles each phase's detectors see (`seen[phase]`; `seen[0]` gathers the groups with
    /// none): per lane group those on its stop-bar zone and advance loop (`lane_detected`) and
    /// one that passed the loop in this second; under whole-queue detection all of its queue,
    /// and each approach's entry queue (`entry_phase`). With nothing queued downstream, a
    /// phase's pressure is what its detectors see.
    fn phase_seen(&self, t: u32) -> [u32; PHASE_SLOTS] {
        let p = self.params;
        let mut seen = [0; PHASE_SLOTS];
        for l in 0..LANES {
            seen[p.detector_phase[l] as usize] += self.lane_seen(l, t);
        }
        if p.stop_bar_zone[0] == UNBOUNDED {
            for i in 0..APPROACHES {
                seen[p.entry_phase[i] as usize] += self.s.entry[i];
            }
        }
        seen
    }

    /// The phases with a call (a mask): seen by their detectors, on recall, or walk phases of
    /// a side a pedestrian waits for.
    fn calls(&self, seen: &[u32; PHASE_SLOTS]) -> u32 {
        let p = self.params;
        let mut calls = p.recall;
        for (phase, &n) in seen.iter().enumerate().skip(1) {
            calls |= ((n > 0) as u32) << (phase - 1);
        }
        for side in 0..SIDES as u32 {
            if (self.s.walk >> side) & 1 == 1 {
                calls |= side_phases(p, side) & p.walk_phases;
            }
        }
        calls
    }

    /// Stop-bar presence: each ring's gap counts the seconds since its phase's detectors were
    /// last occupied (a vehicle stands at or crosses one of its stop lines, after the
    /// second's arrivals).
    fn read_detectors(&mut self, t: u32) {
        let seen = self.phase_seen(t);
        for ring in 0..RINGS {
            let at = self.s.ring_interval[ring];
            if at != AT_BARRIER {
                let phase = ring_phase(self.params, ring, self.s.side, at);
                let gap = &mut self.s.ring_gap[ring];
                *gap = if seen[phase as usize] > 0 { 0 } else { (*gap + 1).min(AGE_CAP) };
            }
        }
    }

    /// Actuated: ring `ring`'s green of `phase` may end once it has run its minimum (its
    /// walk's where its side times one), when its detectors have been clear for the passage
    /// time (gap-out) or it has run its maximum (max-out).
    fn gaps_or_maxes_out(&self, ring: usize, phase: u32) -> bool {
        let p = self.params;
        let q = (phase - 1) as usize;
        let pos = self.s.ring_pos[ring];
        let walks = (self.s.walk >> (2 + self.s.side)) & 1 == 1;
        let min_green = if walks { p.walk_min_green[q] } else { p.min_green[q] };
        pos >= min_green && (self.s.ring_gap[ring] >= p.passage || pos >= p.max_green[q])
    }

    /// Which rings' greens end this second. A green that some later phase of its ring on the
    /// side has a call for ends by the mode's rule (actuated: `gaps_or_maxes_out`;
    /// max-pressure: at a slot boundary once it has run its minimum, if that phase's pressure
    /// is higher). A ring's last green of the side is ready for the barrier when a phase
    /// across it has a call and it gaps or maxes out (actuated), or has run its minimum
    /// (max-pressure); with no call it rests. Last greens end together, once every ring is
    /// ready or at the barrier (and, under max-pressure, at a slot boundary the best pair of
    /// phases across it has the higher pressure), or each on its own where gap-out is per ring.
    fn greens_end(&self, mode: u32, seen: &[u32; PHASE_SLOTS], calls: u32) -> [bool; RINGS] {
        let p = self.params;
        let side = self.s.side;
        let at_slot = mode == MODE_MAX_PRESSURE && self.s.side_pos % p.pressure_slot == 0;
        let across = calls & side_phases(p, 1 - side) != 0;
        let mut ends = [false; RINGS];
        let mut last = [false; RINGS];
        let mut ready = true;
        let (mut own, mut best) = (0, 0);
        for ring in 0..RINGS {
            best += self.best_pressure(ring, 1 - side, seen);
            let at = self.s.ring_interval[ring];
            if at == AT_BARRIER {
                continue;
            }
            if at % 2 == 1 {
                ready = false;
                continue;
            }
            let phase = ring_phase(p, ring, side, at);
            own += seen[phase as usize];
            let next = next_green(p, ring, side, at / 2 + 1, calls);
            let ran_min = self.s.ring_pos[ring] >= p.pressure_min_green[(phase - 1) as usize];
            if next != AT_BARRIER {
                ready = false;
                ends[ring] = if mode == MODE_ACTUATED {
                    self.gaps_or_maxes_out(ring, phase)
                } else {
                    at_slot
                        && ran_min
                        && seen[ring_phase(p, ring, side, next) as usize] > seen[phase as usize]
                };
            } else if mode == MODE_ACTUATED {
                last[ring] = true;
                let gapped = across && self.gaps_or_maxes_out(ring, phase);
                ready &= gapped;
                ends[ring] = gapped && p.simultaneous_gap_out == 0;
            } else {
                last[ring] = true;
                ready &= ran_min;
            }
        }
        let crosses = ready && (mode == MODE_ACTUATED || (at_slot && best > own));
        for (end, &is_last) in ends.iter_mut().zip(&last) {
            *end |= is_last && crosses;
        }
        ends
    }

    /// Max-pressure: the highest pressure of ring `ring`'s phases on side `side` (0: none).
    fn best_pressure(&self, ring: usize, side: u32, seen: &[u32; PHASE_SLOTS]) -> u32 {
        let mut best = 0;
        for k in 0..PHASES_PER_SIDE {
            let phase = self.params.sequence[sequence_index(ring, side as usize, k)];
            best = best.max(seen[phase as usize] * (phase != NO_PHASE) as u32);
        }
        best
    }

    /// Ring `ring`'s interval after this second: a green that ends goes to its clearance
    /// (skipped where it lasts 0 s), a clearance that has lasted its side's goes to the ring's
    /// next phase on the side with a call, else to the barrier.
    fn advance_ring(&mut self, ring: usize, green_ends: bool, calls: u32) {
        let p = self.params;
        let side = self.s.side;
        let clearance = p.clearance[side as usize];
        let at = self.s.ring_interval[ring];
        let ends = if at % 2 == 0 { green_ends } else { self.s.ring_pos[ring] >= clearance };
        if at == AT_BARRIER || !ends {
            return;
        }
        let mut next = at + 1 + (at % 2 == 0 && clearance == 0) as u32;
        if next % 2 == 0 {
            next = next_green(p, ring, side, next / 2, calls);
        }
        self.s.ring_interval[ring] = next;
        self.s.ring_pos[ring] = 0;
        self.s.ring_gap[ring] = 0;
    }

    /// Both rings at the barrier cross it together: each ring starts its first phase on the
    /// new side with a call, else its dual-entry phase there, else waits at the barrier.
    /// Returns whether a new cycle (side 0) began.
    fn cross_barrier(&mut self, calls: u32) -> bool {
        let p = self.params;
        let side = 1 - self.s.side;
        self.s.side = side;
        self.s.side_pos = 0;
        for ring in 0..RINGS {
            let called = next_green(p, ring, side, 0, calls);
            self.s.ring_interval[ring] =
                if called != AT_BARRIER { called } else { next_green(p, ring, side, 0, p.dual_entry) };
            self.s.ring_pos[ring] = 0;
            self.s.ring_gap[ring] = 0;
        }
        self.start_walk();
        if side == 0 {
            self.s.cycle_pos = 0;
        }
        side == 0
    }

    /// Plan mode: a new plan takes effect only when a new cycle starts. Returns whether one did.
    fn advance_plan(&mut self, job: &Job) -> bool {
        self.s.cycle_pos += 1;
        if self.s.cycle_pos >= self.s.cycle {
            self.s.cycle_pos = 0;
            self.s.cycle = job.next_cycle;
            self.s.green = job.next_green;
            return true;
        }
        false
    }

    /// Field mode: the table's signal in second `t` of the job.
    fn field_second(&self, t: u32) -> u32 {
        self.entries[(self.table.signal + t) as usize]
    }

    /// Field mode: the timing says where its cycles end. Returns whether one did.
    fn advance_field(&mut self, t: u32) -> bool {
        self.s.cycle_pos += 1;
        let ended = self.field_second(t) & FIELD_CYCLE_ENDS != 0;
        if ended {
            self.s.cycle_pos = 0;
        }
        ended
    }

    /// Actuated and max-pressure: each ring's greens end by the mode's rule, its intergreens
    /// after its side's clearance; both rings at the barrier cross it. Returns whether a new
    /// cycle (side 0's greens) started.
    fn advance_rings(&mut self, mode: u32, t: u32) -> bool {
        self.s.cycle_pos += 1;
        self.s.side_pos += 1;
        for pos in &mut self.s.ring_pos {
            *pos += 1;
        }
        let seen = self.phase_seen(t);
        let calls = self.calls(&seen);
        let ends = self.greens_end(mode, &seen, calls);
        for (ring, &green_ends) in ends.iter().enumerate() {
            self.advance_ring(ring, green_ends, calls);
        }
        self.s.ring_interval.iter().all(|&at| at == AT_BARRIER) && self.cross_barrier(calls)
    }

    /// A side whose greens start times the walk if a pedestrian waits for it (who no longer
    /// waits).
    fn start_walk(&mut self) {
        let side = self.s.side;
        let called = (self.s.walk >> side) & 1;
        self.s.walk = (self.s.walk & !(5 << side)) | (called << (2 + side));
    }

    /// A cycle ended: record its maximum approach queues (the first CYCLE_SLOTS of the job).
    pub(crate) fn record_cycle(&mut self) {
        let k = self.r.cycles as usize;
        if k < CYCLE_SLOTS {
            let words = pack_cycle_queues(self.s.cycle_max);
            self.r.cycle_queues[2 * k] = words[0];
            self.r.cycle_queues[2 * k + 1] = words[1];
        }
        self.r.cycles += 1;
        self.s.cycle_max = [0; APPROACHES];
    }

    fn advance_signal(&mut self, job: &Job, t: u32) {
        let cycle_ended = match job.mode {
            MODE_PLAN => self.advance_plan(job),
            MODE_FIELD => self.advance_field(t),
            _ => self.advance_rings(job.mode, t),
        };
        if cycle_ended {
            self.record_cycle();
        }
    }

    /// Job start: timers become absolute seconds; the queue carried in waits from the start.
    fn begin(&mut self, horizon: u32) {
        if self.measures & MEASURE_PER_SECOND == 0 {
            // Not measured, so not carried either: every cycle's maxima stay 0.
            self.s.cycle_max = [0; APPROACHES];
        }
        self.next = self.event_at(0);
        self.pedestrian_next = pedestrian_time_at(self.table, self.entries, 0);
        for l in 0..LANES {
            self.free_at[l] = self.s.wait[l];
            let q = self.s.queue[l];
            self.r.delay[l] = q.wrapping_mul(horizon);
            self.sqs += q;
            self.critical_lanes[l / LANES_PER_APPROACH] += (q > self.critical_queue[l]) as u32;
        }
        for i in 0..APPROACHES {
            self.crossed_at[i] = AGE_CAP - self.s.cross_age[i].min(AGE_CAP);
            let waiting = self.s.entry[i];
            self.r.entry_delay[i] = waiting.wrapping_mul(horizon);
            self.sqs += waiting;
        }
    }

    /// Job end at `horizon`: FIR/FOR are counted from the lanes, timers go back to relative
    /// form.
    fn finish(&mut self, start: &PlantState, horizon: u32) {
        for i in 0..APPROACHES {
            for lane in 0..LANES_PER_APPROACH {
                let l = lane_index(i, lane);
                self.r.departed[i] += self.head[l];
                self.r.lane_departed[l] = self.head[l];
                self.r.arrived[i] += self.head[l] + self.s.queue[l] - start.queue[l];
                self.s.wait[l] = self.free_at[l].saturating_sub(horizon * TICKS_PER_S);
            }
            self.s.cross_age[i] = (horizon + AGE_CAP - self.crossed_at[i]).min(AGE_CAP);
            self.r.arrived[i] += self.s.entry[i];
            self.r.arrived[i] -= start.entry[i];
        }
        self.r.seconds = horizon;
    }
}

impl<'a> Walk<'a> {
    /// A job about to start: timers become absolute seconds (`begin`).
    pub(crate) fn new(
        params: &'a PlantParams,
        tables: &'a [ArrivalTable],
        entries: &'a [u32],
        job: &Job,
    ) -> Walk<'a> {
        let mut w = Walk {
            params,
            table: &tables[job.table as usize],
            entries,
            s: job.state,
            measures: job.measures,
            head: [0; LANES],
            event: 0,
            next: NEVER,
            conflict: [0; APPROACHES],
            free_at: [0; LANES],
            crossed_at: [0; APPROACHES],
            sqs: 0,
            critical_lanes: [0; APPROACHES],
            critical_queue: params.lanes.map(|n| n * (params.detector_distance / params.vehicle_spacing)),
            joined_empty: [NEVER; LANES],
            joined: [0; APPROACHES],
            loop_passed_at: [NEVER; LANES],
            pedestrian: 0,
            pedestrian_next: NEVER,
            r: JobResult::default(),
        };
        w.begin(job.horizon);
        w
    }

    /// Second `t` of the job.
    pub(crate) fn second(&mut self, job: &Job, t: u32) {
        let stage = if job.mode == MODE_FIELD {
            field_stage(self.field_second(t))
        } else {
            signal_stage(&self.s, self.params, job.mode)
        };
        self.admit_arrivals(t, job.horizon);
        if job.mode == MODE_ACTUATED {
            self.admit_pedestrians(t);
        }
        if job.mode == MODE_ACTUATED || job.mode == MODE_MAX_PRESSURE {
            self.read_detectors(t);
        }
        self.discharge(stage, t, job.horizon);
        if self.measures & MEASURE_PER_SECOND != 0 {
            self.measure(stage);
        }
        self.advance_signal(job, t);
    }

    /// What the job measured, and where it left the plant.
    pub(crate) fn end(mut self, job: &Job) -> JobResult {
        self.finish(&job.state, job.horizon);
        self.r.end = self.s;
        self.r
    }
}

/// Simulate one job. The kernel entry point in `plant.wgsl` does the same per invocation.
pub fn run_job(params: &PlantParams, tables: &[ArrivalTable], entries: &[u32], job: &Job) -> JobResult {
    let mut w = Walk::new(params, tables, entries, job);
    for t in 0..job.horizon {
        w.second(job, t);
    }
    w.end(job)
}
