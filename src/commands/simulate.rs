//! `sifrc simulate`: one day under one plan, a per-period table and a day summary.

use crate::commands::options::CommonArgs;
use crate::control::day::{run_day, Day};
use crate::control::policy::Controller;
use crate::engine::layout::APPROACHES;
use crate::error::Result;
use crate::model::arrivals::generate_day;
use crate::output::format::json_bytes;
use crate::report::measures;
use crate::report::measures::approach_queue;

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for periods.csv and summary.json [default: results/simulate]")))]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// `fixed` (equal greens), `webster` (Webster's split of the design hour's flows) or the
    /// green of phase A in seconds, at the scenario's cycle
    #[arg(long, default_value = "fixed", value_name = "fixed|webster|SECONDS")]
    pub plan: String,
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    let scn = a.common.scenario()?;
    let plan = scn.parse_plan(&a.plan)?;
    let out = a.common.output("results/simulate")?;
    out.check_folder()?;
    let seed = a.common.seed;
    let arrivals = generate_day(&scn, seed);
    let controller = Controller::constant(plan, scn.periods);
    let backend = a.common.open_backend()?;
    let day = run_day(&scn, Day { seed, arrivals: &arrivals }, &controller, backend.as_ref())?.periods;
    let summary = measures::summarize(&scn, &day);

    let x = &scn.intersection;
    let names = x.reported_names();
    let greens: Vec<String> =
        names.iter().zip(x.reported_greens(&plan.green)).map(|(n, g)| format!("green {n}={g} s")).collect();
    crate::say!(
        "{}: {} periods from {}, seed {seed}, plan C={} s, {}",
        scn.name,
        scn.periods,
        scn.period_label(0),
        plan.cycle,
        greens.join(", ")
    );
    crate::say!(
        "{:>5} {:>5} {:>7} {:>7} {:>10} {:>7} {:>18}",
        "clock",
        format!("g{}", names[0]),
        "arrived",
        "left",
        "delay veh·h",
        "max SQS",
        "end queue 1/2/3/4"
    );
    for (k, p) in day.iter().enumerate() {
        let r = &p.result;
        let q: Vec<String> = (0..APPROACHES).map(|i| approach_queue(&r.end, i).to_string()).collect();
        crate::say!(
            "{:>5} {:>5} {:>7} {:>7} {:>10.2} {:>7} {:>18}",
            scn.period_label(k),
            x.reported_greens(&p.plan.green)[0],
            r.arrived.iter().sum::<u32>(),
            r.departed.iter().sum::<u32>(),
            r.total_delay() as f64 / 3600.0,
            r.max_sqs,
            q.join("/")
        );
    }
    crate::say!(
        "day: delay {:.1} veh·h, {:.1} s/veh, max SQS {}, mean SQS {:.1}, arrived {}, departed {}, left queued {}",
        summary.total_delay_veh_h,
        summary.avg_delay_s_per_veh,
        summary.max_sqs,
        summary.mean_sqs,
        summary.arrived,
        summary.departed,
        summary.residual_queue
    );
    // Everything is computed before anything is written.
    let csv = measures::periods_csv(&scn, &day)?;
    let json = serde_json::json!({
        "scenario": scn.name, "config": scn.origin, "seed": seed, "plan": measures::plan_json(x, &plan),
        "summary": summary,
    });
    out.commit_folder("simulate", &[("periods.csv", csv), ("summary.json", json_bytes(&json)?)])
}
