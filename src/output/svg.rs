//! SVG line charts (plotters), rendered to a string so they can be written atomically.

use plotters::prelude::*;

use crate::error::{Error, Result};

/// One line of a chart.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

pub struct Chart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let pts = || series.iter().flat_map(|s| s.points.iter());
    let fold = |f: fn(&(f64, f64)) -> f64| {
        pts().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let (x, y) = (fold(|p| p.0), fold(|p| p.1));
    let x = if x.0 < x.1 { x } else { (0.0, 1.0) };
    // Charts of queues and delays start at zero.
    let y = (y.0.min(0.0), if y.1 > y.0.min(0.0) { y.1 * 1.05 } else { 1.0 });
    (x, y)
}

/// How a chart draws its series.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Marks {
    Lines,
    Dots,
}

/// Render `chart` as an SVG document, its series as lines.
pub fn line_chart(chart: &Chart) -> Result<String> {
    render(chart, Marks::Lines)
}

/// Render `chart` as an SVG document, its series as dots (a scatter plot).
pub fn dot_chart(chart: &Chart) -> Result<String> {
    render(chart, Marks::Dots)
}

fn render(chart: &Chart, marks: Marks) -> Result<String> {
    let mut svg = String::new();
    let fail = |e: String| Error::Output(format!("plot '{}': {e}", chart.title));
    {
        let root = SVGBackend::with_string(&mut svg, (960, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let ((x0, x1), (y0, y1)) = bounds(&chart.series);
        let mut c = ChartBuilder::on(&root)
            .caption(chart.title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| fail(e.to_string()))?;
        c.configure_mesh()
            .x_desc(chart.x_label)
            .y_desc(chart.y_label)
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        for (k, s) in chart.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let points = s.points.iter().copied();
            let drawn = match marks {
                Marks::Lines => c.draw_series(LineSeries::new(points, color.stroke_width(2))),
                Marks::Dots => c.draw_series(points.map(|p| Circle::new(p, 2, color.filled()))),
            };
            drawn
                .map_err(|e| fail(e.to_string()))?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    Ok(svg)
}

/// One row of a timing chart: its label, its intervals (start and end in the chart's
/// seconds, and the colour's index in `INTERVAL_COLOURS`), and ticks (the detector actuations).
pub struct TimingRow {
    pub label: String,
    pub intervals: Vec<(f64, f64, usize)>,
    pub ticks: Vec<f64>,
}

/// Green, yellow, red clearance.
pub const INTERVAL_COLOURS: [&str; 3] = ["#2ca02c", "#f2c200", "#d62728"];

/// A timing chart over `[0, span]` seconds: a bar per row, red where no interval is drawn,
/// ticks above it; the x axis labelled every `step` seconds as `label(t)`.
pub fn timing_chart(
    title: &str,
    rows: &[TimingRow],
    span: f64,
    step: f64,
    label: impl Fn(f64) -> String,
) -> String {
    let (left, width, row_h) = (90.0, 840.0, 44.0);
    let height = 70.0 + row_h * rows.len() as f64 + 40.0;
    let x = |t: f64| left + width * (t / span).clamp(0.0, 1.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"960\" height=\"{height}\" viewBox=\"0 0 960 {height}\" font-family=\"sans-serif\">\n\
         <rect width=\"960\" height=\"{height}\" fill=\"white\"/>\n\
         <text x=\"480\" y=\"28\" font-size=\"20\" text-anchor=\"middle\">{}</text>\n",
        crate::output::html::escape(title)
    );
    for (k, row) in rows.iter().enumerate() {
        let top = 60.0 + row_h * k as f64;
        let bar = top + 14.0;
        s += &format!(
            "<text x=\"{}\" y=\"{}\" font-size=\"14\" text-anchor=\"end\">{}</text>\n<rect x=\"{left}\" y=\"{bar}\" width=\"{width}\" height=\"18\" fill=\"#f4b6b6\"/>\n",
            left - 8.0,
            bar + 14.0,
            crate::output::html::escape(&row.label)
        );
        for &(a, b, colour) in &row.intervals {
            let (xa, xb) = (x(a), x(b));
            s += &format!(
                "<rect x=\"{xa:.1}\" y=\"{bar}\" width=\"{:.1}\" height=\"18\" fill=\"{}\"/>\n",
                (xb - xa).max(0.0),
                INTERVAL_COLOURS[colour]
            );
        }
        for &t in &row.ticks {
            s += &format!(
                "<line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"{1}\" y2=\"{2}\" stroke=\"black\"/>\n",
                x(t),
                top + 2.0,
                bar
            );
        }
    }
    let axis = 60.0 + row_h * rows.len() as f64 + 10.0;
    let mut t = 0.0;
    while t <= span {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{}</text>\n",
            x(t),
            axis + 14.0,
            crate::output::html::escape(&label(t))
        );
        t += step;
    }
    s + "</svg>\n"
}
