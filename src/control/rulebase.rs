//! Building the 625-state fuzzy rule base offline by batched simulation (paper sections 2 and
//! 4.1). For each state: the flows that give its four densities with no initial queue, R
//! replications of arrivals, every feasible split simulated for every replication, and the
//! mean of the per-replication optima as the rule's green.

use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

use crate::model::arrivals::generate_approach;
use crate::engine::budget::{Cost, ENTRY_BYTES, JOB_BYTES};
use crate::output::checkpoint::Checkpoint;
use crate::commands::options::CommonArgs;
use crate::engine::batch::{initial_state, Backend, Batch};
use crate::model::signal::period_job;
use crate::error::{Error, Result};
use crate::control::fuzzy::{state_index, state_levels, RuleBase, RuleRow, CENTRES, LEVELS, STATES};
use crate::engine::layout::*;
use crate::output::progress::progress;
use crate::output::format::rows_csv;
use crate::output::folder::Output;
use crate::model::scenario::{check_arrivals, short, Approach, Scenario};
use crate::shard::{self, RunInfo, ShardArgs, ShardInfo, ShardSet, Units};
use crate::model::signal::{least_delay, Demand, SignalPlan};
use crate::model::streams;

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
    /// States per batch (and per checkpoint)
    #[arg(long, default_value_t = 25, value_name = "N")]
    pub chunk: usize,
    /// Explain one state instead of building: four levels 1-5 (e.g. 3,1,3,1) or four raw
    /// densities (e.g. 1.4,0.7,1.2,0.5); prints every split's mean delay with its 95% CI
    #[arg(long, value_name = "L1,L2,L3,L4", conflicts_with = "shard")]
    pub explain: Option<String>,
    #[command(flatten)]
    pub shard: ShardArgs,
}

pub fn run(a: &RulebaseArgs) -> Result<()> {
    let scn = a.common.scenario()?;
    if a.reps == 0 {
        return Err(Error::Usage("--reps must be at least 1".into()));
    }
    if !(1..=STATES).contains(&a.chunk) {
        return Err(Error::Usage(format!("--chunk must be within 1..={STATES} states")));
    }
    let spec = BuildSpec { reps: a.reps, seed: a.common.seed };
    let builder = Builder::new(&scn, spec.clone());
    if let Some(state) = &a.explain {
        let state = parse_state(state)?;
        builder.check_flows(state.1)?;
        let out = a.common.output("results/explain.csv")?;
        out.check_file()?;
        a.common.afford(&builder.cost(1, 1), "rulebase --explain", "--reps")?;
        return explain(&builder, state, out, a.common.open_backend()?.as_ref());
    }
    let shard = a.shard.shard()?;
    let states = match shard {
        Some(s) => s.units(STATES, "states")?,
        None => Units::all(STATES),
    };
    let out = match shard {
        Some(s) => s.output(&a.common, "results/rulebase-shards")?,
        None => a.common.output("results/rulebase.csv")?,
    };
    match shard {
        Some(_) => out.check_folder()?,
        None => out.check_file()?,
    }
    a.common.afford(&builder.cost(a.chunk, states.len()), "rulebase", "--reps or --chunk")?;
    let backend = a.common.open_backend()?;
    let backend = backend.as_ref();
    let settings = fingerprint(&header(&scn, &spec, &made_by(a, None)), &scn);
    let run_fingerprint = match shard {
        Some(s) => format!("{settings}\nshard {}", s.label()),
        None => fingerprint(&header(&scn, &spec, &made_by(a, Some(out.path()))), &scn),
    };
    let checkpoint = out.checkpoint();
    let bar = progress(states.len(), "rulebase", "states");
    let t = std::time::Instant::now();
    let rows = build(&builder, &run_fingerprint, states, &checkpoint, a.resume, a.chunk, backend, |n| {
        bar.inc(n as u64)
    })?;
    bar.finish_and_clear();
    let within: f64 = rows.iter().filter_map(|r| r.within_2s).sum::<f64>() / rows.len() as f64;
    println!(
        "built {} of {STATES} rules x {} reps x {} splits on {} in {:.1} s; mean share of replications within 2 s of the mode: {:.1}%",
        rows.len(),
        a.reps,
        scn.feasible_greens(scn.cycle).count(),
        backend.name(),
        t.elapsed().as_secs_f64(),
        100.0 * within
    );
    match shard {
        None => write(&scn, &spec, a, rows, out)?,
        Some(s) => {
            let info = ShardInfo::new(settings, spec.seed, s, states);
            let run = RunInfo { backend: backend.name(), compute_s: Vec::new() };
            shard::commit(out, "rulebase", info, &rows, &run)?;
        }
    }
    Checkpoint::discard(&checkpoint);
    Ok(())
}

/// The command that makes the rule base again (at `out`, where there is one).
fn made_by(a: &RulebaseArgs, out: Option<&Path>) -> String {
    let config = a.common.config.as_ref().map_or(String::new(), |c| format!(" --config {}", c.display()));
    let out = out.map_or(String::new(), |o| format!(" --out {}", o.display()));
    format!("sifrc rulebase{config} --reps {} --seed {}{out}", a.reps, a.common.seed)
}

/// The rule-base file: its header and the 625 rows.
fn write(scn: &Scenario, spec: &BuildSpec, a: &RulebaseArgs, rows: Vec<RuleRow>, out: Output) -> Result<()> {
    let header = header(scn, spec, &made_by(a, Some(out.path())));
    let rules = RuleBase { origin: "built".into(), digest: 0, rows };
    out.commit_file(&rules.to_csv(&header)?)
}

/// The shards of one build as its rule-base file, exactly as one process writes it: every
/// row checked as a checkpoint's would be, in state order.
pub fn merge(a: &RulebaseArgs, set: &ShardSet) -> Result<()> {
    let scn = a.common.scenario()?;
    let spec = BuildSpec { reps: a.reps, seed: a.common.seed };
    let builder = Builder::new(&scn, spec.clone());
    set.check_fingerprint(&fingerprint(&header(&scn, &spec, &made_by(a, None)), &scn))?;
    let out = a.common.output("results/rulebase.csv")?;
    out.check_file()?;
    let mut rows = Vec::with_capacity(STATES);
    for record in set.records::<RuleRow>(1)? {
        builder.check_row(record.unit, &record.value).map_err(|msg| record.error(msg))?;
        rows.push(record.value);
    }
    println!("merged {} rules from {} shards of {}", rows.len(), set.parts.len(), set.backends());
    write(&scn, &spec, a, rows, out)
}

/// One state's whole delay curve, with 95% CIs, and the rule output it gives.
fn explain(
    builder: &Builder,
    state: (u64, [f64; APPROACHES]),
    out: Output,
    backend: &dyn Backend,
) -> Result<()> {
    let (key, densities) = state;
    let eval = builder.evaluate(&[(key, densities)], backend)?.remove(0);
    let curve = eval.delay_curve();
    let optima = eval.optima(builder.scn);
    let mean_optimum = optima.iter().map(|&g| g as f64).sum::<f64>() / optima.len() as f64;
    let best = curve
        .iter()
        .min_by(|a, b| a.mean_delay_veh_h.total_cmp(&b.mean_delay_veh_h))
        .expect("feasible greens");
    println!(
        "densities {densities:?}, arrivals per period {:?}",
        builder.flows(densities).map(|f| f.round())
    );
    println!("{:>8} {:>16} {:>12}", "green_a", "mean delay veh·h", "95% CI ±");
    for p in &curve {
        let mark = if p.green_a == best.green_a { "  <- least mean delay" } else { "" };
        println!("{:>8} {:>16.2} {:>12.2}{mark}", p.green_a, p.mean_delay_veh_h, p.ci95_veh_h);
    }
    println!(
        "rule output (mean of the {} per-replication optima): {:.2} s; least mean delay at {} s",
        optima.len(),
        mean_optimum,
        best.green_a
    );
    out.commit_file(&rows_csv(&curve)?)
}

/// What a build depends on; printed in the file header and checked on resume.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildSpec {
    pub reps: usize,
    pub seed: u64,
}

/// One state's simulated delays: `delays[rep][k]` for the k-th feasible green.
pub struct StateEval {
    pub greens: Vec<u32>,
    pub delays: Vec<Vec<u64>>,
}

pub struct Builder<'a> {
    scn: &'a Scenario,
    spec: BuildSpec,
    /// Day-average turning shares per approach, used for every state.
    shares: [Demand; APPROACHES],
}

impl<'a> Builder<'a> {
    pub fn new(scn: &'a Scenario, spec: BuildSpec) -> Self {
        Builder { scn, spec, shares: scn.demand(0..scn.periods) }
    }

    /// Expected arrivals per period of each approach at these densities with no queue:
    /// Eq. 2 with QR = 0 gives FIR = DeR * CR.
    pub fn flows(&self, densities: [f64; APPROACHES]) -> [f64; APPROACHES] {
        densities.map(|d| d * self.scn.lane_capacity_per_period())
    }

    /// Replication `rep` of state `key`'s arrivals: one period per approach.
    fn replication(&self, flows: &[f64; APPROACHES], key: u64, rep: usize) -> Vec<Vec<u32>> {
        (0..APPROACHES)
            .map(|i| {
                let d = &self.shares[i];
                let one_period = Approach::one_period(flows[i], d.left, d.through, d.right);
                let mut vehicles = Vec::new();
                let mut rng = streams::rule_state(self.spec.seed, key, rep, i);
                generate_approach(self.scn, &one_period, i, &mut rng, &mut vehicles);
                vehicles
            })
            .collect()
    }

    /// Simulate every feasible split over every replication of each `(key, densities)` state,
    /// all in one batch.
    pub fn evaluate(
        &self,
        states: &[(u64, [f64; APPROACHES])],
        backend: &dyn Backend,
    ) -> Result<Vec<StateEval>> {
        let scn = self.scn;
        let greens: Vec<u32> = scn.feasible_greens(scn.cycle).collect();
        // Drawing arrivals is serial per stream but independent across streams: do it in parallel.
        let replications: Vec<Vec<Vec<u32>>> = states
            .par_iter()
            .flat_map_iter(|&(key, densities)| {
                let flows = self.flows(densities);
                (0..self.spec.reps).map(move |rep| self.replication(&flows, key, rep))
            })
            .collect();
        let mut batch = Batch::new(scn.plant_params());
        for (k, vehicles) in replications.iter().enumerate() {
            let table = batch.add_table(vehicles);
            let cycle_pos = self.start_position(k % self.spec.reps);
            for &green_a in &greens {
                let plan = SignalPlan { cycle: scn.cycle, green_a };
                let start = PlantState { cycle_pos, green_a, ..initial_state(scn.cycle) };
                batch.jobs.push(period_job(start, plan, table, scn.period_s));
            }
        }
        let results = backend.run(&batch)?;
        let per_state = self.spec.reps * greens.len();
        Ok(results
            .chunks(per_state)
            .map(|state| StateEval {
                greens: greens.clone(),
                delays: state
                    .chunks(greens.len())
                    .map(|rep| rep.iter().map(JobResult::total_delay).collect())
                    .collect(),
            })
            .collect())
    }

    /// Where in the cycle replication `rep` starts: where the rep-th period boundary of a day
    /// falls (0 and C/2 alternately with the defaults, as 900 s is 7.5 cycles). Starting all
    /// replications at a cycle start would favour phase A, which would then get the extra
    /// half cycle of every period.
    pub fn scenario(&self) -> &'a Scenario {
        self.scn
    }

    pub fn start_position(&self, rep: usize) -> u32 {
        ((rep as u64 * self.scn.period_s as u64) % self.scn.cycle as u64) as u32
    }

    /// Densities the arrival generator can draw (`scenario::check_arrivals`).
    pub fn check_flows(&self, densities: [f64; APPROACHES]) -> Result<()> {
        for (i, f) in self.flows(densities).into_iter().enumerate() {
            check_arrivals(f, self.scn.period_s).map_err(|msg| {
                Error::Usage(format!(
                    "--explain: density {} of approach {}: {msg}",
                    short(densities[i]),
                    i + 1
                ))
            })?;
        }
        Ok(())
    }

    /// What building `states` states needs, `chunk` states per batch.
    pub fn cost(&self, chunk: usize, states: usize) -> Cost {
        let splits = self.scn.feasible_greens(self.scn.cycle).count() as f64;
        let reps = self.spec.reps as f64;
        // The densest state's arrivals, four approaches, with room for chance.
        let vehicles = 1.2 * self.flows([CENTRES[LEVELS - 1]; APPROACHES]).iter().sum::<f64>() + 100.0;
        let tables = chunk as f64 * reps;
        Cost {
            bytes: tables * (112.0 + 2.0 * vehicles * ENTRY_BYTES) + tables * splits * JOB_BYTES,
            jobs: states as f64 * reps * splits,
            isec: states as f64 * reps * splits * self.scn.period_s as f64,
        }
    }

    /// Why `row` cannot be row `index` of this build (a checkpoint is untrusted input).
    fn check_row(&self, index: usize, row: &RuleRow) -> std::result::Result<(), String> {
        let expected = state_levels(index).map(|l| l as u8 + 1);
        if index >= STATES || row.levels() != expected {
            return Err(format!("row {} is state {:?}, expected {:?}", index + 1, row.levels(), expected));
        }
        let feasible = self.scn.feasible_greens(self.scn.cycle);
        let (lo, hi) = (*feasible.start() as f64, *feasible.end() as f64);
        let green_ok = row.green_a.is_finite() && (lo..=hi).contains(&row.green_a);
        let std_ok = row.green_std.is_some_and(|s| s.is_finite() && (0.0..=hi).contains(&s));
        let within_ok = row.within_2s.is_some_and(|w| (0.0..=1.0).contains(&w));
        if !(green_ok && std_ok && within_ok && row.reps == Some(self.spec.reps as u32)) {
            return Err(format!(
                "row {} (state {:?}) is not one this build makes: green_a {} within {lo}..={hi}, green_std, \
                 within_2s in 0..1 and reps {} expected",
                index + 1,
                row.levels(),
                row.green_a,
                self.spec.reps
            ));
        }
        Ok(())
    }
}

/// Densities of state `index` (the centres of its four levels).
pub fn state_densities(index: usize) -> [f64; APPROACHES] {
    state_levels(index).map(|l| CENTRES[l])
}

impl StateEval {
    /// Each replication's least-delay green (`signal::least_delay`) at the scenario's cycle.
    pub fn optima(&self, scn: &Scenario) -> Vec<u32> {
        let plans: Vec<SignalPlan> =
            self.greens.iter().map(|&green_a| SignalPlan { cycle: scn.cycle, green_a }).collect();
        self.delays.iter().map(|d| self.greens[least_delay(d, &plans, scn.yellow, scn.cycle)]).collect()
    }

    /// The rule row: mean of the optima, their spread, and the share within 2 s of the mode.
    pub fn row(&self, index: usize, scn: &Scenario) -> RuleRow {
        let optima = self.optima(scn);
        let n = optima.len() as f64;
        let mean = optima.iter().map(|&g| g as f64).sum::<f64>() / n;
        let var = optima.iter().map(|&g| (g as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        let mode = mode(&optima);
        let within = optima.iter().filter(|&&g| g.abs_diff(mode) <= 2).count() as f64 / n;
        let levels = state_levels(index).map(|l| l as u8 + 1);
        RuleRow {
            road1: levels[0],
            road2: levels[1],
            road3: levels[2],
            road4: levels[3],
            green_a: round3(mean),
            green_std: Some(round3(var.sqrt())),
            within_2s: Some(round3(within)),
            reps: Some(optima.len() as u32),
        }
    }

    /// Per green: mean delay over the replications (veh·h) and the half-width of its 95%
    /// confidence interval (Student t).
    pub fn delay_curve(&self) -> Vec<DelayPoint> {
        let reps = self.delays.len();
        (0..self.greens.len())
            .map(|k| {
                let xs: Vec<f64> = self.delays.iter().map(|d| d[k] as f64 / 3600.0).collect();
                let (mean, half) = crate::report::stats::mean_ci95(&xs);
                DelayPoint { green_a: self.greens[k], mean_delay_veh_h: mean, ci95_veh_h: half, reps }
            })
            .collect()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct DelayPoint {
    pub green_a: u32,
    pub mean_delay_veh_h: f64,
    pub ci95_veh_h: f64,
    pub reps: usize,
}

fn mode(values: &[u32]) -> u32 {
    let mut sorted = values.to_vec();
    sorted.sort_unstable();
    let mut best = (0, sorted[0]);
    let mut k = 0;
    while k < sorted.len() {
        let run = sorted[k..].iter().take_while(|&&v| v == sorted[k]).count();
        if run > best.0 {
            best = (run, sorted[k]);
        }
        k += run;
    }
    best.1
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Parse "3,1,3,1" (levels) or "1.4,0.7,1.2,0.5" (densities) into a key and four densities.
pub fn parse_state(text: &str) -> Result<(u64, [f64; APPROACHES])> {
    let bad = || Error::Usage(format!("--explain: '{text}' is not four levels 1-5 or four densities"));
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != APPROACHES {
        return Err(bad());
    }
    if parts.iter().all(|p| !p.contains('.')) {
        let levels: Vec<usize> =
            parts.iter().map(|p| p.parse::<usize>().map_err(|_| bad())).collect::<Result<_>>()?;
        if levels.iter().any(|l| !(1..=LEVELS).contains(l)) {
            return Err(bad());
        }
        let index = state_index([levels[0] - 1, levels[1] - 1, levels[2] - 1, levels[3] - 1]);
        return Ok((index as u64, state_densities(index)));
    }
    let d: Vec<f64> = parts.iter().map(|p| p.parse::<f64>().map_err(|_| bad())).collect::<Result<_>>()?;
    if d.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(bad());
    }
    // Raw densities get keys of their own, away from the 625 states'.
    let key = d.iter().fold(1u64 << 40, |k, x| k.rotate_left(13) ^ x.to_bits());
    Ok((key, [d[0], d[1], d[2], d[3]]))
}

/// All states in order, as `(key, densities)` for `Builder::evaluate`.
pub fn all_states() -> impl Iterator<Item = (u64, [f64; APPROACHES])> {
    (0..STATES).map(|s| (s as u64, state_densities(s)))
}

/// The `#` header of a rule-base file: what it is and the command that makes it again.
pub fn header(scn: &Scenario, spec: &BuildSpec, command: &str) -> Vec<String> {
    vec![
        format!("sifrc fuzzy rule base for scenario '{}' ({})", scn.name, scn.origin),
        format!("made by: {command}"),
        format!("reps = {}, seed = {}", spec.reps, spec.seed),
        "road1..road4: density level 1-5 of each approach (set centres 0.3 0.9 1.5 2.1 2.7, Eq. 2)".into(),
        "green_a: mean over the replications of the least-delay phase-A green (s); green_std: their \
         standard deviation; within_2s: share of replications within 2 s of the most frequent optimum"
            .into(),
    ]
}

/// What a build's checkpoint must have been made with: its header, and the scenario's content.
pub fn fingerprint(header: &[String], scn: &Scenario) -> String {
    format!("{}\nscenario digest {:016x}", header.join("\n"), scn.digest)
}

/// Build the rows of `states` (all 625, or a shard's), `chunk` states per batch. After each
/// batch the rows so far are saved to `checkpoint`; with `resume`, the rows of a checkpoint
/// with the same fingerprint are kept.
#[allow(clippy::too_many_arguments)]
pub fn build(
    builder: &Builder,
    fingerprint: &str,
    states: Units,
    checkpoint: &Path,
    resume: bool,
    chunk: usize,
    backend: &dyn Backend,
    mut on_states: impl FnMut(usize),
) -> Result<Vec<RuleRow>> {
    let checkpoint = Checkpoint { path: checkpoint, fingerprint };
    let states: Vec<usize> = states.iter().collect();
    let mut rows: Vec<RuleRow> = checkpoint.load(resume, |i, row| match states.get(i) {
        Some(&state) => builder.check_row(state, row),
        None => Err(format!("row {} is beyond the {} states of this build", i + 1, states.len())),
    })?;
    on_states(rows.len());
    let all: Vec<_> = all_states().collect();
    while rows.len() < states.len() {
        let todo: Vec<_> = states[rows.len()..].iter().take(chunk.max(1)).map(|&s| all[s]).collect();
        let evals = builder.evaluate(&todo, backend)?;
        for ((key, _), eval) in todo.iter().zip(&evals) {
            rows.push(eval.row(*key as usize, builder.scn));
        }
        checkpoint.save(&rows)?;
        on_states(todo.len());
    }
    Ok(rows)
}
