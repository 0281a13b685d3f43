//! A controller's phase events as the timing it operated: each green of each phase and the
//! change interval after it (Indiana events 1 begin green, 8 begin yellow, 10 begin red
//! clearance, 11 end red clearance) and why the green ended (4 gap-out, 5 max-out, 6
//! force-off), checked for order phase by phase as the log goes.

use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::error::{Error, Result};
use crate::ingest::eventlog::{format_timestamp, Event, Place};
use crate::ingest::indiana::{
    BEGIN_GREEN, BEGIN_RED_CLEARANCE, BEGIN_YELLOW, END_RED_CLEARANCE, FORCE_OFF, GAP_OUT, MAX_OUT,
};
use crate::model::field::{FieldGreen, Termination};
use crate::model::intersection::Intersection;
use crate::model::scenario::Scenario;

/// Whether `code` is one of the phase events the timing is read from.
pub fn is_phase_event(code: i64) -> bool {
    matches!(
        code,
        BEGIN_GREEN | GAP_OUT | MAX_OUT | FORCE_OFF | BEGIN_YELLOW | BEGIN_RED_CLEARANCE | END_RED_CLEARANCE
    )
}

/// What a phase shows, as its events tell (`Unseen` before its first event).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shows {
    Unseen,
    Green,
    Yellow,
    RedClearance,
    Red,
}

impl Shows {
    fn name(self) -> &'static str {
        match self {
            Shows::Unseen => "not yet seen",
            Shows::Green => "green",
            Shows::Yellow => "yellow",
            Shows::RedClearance => "in its red clearance",
            Shows::Red => "red",
        }
    }
}

/// One phase's green in progress: what it shows since when (ms), the green's times so far,
/// and why it ended.
#[derive(Clone, Copy, Debug)]
struct Run {
    shows: Shows,
    since: i64,
    times: [Option<i64>; 4],
    ended_by: Option<Termination>,
}

/// The times of a green in ms: begin green, begin yellow, begin red clearance, end red
/// clearance. Those the log does not hold are a prefix (before it began) or a suffix (after
/// it ended).
const GREEN: usize = 0;
const YELLOW: usize = 1;
const RED: usize = 2;
const END: usize = 3;

/// One green as logged.
#[derive(Clone, Copy, Debug)]
pub struct LoggedGreen {
    pub phase: u32,
    pub times: [Option<i64>; 4],
    pub ended_by: Option<Termination>,
}

/// The phase events of a log, phase by phase.
#[derive(Default)]
pub struct PhaseEvents {
    runs: BTreeMap<u32, Run>,
    pub greens: Vec<LoggedGreen>,
}

impl PhaseEvents {
    /// Take one phase event (in time order).
    pub fn add(&mut self, e: Event, at: Place, file: &str) -> Result<()> {
        let phase = e.param as u32; // the tally refuses negative parameters
        let unseen = Run { shows: Shows::Unseen, since: e.ms, times: [None; 4], ended_by: None };
        let run = self.runs.entry(phase).or_insert(unseen);
        let allowed: &[Shows] = match e.code {
            BEGIN_GREEN => &[Shows::Unseen, Shows::Red],
            GAP_OUT | MAX_OUT | FORCE_OFF | BEGIN_YELLOW => &[Shows::Unseen, Shows::Green],
            BEGIN_RED_CLEARANCE => &[Shows::Unseen, Shows::Yellow],
            _ => &[Shows::Unseen, Shows::Yellow, Shows::RedClearance],
        };
        // A termination logged in the same instant as the yellow it leads to.
        let with_yellow = termination(e.code).is_some() && run.shows == Shows::Yellow && run.since == e.ms;
        if !allowed.contains(&run.shows) && !with_yellow {
            let msg = format!(
                "phase {phase}: {} at {} while {} (since {}): the log's phase events are out of order",
                event_name(e.code),
                format_timestamp(e.ms),
                run.shows.name(),
                format_timestamp(run.since)
            );
            return Err(Error::invalid(file, at.to_string(), msg));
        }
        let mut step = |k: usize, shows: Shows| {
            run.times[k] = Some(e.ms);
            (run.shows, run.since) = (shows, e.ms);
        };
        match e.code {
            BEGIN_GREEN => step(GREEN, Shows::Green),
            BEGIN_YELLOW => step(YELLOW, Shows::Yellow),
            BEGIN_RED_CLEARANCE => step(RED, Shows::RedClearance),
            END_RED_CLEARANCE => {
                // A yellow straight to red: its red clearance lasted no time.
                if run.shows == Shows::Yellow {
                    run.times[RED] = Some(e.ms);
                }
                run.times[END] = Some(e.ms);
                self.greens.push(LoggedGreen { phase, times: run.times, ended_by: run.ended_by });
                *run = Run { shows: Shows::Red, ..unseen };
            }
            code => {
                run.ended_by = termination(code);
                if run.shows == Shows::Unseen {
                    (run.shows, run.since) = (Shows::Green, e.ms);
                }
            }
        }
        Ok(())
    }

    /// Close the greens still in progress when the log ended.
    pub fn finish(&mut self) {
        for (&phase, run) in &self.runs {
            if matches!(run.shows, Shows::Green | Shows::Yellow | Shows::RedClearance) {
                self.greens.push(LoggedGreen { phase, times: run.times, ended_by: run.ended_by });
            }
        }
        self.runs.clear();
    }

    /// The phases the log times.
    pub fn phases(&self) -> Vec<u32> {
        let mut phases: Vec<u32> = self.greens.iter().map(|g| g.phase).collect();
        phases.sort();
        phases.dedup();
        phases
    }

    /// The greens in whole seconds from `start_ms` (rounded down), in the order they began:
    /// a time before the log began is 0, one after it ended `end_s` (the scenario's end);
    /// those that show nothing within the scenario left out.
    pub fn field_greens(&self, start_ms: i64, end_s: u32) -> Vec<FieldGreen> {
        let mut out: Vec<FieldGreen> = self
            .greens
            .iter()
            .map(|g| {
                let first = g.times.iter().position(Option::is_some).unwrap_or(END);
                let s: [u32; 4] = std::array::from_fn(|k| match g.times[k] {
                    Some(ms) => ((ms - start_ms).max(0) / 1000).min(end_s as i64) as u32,
                    None if k < first => 0,
                    None => end_s,
                });
                FieldGreen {
                    phase: g.phase,
                    green: s[GREEN],
                    yellow: s[YELLOW],
                    red: s[RED],
                    end: s[END],
                    ended_by: g.ended_by,
                }
            })
            // A change interval that ended as the scenario began shows nothing in it.
            .filter(|g| g.end > g.green)
            .collect();
        out.sort_by_key(|g| (g.green, g.phase));
        out
    }
}

fn termination(code: i64) -> Option<Termination> {
    match code {
        GAP_OUT => Some(Termination::GapOut),
        MAX_OUT => Some(Termination::MaxOut),
        FORCE_OFF => Some(Termination::ForceOff),
        _ => None,
    }
}

fn event_name(code: i64) -> &'static str {
    match code {
        BEGIN_GREEN => "begin green (1)",
        GAP_OUT => "gap-out (4)",
        MAX_OUT => "max-out (5)",
        FORCE_OFF => "force-off (6)",
        BEGIN_YELLOW => "begin yellow (8)",
        BEGIN_RED_CLEARANCE => "begin red clearance (10)",
        _ => "end red clearance (11)",
    }
}

/// One phase's greens in the log, for the report.
#[derive(Serialize)]
pub struct PhaseSummary {
    pub phase: u32,
    pub greens: usize,
    pub mean_green_s: f64,
    pub gap_outs: usize,
    pub max_outs: usize,
    pub force_offs: usize,
}

/// Per phase timed: its greens, their mean length and how they ended.
pub fn summaries(greens: &[FieldGreen]) -> Vec<PhaseSummary> {
    let mut phases: Vec<u32> = greens.iter().map(|g| g.phase).collect();
    phases.sort();
    phases.dedup();
    phases
        .into_iter()
        .map(|phase| {
            let of: Vec<&FieldGreen> = greens.iter().filter(|g| g.phase == phase).collect();
            let ended = |t: Termination| of.iter().filter(|g| g.ended_by == Some(t)).count();
            let seconds: u32 = of.iter().map(|g| g.yellow - g.green).sum();
            PhaseSummary {
                phase,
                greens: of.len(),
                mean_green_s: (seconds as f64 / of.len() as f64 * 10.0).round() / 10.0,
                gap_outs: ended(Termination::GapOut),
                max_outs: ended(Termination::MaxOut),
                force_offs: ended(Termination::ForceOff),
            }
        })
        .collect()
}

/// Every phase the log times must be one of the intersection's: else the log contradicts
/// the map (the template's phasing, which the detector map's phases follow).
pub fn check_timed_phases(
    events: &PhaseEvents,
    intersection: &Intersection,
    log: &str,
    template: &str,
) -> Result<()> {
    let known: Vec<u32> = intersection.phasing.places().map(|(p, _)| p as u32).collect();
    let Some(&phase) = events.phases().iter().find(|p| !known.contains(p)) else {
        return Ok(());
    };
    let greens = events.greens.iter().filter(|g| g.phase == phase).count();
    let list: Vec<String> = known.iter().map(u32::to_string).collect();
    Err(Error::invalid(
        log,
        "phase events",
        format!(
            "the log times phase {phase} ({greens} greens), which the intersection of {template} lacks (its phases: {}): \
             the log contradicts the map; give the intersection its phasing with --config",
            list.join(", ")
        ),
    ))
}

/// The `[field]` table of the scenario written: the greens, one inline table each.
pub fn field_toml(greens: &[FieldGreen], source: &str) -> String {
    let mut text = String::from(
        "\n# The timing as operated: each green of each phase and its change interval, from the log's phase\n\
         # events (seconds from the scenario's start, rounded down), for `--methods field`.\n[field]\n",
    );
    let _ = writeln!(text, "source = {}", toml::Value::String(source.to_string()));
    text += "greens = [\n";
    for g in greens {
        let ended = g.ended_by.map_or(String::new(), |t| format!(", ended_by = \"{}\"", t.name()));
        let _ = writeln!(
            text,
            "  {{ phase = {}, green = {}, yellow = {}, red = {}, end = {}{ended} }},",
            g.phase, g.green, g.yellow, g.red, g.end
        );
    }
    text + "]\n"
}

/// The timing a log's phase events record, and what decides whether it fits the template.
pub struct RecordedTiming<'a> {
    pub greens: &'a [FieldGreen],
    pub events: &'a PhaseEvents,
    /// Whether the map gives detectors by phase: then the log must fit its phases.
    pub by_phase: bool,
    pub start_ms: i64,
}

impl RecordedTiming<'_> {
    /// The scenario's `[field]` table, or why there is none (a warning). A log that does not
    /// fit the template's phasing contradicts a map by phase (an error); under a map by
    /// approach the counts stand without the timing.
    pub fn table(
        &self,
        text: &str,
        template: &Scenario,
        log: &str,
        source: &str,
    ) -> Result<std::result::Result<String, String>> {
        if self.greens.is_empty() {
            return Ok(Err(
                "the log holds no phase events: no timing as operated recorded (method field will not run)"
                    .into(),
            ));
        }
        let misfit = |e: Error| -> Result<std::result::Result<String, String>> {
            if self.by_phase {
                return Err(e);
            }
            Ok(Err(format!("{e}: no timing as operated recorded (method field will not run)")))
        };
        if let Err(e) = check_timed_phases(self.events, &template.intersection, log, &template.origin) {
            return misfit(e);
        }
        let table = field_toml(self.greens, source);
        match Scenario::parse(&format!("{text}{table}"), log) {
            Err(Error::Invalid { field, msg, .. }) if field.starts_with("field.") => misfit(Error::invalid(
                log,
                "phase events",
                format!(
                    "{msg} (seconds from {}): the log contradicts the phasing of {}",
                    format_timestamp(self.start_ms),
                    template.origin
                ),
            )),
            _ => Ok(Ok(table)),
        }
    }
}

/// One row of `field_timing.csv`: a green and its change interval.
#[derive(Serialize)]
pub struct TimingRow {
    phase: u32,
    begin_green: String,
    green_s: u32,
    yellow_s: u32,
    red_clearance_s: u32,
    ended_by: &'static str,
}

/// The greens as rows, at clock times from `start_ms`.
pub fn timing_rows(greens: &[FieldGreen], start_ms: i64) -> Vec<TimingRow> {
    greens
        .iter()
        .map(|g| TimingRow {
            phase: g.phase,
            begin_green: format_timestamp(start_ms + g.green as i64 * 1000),
            green_s: g.yellow - g.green,
            yellow_s: g.red - g.yellow,
            red_clearance_s: g.end - g.red,
            ended_by: g.ended_by.map_or("", Termination::name),
        })
        .collect()
}
