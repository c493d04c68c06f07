//! Problems the search engine solves: noisy benchmark functions and runway schedules.

pub mod benchmarks;
pub mod runway;
