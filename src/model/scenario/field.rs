//! The timing as operated (`[field]`): every green a real controller showed, as `sifrc import
//! atspm` records it from the log's phase events, checked against the phasing; and the signal
//! it shows in each second, as a field job's table holds it (`pack_field_second`).

use serde::{Deserialize, Serialize};

use crate::engine::layout::{pack_field_second, phase_bit, CYCLE_SLOTS};
use crate::error::Result;
use crate::model::intersection::phasing::Phasing;
use crate::model::scenario::validate::Check;
use crate::model::scenario::Scenario;

/// `[field]`: where the timing came from, and its greens.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldTiming {
    /// The log and controller it was read from (for reports).
    #[serde(default)]
    pub source: String,
    pub greens: Vec<FieldGreen>,
    /// The signal of each of the scenario's seconds (`pack_field_second`), worked out once
    /// the greens are checked.
    #[serde(skip)]
    signal: Vec<u32>,
}

/// One green of one phase and the change interval after it, in whole seconds from the
/// scenario's start (the log's times rounded down): green from `green` to `yellow`, yellow
/// to `red`, red clearance to `end`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FieldGreen {
    pub phase: u32,
    pub green: u32,
    pub yellow: u32,
    pub red: u32,
    pub end: u32,
    /// Why the controller ended it, where the log says.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended_by: Option<Termination>,
}

/// Why a green ended (Indiana events 4, 5 and 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Termination {
    GapOut,
    MaxOut,
    ForceOff,
}

impl Termination {
    pub fn name(self) -> &'static str {
        match self {
            Termination::GapOut => "gap-out",
            Termination::MaxOut => "max-out",
            Termination::ForceOff => "force-off",
        }
    }
}

impl Check<'_> {
    /// The field timing, each green within the scenario's seconds and in order, each phase one
    /// of the phasing, no two phases green together that the phasing keeps apart, and no
    /// period holding more cycles than a job records.
    pub(super) fn field(&self, mut timing: FieldTiming, scn: &Scenario) -> Result<FieldTiming> {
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
        timing.signal = timing.seconds(scn);
        Ok(timing)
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

/// The seconds after which a cycle ends: the second before each green of barrier side 1
/// (the first side) that follows a green of side 2, in the order the greens begin.
fn cycle_ends<'a>(timing: &'a FieldTiming, phasing: &'a Phasing) -> impl Iterator<Item = u32> + 'a {
    let side = |g: &FieldGreen| phasing.place(g.phase as u8).map_or(0, |p| p.side);
    let mut begins: Vec<&FieldGreen> = timing.greens.iter().collect();
    begins.sort_by_key(|g| g.green);
    let mut before = None;
    begins.into_iter().filter_map(move |g| {
        let crossed = before == Some(1) && side(g) == 0;
        before = Some(side(g));
        (crossed && g.green > 0).then(|| g.green - 1)
    })
}

impl FieldTiming {
    /// The signal of the `len` seconds from second `from` of the scenario.
    pub fn signal(&self, from: u32, len: u32) -> &[u32] {
        &self.signal[from as usize..][..len as usize]
    }

    /// The signal of each of the scenario's seconds (`pack_field_second`): a phase discharges
    /// as on green after its side's start-up lost time and through its side's extension into
    /// the change interval, as under a plan.
    fn seconds(&self, scn: &Scenario) -> Vec<u32> {
        let phasing = &scn.intersection.phasing;
        let n = scn.day_seconds() as usize;
        let (mut green, mut flow, mut clearing) = (vec![0; n], vec![0; n], vec![0; n]);
        for g in &self.greens {
            let bit = phase_bit(g.phase);
            let timing = scn.phases[phasing.place(g.phase as u8).map_or(0, |p| p.side)];
            for t in g.green..g.yellow {
                green[t as usize] |= bit;
                if t - g.green >= timing.start_lost {
                    flow[t as usize] |= bit;
                }
            }
            for t in g.yellow..g.end {
                let on = if t - g.yellow < timing.extension { &mut flow } else { &mut clearing };
                on[t as usize] |= bit;
            }
        }
        let mut ends = vec![false; n];
        for t in cycle_ends(self, phasing) {
            ends[t as usize] = true;
        }
        (0..n).map(|t| pack_field_second(green[t], flow[t], clearing[t], ends[t])).collect()
    }
}
