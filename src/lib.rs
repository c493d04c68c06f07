//! rosa — Runway Operations Scheduling Advisor: the binary's library. The audit of
//! recordings, the benchmarks, the plots and the rendering of every command's output. The
//! layers below are crates of their own (`ARCHITECTURE.md` in the shared project documents
//! draws them): `rosa-core` (scheduling), `rosa-bus` (messages and recordings),
//! `rosa-stream` (horizon, decisions, adapters, configuration), `rosa-nodes` (zenoh nodes
//! and the runner).

pub mod audit;

pub mod plots;
pub mod report;
