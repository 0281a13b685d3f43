//! The 16-bit kernel (AVX-512BW) against the scalar plant where a group's bounds let it walk,
//! and the bounds themselves: a group just inside them walks on 16-bit lanes, one just outside
//! (more vehicles carried in, a queue carried over a day past 65,535, a parameter too large) on
//! the 32-bit pair, and both give the scalar plant's results.

use sifrc::bench::plant::decision_batch;
use sifrc::engine::batch::{Backend, Batch};
use sifrc::engine::cpu::{narrow_fits, CpuBackend, Kernel, NARROW_BOUND};
use sifrc::engine::layout::{MEASURE_ALL, MOST_GROUP_LANES};
use sifrc::model::scenario::Scenario;

fn scenarios() -> Vec<(&'static str, Scenario)> {
    let parse = |text: &str, name: &str| Scenario::parse(text, name).unwrap();
    vec![
        ("built in", Scenario::builtin()),
        ("realistic", parse(include_str!("../configs/abshar-realistic.toml"), "realistic.toml")),
        ("protected", parse(include_str!("../configs/abshar-protected.toml"), "protected.toml")),
    ]
}

/// Whether every table's group of jobs fits 16-bit lanes.
fn fits(batch: &Batch) -> bool {
    (0..batch.tables.len()).all(|t| {
        let jobs: Vec<_> = batch.jobs.iter().filter(|j| j.table as usize == t).copied().collect();
        narrow_fits(&batch.params, &batch.tables[t], &jobs)
    })
}

/// The 16-bit kernel's results are the scalar plant's (where the CPU has AVX-512BW).
fn assert_same_as_scalar(batch: &Batch, what: &str) {
    if !Kernel::Avx512Bw.available() {
        eprintln!("{what}: this CPU has no AVX-512BW; only the bounds were checked");
        return;
    }
    let scalar = CpuBackend { kernel: Kernel::Scalar }.run(batch).unwrap();
    let narrow = CpuBackend { kernel: Kernel::Avx512Bw }.run(batch).unwrap();
    for (k, (a, b)) in scalar.iter().zip(&narrow).enumerate() {
        assert_eq!(a, b, "{what}: job {k} differs under avx512bw");
    }
}

#[test]
fn the_scenarios_decisions_walk_on_16_bit_lanes_as_the_scalar_plant() {
    for (name, scn) in scenarios() {
        // A decision's candidates (measuring their delay) and a day's plant jobs (everything).
        for measures in [0, MEASURE_ALL] {
            let batch = decision_batch(&scn, 3, 100, scn.period_s, 1, measures);
            assert!(fits(&batch), "{name}: a peak decision should fit 16-bit lanes");
            assert_same_as_scalar(&batch, &format!("{name}, measures {measures}"));
        }
    }
}

#[test]
fn a_group_past_the_bounds_walks_on_the_32_bit_pair() {
    let scn = Scenario::builtin();
    let base = decision_batch(&scn, 1, 40, scn.period_s, 7, MEASURE_ALL);
    let arrivals = base.tables[0].events_len;
    // The most vehicles a lane may bring in with the table's arrivals still inside the bound.
    let most = NARROW_BOUND / MOST_GROUP_LANES - 1 - arrivals;
    for (queue, inside) in [(most, true), (most + 1, false), (70_000, false)] {
        let mut batch = base.clone();
        for job in &mut batch.jobs {
            job.state.queue[1] = queue;
        }
        assert_eq!(fits(&batch), inside, "a queue of {queue} carried in");
        let picked = Kernel::Avx512Bw.for_group(&batch.params, &batch.tables[0], &batch.jobs);
        assert_eq!(picked == Kernel::Avx512Bw, inside, "a queue of {queue}: {}", picked.name());
        assert_same_as_scalar(&batch, &format!("a queue of {queue} carried in"));
    }
    let mut batch = base.clone();
    batch.params.saturation_headway[1] = NARROW_BOUND;
    assert!(!fits(&batch), "a headway of {NARROW_BOUND} hundredths");
    assert_same_as_scalar(&batch, "a long headway");
}
