//! The ATSPM measures in `compare`'s outputs: per method and phase the day's totals
//! (`atspm.csv`, a table of report.html), and for one method the plots an engineer reads off
//! an event log: a Purdue coordination diagram per phase, the split monitor, and the timing and
//! actuations of every phase over a stretch of the busiest hour.

use std::collections::BTreeMap;

use crate::error::Result;
use crate::ingest::eventlog::{Event, DAY_MS};
use crate::ingest::indiana::*;
use crate::output::format::rows_csv;
use crate::output::html::{Cell, Page};
use crate::output::svg::{dot_chart, timing_chart, Chart, Series, TimingRow};
use crate::report::atspm::summary::{table_header, Measure, MEASURES};
use crate::report::atspm::PhaseTotals;

/// One phase's greens and the actuations of its advance detectors, as the log gives them.
#[derive(Default)]
struct PhaseLog {
    /// Per green: begin green, begin yellow, begin red clearance, end red clearance (ms; the
    /// last ones 0 until logged).
    greens: Vec<[i64; 4]>,
    arrivals: Vec<i64>,
}

/// What the plots draw, gathered from one controller's log.
#[derive(Default)]
pub struct PlotData {
    advance: BTreeMap<i64, Vec<i64>>,
    phases: BTreeMap<i64, PhaseLog>,
}

impl PlotData {
    /// `config`: the log's detector configuration (its advance detectors are plotted).
    pub fn new(config: &[Configured]) -> PlotData {
        let mut advance: BTreeMap<i64, Vec<i64>> = BTreeMap::new();
        for c in config.iter().filter(|c| c.function == Function::Advance) {
            advance.entry(c.detector).or_default().push(c.phase);
        }
        PlotData { advance, phases: BTreeMap::new() }
    }

    pub fn push(&mut self, e: &Event) {
        let step = match e.code {
            BEGIN_GREEN => 0,
            BEGIN_YELLOW => 1,
            BEGIN_RED_CLEARANCE => 2,
            END_RED_CLEARANCE => 3,
            DETECTOR_ON => {
                for &phase in self.advance.get(&e.param).into_iter().flatten() {
                    self.phases.entry(phase).or_default().arrivals.push(e.ms);
                }
                return;
            }
            _ => return,
        };
        let p = self.phases.entry(e.param).or_default();
        match (step, p.greens.last_mut()) {
            (0, _) => p.greens.push([e.ms, 0, 0, 0]),
            (k, Some(g)) if g[k] == 0 => g[k] = e.ms,
            _ => {}
        }
    }

    /// The hour (its start, ms) with the most advance actuations, the first of equals.
    fn busiest_hour(&self) -> i64 {
        let mut hours: BTreeMap<i64, usize> = BTreeMap::new();
        for &ms in self.phases.values().flat_map(|p| &p.arrivals) {
            *hours.entry(ms - ms.rem_euclid(3_600_000)).or_default() += 1;
        }
        let most = hours.values().copied().max().unwrap_or(0);
        hours.into_iter().find(|&(_, n)| n == most).map_or(0, |(h, _)| h)
    }

    /// The plots, each an SVG with its caption: a coordination diagram per phase over the
    /// busiest hour, the split monitor over the day, the timing chart over the busiest hour's
    /// first `window_s` seconds.
    pub fn figures(&self, method: &str, window_s: i64) -> Result<Vec<(String, String)>> {
        let hour = self.busiest_hour();
        let of_day = |ms: i64| (ms.rem_euclid(DAY_MS)) as f64 / 3_600_000.0;
        let clock =
            |h: f64| format!("{:02}:{:02}", h as u32 % 24, ((h.fract() * 60.0).round() as u32).min(59));
        let mut out = Vec::new();
        for (phase, p) in &self.phases {
            if p.arrivals.is_empty() {
                continue;
            }
            let title = format!(
                "Purdue coordination diagram, phase {phase} ({method}, {}-{})",
                clock(of_day(hour)),
                clock(of_day(hour + 3_600_000))
            );
            let svg = dot_chart(&Chart {
                title: &title,
                x_label: "cycle start (begin of red clearance), h",
                y_label: "seconds into the cycle",
                series: coordination(p, hour, of_day),
            })?;
            out.push((title, svg));
        }
        let title = format!("Split monitor ({method}): each cycle's green, yellow and red clearance");
        let series = (self.phases.iter())
            .map(|(phase, p)| Series {
                label: format!("phase {phase}"),
                points: (p.greens.iter().filter(|g| g[3] > 0))
                    .map(|g| (of_day(g[0]), (g[3] - g[0]) as f64 / 1000.0))
                    .collect(),
            })
            .collect();
        out.push((
            title.clone(),
            dot_chart(&Chart { title: &title, x_label: "begin green, h", y_label: "split, s", series })?,
        ));
        let end = hour + window_s * 1000;
        let title =
            format!("Timing and actuations ({method}), {}-{}", clock(of_day(hour)), clock(of_day(end)));
        let rows: Vec<TimingRow> =
            self.phases.iter().map(|(phase, p)| timing_row(*phase, p, hour, window_s)).collect();
        let span = window_s as f64;
        let svg = timing_chart(&title, &rows, span, 60.0, |t| clock(of_day(hour) + t / 3600.0));
        let caption = format!("{title}: each phase's green, yellow and red clearance (red where none), its advance detectors' actuations as ticks");
        out.push((caption, svg));
        Ok(out)
    }
}

/// A coordination diagram's series over the hour from `hour`: each cycle from a begin of red
/// clearance to the next, its arrivals, begin green and begin yellow by seconds into it.
fn coordination(p: &PhaseLog, hour: i64, of_day: impl Fn(i64) -> f64) -> Vec<Series> {
    let reds: Vec<i64> = p.greens.iter().map(|g| g[2]).filter(|&r| r > 0).collect();
    let in_hour = |ms: i64| ms >= hour && ms < hour + 3_600_000;
    let cycle_of = |ms: i64| reds.partition_point(|&r| r <= ms).checked_sub(1).map(|k| reds[k]);
    let point = |ms: i64| cycle_of(ms).filter(|&c| in_hour(c)).map(|c| (of_day(c), (ms - c) as f64 / 1000.0));
    let series = |label: &str, times: &mut dyn Iterator<Item = i64>| Series {
        label: label.to_string(),
        points: times.filter_map(point).collect(),
    };
    vec![
        series("arrivals (advance actuations)", &mut p.arrivals.iter().copied()),
        series("begin green", &mut p.greens.iter().map(|g| g[0])),
        series("begin yellow", &mut p.greens.iter().map(|g| g[1]).filter(|&y| y > 0)),
    ]
}

/// Phase `phase`'s row of the timing chart over `window_s` seconds from `from`.
fn timing_row(phase: i64, p: &PhaseLog, from: i64, window_s: i64) -> TimingRow {
    let to = from + window_s * 1000;
    let at = |ms: i64| (ms.clamp(from, to) - from) as f64 / 1000.0;
    let mut intervals = Vec::new();
    for g in p.greens.iter().filter(|g| g[0] < to && (g[3] == 0 || g[3] > from)) {
        let ends = [g[1], g[2], g[3]].map(|e| if e == 0 { to } else { e });
        let starts = [g[0], ends[0], ends[1]];
        for k in 0..3 {
            intervals.push((at(starts[k]), at(ends[k]), k));
        }
    }
    let ticks = p.arrivals.iter().filter(|&&ms| ms >= from && ms < to).map(|&ms| at(ms)).collect();
    TimingRow { label: format!("phase {phase}"), intervals, ticks }
}

/// The method of a row of `atspm.csv`, before its phase's totals.
#[derive(serde::Serialize)]
struct MethodColumn<'a> {
    method: &'a str,
}

/// What `compare` reports of ATSPM: every method's totals per phase, and the figures (with
/// their captions) of the method plotted.
pub struct AtspmReport {
    pub methods: Vec<(String, Vec<PhaseTotals>)>,
    pub figures: Vec<(String, String)>,
}

impl AtspmReport {
    /// `atspm.csv`: per method and phase the day's ATSPM totals.
    pub fn csv(&self) -> Result<Vec<u8>> {
        rows_csv(
            self.methods
                .iter()
                .flat_map(|(method, phases)| phases.iter().map(move |t| (MethodColumn { method }, t.row()))),
        )
    }

    /// The report's ATSPM section: the table of every method's totals, then the figures.
    pub fn section(&self, page: &mut Page) {
        atspm_section(page, &self.methods, &self.figures)
    }
}

fn atspm_section(page: &mut Page, methods: &[(String, Vec<PhaseTotals>)], figures: &[(String, String)]) {
    page.heading("ATSPM measures");
    page.paragraph(
        "Each method's simulated day as a controller's event log (sifrc export-atspm), measured as the atspm \
         package defines its measures: arrivals on green (advance actuations during the phase's green), split \
         failures (cycles whose green and first 5 s of red were both at least 80 % occupied at the stop bar), \
         terminations, detector actuations in the yellow and the red, pedestrian delay (push to walk).",
    );
    // A day with nothing to measure shows 0, as atspm.csv has it.
    let num =
        |m: &Measure, t: &PhaseTotals| Cell::Number(format!("{:.*}", m.digits, (m.value)(t).unwrap_or(0.0)));
    let rows: Vec<(String, bool, Vec<Cell>)> = (methods.iter())
        .flat_map(|(m, phases)| phases.iter().map(move |t| (m, t)))
        .map(|(m, t)| {
            let mut cells = vec![Cell::Text(m.clone()), Cell::Text(t.phase.to_string())];
            cells.extend(MEASURES.iter().map(|measure| num(measure, t)));
            (format!("{m}-{}", t.phase), false, cells)
        })
        .collect();
    page.table(&table_header(&["method", "phase"]), &rows);
    for (caption, svg) in figures {
        page.figure(svg, caption);
    }
}
