//! Plant throughput on decision-shaped batches (many candidate plans over few shared arrival
//! tables), in simulated intersection-seconds per second (isec/s). A timed run lasts at least
//! `MIN_RUN_S`: the batch runs as many times in a row as that takes on this machine, so that
//! the figure does not hang on a few milliseconds of timer and scheduler noise.

use rayon::prelude::*;
use serde::Serialize;

use crate::control::settings::DEFAULT_CANDIDATES;
use crate::engine::batch::{initial_state, Backend, Batch, Timing};
use crate::engine::layout::*;
use crate::error::Result;
use crate::model::arrivals::generate_day;
use crate::model::scenario::Scenario;
use crate::model::signal::period_job;

/// The shortest timed run, seconds.
pub const MIN_RUN_S: f64 = 0.5;

/// `tables` peak-period arrival tables (one per seed), each walked by the first `splits`
/// candidates of a realtime decision (`search_grid`), taking `measures` (`Job::measures`).
pub fn decision_batch(
    scn: &Scenario,
    tables: usize,
    splits: usize,
    horizon: u32,
    seed: u64,
    measures: u32,
) -> Batch {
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
    let plans = scn.splits(scn.cycle, search_grid(scn));
    for day in &days {
        let table = batch.add_table(&day.windows(0, horizon));
        for plan in plans.iter().take(splits) {
            batch.jobs.push(Job { measures, ..period_job(initial_state(scn.cycle), plan, table, horizon) });
        }
    }
    batch
}

/// The grid step of a realtime decision at the scenario's cycle under the default candidate
/// budget: 1 s (every split) on the paper's phasing, 2 s on the protected scenario's.
pub fn search_grid(scn: &Scenario) -> u32 {
    scn.split_step(None, DEFAULT_CANDIDATES, &[scn.cycle])
}

/// One backend's timed runs of a batch.
#[derive(Clone, Debug, Serialize)]
pub struct Measurement {
    pub backend: String,
    /// Simulated intersection-seconds of one run of the batch.
    pub isec: u64,
    /// Jobs of one run of the batch: candidate plans, each on one arrival table.
    pub candidates: usize,
    /// Runs of the batch back to back in each timed run.
    pub repeats: usize,
    /// Wall seconds of each timed run, in run order.
    pub seconds: Vec<f64>,
}

impl Measurement {
    pub fn new(backend: String, batch: &Batch, timing: Timing) -> Measurement {
        let (isec, candidates) = (batch.isec(), batch.jobs.len());
        Measurement { backend, isec, candidates, repeats: timing.repeats, seconds: timing.seconds }
    }

    pub fn print(&self) {
        let runs: Vec<String> = self.seconds.iter().map(|s| format!("{:.3}", s)).collect();
        let (slowest, fastest) = self.spread();
        crate::say!(
            "{}: median {:.3} s over {} runs of {} batches [{}]: {:.3e} isec/s (runs {:.3e} to {:.3e}, spread {:.1} %), {:.3e} lane-steps/s, {:.3e} candidates/s",
            self.backend,
            self.median_seconds(),
            self.seconds.len(),
            self.repeats,
            runs.join(", "),
            self.isec_per_s(),
            slowest,
            fastest,
            100.0 * (fastest - slowest) / self.isec_per_s(),
            self.isec_per_s() * LANES as f64,
            self.candidates_per_s()
        );
    }

    pub fn median_seconds(&self) -> f64 {
        let mut s = self.seconds.clone();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    }

    /// Of the median run.
    pub fn isec_per_s(&self) -> f64 {
        self.work() / self.median_seconds()
    }

    /// Candidate evaluations (jobs) a second, of the median run.
    pub fn candidates_per_s(&self) -> f64 {
        (self.candidates * self.repeats) as f64 / self.median_seconds()
    }

    /// isec/s of the slowest and of the fastest run.
    pub fn spread(&self) -> (f64, f64) {
        let rates = self.seconds.iter().map(|s| self.work() / s);
        rates.fold((f64::INFINITY, 0.0), |(lo, hi), r| (lo.min(r), hi.max(r)))
    }

    fn work(&self) -> f64 {
        (self.isec * self.repeats as u64) as f64
    }
}

/// `runs` timed runs of `batch` on `backend` end to end (packing, uploads, the plant,
/// readbacks), each the batch run back to back as often as lasts `min_run_s` (`Timing::take`).
pub fn measure(
    backend: &dyn Backend,
    batch: &Batch,
    runs: usize,
    min_run_s: f64,
    tick: &mut dyn FnMut(),
) -> Result<Timing> {
    Timing::take(runs, min_run_s, tick, |repeats| {
        for _ in 0..repeats {
            std::hint::black_box(backend.run(batch)?);
        }
        Ok(())
    })
}
