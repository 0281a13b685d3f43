//! The lockstep plant against the scalar plant, bit for bit, on every lockstep kernel this CPU
//! runs (the portable one everywhere, AVX-512, its pairs, AVX-512BW and AVX2 on the CI machine),
//! for tables of 1, 7, 16, 32, 103 and 1,000 jobs: full vectors, remainders and single jobs. The
//! random batches here pass the 16-bit kernel's bounds (tests/narrow_kernel.rs), so under
//! avx512bw they walk on its 32-bit pairs.

mod common;

use common::RandomCase;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sifrc::engine::batch::{Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::cpu::Kernel;
use sifrc::engine::layout::MODE_PLAN;
use sifrc::model::intersection::plant_lanes::group_headway;
use sifrc::model::signal::two_phase;

/// The lockstep kernels this CPU runs (printed, so the log says what was compared).
fn lockstep_kernels() -> Vec<Kernel> {
    let kernels: Vec<Kernel> =
        Kernel::ALL.into_iter().filter(|&k| k != Kernel::Scalar && k.available()).collect();
    let names: Vec<&str> = kernels.iter().map(|k| k.name()).collect();
    eprintln!("lockstep kernels on this CPU: {names:?}");
    assert!(kernels.contains(&Kernel::Portable), "every CPU runs the portable kernel");
    kernels
}

/// A random batch (tests/common: every parameter over its accepted range, oversaturated
/// tables, long left blockages, queues carried in) whose jobs come table by table in runs of
/// one mode and set of measures, as commands lay them out, each candidate with its own plan and its own signal
/// state at the start.
fn decision_batch(seed: u64, tables: usize, jobs_per_table: usize, max_horizon: u32) -> RandomCase {
    let mut case = common::random_batch(seed, tables, jobs_per_table, max_horizon);
    common::vary_measures(&mut case, seed);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let min_green = case.min_green;
    let params = case.batch.params;
    case.batch.jobs.sort_by_key(|j| (j.table, j.mode, j.measures));
    for job in &mut case.batch.jobs {
        let s = &mut job.state;
        if rng.random::<bool>() {
            (s.cycle, s.green) = common::random_ring_plan(&mut rng, &case.batch.params, min_green);
            s.cycle_pos = rng.random_range(0..s.cycle);
        }
        if rng.random::<bool>() {
            common::random_interval(&mut rng, s, &params);
        }
    }
    case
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
    let mut reached = std::collections::BTreeSet::new();
    for &jobs in &[1usize, 7, 16, 32, 103, 1000] {
        for seed in 0..12u64 {
            let tables = if jobs == 1000 { 1 } else { 3 };
            let horizon = if jobs == 1000 { 400 } else { 900 };
            let case = decision_batch(100 * jobs as u64 + seed, tables, jobs, horizon);
            reached.extend(common::bounds_reached(&case));
            for &kernel in &kernels {
                assert_same(&case.batch, kernel, &format!("{jobs} jobs a table, seed {seed}"));
            }
        }
    }
    // Every parameter at both ends of its accepted range, every plan mode, every lane choice.
    common::assert_every_bound(&reached);
}

#[test]
fn leftovers_of_many_tables_share_vectors() {
    // Tables of one horizon and mode, so that the jobs left over from full vectors of
    // consecutive tables walk together (`cpu::run`), up to the most tables a vector takes;
    // a field timing's leftovers walk alone.
    let kernels = lockstep_kernels();
    for &(tables, jobs) in &[(12usize, 1usize), (12, 3), (10, 7), (6, 20), (20, 39)] {
        for seed in 0..8u64 {
            let mut case = decision_batch(7_700 + 100 * jobs as u64 + seed, tables, jobs, 900);
            let horizon = case.batch.jobs.iter().map(|j| j.horizon).min().unwrap();
            let mode = seed as u32 % 4;
            for job in &mut case.batch.jobs {
                (job.horizon, job.mode) = (horizon, mode);
            }
            for &kernel in &kernels {
                assert_same(&case.batch, kernel, &format!("{tables} tables of {jobs} jobs, seed {seed}"));
            }
        }
    }
}

#[test]
fn a_kept_result_vector_gets_every_result_of_the_next_batch() {
    // `CpuBackend::run_into` does not fill a kept vector of the right length before the walk:
    // every result must come from the new batch, none be left from the one before (nor from
    // a longer or a shorter one).
    let mut kernels = lockstep_kernels();
    kernels.push(Kernel::Scalar);
    for &kernel in &kernels {
        let backend = CpuBackend { kernel };
        let mut kept = Vec::new();
        for (seed, tables, jobs) in [(1u64, 3usize, 40usize), (2, 3, 40), (3, 4, 40), (4, 2, 40)] {
            let batch = decision_batch(9_100 + seed, tables, jobs, 600).batch;
            backend.run_into(&batch, &mut kept).unwrap();
            let fresh = backend.run(&batch).unwrap();
            assert_eq!(kept.len(), fresh.len());
            assert!(kept == fresh, "{}: a result of batch {seed} is not its own", kernel.name());
        }
    }
}

#[test]
fn candidates_of_one_cycle_read_their_stages_back() {
    // A split search's candidates share one cycle: once every candidate of a vector runs the
    // plan of its later cycles, the kernel reads each second's stage back from the cycle
    // before (`repeated_plan_stage`). Here, on the paper's signal, each candidate's later plan
    // is its own split of its table's cycle, and it begins on that plan at its own place in
    // the cycle, on another split of the same cycle (which must not be read back as its own),
    // or on a plan of its own.
    let kernels = lockstep_kernels();
    let paper = common::paper_intersection().sequence;
    let cases = (8_300u64..).map(|seed| (seed, decision_batch(seed, 3, 40, 900)));
    for (seed, mut case) in cases.filter(|(_, c)| c.batch.params.sequence == paper).take(8) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e9e);
        let p = case.batch.params;
        let intergreens = p.clearance[0] + p.clearance[1];
        let cycles: Vec<u32> = case
            .batch
            .tables
            .iter()
            .map(|_| common::random_plan(&mut rng, intergreens, case.min_green).0)
            .collect();
        let split = |rng: &mut ChaCha8Rng, cycle: u32| {
            two_phase(
                cycle,
                rng.random_range(case.min_green..=cycle - intergreens - case.min_green),
                intergreens,
            )
            .green
        };
        for job in &mut case.batch.jobs {
            let cycle = cycles[job.table as usize];
            (job.mode, job.horizon, job.next_cycle, job.next_green) =
                (MODE_PLAN, 900, cycle, split(&mut rng, cycle));
            match rng.random_range(0..3) {
                0 => (job.state.cycle, job.state.green) = (cycle, job.next_green),
                1 => (job.state.cycle, job.state.green) = (cycle, split(&mut rng, cycle)),
                _ => continue,
            }
            job.state.cycle_pos = rng.random_range(0..cycle);
        }
        for &kernel in &kernels {
            assert_same(&case.batch, kernel, &format!("splits of one cycle a table, seed {seed}"));
        }
    }
}

#[test]
fn saturated_tables_with_long_left_blockages() {
    let kernels = lockstep_kernels();
    let mut lane_choices = std::collections::BTreeSet::new();
    // Batches whose jobs all run at least ten minutes: time for queues to build.
    let long = (7_000u64..).map(|seed| (seed, decision_batch(seed, 2, 103, 1200).batch));
    // On the paper's signal: its lefts are all permitted.
    let paper = common::paper_intersection().sequence;
    let permitted = long.filter(|(_, b)| b.params.sequence == paper);
    for (seed, mut batch) in permitted.filter(|(_, b)| b.jobs.iter().all(|j| j.horizon >= 600)).take(16) {
        // Lanes that discharge briskly, a long look-ahead and a wide gap: lefts wait long at the
        // head of lane L.
        let p = &mut batch.params;
        let left_lanes = |i| p.lanes[sifrc::engine::layout::lane_index(i, 0)];
        p.saturation_headway = p.lanes.map(|n| group_headway(200, n));
        p.follow_up = std::array::from_fn(|i| group_headway(300, left_lanes(i)));
        (p.critical_gap, p.left_gap) = (7, 4);
        lane_choices.insert(batch.params.lane_choice);
        let scalar = CpuBackend { kernel: Kernel::Scalar }.run(&batch).unwrap();
        let blocked: u32 = scalar.iter().map(|r| r.left_blocked.iter().sum::<u32>()).sum();
        assert!(blocked > 1000, "seed {seed}: lefts were blocked for only {blocked} s");
        for &kernel in &kernels {
            assert_same(&batch, kernel, &format!("blockages, seed {seed}"));
        }
    }
    assert_eq!(
        lane_choices.len(),
        sifrc::engine::layout::LANE_CHOICE_CHANGING as usize + 1,
        "every lane choice: {lane_choices:?}"
    );
}

#[test]
fn the_environment_picks_the_kernel() {
    let run = |value: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_sifrc"))
            .args([
                "bench",
                "--tables",
                "1",
                "--runs",
                "1",
                "--horizon",
                "60",
                "--min-run-s",
                "0",
                "--backend",
                "cpu",
            ])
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
