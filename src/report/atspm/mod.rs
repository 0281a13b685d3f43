//! ATSPM measures of a controller's event log, each as the atspm package (2.6.1) defines it in
//! its queries, read one event at a time in the package's order (time, then code): actuations,
//! arrivals on green, split failures (per phase), terminations, and actuations in yellow and
//! red by their offset from the begin of red, and pedestrian delay. Values the package computes in single precision
//! (its FLOAT) are computed so here too, so that the two agree to the last bit. Settings: no
//! latency offsets; split failures with the first `red_time_s` of red and the occupancy
//! thresholds; no bins removed for incomplete data. The log must turn each presence detector
//! on and off in turn (sifrc's logs do; the package's repair of unpaired events is not
//! reproduced).

use crate::error::Result;
use std::collections::{BTreeMap, VecDeque};
use std::fmt::Write as _;

use crate::ingest::eventlog::{format_timestamp, Event};
use crate::ingest::indiana::*;

pub mod plots;
pub mod summary;
pub mod tables;

use tables::TableOut;

/// How the measures are taken (docs/model.md, "ATSPM measures").
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub bin_min: u32,
    /// The first seconds of red whose occupancy a split failure reads.
    pub red_time_s: u32,
    pub red_occupancy: f64,
    pub green_occupancy: f64,
    /// A stretch with no event longer than this is a silence: a pedestrian's wait across one
    /// is not known and is not counted.
    pub max_silence_s: u32,
}

impl Default for Settings {
    /// The package's documented example: 15-minute bins, 5 s of red, 0.80 and 0.80; silences
    /// of five minutes (the package's and `import atspm`'s no-data threshold).
    fn default() -> Self {
        Settings {
            bin_min: 15,
            red_time_s: 5,
            red_occupancy: 0.80,
            green_occupancy: 0.80,
            max_silence_s: 300,
        }
    }
}

/// A phase's signal state as the package's queries carry it: the highest of begin green (1),
/// begin yellow (8), begin red clearance (10) and, for split failures, the end of the red
/// that counts (11) since the cycle's begin green.
fn raise(state: u8, code: i64) -> u8 {
    match code {
        BEGIN_GREEN => 1,
        BEGIN_YELLOW | BEGIN_RED_CLEARANCE | END_RED_CLEARANCE => state.max(code as u8),
        _ => state,
    }
}

/// Arrivals on green of one phase: its advance detectors' actuations, those in green.
#[derive(Default)]
struct ArrivalOnGreen {
    state: u8,
}

/// Yellow and red actuations of one phase: the cycle in progress (from its begin green), its
/// phase events and the actuations of its yellow/red detectors, kept until the cycle is whole.
#[derive(Default)]
struct YellowRedCycle {
    number: u32,
    state: u8,
    counts: [u32; 3],
    red_at: i64,
    actuations: Vec<(i64, u8)>,
}

/// Split failures of one phase: its presence detectors combined (on while any is), time summed
/// per cycle and state.
#[derive(Default)]
struct SplitCycle {
    number: u32,
    state: u8,
    yellows: u32,
    barriers: u32,
    /// A row of the cycle had no detector state yet.
    unknown: bool,
    green_on: i64,
    green_off: i64,
    red_on: i64,
    barrier_at: i64,
}

#[derive(Default)]
struct SplitPhase {
    on: i64,
    detector: Option<bool>,
    last: Option<i64>,
    barriers: VecDeque<i64>,
    cycle: SplitCycle,
}

/// Pedestrian delay of one phase (its pushes, walks and clearances, by the parameter they
/// share): the pushes that wait for its next walk.
#[derive(Default)]
struct PedPhase {
    last: Option<i64>,
    waiting: Vec<i64>,
}

/// Split-failure totals of one bin and phase.
#[derive(Default, Clone, Copy)]
struct SplitBin {
    cycles: u32,
    green_time: f64,
    green_occupancy: f64,
    red_occupancy: f64,
    failures: u32,
}

/// One phase's measures over the whole log: the bins' counts summed.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseTotals {
    pub phase: i64,
    pub advance_actuations: u32,
    pub arrivals_on_green: u32,
    /// Cycles the split-failure measure counted, and those that failed.
    pub cycles: u32,
    pub split_failures: u32,
    pub gap_outs: u32,
    pub max_outs: u32,
    pub force_offs: u32,
    /// Yellow/red detector actuations of whole cycles in the yellow and in the red.
    pub yellow_actuations: u32,
    pub red_actuations: u32,
    pub pedestrian_waits: u32,
    pub pedestrian_wait_s: f64,
}

/// The measures of one controller's log, taken as its events come.
pub struct Measures {
    settings: Settings,
    device: i64,
    /// Per function, the phases each detector is configured on.
    configured: BTreeMap<(Function, i64), Vec<i64>>,
    aog_phases: BTreeMap<i64, ArrivalOnGreen>,
    yr_phases: BTreeMap<i64, YellowRedCycle>,
    sf_phases: BTreeMap<i64, SplitPhase>,
    ped_phases: BTreeMap<i64, PedPhase>,
    last_ms: i64,
    /// Bins before this one are written out.
    written: i64,
    out: Box<dyn TableOut>,
    actuations: BTreeMap<(i64, i64), u32>,
    aog: BTreeMap<(i64, i64), (u32, u32)>,
    terminations: BTreeMap<(i64, i64, i64), u32>,
    yellow_red: BTreeMap<(i64, i64, u8, i32), u32>,
    split: BTreeMap<(i64, i64), SplitBin>,
    ped_delay: BTreeMap<(i64, i64), (f64, u32)>,
    totals: BTreeMap<i64, PhaseTotals>,
}

/// The entries of `map` before `cut`, taken out of it.
fn take_before<K: Ord + Copy, V>(map: &mut BTreeMap<K, V>, cut: K) -> BTreeMap<K, V> {
    let rest = map.split_off(&cut);
    std::mem::replace(map, rest)
}

impl Measures {
    pub fn new(settings: Settings, device: i64, config: &[Configured], out: Box<dyn TableOut>) -> Measures {
        let mut configured: BTreeMap<(Function, i64), Vec<i64>> = BTreeMap::new();
        for c in config {
            configured.entry((c.function, c.detector)).or_default().push(c.phase);
        }
        let phases = |f: Function| config.iter().filter(move |c| c.function == f).map(|c| c.phase);
        Measures {
            settings,
            device,
            aog_phases: phases(Function::Advance).map(|p| (p, ArrivalOnGreen::default())).collect(),
            yr_phases: phases(Function::YellowRed).map(|p| (p, YellowRedCycle::default())).collect(),
            sf_phases: phases(Function::Presence).map(|p| (p, SplitPhase::default())).collect(),
            ped_phases: BTreeMap::new(),
            configured,
            last_ms: i64::MIN,
            written: i64::MIN,
            out,
            actuations: BTreeMap::new(),
            aog: BTreeMap::new(),
            terminations: BTreeMap::new(),
            yellow_red: BTreeMap::new(),
            split: BTreeMap::new(),
            ped_delay: BTreeMap::new(),
            totals: BTreeMap::new(),
        }
    }

    fn total(&mut self, phase: i64) -> &mut PhaseTotals {
        self.totals.entry(phase).or_insert(PhaseTotals { phase, ..Default::default() })
    }

    fn bin(&self, ms: i64) -> i64 {
        let width = self.settings.bin_min as i64 * 60_000;
        ms - ms.rem_euclid(width)
    }

    fn phases_of(&self, function: Function, detector: i64) -> Vec<i64> {
        self.configured.get(&(function, detector)).cloned().unwrap_or_default()
    }

    /// The next event of the controller's log (events in time order, then by code). The
    /// bins no cycle in progress can still add to are written out as the log moves on.
    pub fn push(&mut self, e: &Event) -> Result<()> {
        let bin = self.bin(e.ms);
        if bin > self.bin(self.last_ms.max(self.written)) {
            self.write_before(self.bin(self.settled(e.ms)))?;
        }
        if e.ms.saturating_sub(self.last_ms) > self.settings.max_silence_s as i64 * 1000 {
            self.ped_phases.values_mut().for_each(|p| p.waiting.clear());
        }
        self.last_ms = self.last_ms.max(e.ms);
        match e.code {
            GAP_OUT | MAX_OUT | FORCE_OFF => {
                *self.terminations.entry((bin, e.param, e.code)).or_default() += 1;
                let t = self.total(e.param);
                *match e.code {
                    GAP_OUT => &mut t.gap_outs,
                    MAX_OUT => &mut t.max_outs,
                    _ => &mut t.force_offs,
                } += 1;
            }
            DETECTOR_ON => *self.actuations.entry((bin, e.param)).or_default() += 1,
            _ => {}
        }
        self.arrival_on_green(e, bin);
        self.yellow_red_event(e);
        self.split_event(e);
        self.pedestrian_event(e, bin);
        Ok(())
    }

    /// A push that follows a pedestrian clearance (or starts the log) waits until the next
    /// walk or clearance of the phase; its wait is counted in that one's bin.
    fn pedestrian_event(&mut self, e: &Event, bin: i64) {
        if !matches!(e.code, PED_DETECTOR_ON | PED_WALK | PED_CLEARANCE) {
            return;
        }
        let p = self.ped_phases.entry(e.param).or_default();
        if e.code == PED_DETECTOR_ON {
            if matches!(p.last, None | Some(PED_CLEARANCE)) {
                p.waiting.push(e.ms);
            }
        } else {
            let (sum, n) = self.ped_delay.entry((bin, e.param)).or_default();
            let t =
                self.totals.entry(e.param).or_insert(PhaseTotals { phase: e.param, ..Default::default() });
            for pushed in p.waiting.drain(..) {
                let wait = f64::from((e.ms - pushed) as f32 / 1000.0);
                *sum += wait;
                *n += 1;
                t.pedestrian_waits += 1;
                t.pedestrian_wait_s += wait;
            }
        }
        p.last = Some(e.code);
    }

    /// The earliest time a cycle in progress may still be counted at, with the log at `now`:
    /// a yellow/red cycle at its begin of red, a split-failure cycle at the end of its red's
    /// first seconds (a barrier not yet passed, or passed in it).
    fn settled(&self, now: i64) -> i64 {
        let reds = self.yr_phases.values().filter(|c| c.counts[2] > 0).map(|c| c.red_at);
        let barriers = self.sf_phases.values().flat_map(|p| {
            let passed = (p.cycle.barriers > 0).then_some(p.cycle.barrier_at);
            p.barriers.iter().copied().chain(passed)
        });
        reds.chain(barriers).fold(now, i64::min)
    }

    fn arrival_on_green(&mut self, e: &Event, bin: i64) {
        if matches!(e.code, BEGIN_GREEN | BEGIN_YELLOW | BEGIN_RED_CLEARANCE) {
            if let Some(p) = self.aog_phases.get_mut(&e.param) {
                p.state = raise(p.state, e.code);
            }
        } else if e.code == DETECTOR_ON {
            for phase in self.phases_of(Function::Advance, e.param) {
                let green = self.aog_phases.get(&phase).is_some_and(|p| p.state == 1);
                let (total, on_green) = self.aog.entry((bin, phase)).or_default();
                *total += 1;
                *on_green += green as u32;
                let t = self.total(phase);
                t.advance_actuations += 1;
                t.arrivals_on_green += green as u32;
            }
        }
    }

    fn yellow_red_event(&mut self, e: &Event) {
        match e.code {
            BEGIN_GREEN | BEGIN_YELLOW | BEGIN_RED_CLEARANCE => {
                let Some(mut c) = self.yr_phases.remove(&e.param) else { return };
                if e.code == BEGIN_GREEN {
                    self.close_yellow_red(e.param, &c);
                    c = YellowRedCycle { number: c.number + 1, ..Default::default() };
                }
                c.state = raise(c.state, e.code);
                c.counts[match e.code {
                    BEGIN_GREEN => 0,
                    BEGIN_YELLOW => 1,
                    _ => 2,
                }] += 1;
                if e.code == BEGIN_RED_CLEARANCE {
                    c.red_at = e.ms;
                }
                self.yr_phases.insert(e.param, c);
            }
            DETECTOR_ON => {
                for phase in self.phases_of(Function::YellowRed, e.param) {
                    if let Some(c) = self.yr_phases.get_mut(&phase) {
                        c.actuations.push((e.ms, c.state));
                    }
                }
            }
            _ => {}
        }
    }

    /// A whole cycle of yellow/red actuations: counted by offset from its begin of red where it
    /// has one begin green, one yellow and one red clearance (the package's valid cycles).
    fn close_yellow_red(&mut self, phase: i64, c: &YellowRedCycle) {
        if c.number == 0 || c.counts != [1, 1, 1] {
            return;
        }
        let bin = c.red_at - c.red_at.rem_euclid(15 * 60_000);
        for &(ms, state) in &c.actuations {
            // DATEDIFF(ms)::float * 2 / 1000, rounded half away from zero, in halves.
            let halves = ((ms - c.red_at) as f32 * 2.0 / 1000.0).round() as i32;
            *self.yellow_red.entry((bin, phase, state, halves)).or_default() += 1;
            let t = self.total(phase);
            t.yellow_actuations += (state == BEGIN_YELLOW as u8) as u32;
            t.red_actuations += (state == BEGIN_RED_CLEARANCE as u8) as u32;
        }
    }

    fn split_event(&mut self, e: &Event) {
        let red_ms = self.settings.red_time_s as i64 * 1000;
        if matches!(e.code, BEGIN_GREEN | BEGIN_YELLOW | BEGIN_RED_CLEARANCE) {
            if let Some(mut p) = self.sf_phases.remove(&e.param) {
                self.split_barriers_before(&mut p, e.ms, e.code, e.param);
                self.split_row(&mut p, e.ms, e.code, e.param);
                if e.code == BEGIN_RED_CLEARANCE {
                    p.barriers.push_back(e.ms + red_ms);
                }
                self.sf_phases.insert(e.param, p);
            }
        } else if matches!(e.code, DETECTOR_ON | DETECTOR_OFF) {
            for phase in self.phases_of(Function::Presence, e.param) {
                let Some(mut p) = self.sf_phases.remove(&phase) else { continue };
                self.split_barriers_before(&mut p, e.ms, e.code, phase);
                self.split_row(&mut p, e.ms, e.code, phase);
                self.sf_phases.insert(phase, p);
            }
        }
    }

    /// The red barriers (code 11, `red_time_s` after a begin of red clearance) that come before
    /// an event at `ms` with `code`.
    fn split_barriers_before(&mut self, p: &mut SplitPhase, ms: i64, code: i64, phase: i64) {
        while let Some(&at) = p.barriers.front().filter(|&&at| (at, END_RED_CLEARANCE) < (ms, code)) {
            p.barriers.pop_front();
            self.split_row(p, at, END_RED_CLEARANCE, phase);
        }
    }

    /// One row of a phase's split-failure stream: the time since the last row goes to that
    /// row's cycle, state and detector state; then the row takes effect.
    fn split_row(&mut self, p: &mut SplitPhase, ms: i64, code: i64, phase: i64) {
        if let (Some(last), Some(on)) = (p.last, p.detector) {
            let dt = ms - last;
            let c = &mut p.cycle;
            match (c.state, on) {
                (1, true) => c.green_on += dt,
                (1, false) => c.green_off += dt,
                (10, true) => c.red_on += dt,
                _ => {}
            }
        }
        p.last = Some(ms);
        if matches!(code, DETECTOR_ON | DETECTOR_OFF) {
            p.on += if code == DETECTOR_ON { 1 } else { -1 };
            p.detector = Some(p.on > 0);
        }
        if code == BEGIN_GREEN {
            let closed = std::mem::take(&mut p.cycle);
            self.close_split(phase, &closed);
            p.cycle.number = closed.number + 1;
        }
        let c = &mut p.cycle;
        c.state = raise(c.state, code);
        c.yellows += (code == BEGIN_YELLOW) as u32;
        if code == END_RED_CLEARANCE {
            c.barriers += 1;
            c.barrier_at = ms;
        }
        c.unknown |= p.detector.is_none();
    }

    /// A whole cycle: its occupancies, and a split failure where both reach their thresholds.
    fn close_split(&mut self, phase: i64, c: &SplitCycle) {
        if c.number == 0 || c.yellows != 1 || c.barriers != 1 || c.unknown {
            return;
        }
        let green = (c.green_on + c.green_off) as f32;
        let green_time = green / 1000.0;
        let green_occupancy = c.green_on as f32 / green;
        let red_occupancy = c.red_on as f32 / (self.settings.red_time_s as f32 * 1000.0);
        let fails = f64::from(red_occupancy) >= self.settings.red_occupancy
            && f64::from(green_occupancy) >= self.settings.green_occupancy;
        let bin = self.bin(c.barrier_at);
        let b = self.split.entry((bin, phase)).or_default();
        b.cycles += 1;
        b.green_time += f64::from(green_time);
        b.green_occupancy += f64::from(green_occupancy);
        b.red_occupancy += f64::from(red_occupancy);
        b.failures += fails as u32;
        let t = self.total(phase);
        t.cycles += 1;
        t.split_failures += fails as u32;
    }

    /// After the last event: the cycles in progress close, the red barriers that fall before
    /// the end of the last event's bin are added, and every bin left is written out.
    pub fn finish(mut self) -> Result<(Box<dyn TableOut>, Vec<PhaseTotals>)> {
        let width = self.settings.bin_min as i64 * 60_000;
        let cutoff = self.bin(self.last_ms) + width;
        for phase in self.yr_phases.keys().copied().collect::<Vec<_>>() {
            if let Some(c) = self.yr_phases.remove(&phase) {
                self.close_yellow_red(phase, &c);
            }
        }
        for phase in self.sf_phases.keys().copied().collect::<Vec<_>>() {
            let Some(mut p) = self.sf_phases.remove(&phase) else { continue };
            while let Some(at) = p.barriers.pop_front().filter(|&at| at < cutoff) {
                self.split_row(&mut p, at, END_RED_CLEARANCE, phase);
            }
            let closed = std::mem::take(&mut p.cycle);
            self.close_split(phase, &closed);
        }
        self.write_before(i64::MAX)?;
        Ok((self.out, self.totals.into_values().collect()))
    }

    /// Write the rows of the bins before `cut`, table by table, and let them go.
    fn write_before(&mut self, cut: i64) -> Result<()> {
        self.written = self.written.max(cut);
        let d = self.device;
        let stamp = format_timestamp;
        let mut rows = String::new();
        for ((bin, detector), n) in take_before(&mut self.actuations, (cut, i64::MIN)) {
            let _ = writeln!(rows, "{},{d},{detector},{n}", stamp(bin));
        }
        self.out.write(0, &std::mem::take(&mut rows))?;
        for ((bin, phase), (total, green)) in take_before(&mut self.aog, (cut, i64::MIN)) {
            if green > 0 {
                let share = f64::from(green as f32 / total as f32);
                let _ = writeln!(rows, "{},{d},{phase},{total},{share}", stamp(bin));
            }
        }
        self.out.write(1, &std::mem::take(&mut rows))?;
        for ((bin, phase), b) in take_before(&mut self.split, (cut, i64::MIN)) {
            let mean = |sum: f64| f64::from((sum / b.cycles as f64) as f32);
            let (g, go, ro) = (mean(b.green_time), mean(b.green_occupancy), mean(b.red_occupancy));
            let _ = writeln!(rows, "{},{d},{phase},{g},{go},{ro},{}", stamp(bin), b.failures);
        }
        self.out.write(2, &std::mem::take(&mut rows))?;
        for ((bin, phase, code), n) in take_before(&mut self.terminations, (cut, i64::MIN, i64::MIN)) {
            let name = match code {
                GAP_OUT => "GapOut",
                MAX_OUT => "MaxOut",
                _ => "ForceOff",
            };
            let _ = writeln!(rows, "{},{d},{phase},{name},{n}", stamp(bin));
        }
        self.out.write(3, &std::mem::take(&mut rows))?;
        for ((bin, phase, state, halves), n) in
            take_before(&mut self.yellow_red, (cut, i64::MIN, 0, i32::MIN))
        {
            let offset = halves as f64 / 2.0;
            let _ = writeln!(rows, "{},{d},{phase},{state},{offset},{n}", stamp(bin));
        }
        self.out.write(4, &std::mem::take(&mut rows))?;
        for ((bin, phase), (sum, n)) in take_before(&mut self.ped_delay, (cut, i64::MIN)) {
            if n > 0 {
                let _ = writeln!(rows, "{},{d},{phase},{},{n}", stamp(bin), sum / n as f64);
            }
        }
        self.out.write(5, &rows)
    }
}
