//! `sifrc import`: real detector data in. `import atspm` counts the detector-on events (code 82)
//! of a high-resolution event log per detector per period and, through a detector map, per
//! approach and movement; `import counts` reads a turning-movement-count CSV. Both write a
//! scenario TOML that every other command takes with `--config`, and say what they did with
//! whatever in the data they could not use.

use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::commands::options::CommonArgs;
use crate::ingest::detectors::{tally_log, DetectorMap, Gap, Role, Tally};
use crate::error::{line_of, Error, Result};
use crate::ingest::eventlog::{format_timestamp, DAY_MS};
use crate::engine::layout::APPROACHES;
use crate::output::format::{json_bytes, rows_csv};
use crate::model::scenario::Scenario;
use crate::ingest::tmc;

#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    #[command(subcommand)]
    pub source: Source,
}

#[derive(clap::Subcommand, Debug)]
pub enum Source {
    /// A high-resolution controller event log (Indiana format, CSV or Parquet) and a detector
    /// map: detector-on events (code 82) counted per period, per approach and movement.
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
    /// Detector map TOML: detector number -> approach, movement and role (README)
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
    #[arg(long, value_enum, default_value_t = Gaps::Scale)]
    pub gaps: Gaps,
    /// Treat every warning (unmapped or silent detectors, gaps) as an error
    #[arg(long)]
    pub strict: bool,
    #[command(flatten)]
    pub template: TemplateArgs,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Gaps {
    Scale,
    Keep,
    Fail,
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

// ---------------------------------------------------------------------------------------------
// The demand both importers produce.

/// Per approach and period: vehicles by movement (left, through, right) and those whose
/// movement the data does not tell.
#[derive(Clone, Debug, Default)]
struct Demand {
    counts: Vec<[[f64; 4]; APPROACHES]>,
}

impl Demand {
    fn new(periods: usize) -> Demand {
        Demand { counts: vec![[[0.0; 4]; APPROACHES]; periods] }
    }
    fn total(&self, i: usize, k: usize) -> f64 {
        self.counts[k][i].iter().sum()
    }
    /// Whether every vehicle of approach `i` was counted by movement.
    fn distinguishes_turns(&self, i: usize) -> bool {
        self.counts.iter().all(|c| c[i][3] == 0.0)
    }
}

/// Approach `i`'s turning shares in period `k`: counted where the data tells them (`counted`), else the
/// template's.
fn shares(demand: &Demand, counted: bool, template: &Scenario, i: usize, k: usize) -> [f64; 3] {
    let total = demand.total(i, k);
    let a = &template.approaches[i];
    if !counted || total == 0.0 {
        return [a.left[0], a.through[0], a.right[0]];
    }
    let c = demand.counts[k][i];
    let round = |x: f64| (x * 1e4).round() / 1e4;
    let (left, right) = (round(c[0] / total), round(c[2] / total));
    [left, round(1.0 - left - right), right]
}

/// The scenario TOML: the template's every table but the demand, then the imported demand.
fn scenario_toml(
    template_text: &str,
    template: &Scenario,
    name: &str,
    header: &str,
    start_min: u32,
    period_s: u32,
    demand: &Demand,
) -> Result<String> {
    let mut table: toml::Table = toml::from_str(template_text).map_err(|e| Error::Parse {
        file: template.origin.clone(),
        line: e.span().map_or(1, |s| line_of(template_text, s.start)),
        msg: e.message().trim().replace('\n', " "),
    })?;
    for key in ["name", "start", "period_s", "periods", "segments", "approach"] {
        table.remove(key);
    }
    let periods = demand.counts.len();
    let mut text = String::new();
    for line in header.lines() {
        let _ = writeln!(text, "# {line}");
    }
    let _ = writeln!(text, "\nname = {}", toml::Value::String(name.to_string()));
    let _ = writeln!(text, "start = \"{:02}:{:02}\"", start_min / 60 % 24, start_min % 60);
    let _ = writeln!(text, "period_s = {period_s}\nperiods = {periods}\n");
    text += &toml::to_string(&table).map_err(|e| Error::Output(format!("toml: {e}")))?;
    let names = ["N", "E", "S", "W"];
    for i in 0..APPROACHES {
        let _ = writeln!(text, "\n[[approach]]\nname = \"{}\"", names[i]);
        // Whether the turns were counted is a property of the whole day: asked once.
        let counted = demand.distinguishes_turns(i);
        let per_period: Vec<[f64; 3]> =
            (0..periods).map(|k| shares(demand, counted, template, i, k)).collect();
        for (m, movement) in ["left", "through", "right"].iter().enumerate() {
            let values: Vec<f64> = per_period.iter().map(|s| s[m]).collect();
            if values.iter().all(|&v| v == values[0]) {
                let _ = writeln!(text, "{movement} = {}", values[0]);
            } else {
                let _ = writeln!(text, "{movement} = {}", number_array(&values));
            }
        }
        let arrivals: Vec<f64> = (0..periods).map(|k| demand.total(i, k)).collect();
        let _ = writeln!(text, "arrivals = {}", number_array(&arrivals));
    }
    Ok(text)
}

/// `[a, b, ...]`, eight to a line.
fn number_array(values: &[f64]) -> String {
    let mut s = String::from("[");
    for (k, v) in values.iter().enumerate() {
        s += if k % 8 == 0 { "\n  " } else { " " };
        let _ = write!(s, "{},", (v * 1e4).round() / 1e4);
    }
    s + "\n]"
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
    let scn = a.common.scenario()?;
    let text = match &a.common.config {
        Some(path) => std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?,
        None => crate::model::scenario::DEFAULT_TOML.to_string(),
    };
    Ok((text, scn))
}

/// One row of `counts.csv`: detector-on events of one detector in one period (the same
/// figures as the atspm package's `actuations` aggregation).
#[derive(Serialize)]
struct CountRow {
    period_start: String,
    detector: i64,
    on_events: u32,
    approach: String,
    movement: String,
    role: String,
    counted: bool,
}

/// What the import did, for `import_report.json` and the terminal.
#[derive(Serialize)]
struct Report {
    log: String,
    controller: Option<i64>,
    first_event: String,
    last_event: String,
    events: u64,
    events_of_controller: u64,
    other_controllers: BTreeMap<i64, u64>,
    exact_duplicates_dropped: u64,
    detector_on_events: u64,
    detector_off_events: u64,
    codes_outside_enumeration: BTreeMap<i64, u64>,
    period_min: u32,
    periods: usize,
    gaps: Vec<Gap>,
    gap_policy: Gaps,
    incomplete_periods: Vec<IncompletePeriod>,
    approaches: Vec<ApproachReport>,
    unmapped_detectors: BTreeMap<i64, u64>,
    silent_detectors: Vec<u32>,
    warnings: Vec<String>,
}

#[derive(Serialize)]
struct IncompletePeriod {
    start: String,
    covered: f64,
}

#[derive(Serialize)]
struct ApproachReport {
    approach: usize,
    counted_by: Option<Role>,
    detectors: Vec<u32>,
    vehicles: f64,
    turning_shares: &'static str,
}

fn run_atspm(a: &AtspmArgs) -> Result<()> {
    let (template_text, template_scn) = template(&a.template)?;
    let map = DetectorMap::load(&a.map)?;
    let file = a.log.display().to_string();
    let tally = tally_log(&a.log, &map, a.period_min, a.max_gap_s)?;
    let (demand, report, rows) = tally_demand(a, &map, &tally)?;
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
    let start_ms = tally.first_period_ms();
    let name = default_name(&a.template, &a.log);
    let header = format!(
        "Imported by `sifrc import atspm` from {} (controller {}), {} to {}.\nDetector-on events \
         (code 82) per {}-minute period; the first period starts {}.\nSee import_report.json beside \
         this file for what the log held besides.",
        a.log.display(),
        report.controller.map_or("-".into(), |c| c.to_string()),
        report.first_event,
        report.last_event,
        a.period_min,
        format_timestamp(start_ms),
    );
    let start_min = (start_ms.rem_euclid(DAY_MS) / 60_000) as u32;
    let text =
        scenario_toml(&template_text, &template_scn, &name, &header, start_min, a.period_min * 60, &demand)?;
    print_report(&report);
    let files = vec![("counts.csv", rows_csv(rows)?), ("import_report.json", json_bytes(&report)?)];
    commit(&a.template, text, files, "import atspm").map(|_| ())
}

/// The approaches' demand from the tally, the report, and the per-detector rows.
fn tally_demand(a: &AtspmArgs, map: &DetectorMap, tally: &Tally) -> Result<(Demand, Report, Vec<CountRow>)> {
    let file = a.log.display().to_string();
    let Some(last_ms) = tally.last_ms() else {
        let what = match map.controller {
            Some(c) => format!("no event of controller {c} (the map's `controller`)"),
            None => "no event".into(),
        };
        return Err(Error::invalid(&file, "events", what));
    };
    let periods = tally.counted_periods();
    let mut warnings = Vec::new();
    let mut demand = Demand::new(periods.len());
    let mut incomplete = Vec::new();
    let period_start = |k: usize| format_timestamp(tally.period_start_ms(k));
    let mut scale = vec![1.0; periods.len()];
    for (j, k) in periods.clone().enumerate() {
        let covered = tally.covered_ms(k);
        if covered == tally.period_ms() {
            continue;
        }
        let fraction = covered as f64 / tally.period_ms() as f64;
        incomplete.push(IncompletePeriod { start: period_start(k), covered: (fraction * 1e4).round() / 1e4 });
        match a.gaps {
            Gaps::Fail => {
                return Err(Error::invalid(
                    &file,
                    "events",
                    format!(
                        "the period from {} is {:.0} % covered (gaps of more than {} s; --gaps fail)",
                        period_start(k),
                        fraction * 100.0,
                        a.max_gap_s
                    ),
                ))
            }
            Gaps::Scale if covered <= 0 => {
                return Err(Error::invalid(
                    &file,
                    "events",
                    format!(
                        "the period from {} holds no data at all (a gap of more than {} s covers it): \
                         its counts cannot be scaled; --gaps keep imports it as zero",
                        period_start(k),
                        a.max_gap_s
                    ),
                ))
            }
            Gaps::Scale => scale[j] = 1.0 / fraction,
            Gaps::Keep => {}
        }
    }
    if !tally.gaps.is_empty() {
        let longest = tally.gaps.iter().map(|g| g.seconds).fold(0.0, f64::max);
        let what = match a.gaps {
            Gaps::Scale => "scaled up to the whole period",
            _ => "kept as logged",
        };
        warnings.push(format!(
            "{} gap(s) of more than {} s in the log (longest {longest} s, from {}); the counts of the {} period(s) they cut into are {what}",
            tally.gaps.len(),
            a.max_gap_s,
            tally.gaps[0].from,
            incomplete.len()
        ));
    }
    let mut rows = Vec::new();
    let mut unmapped = BTreeMap::new();
    for (&det, counts) in &tally.on {
        let mapped = u32::try_from(det).ok().and_then(|d| map.detectors.get(&d));
        let counted = mapped.filter(|d| map.counting_role(d.approach - 1) == Some(d.role));
        if mapped.is_none() && !u32::try_from(det).is_ok_and(|d| map.ignore.contains(&d)) {
            unmapped.insert(det, counts.iter().map(|&c| c as u64).sum());
        }
        for (j, k) in periods.clone().enumerate() {
            let n = counts.get(k).copied().unwrap_or(0);
            if let Some(d) = counted {
                let m = d.movement.single().unwrap_or(3);
                demand.counts[j][d.approach - 1][m] += n as f64 * scale[j];
            }
            rows.push(CountRow {
                period_start: period_start(k),
                detector: det,
                on_events: n,
                approach: mapped.map_or(String::new(), |d| d.approach.to_string()),
                movement: mapped.map_or(String::new(), |d| kebab(&d.movement)),
                role: mapped.map_or(String::new(), |d| kebab(&d.role)),
                counted: counted.is_some(),
            });
        }
    }
    rows.sort_by(|x, y| (&x.period_start, x.detector).cmp(&(&y.period_start, y.detector)));
    let on_total: u64 = tally.on.values().flatten().map(|&c| c as u64).sum();
    if !unmapped.is_empty() {
        let events: u64 = unmapped.values().sum();
        let list: Vec<String> = unmapped.keys().map(|d| d.to_string()).collect();
        warnings.push(format!(
            "detector(s) {} fire ({events} of {on_total} detector-on events) but are not in the map: not counted (map them, or list them in `ignore`)",
            list.join(", ")
        ));
    }
    let silent: Vec<u32> = map
        .detectors
        .keys()
        .copied()
        .filter(|&d| tally.on.get(&(d as i64)).is_none_or(|c| c.iter().all(|&n| n == 0)))
        .collect();
    if !silent.is_empty() {
        let list: Vec<String> = silent.iter().map(|d| d.to_string()).collect();
        warnings.push(format!(
            "mapped detector(s) {} never turned on in the log: their lanes count zero",
            list.join(", ")
        ));
    }
    let mut approaches = Vec::new();
    for i in 0..APPROACHES {
        let role = map.counting_role(i);
        let detectors: Vec<u32> = map
            .detectors
            .iter()
            .filter(|(_, d)| d.approach == i + 1 && Some(d.role) == role)
            .map(|(&n, _)| n)
            .collect();
        let vehicles: f64 = (0..periods.len()).map(|k| demand.total(i, k)).sum();
        if role.is_none() {
            warnings.push(format!("approach {} has no detector in the map: its demand is zero", i + 1));
        } else if vehicles == 0.0 {
            warnings
                .push(format!("approach {}: its counting detectors never fired: its demand is zero", i + 1));
        }
        let turning_shares =
            if role.is_some() && demand.distinguishes_turns(i) { "counted" } else { "template" };
        approaches.push(ApproachReport {
            approach: i + 1,
            counted_by: role,
            detectors,
            vehicles,
            turning_shares,
        });
    }
    if approaches.iter().all(|a| a.vehicles == 0.0) {
        return Err(Error::invalid(
            &a.map.display().to_string(),
            "detectors",
            format!("no mapped detector fired in {file}"),
        ));
    }
    let report = Report {
        log: file,
        controller: tally.controller(),
        first_event: format_timestamp(tally.first_ms()),
        last_event: format_timestamp(last_ms),
        events: tally.events,
        events_of_controller: tally.counted_controller_events,
        other_controllers: tally.other_controllers.clone(),
        exact_duplicates_dropped: tally.duplicates,
        detector_on_events: on_total,
        detector_off_events: tally.off_events,
        codes_outside_enumeration: tally.outside_enumeration.clone(),
        period_min: a.period_min,
        periods: periods.len(),
        gaps: tally.gaps.clone(),
        gap_policy: a.gaps,
        incomplete_periods: incomplete,
        approaches,
        unmapped_detectors: unmapped,
        silent_detectors: silent,
        warnings,
    };
    Ok((demand, report, rows))
}

fn kebab(value: &impl Serialize) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

fn print_report(r: &Report) {
    println!(
        "{}: controller {}, {} to {}: {} events ({} of the controller, {} exact duplicates dropped, {} of other controllers)",
        r.log,
        r.controller.map_or("-".into(), |c| c.to_string()),
        r.first_event,
        r.last_event,
        r.events,
        r.events_of_controller,
        r.exact_duplicates_dropped,
        r.other_controllers.values().sum::<u64>(),
    );
    let outside: u64 = r.codes_outside_enumeration.values().sum();
    println!(
        "  {} detector-on, {} detector-off, {outside} with codes outside the Indiana enumeration (not used); {} periods of {} min, {} incomplete",
        r.detector_on_events,
        r.detector_off_events,
        r.periods,
        r.period_min,
        r.incomplete_periods.len()
    );
    for a in &r.approaches {
        let by = a.counted_by.map_or("no detector".to_string(), |role| {
            format!("{} detectors {:?}", kebab(&role), a.detectors)
        });
        println!(
            "  approach {}: {:.0} vehicles, {by}, turning shares {}",
            a.approach, a.vehicles, a.turning_shares
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Turning-movement counts.

fn run_counts(a: &CountsArgs) -> Result<()> {
    let (template_text, template_scn) = template(&a.template)?;
    let counts = tmc::read(&a.csv)?;
    if !counts.skipped.is_empty() {
        eprintln!("warning: columns {} are not vehicle movements: not used", counts.skipped.join(", "));
    }
    let period_min = counts.period_min;
    let demand =
        Demand { counts: counts.rows.iter().map(|row| row.map(|[l, t, r]| [l, t, r, 0.0])).collect() };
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
        println!("  approach {}: {vehicles:.0} vehicles", i + 1);
    }
    commit(&a.template, text, Vec::new(), "import counts").map(|_| ())
}
