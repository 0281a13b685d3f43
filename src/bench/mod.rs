//! `sifrc bench`: throughput of a backend on decision-shaped batches (many candidate plans over
//! few shared arrival tables), in simulated intersection-seconds per second (isec/s).

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

use crate::model::arrivals::generate_day;
use crate::engine::budget::{Cost, ENTRY_BYTES, JOB_BYTES};
use crate::commands::options::CommonArgs;
use crate::engine::cpu::Kernel;
use crate::engine::batch::{initial_state, Backend, Batch};
use crate::engine::cpu::CpuBackend;
use crate::error::{Error, Result};
use crate::engine::layout::*;
use crate::output::format::json_bytes;
use crate::output::progress::progress;
use crate::model::scenario::MAX_DAY_S;
use crate::model::scenario::{Scenario, MAX_ARRIVALS_PER_S};

/// A GPU backend is measured end to end and kernel only, and against the CPU in the same run; the
/// CPU backend with its lockstep plant and with the scalar plant, in the same run.
#[derive(clap::Args, Debug)]
#[command(mut_arg("config", |a| a.help("Scenario whose busiest period feeds the arrival tables [default: built in]")))]
#[command(mut_arg("seed", |a| a.help("Seed of the first arrival table (table n has seed + n)")))]
#[command(mut_arg("out", |a| a.help("Folder for bench.json [default: results/bench]")))]
pub struct BenchArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Arrival tables; each is walked by every feasible split (103 with the defaults)
    #[arg(long, default_value_t = 100)]
    pub tables: usize,
    /// Candidates per table: the first N feasible splits [default: all of them]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub candidates: Option<u32>,
    /// Simulated seconds per job
    #[arg(long, default_value_t = 900)]
    pub horizon: u32,
    /// Timed runs; the median is reported
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Instead of the plant: time `import atspm` on a generated month-long event log of this
    /// many events (CSV and Parquet, written to a temporary folder), and its peak memory
    /// against a log a sixteenth as long
    #[arg(long, value_name = "EVENTS", value_parser = clap::value_parser!(u64).range(16..=1_000_000_000))]
    pub import_events: Option<u64>,
}

pub fn run(a: &BenchArgs) -> Result<()> {
    if let Some(events) = a.import_events {
        return importer::run(a, events);
    }
    if a.tables == 0 || !(1..=1000).contains(&a.runs) || !(1..=MAX_DAY_S).contains(&a.horizon) {
        return Err(Error::Usage(format!(
            "bench: --tables must be at least 1, --runs within 1..=1000, --horizon within 1..={MAX_DAY_S} s"
        )));
    }
    let scn = a.common.scenario()?;
    let out = a.common.output("results/bench")?;
    out.check_folder()?;
    let splits = scn.feasible_greens(scn.cycle).count().min(a.candidates.unwrap_or(u32::MAX) as usize);
    let (tables, horizon) = (a.tables as f64, a.horizon as f64);
    let peak_per_s = MAX_ARRIVALS_PER_S.min(scn.expected_vehicles() / scn.day_seconds() as f64 * 3.0);
    let jobs = tables * splits as f64;
    let cost = Cost {
        bytes: jobs * JOB_BYTES * 2.0 + tables * (112.0 + 1.2 * peak_per_s * horizon * ENTRY_BYTES),
        jobs: jobs * (a.runs + 1) as f64,
        isec: jobs * horizon * (a.runs + 1) as f64,
    };
    a.common.afford(&cost, "bench", "--tables or --horizon")?;
    let backend = a.common.open_backend()?;
    let batch = decision_batch(&scn, a.tables, splits, a.horizon, a.common.seed);
    println!(
        "batch: {} jobs ({} tables x {} splits) x {} s = {:.3e} isec",
        batch.jobs.len(),
        a.tables,
        splits,
        a.horizon,
        batch.isec() as f64
    );
    let timed = |name: String, time: &mut dyn FnMut(&mut dyn FnMut()) -> Option<Result<Vec<f64>>>| {
        let bar = progress(a.runs, &name, "runs");
        let seconds = time(&mut || bar.inc(1)).transpose();
        bar.finish_and_clear();
        let m = seconds?.map(|seconds| Measurement { backend: name, isec: batch.isec(), seconds });
        m.iter().for_each(Measurement::print);
        Ok::<_, Error>(m)
    };
    let end_to_end = |b: &dyn Backend| timed(b.name(), &mut |tick| Some(measure(b, &batch, a.runs, tick)));
    let mut measured: Vec<Measurement> = end_to_end(backend.as_ref())?.into_iter().collect();
    let kernel_name = format!("{}, kernel only (data resident on the GPU)", backend.name());
    let cpu = CpuBackend::from_env()?;
    let mut lockstep_gain = None;
    // A device backend is also timed without traffic, and against the CPU in the same run; the
    // CPU backend with the scalar plant, for the lockstep kernel's gain.
    if let Some(kernel) = timed(kernel_name, &mut |tick| backend.kernel_seconds(&batch, a.runs, tick))? {
        measured.push(kernel);
        let on_cpu = end_to_end(&cpu)?.expect("timed");
        println!("gpu / cpu: {:.1}x", measured[0].isec_per_s() / on_cpu.isec_per_s());
        measured.push(on_cpu);
    } else if cpu.kernel != Kernel::Scalar {
        let scalar = end_to_end(&CpuBackend { kernel: Kernel::Scalar })?.expect("timed");
        let gain = measured[0].isec_per_s() / scalar.isec_per_s();
        let isa = cpu.kernel.name();
        println!("lockstep / scalar: {gain:.1}x ({isa}, {} candidates a vector)", cpu.kernel.width());
        lockstep_gain =
            Some(serde_json::json!({ "instruction_set": isa, "lanes": cpu.kernel.width(), "ratio": gain }));
        measured.push(scalar);
    }
    let json = serde_json::json!({
        "config": scn.origin, "seed": a.common.seed, "tables": a.tables, "horizon_s": a.horizon,
        "jobs": batch.jobs.len(), "isec": batch.isec(), "measurements": measured,
        "lockstep_over_scalar": lockstep_gain,
    });
    out.commit_folder("bench", &[("bench.json", json_bytes(&json)?)])
}

/// `tables` peak-period arrival tables (one per seed), each walked by the first `splits`
/// feasible splits.
pub fn decision_batch(scn: &Scenario, tables: usize, splits: usize, horizon: u32, seed: u64) -> Batch {
    let mut batch = Batch::new(scn.plant_params());
    // The busiest period of the day: the heaviest load on the plant.
    let peak = (0..scn.periods)
        .max_by(|&a, &b| {
            let load = |k: usize| scn.approaches.iter().map(|a| a.arrivals[k]).sum::<f64>();
            load(a).total_cmp(&load(b))
        })
        .unwrap_or(0);
    // Only the periods the horizon covers, from the peak on (later ones repeat the last).
    let mut window = scn.clone();
    let periods = horizon.div_ceil(scn.period_s) as usize;
    let k = |j: usize| (peak + j).min(scn.periods - 1);
    for a in &mut window.approaches {
        for v in [&mut a.arrivals, &mut a.left, &mut a.through, &mut a.right] {
            *v = (0..periods).map(|j| v[k(j)]).collect();
        }
    }
    window.periods = periods;
    let days: Vec<_> = (0..tables as u64).into_par_iter().map(|n| generate_day(&window, seed + n)).collect();
    for day in &days {
        let table = batch.add_table(&day.windows(0, horizon));
        for green_a in scn.feasible_greens(scn.cycle).take(splits) {
            let mut state = initial_state(scn.cycle);
            state.green_a = green_a;
            batch.jobs.push(Job {
                table,
                horizon,
                next_cycle: scn.cycle,
                next_green_a: green_a,
                mode: MODE_PLAN,
                state,
            });
        }
    }
    batch
}

#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    pub backend: String,
    pub isec: u64,
    /// Wall seconds of each run, in run order.
    pub seconds: Vec<f64>,
}

impl Measurement {
    fn print(&self) {
        let isec = self.isec_per_s();
        let runs: Vec<String> = self.seconds.iter().map(|s| format!("{:.3}", s)).collect();
        println!(
            "{}: median {:.3} s over {} runs [{}]: {:.3e} isec/s, {:.3e} lane-steps/s",
            self.backend,
            self.median_seconds(),
            self.seconds.len(),
            runs.join(", "),
            isec,
            isec * LANES as f64
        );
    }

    pub fn median_seconds(&self) -> f64 {
        let mut s = self.seconds.clone();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    }
    pub fn isec_per_s(&self) -> f64 {
        self.isec as f64 / self.median_seconds()
    }
}

/// Wall seconds of `runs` runs of `batch` on `backend` (after one untimed warm-up run), end to
/// end: packing, uploads, the plant, readbacks.
pub fn measure(
    backend: &dyn Backend,
    batch: &Batch,
    runs: usize,
    tick: &mut dyn FnMut(),
) -> Result<Vec<f64>> {
    backend.run(batch)?;
    let mut seconds = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        let results = backend.run(batch)?;
        seconds.push(t.elapsed().as_secs_f64());
        std::hint::black_box(results);
        tick();
    }
    Ok(seconds)
}

/// `sifrc bench --import-events N`: the event-log importer's speed and memory.
mod importer {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use serde::Serialize;
    use std::path::Path;
    use std::time::Instant;

    use super::BenchArgs;
    use crate::ingest::detectors::{tally_log, Detector, DetectorMap, Movement, Role};
    use crate::error::{Error, Result};
    use crate::ingest::eventlog;
    use crate::ingest::eventlog::Event;
    use crate::output::format::json_bytes;

    /// Thirty days of one controller, from 2024-04-01.
    const START_MS: i64 = 1_711_929_600_000;
    const MONTH_MS: i64 = 30 * 86_400_000;
    /// Detectors 1..=16, four to an approach.
    const DETECTORS: i64 = 16;

    /// `n` events of one controller spread evenly over a month, in time order: four in ten
    /// detector-on, four in ten detector-off, the rest phase events, as a busy intersection logs.
    fn month(n: u64, seed: u64) -> impl Iterator<Item = Event> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let step = MONTH_MS as f64 / n as f64;
        (0..n).map(move |i| {
            let ms = START_MS + (i as f64 * step) as i64;
            let (code, param) = match rng.random_range(0..10) {
                0..=3 => (82, rng.random_range(1..=DETECTORS)),
                4..=7 => (81, rng.random_range(1..=DETECTORS)),
                _ => ([1, 7, 8, 10, 11][rng.random_range(0..5)], rng.random_range(1..=8)),
            };
            Event { ms, controller: 1136, code, param }
        })
    }

    fn map() -> DetectorMap {
        let detector = |d: i64| Detector {
            approach: (d as usize - 1) / 4 + 1,
            movement: Movement::All,
            role: Role::Advance,
        };
        DetectorMap {
            controller: Some(1136),
            ignore: Default::default(),
            detectors: (1..=DETECTORS).map(|d| (d as u32, detector(d))).collect(),
        }
    }

    #[derive(Serialize)]
    struct Measurement {
        format: &'static str,
        events: u64,
        bytes: u64,
        seconds: f64,
        events_per_s: f64,
        /// Peak resident memory of the import (Linux), and of the import of a log a sixteenth
        /// as long: equal when memory does not grow with the log.
        peak_rss_bytes: Option<u64>,
        peak_rss_bytes_sixteenth: Option<u64>,
    }

    pub fn run(a: &BenchArgs, events: u64) -> Result<()> {
        let out = a.common.output("results/bench")?;
        out.check_folder()?;
        let dir = std::env::temp_dir().join(format!("sifrc-bench-import-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let measured = measure_all(&dir, events, a.common.seed);
        let _ = std::fs::remove_dir_all(&dir);
        let json = serde_json::json!({ "import_events": events, "measurements": measured? });
        out.commit_folder("bench", &[("bench.json", json_bytes(&json)?)])
    }

    /// Writes a log in one format.
    type Writer = fn(&Path, &mut dyn Iterator<Item = Event>) -> Result<()>;

    fn measure_all(dir: &Path, events: u64, seed: u64) -> Result<Vec<Measurement>> {
        let writers: [(&'static str, Writer); 2] =
            [("csv", eventlog::write_csv), ("parquet", eventlog::write_parquet)];
        let mut measured = Vec::new();
        for (format, write) in writers {
            let (big, small) = (dir.join(format!("month.{format}")), dir.join(format!("sixteenth.{format}")));
            println!("writing a {format} log of {events} events ...");
            write(&big, &mut month(events, seed))?;
            write(&small, &mut month(events / 16, seed))?;
            let (_, peak_small) = timed_import(&small, events / 16)?;
            let (seconds, peak) = timed_import(&big, events)?;
            let bytes = std::fs::metadata(&big).map_err(|e| Error::io(&big, e))?.len();
            let m = Measurement {
                format,
                events,
                bytes,
                seconds,
                events_per_s: events as f64 / seconds,
                peak_rss_bytes: peak,
                peak_rss_bytes_sixteenth: peak_small,
            };
            let mib = |b: Option<u64>| b.map_or("n/a".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
            println!(
                "import {format}: {events} events ({:.0} MiB) in {seconds:.2} s: {:.3e} events/s; peak memory {} (a sixteenth of the log: {})",
                bytes as f64 / 1048576.0,
                m.events_per_s,
                mib(peak),
                mib(peak_small)
            );
            measured.push(m);
            std::fs::remove_file(&big).map_err(|e| Error::io(&big, e))?;
        }
        Ok(measured)
    }

    /// Seconds to tally the log, and the process's peak resident memory during it.
    fn timed_import(path: &Path, events: u64) -> Result<(f64, Option<u64>)> {
        // Writing 5 resets the peak (VmHWM) to the current resident size.
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        let t = Instant::now();
        let tally = tally_log(path, &map(), 15, 300)?;
        let seconds = t.elapsed().as_secs_f64();
        let peak = peak_rss();
        if tally.events != events {
            return Err(Error::Backend(format!(
                "{}: read {} events of {events}",
                path.display(),
                tally.events
            )));
        }
        Ok((seconds, peak))
    }

    fn peak_rss() -> Option<u64> {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
        Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
    }
}
