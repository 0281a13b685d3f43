//! Turning-movement counts as count programmes publish them: a CSV of one row per evenly
//! spaced interval, a column per approach and movement (layout in the README).

use std::path::Path;

use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::ingest::eventlog;

/// A count CSV's vehicles per interval, approach and movement (left, through, right).
pub struct TurningCounts {
    /// The first interval's start, minutes after midnight of the day its date names (or of
    /// the day, for `HH:MM`).
    pub start_min: i64,
    pub period_min: u32,
    pub rows: Vec<[[f64; 3]; APPROACHES]>,
    /// Columns left out (pedestrians, bicycles, totals).
    pub skipped: Vec<String>,
}

/// `N`, `E`, `S`, `W` or `1`..`4` name the leg vehicles come from; the bound names say where
/// they go (southbound traffic comes from the north leg).
fn approach_of(name: &str) -> Option<usize> {
    match name {
        "1" | "n" | "north" | "sb" | "southbound" => Some(0),
        "2" | "e" | "east" | "wb" | "westbound" => Some(1),
        "3" | "s" | "south" | "nb" | "northbound" => Some(2),
        "4" | "w" | "west" | "eb" | "eastbound" => Some(3),
        _ => None,
    }
}

/// U-turns are counted with the lefts: they use the left lane and the left phase.
fn movement_of(name: &str) -> Option<usize> {
    match name {
        "l" | "left" | "u" | "uturn" | "u-turn" => Some(0),
        "t" | "thru" | "through" => Some(1),
        "r" | "right" => Some(2),
        _ => None,
    }
}

const START_COLUMNS: [&str; 4] = ["start", "start_time", "time", "interval_start"];

/// What a column of a count CSV holds.
enum CountColumn {
    Start,
    Movement(usize, usize),
    /// Pedestrians, bicycles, totals: not vehicles of one movement.
    Skipped,
}

fn count_column(header: &str) -> Option<CountColumn> {
    let h = header.trim().to_lowercase();
    if START_COLUMNS.contains(&h.as_str()) {
        return Some(CountColumn::Start);
    }
    if h == "total" || h.contains("ped") || h.contains("bike") || h.contains("bicycle") {
        return Some(CountColumn::Skipped);
    }
    let (leg, movement) = h.rsplit_once(['_', ' '])?;
    Some(CountColumn::Movement(approach_of(leg.trim())?, movement_of(movement.trim())?))
}

/// Minutes of a row's start: `HH:MM` (clock of one day) or `YYYY-MM-DD HH:MM[:SS]`.
fn start_minutes(text: &str) -> Option<i64> {
    let text = text.trim();
    if let Some(ms) = eventlog::parse_timestamp(text.as_bytes())
        .or_else(|| eventlog::parse_timestamp(format!("{text}:00").as_bytes()))
    {
        return (ms % 60_000 == 0).then_some(ms / 60_000);
    }
    let (h, m) = text.split_once(':')?;
    let (h, m): (i64, i64) = (h.parse().ok()?, m.parse().ok()?);
    ((0..24).contains(&h) && (0..60).contains(&m) && text.len() <= 5).then_some(h * 60 + m)
}

/// Read the count CSV at `path`.
pub fn read(path: &Path) -> Result<TurningCounts> {
    let file = path.display().to_string();
    // Lines starting with '#' are comments (a note on where the counts came from).
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| Error::io(path, e))?;
    let parse_error = |line: u64, msg: String| Error::Parse { file: file.clone(), line: line as usize, msg };
    let header = reader.headers().map_err(|e| parse_error(1, e.to_string()))?.clone();
    let mut columns = Vec::new();
    let mut skipped = Vec::new();
    let mut start_col = None;
    for (c, name) in header.iter().enumerate() {
        match count_column(name) {
            Some(CountColumn::Start) => start_col = start_col.or(Some(c)),
            Some(CountColumn::Movement(i, m)) => columns.push((c, i, m)),
            Some(CountColumn::Skipped) => skipped.push(name.to_string()),
            None => {
                return Err(parse_error(
                    1,
                    format!(
                        "column '{name}' is neither the interval start ({}) nor APPROACH_MOVEMENT (e.g. N_left, SB_thru, 3_R)",
                        START_COLUMNS.join(", ")
                    ),
                ))
            }
        }
    }
    let start_col = start_col
        .ok_or_else(|| parse_error(1, format!("no interval start column ({})", START_COLUMNS.join(", "))))?;
    if columns.is_empty() {
        return Err(parse_error(1, "no movement column (e.g. N_left, N_through, N_right)".into()));
    }
    let mut rows = Vec::new();
    let mut starts: Vec<i64> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| parse_error(e.position().map_or(0, |p| p.line()), e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        let text = record.get(start_col).unwrap_or("");
        let start = start_minutes(text)
            .ok_or_else(|| parse_error(line, format!("start '{text}' is not HH:MM or YYYY-MM-DD HH:MM")))?;
        if let [.., before, prev] = starts[..] {
            if start - prev != prev - before {
                return Err(parse_error(
                    line,
                    format!("rows must be evenly spaced: this one starts {} min after the one before, those before {} min apart", start - prev, prev - before),
                ));
            }
        }
        if starts.last().is_some_and(|&prev| start <= prev) {
            return Err(parse_error(
                line,
                format!("start '{text}' is not after the row before (rows in time order)"),
            ));
        }
        starts.push(start);
        let mut row = [[0.0; 3]; APPROACHES];
        for &(c, i, m) in &columns {
            let cell = record.get(c).unwrap_or("").trim();
            let n: f64 = cell.parse().ok().filter(|n: &f64| n.is_finite() && *n >= 0.0).ok_or_else(|| {
                parse_error(
                    line,
                    format!("{}: '{cell}' is not a count (a number of vehicles, 0 or more)", &header[c]),
                )
            })?;
            row[i][m] += n;
        }
        rows.push(row);
    }
    let period = match starts[..] {
        [] => return Err(parse_error(2, "no rows".into())),
        [_] => return Err(parse_error(2, "one row: the interval length needs two".into())),
        [a, b, ..] => b - a,
    };
    let period = u32::try_from(period)
        .ok()
        .filter(|p| *p <= 1440)
        .ok_or_else(|| parse_error(3, "interval longer than a day".into()))?;
    Ok(TurningCounts { start_min: starts[0], period_min: period, rows, skipped })
}
