//! An approach's lane groups, from the median out: exclusive left lanes, a shared
//! left-through lane, through lanes, a shared through-right lane, exclusive right lanes; and
//! the length of its turn bays (docs/model.md, "Lane groups and bays").

use crate::model::intersection::movement::Turn;

/// `[approach.lanes]`: lanes of each kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaneGroups {
    #[serde(default)]
    pub left: u32,
    #[serde(default)]
    pub left_through: u32,
    #[serde(default)]
    pub through: u32,
    #[serde(default)]
    pub through_right: u32,
    #[serde(default)]
    pub right: u32,
}

/// The bounds of each kind: two turn lanes, four through lanes, one shared lane of each sort.
const MOST: [(&str, u32); 5] =
    [("left", 2), ("left_through", 1), ("through", 4), ("through_right", 1), ("right", 2)];

impl LaneGroups {
    /// The paper's three lanes: L (left and through), M (through), R (through and right).
    pub const PAPER: LaneGroups =
        LaneGroups { left: 0, left_through: 1, through: 1, through_right: 1, right: 0 };

    fn counts(&self) -> [u32; 5] {
        [self.left, self.left_through, self.through, self.through_right, self.right]
    }

    pub fn total(&self) -> u32 {
        self.counts().iter().sum()
    }

    /// A leg with no lanes is absent (a three-leg intersection).
    pub fn is_absent(&self) -> bool {
        self.total() == 0
    }

    /// Lanes a movement may use.
    pub fn serving(&self, turn: Turn) -> u32 {
        match turn {
            Turn::Left => self.left + self.left_through,
            Turn::Through => self.left_through + self.through + self.through_right,
            Turn::Right => self.through_right + self.right,
        }
    }

    /// Each kind within its bounds; returns the offending kind's name and message.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for ((name, most), n) in MOST.into_iter().zip(self.counts()) {
            if n > most {
                return Err((name, format!("{n} lanes, at most {most}")));
            }
        }
        Ok(())
    }
}

/// A turn bay's length: within the approach, and long enough to hold one vehicle.
pub fn check_bay(bay_m: u32, approach_m: Option<u32>, spacing_m: u32) -> Result<(), String> {
    if bay_m < spacing_m {
        return Err(format!("{bay_m} m holds no vehicle at {spacing_m} m each"));
    }
    match approach_m {
        Some(a) if bay_m > a => Err(format!("{bay_m} m is longer than the {a}-m approach")),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_lanes_serve_every_movement() {
        let l = LaneGroups::PAPER;
        assert_eq!(Turn::ALL.map(|t| l.serving(t)), [1, 3, 1]);
        assert_eq!(l.total(), 3);
        assert!(LaneGroups::default().is_absent());
        let too_many = LaneGroups { through: 5, ..LaneGroups::PAPER };
        assert_eq!(too_many.check().unwrap_err().0, "through");
        assert!(check_bay(400, Some(300), 7).unwrap_err().contains("longer than the 300-m approach"));
        assert!(check_bay(60, None, 7).is_ok());
    }
}
