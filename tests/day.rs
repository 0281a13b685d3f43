//! A day as a sequence of period jobs: carry-over and reproducibility.

use sifrc::control::day::{run_day, Day, PeriodRecord};
use sifrc::control::method::Method;
use sifrc::control::policy::Controller;
use sifrc::control::settings::Settings;
use sifrc::engine::batch::{initial_state, Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::*;
use sifrc::model::arrivals::generate_day;
use sifrc::model::intersection::ring_plan::RingPlan;
use sifrc::model::scenario::{Headways, LaneChoice, Scenario};
use sifrc::model::signal::{green_a, in_progress, period_job};

fn fixed_day(
    scn: &Scenario,
    arrivals: &sifrc::model::arrivals::DayArrivals,
    plan: RingPlan,
) -> Vec<PeriodRecord> {
    let controller = Controller::constant(plan, scn.periods);
    run_day(scn, Day { seed: 0, arrivals }, &controller, &CpuBackend::default()).unwrap().periods
}

#[test]
fn period_jobs_chain_exactly_like_one_long_job() {
    for lane_choice in [LaneChoice::Fixed, LaneChoice::Shortest] {
        for (method, mode) in [
            (None, MODE_PLAN),
            (Some(Method::Actuated), MODE_ACTUATED),
            (Some(Method::MaxPressure), MODE_MAX_PRESSURE),
        ] {
            let scn = Scenario { lane_choice, ..Scenario::builtin() };
            let arrivals = generate_day(&scn, 7);
            let plan = scn.check_green(50).unwrap();
            let controller = match method {
                None => Controller::constant(plan, scn.periods),
                Some(m) => Controller::new(m, &scn, &Settings::default(), None).unwrap(),
            };
            let periods =
                run_day(&scn, Day { seed: 0, arrivals: &arrivals }, &controller, &CpuBackend::default())
                    .unwrap()
                    .periods;
            let plan = periods[0].plan;
            let what = format!("{lane_choice:?}, mode {mode}");
            // Queues really do carry over: some boundary has vehicles waiting, lefts among them.
            assert!(periods.iter().any(|p| p.result.end.queue.iter().sum::<u32>() > 20), "{what}");
            assert!(periods.iter().any(|p| p.result.end.lefts.iter().sum::<u32>() > 0), "{what}");

            let day_s = scn.day_seconds() as u32;
            let mut batch = Batch::new(scn.plant_params());
            let table = batch.add_table(&arrivals.windows(0, day_s));
            let job = period_job(initial_state(plan.cycle), &plan, table, day_s);
            batch.jobs.push(Job { mode, ..job });
            let whole = CpuBackend::default().run(&batch).unwrap()[0];

            let last = periods.last().unwrap().result;
            assert_eq!(whole.end, last.end, "{what}: end state");
            for l in 0..LANES {
                let sum: u32 = periods.iter().map(|p| p.result.delay[l]).sum();
                assert_eq!(whole.delay[l], sum, "{what}: delay of lane {l}");
            }
            for i in 0..APPROACHES {
                let arrived: u32 = periods.iter().map(|p| p.result.arrived[i]).sum();
                let departed: u32 = periods.iter().map(|p| p.result.departed[i]).sum();
                let max_queue = periods.iter().map(|p| p.result.max_queue[i]).max().unwrap();
                let critical: u32 = periods.iter().map(|p| p.result.critical[i]).sum();
                assert_eq!((whole.arrived[i], whole.departed[i]), (arrived, departed));
                assert_eq!((whole.max_queue[i], whole.critical[i]), (max_queue, critical));
            }
            assert_eq!(whole.max_sqs, periods.iter().map(|p| p.result.max_sqs).max().unwrap());
            // Cycles spanning a boundary are recorded whole, by the period in which they end.
            assert_eq!(whole.cycles, periods.iter().map(|p| p.result.cycles).sum::<u32>(), "{what}");
            let cycles: Vec<_> = periods.iter().flat_map(|p| p.result.cycle_maxima()).collect();
            assert_eq!(whole.cycle_maxima().collect::<Vec<_>>(), cycles[..CYCLE_SLOTS], "{what}");
            let green =
                periods.iter().fold([0; PHASES], |g, p| std::array::from_fn(|k| g[k] + p.result.green[k]));
            assert_eq!(whole.green, green, "{what}");
        }
    }
}

#[test]
fn a_new_plan_waits_for_the_next_cycle() {
    let scn = Scenario::builtin();
    let arrivals = generate_day(&scn, 1);
    let (a, b) = (scn.check_green(30).unwrap(), scn.check_green(80).unwrap());
    let mut plans = vec![b; scn.periods];
    plans[0] = a;
    let controller = Controller::schedule(plans);
    let day = run_day(&scn, Day { seed: 1, arrivals: &arrivals }, &controller, &CpuBackend::default())
        .unwrap()
        .periods;
    // 900 s = 7.5 cycles: period 1 starts mid-cycle, finishing period 0's plan first.
    assert_eq!(day[0].result.end.cycle_pos, 60);
    assert_eq!(green_a(&in_progress(&day[0].result.end)), 30);
    assert_eq!(green_a(&in_progress(&day[1].result.end)), 80);
}

#[test]
fn the_same_seed_gives_the_same_day_and_another_seed_another() {
    for headways in [Headways::Normal, Headways::Poisson, Headways::Uniform] {
        let mut scn = Scenario::builtin();
        scn.headways = headways;
        let a = generate_day(&scn, 42);
        assert_eq!(a, generate_day(&scn, 42));
        if headways != Headways::Uniform {
            assert_ne!(a, generate_day(&scn, 43));
        }
        let plan = scn.fixed_plan();
        let run = |d| fixed_day(&scn, d, plan);
        let (x, y) = (run(&a), run(&a));
        assert!(x.iter().zip(&y).all(|(p, q)| p.result == q.result));
    }
}

#[test]
fn generated_counts_follow_the_scenario() {
    let scn = Scenario::builtin();
    let day = generate_day(&scn, 3);
    for (i, a) in scn.approaches.iter().enumerate() {
        let expected: f64 = a.arrivals.iter().sum();
        let got = day.count(i, 0, scn.day_seconds() as u32) as f64;
        // Normal headways redrawn when not positive run slightly long: allow a few percent.
        assert!((got - expected).abs() / expected < 0.05, "approach {i}: {got} vs {expected}");
    }
}
