//! Cutting a long command into shards for a cluster's job array, and checking a set of shards
//! before they are put back together. Shard I of N does every N-th of the command's units from
//! the I-th (a sweep's days at each level, a rule base's states) and writes them into a
//! folder of its own, `OUT/shard-I-of-N`, with a manifest that says what the part is: the
//! command and its settings (fingerprint), the shard, the seed, the version, and the part's
//! size and digest. Where and how long it ran is kept apart, in `run.json`, so a rerun of a
//! shard writes the same part and manifest, byte for byte.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::commands::options::CommonArgs;
use crate::error::{Error, Result};
use crate::output::digest::digest;
use crate::output::format::json_bytes;
use crate::output::folder::{Output, MANIFEST};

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

#[derive(clap::Args, Debug, Clone, Default)]
pub struct ShardArgs {
    /// Do only shard I of N (numbered from 0), every N-th unit of the work from the I-th, into
    /// OUT/shard-I-of-N with a manifest, for `sifrc merge`; `slurm` takes I and N from the job array
    /// (SLURM_ARRAY_TASK_ID within SLURM_ARRAY_TASK_MIN..MAX); `slurm/N` takes I from
    /// SLURM_ARRAY_TASK_ID and N as given (to rerun one task alone, which sees only its own
    /// index). Without it a command never shards itself
    #[arg(long, value_name = "I/N|slurm|slurm/N")]
    pub shard: Option<String>,
}

impl ShardArgs {
    pub fn shard(&self) -> Result<Option<Shard>> {
        self.shard.as_deref().map(|s| Shard::parse(s, |k| std::env::var(k).ok())).transpose()
    }
}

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

    /// This shard's output folder in `--out` (or `default`), locked. A set folder that holds
    /// shards of another count is refused: a resubmitted task that took N from its own array
    /// would otherwise write a shard that no merge can use.
    pub fn output(&self, common: &CommonArgs, default: &str) -> Result<Output> {
        let set = common.out.clone().unwrap_or_else(|| PathBuf::from(default));
        let out = common.output_at(&self.folder(&set))?;
        for name in entries(&set)? {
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
fn parse_folder_name(name: &str) -> Option<(usize, usize)> {
    let (i, n) = name.strip_prefix("shard-")?.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The names in folder `dir` (none if it does not exist yet).
fn entries(dir: &Path) -> Result<Vec<String>> {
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

/// The arguments of this process's command as `ShardInfo::args`: after the subcommand, without
/// the options that do not change what it computes.
fn recorded_args() -> Vec<String> {
    let mut out = Vec::new();
    let mut args = std::env::args().skip(2);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--resume" => {}
            "--shard" | "--out" | "-o" => {
                args.next();
            }
            _ if a.starts_with("--shard=") || a.starts_with("--out=") || a.starts_with("-o") => {}
            _ => out.push(a),
        }
    }
    out
}

impl ShardInfo {
    /// What shard `shard` of this process's command, doing `units`, says of itself; the part's
    /// records and digest are `commit`'s to fill in.
    pub fn new(fingerprint: String, seed: u64, shard: Shard, units: Units) -> ShardInfo {
        ShardInfo {
            args: recorded_args(),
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

/// A whole, consistent set of shards of one run, in shard order.
pub struct ShardSet {
    pub command: String,
    pub info: ShardInfo,
    pub parts: Vec<Part>,
}

/// One shard's folder, manifest and records (the part file's text, checked against the
/// manifest's size and digest).
pub struct Part {
    pub folder: PathBuf,
    /// The command that made it (`sweep`, `rulebase`).
    pub command: String,
    pub info: ShardInfo,
    pub run: RunInfo,
    text: String,
}

impl Part {
    pub fn file(&self) -> PathBuf {
        self.folder.join(PART)
    }
}

/// One record of a set, with where it came from.
pub struct Record<T> {
    pub unit: usize,
    pub file: String,
    pub line: usize,
    pub value: T,
    /// Its compute time, where the shard recorded one per record.
    pub compute_s: Option<f64>,
}

impl<T> Record<T> {
    /// An error at this record's line.
    pub fn error(&self, msg: String) -> Error {
        Error::Parse { file: self.file.clone(), line: self.line, msg }
    }
}

/// The shard folders `dirs` name (each a `shard-I-of-N` folder or a folder of them), read and
/// checked as a set: one tool version (this one), one command and fingerprint, one count,
/// every shard once, each part whole.
pub fn load_set(dirs: &[PathBuf]) -> Result<ShardSet> {
    let mut by_index: BTreeMap<usize, Part> = BTreeMap::new();
    for folder in shard_folders(dirs)? {
        let part = read_part(&folder)?;
        if let Some(first) = by_index.values().next() {
            same_run(first, &part)?;
        }
        let index = part.info.shard.index;
        if let Some(other) = by_index.get(&index) {
            return Err(Error::Merge(format!(
                "shard {} given twice: {} and {}",
                part.info.shard.label(),
                other.folder.display(),
                part.folder.display()
            )));
        }
        by_index.insert(index, part);
    }
    let first = by_index.values().next().ok_or_else(|| Error::Merge("no shard folders given".into()))?;
    let count = first.info.shard.count;
    let missing: Vec<String> =
        (0..count).filter(|i| !by_index.contains_key(i)).map(|i| i.to_string()).collect();
    if !missing.is_empty() {
        return Err(Error::Merge(format!(
            "missing shard{} {} of {count} (have {} of them)",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            by_index.len()
        )));
    }
    let (command, info) = (first.command.clone(), first.info.clone());
    Ok(ShardSet { command, info, parts: by_index.into_values().collect() })
}

/// The shard folders among `dirs`: each one itself, or the `shard-*` folders in it.
fn shard_folders(dirs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for dir in dirs {
        if dir.join(MANIFEST).is_file() {
            out.push(dir.clone());
            continue;
        }
        if !dir.is_dir() {
            return Err(Error::io(dir, "no such folder"));
        }
        let inner: Vec<PathBuf> = entries(dir)?
            .into_iter()
            .filter(|n| parse_folder_name(n).is_some())
            .map(|n| dir.join(n))
            .filter(|p| p.is_dir())
            .collect();
        if inner.is_empty() {
            return Err(Error::Merge(format!(
                "{}: not a shard folder (no {MANIFEST}) and holds no shard-I-of-N folders",
                dir.display()
            )));
        }
        out.extend(inner);
    }
    Ok(out)
}

/// One shard folder's part, its manifest and part file checked on their own.
fn read_part(folder: &Path) -> Result<Part> {
    let path = folder.join(MANIFEST);
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let m: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Parse {
        file: file.clone(),
        line: e.line(),
        msg: e.to_string(),
    })?;
    let field = |name: &str| m.get(name).and_then(|v| v.as_str()).unwrap_or_default().to_string();
    if field("tool") != "sifrc" {
        return Err(Error::invalid(&file, "tool", "not a manifest sifrc wrote"));
    }
    let (theirs, ours) = (field("version"), env!("CARGO_PKG_VERSION"));
    if theirs != ours {
        return Err(Error::invalid(
            &file,
            "version",
            format!("written by sifrc {theirs}, this is sifrc {ours}; merge with the version that made the shards"),
        ));
    }
    if m.get("shard").is_none() {
        return Err(Error::invalid(
            &file,
            "shard",
            "not a shard: a whole command's output (made without --shard)",
        ));
    }
    let info = ShardInfo::deserialize(&m).map_err(|e| Error::invalid(&file, "shard", e.to_string()))?;
    let expected = info.shard.units(info.total_units, "units").map(|u| u.len());
    if expected.as_ref().ok() != Some(&info.units) {
        return Err(Error::invalid(
            &file,
            "units",
            format!(
                "shard {} of {} units does {:?} of them, not {}",
                info.shard.label(),
                info.total_units,
                expected.ok(),
                info.units
            ),
        ));
    }
    let part_path = folder.join(PART);
    let bytes = std::fs::read(&part_path).map_err(|e| Error::io(&part_path, e))?;
    let lines = bytes.iter().filter(|&&b| b == b'\n').count();
    if format!("{:016x}", digest(&bytes)) != info.digest || lines != info.records {
        let why = if lines < info.records || !bytes.ends_with(b"\n") && !bytes.is_empty() {
            format!("truncated: {lines} of the {} records its manifest lists", info.records)
        } else {
            format!(
                "{lines} records, not the {} its manifest lists, or changed since it was written",
                info.records
            )
        };
        return Err(Error::io(&part_path, why));
    }
    let text = String::from_utf8(bytes).map_err(|e| Error::io(&part_path, e))?;
    let run = read_run(folder, &info)?;
    Ok(Part { folder: folder.to_path_buf(), command: field("command"), info, run, text })
}

/// A shard's `run.json`: a compute time for every record or none, each a duration.
fn read_run(folder: &Path, info: &ShardInfo) -> Result<RunInfo> {
    let path = folder.join(RUN);
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let run: RunInfo = serde_json::from_str(&text).map_err(|e| Error::Parse {
        file: file.clone(),
        line: e.line(),
        msg: e.to_string(),
    })?;
    if !(run.compute_s.is_empty() || run.compute_s.len() == info.records) {
        let msg = format!("{} compute times for {} records", run.compute_s.len(), info.records);
        return Err(Error::invalid(&file, "compute_s", msg));
    }
    if let Some(k) = run.compute_s.iter().position(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(Error::invalid(&file, format!("compute_s[{k}]"), "not a duration in seconds"));
    }
    Ok(run)
}

/// Two shards of one run: the same command, settings, seed and count. Their arguments may
/// differ in what does not change results (`--backend`, `--chunk`): the fingerprint decides.
fn same_run(a: &Part, b: &Part) -> Result<()> {
    let (x, y) = (&a.info, &b.info);
    let differs = if a.command != b.command {
        Some(format!("commands {} and {}", a.command, b.command))
    } else if x.shard.count != y.shard.count {
        Some(format!("{} and {} shards", x.shard.count, y.shard.count))
    } else if x.fingerprint != y.fingerprint || x.seed != y.seed || x.total_units != y.total_units {
        Some(format!("settings: {}", first_difference(&x.fingerprint, &y.fingerprint)))
    } else {
        None
    };
    match differs {
        Some(what) => Err(Error::Merge(format!(
            "{} and {} are shards of different runs ({what})",
            a.folder.display(),
            b.folder.display()
        ))),
        None => Ok(()),
    }
}

/// Where two fingerprints first differ, as the two settings there.
fn first_difference(a: &str, b: &str) -> String {
    let split = |s: &str| s.split([',', '\n']).map(str::trim).map(String::from).collect::<Vec<_>>();
    let (a, b) = (split(a), split(b));
    match a.iter().zip(&b).find(|(x, y)| x != y) {
        Some((x, y)) => format!("'{x}' against '{y}'"),
        None => "the same settings in another order or with others".into(),
    }
}

impl ShardSet {
    /// Every part's records back in unit order (unit u is the (u / N)-th unit of shard u mod N),
    /// `per_unit` records a unit; a part with another number of records is refused.
    pub fn records<T: DeserializeOwned>(&self, per_unit: usize) -> Result<Vec<Record<T>>> {
        let mut parts = Vec::with_capacity(self.parts.len());
        for part in &self.parts {
            let file = part.file().display().to_string();
            let expected = part.info.units * per_unit;
            let lines: Vec<&str> = part.text.lines().collect();
            if lines.len() != expected {
                let msg = format!(
                    "{} records, expected {} ({} units x {per_unit})",
                    lines.len(),
                    expected,
                    part.info.units
                );
                return Err(Error::invalid(&file, "records", msg));
            }
            parts.push((file, lines.into_iter().enumerate(), part.run.compute_s.iter()));
        }
        let count = self.parts.len();
        let mut out = Vec::with_capacity(self.info.total_units * per_unit);
        for unit in 0..self.info.total_units {
            let (file, lines, times) = &mut parts[unit % count];
            for _ in 0..per_unit {
                let (k, text) = lines.next().expect("counted above");
                let value = serde_json::from_str(text).map_err(|e| Error::Parse {
                    file: file.clone(),
                    line: k + 1,
                    msg: e.to_string(),
                })?;
                out.push(Record {
                    unit,
                    file: file.clone(),
                    line: k + 1,
                    value,
                    compute_s: times.next().copied(),
                });
            }
        }
        Ok(out)
    }

    /// Refuse the set if this tool, from the shards' own arguments, makes another fingerprint
    /// of them (a scenario or rule base changed since they ran, or a relative path that means
    /// another file here).
    pub fn check_fingerprint(&self, here: &str) -> Result<()> {
        if here == self.info.fingerprint {
            return Ok(());
        }
        Err(Error::Merge(format!(
            "the shards' arguments make another run here ({}): has a scenario or rule base changed since \
             they ran, or is a relative path meant from another folder?",
            first_difference(&self.info.fingerprint, here)
        )))
    }

    /// The backends the shards ran on, in shard order, each once.
    pub fn backends(&self) -> String {
        let mut names: Vec<&str> = Vec::new();
        for p in &self.parts {
            if !names.contains(&p.run.backend.as_str()) {
                names.push(&p.run.backend);
            }
        }
        names.join(" + ")
    }
}
