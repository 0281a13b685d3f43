//! The options every command takes: the scenario, the seed, the backend and where outputs go.

use std::path::{Path, PathBuf};

use crate::gpu::fallback;
use crate::gpu::fallback::BackendChoice;
use crate::engine::budget;
use crate::engine::budget::Cost;
use crate::engine::batch::Backend;
use crate::error::{Error, Result};
use crate::output::folder::Output;
use crate::model::scenario::Scenario;

#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// Scenario TOML file [default: the built-in configs/abshar.toml]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed of the random arrivals; the same seed gives the same arrivals
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Where the plant runs: auto picks a real GPU when there is one, else the CPU; cpu and
    /// gpu give bit-identical results. On the CPU, candidates of one arrival table walk
    /// together in SIMD lanes (AVX-512 or AVX2, whichever the CPU has);
    /// SIFRC_CPU_KERNEL=scalar|avx2|avx512 picks the plant instead
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Where the outputs go (each command's help gives its default)
    #[arg(long, short = 'o', value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Refuse to start a command estimated to need more memory than this (e.g. 512M, 8G)
    /// [default: the memory free when it starts]
    #[arg(long, value_name = "SIZE", value_parser = budget::parse_size)]
    pub max_memory: Option<u64>,
}

impl CommonArgs {
    pub fn scenario(&self) -> Result<Scenario> {
        if let Some(config) = &self.config {
            plain_path("--config", config)?;
        }
        Scenario::load_or_default(self.config.as_deref())
    }

    /// Refuse `command` if `cost` would not fit (`budget::Cost::check`).
    pub fn afford(&self, cost: &Cost, command: &str, flags: &str) -> Result<()> {
        cost.check(command, flags, self.max_memory)
    }

    pub fn open_backend(&self) -> Result<Box<dyn Backend>> {
        fallback::open(self.backend)
    }

    /// `--out` (or the command's default), locked for this run.
    pub fn output(&self, default: &str) -> Result<Output> {
        self.output_at(self.out.as_deref().unwrap_or(Path::new(default)))
    }

    /// `out` (a place `--out` decides), locked for this run.
    pub fn output_at(&self, out: &Path) -> Result<Output> {
        plain_path("--out", out)?;
        let command_line: Vec<String> = std::env::args().collect();
        Output::lock(out, &command_line.join(" "))
    }
}

/// Paths are written into headers and manifests: one with a control character (a newline)
/// would make a file the tool cannot read back.
fn plain_path(flag: &str, path: &Path) -> Result<()> {
    let text = path.to_string_lossy();
    if text.is_empty() || text.chars().any(char::is_control) {
        return Err(Error::Usage(format!(
            "{flag} '{}': a path must be non-empty, with no control characters",
            text.escape_debug()
        )));
    }
    Ok(())
}
