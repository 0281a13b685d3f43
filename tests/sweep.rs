//! Sweeps: day 0 is `compare` (its ATSPM measures included), an interrupted sweep resumes to the same answer, and the
//! statistics are the textbook ones.

mod common;

use common::run_checkpointed;
use sifrc::control::day::{run_days, Day};
use sifrc::control::fuzzy::RuleBase;
use sifrc::control::method::Method;
use sifrc::control::policy::Controller;
use sifrc::control::settings::Settings;
use sifrc::engine::batch::{Backend, Batch};
use sifrc::engine::cpu::CpuBackend;
use sifrc::engine::layout::JobResult;
use sifrc::export::atspm::{day_totals, LoggedDay};
use sifrc::model::arrivals::generate_day;
use sifrc::model::faults::Faults;
use sifrc::model::scenario::Scenario;
use sifrc::model::streams::day_seed;
use sifrc::report::compare::summarize_methods;
use sifrc::report::sweep::statistics;
use sifrc::report::sweep::DayStats;
use sifrc::study::sweep;
use sifrc::study::sweep::SweepSpec;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The first three hours of the built-in day, to keep the tests short.
fn short_scenario() -> Scenario {
    let mut scn = Scenario::builtin();
    scn.periods = 12;
    scn
}

fn controllers(scn: &Scenario) -> Vec<Controller> {
    let rules = Arc::new(
        RuleBase::parse(
            include_str!("../configs/rulebase-abshar.csv"),
            "rules",
            scn.feasible_greens(scn.cycle),
        )
        .unwrap(),
    );
    let settings = Settings { internal_reps: 2, ..Settings::default() };
    let methods = Method::ALL.into_iter().filter(|m| m.by_default());
    methods.map(|m| Controller::new(m, scn, &settings, Some(rules.clone())).unwrap()).collect()
}

/// The CPU backend, counting the jobs it runs.
#[derive(Default)]
struct Counting {
    jobs: AtomicUsize,
}

impl Backend for Counting {
    fn name(&self) -> String {
        "counting cpu".into()
    }
    fn run_into(&self, batch: &Batch, out: &mut Vec<JobResult>) -> sifrc::error::Result<()> {
        self.jobs.fetch_add(batch.jobs.len(), Ordering::Relaxed);
        CpuBackend::default().run_into(batch, out)
    }
}

/// A sweep of `days` days at the scenario's own demand with honest detectors.
fn one_level(scn: &Scenario, seed: u64, days: usize, atspm: bool) -> SweepSpec<'_> {
    SweepSpec { scn, seed, days, scales: vec![1.0], faults: vec![Faults::NONE], atspm }
}

fn strip_time(mut days: Vec<DayStats>) -> Vec<DayStats> {
    days.iter_mut().for_each(|d| d.compute_s = 0.0);
    days
}

#[test]
fn day_zero_of_a_sweep_is_compare_with_the_same_seed() {
    let scn = short_scenario();
    let cs = controllers(&scn);
    let arrivals = generate_day(&scn, 11);
    let runs =
        run_days(&scn, &[Day { seed: 11, arrivals: &arrivals }], &cs, &CpuBackend::default(), &[], |_, _| {
            Ok(())
        })
        .unwrap();
    let compare = summarize_methods(&scn, &runs[0]);

    let spec = one_level(&scn, 11, 3, true);
    let dir = tempfile::tempdir().unwrap();
    let days = run_checkpointed(&spec, &cs, "t", &dir.path().join("c"), false, &CpuBackend::default(), || {})
        .unwrap();
    assert_eq!(days.len(), 3 * cs.len());
    for m in &compare {
        let d0 = days.iter().find(|d| d.day == 0 && d.method == m.method).unwrap();
        assert_eq!(d0.seed, 11);
        assert_eq!(d0.total_delay_veh_h, m.day.total_delay_veh_h, "{:?}", m.method);
        assert_eq!((d0.max_sqs, d0.mean_sqs), (m.day.max_sqs, m.day.mean_sqs));
        assert_eq!(d0.evaluations, m.evaluations_total);
    }
    // Its ATSPM measures are those of compare's event log of the day.
    for (c, run) in cs.iter().zip(&runs[0]) {
        let logged = LoggedDay { run, mode: c.mode(), arrivals: &arrivals, seed: 11 };
        let d0 = days.iter().find(|d| d.day == 0 && d.method == run.method).unwrap();
        assert_eq!(d0.atspm.as_ref(), Some(&day_totals(&scn, &logged, None).unwrap()), "{:?}", run.method);
    }
    // Later days are other days.
    assert_ne!(days.iter().find(|d| d.day == 1).unwrap().total_delay_veh_h, days[0].total_delay_veh_h);
    assert_ne!(day_seed(11, 1), day_seed(12, 0));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_uninterrupted_result() {
    let scn = short_scenario();
    let cs = controllers(&scn);
    let spec = SweepSpec {
        scn: &scn,
        seed: 5,
        days: 5,
        scales: vec![0.9, 1.1],
        faults: vec![Faults::NONE],
        atspm: true,
    };
    let dir = tempfile::tempdir().unwrap();
    let whole =
        run_checkpointed(&spec, &cs, "fp", &dir.path().join("a.jsonl"), false, &CpuBackend::default(), || {})
            .unwrap();

    let ckpt = dir.path().join("b.jsonl");
    let mut periods = 0;
    // Stop in the middle of the second demand level: its first 5 periods are saved.
    let stopped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_checkpointed(&spec, &cs, "fp", &ckpt, false, &CpuBackend::default(), || {
            periods += 1;
            assert!(periods < 12 + 5, "interrupted");
        })
    }));
    assert!(stopped.is_err());
    let saved = std::fs::read_to_string(&ckpt).unwrap();
    assert_eq!(saved.lines().count(), 1 + 12 + 5, "fingerprint + one line per period done");

    let counting = Counting::default();
    let resumed = run_checkpointed(&spec, &cs, "fp", &ckpt, true, &counting, || {}).unwrap();
    assert!(whole.iter().all(|d| d.atspm.is_some()));
    assert_eq!(strip_time(resumed), strip_time(whole));
    // Replayed periods re-run only the plant (one job per day and method), not the searches.
    let first_level_plant_jobs = 12 * 5 * cs.len();
    let jobs = counting.jobs.load(Ordering::Relaxed);
    let whole_counting = Counting::default();
    run_checkpointed(&spec, &cs, "fp", &dir.path().join("c.jsonl"), false, &whole_counting, || {}).unwrap();
    let whole_jobs = whole_counting.jobs.load(Ordering::Relaxed);
    assert!(jobs < whole_jobs / 2 + first_level_plant_jobs, "resumed {jobs} jobs, whole {whole_jobs}");
    let refused = run_checkpointed(&spec, &cs, "other", &ckpt, true, &CpuBackend::default(), || {});
    assert!(refused.unwrap_err().to_string().contains("other settings"));
}

fn stats_row(day: usize, method: Method, delay: f64) -> DayStats {
    DayStats {
        scale: 1.0,
        faults: "none".into(),
        day,
        seed: day as u64,
        method: Some(method),
        total_delay_veh_h: delay,
        avg_delay_s_per_veh: delay,
        max_sqs: 10,
        mean_sqs: 1.0,
        evaluations: 0,
        evaluation_jobs: 0,
        distrusted: 0,
        level_of_service: "A".into(),
        peak_critical_v_c: 0.5,
        compute_s: 0.0,
        measures: Default::default(),
        atspm: None,
    }
}

#[test]
fn paired_differences_use_the_paired_t_interval() {
    // fuzzy-real 10, 20, 30, 40; fixed 12, 21, 33, 44: differences 2, 1, 3, 4, mean 2.5,
    // s = 1.290994, t(3) = 3.182446, half-width = 3.182446 x 1.290994 / 2 = 2.054260.
    let fr = [10.0, 20.0, 30.0, 40.0];
    let fixed = [12.0, 21.0, 33.0, 44.0];
    let mut days: Vec<DayStats> =
        fr.iter().enumerate().map(|(d, &x)| stats_row(d, Method::FuzzyReal, x)).collect();
    days.extend(fixed.iter().enumerate().map(|(d, &x)| stats_row(d, Method::Fixed, x)));
    let stats = statistics(
        &sifrc::model::scenario::Scenario::builtin(),
        &days,
        &[(1.0, "none".into())],
        &[Some(Method::Fixed), Some(Method::FuzzyReal)],
    );
    let diff = stats[0].delay_minus_fuzzy_real_veh_h.as_ref().unwrap();
    assert!((diff.mean - 2.5).abs() < 1e-12);
    assert!((diff.ci95 - 2.054_260).abs() < 1e-5, "{}", diff.ci95);
    // The unpaired interval of fixed's own delays is much wider than the paired one.
    assert!(stats[0].total_delay_veh_h.ci95 > 10.0 * diff.ci95);
    assert!(stats[1].delay_minus_fuzzy_real_veh_h.is_none());
}

#[test]
fn demand_scales_parse() {
    assert_eq!(sweep::parse_scales("0.8:1.2:0.1").unwrap(), vec![0.8, 0.9, 1.0, 1.1, 1.2]);
    assert_eq!(sweep::parse_scales("1").unwrap(), vec![1.0]);
    for bad in ["1:0.5:0.1", "a:b:c", "1:2", "0.5:1:0", "-1"] {
        assert!(sweep::parse_scales(bad).is_err(), "{bad}");
    }
}

/// A method's engineers' measures in a sweep pool all its days: the 95th-percentile queue over
/// every day's cycles together, delay per vehicle over every day's vehicles.
#[test]
fn sweep_measures_pool_every_days_cycles() {
    let scn = short_scenario();
    let cs = controllers(&scn);
    let spec = one_level(&scn, 5, 3, false);
    let dir = tempfile::tempdir().unwrap();
    let days = run_checkpointed(&spec, &cs, "t", &dir.path().join("c"), false, &CpuBackend::default(), || {})
        .unwrap();
    let stats = statistics(&scn, &days, &[(1.0, "none".into())], &[Some(Method::Fixed)]);
    let fixed = cs.iter().find(|c| c.method == Some(Method::Fixed)).unwrap();
    let mut maxima: [Vec<u32>; 4] = Default::default();
    let (mut delay, mut arrived) = ([0.0; 4], [0.0; 4]);
    for d in 0..3 {
        let seed = day_seed(5, d);
        let arrivals = generate_day(&scn, seed);
        let day = sifrc::control::day::run_day(
            &scn,
            Day { seed, arrivals: &arrivals },
            fixed,
            &CpuBackend::default(),
        )
        .unwrap()
        .periods;
        for p in &day {
            for c in p.result.cycle_maxima() {
                (0..4).for_each(|i| maxima[i].push(c[i]));
            }
            for i in 0..4 {
                delay[i] += p.result.approach_delay(i) as f64;
                arrived[i] += p.result.arrived[i] as f64;
            }
        }
    }
    let m = &stats[0].measures;
    assert_eq!(m.cycles, maxima[0].len() as u64);
    for i in 0..4 {
        assert_eq!(
            m.approach_p95_queue_veh[i],
            sifrc::report::measures::percentile(&mut maxima[i], 95.0),
            "approach {i}"
        );
        assert!((m.approach_delay_s_per_veh[i] - delay[i] / arrived[i]).abs() < 1e-9);
    }
}
