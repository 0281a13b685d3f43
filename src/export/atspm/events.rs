//! One simulated second as the events a controller logs (Indiana codes): the phases' interval
//! changes, the detectors' on and off, the pedestrians' pushes and signals. The log is kept
//! from second to second (and day to day): an event is logged where something changes.

use crate::engine::layout::{APPROACHES, LANES};
use crate::export::atspm::detectors::{Detectors, Sees};
use crate::ingest::eventlog::Event;
use crate::ingest::indiana::*;
use crate::model::intersection::indication::{Interval, Lights, Lit};

/// Why the controller ends a green, as it logs it.
#[derive(Clone, Copy, Debug)]
pub enum Ending {
    /// By the clock (a plan's split, a max-pressure switch): force-off.
    ForceOff,
    /// Actuated: max-out where the green ran its maximum (`max_green[p - 1]`), else gap-out.
    GapOrMax([u32; 8]),
    /// Not known (a field log's greens): no termination event.
    Unknown,
}

/// What happened in one second.
pub struct Second<'a> {
    pub lights: Lights,
    /// Per lane group: a vehicle stood at or crossed its stop line; vehicles that crossed it.
    pub occupied: [bool; LANES],
    pub departed: [u32; LANES],
    /// Arrivals per approach and turn (left, through, right).
    pub arrivals: [[u32; 3]; APPROACHES],
    /// Pushes per crosswalk.
    pub pushes: &'a [u32],
    /// The phases (bit p - 1) whose green, starting this second, times a walk.
    pub walks: u32,
}

/// A phase's interval as an order: green, yellow, red clearance, red.
fn stage(lit: Option<Lit>) -> u8 {
    match lit.map(|l| l.interval) {
        Some(Interval::Green) => 0,
        Some(Interval::Yellow) => 1,
        Some(Interval::AllRed) => 2,
        None => 3,
    }
}

/// The log as it stands between seconds.
pub struct Log<'a> {
    detectors: &'a Detectors,
    device: i64,
    ending: Ending,
    /// Per phase the longest walk and pedestrian clearance of its crosswalks, s.
    walk: [(u32, u32); 8],
    last: Lights,
    occupied: [bool; LANES],
    /// Phases with a pedestrian call registered and not yet served.
    called: u32,
    /// Per phase its coming pedestrian event and when (ms).
    pedestrian: [Option<(i64, i64)>; 8],
    out: Vec<Event>,
}

impl<'a> Log<'a> {
    pub fn new(detectors: &'a Detectors, device: i64, ending: Ending, walk: [(u32, u32); 8]) -> Log<'a> {
        Log {
            detectors,
            device,
            ending,
            walk,
            last: [None; 8],
            occupied: [false; LANES],
            called: 0,
            pedestrian: [None; 8],
            out: Vec::new(),
        }
    }

    /// Per phase the walk and pedestrian clearance it times, s.
    pub fn walk_times(&self) -> [(u32, u32); 8] {
        self.walk
    }

    fn log(&mut self, ms: i64, code: i64, param: u32) {
        self.out.push(Event { ms, controller: self.device, code, param: param as i64 });
    }

    /// The events of the second starting at `ms`, in the order the atspm package reads them
    /// (time, then code).
    pub fn second(&mut self, ms: i64, s: &Second) -> std::vec::Drain<'_, Event> {
        self.out.clear();
        for p in 1..=8u32 {
            self.phase(ms, p, s);
        }
        self.detectors_of(ms, s);
        self.last = s.lights;
        self.out.sort_by_key(|e| (e.ms, e.code, e.param));
        self.out.drain(..)
    }

    /// Phase `p`'s interval changes and pedestrian signals.
    fn phase(&mut self, ms: i64, p: u32, s: &Second) {
        let (was, now) = (self.last[p as usize - 1], s.lights[p as usize - 1]);
        let restarts = matches!((was, now), (Some(w), Some(n)) if w.interval == Interval::Green
            && n.interval == Interval::Green && n.pos == 0);
        let target = if restarts { 3 } else { stage(now) };
        for from in stage(was)..target.max(stage(was)) {
            self.leave(ms, p, from, was);
        }
        if let Some((at, code)) = self.pedestrian[p as usize - 1] {
            if at <= ms || stage(now) > 0 {
                self.pedestrian_event(at.min(ms), p, code);
            }
        }
        if stage(now) == 0 && (stage(was) > 0 || restarts) {
            self.log(ms, BEGIN_GREEN, p);
            if s.walks >> (p - 1) & 1 == 1 {
                self.called &= !(1 << (p - 1));
                self.pedestrian_event(ms, p, PED_WALK);
            }
        }
    }

    /// Leave stage `from` of phase `p` (its last second showing `was`).
    fn leave(&mut self, ms: i64, p: u32, from: u8, was: Option<Lit>) {
        match from {
            0 => {
                let termination = match self.ending {
                    Ending::ForceOff => Some(FORCE_OFF),
                    Ending::GapOrMax(max) => {
                        let ran = was.map_or(0, |l| l.pos);
                        Some(if ran >= max[p as usize - 1] { MAX_OUT } else { GAP_OUT })
                    }
                    Ending::Unknown => None,
                };
                if let Some(code) = termination {
                    self.log(ms, code, p);
                }
                self.log(ms, GREEN_TERMINATION, p);
                self.log(ms, BEGIN_YELLOW, p);
            }
            1 => {
                self.log(ms, END_YELLOW, p);
                self.log(ms, BEGIN_RED_CLEARANCE, p);
            }
            _ => self.log(ms, END_RED_CLEARANCE, p),
        }
    }

    /// Log pedestrian event `code` of phase `p` at `ms` and schedule the next: the walk, then
    /// its clearance, then don't walk.
    fn pedestrian_event(&mut self, ms: i64, p: u32, code: i64) {
        self.log(ms, code, p);
        let (walk, clearance) = self.walk[p as usize - 1];
        self.pedestrian[p as usize - 1] = match code {
            PED_WALK => Some((ms + walk as i64 * 1000, PED_CLEARANCE)),
            PED_CLEARANCE => Some((ms + clearance as i64 * 1000, PED_DONT_WALK)),
            _ => None,
        };
    }

    /// The detectors' events: presence changes, one pulse per vehicle over an advance or
    /// yellow/red detector, one per pedestrian push (and the call it registers).
    fn detectors_of(&mut self, ms: i64, s: &Second) {
        for d in &self.detectors.vehicles {
            match (d.function, d.sees) {
                (Function::Advance, Sees::Arrivals(m)) => {
                    self.pulses(ms, DETECTOR_ON, d.channel, s.arrivals[m.approach][m.turn.index()]);
                }
                (Function::YellowRed, Sees::LaneGroup(l)) => {
                    self.pulses(ms, DETECTOR_ON, d.channel, s.departed[l])
                }
                (Function::Presence, Sees::LaneGroup(l)) if s.occupied[l] != self.occupied[l] => {
                    let code = if s.occupied[l] { DETECTOR_ON } else { DETECTOR_OFF };
                    self.log(ms, code, d.channel);
                }
                _ => {}
            }
        }
        for l in 0..LANES {
            self.occupied[l] = s.occupied[l];
        }
        for b in &self.detectors.buttons {
            let n: u32 = b.crosswalks.iter().map(|&k| s.pushes[k]).sum();
            if n > 0 && self.called >> (b.phase - 1) & 1 == 0 {
                self.called |= 1 << (b.phase - 1);
                self.log(ms + 500 / n as i64, PED_CALL, b.phase as u32);
            }
            self.pulses(ms, PED_DETECTOR_ON, b.phase as u32, n);
        }
    }

    /// `n` vehicles (or pushes) over detector `channel` in the second from `ms`, spread evenly
    /// over it: each an on (`on`) and, half the spacing later, its off. Pushes fall in the
    /// middle of their share of the second, never at its start, where the walks begin: the
    /// atspm package orders a push and a walk by their times alone.
    fn pulses(&mut self, ms: i64, on: i64, channel: u32, n: u32) {
        let n = n as i64;
        for k in 0..n {
            let (at, off) = match on {
                PED_DETECTOR_ON => (ms + (2 * k + 1) * 500 / n, (PED_DETECTOR_OFF, 250 / n)),
                _ => (ms + k * 1000 / n, (DETECTOR_OFF, 500 / n)),
            };
            self.log(at, on, channel);
            self.log(at + off.1, off.0, channel);
        }
    }
}
