//! The plant against the Highway Capacity Manual on cases where the HCM's formulas are exact
//! for the model they assume (a fixed-time signal, uniform arrivals, through traffic only), and
//! the 95th-percentile queue where the queue a red builds is known.

use sifrc::control::day::{run_day, Day};
use sifrc::control::policy::Controller;
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::APPROACHES;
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
    let controller = Controller::constant(scn.balanced_plan(), scn.periods);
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
        let (cycle, green) = (scn.cycle as f64, scn.balanced_plan().green_a as f64);
        let c = 3.0 * 3600.0 / scn.saturation_headway as f64 * green / cycle;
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
    let green = scn.balanced_plan().green_a as f64;
    let hcm = 3.0 * 3600.0 / scn.saturation_headway as f64 * green / scn.cycle as f64;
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
    let xc = critical_v_c(&scn, &day[10]);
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
            let plan = scn.balanced_at(cycle);
            let green = plan.green_a as f64 - 3.0 + 1.0;
            let capacity = 3.0 * 3600.0 / scn.saturation_headway as f64 * green / cycle as f64;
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
