//! The statistics of a sweep over its days: each method's record of each day, and per level
//! and method the means with 95% confidence intervals, the paired differences, and their
//! table, CSV, report page and delay-against-demand chart.

use serde::{Deserialize, Serialize};

use crate::control::method::Method;
use crate::error::Result;
use crate::model::scenario::Scenario;
use crate::output::format::{csv_error, finish_csv, rows_csv};
use crate::output::html::{Cell, Page};
use crate::output::svg::{line_chart, Chart, Series};
use crate::report::atspm::summary::{phase_stats, stats_section, PhaseStats, StatsOf};
use crate::report::atspm::PhaseTotals;
use crate::report::measures;
use crate::report::measures::{measure_columns, measure_values, DayMeasures, Measures};
use crate::report::stats::MeanCi;

/// One method on one day at one level (demand scale and detector faults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DayStats {
    pub scale: f64,
    pub faults: String,
    pub day: usize,
    pub seed: u64,
    pub method: Option<Method>,
    pub total_delay_veh_h: f64,
    pub avg_delay_s_per_veh: f64,
    pub max_sqs: u32,
    pub mean_sqs: f64,
    pub evaluations: usize,
    pub evaluation_jobs: u64,
    /// Approach-periods whose counts the controller distrusted (and replaced by the profile).
    pub distrusted: usize,
    /// HCM level of service of the day's average delay, and the busiest period's critical v/c.
    pub level_of_service: String,
    pub peak_critical_v_c: f64,
    /// Controller compute time; the only field that differs between two runs of a sweep.
    pub compute_s: f64,
    /// What the day adds to the method's engineers' measures (per approach: in the summary).
    #[serde(skip)]
    pub measures: DayMeasures,
    /// The day's ATSPM totals per phase, when the sweep measures them (`sweep_atspm_days.csv`).
    #[serde(skip)]
    pub atspm: Option<Vec<PhaseTotals>>,
}

/// A method at one level, over the sweep's days.
#[derive(Clone, Debug, Serialize)]
pub struct MethodStats {
    pub scale: f64,
    pub faults: String,
    pub method: Option<Method>,
    pub days: usize,
    pub total_delay_veh_h: MeanCi,
    pub avg_delay_s_per_veh: MeanCi,
    pub max_sqs: MeanCi,
    pub mean_sqs: MeanCi,
    /// Paired differences (this method - fuzzy-real, day by day), paired-t 95% CI; absent for
    /// fuzzy-real itself or when it did not run.
    pub delay_minus_fuzzy_real_veh_h: Option<MeanCi>,
    pub max_sqs_minus_fuzzy_real: Option<MeanCi>,
    /// Paired differences against the same method with honest detectors (same demand scale,
    /// same days); absent at the no-fault level or when it did not run.
    pub delay_minus_no_fault_veh_h: Option<MeanCi>,
    /// A joint cycle-and-split search against its fixed-cycle counterpart (realtime-cycle -
    /// realtime, fuzzy-real-cycle - fuzzy-real), paired; absent for other methods.
    pub delay_minus_fixed_cycle_veh_h: Option<MeanCi>,
    pub distrusted: usize,
    pub evaluations: usize,
    pub compute_s: f64,
    /// Over all the days together: percentiles over all their cycles (measures::Measures).
    #[serde(flatten)]
    pub measures: Measures,
    /// Per phase the ATSPM measures over the days, when the sweep measures them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub atspm: Vec<PhaseStats>,
}

/// Per level (demand scale, faults label) and method: estimates over the days, and paired
/// differences against fuzzy-real and against the same method without faults.
pub fn statistics(
    scn: &Scenario,
    days: &[DayStats],
    levels: &[(f64, String)],
    methods: &[Option<Method>],
) -> Vec<MethodStats> {
    let mut out = Vec::new();
    for (scale, faults) in levels {
        let of = |faults: &str, m: Option<Method>| -> Vec<&DayStats> {
            let mut v: Vec<&DayStats> =
                days.iter().filter(|d| d.scale == *scale && d.faults == faults && d.method == m).collect();
            v.sort_by_key(|d| d.day);
            v
        };
        let fr = of(faults, Some(Method::FuzzyReal));
        for &m in methods {
            let mine = of(faults, m);
            let col = |f: fn(&DayStats) -> f64| mine.iter().map(|d| f(d)).collect::<Vec<f64>>();
            let against = |other: &[&DayStats], f: fn(&DayStats) -> f64| {
                (other.len() == mine.len() && !other.is_empty()).then(|| {
                    MeanCi::of(&mine.iter().zip(other).map(|(a, b)| f(a) - f(b)).collect::<Vec<f64>>())
                })
            };
            let paired = |f: fn(&DayStats) -> f64| against(&fr, f).filter(|_| m != Some(Method::FuzzyReal));
            let honest = of("none", m);
            out.push(MethodStats {
                scale: *scale,
                faults: faults.clone(),
                method: m,
                days: mine.len(),
                total_delay_veh_h: MeanCi::of(&col(|d| d.total_delay_veh_h)),
                avg_delay_s_per_veh: MeanCi::of(&col(|d| d.avg_delay_s_per_veh)),
                max_sqs: MeanCi::of(&col(|d| d.max_sqs as f64)),
                mean_sqs: MeanCi::of(&col(|d| d.mean_sqs)),
                delay_minus_fuzzy_real_veh_h: paired(|d| d.total_delay_veh_h),
                max_sqs_minus_fuzzy_real: paired(|d| d.max_sqs as f64),
                delay_minus_no_fault_veh_h: against(&honest, |d| d.total_delay_veh_h)
                    .filter(|_| faults != "none"),
                delay_minus_fixed_cycle_veh_h: m
                    .and_then(Method::fixed_cycle_twin)
                    .and_then(|twin| against(&of(faults, Some(twin)), |d| d.total_delay_veh_h)),
                distrusted: mine.iter().map(|d| d.distrusted).sum(),
                evaluations: mine.iter().map(|d| d.evaluations).sum(),
                compute_s: mine.iter().map(|d| d.compute_s).sum(),
                measures: Measures::over(scn, &mine.iter().map(|d| &d.measures).collect::<Vec<_>>()),
                atspm: atspm_stats(&mine),
            });
        }
    }
    out
}

/// The ATSPM statistics of a method's days, none unless every day was measured.
fn atspm_stats(days: &[&DayStats]) -> Vec<PhaseStats> {
    let totals: Option<Vec<&[PhaseTotals]>> = days.iter().map(|d| d.atspm.as_deref()).collect();
    totals.filter(|t| !t.is_empty()).map_or(Vec::new(), |t| phase_stats(&t))
}

pub fn print_table(stats: &[MethodStats]) {
    crate::say!(
        "{:>6} {:<18} {:<16} {:>22} {:>16} {:>16} {:>24} {:>22} {:>24} {:>10}",
        "scale",
        "faults",
        "method",
        "delay veh·h (95% CI)",
        "s/veh",
        "max SQS",
        "delay - fuzzy-real veh·h",
        "delay - no fault veh·h",
        "delay - fixed cycle veh·h",
        "compute s"
    );
    for m in stats {
        let pm = |e: &MeanCi, p: usize| format!("{:.p$} ± {:.p$}", e.mean, e.ci95);
        let opt = |e: &Option<MeanCi>| e.as_ref().map_or("-".into(), |e| pm(e, 1));
        crate::say!(
            "{:>6.2} {:<18} {:<16} {:>22} {:>16} {:>16} {:>24} {:>22} {:>24} {:>10.2}",
            m.scale,
            m.faults,
            Method::label(m.method),
            pm(&m.total_delay_veh_h, 1),
            pm(&m.avg_delay_s_per_veh, 1),
            pm(&m.max_sqs, 0),
            opt(&m.delay_minus_fuzzy_real_veh_h),
            opt(&m.delay_minus_no_fault_veh_h),
            opt(&m.delay_minus_fixed_cycle_veh_h),
            m.compute_s
        );
    }
}

pub fn summary_csv(stats: &[MethodStats]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "scale",
        "faults",
        "method",
        "days",
        "total_delay_veh_h",
        "total_delay_ci95",
        "avg_delay_s_per_veh",
        "avg_delay_ci95",
        "max_sqs",
        "max_sqs_ci95",
        "mean_sqs",
        "mean_sqs_ci95",
        "delay_minus_fuzzy_real_veh_h",
        "delay_minus_fuzzy_real_ci95",
        "max_sqs_minus_fuzzy_real",
        "max_sqs_minus_fuzzy_real_ci95",
        "delay_minus_no_fault_veh_h",
        "delay_minus_no_fault_ci95",
        "delay_minus_fixed_cycle_veh_h",
        "delay_minus_fixed_cycle_ci95",
        "distrusted",
        "evaluations",
        "compute_s",
    ]
    .map(String::from)
    .to_vec();
    let crosswalks = stats.first().map_or(0, |m| m.measures.crosswalk_delay_s_per_ped.len());
    header.extend(measure_columns(crosswalks));
    w.write_record(&header).map_err(csv_error)?;
    let e = |x: &MeanCi| [format!("{:.4}", x.mean), format!("{:.4}", x.ci95)];
    let opt = |x: &Option<MeanCi>| x.as_ref().map_or([String::new(), String::new()], e);
    for m in stats {
        let mut row = vec![
            format!("{}", m.scale),
            m.faults.clone(),
            Method::label(m.method).to_string(),
            m.days.to_string(),
        ];
        for x in [&m.total_delay_veh_h, &m.avg_delay_s_per_veh, &m.max_sqs, &m.mean_sqs] {
            row.extend(e(x));
        }
        row.extend(opt(&m.delay_minus_fuzzy_real_veh_h));
        row.extend(opt(&m.max_sqs_minus_fuzzy_real));
        row.extend(opt(&m.delay_minus_no_fault_veh_h));
        row.extend(opt(&m.delay_minus_fixed_cycle_veh_h));
        row.extend([m.distrusted.to_string(), m.evaluations.to_string(), format!("{:.4}", m.compute_s)]);
        row.extend(measure_values(&m.measures));
        w.write_record(&row).map_err(csv_error)?;
    }
    finish_csv(w)
}

/// `report.html`: every level's methods with their confidence intervals, the engineers'
/// measures per approach over all days, and the delay-against-demand chart.
pub fn report_page(title: &str, meta: &str, stats: &[MethodStats], chart: &str) -> String {
    let mut page = Page::new(title, meta);
    page.heading("Methods");
    page.paragraph(
        "Means over the simulated days with 95 % confidence intervals (Student t); differences are paired \
         day by day. Delay is queue delay; level of service by the HCM's thresholds on the mean s/veh. The \
         best method of each level is highlighted.",
    );
    let level = |m: &MethodStats| format!("x{} {}", m.scale, m.faults);
    let best = |m: &MethodStats| {
        let same = stats.iter().filter(|o| o.scale == m.scale && o.faults == m.faults);
        same.map(|o| o.total_delay_veh_h.mean).fold(f64::INFINITY, f64::min) == m.total_delay_veh_h.mean
    };
    let pm = |e: &MeanCi, p: usize| Cell::Number(format!("{:.p$} ± {:.p$}", e.mean, e.ci95));
    let opt = |e: &Option<MeanCi>| e.as_ref().map_or(Cell::Text("-".into()), |e| pm(e, 1));
    let lead = |m: &MethodStats| vec![Cell::Text(level(m)), Cell::Text(Method::label(m.method).into())];
    let rows: Vec<(String, bool, Vec<Cell>)> = stats
        .iter()
        .map(|m| {
            let mut row = lead(m);
            row.extend([
                pm(&m.total_delay_veh_h, 1),
                pm(&m.avg_delay_s_per_veh, 1),
                Cell::Los(m.measures.level_of_service),
                pm(&m.max_sqs, 0),
                opt(&m.delay_minus_fuzzy_real_veh_h),
                opt(&m.delay_minus_fixed_cycle_veh_h),
                Cell::Number(format!("{:.2}", m.measures.peak_critical_v_c)),
            ]);
            (Method::label(m.method).to_string(), best(m), row)
        })
        .collect();
    page.table(
        &[
            "level",
            "method",
            "delay veh·h",
            "s/veh",
            "LOS",
            "max SQS",
            "− fuzzy-real veh·h",
            "− fixed cycle veh·h",
            "peak Xc",
        ],
        &rows,
    );
    let leads: Vec<(String, bool, Vec<Cell>)> =
        stats.iter().map(|m| (Method::label(m.method).to_string(), best(m), lead(m))).collect();
    let measures: Vec<&Measures> = stats.iter().map(|m| &m.measures).collect();
    measures::approach_tables(&mut page, &["level", "method"], &leads, &measures);
    let atspm = atspm_of(stats);
    if !atspm.is_empty() {
        stats_section(&mut page, &atspm);
    }
    page.heading("Delay against demand");
    if stats.iter().any(|m| m.scale != stats[0].scale) {
        page.figure(chart, "delay_vs_demand.svg");
    } else {
        page.paragraph("One demand level: sweep several with --demand-scale A:B:STEP to see where each method breaks down.");
    }
    page.finish(title)
}

/// The methods' ATSPM statistics, level by level (none where the sweep did not measure them).
pub fn atspm_of<'a>(stats: &'a [MethodStats]) -> Vec<StatsOf<'a>> {
    let of = |m: &'a MethodStats| StatsOf {
        scale: m.scale,
        faults: &m.faults,
        method: Method::label(m.method),
        phases: &m.atspm,
    };
    stats.iter().filter(|m| !m.atspm.is_empty()).map(of).collect()
}

/// Which day a row of `sweep_atspm_days.csv` is of, before its phase's totals.
#[derive(Clone, Copy, Serialize)]
struct DayColumns<'a> {
    scale: f64,
    faults: &'a str,
    day: usize,
    seed: u64,
    method: &'static str,
}

/// `sweep_atspm_days.csv`: every measured day's ATSPM totals, per method and phase.
pub fn atspm_days_csv(days: &[DayStats]) -> Result<Vec<u8>> {
    let rows = days.iter().flat_map(|d| {
        let of = DayColumns {
            scale: d.scale,
            faults: &d.faults,
            day: d.day,
            seed: d.seed,
            method: Method::label(d.method),
        };
        d.atspm.iter().flatten().map(move |t| (of, t.row()))
    });
    rows_csv(rows)
}

/// Average delay against demand scale, one line per method (where does each break down?), at
/// the first detector-fault setting of the sweep.
pub fn demand_chart(stats: &[MethodStats], methods: &[Option<Method>]) -> Result<String> {
    let faults = stats.first().map(|s| s.faults.as_str());
    let series = methods
        .iter()
        .map(|&m| Series {
            label: Method::label(m).to_string(),
            points: stats
                .iter()
                .filter(|s| s.method == m && Some(s.faults.as_str()) == faults)
                .map(|s| (s.scale, s.avg_delay_s_per_veh.mean))
                .collect(),
        })
        .collect();
    line_chart(&Chart {
        title: "Average delay against demand (mean over days)",
        x_label: "demand scale (x the scenario's counts)",
        y_label: "average delay (s/veh)",
        series,
    })
}
