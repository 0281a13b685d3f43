//! What a command will need, said before it starts: memory, jobs and simulated seconds,
//! against what the machine has (or `--max-memory`). A command that would not fit is refused
//! with the flags to change, instead of aborting on an allocation hours in.

use crate::engine::cpu::Kernel;
use crate::error::{Error, Result};

/// Bytes a plant job costs while its batch is alive: the job and its result.
pub const JOB_BYTES: f64 = (std::mem::size_of::<crate::engine::layout::Job>()
    + std::mem::size_of::<crate::engine::layout::JobResult>()) as f64;
/// Bytes an arrival costs in a batch: its lane entry and its admission event.
pub const ENTRY_BYTES: f64 = 8.0;
/// Simulated seconds above which a command says how long it will take before it starts.
const LONG_ISEC: f64 = 1e11;

/// What one command will need at its peak and in all.
#[derive(Clone, Debug)]
pub struct Cost {
    /// Memory at the peak.
    pub bytes: f64,
    /// Plant jobs and simulated intersection-seconds over the whole command.
    pub jobs: f64,
    pub isec: f64,
}

/// `--max-memory`: a size such as 512M, 8G or 1.5T (bytes without a suffix).
pub fn parse_size(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let (number, unit) = t.split_at(t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len()));
    let scale = match unit.to_ascii_uppercase().trim_end_matches(['B', 'I']) {
        "" => 1.0,
        "K" => 1024.0,
        "M" => 1024.0 * 1024.0,
        "G" => 1024.0 * 1024.0 * 1024.0,
        "T" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        _ => return Err(format!("'{text}' is not a size like 512M, 8G or 1.5T")),
    };
    match number.trim().parse::<f64>() {
        Ok(n) if n.is_finite() && n > 0.0 && n * scale < u64::MAX as f64 => Ok((n * scale) as u64),
        _ => Err(format!("'{text}' is not a size like 512M, 8G or 1.5T")),
    }
}

/// The memory this machine has free now (MemAvailable), if it says.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn gib(bytes: f64) -> String {
    format!("{:.1} GiB", bytes / (1u64 << 30) as f64)
}

impl Cost {
    /// Refuse a command that needs more memory than `max_memory` (default: what is free), naming
    /// `flags`, the options that make it smaller; say up front when it will run long.
    pub fn check(&self, command: &str, flags: &str, max_memory: Option<u64>) -> Result<()> {
        let (limit, whose) = match max_memory {
            Some(m) => (m as f64, "--max-memory allows"),
            None => {
                (available_memory().map_or(8.0 * (1u64 << 30) as f64, |m| m as f64), "this machine has free")
            }
        };
        if self.bytes.is_nan() || self.bytes > limit {
            return Err(Error::Usage(format!(
                "{command} would need about {} of memory ({:.2e} jobs, {:.2e} simulated intersection-seconds) \
                 but {whose} {}; lower {flags}, or set --max-memory",
                gib(self.bytes),
                self.jobs,
                self.isec,
                gib(limit)
            )));
        }
        if self.isec > LONG_ISEC {
            let kernel = Kernel::from_env().unwrap_or_else(|_| Kernel::best());
            eprintln!(
                "sifrc: {command}: {:.2e} simulated intersection-seconds in {:.2e} jobs, about {:.0} min on a \
                 2-core CPU with the {} plant (less on a GPU)",
                self.isec,
                self.jobs,
                self.isec / kernel.isec_per_s() / 60.0,
                kernel.name()
            );
        }
        Ok(())
    }
}
