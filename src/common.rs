//! The options every command takes: the scenario, the seed, the backend and where outputs go.

use std::path::{Path, PathBuf};

use crate::backend::{self, BackendChoice};
use crate::engine::Backend;
use crate::error::Result;
use crate::scenario::Scenario;

#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// Scenario TOML file [default: the built-in configs/abshar.toml]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed of the random arrivals; the same seed gives the same arrivals
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Where the plant runs: auto picks a real GPU when there is one, else the CPU; cpu and
    /// gpu give bit-identical results
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Where the outputs go (each command's help gives its default)
    #[arg(long, short = 'o', value_name = "PATH")]
    pub out: Option<PathBuf>,
}

impl CommonArgs {
    pub fn scenario(&self) -> Result<Scenario> {
        Scenario::load_or_default(self.config.as_deref())
    }

    pub fn open_backend(&self) -> Result<Box<dyn Backend>> {
        backend::open(self.backend)
    }

    /// `--out`, or the command's default.
    pub fn out_or<'a>(&'a self, default: &'a str) -> &'a Path {
        self.out.as_deref().unwrap_or(Path::new(default))
    }
}
