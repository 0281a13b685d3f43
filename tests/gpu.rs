//! The GPU backend against the CPU backend, bit for bit. Without an adapter these tests are
//! ignored with the reason, unless SIFRC_REQUIRE_GPU=1 (as in CI, on software Vulkan) makes that
//! a failure (tests/common/tools.rs).

mod common;

use std::process::Command;

use common::random_batch;
use common::tools::{self, Tool};
use sifrc::engine::batch::{Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::gpu::workload::Workload;
use sifrc::gpu::{Adapters, GpuBackend};

fn main() {
    let gpu = Tool { require: "SIFRC_REQUIRE_GPU", missing: GpuBackend::new(Adapters::Any).err() };
    tools::run(vec![
        gpu.trial(
            "random_batches_are_bit_identical_on_cpu_and_gpu",
            random_batches_are_bit_identical_on_cpu_and_gpu,
        ),
        gpu.trial(
            "a_batch_split_into_many_dispatches_gives_the_same_results",
            a_batch_split_into_many_dispatches_gives_the_same_results,
        ),
        gpu.trial(
            "a_job_longer_than_the_adapter_runs_is_an_error_not_a_result",
            a_job_longer_than_the_adapter_runs_is_an_error_not_a_result,
        ),
        gpu.trial(
            "reduced_rule_base_and_compare_match_byte_for_byte",
            reduced_rule_base_and_compare_match_byte_for_byte,
        ),
        tools::trial("the_gpu_parity_batches_reach_every_bound", the_gpu_parity_batches_reach_every_bound),
    ]);
}

fn gpu() -> GpuBackend {
    GpuBackend::new(Adapters::Any).expect("found when the tests began")
}

/// Random batch `seed` of the parity test: tables of 1 to 5, 1 to 45 jobs each, each job
/// taking its own set of measures.
fn parity_batch(seed: u64) -> common::RandomCase {
    let mut case = random_batch(1000 + seed, 1 + seed as usize % 5, 1 + (seed as usize * 7) % 45, 1200);
    common::vary_measures(&mut case, seed);
    case
}

fn random_batches_are_bit_identical_on_cpu_and_gpu() {
    let gpu = gpu();
    eprintln!("GPU backend: {}", gpu.name());
    let mut reached = std::collections::BTreeSet::new();
    for seed in 0..32 {
        // Random plants (every parameter over its accepted range, bounds included), states,
        // plans and horizons; about a third oversaturated, some with lane L full of
        // left-turners; table sizes not multiples of the workgroup.
        let case = parity_batch(seed);
        reached.extend(common::bounds_reached(&case));
        let cpu = CpuBackend::default().run(&case.batch).unwrap();
        let on_gpu = gpu.run(&case.batch).unwrap();
        assert_eq!(cpu.len(), on_gpu.len());
        for (k, (c, g)) in cpu.iter().zip(&on_gpu).enumerate() {
            assert_eq!(c, g, "seed {seed}, job {k}");
        }
    }
    common::assert_every_bound(&reached);
}

fn a_batch_split_into_many_dispatches_gives_the_same_results() {
    let gpu = gpu();
    let small = gpu.with_dispatch_bytes(20_000);
    let mut case = random_batch(77, 9, 40, 600);
    for walk_ordered in [false, true] {
        if walk_ordered {
            // The usual layout (jobs table by table, longest first), which is uploaded as is.
            case.batch.jobs.sort_by_key(|j| (j.table, std::cmp::Reverse(j.horizon)));
        }
        // Dispatches of at most ~20 KB (tests/workload.rs checks how this batch is cut).
        assert!(Workload::new(&case.batch, 20_000).dispatches.len() > 3);
        assert_eq!(
            small.run(&case.batch).unwrap(),
            CpuBackend::default().run(&case.batch).unwrap(),
            "{walk_ordered}"
        );
    }
    assert!(small.run(&Batch::new(case.batch.params)).unwrap().is_empty(), "an empty batch");
}

/// A day-long job: llvmpipe ends a shader's loops after 65,535 iterations in all, so on a
/// software adapter the backend must refuse its result; a real GPU runs it as the CPU does.
fn a_job_longer_than_the_adapter_runs_is_an_error_not_a_result() {
    let gpu = gpu();
    let mut case = random_batch(5, 1, 1, 600);
    case.batch.jobs[0].horizon = 86_400;
    let cpu = CpuBackend::default().run(&case.batch).unwrap();
    match gpu.run(&case.batch) {
        Ok(on_gpu) => {
            assert!(!gpu.is_software(), "{}: a software adapter ran a day-long job", gpu.name());
            assert_eq!(on_gpu, cpu);
        }
        Err(e) => {
            assert!(gpu.is_software(), "{}: {e}", gpu.name());
            assert!(e.to_string().contains("ended the plant's loops early"), "{e}");
        }
    }
}

fn sifrc(args: &[&str], dir: &std::path::Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_sifrc")).args(args).current_dir(dir).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn reduced_rule_base_and_compare_match_byte_for_byte() {
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    for (dir, backend) in dirs.iter().zip(["cpu", "gpu"]) {
        sifrc(
            &["rulebase", "--reps", "1", "--chunk", "625", "--backend", backend, "--out", "rb.csv"],
            dir.path(),
        );
        let methods = "fixed,realtime,fuzzy-real";
        sifrc(
            &["compare", "--methods", methods, "--internal-reps", "2", "--backend", backend, "-o", "c"],
            dir.path(),
        );
    }
    let read = |k: usize, f: &str| std::fs::read(dirs[k].path().join(f)).unwrap();
    assert_eq!(read(0, "rb.csv"), read(1, "rb.csv"), "rule base");
    for f in ["c/delay_by_period.svg", "c/sqs_by_period.svg", "c/queue_fixed_first_300s.svg"] {
        assert_eq!(read(0, f), read(1, f), "{f}");
    }
    // compare.json: everything but the (timed) compute seconds must agree.
    let json = |k: usize| {
        let mut v: serde_json::Value = serde_json::from_slice(&read(k, "c/compare.json")).unwrap();
        for m in v["methods"].as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("compute_s");
        }
        v
    };
    assert_eq!(json(0), json(1));
}

fn the_gpu_parity_batches_reach_every_bound() {
    // The same batches as above, without a GPU: they must reach every bound for the parity
    // test to mean what it says.
    let mut reached = std::collections::BTreeSet::new();
    for seed in 0..32 {
        let case = parity_batch(seed);
        reached.extend(common::bounds_reached(&case));
    }
    common::assert_every_bound(&reached);
}
