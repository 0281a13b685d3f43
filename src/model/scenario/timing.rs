//! The signal's timing in a scenario: each phase's intervals and the crosswalks checked, the
//! minimum greens they make fitted to the cycle, and the actuated maxima the scenario's rule
//! gives.

use crate::engine::layout::{APPROACHES, PHASES};
use crate::error::Result;
use crate::model::intersection::phasing::Phase;
use crate::model::phases::min_greens;
use crate::model::scenario::limits::*;
use crate::model::scenario::schema::*;
use crate::model::scenario::validate::Check;
use crate::model::scenario::{Crosswalk, PhaseTiming, Scenario};

/// The factor on the whole-day Webster greens that gives the `whole-day` maximum greens.
const MAX_GREEN_FACTOR: f64 = 1.5;

impl Check<'_> {
    /// Each phase's times, checked one by one; whether they fit the cycle is `fits_cycle`'s.
    pub(super) fn phases(&self, s: &RawSignal) -> Result<[PhaseTiming; 2]> {
        self.within("signal.cycle_s", s.cycle_s, CYCLE_S, "s")?;
        self.within("signal.min_green_s", s.min_green_s, GREEN_S, "s")?;
        let (yellow, all_red) = (s.yellow_s.of(), s.all_red_s.of());
        let (start_lost, extension) = (s.start_up_lost_s.of(), s.extension_s.of());
        for p in 0..2 {
            self.within(&s.yellow_s.field("yellow_s", p), yellow[p], YELLOW_S, "s")?;
            self.within(&s.all_red_s.field("all_red_s", p), all_red[p], ALL_RED_S, "s")?;
            self.within(&s.start_up_lost_s.field("start_up_lost_s", p), start_lost[p], START_UP_LOST_S, "s")?;
            if extension[p] > yellow[p] {
                return Err(self.bad(
                    &s.extension_s.field("extension_s", p),
                    format!(
                        "{} s is longer than the phase's {} s yellow, into which it extends the green",
                        extension[p], yellow[p]
                    ),
                ));
            }
        }
        Ok(std::array::from_fn(|p| PhaseTiming {
            yellow: yellow[p],
            all_red: all_red[p],
            start_lost: start_lost[p],
            extension: extension[p],
            min_green: s.min_green_s,
        }))
    }

    /// The crosswalks, each on one of the four approaches.
    pub(super) fn crosswalks(&self, raw: &[RawCrosswalk]) -> Result<Vec<Crosswalk>> {
        let mut out = Vec::with_capacity(raw.len());
        for (k, c) in raw.iter().enumerate() {
            let field = |name: &str| format!("crosswalk[{}].{name}", k + 1);
            if !(1..=APPROACHES as u32).contains(&c.approach) {
                return Err(self.bad(
                    &field("approach"),
                    format!(
                        "{} names no approach: the [[approach]] tables are 1 (N) to {APPROACHES} (W)",
                        c.approach
                    ),
                ));
            }
            if !CROSSWALK_M.contains(&c.length_m) {
                return Err(self.bad(&field("length_m"), format!("{} m is not within 1..=100 m", c.length_m)));
            }
            self.within(&field("walk_s"), c.walk_s, WALK_S, "s")?;
            if !PEDESTRIANS_PER_H.contains(&c.pedestrians_per_h) {
                return Err(self.bad(
                    &field("pedestrians_per_h"),
                    format!("{} is not a flow within 0..=10000 pedestrians an hour", c.pedestrians_per_h),
                ));
            }
            let approach = c.approach as usize - 1;
            out.push(Crosswalk {
                approach,
                length_m: c.length_m,
                walk: c.walk_s,
                pedestrians_per_h: c.pedestrians_per_h,
            });
        }
        Ok(out)
    }

    /// Both minimum greens (the pedestrians' where longer) and both change intervals fit the
    /// cycle. In u64: no sum of u32 fields may wrap.
    pub(super) fn fits_cycle(
        &self,
        cycle: u32,
        phases: &[PhaseTiming; 2],
        crosswalks: &[Crosswalk],
    ) -> Result<()> {
        let need: u64 = phases.iter().map(|p| p.min_green as u64 + p.clearance() as u64).sum();
        if need <= cycle as u64 {
            return Ok(());
        }
        let [a, b] = phases.map(|p| p.min_green);
        let walks = crosswalks.iter().any(|c| c.min_green() == a.max(b));
        let field = if walks { "crosswalk" } else { "signal.min_green_s" };
        let what = if walks { "the pedestrians' walk and clearance" } else { "the minimum greens" };
        Err(self.bad(
            field,
            format!(
                "{what} ({a} s and {b} s) plus the change intervals ({} s and {} s) do not fit the {cycle} s cycle",
                phases[0].clearance(),
                phases[1].clearance()
            ),
        ))
    }
}

impl Scenario {
    /// The actuated maximum greens, per phase (`phase - 1`; 0 where none): as given for its
    /// barrier side (`max_green_a_s`, `max_green_b_s`), else by the scenario's rule: 1.5 times
    /// the phase's green in its own whole-day Webster plan at its cycle, or the phase's green
    /// in the design hour's plan (`design_hour_plan`). Either way at least the phase's actuated
    /// minimum green (its pedestrians' where longer).
    pub(super) fn max_greens(&self, a: &RawActuated) -> [u32; PHASES] {
        let (plan, factor) = match a.max_green {
            MaxGreenRule::WholeDay => (self.webster_plan(0..self.periods, false), MAX_GREEN_FACTOR),
            MaxGreenRule::DesignHour => (self.design_hour_plan(), 1.0),
        };
        let mins = self.walk_min_greens(a.min_green_s);
        let default_max = |green: u32| (factor * green as f64).round() as u32;
        let given = [a.max_green_a_s, a.max_green_b_s];
        let phasing = &self.intersection.phasing;
        std::array::from_fn(|q| match phasing.place(q as Phase + 1) {
            Some(place) => given[place.side].unwrap_or_else(|| default_max(plan.green[q])).max(mins[q]),
            None => 0,
        })
    }

    /// Per phase (`phase - 1`), its shortest green when its side's green times the walk:
    /// `min`, or for a phase the pedestrians walk with (the through phases) the longest
    /// pedestrian minimum of its side's crosswalks where longer.
    pub fn walk_min_greens(&self, min: u32) -> [u32; PHASES] {
        let sides = min_greens(min, &self.crosswalks);
        let walks = self.intersection.plant_signal().walk_phases;
        std::array::from_fn(|q| match self.intersection.phasing.place(q as Phase + 1) {
            Some(place) if (walks >> q) & 1 == 1 => sides[place.side],
            _ => min,
        })
    }
}
