use super::*;
use crate::model::intersection::ring_plan::round_green;
use crate::model::phases::PhaseTiming;
use crate::model::scenario::Scenario;

/// The paper's flow ratios (y_A, y_B): of each phase's two approaches the larger busiest-lane
/// flow over that lane's saturation flow, lefts in L, rights in R, throughs spread to balance.
fn paper_ratios(demand: &[Demand; 4], headways_s: [f64; 3]) -> [f64; 2] {
    let y = demand.map(|d| {
        let shares =
            crate::model::intersection::lanes::LaneGroups::PAPER.group_shares(d.left, d.through, d.right);
        (0..3).map(|l| d.flow_veh_h * shares[l] / (3600.0 / headways_s[l])).fold(0.0, f64::max)
    });
    [y[0].max(y[2]), y[1].max(y[3])]
}

/// The paper's Webster split: g_A = (C - L) y_A / (y_A + y_B), shown as G_A = g_A + l1 - e,
/// rounded and clamped to the feasible range; phase A's green.
fn webster_split(
    y: [f64; 2],
    cycle: u32,
    phases: &[PhaseTiming; 2],
    feasible: std::ops::RangeInclusive<u32>,
) -> u32 {
    let effective = (cycle - phases[0].lost_time() - phases[1].lost_time()) as f64;
    let total = y[0] + y[1];
    let green = if total > 0.0 { effective * y[0] / total } else { effective / 2.0 };
    round_green(green + phases[0].start_lost as f64 - phases[0].extension as f64, feasible)
}

fn scenarios() -> Vec<Scenario> {
    let realistic = include_str!("../../../../configs/abshar-realistic.toml");
    let over = include_str!("../../../../configs/oversaturated.toml");
    vec![
        Scenario::builtin(),
        Scenario::parse(realistic, "realistic").unwrap(),
        Scenario::parse(over, "oversaturated").unwrap(),
    ]
}

#[test]
fn on_the_papers_phasing_it_is_the_papers_split_to_the_second() {
    for scn in scenarios() {
        let hours = (0..scn.periods).map(|k| k..k + 1).chain([scn.design_hour(), 0..scn.periods]);
        for periods in hours {
            let demand = scn.demand(periods.clone());
            let y = phase_ratios(&scn.intersection, &demand, scn.lane_headways_s());
            let paper = paper_ratios(&demand, scn.lane_headways_s());
            assert_eq!([y[1].max(y[5]), y[3].max(y[7])], paper);
            for cycle in (scn.shortest_cycle()..=180).step_by(7) {
                let a = webster_split(paper, cycle, &scn.phases, scn.feasible_greens(cycle));
                let plan = webster(&scn.intersection, &scn.phase_times, &y, cycle).unwrap();
                let b = cycle - scn.intergreens() - a;
                assert_eq!(plan.green, [0, a, 0, b, 0, a, 0, b], "{} {periods:?} C={cycle}", scn.name);
            }
        }
    }
}

#[test]
fn the_protected_lefts_get_their_share_of_the_design_hour() {
    let text = include_str!("../../../../configs/abshar-protected.toml");
    let scn = Scenario::parse(text, "protected").unwrap();
    let x = &scn.intersection;
    let demand = scn.demand(scn.design_hour());
    let y = phase_ratios(x, &demand, scn.lane_headways_s());
    // North's lefts alone in their bay: 8 % of its flow at 2 s a vehicle.
    let north_left = demand[0].flow_veh_h * demand[0].left / 1800.0;
    assert!((y[4] - north_left).abs() < 1e-12, "{} {north_left}", y[4]);
    assert!(y[0] > 0.0 && y[1] > y[4] && y[3] > 0.0 && y[2] == 0.0);
    let plan = webster(x, &scn.phase_times, &y, 120).unwrap();
    assert!(plan.is_feasible(&x.phasing, &scn.phase_times), "{plan:?}");
    // The critical path runs through the heavier of the two rings on side 1.
    let rings = critical_rings(x, &scn.phase_times, &y);
    let heavier = if y[0] + y[1] >= y[4] + y[5] { 0 } else { 1 };
    assert_eq!(rings[0].0, heavier);
    let lost = critical_lost_time(x, &scn.phase_times, &y);
    assert_eq!(lost, 3 * 6, "three phases on the path, each 2 + 6 - 2 s lost");
    // On the critical path each phase's green is in proportion to its ratio, to a second.
    let path: Vec<Phase> = (0..2).flat_map(|s| x.phasing.rings[rings[s].0][s].clone()).collect();
    let total: f64 = rings.iter().map(|r| r.1).sum();
    for &p in &path[..path.len() - 1] {
        let want = (120 - lost) as f64 * y[p as usize - 1] / total;
        let shown = plan.green[p as usize - 1].max(scn.phase_times[p as usize - 1].min_green) as f64;
        assert!(
            (shown - want).abs() <= 1.0
                || plan.green[p as usize - 1] == scn.phase_times[p as usize - 1].min_green,
            "phase {p}: {shown} against {want}"
        );
    }
}
