//! `sifrc bench`: throughput of a backend on decision-shaped batches (many candidate plans over
//! few shared arrival tables), in simulated intersection-seconds per second (isec/s).

use rayon::prelude::*;
use std::time::Instant;

use crate::arrivals::generate_day;
use crate::day::initial_state;
use crate::engine::{Backend, Batch};
use crate::error::Result;
use crate::gpu::GpuBackend;
use crate::layout::*;
use crate::scenario::Scenario;

/// `tables` peak-period arrival tables (one per seed), each walked by every feasible split.
pub fn decision_batch(scn: &Scenario, tables: usize, horizon: u32, seed: u64) -> Batch {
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
        let lanes: Vec<Vec<u32>> = (0..LANES).map(|l| day.window(l, 0, horizon, 0)).collect();
        let table = batch.add_table(|l| &lanes[l]);
        for green_a in scn.feasible_greens(scn.cycle) {
            let mut state = initial_state(scn.cycle);
            state.green_a = green_a;
            batch.jobs.push(Job { table, horizon, next_cycle: scn.cycle, next_green_a: green_a, state });
        }
    }
    batch
}

#[derive(Clone, Debug)]
pub struct Measurement {
    pub backend: String,
    pub jobs: usize,
    pub isec: u64,
    /// Wall seconds of each run, in run order.
    pub seconds: Vec<f64>,
}

impl Measurement {
    pub fn median_seconds(&self) -> f64 {
        let mut s = self.seconds.clone();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    }
    pub fn isec_per_s(&self) -> f64 {
        self.isec as f64 / self.median_seconds()
    }
}

/// Run `batch` `runs` times on `backend` (after one untimed warm-up run), end to end: packing,
/// uploads, the plant, readbacks.
pub fn measure(
    backend: &dyn Backend,
    batch: &Batch,
    runs: usize,
    mut tick: impl FnMut(),
) -> Result<Measurement> {
    backend.run(batch)?;
    let mut seconds = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        let results = backend.run(batch)?;
        seconds.push(t.elapsed().as_secs_f64());
        std::hint::black_box(results);
        tick();
    }
    Ok(Measurement { backend: backend.name(), jobs: batch.jobs.len(), isec: batch.isec(), seconds })
}

/// The GPU plant kernel alone on `batch`, its data resident on the device: what the plant
/// costs without the host-device traffic that `measure` includes.
pub fn measure_kernel(
    gpu: &GpuBackend,
    batch: &Batch,
    runs: usize,
    tick: impl FnMut(),
) -> Result<Measurement> {
    Ok(Measurement {
        backend: format!("{}, kernel only (data resident on the GPU)", gpu.name()),
        jobs: batch.jobs.len(),
        isec: batch.isec(),
        seconds: gpu.kernel_seconds(batch, runs, tick)?,
    })
}
