//! Monte-Carlo sweeps: many days of every method, checkpointed and sharded.

pub mod sweep;
