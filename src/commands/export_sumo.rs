//! `sifrc export-sumo`: one method's day (or one plan's) as an Eclipse SUMO scenario.

use crate::commands::options::{CommonArgs, DayMethodArgs};
use crate::control::day::{run_day, Day};
use crate::control::method::Method;
use crate::control::timeline::realised_lights;
use crate::engine::batch::Mode;
use crate::error::{Error, Result};
use crate::export::sumo::{Export, Signal};
use crate::model::arrivals::generate_day;

/// SUMO's approach length where the scenario's lanes are unbounded (a vertical queue has no
/// length): the 300 m of the validation's runs (docs/validation.md).
const DEFAULT_APPROACH_M: u32 = 300;

#[derive(clap::Args, Debug)]
#[command(mut_arg("out", |a| a.help("Folder for the SUMO scenario [default: results/sumo]")))]
pub struct ExportArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    #[command(flatten)]
    pub day: DayMethodArgs,
    /// Export only the first N periods of the day
    #[arg(long, value_name = "N")]
    pub periods: Option<usize>,
    /// Length of each approach from its upstream end to the stop line [default: the
    /// scenario's plant.approach_length_m, else 300]
    #[arg(long, value_name = "M")]
    pub approach_m: Option<u32>,
    /// Seconds SUMO goes on after the day, so that the last queues clear
    #[arg(long, default_value_t = 3600, value_name = "S")]
    pub tail_s: u32,
    /// Put the scenario's pedestrians in: a sidewalk on every edge (SUMO's lane 0, so the
    /// vehicle lanes are 1-3), a signalled crossing for every crosswalk showing walk for its walk
    /// time at the onset of its phase's green, and the very pedestrians sifrc simulated
    #[arg(long)]
    pub pedestrians: bool,
    /// Also write SUMO's own NEMA controller for the actuated method (sifrc.nema.xml, run with
    /// nema.sumocfg): the scenario's rings, barriers, minimum and maximum greens, passage time
    /// and clearances, with stop-bar detectors as long as the plant's, actuated by SUMO's
    /// vehicles rather than replayed
    #[arg(long)]
    pub nema: bool,
}

pub fn run(a: &ExportArgs) -> Result<()> {
    let mut scn = a.common.scenario()?;
    if a.nema && (a.day.plan.is_some() || a.day.method != Method::Actuated) {
        return Err(Error::Usage(
            "--nema writes SUMO's NEMA controller for the actuated method: use it with --method actuated"
                .into(),
        ));
    }
    if let Some(n) = a.periods {
        if !(1..=scn.periods).contains(&n) {
            return Err(Error::Usage(format!("--periods must be within 1..={}", scn.periods)));
        }
        scn.periods = n;
    }
    // SUMO's lanes as long as the plant's, where the scenario bounds them.
    let approach_m = a.approach_m.or(scn.approach_length_m).unwrap_or(DEFAULT_APPROACH_M);
    let export = Export {
        label: a.day.label(),
        seed: a.common.seed,
        approach_m,
        tail_s: a.tail_s,
        pedestrians: a.pedestrians,
        nema: a.nema,
    };
    export.check(&scn)?;
    let controller = a.day.controller(&scn)?;
    let out = a.common.output("results/sumo")?;
    out.check_folder()?;
    let arrivals = generate_day(&scn, export.seed);
    let backend = a.common.open_backend()?;
    let run = run_day(&scn, Day { seed: export.seed, arrivals: &arrivals }, &controller, backend.as_ref())?;
    let files = match (controller.mode(), &scn.field) {
        (Mode::Plan, _) => export.files(&scn, &Signal::Plans(&run), &arrivals)?,
        (Mode::Field, Some(field)) => export.files(&scn, &Signal::Field(field), &arrivals)?,
        (mode, _) => {
            let lights = realised_lights(&scn, &arrivals, &run, mode)?;
            export.files(&scn, &Signal::Realised(&lights), &arrivals)?
        }
    };
    out.commit_folder("export-sumo", &files)
}
