//! An approach's lane groups, from the median out: exclusive left lanes, a shared
//! left-through lane, through lanes, a shared through-right lane, exclusive right lanes; and
//! the length of its turn bays (docs/model.md, "Lane groups and bays").

use crate::model::intersection::movement::Turn;
use crate::model::signal::water_fill;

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

/// One lane's kind, from the median out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneKind {
    Left,
    LeftThrough,
    Through,
    ThroughRight,
    Right,
}

impl LaneKind {
    pub const fn carries(self, turn: Turn) -> bool {
        matches!(
            (self, turn),
            (LaneKind::Left | LaneKind::LeftThrough, Turn::Left)
                | (LaneKind::LeftThrough | LaneKind::Through | LaneKind::ThroughRight, Turn::Through)
                | (LaneKind::ThroughRight | LaneKind::Right, Turn::Right)
        )
    }

    /// Which of the paper's lanes L, M, R gives its saturation headway: a lane that carries
    /// lefts L's, one that carries rights R's, a through lane M's.
    pub const fn paper_lane(self) -> usize {
        match self {
            LaneKind::Left | LaneKind::LeftThrough => 0,
            LaneKind::Through => 1,
            LaneKind::ThroughRight | LaneKind::Right => 2,
        }
    }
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

    /// Every lane, from the median out.
    pub fn lanes(&self) -> Vec<LaneKind> {
        let kinds = [
            LaneKind::Left,
            LaneKind::LeftThrough,
            LaneKind::Through,
            LaneKind::ThroughRight,
            LaneKind::Right,
        ];
        kinds.into_iter().zip(self.counts()).flat_map(|(k, n)| std::iter::repeat_n(k, n as usize)).collect()
    }

    /// The share of the approach's traffic each lane carries (`lanes` order): lefts in the
    /// exclusive left lanes, evenly, or else in the shared one; rights likewise; throughs
    /// water-filled over the lanes that carry them (`signal::water_fill`). On the paper's
    /// lanes: `signal::lane_shares`.
    pub fn shares(&self, left: f64, through: f64, right: f64) -> Vec<f64> {
        let lanes = self.lanes();
        let fixed: Vec<f64> = lanes
            .iter()
            .map(|&k| match k {
                LaneKind::Left => left / self.left as f64,
                LaneKind::LeftThrough if self.left == 0 => left,
                LaneKind::ThroughRight if self.right == 0 => right,
                LaneKind::Right => right / self.right as f64,
                _ => 0.0,
            })
            .collect();
        let carrying: Vec<usize> = (0..lanes.len()).filter(|&l| lanes[l].carries(Turn::Through)).collect();
        let mut shares = fixed.clone();
        if through > 0.0 {
            let levels: Vec<f64> = carrying.iter().map(|&l| fixed[l]).collect();
            for (&l, t) in carrying.iter().zip(water_fill(&levels, through)) {
                shares[l] = fixed[l] + through * t;
            }
        }
        shares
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

    #[test]
    fn lane_shares_reduce_to_the_papers() {
        for (l, t, r) in [(0.08, 0.77, 0.15), (0.5, 0.4, 0.1), (0.2, 0.58, 0.22), (0.3, 0.0, 0.7)] {
            let paper = crate::model::signal::lane_shares(l, t, r);
            let shares = LaneGroups::PAPER.shares(l, t, r);
            assert_eq!(
                shares.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                paper.map(f64::to_bits).to_vec()
            );
        }
        // A left bay beside two through lanes and a through-right lane.
        let bay = LaneGroups { left: 1, through: 2, through_right: 1, ..LaneGroups::default() };
        let s = bay.shares(0.08, 0.77, 0.15);
        assert_eq!(s[0], 0.08);
        assert!((s[1] - s[3]).abs() < 1e-12 && (s[1] - s[2]).abs() < 1e-12, "{s:?}");
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
