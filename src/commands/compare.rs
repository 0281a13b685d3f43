//! `sifrc compare`: every method on the same day of arrivals, with the paper's measures and
//! its way of reporting the fuzzy-real improvement (Figs. 11 and 12).

use crate::commands::options::{CommonArgs, LineupArgs};
use crate::control::day::{days_cost, run_days, trace_start, Day, MethodRun};
use crate::control::policy::Controller;
use crate::error::Result;
use crate::export::atspm::detectors::Detectors;
use crate::export::atspm::{day_totals, LoggedDay};
use crate::export::gmns;
use crate::model::arrivals::generate_day;
use crate::model::faults::Faults;
use crate::model::scenario::Scenario;
use crate::output::format::json_bytes;
use crate::output::progress::progress;
use crate::report::atspm::plots::{AtspmReport, PlotData};
use crate::report::compare::{
    comparison_csv, day_charts, improvements, periods_json, print_table, report_page, start_charts,
    summarize_methods, MethodSummary,
};
use crate::report::timing::{sheets, timing_csv};

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for compare.csv, compare.json, timing.csv (each method's timing sheet), gmns/ (the sheets as GMNS signal tables) and the SVG plots [default: results/compare]")))]
pub struct CompareArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub lineup: LineupArgs,
    /// Detector faults in what the controllers are told: `none`, or `key=value` pairs of the
    /// [faults] table (e.g. drop=0.05,stuck=0.05) [default: the scenario's]
    #[arg(long, value_name = "SPEC")]
    pub faults: Option<String>,
}

pub fn run(a: &CompareArgs) -> Result<()> {
    let mut scn = a.common.scenario()?;
    if let Some(spec) = &a.faults {
        scn.faults = Faults::parse(spec)?;
    }
    let lineup = a.lineup.lineup();
    let controllers = lineup.controllers(&scn)?;
    let out = a.common.output("results/compare")?;
    out.check_folder()?;
    a.common.afford(&days_cost(&scn, &controllers, 1, 1, 1.0), "compare", "--internal-reps")?;
    let seed = a.common.seed;
    let arrivals = generate_day(&scn, seed);
    let backend = a.common.open_backend()?;
    let backend = backend.as_ref();
    let bar = progress(scn.periods, "compare", "periods");
    let day = Day { seed, arrivals: &arrivals };
    let runs = run_days(&scn, &[day], &controllers, backend, &[], |_, _| {
        bar.inc(1);
        Ok(())
    })?
    .remove(0);
    bar.finish_and_clear();

    let summaries = summarize_methods(&scn, &runs);
    let improvements = improvements(&summaries);
    let settings = &lineup.settings;
    crate::say!(
        "{}: {} periods from {}, seed {seed}, prediction {:?}, {} internal reps, backend {}",
        scn.name,
        scn.periods,
        scn.period_label(0),
        settings.prediction,
        settings.internal_reps,
        backend.name()
    );
    print_table(&summaries, &improvements);

    // Everything is computed before anything is written.
    let trace = trace_start(&scn, &arrivals, &scn.fixed_plan(), 300.min(scn.day_seconds() as u32), backend)?;
    let mut files = vec![("compare.csv", comparison_csv(&summaries, &improvements)?)];
    let charts: Vec<(&str, String)> =
        day_charts(&scn, &runs)?.into_iter().chain(start_charts(&trace)?).collect();
    let meta = format!(
        "{}: {} periods of {} min from {}, seed {seed}, backend {}",
        scn.origin,
        scn.periods,
        scn.period_s / 60,
        scn.period_label(0),
        backend.name()
    );
    let day = Day { seed, arrivals: &arrivals };
    let atspm = atspm_days(&scn, &controllers, &runs, &summaries, &day)?;
    let page = report_page(
        &format!("sifrc compare: {}", scn.name),
        &meta,
        &summaries,
        &improvements,
        &atspm,
        &charts,
    );
    files.push(("report.html", page.into_bytes()));
    for (name, svg) in charts {
        files.push((name, svg.into_bytes()));
    }
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "seed": seed, "faults": scn.faults,
        "prediction": settings.prediction, "internal_reps": settings.internal_reps,
        "window_s": settings.window_s, "webster_cycle": settings.webster_cycle,
        "methods": summaries, "fuzzy_real_improvement": improvements,
        "periods": periods_json(&runs, &scn.intersection),
    });
    files.push(("compare.json", json_bytes(&json)?));
    files.push(("atspm.csv", atspm.csv()?));
    let modes: Vec<_> = controllers.iter().map(Controller::mode).zip(&runs).collect();
    let sheets = sheets(&scn, &modes);
    files.push(("timing.csv", timing_csv(&sheets)?));
    files.extend(gmns::tables(&scn, &sheets)?);
    out.commit_folder("compare", &files)
}

/// Each method's day as an event log, measured as ATSPM measures it; the plots of the method
/// with the least delay.
fn atspm_days(
    scn: &Scenario,
    controllers: &[Controller],
    runs: &[MethodRun],
    summaries: &[MethodSummary],
    day: &Day,
) -> Result<AtspmReport> {
    let least = (0..runs.len())
        .min_by(|&a, &b| summaries[a].day.total_delay_veh_h.total_cmp(&summaries[b].day.total_delay_veh_h));
    let mut plot = PlotData::new(&Detectors::new(scn).config());
    let mut totals = Vec::new();
    for (k, (controller, run)) in controllers.iter().zip(runs).enumerate() {
        let logged = LoggedDay { run, mode: controller.mode(), arrivals: day.arrivals, seed: day.seed };
        let plotted = (least == Some(k)).then_some(&mut plot);
        totals.push((run.label().to_string(), day_totals(scn, &logged, plotted)?));
    }
    let method = least.map_or("", |k| runs[k].label());
    Ok(AtspmReport { methods: totals, figures: plot.figures(method, 600)? })
}
