//! `sifrc merge`: the shards of one command (`--shard I/N` on a cluster's job array) back
//! into exactly the outputs the command writes on one machine. The shards' manifests carry
//! the command's own arguments; they are parsed as that command parses them, so the outputs
//! are rendered by the command's own code.

use clap::{Args, FromArgMatches};
use std::path::PathBuf;

use crate::commands::rulebase::{self, RulebaseArgs};
use crate::commands::sweep::{self, SweepArgs};
use crate::error::{Error, Result};
use crate::shard::set::{load_set, ShardSet};

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard folders (shard-I-of-N, as `--shard` writes them), or folders that hold them
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the merged outputs go [default: the command's own: results/sweep, results/rulebase.csv]
    #[arg(long, short = 'o', value_name = "PATH")]
    pub out: Option<PathBuf>,
}

pub fn run(a: &MergeArgs) -> Result<()> {
    let set = load_set(&a.dirs)?;
    match set.command.as_str() {
        "sweep" => {
            let mut args: SweepArgs = parse("sweep", &set)?;
            args.common.out.clone_from(&a.out);
            sweep::merge(&args, &set)
        }
        "rulebase" => {
            let mut args: RulebaseArgs = parse("rulebase", &set)?;
            args.common.out.clone_from(&a.out);
            rulebase::merge(&args, &set)
        }
        other => Err(Error::Merge(format!("shards of '{other}', which sifrc does not shard"))),
    }
}

/// The shards' arguments as command `name` parses them.
fn parse<A: Args + FromArgMatches>(name: &'static str, set: &ShardSet) -> Result<A> {
    let command = A::augment_args(clap::Command::new(name).no_binary_name(true));
    let bad = |e: clap::Error| {
        let first =
            e.to_string().lines().next().unwrap_or_default().trim_start_matches("error: ").to_string();
        Error::Merge(format!(
            "the shards' arguments {:?} are not ones `sifrc {name}` takes: {first}",
            set.info.args
        ))
    };
    let matches = command.try_get_matches_from(&set.info.args).map_err(bad)?;
    A::from_arg_matches(&matches).map_err(bad)
}
