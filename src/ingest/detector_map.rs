//! Detector maps: from the detector numbers of a controller's event log to the approach,
//! movement and role of each.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::engine::layout::APPROACHES;
use crate::error::{line_of, Error, Result};

/// What a detector (or a count column) sees of an approach's traffic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum Movement {
    Left,
    Through,
    Right,
    LeftThrough,
    ThroughRight,
    All,
}

impl Movement {
    /// The single movement counted, if the detector sees only one.
    pub fn single(self) -> Option<usize> {
        match self {
            Movement::Left => Some(0),
            Movement::Through => Some(1),
            Movement::Right => Some(2),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// At the stop line: counts the vehicles that reach it.
    StopBar,
    /// Upstream: counts arrivals before they join the queue.
    Advance,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Detector {
    /// 1 N, 2 E, 3 S, 4 W (the leg the vehicles come from).
    pub approach: usize,
    pub movement: Movement,
    pub role: Role,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMap {
    /// The controller whose events are counted; needed only when the log holds several.
    controller: Option<i64>,
    /// Detectors that fire but are not counts (pedestrian buttons, presence loops): left out
    /// without a warning.
    #[serde(default)]
    ignore: Vec<u32>,
    detectors: BTreeMap<String, Detector>,
}

pub struct DetectorMap {
    pub controller: Option<i64>,
    pub ignore: BTreeSet<u32>,
    pub detectors: BTreeMap<u32, Detector>,
}

impl DetectorMap {
    pub fn load(path: &Path) -> Result<DetectorMap> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let raw: RawMap = toml::from_str(&text).map_err(|e| Error::Parse {
            file: file.clone(),
            line: e.span().map_or(1, |s| line_of(&text, s.start)),
            msg: e.message().trim().replace('\n', " "),
        })?;
        let mut detectors = BTreeMap::new();
        for (key, d) in raw.detectors {
            let field = format!("detectors.{key}");
            let number: u32 = key.parse().ok().filter(|n| (1..=255).contains(n)).ok_or_else(|| {
                Error::invalid(&file, &field, "a detector number is an integer from 1 to 255")
            })?;
            if !(1..=APPROACHES).contains(&d.approach) {
                return Err(Error::invalid(
                    &file,
                    format!("{field}.approach"),
                    "must be 1 (N), 2 (E), 3 (S) or 4 (W)",
                ));
            }
            if raw.ignore.contains(&number) {
                return Err(Error::invalid(
                    &file,
                    "ignore",
                    format!("detector {number} is both mapped and ignored"),
                ));
            }
            detectors.insert(number, d);
        }
        if detectors.is_empty() {
            return Err(Error::invalid(&file, "detectors", "maps no detector"));
        }
        Ok(DetectorMap { controller: raw.controller, ignore: raw.ignore.into_iter().collect(), detectors })
    }

    /// The role whose detectors count approach `i`: advance detectors where it has any (they
    /// see arrivals before the queue hides them), else stop-bar ones.
    pub fn counting_role(&self, i: usize) -> Option<Role> {
        let roles: Vec<Role> =
            self.detectors.values().filter(|d| d.approach == i + 1).map(|d| d.role).collect();
        if roles.contains(&Role::Advance) {
            Some(Role::Advance)
        } else {
            roles.first().copied()
        }
    }
}
