//! A simulated day: the plant advanced one data period at a time, each period one job.
//! Queues, headway timers and the cycle in progress carry over from period to period.

use crate::arrivals::DayArrivals;
use crate::engine::{Backend, Batch};
use crate::error::Result;
use crate::layout::*;
use crate::scenario::Scenario;
use crate::signal::SignalPlan;

/// One period as it happened: the plan ordered for it and what the plant did.
#[derive(Clone, Debug)]
pub struct PeriodRecord {
    pub plan: SignalPlan,
    pub result: JobResult,
}

/// The state of the empty intersection at the start of a day, cycle starting now.
pub fn initial_state(cycle: u32) -> PlantState {
    PlantState {
        cycle,
        cross_age: [AGE_CAP; APPROACHES],
        ..PlantState::default()
    }
}

/// One day's plant between periods.
pub struct DayPlant<'a> {
    scn: &'a Scenario,
    arrivals: &'a DayArrivals,
    state: PlantState,
    period: usize,
}

impl<'a> DayPlant<'a> {
    pub fn new(scn: &'a Scenario, arrivals: &'a DayArrivals) -> Self {
        DayPlant {
            scn,
            arrivals,
            state: initial_state(scn.cycle),
            period: 0,
        }
    }

    pub fn period(&self) -> usize {
        self.period
    }

    /// Lane `l`'s entries for the coming period: the vehicles still queued (carried over; their
    /// times no longer matter) followed by the period's arrivals, times made period-relative.
    pub fn period_lane(&self, l: usize) -> Vec<u32> {
        let t0 = self.period as u32 * self.scn.period_s;
        self.arrivals
            .window(l, t0, self.scn.period_s, self.state.queue[l])
    }

    /// The job that runs the coming period under `plan`. A cycle that starts exactly at the
    /// boundary takes the new plan; one in progress finishes under the old one.
    pub fn job(&self, plan: SignalPlan, table: u32) -> Job {
        let mut state = self.state;
        if state.cycle_pos == 0 {
            state.cycle = plan.cycle;
            state.green_a = plan.green_a;
        }
        Job {
            table,
            horizon: self.scn.period_s,
            next_cycle: plan.cycle,
            next_green_a: plan.green_a,
            state,
        }
    }

    /// Add this period's job (and its table) to `batch`.
    pub fn push_job(&self, batch: &mut Batch, plan: SignalPlan) {
        let lanes: Vec<Vec<u32>> = (0..LANES).map(|l| self.period_lane(l)).collect();
        let table = batch.add_table(|l| &lanes[l]);
        batch.jobs.push(self.job(plan, table));
    }

    pub fn absorb(&mut self, result: &JobResult) {
        self.state = result.end;
        self.period += 1;
    }
}

/// Run a whole day; `decide(k, history)` orders the plan for period `k` from what happened
/// before it.
pub fn run_day(
    scn: &Scenario,
    arrivals: &DayArrivals,
    backend: &dyn Backend,
    mut decide: impl FnMut(usize, &[PeriodRecord]) -> Result<SignalPlan>,
) -> Result<Vec<PeriodRecord>> {
    let mut plant = DayPlant::new(scn, arrivals);
    let mut history: Vec<PeriodRecord> = Vec::with_capacity(scn.periods);
    for k in 0..scn.periods {
        let plan = decide(k, &history)?;
        let mut batch = Batch::new(scn.plant_params());
        plant.push_job(&mut batch, plan);
        let result = backend.run(&batch)?[0];
        plant.absorb(&result);
        history.push(PeriodRecord { plan, result });
    }
    Ok(history)
}
