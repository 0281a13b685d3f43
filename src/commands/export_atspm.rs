//! `sifrc export-atspm`: one method's simulated days (or one plan's) as a controller's
//! high-resolution event log, with the detector configuration that reads it.

use crate::commands::options::{CommonArgs, DayMethodArgs};
use crate::error::{Error, Result};
use crate::export::atspm::detectors::Detectors;
use crate::export::atspm::log::{CsvLog, EventSink, ParquetLog};
use crate::export::atspm::{log_days, readme, LogDays, DEFAULT_DATE};
use crate::ingest::eventlog::{parse_timestamp, Event, DAY_MS};
use crate::model::scenario::limits::MAX_DAY_S;
use crate::output::progress::progress;
use crate::report::atspm::tables::{TableFiles, TABLES};
use crate::report::atspm::{Measures, Settings};

/// The most days one log holds: as many as `import atspm` reads back into one scenario.
const MAX_DAYS: usize = (MAX_DAY_S / 86_400) as usize;

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for the event log [default: results/atspm]")))]
pub struct ExportAtspmArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub day: DayMethodArgs,
    /// Simulated days, on consecutive dates, each with its own arrivals (day d as a sweep's
    /// day d: day 0 has --seed)
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub days: usize,
    /// Date of the first day (the scenario's clock times are that day's) [default: 2024-04-15,
    /// the date of the atspm package's sample log]
    #[arg(long, default_value = DEFAULT_DATE, value_name = "YYYY-MM-DD")]
    pub date: String,
    /// The controller's id in the log (DeviceId)
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub device: i64,
}

pub fn run(a: &ExportAtspmArgs) -> Result<()> {
    let scn = a.common.scenario()?;
    if !(1..=MAX_DAYS).contains(&a.days) {
        return Err(Error::Usage(format!(
            "--days {}: must be within 1..={MAX_DAYS} (the longest log import atspm reads back)",
            a.days
        )));
    }
    let midnight = parse_timestamp(format!("{} 00:00:00", a.date).as_bytes())
        .ok_or_else(|| Error::Usage(format!("--date {}: is not a date (YYYY-MM-DD)", a.date)))?;
    let controller = a.day.controller(&scn)?;
    let spec = LogDays {
        device: a.device,
        first_midnight_ms: midnight - midnight.rem_euclid(DAY_MS),
        days: a.days,
        seed: a.common.seed,
    };
    let out = a.common.output("results/atspm")?;
    let backend = a.common.open_backend()?;
    let folder = out.stage()?;
    let mut sinks: Vec<Box<dyn EventSink>> = vec![
        Box::new(CsvLog::create(&folder.join("events.csv"))?),
        Box::new(ParquetLog::create(&folder.join("events.parquet"))?),
    ];
    let bar = progress(a.days * scn.periods, &format!("export-atspm {}", a.day.label()), "periods");
    let detectors = Detectors::new(&scn);
    let tables = TableFiles::create(&folder.join("measures"))?;
    let mut measures = Measures::new(Settings::default(), a.device, &detectors.config(), Box::new(tables));
    let on_event = |e: Event| {
        measures.push(&e)?;
        sinks.iter_mut().try_for_each(|sink| sink.push(e))
    };
    log_days(&scn, &controller, backend.as_ref(), &spec, on_event, || bar.inc(1))?;
    bar.finish_and_clear();
    for sink in sinks {
        sink.finish()?;
    }
    measures.finish()?.0.finish()?;
    let files = [
        ("detector_config.csv", detectors.config_csv(a.device).into_bytes()),
        ("detector_map.toml", detectors.map_toml(a.device).into_bytes()),
        ("README.md", readme(&scn, &a.day.label(), &spec).into_bytes()),
    ];
    let staged = ["events.csv", "events.parquet"].into_iter().map(String::from);
    let staged: Vec<String> =
        staged.chain(TABLES.iter().map(|(name, _)| format!("measures/{name}.csv"))).collect();
    let staged: Vec<&str> = staged.iter().map(String::as_str).collect();
    out.commit_staged("export-atspm", &staged, &files)
}
