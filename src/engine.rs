//! The batch engine: a batch is many plant jobs over shared arrival tables; a backend runs it.
//! The CPU backend (rayon over jobs) and the GPU backend consume the same flat buffers.

use rayon::prelude::*;

use crate::error::Result;
use crate::layout::*;
use crate::plant::run_job;
use crate::signal::SignalPlan;

/// Jobs and the arrival tables they read, laid out flat for either backend. Tables are made
/// only by `add_table`, so each table's lanes and events are one block of `entries`, right
/// after the previous table's (the GPU backend uploads blocks of consecutive tables).
#[derive(Clone, Debug, Default)]
pub struct Batch {
    pub params: PlantParams,
    pub tables: Vec<ArrivalTable>,
    pub entries: Vec<u32>,
    pub jobs: Vec<Job>,
}

impl Batch {
    pub fn new(params: PlantParams) -> Batch {
        Batch { params, ..Batch::default() }
    }

    /// Append a table whose lane `l` holds `lane(l)`; returns its index for `Job::table`.
    pub fn add_table<'a>(&mut self, lane: impl Fn(usize) -> &'a [u32]) -> u32 {
        let mut table = ArrivalTable::default();
        let mut events = Vec::new();
        for l in 0..LANES {
            let entries = lane(l);
            table.offset[l] = self.entries.len() as u32;
            table.len[l] = entries.len() as u32;
            self.entries.extend_from_slice(entries);
            events.extend(entries.iter().map(|&e| pack_event(arrival_time(e), l as u32)));
        }
        // Stable: within a lane, events keep the lane's (FIFO) order.
        events.sort_by_key(|&e| event_time(e));
        table.events = self.entries.len() as u32;
        table.events_len = events.len() as u32;
        self.entries.extend_from_slice(&events);
        self.tables.push(table);
        self.tables.len() as u32 - 1
    }

    /// Simulated intersection-seconds in the batch.
    pub fn isec(&self) -> u64 {
        self.jobs.iter().map(|j| j.horizon as u64).sum()
    }
}

/// The state of the empty intersection at the start of a day, cycle starting now.
pub fn initial_state(cycle: u32) -> PlantState {
    PlantState { cycle, cross_age: [AGE_CAP; APPROACHES], ..PlantState::default() }
}

/// The job that runs `horizon` seconds from `state` under `plan`. A cycle that starts exactly
/// at the boundary takes the new plan; one in progress finishes under the old one.
pub fn period_job(mut state: PlantState, plan: SignalPlan, table: u32, horizon: u32) -> Job {
    if state.cycle_pos == 0 {
        state.cycle = plan.cycle;
        state.green_a = plan.green_a;
    }
    Job { table, horizon, next_cycle: plan.cycle, next_green_a: plan.green_a, state }
}

/// Something that runs batches. Results come back in job order.
pub trait Backend: Send + Sync {
    fn name(&self) -> String;
    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>>;
    /// Wall seconds of the plant kernel alone on `batch`, its data already resident on the
    /// device, for each of `runs` runs: `None` for a backend with no device to keep data on.
    fn kernel_seconds(
        &self,
        _batch: &Batch,
        _runs: usize,
        _tick: &mut dyn FnMut(),
    ) -> Option<Result<Vec<f64>>> {
        None
    }
}

/// rayon over jobs; each job is the scalar plant of `plant.rs`.
pub struct CpuBackend;

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu (rayon, {} threads)", rayon::current_num_threads())
    }

    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>> {
        Ok(batch
            .jobs
            .par_iter()
            .map(|job| run_job(&batch.params, &batch.tables, &batch.entries, job))
            .collect())
    }
}
