//! Signal plans: a cycle and the green of phase A; phase B gets the rest after two yellows.

use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct SignalPlan {
    pub cycle: u32,
    pub green_a: u32,
}

impl SignalPlan {
    pub fn green_b(&self, yellow: u32) -> u32 {
        self.cycle - 2 * yellow - self.green_a
    }
}
