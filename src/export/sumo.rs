//! One method's day as an Eclipse SUMO scenario that runs as it is (`sifrc export-sumo`). The
//! network is written as plain XML (nodes, edges, connections with their signal indices, the
//! signal program) and built with `netconvert` when it is on the PATH; the routes are the very
//! vehicles sifrc simulated; the program lists every cycle a plan method ran, period by
//! period, or replays second by second what an in-plant controller (actuated, max-pressure)
//! showed in the plant: an open-loop replay, which SUMO's vehicles do not actuate.
//!
//! Times: a vehicle departs the upstream end of its approach when sifrc has it join the queue,
//! and reaches the stop line one free-flow travel time later; the program starts after that
//! same travel time (an all-red phase no vehicle can meet), so SUMO's stop line sees sifrc's
//! day shifted by the travel time.

use std::fmt::Write as _;

use crate::control::day::MethodRun;
use crate::engine::layout::*;
use crate::error::{Error, Result};
use crate::model::arrivals::DayArrivals;
use crate::model::scenario::Scenario;
use crate::model::signal::SignalPlan;

/// Free-flow speed on the approaches.
const SPEED_M_S: f64 = 13.89;

/// SUMO's lane index of sifrc's lane L, M, R (SUMO counts from the right).
const SUMO_LANE: [usize; LANES_PER_APPROACH] = [2, 1, 0];
const NAMES: [&str; APPROACHES] = ["N", "E", "S", "W"];
/// Where approach `i`'s through, right and left movements leave: the approach opposite, the
/// one to the driver's right, the one to the left (1 N, 2 E, 3 S, 4 W, clockwise).
fn exit(i: usize, movement: u32) -> usize {
    match movement {
        THROUGH => (i + 2) % 4,
        RIGHT => (i + 3) % 4,
        _ => (i + 1) % 4,
    }
}

/// The signal's links, in signal index order: per approach, lane L's left and through, lane
/// M's through, lane R's through and right.
fn links() -> Vec<(usize, usize, u32)> {
    (0..APPROACHES)
        .flat_map(|i| {
            [(LANE_L, LEFT), (LANE_L, THROUGH), (LANE_M, THROUGH), (LANE_R, THROUGH), (LANE_R, RIGHT)]
                .map(|(lane, m)| (i, lane, m))
        })
        .collect()
}

/// The state string of a stage: green (permissive lefts yield: `g`) or yellow for the phase's
/// approaches, red for the others.
fn state(phase: Option<usize>, yellow: bool) -> String {
    links()
        .iter()
        .map(|&(i, _, m)| match phase {
            Some(p) if i % 2 == p && yellow => 'y',
            Some(p) if i % 2 == p && m == LEFT => 'g',
            Some(p) if i % 2 == p => 'G',
            _ => 'r',
        })
        .collect()
}

/// The cycles the plant ran: a cycle starting at t runs the plan ordered at the last period
/// boundary at or before t, until `end`.
fn cycles(scn: &Scenario, run: &MethodRun, end: u64) -> Vec<SignalPlan> {
    let mut out = Vec::new();
    let mut t = 0u64;
    while t < end {
        let k = ((t / scn.period_s as u64) as usize).min(run.periods.len() - 1);
        let plan = run.periods[k].plan;
        out.push(plan);
        t += plan.cycle as u64;
    }
    out
}

/// What the signal showed, as (seconds, state) stages from the day's first second.
type Stages = Vec<(u32, String)>;

/// A cycle of `plan`: green A, yellow A, all-red, green B, yellow B, all-red.
fn plan_stages(scn: &Scenario, plan: SignalPlan) -> Stages {
    let greens = [plan.green_a, plan.green_b(scn.intergreens())];
    (greens.into_iter().zip(scn.phases).enumerate())
        .flat_map(|(p, (green, timing))| {
            [
                (green, state(Some(p), false)),
                (timing.yellow, state(Some(p), true)),
                (timing.all_red, state(None, false)),
            ]
        })
        .collect()
}

/// An in-plant controller's day as it ran, second by second (`realised_intervals`), then the
/// equal split at the scenario's cycle until `end`, so the last queues clear.
fn realised_stages(scn: &Scenario, intervals: &[(u32, u32)], end: u64) -> Stages {
    let mut out: Stages = Vec::new();
    for &(interval, pos) in intervals {
        let p = (interval / 2) as usize;
        let shown = match interval % 2 {
            0 => state(Some(p), false),
            _ => state((pos < scn.phases[p].yellow).then_some(p), pos < scn.phases[p].yellow),
        };
        match out.last_mut() {
            Some((seconds, last)) if *last == shown => *seconds += 1,
            _ => out.push((1, shown)),
        }
    }
    let (tail, mut t) = (scn.balanced_plan(), intervals.len() as u64);
    while t < end {
        out.extend(plan_stages(scn, tail));
        t += tail.cycle as u64;
    }
    out
}

/// The day's signal for the export: the plans a method ordered, cycle by cycle, or what an
/// in-plant controller showed, second by second.
pub enum Signal<'a> {
    Plans(&'a MethodRun),
    Realised(&'a [(u32, u32)]),
}

impl Signal<'_> {
    fn stages(&self, scn: &Scenario, end: u64) -> Stages {
        match self {
            Signal::Plans(run) => {
                cycles(scn, run, end).into_iter().flat_map(|plan| plan_stages(scn, plan)).collect()
            }
            Signal::Realised(intervals) => realised_stages(scn, intervals, end),
        }
    }
}

/// What goes into an export besides the day: its label, the seed, the approaches' length and
/// how long SUMO runs on after the day.
pub struct Export {
    /// The method, or the plan, whose day it is.
    pub label: String,
    pub seed: u64,
    pub approach_m: u32,
    pub tail_s: u32,
}

impl Export {
    /// Why these lengths make no scenario, if they do not.
    pub fn check(&self) -> Result<()> {
        if !(10..=10_000).contains(&self.approach_m) || self.tail_s > 86_400 {
            return Err(Error::Usage(
                "--approach-m must be within 10..=10000 m and --tail-s at most 86400 s".into(),
            ));
        }
        Ok(())
    }

    /// The scenario's files: the network (and, where `netconvert` is on the PATH, the built
    /// one), the program of the day's `signal`, the vehicles of `arrivals`, detectors, the
    /// config and a README.
    pub fn files(
        &self,
        scn: &Scenario,
        signal: &Signal,
        arrivals: &DayArrivals,
    ) -> Result<Vec<(&'static str, Vec<u8>)>> {
        let travel_s = (self.approach_m as f64 / SPEED_M_S).round().max(1.0) as u32;
        let end = scn.day_seconds() + self.tail_s as u64;
        let (network, vehicles) = (network(self.approach_m, travel_s), routes(scn, arrivals));
        let mut files = network;
        files.push(("sifrc.tll.xml", program(&signal.stages(scn, end), travel_s).into_bytes()));
        files.push(("sifrc.rou.xml", vehicles.0.into_bytes()));
        files.push(("sifrc.add.xml", detectors(scn.period_s).into_bytes()));
        files.push(("sifrc.sumocfg", config(end + travel_s as u64).into_bytes()));
        files.push(("README.md", readme(scn, self, signal, travel_s, vehicles.1).into_bytes()));
        if let Some(net) = netconvert(&files)? {
            files.push(("sifrc.net.xml", net));
        }
        Ok(files)
    }
}

fn network(approach_m: u32, travel_s: u32) -> Vec<(&'static str, Vec<u8>)> {
    let l = approach_m as i64;
    let at = [(0, l), (l, 0), (0, -l), (-l, 0)];
    let mut nodes =
        String::from("<nodes>\n    <node id=\"C\" x=\"0\" y=\"0\" type=\"traffic_light\" tl=\"C\"/>\n");
    for (i, (x, y)) in at.iter().enumerate() {
        let _ = writeln!(nodes, "    <node id=\"{}\" x=\"{x}\" y=\"{y}\" type=\"priority\"/>", NAMES[i]);
    }
    nodes += "</nodes>\n";
    let speed = approach_m as f64 / travel_s as f64;
    let mut edges = String::from("<edges>\n");
    for name in NAMES {
        let _ = writeln!(
            edges,
            "    <edge id=\"in_{name}\" from=\"{name}\" to=\"C\" numLanes=\"3\" speed=\"{speed:.3}\"/>"
        );
        let _ = writeln!(
            edges,
            "    <edge id=\"out_{name}\" from=\"C\" to=\"{name}\" numLanes=\"3\" speed=\"{speed:.3}\"/>"
        );
    }
    edges += "</edges>\n";
    let connections = format!("<connections>\n{}</connections>\n", connection_lines());
    vec![
        ("sifrc.nod.xml", nodes.into_bytes()),
        ("sifrc.edg.xml", edges.into_bytes()),
        ("sifrc.con.xml", connections.into_bytes()),
    ]
}

/// Every link of the signal as a connection with its index in the state strings. They go in
/// the connection file and again in the program file: netconvert takes a signal's link
/// indices only from the program file, and numbers the connection file's links its own way
/// (right turn first), which would give the lefts the throughs' priority green.
fn connection_lines() -> String {
    let mut out = String::new();
    for (k, (i, lane, m)) in links().into_iter().enumerate() {
        let lane = SUMO_LANE[lane];
        let _ = writeln!(
            out,
            "    <connection from=\"in_{}\" to=\"out_{}\" fromLane=\"{lane}\" toLane=\"{lane}\" tl=\"C\" linkIndex=\"{k}\"/>",
            NAMES[i],
            NAMES[exit(i, m)]
        );
    }
    out
}

/// One static program of the day's stages after `travel_s` of all red (a stage of 0 s is left
/// out).
fn program(stages: &Stages, travel_s: u32) -> String {
    let mut s =
        String::from("<tlLogics>\n    <tlLogic id=\"C\" type=\"static\" programID=\"sifrc\" offset=\"0\">\n");
    let all_red = (travel_s, state(None, false));
    for (duration, state) in std::iter::once(&all_red).chain(stages) {
        if *duration > 0 {
            let _ = writeln!(s, "        <phase duration=\"{duration}\" state=\"{state}\"/>");
        }
    }
    s + "    </tlLogic>\n" + &connection_lines() + "</tlLogics>\n"
}

/// The vehicles sifrc simulated, in departure order, and how many.
fn routes(scn: &Scenario, arrivals: &DayArrivals) -> (String, usize) {
    let mut vehicles: Vec<(u32, usize, u32)> = (arrivals.approaches.iter().flatten())
        .filter(|&&v| (vehicle_time(v) as u64) < scn.day_seconds())
        .map(|&v| (vehicle_time(v), vehicle_approach(v), vehicle_movement(v)))
        .collect();
    vehicles.sort();
    let name = |m: u32| match m {
        LEFT => "left",
        RIGHT => "right",
        _ => "through",
    };
    let mut s = String::from("<routes>\n");
    s += "    <vType id=\"car\" length=\"5\" minGap=\"2\" maxSpeed=\"20\"/>\n";
    for i in 0..APPROACHES {
        for m in [THROUGH, LEFT, RIGHT] {
            let (from, to) = (NAMES[i], NAMES[exit(i, m)]);
            let _ = writeln!(s, "    <route id=\"{from}_{}\" edges=\"in_{from} out_{to}\"/>", name(m));
        }
    }
    for (n, (t, i, m)) in vehicles.iter().enumerate() {
        let _ = writeln!(
            s,
            "    <vehicle id=\"v{n}\" type=\"car\" route=\"{}_{}\" depart=\"{t}\" departLane=\"best\" departSpeed=\"max\"/>",
            NAMES[*i],
            name(*m)
        );
    }
    (s + "</routes>\n", vehicles.len())
}

/// Per-lane measures every period (lanes.xml: time loss, halting time, vehicles in and out)
/// and a loop at the stop line of every approach lane that logs each vehicle crossing it
/// (stopline.xml: which lane each vehicle used).
fn detectors(period_s: u32) -> String {
    let mut s = String::from("<additional>\n");
    let _ = writeln!(s, "    <laneData id=\"lanes\" file=\"lanes.xml\" period=\"{period_s}\"/>");
    for name in NAMES {
        for lane in 0..LANES_PER_APPROACH {
            let _ = writeln!(
                s,
                "    <instantInductionLoop id=\"stop_{name}_{lane}\" lane=\"in_{name}_{lane}\" pos=\"-1\" file=\"stopline.xml\"/>"
            );
        }
    }
    s + "</additional>\n"
}

fn config(end: u64) -> String {
    format!(
        r#"<configuration>
    <input>
        <net-file value="sifrc.net.xml"/>
        <route-files value="sifrc.rou.xml"/>
        <additional-files value="sifrc.add.xml"/>
    </input>
    <time>
        <begin value="0"/>
        <end value="{end}"/>
    </time>
    <processing>
        <time-to-teleport value="-1"/>
    </processing>
    <output>
        <tripinfo-output value="tripinfo.xml"/>
        <queue-output value="queues.xml"/>
        <summary-output value="summary.xml"/>
    </output>
</configuration>
"#
    )
}

const NETCONVERT: &str = "netconvert --node-files sifrc.nod.xml --edge-files sifrc.edg.xml \
--connection-files sifrc.con.xml --tllogic-files sifrc.tll.xml --output-file sifrc.net.xml";

fn readme(scn: &Scenario, e: &Export, signal: &Signal, travel_s: u32, vehicles: usize) -> String {
    let program = match signal {
        Signal::Plans(_) => {
            "lists every cycle of the method's day, then runs {tail} s more under the last plan"
        }
        Signal::Realised(_) => {
            "replays, second by second, the signal the in-plant controller showed in sifrc's day (open loop: \
             SUMO's vehicles do not actuate it), then runs {tail} s more at the equal split"
        }
    }
    .replace("{tail}", &e.tail_s.to_string());
    format!(
        "# SUMO export of sifrc\n\nScenario '{}' ({}), seed {}, {}, {} periods of {} s, {vehicles} vehicles.\n\n\
         Build the network (if sifrc.net.xml is not here) and run:\n\n    {NETCONVERT}\n    sumo -c sifrc.sumocfg\n\n\
         Each approach is {} m long, {travel_s} s at free flow; a vehicle departs its upstream end when sifrc has it join \
         the stop-line queue, and the signal program starts after {travel_s} s of all red, so SUMO time = sifrc time + {travel_s} s \
         at the stop line. The program {program} so the queues clear. Lanes: sifrc's L, M, R are SUMO lanes 2, 1, 0 of each in_* edge; lefts are permissive (`g`). \
         Outputs: tripinfo.xml (per vehicle: timeLoss, waitingTime, departDelay for vehicles that could not yet enter), \
         queues.xml (per lane and second), summary.xml, lanes.xml (per lane and period: timeLoss, waitingTime, \
         entered, left), stopline.xml (each vehicle crossing the stop line, with its lane: in_X_2 is lane L).\n",
        scn.name,
        scn.origin,
        e.seed,
        e.label,
        scn.periods,
        scn.period_s,
        e.approach_m,
    )
}

/// The built network, if `netconvert` is on the PATH: run on the plain files in a scratch
/// folder.
fn netconvert(files: &[(&str, Vec<u8>)]) -> Result<Option<Vec<u8>>> {
    let found = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("netconvert").is_file()));
    if !found {
        return Ok(None);
    }
    let dir = std::env::temp_dir().join(format!("sifrc-netconvert-{}", std::process::id()));
    let fail = |e: std::io::Error| Error::io(&dir, e);
    std::fs::create_dir_all(&dir).map_err(fail)?;
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).map_err(fail)?;
    }
    let words: Vec<&str> = NETCONVERT.split_whitespace().collect();
    let status =
        std::process::Command::new(words[0]).args(&words[1..]).current_dir(&dir).output().map_err(fail)?;
    let net = std::fs::read(dir.join("sifrc.net.xml"));
    let _ = std::fs::remove_dir_all(&dir);
    match net {
        Ok(net) if status.status.success() => Ok(Some(net)),
        _ => Err(Error::Output(format!(
            "netconvert failed: {}",
            String::from_utf8_lossy(&status.stderr).lines().next().unwrap_or("no message")
        ))),
    }
}
