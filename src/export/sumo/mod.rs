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

mod signal;

use signal::program;
pub use signal::Signal;

use crate::engine::layout::*;
use crate::error::{Error, Result};
use crate::model::arrivals::{crosswalk_pedestrians, DayArrivals};
use crate::model::phases::Crosswalk;
use crate::model::scenario::Scenario;

/// Free-flow speed on the approaches.
const SPEED_M_S: f64 = 13.89;

/// SUMO's lane index of sifrc's lane L, M, R (SUMO counts from the right), without sidewalks.
const SUMO_LANE: [usize; LANES_PER_APPROACH] = [2, 1, 0];
/// Width of the sidewalks an export with pedestrians gives every edge.
const SIDEWALK_M: u32 = 2;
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

/// Where the vehicle lanes and the crossings are: with pedestrians every edge has a sidewalk as
/// SUMO's lane 0 (its rightmost), which moves the vehicle lanes up by one, and each crosswalk is
/// a signalled crossing, its link after the vehicles' in the state strings.
struct Layout<'a> {
    crossings: &'a [Crosswalk],
}

impl Layout<'_> {
    /// SUMO's index of sifrc's lane `lane` on an edge.
    fn sumo_lane(&self, lane: usize) -> usize {
        SUMO_LANE[lane] + usize::from(!self.crossings.is_empty())
    }
}

/// What goes into an export besides the day: its label, the seed, the approaches' length, how
/// long SUMO runs on after the day, and whether the scenario's pedestrians walk in it.
pub struct Export {
    /// The method, or the plan, whose day it is.
    pub label: String,
    pub seed: u64,
    pub approach_m: u32,
    pub tail_s: u32,
    pub pedestrians: bool,
}

impl Export {
    /// Why these lengths make no scenario, if they do not.
    pub fn check(&self, scn: &Scenario) -> Result<()> {
        if !(10..=10_000).contains(&self.approach_m) || self.tail_s > 86_400 {
            return Err(Error::Usage(
                "--approach-m must be within 10..=10000 m and --tail-s at most 86400 s".into(),
            ));
        }
        if self.pedestrians && scn.crosswalks.is_empty() {
            return Err(Error::Usage(format!(
                "--pedestrians: scenario '{}' ({}) has no [[crosswalk]] for them to walk on",
                scn.name, scn.origin
            )));
        }
        Ok(())
    }

    fn layout<'a>(&self, scn: &'a Scenario) -> Layout<'a> {
        Layout { crossings: if self.pedestrians { &scn.crosswalks } else { &[] } }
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
        let layout = self.layout(scn);
        let pedestrians: Vec<Vec<u32>> = match self.pedestrians {
            true => (0..scn.crosswalks.len()).map(|k| crosswalk_pedestrians(scn, self.seed, k)).collect(),
            false => Vec::new(),
        };
        let trips = routes(scn, arrivals, &pedestrians, travel_s);
        let readme = readme(scn, self, &layout, signal, travel_s, &trips);
        let mut files = network(&layout, self.approach_m, travel_s);
        files.push(("sifrc.tll.xml", program(&layout, signal, scn, end, travel_s).into_bytes()));
        files.push(("sifrc.rou.xml", trips.xml.into_bytes()));
        files.push(("sifrc.add.xml", detectors(&layout, scn.period_s).into_bytes()));
        files.push(("sifrc.sumocfg", config(end + travel_s as u64).into_bytes()));
        files.push(("README.md", readme.into_bytes()));
        if let Some(net) = netconvert(&files)? {
            files.push(("sifrc.net.xml", net));
        }
        Ok(files)
    }
}

fn network(layout: &Layout, approach_m: u32, travel_s: u32) -> Vec<(&'static str, Vec<u8>)> {
    let l = approach_m as i64;
    let at = [(0, l), (l, 0), (0, -l), (-l, 0)];
    let mut nodes =
        String::from("<nodes>\n    <node id=\"C\" x=\"0\" y=\"0\" type=\"traffic_light\" tl=\"C\"/>\n");
    for (i, (x, y)) in at.iter().enumerate() {
        let _ = writeln!(nodes, "    <node id=\"{}\" x=\"{x}\" y=\"{y}\" type=\"priority\"/>", NAMES[i]);
    }
    nodes += "</nodes>\n";
    let speed = approach_m as f64 / travel_s as f64;
    let sidewalk = match layout.crossings.is_empty() {
        true => String::new(),
        false => format!(" sidewalkWidth=\"{SIDEWALK_M}\""),
    };
    let mut edges = String::from("<edges>\n");
    for name in NAMES {
        let _ = writeln!(
            edges,
            "    <edge id=\"in_{name}\" from=\"{name}\" to=\"C\" numLanes=\"3\" speed=\"{speed:.3}\"{sidewalk}/>"
        );
        let _ = writeln!(
            edges,
            "    <edge id=\"out_{name}\" from=\"C\" to=\"{name}\" numLanes=\"3\" speed=\"{speed:.3}\"{sidewalk}/>"
        );
    }
    edges += "</edges>\n";
    let connections =
        format!("<connections>\n{}{}</connections>\n", connection_lines(layout), crossing_lines(layout));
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
fn connection_lines(layout: &Layout) -> String {
    let mut out = String::new();
    for (k, (i, lane, m)) in links().into_iter().enumerate() {
        let lane = layout.sumo_lane(lane);
        let _ = writeln!(
            out,
            "    <connection from=\"in_{}\" to=\"out_{}\" fromLane=\"{lane}\" toLane=\"{lane}\" tl=\"C\" linkIndex=\"{k}\"/>",
            NAMES[i],
            NAMES[exit(i, m)]
        );
    }
    out
}

/// Each crosswalk as a crossing over its leg's two edges, signalled by the link after the
/// vehicles' (netconvert takes a crossing's link index from here).
fn crossing_lines(layout: &Layout) -> String {
    let mut out = String::new();
    for (k, c) in layout.crossings.iter().enumerate() {
        let name = NAMES[c.approach];
        let _ = writeln!(
            out,
            "    <crossing node=\"C\" edges=\"in_{name} out_{name}\" priority=\"true\" tl=\"C\" linkIndex=\"{}\"/>",
            links().len() + k
        );
    }
    out
}

/// An export's routes file and what is in it.
struct Trips {
    xml: String,
    vehicles: usize,
    pedestrians: usize,
}

/// The vehicles sifrc simulated and, with `pedestrians` (arrival seconds per crosswalk), the
/// people crossing, in departure order. A pedestrian starts at the corner at the end of its
/// leg's incoming sidewalk when sifrc has it push the button, shifted by `travel_s` as the
/// program is, and crosses to the outgoing edge's sidewalk.
fn routes(scn: &Scenario, arrivals: &DayArrivals, pedestrians: &[Vec<u32>], travel_s: u32) -> Trips {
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
    let mut trips: Vec<(u32, String)> = (vehicles.iter().enumerate())
        .map(|(n, (t, i, m))| {
            let line = format!(
                "    <vehicle id=\"v{n}\" type=\"car\" route=\"{}_{}\" depart=\"{t}\" departLane=\"best\" departSpeed=\"max\"/>",
                NAMES[*i],
                name(*m)
            );
            (*t, line)
        })
        .collect();
    let mut people: Vec<(u32, usize)> = (pedestrians.iter().enumerate())
        .flat_map(|(k, times)| times.iter().map(move |&t| (t + travel_s, scn.crosswalks[k].approach)))
        .collect();
    people.sort();
    trips.extend(people.iter().enumerate().map(|(n, &(t, leg))| {
        let leg = NAMES[leg];
        let walk = format!("<walk from=\"in_{leg}\" to=\"out_{leg}\" arrivalPos=\"1\"/>");
        (t, format!("    <person id=\"p{n}\" depart=\"{t}\" departPos=\"-1\">{walk}</person>"))
    }));
    // SUMO reads the file in departure order; the sort is stable, so vehicles keep theirs.
    trips.sort_by_key(|(t, _)| *t);
    for (_, line) in &trips {
        s += line;
        s += "\n";
    }
    Trips { xml: s + "</routes>\n", vehicles: vehicles.len(), pedestrians: people.len() }
}

/// Per-lane measures every period (lanes.xml: time loss, halting time, vehicles in and out)
/// and a loop at the stop line of every approach lane that logs each vehicle crossing it
/// (stopline.xml: which lane each vehicle used).
fn detectors(layout: &Layout, period_s: u32) -> String {
    let mut s = String::from("<additional>\n");
    let _ = writeln!(s, "    <laneData id=\"lanes\" file=\"lanes.xml\" period=\"{period_s}\"/>");
    for name in NAMES {
        for lane in (0..LANES_PER_APPROACH).map(|l| layout.sumo_lane(l)).rev() {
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

fn readme(
    scn: &Scenario,
    e: &Export,
    layout: &Layout,
    signal: &Signal,
    travel_s: u32,
    trips: &Trips,
) -> String {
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
    let [l, m, r] = [LANE_L, LANE_M, LANE_R].map(|lane| layout.sumo_lane(lane));
    let (vehicles, people) = (trips.vehicles, pedestrians_text(scn, layout, trips.pedestrians));
    format!(
        "# SUMO export of sifrc\n\nScenario '{}' ({}), seed {}, {}, {} periods of {} s, {vehicles} vehicles{people}\n\n\
         Build the network (if sifrc.net.xml is not here) and run:\n\n    {NETCONVERT}\n    sumo -c sifrc.sumocfg\n\n\
         Each approach is {} m long, {travel_s} s at free flow; a vehicle departs its upstream end when sifrc has it join \
         the stop-line queue, and the signal program starts after {travel_s} s of all red, so SUMO time = sifrc time + {travel_s} s \
         at the stop line. The program {program} so the queues clear. Lanes: sifrc's L, M, R are SUMO lanes {l}, {m}, {r} of each in_* edge; lefts are permissive (`g`). \
         Outputs: tripinfo.xml (per vehicle: timeLoss, waitingTime, departDelay for vehicles that could not yet enter), \
         queues.xml (per lane and second), summary.xml, lanes.xml (per lane and period: timeLoss, waitingTime, \
         entered, left), stopline.xml (each vehicle crossing the stop line, with its lane: in_X_{l} is lane L).\n",
        scn.name,
        scn.origin,
        e.seed,
        e.label,
        scn.periods,
        scn.period_s,
        e.approach_m,
    )
}

/// The README's account of the pedestrians, where they walk: how many, the sidewalks and the
/// crossings' walk.
fn pedestrians_text(scn: &Scenario, layout: &Layout, pedestrians: usize) -> String {
    if layout.crossings.is_empty() {
        return ".".into();
    }
    let walks: Vec<String> =
        (layout.crossings.iter()).map(|c| format!("{} {} s", NAMES[c.approach], c.walk)).collect();
    format!(
        ", {pedestrians} pedestrians. Every edge has a {SIDEWALK_M}-m sidewalk (SUMO lane 0). Each crosswalk of scenario '{}' \
         is a crossing over its leg, signal links {} on: walk (`G`) from the onset of its phase's green for its walk time \
         ({}), don't walk (`r`) after it and at every other time; SUMO's turning vehicles yield to pedestrians on it. \
         Each pedestrian pushes at the time sifrc has him arrive (shifted as the program is) and walks from the incoming \
         edge's sidewalk to the outgoing one's: tripinfo.xml's personinfo gives each one's waitingTime.",
        scn.name,
        links().len(),
        walks.join(", ")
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
