//! Problems the search engine solves: noisy benchmark functions (and, later, runway schedules).

pub mod benchmarks;
