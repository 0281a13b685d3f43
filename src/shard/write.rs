//! Writing one shard's folder: its records, where it ran, and its manifest.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::output::digest::digest;
use crate::output::folder::Output;
use crate::output::format::json_bytes;
use crate::shard::{Shard, Units, PART, RUN};

/// What a shard's manifest says beyond every folder's tool, version, command and files.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// The command's arguments, less `--shard`, `--out` and `--resume` (which do not change
    /// what it computes): `merge` parses them to render the outputs.
    pub args: Vec<String>,
    /// Every setting the results depend on, the scenario's and rule base's contents by digest.
    pub fingerprint: String,
    pub seed: u64,
    pub shard: Shard,
    /// How many units this shard did (every N-th from the I-th), of how many.
    pub units: usize,
    pub total_units: usize,
    /// The part file's records and digest (FNV-1a, hex), so a cut or changed part is caught.
    pub records: usize,
    pub digest: String,
}

impl ShardInfo {
    /// What shard `shard` of a command run with `args`, doing `units`, says of itself; the
    /// part's records and digest are `commit`'s to fill in.
    pub fn new(args: Vec<String>, fingerprint: String, seed: u64, shard: Shard, units: Units) -> ShardInfo {
        ShardInfo {
            args,
            fingerprint,
            seed,
            shard,
            units: units.len(),
            total_units: units.end,
            records: 0,
            digest: String::new(),
        }
    }
}

/// Where and how long a shard ran (results are the same on any backend).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct RunInfo {
    pub backend: String,
    /// Controller compute time of each record, where the command measures one (a sweep's).
    pub compute_s: Vec<f64>,
}

/// Write shard `info.shard`'s folder: its records as JSON lines, where it ran, and the manifest.
pub fn commit<T: Serialize>(
    out: Output,
    command: &str,
    mut info: ShardInfo,
    records: &[T],
    run: &RunInfo,
) -> Result<()> {
    let mut part = Vec::new();
    for r in records {
        serde_json::to_writer(&mut part, r).map_err(|e| Error::Output(format!("json: {e}")))?;
        part.push(b'\n');
    }
    info.records = records.len();
    info.digest = format!("{:016x}", digest(&part));
    out.commit_folder_with(command, &[(PART, part), (RUN, json_bytes(run)?)], Some(&info))
}
