//! A ring-barrier plan as an engineer reads it: the diagram (each ring a row of phases, green,
//! yellow and all-red to scale, the barriers as dashed lines), the cycle's signal states
//! second by second, and a summary of the phasing.

use std::fmt::Write;

use crate::error::Result;

use crate::model::intersection::phasing::{GapOut, RINGS, SIDES};
use crate::model::intersection::ring_plan::{PhaseTimes, RingPlan};
use crate::model::intersection::{Intersection, LeftTurn};
use crate::output::format::{csv_error, finish_csv};
use crate::output::html::escape;

const WIDTH: f64 = 840.0;
const LEFT: f64 = 60.0;
const ROW: f64 = 44.0;

/// The diagram of `plan` as an SVG document.
pub fn diagram(x: &Intersection, times: &PhaseTimes, plan: &RingPlan, title: &str) -> String {
    let scale = (WIDTH - LEFT - 20.0) / plan.cycle as f64;
    let at = |t: u32| LEFT + t as f64 * scale;
    let height = 60.0 + ROW * RINGS as f64 + 30.0;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{height}\" font-family=\"sans-serif\" \
         font-size=\"12\">\n<text x=\"{LEFT}\" y=\"24\" font-size=\"14\">{}</text>\n",
        escape(title)
    );
    for r in 0..RINGS {
        let y = 40.0 + ROW * r as f64;
        let _ = writeln!(svg, "<text x=\"8\" y=\"{}\">ring {}</text>", y + ROW / 2.0 + 4.0, r + 1);
        let mut t = 0;
        for s in 0..SIDES {
            let side_end = t + plan.side_length(&x.phasing, times, s);
            for &p in &x.phasing.rings[r][s] {
                let (g, timing) = (plan.green[p as usize - 1], times[p as usize - 1]);
                for (from, len, colour) in [
                    (t, g, "#2ca02c"),
                    (t + g, timing.yellow, "#ffd700"),
                    (t + g + timing.yellow, timing.all_red, "#d62728"),
                ] {
                    let _ = writeln!(
                        svg,
                        "<rect x=\"{:.1}\" y=\"{y}\" width=\"{:.1}\" height=\"{}\" fill=\"{colour}\" stroke=\"#333\"/>",
                        at(from),
                        len as f64 * scale,
                        ROW - 8.0
                    );
                }
                let _ =
                    writeln!(svg, "<text x=\"{:.1}\" y=\"{}\">Φ{p} {g} s</text>", at(t) + 4.0, y + ROW / 2.0);
                t += g + timing.clearance();
            }
            t = side_end;
            let _ = writeln!(
                svg,
                "<line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"34\" y2=\"{1}\" stroke=\"#000\" stroke-dasharray=\"4 3\"/>",
                at(t),
                40.0 + ROW * RINGS as f64
            );
        }
    }
    let axis = 40.0 + ROW * RINGS as f64 + 16.0;
    for t in (0..=plan.cycle).step_by(10) {
        let _ = writeln!(svg, "<text x=\"{:.1}\" y=\"{axis}\" text-anchor=\"middle\">{t}</text>", at(t));
    }
    svg.push_str("</svg>\n");
    svg
}

/// The cycle's states as CSV: a row per second, a column per movement of a present leg
/// (G protected, g permitted, y yellow, r red).
pub fn states_csv(
    x: &Intersection,
    times: &PhaseTimes,
    plan: &RingPlan,
    names: &[String],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header =
        std::iter::once("second".to_string()).chain(x.movements().into_iter().map(|m| m.label(names)));
    w.write_record(header.collect::<Vec<_>>()).map_err(csv_error)?;
    for (t, state) in plan.states(x, times).iter().enumerate() {
        let row = std::iter::once(t.to_string()).chain(state.chars().map(String::from));
        w.write_record(row.collect::<Vec<_>>()).map_err(csv_error)?;
    }
    finish_csv(w)
}

/// One line per ring and per approach: what runs where.
pub fn summary(x: &Intersection, names: &[String]) -> Vec<String> {
    let gap_out = match x.phasing.gap_out {
        GapOut::Simultaneous => "simultaneous gap-out",
        GapOut::PerRing => "gap-out per ring",
    };
    let mut lines = vec![format!("NEMA dual ring, {gap_out}")];
    for (r, ring) in x.phasing.rings.iter().enumerate() {
        let side = |s: usize| ring[s].iter().map(|p| p.to_string()).collect::<Vec<_>>().join(" ");
        lines.push(format!("ring {}: {} | {}", r + 1, side(0), side(1)));
    }
    for (i, leg) in x.legs.iter().enumerate() {
        let Some(through) = leg.through_phase else {
            lines.push(format!("{}: no leg", names[i]));
            continue;
        };
        let l = leg.lanes;
        let bay = |m: Option<u32>| m.map(|m| format!(" ({m}-m bay)")).unwrap_or_default();
        let lanes = [
            (l.left, format!("left{}", bay(leg.left_bay_m))),
            (l.left_through, "left-through".into()),
            (l.through, "through".into()),
            (l.through_right, "through-right".into()),
            (l.right, format!("right{}", bay(leg.right_bay_m))),
        ];
        let lanes: Vec<String> =
            lanes.iter().filter(|(n, _)| *n > 0).map(|(n, kind)| format!("{n} {kind}")).collect();
        let lead = |p| if x.phasing.leads(p) { "leading" } else { "lagging" };
        let left = match leg.left {
            LeftTurn::Permitted => format!("left permitted on {through}"),
            LeftTurn::Protected(p) => format!("left protected on {p} ({})", lead(p)),
            LeftTurn::ProtectedPermitted(p) => {
                format!("left protected on {p} ({}), permitted on {through}", lead(p))
            }
        };
        lines.push(format!("{}: {}; through and right on {through}, {left}", names[i], lanes.join(", ")));
    }
    lines
}
