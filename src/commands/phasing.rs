//! `sifrc phasing`: a scenario's intersection checked against the ring-barrier rules and
//! timed: its rings and approaches, the design hour's flow ratios, a plan of a cycle (fixed
//! or Webster's: the diagram and the cycle's signal states), and how many splits a search of
//! that cycle would weigh.

use crate::commands::options::CommonArgs;
use crate::control::settings::DEFAULT_CANDIDATES;
use crate::error::{Error, Result};
use crate::model::intersection::left_guideline::left_checks;
use crate::model::intersection::ring_plan::RingPlan;
use crate::model::intersection::webster;
use crate::model::scenario::limits::CYCLE_S;
use crate::model::scenario::Scenario;
use crate::output::format::json_bytes;
use crate::report::ring_barrier;

#[derive(clap::Args, Debug)]
#[command(mut_arg(
    "out",
    |a| a.help("Folder for plan.json, states.csv and ring-barrier.svg [default: results/phasing]")
))]
// It runs no plant and draws no arrivals.
#[command(mut_arg("seed", |a| a.hide(true)), mut_arg("backend", |a| a.hide(true)))]
#[command(mut_arg("max_memory", |a| a.hide(true)))]
pub struct PhasingArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Cycle length, s [default: the scenario's]
    #[arg(long, value_name = "SECONDS")]
    pub cycle: Option<u32>,
    /// Candidates one search decision may weigh: the split step reported is the smallest
    /// whose feasible splits stay within it
    #[arg(long, default_value_t = DEFAULT_CANDIDATES, value_name = "N")]
    pub candidates: u64,
    /// Grid step of the splits counted, s [default: the smallest within --candidates]
    #[arg(long, value_name = "SECONDS")]
    pub split_step: Option<u32>,
    /// The plan drawn: `fixed` (the cycle less the critical path's lost time shared equally),
    /// `webster` (Webster's split of the design hour's flows along the critical path), or your
    /// own greens, `PHASE:SECONDS,...` for every phase (e.g. a controller's timing sheet; the
    /// cycle is what they add up to), checked against the ring-barrier rules
    #[arg(long, default_value = "webster", value_name = "fixed|webster|P:G,...")]
    pub plan: String,
}

pub fn run(a: &PhasingArgs) -> Result<()> {
    let scn = a.common.scenario()?;
    if a.split_step == Some(0) || a.candidates == 0 {
        return Err(Error::Usage("--split-step and --candidates must be at least 1".into()));
    }
    let (x, times) = (&scn.intersection, &scn.phase_times);
    let design_hour = scn.demand(scn.design_hour());
    let y = webster::phase_ratios(x, &design_hour, scn.lane_headways_s());
    let plan = plan(a, &scn, &y)?;
    let cycle = plan.cycle;
    let out = a.common.output("results/phasing")?;
    out.check_folder()?;
    let step = scn.split_step(a.split_step, a.candidates, &[cycle]);
    let splits = scn.count_splits(cycle, step);
    let names = &scn.approach_names;

    crate::say!("{}: {}", scn.name, ring_barrier::summary(x, names).join("\n  "));
    let phases = || x.phasing.places().map(|(p, _)| p as usize);
    let ratios: Vec<String> = phases().map(|p| format!("{p}: {:.3}", y[p - 1])).collect();
    crate::say!(
        "design hour {}: flow ratios {}",
        scn.period_label(scn.design_hour().start),
        ratios.join(", ")
    );
    let checks = left_checks(x, &design_hour);
    for c in &checks {
        let verdict = if c.wants_protection() { "protect" } else { "permitted will do" };
        let now = if x.legs[c.approach].left.phase().is_some() { "protected" } else { "permitted" };
        crate::say!(
            "  {} left: {:.0} x {:.0} = {:.0} against {:.0} ({} opposing lanes): {verdict} (here: {now})",
            names[c.approach],
            c.left_veh_h,
            c.opposing_veh_h,
            c.product(),
            c.threshold,
            c.opposing_lanes
        );
    }
    let greens: Vec<String> = phases().map(|p| format!("{p}: {} s", plan.green[p - 1])).collect();
    crate::say!("{} plan at C = {cycle} s, greens {}", plan_name(a), greens.join(", "));
    crate::say!("feasible splits of C = {cycle} s on a {step}-s grid: {splits}");
    let title = format!("{}: {} plan, C = {cycle} s", scn.name, plan_name(a));
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "cycle_s": cycle,
        "rings": x.phasing.rings, "plan": plan_name(a), "green_s": plan.green, "design_hour_flow_ratios": y,
        "left_turn_guideline": checks.iter().map(|c| serde_json::json!({
            "approach": names[c.approach], "left_veh_h": c.left_veh_h, "opposing_veh_h": c.opposing_veh_h,
            "opposing_lanes": c.opposing_lanes, "threshold": c.threshold, "protect": c.wants_protection(),
        })).collect::<Vec<_>>(),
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

/// `--plan`: fixed or Webster at `--cycle` (default the scenario's), or the greens given.
fn plan(a: &PhasingArgs, scn: &Scenario, y: &[f64; 8]) -> Result<RingPlan> {
    let (x, times) = (&scn.intersection, &scn.phase_times);
    let cycle = a.cycle.unwrap_or(scn.cycle);
    if !CYCLE_S.contains(&cycle) {
        return Err(Error::Usage(format!("--cycle {cycle}: not a cycle of 1..={} s", CYCLE_S.end())));
    }
    let plan = match a.plan.as_str() {
        "fixed" => RingPlan::fixed(&x.phasing, times, cycle),
        "webster" => webster::webster(x, times, y, cycle),
        greens => {
            let plan = RingPlan::parse(greens, &x.phasing, times)
                .map_err(|msg| Error::Usage(format!("--plan {}: {msg}", greens.escape_debug())))?;
            let wrong = if !CYCLE_S.contains(&plan.cycle) {
                format!("longer than the longest of {} s", CYCLE_S.end())
            } else if a.cycle.is_some_and(|c| c != plan.cycle) {
                format!("not --cycle {cycle}")
            } else {
                return Ok(plan);
            };
            return Err(Error::Usage(format!(
                "--plan {greens}: its phases run a {} s cycle, {wrong}",
                plan.cycle
            )));
        }
    };
    plan.ok_or_else(|| {
        Error::Usage(format!("--cycle {cycle}: the phases' minimum greens and change intervals do not fit"))
    })
}

/// The plan's name in the outputs: fixed, webster, or "given" for greens written out.
fn plan_name(a: &PhasingArgs) -> &str {
    match a.plan.as_str() {
        "fixed" | "webster" => &a.plan,
        _ => "given",
    }
}
