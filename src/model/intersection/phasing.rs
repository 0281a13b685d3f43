//! NEMA dual-ring phasing: phases 1-8 in two rings, each ring's phases on either side of the
//! barrier, in the order they run (docs/model.md, "Phasing").

/// A NEMA phase number, 1..=8.
pub type Phase = u8;
pub const NEMA_PHASES: std::ops::RangeInclusive<Phase> = 1..=8;

/// `p` as a NEMA phase, if it is one.
pub fn nema_phase(p: u32) -> Option<Phase> {
    Phase::try_from(p).ok().filter(|p| NEMA_PHASES.contains(p))
}
/// The barrier splits a cycle in two sides; both rings cross it together.
pub use crate::engine::layout::{PHASES_PER_SIDE, RINGS, SIDES};

/// How the actuated controller ends the greens of a barrier side (`[phasing] gap_out`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GapOut {
    /// The side ends when every ring's phase has gapped or maxed out (the paper scenario's).
    Simultaneous,
    /// Each ring moves to its next phase on its own gap-out; the rings meet at the barrier.
    PerRing,
}

/// Where a phase sits: its ring, its barrier side, and its place in that side's sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Place {
    pub ring: usize,
    pub side: usize,
    pub order: usize,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Phasing {
    /// `rings[r][s]`: ring r's phases on barrier side s, in the order they run (a leading
    /// phase before a lagging one); a side may hold none in one ring.
    pub rings: [[Vec<Phase>; SIDES]; RINGS],
    pub gap_out: GapOut,
}

impl Phasing {
    /// The paper's two phases: A = NEMA 2 + 6, B = 4 + 8.
    pub fn paper() -> Phasing {
        Phasing { rings: [[vec![2], vec![4]], [vec![6], vec![8]]], gap_out: GapOut::Simultaneous }
    }

    /// The rings as written (`ring_1`, `ring_2`: each a list of barrier sides), checked: two
    /// sides per ring, NEMA numbers, each phase in one place, and traffic on both sides.
    pub fn new(written: [Vec<Vec<u32>>; RINGS], gap_out: GapOut) -> Result<Phasing, (String, String)> {
        let mut rings: [[Vec<Phase>; SIDES]; RINGS] = Default::default();
        let mut seen = [None; 9];
        for (r, sides) in written.iter().enumerate() {
            let field = format!("phasing.ring_{}", r + 1);
            if sides.len() != SIDES {
                let plural = if sides.len() == 1 { "" } else { "s" };
                let msg = format!(
                    "{} barrier side{plural}, expected 2: the phases before the barrier and the phases after \
                     it, e.g. [[1, 2], [3, 4]]",
                    sides.len()
                );
                return Err((field, msg));
            }
            for (s, phases) in sides.iter().enumerate() {
                if phases.len() > PHASES_PER_SIDE {
                    let msg = format!(
                        "barrier side {} holds {} phases, at most {PHASES_PER_SIDE}: a ring runs a leading and a \
                         lagging phase on each side",
                        s + 1,
                        phases.len()
                    );
                    return Err((field, msg));
                }
                for &p in phases {
                    let Some(phase) = nema_phase(p) else {
                        return Err((field, format!("{p} is not a NEMA phase 1..8")));
                    };
                    if let Some(other) = seen[phase as usize] {
                        let msg = if other == r {
                            format!("phase {phase} is listed twice")
                        } else {
                            format!("phase {phase} is in ring {} too: a phase belongs to one ring", other + 1)
                        };
                        return Err((field, msg));
                    }
                    seen[phase as usize] = Some(r);
                    rings[r][s].push(phase);
                }
            }
        }
        if let Some(s) = (0..SIDES).find(|&s| rings.iter().all(|ring| ring[s].is_empty())) {
            let msg =
                format!("no phase on barrier side {} in either ring: each side must serve traffic", s + 1);
            return Err(("phasing".into(), msg));
        }
        Ok(Phasing { rings, gap_out })
    }

    /// Every phase with its place, ring by ring, side by side, in order.
    pub fn places(&self) -> impl Iterator<Item = (Phase, Place)> + '_ {
        self.rings.iter().enumerate().flat_map(|(ring, sides)| {
            sides.iter().enumerate().flat_map(move |(side, phases)| {
                phases.iter().enumerate().map(move |(order, &p)| (p, Place { ring, side, order }))
            })
        })
    }

    pub fn place(&self, phase: Phase) -> Option<Place> {
        self.places().find(|&(p, _)| p == phase).map(|(_, place)| place)
    }

    /// Whether two phases may show green together: other rings, one barrier side.
    pub fn concurrent(&self, a: Phase, b: Phase) -> bool {
        match (self.place(a), self.place(b)) {
            (Some(x), Some(y)) => x.ring != y.ring && x.side == y.side,
            _ => false,
        }
    }

    /// Whether `phase` runs before the other phase of its ring's side (a leading left).
    pub fn leads(&self, phase: Phase) -> bool {
        self.place(phase).is_some_and(|p| p.order == 0 && self.rings[p.ring][p.side].len() > 1)
    }

    /// Whether this is the paper's phasing, gap-out rule included.
    pub fn is_paper(&self) -> bool {
        *self == Phasing::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rings(a: &[&[u32]], b: &[&[u32]]) -> [Vec<Vec<u32>>; 2] {
        [a.iter().map(|s| s.to_vec()).collect(), b.iter().map(|s| s.to_vec()).collect()]
    }

    #[test]
    fn the_standard_eight_phases() {
        let p = Phasing::new(rings(&[&[1, 2], &[3, 4]], &[&[5, 6], &[7, 8]]), GapOut::PerRing).unwrap();
        assert!(p.concurrent(1, 5) && p.concurrent(2, 5) && p.concurrent(4, 8));
        assert!(!p.concurrent(1, 2) && !p.concurrent(2, 8) && !p.concurrent(2, 2));
        assert!(p.leads(1) && !p.leads(2));
        assert_eq!(p.place(7), Some(Place { ring: 1, side: 1, order: 0 }));
        assert!(!p.is_paper());
    }

    #[test]
    fn rings_that_do_not_make_a_dual_ring_are_refused() {
        let err = |a: &[&[u32]], b: &[&[u32]]| Phasing::new(rings(a, b), GapOut::Simultaneous).unwrap_err().1;
        assert!(err(&[&[2, 4]], &[&[6], &[8]]).contains("1 barrier side, expected 2"));
        assert!(err(&[&[2], &[4]], &[&[6], &[4]]).contains("phase 4 is in ring 1 too"));
        assert!(err(&[&[2], &[9]], &[&[6], &[8]]).contains("9 is not a NEMA phase"));
        assert!(err(&[&[2, 6], &[]], &[&[5], &[]]).contains("no phase on barrier side 2"));
        // The real sample's phase 8 has no partner in ring 1.
        assert!(Phasing::new(rings(&[&[2], &[]], &[&[5, 6], &[8]]), GapOut::Simultaneous).is_ok());
    }
}
