//! The plant on NEMA ring-barrier signals (docs/model.md, "Phasing"): a protected left
//! discharges at the saturation flow whatever opposes it; a protected-permitted left uses its
//! protected interval and then gaps in the opposing stream during its permitted green.

mod common;

use common::{fixed_lane_plant, trace};
use sifrc::engine::batch::{initial_state, Batch};
use sifrc::engine::layout::*;

/// North (approach 1) has an exclusive left lane (its lane L, lefts only under fixed lanes):
/// its throughs run on phase 2, its lefts protected on phase 5, leading phase 6 (south's
/// throughs, south's lefts permitted) in ring 2; east and west run on 4 and 8 after the barrier.
fn params(permitted_too: bool) -> PlantParams {
    let mut p = PlantParams {
        left_gap: 3,
        critical_gap: 0,
        follow_up: [3 * TICKS_PER_S; APPROACHES],
        ..fixed_lane_plant()
    };
    p.carries[lane_index(0, LANE_L)] = movement_bit(LEFT);
    p.sequence = [NO_PHASE; SEQUENCE];
    p.sequence[sequence_index(0, 0, 0)] = 2;
    p.sequence[sequence_index(1, 0, 0)] = 5;
    p.sequence[sequence_index(1, 0, 1)] = 6;
    p.sequence[sequence_index(0, 1, 0)] = 4;
    p.sequence[sequence_index(1, 1, 0)] = 8;
    p.left_protected[0] = phase_bit(5);
    p.left_permitted[0] = if permitted_too { phase_bit(2) } else { 0 };
    p
}

/// Phase 5 shows 20 s, 6 then 30 s, 2 the 58 s of their side; 4 and 8 40 s: a 106-s cycle.
fn greens() -> [u32; PHASES] {
    let mut g = [0; PHASES];
    (g[1], g[4], g[5], g[3], g[7]) = (54 + 4, 20, 30, 40, 40);
    g
}

/// 30 north lefts queued at the start, and `opposing` south throughs.
fn run(permitted_too: bool, opposing: usize, horizon: u32) -> Vec<common::Second> {
    let p = params(permitted_too);
    let mut vehicles = vec![Vec::new(); APPROACHES];
    vehicles[0] = (0..30).map(|_| pack_vehicle(0, 0, LANE_L, LEFT)).collect();
    vehicles[2] = (0..opposing).map(|_| pack_vehicle(0, 2, LANE_M, THROUGH)).collect();
    let mut batch = Batch::new(p);
    let table = batch.add_table(&vehicles);
    let cycle = 4 + 58 + 4 + 40 + 4 - 4;
    let mut state = initial_state(cycle);
    state.green = greens();
    let job = Job {
        table,
        horizon,
        next_cycle: cycle,
        next_green: greens(),
        mode: MODE_PLAN,
        measures: MEASURE_ALL,
        state,
    };
    batch.jobs.push(job);
    trace(&batch, &vehicles, &job)
}

fn lefts_gone(tr: &[common::Second], seconds: std::ops::Range<usize>) -> Vec<usize> {
    seconds.filter(|&t| tr[t].lefts_departed[0] > 0).collect()
}

#[test]
fn a_protected_left_discharges_at_the_saturation_flow_whatever_opposes_it() {
    // Forty opposing throughs queued: a permitted left would find no gap for 80 s.
    let tr = run(false, 40, 106);
    assert_eq!(lefts_gone(&tr, 0..20), (0..20).step_by(2).collect::<Vec<_>>(), "one every 2 s on the arrow");
    assert!(lefts_gone(&tr, 20..106).is_empty(), "a protected-only left waits for its next arrow");
    // Its phase's green and effective green are counted as such.
    assert!(tr[19].stage.green & phase_bit(5) != 0 && tr[20].stage.green & phase_bit(5) == 0);
}

#[test]
fn a_protected_permitted_left_uses_both_its_intervals() {
    // Ten opposing throughs: phase 6 starts at 24 and clears them by 24 + 18.
    let tr = run(true, 10, 106);
    let arrow = lefts_gone(&tr, 0..20);
    assert_eq!(arrow.len(), 10, "the protected interval at the saturation flow");
    let last_opposing = (0..106).rfind(|&t| tr[t].departed[lane_index(2, LANE_M)] > 0).unwrap();
    assert_eq!(last_opposing, 24 + 18);
    // Before phase 6 starts the opposing throughs are on red: the green ball lets lefts go.
    assert_eq!(lefts_gone(&tr, 20..24), [20, 23], "at the follow-up headway, 3 s");
    // Then they wait for the opposing queue to clear and the gap behind its last crossing.
    assert!(lefts_gone(&tr, 24..last_opposing + 4).is_empty());
    let permitted = lefts_gone(&tr, 24..58);
    assert_eq!(permitted, [46, 49, 52, 55], "gaps in the permitted green");
    // Phase 2's change interval: its sneakers.
    assert_eq!(lefts_gone(&tr, 58..62), [58, 59]);
    // Without the permitted interval none go then.
    assert!(lefts_gone(&run(false, 10, 106), 20..106).is_empty());
}
