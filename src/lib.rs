//! sifrc: optimal control of a signalized intersection (Shahgholian & Gharavian's SIFRC),
//! with a batch plant engine that runs on the CPU (rayon) and, bit for bit alike, on a GPU.

// Index loops over lanes and approaches are kept on purpose: they read like the WGSL twin.
#![allow(clippy::needless_range_loop)]

pub mod arrivals;
pub mod bench;
pub mod cli;
pub mod compare;
pub mod controllers;
pub mod day;
pub mod engine;
pub mod error;
pub mod fuzzy;
pub mod gpu;
pub mod layout;
pub mod plant;
pub mod plots;
pub mod report;
pub mod rulebase;
pub mod scenario;
pub mod signal;
pub mod stats;
pub mod sweep;
