//! Monte-Carlo sweeps: many independent days for every method on common random numbers, in
//! lockstep (one evaluation batch per period for all days and all methods), with
//! means, 95% confidence intervals and paired differences against fuzzy-real.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::arrivals::generate_day;
use crate::checkpoint::Checkpoint;
use crate::common::CommonArgs;
use crate::controllers::{Controller, Lineup, Method};
use crate::day::{check_decision, lockstep_cost, run_lockstep, Day, Decision};
use crate::engine::Backend;
use crate::error::{Error, Result};
use crate::faults::Faults;
use crate::fuzzy::DEFAULT_RULES_NAME;
use crate::html::{Cell, Page};
use crate::output::{csv_error, finish_csv, json_bytes, progress, rows_csv};
use crate::plots::{line_chart, Chart, Series};
use crate::report::{self, measure_columns, measure_values, summarize, DayMeasures, Measures};
use crate::scenario::Scenario;
use crate::stats::mean_ci95;
use crate::streams::day_seed;

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for sweep_days.csv, sweep_summary.csv, sweep.json and delay_vs_demand.svg [default: results/sweep]")))]
pub struct SweepArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Independent simulated days per method (day 0 has the seed itself, as `compare`)
    #[arg(long, default_value_t = 100)]
    pub days: usize,
    /// Demand levels A:B:STEP, multiplying every expected count (e.g. 0.8:1.3:0.1)
    #[arg(long, value_name = "A:B:STEP", default_value = "1")]
    pub demand_scale: String,
    /// Detector faults, each another level of the sweep: settings separated by ';', each
    /// `none` or `key=value` pairs of the [faults] table (e.g. "none;drop=0.05;over=0.2")
    /// [default: the scenario's]
    #[arg(long, value_name = "LIST")]
    pub faults: Option<String>,
    /// Continue an interrupted sweep from its checkpoint (OUT.partial.jsonl beside the output
    /// folder, written after every period)
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub lineup: Lineup,
}

pub fn run_command(a: &SweepArgs) -> Result<()> {
    let scn = a.common.scenario()?;
    if a.days == 0 {
        return Err(Error::Usage("--days must be at least 1".into()));
    }
    let controllers = a.lineup.controllers(&scn)?;
    let methods: Vec<Option<Method>> = controllers.iter().map(|c| c.method).collect();
    let faults = match &a.faults {
        Some(list) => list.split(';').map(Faults::parse).collect::<Result<_>>()?,
        None => vec![scn.faults],
    };
    let spec = SweepSpec {
        scn: &scn,
        seed: a.common.seed,
        days: a.days,
        scales: parse_scales(&a.demand_scale)?,
        faults,
    };
    let mut max_scale: f64 = 0.0;
    for &scale in &spec.scales {
        scn.scaled(scale)?;
        max_scale = max_scale.max(scale);
    }
    let out = a.common.output("results/sweep")?;
    out.check_folder()?;
    let cost = lockstep_cost(&scn, &controllers, a.days, spec.levels().count(), max_scale);
    a.common.afford(&cost, "sweep", "--days, --internal-reps, the --demand-scale levels or --faults")?;
    let fingerprint = spec.fingerprint(&a.lineup, &controllers);
    let backend = a.common.open_backend()?;
    let checkpoint = out.checkpoint();
    let bar = progress(spec.levels().count() * scn.periods, "sweep", "periods");
    let t = std::time::Instant::now();
    let days =
        run(&spec, &controllers, &fingerprint, &checkpoint, a.resume, backend.as_ref(), || bar.inc(1))?;
    bar.finish_and_clear();
    let stats = statistics(&scn, &days, &spec.level_labels(), &methods);
    println!("{fingerprint}");
    println!(
        "{} days x {} methods x {} levels (demand x faults) on {} in {:.1} s (95% CIs: Student t; differences: paired t)",
        a.days,
        methods.len(),
        spec.levels().count(),
        backend.name(),
        t.elapsed().as_secs_f64()
    );
    print_table(&stats);
    let json = serde_json::json!({ "sweep": fingerprint, "statistics": stats, "days": days });
    let chart = demand_chart(&stats, &methods)?;
    let meta = format!(
        "{}: {} days x {} methods x {} levels (demand x faults), seed {}, backend {}",
        scn.origin,
        a.days,
        methods.len(),
        spec.levels().count(),
        a.common.seed,
        backend.name()
    );
    let page = report_page(&format!("sifrc sweep: {}", scn.name), &meta, &stats, &chart);
    out.commit_folder(
        "sweep",
        &[
            ("sweep_days.csv", rows_csv(&days)?),
            ("sweep_summary.csv", summary_csv(&stats)?),
            ("sweep.json", json_bytes(&json)?),
            ("report.html", page.into_bytes()),
            ("delay_vs_demand.svg", chart.into_bytes()),
        ],
    )?;
    Checkpoint::discard(&checkpoint);
    Ok(())
}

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
}

/// Mean and 95% CI half-width.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    pub mean: f64,
    pub ci95: f64,
}

impl Estimate {
    fn of(xs: &[f64]) -> Estimate {
        let (mean, ci95) = mean_ci95(xs);
        Estimate { mean, ci95 }
    }
}

/// A method at one level, over the sweep's days.
#[derive(Clone, Debug, Serialize)]
pub struct MethodStats {
    pub scale: f64,
    pub faults: String,
    pub method: Option<Method>,
    pub days: usize,
    pub total_delay_veh_h: Estimate,
    pub avg_delay_s_per_veh: Estimate,
    pub max_sqs: Estimate,
    pub mean_sqs: Estimate,
    /// Paired differences (this method - fuzzy-real, day by day), paired-t 95% CI; absent for
    /// fuzzy-real itself or when it did not run.
    pub delay_minus_fuzzy_real_veh_h: Option<Estimate>,
    pub max_sqs_minus_fuzzy_real: Option<Estimate>,
    /// Paired differences against the same method with honest detectors (same demand scale,
    /// same days); absent at the no-fault level or when it did not run.
    pub delay_minus_no_fault_veh_h: Option<Estimate>,
    /// A joint cycle-and-split search against its fixed-cycle counterpart (realtime-cycle -
    /// realtime, fuzzy-real-cycle - fuzzy-real), paired; absent for other methods.
    pub delay_minus_fixed_cycle_veh_h: Option<Estimate>,
    pub distrusted: usize,
    pub evaluations: usize,
    pub compute_s: f64,
    /// Over all the days together: percentiles over all their cycles (report::Measures).
    #[serde(flatten)]
    pub measures: Measures,
}

pub struct SweepSpec<'a> {
    pub scn: &'a Scenario,
    pub seed: u64,
    pub days: usize,
    pub scales: Vec<f64>,
    /// Detector faults; every demand scale is run with each.
    pub faults: Vec<Faults>,
}

impl SweepSpec<'_> {
    /// The levels in order: every demand scale with every fault setting.
    pub fn levels(&self) -> impl Iterator<Item = (f64, Faults)> + '_ {
        self.scales.iter().flat_map(|&s| self.faults.iter().map(move |&f| (s, f)))
    }

    fn level_labels(&self) -> Vec<(f64, String)> {
        self.levels().map(|(s, f)| (s, f.label())).collect()
    }
}

impl SweepSpec<'_> {
    /// A line that identifies the sweep, so a checkpoint from another one is not resumed: every
    /// setting, and the scenario's and the rule base's contents by digest.
    pub fn fingerprint(&self, lineup: &Lineup, controllers: &[Controller]) -> String {
        let rules = controllers.iter().find_map(Controller::rules_digest);
        let names: Vec<&str> = lineup.methods().into_iter().map(Method::name).collect();
        let s = &lineup.settings;
        format!(
            "sifrc sweep: scenario {} ({}, digest {:016x}), seed {}, days {}, scales {:?}, faults {:?}, \
             methods {}, prediction {:?}, internal reps {}, window {}, webster cycle {}, cycles {}, rules {}{}",
            self.scn.name,
            self.scn.origin,
            self.scn.digest,
            self.seed,
            self.days,
            self.scales,
            self.faults.iter().map(Faults::label).collect::<Vec<_>>(),
            names.join(","),
            s.prediction,
            s.internal_reps,
            s.window_s,
            s.webster_cycle,
            s.cycles,
            lineup.rules.as_ref().map_or(DEFAULT_RULES_NAME.to_string(), |r| r.display().to_string()),
            rules.map_or(String::new(), |d| format!(" (digest {d:016x})"))
        )
    }
}

impl SweepSpec<'_> {
    /// Why `c` cannot be record `i` of this sweep's checkpoint: records come level by level,
    /// period by period, each with one valid decision per day and method.
    fn check_record(
        &self,
        controllers: &[Controller],
        i: usize,
        c: &Checkpointed,
    ) -> std::result::Result<(), String> {
        let (periods, levels) = (self.scn.periods, self.levels().count());
        if (c.level, c.period) != (i / periods, i % periods) || c.level >= levels {
            return Err(format!(
                "record {} is for level {} period {}, expected level {} period {} of {levels} levels",
                i + 1,
                c.level,
                c.period,
                i / periods,
                i % periods,
            ));
        }
        if c.decisions.len() != self.days * controllers.len() {
            return Err(format!(
                "{} decisions, expected {} ({} days x {} methods)",
                c.decisions.len(),
                self.days * controllers.len(),
                self.days,
                controllers.len()
            ));
        }
        for (r, d) in c.decisions.iter().enumerate() {
            check_decision(self.scn, &controllers[r % controllers.len()], c.period, d)
                .map_err(|msg| format!("day {}: {msg}", r / controllers.len()))?;
        }
        Ok(())
    }
}

/// One checkpoint line: every run's decision at one period of one demand level.
#[derive(Serialize, Deserialize)]
struct Checkpointed {
    level: usize,
    period: usize,
    decisions: Vec<Decision>,
}

/// Run the sweep: per demand level, all days and methods in lockstep, so each period's
/// candidate evaluations form one batch. After every period the decisions so far are saved
/// to `checkpoint` (JSON lines after a fingerprint line); with `resume`, a matching
/// checkpoint's periods are replayed from their recorded decisions (only the plant is
/// re-simulated) and the sweep goes on from the first period not recorded, with results
/// identical to an uninterrupted run. `on_period` is called after every period.
pub fn run(
    spec: &SweepSpec,
    controllers: &[Controller],
    fingerprint: &str,
    checkpoint: &Path,
    resume: bool,
    backend: &dyn Backend,
    mut on_period: impl FnMut(),
) -> Result<Vec<DayStats>> {
    let checkpoint = Checkpoint { path: checkpoint, fingerprint };
    let mut saved: Vec<Checkpointed> =
        checkpoint.load(resume, |i, c| spec.check_record(controllers, i, c))?;
    let mut out = Vec::new();
    for (level, (scale, faults)) in spec.levels().enumerate() {
        let mut scn = spec.scn.scaled(scale)?;
        scn.faults = faults;
        let seeds: Vec<u64> = (0..spec.days).map(|d| day_seed(spec.seed, d)).collect();
        let arrivals: Vec<_> = seeds.iter().map(|&seed| generate_day(&scn, seed)).collect();
        let days: Vec<Day> =
            seeds.iter().zip(&arrivals).map(|(&seed, a)| Day { seed, arrivals: a }).collect();
        let replay: Vec<Vec<Decision>> =
            saved.iter().filter(|c| c.level == level).map(|c| c.decisions.clone()).collect();
        let runs = run_lockstep(&scn, &days, controllers, backend, &replay, |k, decisions| {
            if k >= replay.len() {
                saved.push(Checkpointed { level, period: k, decisions: decisions.to_vec() });
                checkpoint.save(&saved)?;
            }
            on_period();
            Ok(())
        })?;
        for (d, day_runs) in runs.iter().enumerate() {
            for run in day_runs {
                let summary = summarize(&scn, &run.periods);
                let measures = DayMeasures::of(&scn, &run.periods);
                out.push(DayStats {
                    scale,
                    faults: faults.label(),
                    day: d,
                    seed: seeds[d],
                    method: run.method,
                    total_delay_veh_h: summary.total_delay_veh_h,
                    avg_delay_s_per_veh: summary.avg_delay_s_per_veh,
                    max_sqs: summary.max_sqs,
                    mean_sqs: summary.mean_sqs,
                    evaluations: run.evaluations(),
                    evaluation_jobs: run.jobs,
                    distrusted: run.distrusted(),
                    level_of_service: summary.measures.level_of_service.to_string(),
                    peak_critical_v_c: summary.measures.peak_critical_v_c,
                    compute_s: run.compute_s,
                    measures,
                });
            }
        }
    }
    Ok(out)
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
                    Estimate::of(&mine.iter().zip(other).map(|(a, b)| f(a) - f(b)).collect::<Vec<f64>>())
                })
            };
            let paired = |f: fn(&DayStats) -> f64| against(&fr, f).filter(|_| m != Some(Method::FuzzyReal));
            let honest = of("none", m);
            out.push(MethodStats {
                scale: *scale,
                faults: faults.clone(),
                method: m,
                days: mine.len(),
                total_delay_veh_h: Estimate::of(&col(|d| d.total_delay_veh_h)),
                avg_delay_s_per_veh: Estimate::of(&col(|d| d.avg_delay_s_per_veh)),
                max_sqs: Estimate::of(&col(|d| d.max_sqs as f64)),
                mean_sqs: Estimate::of(&col(|d| d.mean_sqs)),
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
            });
        }
    }
    out
}

pub fn print_table(stats: &[MethodStats]) {
    println!(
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
        let pm = |e: &Estimate, p: usize| format!("{:.p$} ± {:.p$}", e.mean, e.ci95);
        let opt = |e: &Option<Estimate>| e.as_ref().map_or("-".into(), |e| pm(e, 1));
        println!(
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
    header.extend(measure_columns());
    w.write_record(&header).map_err(csv_error)?;
    let e = |x: &Estimate| [format!("{:.4}", x.mean), format!("{:.4}", x.ci95)];
    let opt = |x: &Option<Estimate>| x.as_ref().map_or([String::new(), String::new()], e);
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
    let pm = |e: &Estimate, p: usize| Cell::Number(format!("{:.p$} ± {:.p$}", e.mean, e.ci95));
    let opt = |e: &Option<Estimate>| e.as_ref().map_or(Cell::Text("-".into()), |e| pm(e, 1));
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
    report::approach_tables(&mut page, &["level", "method"], &leads, &measures);
    page.heading("Delay against demand");
    if stats.iter().any(|m| m.scale != stats[0].scale) {
        page.figure(chart, "delay_vs_demand.svg");
    } else {
        page.paragraph("One demand level: sweep several with --demand-scale A:B:STEP to see where each method breaks down.");
    }
    page.finish(title)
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

/// Parse `A:B:STEP` (inclusive of B, within rounding) or a single scale `A`.
pub fn parse_scales(text: &str) -> Result<Vec<f64>> {
    let bad = |why: &str| {
        Error::Usage(format!("--demand-scale '{text}': {why} (expected A:B:STEP, e.g. 0.8:1.2:0.1)"))
    };
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad("not numbers"))?;
    let scales = match parts[..] {
        [a] => vec![a],
        [a, b, step] => {
            if step.is_nan() || step <= 0.0 || b < a {
                return Err(bad("STEP must be positive and B at least A"));
            }
            let n = ((b - a) / step + 1e-9).floor();
            if !(n < 1000.0) {
                return Err(bad("more than 1000 levels"));
            }
            let n = n as usize;
            (0..=n).map(|k| ((a + k as f64 * step) * 1e9).round() / 1e9).collect()
        }
        _ => return Err(bad("wrong number of parts")),
    };
    if scales.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(bad("scales must be positive"));
    }
    Ok(scales)
}
