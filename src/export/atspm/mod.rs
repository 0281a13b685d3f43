//! Simulated days as a controller's high-resolution event log (`sifrc export-atspm`): what
//! the signal showed and what its detectors saw, second by second, as the Indiana events an
//! ATSPM system reads, day after day on consecutive dates. Each day is simulated, re-run second
//! by second (`control::timeline`) and logged before the next begins, so memory does not grow
//! with the number of days.

pub mod detectors;
pub mod events;
pub mod log;

use crate::control::day::{run_day, Day, MethodRun};
use crate::control::policy::Controller;
use crate::control::timeline::{field_lights, ring_lights, run_lights, trace_periods};
use crate::engine::batch::{Backend, Mode};
use crate::engine::layout::*;
use crate::error::Result;
use crate::ingest::eventlog::{parse_timestamp, Event, DAY_MS};
use crate::model::arrivals::{crosswalk_pedestrians, generate_day, DayArrivals};
use crate::model::intersection::indication::{Interval, Lights};
use crate::model::intersection::movement::Turn;
use crate::model::scenario::Scenario;
use crate::model::streams::day_seed;
use crate::report::atspm::plots::PlotData;
use crate::report::atspm::tables::Discard;
use crate::report::atspm::{Measures, PhaseTotals, Settings};

use detectors::Detectors;
use events::{Ending, Log, Second};

/// Which days to log, and as which controller.
pub struct LogDays {
    /// The controller's id in the log (DeviceId).
    pub device: i64,
    /// Midnight before the first day, ms since 1970.
    pub first_midnight_ms: i64,
    pub days: usize,
    /// Day d has seed `day_seed(seed, d)`, as a sweep's days do.
    pub seed: u64,
}

/// Simulate `spec.days` days of `controller` and hand every event to `on_event`, in the order
/// of the log; `on_period` is told of each period logged.
pub fn log_days(
    scn: &Scenario,
    controller: &Controller,
    backend: &dyn Backend,
    spec: &LogDays,
    mut on_event: impl FnMut(Event) -> Result<()>,
    mut on_period: impl FnMut(),
) -> Result<()> {
    let detectors = Detectors::new(scn);
    let mode = controller.mode();
    let mut log = new_log(scn, &detectors, spec.device, mode);
    for d in 0..spec.days {
        let seed = day_seed(spec.seed, d);
        let arrivals = generate_day(scn, seed);
        let run = run_day(scn, Day { seed, arrivals: &arrivals }, controller, backend)?;
        let day = LoggedDay { run: &run, mode, arrivals: &arrivals, seed };
        let start = spec.first_midnight_ms + d as i64 * DAY_MS + scn.start_min as i64 * 60_000;
        log_day(scn, &day, start, &mut log, &mut on_event, &mut on_period)?;
    }
    Ok(())
}

/// The first day's date where none is given: that of the atspm package's sample log.
pub const DEFAULT_DATE: &str = "2024-04-15";

/// The ATSPM measures of a simulated day per phase, from its log (on `DEFAULT_DATE`), and,
/// given `plot`, what the report's plots draw of it.
pub fn day_totals(
    scn: &Scenario,
    day: &LoggedDay,
    mut plot: Option<&mut PlotData>,
) -> Result<Vec<PhaseTotals>> {
    let detectors = Detectors::new(scn);
    let mut log = new_log(scn, &detectors, 1, day.mode);
    let mut measures = Measures::new(Settings::default(), 1, &detectors.config(), Box::new(Discard));
    let midnight = parse_timestamp(format!("{DEFAULT_DATE} 00:00:00").as_bytes()).unwrap_or(0);
    let start = midnight + scn.start_min as i64 * 60_000;
    let on_event = |e: Event| {
        if let Some(p) = plot.as_deref_mut() {
            p.push(&e);
        }
        measures.push(&e)
    };
    log_day(scn, day, start, &mut log, on_event, || {})?;
    Ok(measures.finish()?.1)
}

/// The log of a controller of `mode` on `scn`'s intersection: how it ends its greens, and its
/// walk phases' walks and clearances.
fn new_log<'a>(scn: &Scenario, detectors: &'a Detectors, device: i64, mode: Mode) -> Log<'a> {
    let ending = match mode {
        Mode::Actuated => Ending::GapOrMax(scn.plant_params().max_green),
        Mode::Field => Ending::Unknown,
        _ => Ending::ForceOff,
    };
    Log::new(detectors, device, ending, walk_times(scn))
}

/// A day a controller ran: its periods, its mode, its arrivals and their seed.
pub struct LoggedDay<'a> {
    pub run: &'a MethodRun,
    pub mode: Mode,
    pub arrivals: &'a DayArrivals,
    pub seed: u64,
}

/// Log `day`, which starts at `start` (ms since 1970), into `log`, handing its events to
/// `on_event`.
pub fn log_day(
    scn: &Scenario,
    day: &LoggedDay,
    start: i64,
    log: &mut Log,
    mut on_event: impl FnMut(Event) -> Result<()>,
    mut on_period: impl FnMut(),
) -> Result<()> {
    let (mode, params, walk) = (day.mode, scn.plant_params(), log.walk_times());
    let seconds = scn.day_seconds();
    // Plans and field greens are known before the re-run; an in-plant controller's rings
    // are read from its states.
    let shown = match (mode, &scn.field) {
        (Mode::Plan, _) => Some(run_lights(scn, day.run, seconds)),
        (Mode::Field, Some(field)) => Some(field_lights(field, seconds)),
        _ => None,
    };
    let mut feed = DayFeed::new(scn, day.seed, day.arrivals);
    trace_periods(scn, day.arrivals, day.run, mode, |trace| {
        for (h, traced) in trace.seconds.iter().enumerate() {
            let t = (trace.period * scn.period_s as usize + h) as u32;
            let state = &traced.shown;
            let lights = shown.as_ref().map_or_else(|| ring_lights(state, &params, scn), |l| l[t as usize]);
            let arrivals = feed.arrivals_at(t);
            let second = Second {
                walks: walks(mode, state, &lights, &walk),
                lights,
                occupied: std::array::from_fn(|l| traced.occupied(l)),
                departed: traced.departed,
                arrivals,
                pushes: feed.pushes_at(t),
            };
            for e in log.second(start + t as i64 * 1000, &second) {
                on_event(e)?;
            }
        }
        on_period();
        Ok(())
    })
}

/// Per phase, the longest walk and pedestrian clearance of the crosswalks that walk with it.
fn walk_times(scn: &Scenario) -> [(u32, u32); 8] {
    let mut out = [(0, 0); 8];
    for c in &scn.crosswalks {
        if let Some(p) = scn.intersection.walk_phase(c.approach) {
            let (walk, clearance) = &mut out[p as usize - 1];
            (*walk, *clearance) = ((*walk).max(c.walk), (*clearance).max(c.clearance()));
        }
    }
    out
}

/// The phases whose green starts in a second showing `lights` and times a walk: every green
/// of a walk phase under a plan or max-pressure (the pedestrians' minimum green is a recall),
/// the greens of a side a pedestrian called under the actuated controller (`PlantState::walk`,
/// bit 2 + side); none for a field log's greens, whose walks the log's timing does not hold.
fn walks(mode: Mode, state: &PlantState, lights: &Lights, walk: &[(u32, u32); 8]) -> u32 {
    let timed = match mode {
        Mode::Field => false,
        Mode::Actuated => (state.walk >> (2 + state.side)) & 1 == 1,
        _ => true,
    };
    let starts = |p: usize| lights[p].is_some_and(|l| l.interval == Interval::Green && l.pos == 0);
    (0..8).filter(|&p| timed && walk[p].0 > 0 && starts(p)).fold(0, |m, p| m | 1 << p)
}

/// A day's vehicles and pedestrians' pushes, read second by second in order.
struct DayFeed<'a> {
    arrivals: &'a DayArrivals,
    next: [usize; APPROACHES],
    /// Per crosswalk its pushes' seconds, the next one, and how many fall in this second.
    pushes: Vec<Vec<u32>>,
    next_push: Vec<usize>,
    pushed: Vec<u32>,
}

impl<'a> DayFeed<'a> {
    fn new(scn: &Scenario, seed: u64, arrivals: &'a DayArrivals) -> DayFeed<'a> {
        let pushes: Vec<Vec<u32>> =
            (0..scn.crosswalks.len()).map(|k| crosswalk_pedestrians(scn, seed, k)).collect();
        let n = pushes.len();
        DayFeed { arrivals, next: [0; APPROACHES], pushes, next_push: vec![0; n], pushed: vec![0; n] }
    }

    /// Vehicles arriving in second `t`, per approach and turn (`Turn::index`).
    fn arrivals_at(&mut self, t: u32) -> [[u32; 3]; APPROACHES] {
        let mut out = [[0; 3]; APPROACHES];
        for (i, vehicles) in self.arrivals.approaches.iter().enumerate() {
            while let Some(&v) = vehicles.get(self.next[i]).filter(|&&v| vehicle_time(v) <= t) {
                out[i][Turn::of_code(vehicle_movement(v)).index()] += (vehicle_time(v) == t) as u32;
                self.next[i] += 1;
            }
        }
        out
    }

    /// Pushes in second `t`, per crosswalk.
    fn pushes_at(&mut self, t: u32) -> &[u32] {
        for (k, times) in self.pushes.iter().enumerate() {
            let start = self.next_push[k];
            self.next_push[k] += times[start..].iter().take_while(|&&p| p <= t).count();
            self.pushed[k] = times[start..self.next_push[k]].iter().filter(|&&p| p == t).count() as u32;
        }
        &self.pushed
    }
}

/// The folder's README: what the log holds and how its events arise.
pub fn readme(scn: &Scenario, label: &str, spec: &LogDays) -> String {
    format!(
        "# sifrc's simulated event log: {label}, {days} day(s) of scenario `{name}`\n\n\
         Controller (DeviceId) {device}; each day runs the scenario's {start} to {end} on consecutive dates, \
         day d with the arrivals of seed day d (as a sweep's day d; day 0 has the seed {seed}).\n\n\
         - `events.csv`, `events.parquet`: the Indiana high-resolution events, in time order and, at one \
         time, by code (as the atspm package orders them): 1 begin green; 4 gap-out, 5 max-out (actuated: \
         a green that ran its maximum), 6 force-off (plans and max-pressure end greens by the clock; a \
         field log's greens log none); 7 green termination; 8 begin yellow; 9 end yellow; 10 begin red \
         clearance; 11 end red clearance; 21 walk, 22 pedestrian clearance, 23 don't walk; 45 pedestrian \
         call registered; 89/90 pedestrian detector off/on; 81/82 detector off/on.\n\
         - `detector_config.csv`: the detectors as the atspm package takes them (DeviceId, Phase, \
         Parameter, Function). Advance 1-12 (approach i's left 3i+1, through 3i+2, right 3i+3; N, E, S, W \
         = 0-3): every vehicle drives over its movement's once as it arrives. Presence 13-24 (13 + lane \
         group, 3i + 0 left, 1 through, 2 right): on in every second a vehicle stands at or crosses the \
         group's stop line. Yellow_Red 25-36 (25 + lane group): every vehicle crossing the stop line \
         drives over it once. Several vehicles in one second are spread evenly over it. Push buttons: \
         a walk phase's crosswalks' on one input, numbered as the phase.\n\
         - `measures/`: sifrc's ATSPM measures of the log, as the atspm package defines them \
         (actuations, arrival_on_green, split_failures, terminations, yellow_red, ped_delay; settings \
         in the repository's docs/model.md, \"ATSPM measures\").\n\
         - `detector_map.toml`: the map `sifrc import atspm --map` takes: the advance detectors by \
         approach and movement, the others ignored; importing the log gives back the day's arrivals.\n",
        days = spec.days,
        name = scn.name,
        device = spec.device,
        start = scn.period_label(0),
        end = scn.period_label(scn.periods),
        seed = spec.seed,
    )
}
