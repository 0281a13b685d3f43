//! `sifrc sweep`: many simulated days of every method (and demand level and detector-fault
//! setting), with confidence intervals; or one shard of them.

use crate::commands::options::{recorded_args, CommonArgs, LineupArgs, ShardArgs};
use crate::control::day::days_cost;
use crate::control::lineup::Lineup;
use crate::control::method::Method;
use crate::control::policy::Controller;
use crate::error::{Error, Result};
use crate::model::faults::Faults;
use crate::model::scenario::Scenario;
use crate::output::checkpoint::Checkpoint;
use crate::output::folder::Output;
use crate::output::format::{json_bytes, rows_csv};
use crate::output::progress::progress;
use crate::report::atspm::summary::stats_csv;
use crate::report::sweep::{
    atspm_days_csv, atspm_of, demand_chart, print_table, report_page, statistics, summary_csv, DayStats,
};
use crate::shard::set::ShardSet;
use crate::shard::write::{commit, RunInfo, ShardInfo};
use crate::shard::{Shard, Units};
use crate::study::sweep::{merged_days, parse_scales, run_sweep, DayPart, SweepRun, SweepSpec};

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for sweep_days.csv, sweep_summary.csv, sweep.json, report.html and delay_vs_demand.svg (and, with --atspm, sweep_atspm.csv and sweep_atspm_days.csv) [default: results/sweep]; with --shard, the folder of the shards' folders [default: results/sweep-shards]")))]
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
    /// Also log every day of every method as a controller's event log and measure it as the
    /// atspm package does (arrivals on green, split failures, terminations, actuations in
    /// yellow and red, pedestrian delay): sweep_atspm.csv, sweep_atspm_days.csv and a section
    /// of report.html. About 30 ms per day and method on one core
    #[arg(long)]
    pub atspm: bool,
    #[command(flatten)]
    pub shard: ShardArgs,
    #[command(flatten)]
    pub lineup: LineupArgs,
}

/// What a sweep is made of, from its options.
struct Setup {
    scn: Scenario,
    lineup: Lineup,
    controllers: Vec<Controller>,
    scales: Vec<f64>,
    faults: Vec<Faults>,
    seed: u64,
    days: usize,
    atspm: bool,
    /// Every setting the results depend on (`SweepSpec::fingerprint`).
    fingerprint: String,
}

impl Setup {
    fn new(a: &SweepArgs) -> Result<Setup> {
        let scn = a.common.scenario()?;
        if a.days == 0 {
            return Err(Error::Usage("--days must be at least 1".into()));
        }
        let lineup = a.lineup.lineup();
        let controllers = lineup.controllers(&scn)?;
        let faults = match &a.faults {
            Some(list) => list.split(';').map(Faults::parse).collect::<Result<_>>()?,
            None => vec![scn.faults],
        };
        let scales = parse_scales(&a.demand_scale)?;
        for &scale in &scales {
            scn.scaled(scale)?;
        }
        let mut setup = Setup {
            scn,
            lineup,
            controllers,
            scales,
            faults,
            seed: a.common.seed,
            days: a.days,
            atspm: a.atspm,
            fingerprint: String::new(),
        };
        setup.fingerprint = setup.spec().fingerprint(&setup.lineup, &setup.controllers);
        Ok(setup)
    }

    fn spec(&self) -> SweepSpec<'_> {
        SweepSpec {
            scn: &self.scn,
            seed: self.seed,
            days: self.days,
            scales: self.scales.clone(),
            faults: self.faults.clone(),
            atspm: self.atspm,
        }
    }
}

pub fn run(a: &SweepArgs) -> Result<()> {
    let setup = Setup::new(a)?;
    let spec = setup.spec();
    let shard = a.shard.shard()?;
    let units = match shard {
        Some(s) => s.units(spec.units(), "days x levels")?,
        None => Units::all(spec.units()),
    };
    let out = match shard {
        Some(s) => a.common.shard_output(&s, "results/sweep-shards")?,
        None => a.common.output("results/sweep")?,
    };
    out.check_folder()?;
    let groups = spec.groups(units);
    let widest = groups.iter().map(|g| g.days.len()).max().unwrap_or(0);
    let max_scale = spec.scales.iter().copied().fold(0.0, f64::max);
    let cost = days_cost(&setup.scn, &setup.controllers, widest, groups.len(), max_scale);
    a.common.afford(&cost, "sweep", "--days, --internal-reps, the --demand-scale levels or --faults")?;
    let fingerprint = &setup.fingerprint;
    // A shard's checkpoint is its own: another shard's is not resumed.
    let checkpoint = Checkpoint {
        path: out.checkpoint(),
        fingerprint: shard.map_or(fingerprint.clone(), |s| format!("{fingerprint}, shard {}", s.label())),
        resume: a.resume,
    };
    let backend = a.common.open_backend()?;
    let bar = progress(groups.len() * setup.scn.periods, "sweep", "periods");
    let t = std::time::Instant::now();
    let sweep = SweepRun { spec: &spec, units, controllers: &setup.controllers, checkpoint };
    let days = run_sweep(&sweep, backend.as_ref(), || bar.inc(1))?;
    bar.finish_and_clear();
    let took = format!("on {} in {:.1} s", backend.name(), t.elapsed().as_secs_f64());
    match shard {
        None => render(&setup, &days, &took, out)?,
        Some(s) => {
            crate::say!("{fingerprint}");
            crate::say!("shard {}: {} of {} days x levels {took}", s.label(), units.len(), spec.units());
            commit_shard(s, units, &setup, days, backend.name(), out)?;
        }
    }
    Checkpoint::discard(&sweep.checkpoint.path);
    Ok(())
}

/// A shard's folder: its days without their compute times, which go to run.json.
fn commit_shard(
    shard: Shard,
    units: Units,
    setup: &Setup,
    days: Vec<DayStats>,
    backend: String,
    out: Output,
) -> Result<()> {
    let (parts, compute_s): (Vec<DayPart>, Vec<f64>) = days.into_iter().map(DayPart::split).unzip();
    let info = ShardInfo::new(recorded_args(), setup.fingerprint.clone(), setup.seed, shard, units);
    commit(out, "sweep", info, &parts, &RunInfo { backend, compute_s })
}

/// The shards of one sweep as its outputs, exactly as one process writes them.
pub fn merge(a: &SweepArgs, set: &ShardSet) -> Result<()> {
    let setup = Setup::new(a)?;
    set.check_fingerprint(&setup.fingerprint)?;
    let out = a.common.output("results/sweep")?;
    out.check_folder()?;
    let days = merged_days(&setup.spec(), &setup.controllers, set)?;
    let took = format!("merged from {} shards of {}", set.parts.len(), set.backends());
    render(&setup, &days, &took, out)
}

/// The outputs of a sweep from its days: the table on stdout and the folder.
fn render(setup: &Setup, days: &[DayStats], took: &str, out: Output) -> Result<()> {
    let spec = setup.spec();
    let (scn, levels) = (&setup.scn, spec.levels().count());
    let methods: Vec<Option<Method>> = setup.controllers.iter().map(|c| c.method).collect();
    let stats = statistics(scn, days, &spec.level_labels(), &methods);
    let fingerprint = &setup.fingerprint;
    crate::say!("{fingerprint}");
    crate::say!(
        "{} days x {} methods x {levels} levels (demand x faults) {took} (95% CIs: Student t; differences: paired t)",
        setup.days,
        methods.len(),
    );
    print_table(&stats);
    let json = serde_json::json!({ "sweep": fingerprint, "statistics": stats, "days": days });
    let chart = demand_chart(&stats, &methods)?;
    // No backend: the results are the same on every one, and a cluster's tasks may differ.
    let meta = format!(
        "{}: {} days x {} methods x {levels} levels (demand x faults), seed {}",
        scn.origin,
        setup.days,
        methods.len(),
        setup.seed,
    );
    let page = report_page(&format!("sifrc sweep: {}", scn.name), &meta, &stats, &chart);
    let mut files = vec![
        ("sweep_days.csv", rows_csv(days)?),
        ("sweep_summary.csv", summary_csv(&stats)?),
        ("sweep.json", json_bytes(&json)?),
        ("report.html", page.into_bytes()),
        ("delay_vs_demand.svg", chart.into_bytes()),
    ];
    if setup.atspm {
        files.push(("sweep_atspm.csv", stats_csv(&atspm_of(&stats))?));
        files.push(("sweep_atspm_days.csv", atspm_days_csv(days)?));
    }
    out.commit_folder("sweep", &files)
}
