//! Killed runs: a sweep and a rule-base build killed at random moments and resumed give the
//! outputs of an uninterrupted run (compute times aside); a kill while the outputs are being
//! put in place leaves the old outputs or the new, never a mix; a second run into a locked
//! --out fails at once, naming the holder.

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SWEEP: &[&str] = &[
    "sweep",
    "--days",
    "8",
    "--internal-reps",
    "2",
    "--methods",
    "fixed,pretimed,realtime,fuzzy-real",
    "--backend",
    "cpu",
];
const RULES: &[&str] = &["rulebase", "--reps", "1", "--chunk", "25", "--backend", "cpu"];

fn command(args: &[&str], extra: &[&str], dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sifrc"));
    c.args(args).args(extra).current_dir(dir).stdout(Stdio::null()).stderr(Stdio::null());
    c
}

/// Run to the end; its wall time.
fn run(args: &[&str], extra: &[&str], dir: &Path) -> Duration {
    let t = Instant::now();
    assert!(command(args, extra, dir).status().unwrap().success(), "{args:?} {extra:?}");
    t.elapsed()
}

/// Start, and kill (SIGKILL) after `after`; whether it had finished by then.
fn run_killed(args: &[&str], extra: &[&str], dir: &Path, after: Duration) -> bool {
    let mut child = command(args, extra, dir).spawn().unwrap();
    let t = Instant::now();
    while t.elapsed() < after {
        if child.try_wait().unwrap().is_some() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill();
    let _ = child.wait();
    false
}

/// The contents of an output (a folder or one file), with compute times left out; a rule base
/// names its own --out in its header, which is left out too.
fn contents(path: &Path) -> BTreeMap<String, String> {
    let mut files = common::outputs_without_compute_times(path);
    if path.is_file() {
        let text = files.remove("").unwrap();
        let kept: Vec<&str> = text.lines().filter(|l| !l.starts_with("# made by:")).collect();
        files.insert(String::new(), kept.join("\n"));
    }
    files
}

/// Kill `args` at random moments of its run, resuming each time, until one run completes; its
/// output must be the uninterrupted one.
fn killed_and_resumed(args: &[&str], out: &str, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    let whole = run(args, &["--out", "whole"], dir.path());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut kills = 0;
    loop {
        // Early enough that most runs are cut short: each resumed run replays what was saved
        // and goes on from there.
        let after = whole.mul_f64(rng.random_range(0.05..0.3));
        if run_killed(args, &["--out", out, "--resume"], dir.path(), after) {
            break;
        }
        kills += 1;
        assert!(kills < 50, "never finished");
    }
    assert!(kills >= 1, "never killed before it finished");
    assert_eq!(contents(&dir.path().join(out)), contents(&dir.path().join("whole")), "after {kills} kills");
}

#[test]
fn a_sweep_killed_and_resumed_gives_the_uninterrupted_outputs() {
    killed_and_resumed(SWEEP, "resumed", 1);
}

#[test]
fn a_rule_base_killed_and_resumed_gives_the_uninterrupted_table() {
    killed_and_resumed(RULES, "resumed.csv", 2);
}

#[test]
fn a_kill_while_outputs_are_put_in_place_leaves_the_old_or_the_new() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let new_args = ["--seed", "2"];
    run(SWEEP, &["--out", "old"], d);
    let took = run(SWEEP, &[&new_args[..], &["--out", "new"]].concat(), d);
    let (old, new) = (contents(&d.join("old")), contents(&d.join("new")));
    assert_ne!(old, new);
    run(SWEEP, &["--out", "out"], d);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut saw_old, mut saw_new) = (0, 0);
    for _ in 0..8 {
        // Mostly near the end, where the outputs are written.
        let after = took.mul_f64(rng.random_range(0.85..1.1));
        run_killed(SWEEP, &[&new_args[..], &["--out", "out"]].concat(), d, after);
        let now = contents(&d.join("out"));
        assert!(now == old || now == new, "a mix of two runs: {:?}", now.keys());
        if now == old {
            saw_old += 1;
        } else {
            saw_new += 1;
        }
        // Back to the old outputs for the next try.
        if now == new {
            run(SWEEP, &["--out", "out"], d);
        }
    }
    assert!(saw_old + saw_new == 8);
    // The next run clears what the killed ones left beside --out.
    run(SWEEP, &["--out", "out"], d);
    let leftovers: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_second_run_into_a_locked_out_fails_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The same sweep, over 400 days: it holds the lock for a while.
    let long: Vec<&str> =
        SWEEP.iter().map(|&a| if a == "8" { "400" } else { a }).chain(["--out", "busy"]).collect();
    let mut first = command(&long, &[], d).spawn().unwrap();
    let lock = d.join(".busy.lock");
    let t = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|s| s.contains("pid")) {
        assert!(t.elapsed() < Duration::from_secs(20), "the first run never took the lock");
        std::thread::sleep(Duration::from_millis(10));
    }
    let t = Instant::now();
    let second = Command::new(env!("CARGO_BIN_EXE_sifrc"))
        .args(SWEEP)
        .args(["--out", "busy"])
        .current_dir(d)
        .output()
        .unwrap();
    let took = t.elapsed();
    let _ = first.kill();
    let _ = first.wait();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("busy is in use by another sifrc run") && err.contains(&format!("pid {}", first.id())),
        "{err}"
    );
    assert!(took < Duration::from_secs(3), "{took:?}");
}
