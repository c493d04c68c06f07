//! `rosa bench adapter`: how many SBS lines per second one core parses, and parses and
//! tracks, on a synthetic busy period around the airport.

use std::time::Instant;

use serde::Serialize;

use super::aircraft_db::AircraftDb;
use super::tracker::Tracker;
use super::{FeedFormat, Parsed, synthetic};
use crate::adapters::{AdapterSettings, SetupError};
use rosa_core::airport::Airport;

#[derive(Debug, Clone, Serialize)]
pub struct AdapterBench {
    pub lines: usize,
    pub aircraft: usize,
    pub bytes: usize,
    pub parse_lines_per_s: f64,
    pub track_lines_per_s: f64,
    pub parse_s: f64,
    pub track_s: f64,
    pub arrivals_announced: u64,
    pub departures_announced: u64,
    pub updates: u64,
    pub cancellations: u64,
    pub tracks_peak: usize,
}

/// The synthetic capture: `hours` of traffic at `per_hour` (arrivals, departures,
/// overflights), as SBS lines.
pub fn capture(
    scenario: u32,
    airport: &Airport,
    hours: f64,
    per_hour: [f64; 3],
    seed: u64,
) -> Result<(Vec<String>, usize), SetupError> {
    let geo = airport
        .surveillance()
        .ok_or_else(|| SetupError::NoSurveillance(airport.source().display().to_string()))?;
    let scenario = airport
        .scenario(scenario)
        .ok_or(SetupError::UnknownScenario(scenario))?;
    let start_ms = 1_797_267_000_000; // 2026-12-14T16:50:00Z
    let flights = synthetic::busy_traffic(
        geo,
        &scenario.arrival_runways,
        &scenario.departure_runways,
        start_ms,
        hours,
        per_hour,
        seed,
    );
    Ok((synthetic::sbs_lines(&flights, 0), flights.len()))
}

/// Times parsing alone, then parsing and tracking, over `lines` (best of `rounds`).
pub fn run(
    config: AdapterSettings,
    airport: &Airport,
    lines: &[String],
    aircraft: usize,
    rounds: usize,
) -> Result<AdapterBench, SetupError> {
    let mut parse_s = f64::INFINITY;
    let mut track_s = f64::INFINITY;
    let mut stats = None;
    for _ in 0..rounds.max(1) {
        let t0 = Instant::now();
        let mut parsed = 0usize;
        for line in lines {
            parsed += matches!(FeedFormat::Sbs.parse(line, 0), Ok(Parsed::Observation(_))) as usize;
        }
        parse_s = parse_s.min(t0.elapsed().as_secs_f64());
        assert_eq!(parsed, lines.len(), "the synthetic capture parses");

        let mut tracker = Tracker::new(config, airport, AircraftDb::default(), "bench")?;
        let mut events = Vec::new();
        let t0 = Instant::now();
        for line in lines {
            if let Ok(Parsed::Observation(o)) = FeedFormat::Sbs.parse(line, 0) {
                tracker.observe(&o, &mut events);
                events.clear();
            }
        }
        track_s = track_s.min(t0.elapsed().as_secs_f64());
        stats = Some(tracker.stats().clone());
    }
    let stats = stats.expect("at least one round");
    Ok(AdapterBench {
        lines: lines.len(),
        aircraft,
        bytes: lines.iter().map(|l| l.len() + 2).sum(),
        parse_lines_per_s: lines.len() as f64 / parse_s,
        track_lines_per_s: lines.len() as f64 / track_s,
        parse_s,
        track_s,
        arrivals_announced: stats.arrivals_announced,
        departures_announced: stats.departures_announced,
        updates: stats.updates,
        cancellations: stats.cancellations,
        tracks_peak: stats.tracks_peak,
    })
}
