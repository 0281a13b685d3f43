//! sifrc: optimal control of a signalized intersection (Shahgholian & Gharavian's SIFRC),
//! with a batch plant engine that runs on the CPU (rayon) and, bit for bit alike, on a GPU.
//!
//! The modules form layers, from `error` and `layout` at the bottom to `cli` at the top;
//! `tests/architecture.rs` declares the order and fails on any import against it.

// Index loops over lanes and approaches are kept on purpose: they read like the WGSL twin.
#![allow(clippy::needless_range_loop)]

pub mod arrivals;
pub mod backend;
pub mod bench;
pub mod budget;
pub mod checkpoint;
pub mod cli;
pub mod common;
pub mod compare;
pub mod controllers;
pub mod cpu;
pub mod day;
pub mod detectors;
pub mod engine;
pub mod error;
pub mod eventlog;
pub mod faults;
pub mod fuzzy;
pub mod gpu;
pub mod html;
pub mod import;
pub mod layout;
pub mod lockstep;
pub mod merge;
pub mod output;
pub mod plant;
pub mod plots;
pub mod report;
pub mod rulebase;
pub mod scenario;
pub mod schedule;
pub mod shard;
pub mod signal;
pub mod simd;
pub mod simulate;
pub mod stats;
pub mod streams;
pub mod sumo;
pub mod sweep;
pub mod sweep_stats;
pub mod tmc;
