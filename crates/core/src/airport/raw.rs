//! The airport file exactly as written (TOML), before validation. Unknown keys are refused
//! so that a typo cannot silently fall back to a default.

use serde::Deserialize;
use std::collections::BTreeMap;

/// Per-class rows keyed by leader class name.
pub type ClassRows = BTreeMap<String, Vec<f64>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAirport {
    pub airport: RawIdentity,
    pub wake: RawWake,
    pub separation: RawSeparation,
    pub rot: BTreeMap<String, RawRot>,
    pub speeds: RawSpeeds,
    pub geometry: RawGeometry,
    pub uncertainty: RawUncertainty,
    pub holding: RawHolding,
    #[serde(default)]
    pub runway: Vec<RawRunway>,
    #[serde(default)]
    pub runway_pair: Vec<RawRunwayPair>,
    #[serde(default)]
    pub scenario: Vec<RawScenario>,
    /// Runway configurations (flows) the airport operates.
    #[serde(default)]
    pub configuration: Vec<RawConfiguration>,
    /// Geography for the surveillance adapters (optional: only they need it).
    pub surveillance: Option<RawSurveillance>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIdentity {
    pub icao: String,
    pub name: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWake {
    pub classes: Vec<String>,
    #[serde(default)]
    pub descriptions: Vec<String>,
    pub default_class: String,
    /// ICAO type designators per class, for feeds that tell the type.
    #[serde(default)]
    pub types: BTreeMap<String, Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSeparation {
    pub same_runway: RawSameRunway,
    #[serde(default)]
    pub parallel: Vec<RawParallelBand>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSameRunway {
    /// Arrival after arrival in seconds, or (`arrival_arrival_nm`) as distances on final,
    /// converted at the follower's final-approach speed: exactly one of the two.
    #[serde(default)]
    pub arrival_arrival: Option<ClassRows>,
    #[serde(default)]
    pub arrival_arrival_nm: Option<ClassRows>,
    pub arrival_departure: ClassRows,
    pub departure_arrival: ClassRows,
    pub departure_departure: ClassRows,
}

/// A parallel-runway rule: a keyword or a number of seconds.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
pub enum RawRule {
    Seconds(f64),
    Keyword(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParallelBand {
    pub below_spacing_ft: Option<f64>,
    pub arrival_arrival: RawRule,
    pub arrival_departure: RawRule,
    pub departure_arrival: RawRule,
    pub departure_departure: RawRule,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRot {
    pub arrival_mean_s: f64,
    pub departure_mean_s: f64,
    pub beta_alpha: f64,
    pub beta_beta: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpeeds {
    pub final_approach_kts: RawFinalApproach,
    pub transit_kts: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFinalApproach {
    pub arrival: Vec<f64>,
    pub departure: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawGeometry {
    pub segment_nm: BTreeMap<String, f64>,
    pub departure: RawDepartureGeometry,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDepartureGeometry {
    pub holding_to_roll_nm: f64,
    pub taxi_speed_kts: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRunway {
    pub id: String,
    pub ends: Vec<String>,
    pub operations: Vec<Vec<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRunwayPair {
    pub runways: Vec<String>,
    pub relation: String,
    pub spacing_ft: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfiguration {
    pub id: String,
    pub name: String,
    /// When the airport uses it (documentation, shown to people).
    #[serde(default)]
    pub used: String,
    pub arrival_runways: Vec<String>,
    pub departure_runways: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub id: u32,
    pub name: String,
    pub arrival_runways: Vec<String>,
    pub departure_runways: Vec<String>,
    pub arrivals_per_hour: f64,
    pub departures_per_hour: f64,
    pub fleet_mix_percent: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPerturbation {
    pub mean_s: f64,
    pub sd_s: f64,
    pub truncate_sd: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTransit {
    pub sd_s: f64,
    pub truncate_sd: f64,
    pub applies_to: String,
    pub operations: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawUncertainty {
    pub arrival_release: RawPerturbation,
    pub departure_release: RawPerturbation,
    pub transit: RawTransit,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHolding {
    pub max_simultaneous: u32,
    pub max_hold_s: f64,
    pub due_is_hard: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSurveillance {
    /// Aerodrome reference point, `[latitude, longitude]` in degrees.
    pub reference: [f64; 2],
    pub elevation_ft: f64,
    pub terminal_ring_nm: f64,
    pub airport_radius_nm: f64,
    pub max_arrival_altitude_ft: f64,
    pub inbound_tolerance_deg: f64,
    pub final_gate_nm: f64,
    /// The downwind leg of an arrival from the far side: this far beside the centre line,
    /// turning base this far out (0: straight to the final gate).
    #[serde(default)]
    pub downwind_offset_nm: f64,
    #[serde(default)]
    pub base_turn_nm: f64,
    pub holding_radius_nm: f64,
    pub taxi_route_factor: f64,
    /// Surveyed threshold per runway end.
    pub thresholds: BTreeMap<String, RawThreshold>,
    /// Published length per physical runway (checked against the thresholds).
    #[serde(default)]
    pub runway_length_ft: BTreeMap<String, f64>,
    pub max_descent_ft_per_nm: f64,
    /// Below this many feet per NM of the way in beyond the final gate a track is too low for
    /// any approach here (0: no floor).
    #[serde(default)]
    pub min_approach_ft_per_nm: f64,
    pub min_descent_share: f64,
    pub runway_match_nm: f64,
    /// Airports nearby whose arrivals pass through the terminal area.
    #[serde(default)]
    pub neighbour: Vec<RawNeighbour>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNeighbour {
    pub icao: String,
    /// `[latitude, longitude]` of its reference point, degrees.
    pub reference: [f64; 2],
    pub elevation_ft: f64,
    /// Its arrivals descend inside this circle.
    pub ring_nm: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawThreshold {
    /// `[latitude, longitude]` in degrees.
    pub position: [f64; 2],
    pub elevation_ft: f64,
    /// The published true course of the end (checked against the thresholds).
    pub true_course_deg: Option<f64>,
    /// How far the landing threshold lies inside the runway end `position` marks (the
    /// runway's length is measured between the ends; take-offs start at the end).
    #[serde(default)]
    pub displaced_threshold_ft: f64,
}
