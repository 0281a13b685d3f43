//! The plan methods on a ring-barrier phasing other than the paper's (docs/model.md,
//! "Methods on any phasing"): the protected-left scenario's fixed, Webster and searched
//! plans keep the ring-barrier rules; a search weighs every split of its grid and returns the
//! true argmin; the paper's fuzzy methods refuse it.

use sifrc::control::estimate::{Estimate, Observation};
use sifrc::control::lineup::Lineup;
use sifrc::control::method::Method;
use sifrc::control::policy::{Controller, Proposal};
use sifrc::control::search::model_table;
use sifrc::control::settings::{Cycles, Settings};
use sifrc::engine::batch::{initial_state, Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::plant::run_job;
use sifrc::model::faults::Counts;
use sifrc::model::intersection::ring_plan::{count_splits, RingPlan};
use sifrc::model::scenario::Scenario;
use sifrc::model::signal::period_job;

fn protected() -> Scenario {
    Scenario::parse(include_str!("../configs/abshar-protected.toml"), "protected.toml").unwrap()
}

fn controller(scn: &Scenario, method: Method, settings: &Settings) -> Controller {
    Controller::new(method, scn, settings, None).unwrap()
}

/// Period 1 of the day, after honest counts of period 0, 60 s into a cycle of `plan`.
fn observation<'a>(scn: &Scenario, history: &'a [Counts], plan: RingPlan) -> Observation<'a> {
    Observation {
        period: 1,
        history,
        estimate: Estimate::of(scn, history, &[plan]),
        cycle_pos: 60,
        plan_in_progress: plan,
        model_seed: 4,
        oracle_next: None,
    }
}

#[test]
fn the_schedules_keep_the_ring_barrier_rules_and_serve_the_protected_lefts() {
    let scn = protected();
    let (phasing, times) = (&scn.intersection.phasing, &scn.phase_times);
    for method in [Method::Fixed, Method::Pretimed, Method::Segmented] {
        let c = controller(&scn, method, &Settings::default());
        for k in 0..scn.periods {
            let plan = c.scheduled(k).unwrap();
            assert!(plan.is_feasible(phasing, times), "{method} period {k}: {plan}");
            // The leading lefts (NEMA 1 and 5) get their own green, and the other ring's
            // phases fill the same side.
            assert!(plan.green[0] >= times[0].min_green && plan.green[4] >= times[4].min_green, "{plan}");
        }
    }
    // Fixed: the three phases of ring 1's path share what the change intervals leave.
    let fixed = controller(&scn, Method::Fixed, &Settings::default()).scheduled(0).unwrap();
    assert_eq!(fixed, RingPlan::fixed(phasing, times, 120).unwrap());
    let path = [fixed.green[0], fixed.green[1], fixed.green[3]];
    assert!(path.iter().all(|&g| g.abs_diff(path[0]) <= 2), "{fixed}");
    // Pretimed: Webster's split of the day's flows gives the through phases more than the lefts.
    let pretimed = controller(&scn, Method::Pretimed, &Settings::default()).scheduled(0).unwrap();
    assert!(pretimed.green[1] > pretimed.green[0] && pretimed.green[5] > pretimed.green[4], "{pretimed}");
}

#[test]
fn realtime_weighs_every_split_of_its_grid_and_returns_the_true_argmin() {
    let scn = protected();
    let settings = Settings { internal_reps: 2, candidates: 60, ..Settings::default() };
    let c = controller(&scn, Method::Realtime, &settings);
    let (phasing, times) = (&scn.intersection.phasing, &scn.phase_times);
    // The finest grid within 60 candidates.
    let step = (1..=120).find(|&s| count_splits(phasing, times, 120, s) <= 60).unwrap();
    assert!(step > 1);
    assert_eq!(c.candidates(&scn) as u64, count_splits(phasing, times, 120, step));
    let start = scn.fixed_plan();
    let history = [Counts { fir: [300, 90, 250, 60].map(Some), exits: [260, 90, 230, 60].map(Some) }];
    let obs = observation(&scn, &history, start);
    let Proposal::Search(search) = c.propose(&scn, &obs) else { panic!("realtime searches") };
    assert_eq!(search.plans, scn.splits(120, step));
    assert!(search.plans.iter().all(|p| p.is_feasible(phasing, times)));
    let mut batch = Batch::new(scn.plant_params());
    search.push_jobs(&mut batch);
    let outcome = search.pick(&CpuBackend::default().run(&batch).unwrap());

    // Brute force: each candidate alone, job by job, over the same model replications.
    let predicted = c.predict(&scn, &obs);
    let reps: Vec<_> = (0..2).map(|r| model_table(&scn, 1, &obs.queues(), &predicted, 4, r, 1)).collect();
    let delays: Vec<u64> = search
        .plans
        .iter()
        .map(|plan| {
            reps.iter()
                .map(|rep| {
                    let mut batch = Batch::new(scn.plant_params());
                    let table = batch.add_table(rep);
                    let state = sifrc::engine::layout::PlantState {
                        cycle_pos: 60,
                        green: start.green,
                        ..initial_state(start.cycle)
                    };
                    let job = period_job(state, plan, table, scn.period_s);
                    run_job(&batch.params, &batch.tables, &batch.entries, &job).total_delay()
                })
                .sum()
        })
        .collect();
    assert_eq!(outcome.costs, delays);
    let least = *delays.iter().min().unwrap();
    assert_eq!(delays[search.plans.iter().position(|p| *p == outcome.plan).unwrap()], least);
    assert!(delays.iter().any(|&d| d != least), "the candidates differ");
}

#[test]
fn realtime_cycle_shares_one_grid_over_every_cycle_within_the_budget() {
    let scn = protected();
    let cycles: Cycles = "80:140:30".parse().unwrap();
    let settings = Settings { internal_reps: 1, candidates: 300, cycles, ..Settings::default() };
    let c = controller(&scn, Method::RealtimeCycle, &settings);
    let (phasing, times) = (&scn.intersection.phasing, &scn.phase_times);
    let all = |s: u32| [80, 110, 140].iter().map(|&c| count_splits(phasing, times, c, s)).sum::<u64>();
    let step = (1..=140).find(|&s| all(s) <= 300).unwrap();
    assert_eq!(c.candidates(&scn) as u64, all(step));
    let history = [Counts { fir: [200; 4].map(Some), exits: [200; 4].map(Some) }];
    let Proposal::Search(search) = c.propose(&scn, &observation(&scn, &history, scn.fixed_plan())) else {
        panic!("realtime-cycle searches")
    };
    let expect: Vec<RingPlan> = [80, 110, 140].iter().flat_map(|&c| scn.splits(c, step)).collect();
    assert_eq!(search.plans, expect);
    // --split-step overrides the budget.
    let fine = Settings { split_step: Some(step - 1), ..settings };
    assert_eq!(controller(&scn, Method::RealtimeCycle, &fine).candidates(&scn) as u64, all(step - 1));
}

#[test]
fn the_paper_methods_refuse_another_phasing_and_the_default_lineup_leaves_them_out() {
    let scn = protected();
    let lineup =
        |methods: Option<Vec<Method>>| Lineup { methods, rules: None, settings: Settings::default() };
    for m in [Method::Fuzzy, Method::FuzzyReal, Method::FuzzyRealCycle] {
        let Err(err) = lineup(Some(vec![Method::Fixed, m])).controllers(&scn) else { panic!("{m} ran") };
        let text = err.to_string();
        assert!(text.contains(&format!("method {m} runs on the paper's intersection only")), "{text}");
        assert!(!text.contains('\n'));
    }
    let expect = [
        Method::Fixed,
        Method::Pretimed,
        Method::Segmented,
        Method::Realtime,
        Method::Actuated,
        Method::MaxPressure,
        Method::RealtimeCycle,
    ];
    assert_eq!(lineup(None).methods(&scn), expect);
    let by_default: Vec<Method> = Method::ALL.into_iter().filter(|m| m.by_default()).collect();
    assert_eq!(lineup(None).methods(&Scenario::builtin()), by_default);
    assert!(!by_default.contains(&Method::Field));
}

#[test]
fn actuated_timing_may_be_given_per_phase() {
    // The protected scenario's left arrows get their own minimum and maximum, phase 2 its own
    // maximum, phase 6 a recall; the others keep the scenario's rule.
    let text = include_str!("../configs/abshar-protected.toml").replace(
        "[controllers.actuated]",
        "[controllers.actuated]\nphase_min_green_s = { 1 = 5, 5 = 6 }\nphase_max_green_s = { 1 = 18, 5 = 20, 2 = 50 }\nrecall = [6]",
    );
    let scn = Scenario::parse(&text, "protected.toml").unwrap();
    let (given, base) = (scn.plant_params(), protected().plant_params());
    assert_eq!((given.min_green[0], given.min_green[4]), (5, 6));
    assert_eq!((given.max_green[0], given.max_green[4], given.max_green[1]), (18, 20, 50));
    assert_eq!(given.recall, 1 << 5);
    for q in [3, 5, 7] {
        assert_eq!(
            (given.min_green[q], given.max_green[q]),
            (base.min_green[q], base.max_green[q]),
            "phase {}",
            q + 1
        );
    }
}
