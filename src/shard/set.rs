//! Reading a set of shard folders and checking it whole before it is merged: one tool
//! version, one command and fingerprint, one count, every shard once, each part intact.

use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::digest::digest;
use crate::output::folder::MANIFEST;
use crate::shard::write::{RunInfo, ShardInfo};
use crate::shard::{entries, parse_folder_name, PART, RUN};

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
    if let Some((x, y)) = a.iter().zip(&b).find(|(x, y)| x != y) {
        return format!("'{x}' against '{y}'");
    }
    let (longer, shorter) = if a.len() > b.len() { (&a, &b) } else { (&b, &a) };
    match longer.get(shorter.len()) {
        Some(extra) => format!("'{extra}' in one only"),
        None => "the same settings, other units".into(),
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
