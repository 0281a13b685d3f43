//! The batch engine: a batch is many plant jobs over shared arrival tables; a backend runs it.
//! The CPU backend (rayon over jobs) and the GPU backend consume the same flat buffers.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::Result;
use crate::layout::*;
use crate::plant::run_job;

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

/// Something that runs batches. Results come back in job order.
pub trait Backend: Send + Sync {
    fn name(&self) -> String;
    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>>;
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

/// `--backend` on every command that simulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// A real GPU when one exists, else the CPU (software Vulkan is never picked: rayon is faster)
    Auto,
    /// rayon on the CPU cores
    Cpu,
    /// wgpu on any adapter, software Vulkan included; an error if there is none
    Gpu,
}

/// Open the backend asked for. With `auto`, a GPU that cannot be had is not an error: the
/// reason is returned beside the CPU backend so the caller can say why.
pub fn open_backend(choice: BackendChoice) -> Result<(Box<dyn Backend>, Option<String>)> {
    use crate::gpu::{Adapters, GpuBackend};
    match choice {
        BackendChoice::Cpu => Ok((Box::new(CpuBackend), None)),
        BackendChoice::Gpu => match GpuBackend::new(Adapters::Any) {
            Ok(gpu) => Ok((Box::new(gpu), None)),
            Err(e) => Err(crate::error::Error::Backend(e)),
        },
        BackendChoice::Auto => match GpuBackend::new(Adapters::Hardware) {
            Ok(gpu) => Ok((Box::new(Fallback { gpu, failed: AtomicBool::new(false) }), None)),
            Err(e) => Ok((Box::new(CpuBackend), Some(format!("no GPU backend ({e}); using the CPU")))),
        },
    }
}

/// `auto` with a GPU: if the GPU fails (device lost, out of memory), say so once and carry on
/// with the CPU, which gives the same results bit for bit.
struct Fallback {
    gpu: crate::gpu::GpuBackend,
    failed: AtomicBool,
}

impl Backend for Fallback {
    fn name(&self) -> String {
        if self.failed.load(Ordering::Relaxed) {
            CpuBackend.name()
        } else {
            self.gpu.name()
        }
    }

    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>> {
        if !self.failed.load(Ordering::Relaxed) {
            match self.gpu.run(batch) {
                Ok(results) => return Ok(results),
                Err(e) => {
                    eprintln!("sifrc: {e}; continuing on the CPU");
                    self.failed.store(true, Ordering::Relaxed);
                }
            }
        }
        CpuBackend.run(batch)
    }
}
