//! Cutting a long command into shards for a cluster's job array, and putting them back.
//! Shard I of N does every N-th of the command's units from the I-th (a sweep's days at each
//! level, a rule base's states) and writes them into a folder of its own, `OUT/shard-I-of-N`
//! (`write.rs`), with a manifest that says what the part is: the command and its settings
//! (fingerprint), the shard, the seed, the version, and the part's size and digest. Where and
//! how long it ran is kept apart, in `run.json`, so a rerun of a shard writes the same part
//! and manifest, byte for byte. `set.rs` reads and checks a set of them.

use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::folder::Output;

pub mod set;
pub mod write;

/// The variables Slurm sets in every task of a job array.
pub const TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
pub const TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
pub const TASK_MAX: &str = "SLURM_ARRAY_TASK_MAX";
pub const TASK_STEP: &str = "SLURM_ARRAY_TASK_STEP";

/// The units a process does, in order: every `step`-th of `0..end` from `first`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Units {
    pub first: usize,
    pub step: usize,
    pub end: usize,
}

impl Units {
    /// All of `0..end`, as one process does them.
    pub fn all(end: usize) -> Units {
        Units { first: 0, step: 1, end }
    }

    pub fn iter(&self) -> std::iter::StepBy<Range<usize>> {
        (self.first.min(self.end)..self.end).step_by(self.step)
    }

    pub fn len(&self) -> usize {
        self.iter().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Those within `range`, counted from its start.
    pub fn within(&self, range: Range<usize>) -> Units {
        let first = if range.start <= self.first {
            self.first
        } else {
            self.first + (range.start - self.first).div_ceil(self.step) * self.step
        };
        let end = self.end.min(range.end).max(range.start);
        Units { first: first.min(end) - range.start, step: self.step, end: end - range.start }
    }
}

/// The most shards of one command (Slurm's own default MaxArraySize is 1001).
const MAX_SHARDS: usize = 100_000;

/// The file of a shard's records, one JSON value a line.
pub const PART: &str = "part.jsonl";
/// The file of where and how long a shard ran: the only one that differs between two runs.
pub const RUN: &str = "run.json";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// `I/N`, `slurm` or `slurm/N`, reading Slurm's variables through `env`.
    pub fn parse(text: &str, env: impl Fn(&str) -> Option<String>) -> Result<Shard> {
        let bad = |why: String| Error::Usage(format!("--shard '{text}': {why}"));
        let number = |what: &str, s: &str| {
            s.trim().parse::<usize>().map_err(|_| bad(format!("{what} '{s}' is not a whole number")))
        };
        let var = |name: &str| match env(name) {
            Some(v) => number(name, &v),
            None => Err(bad(format!("{name} is not set (not a task of a Slurm job array)"))),
        };
        let (index, count) = match text.split_once('/') {
            None if text == "slurm" => {
                let (id, min, max) = (var(TASK_ID)?, var(TASK_MIN)?, var(TASK_MAX)?);
                let step = if env(TASK_STEP).is_some() { var(TASK_STEP)?.max(1) } else { 1 };
                if !(min..=max).contains(&id) || (id - min) % step != 0 {
                    return Err(bad(format!("{TASK_ID}={id} is not in the array {min}-{max}:{step}")));
                }
                ((id - min) / step, (max - min) / step + 1)
            }
            Some(("slurm", n)) => (var(TASK_ID)?, number("N", n)?),
            Some((i, n)) => (number("I", i)?, number("N", n)?),
            None => return Err(bad("expected I/N (e.g. 2/8), slurm or slurm/N".into())),
        };
        if !(1..=MAX_SHARDS).contains(&count) {
            return Err(bad(format!("N must be within 1..={MAX_SHARDS}")));
        }
        if index >= count {
            return Err(bad(format!("shard {index} of {count}: shards are numbered 0..{}", count - 1)));
        }
        Ok(Shard { index, count })
    }

    /// The units of `total` (`what` they are) this shard does: every N-th from the I-th, so
    /// that units whose cost grows along the order (denser states, higher demand levels) are
    /// spread over all shards.
    pub fn units(&self, total: usize, what: &str) -> Result<Units> {
        if self.count > total {
            return Err(Error::Usage(format!(
                "--shard {}: {} shards for only {total} {what}; use at most {total}",
                self.label(),
                self.count
            )));
        }
        Ok(Units { first: self.index, step: self.count, end: total })
    }

    pub fn label(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }

    /// This shard's folder in the set folder `set`: `shard-I-of-N`, I zero-padded so that the
    /// folders sort in order.
    pub fn folder(&self, set: &Path) -> PathBuf {
        let width = self.count.to_string().len();
        set.join(format!("shard-{:0width$}-of-{}", self.index, self.count))
    }

    /// This shard's output folder in the set folder `set`, locked by `lock`. A set folder that
    /// holds shards of another count is refused: a resubmitted task that took N from its own
    /// array would otherwise write a shard that no merge can use.
    pub fn output(&self, set: &Path, lock: impl FnOnce(&Path) -> Result<Output>) -> Result<Output> {
        let out = lock(&self.folder(set))?;
        for name in entries(set)? {
            if let Some((_, count)) = parse_folder_name(&name).filter(|&(_, n)| n != self.count) {
                return Err(Error::Usage(format!(
                    "{}: holds shards of {count} ({name}), this is shard {}: give the count, \
                     --shard slurm/{count} (a task resubmitted alone sees only its own index), or \
                     choose another --out",
                    set.display(),
                    self.label()
                )));
            }
        }
        Ok(out)
    }
}

/// `shard-I-of-N` as (I, N).
pub(crate) fn parse_folder_name(name: &str) -> Option<(usize, usize)> {
    let (i, n) = name.strip_prefix("shard-")?.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The names in folder `dir` (none if it does not exist yet).
pub(crate) fn entries(dir: &Path) -> Result<Vec<String>> {
    match std::fs::read_dir(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(Error::io(dir, e)),
        Ok(list) => {
            let mut names: Vec<String> =
                list.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            names.sort();
            Ok(names)
        }
    }
}
