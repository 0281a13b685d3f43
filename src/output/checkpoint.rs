//! Checkpoints of long commands (`rulebase`, `sweep`): JSON lines, the first the fingerprint of
//! the run that wrote them (every setting its results depend on, the scenario's and rule
//! base's contents by digest), then one record per unit of work done, each appended (and
//! synced) as it is done, so a long run writes each record once. A kill can cut only the last
//! line: a last line without its newline is dropped and its work done again. Read back as
//! untrusted input: every complete record is checked as a fresh input would be, and any other
//! damage is an error that names the file and line.

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::folder::write_atomic;

/// Where a run keeps its checkpoint, what it must have been made with, and whether to go on
/// from one.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub path: PathBuf,
    pub fingerprint: String,
    /// Go on from the records already there (else start over).
    pub resume: bool,
}

/// A checkpoint open for the records still to come.
pub struct Log {
    path: PathBuf,
    file: File,
}

impl Checkpoint {
    /// The records saved so far (none without `resume` or without a file), and the log that
    /// appends the next ones. An error for a file written by a run with another fingerprint,
    /// or with a record that `check(index, record)` rejects.
    pub fn open<T: DeserializeOwned>(
        &self,
        check: impl Fn(usize, &T) -> std::result::Result<(), String>,
    ) -> Result<(Vec<T>, Log)> {
        let records = match self.resume && self.path.exists() {
            true => self.load(check)?,
            false => {
                write_atomic(&self.path, json_line(&self.path, &self.fingerprint)?.as_bytes())?;
                Vec::new()
            }
        };
        let file = File::options().append(true).open(&self.path).map_err(|e| Error::io(&self.path, e))?;
        Ok((records, Log { path: self.path.clone(), file }))
    }

    /// The complete records of the file, checked; a cut last line is cut off the file too.
    fn load<T: DeserializeOwned>(
        &self,
        check: impl Fn(usize, &T) -> std::result::Result<(), String>,
    ) -> Result<Vec<T>> {
        let text = std::fs::read_to_string(&self.path).map_err(|e| Error::io(&self.path, e))?;
        let whole = text.rfind('\n').map_or(0, |k| k + 1);
        let mut lines = text[..whole].lines().enumerate();
        let theirs: Option<String> = lines.next().and_then(|(_, l)| serde_json::from_str(l).ok());
        if theirs.as_deref() != Some(self.fingerprint.as_str()) {
            return Err(Error::Usage(format!(
                "{}: checkpoint was made with other settings; delete it or run without --resume",
                self.path.display()
            )));
        }
        let at =
            |k: usize, msg: String| Error::Parse { file: self.path.display().to_string(), line: k + 1, msg };
        let mut records = Vec::new();
        for (k, l) in lines {
            let record: T = serde_json::from_str(l).map_err(|e| at(k, e.to_string()))?;
            check(records.len(), &record).map_err(|msg| at(k, msg))?;
            records.push(record);
        }
        if whole < text.len() {
            let file = File::options().write(true).open(&self.path).map_err(|e| Error::io(&self.path, e))?;
            file.set_len(whole as u64).map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(records)
    }

    /// The run is complete and its outputs written: the checkpoint at `path` is not needed.
    pub fn discard(path: &Path) {
        let _ = std::fs::remove_file(path);
    }
}

impl Log {
    /// One more record, on disk when this returns.
    pub fn append<T: Serialize>(&mut self, record: &T) -> Result<()> {
        let line = json_line(&self.path, record)?;
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.sync_data())
            .map_err(|e| Error::io(&self.path, e))
    }
}

fn json_line(path: &Path, value: &(impl Serialize + ?Sized)) -> Result<String> {
    let mut line = serde_json::to_string(value).map_err(|e| Error::io(path, e))?;
    line.push('\n');
    Ok(line)
}
