//! The intersection plant and the CPU backend: the buffer layouts shared with the shader,
//! the scalar plant, the lockstep kernel and its SIMD vectors, batches and what they cost.

pub mod batch;
pub mod budget;
pub mod cpu;
pub mod layout;
pub mod lockstep;
mod mirrored;
pub mod plant;
pub mod simd;
