//! An event log's tally as demand: the counting detectors' events per approach and movement
//! (scaled, kept or refused where gaps cut into a period), one row per detector and period for
//! `counts.csv`, and the report of everything the log held besides.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::engine::layout::APPROACHES;
use crate::error::{Error, Result};
use crate::ingest::demand::MovementCounts;
use crate::ingest::detector_map::{Detector, DetectorMap, Role};
use crate::ingest::eventlog::format_timestamp;
use crate::ingest::phase_events::PhaseSummary;
use crate::ingest::tally::{Gap, Tally};

/// What to do with periods a gap in the log cuts into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GapPolicy {
    Scale,
    Keep,
    Fail,
}

impl GapPolicy {
    pub const ALL: [GapPolicy; 3] = [GapPolicy::Scale, GapPolicy::Keep, GapPolicy::Fail];

    pub fn name(self) -> &'static str {
        match self {
            GapPolicy::Scale => "scale",
            GapPolicy::Keep => "keep",
            GapPolicy::Fail => "fail",
        }
    }
}

impl std::fmt::Display for GapPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One import of an event log: which log and map, and how its periods are made.
pub struct AtspmImport {
    pub log: PathBuf,
    pub map: PathBuf,
    pub period_min: u32,
    pub max_gap_s: u32,
    pub gaps: GapPolicy,
}

/// One row of `counts.csv`: detector-on events of one detector in one period (the same
/// figures as the atspm package's `actuations` aggregation).
#[derive(Serialize)]
pub struct CountRow {
    period_start: String,
    detector: i64,
    on_events: u32,
    approach: String,
    movement: String,
    role: String,
    phase: String,
    counted: bool,
}

/// What the import did, for `import_report.json` and the terminal.
#[derive(Serialize)]
pub struct ImportReport {
    pub log: String,
    pub controller: Option<i64>,
    pub first_event: String,
    pub last_event: String,
    pub events: u64,
    pub events_of_controller: u64,
    pub other_controllers: BTreeMap<i64, u64>,
    pub exact_duplicates_dropped: u64,
    pub detector_on_events: u64,
    pub detector_off_events: u64,
    pub codes_outside_enumeration: BTreeMap<i64, u64>,
    pub period_min: u32,
    pub periods: usize,
    pub gaps: Vec<Gap>,
    pub gap_policy: GapPolicy,
    pub incomplete_periods: Vec<IncompletePeriod>,
    pub approaches: Vec<ApproachReport>,
    pub unmapped_detectors: BTreeMap<i64, u64>,
    pub silent_detectors: Vec<u32>,
    /// The phases the log times, with their greens (the scenario's `[field]` timing).
    pub phases: Vec<PhaseSummary>,
    pub warnings: Vec<String>,
}

#[derive(Serialize)]
pub struct IncompletePeriod {
    start: String,
    covered: f64,
}

#[derive(Serialize)]
pub struct ApproachReport {
    approach: usize,
    counted_by: Option<Role>,
    detectors: Vec<u32>,
    vehicles: f64,
    turning_shares: &'static str,
}

/// The counted periods' scale factors (1 where a period is whole), and the periods gaps cut.
struct Coverage {
    scale: Vec<f64>,
    incomplete: Vec<IncompletePeriod>,
}

/// The approaches' demand from the tally, the report, and the per-detector rows.
pub fn tally_demand(
    imp: &AtspmImport,
    map: &DetectorMap,
    tally: &Tally,
) -> Result<(MovementCounts, ImportReport, Vec<CountRow>)> {
    let file = imp.log.display().to_string();
    let Some(last_ms) = tally.last_ms() else {
        let what = match map.controller {
            Some(c) => format!("no event of controller {c} (the map's `controller`)"),
            None => "no event".into(),
        };
        return Err(Error::invalid(&file, "events", what));
    };
    let mut warnings = Vec::new();
    let coverage = coverage(imp, tally, &mut warnings)?;
    let (demand, rows, unmapped) = count(map, tally, &coverage.scale);
    let on_total: u64 = tally.on.values().flatten().map(|&c| c as u64).sum();
    if !unmapped.is_empty() {
        let events: u64 = unmapped.values().sum();
        let list: Vec<String> = unmapped.keys().map(|d| d.to_string()).collect();
        warnings.push(format!(
            "detector(s) {} fire ({events} of {on_total} detector-on events) but are not in the map: not counted (map them, or list them in `ignore`)",
            list.join(", ")
        ));
    }
    let silent = silent_detectors(map, tally);
    if !silent.is_empty() {
        let list: Vec<String> = silent.iter().map(|d| d.to_string()).collect();
        warnings.push(format!(
            "mapped detector(s) {} never turned on in the log: their lanes count zero",
            list.join(", ")
        ));
    }
    let approaches = approach_reports(map, &demand, &mut warnings);
    if approaches.iter().all(|a| a.vehicles == 0.0) {
        return Err(Error::invalid(
            &imp.map.display().to_string(),
            "detectors",
            format!("no mapped detector fired in {file}"),
        ));
    }
    let report = ImportReport {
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
        period_min: imp.period_min,
        periods: tally.counted_periods().len(),
        gaps: tally.gaps.clone(),
        gap_policy: imp.gaps,
        incomplete_periods: coverage.incomplete,
        approaches,
        unmapped_detectors: unmapped,
        silent_detectors: silent,
        phases: Vec::new(),
        warnings,
    };
    Ok((demand, report, rows))
}

/// How much of each counted period the log covers, and what the gap policy makes of it.
fn coverage(imp: &AtspmImport, tally: &Tally, warnings: &mut Vec<String>) -> Result<Coverage> {
    let file = imp.log.display().to_string();
    let periods = tally.counted_periods();
    let period_start = |k: usize| format_timestamp(tally.period_start_ms(k));
    let mut out = Coverage { scale: vec![1.0; periods.len()], incomplete: Vec::new() };
    for (j, k) in periods.enumerate() {
        let covered = tally.covered_ms(k);
        if covered == tally.period_ms() {
            continue;
        }
        let fraction = covered as f64 / tally.period_ms() as f64;
        out.incomplete
            .push(IncompletePeriod { start: period_start(k), covered: (fraction * 1e4).round() / 1e4 });
        match imp.gaps {
            GapPolicy::Fail => {
                return Err(Error::invalid(
                    &file,
                    "events",
                    format!(
                        "the period from {} is {:.0} % covered (gaps of more than {} s; --gaps fail)",
                        period_start(k),
                        fraction * 100.0,
                        imp.max_gap_s
                    ),
                ))
            }
            GapPolicy::Scale if covered <= 0 => {
                return Err(Error::invalid(
                    &file,
                    "events",
                    format!(
                        "the period from {} holds no data at all (a gap of more than {} s covers it): \
                         its counts cannot be scaled; --gaps keep imports it as zero",
                        period_start(k),
                        imp.max_gap_s
                    ),
                ))
            }
            GapPolicy::Scale => out.scale[j] = 1.0 / fraction,
            GapPolicy::Keep => {}
        }
    }
    if !tally.gaps.is_empty() {
        let longest = tally.gaps.iter().map(|g| g.seconds).fold(0.0, f64::max);
        let what = match imp.gaps {
            GapPolicy::Scale => "scaled up to the whole period",
            _ => "kept as logged",
        };
        warnings.push(format!(
            "{} gap(s) of more than {} s in the log (longest {longest} s, from {}); the counts of the {} period(s) they cut into are {what}",
            tally.gaps.len(),
            imp.max_gap_s,
            tally.gaps[0].from,
            out.incomplete.len()
        ));
    }
    Ok(out)
}

/// The counting detectors' events (times the periods' scale) per approach and movement, a row
/// per detector and period, and the events of detectors the map does not know (nor ignores).
fn count(
    map: &DetectorMap,
    tally: &Tally,
    scale: &[f64],
) -> (MovementCounts, Vec<CountRow>, BTreeMap<i64, u64>) {
    let periods = tally.counted_periods();
    let mut demand = MovementCounts::new(periods.len());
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
            rows.push(count_row(tally, k, det, n, mapped, counted.is_some()));
        }
    }
    rows.sort_by(|x, y| (&x.period_start, x.detector).cmp(&(&y.period_start, y.detector)));
    (demand, rows, unmapped)
}

fn count_row(
    tally: &Tally,
    k: usize,
    det: i64,
    n: u32,
    mapped: Option<&Detector>,
    counted: bool,
) -> CountRow {
    CountRow {
        period_start: format_timestamp(tally.period_start_ms(k)),
        detector: det,
        on_events: n,
        approach: mapped.map_or(String::new(), |d| d.approach.to_string()),
        movement: mapped.map_or(String::new(), |d| kebab(&d.movement)),
        role: mapped.map_or(String::new(), |d| kebab(&d.role)),
        phase: mapped.and_then(|d| d.phase).map_or(String::new(), |p| p.to_string()),
        counted,
    }
}

/// Mapped detectors that never turned on.
fn silent_detectors(map: &DetectorMap, tally: &Tally) -> Vec<u32> {
    map.detectors
        .keys()
        .copied()
        .filter(|&d| tally.on.get(&(d as i64)).is_none_or(|c| c.iter().all(|&n| n == 0)))
        .collect()
}

/// Per approach: what counted it, its vehicles, and where its turning shares come from.
fn approach_reports(
    map: &DetectorMap,
    demand: &MovementCounts,
    warnings: &mut Vec<String>,
) -> Vec<ApproachReport> {
    let mut approaches = Vec::new();
    for i in 0..APPROACHES {
        let role = map.counting_role(i);
        let detectors: Vec<u32> = map
            .detectors
            .iter()
            .filter(|(_, d)| d.approach == i + 1 && Some(d.role) == role)
            .map(|(&n, _)| n)
            .collect();
        let vehicles: f64 = (0..demand.counts.len()).map(|k| demand.total(i, k)).sum();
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
    approaches
}

fn kebab(value: &impl Serialize) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

pub fn print_report(r: &ImportReport) {
    crate::say!(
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
    crate::say!(
        "  {} detector-on, {} detector-off, {outside} with codes outside the Indiana enumeration (not used); {} periods of {} min, {} incomplete",
        r.detector_on_events,
        r.detector_off_events,
        r.periods,
        r.period_min,
        r.incomplete_periods.len()
    );
    for p in &r.phases {
        crate::say!(
            "  phase {}: {} greens, {} s on average ({} gap-out, {} max-out, {} force-off)",
            p.phase,
            p.greens,
            p.mean_green_s,
            p.gap_outs,
            p.max_outs,
            p.force_offs
        );
    }
    for a in &r.approaches {
        let by = a.counted_by.map_or("no detector".to_string(), |role| {
            format!("{} detectors {:?}", kebab(&role), a.detectors)
        });
        crate::say!(
            "  approach {}: {:.0} vehicles, {by}, turning shares {}",
            a.approach,
            a.vehicles,
            a.turning_shares
        );
    }
}
