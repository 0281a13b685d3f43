//! How a batch is laid out on the GPU, worked out on the host: jobs grouped by arrival table,
//! `WORKGROUP` to a workgroup, what each table leaves over gathered into mixed groups, and the
//! whole cut into dispatches that stay under the device's buffer limits. Plain Rust, so its tests
//! run without an adapter.

use std::borrow::Cow;
use std::ops::Range;

use rayon::prelude::*;

use crate::engine::batch::Batch;
use crate::engine::layout::*;

const GROUP: usize = WORKGROUP as usize;

/// How a batch is laid out on the GPU: its jobs in walk order (by table, and within a table
/// the longest horizon first, so that a workgroup's first job is its longest), cut into dispatches
/// whose buffers each stay under the device's limits.
pub struct Workload {
    /// Job indices in walk order; `None` when the batch is in walk order already (the usual
    /// case: jobs are added table by table), which spares a gather on the way up and down.
    order: Option<Vec<u32>>,
    pub dispatches: Vec<Dispatch>,
}

/// A self-contained piece of a batch: a span of the walk order, and the batch tables (with
/// their block of entries) that its jobs read.
pub struct Dispatch {
    /// Positions in the walk order.
    pub span: Range<usize>,
    /// Batch tables; a job's table `t` is the dispatch's table `t - tables.start`.
    pub tables: Range<usize>,
    /// The block of `batch.entries` that holds those tables' lanes and events.
    pub entries: Range<usize>,
    /// `WORKGROUP` jobs of one table each, and mixed groups of the jobs that tables leave over.
    pub groups: Vec<Workgroup>,
    /// The mixed groups' jobs: positions relative to the span.
    pub slots: Vec<u32>,
}

/// Where table `t`'s block of entries (conflict lists, lane-L lists, events, pedestrians,
/// field signal) begins and ends.
fn table_block(t: &ArrivalTable) -> Range<usize> {
    t.conflicts[0] as usize..(t.signal + t.signal_len) as usize
}

impl Dispatch {
    /// The dispatch's tables, their offsets made relative to its block of entries.
    pub fn rebased_tables(&self, batch: &Batch) -> Vec<ArrivalTable> {
        let base = self.entries.start as u32;
        batch.tables[self.tables.clone()]
            .iter()
            .map(|t| ArrivalTable {
                conflicts: t.conflicts.map(|o| o - base),
                lane_l: t.lane_l.map(|o| o - base),
                vehicles: t.vehicles.map(|o| o - base),
                events: t.events - base,
                pedestrians: t.pedestrians - base,
                signal: t.signal - base,
                ..*t
            })
            .collect()
    }

    /// Bytes on the GPU of a dispatch reaching from `first` to `last` table with `jobs` jobs.
    fn bytes(batch: &Batch, first: usize, last: usize, jobs: usize) -> u64 {
        let words = table_block(&batch.tables[last]).end - table_block(&batch.tables[first]).start;
        // A job, its result, and its slot if it is in a mixed group.
        let job_bytes = std::mem::size_of::<Job>() + std::mem::size_of::<JobResult>() + 4;
        (4 * words + (last + 1 - first) * std::mem::size_of::<ArrivalTable>() + jobs * job_bytes) as u64
    }
}

impl Workload {
    /// Workgroup the jobs by table, `WORKGROUP` to a group, gather what each table leaves over into
    /// mixed groups, and cut the groups into dispatches of at most `max_bytes` each (a dispatch has one
    /// group at least).
    pub fn new(batch: &Batch, max_bytes: u64) -> Workload {
        // Batch::add_table lays the tables out one after the other, each in one block.
        debug_assert!(batch.tables.windows(2).all(|w| table_block(&w[0]).end == table_block(&w[1]).start));
        // A workgroup's jobs share a mode: invocations that diverge by mode cost a GPU its
        // lockstep (and a group mixing modes ran more loop iterations on llvmpipe, which ends
        // a shader's loops after 65,535 in all: docs/benchmarks.md).
        let key = |j: &Job| (j.table, j.mode, std::cmp::Reverse(j.horizon));
        let order = (!batch.jobs.is_sorted_by_key(key)).then(|| {
            let mut order: Vec<u32> = (0..batch.jobs.len() as u32).collect();
            order.par_sort_by_key(|&j| key(&batch.jobs[j as usize]));
            order
        });
        let mut workload = Workload { order, dispatches: Vec::new() };
        let mut cut = Cut {
            batch,
            max_bytes,
            dispatches: Vec::new(),
            open: None,
            pending: 0,
            pending_horizon: 0,
            pending_mode: 0,
        };
        let n = batch.jobs.len();
        let mut p = 0;
        while p < n {
            let (table, mode) = (workload.job(batch, p).table, workload.job(batch, p).mode);
            let same =
                |q: usize| (workload.job(batch, q).table, workload.job(batch, q).mode) == (table, mode);
            let run = (p..n).take_while(|&q| same(q)).count();
            let whole = run - run % GROUP;
            for first in (p..p + whole).step_by(GROUP) {
                cut.group(first, table as usize, workload.job(batch, first).horizon);
            }
            for q in p + whole..p + run {
                cut.leftover(q, table as usize, mode, workload.job(batch, q).horizon);
            }
            p += run;
        }
        workload.dispatches = cut.finish();
        workload
    }

    /// The batch's index of the job at `position` in the walk order.
    fn job_index(&self, position: usize) -> usize {
        self.order.as_ref().map_or(position, |o| o[position] as usize)
    }

    fn job<'b>(&self, batch: &'b Batch, position: usize) -> &'b Job {
        &batch.jobs[self.job_index(position)]
    }

    /// The jobs of `dispatch`, in walk order.
    pub fn jobs<'b>(&self, batch: &'b Batch, dispatch: &Dispatch) -> Cow<'b, [Job]> {
        match &self.order {
            None => Cow::Borrowed(&batch.jobs[dispatch.span.clone()]),
            Some(order) => {
                Cow::Owned(order[dispatch.span.clone()].par_iter().map(|&j| batch.jobs[j as usize]).collect())
            }
        }
    }

    /// The batch's job indices of `dispatch`, in walk order.
    pub fn job_ids(&self, dispatch: &Dispatch) -> Vec<usize> {
        dispatch.span.clone().map(|p| self.job_index(p)).collect()
    }

    /// Results in walk order, put back in job order.
    pub fn into_job_order(self, walked: Vec<JobResult>) -> Vec<JobResult> {
        let Some(order) = self.order else { return walked };
        let mut position = vec![0u32; order.len()];
        for (p, &j) in order.iter().enumerate() {
            position[j as usize] = p as u32;
        }
        position.par_iter().map(|&p| walked[p as usize]).collect()
    }
}

/// Cuts the walk order into dispatches as `Workload::new` goes along it.
struct Cut<'b> {
    batch: &'b Batch,
    max_bytes: u64,
    dispatches: Vec<Dispatch>,
    open: Option<Dispatch>,
    /// The open dispatch's last slots, not yet in a mixed group, their longest horizon and
    /// their mode.
    pending: usize,
    pending_horizon: u32,
    pending_mode: u32,
}

impl Cut<'_> {
    /// The open dispatch, stretched to walk position `end` and batch table `table`; a new dispatch
    /// from `start` on if that would make the open one too big.
    fn reach(&mut self, start: usize, end: usize, table: usize) -> &mut Dispatch {
        let (batch, max_bytes) = (self.batch, self.max_bytes);
        let overflows = |dispatch: &Dispatch| {
            Dispatch::bytes(batch, dispatch.tables.start, table, end - dispatch.span.start) > max_bytes
        };
        if self.open.as_ref().is_some_and(overflows) {
            self.close();
        }
        let block = table_block(&batch.tables[table]);
        let dispatch = self.open.get_or_insert_with(|| Dispatch {
            span: start..start,
            tables: table..table,
            entries: block.start..block.start,
            groups: Vec::new(),
            slots: Vec::new(),
        });
        dispatch.span.end = end;
        dispatch.tables.end = table + 1;
        dispatch.entries.end = block.end;
        dispatch
    }

    /// A group of `WORKGROUP` jobs of one table from walk position `first` on.
    fn group(&mut self, first: usize, table: usize, horizon: u32) {
        let dispatch = self.reach(first, first + GROUP, table);
        dispatch.groups.push(Workgroup {
            first: (first - dispatch.span.start) as u32,
            count: GROUP as u32,
            table: (table - dispatch.tables.start) as u32,
            horizon,
            table_base: dispatch.tables.start as u32,
        });
    }

    /// A job that its table leaves over, for a mixed group of its mode.
    fn leftover(&mut self, p: usize, table: usize, mode: u32, horizon: u32) {
        if mode != self.pending_mode {
            self.mix();
            self.pending_mode = mode;
        }
        let dispatch = self.reach(p, p + 1, table);
        dispatch.slots.push((p - dispatch.span.start) as u32);
        self.pending += 1;
        self.pending_horizon = self.pending_horizon.max(horizon);
        if self.pending == GROUP {
            self.mix();
        }
    }

    /// Gather the pending slots into a mixed group.
    fn mix(&mut self) {
        let Some(dispatch) = self.open.as_mut().filter(|_| self.pending > 0) else { return };
        dispatch.groups.push(Workgroup {
            first: (dispatch.slots.len() - self.pending) as u32,
            count: self.pending as u32,
            table: MIXED,
            horizon: self.pending_horizon,
            table_base: dispatch.tables.start as u32,
        });
        self.pending = 0;
        self.pending_horizon = 0;
    }

    fn close(&mut self) {
        self.mix();
        self.dispatches.extend(self.open.take());
    }

    fn finish(mut self) -> Vec<Dispatch> {
        self.close();
        self.dispatches
    }
}
