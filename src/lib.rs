//! rosa — Runway Operations Scheduling Advisor.
//!
//! The library behind the `rosa` binary: the domain model, airport configuration,
//! timetabling with its independent safety checker, the constructive schedulers, the
//! objectives, instance formats and the traffic generator. `ARCHITECTURE.md` (in the shared
//! project documents) draws the whole system; the modules below are its foundation.

pub mod adapters;
pub mod advice;
pub mod airport;
pub mod audit;
pub mod bench;
pub mod bus;
pub mod checker;
pub mod config;
pub mod day;
pub mod decide;
pub mod heuristics;
pub mod horizon;
pub mod io;
pub mod model;
pub mod nodes;
pub mod objectives;
pub mod optimizer;
pub mod plots;
pub mod problems;
pub mod recorded_config;
pub mod recording;
pub mod report;
pub mod retime;
pub mod search;
pub mod settings;
pub mod sim;
pub mod solve;
pub mod study;
pub mod timetable;
pub mod traffic;
pub mod utc;
