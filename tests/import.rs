//! `sifrc import`: the atspm package's real sample reproduced count for count, the CSV form of
//! the same log, malformed logs, turning-movement counts, and a scenario imported from the
//! sample carried through a rule base and `compare`.

use sha2::{Digest, Sha256};
use sifrc::control::day::DayPlant;
use sifrc::engine::batch::{Backend, Batch, Mode};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::{Job, PHASES};
use sifrc::export::atspm::log::{write_all, CsvLog, ParquetLog};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sifrc(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap()
}

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/atspm").join(name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Import `log` with `map` into `dir/imp`; the run's output.
fn import(dir: &Path, log: &Path, map: &Path, extra: &[&str]) -> Output {
    let mut args =
        vec!["import", "atspm", log.to_str().unwrap(), "--map", map.to_str().unwrap(), "--out", "imp"];
    args.extend_from_slice(extra);
    sifrc(&args, dir)
}

/// (bin start to the second, detector) -> count, of `counts.csv` (nonzero rows only) or of the
/// atspm package's `actuations` CSV.
fn counts(path: &Path, time: &str, detector: &str, total: &str) -> BTreeMap<(String, u32), u32> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (t, d, n) = (col(time), col(detector), col(total));
    r.records()
        .map(|rec| rec.unwrap())
        .map(|rec| ((rec[t][..19].to_string(), rec[d].parse().unwrap()), rec[n].parse().unwrap()))
        .filter(|(_, n)| *n > 0)
        .collect()
}

fn recorded() -> BTreeMap<(String, u32), u32> {
    counts(&sample("atspm_actuations.csv"), "TimeStamp", "Detector", "Total")
}

fn imported(dir: &Path) -> BTreeMap<(String, u32), u32> {
    counts(&dir.join("imp/counts.csv"), "period_start", "detector", "on_events")
}

fn scenario(dir: &Path) -> sifrc::model::scenario::Scenario {
    sifrc::model::scenario::Scenario::load(&dir.join("imp/scenario.toml")).unwrap()
}

#[test]
fn shipped_sample_matches_its_recorded_hashes() {
    let sums = std::fs::read_to_string(sample("SHA256SUMS")).unwrap();
    let mut checked = 0;
    for line in sums.lines() {
        let (hash, name) = line.split_once("  ").unwrap();
        if name.starts_with("atspm-") {
            continue; // the package's own file, not shipped
        }
        let bytes = std::fs::read(sample(name)).unwrap();
        let actual: String = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(actual, hash, "{name} is not the file scripts/atspm-sample.py wrote");
        checked += 1;
    }
    assert_eq!(checked, 3);
}

#[test]
fn sample_counts_equal_the_atspm_packages() {
    let dir = tempfile::tempdir().unwrap();
    let out = import(dir.path(), &sample("sample_slice.parquet"), &sample("detector_map.toml"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let recorded = recorded();
    assert_eq!(recorded.len(), 92);
    assert_eq!(imported(dir.path()), recorded);

    // The scenario's demand is the sum of each approach's counting detectors.
    let scn = scenario(dir.path());
    assert_eq!((scn.start_min, scn.period_s, scn.periods), (12 * 60, 900, 4));
    let bins = ["12:00", "12:15", "12:30", "12:45"];
    let by_approach: [&[u32]; 4] = [&[2, 15], &[8, 22, 23], &[16, 17], &[]];
    for (i, detectors) in by_approach.iter().enumerate() {
        for (k, bin) in bins.iter().enumerate() {
            let want: u32 = detectors
                .iter()
                .map(|&d| recorded.get(&(format!("2024-04-15 {bin}:00"), d)).copied().unwrap_or(0))
                .sum();
            assert_eq!(scn.approaches[i].arrivals[k], want as f64, "approach {} at {bin}", i + 1);
        }
    }
    // What it could not use is said, not guessed: the paper's intersection has no phase 5,
    // so the log's timing is not recorded.
    let err = stderr(&out);
    assert!(err.contains("times phase 5") && err.contains("no timing as operated recorded"), "{err}");
    assert!(scn.field.is_none());
    assert!(err.contains("detector(s) 3, 9, 18, 24, 42, 58, 59 fire"), "{err}");
    assert!(err.contains("approach 4 has no detector in the map: its demand is zero"), "{err}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("imp/import_report.json")).unwrap()).unwrap();
    assert_eq!(report["exact_duplicates_dropped"], 4);
    assert_eq!(report["codes_outside_enumeration"]["305"], 49);
    assert_eq!(report["incomplete_periods"].as_array().unwrap().len(), 0);
}

/// The same log as CSV, in the atspm package's column names, and as Parquet written by sifrc:
/// the same counts.
#[test]
fn csv_form_of_the_sample_gives_the_same_counts() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("log.csv");
    let csv_log = Box::new(CsvLog::create(&csv).unwrap());
    write_all(csv_log, &mut sample_events().into_iter()).unwrap();
    let out = import(dir.path(), &csv, &sample("detector_map.toml"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(imported(dir.path()), recorded());
    let parquet = dir.path().join("log.parquet");
    let parquet_log = Box::new(ParquetLog::create(&parquet).unwrap());
    write_all(parquet_log, &mut sample_events().into_iter()).unwrap();
    let out = import(dir.path(), &parquet, &sample("detector_map.toml"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(imported(dir.path()), recorded());
}

fn sample_events() -> Vec<sifrc::ingest::eventlog::Event> {
    let mut events = Vec::new();
    sifrc::ingest::eventlog::read(&sample("sample_slice.parquet"), &mut |e, _| {
        events.push(e);
        Ok(())
    })
    .unwrap();
    events
}

const MAP: &str =
    "controller = 7\n[detectors]\n1 = { approach = 1, movement = \"all\", role = \"advance\" }\n\
                   2 = { approach = 2, movement = \"left\", role = \"stop-bar\" }\n\
                   3 = { approach = 2, movement = \"through\", role = \"stop-bar\" }\n";

/// A small log under `MAP`: `rows` of "time,controller,code,param" with a UDOT-style header.
fn small(dir: &Path, rows: &[&str], map: &str, extra: &[&str]) -> Output {
    let log = dir.join("log.csv");
    std::fs::write(&log, format!("SignalID,Timestamp,EventCode,EventParam\n{}\n", rows.join("\n"))).unwrap();
    std::fs::write(dir.join("map.toml"), map).unwrap();
    import(dir, &log, &dir.join("map.toml"), extra)
}

/// Events of controller 7 every `step_s` over `[from, to)` seconds after 08:00: detector
/// `det` on.
fn pulses(from: u32, to: u32, step_s: u32, det: u32) -> Vec<String> {
    (from..to)
        .step_by(step_s as usize)
        .map(|s| format!("7,2024-05-01 {:02}:{:02}:{:02}.5,82,{det}", 8 + s / 3600, s / 60 % 60, s % 60))
        .collect()
}

fn refuses(out: &Output, expect: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "mentions {e:?}: {err}");
    }
}

#[test]
fn small_log_counts_per_approach_and_movement() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = pulses(0, 1800, 10, 1); // 90 a period on approach 1
    rows.extend(pulses(1, 1800, 20, 2)); // 45 lefts a period on approach 2
    rows.extend(pulses(2, 1800, 5, 3)); // 180 throughs
    rows.sort_by_key(|r| r[2..].to_string());
    rows.push("9,2024-05-01 08:29:59.9,82,1".into()); // another controller
    let out = small(dir.path(), &rows.iter().map(String::as_str).collect::<Vec<_>>(), MAP, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scn = scenario(dir.path());
    assert_eq!((scn.start_min, scn.periods), (8 * 60, 2));
    assert_eq!(scn.approaches[0].arrivals, vec![90.0, 90.0]);
    assert_eq!(scn.approaches[1].arrivals, vec![225.0, 225.0]);
    // Approach 2's stop-bar detectors tell lefts from throughs: 45 of 225.
    assert_eq!(
        (scn.approaches[1].left[0], scn.approaches[1].through[0], scn.approaches[1].right[0]),
        (0.2, 0.8, 0.0)
    );
    let report = std::fs::read_to_string(dir.path().join("imp/import_report.json")).unwrap();
    assert!(report.contains("\"9\": 1"), "the other controller's event is counted in the report: {report}");
}

#[test]
fn malformed_logs() {
    let ok = "7,2024-05-01 08:00:00.0,82,1";
    let cases: &[(&[&str], &[&str])] = &[
        (&["7,2024-13-01 08:00:00.0,82,1"], &["log.csv:2:", "timestamp '2024-13-01 08:00:00.0'"]),
        (&[ok, "7,yesterday,82,1"], &["log.csv:3:", "timestamp 'yesterday'"]),
        (&[ok, "7,2024-05-01 08:00:01.0,eightytwo,1"], &["log.csv:3:", "code 'eightytwo' is not an integer"]),
        (&[ok, "7,2024-05-01 08:00:01.0,-82,1"], &["log.csv: line 3:", "may be negative"]),
        (
            &["7,2024-05-01 08:00:05.0,82,1", ok],
            &["log.csv: line 3:", "earlier than the one before it", "time order"],
        ),
        (&[ok, "7,2024-05-01 08:00:01.0"], &["log.csv:3:", "no code"]),
    ];
    for (rows, expect) in cases {
        let dir = tempfile::tempdir().unwrap();
        refuses(&small(dir.path(), rows, MAP, &[]), expect);
        assert!(!dir.path().join("imp").exists(), "nothing written for {rows:?}");
    }
    // No header naming the columns.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("log.csv"), "a,b,c,d\n1,2,3,4\n").unwrap();
    std::fs::write(dir.path().join("map.toml"), MAP).unwrap();
    refuses(
        &import(dir.path(), &dir.path().join("log.csv"), &dir.path().join("map.toml"), &[]),
        &["header", "timestamp column"],
    );
    // Two controllers and a map that names none.
    let dir = tempfile::tempdir().unwrap();
    let map = MAP.replace("controller = 7\n", "");
    refuses(&small(dir.path(), &[ok, "8,2024-05-01 08:00:01.0,82,1"], &map, &[]), &["controller", "8"]);
    // The map's controller is not in the log.
    let dir = tempfile::tempdir().unwrap();
    refuses(&small(dir.path(), &["5,2024-05-01 08:00:01.0,82,1"], MAP, &[]), &["no event of controller 7"]);
    // A map entry that names no approach.
    let dir = tempfile::tempdir().unwrap();
    let map = MAP.replace("approach = 1,", "approach = 5,");
    refuses(&small(dir.path(), &[ok], &map, &[]), &["map.toml", "detectors.1.approach"]);
}

#[test]
fn unknown_codes_and_unmapped_detectors_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = pulses(0, 900, 10, 1);
    rows.push("7,2024-05-01 08:14:59.9,999,3".into());
    rows.push("7,2024-05-01 08:14:59.9,82,44".into());
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let out = small(dir.path(), &rows, MAP, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("detector(s) 44 fire (1 of 91 detector-on events) but are not in the map"), "{err}");
    assert!(err.contains("mapped detector(s) 2, 3 never turned on"), "{err}");
    let report = std::fs::read_to_string(dir.path().join("imp/import_report.json")).unwrap();
    assert!(report.contains("\"999\": 1"), "{report}");
    // --strict makes the warnings an error.
    let dir = tempfile::tempdir().unwrap();
    refuses(&small(dir.path(), &rows, MAP, &["--strict"]), &["--strict", "detector(s) 44"]);
}

#[test]
fn gaps_are_scaled_kept_or_refused() {
    // 08:00-08:30 every 10 s, but nothing from 08:05 to 08:10 (a 5-minute gap, over the 300-s
    // default only if longer: make it 08:04:50 .. 08:10:00).
    let mut rows = pulses(0, 290, 10, 1);
    rows.extend(pulses(600, 1800, 10, 1));
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    let out = small(dir.path(), &rows, MAP, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("1 gap(s) of more than 300 s"), "{}", stderr(&out));
    // 59 events in the first period over the 600.5 s it covers: scaled to 900 s.
    let scn = scenario(dir.path());
    let covered: f64 = 900.0 - (600.5 - 280.5);
    assert!((scn.approaches[0].arrivals[0] - (59.0 * 900.0 / covered * 1e4).round() / 1e4).abs() < 1e-9);
    assert_eq!(scn.approaches[0].arrivals[1], 90.0);
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(small(dir.path(), &rows, MAP, &["--gaps", "keep"]).status.code(), Some(0));
    assert_eq!(scenario(dir.path()).approaches[0].arrivals[0], 59.0);
    let dir = tempfile::tempdir().unwrap();
    refuses(&small(dir.path(), &rows, MAP, &["--gaps", "fail"]), &["08:00:00", "covered", "--gaps fail"]);
    // A whole period without data cannot be scaled.
    let mut rows = pulses(0, 600, 10, 1);
    rows.extend(pulses(2000, 2700, 10, 1));
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    let dir = tempfile::tempdir().unwrap();
    refuses(&small(dir.path(), &rows, MAP, &[]), &["08:15:00", "no data at all", "--gaps keep"]);
}

#[test]
fn turning_movement_counts() {
    let dir = tempfile::tempdir().unwrap();
    let csv = "start,N_left,N_thru,N_right,EB_L,EB_T,EB_R,3_left,3_through,3_right,W_U,peds\n\
               07:00,10,80,10,5,40,5,0,0,0,1,4\n\
               07:15,20,60,20,6,48,6,0,0,0,2,3\n\
               07:30,10,90,0,4,32,4,0,0,0,3,0\n";
    std::fs::write(dir.path().join("tmc.csv"), csv).unwrap();
    let out = sifrc(&["import", "counts", "tmc.csv", "--out", "imp"], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("peds"), "the skipped column is named: {}", stderr(&out));
    let scn = scenario(dir.path());
    assert_eq!((scn.start_min, scn.period_s, scn.periods), (7 * 60, 900, 3));
    assert_eq!(scn.approaches[0].arrivals, vec![100.0, 100.0, 100.0]);
    assert_eq!(scn.approaches[0].left, vec![0.1, 0.2, 0.1]);
    assert_eq!(scn.approaches[0].right, vec![0.1, 0.2, 0.0]);
    // EB comes from the west leg (approach 4), and so do the W U-turns (as lefts).
    assert_eq!(scn.approaches[3].arrivals, vec![51.0, 62.0, 43.0]);
    assert_eq!(scn.approaches[3].left[0], 0.1176);
    // An approach with no vehicles keeps the template's shares.
    assert_eq!(scn.approaches[2].arrivals, vec![0.0; 3]);
    assert_eq!(scn.approaches[2].left[0], sifrc::model::scenario::Scenario::builtin().approaches[2].left[0]);

    let bad: &[(&str, &[&str])] = &[
        ("start,N_left\n07:00,1\n07:15,2\n07:45,3\n", &["tmc.csv:4:", "evenly spaced"]),
        ("start,N_left\n07:00,1\n07:15,-2\n", &["tmc.csv:3:", "N_left", "'-2' is not a count"]),
        ("start,N_left,N_sideways\n07:00,1,1\n07:15,2,2\n", &["tmc.csv:1:", "N_sideways"]),
        ("start,N_left\n07:00,1\n", &["tmc.csv:2:", "one row"]),
        ("start,N_left\n7 am,1\n07:15,2\n", &["tmc.csv:2:", "'7 am'"]),
    ];
    for (text, expect) in bad {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("tmc.csv"), text).unwrap();
        refuses(&sifrc(&["import", "counts", "tmc.csv", "--out", "imp"], dir.path()), expect);
    }
}

/// A template's intersection (phasing, lanes, bays, left treatments) survives the import.
#[test]
fn the_imported_scenario_keeps_the_templates_intersection() {
    let dir = tempfile::tempdir().unwrap();
    let csv =
        "start,N_left,N_thru,N_right,S_left,S_thru,S_right,E_left,E_thru,E_right,W_left,W_thru,W_right\n\
               07:00,10,80,10,8,70,12,6,30,4,5,30,5\n\
               07:15,12,90,8,9,72,9,5,31,4,6,28,6\n";
    std::fs::write(dir.path().join("tmc.csv"), csv).unwrap();
    let protected = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/abshar-protected.toml");
    let args = ["import", "counts", "tmc.csv", "-c", protected.to_str().unwrap(), "--out", "imp"];
    let out = sifrc(&args, dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scn = scenario(dir.path());
    let template = sifrc::model::scenario::Scenario::load(&protected).unwrap();
    assert_eq!(scn.intersection, template.intersection);
    assert_eq!(scn.approaches[0].arrivals, vec![100.0, 110.0]);
    // It can be timed and simulated, each phase's green in its own column.
    let out = sifrc(&["phasing", "-c", "imp/scenario.toml", "--out", "ph"], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = sifrc(&["simulate", "-c", "imp/scenario.toml", "--backend", "cpu", "--out", "sim"], dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let periods = std::fs::read_to_string(dir.path().join("sim/periods.csv")).unwrap();
    assert!(periods.starts_with("period,clock,green_p1_s,green_p2_s,green_p4_s,green_p5_s,"), "{periods}");
}

/// The real sample imported on its own intersection: three legs, phases 2, 5, 6 and 8.
#[test]
fn the_sample_imports_on_its_controllers_phasing() {
    let dir = tempfile::tempdir().unwrap();
    let template = sample("intersection.toml");
    let extra = ["-c", template.to_str().unwrap()];
    let out = import(dir.path(), &sample("sample_slice.parquet"), &sample("detector_map.toml"), &extra);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scn = scenario(dir.path());
    let x = &scn.intersection;
    assert!(x.legs[3].lanes.is_absent() && x.legs[3].through_phase.is_none());
    assert_eq!(x.phasing.places().map(|(p, _)| p).collect::<Vec<_>>(), [2, 6, 5, 8]);
    assert_eq!(scn.approaches[3].arrivals, vec![0.0; 4]);
    let out = sifrc(&["phasing", "-c", "imp/scenario.toml", "--out", "ph"], dir.path());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout.contains("W: no leg") && stdout.contains("ring 2: 6 5 | 8"), "{stdout}");
    let plan: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("ph/plan.json")).unwrap()).unwrap();
    let green: Vec<u64> = plan["green_s"].as_array().unwrap().iter().map(|g| g.as_u64().unwrap()).collect();
    // Side 1: ring 1's lone phase 2 as long as ring 2's 5 and 6 with their change intervals.
    assert_eq!(green[1] + 6, green[4] + green[5] + 12);
    assert_eq!(green[0] + green[2] + green[3] + green[6], 0);
    // The hour runs on its own phasing under every plan method and both in-plant controllers
    // (phase 8 alone on side 2).
    let args =
        ["compare", "-c", "imp/scenario.toml", "--backend", "cpu", "--internal-reps", "2", "--out", "cmp"];
    let out = sifrc(&args, dir.path());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let compare = std::fs::read_to_string(dir.path().join("cmp/compare.csv")).unwrap();
    let methods: Vec<&str> = compare.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    let expect = ["fixed", "pretimed", "segmented", "realtime", "actuated", "max-pressure", "realtime-cycle"];
    assert_eq!(methods, expect);
}

/// Import the real sample, build a small rule base for it, and compare every method on it.
#[test]
fn sample_through_rulebase_and_compare() {
    let dir = tempfile::tempdir().unwrap();
    let out = import(dir.path(), &sample("sample_slice.parquet"), &sample("detector_map.toml"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let run = |args: &[&str]| {
        let out = sifrc(args, dir.path());
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
    };
    run(&["rulebase", "--config", "imp/scenario.toml", "--reps", "2", "--backend", "cpu", "--out", "rb.csv"]);
    run(&[
        "compare",
        "--config",
        "imp/scenario.toml",
        "--rules",
        "rb.csv",
        "--backend",
        "cpu",
        "--internal-reps",
        "2",
        "--cycles",
        "60:120:30",
        "--out",
        "cmp",
    ]);
    let compare = std::fs::read_to_string(dir.path().join("cmp/compare.csv")).unwrap();
    for method in
        ["fixed", "pretimed", "segmented", "fuzzy", "realtime", "fuzzy-real", "actuated", "max-pressure"]
    {
        assert!(compare.lines().any(|l| l.starts_with(&format!("{method},"))), "{method} in {compare}");
    }
}

/// The sample by NEMA phase, from the controller's own detector configuration (phase and
/// function per detector): the same counts, the same demand per approach, its four phases and
/// three legs, and the timing it operated.
#[test]
fn the_sample_imports_by_nema_phase_from_its_own_configuration() {
    let template = sample("intersection.toml");
    let extra = ["-c", template.to_str().unwrap()];
    let by_hand = tempfile::tempdir().unwrap();
    let out = import(by_hand.path(), &sample("sample_slice.parquet"), &sample("detector_map.toml"), &extra);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let dir = tempfile::tempdir().unwrap();
    let out = import(dir.path(), &sample("sample_slice.parquet"), &sample("sample_config.csv"), &extra);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(imported(dir.path()), recorded());
    let (scn, hand) = (scenario(dir.path()), scenario(by_hand.path()));
    for i in 0..4 {
        assert_eq!(scn.approaches[i].arrivals, hand.approaches[i].arrivals, "approach {}", i + 1);
    }
    assert_eq!(scn.intersection, hand.intersection);
    assert_eq!(scn.intersection.phasing.places().map(|(p, _)| p).collect::<Vec<_>>(), [2, 6, 5, 8]);
    // Phase 5's detector sits in the left bay, phase 2's in the through lanes: the north
    // approach's turns are counted, not assumed.
    let rows = std::fs::read_to_string(dir.path().join("imp/counts.csv")).unwrap();
    assert!(rows.lines().any(|l| l.contains(",15,") && l.ends_with(",1,left,advance,5,true")), "{rows}");
    assert!(rows.lines().any(|l| l.contains(",2,") && l.ends_with(",1,through,advance,2,true")), "{rows}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("imp/import_report.json")).unwrap()).unwrap();
    let phases: Vec<u64> =
        report["phases"].as_array().unwrap().iter().map(|p| p["phase"].as_u64().unwrap()).collect();
    assert_eq!(phases, [2, 5, 6, 8]);
    assert!(scn.field.is_some() && hand.field == scn.field);
}

/// Per phase, the seconds (from 12:00, rounded down) the log's own phase events show it
/// green: from begin green (1) to begin yellow (8), or from the log's start or to its end.
fn logged_green_seconds() -> BTreeMap<u32, Vec<u32>> {
    let start_ms = sample_events()[0].ms / 3_600_000 * 3_600_000;
    let second = |ms: i64| ((ms - start_ms) / 1000) as u32;
    let (mut open, mut out) = (BTreeMap::new(), BTreeMap::<u32, Vec<u32>>::new());
    for e in sample_events() {
        let phase = e.param as u32;
        match e.code {
            1 => _ = open.insert(phase, second(e.ms)),
            8 => {
                let from = open.remove(&phase).unwrap_or(0);
                out.entry(phase).or_default().extend(from..second(e.ms));
            }
            _ => {}
        }
    }
    for (phase, from) in open {
        out.entry(phase).or_default().extend(from..3600);
    }
    out
}

#[test]
fn field_replays_the_logged_greens_second_for_second() {
    let dir = tempfile::tempdir().unwrap();
    let template = sample("intersection.toml");
    let extra = ["-c", template.to_str().unwrap()];
    let out = import(dir.path(), &sample("sample_slice.parquet"), &sample("sample_config.csv"), &extra);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let scn = scenario(dir.path());
    let arrivals = sifrc::model::arrivals::generate_day(&scn, 1);
    let mut plant = DayPlant::new(&scn, &arrivals);
    let mut shown = BTreeMap::<u32, Vec<u32>>::new();
    for k in 0..scn.periods as u32 {
        // One job per second of the period: what each second adds to the greens shown.
        let mut batch = Batch::new(scn.plant_params());
        plant.push_job(&mut batch, &scn.fixed_plan(), Mode::Field);
        let job = batch.jobs.pop().unwrap();
        for horizon in 1..=scn.period_s {
            batch.jobs.push(Job { horizon, ..job });
        }
        let results = CpuBackend::default().run(&batch).unwrap();
        let mut before = [0; PHASES];
        for (t, r) in results.iter().enumerate() {
            for (q, (now, then)) in r.green.iter().zip(before).enumerate() {
                if *now > then {
                    shown.entry(q as u32 + 1).or_default().push(k * scn.period_s + t as u32);
                }
            }
            before = r.green;
        }
        plant.absorb(results.last().unwrap());
    }
    let logged = logged_green_seconds();
    assert_eq!(logged.keys().collect::<Vec<_>>(), [&2, &5, &6, &8]);
    assert_eq!(shown, logged);
}

#[test]
fn field_needs_a_recorded_timing() {
    let dir = tempfile::tempdir().unwrap();
    let out = sifrc(&["compare", "--methods", "field", "--backend", "cpu", "--out", "cmp"], dir.path());
    refuses(&out, &["method field", "records none", "import atspm"]);
}

/// Phase events out of order, a phase the intersection lacks, greens the phasing forbids,
/// detectors on a phase the intersection lacks: one-line errors, nothing written.
#[test]
fn phase_events_and_phase_maps_that_contradict_the_intersection() {
    let ok = "7,2024-05-01 08:00:00.0,82,1";
    let at = |s: u32, code: u32, phase: u32| format!("7,2024-05-01 08:00:{s:02}.0,{code},{phase}");
    let twice = [ok.to_string(), at(1, 1, 2), at(5, 1, 2)];
    let lacking = [ok.to_string(), at(1, 1, 5), at(9, 8, 5)];
    let across = [ok.to_string(), at(1, 1, 2), at(3, 1, 4), at(9, 8, 2), at(9, 8, 4)];
    let yellow_first = [ok.to_string(), at(1, 1, 2), at(5, 10, 2)];
    let cases: [(&[String], &[&str]); 4] = [
        (&twice, &["log.csv: line 4:", "phase 2: begin green (1)", "while green", "out of order"]),
        (&yellow_first, &["line 4:", "begin red clearance (10)", "while green", "out of order"]),
        (
            &lacking,
            &[
                "log.csv: phase events:",
                "times phase 5",
                "lacks (its phases: 2, 4, 6, 8)",
                "contradicts the map",
            ],
        ),
        (
            &across,
            &[
                "log.csv: phase events:",
                "phases 2 and 4 are green together at 3 s",
                "contradicts the phasing",
            ],
        ),
    ];
    // Under a map by phase the log must fit the intersection's phasing.
    let by_phase = "controller = 7\n[detectors]\n1 = { phase = 2, function = \"Advance\" }\n";
    for (rows, expect) in cases {
        let dir = tempfile::tempdir().unwrap();
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        refuses(&small(dir.path(), &rows, by_phase, &[]), expect);
        assert!(!dir.path().join("imp").exists(), "nothing written for {rows:?}");
    }
    // Under a map by approach the counts stand without the timing.
    let dir = tempfile::tempdir().unwrap();
    let out = small(dir.path(), &across.iter().map(String::as_str).collect::<Vec<_>>(), MAP, &[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("green together at 3 s") && stderr(&out).contains("no timing as operated"));
    assert!(scenario(dir.path()).field.is_none());
    // Detectors given by a phase the intersection lacks, in a map and in a configuration.
    let dir = tempfile::tempdir().unwrap();
    let map = "[detectors]\n1 = { phase = 5, function = \"Advance\" }\n";
    refuses(&small(dir.path(), &[ok], map, &[]), &["map.toml: detectors.1.phase", "phase 5 is not a phase"]);
    let config = dir.path().join("config.csv");
    std::fs::write(&config, "DeviceId,Phase,Parameter,Function\n7,2,1,Advance\n7,3,2,stop bar count\n")
        .unwrap();
    refuses(
        &import(dir.path(), &dir.path().join("log.csv"), &config, &[]),
        &["config.csv: line 3:", "detector 2: phase 3 is not a phase"],
    );
    std::fs::write(&config, "DeviceId,Phase,Parameter,Function\n7,2,1,Loop\n").unwrap();
    refuses(&import(dir.path(), &dir.path().join("log.csv"), &config, &[]), &["line 2:", "function 'Loop'"]);
}
