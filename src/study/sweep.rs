//! Monte-Carlo sweeps: many independent days for every method on common random numbers, at
//! every demand level and detector-fault setting, each level's days and methods together (one
//! evaluation batch per period for all of them); checkpointed, and cut into shards.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::control::day::{check_decision, run_days, Day, Decision, MethodRun};
use crate::control::fuzzy::DEFAULT_RULES_NAME;
use crate::control::lineup::Lineup;
use crate::control::method::Method;
use crate::control::policy::Controller;
use crate::engine::batch::Backend;
use crate::error::{Error, Result};
use crate::export::atspm::{day_totals, LoggedDay};
use crate::model::arrivals::generate_day;
use crate::model::faults::Faults;
use crate::model::scenario::Scenario;
use crate::model::streams::day_seed;
use crate::output::checkpoint::Checkpoint;
use crate::report::atspm::PhaseTotals;
use crate::report::measures::{summarize, DayMeasures};
use crate::report::sweep::DayStats;
use crate::shard::set::ShardSet;
use crate::shard::Units;

/// A day's record in a shard's part: its statistics and what it adds to the measures, without
/// its compute time (kept in the shard's run.json, so that a rerun writes the same part).
#[derive(Serialize, Deserialize)]
pub struct DayPart {
    stats: DayStats,
    measures: DayMeasures,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    atspm: Option<Vec<PhaseTotals>>,
}

impl DayPart {
    pub fn split(mut stats: DayStats) -> (DayPart, f64) {
        let measures = std::mem::take(&mut stats.measures);
        let atspm = stats.atspm.take();
        let compute_s = std::mem::take(&mut stats.compute_s);
        (DayPart { stats, measures, atspm }, compute_s)
    }

    fn join(self, compute_s: f64) -> DayStats {
        DayStats { measures: self.measures, atspm: self.atspm, compute_s, ..self.stats }
    }
}

/// Which run of a sweep a record is: level, day and method.
#[derive(PartialEq)]
struct DayKey {
    scale: f64,
    faults: String,
    day: usize,
    seed: u64,
    method: Option<Method>,
}

impl DayKey {
    fn of(d: &DayStats) -> DayKey {
        DayKey { scale: d.scale, faults: d.faults.clone(), day: d.day, seed: d.seed, method: d.method }
    }
}

impl std::fmt::Display for DayKey {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let method = Method::label(self.method);
        write!(f, "day {} (seed {}) of {method} at x{} {}", self.day, self.seed, self.scale, self.faults)
    }
}

pub struct SweepSpec<'a> {
    pub scn: &'a Scenario,
    pub seed: u64,
    pub days: usize,
    pub scales: Vec<f64>,
    /// Detector faults; every demand scale is run with each.
    pub faults: Vec<Faults>,
    /// Whether every day of every method is also logged and measured as ATSPM measures it.
    pub atspm: bool,
}

impl SweepSpec<'_> {
    /// The levels in order: every demand scale with every fault setting.
    pub fn levels(&self) -> impl Iterator<Item = (f64, Faults)> + '_ {
        self.scales.iter().flat_map(|&s| self.faults.iter().map(move |&f| (s, f)))
    }

    pub fn level_labels(&self) -> Vec<(f64, String)> {
        self.levels().map(|(s, f)| (s, f.label())).collect()
    }

    /// The units of work, days at each level, level by level: what shards divide.
    pub fn units(&self) -> usize {
        self.days.saturating_mul(self.levels().count())
    }

    /// `units` as the days of each level, run together.
    pub fn groups(&self, units: Units) -> Vec<LevelDays> {
        (0..self.levels().count())
            .map(|level| LevelDays { level, days: units.within(level * self.days..(level + 1) * self.days) })
            .filter(|g| !g.days.is_empty())
            .collect()
    }

    /// The runs of `units`, in the order `run` returns them.
    fn keys(&self, units: Units, controllers: &[Controller]) -> Vec<DayKey> {
        let levels: Vec<(f64, Faults)> = self.levels().collect();
        let mut out = Vec::new();
        for u in units.iter() {
            let ((scale, faults), day) = (levels[u / self.days], u % self.days);
            for c in controllers {
                let seed = day_seed(self.seed, day);
                out.push(DayKey { scale, faults: faults.label(), day, seed, method: c.method });
            }
        }
        out
    }
}

/// Days `days` of level `level`, run together.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelDays {
    pub level: usize,
    pub days: Units,
}

impl SweepSpec<'_> {
    /// A line that identifies the sweep, so a checkpoint from another one is not resumed: every
    /// setting, and the scenario's and the rule base's contents by digest.
    pub fn fingerprint(&self, lineup: &Lineup, controllers: &[Controller]) -> String {
        let rules = controllers.iter().find_map(Controller::rules_digest);
        let names: Vec<&str> = lineup.methods(self.scn).into_iter().map(Method::name).collect();
        let s = &lineup.settings;
        format!(
            "sifrc sweep: scenario {} ({}, digest {:016x}), seed {}, days {}, scales {:?}, faults {:?}, \
             methods {}, prediction {:?}, internal reps {}, window {}, webster cycle {}, cycles {}, split step {}, candidates {}, \
             objective {}, rules {}{}{}",
            self.scn.name,
            self.scn.origin,
            self.scn.digest,
            self.seed,
            self.days,
            self.scales,
            self.faults.iter().map(Faults::label).collect::<Vec<_>>(),
            names.join(","),
            s.prediction,
            s.internal_reps,
            s.window_s,
            s.webster_cycle,
            s.cycles,
            s.split_step.map_or("auto".to_string(), |step| step.to_string()),
            s.candidates,
            s.objective,
            lineup.rules.as_ref().map_or(DEFAULT_RULES_NAME.to_string(), |r| r.display().to_string()),
            rules.map_or(String::new(), |d| format!(" (digest {d:016x})")),
            if self.atspm { ", ATSPM measures" } else { "" }
        )
    }
}

impl SweepSpec<'_> {
    /// Why `c` cannot be record `i` of this sweep's checkpoint of `groups`: records come group
    /// by group, period by period, each with one valid decision per day and method.
    fn check_record(
        &self,
        groups: &[LevelDays],
        controllers: &[Controller],
        i: usize,
        c: &Checkpointed,
    ) -> std::result::Result<(), String> {
        let periods = self.scn.periods;
        let group = groups.get(i / periods);
        if group.is_none_or(|g| (c.level, c.period) != (g.level, i % periods)) {
            let expected = group
                .map_or(format!("none: the sweep has {} periods", groups.len() * periods), |g| {
                    format!("level {} period {}", g.level, i % periods)
                });
            return Err(format!(
                "record {} is for level {} period {}, expected {expected} of {} levels",
                i + 1,
                c.level,
                c.period,
                self.levels().count()
            ));
        }
        let days: Vec<usize> = group.map_or(Vec::new(), |g| g.days.iter().collect());
        if c.decisions.len() != days.len() * controllers.len() {
            return Err(format!(
                "{} decisions, expected {} ({} days x {} methods)",
                c.decisions.len(),
                days.len() * controllers.len(),
                days.len(),
                controllers.len()
            ));
        }
        for (r, d) in c.decisions.iter().enumerate() {
            check_decision(self.scn, &controllers[r % controllers.len()], c.period, d)
                .map_err(|msg| format!("day {}: {msg}", days[r / controllers.len()]))?;
        }
        Ok(())
    }
}

/// One checkpoint line: every run's decision at one period of one demand level.
#[derive(Serialize, Deserialize)]
struct Checkpointed {
    level: usize,
    period: usize,
    decisions: Vec<Decision>,
}

/// A sweep's `units` (all of them, or a shard's) with these controllers, kept in `checkpoint`.
pub struct SweepRun<'a> {
    pub spec: &'a SweepSpec<'a>,
    pub units: Units,
    pub controllers: &'a [Controller],
    pub checkpoint: Checkpoint,
}

/// Run a sweep: per demand level, its days and every method together, so each period's
/// candidate evaluations form one batch. After every period its decisions are appended to
/// the checkpoint; with `resume`, a matching checkpoint's periods are replayed from their
/// recorded decisions (only the plant is re-simulated) and the sweep goes on from the first
/// period not recorded, with results identical to an uninterrupted run. `on_period` is called
/// after every period.
pub fn run_sweep(
    sweep: &SweepRun,
    backend: &dyn Backend,
    mut on_period: impl FnMut(),
) -> Result<Vec<DayStats>> {
    let (spec, controllers) = (sweep.spec, sweep.controllers);
    let groups = spec.groups(sweep.units);
    let (saved, mut log) =
        sweep.checkpoint.open(|i, c: &Checkpointed| spec.check_record(&groups, controllers, i, c))?;
    let levels: Vec<(f64, Faults)> = spec.levels().collect();
    let mut out = Vec::new();
    for group in &groups {
        let (level, (scale, faults)) = (group.level, levels[group.level]);
        let mut scn = spec.scn.scaled(scale)?;
        scn.faults = faults;
        let day_numbers: Vec<usize> = group.days.iter().collect();
        let seeds: Vec<u64> = day_numbers.iter().map(|&d| day_seed(spec.seed, d)).collect();
        let arrivals: Vec<_> = seeds.par_iter().map(|&seed| generate_day(&scn, seed)).collect();
        let days: Vec<Day> =
            seeds.iter().zip(&arrivals).map(|(&seed, a)| Day { seed, arrivals: a }).collect();
        let replay: Vec<Vec<Decision>> =
            saved.iter().filter(|c| c.level == level).map(|c| c.decisions.clone()).collect();
        let runs = run_days(&scn, &days, controllers, backend, &replay, |k, decisions| {
            if k >= replay.len() {
                log.append(&Checkpointed { level, period: k, decisions: decisions.to_vec() })?;
            }
            on_period();
            Ok(())
        })?;
        // One per run in order, or none at all.
        let mut atspm =
            if spec.atspm { atspm_totals(&scn, &days, controllers, &runs)? } else { Vec::new() }.into_iter();
        for (k, day_runs) in runs.iter().enumerate() {
            let at = DayAt { scale, faults: faults.label(), day: day_numbers[k], seed: seeds[k] };
            for run in day_runs {
                out.push(DayStats { atspm: atspm.next(), ..at.stats(&scn, run) });
            }
        }
    }
    Ok(out)
}

/// Every run's day as an event log, measured as ATSPM measures it: per day, per method (in
/// the order of `runs`), the totals per phase. Runs are logged in parallel, each on its own.
fn atspm_totals(
    scn: &Scenario,
    days: &[Day],
    controllers: &[Controller],
    runs: &[Vec<MethodRun>],
) -> Result<Vec<Vec<PhaseTotals>>> {
    let logged: Vec<LoggedDay> = (days.iter().zip(runs))
        .flat_map(|(day, day_runs)| {
            controllers.iter().zip(day_runs).map(|(c, run)| LoggedDay {
                run,
                mode: c.mode(),
                arrivals: day.arrivals,
                seed: day.seed,
            })
        })
        .collect();
    logged.par_iter().map(|day| day_totals(scn, day, None)).collect()
}

/// Which day of which level a run is.
struct DayAt {
    scale: f64,
    faults: String,
    day: usize,
    seed: u64,
}

impl DayAt {
    /// The record of one method's run on this day.
    fn stats(&self, scn: &Scenario, run: &MethodRun) -> DayStats {
        let summary = summarize(scn, &run.periods);
        DayStats {
            scale: self.scale,
            faults: self.faults.clone(),
            day: self.day,
            seed: self.seed,
            method: run.method,
            total_delay_veh_h: summary.total_delay_veh_h,
            avg_delay_s_per_veh: summary.avg_delay_s_per_veh,
            max_sqs: summary.max_sqs,
            mean_sqs: summary.mean_sqs,
            evaluations: run.evaluations(),
            evaluation_jobs: run.jobs,
            distrusted: run.distrusted(),
            level_of_service: summary.measures.level_of_service.to_string(),
            peak_critical_v_c: summary.measures.peak_critical_v_c,
            compute_s: run.compute_s,
            measures: DayMeasures::of(scn, &run.periods),
            atspm: None,
        }
    }
}

/// The days of a set of shards of this sweep, in the order one process makes them: every
/// record checked against the day, level and method it must be.
pub fn merged_days(spec: &SweepSpec, controllers: &[Controller], set: &ShardSet) -> Result<Vec<DayStats>> {
    let expected = spec.keys(Units::all(spec.units()), controllers);
    let records = set.records::<DayPart>(controllers.len())?;
    let mut days = Vec::with_capacity(records.len());
    for (record, key) in records.into_iter().zip(expected) {
        let theirs = DayKey::of(&record.value.stats);
        if theirs != key {
            return Err(record.error(format!("record for {theirs}, expected {key}")));
        }
        let compute_s = record.compute_s.ok_or_else(|| record.error("no compute time in run.json".into()))?;
        if record.value.atspm.is_some() != spec.atspm {
            let has = if spec.atspm { "no" } else { "unasked" };
            return Err(record.error(format!("{has} ATSPM measures for {key}")));
        }
        days.push(record.value.join(compute_s));
    }
    Ok(days)
}

/// Parse `A:B:STEP` (inclusive of B, within rounding) or a single scale `A`.
pub fn parse_scales(text: &str) -> Result<Vec<f64>> {
    let bad = |why: &str| {
        Error::Usage(format!("--demand-scale '{text}': {why} (expected A:B:STEP, e.g. 0.8:1.2:0.1)"))
    };
    let parts: Vec<f64> = text
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad("not numbers"))?;
    let scales = match parts[..] {
        [a] => vec![a],
        [a, b, step] => {
            if step.is_nan() || step <= 0.0 || b < a {
                return Err(bad("STEP must be positive and B at least A"));
            }
            let n = ((b - a) / step + 1e-9).floor();
            if n.is_nan() || n >= 1000.0 {
                return Err(bad("more than 1000 levels"));
            }
            let n = n as usize;
            (0..=n).map(|k| ((a + k as f64 * step) * 1e9).round() / 1e9).collect()
        }
        _ => return Err(bad("wrong number of parts")),
    };
    if scales.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(bad("scales must be positive"));
    }
    Ok(scales)
}
