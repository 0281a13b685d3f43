//! `sifrc bench --import-events N`: the event-log importer's speed and memory on a generated
//! month-long log.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::export::atspm::log::{write_all, CsvLog, EventSink, ParquetLog};
use crate::ingest::detector_map::{Detector, DetectorMap, Movement, Role};
use crate::ingest::eventlog::Event;
use crate::ingest::tally::tally_log;

/// Thirty days of one controller, from 2024-04-01.
const START_MS: i64 = 1_711_929_600_000;
const MONTH_MS: i64 = 30 * 86_400_000;
/// Detectors 1..=16, four to an approach.
const DETECTORS: i64 = 16;

/// A fixed-time signal's phase events: phases 2, 4, 6, 8 in turn, each 26 s green, 4 s
/// yellow, 2 s red clearance; event `k`'s time from the start, code and phase.
fn signal_event(k: i64) -> (i64, i64, i64) {
    const CODES: [(i64, i64); 4] = [(1, 0), (8, 26_000), (10, 30_000), (11, 32_000)];
    let (slot, step) = (k / 4, (k % 4) as usize);
    let (code, offset) = CODES[step];
    (slot * 32_000 + offset, code, [2, 4, 6, 8][(slot % 4) as usize])
}

/// `n` events of one controller spread evenly over a month, in time order: detector-on and
/// detector-off events in equal numbers, and a fixed-time signal's phase events, each in the
/// first event at or after its time (as a busy intersection logs them).
fn month(n: u64, seed: u64) -> impl Iterator<Item = Event> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let step = MONTH_MS as f64 / n as f64;
    let mut next_phase_event = 0;
    (0..n).map(move |i| {
        let ms = START_MS + (i as f64 * step) as i64;
        let (at, phase_code, phase) = signal_event(next_phase_event);
        let (code, param) = if START_MS + at <= ms {
            next_phase_event += 1;
            (phase_code, phase)
        } else {
            ([81, 82][rng.random_range(0..2)], rng.random_range(1..=DETECTORS))
        };
        Event { ms, controller: 1136, code, param }
    })
}

fn map() -> DetectorMap {
    let detector = |d: i64| Detector {
        approach: (d as usize - 1) / 4 + 1,
        movement: Movement::All,
        role: Role::Advance,
        phase: None,
    };
    DetectorMap {
        controller: Some(1136),
        ignore: Default::default(),
        detectors: (1..=DETECTORS).map(|d| (d as u32, detector(d))).collect(),
    }
}

#[derive(Serialize)]
pub struct ImportMeasurement {
    format: &'static str,
    events: u64,
    bytes: u64,
    seconds: f64,
    events_per_s: f64,
    /// Peak resident memory of the import (Linux), and of the import of a log a sixteenth
    /// as long: equal when memory does not grow with the log.
    peak_rss_bytes: Option<u64>,
    peak_rss_bytes_sixteenth: Option<u64>,
}

/// Opens a log in one format.
type Writer = fn(&Path) -> Result<Box<dyn EventSink>>;

pub fn measure_all(dir: &Path, events: u64, seed: u64) -> Result<Vec<ImportMeasurement>> {
    let writers: [(&'static str, Writer); 2] = [
        ("csv", |p| Ok(Box::new(CsvLog::create(p)?))),
        ("parquet", |p| Ok(Box::new(ParquetLog::create(p)?))),
    ];
    let mut measured = Vec::new();
    for (format, write) in writers {
        let (big, small) = (dir.join(format!("month.{format}")), dir.join(format!("sixteenth.{format}")));
        crate::say!("writing a {format} log of {events} events ...");
        write_all(write(&big)?, &mut month(events, seed))?;
        write_all(write(&small)?, &mut month(events / 16, seed))?;
        let (_, peak_small) = timed_import(&small, events / 16)?;
        let (seconds, peak) = timed_import(&big, events)?;
        let bytes = std::fs::metadata(&big).map_err(|e| Error::io(&big, e))?.len();
        let m = ImportMeasurement {
            format,
            events,
            bytes,
            seconds,
            events_per_s: events as f64 / seconds,
            peak_rss_bytes: peak,
            peak_rss_bytes_sixteenth: peak_small,
        };
        let mib = |b: Option<u64>| b.map_or("n/a".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        crate::say!(
            "import {format}: {events} events ({:.0} MiB) in {seconds:.2} s: {:.3e} events/s; peak memory {} (a sixteenth of the log: {})",
            bytes as f64 / 1048576.0,
            m.events_per_s,
            mib(peak),
            mib(peak_small)
        );
        measured.push(m);
        std::fs::remove_file(&big).map_err(|e| Error::io(&big, e))?;
    }
    Ok(measured)
}

/// Seconds to tally the log, and the process's peak resident memory during it.
fn timed_import(path: &Path, events: u64) -> Result<(f64, Option<u64>)> {
    // Writing 5 resets the peak (VmHWM) to the current resident size.
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let t = Instant::now();
    let tally = tally_log(path, &map(), 15, 300)?;
    let seconds = t.elapsed().as_secs_f64();
    let peak = peak_rss();
    if tally.events != events {
        return Err(Error::Backend(format!("{}: read {} events of {events}", path.display(), tally.events)));
    }
    Ok((seconds, peak))
}

fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}
