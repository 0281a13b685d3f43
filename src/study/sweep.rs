//! Monte-Carlo sweeps: many independent days for every method on common random numbers, in
//! lockstep (one evaluation batch per period for all days and all methods), with
//! means, 95% confidence intervals and paired differences against fuzzy-real.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::model::arrivals::generate_day;
use crate::output::checkpoint::Checkpoint;
use crate::commands::options::CommonArgs;
use crate::control::controllers::{Controller, Lineup, Method};
use crate::control::day::{check_decision, lockstep_cost, run_lockstep, Day, Decision};
use crate::engine::batch::Backend;
use crate::error::{Error, Result};
use crate::model::faults::Faults;
use crate::control::fuzzy::DEFAULT_RULES_NAME;
use crate::output::format::{json_bytes, rows_csv};
use crate::output::progress::progress;
use crate::output::folder::Output;
use crate::report::measures::{summarize, DayMeasures};
use crate::model::scenario::Scenario;
use crate::shard::{self, RunInfo, ShardArgs, ShardInfo, ShardSet, Units};
use crate::model::streams::day_seed;
use crate::report::sweep::{demand_chart, print_table, report_page, statistics, summary_csv, DayStats};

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
            let info = ShardInfo::new(fingerprint, a.common.seed, s, units);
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
