//! Counting an event log: detector-on events per detector per period, the phase events, and
//! everything else the log held (gaps, duplicates, other controllers, codes beyond the
//! enumeration). The tally takes one event at a time: its memory grows with the log's span in
//! periods and its phases' greens, not with its events.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::ingest::detector_map::DetectorMap;
use crate::ingest::eventlog::{self, format_timestamp, Event, Place, DAY_MS};
use crate::ingest::indiana::{DETECTOR_OFF, DETECTOR_ON, ENUMERATION};
use crate::ingest::phase_events::{is_phase_event, PhaseEvents};
use crate::output::progress::counter;

/// A stretch of the log with no event.
#[derive(Clone, Debug, Serialize)]
pub struct Gap {
    pub from: String,
    pub to: String,
    pub seconds: f64,
    #[serde(skip)]
    span: (i64, i64),
}

/// Detector-on events per detector per period, and everything the log held besides.
pub struct Tally {
    period_ms: i64,
    max_gap_ms: i64,
    controller: Option<i64>,
    /// Whether the map named the controller (else the log must hold only one).
    controller_named: bool,
    /// Midnight before the first event: periods are counted from it.
    origin: Option<i64>,
    first_ms: i64,
    last: Option<(i64, Place)>,
    /// The rows seen at the last timestamp, for dropping exact duplicates.
    at_last: Vec<(i64, i64, i64)>,
    /// Detector -> on events per period.
    pub on: BTreeMap<i64, Vec<u32>>,
    /// The phases' greens, as their events tell.
    pub phases: PhaseEvents,
    pub periods: usize,
    pub events: u64,
    pub counted_controller_events: u64,
    pub duplicates: u64,
    pub off_events: u64,
    pub other_controllers: BTreeMap<i64, u64>,
    pub outside_enumeration: BTreeMap<i64, u64>,
    pub gaps: Vec<Gap>,
}

impl Tally {
    pub fn new(period_min: u32, max_gap_s: u32, controller: Option<i64>) -> Tally {
        Tally {
            period_ms: period_min as i64 * 60_000,
            max_gap_ms: max_gap_s as i64 * 1000,
            controller,
            controller_named: controller.is_some(),
            origin: None,
            first_ms: 0,
            last: None,
            at_last: Vec::new(),
            on: BTreeMap::new(),
            phases: PhaseEvents::default(),
            periods: 0,
            events: 0,
            counted_controller_events: 0,
            duplicates: 0,
            off_events: 0,
            other_controllers: BTreeMap::new(),
            outside_enumeration: BTreeMap::new(),
            gaps: Vec::new(),
        }
    }

    /// Take one event of the log (in file order).
    pub fn add(&mut self, e: Event, at: Place, file: &str) -> Result<()> {
        self.events += 1;
        let bad = |msg: String| Error::invalid(file, at.to_string(), msg);
        match self.controller {
            Some(c) if c != e.controller && !self.controller_named => {
                return Err(bad(format!(
                    "an event of controller {} after those of {c}: name the controller to import in the map (controller = ...)",
                    e.controller
                )))
            }
            Some(c) if c != e.controller => {
                *self.other_controllers.entry(e.controller).or_default() += 1;
                return Ok(());
            }
            Some(_) => {}
            None => self.controller = Some(e.controller),
        }
        if e.code < 0 || e.param < 0 {
            return Err(bad(format!(
                "event code {} with parameter {}: neither may be negative",
                e.code, e.param
            )));
        }
        match self.last {
            Some((ms, place)) if e.ms < ms => {
                return Err(bad(format!(
                "event at {} is earlier than the one before it ({}, {place}): the log must be in time order",
                format_timestamp(e.ms),
                format_timestamp(ms)
            )))
            }
            Some((ms, _)) if e.ms == ms => {
                let row = (e.controller, e.code, e.param);
                if self.at_last.contains(&row) {
                    self.duplicates += 1;
                    return Ok(());
                }
                self.at_last.push(row);
            }
            Some((ms, _)) => {
                if e.ms - ms > self.max_gap_ms {
                    self.gaps.push(gap(ms, e.ms));
                }
                self.at_last.clear();
                self.at_last.push((e.controller, e.code, e.param));
            }
            None => {
                self.origin = Some(e.ms.div_euclid(DAY_MS) * DAY_MS);
                self.first_ms = e.ms;
                self.at_last.push((e.controller, e.code, e.param));
            }
        }
        self.last = Some((e.ms, at));
        self.counted_controller_events += 1;
        let k = self.period_of(e.ms);
        if k >= self.periods {
            self.periods = k + 1;
        }
        if !ENUMERATION.contains(&e.code) {
            *self.outside_enumeration.entry(e.code).or_default() += 1;
        }
        match e.code {
            DETECTOR_ON => {
                let counts = self.on.entry(e.param).or_default();
                counts.resize(self.periods, 0);
                counts[k] += 1;
            }
            DETECTOR_OFF => self.off_events += 1,
            code if is_phase_event(code) => self.phases.add(e, at, file)?,
            _ => {}
        }
        Ok(())
    }

    fn period_of(&self, ms: i64) -> usize {
        ((ms - self.origin.unwrap_or(0)) / self.period_ms) as usize
    }

    /// When period `k` (counted from midnight before the first event) starts.
    pub fn period_start_ms(&self, k: usize) -> i64 {
        self.origin.unwrap_or(0) + k as i64 * self.period_ms
    }

    pub fn first_period_ms(&self) -> i64 {
        self.period_start_ms(self.period_of(self.first_ms))
    }

    pub fn period_ms(&self) -> i64 {
        self.period_ms
    }

    pub fn first_ms(&self) -> i64 {
        self.first_ms
    }

    /// The last event's time, if there was any event of the controller.
    pub fn last_ms(&self) -> Option<i64> {
        self.last.map(|l| l.0)
    }

    /// The controller counted: the map's, or the log's only one.
    pub fn controller(&self) -> Option<i64> {
        self.controller
    }

    /// The counted periods, from the one holding the first event to the one holding the last.
    pub fn counted_periods(&self) -> std::ops::Range<usize> {
        self.period_of(self.first_ms)..self.periods
    }

    /// Milliseconds of period `k` the log covers: all of it but its gaps and, at the two ends
    /// of the log, the time before the first event and after the last if longer than a gap.
    pub fn covered_ms(&self, k: usize) -> i64 {
        let start = self.origin.unwrap_or(0) + k as i64 * self.period_ms;
        let end = start + self.period_ms;
        let last = self.last.map_or(start, |l| l.0);
        let mut holes: Vec<(i64, i64)> = self.gaps.iter().map(|g| g.span).collect();
        let first_period = self.first_period_ms();
        if self.first_ms - first_period > self.max_gap_ms {
            holes.push((first_period, self.first_ms));
        }
        let last_end = self.origin.unwrap_or(0) + self.periods as i64 * self.period_ms;
        if last_end - last > self.max_gap_ms {
            holes.push((last, last_end));
        }
        let uncovered: i64 = holes.iter().map(|&(a, b)| (b.min(end) - a.max(start)).max(0)).sum();
        self.period_ms - uncovered
    }
}

fn gap(from: i64, to: i64) -> Gap {
    Gap {
        from: format_timestamp(from),
        to: format_timestamp(to),
        seconds: (to - from) as f64 / 1000.0,
        span: (from, to),
    }
}

/// Tally the log at `path` (CSV or Parquet), with a progress counter.
pub fn tally_log(path: &Path, map: &DetectorMap, period_min: u32, max_gap_s: u32) -> Result<Tally> {
    let file = path.display().to_string();
    let mut tally = Tally::new(period_min, max_gap_s, map.controller);
    let bar = counter("reading", "events");
    eventlog::read(path, &mut |e, at| {
        if tally.events.is_multiple_of(1 << 18) {
            bar.set_position(tally.events);
        }
        tally.add(e, at, &file)
    })?;
    bar.finish_and_clear();
    tally.phases.finish();
    Ok(tally)
}
