//! What `sifrc bench` measures: the plant's throughput on decision-shaped batches, and the
//! event-log importer's speed and memory.

pub mod import;
pub mod plant;
