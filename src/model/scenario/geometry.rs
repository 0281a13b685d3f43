//! A scenario's intersection checked: `[phasing]` and each approach's lanes, bays, phases
//! and left treatment, then the demand against them (no traffic without a lane, or into a
//! missing leg).

use crate::engine::layout::{movement_bit, LANE_M, LANE_R, THROUGH};
use crate::error::Result;
use crate::model::intersection::lanes::{check_bay, LaneGroups};
use crate::model::intersection::movement::{Movement, Turn};
use crate::model::intersection::phasing::{nema_phase, Phase, Phasing};
use crate::model::intersection::{Intersection, LeftTurn, Leg, PAPER_THROUGH_PHASES};
use crate::model::scenario::schema::{RawApproach, RawLeftTurn, RawScenario};
use crate::model::scenario::validate::Check;
use crate::model::scenario::{Approach, LaneChoice};

impl Check<'_> {
    /// The intersection of `raw`, its phasing and legs checked (the demand comes later,
    /// `movements`).
    pub(super) fn intersection(&self, raw: &RawScenario, names: &[String]) -> Result<Intersection> {
        let phasing = match &raw.phasing {
            None => Phasing::paper(),
            Some(p) => Phasing::new([p.ring_1.clone(), p.ring_2.clone()], p.gap_out)
                .map_err(|(field, msg)| self.bad(&field, msg))?,
        };
        let mut legs = [Leg::paper(0); 4];
        for (i, a) in raw.approach.iter().enumerate() {
            legs[i] = self.leg(a, i, raw)?;
        }
        let x = Intersection { phasing, legs };
        let crossed: Vec<usize> = raw.crosswalk.iter().map(|c| c.approach as usize - 1).collect();
        x.check(names, &crossed).map_err(|(field, msg)| self.bad(&field, msg))?;
        Ok(x)
    }

    fn leg(&self, a: &RawApproach, i: usize, raw: &RawScenario) -> Result<Leg> {
        let field = |f: &str| format!("approach[{}].{f}", i + 1);
        let bad = |f: &str, msg: String| self.bad(&field(f), format!("({}) {msg}", a.name));
        let phase = |f: &str, p: u32| -> Result<Phase> {
            nema_phase(p).ok_or_else(|| bad(f, format!("{p} is not a NEMA phase 1..8")))
        };
        let lanes = a.lanes.unwrap_or(LaneGroups::PAPER);
        self.plant_lanes(&lanes, raw).map_err(|msg| bad("lanes", msg))?;
        let through_phase = match a.through_phase {
            Some(_) if lanes.is_absent() => {
                return Err(bad("through_phase", "a leg with no lanes has no phase".into()))
            }
            Some(p) => Some(phase("through_phase", p)?),
            None if lanes.is_absent() => None,
            None => Some(PAPER_THROUGH_PHASES[i]),
        };
        let left = match (a.left_turn, a.left_phase) {
            (RawLeftTurn::Permitted, None) => LeftTurn::Permitted,
            (RawLeftTurn::Permitted, Some(_)) => {
                let msg = "a permitted left has no phase of its own (left_turn = \"protected\" or \"protected-permitted\")";
                return Err(bad("left_phase", msg.into()));
            }
            (_, None) => return Err(bad("left_phase", "a protected left needs its phase".into())),
            (RawLeftTurn::Protected, Some(p)) => LeftTurn::Protected(phase("left_phase", p)?),
            (RawLeftTurn::ProtectedPermitted, Some(p)) => {
                LeftTurn::ProtectedPermitted(phase("left_phase", p)?)
            }
        };
        let spacing = raw.plant.vehicle_spacing_m;
        for (f, bay, lanes_of_kind, kind) in [
            ("left_bay_m", a.left_bay_m, lanes.left, "left"),
            ("right_bay_m", a.right_bay_m, lanes.right, "right"),
        ] {
            let Some(bay) = bay else { continue };
            if lanes_of_kind == 0 {
                return Err(bad(
                    f,
                    format!("a bay needs an exclusive {kind} lane (lanes.{kind} of at least 1)"),
                ));
            }
            check_bay(bay, raw.plant.approach_length_m, spacing).map_err(|msg| bad(f, msg))?;
        }
        Ok(Leg { lanes, through_phase, left, left_bay_m: a.left_bay_m, right_bay_m: a.right_bay_m })
    }

    /// The plant runs the lanes as its lane groups (`plant_groups`), and under the
    /// shortest-queue choice a through never joins the shared left-through lane behind a
    /// left-turner, so it needs another lane.
    fn plant_lanes(&self, lanes: &LaneGroups, raw: &RawScenario) -> std::result::Result<(), String> {
        let groups = lanes.plant_groups()?;
        let elsewhere = groups[LANE_M].0 > 0 || groups[LANE_R].1 & movement_bit(THROUGH) != 0;
        if raw.plant.lane_choice == LaneChoice::Shortest && lanes.serving(Turn::Through) > 0 && !elsewhere {
            return Err("under plant.lane_choice = \"shortest\" throughs never queue behind a left-turner, \
                        so they need a lane besides the left-through one (or lane_choice = \"shared\")"
                .into());
        }
        Ok(())
    }

    /// Every movement that carries traffic in some period has a lane, and a leg to go to.
    pub(super) fn movements(
        &self,
        x: &Intersection,
        approaches: &[Approach],
        names: &[String],
    ) -> Result<()> {
        for (i, a) in approaches.iter().enumerate() {
            for (turn, shares) in
                [(Turn::Left, &a.left), (Turn::Through, &a.through), (Turn::Right, &a.right)]
            {
                let Some(k) = (0..a.arrivals.len()).find(|&k| a.arrivals[k] > 0.0 && shares[k] > 0.0) else {
                    continue;
                };
                x.check_movement(Movement::new(i, turn), names).map_err(|msg| {
                    self.bad(
                        &format!("approach[{}].{}", i + 1, turn.name()),
                        format!("({}) {msg} in period {k}", names[i]),
                    )
                })?;
            }
        }
        Ok(())
    }
}
