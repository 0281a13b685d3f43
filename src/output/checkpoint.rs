//! Checkpoints of long commands (`rulebase`, `sweep`): JSON lines, the first the fingerprint of
//! the run that wrote them (every setting its results depend on, the scenario's and rule
//! base's contents by digest), then one record per unit of work done. Rewritten atomically
//! after every unit, so a kill leaves the last one whole. Read back as untrusted input: every
//! record is checked as a fresh input would be, and an error names the file and line.

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;

use crate::error::{Error, Result};
use crate::output::folder::write_atomic;

pub struct Checkpoint<'a> {
    pub path: &'a Path,
    pub fingerprint: &'a str,
}

impl Checkpoint<'_> {
    /// The records saved so far: none without `resume` or without a file; an error for a file
    /// written by a run with another fingerprint, or with a record that `check(index, record)`
    /// rejects.
    pub fn load<T: DeserializeOwned>(
        &self,
        resume: bool,
        check: impl Fn(usize, &T) -> std::result::Result<(), String>,
    ) -> Result<Vec<T>> {
        if !resume || !self.path.exists() {
            return Ok(Vec::new());
        }
        let text = std::fs::read_to_string(self.path).map_err(|e| Error::io(self.path, e))?;
        let mut lines = text.lines().enumerate();
        let theirs: Option<String> = lines.next().and_then(|(_, l)| serde_json::from_str(l).ok());
        if theirs.as_deref() != Some(self.fingerprint) {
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
        Ok(records)
    }

    pub fn save<T: Serialize>(&self, records: &[T]) -> Result<()> {
        let mut text = self.json_line(self.fingerprint)?;
        for r in records {
            text += &self.json_line(r)?;
        }
        write_atomic(self.path, text.as_bytes())
    }

    fn json_line(&self, value: &(impl Serialize + ?Sized)) -> Result<String> {
        let mut line = serde_json::to_string(value).map_err(|e| Error::io(self.path, e))?;
        line.push('\n');
        Ok(line)
    }

    /// The run is complete and its outputs written: the checkpoint at `path` is not needed.
    pub fn discard(path: &Path) {
        let _ = std::fs::remove_file(path);
    }
}
