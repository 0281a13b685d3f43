//! Shards (`--shard I/N`) and `sifrc merge`, on one machine: merged shards are the outputs of
//! the same command run whole (byte for byte, compute times aside), a rerun of a shard writes
//! the same part, a killed shard resumes to it, merge refuses every bad set, and the shard
//! numbers come from Slurm's variables as they should.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use sifrc::shard::{Shard, Units};

const RULES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/rulebase-abshar.csv");

/// Two demand levels and two fault settings of five days: 20 units, every kind of method, each
/// day measured as an event log too.
fn sweep_args() -> Vec<&'static str> {
    vec![
        "sweep",
        "--config",
        "small.toml",
        "--days",
        "5",
        "--demand-scale",
        "0.9:1.1:0.2",
        "--faults",
        "none;drop=0.2",
        "--methods",
        "fixed,pretimed,realtime,fuzzy-real,actuated,max-pressure",
        "--rules",
        RULES,
        "--internal-reps",
        "1",
        "--backend",
        "cpu",
        "--atspm",
    ]
}

const RULEBASE: &[&str] = &["rulebase", "--config", "small.toml", "--reps", "1", "--backend", "cpu"];

fn sifrc(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap()
}

fn ok(args: &[&str], dir: &Path) {
    let out = sifrc(args, dir);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// The one-line error of `args`, which must exit 2 and write no `--out`.
fn refused(args: &[&str], dir: &Path, out: &str) -> String {
    let o = sifrc(args, dir);
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!dir.join(out).exists(), "{args:?} wrote {out}");
    err
}

fn with(args: &[&str], extra: &[&str]) -> Vec<String> {
    args.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn shards(args: &[&str], count: usize, set: &str, dir: &Path) {
    for i in 0..count {
        ok(&strs(&with(args, &["--shard", &format!("{i}/{count}"), "--out", set])), dir);
    }
}

#[test]
fn merged_sweep_shards_are_the_single_machine_outputs() {
    let dir = common::small_scenario_dir();
    let d = dir.path();
    let sweep = sweep_args();
    ok(&strs(&with(&sweep, &["--out", "single"])), d);
    // 20 units in 3 shards of 7, 7 and 6, each with days of every level; each on another CPU
    // plant or thread count, as the nodes of a cluster may be.
    let plants = [("SIFRC_CPU_KERNEL", "auto"), ("SIFRC_CPU_KERNEL", "scalar"), ("RAYON_NUM_THREADS", "1")];
    for (i, (var, value)) in plants.into_iter().enumerate() {
        let args = with(&sweep, &["--shard", &format!("{i}/3"), "--out", "set"]);
        let out = Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args(&args)
            .env(var, value)
            .current_dir(d)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    ok(&["merge", "set", "--out", "merged"], d);
    assert_eq!(std::fs::read_dir(d.join("merged")).unwrap().count(), 8);
    common::assert_same_outputs(&d.join("merged"), &d.join("single"));
    // The files without compute times are equal byte for byte, manifest included.
    for name in ["report.html", "delay_vs_demand.svg", "manifest.json"] {
        assert_eq!(
            std::fs::read(d.join("single").join(name)).unwrap(),
            std::fs::read(d.join("merged").join(name)).unwrap()
        );
    }
    // The shard folders may be named one by one, in any order.
    ok(&["merge", "set/shard-2-of-3", "set/shard-0-of-3", "set/shard-1-of-3", "--out", "again"], d);
    common::assert_same_outputs(&d.join("again"), &d.join("single"));
}

#[test]
fn merged_rule_base_shards_are_the_single_machine_table() {
    let dir = common::small_scenario_dir();
    let d = dir.path();
    // The same relative --out from two folders: the header names it.
    for sub in ["one", "merged"] {
        std::fs::create_dir(d.join(sub)).unwrap();
        std::fs::copy(common::SMALL_SCENARIO, d.join(sub).join("small.toml")).unwrap();
    }
    ok(&strs(&with(RULEBASE, &["--out", "rules.csv"])), &d.join("one"));
    // Tasks may differ in what does not change results: shard 2 in batches of 7 states.
    for i in 0..4 {
        let chunk = if i == 2 { "7" } else { "25" };
        let args = with(RULEBASE, &["--chunk", chunk, "--shard", &format!("{i}/4"), "--out", "../set"]);
        ok(&strs(&args), &d.join("merged"));
    }
    ok(&["merge", "../set", "--out", "rules.csv"], &d.join("merged"));
    let single = std::fs::read(d.join("one/rules.csv")).unwrap();
    assert_eq!(std::fs::read(d.join("merged/rules.csv")).unwrap(), single);
    assert_eq!(String::from_utf8(single).unwrap().lines().filter(|l| !l.starts_with('#')).count(), 1 + 625);
}

/// The bytes of every file of a shard folder but run.json (where and how long it ran).
fn shard_bytes(folder: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "run.json")
        .map(|n| (n.clone(), std::fs::read(folder.join(&n)).unwrap()))
        .collect()
}

#[test]
fn a_rerun_shard_writes_the_same_bytes_and_a_killed_one_resumes_to_them() {
    let dir = common::small_scenario_dir();
    let d = dir.path();
    let args = with(&sweep_args(), &["--shard", "1/2"]);
    let t = Instant::now();
    ok(&strs(&with(&strs(&args), &["--out", "first"])), d);
    let took = t.elapsed();
    let first = shard_bytes(&d.join("first/shard-1-of-2"));
    assert_eq!(first.keys().collect::<Vec<_>>(), ["manifest.json", "part.jsonl"]);
    ok(&strs(&with(&strs(&args), &["--out", "first"])), d);
    assert_eq!(shard_bytes(&d.join("first/shard-1-of-2")), first, "a rerun into the same place");

    // Killed at growing moments and resumed each time (as a requeued task is), until it ends.
    let resumed = with(&strs(&args), &["--out", "resumed", "--resume"]);
    let mut kills = 0;
    for k in 1.. {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args(&resumed)
            .current_dir(d)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let at = Instant::now();
        let after = took.mul_f64(0.15 * k as f64);
        let finished = loop {
            if let Some(status) = child.try_wait().unwrap() {
                assert!(status.success());
                break true;
            }
            if at.elapsed() >= after {
                break false;
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        if finished {
            break;
        }
        let _ = child.kill();
        let _ = child.wait();
        kills += 1;
        assert!(kills < 40, "never finished");
    }
    assert!(kills >= 1, "never killed before it finished");
    assert_eq!(shard_bytes(&d.join("resumed/shard-1-of-2")), first, "after {kills} kills");
}

/// A good set of 3 shards in `set`, and a copy of it made bad by `spoil` in `bad`.
fn spoiled(d: &Path, spoil: impl Fn(&Path)) {
    let _ = std::fs::remove_dir_all(d.join("bad"));
    copy_dir(&d.join("set"), &d.join("bad"));
    spoil(&d.join("bad"));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.path().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn edit(path: &Path, f: impl Fn(String) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(text)).unwrap();
}

#[test]
fn merge_refuses_every_bad_set() {
    let dir = common::small_scenario_dir();
    let d = dir.path();
    let sweep = sweep_args();
    shards(&sweep, 3, "set", d);
    // A shard of another seed, of another count, without the ATSPM measures, of a rule base,
    // and a whole output.
    ok(&strs(&with(&sweep, &["--seed", "2", "--shard", "1/3", "--out", "seed2"])), d);
    ok(&strs(&with(&sweep, &["--shard", "0/4", "--out", "four"])), d);
    ok(&strs(&with(RULEBASE, &["--shard", "1/3", "--out", "rules"])), d);
    ok(&strs(&with(&sweep, &["--out", "whole"])), d);
    let plain: Vec<&str> = sweep.iter().copied().filter(|&a| a != "--atspm").collect();
    ok(&strs(&with(&plain, &["--shard", "1/3", "--out", "plain"])), d);
    let merge = |dirs: &[&str]| refused(&[&["merge"], dirs, &["--out", "merged"]].concat(), d, "merged");

    let err = merge(&["set/shard-0-of-3", "set/shard-2-of-3"]);
    assert!(err.contains("missing shard 1 of 3"), "{err}");
    let err = merge(&["set", "set/shard-1-of-3"]);
    assert!(err.contains("shard 1/3 given twice"), "{err}");
    let err = merge(&["set/shard-0-of-3", "seed2/shard-1-of-3", "set/shard-2-of-3"]);
    assert!(
        err.contains("shards of different runs") && err.contains("seed 1") && err.contains("seed 2"),
        "{err}"
    );
    let err = merge(&["set/shard-0-of-3", "plain/shard-1-of-3", "set/shard-2-of-3"]);
    assert!(err.contains("shards of different runs") && err.contains("ATSPM measures"), "{err}");
    let err = merge(&["set/shard-0-of-3", "four/shard-0-of-4"]);
    assert!(err.contains("3 and 4 shards"), "{err}");
    let err = merge(&["set/shard-0-of-3", "rules/shard-1-of-3"]);
    assert!(err.contains("commands sweep and rulebase"), "{err}");
    let err = merge(&["whole"]);
    assert!(err.contains("whole/manifest.json: shard: not a shard"), "{err}");
    std::fs::create_dir(d.join("empty")).unwrap();
    let err = merge(&["empty"]);
    assert!(err.contains("empty: not a shard folder"), "{err}");

    // Another version.
    spoiled(d, |b| {
        edit(&b.join("shard-1-of-3/manifest.json"), |t| t.replace("\"version\": \"", "\"version\": \"9."))
    });
    let err = merge(&["bad"]);
    assert!(err.contains("shard-1-of-3/manifest.json: version: written by sifrc 9."), "{err}");
    // A part cut short (a copy that did not finish), or changed.
    spoiled(d, |b| edit(&b.join("shard-2-of-3/part.jsonl"), |t| t[..t.len() / 2].to_string()));
    let err = merge(&["bad"]);
    assert!(err.contains("shard-2-of-3/part.jsonl: truncated"), "{err}");
    spoiled(d, |b| edit(&b.join("shard-0-of-3/part.jsonl"), |t| t.replacen("\"day\":1", "\"day\":2", 1)));
    let err = merge(&["bad"]);
    assert!(err.contains("shard-0-of-3/part.jsonl") && err.contains("changed since it was written"), "{err}");
    // A manifest that claims other units, and a run.json without every compute time.
    spoiled(d, |b| {
        edit(&b.join("shard-1-of-3/manifest.json"), |t| t.replacen("\"units\": 7", "\"units\": 6", 1))
    });
    let err = merge(&["bad"]);
    assert!(err.contains("shard-1-of-3/manifest.json: units"), "{err}");
    spoiled(d, |b| edit(&b.join("shard-1-of-3/run.json"), |t| t.replacen(",\n", ",\n    1e400,\n", 1)));
    let err = merge(&["bad"]);
    assert!(err.contains("shard-1-of-3/run.json"), "{err}");
    spoiled(d, |b| std::fs::remove_file(b.join("shard-1-of-3/run.json")).unwrap());
    let err = merge(&["bad"]);
    assert!(err.contains("shard-1-of-3/run.json"), "{err}");
    // The scenario changed since the shards ran.
    edit(&d.join("small.toml"), |t| t.replacen("name = \"small\"", "name = \"smaller\"", 1));
    let err = merge(&["set"]);
    assert!(err.contains("has a scenario or rule base changed"), "{err}");
}

#[test]
fn a_task_that_took_its_count_from_a_lone_resubmission_is_refused() {
    let dir = common::small_scenario_dir();
    let d = dir.path();
    ok(&strs(&with(RULEBASE, &["--shard", "0/4", "--out", "set"])), d);
    // What `--shard slurm` gives a task resubmitted alone (`sbatch --array=2`): shard 0 of 1.
    let args = with(RULEBASE, &["--shard", "slurm", "--out", "set"]);
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc"))
        .args(&args)
        .current_dir(d)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_MIN", "2")
        .env("SLURM_ARRAY_TASK_MAX", "2")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("holds shards of 4") && err.contains("--shard slurm/4"), "{err}");
    assert!(!d.join("set/shard-0-of-1").exists());
}

/// Slurm's variables, as `Shard::parse` reads them.
fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
    move |k: &str| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
}

#[test]
fn shard_numbers_come_from_the_job_array() {
    let array = &[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "3")];
    assert_eq!(Shard::parse("slurm", env(array)).unwrap(), Shard { index: 2, count: 4 });
    assert_eq!(Shard::parse("slurm/8", env(array)).unwrap(), Shard { index: 2, count: 8 });
    // An array from 1, and one with a step.
    let from_one =
        &[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_MAX", "4")];
    assert_eq!(Shard::parse("slurm", env(from_one)).unwrap(), Shard { index: 0, count: 4 });
    let stepped = &[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_MIN", "0"),
        ("SLURM_ARRAY_TASK_MAX", "6"),
        ("SLURM_ARRAY_TASK_STEP", "2"),
    ];
    assert_eq!(Shard::parse("slurm", env(stepped)).unwrap(), Shard { index: 2, count: 4 });
    // Not in the array, beyond the given count, not a number, no array at all.
    let outside =
        &[("SLURM_ARRAY_TASK_ID", "7"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "3")];
    assert!(Shard::parse("slurm", env(outside)).unwrap_err().to_string().contains("not in the array 0-3"));
    assert!(Shard::parse("slurm/4", env(outside)).unwrap_err().to_string().contains("shard 7 of 4"));
    let garbled =
        &[("SLURM_ARRAY_TASK_ID", "two"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "3")];
    assert!(Shard::parse("slurm", env(garbled))
        .unwrap_err()
        .to_string()
        .contains("'two' is not a whole number"));
    assert!(Shard::parse("slurm", env(&[]))
        .unwrap_err()
        .to_string()
        .contains("SLURM_ARRAY_TASK_ID is not set"));
    assert_eq!(Shard::parse("3/5", env(&[])).unwrap(), Shard { index: 3, count: 5 });
}

#[test]
fn the_shards_of_a_command_do_each_unit_once() {
    for total in 1..60 {
        for count in 1..=total {
            let mut seen = vec![0; total];
            let mut sizes = Vec::new();
            for index in 0..count {
                let units = Shard { index, count }.units(total, "units").unwrap();
                units.iter().for_each(|u| seen[u] += 1);
                sizes.push(units.len());
            }
            assert!(seen.iter().all(|&n| n == 1), "{count} shards of {total}: {seen:?}");
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1, "{sizes:?}");
        }
        let err = Shard { index: 0, count: total + 1 }.units(total, "units").unwrap_err();
        assert!(err.to_string().contains(&format!("for only {total} units")), "{err}");
    }
}

#[test]
fn a_shards_units_within_a_level_are_its_days_there() {
    for (first, step, end) in [(0, 1, 20), (2, 3, 20), (5, 7, 40), (6, 4, 7), (0, 5, 3)] {
        let units = Units { first, step, end };
        for start in 0..end + 3 {
            for stop in start..end + 5 {
                let expected: Vec<usize> =
                    units.iter().filter(|u| (start..stop).contains(u)).map(|u| u - start).collect();
                assert_eq!(
                    units.within(start..stop).iter().collect::<Vec<_>>(),
                    expected,
                    "{units:?} in {start}..{stop}"
                );
            }
        }
    }
}
