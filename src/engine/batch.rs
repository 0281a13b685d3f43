//! A batch is many plant jobs over shared arrival tables; a backend runs it. The CPU backend
//! (`cpu.rs`) and the GPU backend consume the same flat buffers.

use crate::engine::layout::*;
use crate::error::Result;

/// Jobs and the arrival tables they read, laid out flat for either backend. Tables are made
/// only by `add_table`, so each table's lanes and events are one block of `entries`, right
/// after the previous table's (the GPU backend uploads blocks of consecutive tables).
#[derive(Clone, Debug, Default)]
pub struct Batch {
    pub params: PlantParams,
    pub tables: Vec<ArrivalTable>,
    pub entries: Vec<u32>,
    pub jobs: Vec<Job>,
}

impl Batch {
    pub fn new(params: PlantParams) -> Batch {
        Batch { params, ..Batch::default() }
    }

    /// Append a table of `vehicles` (per approach, in arrival order, times from the job
    /// start); returns its index for `Job::table`.
    pub fn add_table(&mut self, vehicles: &[Vec<u32>]) -> u32 {
        self.add_queued_table(&Carried::default(), vehicles, &[], &[])
    }

    /// As `add_table`, for a job that starts with vehicles queued (`Carried`), with the
    /// pedestrians' pushes of the button (`pack_pedestrian`, in time order) for actuated jobs,
    /// and the signal of each second (`pack_field_second`) for field jobs.
    pub fn add_queued_table(
        &mut self,
        carried: &Carried,
        vehicles: &[Vec<u32>],
        pedestrians: &[u32],
        signal: &[u32],
    ) -> u32 {
        let mut table = ArrivalTable::default();
        let waiting = |i: usize| carried.entry.get(i).into_iter().flatten();
        for (i, approach) in vehicles.iter().enumerate() {
            table.conflicts[i] = self.entries.len() as u32;
            let conflicting = approach.iter().filter(|&&v| vehicle_movement(v) != LEFT);
            self.entries.extend(conflicting.map(|&v| vehicle_time(v)));
            self.entries.push(NEVER);
        }
        let fixed = self.params.lane_choice == LANE_CHOICE_FIXED;
        for (i, approach) in vehicles.iter().enumerate() {
            // Under the shortest-queue choice the lists stay empty (the state knows lane L).
            table.lane_l[i] = self.entries.len() as u32;
            if fixed {
                self.entries.extend(carried.lane_l.get(i).into_iter().flatten());
                let lane_l = waiting(i).chain(approach).filter(|&&v| vehicle_lane(v) == LANE_L);
                self.entries.extend(lane_l.map(|&v| vehicle_movement(v)));
            }
        }
        let bounded = self.params.storage.iter().any(|&s| s != UNBOUNDED);
        for (i, approach) in vehicles.iter().enumerate() {
            // With unbounded lanes no entry queue forms, and the lists stay empty.
            table.vehicles[i] = self.entries.len() as u32;
            if bounded {
                self.entries.extend(waiting(i).chain(approach));
            }
        }
        let mut events: Vec<u32> = vehicles.iter().flatten().copied().collect();
        // Stable: each approach's vehicles keep their arrival order.
        events.sort_by_key(|&v| vehicle_time(v));
        table.events = self.entries.len() as u32;
        table.events_len = events.len() as u32;
        self.entries.extend_from_slice(&events);
        table.pedestrians = self.entries.len() as u32;
        table.pedestrians_len = pedestrians.len() as u32;
        self.entries.extend_from_slice(pedestrians);
        table.signal = self.entries.len() as u32;
        table.signal_len = signal.len() as u32;
        self.entries.extend_from_slice(signal);
        self.tables.push(table);
        self.tables.len() as u32 - 1
    }

    /// Empty for the next jobs, keeping the memory of its lists.
    pub fn clear(&mut self) {
        self.tables.clear();
        self.entries.clear();
        self.jobs.clear();
    }

    /// Simulated intersection-seconds in the batch.
    pub fn isec(&self) -> u64 {
        self.jobs.iter().map(|j| j.horizon as u64).sum()
    }
}

/// What a job inherits from the one before it that its table must list, per approach (empty
/// when nothing is queued): under the fixed lane assignment the movements of the vehicles
/// queued in lane L, and the vehicles waiting in the entry queue, head first.
#[derive(Clone, Debug, Default)]
pub struct Carried {
    pub lane_l: Vec<Vec<u32>>,
    pub entry: Vec<Vec<u32>>,
}

/// The state of the empty intersection at the start of a day, cycle starting now.
pub fn initial_state(cycle: u32) -> PlantState {
    PlantState { cycle, cross_age: [AGE_CAP; APPROACHES], ..PlantState::default() }
}

/// How the signal of a job decides, second by second (`Job::mode`): a plan's cycle and split,
/// in the plant from what its stop-bar detectors see, or as a real controller showed it (its
/// table's field timing) (docs/model.md, "Plan modes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Plan,
    Actuated,
    MaxPressure,
    Field,
}

impl Mode {
    /// The mode's number in a `Job`.
    pub const fn code(self) -> u32 {
        match self {
            Mode::Plan => MODE_PLAN,
            Mode::Actuated => MODE_ACTUATED,
            Mode::MaxPressure => MODE_MAX_PRESSURE,
            Mode::Field => MODE_FIELD,
        }
    }
}

/// Something that runs batches. Results come back in job order.
pub trait Backend: Send + Sync {
    fn name(&self) -> String;
    /// The batch's results into `out`, in job order; a backend may reuse `out`'s memory.
    fn run_into(&self, batch: &Batch, out: &mut Vec<JobResult>) -> Result<()>;
    /// As `run_into`, into a new vector.
    fn run(&self, batch: &Batch) -> Result<Vec<JobResult>> {
        let mut results = Vec::new();
        self.run_into(batch, &mut results)?;
        Ok(results)
    }
    /// `runs` timed runs of the plant kernel alone on `batch`, its data already resident on the
    /// device, each lasting at least `min_run_s`: `None` for a backend with no device to keep
    /// data on.
    fn kernel_seconds(
        &self,
        _batch: &Batch,
        _runs: usize,
        _min_run_s: f64,
        _tick: &mut dyn FnMut(),
    ) -> Option<Result<Timing>> {
        None
    }
}

/// A batch and its results kept from one batch to the next: a rule base's chunk or a sweep's
/// period of searches lays out hundreds of MB, which fresh allocations would have the kernel
/// fault in page by page each time (docs/benchmarks.md, "Memory kept").
#[derive(Debug, Default)]
pub struct Reused {
    pub batch: Batch,
    results: Vec<JobResult>,
}

impl Reused {
    /// The emptied batch, for jobs under `params`.
    pub fn start(&mut self, params: PlantParams) -> &mut Batch {
        self.batch.clear();
        self.batch.params = params;
        &mut self.batch
    }

    /// The batch's results, in job order.
    pub fn run(&mut self, backend: &dyn Backend) -> Result<&[JobResult]> {
        backend.run_into(&self.batch, &mut self.results)?;
        Ok(&self.results)
    }
}

/// Most runs of a batch in one timed run.
const MAX_REPEATS: usize = 1_000_000;

/// Timed runs of a batch: each the batch run `repeats` times back to back.
#[derive(Clone, Debug)]
pub struct Timing {
    pub repeats: usize,
    /// Wall seconds of each timed run.
    pub seconds: Vec<f64>,
}

impl Timing {
    /// `runs` timed runs of `run(n)`, which runs a batch `n` times back to back, each at least
    /// `min_run_s` long: after one warm-up run (whose first-touch costs would make the batch
    /// look slower than it is), untimed calibration runs grow `n` until one lasts that long;
    /// `tick` after each timed run.
    pub fn take(
        runs: usize,
        min_run_s: f64,
        tick: &mut dyn FnMut(),
        mut run: impl FnMut(usize) -> Result<()>,
    ) -> Result<Timing> {
        run(1)?;
        let mut timed = |n: usize| -> Result<f64> {
            let t = std::time::Instant::now();
            run(n)?;
            Ok(t.elapsed().as_secs_f64())
        };
        let mut repeats = 1;
        loop {
            let s = timed(repeats)?;
            if s >= min_run_s || repeats >= MAX_REPEATS {
                break;
            }
            // A tenth more than the last run asks for, and at least twice as many.
            let enough = (repeats as f64 * 1.1 * min_run_s / s.max(1e-9)).ceil() as usize;
            repeats = enough.max(2 * repeats).min(MAX_REPEATS);
        }
        let mut seconds = Vec::with_capacity(runs);
        for _ in 0..runs {
            seconds.push(timed(repeats)?);
            tick();
        }
        Ok(Timing { repeats, seconds })
    }
}
