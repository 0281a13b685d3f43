//! The timing as operated (`[field]`) checked against the scenario: each green within its
//! seconds and in order, each phase one of the phasing, no two phases green together that
//! the phasing keeps apart, and no period holding more cycles than a job records.

use crate::engine::layout::{phase_bit, CYCLE_SLOTS};
use crate::error::Result;
use crate::model::field::{cycle_ends, FieldTiming};
use crate::model::intersection::phasing::Phasing;
use crate::model::scenario::validate::Check;
use crate::model::scenario::Scenario;

impl Check<'_> {
    /// The field timing, each green within the scenario's seconds and in order, each phase one
    /// of the phasing, no two phases green together that the phasing keeps apart, and no
    /// period holding more cycles than a job records.
    pub(super) fn field(&self, timing: FieldTiming, scn: &Scenario) -> Result<FieldTiming> {
        let phasing = &scn.intersection.phasing;
        let horizon = scn.day_seconds() as u32; // validation keeps a day within u32 seconds
        let mut last_end = [None::<u32>; 9];
        for (k, g) in timing.greens.iter().enumerate() {
            let field = format!("field.greens[{k}]");
            self.phase_in(&format!("{field}.phase"), &g.phase.to_string(), phasing)?;
            if !(g.green <= g.yellow && g.yellow <= g.red && g.red <= g.end) {
                let msg = format!(
                    "green {} s, yellow {} s, red clearance {} s, end {} s: the times must not decrease",
                    g.green, g.yellow, g.red, g.end
                );
                return Err(self.bad(&field, msg));
            }
            if g.end > horizon {
                let msg = format!("ends at {} s, after the scenario's {horizon} s", g.end);
                return Err(self.bad(&field, msg));
            }
            if let Some(end) = last_end[g.phase as usize].filter(|&end| g.green < end) {
                let msg = format!(
                    "phase {}'s green at {} s begins before its previous change interval ends ({end} s)",
                    g.phase, g.green
                );
                return Err(self.bad(&field, msg));
            }
            last_end[g.phase as usize] = Some(g.end);
        }
        self.concurrent_greens(&timing, phasing, horizon)?;
        let most = cycle_ends(&timing, phasing)
            .fold(vec![0; scn.periods], |mut n, t| {
                n[(t / scn.period_s) as usize] += 1;
                n
            })
            .into_iter()
            .max()
            .unwrap_or(0);
        if most + 1 > CYCLE_SLOTS {
            let msg = format!("a period holds {most} cycles, more than the {CYCLE_SLOTS} the plant records");
            return Err(self.bad("field.greens", msg));
        }
        Ok(timing.with_signal(phasing, &scn.phases, scn.day_seconds() as usize))
    }

    /// No second shows two phases green that the phasing does not run together.
    fn concurrent_greens(&self, timing: &FieldTiming, phasing: &Phasing, horizon: u32) -> Result<()> {
        let mut shown = vec![0u32; horizon as usize];
        for (k, g) in timing.greens.iter().enumerate() {
            for t in g.green..g.yellow {
                let others = shown[t as usize];
                if let Some(q) = (1..=8u8).find(|&q| others & phase_bit(q as u32) != 0) {
                    if !phasing.concurrent(q, g.phase as u8) {
                        let msg = format!(
                            "phases {q} and {} are green together at {t} s, which the phasing does not allow \
                             (same ring, or across the barrier)",
                            g.phase
                        );
                        return Err(self.bad(&format!("field.greens[{k}]"), msg));
                    }
                }
                shown[t as usize] |= phase_bit(g.phase);
            }
        }
        Ok(())
    }
}
