//! High-resolution controller event logs in the Indiana format (the ATSPM convention: a
//! timestamp, a controller id, an event code and its parameter per row), streamed from CSV or
//! Parquet one event at a time: memory does not grow with the log's length.

use parquet::basic::{LogicalType, TimeUnit, Type as Physical};
use parquet::column::reader::ColumnReader;
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::path::Path;

use crate::error::{Error, Result};

/// One event: when (milliseconds since 1970-01-01 00:00 of the controller's own clock, which
/// carries no time zone), which controller, which code, which parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Event {
    pub ms: i64,
    pub controller: i64,
    pub code: i64,
    pub param: i64,
}

pub const DAY_MS: i64 = 86_400_000;

/// The names exports give a controller's id column, as `header_key` writes them (a log's, a
/// detector configuration's).
pub const CONTROLLER_COLUMNS: &[&str] =
    &["deviceid", "signalid", "controller", "controllerid", "locationidentifier"];

/// The columns of a log, each under the names exports give it (compared case-insensitively,
/// ignoring `_`): the atspm package's, UDOT ATSPM's and the Indiana hi-res CSV's.
const COLUMNS: [(&str, &[&str]); 4] = [
    ("timestamp", &["timestamp"]),
    ("controller", CONTROLLER_COLUMNS),
    ("code", &["eventid", "eventcode", "code"]),
    ("parameter", &["parameter", "eventparam", "eventparameter", "param"]),
];

/// Rows per batch read from a Parquet column.
const BATCH: usize = 16_384;

/// Where an event came from, for error messages: a CSV line or a Parquet row.
#[derive(Clone, Copy, Debug)]
pub enum Place {
    Line(u64),
    Row(u64),
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Line(n) => write!(f, "line {n}"),
            Place::Row(n) => write!(f, "row {n}"),
        }
    }
}

/// Feed every event of the log at `path` to `visit` in file order: Parquet if the file starts
/// with Parquet's magic bytes, CSV otherwise.
pub fn read(path: &Path, visit: &mut dyn FnMut(Event, Place) -> Result<()>) -> Result<()> {
    let mut magic = [0u8; 4];
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let is_parquet = std::io::Read::read_exact(&mut &file, &mut magic).is_ok() && &magic == b"PAR1";
    if is_parquet {
        read_parquet(path, file, visit)
    } else {
        read_csv(path, visit)
    }
}

/// A header name as the column lists write it: trimmed, lower case, without `_`.
pub fn header_key(name: &str) -> String {
    name.trim().chars().filter(|&c| c != '_').flat_map(char::to_lowercase).collect()
}

fn column_of(name: &str) -> Option<usize> {
    let key = header_key(name);
    COLUMNS.iter().position(|(_, aliases)| aliases.contains(&key.as_str()))
}

/// Column index of each of the four fields, from the header's names.
fn find_columns<'a>(file: &str, names: impl Iterator<Item = &'a str>) -> Result<[usize; 4]> {
    let mut found = [None; 4];
    for (i, name) in names.enumerate() {
        if let Some(c) = column_of(name) {
            found[c].get_or_insert(i);
        }
    }
    let mut columns = [0; 4];
    for (c, (what, aliases)) in COLUMNS.iter().enumerate() {
        columns[c] = found[c].ok_or_else(|| {
            Error::invalid(file, "header", format!("no {what} column (named one of: {})", aliases.join(", ")))
        })?;
    }
    Ok(columns)
}

fn read_csv(path: &Path, visit: &mut dyn FnMut(Event, Place) -> Result<()>) -> Result<()> {
    let file = path.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .buffer_capacity(1 << 20)
        .from_path(path)
        .map_err(|e| Error::io(path, e))?;
    let parse_error = |line: u64, msg: String| Error::Parse { file: file.clone(), line: line as usize, msg };
    let header = reader.byte_headers().map_err(|e| parse_error(1, e.to_string()))?.clone();
    let names: Vec<String> = header.iter().map(|h| String::from_utf8_lossy(h).into_owned()).collect();
    let columns = find_columns(&file, names.iter().map(String::as_str))?;
    let mut record = csv::ByteRecord::new();
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(false) => return Ok(()),
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line());
                return Err(parse_error(line, e.to_string()));
            }
        }
        let line = record.position().map_or(0, |p| p.line());
        let field = |c: usize| -> Result<&[u8]> {
            record.get(columns[c]).ok_or_else(|| {
                parse_error(
                    line,
                    format!("{} fields, no {} (column {})", record.len(), COLUMNS[c].0, columns[c] + 1),
                )
            })
        };
        let number = |c: usize| -> Result<i64> {
            let text = field(c)?;
            parse_int(text).ok_or_else(|| {
                parse_error(
                    line,
                    format!("{} '{}' is not an integer", COLUMNS[c].0, String::from_utf8_lossy(text)),
                )
            })
        };
        let stamp = field(0)?;
        let ms = parse_timestamp(stamp).ok_or_else(|| {
            parse_error(
                line,
                format!(
                    "timestamp '{}' is not a date and time (YYYY-MM-DD HH:MM:SS[.fff] or M/D/YYYY HH:MM:SS[.fff])",
                    String::from_utf8_lossy(stamp)
                ),
            )
        })?;
        let event = Event { ms, controller: number(1)?, code: number(2)?, param: number(3)? };
        visit(event, Place::Line(line))?;
    }
}

fn parse_int(text: &[u8]) -> Option<i64> {
    let text = text.trim_ascii();
    let (negative, digits) = match text.first() {
        Some(b'-') => (true, &text[1..]),
        _ => (false, text),
    };
    if digits.is_empty() || digits.len() > 18 || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    let value = digits.iter().fold(0i64, |v, &d| v * 10 + (d - b'0') as i64);
    Some(if negative { -value } else { value })
}

/// `YYYY-MM-DD HH:MM:SS[.fff]` (or with `T`) or `M/D/YYYY H:MM:SS[.fff]`, as milliseconds
/// since 1970; digits past the millisecond are dropped.
pub fn parse_timestamp(text: &[u8]) -> Option<i64> {
    let text = text.trim_ascii();
    let [y, m, d, hh, mm, ss, ms] = iso_fields(text).or_else(|| general_fields(text))?;
    let days_in_month = [31, if leap(y) { 29 } else { 28 }, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    if !(1..=12).contains(&m) || d < 1 || d > days_in_month[m as usize - 1] || hh > 23 || mm > 59 || ss > 59 {
        return None;
    }
    Some(((days_from_civil(y, m, d) * 24 + hh) * 60 + mm) * 60_000 + ss * 1000 + ms)
}

/// The fields of the layout nearly every export writes, `YYYY-MM-DD HH:MM:SS[.f...]`, read
/// in place: the importer's hot path.
fn iso_fields(t: &[u8]) -> Option<[i64; 7]> {
    let layout = t.len() >= 19
        && t[4] == b'-'
        && t[7] == b'-'
        && matches!(t[10], b' ' | b'T')
        && t[13] == b':'
        && t[16] == b':'
        && (t.len() == 19 || t[19] == b'.');
    if !layout {
        return None;
    }
    let num = |at: usize, len: usize| -> Option<i64> {
        t[at..at + len].iter().try_fold(0, |v, &b| b.is_ascii_digit().then(|| v * 10 + (b - b'0') as i64))
    };
    let frac = t.get(20..).unwrap_or(&[]);
    Some([num(0, 4)?, num(5, 2)?, num(8, 2)?, num(11, 2)?, num(14, 2)?, num(17, 2)?, millis(frac)?])
}

/// Any of the accepted layouts, by splitting.
fn general_fields(t: &[u8]) -> Option<[i64; 7]> {
    let text = std::str::from_utf8(t).ok()?;
    let (date, time) = text.split_once([' ', 'T'])?;
    let (y, m, d) = if date.contains('/') {
        let mut it = date.split('/');
        let (m, d, y) = (it.next()?, it.next()?, it.next()?);
        it.next().is_none().then_some((y, m, d))?
    } else {
        let mut it = date.split('-');
        let (y, m, d) = (it.next()?, it.next()?, it.next()?);
        it.next().is_none().then_some((y, m, d))?
    };
    let num = |s: &str, max_len: usize| -> Option<i64> {
        (!s.is_empty() && s.len() <= max_len && s.bytes().all(|b| b.is_ascii_digit()))
            .then(|| s.parse().ok())?
    };
    let (hms, frac) = time.split_once('.').unwrap_or((time, ""));
    let mut it = hms.split(':');
    let (hh, mm, ss) = (num(it.next()?, 2)?, num(it.next()?, 2)?, num(it.next()?, 2)?);
    if it.next().is_some() {
        return None;
    }
    Some([num(y, 4)?, num(m, 2)?, num(d, 2)?, hh, mm, ss, millis(frac.as_bytes())?])
}

/// Milliseconds of the digits after the seconds' point (all digits, any number of them).
fn millis(frac: &[u8]) -> Option<i64> {
    frac.iter().all(u8::is_ascii_digit).then(|| {
        frac.iter().chain(std::iter::repeat(&b'0')).take(3).fold(0, |v, &b| v * 10 + (b - b'0') as i64)
    })
}

fn leap(y: i64) -> bool {
    y % 4 == 0 && (y % 100 != 0 || y % 400 == 0)
}

/// Days from 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * ((m + 9) % 12) + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// `YYYY-MM-DD HH:MM:SS.fff` of milliseconds since 1970.
pub fn format_timestamp(ms: i64) -> String {
    let (days, in_day) = (ms.div_euclid(86_400_000), ms.rem_euclid(86_400_000));
    // Inverse of days_from_civil.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    let s = in_day / 1000;
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}.{:03}", s / 3600, s / 60 % 60, s % 60, in_day % 1000)
}

/// How a Parquet column's values become an `Event` field.
#[derive(Clone, Copy)]
enum Scale {
    /// Integers as they are.
    One,
    /// A timestamp in this many units per millisecond (nanoseconds: 1,000,000), or milliseconds.
    PerMs(i64),
}

fn read_parquet(
    path: &Path,
    file: std::fs::File,
    visit: &mut dyn FnMut(Event, Place) -> Result<()>,
) -> Result<()> {
    let name = path.display().to_string();
    let bad = |msg: String| {
        let msg = match msg.split_once("Disabled feature at compile time: ") {
            Some((_, codec)) => format!(
                "compressed with {codec}, which sifrc does not read: write it snappy-compressed (pyarrow's \
                 and duckdb's default) or uncompressed"
            ),
            None => msg,
        };
        Error::invalid(&name, "parquet", msg)
    };
    let reader = SerializedFileReader::new(file).map_err(|e| bad(e.to_string()))?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let columns = find_columns(&name, schema.columns().iter().map(|c| c.name()))?;
    let mut scales = [Scale::One; 4];
    for (c, &col) in columns.iter().enumerate() {
        let desc = schema.column(col);
        let timestamp = c == 0;
        scales[c] = match (desc.physical_type(), desc.logical_type_ref(), timestamp) {
            (Physical::INT64 | Physical::INT32, None | Some(LogicalType::Integer(_)), false) => Scale::One,
            (Physical::INT64, Some(LogicalType::Timestamp(t)), true) => match t.unit {
                TimeUnit::MILLIS => Scale::PerMs(1),
                TimeUnit::MICROS => Scale::PerMs(1000),
                TimeUnit::NANOS => Scale::PerMs(1_000_000),
            },
            (physical, logical, _) => {
                let want = if timestamp { "an INT64 timestamp" } else { "an INT32 or INT64 integer" };
                return Err(bad(format!("column {}: {physical} {logical:?} is not {want}", desc.name())));
            }
        };
    }
    let mut row = 0u64;
    let mut values: [Vec<i64>; 4] = Default::default();
    let mut defs: [Vec<i16>; 4] = Default::default();
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g).map_err(|e| bad(e.to_string()))?;
        let mut readers = Vec::with_capacity(4);
        for &col in &columns {
            readers.push(group.get_column_reader(col).map_err(|e| bad(e.to_string()))?);
        }
        loop {
            let mut n = None;
            for c in 0..4 {
                let got = read_batch(&mut readers[c], &mut values[c], &mut defs[c])
                    .map_err(|e| bad(e.to_string()))?;
                if *n.get_or_insert(got) != got {
                    return Err(bad(format!("row group {g}: columns of different lengths")));
                }
            }
            let n = n.unwrap_or(0);
            if n == 0 {
                break;
            }
            for i in 0..n {
                row += 1;
                let mut field = [0i64; 4];
                for c in 0..4 {
                    // Values are packed: a null (definition level below the maximum) has none.
                    if defs[c].len() == n && defs[c][i] == 0 {
                        return Err(bad(format!("row {row}: {} is null", COLUMNS[c].0)));
                    }
                    field[c] = match scales[c] {
                        Scale::One => values[c][i],
                        Scale::PerMs(per) => values[c][i].div_euclid(per),
                    };
                }
                let event = Event { ms: field[0], controller: field[1], code: field[2], param: field[3] };
                visit(event, Place::Row(row))?;
            }
        }
    }
    Ok(())
}

/// Up to `BATCH` values of one column into `values` (as i64); how many rows were read.
fn read_batch(
    reader: &mut ColumnReader,
    values: &mut Vec<i64>,
    defs: &mut Vec<i16>,
) -> parquet::errors::Result<usize> {
    values.clear();
    defs.clear();
    let (rows, stored) = match reader {
        ColumnReader::Int64ColumnReader(r) => {
            let (rows, stored, _) = r.read_records(BATCH, Some(defs), None, values)?;
            (rows, stored)
        }
        ColumnReader::Int32ColumnReader(r) => {
            let mut narrow = Vec::with_capacity(BATCH);
            let (rows, stored, _) = r.read_records(BATCH, Some(defs), None, &mut narrow)?;
            values.extend(narrow.into_iter().map(i64::from));
            (rows, stored)
        }
        _ => return Err(parquet::errors::ParquetError::General("not an integer column".into())),
    };
    if stored < rows {
        // Nulls leave gaps: spread the packed values to one per row (nulls are refused after).
        let mut packed = std::mem::take(values).into_iter();
        values.extend(defs.iter().map(|&d| if d > 0 { packed.next().unwrap_or(0) } else { 0 }));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_of_every_layout_agree() {
        let ms = parse_timestamp(b"2024-04-15 12:00:01.300").unwrap();
        assert_eq!(format_timestamp(ms), "2024-04-15 12:00:01.300");
        for same in [
            "2024-04-15T12:00:01.3",
            "4/15/2024 12:00:01.300",
            " 2024-04-15 12:00:01.300999 ",
            "04/15/2024 12:00:01.3",
        ] {
            assert_eq!(parse_timestamp(same.as_bytes()), Some(ms), "{same}");
        }
        assert_eq!(parse_timestamp(b"2024-04-15 12:00:01"), Some(ms - 300));
        assert_eq!(parse_timestamp(b"2024-02-29 00:00:00"), Some(days_from_civil(2024, 2, 29) * 86_400_000));
        for bad in [
            "2023-02-29 00:00:00",
            "2024-13-01 00:00:00",
            "2024-04-15 24:00:00",
            "2024-04-15 12:00:0x",
            "2024-04-15 12:00:01.3a",
            "2024-04-15",
            "12:00:01",
            "yesterday",
            "",
        ] {
            assert_eq!(parse_timestamp(bad.as_bytes()), None, "{bad}");
        }
    }
}
