//! The timing methods: which methods run and how they are set, what a controller knows
//! (Eq. 1), how each method decides, the searches on its internal model, the fuzzy rule base
//! and how it is built, and the days the controllers run.

pub mod day;
pub mod estimate;
pub mod fuzzy;
pub mod lineup;
pub mod method;
pub mod policy;
pub mod rulebase;
pub mod search;
pub mod settings;
pub mod timeline;
