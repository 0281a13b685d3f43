//! Sweeps and rule bases as real Slurm job arrays (scripts/slurm): a 4-task array of each,
//! merged by a job that depends on it, equals the same command run as one process, byte for
//! byte apart from compute times; a task cancelled while it runs and resubmitted alone gives
//! the same result. Needs a running Slurm (`scripts/slurm/ci-start.sh` starts a one-node one
//! as root); ignored with the reason without one, unless SIFRC_REQUIRE_SLURM=1 (as in CI).

mod common;

use common::tools::{self, Tool};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One array at a time: the node has few CPUs, and the cancel test watches its own tasks.
static CLUSTER: Mutex<()> = Mutex::new(());

const RULES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/rulebase-abshar.csv");

fn scripts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm")
}

fn main() {
    let slurm = Tool { require: "SIFRC_REQUIRE_SLURM", missing: slurm_missing() };
    tools::run(vec![
        slurm.trial(
            "a_sweep_as_a_job_array_merges_to_the_single_machine_outputs",
            a_sweep_as_a_job_array_merges_to_the_single_machine_outputs,
        ),
        slurm.trial(
            "a_rule_base_as_a_job_array_merges_to_the_single_machine_table",
            a_rule_base_as_a_job_array_merges_to_the_single_machine_table,
        ),
        slurm.trial(
            "a_cancelled_task_resubmitted_alone_gives_the_same_result",
            a_cancelled_task_resubmitted_alone_gives_the_same_result,
        ),
    ]);
}

/// Why no Slurm job can run here, if none can: no controller answers with a node up.
fn slurm_missing() -> Option<String> {
    let state = Command::new("sinfo").args(["-h", "-N", "-o", "%T"]).output();
    let why = match &state {
        Err(e) => format!("sinfo: {e}"),
        Ok(o)
            if o.status.success()
                && String::from_utf8_lossy(&o.stdout)
                    .lines()
                    .any(|s| ["idle", "mixed", "allocated"].contains(&s.trim())) =>
        {
            return None
        }
        Ok(o) => format!("sinfo: {}", String::from_utf8_lossy(&o.stderr).trim()),
    };
    Some(format!("no Slurm node is up ({why}); scripts/slurm/ci-start.sh starts one"))
}

/// The cluster, held for one test.
fn cluster() -> std::sync::MutexGuard<'static, ()> {
    CLUSTER.lock().unwrap_or_else(|e| e.into_inner())
}

/// A command in `dir` with the sifrc under test for the jobs.
fn command(program: impl AsRef<std::ffi::OsStr>, dir: &Path) -> Command {
    let mut c = Command::new(program);
    c.current_dir(dir).env("SIFRC", env!("CARGO_BIN_EXE_sifrc"));
    c
}

fn run(c: &mut Command) -> String {
    let out = c.output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{c:?}: {text}");
    text
}

fn sifrc(args: &[&str], dir: &Path) -> String {
    run(command(env!("CARGO_BIN_EXE_sifrc"), dir).args(args))
}

const SWEEP: &[&str] = &[
    "--config",
    "small.toml",
    "--days",
    "6",
    "--demand-scale",
    "0.9:1.1:0.2",
    "--methods",
    "fixed,pretimed,realtime,fuzzy-real,actuated",
    "--rules",
    RULES,
    "--internal-reps",
    "1",
    "--backend",
    "cpu",
];
const RULEBASE: &[&str] = &["--config", "small.toml", "--reps", "1", "--backend", "cpu"];

/// `scripts/slurm/submit.sh`: the 4-task array and the merge after it, waiting for the merge.
fn submit(command_name: &str, args: &[&str], dir: &Path) {
    let t = Instant::now();
    let submit = scripts().join("submit.sh");
    let text = run(command(&submit, dir)
        .args([command_name, "4", "shards", "merged"])
        .args(args)
        .env("SIFRC_WAIT", "1"));
    println!("{command_name}: 4-task array and merge in {:.1} s: {}", t.elapsed().as_secs_f64(), text.trim());
}

fn a_sweep_as_a_job_array_merges_to_the_single_machine_outputs() {
    let _cluster = cluster();
    let dir = common::small_scenario_dir();
    let d = dir.path();
    sifrc(&[&["sweep"], SWEEP, &["--out", "single"]].concat(), d);
    submit("sweep", SWEEP, d);
    assert_eq!(
        std::fs::read_dir(d.join("shards")).unwrap().filter(|e| e.as_ref().unwrap().path().is_dir()).count(),
        4
    );
    common::assert_same_outputs(&d.join("merged"), &d.join("single"));
}

fn a_rule_base_as_a_job_array_merges_to_the_single_machine_table() {
    let _cluster = cluster();
    let (one, cluster) = (common::small_scenario_dir(), common::small_scenario_dir());
    sifrc(&[&["rulebase"], RULEBASE, &["--out", "merged"]].concat(), one.path());
    submit("rulebase", RULEBASE, cluster.path());
    let single = std::fs::read(one.path().join("merged")).unwrap();
    assert_eq!(std::fs::read(cluster.path().join("merged")).unwrap(), single);
}

/// The job's state as `scontrol` reports it (finished jobs stay listed for a few minutes).
fn job_state(job: &str) -> String {
    let out = Command::new("scontrol").args(["show", "job", job]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    text.split_whitespace().find_map(|w| w.strip_prefix("JobState=")).unwrap_or("UNKNOWN").to_string()
}

fn wait_for(what: &str, limit: Duration, done: impl Fn() -> bool) {
    let t = Instant::now();
    while !done() {
        assert!(t.elapsed() < limit, "waited {limit:?} for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn a_cancelled_task_resubmitted_alone_gives_the_same_result() {
    let _cluster = cluster();
    let dir = common::small_scenario_dir();
    let d = dir.path();
    sifrc(&[&["sweep"], SWEEP, &["--out", "single"]].concat(), d);
    // Task 1 says it started and then waits on a sentinel that never comes, so the cancel
    // finds it running, whatever the other tasks do meanwhile.
    let sweep_script = scripts().join("sweep.sbatch");
    let held = format!(
        "#!/bin/bash\nif [ \"$SLURM_ARRAY_TASK_ID\" = 1 ]; then\n  touch started-1\n  \
         while [ ! -e sentinel ]; do sleep 0.2; done\nfi\nexec bash {} \"$@\"\n",
        sweep_script.display()
    );
    std::fs::write(d.join("held.sbatch"), held).unwrap();
    let array = run(command("sbatch", d)
        .args(["--parsable", "--array=0-3", "--cpus-per-task=1", "held.sbatch", "shards"])
        .args(SWEEP));
    let array = array.trim().split(';').next().unwrap().to_string();
    wait_for("task 1 to start", Duration::from_secs(120), || d.join("started-1").exists());
    run(Command::new("scancel").arg(format!("{array}_1")));
    // Until every task has ended, the cancelled one included.
    run(command("sbatch", d).args([
        "--wait",
        "--dependency",
        &format!("afterany:{array}"),
        "--wrap",
        "true",
    ]));
    assert_eq!(job_state(&format!("{array}_1")), "CANCELLED");
    let merged = command(env!("CARGO_BIN_EXE_sifrc"), d)
        .args(["merge", "shards", "--out", "merged"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&merged.stderr);
    assert_eq!(merged.status.code(), Some(2), "{err}");
    assert!(err.contains("missing shard 1 of 4"), "{err}");

    // Resubmitted alone, the task sees an array of one: without the count it is refused ...
    let alone = command("sbatch", d)
        .args(["--wait", "--array=1", "--cpus-per-task=1"])
        .arg(&sweep_script)
        .arg("shards")
        .args(SWEEP)
        .output()
        .unwrap();
    assert!(!alone.status.success(), "a lone task that took N=1 from its array ran");
    assert!(!d.join("shards/shard-0-of-1").exists());
    // ... and with it, it completes the set.
    run(command("sbatch", d)
        .args(["--wait", "--array=1", "--cpus-per-task=1"])
        .arg(&sweep_script)
        .arg("shards")
        .args(SWEEP)
        .env("SIFRC_SHARDS", "4"));
    sifrc(&["merge", "shards", "--out", "merged"], d);
    common::assert_same_outputs(&d.join("merged"), &d.join("single"));
}
