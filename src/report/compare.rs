//! A comparison of methods on one day: each method's summary, fuzzy-real's improvement over the
//! others (the paper's Figs. 11 and 12), and their table, CSV, page and charts.

use serde::Serialize;

use crate::control::day::MethodRun;
use crate::control::method::Method;
use crate::engine::layout::JobResult;
use crate::error::Result;
use crate::model::intersection::Intersection;
use crate::model::scenario::Scenario;
use crate::output::format::{csv_error, finish_csv};
use crate::output::html::{Cell, Page};
use crate::output::svg::{line_chart, Chart, Series};
use crate::report::atspm::plots::AtspmReport;
use crate::report::measures::{self, approach_queue, summarize, DaySummary, Measures};

#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    pub method: Option<Method>,
    #[serde(flatten)]
    pub day: DaySummary,
    /// Candidate splits evaluated per decision (mean over the day's periods) and in total.
    pub evaluations_per_decision: f64,
    pub evaluations_total: usize,
    /// Candidate-evaluation jobs (candidates x internal replications).
    pub evaluation_jobs: u64,
    /// Approach-periods whose counts the controller distrusted (and replaced by the profile).
    pub distrusted: usize,
    pub compute_s: f64,
}

/// How much better fuzzy-real is than another method, in percent of that method's figure.
#[derive(Clone, Debug, Serialize)]
pub struct Improvement {
    pub over: &'static str,
    pub delay_pct: f64,
    pub max_sqs_pct: f64,
}

pub fn summarize_methods(scn: &Scenario, runs: &[MethodRun]) -> Vec<MethodSummary> {
    runs.iter()
        .map(|r| MethodSummary {
            method: r.method,
            day: summarize(scn, &r.periods),
            evaluations_per_decision: r.evaluations() as f64 / r.periods.len().max(1) as f64,
            evaluations_total: r.evaluations(),
            evaluation_jobs: r.jobs,
            distrusted: r.distrusted(),
            compute_s: r.compute_s,
        })
        .collect()
}

/// Fuzzy-real's improvement over every other method (empty if fuzzy-real did not run).
pub fn improvements(methods: &[MethodSummary]) -> Vec<Improvement> {
    let Some(fr) = methods.iter().find(|m| m.method == Some(Method::FuzzyReal)) else {
        return Vec::new();
    };
    let pct = |other: f64, ours: f64| {
        if other > 0.0 {
            100.0 * (other - ours) / other
        } else {
            0.0
        }
    };
    methods
        .iter()
        .filter(|m| m.method != fr.method)
        .map(|m| Improvement {
            over: Method::label(m.method),
            delay_pct: pct(m.day.total_delay_veh_h, fr.day.total_delay_veh_h),
            max_sqs_pct: pct(m.day.max_sqs as f64, fr.day.max_sqs as f64),
        })
        .collect()
}

pub fn print_table(methods: &[MethodSummary], improvements: &[Improvement]) {
    crate::say!(
        "{:<16} {:>11} {:>9} {:>3} {:>8} {:>9} {:>10} {:>9} {:>9} {:>10}",
        "method",
        "delay veh·h",
        "s/veh",
        "LOS",
        "max SQS",
        "mean SQS",
        "throughput",
        "eval/dec",
        "evals",
        "compute s"
    );
    for m in methods {
        crate::say!(
            "{:<16} {:>11.1} {:>9.1} {:>3} {:>8} {:>9.1} {:>10} {:>9.1} {:>9} {:>10.3}",
            Method::label(m.method),
            m.day.total_delay_veh_h,
            m.day.avg_delay_s_per_veh,
            m.day.measures.level_of_service,
            m.day.max_sqs,
            m.day.mean_sqs,
            m.day.departed,
            m.evaluations_per_decision,
            m.evaluations_total,
            m.compute_s
        );
    }
    if !improvements.is_empty() {
        crate::say!("fuzzy-real improvement (positive = fuzzy-real better):");
        for i in improvements {
            crate::say!(
                "  over {:<16} delay {:>+7.1}%   max queue (SQS) {:>+7.1}%",
                i.over,
                i.delay_pct,
                i.max_sqs_pct
            );
        }
    }
}

pub fn comparison_csv(methods: &[MethodSummary], improvements: &[Improvement]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = [
        "method",
        "total_delay_veh_h",
        "avg_delay_s_per_veh",
        "level_of_service",
        "max_sqs",
        "mean_sqs",
        "arrived",
        "throughput",
        "residual_queue",
        "evaluations_per_decision",
        "evaluations_total",
        "evaluation_jobs",
        "distrusted",
        "compute_s",
        "fuzzy_real_delay_improvement_pct",
        "fuzzy_real_max_sqs_improvement_pct",
    ]
    .map(String::from)
    .to_vec();
    let crosswalks = methods.first().map_or(0, |m| m.day.measures.crosswalk_delay_s_per_ped.len());
    header.extend(measures::measure_columns(crosswalks));
    w.write_record(&header).map_err(csv_error)?;
    for m in methods {
        let imp = improvements.iter().find(|i| i.over == Method::label(m.method));
        let opt = |f: fn(&Improvement) -> f64| imp.map_or(String::new(), |i| format!("{:.3}", f(i)));
        let d = &m.day;
        let mut row = vec![
            Method::label(m.method).to_string(),
            format!("{:.4}", d.total_delay_veh_h),
            format!("{:.4}", d.avg_delay_s_per_veh),
            d.measures.level_of_service.to_string(),
            d.max_sqs.to_string(),
            format!("{:.4}", d.mean_sqs),
            d.arrived.to_string(),
            d.departed.to_string(),
            d.residual_queue.to_string(),
            format!("{:.3}", m.evaluations_per_decision),
            m.evaluations_total.to_string(),
            m.evaluation_jobs.to_string(),
            m.distrusted.to_string(),
            format!("{:.6}", m.compute_s),
            opt(|i| i.delay_pct),
            opt(|i| i.max_sqs_pct),
        ];
        row.extend(measures::measure_values(&d.measures));
        w.write_record(&row).map_err(csv_error)?;
    }
    finish_csv(w)
}

/// `report.html`: the methods' measures, per approach, fuzzy-real's improvements and every
/// chart, on one page.
pub fn report_page(
    title: &str,
    meta: &str,
    methods: &[MethodSummary],
    improvements: &[Improvement],
    atspm: &AtspmReport,
    charts: &[(&str, String)],
) -> String {
    let mut page = Page::new(title, meta);
    let best = methods.iter().map(|m| m.day.total_delay_veh_h).fold(f64::INFINITY, f64::min);
    let rows = |cells: &dyn Fn(&MethodSummary) -> Vec<Cell>| -> Vec<(String, bool, Vec<Cell>)> {
        methods
            .iter()
            .map(|m| (Method::label(m.method).to_string(), m.day.total_delay_veh_h == best, cells(m)))
            .collect()
    };
    page.heading("Methods");
    page.paragraph(
        "Delay is queue delay (the area under the queue curve), per vehicle arrived; level of service by the \
         HCM's signalized thresholds (10/20/35/55/80 s/veh). The best method's row is highlighted.",
    );
    let num = |x: f64, digits: usize| Cell::Number(format!("{x:.digits$}"));
    page.table(
        &[
            "method",
            "delay veh·h",
            "s/veh",
            "LOS",
            "max SQS",
            "mean SQS",
            "throughput",
            "left queued",
            "peak Xc",
            "evals/decision",
        ],
        &rows(&|m| {
            let d = &m.day;
            vec![
                Cell::Text(Method::label(m.method).into()),
                num(d.total_delay_veh_h, 1),
                num(d.avg_delay_s_per_veh, 1),
                Cell::Los(d.measures.level_of_service),
                num(d.max_sqs as f64, 0),
                num(d.mean_sqs, 1),
                num(d.departed as f64, 0),
                num(d.residual_queue as f64, 0),
                num(d.measures.peak_critical_v_c, 2),
                num(m.evaluations_per_decision, 1),
            ]
        }),
    );
    let measures: Vec<&Measures> = methods.iter().map(|m| &m.day.measures).collect();
    measures::approach_tables(
        &mut page,
        &["method"],
        &rows(&|m| vec![Cell::Text(Method::label(m.method).into())]),
        &measures,
    );
    if !improvements.is_empty() {
        page.heading("Fuzzy-real's improvement");
        let rows: Vec<(String, bool, Vec<Cell>)> = improvements
            .iter()
            .map(|i| {
                (
                    i.over.to_string(),
                    false,
                    vec![Cell::Text(i.over.into()), num(i.delay_pct, 1), num(i.max_sqs_pct, 1)],
                )
            })
            .collect();
        page.table(&["over", "delay %", "max SQS %"], &rows);
    }
    atspm.section(&mut page);
    page.heading("Charts");
    for (name, svg) in charts {
        page.figure(svg, name);
    }
    page.finish(title)
}

/// Per method, the period-by-period plan, delay, max SQS and candidates evaluated.
pub fn periods_json(runs: &[MethodRun], x: &Intersection) -> serde_json::Value {
    runs.iter()
        .map(|r| {
            let mut periods = serde_json::json!({
                "method": r.label(),
                "cycle": r.periods.iter().map(|p| p.plan.cycle).collect::<Vec<_>>(),
                "cycles_ended": r.periods.iter().map(|p| p.result.cycles).collect::<Vec<_>>(),
                "green_shown_s": r.periods.iter().map(|p| x.reported_greens(&p.result.green)).collect::<Vec<_>>(),
                "delay_veh_s": r.periods.iter().map(|p| p.result.total_delay()).collect::<Vec<_>>(),
                "max_sqs": r.periods.iter().map(|p| p.result.max_sqs).collect::<Vec<_>>(),
                "evaluations": r.periods.iter().map(|p| p.evaluations).collect::<Vec<_>>(),
                "distrusted": r.periods.iter().map(|p| p.distrusted).collect::<Vec<_>>(),
            });
            // The plan's greens, one list per reported phase ("green_a" on the paper's).
            let planned: Vec<Vec<u32>> = r.periods.iter().map(|p| x.reported_greens(&p.plan.green)).collect();
            for (k, name) in x.reported_names().iter().enumerate() {
                periods[format!("green_{name}")] = planned.iter().map(|g| g[k]).collect::<Vec<_>>().into();
            }
            periods
        })
        .collect()
}

/// Clock hour of the middle of period `k`.
fn period_hour(scn: &Scenario, k: usize) -> f64 {
    scn.start_min as f64 / 60.0 + (k as f64 + 0.5) * scn.period_s as f64 / 3600.0
}

/// Fig. 11 (mean SQS per period) and Fig. 12 (delay per period), one line per method.
pub fn day_charts(scn: &Scenario, runs: &[MethodRun]) -> Result<[(&'static str, String); 2]> {
    let per_period = |f: &dyn Fn(&JobResult) -> f64| -> Vec<Series> {
        runs.iter()
            .map(|r| Series {
                label: r.label().to_string(),
                points: r
                    .periods
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (period_hour(scn, k), f(&p.result)))
                    .collect(),
            })
            .collect()
    };
    let period_s = scn.period_s as f64;
    let sqs = Chart {
        title: "Intersection queue (SQS), mean per 15-min period",
        x_label: "clock (h)",
        y_label: "vehicles queued",
        series: per_period(&|r| r.total_delay() as f64 / period_s),
    };
    let delay = Chart {
        title: "Delay per 15-min period",
        x_label: "clock (h)",
        y_label: "delay (veh·h)",
        series: per_period(&|r| r.total_delay() as f64 / 3600.0),
    };
    Ok([("sqs_by_period.svg", line_chart(&sqs)?), ("delay_by_period.svg", line_chart(&delay)?)])
}

/// Figs. 3-5 for the fixed plan: queues of streets 1 and 2 second by second, and their
/// cumulative arrivals and departures. `trace[t]` is the plant after second t.
pub fn start_charts(trace: &[JobResult]) -> Result<[(&'static str, String); 2]> {
    let streets = [0usize, 1];
    let t = |k: usize| (k + 1) as f64;
    let queue = Chart {
        title: "Queue of streets 1 and 2, fixed plan (Fig. 5)",
        x_label: "time (s)",
        y_label: "vehicles queued",
        series: streets
            .iter()
            .map(|&i| Series {
                label: format!("street {}", i + 1),
                points: trace
                    .iter()
                    .enumerate()
                    .map(|(k, r)| (t(k), approach_queue(&r.end, i) as f64))
                    .collect(),
            })
            .collect(),
    };
    let mut cumulative = Vec::new();
    for &i in &streets {
        cumulative.push(Series {
            label: format!("FIR{} (arrived)", i + 1),
            points: trace.iter().enumerate().map(|(k, r)| (t(k), r.arrived[i] as f64)).collect(),
        });
        cumulative.push(Series {
            label: format!("FOR{} (departed)", i + 1),
            points: trace.iter().enumerate().map(|(k, r)| (t(k), r.departed[i] as f64)).collect(),
        });
    }
    let cumulative = Chart {
        title: "Cumulative arrivals and departures, streets 1 and 2, fixed plan (Figs. 3-4)",
        x_label: "time (s)",
        y_label: "vehicles",
        series: cumulative,
    };
    Ok([
        ("queue_fixed_first_300s.svg", line_chart(&queue)?),
        ("cumulative_fixed_first_300s.svg", line_chart(&cumulative)?),
    ])
}
