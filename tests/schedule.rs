//! How batches are laid out for the GPU: plain host code, tested without any adapter.

mod common;

use common::random_batch;
use sifrc::engine::layout::MIXED;
use sifrc::gpu::workload::{Part, Schedule};

#[test]
fn a_batch_is_cut_into_parts_that_cover_every_job_once() {
    let mut case = random_batch(77, 9, 40, 600);
    for walk_ordered in [false, true] {
        if walk_ordered {
            // The usual layout (jobs table by table, longest first), which is uploaded as is.
            case.batch.jobs.sort_by_key(|j| (j.table, std::cmp::Reverse(j.horizon)));
        }
        // Parts of at most ~20 KB hold one or two tables, and cut some tables' jobs in two.
        let schedule = Schedule::new(&case.batch, 20_000);
        assert!(schedule.parts.len() > 3, "{} parts", schedule.parts.len());
        assert!(
            schedule.parts.windows(2).any(|w| w[0].tables.end > w[1].tables.start),
            "a table in two parts"
        );
        // 40 jobs a table: 32 in a group of their own, 8 left over for mixed groups.
        let mixed = |p: &Part| p.groups.iter().filter(|g| g.table == MIXED).count();
        assert!(schedule.parts.iter().any(|p| mixed(p) > 0), "mixed groups in parts");
        assert_eq!(Schedule::new(&case.batch, u64::MAX).parts.iter().map(mixed).collect::<Vec<_>>(), [3]);
        let mut seen: Vec<usize> = schedule.parts.iter().flat_map(|p| schedule.job_ids(p)).collect();
        seen.sort();
        assert_eq!(seen, (0..case.batch.jobs.len()).collect::<Vec<_>>(), "every job exactly once");
        for part in &schedule.parts {
            let jobs = schedule.jobs(&case.batch, part);
            for g in &part.groups {
                // A group of one table: its jobs read that table; a mixed group's slots are in the span.
                if g.table == MIXED {
                    let slots = &part.slots[g.first as usize..][..g.count as usize];
                    assert!(slots.iter().all(|&s| (s as usize) < part.span.len()));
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

#[test]
fn walk_order_results_come_back_in_job_order() {
    let case = random_batch(5, 4, 37, 100);
    let mut shuffled = case.batch.clone();
    shuffled.jobs.reverse();
    let schedule = Schedule::new(&shuffled, u64::MAX);
    let walk: Vec<usize> = schedule.parts.iter().flat_map(|p| schedule.job_ids(p)).collect();
    // Mark each walked result with its job index; putting them back must sort them.
    let walked: Vec<sifrc::engine::layout::JobResult> =
        walk.iter().map(|&j| sifrc::engine::layout::JobResult { max_sqs: j as u32, ..Default::default() }).collect();
    let back = schedule.into_job_order(walked);
    assert_eq!(
        back.iter().map(|r| r.max_sqs as usize).collect::<Vec<_>>(),
        (0..shuffled.jobs.len()).collect::<Vec<_>>()
    );
}
