//! The actuated controller's timing per NEMA phase (`[controllers.actuated]`): minimum and
//! maximum greens, given per phase or per barrier side or by the scenario's rule, the walk's
//! minimum, recall; each phase named checked against the phasing.

use std::collections::BTreeMap;
use std::ops::RangeInclusive;

use crate::engine::layout::{phase_bit, PHASES};
use crate::error::Result;
use crate::model::intersection::phasing::{nema_phase, Phase, Phasing};
use crate::model::phases::min_greens;
use crate::model::scenario::limits::GREEN_S;
use crate::model::scenario::schema::{MaxGreenRule, RawActuated};
use crate::model::scenario::validate::Check;
use crate::model::scenario::{Actuated, Scenario};

/// The factor on the whole-day Webster greens that gives the `whole-day` maximum greens.
const MAX_GREEN_FACTOR: f64 = 1.5;

impl Check<'_> {
    /// The actuated timing of `scn`'s phasing: each phase's minimum (`phase_min_green_s`, else
    /// `min_green_s`) and maximum (`Scenario::max_greens`), and the phases on recall.
    pub(super) fn actuated(&self, a: &RawActuated, scn: &Scenario) -> Result<Actuated> {
        let phasing = &scn.intersection.phasing;
        let field = "controllers.actuated.phase_min_green_s";
        let min_green = self.per_phase(field, &a.phase_min_green_s, phasing, |_| GREEN_S)?;
        let field = "controllers.actuated.phase_max_green_s";
        let longest = |q: usize| min_green[q].unwrap_or(a.min_green_s)..=*GREEN_S.end();
        let given_max = self.per_phase(field, &a.phase_max_green_s, phasing, longest)?;
        let mut recall = 0;
        for p in &a.recall {
            recall |=
                phase_bit(self.phase_in("controllers.actuated.recall", &p.to_string(), phasing)? as u32 + 1);
        }
        let min_green = min_green.map(|m| m.unwrap_or(a.min_green_s));
        let max_green = scn.max_greens(a, &min_green, &given_max);
        Ok(Actuated { min_green, passage: a.passage_s, max_green, recall })
    }

    /// A table keyed by phase (`{ 1 = 5, 5 = 5 }`): each key a phase of the phasing, each
    /// value within `range` of its phase (`phase - 1`).
    fn per_phase(
        &self,
        field: &str,
        table: &BTreeMap<String, u32>,
        phasing: &Phasing,
        range: impl Fn(usize) -> RangeInclusive<u32>,
    ) -> Result<[Option<u32>; PHASES]> {
        let mut out = [None; PHASES];
        for (key, &value) in table {
            let q = self.phase_in(field, key, phasing)?;
            self.within(&format!("{field}.{key}"), value, range(q), "s")?;
            out[q] = Some(value);
        }
        Ok(out)
    }

    /// Phase `key` of the phasing, as its index (`phase - 1`).
    pub(super) fn phase_in(&self, field: &str, key: &str, phasing: &Phasing) -> Result<usize> {
        match key.parse().ok().and_then(nema_phase).filter(|&q| phasing.place(q).is_some()) {
            Some(q) => Ok(q as usize - 1),
            None => {
                let known: Vec<String> = phasing.places().map(|(q, _)| q.to_string()).collect();
                Err(self.bad(field, format!("{key} is not a phase of the phasing ({})", known.join(", "))))
            }
        }
    }
}

impl Scenario {
    /// The actuated maximum greens, per phase (`phase - 1`; 0 where none): as given for the
    /// phase (`phase_max_green_s`) or for its barrier side (`max_green_a_s`, `max_green_b_s`),
    /// else by the scenario's rule: 1.5 times the phase's green in its own whole-day Webster
    /// plan at its cycle, or the phase's green in the design hour's plan (`design_hour_plan`).
    /// Either way at least the phase's actuated minimum green (its pedestrians' where longer).
    fn max_greens(
        &self,
        a: &RawActuated,
        min_green: &[u32; PHASES],
        given: &[Option<u32>; PHASES],
    ) -> [u32; PHASES] {
        let (plan, factor) = match a.max_green {
            MaxGreenRule::WholeDay => (self.webster_plan(0..self.periods, false), MAX_GREEN_FACTOR),
            MaxGreenRule::DesignHour => (self.design_hour_plan(), 1.0),
        };
        let mins = self.walk_min_greens(min_green);
        let default_max = |green: u32| (factor * green as f64).round() as u32;
        let sides = [a.max_green_a_s, a.max_green_b_s];
        let phasing = &self.intersection.phasing;
        std::array::from_fn(|q| match phasing.place(q as Phase + 1) {
            Some(place) => {
                let max = given[q].or(sides[place.side]).unwrap_or_else(|| default_max(plan.green[q]));
                max.max(mins[q])
            }
            None => 0,
        })
    }

    /// Per phase (`phase - 1`), its shortest green when its side's green times the walk: its
    /// own `min`, or for a phase the pedestrians walk with (the through phases) the longest
    /// pedestrian minimum of its side's crosswalks where longer.
    pub fn walk_min_greens(&self, min: &[u32; PHASES]) -> [u32; PHASES] {
        let walks = self.intersection.plant_signal().walk_phases;
        std::array::from_fn(|q| match self.intersection.phasing.place(q as Phase + 1) {
            Some(place) if (walks >> q) & 1 == 1 => min_greens(min[q], &self.crosswalks)[place.side],
            _ => min[q],
        })
    }

    /// The shortest actuated green of any phase.
    pub fn shortest_actuated_green(&self) -> u32 {
        let phases = self.intersection.phasing.places();
        phases.map(|(p, _)| self.actuated.min_green[p as usize - 1]).min().unwrap_or(0)
    }
}
