//! Movements and which of them may share a second of green (docs/model.md, "Phasing").
//!
//! Approaches 0..4 are N, E, S, W, named for the side a vehicle comes from; traffic keeps
//! right. From approach `i` a left turn leaves by leg `i + 1`, a through by `i + 2` and a
//! right turn by `i + 3` (mod 4): north's left-turners head east.

use crate::engine::layout::{APPROACHES, LEFT, RIGHT};

/// Short names of approaches 0..4, for where their vehicles come from.
pub const APPROACH_CODES: [&str; APPROACHES] = ["N", "E", "S", "W"];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Turn {
    Left,
    Through,
    Right,
}

impl Turn {
    pub const ALL: [Turn; 3] = [Turn::Left, Turn::Through, Turn::Right];

    /// Its place in `ALL`.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The turn of a vehicle's movement code (`layout::vehicle_movement`).
    pub const fn of_code(code: u32) -> Turn {
        match code {
            LEFT => Turn::Left,
            RIGHT => Turn::Right,
            _ => Turn::Through,
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            Turn::Left => "left",
            Turn::Through => "through",
            Turn::Right => "right",
        }
    }

    /// Legs clockwise from the approach to the one the movement leaves by.
    const fn exit_offset(self) -> usize {
        match self {
            Turn::Left => 1,
            Turn::Through => 2,
            Turn::Right => 3,
        }
    }
}

/// One approach's left, through or right movement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Movement {
    pub approach: usize,
    pub turn: Turn,
}

/// How two movements that move in the same second meet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Meeting {
    /// Their paths neither cross nor merge.
    Apart,
    /// A left turn and the opposing through or right turn: the left-turner may go on a
    /// permitted green, yielding to the other (a gap acceptance the plant models).
    Yield,
    /// Crossing or merging paths no signal may show green together.
    Conflict,
}

impl Movement {
    pub const fn new(approach: usize, turn: Turn) -> Movement {
        Movement { approach, turn }
    }

    /// The leg the movement leaves by.
    pub const fn exit(self) -> usize {
        (self.approach + self.turn.exit_offset()) % APPROACHES
    }

    /// How this movement meets `other` when both move in the same second.
    pub fn meets(self, other: Movement) -> Meeting {
        if self.approach == other.approach {
            return Meeting::Apart;
        }
        let opposing = self.approach ^ 2 == other.approach;
        match (self.turn, other.turn) {
            (Turn::Left, Turn::Left) | (Turn::Through, Turn::Through) if opposing => Meeting::Apart,
            (Turn::Left, _) | (_, Turn::Left) if opposing => Meeting::Yield,
            // Crossing streets' throughs cross, and so do a left and a crossing through or left.
            (Turn::Left | Turn::Through, Turn::Left | Turn::Through) => Meeting::Conflict,
            // A right turn meets another movement only where both leave by one leg.
            _ if self.exit() == other.exit() => Meeting::Conflict,
            _ => Meeting::Apart,
        }
    }

    /// "North left" and the like, with the scenario's approach names.
    pub fn label(self, names: &[String]) -> String {
        format!("{} {}", names[self.approach], self.turn.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> impl Iterator<Item = Movement> {
        (0..APPROACHES).flat_map(|i| Turn::ALL.map(|t| Movement::new(i, t)))
    }

    #[test]
    fn meetings_are_symmetric() {
        for a in all() {
            for b in all() {
                assert_eq!(a.meets(b), b.meets(a), "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn the_standard_concurrencies() {
        let (n, e, s, w) = (0, 1, 2, 3);
        let m = Movement::new;
        // NEMA 1 + 5: opposing lefts; 2 + 6: opposing throughs with their rights.
        assert_eq!(m(n, Turn::Left).meets(m(s, Turn::Left)), Meeting::Apart);
        assert_eq!(m(n, Turn::Through).meets(m(s, Turn::Right)), Meeting::Apart);
        // A leading left runs with its own through, which its opposing left crosses.
        assert_eq!(m(n, Turn::Left).meets(m(s, Turn::Through)), Meeting::Yield);
        assert_eq!(m(n, Turn::Left).meets(m(s, Turn::Right)), Meeting::Yield);
        // Crossing streets.
        assert_eq!(m(n, Turn::Through).meets(m(e, Turn::Through)), Meeting::Conflict);
        assert_eq!(m(n, Turn::Left).meets(m(w, Turn::Through)), Meeting::Conflict);
        assert_eq!(m(n, Turn::Left).meets(m(e, Turn::Right)), Meeting::Apart);
        // West's right turn heads south, as north's through does: they merge.
        assert_eq!(m(w, Turn::Right).meets(m(n, Turn::Through)), Meeting::Conflict);
        assert_eq!(m(e, Turn::Right).meets(m(n, Turn::Through)), Meeting::Apart);
        assert_eq!(m(e, Turn::Right).meets(m(w, Turn::Right)), Meeting::Apart);
    }
}
