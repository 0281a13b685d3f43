//! The intersection as the plant reads it (`PlantParams`): the ring-barrier sequence, and per
//! approach the phases that serve its movements, as phase masks.

use crate::engine::layout::{phase_bit, sequence_index, APPROACHES, NO_PHASE, SEQUENCE};
use crate::model::intersection::phasing::{Phasing, RINGS, SIDES};
use crate::model::intersection::Intersection;

/// `PlantParams::sequence`, `through_phases`, `left_protected` and `left_permitted`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlantSignal {
    pub sequence: [u32; SEQUENCE],
    pub through_phases: [u32; APPROACHES],
    pub left_protected: [u32; APPROACHES],
    pub left_permitted: [u32; APPROACHES],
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
        }
    }
}
