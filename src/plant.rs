//! The intersection plant: an integer, 1-second, vertical-queue model (SPEC.md, "The
//! intersection model"). This is the Rust mirror of `shaders/plant.wgsl`: the same functions,
//! in the same order, with the same names, so the two can be read side by side.
//!
//! Within one second: age the timers, admit arrivals, discharge, measure, advance the signal.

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

/// One job in flight: the plant state, each lane's head position in its arrival list, and the
/// metrics so far. The WGSL kernel keeps the same three things in private variables.
pub struct Walk<'a> {
    params: &'a PlantParams,
    table: &'a ArrivalTable,
    entries: &'a [u32],
    s: PlantState,
    head: [u32; LANES],
    r: JobResult,
}

impl<'a> Walk<'a> {
    fn entry(&self, lane: usize, index: u32) -> u32 {
        self.entries[(self.table.offset[lane] + index) as usize]
    }

    fn head_movement(&self, lane: usize) -> u32 {
        arrival_movement(self.entry(lane, self.head[lane]))
    }

    /// Headway timers count down; crossing ages count up (capped, see AGE_CAP).
    fn age_timers(&mut self) {
        for l in 0..LANES {
            self.s.wait[l] = self.s.wait[l].saturating_sub(1);
        }
        for i in 0..APPROACHES {
            self.s.cross_age[i] = (self.s.cross_age[i] + 1).min(AGE_CAP);
        }
    }

    /// Vehicles whose time has come join the back of their lane's queue.
    fn admit_arrivals(&mut self, t: u32) {
        for l in 0..LANES {
            let mut tail = self.head[l] + self.s.queue[l];
            while tail < self.table.len[l] && arrival_time(self.entry(l, tail)) <= t {
                tail += 1;
                self.s.queue[l] += 1;
                self.r.arrived[l / LANES_PER_APPROACH] += 1;
            }
        }
    }

    /// A permissive left of approach `i` may go when no opposing through/right vehicle waits at
    /// the stop line and none crossed within the last `left_gap` seconds. An opposing
    /// left-turner at the head of its lane L does not block (the two go together).
    fn left_clear(&self, i: usize) -> bool {
        let o = i ^ 2;
        let opp_l = lane_index(o, LANE_L);
        let waiting = self.s.queue[lane_index(o, LANE_M)] > 0
            || self.s.queue[lane_index(o, LANE_R)] > 0
            || (self.s.queue[opp_l] > 0 && self.head_movement(opp_l) != LEFT);
        !waiting && self.s.cross_age[o] > self.params.left_gap
    }

    fn depart(&mut self, i: usize, l: usize) {
        let movement = self.head_movement(l);
        self.head[l] += 1;
        self.s.queue[l] -= 1;
        self.s.wait[l] = self.params.saturation_headway;
        self.r.departed[i] += 1;
        if movement != LEFT {
            self.s.cross_age[i] = 0;
        }
    }

    /// Green: each lane of the served approaches discharges one vehicle if its headway allows;
    /// a left-turner at the head of lane L needs a clear opposing stream and otherwise blocks
    /// the lane. Yellow: only sneakers (left-turners at the head of lane L) clear.
    fn discharge(&mut self, stage: Stage) {
        let served = [stage.phase as usize, stage.phase as usize + 2];
        // Clearance is judged on the queues before anyone moves, so lane order does not matter.
        let clear = [self.left_clear(served[0]), self.left_clear(served[1])];
        for (k, &i) in served.iter().enumerate() {
            if stage.green {
                self.s.sneaked[i] = 0;
                for lane in 0..LANES_PER_APPROACH {
                    let l = lane_index(i, lane);
                    if self.s.queue[l] == 0 || self.s.wait[l] > 0 {
                        continue;
                    }
                    if lane == LANE_L && self.head_movement(l) == LEFT && !clear[k] {
                        continue;
                    }
                    self.depart(i, l);
                }
            } else {
                let l = lane_index(i, LANE_L);
                if self.s.queue[l] > 0
                    && self.head_movement(l) == LEFT
                    && self.s.sneaked[i] < self.params.sneakers
                {
                    self.s.sneaked[i] += 1;
                    self.depart(i, l);
                }
            }
        }
    }

    /// Queues after departures: delay is their area, plus maxima and critical seconds.
    fn measure(&mut self) {
        let mut sqs = 0;
        for i in 0..APPROACHES {
            let mut q = 0;
            let mut critical = false;
            for lane in 0..LANES_PER_APPROACH {
                let l = lane_index(i, lane);
                let ql = self.s.queue[l];
                self.r.delay[l] += ql;
                q += ql;
                critical |= ql * self.params.vehicle_spacing > self.params.detector_distance;
            }
            self.r.max_queue[i] = self.r.max_queue[i].max(q);
            self.r.critical[i] += critical as u32;
            sqs += q;
        }
        self.r.max_sqs = self.r.max_sqs.max(sqs);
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
}

/// Simulate one job. The kernel entry point in `plant.wgsl` does the same per invocation.
pub fn run_job(
    params: &PlantParams,
    tables: &[ArrivalTable],
    entries: &[u32],
    job: &Job,
) -> JobResult {
    let mut w = Walk {
        params,
        table: &tables[job.table as usize],
        entries,
        s: job.state,
        head: [0; LANES],
        r: JobResult::default(),
    };
    for t in 0..job.horizon {
        let stage = signal_stage(&w.s, params.yellow);
        w.age_timers();
        w.admit_arrivals(t);
        w.discharge(stage);
        w.measure();
        w.advance_signal(job);
    }
    w.r.end = w.s;
    w.r
}
