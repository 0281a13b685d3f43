//! The intersection plant: an integer, 1-second, vertical-queue model (docs/model.md, "The
//! intersection model"). This is the Rust mirror of `shaders/plant.wgsl`: the same functions,
//! in the same order, with the same names, so the two can be read side by side.
//!
//! Within one second: admit arrivals, discharge, measure, advance the signal.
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

use crate::layout::*;

/// What the signal shows the phase it serves this second.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stage {
    /// 0 = phase A (approaches 1 and 3), 1 = phase B (approaches 2 and 4).
    pub phase: u32,
    pub green: bool,
}

/// Green A, yellow A, green B, yellow B, from the position in the cycle.
pub fn signal_stage(s: &PlantState, yellow: u32) -> Stage {
    let p = s.cycle_pos;
    if p < s.green_a {
        Stage { phase: 0, green: true }
    } else if p < s.green_a + yellow {
        Stage { phase: 0, green: false }
    } else if p + yellow < s.cycle {
        Stage { phase: 1, green: true }
    } else {
        Stage { phase: 1, green: false }
    }
}

/// One job in flight. The WGSL kernel keeps the same fields in private variables.
pub struct Walk<'a> {
    params: &'a PlantParams,
    table: &'a ArrivalTable,
    entries: &'a [u32],
    s: PlantState,
    /// Index (in the lane's arrival list) of the vehicle at the head of each queue.
    head: [u32; LANES],
    /// Next admission event of the table, and its time (NEVER when none is left).
    event: u32,
    next: u32,
    /// Second from which each lane may discharge again (saturation headway).
    free_at: [u32; LANES],
    /// Second of each approach's last through/right crossing, shifted by AGE_CAP so that a
    /// crossing before the job stays non-negative.
    crossed_at: [u32; APPROACHES],
    /// Vehicles queued at the intersection (SQS), kept up to date by admissions/departures.
    sqs: u32,
    /// Lanes per approach whose queue is longer than the detector distance.
    critical_lanes: [u32; APPROACHES],
    /// Queue length above which a lane is critical.
    critical_queue: u32,
    r: JobResult,
}

impl<'a> Walk<'a> {
    fn entry(&self, lane: usize, index: u32) -> u32 {
        self.entries[(self.table.offset[lane] + index) as usize]
    }

    fn head_movement(&self, lane: usize) -> u32 {
        arrival_movement(self.entry(lane, self.head[lane]))
    }

    /// Time of the table's admission event `index`, or NEVER past the last one.
    fn event_at(&self, index: u32) -> u32 {
        if index < self.table.events_len {
            event_time(self.entries[(self.table.events + index) as usize])
        } else {
            NEVER
        }
    }

    /// A lane's queue grew or shrank by one: keep the critical-lane counts in step.
    fn queue_changed(&mut self, l: usize, grew: bool) {
        let q = self.s.queue[l];
        let i = l / LANES_PER_APPROACH;
        if grew && q == self.critical_queue + 1 {
            self.critical_lanes[i] += 1;
        } else if !grew && q == self.critical_queue {
            self.critical_lanes[i] -= 1;
        }
    }

    /// Vehicles whose time has come join the back of their lane's queue.
    fn admit_arrivals(&mut self, t: u32, horizon: u32) {
        while self.next <= t {
            let l = event_lane(self.entries[(self.table.events + self.event) as usize]) as usize;
            self.r.delay[l] = self.r.delay[l].wrapping_add(horizon - t);
            self.s.queue[l] += 1;
            self.sqs += 1;
            self.queue_changed(l, true);
            self.event += 1;
            self.next = self.event_at(self.event);
        }
    }

    /// A permissive left of approach `i` may go when no opposing through/right vehicle waits at
    /// the stop line and none crossed within the last `left_gap` seconds. An opposing
    /// left-turner at the head of its lane L does not block (the two go together).
    fn left_clear(&self, i: usize, t: u32) -> bool {
        let o = i ^ 2;
        let opp_l = lane_index(o, LANE_L);
        let waiting = self.s.queue[lane_index(o, LANE_M)] > 0
            || self.s.queue[lane_index(o, LANE_R)] > 0
            || (self.s.queue[opp_l] > 0 && self.head_movement(opp_l) != LEFT);
        !waiting && t + AGE_CAP - self.crossed_at[o] > self.params.left_gap
    }

    /// The head vehicle of lane `l` (approach `i`) leaves at second `t`, so it stops adding to
    /// the delay from now to the horizon.
    fn depart(&mut self, i: usize, l: usize, t: u32, horizon: u32) {
        let movement = self.head_movement(l);
        self.r.delay[l] = self.r.delay[l].wrapping_sub(horizon - t);
        self.head[l] += 1;
        self.s.queue[l] -= 1;
        self.sqs -= 1;
        self.queue_changed(l, false);
        self.free_at[l] = t + self.params.saturation_headway;
        if movement != LEFT {
            self.crossed_at[i] = t + AGE_CAP;
        }
    }

    /// Whether the head of approach `i`'s lane L is a left-turner that may not go at `t`.
    fn left_blocked(&self, i: usize, t: u32) -> bool {
        let l = lane_index(i, LANE_L);
        self.s.queue[l] > 0 && t >= self.free_at[l] && self.head_movement(l) == LEFT && !self.left_clear(i, t)
    }

    /// Green: each lane of the served approaches discharges one vehicle if its headway allows;
    /// a left-turner at the head of lane L needs a clear opposing stream and otherwise blocks
    /// the lane. Yellow: only sneakers (left-turners at the head of lane L) clear.
    fn discharge(&mut self, stage: Stage, t: u32, horizon: u32) {
        let served = [stage.phase as usize, stage.phase as usize + 2];
        if stage.green {
            // Judged on the queues before anyone moves, so lane order does not matter.
            let blocked = [self.left_blocked(served[0], t), self.left_blocked(served[1], t)];
            for (k, &i) in served.iter().enumerate() {
                self.s.sneaked[i] = 0;
                for lane in 0..LANES_PER_APPROACH {
                    let l = lane_index(i, lane);
                    if self.s.queue[l] > 0 && t >= self.free_at[l] && !(lane == LANE_L && blocked[k]) {
                        self.depart(i, l, t, horizon);
                    }
                }
            }
        } else {
            for &i in &served {
                let l = lane_index(i, LANE_L);
                if self.s.queue[l] > 0
                    && self.head_movement(l) == LEFT
                    && self.s.sneaked[i] < self.params.sneakers
                {
                    self.s.sneaked[i] += 1;
                    self.depart(i, l, t, horizon);
                }
            }
        }
    }

    /// Queues after departures: maxima and critical seconds. (Branch-free: a test per approach
    /// for "did it grow" costs more in mispredictions than the sums it would save.)
    fn measure(&mut self) {
        for i in 0..APPROACHES {
            let b = i * LANES_PER_APPROACH;
            let q = self.s.queue[b] + self.s.queue[b + 1] + self.s.queue[b + 2];
            self.r.max_queue[i] = self.r.max_queue[i].max(q);
            self.r.critical[i] += (self.critical_lanes[i] > 0) as u32;
        }
        self.r.max_sqs = self.r.max_sqs.max(self.sqs);
    }

    /// A new plan takes effect only when a new cycle starts.
    fn advance_signal(&mut self, job: &Job) {
        self.s.cycle_pos += 1;
        if self.s.cycle_pos >= self.s.cycle {
            self.s.cycle_pos = 0;
            self.s.cycle = job.next_cycle;
            self.s.green_a = job.next_green_a;
        }
    }

    /// Job start: timers become absolute seconds. The carried queue (time-0 entries at the
    /// front of each lane) is admitted by the first second's events like any arrival.
    fn begin(&mut self) {
        self.next = self.event_at(0);
        for l in 0..LANES {
            self.free_at[l] = self.s.wait[l];
            self.s.queue[l] = 0;
        }
        for i in 0..APPROACHES {
            self.crossed_at[i] = AGE_CAP - self.s.cross_age[i].min(AGE_CAP);
        }
    }

    /// Job end at `horizon`: FIR/FOR are counted from the lane heads, timers go back to
    /// relative form.
    fn finish(&mut self, start: &PlantState, horizon: u32) {
        for i in 0..APPROACHES {
            for lane in 0..LANES_PER_APPROACH {
                let l = lane_index(i, lane);
                self.r.departed[i] += self.head[l];
                self.r.arrived[i] += self.head[l] + self.s.queue[l] - start.queue[l];
                self.s.wait[l] = self.free_at[l].saturating_sub(horizon);
            }
            self.s.cross_age[i] = (horizon + AGE_CAP - self.crossed_at[i]).min(AGE_CAP);
        }
    }
}

/// Simulate one job. The kernel entry point in `plant.wgsl` does the same per invocation.
pub fn run_job(params: &PlantParams, tables: &[ArrivalTable], entries: &[u32], job: &Job) -> JobResult {
    let mut w = Walk {
        params,
        table: &tables[job.table as usize],
        entries,
        s: job.state,
        head: [0; LANES],
        event: 0,
        next: NEVER,
        free_at: [0; LANES],
        crossed_at: [0; APPROACHES],
        sqs: 0,
        critical_lanes: [0; APPROACHES],
        critical_queue: params.detector_distance / params.vehicle_spacing,
        r: JobResult::default(),
    };
    w.begin();
    for t in 0..job.horizon {
        let stage = signal_stage(&w.s, params.yellow);
        w.admit_arrivals(t, job.horizon);
        w.discharge(stage, t, job.horizon);
        w.measure();
        w.advance_signal(job);
    }
    w.finish(&job.state, job.horizon);
    w.r.end = w.s;
    w.r
}
