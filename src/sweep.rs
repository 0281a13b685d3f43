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
use crate::output::{csv_error, finish_csv, json_bytes, progress, rows_csv, Output};
use crate::plots::{line_chart, Chart, Series};
use crate::report::{self, measure_columns, measure_values, summarize, DayMeasures, Measures};
use crate::scenario::Scenario;
use crate::shard::{self, recorded_args, RunInfo, ShardArgs, ShardInfo, ShardSet, Units};
use crate::stats::mean_ci95;
use crate::streams::day_seed;

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for sweep_days.csv, sweep_summary.csv, sweep.json, report.html and delay_vs_demand.svg [default: results/sweep]; with --shard, the folder of the shards' folders [default: results/sweep-shards]")))]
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
    pub shard: ShardArgs,
    #[command(flatten)]
    pub lineup: Lineup,
}

pub fn run_command(a: &SweepArgs) -> Result<()> {
    let setup = Setup::new(a)?;
    let spec = setup.spec(a);
    let shard = a.shard.shard()?;
    let units = match shard {
        Some(s) => s.units(spec.units(), "days x levels")?,
        None => Units::all(spec.units()),
    };
    let out = match shard {
        Some(s) => s.output(&a.common, "results/sweep-shards")?,
        None => a.common.output("results/sweep")?,
    };
    out.check_folder()?;
    let groups = spec.groups(units);
    let widest = groups.iter().map(|g| g.days.len()).max().unwrap_or(0);
    let max_scale = spec.scales.iter().copied().fold(0.0, f64::max);
    let cost = lockstep_cost(&setup.scn, &setup.controllers, widest, groups.len(), max_scale);
    a.common.afford(&cost, "sweep", "--days, --internal-reps, the --demand-scale levels or --faults")?;
    let fingerprint = spec.fingerprint(&a.lineup, &setup.controllers);
    // A shard's checkpoint is its own: another shard's is not resumed.
    let run_fingerprint =
        shard.map_or(fingerprint.clone(), |s| format!("{fingerprint}, shard {}", s.label()));
    let backend = a.common.open_backend()?;
    let checkpoint = out.checkpoint();
    let bar = progress(groups.len() * setup.scn.periods, "sweep", "periods");
    let t = std::time::Instant::now();
    let days = run(
        &spec,
        units,
        &setup.controllers,
        &run_fingerprint,
        &checkpoint,
        a.resume,
        backend.as_ref(),
        || bar.inc(1),
    )?;
    bar.finish_and_clear();
    let took = format!("on {} in {:.1} s", backend.name(), t.elapsed().as_secs_f64());
    match shard {
        None => render(a, &setup, &spec, &fingerprint, &days, &took, out)?,
        Some(s) => {
            println!("{fingerprint}");
            println!("shard {}: {} of {} days x levels {took}", s.label(), units.len(), spec.units());
            let (parts, compute_s): (Vec<DayPart>, Vec<f64>) = days.into_iter().map(DayPart::split).unzip();
            let run = RunInfo { backend: backend.name(), compute_s };
            let info = ShardInfo {
                args: recorded_args(),
                fingerprint,
                seed: a.common.seed,
                shard: s,
                units: units.len(),
                total_units: spec.units(),
                records: 0,
                digest: String::new(),
            };
            shard::commit(out, "sweep", info, &parts, &run)?;
        }
    }
    Checkpoint::discard(&checkpoint);
    Ok(())
}

/// The shards of one sweep as its outputs, exactly as one process writes them: every record
/// checked against the day, level and method it must be, in the order the sweep makes them.
pub fn merge(a: &SweepArgs, set: &ShardSet) -> Result<()> {
    let setup = Setup::new(a)?;
    let spec = setup.spec(a);
    let fingerprint = spec.fingerprint(&a.lineup, &setup.controllers);
    set.check_fingerprint(&fingerprint)?;
    let out = a.common.output("results/sweep")?;
    out.check_folder()?;
    let expected = spec.keys(Units::all(spec.units()), &setup.controllers);
    let records = set.records::<DayPart>(setup.controllers.len())?;
    let mut days = Vec::with_capacity(records.len());
    for (record, key) in records.into_iter().zip(expected) {
        let theirs = DayKey::of(&record.value.stats);
        if theirs != key {
            return Err(record.error(format!("record for {theirs}, expected {key}")));
        }
        let compute_s = record.compute_s.ok_or_else(|| record.error("no compute time in run.json".into()))?;
        days.push(record.value.join(compute_s));
    }
    let took = format!("merged from {} shards of {}", set.parts.len(), set.backends());
    render(a, &setup, &spec, &fingerprint, &days, &took, out)
}

/// What a sweep is made of, from its options.
struct Setup {
    scn: Scenario,
    controllers: Vec<Controller>,
    scales: Vec<f64>,
    faults: Vec<Faults>,
}

impl Setup {
    fn new(a: &SweepArgs) -> Result<Setup> {
        let scn = a.common.scenario()?;
        if a.days == 0 {
            return Err(Error::Usage("--days must be at least 1".into()));
        }
        let controllers = a.lineup.controllers(&scn)?;
        let faults = match &a.faults {
            Some(list) => list.split(';').map(Faults::parse).collect::<Result<_>>()?,
            None => vec![scn.faults],
        };
        let scales = parse_scales(&a.demand_scale)?;
        for &scale in &scales {
            scn.scaled(scale)?;
        }
        Ok(Setup { scn, controllers, scales, faults })
    }

    fn spec(&self, a: &SweepArgs) -> SweepSpec<'_> {
        SweepSpec {
            scn: &self.scn,
            seed: a.common.seed,
            days: a.days,
            scales: self.scales.clone(),
            faults: self.faults.clone(),
        }
    }
}

/// The outputs of a sweep from its days: the table on stdout and the folder.
fn render(
    a: &SweepArgs,
    setup: &Setup,
    spec: &SweepSpec,
    fingerprint: &str,
    days: &[DayStats],
    took: &str,
    out: Output,
) -> Result<()> {
    let (scn, levels) = (&setup.scn, spec.levels().count());
    let methods: Vec<Option<Method>> = setup.controllers.iter().map(|c| c.method).collect();
    let stats = statistics(scn, days, &spec.level_labels(), &methods);
    println!("{fingerprint}");
    println!(
        "{} days x {} methods x {levels} levels (demand x faults) {took} (95% CIs: Student t; differences: paired t)",
        a.days,
        methods.len(),
    );
    print_table(&stats);
    let json = serde_json::json!({ "sweep": fingerprint, "statistics": stats, "days": days });
    let chart = demand_chart(&stats, &methods)?;
    // No backend: the results are the same on every one, and a cluster's tasks may differ.
    let meta = format!(
        "{}: {} days x {} methods x {levels} levels (demand x faults), seed {}",
        scn.origin,
        a.days,
        methods.len(),
        a.common.seed,
    );
    let page = report_page(&format!("sifrc sweep: {}", scn.name), &meta, &stats, &chart);
    out.commit_folder(
        "sweep",
        &[
            ("sweep_days.csv", rows_csv(days)?),
            ("sweep_summary.csv", summary_csv(&stats)?),
            ("sweep.json", json_bytes(&json)?),
            ("report.html", page.into_bytes()),
            ("delay_vs_demand.svg", chart.into_bytes()),
        ],
    )
}

/// A day's record in a shard's part: its statistics and what it adds to the measures, without
/// its compute time (kept in the shard's run.json, so that a rerun writes the same part).
#[derive(Serialize, Deserialize)]
struct DayPart {
    stats: DayStats,
    measures: DayMeasures,
}

impl DayPart {
    fn split(mut stats: DayStats) -> (DayPart, f64) {
        let measures = std::mem::take(&mut stats.measures);
        let compute_s = std::mem::take(&mut stats.compute_s);
        (DayPart { stats, measures }, compute_s)
    }

    fn join(self, compute_s: f64) -> DayStats {
        DayStats { measures: self.measures, compute_s, ..self.stats }
    }
}

/// Which run of a sweep a record is: level, day and method.
#[derive(PartialEq)]
struct DayKey {
    scale: f64,
    faults: String,
    day: usize,
    seed: u64,
    method: Option<Method>,
}

impl DayKey {
    fn of(d: &DayStats) -> DayKey {
        DayKey { scale: d.scale, faults: d.faults.clone(), day: d.day, seed: d.seed, method: d.method }
    }
}

impl std::fmt::Display for DayKey {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let method = Method::label(self.method);
        write!(f, "day {} (seed {}) of {method} at x{} {}", self.day, self.seed, self.scale, self.faults)
    }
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

    /// The units of work, days at each level, level by level: what shards divide.
    pub fn units(&self) -> usize {
        self.days.saturating_mul(self.levels().count())
    }

    /// `units` as the days of each level run in one lockstep.
    pub fn groups(&self, units: Units) -> Vec<Group> {
        (0..self.levels().count())
            .map(|level| Group { level, days: units.within(level * self.days..(level + 1) * self.days) })
            .filter(|g| !g.days.is_empty())
            .collect()
    }

    /// The runs of `units`, in the order `run` returns them.
    fn keys(&self, units: Units, controllers: &[Controller]) -> Vec<DayKey> {
        let levels: Vec<(f64, Faults)> = self.levels().collect();
        let mut out = Vec::new();
        for u in units.iter() {
            let ((scale, faults), day) = (levels[u / self.days], u % self.days);
            for c in controllers {
                let seed = day_seed(self.seed, day);
                out.push(DayKey { scale, faults: faults.label(), day, seed, method: c.method });
            }
        }
        out
    }
}

/// Days `days` of level `level`, run in one lockstep.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub level: usize,
    pub days: Units,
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
    /// Why `c` cannot be record `i` of this sweep's checkpoint of `groups`: records come group
    /// by group, period by period, each with one valid decision per day and method.
    fn check_record(
        &self,
        groups: &[Group],
        controllers: &[Controller],
        i: usize,
        c: &Checkpointed,
    ) -> std::result::Result<(), String> {
        let periods = self.scn.periods;
        let group = groups.get(i / periods);
        if group.is_none_or(|g| (c.level, c.period) != (g.level, i % periods)) {
            let expected = group
                .map_or(format!("none: the sweep has {} periods", groups.len() * periods), |g| {
                    format!("level {} period {}", g.level, i % periods)
                });
            return Err(format!(
                "record {} is for level {} period {}, expected {expected} of {} levels",
                i + 1,
                c.level,
                c.period,
                self.levels().count()
            ));
        }
        let days: Vec<usize> = group.map_or(Vec::new(), |g| g.days.iter().collect());
        if c.decisions.len() != days.len() * controllers.len() {
            return Err(format!(
                "{} decisions, expected {} ({} days x {} methods)",
                c.decisions.len(),
                days.len() * controllers.len(),
                days.len(),
                controllers.len()
            ));
        }
        for (r, d) in c.decisions.iter().enumerate() {
            check_decision(self.scn, &controllers[r % controllers.len()], c.period, d)
                .map_err(|msg| format!("day {}: {msg}", days[r / controllers.len()]))?;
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

/// Run the sweep's `units` (all of them, or a shard's): per demand level, its days and every
/// method in lockstep, so each period's candidate evaluations form one batch. After every
/// period the decisions so far are saved to `checkpoint` (JSON lines after a fingerprint line);
/// with `resume`, a matching checkpoint's periods are replayed from their recorded decisions
/// (only the plant is re-simulated) and the sweep goes on from the first period not recorded,
/// with results identical to an uninterrupted run. `on_period` is called after every period.
#[allow(clippy::too_many_arguments)]
pub fn run(
    spec: &SweepSpec,
    units: Units,
    controllers: &[Controller],
    fingerprint: &str,
    checkpoint: &Path,
    resume: bool,
    backend: &dyn Backend,
    mut on_period: impl FnMut(),
) -> Result<Vec<DayStats>> {
    let groups = spec.groups(units);
    let checkpoint = Checkpoint { path: checkpoint, fingerprint };
    let mut saved: Vec<Checkpointed> =
        checkpoint.load(resume, |i, c| spec.check_record(&groups, controllers, i, c))?;
    let levels: Vec<(f64, Faults)> = spec.levels().collect();
    let mut out = Vec::new();
    for group in &groups {
        let (level, (scale, faults)) = (group.level, levels[group.level]);
        let mut scn = spec.scn.scaled(scale)?;
        scn.faults = faults;
        let day_numbers: Vec<usize> = group.days.iter().collect();
        let seeds: Vec<u64> = day_numbers.iter().map(|&d| day_seed(spec.seed, d)).collect();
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
        for (k, day_runs) in runs.iter().enumerate() {
            for run in day_runs {
                let summary = summarize(&scn, &run.periods);
                let measures = DayMeasures::of(&scn, &run.periods);
                out.push(DayStats {
                    scale,
                    faults: faults.label(),
                    day: day_numbers[k],
                    seed: seeds[k],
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
