//! An approach's lanes as the plant runs them (`PlantParams`): three lane groups, L its left
//! lanes, M its through lanes, R its right lanes, each with its lanes, the movements it
//! carries, its storage and, for a bay, its entrance (docs/model.md, "Lane groups and bays").
//! A group's vehicles spread evenly over its lanes, as the HCM's lane groups do.

use crate::engine::layout::{
    lane_index, movement_bit, APPROACHES, LANES, LANES_PER_APPROACH, LANE_L, LANE_M, LANE_R, LEFT, RIGHT,
    THROUGH, TICKS_PER_S, UNBOUNDED,
};
use crate::model::intersection::lanes::LaneGroups;
use crate::model::intersection::{Intersection, Leg};

/// The lanes and movements of one approach's groups L, M, R.
pub type Groups = [(u32, u32); LANES_PER_APPROACH];

impl LaneGroups {
    /// Groups L, M, R: (lanes, `movement_bit` mask carried). The plant runs one left and one
    /// right group, so exclusive lanes beside a shared one of the same turn are refused.
    pub fn plant_groups(&self) -> Result<Groups, String> {
        let side = |exclusive: u32, shared: u32, turn: u32, name: &str| match (exclusive, shared) {
            (0, 0) => Ok((0, 0)),
            (n, 0) => Ok((n, movement_bit(turn))),
            (0, n) => Ok((n, movement_bit(turn) | movement_bit(THROUGH))),
            _ => Err(format!(
                "the plant runs one {name} lane group: exclusive {name} lanes or a shared one, not both"
            )),
        };
        let through = (self.through, if self.through > 0 { movement_bit(THROUGH) } else { 0 });
        Ok([
            side(self.left, self.left_through, LEFT, "left")?,
            through,
            side(self.right, self.through_right, RIGHT, "right")?,
        ])
    }
}

/// `PlantParams`' lane fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlantLanes {
    pub lanes: [u32; LANES],
    pub carries: [u32; LANES],
    pub storage: [u32; LANES],
    pub beside: [u32; LANES],
    pub entrance: [u32; LANES],
}

/// What the plant's lanes are made of: the approach length (none: unbounded storage) and the
/// jam spacing.
#[derive(Clone, Copy, Debug)]
pub struct Storage {
    pub approach_m: Option<u32>,
    pub spacing_m: u32,
}

impl Storage {
    /// Vehicles `lanes` lanes of `length_m` hold (none: UNBOUNDED).
    fn holds(self, length_m: Option<u32>, lanes: u32) -> u32 {
        length_m.map_or(UNBOUNDED, |m| m / self.spacing_m * lanes)
    }
}

/// `x` positions of one lane over a group of `lanes` (UNBOUNDED stays so).
pub fn scaled(x: u32, lanes: u32) -> u32 {
    if x == UNBOUNDED {
        UNBOUNDED
    } else {
        x * lanes
    }
}

/// One lane's headway (ticks) over a group of `lanes`, to the nearest tick.
pub fn group_headway(ticks: u32, lanes: u32) -> u32 {
    let n = lanes.max(1);
    (ticks + n / 2) / n
}

fn leg_lanes(leg: &Leg, storage: Storage, i: usize, out: &mut PlantLanes) {
    // Checked with the scenario (`Check::leg`).
    let groups = leg.lanes.plant_groups().unwrap_or_default();
    let bays = [leg.left_bay_m, None, leg.right_bay_m];
    for (g, &(lanes, carries)) in groups.iter().enumerate() {
        let l = lane_index(i, g);
        out.lanes[l] = lanes;
        out.carries[l] = carries;
        out.storage[l] = storage.holds(bays[g].or(storage.approach_m), lanes);
        out.beside[l] = g as u32;
        out.entrance[l] = UNBOUNDED;
        if let Some(bay) = bays[g] {
            (out.beside[l], out.entrance[l]) = bay_entrance(&groups, g, storage.holds(Some(bay), 1));
        }
    }
}

/// Where group `g`'s bay, of `bay` vehicles a lane, is entered: beside the through lanes, else
/// the lane across it; and that group's queue that covers the entrance (the bay's vehicles
/// times its lanes). `PlantParams::beside` and `entrance`.
pub fn bay_entrance(groups: &Groups, g: usize, bay: u32) -> (u32, u32) {
    let across = if g == LANE_L { LANE_R } else { LANE_L };
    let beside = if groups[LANE_M].0 > 0 { LANE_M } else { across };
    (beside as u32, bay * groups[beside].0)
}

impl Intersection {
    pub fn plant_lanes(&self, storage: Storage) -> PlantLanes {
        let mut out = PlantLanes {
            lanes: [0; LANES],
            carries: [0; LANES],
            storage: [0; LANES],
            beside: [0; LANES],
            entrance: [UNBOUNDED; LANES],
        };
        for (i, leg) in self.legs.iter().enumerate() {
            leg_lanes(leg, storage, i, &mut out);
        }
        out
    }
}

/// Per lane group, one lane's headway (lanes L, M, R: `headways`, ticks) over its lanes.
pub fn group_headways(lanes: &[u32; LANES], headways: [u32; LANES_PER_APPROACH]) -> [u32; LANES] {
    std::array::from_fn(|l| group_headway(headways[l % LANES_PER_APPROACH], lanes[l]))
}

/// Per lane group, one lane's detector position `x` over its lanes (`scaled`).
pub fn per_group(lanes: &[u32; LANES], x: u32) -> [u32; LANES] {
    lanes.map(|n| scaled(x, n))
}

/// Per approach, a lane's `x` times its left lanes (sneakers).
pub fn per_left_lane(lanes: &[u32; LANES], x: u32) -> [u32; APPROACHES] {
    std::array::from_fn(|i| x * lanes[lane_index(i, LANE_L)])
}

/// Per approach, the follow-up headway `follow_up_s` over its left lanes, in ticks.
pub fn follow_ups(lanes: &[u32; LANES], follow_up_s: u32) -> [u32; APPROACHES] {
    std::array::from_fn(|i| group_headway(follow_up_s * TICKS_PER_S, lanes[lane_index(i, LANE_L)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_lanes_are_three_shared_groups() {
        let g = LaneGroups::PAPER.plant_groups().unwrap();
        let b = movement_bit;
        assert_eq!(g, [(1, b(LEFT) | b(THROUGH)), (1, b(THROUGH)), (1, b(RIGHT) | b(THROUGH))]);
        let both = LaneGroups { left: 1, ..LaneGroups::PAPER };
        assert!(both.plant_groups().unwrap_err().contains("one left lane group"));
        assert_eq!(group_headway(220, 3), 73);
        assert_eq!(group_headway(200, 2), 100);
        assert_eq!(scaled(UNBOUNDED, 2), UNBOUNDED);
    }

    #[test]
    fn a_bay_is_entered_beside_the_through_lanes() {
        let mut x = Intersection::paper();
        x.legs[0].lanes = LaneGroups { left: 1, through: 2, through_right: 1, ..LaneGroups::default() };
        x.legs[0].left_bay_m = Some(75);
        let p = x.plant_lanes(Storage { approach_m: Some(300), spacing_m: 7 });
        assert_eq!(p.lanes[..3], [1, 2, 1]);
        assert_eq!(p.carries[0], movement_bit(LEFT));
        assert_eq!(p.storage[..3], [10, 84, 42]);
        assert_eq!((p.beside[0], p.entrance[0]), (LANE_M as u32, 20));
        assert_eq!(p.entrance[1..], [UNBOUNDED; LANES - 1]);
    }
}
