//! `sifrc rulebase`: the fuzzy rule base (625 rules with the paper's five levels) built by
//! batched simulation (or one shard of it), or one state explained.

use std::path::Path;

use crate::commands::options::{recorded_args, CommonArgs, ShardArgs};
use crate::control::fuzzy::{Levels, RuleBase, RuleRow};
use crate::control::method::Method;
use crate::control::rulebase::{build, fingerprint, header, parse_state, Build, BuildSpec, Builder};
use crate::engine::batch::{Backend, Reused};
use crate::error::{Error, Result};
use crate::model::scenario::Scenario;
use crate::output::checkpoint::Checkpoint;
use crate::output::folder::Output;
use crate::output::format::rows_csv;
use crate::output::progress::progress;
use crate::report::explain::delay_curve;
use crate::shard::set::ShardSet;
use crate::shard::write::{commit, RunInfo, ShardInfo};
use crate::shard::{Shard, Units};

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Output CSV [default: results/rulebase.csv, or results/explain.csv with --explain]; with --shard, the folder of the shards' folders [default: results/rulebase-shards]")))]
pub struct RulebaseArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Replications of arrivals per state (the paper used 100); --seed seeds them
    #[arg(long, default_value_t = 100)]
    pub reps: usize,
    /// Continue an interrupted build from its checkpoint (OUT.partial.jsonl) instead of starting
    /// over
    #[arg(long)]
    pub resume: bool,
    /// Density levels per approach: the rule base has N^4 states (the paper's 5: 625; 2 to 9),
    /// their set centres evenly from 0.3 to 2.7
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub levels: usize,
    /// States per batch (and per checkpoint)
    #[arg(long, default_value_t = 25, value_name = "N")]
    pub chunk: usize,
    /// Explain one state instead of building: four levels 1-N (e.g. 3,1,3,1) or four raw
    /// densities (e.g. 1.4,0.7,1.2,0.5); prints every split's mean delay with its 95% CI
    #[arg(long, value_name = "L1,L2,L3,L4", conflicts_with = "shard")]
    pub explain: Option<String>,
    #[command(flatten)]
    pub shard: ShardArgs,
}

impl RulebaseArgs {
    fn spec(&self) -> Result<BuildSpec> {
        let levels = Levels::new(self.levels).map_err(|e| Error::Usage(format!("--levels: {e}")))?;
        Ok(BuildSpec { reps: self.reps, seed: self.common.seed, levels })
    }

    /// The command that makes the rule base again (at `out`, where there is one).
    fn made_by(&self, out: Option<&Path>) -> String {
        let config =
            self.common.config.as_ref().map_or(String::new(), |c| format!(" --config {}", c.display()));
        let out = out.map_or(String::new(), |o| format!(" --out {}", o.display()));
        // The paper's five levels are the default, and its rule bases' headers do not name them.
        let levels = if self.levels == Levels::PAPER.count() {
            String::new()
        } else {
            format!(" --levels {}", self.levels)
        };
        format!("sifrc rulebase{config} --reps {} --seed {}{levels}{out}", self.reps, self.common.seed)
    }

    /// The scenario, whose intersection must be the paper's: the rule base is its.
    fn scenario(&self) -> Result<Scenario> {
        let scn = self.common.scenario()?;
        scn.check_paper("a rule base", Method::Fuzzy.why_two_phase())?;
        Ok(scn)
    }

    /// What a build's checkpoint and shards must have been made with, and, with `out`, the
    /// header of the file at `out`.
    fn fingerprint(&self, builder: &Builder, out: Option<&Path>) -> String {
        let scn = builder.scenario();
        fingerprint(&header(scn, builder.spec(), &self.made_by(out)), scn)
    }
}

pub fn run(a: &RulebaseArgs) -> Result<()> {
    let scn = a.scenario()?;
    if a.reps == 0 {
        return Err(Error::Usage("--reps must be at least 1".into()));
    }
    let spec = a.spec()?;
    let states = spec.levels.states();
    if !(1..=states).contains(&a.chunk) {
        return Err(Error::Usage(format!("--chunk must be within 1..={states} states")));
    }
    let builder = Builder::new(&scn, spec);
    match &a.explain {
        Some(state) => explain(a, &builder, state),
        None => build_rules(a, &builder),
    }
}

/// The whole rule base, or the shard `--shard` names.
fn build_rules(a: &RulebaseArgs, builder: &Builder) -> Result<()> {
    let shard = a.shard.shard()?;
    let all = builder.levels().states();
    let states = match shard {
        Some(s) => s.units(all, "states")?,
        None => Units::all(all),
    };
    let out = match shard {
        Some(s) => a.common.shard_output(&s, "results/rulebase-shards")?,
        None => a.common.output("results/rulebase.csv")?,
    };
    match shard {
        Some(_) => out.check_folder()?,
        None => out.check_file()?,
    }
    a.common.afford(&builder.cost(a.chunk, states.len()), "rulebase", "--reps or --chunk")?;
    let backend = a.common.open_backend()?;
    let settings = a.fingerprint(builder, None);
    let fingerprint = match shard {
        Some(s) => format!("{settings}\nshard {}", s.label()),
        None => a.fingerprint(builder, Some(out.path())),
    };
    let checkpoint = Checkpoint { path: out.checkpoint(), fingerprint, resume: a.resume };
    let job = Build { builder, states, chunk: a.chunk, checkpoint };
    let bar = progress(states.len(), "rulebase", "states");
    let t = std::time::Instant::now();
    let rows = build(&job, backend.as_ref(), |n| bar.inc(n as u64))?;
    bar.finish_and_clear();
    let within: f64 = rows.iter().filter_map(|r| r.within_2s).sum::<f64>() / rows.len() as f64;
    crate::say!(
        "built {} of {} rules x {} reps x {} splits on {} in {:.1} s; mean share of replications within 2 s of the mode: {:.1}%",
        rows.len(),
        all,
        a.reps,
        builder.scenario().feasible_greens(builder.scenario().cycle).count(),
        backend.name(),
        t.elapsed().as_secs_f64(),
        100.0 * within
    );
    match shard {
        None => write(a, builder, rows, out)?,
        Some(s) => commit_shard(s, states, settings, a, &rows, backend.as_ref(), out)?,
    }
    Checkpoint::discard(&job.checkpoint.path);
    Ok(())
}

fn commit_shard(
    shard: Shard,
    states: Units,
    settings: String,
    a: &RulebaseArgs,
    rows: &[RuleRow],
    backend: &dyn Backend,
    out: Output,
) -> Result<()> {
    let info = ShardInfo::new(recorded_args(), settings, a.common.seed, shard, states);
    let run = RunInfo { backend: backend.name(), compute_s: Vec::new() };
    commit(out, "rulebase", info, rows, &run)
}

/// The rule-base file: its header and a row per state.
fn write(a: &RulebaseArgs, builder: &Builder, rows: Vec<RuleRow>, out: Output) -> Result<()> {
    let header = header(builder.scenario(), builder.spec(), &a.made_by(Some(out.path())));
    let rules = RuleBase { origin: "built".into(), digest: 0, levels: builder.levels(), rows };
    out.commit_file(&rules.to_csv(&header)?)
}

/// The shards of one build as its rule-base file, exactly as one process writes it: every
/// row checked as a checkpoint's would be, in state order.
pub fn merge(a: &RulebaseArgs, set: &ShardSet) -> Result<()> {
    let scn = a.scenario()?;
    let builder = Builder::new(&scn, a.spec()?);
    set.check_fingerprint(&a.fingerprint(&builder, None))?;
    let out = a.common.output("results/rulebase.csv")?;
    out.check_file()?;
    let mut rows = Vec::with_capacity(builder.levels().states());
    for record in set.records::<RuleRow>(1)? {
        builder.check_row(record.unit, &record.value).map_err(|msg| record.error(msg))?;
        rows.push(record.value);
    }
    crate::say!("merged {} rules from {} shards of {}", rows.len(), set.parts.len(), set.backends());
    write(a, &builder, rows, out)
}

/// One state's whole delay curve, with 95% CIs, and the rule output it gives.
fn explain(a: &RulebaseArgs, builder: &Builder, state: &str) -> Result<()> {
    let (key, densities) = parse_state(state, builder.levels())?;
    builder.check_flows(densities)?;
    let out = a.common.output("results/explain.csv")?;
    out.check_file()?;
    a.common.afford(&builder.cost(1, 1), "rulebase --explain", "--reps")?;
    let backend = a.common.open_backend()?;
    let eval = builder.evaluate(&[(key, densities)], backend.as_ref(), &mut Reused::default())?.remove(0);
    let curve = delay_curve(&eval);
    let optima = eval.optima(builder.scenario());
    let mean_optimum = optima.iter().map(|&g| g as f64).sum::<f64>() / optima.len() as f64;
    let best = curve
        .iter()
        .min_by(|a, b| a.mean_delay_veh_h.total_cmp(&b.mean_delay_veh_h))
        .expect("feasible greens");
    crate::say!(
        "densities {densities:?}, arrivals per period {:?}",
        builder.flows(densities).map(|f| f.round())
    );
    crate::say!("{:>8} {:>16} {:>12}", "green_a", "mean delay veh·h", "95% CI ±");
    for p in &curve {
        let mark = if p.green_a == best.green_a { "  <- least mean delay" } else { "" };
        crate::say!("{:>8} {:>16.2} {:>12.2}{mark}", p.green_a, p.mean_delay_veh_h, p.ci95_veh_h);
    }
    crate::say!(
        "rule output (mean of the {} per-replication optima): {:.2} s; least mean delay at {} s",
        optima.len(),
        mean_optimum,
        best.green_a
    );
    out.commit_file(&rows_csv(&curve)?)
}
