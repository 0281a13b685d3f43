//! Writing results: every file is rendered in memory first, then written to a temporary name
//! beside its destination and renamed into place, so a reader never sees a half-written
//! result. Also the CSV and JSON renderers and the progress bar every long command shows.

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

pub fn csv_error(e: impl std::fmt::Display) -> Error {
    Error::Output(format!("csv: {e}"))
}

/// The bytes of a CSV writer that wrote to memory.
pub fn finish_csv(w: csv::Writer<Vec<u8>>) -> Result<Vec<u8>> {
    w.into_inner().map_err(csv_error)
}

/// Rows as CSV, with a header row from their field names.
pub fn rows_csv<T: Serialize>(rows: impl IntoIterator<Item = T>) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).map_err(csv_error)?;
    }
    finish_csv(w)
}

/// Pretty JSON with a final newline.
pub fn json_bytes(value: &impl Serialize) -> Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec_pretty(value).map_err(|e| Error::Output(format!("json: {e}")))?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Write `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Write every `(name, bytes)` under `dir`, then say so on stdout.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    for (name, bytes) in files {
        write_atomic(&dir.join(name), bytes)?;
    }
    let names: Vec<&str> = files.iter().map(|f| f.0).collect();
    println!("wrote {} under {}", names.join(", "), dir.display());
    Ok(())
}

/// The progress bar of a long command: `what [=====     ] 12/64 periods 3s<9s`.
pub fn progress(len: usize, what: &str, unit: &str) -> ProgressBar {
    let template = format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{elapsed}}<{{eta}}");
    ProgressBar::new(len as u64)
        .with_prefix(what.to_string())
        .with_style(ProgressStyle::with_template(&template).expect("a valid template"))
}
