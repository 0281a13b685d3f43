//! Which backend runs the plant: the one choice every simulating command (and `bench`) makes
//! from `--backend`, and the GPU-to-CPU fallback of `auto`.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::engine::batch::{Backend, Batch, Timing};
use crate::engine::cpu::CpuBackend;
use crate::engine::layout::JobResult;
use crate::error::{Error, Result};
use crate::gpu::{Adapters, GpuBackend};

/// Where the plant runs (`--backend` on every command that simulates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    Auto,
    Cpu,
    Gpu,
}

impl BackendChoice {
    pub const ALL: [BackendChoice; 3] = [BackendChoice::Auto, BackendChoice::Cpu, BackendChoice::Gpu];

    pub fn name(self) -> &'static str {
        match self {
            BackendChoice::Auto => "auto",
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        }
    }

    pub fn summary(self) -> &'static str {
        match self {
            BackendChoice::Auto => {
                "A real GPU when one exists, else the CPU (software Vulkan is never picked: rayon is faster)"
            }
            BackendChoice::Cpu => "rayon on the CPU cores",
            BackendChoice::Gpu => "wgpu on any adapter, software Vulkan included; an error if there is none",
        }
    }
}

impl std::fmt::Display for BackendChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Open the backend asked for. With `auto`, a GPU that cannot be had is not an error: the CPU
/// backend is used.
pub fn open(choice: BackendChoice) -> Result<Box<dyn Backend>> {
    let cpu = CpuBackend::from_env()?;
    match choice {
        BackendChoice::Cpu => Ok(Box::new(cpu)),
        BackendChoice::Gpu => match GpuBackend::new(Adapters::Any) {
            Ok(gpu) => Ok(Box::new(gpu)),
            Err(e) => Err(Error::Backend(e)),
        },
        BackendChoice::Auto => match GpuBackend::new(Adapters::Hardware) {
            Ok(gpu) => Ok(Box::new(Fallback { gpu, cpu, failed: AtomicBool::new(false) })),
            // Silent: the CPU gives the same results, and the commands name the backend they used.
            Err(_) => Ok(Box::new(cpu)),
        },
    }
}

/// `auto` with a GPU: if the GPU fails (device lost, out of memory), say so once and carry on
/// with the CPU, which gives the same results bit for bit.
struct Fallback {
    gpu: GpuBackend,
    cpu: CpuBackend,
    failed: AtomicBool,
}

impl Backend for Fallback {
    fn name(&self) -> String {
        if self.failed.load(Ordering::Relaxed) {
            self.cpu.name()
        } else {
            self.gpu.name()
        }
    }

    fn run_into(&self, batch: &Batch, out: &mut Vec<JobResult>) -> Result<()> {
        if !self.failed.load(Ordering::Relaxed) {
            match self.gpu.run_into(batch, out) {
                Ok(()) => return Ok(()),
                Err(e) => {
                    eprintln!("sifrc: {e}; continuing on the CPU");
                    self.failed.store(true, Ordering::Relaxed);
                }
            }
        }
        self.cpu.run_into(batch, out)
    }

    fn kernel_seconds(
        &self,
        batch: &Batch,
        runs: usize,
        min_run_s: f64,
        tick: &mut dyn FnMut(),
    ) -> Option<Result<Timing>> {
        self.gpu.kernel_seconds(batch, runs, min_run_s, tick)
    }
}
