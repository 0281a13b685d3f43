//! The lockstep plant against the scalar plant, bit for bit, on every lockstep kernel this CPU
//! runs (the portable one everywhere, AVX-512 and AVX2 on the CI machine), for tables of 1, 7,
//! 16, 103 and 1,000 jobs: full vectors, remainders and single jobs.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sifrc::engine::cpu::Kernel;
use sifrc::engine::batch::{Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::*;

/// The lockstep kernels this CPU runs (printed, so the log says what was compared).
fn lockstep_kernels() -> Vec<Kernel> {
    let kernels: Vec<Kernel> =
        Kernel::ALL.into_iter().filter(|&k| k != Kernel::Scalar && k.available()).collect();
    let names: Vec<&str> = kernels.iter().map(|k| k.name()).collect();
    eprintln!("lockstep kernels on this CPU: {names:?}");
    assert!(kernels.contains(&Kernel::Portable), "every CPU runs the portable kernel");
    kernels
}

/// A random batch (tests/common: random plants, oversaturated tables, long left blockages,
/// queues carried in) whose jobs come table by table in runs of one mode, as commands lay
/// them out, each candidate with its own plan and its own signal state at the start.
fn decision_batch(seed: u64, tables: usize, jobs_per_table: usize, max_horizon: u32) -> Batch {
    let mut case = common::random_batch(seed, tables, jobs_per_table, max_horizon);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let batch = &mut case.batch;
    let yellow = batch.params.yellow;
    batch.jobs.sort_by_key(|j| (j.table, j.mode));
    for job in &mut batch.jobs {
        let s = &mut job.state;
        if rng.random::<bool>() {
            s.cycle = rng.random_range(2 * yellow + 10..=150);
            s.green_a = rng.random_range(5..=s.cycle - 2 * yellow - 5);
            s.cycle_pos = rng.random_range(0..s.cycle);
        }
        if rng.random::<bool>() {
            s.interval = rng.random_range(GREEN_A..=YELLOW_B);
            s.interval_pos =
                if s.interval % 2 == 1 { rng.random_range(0..yellow) } else { rng.random_range(0..70) };
            s.gap = rng.random_range(0..8);
        }
    }
    case.batch
}

fn assert_same(batch: &Batch, kernel: Kernel, what: &str) {
    let scalar = CpuBackend { kernel: Kernel::Scalar }.run(batch).unwrap();
    let lockstep = CpuBackend { kernel }.run(batch).unwrap();
    assert_eq!(scalar.len(), lockstep.len());
    for (k, (a, b)) in scalar.iter().zip(&lockstep).enumerate() {
        assert_eq!(a, b, "{what}: job {k} ({:?}) differs under {}", batch.jobs[k], kernel.name());
    }
}

#[test]
fn lockstep_equals_the_scalar_plant_for_every_table_size() {
    let kernels = lockstep_kernels();
    let (mut plants, mut modes) = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    for &jobs in &[1usize, 7, 16, 103, 1000] {
        for seed in 0..6u64 {
            let tables = if jobs == 1000 { 1 } else { 3 };
            let horizon = if jobs == 1000 { 400 } else { 900 };
            let batch = decision_batch(100 * jobs as u64 + seed, tables, jobs, horizon);
            let p = batch.params;
            plants.insert((p.lane_choice, p.critical_gap > 0));
            modes.extend(batch.jobs.iter().map(|j| j.mode));
            for &kernel in &kernels {
                assert_same(&batch, kernel, &format!("{jobs} jobs a table, seed {seed}"));
            }
        }
    }
    // Both lane choices, with and without look-ahead, and every plan mode.
    assert_eq!(plants.len(), 4, "{plants:?}");
    assert_eq!(modes.len(), 3, "{modes:?}");
}

#[test]
fn saturated_tables_with_long_left_blockages() {
    let kernels = lockstep_kernels();
    let mut lane_choices = std::collections::BTreeSet::new();
    for seed in 0..6u64 {
        let mut batch = decision_batch(7_000 + seed, 2, 103, 1200);
        // A long look-ahead and a wide gap: lefts wait long at the head of lane L.
        batch.params.critical_gap = 7;
        batch.params.left_gap = 4;
        lane_choices.insert(batch.params.lane_choice);
        let scalar = CpuBackend { kernel: Kernel::Scalar }.run(&batch).unwrap();
        let blocked: u32 = scalar.iter().map(|r| r.left_blocked.iter().sum::<u32>()).sum();
        assert!(blocked > 1000, "seed {seed}: lefts were blocked for only {blocked} s");
        for &kernel in &kernels {
            assert_same(&batch, kernel, &format!("blockages, seed {seed}"));
        }
    }
    assert_eq!(lane_choices.len(), 2, "both lane choices: {lane_choices:?}");
}

#[test]
fn the_environment_picks_the_kernel() {
    let run = |value: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args(["bench", "--tables", "1", "--runs", "1", "--horizon", "60", "--min-run-s", "0", "--backend", "cpu"])
            .arg("--out")
            .arg(tempfile::tempdir().unwrap().path().join("b"))
            .env(sifrc::engine::cpu::KERNEL_VAR, value)
            .output()
            .unwrap()
    };
    let scalar = run("scalar");
    assert!(scalar.status.success(), "{}", String::from_utf8_lossy(&scalar.stderr));
    let portable = run("portable");
    let printed = String::from_utf8_lossy(&portable.stdout);
    assert!(portable.status.success() && printed.contains("portable lockstep x8"), "{printed}");
    let bad = run("sse9");
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("SIFRC_CPU_KERNEL=sse9") && err.contains("scalar"), "{err}");
}
