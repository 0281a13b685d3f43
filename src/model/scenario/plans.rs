//! The plans a scenario runs: the cycles it can run, its fixed-time and Webster plans, every
//! feasible split of a cycle (the searches' candidates), and a plan written on the command line.

use std::ops::{Range, RangeInclusive};

use crate::error::{Error, Result};
use crate::model::intersection::phasing::SIDES;
use crate::model::intersection::ring_plan::{count_splits, side_need, splits, step_within, RingPlan};
use crate::model::intersection::webster::{critical_rings, optimal_cycle, phase_ratios, webster};
use crate::model::scenario::limits::{DESIGN_HOUR_CYCLE_S, MAX_CYCLE_S, WEBSTER_CYCLE_RANGE};
use crate::model::scenario::Scenario;
use crate::model::signal::two_phase;

impl Scenario {
    /// The shortest cycle that holds every phase's minimum green (pedestrians' included) and
    /// change interval on both sides of the barrier.
    pub fn shortest_cycle(&self) -> u32 {
        (0..SIDES).map(|s| side_need(&self.intersection.phasing, &self.phase_times, s)).sum()
    }

    /// Whether a plan of cycle `cycle` can run: at least `shortest_cycle`, at most `MAX_CYCLE_S`.
    pub fn runs_cycle(&self, cycle: u32) -> bool {
        (self.shortest_cycle()..=MAX_CYCLE_S).contains(&cycle)
    }

    /// Phase-A greens of the paper's two-phase plans that leave both phases their minimum
    /// green in a cycle of `cycle` s (which must be at least `shortest_cycle`).
    pub fn feasible_greens(&self, cycle: u32) -> RangeInclusive<u32> {
        self.phases[0].min_green..=cycle - self.intergreens() - self.phases[1].min_green
    }

    /// The paper's two-phase plan of `cycle` whose phase A shows `green_a`.
    pub fn two_phase_plan(&self, cycle: u32, green_a: u32) -> RingPlan {
        two_phase(cycle, green_a, self.intergreens())
    }

    /// The fixed-time plan of a cycle the scenario runs (`RingPlan::fixed`).
    pub fn fixed_at(&self, cycle: u32) -> RingPlan {
        RingPlan::fixed(&self.intersection.phasing, &self.phase_times, cycle)
            .expect("a cycle the scenario runs holds its minimum greens")
    }

    /// The fixed-time plan at the scenario's cycle.
    pub fn fixed_plan(&self) -> RingPlan {
        self.fixed_at(self.cycle)
    }

    /// The equal split of `cycle`, minimum greens aside (`RingPlan::equal`): the searches'
    /// ties go to the candidate nearest it.
    pub fn equal_split(&self, cycle: u32) -> Option<RingPlan> {
        RingPlan::equal(&self.intersection.phasing, &self.phase_times, cycle)
    }

    /// Whether `plan` is one this scenario can run: a cycle it runs, split by the ring-barrier
    /// rules.
    pub fn is_feasible(&self, plan: &RingPlan) -> bool {
        self.runs_cycle(plan.cycle) && plan.is_feasible(&self.intersection.phasing, &self.phase_times)
    }

    /// Every feasible plan of `cycle` on a grid of `step` seconds (`ring_plan::splits`): on
    /// the paper's phasing at 1 s, the feasible phase-A greens in order.
    pub fn splits(&self, cycle: u32, step: u32) -> Vec<RingPlan> {
        splits(&self.intersection.phasing, &self.phase_times, cycle, step)
    }

    /// The grid step of the splits a search weighs over `cycles`: `given` (`--split-step`),
    /// else the smallest whose splits, all told, number at most `budget` (`--candidates`).
    pub fn split_step(&self, given: Option<u32>, budget: u64, cycles: &[u32]) -> u32 {
        given.unwrap_or_else(|| step_within(&self.intersection.phasing, &self.phase_times, cycles, budget))
    }

    /// How many plans `splits` gives.
    pub fn count_splits(&self, cycle: u32, step: u32) -> u64 {
        count_splits(&self.intersection.phasing, &self.phase_times, cycle, step)
    }

    /// Each phase's flow ratio over `periods` (`webster::phase_ratios`).
    pub fn flow_ratios(&self, periods: impl Iterator<Item = usize> + Clone) -> [f64; 8] {
        phase_ratios(&self.intersection, &self.demand(periods), self.lane_headways_s())
    }

    /// The critical path's flow ratio Y over `periods`.
    fn critical_ratio(&self, periods: Range<usize>) -> f64 {
        let y = self.flow_ratios(periods);
        critical_rings(&self.intersection, &self.phase_times, &y).iter().map(|r| r.1).sum()
    }

    /// Webster plan from the scenario's historical flows over `periods`, at the scenario's
    /// cycle or at Webster's C0 (whole seconds up, within `WEBSTER_CYCLE_RANGE` and at least
    /// the shortest cycle; the range's longest when the flows oversaturate the intersection).
    pub fn webster_plan(&self, periods: Range<usize>, use_c0: bool) -> RingPlan {
        let y = self.flow_ratios(periods);
        let cycle = if use_c0 {
            let c0 = optimal_cycle(&self.intersection, &self.phase_times, &y);
            let (lo, hi) = (*WEBSTER_CYCLE_RANGE.start(), *WEBSTER_CYCLE_RANGE.end());
            c0.map_or(hi, |c| (c.ceil() as u32).clamp(lo, hi)).max(self.shortest_cycle())
        } else {
            self.cycle
        };
        self.webster_at(&y, cycle)
    }

    /// Webster's split of a cycle the scenario runs, for the flow ratios `y`.
    fn webster_at(&self, y: &[f64; 8], cycle: u32) -> RingPlan {
        webster(&self.intersection, &self.phase_times, y, cycle)
            .expect("a cycle the scenario runs holds its minimum greens")
    }

    /// The design hour: the hour of consecutive periods (at least one) whose critical flow
    /// ratios sum highest, the first of equals.
    pub fn design_hour(&self) -> Range<usize> {
        let n = ((3600 / self.period_s) as usize).clamp(1, self.periods);
        let y: Vec<f64> = (0..=self.periods - n).map(|k| self.critical_ratio(k..k + n)).collect();
        let first = (0..y.len()).fold(0, |best, k| if y[k] > y[best] { k } else { best });
        first..first + n
    }

    /// The design hour's flows split by Webster at `DESIGN_HOUR_CYCLE_S` (or the shortest
    /// cycle that runs): the plan the actuated maxima come from under
    /// `max_green = "design-hour"`.
    pub fn design_hour_plan(&self) -> RingPlan {
        let cycle = DESIGN_HOUR_CYCLE_S.max(self.shortest_cycle());
        self.webster_at(&self.flow_ratios(self.design_hour()), cycle)
    }

    /// `--plan`: `fixed` (the fixed-time plan), `webster` (Webster's split of the design
    /// hour's flows) or, on the paper's phasing, a phase-A green in whole seconds, all at the
    /// scenario's cycle; or every phase's green, `PHASE:SECONDS,...`, the cycle what they and
    /// the change intervals add up to.
    pub fn parse_plan(&self, plan: &str) -> Result<RingPlan> {
        match plan {
            "fixed" => return Ok(self.fixed_plan()),
            "webster" => return Ok(self.webster_plan(self.design_hour(), false)),
            _ if plan.contains(':') => return self.parse_greens(plan),
            _ => {}
        }
        let green: u32 = plan.parse().map_err(|_| {
            Error::Usage(format!(
                "--plan: '{}' is neither `fixed`, `webster`, PHASE:SECONDS,... nor a whole number of seconds",
                plan.escape_debug()
            ))
        })?;
        if !self.intersection.phasing.is_paper() {
            return Err(Error::Usage(format!(
                "--plan {green}: one green is phase A's, of the paper's two-phase plans; {} runs other \
                 phases: give each its green, PHASE:SECONDS,...",
                self.origin
            )));
        }
        self.check_green(green)
    }

    /// Every phase's green, `PHASE:SECONDS,...`, checked against the ring-barrier rules.
    fn parse_greens(&self, text: &str) -> Result<RingPlan> {
        let plan = RingPlan::parse(text, &self.intersection.phasing, &self.phase_times)
            .map_err(|msg| Error::Usage(format!("--plan {}: {msg}", text.escape_debug())))?;
        if !self.runs_cycle(plan.cycle) {
            return Err(Error::Usage(format!(
                "--plan {}: its {} s cycle is longer than {MAX_CYCLE_S} s",
                text.escape_debug(),
                plan.cycle
            )));
        }
        Ok(plan)
    }

    /// Checks a user-given phase-A green against the feasible range.
    pub fn check_green(&self, green_a: u32) -> Result<RingPlan> {
        let range = self.feasible_greens(self.cycle);
        if !range.contains(&green_a) {
            return Err(Error::Usage(format!(
                "green of phase A {green_a} s is outside the feasible range {}..={} s of {}",
                range.start(),
                range.end(),
                self.origin
            )));
        }
        Ok(self.two_phase_plan(self.cycle, green_a))
    }
}
