//! The intersection and its demand: scenarios, their phases and crosswalks, signal plans,
//! seeded arrivals and their random streams, and what faulty detectors tell the controllers.

pub mod arrivals;
pub mod faults;
pub mod field;
pub mod intersection;
pub mod phases;
pub mod scenario;
pub mod signal;
pub mod streams;
