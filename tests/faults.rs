//! Faulty detectors: what is injected into the controllers' counts, how the controllers see
//! through it, and that the plant never sees any of it.

use sifrc::control::day::{run_days, Day};
use sifrc::control::estimate::{DataFault, Estimate};
use sifrc::control::method::Method;
use sifrc::control::policy::Controller;
use sifrc::control::settings::Settings;
use sifrc::engine::cpu::CpuBackend;
use sifrc::model::arrivals::generate_day;
use sifrc::model::faults::{Counters, Counts, Faults};
use sifrc::model::scenario::Scenario;

fn faults(spec: &str) -> Faults {
    Faults::parse(spec).unwrap()
}

fn reports(f: Faults, periods: usize) -> Vec<Counts> {
    let mut d = Counters::new(f, 7);
    (0..periods).map(|k| d.read(k, [100 + k as u32; 4], [90 + k as u32; 4])).collect()
}

#[test]
fn each_fault_is_injected_as_asked() {
    assert!(reports(Faults::NONE, 5).iter().all(|r| r.fir.iter().chain(&r.exits).all(Option::is_some)));
    assert!(reports(faults("drop=1"), 5).iter().all(|r| r.fir.iter().chain(&r.exits).all(Option::is_none)));
    assert!(reports(faults("zero=1"), 5).iter().all(|r| r.fir == [Some(0); 4]));
    let over = reports(faults("over=1,over_factor=2"), 5);
    assert_eq!(over[3].fir, [Some(206); 4]);
    assert_eq!(over[3].exits, [Some(186); 4]);
    // A stuck counter repeats the last value it reported for stuck_periods periods.
    let stuck = reports(faults("stuck=1,stuck_periods=3"), 7);
    assert_eq!(
        stuck.iter().map(|r| r.fir[0].unwrap()).collect::<Vec<_>>(),
        [100, 100, 100, 100, 100, 100, 100]
    );
    // At a rate of 20 %, about a fifth of the counts go missing, the same ones on every run.
    let (a, b) = (reports(faults("drop=0.2"), 400), reports(faults("drop=0.2"), 400));
    assert_eq!(a, b);
    let missing = a.iter().flat_map(|r| r.fir.iter().chain(&r.exits)).filter(|c| c.is_none()).count();
    assert!((500..800).contains(&missing), "{missing} of 3200");
}

#[test]
fn bad_settings_are_refused() {
    for bad in
        ["drop=2", "drop=-0.1", "over=0.5,drop=0.6", "stuck_periods=0", "over_factor=0.5", "colour=1", "drop"]
    {
        assert!(Faults::parse(bad).is_err(), "{bad}");
    }
    assert_eq!(faults("none"), Faults::NONE);
    assert_eq!(faults("drop=0.05,over=0.2,over_factor=2").label(), "drop=0.05,over=0.2,over_factor=2");
}

fn honest(fir: [u32; 4], exits: [u32; 4]) -> Counts {
    Counts { fir: fir.map(Some), exits: exits.map(Some) }
}

#[test]
fn honest_counts_give_equation_1_and_bad_ones_are_named() {
    let scn = Scenario::builtin();
    let plan = scn.two_phase_plan(120, 56);
    // Counts near the built-in profile (about 180, 76, 146, 50 an approach in these periods).
    let history =
        vec![honest([200, 80, 160, 50], [150, 70, 100, 50]), honest([190, 80, 150, 50], [180, 80, 140, 50])];
    let e = Estimate::of(&scn, &history, &[plan; 2]);
    assert_eq!(e.queues, [60, 10, 70, 0]);
    assert_eq!(e.distrusted, [None; 4]);

    let mut bad = history.clone();
    bad[1].fir[0] = None; // a missing count
    bad[1].exits[1] = Some(400); // more left than arrived or queued
    bad[1].fir[2] = Some(0); // zero where ~300 are expected
    let e = Estimate::of(&scn, &bad, &[plan; 2]);
    assert_eq!(
        e.distrusted,
        [Some(DataFault::Missing), Some(DataFault::ForAboveArrivals), Some(DataFault::Zero), None]
    );
}

#[test]
fn a_queue_estimate_recovers_once_good_counts_return() {
    // Approach 1 loses its stop-line count for one period of a busy stretch; afterwards the
    // approach runs well below capacity, so the estimate is re-anchored instead of carrying
    // the lost period's vehicles for the rest of the day.
    let scn = Scenario::builtin();
    let plan = scn.two_phase_plan(120, 56);
    let mut history: Vec<Counts> = (0..10).map(|_| honest([200; 4], [200; 4])).collect();
    history[3].exits[0] = None;
    history[3].fir[0] = Some(500);
    let e = Estimate::of(&scn, &history, &[plan; 10]);
    assert!(e.queues[0] <= 200 * 120 / 900, "re-anchored to at most one cycle's arrivals: {:?}", e.queues);
    assert_eq!(e.queues[1..], [0, 0, 0]);
}

#[test]
fn faults_change_what_controllers_see_never_the_plant() {
    let mut scn = Scenario::builtin();
    scn.periods = 12;
    let arrivals = generate_day(&scn, 3);
    let settings = Settings { internal_reps: 1, ..Settings::default() };
    let controllers =
        [Method::Fixed, Method::Realtime].map(|m| Controller::new(m, &scn, &settings, None).unwrap());
    let run = |scn: &Scenario| {
        run_days(
            scn,
            &[Day { seed: 3, arrivals: &arrivals }],
            &controllers,
            &CpuBackend::default(),
            &[],
            |_, _| Ok(()),
        )
        .unwrap()
        .remove(0)
    };
    let honest = run(&scn);
    scn.faults = faults("drop=0.3");
    let faulty = run(&scn);
    // The fixed plan does not look at counts: the same day, bit for bit.
    let results = |r: &sifrc::control::day::MethodRun| r.periods.iter().map(|p| p.result).collect::<Vec<_>>();
    assert_eq!(results(&honest[0]), results(&faulty[0]));
    // The real-time search does, and says where it distrusted them.
    assert_eq!(honest[1].distrusted(), 0);
    assert!(faulty[1].distrusted() > 5, "{}", faulty[1].distrusted());
    assert_ne!(
        faulty[1].periods.iter().map(|p| p.plan).collect::<Vec<_>>(),
        honest[1].periods.iter().map(|p| p.plan).collect::<Vec<_>>()
    );
}
