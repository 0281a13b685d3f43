//! A simulated day second by second: what every phase showed (a plan method's cycles, an
//! in-plant controller's rings, the field log's greens) and where the plant stood after each
//! second. The SUMO program and the ATSPM event log both read the day this way.

use crate::control::day::{DayPlant, MethodRun};
use crate::engine::batch::{Batch, Mode};
use crate::engine::layout::*;
use crate::engine::plant::{ring_phase, Walk};
use crate::error::{Error, Result};
use crate::model::arrivals::DayArrivals;
use crate::model::field::FieldTiming;
use crate::model::intersection::indication::{lights, Interval, Lights, Lit, RingClock};
use crate::model::intersection::phasing::Phase;
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::scenario::Scenario;
use crate::model::signal::period_job;

/// One second of a period as re-run: the state it started from (which holds what the signal
/// showed in it), and per lane group the vehicles left queued at its end and those that left
/// in it.
pub struct TracedSecond {
    pub shown: PlantState,
    pub queue: [u32; LANES],
    pub departed: [u32; LANES],
}

impl TracedSecond {
    /// Whether a vehicle stood at or crossed lane group `l`'s stop line in the second, after
    /// its arrivals.
    pub fn occupied(&self, l: usize) -> bool {
        self.queue[l] + self.departed[l] > 0
    }
}

/// One period re-run second by second.
pub struct PeriodTrace {
    pub period: usize,
    pub seconds: Vec<TracedSecond>,
}

/// Re-run every period of `run` (a day that controller mode `mode` ran) on the scalar plant,
/// reading the plant between its seconds, and hand each period to `visit` in order. Each
/// period must end where the run's period did (on any backend: they agree bit for bit).
pub fn trace_periods(
    scn: &Scenario,
    arrivals: &DayArrivals,
    run: &MethodRun,
    mode: Mode,
    mut visit: impl FnMut(&PeriodTrace) -> Result<()>,
) -> Result<()> {
    let mut plant = DayPlant::new(scn, arrivals);
    for record in &run.periods {
        let mut batch = Batch::new(scn.plant_params());
        let table = plant.add_table(&mut batch, mode);
        let job = Job { mode: mode.code(), ..period_job(plant.state, &record.plan, table, scn.period_s) };
        let mut walk = Walk::new(&batch.params, &batch.tables, &batch.entries, &job);
        let mut seconds = Vec::with_capacity(scn.period_s as usize);
        for t in 0..job.horizon {
            let (shown, left) = (walk.s, walk.head);
            walk.second(&job, t);
            let departed = std::array::from_fn(|l| walk.head[l] - left[l]);
            seconds.push(TracedSecond { shown, queue: walk.s.queue, departed });
        }
        let result = walk.end(&job);
        if result.end != record.result.end {
            return Err(Error::Output(format!(
                "the re-run of period {} did not end where the day did",
                plant.period + 1
            )));
        }
        visit(&PeriodTrace { period: plant.period, seconds })?;
        plant.absorb(&result);
    }
    Ok(())
}

/// What every phase showed in every second of a day that an in-plant controller (`mode`)
/// ran as `run`: each period re-run (`trace_periods`), each second's lights read from the
/// state it started from (`ring_lights`).
pub fn realised_lights(
    scn: &Scenario,
    arrivals: &DayArrivals,
    run: &MethodRun,
    mode: Mode,
) -> Result<Vec<Lights>> {
    let params = scn.plant_params();
    let mut out = Vec::with_capacity(run.periods.len() * scn.period_s as usize);
    trace_periods(scn, arrivals, run, mode, |trace| {
        out.extend(trace.seconds.iter().map(|s| ring_lights(&s.shown, &params, scn)));
        Ok(())
    })?;
    Ok(out)
}

/// What each ring's interval in `s` shows: its phase's green, or in its change interval the
/// yellow and then the all-red, with the seconds into the green or the change interval (as
/// `RingPlan::rings_at` counts them); nothing at the barrier.
pub fn ring_lights(s: &PlantState, params: &PlantParams, scn: &Scenario) -> Lights {
    let clocks: Vec<Option<RingClock>> = (0..RINGS)
        .map(|ring| {
            let at = s.ring_interval[ring];
            if at == AT_BARRIER {
                return None;
            }
            let phase = ring_phase(params, ring, s.side, at);
            let pos = s.ring_pos[ring];
            let interval = match at % 2 {
                0 => Interval::Green,
                _ if pos < scn.phase_times[phase as usize - 1].yellow => Interval::Yellow,
                _ => Interval::AllRed,
            };
            Some(RingClock { phase: phase as Phase, interval, pos })
        })
        .collect();
    lights(&clocks)
}

/// The period second `t` falls in, the last one after the day.
pub fn period_of(scn: &Scenario, t: u64, periods: usize) -> usize {
    ((t / scn.period_s as u64) as usize).min(periods - 1)
}

/// Whole cycles from the day's start until at least `seconds`, each of the plan `at` gives
/// for its first second.
pub fn plan_lights(scn: &Scenario, seconds: u64, at: impl Fn(u64) -> RingPlan) -> Vec<Lights> {
    let (phasing, times) = (&scn.intersection.phasing, &scn.phase_times);
    let mut out = Vec::new();
    while (out.len() as u64) < seconds {
        let plan = at(out.len() as u64);
        out.extend((0..plan.cycle).map(|t| plan.lights_at(phasing, times, t)));
    }
    out
}

/// The plans a method ordered over its day, cycle by cycle: a cycle starting at t runs the
/// plan of the period t falls in.
pub fn run_lights(scn: &Scenario, run: &MethodRun, seconds: u64) -> Vec<Lights> {
    plan_lights(scn, seconds, |t| run.periods[period_of(scn, t, run.periods.len())].plan)
}

/// The logged greens over `seconds`: each phase's green, yellow and red clearance, with the
/// seconds into the green or into the change interval.
pub fn field_lights(field: &FieldTiming, seconds: u64) -> Vec<Lights> {
    let mut out = vec![[None; 8]; seconds as usize];
    for g in &field.greens {
        for (t, interval, pos) in g.seconds().take_while(|&(t, ..)| (t as u64) < seconds) {
            out[t as usize][g.phase as usize - 1] = Some(Lit { interval, pos });
        }
    }
    out
}
