//! The detectors of a simulated event log, numbered as a controller's channels, and their
//! configuration as the atspm package reads it (`detector_config.csv`) and as `import atspm`
//! reads it (`detector_map.toml`).
//!
//! - Advance (1-12): one per approach and movement, 3 i + 1 for approach i's left, + 2 its
//!   through, + 3 its right: each vehicle drives over it once as it arrives, so it counts
//!   arrivals by movement (as if each movement had its own lane upstream).
//! - Presence (13-24): one per lane group, 13 + the group's index: occupied in every second a
//!   vehicle stands at or crosses the group's stop line (the plant's stop-bar zone).
//! - Yellow_Red (25-36): one per lane group at the stop line, 25 + the group's index: each
//!   vehicle that crosses the stop line drives over it once.
//! - Pedestrian (in their own numbering, as controllers keep it): the push buttons of a walk
//!   phase's crosswalks, numbered as the phase.

use std::fmt::Write as _;

use crate::engine::layout::{PlantParams, LANES, LANES_PER_APPROACH, NO_PHASE};
use crate::ingest::indiana::{Configured, Function};
use crate::model::intersection::movement::{Movement, Turn};
use crate::model::intersection::phasing::Phase;
use crate::model::scenario::Scenario;

/// What a vehicle detector sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sees {
    /// The arrivals of one movement.
    Arrivals(Movement),
    /// Lane group `l` (`layout::lane_index`) at its stop line.
    LaneGroup(usize),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VehicleDetector {
    pub channel: u32,
    pub phase: Phase,
    pub function: Function,
    pub sees: Sees,
}

/// A walk phase's push buttons: its crosswalks' buttons on one input, numbered as the phase
/// (as controllers number pedestrian detectors, and as the atspm package pairs them with the
/// phase's walks).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PushButton {
    pub phase: Phase,
    pub crosswalks: Vec<usize>,
}

/// Every detector of the intersection.
pub struct Detectors {
    pub vehicles: Vec<VehicleDetector>,
    pub buttons: Vec<PushButton>,
}

const PRESENCE_BASE: u32 = 13;
const YELLOW_RED_BASE: u32 = 25;

impl Detectors {
    pub fn new(scn: &Scenario) -> Detectors {
        let x = &scn.intersection;
        let mut vehicles = Vec::new();
        for m in x.open_movements() {
            let leg = &x.legs[m.approach];
            let phase = match m.turn {
                Turn::Left => leg.left.phase().or(leg.through_phase),
                _ => leg.through_phase,
            };
            if let Some(phase) = phase {
                let channel = 1 + (LANES_PER_APPROACH * m.approach + m.turn.index()) as u32;
                vehicles.push(VehicleDetector {
                    channel,
                    phase,
                    function: Function::Advance,
                    sees: Sees::Arrivals(m),
                });
            }
        }
        let params = scn.plant_params();
        for (base, function) in [(PRESENCE_BASE, Function::Presence), (YELLOW_RED_BASE, Function::YellowRed)]
        {
            for (l, phase) in lane_group_phases(&params) {
                let channel = base + l as u32;
                vehicles.push(VehicleDetector { channel, phase, function, sees: Sees::LaneGroup(l) });
            }
        }
        let mut buttons: Vec<PushButton> = Vec::new();
        for (k, c) in scn.crosswalks.iter().enumerate() {
            let Some(phase) = x.walk_phase(c.approach) else { continue };
            match buttons.iter_mut().find(|b| b.phase == phase) {
                Some(b) => b.crosswalks.push(k),
                None => buttons.push(PushButton { phase, crosswalks: vec![k] }),
            }
        }
        Detectors { vehicles, buttons }
    }

    /// The configuration the measures read (`detector_config.csv`'s rows).
    pub fn config(&self) -> Vec<Configured> {
        let row = |d: &VehicleDetector| Configured {
            detector: d.channel as i64,
            phase: d.phase as i64,
            function: d.function,
        };
        self.vehicles.iter().map(row).collect()
    }

    /// `detector_config.csv`: one row per vehicle detector, as the atspm package takes it.
    pub fn config_csv(&self, device: i64) -> String {
        let mut s = String::from("DeviceId,Phase,Parameter,Function\n");
        for d in &self.vehicles {
            let _ = writeln!(s, "{device},{},{},{}", d.phase, d.channel, d.function.name());
        }
        s
    }

    /// `detector_map.toml` for `import atspm`: the advance detectors by approach and movement,
    /// the stop-line detectors ignored (they are not counts).
    pub fn map_toml(&self, device: i64) -> String {
        let mut s = format!(
            "# The detectors of sifrc's simulated event log (export-atspm): advance detectors count each\n\
             # movement's arrivals; presence and yellow/red detectors at the stop lines are not counts.\n\
             controller = {device}\n\n"
        );
        let ignored: Vec<String> = (self.vehicles.iter())
            .filter(|d| d.function != Function::Advance)
            .map(|d| d.channel.to_string())
            .collect();
        let _ = writeln!(s, "ignore = [{}]\n\n[detectors]", ignored.join(", "));
        for d in &self.vehicles {
            if let Sees::Arrivals(m) = d.sees {
                let approach = m.approach + 1;
                let _ = writeln!(
                    s,
                    "{} = {{ approach = {approach}, movement = \"{}\", role = \"advance\" }}",
                    d.channel,
                    m.turn.name()
                );
            }
        }
        s
    }
}

/// The lane groups with lanes and a phase to call, and that phase.
fn lane_group_phases(params: &PlantParams) -> Vec<(usize, Phase)> {
    (0..LANES)
        .filter(|&l| params.lanes[l] > 0 && params.detector_phase[l] != NO_PHASE)
        .map(|l| (l, params.detector_phase[l] as Phase))
        .collect()
}
