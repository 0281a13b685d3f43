//! The day's signal program for SUMO: the stages the plant showed (a plan method's cycles, or
//! an in-plant controller's second-by-second replay) as one static program, its state strings
//! in the export's link order, crossings after the vehicles.

use std::fmt::Write as _;

use super::{connection_lines, links, Layout};
use crate::control::day::MethodRun;
use crate::engine::layout::*;
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::phases::Crosswalk;
use crate::model::scenario::Scenario;

/// The vehicle links' part of a state string: green (permissive lefts yield: `g`) or yellow for
/// the phase's approaches, red for the others.
fn state(phase: Option<usize>, yellow: bool) -> String {
    links()
        .iter()
        .map(|&(i, _, m)| match phase {
            Some(p) if i % 2 == p && yellow => 'y',
            Some(p) if i % 2 == p && m == LEFT => 'g',
            Some(p) if i % 2 == p => 'G',
            _ => 'r',
        })
        .collect()
}

/// One stretch of the signal: `seconds` of phase `phase`'s green or yellow, or of all red.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stage {
    seconds: u32,
    phase: Option<usize>,
    yellow: bool,
}

impl Stage {
    const fn all_red(seconds: u32) -> Stage {
        Stage { seconds, phase: None, yellow: false }
    }

    /// The stage as (seconds, state string) steps. A crossing shows walk (`G`) for its walk
    /// time from the onset of its phase's green and don't walk (`r`) after it: no pedestrian
    /// starts in the clearance, as under the flashing don't walk.
    fn steps(&self, crossings: &[Crosswalk]) -> Vec<(u32, String)> {
        let vehicles = state(self.phase, self.yellow);
        let green = self.phase.filter(|_| !self.yellow);
        let walks = |p: usize| crossings.iter().filter(move |c| c.phase() == p).map(|c| c.walk);
        let mut cuts: Vec<u32> =
            green.map_or(Vec::new(), |p| walks(p).filter(|&w| w < self.seconds).collect());
        cuts.extend([0, self.seconds]);
        cuts.sort_unstable();
        cuts.dedup();
        (cuts.windows(2))
            .map(|w| {
                let walking = |c: &Crosswalk| green == Some(c.phase()) && w[0] < c.walk;
                let peds: String = crossings.iter().map(|c| if walking(c) { 'G' } else { 'r' }).collect();
                (w[1] - w[0], format!("{vehicles}{peds}"))
            })
            .collect()
    }
}

/// The cycles the plant ran: a cycle starting at t runs the plan ordered at the last period
/// boundary at or before t, until `end`.
fn cycles(scn: &Scenario, run: &MethodRun, end: u64) -> Vec<RingPlan> {
    let mut out = Vec::new();
    let mut t = 0u64;
    while t < end {
        let k = ((t / scn.period_s as u64) as usize).min(run.periods.len() - 1);
        let plan = run.periods[k].plan;
        out.push(plan);
        t += plan.cycle as u64;
    }
    out
}

/// What the signal showed from the day's first second.
type Stages = Vec<Stage>;

/// A cycle of `plan` (the paper's phasing): green A, yellow A, all-red, green B, yellow B,
/// all-red.
fn plan_stages(scn: &Scenario, plan: &RingPlan) -> Stages {
    let greens = scn.intersection.reported_greens(&plan.green);
    (greens.into_iter().zip(scn.phases).enumerate())
        .flat_map(|(p, (green, timing))| {
            [
                Stage { seconds: green, phase: Some(p), yellow: false },
                Stage { seconds: timing.yellow, phase: Some(p), yellow: true },
                Stage::all_red(timing.all_red),
            ]
        })
        .collect()
}

/// An in-plant controller's day as it ran, second by second (`realised_intervals`), then the
/// equal split at the scenario's cycle until `end`, so the last queues clear.
fn realised_stages(scn: &Scenario, intervals: &[(u32, u32)], end: u64) -> Stages {
    let mut out: Stages = Vec::new();
    for &(interval, pos) in intervals {
        let p = (interval / 2) as usize;
        let yellow = interval % 2 == 1 && pos < scn.phases[p].yellow;
        let shown = match interval % 2 {
            0 => Stage { seconds: 1, phase: Some(p), yellow: false },
            _ => Stage { seconds: 1, phase: yellow.then_some(p), yellow },
        };
        match out.last_mut() {
            Some(last) if Stage { seconds: 1, ..*last } == shown => last.seconds += 1,
            _ => out.push(shown),
        }
    }
    let (tail, mut t) = (scn.fixed_plan(), intervals.len() as u64);
    while t < end {
        out.extend(plan_stages(scn, &tail));
        t += tail.cycle as u64;
    }
    out
}

/// The day's signal for the export: the plans a method ordered, cycle by cycle, or what an
/// in-plant controller showed, second by second.
pub enum Signal<'a> {
    Plans(&'a MethodRun),
    Realised(&'a [(u32, u32)]),
}

impl Signal<'_> {
    fn stages(&self, scn: &Scenario, end: u64) -> Stages {
        match self {
            Signal::Plans(run) => {
                cycles(scn, run, end).iter().flat_map(|plan| plan_stages(scn, plan)).collect()
            }
            Signal::Realised(intervals) => realised_stages(scn, intervals, end),
        }
    }
}

/// One static program of the day's signal until `end`, after `travel_s` of all red (a stage
/// of 0 s is left out).
pub(super) fn program(layout: &Layout, signal: &Signal, scn: &Scenario, end: u64, travel_s: u32) -> String {
    let mut s =
        String::from("<tlLogics>\n    <tlLogic id=\"C\" type=\"static\" programID=\"sifrc\" offset=\"0\">\n");
    for stage in std::iter::once(&Stage::all_red(travel_s)).chain(&signal.stages(scn, end)) {
        for (duration, state) in stage.steps(layout.crossings) {
            if duration > 0 {
                let _ = writeln!(s, "        <phase duration=\"{duration}\" state=\"{state}\"/>");
            }
        }
    }
    s + "    </tlLogic>\n" + &connection_lines(layout) + "</tlLogics>\n"
}
