//! The command line: a few subcommands, each a thin layer over the library.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

use crate::arrivals::generate_day;
use crate::bench;
use crate::compare;
use crate::controllers::{Controller, Method, Prediction, Settings};
use crate::day::{run_day, run_lockstep, trace_start, Day};
use crate::engine::{open_backend, Backend, BackendChoice, CpuBackend};
use crate::error::{Error, Result};
use crate::fuzzy::{RuleBase, STATES};
use crate::gpu::{Adapters, GpuBackend};
use crate::layout::APPROACHES;
use crate::report::{self, approach_queue};
use crate::rulebase::{self, BuildSpec, Builder};
use crate::scenario::Scenario;
use crate::signal::SignalPlan;
use crate::sweep::{self, SweepSpec};
use std::sync::Arc;

/// The shipped rule base of the built-in scenario (see docs/rulebase.md for how it is made).
pub const DEFAULT_RULES_NAME: &str = "configs/rulebase-abshar.csv (built in)";
pub const DEFAULT_RULES_CSV: &str = include_str!("../configs/rulebase-abshar.csv");

#[derive(Parser, Debug)]
#[command(
    name = "sifrc",
    version,
    about = "Optimal control of a signalized intersection (SIFRC, hierarchical fuzzy-real control)",
    long_about = "Simulates a four-approach, two-phase signalized intersection second by second \
                  (integer vertical-queue plant), on the CPU or on a GPU with bit-identical results.\n\n\
                  With no subcommand, runs `compare` (all six timing methods of the paper) on the \
                  built-in default scenario (an imitation of the paper's Abshar intersection, \
                  06:00-22:00)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the paper's six timing methods on the same day of arrivals and compare them.
    Compare(CompareArgs),
    /// Build the 625-state fuzzy rule base by batched simulation, or explain one state.
    Rulebase(RulebaseArgs),
    /// Monte-Carlo sweep: many simulated days per method (and per demand level), with 95% CIs.
    Sweep(SweepArgs),
    /// Simulate one day under one fixed plan; print a per-period table and a day summary.
    Simulate(SimulateArgs),
    /// Measure plant throughput (isec/s) on decision-shaped batches; for a GPU, end to end
    /// (uploads and readbacks included) and the kernel alone (data already on the device).
    Bench(BenchArgs),
}

#[derive(Args, Debug, Clone)]
pub struct BackendArg {
    /// Where the plant runs: auto picks a real GPU when there is one, else the CPU; cpu and
    /// gpu give bit-identical results
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
}

impl BackendArg {
    /// Open the backend, saying on stderr why `auto` fell back to the CPU.
    fn open(&self) -> Result<Box<dyn Backend>> {
        let (backend, note) = open_backend(self.backend)?;
        if let Some(note) = note {
            eprintln!("sifrc: {note}");
        }
        Ok(backend)
    }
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
    #[command(flatten)]
    pub backend: BackendArg,
    /// Folder for periods.csv and summary.json
    #[arg(long, short = 'o', default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Args, Debug, Clone)]
pub struct ControlArgs {
    /// Methods to run, comma-separated
    #[arg(
        long,
        short = 'm',
        value_enum,
        value_delimiter = ',',
        default_value = "fixed,pretimed,segmented,fuzzy,realtime,fuzzy-real"
    )]
    pub methods: Vec<Method>,
    /// Rule base of `fuzzy` and `fuzzy-real` (CSV: road1..road4 levels 1-5, green_a).
    /// Default: configs/rulebase-abshar.csv (built in) for the built-in scenario; for another
    /// scenario, build one with `sifrc rulebase --config FILE`
    #[arg(long, value_name = "FILE")]
    pub rules: Option<PathBuf>,
    /// Prediction of the coming period's arrivals
    #[arg(long, value_enum, default_value = "persistence")]
    pub prediction: Prediction,
    /// Replications of the controllers' internal model per candidate split
    /// (realtime, fuzzy-real); see docs/model.md for the choice of default
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub internal_reps: usize,
    /// Half-width of the fuzzy-real search window, seconds
    #[arg(long, default_value_t = 5, value_name = "S")]
    pub window: u32,
    /// pretimed/segmented: Webster's optimal cycle C0 = (1.5L+5)/(1-Y) instead of the scenario's
    #[arg(long)]
    pub webster_cycle: bool,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub control: ControlArgs,
    #[command(flatten)]
    pub backend: BackendArg,
    /// Folder for compare.csv, compare.json and the SVG plots
    #[arg(long, short = 'o', default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
}

impl Default for CompareArgs {
    fn default() -> Self {
        let cli = Cli::parse_from(["sifrc", "compare"]);
        match cli.command {
            Some(Command::Compare(a)) => a,
            _ => unreachable!("`sifrc compare` parses as Compare"),
        }
    }
}

#[derive(Args, Debug)]
pub struct RulebaseArgs {
    /// Scenario TOML file (geometry, timing, turning shares) [default: built in]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Replications of arrivals per state (the paper used 100)
    #[arg(long, default_value_t = 100)]
    pub reps: usize,
    /// Seed of the replications' arrivals
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Output CSV [default: results/rulebase.csv, or results/explain.csv with --explain]
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Continue an interrupted build from its checkpoint (OUT.partial) instead of starting over
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub backend: BackendArg,
    /// States per batch (and per checkpoint)
    #[arg(long, default_value_t = 25, value_name = "N")]
    pub chunk: usize,
    /// Explain one state instead of building: four levels 1-5 (e.g. 3,1,3,1) or four raw
    /// densities (e.g. 1.4,0.7,1.2,0.5); prints every split's mean delay with its 95% CI
    #[arg(long, value_name = "L1,L2,L3,L4")]
    pub explain: Option<String>,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scenario TOML file [default: the built-in configs/abshar.toml]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Independent simulated days per method (day 0 has the seed itself, as `compare`)
    #[arg(long, default_value_t = 100)]
    pub days: usize,
    /// Seed from which the days' seeds are derived
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Demand levels A:B:STEP, multiplying every expected count (e.g. 0.8:1.3:0.1) [default: 1]
    #[arg(long, value_name = "A:B:STEP", default_value = "1")]
    pub demand_scale: String,
    /// Continue an interrupted sweep from its checkpoint (OUT/sweep.partial.jsonl, written after
    /// every period)
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub control: ControlArgs,
    #[command(flatten)]
    pub backend: BackendArg,
    /// Folder for sweep_days.csv, sweep_summary.csv, sweep.json and delay_vs_demand.svg
    #[arg(long, short = 'o', default_value = "results/sweep", value_name = "DIR")]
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
    /// auto: the CPU, and also a real GPU when there is one (with the ratio); cpu or gpu: that
    /// one only (gpu accepts software Vulkan)
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: BackendChoice,
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command.unwrap_or_else(|| Command::Compare(CompareArgs::default())) {
        Command::Compare(a) => compare_cmd(&a),
        Command::Rulebase(a) => rulebase_cmd(&a),
        Command::Sweep(a) => sweep_cmd(&a),
        Command::Simulate(a) => simulate(&a),
        Command::Bench(a) => bench_cmd(&a),
    }
}

fn parse_plan(scn: &Scenario, plan: &str) -> Result<SignalPlan> {
    if plan == "fixed" {
        return Ok(scn.balanced_plan());
    }
    let green: u32 = plan.parse().map_err(|_| {
        Error::Usage(format!("--plan: '{plan}' is neither `fixed` nor a whole number of seconds"))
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
        Day { seed: a.scenario.seed, arrivals: &arrivals },
        &controller,
        a.backend.open()?.as_ref(),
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
        let q: Vec<String> = (0..APPROACHES).map(|i| approach_queue(&r.end, i).to_string()).collect();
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
    write_outputs(&a.out, &[("periods.csv", csv), ("summary.json", report::json_bytes(&json)?)])?;
    println!("wrote {}/periods.csv and {}/summary.json", a.out.display(), a.out.display());
    Ok(())
}

/// The rule base for `scn`: the given file, or the shipped one for the built-in scenario.
fn load_rules(scn: &Scenario, path: Option<&Path>) -> Result<Arc<RuleBase>> {
    let feasible = scn.feasible_greens(scn.cycle);
    match path {
        Some(p) => RuleBase::load(p, feasible).map(Arc::new),
        None if scn.origin == crate::scenario::DEFAULT_NAME => {
            RuleBase::parse(DEFAULT_RULES_CSV, DEFAULT_RULES_NAME, feasible).map(Arc::new)
        }
        None => Err(Error::Usage(format!(
            "fuzzy methods need a rule base for {}: build one with `sifrc rulebase --config {} --out RULES.csv` and pass --rules RULES.csv",
            scn.origin, scn.origin
        ))),
    }
}

/// One controller per method, sharing the settings and (if any method needs it) the rules.
pub fn build_controllers(scn: &Scenario, a: &ControlArgs) -> Result<Vec<Controller>> {
    let mut methods: Vec<Method> = Vec::new();
    for &m in &a.methods {
        if !methods.contains(&m) {
            methods.push(m);
        }
    }
    if a.internal_reps == 0 {
        return Err(Error::Usage("--internal-reps must be at least 1".into()));
    }
    let settings = Settings {
        prediction: a.prediction,
        internal_reps: a.internal_reps,
        window_s: a.window,
        webster_cycle: a.webster_cycle,
    };
    let rules = if methods.iter().any(|m| m.needs_rules()) {
        Some(load_rules(scn, a.rules.as_deref())?)
    } else {
        None
    };
    methods.iter().map(|&m| Controller::new(m, scn, &settings, rules.clone())).collect()
}

fn period_bar(periods: usize, prefix: &str) -> ProgressBar {
    ProgressBar::new(periods as u64).with_prefix(prefix.to_string()).with_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} periods {elapsed}<{eta}")
            .expect("valid template"),
    )
}

fn compare_cmd(a: &CompareArgs) -> Result<()> {
    let scn = Scenario::load_or_default(a.scenario.config.as_deref())?;
    let controllers = build_controllers(&scn, &a.control)?;
    let arrivals = generate_day(&scn, a.scenario.seed);
    let backend = a.backend.open()?;
    let backend = backend.as_ref();
    let bar = period_bar(scn.periods, "compare");
    let day = Day { seed: a.scenario.seed, arrivals: &arrivals };
    let runs = run_lockstep(&scn, &[day], &controllers, backend, &[], |_, _| {
        bar.inc(1);
        Ok(())
    })?
    .remove(0);
    bar.finish_and_clear();

    let summaries = compare::summarize_methods(&scn, &runs);
    let improvements = compare::improvements(&summaries);
    println!(
        "{}: {} periods from {}, seed {}, prediction {:?}, {} internal reps, backend {}",
        scn.name,
        scn.periods,
        scn.period_label(0),
        a.scenario.seed,
        a.control.prediction,
        a.control.internal_reps,
        backend.name()
    );
    compare::print_table(&summaries, &improvements);

    // Everything is computed before anything is written.
    let trace =
        trace_start(&scn, &arrivals, scn.balanced_plan(), 300.min(scn.day_seconds() as u32), backend)?;
    let mut files = vec![("compare.csv", compare::comparison_csv(&summaries, &improvements)?)];
    for (name, svg) in compare::day_charts(&scn, &runs)?.into_iter().chain(compare::start_charts(&trace)?) {
        files.push((name, svg.into_bytes()));
    }
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "seed": a.scenario.seed,
        "prediction": a.control.prediction, "internal_reps": a.control.internal_reps,
        "window_s": a.control.window, "webster_cycle": a.control.webster_cycle,
        "methods": summaries, "fuzzy_real_improvement": improvements,
        "periods": compare::periods_json(&runs),
    });
    files.push(("compare.json", report::json_bytes(&json)?));
    write_outputs(&a.out, &files)?;
    let names: Vec<&str> = files.iter().map(|f| f.0).collect();
    println!("wrote {} under {}", names.join(", "), a.out.display());
    Ok(())
}

/// The command line that rebuilds a rule base with these settings (for the file header).
fn rulebase_command(a: &RulebaseArgs, out: &Path) -> String {
    let config = a.config.as_ref().map_or(String::new(), |c| format!(" --config {}", c.display()));
    format!("sifrc rulebase{config} --reps {} --seed {} --out {}", a.reps, a.seed, out.display())
}

fn rulebase_cmd(a: &RulebaseArgs) -> Result<()> {
    let scn = Scenario::load_or_default(a.config.as_deref())?;
    if a.reps == 0 {
        return Err(Error::Usage("--reps must be at least 1".into()));
    }
    let spec = BuildSpec { reps: a.reps, seed: a.seed };
    let builder = Builder::new(&scn, spec.clone());
    let backend = a.backend.open()?;
    let backend = backend.as_ref();
    if let Some(state) = &a.explain {
        let out = a.out.as_deref().unwrap_or(Path::new("results/explain.csv"));
        return explain(&builder, state, out, backend);
    }
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("results/rulebase.csv"));
    let header = rulebase::header(&scn, &spec, &rulebase_command(a, &out));
    let checkpoint = PathBuf::from(format!("{}.partial", out.display()));
    let bar = ProgressBar::new(STATES as u64).with_style(
        ProgressStyle::with_template("rulebase [{bar:30}] {pos}/{len} states {elapsed}<{eta}")
            .expect("valid template"),
    );
    let t = std::time::Instant::now();
    let rules =
        rulebase::build(&builder, &header, &checkpoint, a.resume, a.chunk, backend, |n| bar.inc(n as u64))?;
    bar.finish_and_clear();
    report::write_atomic(&out, &rules.to_csv(&header)?)?;
    let _ = std::fs::remove_file(&checkpoint);
    let within: f64 = rules.rows.iter().filter_map(|r| r.within_2s).sum::<f64>() / STATES as f64;
    println!(
        "built {STATES} rules x {} reps x {} splits on {} in {:.1} s; mean share of replications within 2 s of the mode: {:.1}%",
        a.reps,
        scn.feasible_greens(scn.cycle).count(),
        backend.name(),
        t.elapsed().as_secs_f64(),
        100.0 * within
    );
    println!("wrote {}", out.display());
    Ok(())
}

fn explain(builder: &Builder, state: &str, out: &Path, backend: &dyn Backend) -> Result<()> {
    let (key, densities) = rulebase::parse_state(state)?;
    let eval = builder.evaluate(&[(key, densities)], backend)?.remove(0);
    let curve = eval.delay_curve();
    let optima = eval.optima(builder.balanced());
    let mean_optimum = optima.iter().map(|&g| g as f64).sum::<f64>() / optima.len() as f64;
    let best = curve
        .iter()
        .min_by(|a, b| a.mean_delay_veh_h.total_cmp(&b.mean_delay_veh_h))
        .expect("feasible greens");
    println!(
        "densities {densities:?}, arrivals per period {:?}",
        builder.flows(densities).map(|f| f.round())
    );
    println!("{:>8} {:>16} {:>12}", "green_a", "mean delay veh·h", "95% CI ±");
    for p in &curve {
        let mark = if p.green_a == best.green_a { "  <- least mean delay" } else { "" };
        println!("{:>8} {:>16.2} {:>12.2}{mark}", p.green_a, p.mean_delay_veh_h, p.ci95_veh_h);
    }
    println!(
        "rule output (mean of the {} per-replication optima): {:.2} s; least mean delay at {} s",
        optima.len(),
        mean_optimum,
        best.green_a
    );
    report::write_atomic(out, &report::rows_csv(&curve)?)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn sweep_cmd(a: &SweepArgs) -> Result<()> {
    let scn = Scenario::load_or_default(a.config.as_deref())?;
    if a.days == 0 {
        return Err(Error::Usage("--days must be at least 1".into()));
    }
    let controllers = build_controllers(&scn, &a.control)?;
    let names: Vec<String> = controllers.iter().map(|c| c.label.clone()).collect();
    let spec =
        SweepSpec { scn: &scn, seed: a.seed, days: a.days, scales: sweep::parse_scales(&a.demand_scale)? };
    let c = &a.control;
    let settings = format!(
        "prediction {:?}, internal reps {}, window {}, webster cycle {}, rules {}",
        c.prediction,
        c.internal_reps,
        c.window,
        c.webster_cycle,
        c.rules.as_ref().map_or(DEFAULT_RULES_NAME.to_string(), |r| r.display().to_string())
    );
    let fingerprint = spec.fingerprint(&controllers, &settings);
    let backend = a.backend.open()?;
    let checkpoint = a.out.join("sweep.partial.jsonl");
    let total = (spec.scales.len() * scn.periods) as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("sweep [{bar:30}] {pos}/{len} periods {elapsed}<{eta}")
            .expect("valid template"),
    );
    let t = std::time::Instant::now();
    let days =
        sweep::run(&spec, &controllers, &fingerprint, &checkpoint, a.resume, backend.as_ref(), || {
            bar.inc(1)
        })?;
    bar.finish_and_clear();
    let stats = sweep::statistics(&days, &spec.scales, &names);
    println!("{fingerprint}");
    println!(
        "{} days x {} methods x {} demand levels on {} in {:.1} s (95% CIs: Student t; differences: paired t)",
        a.days,
        names.len(),
        spec.scales.len(),
        backend.name(),
        t.elapsed().as_secs_f64()
    );
    sweep::print_table(&stats);
    let json = serde_json::json!({ "sweep": fingerprint, "statistics": stats, "days": days });
    let json_bytes = report::json_bytes(&json)?;
    write_outputs(
        &a.out,
        &[
            ("sweep_days.csv", sweep::days_csv(&days)?),
            ("sweep_summary.csv", sweep::summary_csv(&stats)?),
            ("sweep.json", json_bytes),
            ("delay_vs_demand.svg", sweep::demand_chart(&stats, &names)?.into_bytes()),
        ],
    )?;
    let _ = std::fs::remove_file(&checkpoint);
    println!(
        "wrote sweep_days.csv, sweep_summary.csv, sweep.json, delay_vs_demand.svg under {}",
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
        return Err(Error::Usage("bench: --tables, --runs and --horizon must be at least 1".into()));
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
    let (cpu, gpu) = match a.backend {
        BackendChoice::Auto => match GpuBackend::new(Adapters::Hardware) {
            Ok(gpu) => (true, Some(gpu)),
            Err(e) => {
                eprintln!("sifrc: GPU not measured: {e}");
                (true, None)
            }
        },
        BackendChoice::Cpu => (true, None),
        BackendChoice::Gpu => (false, Some(GpuBackend::new(Adapters::Any).map_err(Error::Backend)?)),
    };
    let progress = |name: String| {
        ProgressBar::new(a.runs as u64).with_prefix(name).with_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs").expect("valid template"),
        )
    };
    let mut end_to_end = Vec::new();
    let backends: [Option<&dyn Backend>; 2] = [cpu.then_some(&CpuBackend), gpu.as_ref().map(|g| g as _)];
    for backend in backends.into_iter().flatten() {
        let bar = progress(backend.name());
        let m = bench::measure(backend, &batch, a.runs, || bar.inc(1))?;
        bar.finish_and_clear();
        print_measurement(&m);
        end_to_end.push(m);
    }
    if let Some(gpu) = &gpu {
        let bar = progress(format!("{}, kernel only", gpu.name()));
        let m = bench::measure_kernel(gpu, &batch, a.runs, || bar.inc(1))?;
        bar.finish_and_clear();
        print_measurement(&m);
    }
    if let [cpu, gpu] = &end_to_end[..] {
        println!("gpu / cpu: {:.1}x", gpu.isec_per_s() / cpu.isec_per_s());
    }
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
