//! Simulated days: the plant advanced one data period at a time, each period one job, with
//! queues, headway timers and the cycle in progress carried over. Many days and methods
//! advance together, period by period, so that one period's candidate evaluations for all of
//! them form one batch and their plant periods another.

use rayon::prelude::*;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::control::estimate::{DataFault, Estimate, Observation};
use crate::control::method::Method;
use crate::control::policy::{Controller, Proposal};
use crate::control::search::SearchOutcome;
use crate::engine::batch::{initial_state, Backend, Batch, Carried, Mode, Reused};
use crate::engine::budget::{Cost, ENTRY_BYTES, JOB_BYTES};
use crate::engine::layout::*;
use crate::engine::plant::first_intervals;
use crate::error::{Error, Result};
use crate::model::arrivals::DayArrivals;
use crate::model::faults::{Counters, Counts};
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::scenario::Scenario;
use crate::model::signal::{in_progress, period_job};

/// One period as it happened: the plan ordered for it and what the plant did.
#[derive(Clone, Debug)]
pub struct PeriodRecord {
    pub plan: RingPlan,
    pub result: JobResult,
    /// Candidate splits the controller evaluated for this period (0: no search).
    pub evaluations: usize,
    /// Approaches whose last counts the controller did not trust when it decided, and why
    /// (it fell back to the historical profile for them).
    pub distrusted: [Option<DataFault>; APPROACHES],
}

/// One day's plant between periods.
pub struct DayPlant<'a> {
    scn: &'a Scenario,
    arrivals: &'a DayArrivals,
    pub(crate) state: PlantState,
    pub(crate) period: usize,
}

impl<'a> DayPlant<'a> {
    /// The day's first second: the scenario's cycle starting, and an in-plant controller's
    /// rings each at its first phase.
    pub fn new(scn: &'a Scenario, arrivals: &'a DayArrivals) -> Self {
        let ring_interval = first_intervals(&scn.plant_params());
        let state = PlantState { ring_interval, ..initial_state(scn.cycle) };
        DayPlant { scn, arrivals, state, period: 0 }
    }

    /// Add the coming period's job under `plan` in plan mode `mode` (and its table) to
    /// `batch`: the period's arrivals, after the vehicles still queued (which the state
    /// carries), and those of the next `critical_gap` seconds, which lefts near the end look
    /// ahead to (a job never admits vehicles past its horizon); and, actuated, the period's
    /// pedestrians.
    pub fn push_job(&self, batch: &mut Batch, plan: &RingPlan, mode: Mode) {
        let table = self.add_table(batch, mode);
        batch.jobs.push(Job { mode: mode.code(), ..period_job(self.state, plan, table, self.scn.period_s) });
    }

    /// The coming period's table (as `push_job` describes it) in `batch`; returns its index.
    pub(crate) fn add_table(&self, batch: &mut Batch, mode: Mode) -> u32 {
        let t0 = self.period as u32 * self.scn.period_s;
        let (queued, waiting) =
            (|i: usize| self.state.queue[lane_index(i, LANE_L)], |i: usize| self.state.entry[i]);
        let lane_l: Vec<Vec<u32>> = match batch.params.lane_choice {
            LANE_CHOICE_FIXED => {
                (0..APPROACHES).map(|i| self.arrivals.lane_l_queue(i, t0, queued(i), waiting(i))).collect()
            }
            _ => Vec::new(),
        };
        let entry = (0..APPROACHES).map(|i| self.arrivals.entry_queue(i, t0, waiting(i))).collect();
        let len = self.scn.period_s + batch.params.critical_gap;
        // Only the actuated controller answers the pedestrians' buttons.
        let pedestrians = match mode {
            Mode::Actuated => self.arrivals.pedestrian_window(t0, self.scn.period_s),
            _ => Vec::new(),
        };
        let signal = match (&self.scn.field, mode) {
            (Some(field), Mode::Field) => field.signal(t0, self.scn.period_s),
            _ => &[],
        };
        let carried = Carried { lane_l, entry };
        batch.add_queued_table(&carried, &self.arrivals.windows(t0, len), &pedestrians, signal)
    }

    pub fn absorb(&mut self, result: &JobResult) {
        self.state = result.end;
        self.period += 1;
    }

    /// True arrivals of the coming period per approach (for the oracle predictor only).
    fn coming_arrivals(&self) -> [u32; APPROACHES] {
        let t0 = self.period as u32 * self.scn.period_s;
        std::array::from_fn(|i| self.arrivals.count(i, t0, t0 + self.scn.period_s) as u32)
    }
}

/// One method's day.
#[derive(Clone, Debug)]
pub struct MethodRun {
    /// The controller's method (none for a schedule given outright).
    pub method: Option<Method>,
    pub periods: Vec<PeriodRecord>,
    /// Candidate-evaluation jobs run for this method (candidates x internal replications).
    pub jobs: u64,
    /// Controller compute time: its own work, plus its share (by jobs) of the shared
    /// evaluation batches.
    pub compute_s: f64,
}

impl MethodRun {
    /// The method's name, or "plan" for a schedule given outright.
    pub fn label(&self) -> &'static str {
        Method::label(self.method)
    }

    pub fn evaluations(&self) -> usize {
        self.periods.iter().map(|p| p.evaluations).sum()
    }

    /// Approach-periods whose counts the controller distrusted.
    pub fn distrusted(&self) -> usize {
        self.periods.iter().flat_map(|p| p.distrusted).filter(Option::is_some).count()
    }
}

/// What one controller decided at one boundary, and what deciding cost. Enough to replay a
/// period without deciding again: the plant is deterministic given the plans.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub plan: RingPlan,
    pub evaluations: usize,
    pub jobs: u64,
    pub compute_s: f64,
    pub distrusted: [Option<DataFault>; APPROACHES],
}

/// A day (its seed and arrivals) to run every controller on.
pub struct Day<'a> {
    pub seed: u64,
    pub arrivals: &'a DayArrivals,
}

/// One controller on one day, between periods.
struct Run<'a> {
    plant: DayPlant<'a>,
    counters: Counters,
    /// What the detectors reported, period by period.
    history: Vec<Counts>,
    out: MethodRun,
}

/// Every run's decision for period `k`. All searches go into one evaluation batch; its time is
/// shared out by jobs (all of them simulate one period).
fn decide(
    scn: &Scenario,
    k: usize,
    runs: &[Run],
    days: &[Day],
    controllers: &[Controller],
    backend: &dyn Backend,
    reused: &mut Reused,
) -> Result<Vec<Decision>> {
    let controller_of = |r: usize| &controllers[r % controllers.len()];
    let seed_of = |r: usize| days[r / controllers.len()].seed;
    // Each run's proposal depends only on its own history: made in parallel, then its jobs
    // go into the batch in run order.
    let proposed: Vec<(Proposal, f64, [Option<DataFault>; APPROACHES])> = runs
        .par_iter()
        .enumerate()
        .map(|(r, run)| {
            let t = Instant::now();
            let s = &run.plant.state;
            let plans: Vec<RingPlan> = run.out.periods.iter().map(|p| p.plan).collect();
            let obs = Observation {
                period: k,
                history: &run.history,
                estimate: Estimate::of(scn, &run.history, &plans),
                cycle_pos: s.cycle_pos,
                plan_in_progress: in_progress(s),
                model_seed: seed_of(r),
                oracle_next: controller_of(r).wants_oracle().then(|| run.plant.coming_arrivals()),
            };
            let proposal = controller_of(r).propose(scn, &obs);
            (proposal, t.elapsed().as_secs_f64(), obs.estimate.distrusted)
        })
        .collect();
    let searches = reused.start(scn.plant_params());
    let mut proposals = Vec::with_capacity(runs.len());
    for (proposal, own_s, distrusted) in proposed {
        let t = Instant::now();
        let first_job = searches.jobs.len();
        if let Proposal::Search(search) = &proposal {
            search.push_jobs(searches);
        }
        let own_s = own_s + t.elapsed().as_secs_f64();
        proposals.push((proposal, first_job..searches.jobs.len(), own_s, distrusted));
    }
    let t = Instant::now();
    let searched = searches.jobs.len();
    let results = if searched == 0 { &[] } else { reused.run(backend)? };
    let per_job_s = t.elapsed().as_secs_f64() / searched.max(1) as f64;
    Ok(proposals
        .into_iter()
        .map(|(proposal, jobs, own_s, distrusted)| {
            let t = Instant::now();
            let (plan, evaluations) = match &proposal {
                Proposal::Plan(p) => (*p, 0),
                Proposal::Search(s) => {
                    let SearchOutcome { plan, .. } = s.pick(&results[jobs.clone()]);
                    (plan, s.plans.len())
                }
            };
            let compute_s = own_s + t.elapsed().as_secs_f64() + per_job_s * jobs.len() as f64;
            Decision { plan, evaluations, jobs: jobs.len() as u64, compute_s, distrusted }
        })
        .collect())
}

/// Why `d` cannot be `c`'s decision at `period` (a checkpoint is read as untrusted input).
pub fn check_decision(
    scn: &Scenario,
    c: &Controller,
    period: usize,
    d: &Decision,
) -> std::result::Result<(), String> {
    let label = Method::label(c.method);
    let plan = d.plan;
    if !scn.is_feasible(&plan) {
        return Err(format!("{label}: plan of {plan} is not feasible"));
    }
    if c.scheduled(period).is_some_and(|p| p != plan) {
        return Err(format!("{label}: plan of {plan} is not its schedule"));
    }
    if d.evaluations > c.candidates(scn) || d.jobs != (d.evaluations * c.internal_reps()) as u64 {
        return Err(format!(
            "{label}: {} evaluations in {} jobs is not one of its searches",
            d.evaluations, d.jobs
        ));
    }
    if !(d.compute_s.is_finite() && d.compute_s >= 0.0) {
        return Err(format!("{label}: compute_s {} is not a time", d.compute_s));
    }
    Ok(())
}

/// What `run_days` needs for `days` days of every controller, `levels` times over (one
/// demand level after another, at most `max_scale` times the scenario's counts).
pub fn days_cost(
    scn: &Scenario,
    controllers: &[Controller],
    days: usize,
    levels: usize,
    max_scale: f64,
) -> Cost {
    let (days, periods) = (days as f64, scn.periods as f64);
    // Expected vehicles of a day, with room for chance; a period's table also carries a queue.
    let vehicles = scn.expected_vehicles() * max_scale * 1.2 + 100.0;
    let table_bytes = 112.0 + 4.0 * vehicles / periods * ENTRY_BYTES;
    let methods = controllers.len() as f64;
    let searches: f64 =
        controllers.iter().filter(|c| c.candidates(scn) > 0).map(|c| c.internal_reps() as f64).sum();
    let candidates: f64 = controllers.iter().map(|c| (c.candidates(scn) * c.internal_reps()) as f64).sum();
    let candidate_isec: f64 = controllers
        .iter()
        .map(|c| (c.candidates(scn) * c.internal_reps()) as f64 * c.search_horizon(scn) as f64)
        .sum();
    // Per period: the searches of every day and method, then one plant job each.
    let period_jobs = days * (candidates + methods);
    let record_bytes = std::mem::size_of::<PeriodRecord>() as f64 + 200.0; // and its checkpoint line
    Cost {
        bytes: days * vehicles * 4.0
            + period_jobs * JOB_BYTES
            + days * (searches + methods) * table_bytes
            + days * methods * periods * record_bytes,
        jobs: levels as f64 * periods * period_jobs,
        isec: levels as f64 * periods * days * (candidate_isec + methods * scn.period_s as f64),
    }
}

/// Run every controller on every day, period by period; returns `[day][controller]`.
/// The first `replay.len()` periods take their decisions from `replay` instead of deciding
/// (to resume from a checkpoint); `on_period(k, decisions)` is called after each period.
pub fn run_days(
    scn: &Scenario,
    days: &[Day],
    controllers: &[Controller],
    backend: &dyn Backend,
    replay: &[Vec<Decision>],
    mut on_period: impl FnMut(usize, &[Decision]) -> Result<()>,
) -> Result<Vec<Vec<MethodRun>>> {
    let mut runs: Vec<Run> = days
        .iter()
        .flat_map(|d| {
            controllers.iter().map(move |c| Run {
                plant: DayPlant::new(scn, d.arrivals),
                counters: Counters::new(scn.faults, d.seed),
                history: Vec::with_capacity(scn.periods),
                out: MethodRun {
                    method: c.method,
                    periods: Vec::with_capacity(scn.periods),
                    jobs: 0,
                    compute_s: 0.0,
                },
            })
        })
        .collect();
    let mut searches = Reused::default();
    for k in 0..scn.periods {
        let decisions = match replay.get(k) {
            Some(d) if d.len() == runs.len() => d.clone(),
            Some(d) => {
                return Err(Error::Usage(format!(
                    "checkpoint has {} decisions for period {k}, expected {}",
                    d.len(),
                    runs.len()
                )))
            }
            None => decide(scn, k, &runs, days, controllers, backend, &mut searches)?,
        };
        let mut plant = Batch::new(scn.plant_params());
        for (r, (run, d)) in runs.iter().zip(&decisions).enumerate() {
            run.plant.push_job(&mut plant, &d.plan, controllers[r % controllers.len()].mode());
        }
        let results = backend.run(&plant)?;
        for ((run, result), d) in runs.iter_mut().zip(&results).zip(&decisions) {
            run.plant.absorb(result);
            run.history.push(run.counters.read(k, result.arrived, result.departed));
            run.out.periods.push(PeriodRecord {
                plan: d.plan,
                result: *result,
                evaluations: d.evaluations,
                distrusted: d.distrusted,
            });
            run.out.jobs += d.jobs;
            run.out.compute_s += d.compute_s;
        }
        on_period(k, &decisions)?;
    }
    let per_day = controllers.len();
    let mut out: Vec<Vec<MethodRun>> = Vec::with_capacity(days.len());
    for (r, run) in runs.into_iter().enumerate() {
        if r % per_day == 0 {
            out.push(Vec::with_capacity(per_day));
        }
        out.last_mut().expect("pushed above").push(run.out);
    }
    Ok(out)
}

/// Run one controller on one day.
pub fn run_day(
    scn: &Scenario,
    day: Day,
    controller: &Controller,
    backend: &dyn Backend,
) -> Result<MethodRun> {
    let mut runs = run_days(scn, &[day], std::slice::from_ref(controller), backend, &[], |_, _| Ok(()))?;
    Ok(runs.remove(0).remove(0))
}

/// The first `seconds` of a day under `plan`, second by second: element `t` is the state and
/// counts after second `t` (one job per horizon 1..=seconds, all in one batch).
pub fn trace_start(
    scn: &Scenario,
    arrivals: &DayArrivals,
    plan: &RingPlan,
    seconds: u32,
    backend: &dyn Backend,
) -> Result<Vec<JobResult>> {
    let mut batch = Batch::new(scn.plant_params());
    let table = batch.add_table(&arrivals.windows(0, seconds + batch.params.critical_gap));
    let start = initial_state(plan.cycle);
    batch.jobs = (1..=seconds).map(|h| period_job(start, plan, table, h)).collect();
    backend.run(&batch)
}
