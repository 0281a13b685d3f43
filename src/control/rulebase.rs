//! Building the fuzzy rule base offline by batched simulation (paper sections 2 and 4.1; 625
//! states with the paper's five density levels). For each state: the flows that give its four
//! densities with no initial queue, R replications of arrivals, every feasible split simulated
//! for every replication, and the mean of the per-replication optima as the rule's green.

use rayon::prelude::*;

use crate::control::fuzzy::{Levels, RuleRow};
use crate::control::settings::Objective;
use crate::engine::batch::{initial_state, Backend, Reused};
use crate::engine::budget::{Cost, ENTRY_BYTES, JOB_BYTES};
use crate::engine::layout::*;
use crate::error::{Error, Result};
use crate::model::arrivals::generate_approach;
use crate::model::scenario::{check_arrivals, short, Approach, Scenario};
use crate::model::signal::period_job;
use crate::model::signal::{least_delay, Demand};
use crate::model::streams;
use crate::output::checkpoint::Checkpoint;
use crate::shard::Units;

/// What a build depends on; printed in the file header and checked on resume.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildSpec {
    pub reps: usize,
    pub seed: u64,
    pub levels: Levels,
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
    /// all in one batch (laid out in `reused`).
    pub fn evaluate(
        &self,
        states: &[(u64, [f64; APPROACHES])],
        backend: &dyn Backend,
        reused: &mut Reused,
    ) -> Result<Vec<StateEval>> {
        self.lay_out(states, reused);
        Ok(self.evals(reused.run(backend)?))
    }

    /// Every feasible split over every replication of each state, as the jobs of `reused`'s
    /// batch.
    fn lay_out(&self, states: &[(u64, [f64; APPROACHES])], reused: &mut Reused) {
        let scn = self.scn;
        // Drawing arrivals is serial per stream but independent across streams: do it in parallel.
        let replications: Vec<Vec<Vec<u32>>> = states
            .par_iter()
            .flat_map_iter(|&(key, densities)| {
                let flows = self.flows(densities);
                (0..self.spec.reps).map(move |rep| self.replication(&flows, key, rep))
            })
            .collect();
        let plans: Vec<_> =
            scn.feasible_greens(scn.cycle).map(|g| scn.two_phase_plan(scn.cycle, g)).collect();
        // Only the delay picks a rule's green.
        let measures = Objective::Delay.measures();
        let batch = reused.start(scn.plant_params());
        for (k, vehicles) in replications.iter().enumerate() {
            let table = batch.add_table(vehicles);
            let cycle_pos = self.start_position(k % self.spec.reps);
            for plan in &plans {
                let start = PlantState { cycle_pos, green: plan.green, ..initial_state(scn.cycle) };
                batch.jobs.push(Job { measures, ..period_job(start, plan, table, scn.period_s) });
            }
        }
    }

    /// The states' evaluations from the results of their batch (`lay_out`).
    fn evals(&self, results: &[JobResult]) -> Vec<StateEval> {
        let greens: Vec<u32> = self.scn.feasible_greens(self.scn.cycle).collect();
        let per_state = self.spec.reps * greens.len();
        results
            .chunks(per_state)
            .map(|state| StateEval {
                greens: greens.clone(),
                delays: state
                    .chunks(greens.len())
                    .map(|rep| rep.iter().map(JobResult::total_delay).collect())
                    .collect(),
            })
            .collect()
    }

    /// What the rule base is built with.
    pub fn spec(&self) -> &BuildSpec {
        &self.spec
    }

    /// The density sets of the rule base being built.
    pub fn levels(&self) -> Levels {
        self.spec.levels
    }

    /// The scenario the rule base is built for.
    pub fn scenario(&self) -> &'a Scenario {
        self.scn
    }

    /// Where in the cycle replication `rep` starts: where the rep-th period boundary of a day
    /// falls (0 and C/2 alternately with the defaults, as 900 s is 7.5 cycles). Starting all
    /// replications at a cycle start would favour phase A, which would then get the extra
    /// half cycle of every period.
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
        let densest = self.spec.levels.state_densities(self.spec.levels.states() - 1);
        let vehicles = 1.2 * self.flows(densest).iter().sum::<f64>() + 100.0;
        let tables = chunk as f64 * reps;
        Cost {
            // Two batches: the next one is laid out while one walks (`build`).
            bytes: 2.0 * (tables * (112.0 + 2.0 * vehicles * ENTRY_BYTES) + tables * splits * JOB_BYTES),
            jobs: states as f64 * reps * splits,
            isec: states as f64 * reps * splits * self.scn.period_s as f64,
        }
    }

    /// Why `row` cannot be row `index` of this build (a checkpoint is untrusted input).
    pub fn check_row(&self, index: usize, row: &RuleRow) -> std::result::Result<(), String> {
        let levels = self.spec.levels;
        let expected = levels.state_levels(index).map(|l| l as u8 + 1);
        if index >= levels.states() || row.levels() != expected {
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

impl StateEval {
    /// Each replication's least-delay green (`signal::least_delay`) at the scenario's cycle.
    pub fn optima(&self, scn: &Scenario) -> Vec<u32> {
        let plans: Vec<_> =
            self.greens.iter().map(|&green_a| scn.two_phase_plan(scn.cycle, green_a)).collect();
        let equal: Vec<_> = scn.equal_split(scn.cycle).into_iter().collect();
        self.delays.iter().map(|d| self.greens[least_delay(d, &plans, &equal, scn.cycle)]).collect()
    }

    /// The rule row: mean of the optima, their spread, and the share within 2 s of the mode.
    pub fn row(&self, index: usize, scn: &Scenario, levels: Levels) -> RuleRow {
        let optima = self.optima(scn);
        let n = optima.len() as f64;
        let mean = optima.iter().map(|&g| g as f64).sum::<f64>() / n;
        let var = optima.iter().map(|&g| (g as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        let mode = mode(&optima);
        let within = optima.iter().filter(|&&g| g.abs_diff(mode) <= 2).count() as f64 / n;
        let levels = levels.state_levels(index).map(|l| l as u8 + 1);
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
pub fn parse_state(text: &str, sets: Levels) -> Result<(u64, [f64; APPROACHES])> {
    let bad = || {
        Error::Usage(format!("--explain: '{text}' is not four levels 1-{} or four densities", sets.count()))
    };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != APPROACHES {
        return Err(bad());
    }
    if parts.iter().all(|p| !p.contains('.')) {
        let levels: Vec<usize> =
            parts.iter().map(|p| p.parse::<usize>().map_err(|_| bad())).collect::<Result<_>>()?;
        if levels.iter().any(|l| !(1..=sets.count()).contains(l)) {
            return Err(bad());
        }
        let index = sets.state_index([levels[0] - 1, levels[1] - 1, levels[2] - 1, levels[3] - 1]);
        return Ok((index as u64, sets.state_densities(index)));
    }
    let d: Vec<f64> = parts.iter().map(|p| p.parse::<f64>().map_err(|_| bad())).collect::<Result<_>>()?;
    if d.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(bad());
    }
    // Raw densities get keys of their own, away from the states' (at most 6561).
    let key = d.iter().fold(1u64 << 40, |k, x| k.rotate_left(13) ^ x.to_bits());
    Ok((key, [d[0], d[1], d[2], d[3]]))
}

/// All states in order, as `(key, densities)` for `Builder::evaluate`.
pub fn all_states(levels: Levels) -> impl Iterator<Item = (u64, [f64; APPROACHES])> {
    (0..levels.states()).map(move |s| (s as u64, levels.state_densities(s)))
}

/// The `#` header of a rule-base file: what it is and the command that makes it again.
pub fn header(scn: &Scenario, spec: &BuildSpec, command: &str) -> Vec<String> {
    vec![
        format!("sifrc fuzzy rule base for scenario '{}' ({})", scn.name, scn.origin),
        format!("made by: {command}"),
        format!("reps = {}, seed = {}", spec.reps, spec.seed),
        format!(
            "road1..road4: density level 1-{} of each approach (set centres {}, Eq. 2)",
            spec.levels.count(),
            spec.levels.centres_text()
        ),
        "green_a: mean over the replications of the least-delay phase-A green (s); green_std: their \
         standard deviation; within_2s: share of replications within 2 s of the most frequent optimum"
            .into(),
    ]
}

/// What a build's checkpoint must have been made with: its header, and the scenario's content.
pub fn fingerprint(header: &[String], scn: &Scenario) -> String {
    format!("{}\nscenario digest {:016x}", header.join("\n"), scn.digest)
}

/// A build of `states` (all, or a shard's), `chunk` states per batch, kept in `checkpoint`.
pub struct Build<'a> {
    pub builder: &'a Builder<'a>,
    pub states: Units,
    pub chunk: usize,
    pub checkpoint: Checkpoint,
}

/// Build the rows of `b.states`. After each batch its rows are appended to the checkpoint;
/// with `resume`, the rows of a checkpoint with the same fingerprint are kept.
pub fn build(b: &Build, backend: &dyn Backend, mut on_states: impl FnMut(usize)) -> Result<Vec<RuleRow>> {
    let states: Vec<usize> = b.states.iter().collect();
    let (mut rows, mut log) = b.checkpoint.open(|i, row: &RuleRow| match states.get(i) {
        Some(&state) => b.builder.check_row(state, row),
        None => Err(format!("row {} is beyond the {} states of this build", i + 1, states.len())),
    })?;
    on_states(rows.len());
    let all: Vec<_> = all_states(b.builder.spec.levels).collect();
    let chunks: Vec<Vec<_>> =
        states[rows.len()..].chunks(b.chunk.max(1)).map(|c| c.iter().map(|&s| all[s]).collect()).collect();
    let builder = &b.builder;
    let [mut this, mut next] = [Reused::default(), Reused::default()];
    if let Some(first) = chunks.first() {
        builder.lay_out(first, &mut this);
    }
    for (n, todo) in chunks.iter().enumerate() {
        // The next chunk's arrivals and layout, serial in part, overlap this chunk's walk, so
        // that no core idles while they are made.
        let (evals, ()) = rayon::join(
            || this.run(backend).map(|results| builder.evals(results)),
            || chunks.get(n + 1).into_iter().for_each(|c| builder.lay_out(c, &mut next)),
        );
        for ((key, _), eval) in todo.iter().zip(&evals?) {
            let row = eval.row(*key as usize, builder.scn, builder.spec.levels);
            log.append(&row)?;
            rows.push(row);
        }
        on_states(todo.len());
        std::mem::swap(&mut this, &mut next);
    }
    Ok(rows)
}
