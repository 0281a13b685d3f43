use super::lanes::LaneGroups;
use super::phasing::{GapOut, Phasing};
use super::*;

fn names() -> Vec<String> {
    ["North", "East", "South", "West"].map(String::from).to_vec()
}

fn rings(a: [&[u32]; 2], b: [&[u32]; 2]) -> Phasing {
    let written = [a.map(<[u32]>::to_vec).to_vec(), b.map(<[u32]>::to_vec).to_vec()];
    Phasing::new(written, GapOut::PerRing).unwrap()
}

/// The standard eight phases with protected-permitted lefts and a left bay on every approach:
/// N through 2 left 5, E 4 and 7, S 6 and 1, W 8 and 3.
pub(crate) fn eight_phases() -> Intersection {
    let leg = |through, left| Leg {
        lanes: LaneGroups { left: 1, through: 2, through_right: 1, ..LaneGroups::default() },
        through_phase: Some(through),
        left: LeftTurn::ProtectedPermitted(left),
        left_bay_m: Some(60),
        right_bay_m: None,
    };
    Intersection {
        phasing: rings([&[1, 2], &[3, 4]], [&[5, 6], &[7, 8]]),
        legs: [leg(2, 5), leg(4, 7), leg(6, 1), leg(8, 3)],
    }
}

#[test]
fn the_paper_and_the_eight_phases_keep_the_rules() {
    let crossed = [0, 1, 2, 3];
    assert!(Intersection::paper().check(&names(), &crossed).is_ok());
    assert!(Intersection::paper().is_paper());
    let x = eight_phases();
    assert_eq!(x.check(&names(), &crossed), Ok(()));
    assert!(!x.is_paper());
    // Phase 5, north's left, protected; north's through is phase 2, on which the left is
    // permitted.
    let served = x.served(5);
    assert_eq!(served, vec![(Movement::new(0, Turn::Left), Right::Protected)]);
    assert!(x.served(2).contains(&(Movement::new(0, Turn::Left), Right::Permitted)));
    assert_eq!(x.walk_phase(0), Some(4));
}

#[test]
fn conflicting_phases_in_both_rings_are_refused() {
    let mut x = Intersection::paper();
    x.phasing = rings([&[2], &[4]], [&[8], &[6]]);
    let (field, msg) = x.check(&names(), &[]).unwrap_err();
    assert_eq!(field, "phasing");
    assert!(
        msg.starts_with("phases 2 and 8 run together and serve North") && msg.ends_with("which cross"),
        "{msg}"
    );
}

#[test]
fn a_protected_left_may_not_run_beside_the_opposing_through() {
    let mut x = eight_phases();
    // North's protected left (5) now runs beside south's through (6).
    x.phasing = rings([&[6], &[3, 4]], [&[5, 2], &[7, 8]]);
    x.legs[2].left = LeftTurn::Permitted;
    let msg = x.check(&names(), &[]).unwrap_err().1;
    assert!(msg.contains("phases 5 and 6") || msg.contains("phases 2 and 6"), "{msg}");
}

#[test]
fn a_protected_left_needs_its_lane_and_its_phase() {
    let mut x = eight_phases();
    x.legs[1].lanes = LaneGroups::PAPER;
    assert_eq!(x.check(&names(), &[]).unwrap_err().0, "approach[2].left_turn");
    let mut x = eight_phases();
    x.legs[3].left = LeftTurn::Protected(8);
    assert!(x.check(&names(), &[]).unwrap_err().1.contains("phase 8 is its through phase too"));
    let mut x = Intersection::paper();
    x.phasing = rings([&[2], &[4, 3]], [&[6], &[8]]);
    assert!(x.check(&names(), &[]).unwrap_err().1.contains("phase 3 serves no movement"));
}

#[test]
fn a_three_leg_intersection_sends_nobody_into_the_missing_leg() {
    // The real sample's controller: phases 2, 5, 6 and 8; the west leg is absent, north's
    // left (5) is protected and leads, the east approach runs on 8.
    let mut x = eight_phases();
    x.phasing = rings([&[2], &[]], [&[5, 6], &[8]]);
    x.legs[3] = Leg { lanes: LaneGroups::default(), through_phase: None, ..x.legs[3] };
    x.legs[0].left = LeftTurn::Protected(5);
    x.legs[1] = Leg { through_phase: Some(8), left: LeftTurn::Permitted, ..x.legs[1] };
    x.legs[2].left = LeftTurn::Permitted;
    x.legs[2].through_phase = Some(6);
    assert_eq!(x.check(&names(), &[0, 2]), Ok(()));
    let south_left = Movement::new(2, Turn::Left);
    assert!(x.check_movement(south_left, &names()).unwrap_err().contains("into the absent West leg"));
    assert!(x.check_movement(Movement::new(0, Turn::Left), &names()).is_ok());
}

#[test]
fn a_crosswalk_crosses_a_leg_that_is_there() {
    let mut x = Intersection::paper();
    x.phasing = rings([&[2], &[4]], [&[6], &[]]);
    x.legs[3] = Leg { lanes: LaneGroups::default(), through_phase: None, ..x.legs[3] };
    assert_eq!(x.check(&names(), &[0, 1, 2]), Ok(()));
    assert!(x.check(&names(), &[3]).unwrap_err().1.contains("crosses the absent West leg"));
}

#[test]
fn the_outputs_name_the_papers_phases_a_and_b_and_others_by_number() {
    assert_eq!(Intersection::paper().reported_names(), ["a", "b"]);
    let x = eight_phases();
    assert_eq!(x.reported_names(), ["p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8"]);
    let green: [u32; 8] = std::array::from_fn(|p| 10 * p as u32);
    assert_eq!(x.reported_greens(&green), [0, 10, 20, 30, 40, 50, 60, 70]);
}
