//! Detector maps: from the detector numbers of a controller's event log to the approach,
//! movement and role of each. A map says so outright (approach, movement, role) or, as
//! controllers are configured, by NEMA phase and function: the intersection then tells which
//! approach's lanes the phase serves. The controller's own detector configuration (a CSV of
//! phase, detector and function per row, as ATSPM keeps it) is such a map.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::engine::layout::APPROACHES;
use crate::error::{line_of, Error, Result};
use crate::ingest::eventlog::{header_key, CONTROLLER_COLUMNS};
use crate::model::intersection::movement::Turn;
use crate::model::intersection::phasing::nema_phase;
use crate::model::intersection::Intersection;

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

    /// What lanes carrying `turns` (left, through, right) of an approach whose lanes carry
    /// `all` see.
    fn of_turns(turns: [bool; 3], all: [bool; 3]) -> Movement {
        match turns {
            _ if turns == all => Movement::All,
            [true, false, false] => Movement::Left,
            [false, true, false] => Movement::Through,
            [false, false, true] => Movement::Right,
            [true, true, false] => Movement::LeftThrough,
            [false, true, true] => Movement::ThroughRight,
            _ => Movement::All,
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

/// One mapped detector: what it counts, and the NEMA phase it is configured on where the map
/// gives one.
#[derive(Clone, Copy, Debug)]
pub struct Detector {
    /// 1 N, 2 E, 3 S, 4 W (the leg the vehicles come from).
    pub approach: usize,
    pub movement: Movement,
    pub role: Role,
    pub phase: Option<u32>,
}

/// A map entry as written: by approach, or by phase with a role or a function.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDetector {
    approach: Option<usize>,
    movement: Option<Movement>,
    role: Option<Role>,
    phase: Option<u32>,
    function: Option<String>,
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
    detectors: BTreeMap<String, RawDetector>,
}

pub struct DetectorMap {
    pub controller: Option<i64>,
    pub ignore: BTreeSet<u32>,
    pub detectors: BTreeMap<u32, Detector>,
}

/// What a configured detector function makes of it: a count in a role, or not a count.
fn function_role(function: &str) -> std::result::Result<Option<Role>, String> {
    let key: String =
        function.chars().filter(char::is_ascii_alphanumeric).flat_map(char::to_lowercase).collect();
    match key.as_str() {
        "advance" | "advancecount" => Ok(Some(Role::Advance)),
        "stopbar" | "stopbarcount" | "lanebylanecount" => Ok(Some(Role::StopBar)),
        "presence" | "stopbarpresence" | "yellowred" | "advancespeed" | "pedestrian" => Ok(None),
        _ => Err(format!(
            "function '{}' is not one sifrc knows: advance and stop bar count are counts; presence, \
             stop bar presence, yellow_red, advance speed and pedestrian are not",
            function.escape_debug()
        )),
    }
}

/// The approach and movement a detector on `phase` sees: the lanes of the one approach whose
/// lanes discharge in that phase (`Intersection::lane_phase`).
fn phase_detector(intersection: &Intersection, phase: u32) -> std::result::Result<(usize, Movement), String> {
    let known = || {
        let phases: Vec<String> = intersection.phasing.places().map(|(p, _)| p.to_string()).collect();
        phases.join(", ")
    };
    let Some(p) = nema_phase(phase).filter(|&p| intersection.phasing.place(p).is_some()) else {
        return Err(format!("phase {phase} is not a phase of the intersection (its phases: {})", known()));
    };
    let mut served = Vec::new();
    for (i, leg) in intersection.legs.iter().enumerate() {
        let lanes = leg.lanes.lanes();
        let carried = |of_phase: bool| {
            let kinds = lanes.iter().filter(|&&k| !of_phase || intersection.lane_phase(leg, k) == Some(p));
            let kinds: Vec<_> = kinds.collect();
            [Turn::Left, Turn::Through, Turn::Right].map(|t| kinds.iter().any(|k| k.carries(t)))
        };
        let turns = carried(true);
        if turns.contains(&true) {
            served.push((i, Movement::of_turns(turns, carried(false))));
        }
    }
    match served[..] {
        [one] => Ok(one),
        [] => Err(format!("phase {phase} serves no approach's lanes: map its detectors by approach")),
        _ => Err(format!(
            "phase {phase} serves approaches {}: map its detectors by approach",
            served.iter().map(|(i, _)| (i + 1).to_string()).collect::<Vec<_>>().join(" and ")
        )),
    }
}

impl DetectorMap {
    /// The map at `path` for `intersection` (which resolves detectors given by phase): a
    /// controller's detector configuration if it is a CSV, else a map TOML.
    pub fn load(path: &Path, intersection: &Intersection) -> Result<DetectorMap> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let map = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv")) {
            DetectorMap::configuration(&text, &file, intersection)?
        } else {
            DetectorMap::toml(&text, &file, intersection)?
        };
        if map.detectors.is_empty() {
            return Err(Error::invalid(&file, "detectors", "maps no detector"));
        }
        Ok(map)
    }

    fn toml(text: &str, file: &str, intersection: &Intersection) -> Result<DetectorMap> {
        let raw: RawMap = toml::from_str(text).map_err(|e| Error::Parse {
            file: file.to_string(),
            line: e.span().map_or(1, |s| line_of(text, s.start)),
            msg: e.message().trim().replace('\n', " "),
        })?;
        let mut map = DetectorMap {
            controller: raw.controller,
            ignore: raw.ignore.iter().copied().collect(),
            detectors: BTreeMap::new(),
        };
        for (key, d) in raw.detectors {
            let field = format!("detectors.{key}");
            let number = detector_number(&key).ok_or_else(|| {
                Error::invalid(file, &field, "a detector number is an integer from 1 to 255")
            })?;
            let bad = |what: &str, msg: String| Error::invalid(file, format!("{field}{what}"), msg);
            let detector = match (d.approach, d.movement, d.phase) {
                (Some(_), _, Some(_)) => {
                    return Err(bad(
                        "",
                        "give either its approach and movement or its phase, not both".into(),
                    ))
                }
                (Some(approach), Some(movement), None) => {
                    if !(1..=APPROACHES).contains(&approach) {
                        return Err(bad(".approach", "must be 1 (N), 2 (E), 3 (S) or 4 (W)".into()));
                    }
                    let role = d.role.ok_or_else(|| bad(".role", "missing: advance or stop-bar".into()))?;
                    if d.function.is_some() {
                        return Err(bad(".function", "a detector given by approach takes a role".into()));
                    }
                    Some(Detector { approach, movement, role, phase: None })
                }
                (Some(_), None, None) => return Err(bad(".movement", "missing (or give its phase)".into())),
                (None, _, Some(phase)) => {
                    if d.movement.is_some() {
                        return Err(bad(
                            ".movement",
                            "a detector given by phase sees its phase's lanes".into(),
                        ));
                    }
                    let role = match (d.role, &d.function) {
                        (Some(_), Some(_)) => return Err(bad("", "give its role or its function".into())),
                        (Some(role), None) => Some(role),
                        (None, Some(f)) => function_role(f).map_err(|msg| bad(".function", msg))?,
                        (None, None) => return Err(bad(".function", "missing (or give its role)".into())),
                    };
                    let (i, movement) =
                        phase_detector(intersection, phase).map_err(|msg| bad(".phase", msg))?;
                    role.map(|role| Detector { approach: i + 1, movement, role, phase: Some(phase) })
                }
                (None, _, None) => {
                    return Err(bad("", "give its approach and movement, or its phase".into()))
                }
            };
            map.add(number, detector).map_err(|msg| Error::invalid(file, "ignore", msg))?;
        }
        Ok(map)
    }

    /// A controller's detector configuration: a CSV with a header naming the phase, the
    /// detector (`Parameter` in ATSPM's) and its function, and optionally the controller.
    fn configuration(text: &str, file: &str, intersection: &Intersection) -> Result<DetectorMap> {
        let mut reader = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
        let at_line = |line: u64, msg: String| Error::invalid(file, format!("line {line}"), msg);
        let headers = reader.headers().map_err(|e| at_line(1, e.to_string()))?.clone();
        let column = |names: &[&str]| headers.iter().position(|h| names.contains(&header_key(h).as_str()));
        let needed = |names: &[&str], what: &str| {
            column(names).ok_or_else(|| {
                at_line(1, format!("no {what} column (a header named {})", names.join(" or ")))
            })
        };
        let phase_col = needed(&["phase"], "phase")?;
        let detector_col = needed(&["parameter", "detector", "detchannel", "channel"], "detector")?;
        let function_col = needed(&["function", "detectiontype", "type"], "function")?;
        let controller_col = column(CONTROLLER_COLUMNS);
        let mut map = DetectorMap { controller: None, ignore: BTreeSet::new(), detectors: BTreeMap::new() };
        for (k, record) in reader.records().enumerate() {
            let line = k as u64 + 2;
            let record = record.map_err(|e| at_line(line, e.to_string()))?;
            let cell = |c: usize| record.get(c).unwrap_or("").trim();
            if let Some(c) = controller_col {
                let id: i64 = cell(c)
                    .parse()
                    .map_err(|_| at_line(line, format!("controller '{}' is not a number", cell(c))))?;
                match map.controller {
                    Some(other) if other != id => {
                        return Err(at_line(
                            line,
                            format!(
                                "controller {id} after {other}: the configuration must be of one controller"
                            ),
                        ))
                    }
                    _ => map.controller = Some(id),
                }
            }
            let number = detector_number(cell(detector_col)).ok_or_else(|| {
                at_line(line, format!("detector '{}' is not an integer from 1 to 255", cell(detector_col)))
            })?;
            let phase: u32 = cell(phase_col)
                .parse()
                .map_err(|_| at_line(line, format!("phase '{}' is not a number", cell(phase_col))))?;
            let role = function_role(cell(function_col)).map_err(|msg| at_line(line, msg))?;
            let detector = match role {
                Some(role) => {
                    let (i, movement) = phase_detector(intersection, phase)
                        .map_err(|msg| at_line(line, format!("detector {number}: {msg}")))?;
                    Some(Detector { approach: i + 1, movement, role, phase: Some(phase) })
                }
                None => None,
            };
            map.add(number, detector).map_err(|msg| at_line(line, msg))?;
        }
        Ok(map)
    }

    /// Map detector `number` (None: it is not a count, and is ignored).
    fn add(&mut self, number: u32, detector: Option<Detector>) -> std::result::Result<(), String> {
        if detector.is_some() && self.ignore.contains(&number) {
            return Err(format!("detector {number} is both mapped and ignored"));
        }
        if self.detectors.contains_key(&number) {
            return Err(format!("detector {number} is mapped twice"));
        }
        match detector {
            Some(d) => self.detectors.insert(number, d).map_or((), |_| ()),
            None => _ = self.ignore.insert(number),
        }
        Ok(())
    }

    /// Whether it gives some detector by NEMA phase.
    pub fn by_phase(&self) -> bool {
        self.detectors.values().any(|d| d.phase.is_some())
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

fn detector_number(key: &str) -> Option<u32> {
    key.parse().ok().filter(|n| (1..=255).contains(n))
}
