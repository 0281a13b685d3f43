//! `sifrc bench`: the plant's throughput on decision-shaped batches, a GPU against the CPU and
//! the CPU's lockstep plant against its scalar plant in the same run; or the event-log
//! importer's speed and memory.

use crate::bench::import::measure_all;
use crate::bench::plant::{decision_batch, measure, search_grid, Measurement, MIN_RUN_S};
use crate::commands::options::CommonArgs;
use crate::control::settings::Objective;
use crate::engine::batch::{Backend, Batch, Timing};
use crate::engine::budget::{Cost, ENTRY_BYTES, JOB_BYTES};
use crate::engine::cpu::{CpuBackend, Kernel};
use crate::engine::layout::MEASURE_ALL;
use crate::error::{Error, Result};
use crate::model::scenario::limits::{MAX_ARRIVALS_PER_S, MAX_DAY_S};
use crate::model::scenario::Scenario;
use crate::output::format::json_bytes;
use crate::output::progress::progress;

/// A GPU backend is measured end to end and kernel only, and against the CPU in the same run; the
/// CPU backend with its lockstep plant and with the scalar plant, in the same run.
#[derive(clap::Args, Debug)]
#[command(mut_arg("config", |a| a.help("Scenario whose busiest period feeds the arrival tables [default: built in]")))]
#[command(mut_arg("seed", |a| a.help("Seed of the first arrival table (table n has seed + n)")))]
#[command(mut_arg("out", |a| a.help("Folder for bench.json [default: results/bench]")))]
pub struct BenchArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Arrival tables; each is walked by the candidates of one realtime decision (every
    /// feasible split, 103 with the defaults; on a multi-phase scenario its grid within the
    /// default --candidates budget of 20,000)
    #[arg(long, default_value_t = 100)]
    pub tables: usize,
    /// Candidates per table: the decision's first N [default: all of them]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub candidates: Option<u32>,
    /// Simulated seconds per job
    #[arg(long, default_value_t = 900)]
    pub horizon: u32,
    /// Timed runs; the median is reported, with the slowest and the fastest
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Shortest timed run, seconds: the batch runs back to back as often as that takes here
    #[arg(long, default_value_t = MIN_RUN_S, value_name = "S")]
    pub min_run_s: f64,
    /// Walk the candidates taking every measure (queue maxima, critical seconds, stops, ...),
    /// as a day's plant job does, not only the delay that a decision's search reads
    #[arg(long)]
    pub all_measures: bool,
    /// Instead of the plant: time `import atspm` on a generated month-long event log of this
    /// many events (CSV and Parquet, written to a temporary folder), and its peak memory
    /// against a log a sixteenth as long
    #[arg(long, value_name = "EVENTS", value_parser = clap::value_parser!(u64).range(16..=1_000_000_000))]
    pub import_events: Option<u64>,
}

pub fn run(a: &BenchArgs) -> Result<()> {
    if let Some(events) = a.import_events {
        return bench_import(a, events);
    }
    if a.tables == 0 || !(1..=1000).contains(&a.runs) || !(1..=MAX_DAY_S).contains(&a.horizon) {
        return Err(Error::Usage(format!(
            "bench: --tables must be at least 1, --runs within 1..=1000, --horizon within 1..={MAX_DAY_S} s"
        )));
    }
    if !(0.0..=600.0).contains(&a.min_run_s) {
        return Err(Error::Usage("bench: --min-run-s must be within 0..=600 s".into()));
    }
    let scn = a.common.scenario()?;
    let out = a.common.output("results/bench")?;
    out.check_folder()?;
    let grid = scn.count_splits(scn.cycle, search_grid(&scn)) as usize;
    let splits = grid.min(a.candidates.unwrap_or(u32::MAX) as usize);
    a.common.afford(&cost(a, &scn, splits), "bench", "--tables or --horizon")?;
    let backend = a.common.open_backend()?;
    let measures = if a.all_measures { MEASURE_ALL } else { Objective::Delay.measures() };
    let batch = decision_batch(&scn, a.tables, splits, a.horizon, a.common.seed, measures);
    crate::say!(
        "batch: {} jobs ({} tables x {} splits) x {} s = {:.3e} isec, {}; each timed run at least {} s",
        batch.jobs.len(),
        a.tables,
        splits,
        a.horizon,
        batch.isec() as f64,
        if a.all_measures { "every measure" } else { "measuring the delay (a decision's cost)" },
        a.min_run_s
    );
    let (measured, lockstep_gain) = measure_backends(a, backend.as_ref(), &batch)?;
    let json = serde_json::json!({
        "config": scn.origin, "seed": a.common.seed, "tables": a.tables, "horizon_s": a.horizon,
        "jobs": batch.jobs.len(), "isec": batch.isec(), "min_run_s": a.min_run_s, "all_measures": a.all_measures, "measurements": measured,
        "lockstep_over_scalar": lockstep_gain,
    });
    out.commit_folder("bench", &[("bench.json", json_bytes(&json)?)])
}

/// What the bench needs: the batch and its results, twice over for safety.
fn cost(a: &BenchArgs, scn: &Scenario, splits: usize) -> Cost {
    let (tables, horizon) = (a.tables as f64, a.horizon as f64);
    let peak_per_s = MAX_ARRIVALS_PER_S.min(scn.expected_vehicles() / scn.day_seconds() as f64 * 3.0);
    let jobs = tables * splits as f64;
    Cost {
        bytes: jobs * JOB_BYTES * 2.0 + tables * (112.0 + 1.2 * peak_per_s * horizon * ENTRY_BYTES),
        jobs: jobs * (a.runs + 1) as f64,
        isec: jobs * horizon * (a.runs + 1) as f64,
    }
}

/// Times a batch, ticking once a run: `None` for a backend that cannot be timed this way.
type Timer<'a> = dyn FnMut(&mut dyn FnMut()) -> Option<Result<Timing>> + 'a;

/// `backend` end to end; a device backend also kernel only and against the CPU in the same
/// run, the CPU backend against its scalar plant (the lockstep kernel's gain).
fn measure_backends(
    a: &BenchArgs,
    backend: &dyn Backend,
    batch: &Batch,
) -> Result<(Vec<Measurement>, Option<serde_json::Value>)> {
    let timed = |name: String, time: &mut Timer| {
        let bar = progress(a.runs, &name, "runs");
        let timing = time(&mut || bar.inc(1)).transpose();
        bar.finish_and_clear();
        let m = timing?.map(|timing| Measurement::new(name, batch, timing));
        m.iter().for_each(Measurement::print);
        Ok::<_, Error>(m)
    };
    let end_to_end =
        |b: &dyn Backend| timed(b.name(), &mut |tick| Some(measure(b, batch, a.runs, a.min_run_s, tick)));
    let mut measured: Vec<Measurement> = end_to_end(backend)?.into_iter().collect();
    let kernel_name = format!("{}, kernel only (data resident on the GPU)", backend.name());
    let cpu = CpuBackend::from_env()?;
    let mut lockstep_gain = None;
    if let Some(kernel) =
        timed(kernel_name, &mut |tick| backend.kernel_seconds(batch, a.runs, a.min_run_s, tick))?
    {
        measured.push(kernel);
        let on_cpu = end_to_end(&cpu)?.expect("timed");
        crate::say!("gpu / cpu: {:.1}x", measured[0].isec_per_s() / on_cpu.isec_per_s());
        measured.push(on_cpu);
    } else if cpu.kernel != Kernel::Scalar {
        let scalar = end_to_end(&CpuBackend { kernel: Kernel::Scalar })?.expect("timed");
        let gain = measured[0].isec_per_s() / scalar.isec_per_s();
        let isa = cpu.kernel.name();
        crate::say!("lockstep / scalar: {gain:.1}x ({isa}, {} candidates at once)", cpu.kernel.width());
        lockstep_gain =
            Some(serde_json::json!({ "instruction_set": isa, "lanes": cpu.kernel.width(), "ratio": gain }));
        measured.push(scalar);
    }
    Ok((measured, lockstep_gain))
}

/// `--import-events N`: the importer on a month-long log written to a temporary folder.
fn bench_import(a: &BenchArgs, events: u64) -> Result<()> {
    let out = a.common.output("results/bench")?;
    out.check_folder()?;
    let dir = std::env::temp_dir().join(format!("sifrc-bench-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let measured = measure_all(&dir, events, a.common.seed);
    let _ = std::fs::remove_dir_all(&dir);
    let json = serde_json::json!({ "import_events": events, "measurements": measured? });
    out.commit_folder("bench", &[("bench.json", json_bytes(&json)?)])
}
