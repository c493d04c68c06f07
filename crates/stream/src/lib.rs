//! rosa-stream: the streaming advisor's logic, free of any transport. The rolling horizon
//! and its freeze rules, a window's decision (solve, check, publish-or-not), the advice's
//! lead times, the surveillance adapters' parsers and tracker, the day generator, and the
//! whole configuration of a run (`RosaConfig` = the core's sections + horizon, bus, day,
//! run, adapter). Messages in, messages out: the nodes in `rosa-nodes` move them on zenoh.

pub mod adapters;
pub mod advice;
pub mod config;
pub mod day;
pub mod decide;
pub mod disruptions;
pub mod horizon;
pub mod recorded_config;
pub mod template;
