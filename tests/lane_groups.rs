//! Oracle tests of the plant's lane groups and bays (docs/model.md, "Lane groups and bays"):
//! a group of n lanes discharges n lanes' saturation flow; a full bay holds the through lane
//! behind its entrance; a through queue longer than the bay keeps the bay's vehicles out.

mod common;

use common::{fixed_lane_plant, one_job, trace};
use sifrc::engine::layout::*;
use sifrc::model::intersection::plant_lanes::group_headway;

/// The built-in intersection whose north approach (1) has an exclusive left lane in a bay of
/// `bay` vehicles beside its one through lane, whose storage it takes as its entrance.
fn bay(bay: u32) -> PlantParams {
    let mut p = PlantParams {
        left_gap: 0,
        critical_gap: 0,
        follow_up: [2 * TICKS_PER_S; APPROACHES],
        ..fixed_lane_plant()
    };
    let l = lane_index(0, LANE_L);
    (p.carries[l], p.storage[l], p.beside[l], p.entrance[l]) = (movement_bit(LEFT), bay, LANE_M as u32, bay);
    p
}

/// North's lefts and throughs (second, movement), each in its group, in a 120-s cycle whose
/// side 1 (phase 2, north's) shows green from second 58 of the job (it starts on side 2).
fn north(p: PlantParams, vehicles: &[(u32, u32)], horizon: u32) -> Vec<common::Second> {
    let lane = |m: u32| if m == LEFT { LANE_L } else { LANE_M };
    let v: Vec<(usize, usize, u32, u32)> = vehicles.iter().map(|&(t, m)| (0, lane(m), t, m)).collect();
    let (mut batch, table, mut job) = one_job(p, &v, 120, 58, horizon);
    job.state.cycle_pos = 58 + 4;
    batch.jobs[0] = job;
    trace(&batch, &table, &job)
}

#[test]
fn a_group_of_four_through_lanes_discharges_four_lanes_saturation_flow() {
    let mut p = fixed_lane_plant();
    let m = lane_index(0, LANE_M);
    p.lanes[m] = 4;
    p.saturation_headway[m] = group_headway(2 * TICKS_PER_S, 4);
    let v: Vec<(usize, usize, u32, u32)> = (0..100).map(|_| (0, LANE_M, 0, THROUGH)).collect();
    let (batch, table, job) = one_job(p, &v, 120, 58, 60);
    let tr = trace(&batch, &table, &job);
    // Four lanes at 2 s: two vehicles a second, one a lane every other second (the group's
    // clock starts with the green, so its first second lets one go).
    let departed: Vec<u32> = tr.iter().map(|s| s.departed[m]).collect();
    assert!(departed[1..50].iter().all(|&n| n == 2), "{departed:?}");
    assert_eq!((departed[0], departed[50], tr[50].queue[m]), (1, 1, 0));
}

#[test]
fn a_full_bay_holds_the_through_lane_behind_its_entrance() {
    // Four lefts for a bay of three, then two throughs, all on red.
    let vehicles = [(0, LEFT), (1, LEFT), (2, LEFT), (3, LEFT), (4, THROUGH), (5, THROUGH)];
    let tr = north(bay(3), &vehicles, 80);
    let (l, m) = (lane_index(0, LANE_L), lane_index(0, LANE_M));
    assert_eq!(
        (tr[10].queue[l], tr[10].queue[m], tr[10].end.entry[0]),
        (3, 0, 3),
        "the fourth left and the throughs wait"
    );
    // On green the bay discharges, the left at the entrance moves in and the throughs reach
    // their lane and go.
    let through_first = (0..80).find(|&t| tr[t].departed[m] > 0).expect("the throughs go");
    let left_in = (10..80).find(|&t| tr[t].end.entry[0] < 3).unwrap();
    assert!(left_in >= 58 && through_first >= left_in, "{left_in} {through_first}");
}

#[test]
fn a_through_queue_longer_than_the_bay_covers_its_entrance() {
    // Five throughs queue past a 3-vehicle bay's entrance; a left then waits behind them.
    let mut vehicles: Vec<(u32, u32)> = (0..5).map(|t| (t, THROUGH)).collect();
    vehicles.extend([(5, LEFT), (6, THROUGH)]);
    let tr = north(bay(3), &vehicles, 80);
    let (l, m) = (lane_index(0, LANE_L), lane_index(0, LANE_M));
    assert_eq!((tr[10].queue[l], tr[10].queue[m], tr[10].end.entry[0]), (0, 5, 2));
    // The left reaches the bay in the first second that starts with the through queue down to
    // the bay's length (a second's queue after departures is the next one's start).
    let left_in = (0..80).find(|&t| tr[t].joined[l] > 0).unwrap();
    assert!(tr[left_in - 1].queue[m] <= 3 && tr[left_in - 2].queue[m] > 3, "second {left_in}");
    // Without the bay (lane L the approach's length) it goes at once.
    let mut open = bay(3);
    (open.storage[l], open.entrance[l]) = (UNBOUNDED, UNBOUNDED);
    assert_eq!(north(open, &vehicles, 10)[5].queue[l], 1);
}

/// Where lanes are drawn on arrival (`lane_choice = "fixed"`), a vehicle's group is one that
/// carries its movement: the protected scenario's left bays take its lefts only, and its
/// throughs spread over the through lanes by their water-filled shares.
#[test]
fn lanes_drawn_on_arrival_keep_each_group_to_its_movements() {
    let text = include_str!("../configs/abshar-protected.toml")
        .replace("lane_choice = \"shortest\"", "lane_choice = \"fixed\"");
    let scn = sifrc::model::scenario::Scenario::parse(&text, "fixed.toml").unwrap();
    let day = sifrc::model::arrivals::generate_day(&scn, 3);
    let params = scn.plant_params();
    for (i, vehicles) in day.approaches.iter().enumerate() {
        let mut per_group = [0u32; LANES_PER_APPROACH];
        for &v in vehicles {
            let l = lane_index(i, vehicle_lane(v));
            assert!(params.carries[l] & movement_bit(vehicle_movement(v)) != 0, "approach {i}: {v:#x}");
            per_group[vehicle_lane(v)] += (vehicle_movement(v) == THROUGH) as u32;
        }
        // North and south (bays): no through in L, the rest spread over M's two lanes and R.
        if params.carries[lane_index(i, LANE_L)] == movement_bit(LEFT) {
            assert_eq!(per_group[LANE_L], 0);
            let (m, r) = (per_group[LANE_M] as f64, per_group[LANE_R] as f64);
            assert!(m > 1.5 * r && r > 0.0, "approach {i}: {per_group:?}");
        }
    }
}
