//! `rosa bench adapter`: how many lines per second one core parses, and parses and tracks,
//! on a synthetic busy period around the airport — SBS-1 lines, or readsb / OpenSky
//! snapshots taken every second (then per aircraft-observation too).

use std::time::Instant;

use serde::Serialize;

use super::aircraft_db::AircraftDb;
use super::snapshot::RepeatFilter;
use super::tracker::Tracker;
use super::{FeedFormat, Observation, Parsed, synthetic};
use crate::adapters::{AdapterSettings, SetupError};
use rosa_core::airport::Airport;

#[derive(Debug, Clone, Serialize)]
pub struct AdapterBench {
    pub format: FeedFormat,
    pub lines: usize,
    /// Aircraft entries in the lines (one per SBS line; every aircraft of a snapshot).
    pub observations: usize,
    pub parse_observations_per_s: f64,
    pub track_observations_per_s: f64,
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
/// overflights), as lines of `format` (snapshots every second).
pub fn capture(
    format: FeedFormat,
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
    let lines = match format {
        FeedFormat::Sbs => synthetic::sbs_lines(&flights, 0),
        FeedFormat::Jsonl => synthetic::jsonl_lines(&flights),
        snapshot => {
            synthetic::snapshot_lines(&synthetic::jsonl_lines(&flights), snapshot, Some(1000))
        }
    };
    Ok((lines, flights.len()))
}

/// The observations a parsed line carries (a snapshot's reports, repeats dropped, when
/// `repeats` is given).
fn observations(parsed: Parsed, repeats: Option<&mut RepeatFilter>) -> Vec<Observation> {
    match (parsed, repeats) {
        (Parsed::Observation(o), _) => vec![o],
        (Parsed::Snapshot(s), Some(filter)) => filter.new_reports(s).0,
        (Parsed::Snapshot(s), None) => s.observations,
        (Parsed::Nothing, _) => Vec::new(),
    }
}

/// Times parsing alone, then parsing and tracking, over `lines` (best of `rounds`).
pub fn run(
    format: FeedFormat,
    config: AdapterSettings,
    airport: &Airport,
    lines: &[String],
    aircraft: usize,
    rounds: usize,
) -> Result<AdapterBench, SetupError> {
    let mut parse_s = f64::INFINITY;
    let mut track_s = f64::INFINITY;
    let mut stats = None;
    let mut observed = 0;
    for _ in 0..rounds.max(1) {
        let t0 = Instant::now();
        observed = 0;
        for line in lines {
            let parsed = format.parse(line, 0).expect("the synthetic capture parses");
            observed += observations(parsed, None).len();
        }
        parse_s = parse_s.min(t0.elapsed().as_secs_f64());

        let mut tracker = Tracker::new(config, airport, AircraftDb::default(), "bench")?;
        let mut repeats = RepeatFilter::default();
        let mut events = Vec::new();
        let t0 = Instant::now();
        for line in lines {
            let Ok(parsed) = format.parse(line, 0) else {
                continue;
            };
            for o in observations(parsed, Some(&mut repeats)) {
                tracker.observe(&o, &mut events);
                events.clear();
            }
        }
        track_s = track_s.min(t0.elapsed().as_secs_f64());
        stats = Some(tracker.stats().clone());
    }
    let stats = stats.expect("at least one round");
    Ok(AdapterBench {
        format,
        lines: lines.len(),
        observations: observed,
        parse_observations_per_s: observed as f64 / parse_s,
        track_observations_per_s: observed as f64 / track_s,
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
