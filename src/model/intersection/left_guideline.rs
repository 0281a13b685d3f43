//! When a left turn wants protecting: the cross-product guideline of left-turn phasing
//! (FHWA's *Traffic Signal Timing Manual*, 2008, and the HCM's case studies), left-turn
//! volume times opposing through-and-right volume (veh/h) above 50,000 with one opposing
//! through lane, 90,000 with two, 110,000 with three or more.

use crate::engine::layout::APPROACHES;
use crate::model::intersection::movement::Turn;
use crate::model::intersection::Intersection;
use crate::model::signal::Demand;

/// One approach's left turn against the guideline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeftCheck {
    pub approach: usize,
    pub left_veh_h: f64,
    /// The opposing approach's through and right-turn volume.
    pub opposing_veh_h: f64,
    pub opposing_lanes: u32,
    /// The cross product above which the guideline protects the left.
    pub threshold: f64,
}

impl LeftCheck {
    pub fn product(&self) -> f64 {
        self.left_veh_h * self.opposing_veh_h
    }

    pub fn wants_protection(&self) -> bool {
        self.product() > self.threshold
    }
}

/// The threshold for `lanes` opposing through lanes (none: nothing to yield to).
pub fn threshold(lanes: u32) -> Option<f64> {
    match lanes {
        0 => None,
        1 => Some(50_000.0),
        2 => Some(90_000.0),
        _ => Some(110_000.0),
    }
}

/// Each approach with left turns and opposing through lanes, under `demand`.
pub fn left_checks(x: &Intersection, demand: &[Demand; APPROACHES]) -> Vec<LeftCheck> {
    (0..APPROACHES)
        .filter_map(|i| {
            let o = i ^ 2;
            let lanes = x.legs[o].lanes.serving(Turn::Through);
            let left_veh_h = demand[i].flow_veh_h * demand[i].left;
            let check = LeftCheck {
                approach: i,
                left_veh_h,
                opposing_veh_h: demand[o].flow_veh_h * (demand[o].through + demand[o].right),
                opposing_lanes: lanes,
                threshold: threshold(lanes)?,
            };
            (left_veh_h > 0.0 && !x.legs[i].lanes.is_absent()).then_some(check)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thresholds_grow_with_the_opposing_lanes() {
        let x = Intersection::paper();
        let d = |flow, left, through| Demand { flow_veh_h: flow, left, through, right: 1.0 - left - through };
        let demand = [d(2000.0, 0.08, 0.77), d(800.0, 0.2, 0.6), d(2000.0, 0.07, 0.78), d(0.0, 0.0, 1.0)];
        let checks = left_checks(&x, &demand);
        // West carries nothing and has no lefts to check; east's faces an empty stream.
        assert_eq!(checks.iter().map(|c| c.approach).collect::<Vec<_>>(), [0, 1, 2]);
        let north = checks[0];
        assert_eq!((north.left_veh_h, north.opposing_lanes), (160.0, 3));
        assert!((north.opposing_veh_h - 1860.0).abs() < 1e-9);
        assert!(north.wants_protection() && !checks[1].wants_protection());
        assert_eq!(
            [1, 2, 3, 4].map(threshold),
            [Some(50_000.0), Some(90_000.0), Some(110_000.0), Some(110_000.0)]
        );
    }
}
