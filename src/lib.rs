//! sifrc: optimal control of a signalized intersection (Shahgholian & Gharavian's SIFRC),
//! with a batch plant engine that runs on the CPU (rayon) and, bit for bit alike, on a GPU.
//!
//! A folder per concern, in layers from the bottom up: `output` (files and formats),
//! `engine` (the plant and the CPU backend), `gpu`, `model` (the intersection and its
//! demand), `ingest` (real data in), `shard`, `control` (the timing methods and the days they
//! run), `report` (the engineers' measures), `study` (sweeps), `export`, `bench`, and
//! `commands` at the top. `tests/architecture.rs` declares the order and fails on any import
//! against it.

pub mod bench;
pub mod commands;
pub mod control;
pub mod engine;
pub mod error;
pub mod export;
pub mod gpu;
pub mod ingest;
pub mod model;
pub mod output;
pub mod report;
pub mod shard;
pub mod study;
