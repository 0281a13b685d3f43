//! `sifrc phasing`: a scenario's intersection checked against the ring-barrier rules and
//! timed: its rings and approaches, the fixed-time plan of a cycle (the diagram and the
//! cycle's signal states), and how many splits a search of that cycle would weigh.

use crate::commands::options::CommonArgs;
use crate::error::{Error, Result};
use crate::model::intersection::ring_plan::{count_splits, step_within, RingPlan};
use crate::model::scenario::limits::CYCLE_S;
use crate::output::format::json_bytes;
use crate::report::ring_barrier;

#[derive(clap::Args, Debug)]
#[command(mut_arg(
    "out",
    |a| a.help("Folder for plan.json, states.csv and ring-barrier.svg [default: results/phasing]")
))]
pub struct PhasingArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Cycle length, s [default: the scenario's]
    #[arg(long, value_name = "SECONDS")]
    pub cycle: Option<u32>,
    /// Candidates one search decision may weigh: the split step reported is the smallest
    /// whose feasible splits stay within it
    #[arg(long, default_value_t = 20_000, value_name = "N")]
    pub candidates: u64,
    /// Grid step of the splits counted, s [default: the smallest within --candidates]
    #[arg(long, value_name = "SECONDS")]
    pub split_step: Option<u32>,
}

pub fn run(a: &PhasingArgs) -> Result<()> {
    let scn = a.common.load_scenario()?;
    let cycle = a.cycle.unwrap_or(scn.cycle);
    if !CYCLE_S.contains(&cycle) {
        return Err(Error::Usage(format!("--cycle {cycle}: not a cycle of 1..={} s", CYCLE_S.end())));
    }
    if a.split_step == Some(0) || a.candidates == 0 {
        return Err(Error::Usage("--split-step and --candidates must be at least 1".into()));
    }
    let (x, times) = (&scn.intersection, &scn.phase_times);
    let plan = RingPlan::fixed(&x.phasing, times, cycle).ok_or_else(|| {
        Error::Usage(format!("--cycle {cycle}: the phases' minimum greens and change intervals do not fit"))
    })?;
    let out = a.common.output("results/phasing")?;
    out.check_folder()?;
    let step = a.split_step.unwrap_or_else(|| step_within(&x.phasing, times, cycle, a.candidates));
    let splits = count_splits(&x.phasing, times, cycle, step);
    let names = &scn.approach_names;

    crate::say!("{}: {}", scn.name, ring_barrier::summary(x, names).join("\n  "));
    let greens: Vec<String> =
        x.phasing.places().map(|(p, _)| format!("{p}: {} s", plan.green[p as usize - 1])).collect();
    crate::say!("fixed plan at C = {cycle} s, greens {}", greens.join(", "));
    crate::say!("feasible splits of C = {cycle} s on a {step}-s grid: {splits}");
    let title = format!("{}: fixed plan, C = {cycle} s", scn.name);
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "cycle_s": cycle,
        "rings": x.phasing.rings, "green_s": plan.green,
        "split_step_s": step, "feasible_splits": splits, "candidates": a.candidates,
    });
    out.commit_folder(
        "phasing",
        &[
            ("plan.json", json_bytes(&json)?),
            ("states.csv", ring_barrier::states_csv(x, times, &plan, names)?),
            ("ring-barrier.svg", ring_barrier::diagram(x, times, &plan, &title).into_bytes()),
        ],
    )
}
