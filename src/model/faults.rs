//! Faulty detectors. Real SCATS-like counters drop periods, stick at one value, report zero or
//! over-count. A `Faults` setting injects these into what the controllers are told, never into
//! the plant's true arrivals: each counter of each approach (the upstream FIR counter and the
//! stop-line FOR counter) draws, every period, from its own seeded stream, so every method on
//! a day meets the same faults (common random numbers).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::model::streams;

/// Rates per counter and period, and the sizes of the faults. All rates 0: honest detectors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Faults {
    /// The period's count is missing.
    #[serde(default)]
    pub drop: f64,
    /// The counter sticks at its last reported value for `stuck_periods` periods.
    #[serde(default)]
    pub stuck: f64,
    #[serde(default = "default_stuck_periods")]
    pub stuck_periods: u32,
    /// The counter reports zero.
    #[serde(default)]
    pub zero: f64,
    /// The counter reports `over_factor` times the true count.
    #[serde(default)]
    pub over: f64,
    #[serde(default = "default_over_factor")]
    pub over_factor: f64,
}

fn default_stuck_periods() -> u32 {
    6
}
fn default_over_factor() -> f64 {
    1.5
}

/// The two counters of an approach.
pub const FIR: usize = 0;
pub const FOR: usize = 1;

impl Faults {
    pub const NONE: Faults =
        Faults { drop: 0.0, stuck: 0.0, stuck_periods: 6, zero: 0.0, over: 0.0, over_factor: 1.5 };

    pub fn is_none(&self) -> bool {
        self.drop + self.stuck + self.zero + self.over == 0.0
    }

    /// Why these faults make no sense, if they do not.
    pub fn check(&self) -> std::result::Result<(), String> {
        let rates = [("drop", self.drop), ("stuck", self.stuck), ("zero", self.zero), ("over", self.over)];
        if let Some((name, r)) = rates.iter().find(|(_, r)| !(r.is_finite() && (0.0..=1.0).contains(r))) {
            return Err(format!("{name} = {r} is not a rate within 0..1"));
        }
        if rates.iter().map(|r| r.1).sum::<f64>() > 1.0 {
            return Err("the rates add up to more than 1".into());
        }
        if !(1..=1000).contains(&self.stuck_periods) {
            return Err(format!("stuck_periods = {} is outside 1..=1000", self.stuck_periods));
        }
        if !(self.over_factor.is_finite() && (1.0..=100.0).contains(&self.over_factor)) {
            return Err(format!("over_factor = {} is outside 1..=100", self.over_factor));
        }
        Ok(())
    }

    /// `--faults`: `none`, or `key=value` pairs of the `[faults]` table, comma-separated
    /// (e.g. `drop=0.05` or `over=0.2,over_factor=2`).
    pub fn parse(text: &str) -> Result<Faults> {
        let text = text.trim();
        let bad = |msg: &str| Error::Usage(format!("--faults '{text}': {msg}"));
        if text == "none" {
            return Ok(Faults::NONE);
        }
        if text.is_empty() {
            return Err(bad("an empty setting (write `none` for honest detectors)"));
        }
        let table: String = text.split(',').map(|kv| format!("{}\n", kv.trim())).collect();
        let faults: Faults = toml::from_str(&table).map_err(|e| bad(e.message().trim()))?;
        faults.check().map_err(|e| bad(&e))?;
        Ok(faults)
    }

    /// A short label for tables: `none`, or the non-default settings.
    pub fn label(&self) -> String {
        if self.is_none() {
            return "none".into();
        }
        let mut parts = Vec::new();
        for (name, r) in
            [("drop", self.drop), ("stuck", self.stuck), ("zero", self.zero), ("over", self.over)]
        {
            if r > 0.0 {
                parts.push(format!("{name}={r}"));
            }
        }
        if self.stuck > 0.0 && self.stuck_periods != default_stuck_periods() {
            parts.push(format!("stuck_periods={}", self.stuck_periods));
        }
        if self.over > 0.0 && self.over_factor != default_over_factor() {
            parts.push(format!("over_factor={}", self.over_factor));
        }
        parts.join(",")
    }
}

/// What the detectors of one period reported, per approach: `None` for a missing count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    pub fir: [Option<u32>; APPROACHES],
    pub exits: [Option<u32>; APPROACHES],
}

/// Per counter: how many more periods it stays stuck, and at what value.
#[derive(Clone, Copy, Debug, Default)]
struct Stuck {
    left: u32,
    value: Option<u32>,
}

/// The FIR and FOR counters of one day's run, between periods.
#[derive(Clone, Debug)]
pub struct Counters {
    faults: Faults,
    seed: u64,
    stuck: [[Stuck; 2]; APPROACHES],
    last: [[Option<u32>; 2]; APPROACHES],
}

impl Counters {
    pub fn new(faults: Faults, seed: u64) -> Counters {
        Counters { faults, seed, stuck: Default::default(), last: Default::default() }
    }

    /// What the counters report for `period`, whose true counts are `fir` and `exits`.
    pub fn read(&mut self, period: usize, fir: [u32; APPROACHES], exits: [u32; APPROACHES]) -> Counts {
        let mut out = Counts::default();
        for i in 0..APPROACHES {
            for (counter, truth) in [(FIR, fir[i]), (FOR, exits[i])] {
                let value = self.count(period, i, counter, truth);
                self.last[i][counter] = value;
                match counter {
                    FIR => out.fir[i] = value,
                    _ => out.exits[i] = value,
                }
            }
        }
        out
    }

    fn count(&mut self, period: usize, i: usize, counter: usize, truth: u32) -> Option<u32> {
        let f = self.faults;
        if f.is_none() {
            return Some(truth);
        }
        let u: f64 = streams::detector(self.seed, period, i, counter).random();
        let stuck = &mut self.stuck[i][counter];
        if stuck.left > 0 {
            stuck.left -= 1;
            return stuck.value;
        }
        if u < f.drop {
            None
        } else if u < f.drop + f.zero {
            Some(0)
        } else if u < f.drop + f.zero + f.over {
            Some((truth as f64 * f.over_factor).round() as u32)
        } else if u < f.drop + f.zero + f.over + f.stuck {
            *stuck = Stuck { left: f.stuck_periods - 1, value: self.last[i][counter].or(Some(truth)) };
            stuck.value
        } else {
            Some(truth)
        }
    }
}
