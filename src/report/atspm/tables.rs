//! Where the measures' tables go: one CSV per table as the atspm package names them, or
//! nowhere where only the totals are wanted.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The measures' tables, as the package names them and their columns.
pub const TABLES: [(&str, &str); 6] = [
    ("actuations", "TimeStamp,DeviceId,Detector,Total"),
    ("arrival_on_green", "TimeStamp,DeviceId,Phase,Total_Actuations,Percent_AOG"),
    ("split_failures", "TimeStamp,DeviceId,Phase,Green_Time,Green_Occupancy,Red_Occupancy,Split_Failure"),
    ("terminations", "TimeStamp,DeviceId,Phase,PerformanceMeasure,Total"),
    ("yellow_red", "TimeStamp,DeviceId,Phase,Signal_State,Red_Offset,Count"),
    ("ped_delay", "TimeStamp,DeviceId,Phase,AvgPedDelay,Samples"),
];

/// Where the tables' rows go, one CSV per table, in `TABLES` order.
pub trait TableOut {
    fn write(&mut self, table: usize, rows: &str) -> Result<()>;
    /// Write what is buffered and close the tables.
    fn finish(self: Box<Self>) -> Result<()>;
}

/// The tables as `NAME.csv` files in a folder, each begun with its header.
pub struct TableFiles {
    files: Vec<(PathBuf, BufWriter<File>)>,
}

impl TableFiles {
    pub fn create(folder: &Path) -> Result<TableFiles> {
        std::fs::create_dir_all(folder).map_err(|e| Error::io(folder, e))?;
        let mut files = Vec::new();
        for (name, header) in TABLES {
            let path = folder.join(format!("{name}.csv"));
            let mut w = BufWriter::new(File::create(&path).map_err(|e| Error::io(&path, e))?);
            writeln!(w, "{header}").map_err(|e| Error::io(&path, e))?;
            files.push((path, w));
        }
        Ok(TableFiles { files })
    }
}

impl TableOut for TableFiles {
    fn write(&mut self, table: usize, rows: &str) -> Result<()> {
        let (path, w) = &mut self.files[table];
        w.write_all(rows.as_bytes()).map_err(|e| Error::io(path, e))
    }

    fn finish(self: Box<Self>) -> Result<()> {
        for (path, mut w) in self.files {
            w.flush().map_err(|e| Error::io(&path, e))?;
        }
        Ok(())
    }
}

/// Tables no one reads: where only the totals are wanted.
pub struct Discard;

impl TableOut for Discard {
    fn write(&mut self, _: usize, _: &str) -> Result<()> {
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<()> {
        Ok(())
    }
}
