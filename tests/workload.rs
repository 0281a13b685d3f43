//! How batches are laid out for the GPU: plain host code, tested without any adapter.

mod common;

use common::random_batch;
use sifrc::engine::layout::{MIXED, MODE_PLAN};
use sifrc::gpu::workload::{Dispatch, Workload};

#[test]
fn a_batch_is_cut_into_dispatches_that_cover_every_job_once() {
    let mut case = random_batch(77, 9, 40, 600);
    // One mode, as a decision's candidates have (the next test mixes them).
    for job in &mut case.batch.jobs {
        job.mode = MODE_PLAN;
    }
    for walk_ordered in [false, true] {
        if walk_ordered {
            // The usual layout (jobs table by table, longest first), which is uploaded as is.
            case.batch.jobs.sort_by_key(|j| (j.table, j.mode, std::cmp::Reverse(j.horizon)));
        }
        // Dispatches of at most ~20 KB hold one or two tables, and cut some tables' jobs in two.
        let workload = Workload::new(&case.batch, 20_000);
        assert!(workload.dispatches.len() > 3, "{} dispatches", workload.dispatches.len());
        assert!(
            workload.dispatches.windows(2).any(|w| w[0].tables.end > w[1].tables.start),
            "a table in two dispatches"
        );
        // 40 jobs a table: 32 in a group of their own, 8 left over for mixed groups.
        let mixed = |p: &Dispatch| p.groups.iter().filter(|g| g.table == MIXED).count();
        assert!(workload.dispatches.iter().any(|p| mixed(p) > 0), "mixed groups in dispatches");
        assert_eq!(
            Workload::new(&case.batch, u64::MAX).dispatches.iter().map(mixed).collect::<Vec<_>>(),
            [3]
        );
        let mut seen: Vec<usize> = workload.dispatches.iter().flat_map(|p| workload.job_ids(p)).collect();
        seen.sort();
        assert_eq!(seen, (0..case.batch.jobs.len()).collect::<Vec<_>>(), "every job exactly once");
        for dispatch in &workload.dispatches {
            let jobs = workload.jobs(&case.batch, dispatch);
            for g in &dispatch.groups {
                // A group of one table: its jobs read that table; a mixed group's slots are in the span.
                if g.table == MIXED {
                    let slots = &dispatch.slots[g.first as usize..][..g.count as usize];
                    assert!(slots.iter().all(|&s| (s as usize) < dispatch.span.len()));
                } else {
                    let table = g.table + g.table_base;
                    let members = &jobs[g.first as usize..][..g.count as usize];
                    assert!(members.iter().all(|j| j.table == table), "one table per group");
                    assert_eq!(g.horizon, members[0].horizon, "the first job has the longest horizon");
                    assert!(members.iter().all(|j| j.horizon <= g.horizon));
                }
            }
        }
    }
}

/// Jobs of several modes on one table: every workgroup, mixed ones too, holds one mode.
#[test]
fn a_workgroup_holds_jobs_of_one_mode() {
    let case = random_batch(78, 5, 41, 300);
    let modes: std::collections::BTreeSet<u32> = case.batch.jobs.iter().map(|j| j.mode).collect();
    assert!(modes.len() > 1, "{modes:?}");
    let workload = Workload::new(&case.batch, u64::MAX);
    for dispatch in &workload.dispatches {
        let jobs = workload.jobs(&case.batch, dispatch);
        for g in &dispatch.groups {
            let members: Vec<u32> = if g.table == MIXED {
                dispatch.slots[g.first as usize..][..g.count as usize]
                    .iter()
                    .map(|&s| jobs[s as usize].mode)
                    .collect()
            } else {
                jobs[g.first as usize..][..g.count as usize].iter().map(|j| j.mode).collect()
            };
            assert!(members.iter().all(|&m| m == members[0]), "a group of modes {members:?}");
        }
    }
}

#[test]
fn walk_order_results_come_back_in_job_order() {
    let case = random_batch(5, 4, 37, 100);
    let mut shuffled = case.batch.clone();
    shuffled.jobs.reverse();
    let workload = Workload::new(&shuffled, u64::MAX);
    let walk: Vec<usize> = workload.dispatches.iter().flat_map(|p| workload.job_ids(p)).collect();
    // Mark each walked result with its job index; putting them back must sort them.
    let walked: Vec<sifrc::engine::layout::JobResult> = walk
        .iter()
        .map(|&j| sifrc::engine::layout::JobResult { max_sqs: j as u32, ..Default::default() })
        .collect();
    let back = workload.into_job_order(walked);
    assert_eq!(
        back.iter().map(|r| r.max_sqs as usize).collect::<Vec<_>>(),
        (0..shuffled.jobs.len()).collect::<Vec<_>>()
    );
}
