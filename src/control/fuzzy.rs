//! The fuzzy controller's inference (paper section 4): five triangular density sets per
//! approach (the paper's; `Levels` allows 2 to 9), a 625-rule base mapping the four levels to
//! the green of phase A, product t-norm and weighted-average (zero-order Takagi-Sugeno)
//! defuzzification.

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

/// The fuzzy partition of each approach's density: `count` triangular sets whose centres run
/// evenly from 0.3 to 2.7. The paper's five (0.3 0.9 1.5 2.1 2.7; it prints the first as
/// "0.03", but its own interval list, [0.0-0.6] ..., shows 0.3 is meant) are the default; more
/// or fewer sets measure how much of the fuzzy controller's loss is the rule base's coarseness.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Levels(usize);

impl Levels {
    pub const PAPER: Levels = Levels(5);
    /// 9^4 = 6561 states, ten times the paper's build; a level fits a rule-base file's digit.
    pub const MOST: usize = 9;

    pub fn new(count: usize) -> std::result::Result<Levels, String> {
        match count {
            2..=Levels::MOST => Ok(Levels(count)),
            _ => Err(format!(
                "a rule base has 2 to {} density levels (the paper's 5), not {count}",
                Levels::MOST
            )),
        }
    }

    pub fn count(self) -> usize {
        self.0
    }

    /// Rules in a base: one per combination of the four approaches' levels.
    pub fn states(self) -> usize {
        self.0.pow(APPROACHES as u32)
    }

    /// Centre of set `k` (0-based), as one division of whole numbers so that the paper's
    /// centres come out as the decimals 0.3, 0.9, ... exactly.
    pub fn centre(self, k: usize) -> f64 {
        let steps = (self.0 - 1) as f64;
        (3.0 * steps + 24.0 * k as f64) / (10.0 * steps)
    }

    /// Memberships of density `d` in the sets. Neighbouring triangles cross at half height, so
    /// the memberships sum to 1; densities beyond the outer centres belong fully to the outer set.
    pub fn memberships(self, d: f64) -> Vec<f64> {
        let n = self.0;
        let mut mu = vec![0.0; n];
        let (first, last) = (self.centre(0), self.centre(n - 1));
        let width = self.centre(1) - first;
        if d <= first {
            mu[0] = 1.0;
        } else if d >= last {
            mu[n - 1] = 1.0;
        } else {
            let k = (((d - first) / width) as usize).min(n - 2);
            let frac = (d - self.centre(k)) / width;
            mu[k] = 1.0 - frac;
            mu[k + 1] = frac;
        }
        mu
    }

    /// Index of a state given its four levels (0-based; road 1 most significant).
    pub fn state_index(self, levels: [usize; APPROACHES]) -> usize {
        levels.iter().fold(0, |acc, &l| acc * self.0 + l)
    }

    /// The four levels (0-based) of state `index`.
    pub fn state_levels(self, index: usize) -> [usize; APPROACHES] {
        let mut levels = [0; APPROACHES];
        let mut rest = index;
        for l in levels.iter_mut().rev() {
            *l = rest % self.0;
            rest /= self.0;
        }
        levels
    }

    /// Densities of state `index` (the centres of its four levels).
    pub fn state_densities(self, index: usize) -> [f64; APPROACHES] {
        self.state_levels(index).map(|l| self.centre(l))
    }

    /// The centres as a rule-base header names them ("0.3 0.9 1.5 2.1 2.7").
    pub fn centres_text(self) -> String {
        (0..self.0).map(|k| self.centre(k).to_string()).collect::<Vec<_>>().join(" ")
    }
}

/// One row of a rule-base file. Levels are 1..N in the file (N = `Levels::count`).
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
    /// The density sets its states are made of.
    pub levels: Levels,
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

    /// Parse a rule-base CSV (`#` lines are comments). Its highest level is its number of
    /// density sets (`Levels`), and every one of their states must appear exactly once, with a
    /// green inside the feasible range.
    pub fn parse(text: &str, origin: &str, feasible: std::ops::RangeInclusive<u32>) -> Result<RuleBase> {
        let at = |line: u64, msg: String| Error::Parse { file: origin.to_string(), line: line as usize, msg };
        let (lines, last_line) = read_rows(text, &at, feasible)?;
        let highest = lines.iter().flat_map(|(_, row)| row.levels()).max();
        let levels = highest.map_or(Levels::PAPER, |h| Levels((h as usize).max(2)));
        let mut rows: Vec<Option<RuleRow>> = vec![None; levels.states()];
        for (line, row) in lines {
            let index = levels.state_index(row.levels().map(|l| l as usize - 1));
            if rows[index].is_some() {
                return Err(at(line, format!("state {:?} appears twice", row.levels())));
            }
            rows[index] = Some(row);
        }
        let missing = rows.iter().filter(|r| r.is_none()).count();
        if let Some(first) = rows.iter().position(|r| r.is_none()) {
            let first = levels.state_levels(first).map(|l| l + 1);
            return Err(at(
                last_line,
                format!("{missing} of the {} states are missing, the first {first:?}", levels.states()),
            ));
        }
        Ok(RuleBase {
            origin: origin.to_string(),
            digest: digest(text.as_bytes()),
            levels,
            rows: rows.into_iter().flatten().collect(),
        })
    }

    /// Weighted-average inference over the (at most 16) rules that fire.
    pub fn infer(&self, densities: [f64; APPROACHES]) -> f64 {
        let mu = densities.map(|d| self.levels.memberships(d));
        let (mut num, mut den) = (0.0, 0.0);
        for (index, row) in self.rows.iter().enumerate() {
            let w: f64 = self.levels.state_levels(index).iter().zip(&mu).map(|(&l, m)| m[l]).product();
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

/// The rows of a rule-base CSV with their line numbers, each checked on its own (levels
/// within 1..=`Levels::MOST`, a feasible green), and the last line read.
fn read_rows(
    text: &str,
    at: &impl Fn(u64, String) -> Error,
    feasible: std::ops::RangeInclusive<u32>,
) -> Result<(Vec<(u64, RuleRow)>, u64)> {
    let mut reader =
        csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| at(1, e.to_string()))?.clone();
    let mut record = csv::StringRecord::new();
    let mut rows = Vec::new();
    let mut last_line = 1;
    loop {
        match reader.read_record(&mut record) {
            Ok(true) => {}
            Ok(false) => return Ok((rows, last_line)),
            Err(e) => return Err(at(e.position().map_or(last_line, |p| p.line()), e.to_string())),
        }
        let line = record.position().map_or(last_line, |p| p.line());
        last_line = line;
        let row: RuleRow = record.deserialize(Some(&headers)).map_err(|e| {
            let msg = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                    Some(f) => {
                        format!(
                            "column {} ({}): {}",
                            f + 1,
                            headers.get(f as usize).unwrap_or("?"),
                            err.kind()
                        )
                    }
                    None => err.kind().to_string(),
                },
                _ => e.to_string(),
            };
            at(line, msg)
        })?;
        if let Some(bad) = row.levels().iter().find(|&&l| !(1..=Levels::MOST as u8).contains(&l)) {
            return Err(at(line, format!("level {bad} is not within 1..{}", Levels::MOST)));
        }
        let (lo, hi) = (*feasible.start() as f64, *feasible.end() as f64);
        if !(row.green_a.is_finite() && (lo..=hi).contains(&row.green_a)) {
            return Err(at(
                line,
                format!("green_a {} is outside the feasible range {lo}..={hi} s", row.green_a),
            ));
        }
        rows.push((line, row));
    }
}
