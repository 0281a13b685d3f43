//! The intersection as the plant reads it (`PlantParams`): the ring-barrier sequence, and per
//! approach the phases that serve its movements, as phase masks.

use crate::engine::layout::{
    lane_index, movement_bit, phase_bit, sequence_index, APPROACHES, LANES, LANE_L, LANE_M, LANE_R, NO_PHASE,
    SEQUENCE, THROUGH,
};
use crate::model::intersection::lanes::LaneKind;
use crate::model::intersection::phasing::{Phasing, RINGS, SIDES};
use crate::model::intersection::Intersection;

/// `PlantParams::sequence`, `through_phases`, `left_protected` and `left_permitted`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlantSignal {
    pub sequence: [u32; SEQUENCE],
    pub through_phases: [u32; APPROACHES],
    pub left_protected: [u32; APPROACHES],
    pub left_permitted: [u32; APPROACHES],
    /// The phases that serve throughs: the pedestrians walk with them, and they are served on
    /// entry to their side when their ring has no call there (dual entry).
    pub walk_phases: u32,
}

/// `PlantParams::detector_phase` and `entry_phase`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetectorPhases {
    pub phases: [u32; LANES],
    pub entries: [u32; APPROACHES],
}

/// The sequence of a phasing (`Phasing::new` keeps a ring's side to two phases).
pub fn sequence(phasing: &Phasing) -> [u32; SEQUENCE] {
    let mut sequence = [NO_PHASE; SEQUENCE];
    for ring in 0..RINGS {
        for side in 0..SIDES {
            for (k, &p) in phasing.rings[ring][side].iter().enumerate() {
                sequence[sequence_index(ring, side, k)] = p as u32;
            }
        }
    }
    sequence
}

impl Intersection {
    pub fn plant_signal(&self) -> PlantSignal {
        let mask = |p: Option<u8>| p.map_or(0, |p| phase_bit(p as u32));
        let legs = &self.legs;
        PlantSignal {
            sequence: sequence(&self.phasing),
            through_phases: legs.map(|l| mask(l.through_phase)),
            left_protected: legs.map(|l| mask(l.left.phase())),
            left_permitted: legs.map(|l| if l.left.permitted() { mask(l.through_phase) } else { 0 }),
            walk_phases: legs.iter().fold(0, |m, l| m | mask(l.through_phase)),
        }
    }

    /// The phase each lane group's detectors call: the one that serves its lanes (protected
    /// before permitted, `lane_phase`); and, under whole-queue detection, the one that sees an
    /// approach's entry queue: its through lanes', else its left or right lanes'.
    pub fn detector_phases(&self) -> DetectorPhases {
        let mut out = DetectorPhases { phases: [NO_PHASE; LANES], entries: [NO_PHASE; APPROACHES] };
        for (i, leg) in self.legs.iter().enumerate() {
            let groups = leg.lanes.plant_groups().unwrap_or_default();
            for (g, &(lanes, carries)) in groups.iter().enumerate() {
                let shared = carries & movement_bit(THROUGH) != 0;
                let kind = match g {
                    LANE_L if shared => LaneKind::LeftThrough,
                    LANE_L => LaneKind::Left,
                    LANE_M => LaneKind::Through,
                    _ if shared => LaneKind::ThroughRight,
                    _ => LaneKind::Right,
                };
                if lanes > 0 {
                    out.phases[lane_index(i, g)] = self.lane_phase(leg, kind).map_or(NO_PHASE, |p| p as u32);
                }
            }
            let seen = [LANE_M, LANE_L, LANE_R].map(|g| out.phases[lane_index(i, g)]);
            out.entries[i] = seen.into_iter().find(|&p| p != NO_PHASE).unwrap_or(NO_PHASE);
        }
        out
    }
}
