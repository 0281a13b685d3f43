//! One state of the rule base explained: each split's mean delay over the replications, with
//! its 95 % confidence interval.

use serde::Serialize;

use crate::control::rulebase::StateEval;
use crate::report::stats::mean_ci95;

#[derive(Clone, Debug, Serialize)]
pub struct DelayPoint {
    pub green_a: u32,
    pub mean_delay_veh_h: f64,
    pub ci95_veh_h: f64,
    pub reps: usize,
}

/// Per green: mean delay over the replications (veh·h) and the half-width of its 95%
/// confidence interval (Student t).
pub fn delay_curve(eval: &StateEval) -> Vec<DelayPoint> {
    let reps = eval.delays.len();
    (0..eval.greens.len())
        .map(|k| {
            let xs: Vec<f64> = eval.delays.iter().map(|d| d[k] as f64 / 3600.0).collect();
            let (mean, half) = mean_ci95(&xs);
            DelayPoint { green_a: eval.greens[k], mean_delay_veh_h: mean, ci95_veh_h: half, reps }
        })
        .collect()
}
