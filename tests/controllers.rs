//! The timing methods: Webster, fuzzy inference, the real-time search and what
//! controllers may see.

use std::sync::Arc;

use sifrc::control::day::{run_days, Day};
use sifrc::control::estimate::{Estimate, Observation};
use sifrc::control::fuzzy::{Levels, RuleBase};
use sifrc::control::method::{Method, Prediction};
use sifrc::control::policy::{Controller, Proposal};
use sifrc::control::search::model_table;
use sifrc::control::settings::Settings;
use sifrc::engine::batch::{initial_state, Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::*;
use sifrc::engine::plant::run_job;
use sifrc::model::arrivals::{generate_day, DayArrivals};
use sifrc::model::faults::Counts;
use sifrc::model::intersection::ring_plan::RingPlan;
use sifrc::model::intersection::webster::{phase_ratios, webster};
use sifrc::model::intersection::Intersection;
use sifrc::model::scenario::PhaseTiming;
use sifrc::model::scenario::Scenario;
use sifrc::model::signal::period_job;
use sifrc::model::signal::{green_a, two_phase, webster_cycle, Demand};

/// The built-in scenario's two-phase plan of `cycle` with phase A's green `a` (8 s of change
/// intervals).
fn paper(cycle: u32, a: u32) -> RingPlan {
    two_phase(cycle, a, 8)
}

const PAPER: Levels = Levels::PAPER;

/// A complete rule file of `levels` whose green is `f(levels)`.
fn rule_csv_of(levels: Levels, f: impl Fn([usize; 4]) -> f64) -> String {
    let mut s = String::from("# hand-made test rules\nroad1,road2,road3,road4,green_a\n");
    for index in 0..levels.states() {
        let l = levels.state_levels(index);
        s += &format!("{},{},{},{},{}\n", l[0] + 1, l[1] + 1, l[2] + 1, l[3] + 1, f(l));
    }
    s
}

/// A complete 625-row rule file (the paper's levels) whose green is `f(levels)`.
fn rule_csv(f: impl Fn([usize; 4]) -> f64) -> String {
    rule_csv_of(PAPER, f)
}

fn rules(f: impl Fn([usize; 4]) -> f64) -> Arc<RuleBase> {
    Arc::new(RuleBase::parse(&rule_csv(f), "test.csv", 5..=107).unwrap())
}

#[test]
fn webster_against_a_worked_example() {
    // Street 1: 900 veh/h, 50% left, 40% through, 10% right. Lanes: L takes all lefts (0.5);
    // the throughs fill M and R up to the same level, (0.4 + 0.1) / 2 = 0.25 each. Busiest
    // lane 0.5 x 900 = 450 veh/h over 1800 veh/h saturation: y1 = 0.25.
    // Street 3: 600 veh/h, 10/80/10: lanes balance at 1/3, 200 veh/h: y3 = 0.111. y_A = 0.25.
    // Street 2: 540 veh/h, 30/50/20: balance at 1/3 (0.3 < 1/3), 180 veh/h: y2 = 0.1.
    // Street 4: 360 veh/h, 30/50/20: 120 veh/h: y4 = 0.0667. y_B = 0.1.
    let d = |flow, left, through, right| Demand { flow_veh_h: flow, left, through, right };
    let demand =
        [d(900.0, 0.5, 0.4, 0.1), d(540.0, 0.3, 0.5, 0.2), d(600.0, 0.1, 0.8, 0.1), d(360.0, 0.3, 0.5, 0.2)];
    let x = Intersection::paper();
    let y = phase_ratios(&x, &demand, [2.0; 3]);
    let (y_a, y_b) = (y[1].max(y[5]), y[3].max(y[7]));
    assert!((y_a - 0.25).abs() < 1e-12 && (y_b - 0.1).abs() < 1e-12, "{y:?}");
    // Split of C = 120, Y = 4: effective green 112 shared 0.25 : 0.1, phase A 80 s.
    let times = |t: PhaseTiming| x.phase_times(&[t; 2], 5, &[]);
    let paper_times = PhaseTiming { yellow: 4, all_red: 0, start_lost: 0, extension: 0, min_green: 5 };
    assert_eq!(webster(&x, &times(paper_times), &y, 120), Some(two_phase(120, 80, 8)));
    // Lost time in its parts, Y = 4, AR = 2, l1 = 2, e = 1: l = 2 + 6 - 1 = 7 s a phase, so
    // C - L = 106 and g_A = 106 x 0.25 / 0.35 = 75.71; phase A shows g_A + l1 - e = 76.71: 77.
    let parts = PhaseTiming { all_red: 2, start_lost: 2, extension: 1, ..paper_times };
    assert_eq!(parts.lost_time(), 7);
    assert_eq!(webster(&x, &times(parts), &y, 120), Some(two_phase(120, 77, 12)));
    // C0 = (1.5 x 8 + 5) / (1 - 0.35) = 17 / 0.65 = 26.154 s.
    assert!((webster_cycle(8.0, 0.35).unwrap() - 26.153_846).abs() < 1e-5);
    assert_eq!(webster_cycle(8.0, 1.0), None);
}

#[test]
fn memberships_sum_to_one_and_clamp() {
    for n in 2..=Levels::MOST {
        let levels = Levels::new(n).unwrap();
        for k in 0..=350 {
            let d = k as f64 / 100.0;
            let mu = levels.memberships(d);
            assert!((mu.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{n} levels, d = {d}");
            assert!(mu.iter().all(|&m| (0.0..=1.0).contains(&m)));
        }
        assert_eq!(levels.memberships(-1.0), levels.memberships(0.3));
        assert_eq!(levels.memberships(9.0), levels.memberships(2.7));
    }
    assert!(Levels::new(1).is_err() && Levels::new(Levels::MOST + 1).is_err());
}

/// The paper's centres exactly, as the decimals it prints, and any count spread evenly.
#[test]
fn level_centres_run_evenly_from_0_3_to_2_7() {
    assert_eq!((0..5).map(|k| PAPER.centre(k)).collect::<Vec<_>>(), [0.3, 0.9, 1.5, 2.1, 2.7]);
    assert_eq!(PAPER.centres_text(), "0.3 0.9 1.5 2.1 2.7");
    let seven = Levels::new(7).unwrap();
    assert_eq!(seven.centres_text(), "0.3 0.7 1.1 1.5 1.9 2.3 2.7");
    assert_eq!(seven.states(), 2401);
}

#[test]
fn inference_hits_centres_interpolates_between_and_clamps() {
    let g = |l: [usize; 4]| 10.0 + (PAPER.state_index(l) % 90) as f64;
    let rb = rules(g);
    for index in [0, 1, 77, 312, 624] {
        let l = PAPER.state_levels(index);
        assert!((rb.infer(PAPER.state_densities(index)) - g(l)).abs() < 1e-9);
    }
    // Halfway between levels 1 and 2 of road 1 (others at level 3).
    let mid = rb.infer([0.6, 1.5, 1.5, 1.5]);
    assert!((mid - (g([0, 2, 2, 2]) + g([1, 2, 2, 2])) / 2.0).abs() < 1e-9);
    // A quarter of the way between levels 4 and 5 of road 4.
    let q = rb.infer([0.3, 0.3, 0.3, 2.25]);
    assert!((q - (0.75 * g([0, 0, 0, 3]) + 0.25 * g([0, 0, 0, 4]))).abs() < 1e-9);
    assert_eq!(rb.infer([-3.0, 0.3, 0.3, 7.0]), rb.infer([0.3, 0.3, 0.3, 2.7]));
    // Seven levels: the file's highest level says so; halfway between 0.3 and 0.7 of road 1.
    let seven = Levels::new(7).unwrap();
    let g7 = |l: [usize; 4]| 10.0 + (seven.state_index(l) % 90) as f64;
    let rb7 = RuleBase::parse(&rule_csv_of(seven, g7), "test.csv", 5..=107).unwrap();
    assert_eq!((rb7.levels, rb7.rows.len()), (seven, 2401));
    assert!((rb7.infer(seven.state_densities(1000)) - g7(seven.state_levels(1000))).abs() < 1e-9);
    let mid7 = rb7.infer([0.5, 1.5, 1.5, 1.5]);
    assert!((mid7 - (g7([0, 3, 3, 3]) + g7([1, 3, 3, 3])) / 2.0).abs() < 1e-9);
}

/// Honest counts of one period.
fn counts(fir: [u32; 4], exits: [u32; 4]) -> Counts {
    Counts { fir: fir.map(Some), exits: exits.map(Some) }
}

fn observation(history: &[Counts], period: usize) -> Observation<'_> {
    let plans = vec![paper(120, 56); history.len()];
    Observation {
        period,
        history,
        estimate: Estimate::of(&Scenario::builtin(), history, &plans),
        cycle_pos: 60,
        plan_in_progress: paper(120, 56),
        model_seed: 9,
        oracle_next: None,
    }
}

fn run_search(scn: &Scenario, proposal: Proposal) -> (Vec<RingPlan>, usize, RingPlan, Vec<u64>) {
    let Proposal::Search(search) = proposal else { panic!("expected a search") };
    let mut batch = Batch::new(scn.plant_params());
    search.push_jobs(&mut batch);
    let results = CpuBackend::default().run(&batch).unwrap();
    let outcome = search.pick(&results);
    (search.plans.clone(), batch.jobs.len(), outcome.plan, outcome.costs)
}

/// One candidate's total delay over the replications, each run on its own as a single job from
/// the observation's signal (second 60 of a 120-s cycle with a 56-s green).
fn brute_force_delay(scn: &Scenario, reps: &[Vec<Vec<u32>>], plan: RingPlan, horizon: u32) -> u64 {
    reps.iter()
        .map(|rep| {
            let mut batch = Batch::new(scn.plant_params());
            let table = batch.add_table(rep);
            let mut start = initial_state(120);
            start.cycle_pos = 60;
            start.green = paper(120, 56).green;
            let job = period_job(start, &plan, table, horizon);
            run_job(&batch.params, &batch.tables, &batch.entries, &job).total_delay()
        })
        .sum()
}

#[test]
fn realtime_returns_the_true_argmin() {
    let scn = Scenario::builtin();
    let settings = Settings { internal_reps: 3, ..Settings::default() };
    let controller = Controller::new(Method::Realtime, &scn, &settings, None).unwrap();
    let history = [counts([200, 80, 160, 50], [130, 70, 110, 50])];
    let obs = observation(&history, 1);
    let (plans, jobs, plan, delays) = run_search(&scn, controller.propose(&scn, &obs));
    let greens: Vec<u32> = plans.iter().map(green_a).collect();
    assert!(plans.iter().all(|p| p.cycle == 120));
    assert_eq!(greens, (5..=107).collect::<Vec<_>>());
    assert_eq!(jobs, 103 * 3);

    // Brute force: each candidate on its own, job by job, over the same model replications.
    let queues = obs.queues();
    assert_eq!(queues, [70, 10, 50, 0]);
    let predicted = [200.0, 80.0, 160.0, 50.0];
    let reps: Vec<_> = (0..3).map(|r| model_table(&scn, 1, &queues, &predicted, 9, r, 1)).collect();
    let mut best = (u64::MAX, 0);
    for (k, &g) in greens.iter().enumerate() {
        let total = brute_force_delay(&scn, &reps, paper(120, g), 900);
        assert_eq!(delays[k], total, "green {g}");
        if total < best.0 {
            best = (total, g);
        }
    }
    assert_eq!(green_a(&plan), best.1);
}

#[test]
fn fuzzy_real_window_clamps_and_evaluates_what_it_reports() {
    let scn = Scenario::builtin();
    let settings = Settings { internal_reps: 2, ..Settings::default() };
    let history = [counts([180, 76, 146, 50], [180, 76, 146, 50])];
    for (fixed_green, expect) in [(6.0, 5..=11), (106.0, 101..=107), (50.4, 45..=55)] {
        let c = Controller::new(Method::FuzzyReal, &scn, &settings, Some(rules(|_| fixed_green))).unwrap();
        let (plans, jobs, plan, delays) = run_search(&scn, c.propose(&scn, &observation(&history, 1)));
        let greens: Vec<u32> = plans.iter().map(green_a).collect();
        assert_eq!(greens, expect.clone().collect::<Vec<_>>());
        assert_eq!(jobs, greens.len() * 2);
        assert_eq!(delays.len(), greens.len());
        assert!(expect.contains(&green_a(&plan)));
    }
}

/// Arrivals of period `k` moved to other seconds of the same period, lane and movement kept.
fn reshuffle_period(day: &DayArrivals, k: u32, period_s: u32) -> DayArrivals {
    let mut out = day.clone();
    for approach in &mut out.approaches {
        let (from, to) = (k * period_s, (k + 1) * period_s);
        for (n, v) in approach.iter_mut().filter(|v| (from..to).contains(&vehicle_time(**v))).enumerate() {
            // A deterministic, different spread: every vehicle lands at an odd offset.
            *v = retimed(*v, from + (n as u32 * 37 + 11) % period_s);
        }
        approach.sort_by_key(|&v| vehicle_time(v));
    }
    out
}

#[test]
fn controllers_see_counts_not_arrivals() {
    let scn = Scenario::builtin();
    let day = generate_day(&scn, 5);
    let shuffled = reshuffle_period(&day, 1, scn.period_s);
    assert_ne!(day, shuffled);
    for i in 0..APPROACHES {
        assert_eq!(day.count(i, 900, 1800), shuffled.count(i, 900, 1800));
    }
    let rb = rules(|l| 50.0 + 6.0 * (l[0] + l[2]) as f64 - 5.0 * (l[1] + l[3]) as f64);
    for prediction in [Prediction::Persistence, Prediction::Oracle] {
        let settings = Settings { prediction, internal_reps: 2, ..Settings::default() };
        // Every method but field, which replays a recorded timing and sees nothing.
        let controllers: Vec<Controller> = Method::ALL
            .iter()
            .filter(|m| m.by_default())
            .map(|&m| Controller::new(m, &scn, &settings, Some(rb.clone())).unwrap())
            .collect();
        let mut scn2 = scn.clone();
        scn2.periods = 3;
        let run = |d| {
            run_days(
                &scn2,
                &[Day { seed: 5, arrivals: d }],
                &controllers,
                &CpuBackend::default(),
                &[],
                |_, _| Ok(()),
            )
            .unwrap()
        };
        let (a, b) = (run(&day), run(&shuffled));
        for (x, y) in a[0].iter().zip(&b[0]) {
            // Period 1's plan is decided from period 0's counts only; the shuffle inside period 1
            // (same counts) is invisible to it.
            assert_eq!(x.periods[0].plan, y.periods[0].plan, "{}", x.label());
            assert_eq!(x.periods[1].plan, y.periods[1].plan, "{}", x.label());
            assert_ne!(x.periods[1].result, y.periods[1].result, "the plant did see the shuffle");
        }
    }
}

#[test]
fn rule_files_with_defects_are_rejected_with_their_line() {
    let good = rule_csv(|_| 50.0);
    let cases: [(String, &str); 6] = [
        (
            good.lines().filter(|l| !l.starts_with("3,3,3,3,")).collect::<Vec<_>>().join("\n"),
            "1 of the 625 states are missing, the first [3, 3, 3, 3]",
        ),
        (good.replace("1,1,1,2,50\n", "1,1,1,1,50\n"), "test.csv:4: state [1, 1, 1, 1] appears twice"),
        (good.replace("1,1,2,1,50\n", "1,1,2,1,fifty\n"), "test.csv:8: column 5 (green_a)"),
        (
            good.replace("1,1,1,3,50\n", "1,1,1,3,108\n"),
            "test.csv:5: green_a 108 is outside the feasible range 5..=107",
        ),
        (good.replace("1,1,1,4,50\n", "1,1,1,10,50\n"), "test.csv:6: level 10 is not within 1..9"),
        // A level 6 makes it a six-level base, of which 671 states are missing.
        (
            good.replace("1,1,1,4,50\n", "1,1,1,6,50\n"),
            "671 of the 1296 states are missing, the first [1, 1, 1, 4]",
        ),
    ];
    for (text, expect) in cases {
        let err = RuleBase::parse(&text, "test.csv", 5..=107).unwrap_err().to_string();
        assert!(err.contains(expect), "{err:?} should contain {expect:?}");
    }
    assert_eq!(RuleBase::parse(&good, "test.csv", 5..=107).unwrap().rows.len(), PAPER.states());
}

#[test]
fn the_joint_search_returns_the_argmin_over_every_cycle_and_split() {
    let scn = Scenario::builtin();
    let cycles: sifrc::control::settings::Cycles = "60:80:10".parse().unwrap();
    let settings = Settings { internal_reps: 2, cycles, ..Settings::default() };
    let controller = Controller::new(Method::RealtimeCycle, &scn, &settings, None).unwrap();
    let history = [counts([200, 80, 160, 50], [130, 70, 110, 50])];
    let obs = observation(&history, 1);
    let (plans, jobs, plan, delays) = run_search(&scn, controller.propose(&scn, &obs));
    // Every feasible pair: greens 5 ..= C - 2*4 - 5 for each cycle.
    let expect: Vec<RingPlan> =
        [60, 70, 80].iter().flat_map(|&cycle| (5..=cycle - 13).map(move |a| paper(cycle, a))).collect();
    assert_eq!(plans, expect);
    assert_eq!(controller.candidates(&scn), expect.len());
    assert_eq!(jobs, expect.len() * 2);

    // Brute force: each pair on its own over the same replications, one longest cycle (80 s)
    // past the period, so two periods of predicted arrivals.
    let queues = obs.queues();
    let predicted = [200.0, 80.0, 160.0, 50.0];
    let reps: Vec<_> = (0..2).map(|r| model_table(&scn, 1, &queues, &predicted, 9, r, 2)).collect();
    let mut best: Option<(u64, u32, u32, u32, u32)> = None;
    for (k, p) in expect.iter().enumerate() {
        let total = brute_force_delay(&scn, &reps, *p, 900 + 80);
        assert_eq!(delays[k], total, "{p:?}");
        // Ties: nearer the cycle's equal split, then nearer 120 s, then shorter.
        let key = (total, green_a(p).abs_diff((p.cycle - 8) / 2), 120 - p.cycle, p.cycle, green_a(p));
        if best.is_none_or(|b| key < b) {
            best = Some(key);
        }
    }
    let best = best.unwrap();
    assert_eq!((plan.cycle, green_a(&plan)), (best.3, best.4));
}

#[test]
fn fuzzy_real_cycle_carries_the_rule_share_to_every_cycle() {
    let scn = Scenario::builtin();
    let cycles: sifrc::control::settings::Cycles = "60:180:40".parse().unwrap();
    let settings = Settings { internal_reps: 1, cycles, ..Settings::default() };
    let history = [counts([180, 76, 146, 50], [180, 76, 146, 50])];
    // A green of 56 s at 120 s is a share 0.5 of the 112 s of effective green.
    let c = Controller::new(Method::FuzzyRealCycle, &scn, &settings, Some(rules(|_| 56.0))).unwrap();
    let (plans, _, plan, _) = run_search(&scn, c.propose(&scn, &observation(&history, 1)));
    for (cycle, centre) in [(60, 26), (100, 46), (140, 66), (180, 86)] {
        let greens: Vec<u32> = plans.iter().filter(|p| p.cycle == cycle).map(green_a).collect();
        assert_eq!(greens, (centre - 5..=centre + 5).collect::<Vec<_>>(), "cycle {cycle}");
    }
    assert!(plans.contains(&plan));
    let bad = |text: &str| text.parse::<sifrc::control::settings::Cycles>().unwrap_err();
    assert!(bad("60:180").contains("FIRST:LAST:STEP"));
    assert!(bad("180:60:10").contains("FIRST at most LAST"));
    assert!(bad("60:180:0").contains("STEP must be at least 1"));
    // Cycles too short for two minimum greens and two yellows (18 s) are skipped; an error only
    // when none is left.
    let short = Settings { cycles: "10:60:10".parse().unwrap(), ..Settings::default() };
    assert_eq!(short.cycles.runnable(&scn).collect::<Vec<_>>(), [20, 30, 40, 50, 60]);
    let none = Settings { cycles: "10:17:1".parse().unwrap(), ..Settings::default() };
    let lineup = sifrc::control::lineup::Lineup {
        methods: Some(vec![Method::RealtimeCycle]),
        rules: None,
        settings: none,
    };
    let err = lineup.controllers(&scn).err().unwrap().to_string();
    assert!(err.contains("--cycles 10:17:1: no cycle in it holds"), "{err}");
}
