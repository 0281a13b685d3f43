//! A day's ATSPM totals of a phase as an engineer reads them (rates and means, `PhaseRow`),
//! and a sweep's statistics of them over its days: per level, method and phase, the mean of
//! each day's value with its 95% confidence interval.

use serde::Serialize;

use crate::error::Result;
use crate::output::format::{csv_error, finish_csv};
use crate::output::html::{Cell, Page};
use crate::report::atspm::PhaseTotals;
use crate::report::stats::MeanCi;

/// One phase's ATSPM totals of one day, with the rates of its counts: a row of `atspm.csv`
/// after the method, and of a sweep's `sweep_atspm_days.csv` after the day.
#[derive(Serialize)]
pub struct PhaseRow {
    pub phase: i64,
    pub advance_actuations: u32,
    pub arrivals_on_green: u32,
    pub arrivals_on_green_pct: f64,
    pub cycles: u32,
    pub split_failures: u32,
    pub split_failures_pct: f64,
    pub gap_outs: u32,
    pub max_outs: u32,
    pub force_offs: u32,
    pub yellow_actuations: u32,
    pub red_actuations: u32,
    pub pedestrian_waits: u32,
    /// Mean push-to-walk wait, s (0 without waits).
    pub pedestrian_delay_s: f64,
}

impl PhaseTotals {
    pub fn row(&self) -> PhaseRow {
        let t = self;
        PhaseRow {
            phase: t.phase,
            advance_actuations: t.advance_actuations,
            arrivals_on_green: t.arrivals_on_green,
            arrivals_on_green_pct: percent(t.arrivals_on_green, t.advance_actuations).unwrap_or(0.0),
            cycles: t.cycles,
            split_failures: t.split_failures,
            split_failures_pct: percent(t.split_failures, t.cycles).unwrap_or(0.0),
            gap_outs: t.gap_outs,
            max_outs: t.max_outs,
            force_offs: t.force_offs,
            yellow_actuations: t.yellow_actuations,
            red_actuations: t.red_actuations,
            pedestrian_waits: t.pedestrian_waits,
            pedestrian_delay_s: pedestrian_delay_s(t).unwrap_or(0.0),
        }
    }
}

fn percent(part: u32, whole: u32) -> Option<f64> {
    (whole > 0).then(|| 100.0 * part as f64 / whole as f64)
}

fn pedestrian_delay_s(t: &PhaseTotals) -> Option<f64> {
    (t.pedestrian_waits > 0).then(|| t.pedestrian_wait_s / t.pedestrian_waits as f64)
}

/// A measure of a phase's day as the reports show it: its column in the CSV outputs, its
/// heading in the reports' tables, the digits it is shown with, and its value, none where the
/// day has nothing to measure (a rate of no actuations, a delay of no pedestrians), so that a
/// sweep does not count such days as zeros.
pub struct Measure {
    pub name: &'static str,
    pub heading: &'static str,
    pub digits: usize,
    pub value: fn(&PhaseTotals) -> Option<f64>,
}

/// The measures of the reports' ATSPM tables and a sweep's statistics, in their order.
pub const MEASURES: [Measure; 9] = [
    Measure {
        name: "arrivals_on_green_pct",
        heading: "AOG %",
        digits: 1,
        value: |t| percent(t.arrivals_on_green, t.advance_actuations),
    },
    Measure {
        name: "split_failures",
        heading: "split failures",
        digits: 0,
        value: |t| Some(t.split_failures as f64),
    },
    Measure {
        name: "split_failures_pct",
        heading: "of cycles %",
        digits: 1,
        value: |t| percent(t.split_failures, t.cycles),
    },
    Measure { name: "gap_outs", heading: "gap-outs", digits: 0, value: |t| Some(t.gap_outs as f64) },
    Measure { name: "max_outs", heading: "max-outs", digits: 0, value: |t| Some(t.max_outs as f64) },
    Measure { name: "force_offs", heading: "force-offs", digits: 0, value: |t| Some(t.force_offs as f64) },
    Measure {
        name: "yellow_actuations",
        heading: "yellow act.",
        digits: 0,
        value: |t| Some(t.yellow_actuations as f64),
    },
    Measure {
        name: "red_actuations",
        heading: "red act.",
        digits: 0,
        value: |t| Some(t.red_actuations as f64),
    },
    Measure { name: "pedestrian_delay_s", heading: "ped delay s", digits: 1, value: pedestrian_delay_s },
];

/// A report table's header: `first`, then the measures' headings.
pub fn table_header(first: &[&'static str]) -> Vec<&'static str> {
    first.iter().copied().chain(MEASURES.iter().map(|m| m.heading)).collect()
}

/// One measure over the days that had it.
#[derive(Clone, Debug, Serialize)]
pub struct MeasureCi {
    pub measure: &'static str,
    pub days: usize,
    #[serde(flatten)]
    pub estimate: MeanCi,
}

/// One phase of one method at one level, over the sweep's days.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseStats {
    pub phase: i64,
    pub measures: Vec<MeasureCi>,
}

/// Per phase (of any day), every measure's mean over `days` (each day's totals per phase;
/// a phase a day does not list had nothing counted that day).
pub fn phase_stats(days: &[&[PhaseTotals]]) -> Vec<PhaseStats> {
    let mut phases: Vec<i64> = days.iter().flat_map(|d| d.iter().map(|t| t.phase)).collect();
    phases.sort_unstable();
    phases.dedup();
    let on = |day: &[PhaseTotals], phase: i64| {
        day.iter().find(|t| t.phase == phase).copied().unwrap_or(PhaseTotals { phase, ..Default::default() })
    };
    let stats = |phase: i64| {
        let totals: Vec<PhaseTotals> = days.iter().map(|d| on(d, phase)).collect();
        let measures = MEASURES.iter().map(|m| {
            let values: Vec<f64> = totals.iter().filter_map(m.value).collect();
            MeasureCi { measure: m.name, days: values.len(), estimate: MeanCi::of(&values) }
        });
        PhaseStats { phase, measures: measures.collect() }
    };
    phases.into_iter().map(stats).collect()
}

/// Which level and method a phase's statistics are of.
pub struct StatsOf<'a> {
    pub scale: f64,
    pub faults: &'a str,
    pub method: &'a str,
    pub phases: &'a [PhaseStats],
}

/// `sweep_atspm.csv`: per level, method and phase, each measure's mean, CI and days.
pub fn stats_csv(of: &[StatsOf]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = ["scale", "faults", "method", "phase"].map(String::from).to_vec();
    for Measure { name, .. } in &MEASURES {
        header.extend([name.to_string(), format!("{name}_ci95"), format!("{name}_days")]);
    }
    w.write_record(&header).map_err(csv_error)?;
    for s in of {
        for p in s.phases {
            let mut row =
                vec![s.scale.to_string(), s.faults.to_string(), s.method.to_string(), p.phase.to_string()];
            for m in &p.measures {
                let (mean, ci) = if m.days > 0 {
                    (format!("{:.4}", m.estimate.mean), format!("{:.4}", m.estimate.ci95))
                } else {
                    (String::new(), String::new())
                };
                row.extend([mean, ci, m.days.to_string()]);
            }
            w.write_record(&row).map_err(csv_error)?;
        }
    }
    finish_csv(w)
}

/// The sweep report's ATSPM section: the table of every level's methods per phase.
pub fn stats_section(page: &mut Page, of: &[StatsOf]) {
    page.heading("ATSPM measures");
    page.paragraph(
        "Every simulated day of every method as a controller's event log, measured as the atspm package \
         defines its measures (see compare's report): per phase, the mean over the days of each day's value \
         with its 95 % confidence interval (Student t). Rates and delays are averaged over the days that had \
         something to measure; the counts are per day.",
    );
    let pm = |m: &MeasureCi, digits: usize| match m.days {
        0 => Cell::Text("-".into()),
        _ => Cell::Number(format!("{:.digits$} ± {:.digits$}", m.estimate.mean, m.estimate.ci95)),
    };
    let mut rows = Vec::new();
    for s in of {
        for p in s.phases {
            let mut cells = vec![
                Cell::Text(format!("x{} {}", s.scale, s.faults)),
                Cell::Text(s.method.to_string()),
                Cell::Text(p.phase.to_string()),
            ];
            cells.extend(p.measures.iter().map(|m| pm(m, 1)));
            rows.push((format!("{}-{}", s.method, p.phase), false, cells));
        }
    }
    let header = table_header(&["level", "method", "phase"]);
    page.table(&header, &rows);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn day(phase: i64, aog: u32, advance: u32, waits: u32, wait_s: f64) -> PhaseTotals {
        let t =
            PhaseTotals { phase, arrivals_on_green: aog, advance_actuations: advance, ..Default::default() };
        PhaseTotals { pedestrian_waits: waits, pedestrian_wait_s: wait_s, gap_outs: aog, ..t }
    }

    #[test]
    fn days_without_anything_to_measure_do_not_count_as_zeros() {
        let (a, b) = ([day(2, 50, 100, 2, 30.0)], [day(2, 0, 0, 0, 0.0), day(4, 1, 4, 0, 0.0)]);
        let stats = phase_stats(&[&a, &b]);
        assert_eq!(stats.iter().map(|p| p.phase).collect::<Vec<_>>(), [2, 4]);
        let of = |p: usize, name: &str| stats[p].measures.iter().find(|m| m.measure == name).unwrap().clone();
        // Phase 2: one day with advance actuations (50 %), one with waits (15 s each).
        assert_eq!(
            (of(0, "arrivals_on_green_pct").days, of(0, "arrivals_on_green_pct").estimate.mean),
            (1, 50.0)
        );
        assert_eq!((of(0, "pedestrian_delay_s").days, of(0, "pedestrian_delay_s").estimate.mean), (1, 15.0));
        // Counts are per day, a day that does not list the phase counting none.
        assert_eq!((of(0, "gap_outs").days, of(0, "gap_outs").estimate.mean), (2, 25.0));
        assert_eq!((of(1, "gap_outs").days, of(1, "gap_outs").estimate.mean), (2, 0.5));
        assert_eq!(of(1, "pedestrian_delay_s").days, 0);
    }
}
