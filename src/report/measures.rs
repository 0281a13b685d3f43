//! Day summaries: the paper's measures of a simulated day, and its per-period table.

use serde::{Deserialize, Serialize};

use crate::control::day::PeriodRecord;
use crate::engine::layout::*;
use crate::error::Result;
use crate::model::intersection::{
    phasing::Phase, ring_plan::RingPlan, webster::critical_rings, Intersection,
};
use crate::model::scenario::Scenario;
use crate::output::format::{csv_error, finish_csv};
use crate::output::html::{Cell, Page};

/// Whole-day figures, the paper's measures of effectiveness.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct DaySummary {
    /// Area under the intersection queue curve, vehicle-hours.
    pub total_delay_veh_h: f64,
    /// Total delay over vehicles arrived, s/veh.
    pub avg_delay_s_per_veh: f64,
    /// Largest intersection queue (SQS) in any second, vehicles.
    pub max_sqs: u32,
    /// Mean intersection queue over the day's seconds, vehicles.
    pub mean_sqs: f64,
    pub arrived: u64,
    /// Throughput: vehicles discharged during the day.
    pub departed: u64,
    /// Vehicles still queued when the day ends.
    pub residual_queue: u64,
    /// Per approach: delay (veh·h), max queue, critical seconds.
    pub approach_delay_veh_h: [f64; APPROACHES],
    pub approach_max_queue: [u32; APPROACHES],
    pub approach_critical_s: [u64; APPROACHES],
    /// The engineers' measures (flattened into the summary's JSON).
    #[serde(flatten)]
    pub measures: Measures,
}

/// What an engineer reads of one day or of many (a sweep's days of one method): HCM levels of
/// service, the 95th-percentile back of queue, capacity and v/c.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Measures {
    /// HCM level of service from the average delay (`level_of_service`), of the intersection
    /// and per approach (its delay over its arrivals).
    pub level_of_service: &'static str,
    pub approach_delay_s_per_veh: [f64; APPROACHES],
    pub approach_level_of_service: [&'static str; APPROACHES],
    /// 95th-percentile back of queue per approach over the cycles (the largest queue of each
    /// cycle, nearest rank): vehicles, and metres along an average lane (vehicles over the
    /// three lanes times the jam spacing).
    pub approach_p95_queue_veh: [u32; APPROACHES],
    pub approach_p95_queue_m: [f64; APPROACHES],
    /// Cycles the percentiles are taken over.
    pub cycles: u64,
    /// Per approach: capacity as the plant discharges it (`Capacity::plant`), the HCM's
    /// formula beside it, and arrivals over the plant's capacity, overall and in the busiest
    /// period.
    pub approach_capacity_veh_h: [f64; APPROACHES],
    pub approach_hcm_capacity_veh_h: [f64; APPROACHES],
    pub approach_v_c: [f64; APPROACHES],
    pub approach_peak_v_c: [f64; APPROACHES],
    /// The HCM's critical volume-to-capacity ratio Xc of the busiest period.
    pub peak_critical_v_c: f64,
    /// Vehicles that stopped (each once) over vehicles arrived, of the intersection and per
    /// approach.
    pub stops_per_veh: f64,
    pub approach_stops_per_veh: [f64; APPROACHES],
    /// Per crosswalk, the HCM's average pedestrian delay (s/ped) at the mean cycle length.
    pub crosswalk_delay_s_per_ped: Vec<f64>,
}

/// The sums a day contributes to `Measures`, kept per day so that many days combine exactly.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DayMeasures {
    pub seconds: f64,
    pub delay_s: [f64; APPROACHES],
    pub arrived: [f64; APPROACHES],
    /// Vehicles the approach could discharge (the plant's rule and the HCM's).
    pub capacity: [f64; APPROACHES],
    pub hcm_capacity: [f64; APPROACHES],
    pub peak_v_c: [f64; APPROACHES],
    pub peak_critical_v_c: f64,
    /// The largest queue of each cycle that ended, per approach.
    pub cycle_maxima: Vec<[u32; APPROACHES]>,
    #[serde(default)]
    pub stops: [f64; APPROACHES],
    /// Cycles that ended (all of them: the mean cycle of the pedestrian delay).
    #[serde(default)]
    pub cycles_ended: f64,
}

impl DayMeasures {
    pub fn of(scn: &Scenario, day: &[PeriodRecord]) -> DayMeasures {
        let mut m = DayMeasures { seconds: scn.day_seconds() as f64, ..Default::default() };
        for (k, p) in day.iter().enumerate() {
            for i in 0..APPROACHES {
                let c = capacity(scn, k, p, i);
                let arrived = p.result.arrived[i] as f64;
                m.delay_s[i] += p.result.approach_delay(i) as f64;
                m.stops[i] += p.result.stops[i] as f64;
                m.arrived[i] += arrived;
                m.capacity[i] += c.plant;
                m.hcm_capacity[i] += c.hcm;
                m.peak_v_c[i] = m.peak_v_c[i].max(v_over_c(arrived, c.plant));
            }
            m.peak_critical_v_c = m.peak_critical_v_c.max(critical_v_c(scn, k, p));
            m.cycle_maxima.extend(p.result.cycle_maxima());
            m.cycles_ended += p.result.cycles as f64;
        }
        m
    }
}

impl Measures {
    /// Over `days` together: delays and capacities summed, percentiles over all their
    /// cycles, peaks the largest of any day.
    pub fn over(scn: &Scenario, days: &[&DayMeasures]) -> Measures {
        let sum = |f: &dyn Fn(&DayMeasures) -> f64| days.iter().map(|d| f(d)).sum::<f64>();
        let hours = sum(&|d| d.seconds) / 3600.0;
        let per_vehicle = |delay_s: f64, vehicles: f64| if vehicles > 0.0 { delay_s / vehicles } else { 0.0 };
        let delay: [f64; APPROACHES] = std::array::from_fn(|i| sum(&|d| d.delay_s[i]));
        let arrived: [f64; APPROACHES] = std::array::from_fn(|i| sum(&|d| d.arrived[i]));
        let capacity: [f64; APPROACHES] = std::array::from_fn(|i| sum(&|d| d.capacity[i]));
        let approach_delay_s_per_veh: [f64; APPROACHES] =
            std::array::from_fn(|i| per_vehicle(delay[i], arrived[i]));
        let p95: [u32; APPROACHES] = std::array::from_fn(|i| {
            let mut q: Vec<u32> = days.iter().flat_map(|d| d.cycle_maxima.iter().map(|c| c[i])).collect();
            percentile(&mut q, 95.0)
        });
        let peak = |f: &dyn Fn(&DayMeasures) -> f64| days.iter().map(|d| f(d)).fold(0.0, f64::max);
        let stops: [f64; APPROACHES] = std::array::from_fn(|i| sum(&|d| d.stops[i]));
        let mean_cycle = sum(&|d| d.seconds) / sum(&|d| d.cycles_ended).max(1.0);
        Measures {
            level_of_service: level_of_service(per_vehicle(delay.iter().sum(), arrived.iter().sum())),
            approach_delay_s_per_veh,
            approach_level_of_service: approach_delay_s_per_veh.map(level_of_service),
            approach_p95_queue_veh: p95,
            approach_p95_queue_m: p95
                .map(|q| q as f64 / LANES_PER_APPROACH as f64 * scn.vehicle_spacing_m as f64),
            cycles: days.iter().map(|d| d.cycle_maxima.len() as u64).sum(),
            approach_capacity_veh_h: capacity.map(|c| c / hours),
            approach_hcm_capacity_veh_h: std::array::from_fn(|i| sum(&|d| d.hcm_capacity[i]) / hours),
            approach_v_c: std::array::from_fn(|i| v_over_c(arrived[i], capacity[i])),
            approach_peak_v_c: std::array::from_fn(|i| peak(&|d| d.peak_v_c[i])),
            peak_critical_v_c: peak(&|d| d.peak_critical_v_c),
            stops_per_veh: per_vehicle(stops.iter().sum(), arrived.iter().sum()),
            approach_stops_per_veh: std::array::from_fn(|i| per_vehicle(stops[i], arrived[i])),
            crosswalk_delay_s_per_ped: scn.crosswalks.iter().map(|c| c.delay_s(mean_cycle)).collect(),
        }
    }
}

/// What an approach could discharge in one period under the green the signal showed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capacity {
    /// As the plant discharges it: each of the approach's lanes a vehicle per saturation
    /// headway of effective green, less the headways lane L lost to a left-turner at its head waiting
    /// for a gap, plus up to `sneakers` left-turners in each yellow that ends its green
    /// (counted where the approach has left-turners).
    pub plant: f64,
    /// The HCM's c = N s g/C over the period: N lanes at s = 3600/headway veh/h of effective
    /// green, g = G - l1 + e the effective green (in the paper's model the green shown: the
    /// yellow holds all lost time, its assumption 7), with no reduction for permitted lefts.
    pub hcm: f64,
}

/// Approach `i`'s capacity in period `k` of the day, `p` (vehicles): each of its lanes in the
/// effective green of the phase it discharges in.
pub fn capacity(scn: &Scenario, k: usize, p: &PeriodRecord, i: usize) -> Capacity {
    let green = |phase: Phase| p.result.effective_green[phase as usize - 1] as f64;
    let hcm = scn.phase_saturation_per_s(i).into_iter().map(|(phase, s)| green(phase) * s).sum::<f64>();
    let blocked = p.result.left_blocked[i] as f64 / scn.lane_headways_s()[LANE_L];
    let has_lefts = scn.approaches[i].left.get(k).is_some_and(|&share| share > 0.0);
    let sneakers = if has_lefts { (scn.sneakers * p.result.cycles) as f64 } else { 0.0 };
    Capacity { plant: hcm - blocked + sneakers, hcm }
}

/// Volume over capacity; infinite for vehicles with no capacity, 0 for none.
pub fn v_over_c(volume: f64, capacity: f64) -> f64 {
    if capacity > 0.0 {
        volume / capacity
    } else if volume > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// The HCM's critical v/c of a period: Xc = Y C/(C - L), Y the flow ratios v/(N s) along the
/// critical path (`webster::critical_rings`), each phase's its approaches' largest
/// (`Scenario::phase_volumes`); over a period, the period over the path's effective green.
/// Infinite when no green was shown.
pub fn critical_v_c(scn: &Scenario, k: usize, p: &PeriodRecord) -> f64 {
    let (r, x) = (&p.result, &scn.intersection);
    let mut y = [0.0; PHASES];
    for i in 0..APPROACHES {
        for (phase, volume, saturation) in scn.phase_volumes(i, k, r.arrived[i] as f64) {
            let q = phase as usize - 1;
            y[q] = f64::max(y[q], volume / (scn.period_s as f64 * saturation));
        }
    }
    let rings = critical_rings(x, &scn.phase_times, &y);
    let path = rings.iter().enumerate().flat_map(|(side, &(ring, _))| x.phasing.rings[ring][side].iter());
    let effective: u32 = path.map(|&q| r.effective_green[q as usize - 1]).sum();
    v_over_c(rings.iter().map(|r| r.1).sum::<f64>() * scn.period_s as f64, effective as f64)
}

/// HCM level of service of a signalized intersection or approach from its average delay
/// (s/veh): A up to 10, B up to 20, C up to 35, D up to 55, E up to 80, F beyond. sifrc's delay
/// is queue delay, not the HCM's control delay (docs/model.md, "Measures an engineer reads").
pub fn level_of_service(delay_s_per_veh: f64) -> &'static str {
    match delay_s_per_veh {
        d if d <= 10.0 => "A",
        d if d <= 20.0 => "B",
        d if d <= 35.0 => "C",
        d if d <= 55.0 => "D",
        d if d <= 80.0 => "E",
        _ => "F",
    }
}

/// The nearest-rank percentile `p` (0..=100) of `values` (0 when there are none).
pub fn percentile(values: &mut [u32], p: f64) -> u32 {
    if values.is_empty() {
        return 0;
    }
    values.sort_unstable();
    let rank = ((p / 100.0 * values.len() as f64).ceil() as usize).clamp(1, values.len());
    values[rank - 1]
}

pub fn summarize(scn: &Scenario, day: &[PeriodRecord]) -> DaySummary {
    let delay: u64 = day.iter().map(|p| p.result.total_delay()).sum();
    let sum = |f: fn(&JobResult) -> &[u32; APPROACHES]| -> u64 {
        day.iter().flat_map(|p| f(&p.result).iter().map(|&x| x as u64)).sum()
    };
    let (arrived, departed) = (sum(|r| &r.arrived), sum(|r| &r.departed));
    let residual = day.last().map_or(0, |p| p.result.end.queue.iter().map(|&q| q as u64).sum());
    let mut approach_delay_veh_h = [0.0; APPROACHES];
    let (mut approach_max_queue, mut approach_critical_s) = ([0; APPROACHES], [0; APPROACHES]);
    for p in day {
        for i in 0..APPROACHES {
            approach_delay_veh_h[i] += p.result.approach_delay(i) as f64 / 3600.0;
            approach_max_queue[i] = approach_max_queue[i].max(p.result.max_queue[i]);
            approach_critical_s[i] += p.result.critical[i] as u64;
        }
    }
    DaySummary {
        total_delay_veh_h: delay as f64 / 3600.0,
        avg_delay_s_per_veh: if arrived > 0 { delay as f64 / arrived as f64 } else { 0.0 },
        max_sqs: day.iter().map(|p| p.result.max_sqs).max().unwrap_or(0),
        mean_sqs: delay as f64 / scn.day_seconds() as f64,
        arrived,
        departed,
        residual_queue: residual,
        approach_delay_veh_h,
        approach_max_queue,
        approach_critical_s,
        measures: Measures::over(scn, &[&DayMeasures::of(scn, day)]),
    }
}

/// The engineers' measures of a day as CSV columns: per approach 1..4 the delay per vehicle,
/// its level of service, the 95th-percentile queue, capacity (the plant's and the HCM's) and
/// v/c (of the day and of its busiest period); then the busiest period's critical v/c; then
/// (columns added later come last) stops per vehicle, of the intersection and per approach,
/// and the pedestrian delay of each of the scenario's `crosswalks`.
pub fn measure_columns(crosswalks: usize) -> Vec<String> {
    let per_approach = [
        "delay_s_per_veh",
        "level_of_service",
        "p95_queue_veh",
        "p95_queue_m",
        "capacity_veh_h",
        "hcm_capacity_veh_h",
        "v_c",
        "peak_v_c",
    ];
    let mut columns: Vec<String> =
        per_approach.iter().flat_map(|f| (1..=APPROACHES).map(move |i| format!("{f}_{i}"))).collect();
    columns.push("peak_critical_v_c".into());
    columns.push("stops_per_veh".into());
    columns.extend((1..=APPROACHES).map(|i| format!("stops_per_veh_{i}")));
    columns.extend((1..=crosswalks).map(|k| format!("ped_delay_s_{k}")));
    columns
}

/// The values of `measure_columns` for `d`.
pub fn measure_values(d: &Measures) -> Vec<String> {
    let fixed = |values: &[f64; APPROACHES], digits: usize| -> Vec<String> {
        values.iter().map(|x| format!("{x:.digits$}")).collect()
    };
    let mut row = fixed(&d.approach_delay_s_per_veh, 4);
    row.extend(d.approach_level_of_service.iter().map(|x| x.to_string()));
    row.extend(d.approach_p95_queue_veh.iter().map(u32::to_string));
    row.extend(fixed(&d.approach_p95_queue_m, 1));
    row.extend(fixed(&d.approach_capacity_veh_h, 1));
    row.extend(fixed(&d.approach_hcm_capacity_veh_h, 1));
    row.extend(fixed(&d.approach_v_c, 3));
    row.extend(fixed(&d.approach_peak_v_c, 3));
    row.push(format!("{:.3}", d.peak_critical_v_c));
    row.push(format!("{:.4}", d.stops_per_veh));
    row.extend(fixed(&d.approach_stops_per_veh, 4));
    row.extend(d.crosswalk_delay_s_per_ped.iter().map(|x| format!("{x:.1}")));
    row
}

/// The per-approach tables of a report: delay and level of service, then queues, capacity
/// and v/c; `rows` gives each row's key, highlight and leading cells (named `lead_names`),
/// `measures` its figures.
pub fn approach_tables(
    page: &mut Page,
    lead_names: &[&str],
    rows: &[(String, bool, Vec<Cell>)],
    measures: &[&Measures],
) {
    let heads = |per: &[&str]| -> Vec<String> {
        (1..=APPROACHES).flat_map(|i| per.iter().map(move |p| format!("{p} {i}"))).collect()
    };
    let table = |page: &mut Page,
                 title: &str,
                 note: &str,
                 per: &[&str],
                 cells: &dyn Fn(&Measures, usize) -> Vec<Cell>| {
        page.heading(title);
        page.paragraph(note);
        let heads = heads(per);
        let header: Vec<&str> = lead_names.iter().copied().chain(heads.iter().map(String::as_str)).collect();
        let body: Vec<(String, bool, Vec<Cell>)> = rows
            .iter()
            .enumerate()
            .map(|(k, (key, best, lead))| {
                let mut row: Vec<Cell> = lead.clone();
                row.extend((0..APPROACHES).flat_map(|i| cells(measures[k], i)));
                (key.clone(), *best, row)
            })
            .collect();
        page.table(&header, &body);
    };
    let num = |x: f64, digits: usize| Cell::Number(format!("{x:.digits$}"));
    table(
        page,
        "Delay per approach",
        "Approaches 1 N, 2 E, 3 S, 4 W: queue delay per vehicle (s) and its HCM level of service.",
        &["s/veh", "LOS"],
        &|m, i| vec![num(m.approach_delay_s_per_veh[i], 1), Cell::Los(m.approach_level_of_service[i])],
    );
    table(
        page,
        "Queues per approach",
        "95th-percentile back of queue over the cycles: vehicles, and metres along an average lane.",
        &["p95 veh", "p95 m"],
        &|m, i| vec![num(m.approach_p95_queue_veh[i] as f64, 0), num(m.approach_p95_queue_m[i], 0)],
    );
    table(
        page,
        "Capacity and v/c per approach",
        "Capacity as the plant discharges it (veh/h: a vehicle per lane per saturation headway of green, \
         less what lane L loses to a left-turner waiting for a gap, plus the sneakers), the HCM's \
         c = N s g/C beside it (not reduced for permitted lefts), and arrivals over the plant's capacity, \
         overall and in the busiest period.",
        &["cap", "HCM", "v/c", "peak"],
        &|m, i| {
            vec![
                num(m.approach_capacity_veh_h[i], 0),
                num(m.approach_hcm_capacity_veh_h[i], 0),
                num(m.approach_v_c[i], 2),
                num(m.approach_peak_v_c[i], 2),
            ]
        },
    );
    table(
        page,
        "Stops per approach",
        "Vehicles that stopped (each once, however often it stood) over the vehicles that arrived.",
        &["stops/veh"],
        &|m, i| vec![num(m.approach_stops_per_veh[i], 2)],
    );
    crosswalk_table(page, lead_names, rows, measures);
}

/// Pedestrian delay per crosswalk (none where the scenario has no crosswalk).
fn crosswalk_table(
    page: &mut Page,
    lead_names: &[&str],
    rows: &[(String, bool, Vec<Cell>)],
    measures: &[&Measures],
) {
    let crosswalks = measures.first().map_or(0, |m| m.crosswalk_delay_s_per_ped.len());
    if crosswalks == 0 {
        return;
    }
    page.heading("Pedestrian delay per crosswalk");
    page.paragraph(
        "The HCM's average pedestrian delay (s/ped), (C - walk - 4)^2 / 2C at the mean cycle length C.",
    );
    let heads: Vec<String> = (1..=crosswalks).map(|k| format!("crosswalk {k}")).collect();
    let header: Vec<&str> = lead_names.iter().copied().chain(heads.iter().map(String::as_str)).collect();
    let body: Vec<(String, bool, Vec<Cell>)> = (rows.iter().zip(measures))
        .map(|((key, best, lead), m)| {
            let delays = m.crosswalk_delay_s_per_ped.iter().map(|x| Cell::Number(format!("{x:.1}")));
            (key.clone(), *best, lead.iter().cloned().chain(delays).collect())
        })
        .collect();
    page.table(&header, &body);
}

/// A plan as the outputs write it: its cycle and each reported phase's green, `green_a` and
/// `green_b` on the paper's phasing, `green_p2` ... on others.
pub fn plan_json(x: &Intersection, plan: &RingPlan) -> serde_json::Value {
    let mut json = serde_json::json!({ "cycle": plan.cycle });
    for (name, green) in x.reported_names().iter().zip(x.reported_greens(&plan.green)) {
        json[format!("green_{name}")] = green.into();
    }
    json
}

/// The per-period table as CSV: one row a period, per-approach columns numbered 1..4, then
/// the delay and the departures of each lane.
pub fn periods_csv(scn: &Scenario, day: &[PeriodRecord]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let x = &scn.intersection;
    let mut header = vec!["period".to_string(), "clock".into()];
    // The plan's greens, then what the signal showed: cycles that ended, seconds of green.
    header.extend(x.reported_names().iter().map(|name| format!("green_{name}_s")));
    header.push("cycles".into());
    header.extend(x.reported_names().iter().map(|name| format!("green_shown_{name}_s")));
    for field in ["arrived", "departed", "delay_veh_s", "max_queue", "end_queue", "critical_s"] {
        header.extend((1..=APPROACHES).map(|i| format!("{field}_{i}")));
    }
    // Per lane: street number and lane letter, e.g. delay_veh_s_1L.
    for field in ["delay_veh_s", "departed"] {
        header.extend(
            (0..LANES).map(|l| format!("{field}_{}{}", l / LANES_PER_APPROACH + 1, ["L", "M", "R"][l % 3])),
        );
    }
    header.extend(["delay_veh_s".into(), "max_sqs".into()]);
    // Capacity (the plant's and the HCM's), v/c per approach, and the critical v/c.
    for field in ["capacity_veh", "hcm_capacity_veh", "v_c"] {
        header.extend((1..=APPROACHES).map(|i| format!("{field}_{i}")));
    }
    header.push("critical_v_c".into());
    header.extend((1..=APPROACHES).map(|i| format!("stops_{i}")));
    w.write_record(&header).map_err(csv_error)?;
    for (k, p) in day.iter().enumerate() {
        let r = &p.result;
        let mut row = vec![k.to_string(), scn.period_label(k)];
        row.extend(x.reported_greens(&p.plan.green).iter().map(|g| g.to_string()));
        row.push(r.cycles.to_string());
        row.extend(x.reported_greens(&r.green).iter().map(|g| g.to_string()));
        let per_approach: [Vec<u64>; 6] = [
            r.arrived.map(u64::from).to_vec(),
            r.departed.map(u64::from).to_vec(),
            (0..APPROACHES).map(|i| r.approach_delay(i)).collect(),
            r.max_queue.map(u64::from).to_vec(),
            (0..APPROACHES).map(|i| approach_queue(&r.end, i) as u64).collect(),
            r.critical.map(u64::from).to_vec(),
        ];
        row.extend(per_approach.iter().flatten().map(u64::to_string));
        row.extend(r.delay.iter().chain(&r.lane_departed).map(u32::to_string));
        row.extend([r.total_delay().to_string(), r.max_sqs.to_string()]);
        let c: [Capacity; APPROACHES] = std::array::from_fn(|i| capacity(scn, k, p, i));
        row.extend(c.iter().map(|c| format!("{:.1}", c.plant)));
        row.extend(c.iter().map(|c| format!("{:.1}", c.hcm)));
        row.extend((0..APPROACHES).map(|i| format!("{:.3}", v_over_c(r.arrived[i] as f64, c[i].plant))));
        row.push(format!("{:.3}", critical_v_c(scn, k, p)));
        row.extend(r.stops.iter().map(u32::to_string));
        w.write_record(&row).map_err(csv_error)?;
    }
    finish_csv(w)
}

pub fn approach_queue(s: &PlantState, i: usize) -> u32 {
    s.queue[i * LANES_PER_APPROACH..][..LANES_PER_APPROACH].iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_of_service_follow_the_hcm_thresholds() {
        let cases = [(0.0, "A"), (10.0, "A"), (10.1, "B"), (20.0, "B"), (35.0, "C"), (35.5, "D")];
        for (d, los) in cases.into_iter().chain([(55.0, "D"), (80.0, "E"), (80.01, "F"), (400.0, "F")]) {
            assert_eq!(level_of_service(d), los, "{d} s/veh");
        }
    }

    #[test]
    fn nearest_rank_percentiles() {
        let mut v: Vec<u32> = (1..=20).rev().collect();
        assert_eq!(percentile(&mut v, 95.0), 19);
        assert_eq!(percentile(&mut v, 100.0), 20);
        assert_eq!(percentile(&mut v, 0.0), 1);
        assert_eq!(percentile(&mut [7], 95.0), 7);
        assert_eq!(percentile(&mut [], 95.0), 0);
    }
}
