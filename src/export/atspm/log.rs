//! Event logs written as `import atspm` and the atspm package read them: a CSV with the
//! package's column names, or Parquet in its schema (microsecond timestamps, snappy). Both
//! take one event at a time, so a log of any length is written in bounded memory.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use parquet::basic::Compression;
use parquet::data_type::Int64Type;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;

use crate::error::{Error, Result};
use crate::ingest::eventlog::{format_timestamp, Event};

/// Where events go, one at a time, in time order.
pub trait EventSink {
    fn push(&mut self, e: Event) -> Result<()>;
    /// Write what is buffered and close the file.
    fn finish(self: Box<Self>) -> Result<()>;
}

/// A CSV log: `TimeStamp,DeviceId,EventId,Parameter`.
pub struct CsvLog {
    path: PathBuf,
    w: std::io::BufWriter<std::fs::File>,
}

impl CsvLog {
    pub fn create(path: &Path) -> Result<CsvLog> {
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let mut log =
            CsvLog { path: path.to_path_buf(), w: std::io::BufWriter::with_capacity(1 << 20, file) };
        writeln!(log.w, "TimeStamp,DeviceId,EventId,Parameter").map_err(|e| Error::io(path, e))?;
        Ok(log)
    }
}

impl EventSink for CsvLog {
    fn push(&mut self, e: Event) -> Result<()> {
        writeln!(self.w, "{},{},{},{}", format_timestamp(e.ms), e.controller, e.code, e.param)
            .map_err(|err| Error::io(&self.path, err))
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        self.w.flush().map_err(|e| Error::io(&self.path, e))
    }
}

/// Rows to a Parquet row group: the columns of one group (4 MiB) are held until it is written.
const ROW_GROUP: usize = 1 << 17;

/// A Parquet log in the atspm package's schema.
pub struct ParquetLog {
    path: PathBuf,
    writer: SerializedFileWriter<std::fs::File>,
    columns: [Vec<i64>; 4],
}

impl ParquetLog {
    pub fn create(path: &Path) -> Result<ParquetLog> {
        let bad = |e: parquet::errors::ParquetError| Error::io(path, e);
        let schema = parquet::schema::parser::parse_message_type(
            "message schema { OPTIONAL INT64 TimeStamp (TIMESTAMP(MICROS,false)); OPTIONAL INT64 DeviceId; \
             OPTIONAL INT64 EventId; OPTIONAL INT64 Parameter; }",
        )
        .map_err(bad)?;
        let props = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props)).map_err(bad)?;
        Ok(ParquetLog { path: path.to_path_buf(), writer, columns: Default::default() })
    }

    fn write_group(&mut self) -> Result<()> {
        let path = &self.path;
        let bad = |e: parquet::errors::ParquetError| Error::io(path, e);
        let defs = vec![1i16; self.columns[0].len()];
        let mut group = self.writer.next_row_group().map_err(bad)?;
        for values in &self.columns {
            let mut column = group
                .next_column()
                .map_err(bad)?
                .ok_or_else(|| Error::io(path, "schema has fewer columns"))?;
            column.typed::<Int64Type>().write_batch(values, Some(&defs), None).map_err(bad)?;
            column.close().map_err(bad)?;
        }
        group.close().map_err(bad)?;
        self.columns.iter_mut().for_each(Vec::clear);
        Ok(())
    }
}

impl EventSink for ParquetLog {
    fn push(&mut self, e: Event) -> Result<()> {
        for (c, v) in self.columns.iter_mut().zip([e.ms * 1000, e.controller, e.code, e.param]) {
            c.push(v);
        }
        match self.columns[0].len() >= ROW_GROUP {
            true => self.write_group(),
            false => Ok(()),
        }
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        if !self.columns[0].is_empty() {
            self.write_group()?;
        }
        let path = self.path.clone();
        self.writer.close().map_err(|e| Error::io(&path, e)).map(|_| ())
    }
}

/// Write `events` to `sink`, then close it.
pub fn write_all(mut sink: Box<dyn EventSink>, events: &mut dyn Iterator<Item = Event>) -> Result<()> {
    for e in events {
        sink.push(e)?;
    }
    sink.finish()
}
