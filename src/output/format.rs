//! The text formats of results: CSV rows with a header, pretty JSON.

use serde::Serialize;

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
