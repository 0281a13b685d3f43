//! The day's signal for SUMO as one static program: what every phase showed each second (a
//! plan method's cycles, an in-plant controller's replay, or the field log's greens), then
//! the fixed plan so the last queues clear; each second's state string in the export's link
//! order, crossings after the vehicles, equal seconds run together.

use std::fmt::Write as _;

use super::network::Layout;
use crate::control::day::MethodRun;
use crate::control::timeline::{field_lights, plan_lights, run_lights};
use crate::model::field::FieldTiming;
use crate::model::intersection::indication::{Interval, Lights, Lit};
use crate::model::scenario::Scenario;

/// The day's signal for the export.
pub enum Signal<'a> {
    /// The plans a method ordered, cycle by cycle: a cycle starting at t runs the plan of the
    /// period t falls in.
    Plans(&'a MethodRun),
    /// What an in-plant controller showed, second by second (`realised_lights`).
    Realised(&'a [Lights]),
    /// The greens a controller logged (`[field]`).
    Field(&'a FieldTiming),
}

impl Signal<'_> {
    /// Every second's lights from the day's start until `end`.
    fn lights(&self, scn: &Scenario, end: u64) -> Vec<Lights> {
        let mut out = match self {
            Signal::Plans(run) => run_lights(scn, run, end),
            Signal::Realised(lights) => lights.to_vec(),
            Signal::Field(field) => field_lights(field, scn.day_seconds()),
        };
        if let Some(last) = out.last() {
            out.extend(change_intervals(scn, *last));
        }
        let tail = plan_lights(scn, end.saturating_sub(out.len() as u64), |_| scn.fixed_plan());
        out.extend(tail);
        out
    }

    /// What the README says the program is.
    pub(super) fn describe(&self, tail_s: u32) -> String {
        match self {
            Signal::Plans(_) => format!(
                "lists every cycle of the method's day, then runs {tail_s} s more under the last plan"
            ),
            Signal::Realised(_) => format!(
                "replays, second by second, the signal the in-plant controller showed in sifrc's day (open loop: \
                 SUMO's vehicles do not actuate it), then runs {tail_s} s more at the equal split"
            ),
            Signal::Field(_) => format!(
                "replays, second by second, the greens, yellows and red clearances the controller logged, \
                 then runs {tail_s} s more at the equal split"
            ),
        }
    }
}

/// After a timeline that ends in a green or a change interval (a replay cut at the day's end),
/// the seconds that finish every phase's change interval, so that the next plan's green
/// never follows a green without its yellow and all-red.
fn change_intervals(scn: &Scenario, last: Lights) -> Vec<Lights> {
    let after = |k: u32| -> Lights {
        std::array::from_fn(|i| {
            let lit = last[i]?;
            let pos = match lit.interval {
                Interval::Green => k,
                _ => lit.pos + 1 + k,
            };
            let t = scn.phase_times[i];
            let interval = match pos {
                _ if pos < t.yellow => Interval::Yellow,
                _ if pos < t.clearance() => Interval::AllRed,
                _ => return None,
            };
            Some(Lit { interval, pos })
        })
    };
    (0..).map(after).take_while(|l| l.iter().any(Option::is_some)).collect()
}

/// A second's state string: each link's indication, then each crossing's walk (`G`) for its
/// walk time from the onset of its phase's green and don't walk (`r`) after it: no
/// pedestrian starts in the clearance, as under the flashing don't walk.
fn state(layout: &Layout, lights: &Lights) -> String {
    let vehicles = layout.links.iter().map(|l| layout.x.indication(lights, l.movement).code());
    let walking = |c: &crate::model::phases::Crosswalk| {
        let lit = layout.x.walk_phase(c.approach).and_then(|p| lights[p as usize - 1]);
        lit.is_some_and(|l| l.interval == Interval::Green && l.pos < c.walk)
    };
    let crossings = layout.crossings.iter().map(|c| if walking(c) { 'G' } else { 'r' });
    vehicles.chain(crossings).collect()
}

/// One static program of the day's signal until `end`, after `travel_s` of all red.
pub(super) fn program(layout: &Layout, signal: &Signal, scn: &Scenario, end: u64, travel_s: u32) -> String {
    // The all-red before the day stands apart, so the day's first phase starts on time.
    let mut steps: Vec<(u32, String)> = vec![(travel_s, state(layout, &[None; 8]))];
    let mut day: Vec<(u32, String)> = Vec::new();
    for lights in signal.lights(scn, end) {
        let now = state(layout, &lights);
        match day.last_mut() {
            Some((seconds, last)) if *last == now => *seconds += 1,
            _ => day.push((1, now)),
        }
    }
    steps.extend(day);
    let mut s =
        String::from("<tlLogics>\n    <tlLogic id=\"C\" type=\"static\" programID=\"sifrc\" offset=\"0\">\n");
    for (duration, state) in steps.iter().filter(|(d, _)| *d > 0) {
        let _ = writeln!(s, "        <phase duration=\"{duration}\" state=\"{state}\"/>");
    }
    s + "    </tlLogic>\n" + &layout.link_lines() + "</tlLogics>\n"
}
