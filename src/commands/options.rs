//! The options the commands share, parsed here at the edge into the domain's plain settings:
//! the scenario, the seed, the backend and where outputs go; the methods and how they
//! decide; the shard of a job array. Also how clap takes a domain enum by name.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use std::path::{Path, PathBuf};

use std::sync::Arc;

use crate::control::fuzzy::RuleBase;
use crate::control::lineup::Lineup;
use crate::control::method::{Method, Prediction};
use crate::control::policy::Controller;
use crate::control::settings::{Cycles, Objective, Settings};
use crate::engine::batch::Backend;
use crate::engine::budget::{self, Cost};
use crate::error::{Error, Result};
use crate::gpu::fallback::{self, BackendChoice};
use crate::model::scenario::Scenario;
use crate::output::folder::Output;
use crate::shard::Shard;

/// A domain enum the command line takes by name: its values, their names and one-line help.
pub trait Choice: Copy + Send + Sync + 'static {
    fn all() -> &'static [Self];
    fn name(self) -> &'static str;
    /// Its line in `--help`, if it has one.
    fn help(self) -> Option<&'static str>;
}

/// The parser of a `Choice`: its names are clap's possible values (listed in `--help` and in
/// the error for any other word).
pub fn choice<T: Choice>() -> impl TypedValueParser<Value = T> {
    let values = T::all().iter().map(|v| {
        let value = PossibleValue::new(v.name());
        match v.help() {
            Some(help) => value.help(help),
            None => value,
        }
    });
    PossibleValuesParser::new(values)
        .map(|name| *T::all().iter().find(|v| v.name() == name).expect("one of the possible values"))
}

/// `Choice` for enums with `ALL`, `name` and `summary` (the help of each value).
macro_rules! summarized_choice {
    ($($t:ty),*) => {$(
        impl Choice for $t {
            fn all() -> &'static [Self] {
                &<$t>::ALL
            }
            fn name(self) -> &'static str {
                <$t>::name(self)
            }
            fn help(self) -> Option<&'static str> {
                Some(self.summary())
            }
        }
    )*};
}

summarized_choice!(Method, Prediction, BackendChoice);

#[derive(clap::Args, Debug, Clone)]
pub struct CommonArgs {
    /// Scenario TOML file [default: the built-in configs/abshar.toml]
    #[arg(long, short = 'c', value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed of the random arrivals; the same seed gives the same arrivals
    #[arg(long, short = 's', default_value_t = 1)]
    pub seed: u64,
    /// Where the plant runs: auto picks a real GPU when there is one, else the CPU; cpu and
    /// gpu give bit-identical results. On the CPU, candidates of one arrival table walk
    /// together in SIMD lanes (AVX-512, AVX2 or portable, the widest the CPU has);
    /// SIFRC_CPU_KERNEL=scalar|portable|avx2|avx512|avx512x2|avx512bw picks the plant instead
    #[arg(long, value_parser = choice::<BackendChoice>(), default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Where the outputs go (each command's help gives its default)
    #[arg(long, short = 'o', value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// Refuse to start a command estimated to need more memory than this (e.g. 512M, 8G)
    /// [default: the memory free when it starts]
    #[arg(long, value_name = "SIZE", value_parser = budget::parse_size)]
    pub max_memory: Option<u64>,
}

impl CommonArgs {
    /// The scenario: the given file, or the built-in one.
    pub fn scenario(&self) -> Result<Scenario> {
        if let Some(config) = &self.config {
            plain_path("--config", config)?;
        }
        Scenario::load_or_default(self.config.as_deref())
    }

    /// Refuse `command` if `cost` would not fit (`budget::Cost::check`).
    pub fn afford(&self, cost: &Cost, command: &str, flags: &str) -> Result<()> {
        cost.check(command, flags, self.max_memory)
    }

    pub fn open_backend(&self) -> Result<Box<dyn Backend>> {
        fallback::open(self.backend)
    }

    /// `--out` (or the command's default), locked for this run.
    pub fn output(&self, default: &str) -> Result<Output> {
        self.output_at(self.out.as_deref().unwrap_or(Path::new(default)))
    }

    /// `out` (a place `--out` decides), locked for this run.
    pub fn output_at(&self, out: &Path) -> Result<Output> {
        plain_path("--out", out)?;
        Output::lock(out, &command_line().join(" "))
    }

    /// The folder of a shard's folder: `--out`, or `default`.
    pub fn shard_output(&self, shard: &Shard, default: &str) -> Result<Output> {
        let set = self.out.clone().unwrap_or_else(|| PathBuf::from(default));
        shard.output(&set, |folder| self.output_at(folder))
    }
}

/// This process's command line; an argument that is not UTF-8 (a path) as its lossy text.
pub fn command_line() -> Vec<String> {
    std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect()
}

/// The arguments of this process's command as a shard records them: after the subcommand,
/// without the options that do not change what it computes (`--shard`, `--out`, `--resume`).
pub fn recorded_args() -> Vec<String> {
    let mut out = Vec::new();
    let mut args = command_line().into_iter().skip(2);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--resume" => {}
            "--shard" | "--out" | "-o" => {
                args.next();
            }
            _ if a.starts_with("--shard=") || a.starts_with("--out=") || a.starts_with("-o") => {}
            _ => out.push(a),
        }
    }
    out
}

/// Paths are written into headers and manifests: one with a control character (a newline)
/// would make a file the tool cannot read back.
fn plain_path(flag: &str, path: &Path) -> Result<()> {
    let text = path.to_string_lossy();
    if text.is_empty() || text.chars().any(char::is_control) {
        return Err(Error::Usage(format!(
            "{flag} '{}': a path must be non-empty, with no control characters",
            text.escape_debug()
        )));
    }
    Ok(())
}

/// How the controllers decide (`Settings`).
#[derive(clap::Args, Debug, Clone)]
pub struct SettingsArgs {
    /// Prediction of the coming period's arrivals
    #[arg(long, value_parser = choice::<Prediction>(), default_value_t = Settings::default().prediction)]
    pub prediction: Prediction,
    /// Replications of the controllers' internal model per candidate plan (the searching
    /// methods: realtime, fuzzy-real and the joint searches); see docs/model.md for the choice
    /// of default
    #[arg(long, default_value_t = Settings::default().internal_reps, value_name = "N")]
    pub internal_reps: usize,
    /// Half-width of the fuzzy-real search window, seconds
    #[arg(long = "window", default_value_t = Settings::default().window_s, value_name = "S")]
    pub window_s: u32,
    /// pretimed/segmented: Webster's optimal cycle C0 = (1.5L+5)/(1-Y) instead of the scenario's
    #[arg(long)]
    pub webster_cycle: bool,
    /// Cycle lengths of the joint searches (realtime-cycle, fuzzy-real-cycle), FIRST:LAST:STEP
    /// seconds
    #[arg(long, default_value_t = Settings::default().cycles, value_name = "A:B:STEP")]
    pub cycles: Cycles,
    /// What the searching methods minimise: `delay` (veh·s), or `pi:K`, TRANSYT's performance
    /// index, delay plus K seconds per stop (the rule base is built on delay)
    #[arg(long, default_value_t = Settings::default().objective, value_name = "delay|pi:K")]
    pub objective: Objective,
    /// Grid step of the splits realtime and realtime-cycle weigh, s: each barrier side's
    /// length and each phase's green from its minimum in steps of it [default: the smallest
    /// whose splits stay within --candidates; 1 s on the paper's two phases]
    #[arg(long, value_name = "SECONDS", value_parser = clap::value_parser!(u32).range(1..=3600))]
    pub split_step: Option<u32>,
    /// The most candidate plans one realtime or realtime-cycle decision weighs, each on every
    /// internal replication (it sets the default --split-step)
    #[arg(long, default_value_t = Settings::default().candidates, value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub candidates: u64,
}

impl SettingsArgs {
    pub fn settings(&self) -> Settings {
        Settings {
            prediction: self.prediction,
            internal_reps: self.internal_reps,
            window_s: self.window_s,
            webster_cycle: self.webster_cycle,
            cycles: self.cycles,
            objective: self.objective,
            split_step: self.split_step,
            candidates: self.candidates,
        }
    }
}

/// The methods a command runs, and the rule base of the fuzzy ones (`Lineup`).
#[derive(clap::Args, Debug, Clone)]
pub struct LineupArgs {
    /// Methods to run, comma-separated [default: all but field; on a phasing other than the
    /// paper's two phases, those that run on it]
    #[arg(long, short = 'm', value_parser = choice::<Method>(), value_delimiter = ',')]
    pub methods: Option<Vec<Method>>,
    /// Rule base of `fuzzy` and `fuzzy-real` (CSV: road1..road4 levels 1-5, green_a).
    /// Default: configs/rulebase-abshar.csv (built in) for the built-in scenario; for another
    /// scenario, build one with `sifrc rulebase --config FILE`
    #[arg(long, value_name = "FILE")]
    pub rules: Option<PathBuf>,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

impl LineupArgs {
    pub fn lineup(&self) -> Lineup {
        Lineup {
            methods: self.methods.clone(),
            rules: self.rules.clone(),
            settings: self.settings.settings(),
        }
    }
}

#[derive(clap::Args, Debug, Clone, Default)]
pub struct ShardArgs {
    /// Do only shard I of N (numbered from 0), every N-th unit of the work from the I-th, into
    /// OUT/shard-I-of-N with a manifest, for `sifrc merge`; `slurm` takes I and N from the job array
    /// (SLURM_ARRAY_TASK_ID within SLURM_ARRAY_TASK_MIN..MAX); `slurm/N` takes I from
    /// SLURM_ARRAY_TASK_ID and N as given (to rerun one task alone, which sees only its own
    /// index). Without it a command never shards itself
    #[arg(long, value_name = "I/N|slurm|slurm/N")]
    pub shard: Option<String>,
}

impl ShardArgs {
    /// The shard asked for, Slurm's variables read from the environment.
    pub fn shard(&self) -> Result<Option<Shard>> {
        self.shard.as_deref().map(|s| Shard::parse(s, |k| std::env::var(k).ok())).transpose()
    }
}

/// One method's day (or one plan's), as the exports take it.
#[derive(clap::Args, Debug)]
pub struct DayMethodArgs {
    /// The method whose day is exported
    #[arg(long, value_parser = choice::<Method>(), default_value_t = Method::FuzzyReal)]
    pub method: Method,
    /// Instead of a method's plans, one plan all day, as `sifrc simulate --plan` takes it:
    /// `fixed`, `webster`, the green of phase A in seconds (the paper's phasing), or
    /// `PHASE:SECONDS,...` for every phase
    #[arg(long, value_name = "fixed|webster|SECONDS|P:G,...", conflicts_with = "method")]
    pub plan: Option<String>,
    /// Rule base of `fuzzy` and `fuzzy-real` [default: the shipped one, for the built-in scenario]
    #[arg(long, value_name = "FILE")]
    pub rules: Option<PathBuf>,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

impl DayMethodArgs {
    /// What the export says it holds: the method, or the plan.
    pub fn label(&self) -> String {
        self.plan.as_ref().map_or(self.method.name().to_string(), |p| format!("plan {p}"))
    }

    /// The controller that runs the day: the plan all day, or the method (which must be able
    /// to time the scenario's phasing).
    pub fn controller(&self, scn: &Scenario) -> Result<Controller> {
        if let Some(plan) = &self.plan {
            return Ok(Controller::constant(scn.parse_plan(plan)?, scn.periods));
        }
        self.method.check_phasing(scn)?;
        let rules = match self.method.needs_rules() {
            true => Some(Arc::new(RuleBase::for_scenario(scn, self.rules.as_deref())?)),
            false => None,
        };
        Controller::new(self.method, scn, &self.settings.settings(), rules)
    }
}
