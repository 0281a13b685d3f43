//! The signal's timing in a scenario: each phase's intervals and the crosswalks checked, and
//! the minimum greens they make fitted to the cycle.

use crate::engine::layout::APPROACHES;
use crate::error::Result;
use crate::model::scenario::limits::*;
use crate::model::scenario::schema::*;
use crate::model::scenario::validate::Check;
use crate::model::scenario::{Crosswalk, PhaseTiming};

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
