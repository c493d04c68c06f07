//! The domain model: operations, wake classes, flights, runways, schedules and windows.
//!
//! Everything here is plain data. Times inside the library are `f64` seconds from an
//! instance's origin (for a generated IAD hour, the start of that hour; for an OR-Library
//! instance, its time zero). Wake classes are indices into a [`ClassSet`] that comes from
//! configuration, so adding Super or a RECAT scheme is a config change.

mod anchors;
mod flight;
mod instance;
mod schedule;
mod separation;

pub use anchors::{AdviceState, Anchor, Anchors, ChangeCosts};
pub use flight::{
    ClassSet, CostWeights, Flight, ModelError, Operation, WakeClass, parse_operations,
};
pub use instance::{
    Closure, FrozenOp, Instance, InstanceError, MAX_FLIGHTS, MAX_RUNWAYS, Runway, frozen_tail,
};
pub use schedule::{Schedule, Slot, Window};
pub use separation::{CrossRule, OpRef, PairRule, SeparationModel, WakeTables};

/// Seconds from an instance's origin.
pub type Seconds = f64;

/// Slack for floating-point comparisons of times (seconds).
pub const TIME_EPS: Seconds = 1e-6;
