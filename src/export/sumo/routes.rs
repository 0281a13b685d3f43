//! The export's routes: the very vehicles sifrc simulated and, with pedestrians, the people
//! crossing, in departure order.

use std::fmt::Write as _;

use super::network::{Layout, NAMES};
use crate::engine::layout::{vehicle_approach, vehicle_movement, vehicle_time};
use crate::model::arrivals::DayArrivals;
use crate::model::intersection::movement::{Movement, Turn};
use crate::model::scenario::Scenario;

/// An export's routes file and what is in it.
pub(super) struct Trips {
    pub xml: String,
    pub vehicles: usize,
    pub pedestrians: usize,
}

/// The route of movement `m`: "N_left".
fn route_id(m: Movement) -> String {
    format!("{}_{}", NAMES[m.approach], m.turn.name())
}

/// The vehicles sifrc simulated and, with `pedestrians` (arrival seconds per crosswalk), the
/// people crossing, in departure order. A pedestrian starts at the corner at the end of its
/// leg's incoming sidewalk when sifrc has it push the button, shifted by `travel_s` as the
/// program is, and crosses to the outgoing edge's sidewalk.
pub(super) fn routes(
    scn: &Scenario,
    layout: &Layout,
    arrivals: &DayArrivals,
    pedestrians: &[Vec<u32>],
    travel_s: u32,
) -> Trips {
    let mut vehicles: Vec<(u32, usize, u32)> = (arrivals.approaches.iter().flatten())
        .filter(|&&v| (vehicle_time(v) as u64) < scn.day_seconds())
        .map(|&v| (vehicle_time(v), vehicle_approach(v), vehicle_movement(v)))
        .collect();
    vehicles.sort();
    let mut s = String::from("<routes>\n");
    s += "    <vType id=\"car\" length=\"5\" minGap=\"2\" maxSpeed=\"20\"/>\n";
    for m in layout.movements() {
        let _ = writeln!(s, "    <route id=\"{}\" edges=\"{}\"/>", route_id(m), layout.route(m).join(" "));
    }
    let mut trips: Vec<(u32, String)> = (vehicles.iter().enumerate())
        .map(|(n, &(t, i, code))| {
            let route = route_id(Movement::new(i, Turn::of_code(code)));
            let line = format!(
                "    <vehicle id=\"v{n}\" type=\"car\" route=\"{route}\" depart=\"{t}\" departLane=\"best\" departSpeed=\"max\"/>"
            );
            (t, line)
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
