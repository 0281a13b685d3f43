//! The command line: a few subcommands, each a thin layer over the library.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

use crate::arrivals::generate_day;
use crate::bench;
use crate::controllers::Controller;
use crate::day::{run_day, Day};
use crate::engine::{Backend, CpuBackend};
use crate::error::{Error, Result};
use crate::layout::APPROACHES;
use crate::report::{self, approach_queue};
use crate::scenario::Scenario;
use crate::signal::SignalPlan;

#[derive(Parser, Debug)]
#[command(
    name = "sifrc",
    version,
    about = "Optimal control of a signalized intersection (SIFRC, hierarchical fuzzy-real control)",
    long_about = "Simulates a four-approach, two-phase signalized intersection second by second \
                  (integer vertical-queue plant), on the CPU or on a GPU with bit-identical results.\n\n\
                  With no subcommand, runs `simulate` on the built-in default scenario \
                  (an imitation of the paper's Abshar intersection, 06:00-22:00)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate one day under one fixed plan; print a per-period table and a day summary.
    Simulate(SimulateArgs),
    /// Measure plant throughput (isec/s) on decision-shaped batches.
    Bench(BenchArgs),
}

#[derive(Args, Debug, Clone)]
pub struct ScenarioArgs {
    /// Scenario TOML file [default: the built-in configs/abshar.toml]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed of the day's arrivals; the same seed gives the same arrivals
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// `fixed` (equal greens) or the green of phase A in seconds
    #[arg(long, default_value = "fixed", value_name = "fixed|SECONDS")]
    pub plan: String,
    /// Folder for periods.csv and summary.json
    #[arg(long, short = 'o', default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scenario whose busiest period feeds the arrival tables [default: built in]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Arrival tables; each is walked by every feasible split (103 with the defaults)
    #[arg(long, default_value_t = 100)]
    pub tables: usize,
    /// Simulated seconds per job
    #[arg(long, default_value_t = 900)]
    pub horizon: u32,
    /// Timed runs; the median is reported
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
}

impl Default for SimulateArgs {
    fn default() -> Self {
        SimulateArgs {
            scenario: ScenarioArgs {
                config: None,
                seed: 1,
            },
            plan: "fixed".into(),
            out: PathBuf::from("results"),
        }
    }
}

pub fn run(cli: Cli) -> Result<()> {
    match cli
        .command
        .unwrap_or(Command::Simulate(SimulateArgs::default()))
    {
        Command::Simulate(a) => simulate(&a),
        Command::Bench(a) => bench_cmd(&a),
    }
}

fn parse_plan(scn: &Scenario, plan: &str) -> Result<SignalPlan> {
    if plan == "fixed" {
        return Ok(scn.balanced_plan());
    }
    let green: u32 = plan.parse().map_err(|_| {
        Error::Usage(format!(
            "--plan: '{plan}' is neither `fixed` nor a whole number of seconds"
        ))
    })?;
    scn.check_green(green)
}

fn simulate(a: &SimulateArgs) -> Result<()> {
    let scn = Scenario::load_or_default(a.scenario.config.as_deref())?;
    let plan = parse_plan(&scn, &a.plan)?;
    let arrivals = generate_day(&scn, a.scenario.seed);
    let controller = Controller::constant(&a.plan, plan, scn.periods);
    let day = run_day(
        &scn,
        Day {
            seed: a.scenario.seed,
            arrivals: &arrivals,
        },
        &controller,
        &CpuBackend,
    )?
    .periods;
    let summary = report::summarize(&scn, &day);

    println!(
        "{}: {} periods from {}, seed {}, plan C={} s, green A={} s, green B={} s",
        scn.name,
        scn.periods,
        scn.period_label(0),
        a.scenario.seed,
        plan.cycle,
        plan.green_a,
        plan.green_b(scn.yellow)
    );
    println!(
        "{:>5} {:>5} {:>7} {:>7} {:>10} {:>7} {:>18}",
        "clock", "gA", "arrived", "left", "delay veh·h", "max SQS", "end queue 1/2/3/4"
    );
    for (k, p) in day.iter().enumerate() {
        let r = &p.result;
        let q: Vec<String> = (0..APPROACHES)
            .map(|i| approach_queue(&r.end, i).to_string())
            .collect();
        println!(
            "{:>5} {:>5} {:>7} {:>7} {:>10.2} {:>7} {:>18}",
            scn.period_label(k),
            p.plan.green_a,
            r.arrived.iter().sum::<u32>(),
            r.departed.iter().sum::<u32>(),
            r.total_delay() as f64 / 3600.0,
            r.max_sqs,
            q.join("/")
        );
    }
    println!(
        "day: delay {:.1} veh·h, {:.1} s/veh, max SQS {}, mean SQS {:.1}, arrived {}, departed {}, left queued {}",
        summary.total_delay_veh_h,
        summary.avg_delay_s_per_veh,
        summary.max_sqs,
        summary.mean_sqs,
        summary.arrived,
        summary.departed,
        summary.residual_queue
    );
    // Everything is computed before anything is written.
    let csv = report::periods_csv(&scn, &day)?;
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "seed": a.scenario.seed, "plan": plan,
        "summary": summary,
    });
    write_outputs(&a.out, &[("periods.csv", csv)])?;
    report::write_json(&a.out.join("summary.json"), &json)?;
    println!(
        "wrote {}/periods.csv and {}/summary.json",
        a.out.display(),
        a.out.display()
    );
    Ok(())
}

fn write_outputs(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    for (name, bytes) in files {
        report::write_atomic(&dir.join(name), bytes)?;
    }
    Ok(())
}

fn bench_cmd(a: &BenchArgs) -> Result<()> {
    if a.tables == 0 || a.runs == 0 || a.horizon == 0 {
        return Err(Error::Usage(
            "bench: --tables, --runs and --horizon must be at least 1".into(),
        ));
    }
    let scn = Scenario::load_or_default(a.config.as_deref())?;
    let batch = bench::decision_batch(&scn, a.tables, a.horizon, 1);
    println!(
        "batch: {} jobs ({} tables x {} splits) x {} s = {:.3e} isec",
        batch.jobs.len(),
        a.tables,
        scn.feasible_greens(scn.cycle).count(),
        a.horizon,
        batch.isec() as f64
    );
    let bar = ProgressBar::new(a.runs as u64).with_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs")
            .expect("valid template"),
    );
    let backend = CpuBackend;
    bar.set_prefix(backend.name());
    let m = bench::measure(&backend, &batch, a.runs, || bar.inc(1))?;
    bar.finish_and_clear();
    print_measurement(&m);
    Ok(())
}

fn print_measurement(m: &bench::Measurement) {
    let isec = m.isec_per_s();
    let runs: Vec<String> = m.seconds.iter().map(|s| format!("{:.3}", s)).collect();
    println!(
        "{}: median {:.3} s over {} runs [{}]: {:.3e} isec/s, {:.3e} lane-steps/s",
        m.backend,
        m.median_seconds(),
        m.seconds.len(),
        runs.join(", "),
        isec,
        isec * crate::layout::LANES as f64
    );
}
