//! The timing methods: what a controller knows (Eq. 1), how each method decides, the fuzzy
//! rule base and how it is built, and the days the controllers run.

pub mod controllers;
pub mod day;
pub mod fuzzy;
pub mod rulebase;
