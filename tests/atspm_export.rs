//! `sifrc export-atspm`: a simulated log imports back to the very arrivals the plant had, each
//! controller ends its greens as controllers log it, and the atspm package scores the log as
//! sifrc's own measures do. The package's test is ignored with the reason where the pinned
//! package is not installed (`SIFRC_ATSPM_PYTHON`, else `python3`), unless
//! SIFRC_REQUIRE_ATSPM=1 (as in CI) makes that a failure.

mod common;

use common::tools::{run, trial, Tool};
use sifrc::engine::layout::{vehicle_movement, vehicle_time};
use sifrc::ingest::eventlog::{format_timestamp, parse_timestamp, DAY_MS};
use sifrc::model::arrivals::generate_day;
use sifrc::model::intersection::movement::Turn;
use sifrc::model::scenario::Scenario;
use sifrc::model::streams::day_seed;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sifrc(args: &[&str], dir: &Path) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap();
    assert!(out.status.success(), "sifrc {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn config(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs").join(name).to_string_lossy().into_owned()
}

/// Export `days` days of `method` on `scenario` into `dir/log`.
fn export(dir: &Path, scenario: &str, method: &str, days: usize) -> PathBuf {
    let days = days.to_string();
    let args = ["export-atspm", "-c", &config(scenario), "--method", method, "--days", &days, "--out", "log"];
    sifrc(&args, dir);
    dir.join("log")
}

/// (period start, detector) -> vehicles: the advance detectors' counts `import atspm` made.
fn imported(path: &Path) -> BTreeMap<(String, u32), u32> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let counted = h.iter().position(|c| c == "counted").unwrap();
    let rows = r.records().map(|rec| rec.unwrap()).filter(|rec| &rec[counted] == "true");
    rows.map(|rec| ((rec[0][..19].to_string(), rec[1].parse().unwrap()), rec[2].parse().unwrap()))
        .filter(|(_, n)| *n > 0)
        .collect()
}

/// The same from the arrivals the plant had: day d of seed 1 from 2024-04-15, each vehicle on
/// its approach's detector of its movement (3 i + 1 left, + 2 through, + 3 right).
fn arrived(scn: &Scenario, days: usize) -> BTreeMap<(String, u32), u32> {
    let first = parse_timestamp(b"2024-04-15 00:00:00").unwrap() + scn.start_min as i64 * 60_000;
    let mut out = BTreeMap::new();
    for d in 0..days {
        let arrivals = generate_day(scn, day_seed(1, d));
        for (i, vehicles) in arrivals.approaches.iter().enumerate() {
            for &v in vehicles {
                let period = (vehicle_time(v) / scn.period_s * scn.period_s) as i64 * 1000;
                let turn = Turn::of_code(vehicle_movement(v)).index() as u32;
                let at = format_timestamp(first + d as i64 * DAY_MS + period)[..19].to_string();
                *out.entry((at, 3 * i as u32 + turn + 1)).or_default() += 1;
            }
        }
    }
    out
}

fn round_trip(scenario: &str, method: &str, days: usize) {
    let dir = tempfile::tempdir().unwrap();
    let log = export(dir.path(), scenario, method, days);
    let (events, map) = (log.join("events.parquet"), log.join("detector_map.toml"));
    // Between days the log is silent all night: keep those periods as logged (no vehicles).
    let args = [
        "import",
        "atspm",
        events.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "-c",
        &config(scenario),
    ];
    sifrc(&[&args[..], &["--gaps", "keep", "--out", "imp"]].concat(), dir.path());
    let scn = Scenario::load(Path::new(&config(scenario))).unwrap();
    let (got, want) = (imported(&dir.path().join("imp/counts.csv")), arrived(&scn, days));
    let differ: Vec<_> = want.iter().filter(|(k, n)| got.get(k) != Some(n)).take(5).collect();
    assert!(
        got.len() == want.len() && differ.is_empty(),
        "{scenario} {method}: {} counts imported, {} arrived; {differ:?}",
        got.len(),
        want.len()
    );
}

fn exported_days_import_back_to_the_days_arrivals() {
    round_trip("abshar.toml", "fixed", 2);
    round_trip("abshar-realistic.toml", "actuated", 1);
}

/// How many of each event code the log holds.
fn codes(log: &Path) -> BTreeMap<i64, usize> {
    let mut out = BTreeMap::new();
    let mut r = csv::Reader::from_path(log.join("events.csv")).unwrap();
    let mut last = (i64::MIN, i64::MIN);
    for rec in r.records().map(|rec| rec.unwrap()) {
        let key = (parse_timestamp(rec[0].as_bytes()).unwrap(), rec[2].parse().unwrap());
        assert!(key >= last, "the log is in time and code order: {key:?} after {last:?}");
        last = key;
        *out.entry(key.1).or_default() += 1;
    }
    out
}

fn greens_end_as_each_controller_logs_it() {
    let dir = tempfile::tempdir().unwrap();
    for (scenario, method, terminations) in [
        ("abshar.toml", "fixed", [6].as_slice()),
        ("abshar-protected.toml", "max-pressure", &[6]),
        ("abshar-realistic.toml", "actuated", &[4, 5]),
    ] {
        let counted = codes(&export(dir.path(), scenario, method, 1));
        let ends: usize = [4, 5, 6].iter().filter_map(|c| counted.get(c)).sum();
        assert_eq!(ends, counted[&7], "{method}: every green termination has its cause");
        assert!(
            [4, 5, 6].iter().all(|c| terminations.contains(c) || !counted.contains_key(c)),
            "{method}: {counted:?}"
        );
        for (a, b) in [(1, 8), (8, 9), (9, 10), (10, 11), (81, 82)] {
            assert!(counted[&a].abs_diff(counted[&b]) <= 8, "{method}: {a} and {b} pair up: {counted:?}");
        }
        if scenario == "abshar-realistic.toml" {
            assert!([21, 22, 23, 45, 89, 90].iter().all(|c| counted[c] > 0), "pedestrians: {counted:?}");
        }
    }
}

/// The pinned atspm package's interpreter, or why there is none.
fn atspm_python() -> std::result::Result<String, String> {
    let python = std::env::var("SIFRC_ATSPM_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = "import atspm, duckdb, pyarrow; assert atspm.__version__ == '2.6.1', atspm.__version__";
    match Command::new(&python).args(["-c", probe]).output() {
        Ok(out) if out.status.success() => Ok(python),
        Ok(out) => {
            Err(format!("{python} has no atspm 2.6.1: {}", String::from_utf8_lossy(&out.stderr).trim()))
        }
        Err(e) => Err(format!("{python}: {e}")),
    }
}

fn the_atspm_package_scores_the_log_as_sifrc_does() {
    let python = atspm_python().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/atspm-check.py");
    let dir = tempfile::tempdir().unwrap();
    for (scenario, method, days) in [
        ("abshar.toml", "fixed", 1),
        ("abshar-protected.toml", "actuated", 1),
        ("abshar-realistic.toml", "max-pressure", 2),
    ] {
        let log = export(dir.path(), scenario, method, days);
        let out = Command::new(&python).arg(&script).arg(&log).output().unwrap();
        let report = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{scenario} {method}:\n{report}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        // The script fails on a measure with no rows; pedestrian delay needs crosswalks.
        let pedestrians = report.lines().find(|l| l.starts_with("ped_delay:")).unwrap_or_default();
        assert!(scenario != "abshar-realistic.toml" || !pedestrians.contains(" 0 rows"), "{report}");
    }
}

/// The sample hour and its `field` twin measured alike: four phases, and the replayed greens'
/// means within a second of the logged ones.
fn the_field_hour_twin_keeps_the_logged_greens() {
    let python = atspm_python().unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/atspm-twin.py");
    let out =
        Command::new(&python).arg(&script).args(["--bin", env!("CARGO_BIN_EXE_sifrc")]).output().unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{table}{}", String::from_utf8_lossy(&out.stderr));
    let rows: Vec<Vec<&str>> =
        (table.lines().skip(2)).map(|l| l.split('|').map(str::trim).collect()).collect();
    assert_eq!(rows.iter().map(|r| r[1]).collect::<Vec<_>>(), ["2", "5", "6", "8"], "{table}");
    for r in &rows {
        let greens: Vec<f64> = r[5].split(" / ").map(|g| g.parse().unwrap()).collect();
        assert!((greens[0] - greens[1]).abs() < 1.0, "phase {}: mean greens {greens:?}\n{table}", r[1]);
    }
}

fn main() {
    let atspm = Tool { require: "SIFRC_REQUIRE_ATSPM", missing: atspm_python().err() };
    run(vec![
        trial(
            "exported_days_import_back_to_the_days_arrivals",
            exported_days_import_back_to_the_days_arrivals,
        ),
        trial("greens_end_as_each_controller_logs_it", greens_end_as_each_controller_logs_it),
        atspm.trial(
            "the_atspm_package_scores_the_log_as_sifrc_does",
            the_atspm_package_scores_the_log_as_sifrc_does,
        ),
        atspm.trial(
            "the_field_hour_twin_keeps_the_logged_greens",
            the_field_hour_twin_keeps_the_logged_greens,
        ),
    ])
}
