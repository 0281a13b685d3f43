//! `sifrc import`: real detector data in. `import atspm` counts the detector-on events (code 82)
//! of a high-resolution event log per detector per period and, through a detector map, per
//! approach and movement; `import counts` reads a turning-movement-count CSV. Both write a
//! scenario TOML that every other command takes with `--config`, and say what they did with
//! whatever in the data they could not use.

use std::path::{Path, PathBuf};

use crate::commands::options::{choice, Choice, CommonArgs};
use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::ingest::atspm::{print_report, tally_demand, AtspmImport, GapPolicy};
use crate::ingest::demand::{scenario_toml, MovementCounts};
use crate::ingest::detector_map::DetectorMap;
use crate::ingest::eventlog::{format_timestamp, DAY_MS};
use crate::ingest::phase_events::{summaries, timing_rows, RecordedTiming};
use crate::ingest::tally::tally_log;
use crate::ingest::tmc;
use crate::model::scenario::{Scenario, DEFAULT_TOML};
use crate::output::format::{json_bytes, rows_csv};

#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    #[command(subcommand)]
    pub source: Source,
}

#[derive(clap::Subcommand, Debug)]
pub enum Source {
    /// A high-resolution controller event log (Indiana format, CSV or Parquet) and a detector
    /// map: detector-on events (code 82) counted per period, per approach and movement, and the
    /// phase events recorded as the timing the controller operated (`--methods field`).
    Atspm(AtspmArgs),
    /// A turning-movement-count CSV: one row per interval, a column per approach and movement
    /// (layout in the README).
    Counts(CountsArgs),
}

/// What both importers take besides their data.
#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for scenario.toml (and, from an event log, counts.csv and import_report.json) [default: results/import]")))]
#[command(mut_arg("config", |a| a.help(
    "Template scenario: everything but the demand (signal timing, plant, arrivals, controllers) comes from it \
     [default: the built-in configs/abshar.toml]"
)))]
// Nothing is simulated: the seed, the backend and the memory cap do not apply.
#[command(mut_arg("seed", |a| a.hide(true)), mut_arg("backend", |a| a.hide(true)), mut_arg("max_memory", |a| a.hide(true)))]
pub struct TemplateArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Name of the scenario written [default: the data file's name]
    #[arg(long)]
    pub name: Option<String>,
}

#[derive(clap::Args, Debug)]
pub struct AtspmArgs {
    /// The event log: CSV with a header (timestamp, controller id, event code, parameter, under
    /// the names ATSPM exports use) or Parquet
    pub log: PathBuf,
    /// Detector map: a TOML of detector number -> approach, movement and role, or -> NEMA phase
    /// and function; or the controller's detector configuration CSV (phase, detector,
    /// function per row). Phases are read against the template's intersection (README)
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Period length in minutes; periods start at midnight and every multiple after
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u32).range(1..=1440))]
    pub period_min: u32,
    /// A stretch of the log longer than this with no event at all is a gap
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(1..=86_400))]
    pub max_gap_s: u32,
    /// What to do with periods a gap cuts into: scale their counts up to the whole period
    /// (a period with no data at all is an error), keep them as logged, or fail
    #[arg(long, value_parser = choice::<GapPolicy>(), default_value_t = GapPolicy::Scale)]
    pub gaps: GapPolicy,
    /// Treat every warning (unmapped or silent detectors, gaps) as an error
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub template: TemplateArgs,
}

impl Choice for GapPolicy {
    fn all() -> &'static [Self] {
        &GapPolicy::ALL
    }
    fn name(self) -> &'static str {
        GapPolicy::name(self)
    }
    fn help(self) -> Option<&'static str> {
        None
    }
}

#[derive(clap::Args, Debug)]
pub struct CountsArgs {
    /// The turning-movement-count CSV
    pub csv: PathBuf,
    #[command(flatten)]
    pub template: TemplateArgs,
}

pub fn run(a: &ImportArgs) -> Result<()> {
    match &a.source {
        Source::Atspm(a) => run_atspm(a),
        Source::Counts(a) => run_counts(a),
    }
}

/// Check the scenario text as every command will read it, then write it with the report.
fn commit(
    template: &TemplateArgs,
    text: String,
    files: Vec<(&str, Vec<u8>)>,
    command: &str,
) -> Result<Scenario> {
    let out = template.common.output("results/import")?;
    out.check_folder()?;
    let written = out.path().join("scenario.toml").display().to_string();
    let scn = Scenario::parse(&text, &written)?;
    let mut all = vec![("scenario.toml", text.into_bytes())];
    all.extend(files);
    out.commit_folder(command, &all)?;
    Ok(scn)
}

fn default_name(template: &TemplateArgs, data: &Path) -> String {
    template
        .name
        .clone()
        .unwrap_or_else(|| data.file_stem().map_or("imported".into(), |s| s.to_string_lossy().into_owned()))
}

fn template(a: &TemplateArgs) -> Result<(String, Scenario)> {
    // Any intersection: the import writes a scenario, it runs no plant.
    let scn = a.common.scenario()?;
    let text = match &a.common.config {
        Some(path) => std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?,
        None => DEFAULT_TOML.to_string(),
    };
    Ok((text, scn))
}

fn run_atspm(a: &AtspmArgs) -> Result<()> {
    let (template_text, template_scn) = template(&a.template)?;
    let map = DetectorMap::load(&a.map, &template_scn.intersection)?;
    let file = a.log.display().to_string();
    let tally = tally_log(&a.log, &map, a.period_min, a.max_gap_s)?;
    let import = AtspmImport {
        log: a.log.clone(),
        map: a.map.clone(),
        period_min: a.period_min,
        max_gap_s: a.max_gap_s,
        gaps: a.gaps,
    };
    let (demand, mut report, rows) = tally_demand(&import, &map, &tally)?;
    let start_ms = tally.first_period_ms();
    let name = default_name(&a.template, &a.log);
    let controller = report.controller.map_or("-".into(), |c| c.to_string());
    let header = format!(
        "Imported by `sifrc import atspm` from {} (controller {controller}), {} to {}.\nDetector-on events \
         (code 82) per {}-minute period; the first period starts {}.\nSee import_report.json beside \
         this file for what the log held besides.",
        a.log.display(),
        report.first_event,
        report.last_event,
        a.period_min,
        format_timestamp(start_ms),
    );
    let start_min = (start_ms.rem_euclid(DAY_MS) / 60_000) as u32;
    let mut text =
        scenario_toml(&template_text, &template_scn, &name, &header, start_min, a.period_min * 60, &demand)?;
    let greens = tally.phases.field_greens(start_ms, demand.counts.len() as u32 * a.period_min * 60);
    let source = format!("{} (controller {controller})", a.log.display());
    let timing =
        RecordedTiming { greens: &greens, events: &tally.phases, by_phase: map.by_phase(), start_ms };
    let mut files = vec![("counts.csv", rows_csv(rows)?)];
    match timing.table(&text, &template_scn, &file, &source)? {
        Ok(table) => {
            text += &table;
            files.push(("field_timing.csv", rows_csv(timing_rows(&greens, start_ms))?));
            report.phases = summaries(&greens);
        }
        Err(why) => report.warnings.push(why),
    }
    if a.strict && !report.warnings.is_empty() {
        return Err(Error::Usage(format!(
            "{file}: {} warning(s) and --strict (the first: {})",
            report.warnings.len(),
            report.warnings[0]
        )));
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    print_report(&report);
    files.push(("import_report.json", json_bytes(&report)?));
    commit(&a.template, text, files, "import atspm").map(|_| ())
}

fn run_counts(a: &CountsArgs) -> Result<()> {
    let (template_text, template_scn) = template(&a.template)?;
    let counts = tmc::read(&a.csv)?;
    if !counts.skipped.is_empty() {
        eprintln!("warning: columns {} are not vehicle movements: not used", counts.skipped.join(", "));
    }
    let period_min = counts.period_min;
    let demand = MovementCounts {
        counts: counts.rows.iter().map(|row| row.map(|[l, t, r]| [l, t, r, 0.0])).collect(),
    };
    let name = default_name(&a.template, &a.csv);
    let header = format!(
        "Imported by `sifrc import counts` from {}: {} rows of {period_min} minutes.",
        a.csv.display(),
        demand.counts.len()
    );
    let start_min = counts.start_min.rem_euclid(24 * 60) as u32;
    let text =
        scenario_toml(&template_text, &template_scn, &name, &header, start_min, period_min * 60, &demand)?;
    for i in 0..APPROACHES {
        let vehicles: f64 = (0..demand.counts.len()).map(|k| demand.total(i, k)).sum();
        crate::say!("  approach {}: {vehicles:.0} vehicles", i + 1);
    }
    commit(&a.template, text, Vec::new(), "import counts").map(|_| ())
}
