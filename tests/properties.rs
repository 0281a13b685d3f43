//! Property tests of the two readers of untrusted input: arbitrary scenario values never panic
//! the validator, and what it accepts is a consistent plan; arbitrary checkpoint records never
//! panic a resumed sweep, and what it accepts replays to finite results.

mod common;

use proptest::prelude::*;
use proptest::strategy::ValueTree;

use common::run_checkpointed;
use sifrc::control::method::Method;
use sifrc::control::policy::Controller;
use sifrc::control::settings::Settings;
use sifrc::engine::cpu::CpuBackend;
use sifrc::model::faults::Faults;
use sifrc::model::scenario::limits::{MAX_ARRIVALS_PER_S, MAX_DAY_S};
use sifrc::model::scenario::Scenario;
use sifrc::study::sweep::SweepSpec;

/// Values that hit the edges of u32 and of the model's bounds as often as the middle.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("1".to_string()),
        Just("4294967295".to_string()),
        Just("2147483648".to_string()),
        Just("-1".to_string()),
        Just("1.5".to_string()),
        (0u64..5000).prop_map(|n| n.to_string()),
        any::<u32>().prop_map(|n| n.to_string()),
    ]
}

fn float() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0.5".to_string()),
        Just("1e300".to_string()),
        (0.0f64..3000.0).prop_map(|x| format!("{x:.3}")),
        (0.0f64..1.0).prop_map(|x| format!("{x:.3}")),
    ]
}

/// Mostly sane values with a few wild ones, so that the validator both accepts and refuses.
fn sane_or(wild: impl Strategy<Value = String>, sane: std::ops::Range<u64>) -> impl Strategy<Value = String> {
    prop_oneof![30 => sane.prop_map(|n| n.to_string()), 1 => wild]
}

/// Turning shares of an approach: a valid split (left + right = 0.5 beside through = 0.5) or
/// anything.
fn shares() -> impl Strategy<Value = (String, String)> {
    prop_oneof![
        20 => (0.0f64..0.5).prop_map(|l| (format!("{l}"), format!("{}", 0.5 - l))),
        1 => (float(), float()),
    ]
}

fn scenario_text() -> impl Strategy<Value = String> {
    let timing = (
        sane_or(number(), 60..3600),
        sane_or(number(), 20..240),
        sane_or(number(), 0..8),
        sane_or(number(), 1..15),
        prop_oneof![20 => Just(None), 1 => number().prop_map(Some)],
    );
    let plant = (
        sane_or(number(), 1..4),
        sane_or(number(), 0..6),
        sane_or(number(), 0..4),
        sane_or(number(), 1..10),
        sane_or(number(), 0..300),
        prop_oneof![30 => (0.0f64..2.0).prop_map(|x| format!("{x:.2}")), 1 => float()],
    );
    let approach = |n: usize| {
        (
            shares(),
            prop::collection::vec(
                prop_oneof![40 => (0.0f64..300.0).prop_map(|x| format!("{x:.1}")), 1 => float()],
                n..=n,
            ),
        )
    };
    let approaches = (1usize..4).prop_flat_map(move |n| {
        prop_oneof![20 => prop::collection::vec(approach(n), 4..=4), 1 => prop::collection::vec(approach(n + 1), 3..=5)]
    });
    (timing, plant, approaches).prop_map(|((period, cycle, yellow, green, periods), p, a)| {
        let mut t = format!("name = \"p\"\nperiod_s = {period}\n");
        if let Some(n) = periods {
            t += &format!("periods = {n}\n");
        }
        t += &format!("segments = [\"06:00\"]\n[signal]\ncycle_s = {cycle}\nyellow_s = {yellow}\nmin_green_s = {green}\n");
        t += &format!(
            "[plant]\nsaturation_headway_s = {}\nleft_gap_s = {}\nsneakers = {}\nvehicle_spacing_m = {}\ndetector_distance_m = {}\n",
            p.0, p.1, p.2, p.3, p.4
        );
        t += &format!("[arrivals]\nheadways = \"poisson\"\ncv = {}\n", p.5);
        for ((left, right), arrivals) in a {
            t += &format!(
                "[[approach]]\nname = \"a\"\nleft = {left}\nright = {right}\nthrough = 0.5\narrivals = [{}]\n",
                arrivals.join(", ")
            );
        }
        t
    })
}

#[test]
fn the_generator_makes_scenarios_the_validator_accepts_and_refuses() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = scenario_text();
    let accepted = (0..400)
        .filter(|_| Scenario::parse(&strategy.new_tree(&mut runner).unwrap().current(), "p.toml").is_ok())
        .count();
    assert!((40..360).contains(&accepted), "{accepted} of 400 accepted");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn the_scenario_validator_never_panics_and_accepts_only_consistent_plans(text in scenario_text()) {
        let Ok(scn) = Scenario::parse(&text, "p.toml") else { return Ok(()) };
        // What it accepts is a plan the plant can run.
        let feasible = scn.feasible_greens(scn.cycle);
        prop_assert!(feasible.start() <= feasible.end());
        prop_assert!(scn.is_feasible(&scn.fixed_plan()));
        prop_assert!(scn.periods >= 1 && scn.day_seconds() <= MAX_DAY_S as u64);
        prop_assert!(scn.saturation_headway.iter().all(|&h| h >= 100) && scn.vehicle_spacing_m >= 1);
        for a in &scn.approaches {
            prop_assert_eq!(a.arrivals.len(), scn.periods);
            for (k, &n) in a.arrivals.iter().enumerate() {
                prop_assert!(n.is_finite() && n >= 0.0 && n <= MAX_ARRIVALS_PER_S * scn.period_s as f64);
                prop_assert!((a.left[k] + a.through[k] + a.right[k] - 1.0).abs() <= 1e-6);
            }
        }
    }
}

/// A decision as a checkpoint holds it, with arbitrary values.
fn decision() -> impl Strategy<Value = serde_json::Value> {
    let cycle = prop_oneof![Just(120u64), Just(0), Just(u32::MAX as u64), 0u64..200];
    let green = prop_oneof![Just(56u64), Just(119), 0u64..130];
    let compute = prop_oneof![Just(0.0f64), Just(-1.0), 0.0f64..10.0];
    (cycle, green, 0u64..120, 0u64..120, compute).prop_map(
        |(cycle, green_a, evaluations, jobs, compute_s)| {
            serde_json::json!({
                "plan": { "cycle": cycle, "green": [0, green_a, 0, 56, 0, green_a, 0, 56] }, "evaluations": evaluations, "jobs": jobs,
                "compute_s": compute_s, "distrusted": [null, null, null, null],
            })
        },
    )
}

fn record() -> impl Strategy<Value = String> {
    (0usize..3, 0usize..4, prop::collection::vec(decision(), 0..6)).prop_map(|(level, period, decisions)| {
        serde_json::json!({ "level": level, "period": period, "decisions": decisions }).to_string()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_resumed_sweep_never_panics_on_an_arbitrary_checkpoint(
        records in prop::collection::vec(record(), 0..4),
        garbage in prop::option::of("[ -~]{0,40}"),
    ) {
        let mut scn = Scenario::builtin();
        scn.periods = 3;
        let settings = Settings { internal_reps: 1, ..Settings::default() };
        let controllers: Vec<Controller> =
            [Method::Fixed, Method::Realtime].iter().map(|&m| Controller::new(m, &scn, &settings, None).unwrap()).collect();
        let spec = SweepSpec { scn: &scn, seed: 1, days: 2, scales: vec![1.0], faults: vec![Faults::NONE], atspm: false };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.jsonl");
        let mut text = "\"fp\"\n".to_string() + &records.join("\n");
        if let Some(g) = garbage {
            text += &format!("\n{g}");
        }
        std::fs::write(&path, text).unwrap();
        // An error is fine; a panic or a result from an impossible plan is not.
        if let Ok(days) = run_checkpointed(&spec, &controllers, "fp", &path, true, &CpuBackend::default(), || {}) {
            prop_assert_eq!(days.len(), 2 * controllers.len());
            prop_assert!(days.iter().all(|d| d.total_delay_veh_h.is_finite() && d.total_delay_veh_h >= 0.0));
        }
    }
}
