//! The command line: options in, one call per command. Each command's options, and what it
//! prints and writes, live in the module of its name; what it computes lives in the layers
//! below.

pub mod bench;
pub mod compare;
pub mod export_atspm;
pub mod export_sumo;
pub mod import;
pub mod merge;
pub mod options;
pub mod phasing;
pub mod rulebase;
pub mod simulate;
pub mod sweep;

use clap::{Parser, Subcommand};

use crate::commands::bench::BenchArgs;
use crate::commands::compare::CompareArgs;
use crate::commands::export_atspm::ExportAtspmArgs;
use crate::commands::export_sumo::ExportArgs;
use crate::commands::import::ImportArgs;
use crate::commands::merge::MergeArgs;
use crate::commands::phasing::PhasingArgs;
use crate::commands::rulebase::RulebaseArgs;
use crate::commands::simulate::SimulateArgs;
use crate::commands::sweep::SweepArgs;
use crate::error::Result;

#[derive(Parser, Debug)]
#[command(
    name = "sifrc",
    version,
    about = "Optimal control of a signalized intersection (SIFRC, hierarchical fuzzy-real control)",
    long_about = "Simulates a four-approach, two-phase signalized intersection second by second \
                  (integer vertical-queue plant), on the CPU or on a GPU with bit-identical results.\n\n\
                  With no subcommand, runs `compare` (every timing method: the paper's six and four \
                  more) on the built-in default scenario (an imitation of the paper's Abshar \
                  intersection, 06:00-22:00)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run every timing method (the paper's six and four more) on the same day of arrivals and
    /// compare them.
    Compare(CompareArgs),
    /// Build the 625-state fuzzy rule base by batched simulation, or explain one state.
    Rulebase(RulebaseArgs),
    /// Monte-Carlo sweep: many simulated days per method (and per demand level), with 95% CIs.
    Sweep(SweepArgs),
    /// Simulate one day under one fixed plan; print a per-period table and a day summary.
    Simulate(SimulateArgs),
    /// Export one method's day as an Eclipse SUMO scenario (network with its lane groups and
    /// bays, the very vehicles, the signal program; optionally SUMO's NEMA controller) that
    /// SUMO runs as it is.
    ExportSumo(ExportArgs),
    /// Export one method's simulated days as a controller's high-resolution event log (Indiana
    /// event codes: phase intervals and terminations, detector and pedestrian events; CSV and
    /// Parquet) with its detector configuration, for `import atspm` and any ATSPM tool.
    ExportAtspm(ExportAtspmArgs),
    /// Measure plant throughput (isec/s) on decision-shaped batches; for a GPU, end to end
    /// (uploads and readbacks included), the kernel alone (data already on the device), and
    /// the CPU in the same run for the ratio.
    Bench(BenchArgs),
    /// Put the shards of a sweep or rule base (`--shard I/N`, e.g. the tasks of a Slurm job
    /// array) back together: exactly the outputs of the same command run on one machine,
    /// compute times aside. Refuses a missing, duplicate, cut or foreign shard.
    Merge(MergeArgs),
    /// Import real detector data (an ATSPM event log with a detector map, or a
    /// turning-movement-count CSV) as a scenario TOML for `--config`.
    Import(ImportArgs),
    /// Check an intersection's NEMA dual-ring phasing, lanes and left turns, and time it: the
    /// design hour's flow ratios, each left turn against the guideline for protection, a Webster
    /// or fixed plan as a ring-barrier diagram and second-by-second signal states, and the
    /// number of feasible splits a search would weigh.
    Phasing(PhasingArgs),
}

pub fn run(cli: Cli) -> Result<()> {
    // `sifrc` alone is `sifrc compare` with every default.
    let command = cli.command.unwrap_or_else(|| match Cli::parse_from(["sifrc", "compare"]).command {
        Some(command) => command,
        None => unreachable!("`sifrc compare` parses as a command"),
    });
    match command {
        Command::Compare(a) => compare::run(&a),
        Command::Rulebase(a) => rulebase::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::ExportSumo(a) => export_sumo::run(&a),
        Command::ExportAtspm(a) => export_atspm::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Merge(a) => merge::run(&a),
        Command::Import(a) => import::run(&a),
        Command::Phasing(a) => phasing::run(&a),
    }
}
