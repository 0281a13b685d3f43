//! A scenario file read (`schema.rs`), its tables checked, field by field, against what the
//! model means (`limits.rs`), and made into a `Scenario`. Every refusal names the file and the
//! field (or the line, for TOML that does not parse).

use std::ops::RangeInclusive;

use crate::engine::layout::{APPROACHES, CYCLE_SLOTS, PHASES, SHARED_LANE_STORAGE};
use crate::error::{line_of, Error, Result};
use crate::model::faults::Faults;
use crate::model::intersection::Intersection;
use crate::model::phases::min_greens;
use crate::model::scenario::limits::*;
use crate::model::scenario::schema::*;
use crate::model::scenario::{
    check_arrivals, Actuated, Approach, Bunching, Detectors, LaneChoice, MaxPressure, PhaseTiming, Scenario,
    DEFAULT_SEGMENTS,
};
use crate::output::digest::digest;

/// The file being checked, for the errors' names.
pub(super) struct Check<'a> {
    pub(super) file: &'a str,
}

impl Check<'_> {
    pub(super) fn bad(&self, field: &str, msg: String) -> Error {
        Error::invalid(self.file, field, msg)
    }

    pub(super) fn within(
        &self,
        field: &str,
        value: u32,
        range: RangeInclusive<u32>,
        unit: &str,
    ) -> Result<()> {
        if range.contains(&value) {
            return Ok(());
        }
        Err(self.bad(field, format!("{value} {unit} is outside {}..={} {unit}", range.start(), range.end())))
    }

    /// Each lane's saturation headway: within its bounds and a whole number of ticks.
    fn saturation_headways(&self, h: PerLane) -> Result<()> {
        for (l, s) in h.of().into_iter().enumerate() {
            if !(SATURATION_HEADWAY_S.contains(&s) && ticks(s).1) {
                let (lo, hi) = (SATURATION_HEADWAY_S.start(), SATURATION_HEADWAY_S.end());
                let msg = format!("{s} s is not a headway of {lo}..={hi} s in whole hundredths of a second");
                return Err(self.bad(&h.field("saturation_headway_s", l), msg));
            }
        }
        Ok(())
    }

    fn plant(&self, p: &RawPlant) -> Result<()> {
        self.saturation_headways(p.saturation_headway_s)?;
        self.within("plant.left_gap_s", p.left_gap_s, LEFT_GAP_S, "s")?;
        self.within("plant.critical_gap_s", p.critical_gap_s, CRITICAL_GAP_S, "s")?;
        self.within("plant.follow_up_s", p.follow_up_s, FOLLOW_UP_S, "s")?;
        self.within("plant.sneakers", p.sneakers, SNEAKERS, "vehicles")?;
        self.within("plant.lefts_in_junction", p.lefts_in_junction, LEFTS_IN_JUNCTION, "vehicles")?;
        if p.lefts_in_junction > 0 && !matches!(p.lane_choice, LaneChoice::Shared | LaneChoice::Changing) {
            return Err(self.bad(
                "plant.lefts_in_junction",
                "a left-turner waiting in the junction lets throughs behind it go only where lane L keeps \
                 its order: set plant.lane_choice to \"shared\" or \"changing\""
                    .to_string(),
            ));
        }
        self.within("plant.vehicle_spacing_m", p.vehicle_spacing_m, VEHICLE_SPACING_M, "m")?;
        self.within("plant.detector_distance_m", p.detector_distance_m, DETECTOR_DISTANCE_M, "m")?;
        if let Some(length) = p.approach_length_m {
            self.within("plant.approach_length_m", length, APPROACH_LENGTH_M, "m")?;
            if length < p.vehicle_spacing_m {
                return Err(self.bad(
                    "plant.approach_length_m",
                    format!(
                        "{length} m holds no vehicle at the {} m jam spacing (zero storage)",
                        p.vehicle_spacing_m
                    ),
                ));
            }
        }
        self.shared_lane_fits(p)
    }

    /// The shared and changing lane choices keep the order of at most `SHARED_LANE_STORAGE`
    /// vehicles a lane.
    fn shared_lane_fits(&self, p: &RawPlant) -> Result<()> {
        let name = match p.lane_choice {
            LaneChoice::Shared => "shared",
            LaneChoice::Changing => "changing",
            _ => return Ok(()),
        };
        let holds = p.approach_length_m.map(|m| m / p.vehicle_spacing_m);
        if holds.is_some_and(|n| n <= SHARED_LANE_STORAGE) {
            return Ok(());
        }
        let longest = SHARED_LANE_STORAGE * p.vehicle_spacing_m + p.vehicle_spacing_m - 1;
        Err(self.bad(
            "plant.lane_choice",
            format!(
                "\"{name}\" keeps at most {SHARED_LANE_STORAGE} vehicles a lane in order: give plant.approach_length_m, \
                 at most {longest} m at the {} m jam spacing",
                p.vehicle_spacing_m
            ),
        ))
    }

    fn controllers(&self, c: &RawControllers) -> Result<()> {
        let a = &c.actuated;
        self.within("controllers.actuated.min_green_s", a.min_green_s, GREEN_S, "s")?;
        self.within("controllers.actuated.passage_s", a.passage_s, PASSAGE_S, "s")?;
        for (field, max) in [("max_green_a_s", a.max_green_a_s), ("max_green_b_s", a.max_green_b_s)] {
            if let Some(max) = max {
                let longest = a.min_green_s..=*GREEN_S.end();
                self.within(&format!("controllers.actuated.{field}"), max, longest, "s")?;
            }
        }
        let mp = &c.max_pressure;
        self.within("controllers.max_pressure.slot_s", mp.slot_s, PRESSURE_SLOT_S, "s")?;
        self.within("controllers.max_pressure.min_green_s", mp.min_green_s, GREEN_S, "s")
    }

    fn bunching(&self, a: &RawArrivals) -> Result<Bunching> {
        if !(a.min_headway_s.is_finite() && MIN_HEADWAY_S.contains(&a.min_headway_s)) {
            return Err(
                self.bad("arrivals.min_headway_s", format!("{} s is not within 0..=10 s", a.min_headway_s))
            );
        }
        if !(a.free_share.is_finite() && a.free_share > 0.0 && a.free_share <= 1.0) {
            return Err(
                self.bad("arrivals.free_share", format!("{} is not a share within (0, 1]", a.free_share))
            );
        }
        Ok(Bunching { min_headway_s: a.min_headway_s, free_share: a.free_share })
    }

    /// `[arrivals] scale`: every expected count times it, each still a valid count.
    fn scale(&self, approaches: &mut [Approach], scale: f64, period_s: u32) -> Result<()> {
        if !(scale.is_finite() && (0.0..=MAX_DEMAND_SCALE).contains(&scale)) {
            return Err(
                self.bad("arrivals.scale", format!("{scale} is not a factor within 0..={MAX_DEMAND_SCALE}"))
            );
        }
        for (i, a) in approaches.iter_mut().enumerate() {
            for (k, n) in a.arrivals.iter_mut().enumerate() {
                *n *= scale;
                check_arrivals(*n, period_s).map_err(|msg| {
                    self.bad("arrivals.scale", format!("approach {} period {k} scaled: {msg}", i + 1))
                })?;
            }
        }
        Ok(())
    }

    /// The detectors, on every lane and within it where lanes have a length.
    fn detectors(
        &self,
        d: Option<RawDetectors>,
        approach_length_m: Option<u32>,
    ) -> Result<Option<Detectors>> {
        let Some(d) = d else { return Ok(None) };
        self.within("detectors.stop_bar_zone_m", d.stop_bar_zone_m, STOP_BAR_ZONE_M, "m")?;
        self.within("detectors.advance_loop_length_m", d.advance_loop_length_m, ADVANCE_LOOP_LENGTH_M, "m")?;
        if let Some(at) = d.advance_loop_m {
            self.within("detectors.advance_loop_m", at, ADVANCE_LOOP_M, "m")?;
        }
        let far_end = d.advance_loop_m.map_or(d.stop_bar_zone_m, |at| at + d.advance_loop_length_m);
        if let Some(length) = approach_length_m.filter(|&length| far_end > length) {
            let field = if d.advance_loop_m.is_some() {
                "detectors.advance_loop_m"
            } else {
                "detectors.stop_bar_zone_m"
            };
            return Err(self.bad(field, format!("the detector ends {far_end} m from the stop line, past the {length}-m lanes (plant.approach_length_m)")));
        }
        let advance_loop_m = d.advance_loop_m.map(|at| (at, d.advance_loop_length_m));
        Ok(Some(Detectors { stop_bar_zone_m: d.stop_bar_zone_m, advance_loop_m }))
    }

    fn cv(&self, cv: f64) -> Result<()> {
        if !(cv.is_finite() && (0.0..=MAX_CV).contains(&cv)) {
            return Err(self.bad("arrivals.cv", format!("{cv} is not a number within 0..={MAX_CV}")));
        }
        Ok(())
    }

    fn approach_count(&self, raw: &RawScenario) -> Result<()> {
        if raw.approach.len() != APPROACHES {
            return Err(self.bad(
                "approach",
                format!(
                    "expected {APPROACHES} [[approach]] tables (N, E, S, W), found {}",
                    raw.approach.len()
                ),
            ));
        }
        Ok(())
    }

    /// The period count: as given, or the first approach's.
    fn periods(&self, raw: &RawScenario) -> Result<usize> {
        let max_periods = (MAX_DAY_S / raw.period_s) as usize;
        let periods = match raw.periods {
            Some(0) => return Err(self.bad("periods", "must be at least 1".into())),
            Some(n) if n > max_periods => {
                return Err(self.bad(
                    "periods",
                    format!("{n} periods of {} s exceed the longest day, {MAX_DAY_S} s", raw.period_s),
                ))
            }
            Some(n) => n,
            None => raw.approach[0].arrivals.len(),
        };
        // Lengths first, so that nothing is allocated for a period count the arrays belie.
        for (i, a) in raw.approach.iter().enumerate() {
            self.arrivals_length(a, i, periods, max_periods, raw.period_s)?;
        }
        Ok(periods)
    }

    /// The arrival array has `periods` entries (of at most `max_periods`).
    fn arrivals_length(
        &self,
        a: &RawApproach,
        i: usize,
        periods: usize,
        max_periods: usize,
        period_s: u32,
    ) -> Result<()> {
        let n = a.arrivals.len();
        let msg = match n {
            0 => "needs at least one period".to_string(),
            _ if n > max_periods => {
                format!("{n} periods of {period_s} s exceed the longest day, {MAX_DAY_S} s")
            }
            _ if n != periods => format!("has {n} periods, expected {periods}"),
            _ => return Ok(()),
        };
        Err(self.bad(&format!("approach[{}].arrivals", i + 1), format!("({}) {msg}", a.name)))
    }

    fn approach(&self, a: RawApproach, i: usize, periods: usize, period_s: u32) -> Result<Approach> {
        let field = |name: &str| format!("approach[{}].{name}", i + 1);
        // Messages name the approach as the file does, e.g. "(N) has 63 periods".
        let bad = |field: String, msg: String| self.bad(&field, format!("({}) {msg}", a.name));
        for (k, &n) in a.arrivals.iter().enumerate() {
            check_arrivals(n, period_s).map_err(|msg| bad(format!("{}[{k}]", field("arrivals")), msg))?;
        }
        let expand = |name: &str, s: Share| -> Result<Vec<f64>> {
            let v = match s {
                Share::Constant(x) => vec![x; periods],
                Share::PerPeriod(v) if v.len() == periods => v,
                Share::PerPeriod(v) => {
                    return Err(bad(field(name), format!("has {} periods, expected {periods}", v.len())))
                }
            };
            if let Some(x) = v.iter().find(|x| !(x.is_finite() && (0.0..=1.0).contains(*x))) {
                return Err(bad(field(name), format!("share {x} is not within 0..1")));
            }
            Ok(v)
        };
        let left = expand("left", a.left)?;
        let through = expand("through", a.through)?;
        let right = expand("right", a.right)?;
        for k in 0..periods {
            let sum = left[k] + through[k] + right[k];
            if (sum - 1.0).abs() > 1e-6 {
                return Err(bad(
                    field("left/through/right"),
                    format!("turning shares of period {k} sum to {sum}, not 1"),
                ));
            }
        }
        Ok(Approach { arrivals: a.arrivals, left, through, right })
    }

    /// Each period belongs to the last segment that starts at or before its clock time of day
    /// (the first segment if none does); a scenario of several days repeats the segments each
    /// day.
    fn segments(
        &self,
        starts: &[String],
        start_min: u32,
        period_s: u32,
        periods: usize,
    ) -> Result<Vec<usize>> {
        let mut mins = Vec::with_capacity(starts.len());
        for (k, s) in starts.iter().enumerate() {
            let field = format!("segments[{k}]");
            let m =
                parse_clock(s).ok_or_else(|| self.bad(&field, format!("'{s}' is not a clock time HH:MM")))?;
            if mins.last().is_some_and(|&prev| m <= prev) {
                return Err(self.bad(&field, "segment starts must increase".to_string()));
            }
            mins.push(m);
        }
        if mins.is_empty() {
            return Err(self.bad("segments", "needs at least one segment start".into()));
        }
        Ok((0..periods)
            .map(|k| {
                let clock = (start_min as u64 + k as u64 * period_s as u64 / 60) % (24 * 60);
                mins.iter().rposition(|&m| m as u64 <= clock).unwrap_or(0)
            })
            .collect())
    }
}

impl Scenario {
    /// The scenario in `text` (from `origin`, for messages), every field checked.
    pub fn parse(text: &str, origin: &str) -> Result<Scenario> {
        let raw: RawScenario = toml::from_str(text).map_err(|e| Error::Parse {
            file: origin.to_string(),
            line: e.span().map_or(1, |s| line_of(text, s.start)),
            msg: e.message().trim().replace('\n', " "),
        })?;
        let mut scn = Scenario::validate(raw, origin)?;
        scn.digest = digest(text.as_bytes());
        Ok(scn)
    }

    /// The scenario of `raw`, every field checked.
    fn validate(mut raw: RawScenario, file: &str) -> Result<Scenario> {
        let check = Check { file };
        let field = raw.field.take();
        if raw.name.is_empty() || raw.name.chars().count() > 200 || raw.name.chars().any(char::is_control) {
            return Err(check.bad("name", "must be 1 to 200 characters with no control characters".into()));
        }
        let start_min = parse_clock(&raw.start).ok_or_else(|| {
            check.bad("start", format!("'{}' is not a clock time HH:MM", raw.start.escape_debug()))
        })?;
        check.within("period_s", raw.period_s, PERIOD_S, "s")?;
        let mut phases = check.phases(&raw.signal)?;
        let crosswalks = check.crosswalks(&raw.crosswalk)?;
        let greens = min_greens(raw.signal.min_green_s, &crosswalks);
        for (p, g) in phases.iter_mut().zip(greens) {
            p.min_green = g;
        }
        check.fits_cycle(raw.signal.cycle_s, &phases, &crosswalks)?;
        check.plant(&raw.plant)?;
        check.controllers(&raw.controllers)?;
        check.cv(raw.arrivals.cv)?;
        let bunching = check.bunching(&raw.arrivals)?;
        let detectors = check.detectors(raw.detectors, raw.plant.approach_length_m)?;
        check.approach_count(&raw)?;
        let names: Vec<String> = raw.approach.iter().map(|a| a.name.clone()).collect();
        let intersection = check.intersection(&raw, &names)?;
        let faults = raw.faults.unwrap_or(Faults::NONE);
        faults.check().map_err(|msg| check.bad("faults", msg))?;
        let periods = check.periods(&raw)?;
        let segment_starts =
            raw.segments.clone().unwrap_or_else(|| DEFAULT_SEGMENTS.iter().map(|s| s.to_string()).collect());
        let segment_of = check.segments(&segment_starts, start_min, raw.period_s, periods)?;
        let mut scn = Scenario::assemble(&raw, file, start_min, periods, segment_of, faults);
        (scn.phases, scn.crosswalks, scn.bunching, scn.detectors) = (phases, crosswalks, bunching, detectors);
        scn.approaches = (raw.approach.into_iter().enumerate())
            .map(|(i, a)| check.approach(a, i, periods, raw.period_s))
            .collect::<Result<_>>()?;
        check.scale(&mut scn.approaches, raw.arrivals.scale, raw.period_s)?;
        check.movements(&intersection, &scn.approaches, &names)?;
        scn.phase_times = intersection.phase_times(&scn.phases, raw.signal.min_green_s, &scn.crosswalks);
        scn.intersection = intersection;
        scn.approach_names = names;
        scn.actuated = check.actuated(&raw.controllers.actuated, &scn)?;
        scn.field = field.map(|f| check.field(f, &scn)).transpose()?;
        scn.check_delay_fits().map_err(|(field, msg)| check.bad(&field, msg))?;
        scn.check_cycle_slots().map_err(|(field, msg)| check.bad(field, msg))?;
        Ok(scn)
    }

    /// The scenario of the checked fields of `raw`, its phases, crosswalks, approaches and
    /// maximum greens yet to come.
    fn assemble(
        raw: &RawScenario,
        file: &str,
        start_min: u32,
        periods: usize,
        segment_of: Vec<usize>,
        faults: Faults,
    ) -> Scenario {
        let (s, p, c) = (&raw.signal, &raw.plant, &raw.controllers);
        Scenario {
            origin: file.to_string(),
            digest: 0,
            name: raw.name.clone(),
            start_min,
            period_s: raw.period_s,
            periods,
            cycle: s.cycle_s,
            phases: [PhaseTiming::default(); 2],
            crosswalks: Vec::new(),
            saturation_headway: p.saturation_headway_s.ticks(),
            left_gap: p.left_gap_s,
            lane_choice: p.lane_choice,
            critical_gap: p.critical_gap_s,
            follow_up: p.follow_up_s,
            sneakers: p.sneakers,
            lefts_in_junction: p.lefts_in_junction,
            vehicle_spacing_m: p.vehicle_spacing_m,
            detector_distance_m: p.detector_distance_m,
            approach_length_m: p.approach_length_m,
            detectors: None,
            headways: raw.arrivals.headways,
            cv: raw.arrivals.cv,
            bunching: Bunching { min_headway_s: 0.0, free_share: 1.0 },
            approaches: Vec::new(),
            approach_names: Vec::new(),
            segment_of,
            faults,
            actuated: Actuated {
                min_green: [c.actuated.min_green_s; PHASES],
                passage: c.actuated.passage_s,
                max_green: [0; PHASES],
                recall: 0,
            },
            max_pressure: MaxPressure { slot: c.max_pressure.slot_s, min_green: c.max_pressure.min_green_s },
            intersection: Intersection::paper(),
            phase_times: Default::default(),
            field: None,
        }
    }

    /// A job records the maximum queues of at most `CYCLE_SLOTS` cycles: no period may hold
    /// more of the shortest cycle any mode can run (two minimum greens and two change intervals).
    fn check_cycle_slots(&self) -> std::result::Result<(), (&'static str, String)> {
        let mp = &self.max_pressure;
        // Max-pressure greens last whole slots.
        let mp_green = mp.min_green.max(1).div_ceil(mp.slot) * mp.slot;
        let plan_green = self.phases[0].min_green.min(self.phases[1].min_green);
        let modes = [
            ("signal.min_green_s", "plan", plan_green),
            ("controllers.actuated.min_green_s", "actuated", self.shortest_actuated_green()),
            ("controllers.max_pressure.min_green_s", "max-pressure", mp_green),
        ];
        for (field, mode, green) in modes {
            let shortest = 2 * green as u64 + self.intergreens() as u64;
            if self.period_s as u64 / shortest + 1 > CYCLE_SLOTS as u64 {
                return Err((
                    field,
                    format!(
                        "a {} s period could hold more than {CYCLE_SLOTS} {mode} cycles of {shortest} s, more than \
                         the plant records; use longer minimum greens or shorter periods",
                        self.period_s
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The plant sums a lane's delay over a period in u32: even if every vehicle an approach
    /// expects in the day (twice over, for chance) waited the whole period, it must fit.
    pub(super) fn check_delay_fits(&self) -> std::result::Result<(), (String, String)> {
        for (i, a) in self.approaches.iter().enumerate() {
            let vehicles: f64 = a.arrivals.iter().sum();
            if (2.0 * vehicles + 1000.0) * self.period_s as f64 > u32::MAX as f64 {
                return Err((
                    format!("approach[{}].arrivals", i + 1),
                    format!(
                        "{vehicles:.0} vehicles a day with {} s periods: a period's delay could overflow the plant's \
                         32-bit sums; use shorter periods or fewer vehicles",
                        self.period_s
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// "HH:MM" (or "H:MM"), digits only, 00:00 to 23:59.
fn parse_clock(s: &str) -> Option<u32> {
    let (h, m) = s.split_once(':')?;
    let digits =
        |x: &str, max_len: usize| (1..=max_len).contains(&x.len()) && x.bytes().all(|b| b.is_ascii_digit());
    if !(digits(h, 2) && digits(m, 2) && m.len() == 2) {
        return None;
    }
    let (h, m): (u32, u32) = (h.parse().ok()?, m.parse().ok()?);
    (h < 24 && m < 60).then_some(h * 60 + m)
}
