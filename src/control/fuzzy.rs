//! The fuzzy controller's inference (paper section 4): five triangular density sets per
//! approach, a 625-rule base mapping the four levels to the green of phase A, product t-norm
//! and weighted-average (zero-order Takagi-Sugeno) defuzzification.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::model::scenario::{Scenario, DEFAULT_NAME};
use crate::output::digest::digest;
use crate::output::format::rows_csv;

/// The shipped rule base of the built-in scenario (docs/rulebase.md says how it is made).
pub const DEFAULT_RULES_NAME: &str = "configs/rulebase-abshar.csv (built in)";
pub const DEFAULT_RULES_CSV: &str = include_str!("../../configs/rulebase-abshar.csv");

pub const LEVELS: usize = 5;
/// Centres of the five sets. The paper prints the first as "0.03"; its own interval list
/// ([0.0-0.6] ...) shows 0.3 is meant.
pub const CENTRES: [f64; LEVELS] = [0.3, 0.9, 1.5, 2.1, 2.7];
pub const STATES: usize = LEVELS * LEVELS * LEVELS * LEVELS;

/// Memberships of density `d` in the five sets. Neighbouring triangles cross at half height,
/// so the memberships sum to 1; densities beyond the outer centres belong fully to the outer set.
pub fn memberships(d: f64) -> [f64; LEVELS] {
    let mut mu = [0.0; LEVELS];
    let width = CENTRES[1] - CENTRES[0];
    if d <= CENTRES[0] {
        mu[0] = 1.0;
    } else if d >= CENTRES[LEVELS - 1] {
        mu[LEVELS - 1] = 1.0;
    } else {
        let k = (((d - CENTRES[0]) / width) as usize).min(LEVELS - 2);
        let frac = (d - CENTRES[k]) / width;
        mu[k] = 1.0 - frac;
        mu[k + 1] = frac;
    }
    mu
}

/// Index of a state given its four levels (0-based; road 1 most significant).
pub fn state_index(levels: [usize; APPROACHES]) -> usize {
    levels.iter().fold(0, |acc, &l| acc * LEVELS + l)
}

/// The four levels (0-based) of state `index`.
pub fn state_levels(index: usize) -> [usize; APPROACHES] {
    let mut levels = [0; APPROACHES];
    let mut rest = index;
    for l in levels.iter_mut().rev() {
        *l = rest % LEVELS;
        rest /= LEVELS;
    }
    levels
}

/// One row of a rule-base file. Levels are 1..5 in the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleRow {
    pub road1: u8,
    pub road2: u8,
    pub road3: u8,
    pub road4: u8,
    /// Phase-A green: the mean of the per-replication optima.
    pub green_a: f64,
    /// Spread of the per-replication optima (absent in hand-written files).
    #[serde(default)]
    pub green_std: Option<f64>,
    /// Share of replications whose optimum lies within 2 s of the mode.
    #[serde(default)]
    pub within_2s: Option<f64>,
    #[serde(default)]
    pub reps: Option<u32>,
}

impl RuleRow {
    pub fn levels(&self) -> [u8; APPROACHES] {
        [self.road1, self.road2, self.road3, self.road4]
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct RuleBase {
    /// Where it came from, for messages.
    pub origin: String,
    /// `output::digest` of its text (0 for one built in memory).
    pub digest: u64,
    /// Rows in state order.
    pub rows: Vec<RuleRow>,
}

impl RuleBase {
    /// The rule base for `scn`: the given file, or the shipped one for the built-in scenario.
    pub fn for_scenario(scn: &Scenario, path: Option<&Path>) -> Result<RuleBase> {
        let feasible = scn.feasible_greens(scn.cycle);
        match path {
            Some(p) => RuleBase::load(p, feasible),
            None if scn.origin == DEFAULT_NAME => RuleBase::parse(DEFAULT_RULES_CSV, DEFAULT_RULES_NAME, feasible),
            None => Err(Error::Usage(format!(
                "fuzzy methods need a rule base for {}: build one with `sifrc rulebase --config {} --out RULES.csv` and pass --rules RULES.csv",
                scn.origin, scn.origin
            ))),
        }
    }

    pub fn load(path: &Path, feasible: std::ops::RangeInclusive<u32>) -> Result<RuleBase> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        RuleBase::parse(&text, &path.display().to_string(), feasible)
    }

    /// Parse a rule-base CSV (`#` lines are comments). Every one of the 625 states must appear
    /// exactly once, with a green inside the feasible range.
    pub fn parse(text: &str, origin: &str, feasible: std::ops::RangeInclusive<u32>) -> Result<RuleBase> {
        let at = |line: u64, msg: String| Error::Parse { file: origin.to_string(), line: line as usize, msg };
        let mut reader =
            csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
        let mut rows: Vec<Option<RuleRow>> = vec![None; STATES];
        let headers = reader.headers().map_err(|e| at(1, e.to_string()))?.clone();
        let mut record = csv::StringRecord::new();
        let mut last_line = 1;
        loop {
            match reader.read_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => return Err(at(e.position().map_or(last_line, |p| p.line()), e.to_string())),
            }
            let line = record.position().map_or(last_line, |p| p.line());
            last_line = line;
            let row: RuleRow = record.deserialize(Some(&headers)).map_err(|e| {
                let msg = match e.kind() {
                    csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                        Some(f) => format!(
                            "column {} ({}): {}",
                            f + 1,
                            headers.get(f as usize).unwrap_or("?"),
                            err.kind()
                        ),
                        None => err.kind().to_string(),
                    },
                    _ => e.to_string(),
                };
                at(line, msg)
            })?;
            if let Some(bad) = row.levels().iter().find(|&&l| !(1..=LEVELS as u8).contains(&l)) {
                return Err(at(line, format!("level {bad} is not within 1..{LEVELS}")));
            }
            let (lo, hi) = (*feasible.start() as f64, *feasible.end() as f64);
            if !(row.green_a.is_finite() && (lo..=hi).contains(&row.green_a)) {
                return Err(at(
                    line,
                    format!("green_a {} is outside the feasible range {lo}..={hi} s", row.green_a),
                ));
            }
            let index = state_index(row.levels().map(|l| l as usize - 1));
            if rows[index].is_some() {
                return Err(at(line, format!("state {:?} appears twice", row.levels())));
            }
            rows[index] = Some(row);
        }
        let missing = rows.iter().filter(|r| r.is_none()).count();
        if let Some(first) = rows.iter().position(|r| r.is_none()) {
            let levels = state_levels(first).map(|l| l + 1);
            return Err(at(
                last_line,
                format!("{missing} of the {STATES} states are missing, the first {levels:?}"),
            ));
        }
        Ok(RuleBase {
            origin: origin.to_string(),
            digest: digest(text.as_bytes()),
            rows: rows.into_iter().flatten().collect(),
        })
    }

    /// Weighted-average inference over the (at most 16) rules that fire.
    pub fn infer(&self, densities: [f64; APPROACHES]) -> f64 {
        let mu = densities.map(memberships);
        let (mut num, mut den) = (0.0, 0.0);
        for (index, row) in self.rows.iter().enumerate() {
            let w: f64 = state_levels(index).iter().zip(&mu).map(|(&l, m)| m[l]).product();
            if w > 0.0 {
                num += w * row.green_a;
                den += w;
            }
        }
        num / den
    }

    /// The rule base as CSV, with `header` as leading `#` comment lines.
    pub fn to_csv(&self, header: &[String]) -> Result<Vec<u8>> {
        let mut out: Vec<u8> = header.iter().flat_map(|h| format!("# {h}\n").into_bytes()).collect();
        out.extend(rows_csv(&self.rows)?);
        Ok(out)
    }
}
