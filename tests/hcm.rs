//! The plant against the Highway Capacity Manual on cases where the HCM's formulas are exact
//! for the model they assume (a fixed-time signal, uniform arrivals, through traffic only), and
//! the 95th-percentile queue where the queue a red builds is known.

use sifrc::control::day::{run_day, Day};
use sifrc::control::policy::Controller;
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::{APPROACHES, LANE_M};
use sifrc::model::arrivals::generate_day;
use sifrc::model::scenario::{Headways, Scenario};
use sifrc::report::measures::{capacity, critical_v_c, summarize, DaySummary};

/// The built-in intersection with `per_period` uniform arrivals on every approach, `left` of
/// them turning left and the rest going through, under the equal split (56 s greens in the
/// 120 s cycle); its summary and periods.
fn uniform_day(per_period: f64, left: f64) -> (Scenario, DaySummary, Vec<sifrc::control::day::PeriodRecord>) {
    let mut scn = Scenario::builtin();
    scn.headways = Headways::Uniform;
    for a in &mut scn.approaches {
        a.arrivals = vec![per_period; scn.periods];
        a.left = vec![left; scn.periods];
        a.through = vec![1.0 - left; scn.periods];
        a.right = vec![0.0; scn.periods];
    }
    let arrivals = generate_day(&scn, 1);
    let controller = Controller::constant(scn.fixed_plan(), scn.periods);
    let day = run_day(&scn, Day { seed: 1, arrivals: &arrivals }, &controller, &CpuBackend::default())
        .unwrap()
        .periods;
    (scn.clone(), summarize(&scn, &day), day)
}

fn uniform_through(per_period: f64) -> (Scenario, DaySummary, Vec<sifrc::control::day::PeriodRecord>) {
    uniform_day(per_period, 0.0)
}

/// HCM uniform delay d1 = 0.5 C (1 - g/C)^2 / (1 - min(1, X) g/C).
fn hcm_d1(cycle: f64, green: f64, x: f64) -> f64 {
    let g_c = green / cycle;
    0.5 * cycle * (1.0 - g_c).powi(2) / (1.0 - x.min(1.0) * g_c)
}

#[test]
fn uniform_delay_agrees_with_hcm_d1_when_undersaturated() {
    // 900 veh/h an approach against 3 x 1800 x 56/120 = 2520 veh/h: X = 0.357.
    for per_period in [150.0, 225.0, 375.0] {
        let (scn, s, _) = uniform_through(per_period);
        let flow = per_period * 3600.0 / scn.period_s as f64;
        let (cycle, green) = (scn.cycle as f64, scn.fixed_plan().green[1] as f64);
        let c = 3.0 * 3600.0 / scn.lane_headways_s()[LANE_M] * green / cycle;
        let x = flow / c;
        assert!(x < 0.8, "undersaturated: X = {x}");
        let d1 = hcm_d1(cycle, green, x);
        for i in 0..APPROACHES {
            let d = s.measures.approach_delay_s_per_veh[i];
            // The plant counts whole seconds in queue and splits the queue over three lanes
            // (one of which may hold a vehicle more); d1 is for one fluid queue.
            println!("X = {x:.3}: approach {} {d:.2} s/veh, HCM d1 {d1:.2}", i + 1);
            assert!(
                (d - d1).abs() <= 0.05 * d1,
                "approach {}: {d:.2} s/veh against d1 = {d1:.2} (X = {x:.3})",
                i + 1
            );
        }
    }
}

#[test]
fn capacity_is_what_a_saturated_approach_discharges() {
    // Three arrivals a second on every approach: every lane always queued.
    let (scn, s, day) = uniform_through(2700.0);
    let green = scn.fixed_plan().green[1] as f64;
    let hcm = 3.0 * 3600.0 / scn.lane_headways_s()[LANE_M] * green / scn.cycle as f64;
    for i in 0..APPROACHES {
        assert_eq!(s.measures.approach_hcm_capacity_veh_h[i], hcm, "approach {}", i + 1);
        // No left-turners, so no sneakers: the plant's capacity is the HCM's.
        assert_eq!(s.measures.approach_capacity_veh_h[i], hcm);
        assert!(s.measures.approach_v_c[i] > 3.0, "oversaturated: {}", s.measures.approach_v_c[i]);
    }
    // Each full period (7.5 cycles, whole greens of 56 s: 28 departures a lane) discharges
    // the capacity; a period's edge may cut a green, so the day is compared as a whole.
    let departed: u64 = day.iter().map(|p| p.result.departed[0] as u64).sum();
    let capacity_day: f64 = day.iter().enumerate().map(|(k, p)| capacity(&scn, k, p, 0).plant).sum();
    assert!((departed as f64 - capacity_day).abs() <= 3.0, "departed {departed}, capacity {capacity_day}");
    // Xc: two phases each at flow ratio 1 (or more): C/(C - L) times their sum.
    let xc = critical_v_c(&scn, 10, &day[10]);
    let y = 2.0 * 2700.0 / (3.0 * 900.0 / 2.0);
    assert!((xc - y * 120.0 / 112.0).abs() < 1e-9, "Xc = {xc}");
}

#[test]
fn the_95th_percentile_queue_is_the_queue_a_red_builds() {
    // Uniform through traffic of 0.25 veh/s on every approach under 56/56 s greens: each red of
    // phase A (yellow, B's green, B's yellow: 64 s) builds 16 vehicles, which the 3 lanes clear
    // within the green; so every cycle's largest queue, and its 95th percentile, is 16 (the
    // 1-s grid may make it 15 or 17).
    let (_, s, _) = uniform_through(225.0);
    let m = &s.measures;
    assert_eq!(m.cycles, 57_600 / 120, "the day is 480 whole cycles, the last ending with it");
    for i in 0..APPROACHES {
        assert!(
            (15..=17).contains(&m.approach_p95_queue_veh[i]),
            "approach {i}: {:?}",
            m.approach_p95_queue_veh
        );
        assert_eq!(m.approach_p95_queue_m[i], m.approach_p95_queue_veh[i] as f64 / 3.0 * 7.0);
        assert_eq!(
            m.approach_level_of_service[i],
            sifrc::report::measures::level_of_service(m.approach_delay_s_per_veh[i])
        );
    }
}

#[test]
fn capacity_charges_the_lefts_that_block_their_lane() {
    // Every approach saturated, a fifth of it turning left: the opposing queue never clears,
    // so a left-turner at the head of lane L waits all green and goes as a sneaker; the
    // plant's capacity is what the approach discharges, well under the HCM's unreduced one.
    let (scn, _, day) = uniform_day(2700.0, 0.2);
    for i in 0..APPROACHES {
        let departed: f64 = day.iter().map(|p| p.result.departed[i] as f64).sum();
        let caps: Vec<_> = day.iter().enumerate().map(|(k, p)| capacity(&scn, k, p, i)).collect();
        let plant: f64 = caps.iter().map(|c| c.plant).sum();
        let hcm: f64 = caps.iter().map(|c| c.hcm).sum();
        println!("approach {}: departed {departed}, plant capacity {plant:.1}, HCM {hcm:.1}", i + 1);
        assert!((departed - plant).abs() <= 3.0, "approach {}: departed {departed}, capacity {plant}", i + 1);
        assert!(plant < 0.8 * hcm, "approach {}: {plant} against the HCM's {hcm}", i + 1);
    }
}

/// HCM incremental delay d2 = 900 T [(X - 1) + sqrt((X - 1)^2 + 8 k I X / (c T))], s/veh,
/// for an analysis period of T hours and a lane group of capacity c veh/h.
fn hcm_d2(x: f64, capacity: f64, t: f64, k: f64, i: f64) -> f64 {
    900.0 * t * ((x - 1.0) + ((x - 1.0).powi(2) + 8.0 * k * i * x / (capacity * t)).sqrt())
}

/// The plant's delay against the HCM's d1 + d2 (T = 0.25 h, k = 0.5 for a pretimed signal,
/// I = 1 for isolated Poisson arrivals) on a grid of cycles, with the lost time in its parts
/// (Y = 4 s, AR = 2 s, l1 = 3 s, e = 1 s: the effective green g = G - l1 + e is 2 s short of
/// the green shown) and
/// through traffic at X = 0.7 and 0.9 of the effective green's capacity. Three seeded days of
/// constant Poisson demand per case. Tolerance: the plant's delay must exceed d1 (random
/// arrivals only add delay) and stay within 15 % under d1 + d2. Under, because the HCM's d2
/// treats the lane group as one queue fed at random, where the plant's through vehicles join
/// the shortest of the three lanes, which pools their random overflow; on this grid it sits
/// 4-12 % under (the printed ratios).
#[test]
fn random_delay_agrees_with_hcm_d1_plus_d2_on_a_grid_of_cycles() {
    for x in [0.7, 0.9] {
        for cycle in (40..=160).step_by(20) {
            let mut scn = Scenario::builtin();
            scn.headways = Headways::Poisson;
            scn.cycle = cycle;
            for p in &mut scn.phases {
                (p.yellow, p.all_red, p.start_lost, p.extension) = (4, 2, 3, 1);
            }
            let plan = scn.fixed_at(cycle);
            let green = plan.green[1] as f64 - 3.0 + 1.0;
            let capacity = 3.0 * 3600.0 / scn.lane_headways_s()[LANE_M] * green / cycle as f64;
            let per_period = x * capacity * scn.period_s as f64 / 3600.0;
            for a in &mut scn.approaches {
                a.arrivals = vec![per_period; scn.periods];
                (a.left, a.through, a.right) =
                    (vec![0.0; scn.periods], vec![1.0; scn.periods], vec![0.0; scn.periods]);
            }
            let delay: f64 = (1..=3)
                .map(|seed| {
                    let arrivals = generate_day(&scn, seed);
                    let controller = Controller::constant(plan, scn.periods);
                    let day =
                        run_day(&scn, Day { seed, arrivals: &arrivals }, &controller, &CpuBackend::default());
                    let s = summarize(&scn, &day.unwrap().periods);
                    s.measures.approach_delay_s_per_veh.iter().sum::<f64>() / APPROACHES as f64
                })
                .sum::<f64>()
                / 3.0;
            let d1 = hcm_d1(cycle as f64, green, x);
            let hcm = d1 + hcm_d2(x, capacity, 0.25, 0.5, 1.0);
            println!(
                "X = {x}, C = {cycle} s: plant {delay:.2} s/veh, d1 {d1:.2}, d1 + d2 {hcm:.2}, ratio {:.3}",
                delay / hcm
            );
            assert!(
                delay > d1 && delay <= hcm && delay >= 0.85 * hcm,
                "X = {x}, C = {cycle} s: {delay:.2} against {d1:.2}..{hcm:.2}"
            );
        }
    }
}

/// The HCM's permitted left-turn saturation flow in the filter period (Chapter 31's gap
/// acceptance through a Poisson opposing stream of `opposing` veh/h): v e^(-v t_c / 3600) /
/// (1 - e^(-v t_f / 3600)), veh/h.
fn hcm_filter_flow(opposing: f64, critical: f64, follow_up: f64) -> f64 {
    opposing * (-opposing * critical / 3600.0).exp() / (1.0 - (-opposing * follow_up / 3600.0).exp())
}

/// The scenario of the permitted-left capacity cases: approach 1 all left-turners, always
/// queued (lane L is an exclusive left lane); approach 3 through traffic, Poisson, `opposing`
/// veh/h over its three lanes; the other two empty; the paper's equal split (56 s greens, the
/// yellow holds the lost time), two sneakers and no extra gap after an opposing crossing
/// (`left_gap_s = 0`), gaps of `critical` and `follow_up` s on the plant's grid.
fn permitted_left_case(opposing: f64, critical: u32, follow_up: u32) -> Scenario {
    let mut scn = Scenario::builtin();
    scn.headways = Headways::Poisson;
    (scn.lane_choice, scn.left_gap, scn.critical_gap, scn.follow_up, scn.sneakers) =
        (sifrc::model::scenario::LaneChoice::Shortest, 0, critical, follow_up, 2);
    let per_hour = scn.period_s as f64 / 3600.0;
    for (i, a) in scn.approaches.iter_mut().enumerate() {
        let (flow, left) = match i {
            0 => (1500.0 * per_hour, 1.0),
            2 => (opposing * per_hour, 0.0),
            _ => (0.0, 0.0),
        };
        a.arrivals = vec![flow; scn.periods];
        (a.left, a.through, a.right) =
            (vec![left; scn.periods], vec![1.0 - left; scn.periods], vec![0.0; scn.periods]);
    }
    scn
}

/// The left-turners approach 1 discharged, veh/h, over three seeded days.
fn plant_left_capacity(scn: &Scenario) -> f64 {
    let plan = scn.fixed_plan();
    let lefts: f64 = (1..=3)
        .map(|seed| {
            let arrivals = generate_day(scn, seed);
            let controller = Controller::constant(plan, scn.periods);
            let day = run_day(scn, Day { seed, arrivals: &arrivals }, &controller, &CpuBackend::default());
            day.unwrap().periods.iter().map(|p| p.result.departed[0] as f64).sum::<f64>()
        })
        .sum::<f64>()
        / 3.0;
    lefts / (scn.periods as f64 * scn.period_s as f64 / 3600.0)
}

/// The HCM's permitted-left capacity, veh/h: the filter flow over the unsaturated part of the
/// green, g_u = g - g_s (g_s = v r / (s - v): the time an opposing lane of flow v takes to
/// discharge the queue its red r built), plus the sneakers, two a cycle.
fn hcm_left_capacity(scn: &Scenario, opposing: f64, critical: f64, follow_up: f64) -> f64 {
    let plan = scn.fixed_plan();
    let (cycle, green) = (plan.cycle as f64, plan.green[1] as f64);
    let lane = opposing / 3.0 / 3600.0;
    let queue_service = lane * (cycle - green) / (1.0 / scn.lane_headways_s()[LANE_M] - lane);
    hcm_filter_flow(opposing, critical, follow_up) * (green - queue_service) / cycle + 2.0 * 3600.0 / cycle
}

/// The permitted-left capacity against the HCM's model of it (filter flow plus sneakers) on a
/// grid of opposing flows. On the 1-s grid a left-turner goes at second t when no opposing
/// vehicle arrives in t..t+c-1 and follows the one before it by f; with Poisson arrivals in
/// whole seconds that is the HCM's gap acceptance with t_c = c + 0.5 s and t_f = f (the
/// chance of an empty second is e^-v, of a busy one 1 - e^-v ~ v e^-v/2), which the plant must
/// match within 7 %. Under 2 % up to 600 veh/h; the plant falls below as the opposing flow
/// grows because g_s is the HCM's mean service of one lane's red queue, where the plant's
/// left-turner waits for the last of three random opposing queues to clear. The HCM's own
/// t_c = 4.5 s is `critical_gap_s = 4`, and its t_f = 2.5 s lies between the grid's 2 and 3 s,
/// so the HCM's capacity must lie between the plant's with those two follow-ups.
#[test]
fn permitted_left_capacity_agrees_with_hcm_filter_flow_plus_sneakers() {
    for opposing in [200.0, 400.0, 600.0, 900.0, 1200.0] {
        let mut plant = Vec::new();
        for (c, f) in [(4, 2), (4, 3), (5, 3)] {
            let scn = permitted_left_case(opposing, c, f);
            let (ours, hcm) =
                (plant_left_capacity(&scn), hcm_left_capacity(&scn, opposing, c as f64 + 0.5, f as f64));
            println!("v_o = {opposing} veh/h, c = {c} s, f = {f} s: plant {ours:.0} veh/h, HCM {hcm:.0}, ratio {:.3}", ours / hcm);
            assert!(
                (ours / hcm - 1.0).abs() <= 0.07,
                "v_o = {opposing}, c = {c}, f = {f}: {ours:.0} against {hcm:.0}"
            );
            plant.push(ours);
        }
        let hcm = hcm_left_capacity(&permitted_left_case(opposing, 4, 2), opposing, 4.5, 2.5);
        println!("v_o = {opposing} veh/h: the HCM's t_c = 4.5 s, t_f = 2.5 s: {hcm:.0} veh/h");
        assert!(
            plant[1] < hcm && hcm < plant[0],
            "v_o = {opposing}: {hcm:.0} outside {:.0}..{:.0}",
            plant[1],
            plant[0]
        );
    }
}

#[test]
fn the_critical_v_c_of_a_protected_intersection_follows_its_critical_path() {
    // The protected scenario: north and south send their lefts to their bays (phases 5 and 1)
    // and their throughs and rights to three lanes (phases 2 and 6); east and west run one
    // phase each (4 and 8). Y is the larger ring's sum on each side of the barrier.
    let scn = Scenario::parse(include_str!("../configs/abshar-protected.toml"), "protected.toml").unwrap();
    let arrivals = generate_day(&scn, 1);
    let controller = Controller::constant(scn.fixed_plan(), scn.periods);
    let day = run_day(&scn, Day { seed: 1, arrivals: &arrivals }, &controller, &CpuBackend::default())
        .unwrap()
        .periods;
    let [l, m, r] = scn.lane_headways_s().map(|h| 1.0 / h);
    let k = 48;
    let (p, period) = (&day[k].result, scn.period_s as f64);
    let a = |i: usize| (p.arrived[i] as f64, &scn.approaches[i]);
    let bay = |i: usize| a(i).0 * a(i).1.left[k] / (period * l);
    let through = |i: usize| a(i).0 * (a(i).1.through[k] + a(i).1.right[k]) / (period * (2.0 * m + r));
    // East and west: their three shared lanes, every vehicle.
    let minor = |i: usize| a(i).0 / (period * (l + m + r));
    let side_1 = f64::max(bay(2) + through(0), bay(0) + through(2));
    let ring = if bay(2) + through(0) >= bay(0) + through(2) { [1, 2] } else { [5, 6] };
    let (ring_b, y_b) = if minor(1) >= minor(3) { (4, minor(1)) } else { (8, minor(3)) };
    let effective: u32 = ring.iter().chain([&ring_b]).map(|&q| p.effective_green[q - 1]).sum();
    let xc = (side_1 + y_b) * period / effective as f64;
    let got = critical_v_c(&scn, k, &day[k]);
    assert!((got - xc).abs() < 1e-9 * xc, "Xc {got} against {xc}");
    assert!(xc > 0.3 && xc < 3.0, "{xc}");
}
