//! Surveillance adapters: turn a feed of aircraft positions (SBS-1 from an ADS-B receiver,
//! JSON lines from another surveillance system) into the same flight announcements,
//! updates and cancellations the replay publishes.
//!
//! - [`sbs`] and [`jsonl`] parse one line into an [`Observation`] (or say which field is
//!   wrong); [`aircraft_db`] maps ICAO 24-bit addresses to aircraft types, and
//!   [`flight_plans`] callsigns to where they fly (both [`csv_table`]s);
//! - [`tracker`] merges observations per aircraft and decides when a flight is announced,
//!   updated or cancelled (pure: no bus, no clock but the feed's);
//! - `rosa_nodes::source` reads lines from a file or a TCP server (reconnecting);
//! - [`synthetic`] writes SBS captures of flights flown through the airport's geography.
//!
//! The bus side is `rosa_nodes::adapter`.

pub mod aircraft_db;
pub mod bench;
pub mod calibrate;
pub mod csv_table;
pub mod flight_plans;
pub mod hygiene;
pub mod jsonl;
pub mod movement;
pub mod predict;
pub mod sbs;
pub mod snapshot;
pub mod synthetic;
pub mod time_gate;
pub mod tracker;
pub mod traffic;

use serde::{Deserialize, Serialize};

/// What one feed line says about one aircraft; `None` = not in this line.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Observation {
    /// UTC epoch milliseconds.
    pub time_ms: i64,
    /// ICAO 24-bit address.
    pub icao24: u32,
    pub callsign: Option<String>,
    pub icao_type: Option<String>,
    pub altitude_ft: Option<f64>,
    pub ground_speed_kt: Option<f64>,
    /// Course over ground, degrees true.
    pub track_deg: Option<f64>,
    pub lat: Option<f64>,
    pub lon: Option<f64>,
    pub vertical_rate_fpm: Option<f64>,
    pub on_ground: Option<bool>,
}

/// An address as feeds write it: six hex digits, a leading `~` for one that is not an ICAO
/// address (readsb's notation, [`snapshot::NON_ICAO`]).
pub fn icao_hex(icao24: u32) -> String {
    if icao24 & snapshot::NON_ICAO != 0 {
        format!("~{:06x}", icao24 & !snapshot::NON_ICAO)
    } else {
        format!("{icao24:06x}")
    }
}

/// A line that cannot be used: which field, and what was wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct LineError {
    pub field: String,
    pub reason: String,
}

impl LineError {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> LineError {
        LineError {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// An airport or scenario the adapters cannot track flights for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error(
        "{0}: no [surveillance] section; the adapters need the airport's reference point and runway thresholds"
    )]
    NoSurveillance(String),
    #[error("horizon.scenario = {0}: no such scenario")]
    UnknownScenario(u32),
    #[error("runway end {0} has no threshold in [surveillance.thresholds]")]
    NoThreshold(String),
    #[error("horizon.runway_configuration = \"{0}\": no such runway configuration")]
    UnknownConfiguration(String),
}

/// The feed formats: SBS-1 and JSON lines (one message per line), readsb's `aircraft.json`
/// and OpenSky's state vectors (one snapshot document per line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedFormat {
    Sbs,
    Jsonl,
    Readsb,
    Opensky,
}

/// What one line of a feed says.
#[derive(Debug, Clone, PartialEq)]
pub enum Parsed {
    /// Nothing about an aircraft (a blank line, an SBS status line).
    Nothing,
    Observation(Observation),
    /// A whole picture: every aircraft in it, and the entries refused.
    Snapshot(snapshot::Snapshot),
}

impl FeedFormat {
    pub const ALL: [FeedFormat; 4] = [
        FeedFormat::Sbs,
        FeedFormat::Jsonl,
        FeedFormat::Readsb,
        FeedFormat::Opensky,
    ];

    /// The format an adapter node reads, from its node name (`adapter-<format>`, as
    /// recorded in its raw feed batches).
    pub fn of_adapter(node: &str) -> Option<FeedFormat> {
        let name = node.strip_prefix("adapter-")?;
        FeedFormat::ALL.into_iter().find(|f| f.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            FeedFormat::Sbs => "sbs",
            FeedFormat::Jsonl => "jsonl",
            FeedFormat::Readsb => "readsb",
            FeedFormat::Opensky => "opensky",
        }
    }

    /// Snapshot formats carry many aircraft in one line (a document).
    pub fn is_snapshot(self) -> bool {
        matches!(self, FeedFormat::Readsb | FeedFormat::Opensky)
    }

    /// Parses a line of this format.
    pub fn parse(self, line: &str, sbs_utc_offset_min: i32) -> Result<Parsed, LineError> {
        let one = |o: Option<Observation>| o.map_or(Parsed::Nothing, Parsed::Observation);
        match self {
            FeedFormat::Sbs => sbs::parse(line, sbs_utc_offset_min).map(one),
            FeedFormat::Jsonl => jsonl::parse(line).map(one),
            _ if line.trim().is_empty() => Ok(Parsed::Nothing),
            FeedFormat::Readsb => snapshot::readsb(line).map(Parsed::Snapshot),
            FeedFormat::Opensky => snapshot::opensky(line).map(Parsed::Snapshot),
        }
    }
}

/// When a departure is announced. Taxi start is the default: on the test captures it gives
/// the first advice 273 and 372 s ahead where the holding area gives 120 s (the minimum lead).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DepartureTrigger {
    /// On reaching a runway's holding area.
    HoldingArea,
    /// On starting to taxi (earlier, less certain); updated at the holding area.
    TaxiStart,
}

/// What the adapters read of rosa.toml: their own section, the horizon's (the scenario in
/// use, the freeze horizons) and the traffic model's margins they estimate with.
#[derive(Debug, Clone, Copy)]
pub struct AdapterSettings<'a> {
    pub adapter: &'a AdapterConfig,
    pub horizon: &'a crate::horizon::HorizonConfig,
    pub traffic: &'a rosa_core::settings::TrafficConfig,
}

/// `[adapter]` in rosa.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdapterConfig {
    /// The SBS receiver's clock, minutes from UTC (dump1090 writes local time).
    pub sbs_utc_offset_minutes: i32,
    /// CSV mapping ICAO 24-bit addresses to ICAO types (columns `icao24` and `typecode`,
    /// as in OpenSky's aircraft database); empty = none. Relative to the working directory.
    pub aircraft_db: String,
    /// CSV of flight plans (columns `callsign`, `destination`, optionally `origin` and
    /// `icao_type`): a plan's destination decides whether a track is an arrival here, its
    /// type fills what the aircraft database lacks; empty = none (geometry alone).
    pub flight_plans: String,
    /// An update is published when an estimate moves by more than this.
    pub update_threshold_s: f64,
    /// A track not heard from for this long is lost (an announced flight is cancelled).
    pub lost_timeout_s: f64,
    pub departure_trigger: DepartureTrigger,
    /// A ground track faster than this is taxiing.
    pub taxi_start_kts: f64,
    /// A ground track faster than this is on its take-off or landing roll, not taxiing.
    pub max_taxi_kts: f64,
    /// After landing, an aircraft is not a departure candidate for this long.
    pub turnaround_s: f64,
    /// An announced arrival this far beyond the terminal ring, airborne, has left (cancelled).
    pub exit_margin_nm: f64,
    /// Raw lines per recorded feed batch (a batch also closes at every epoch tick).
    pub raw_batch_lines: usize,
    /// Reconnection backoff for TCP feeds: first wait, doubling up to the maximum.
    pub reconnect_initial_ms: u64,
    pub reconnect_max_ms: u64,
    /// An observation dated more than this ahead of the feed's time is held, and used only
    /// once `time_jump_confirmations` observations agree on the new time (`time_gate`).
    pub max_time_jump_s: f64,
    pub time_jump_confirmations: usize,
    /// Publish a runway configuration change when the landings and take-offs seen show
    /// another configuration (`tracker`'s flow detection).
    pub flow_detection: bool,
    /// How many landings or take-offs that the configuration in use does not take, and one
    /// other does, make the change (hysteresis).
    pub flow_change_operations: u32,
}

impl AdapterConfig {
    /// Checks the section; the error names the key.
    pub fn validate(&self) -> Result<(), rosa_core::settings::InvalidKey> {
        let bad = |key: &str, expected: &str, value: f64| {
            Err(rosa_core::settings::InvalidKey {
                key: key.to_owned(),
                expected: expected.to_owned(),
                value,
            })
        };
        let a = self;
        let positive = [
            ("adapter.update_threshold_s", a.update_threshold_s),
            ("adapter.lost_timeout_s", a.lost_timeout_s),
            ("adapter.taxi_start_kts", a.taxi_start_kts),
            ("adapter.max_taxi_kts", a.max_taxi_kts),
            ("adapter.exit_margin_nm", a.exit_margin_nm),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(key, "a finite number > 0", value);
            }
        }
        if !(a.turnaround_s.is_finite() && a.turnaround_s >= 0.0) {
            return bad(
                "adapter.turnaround_s",
                "a finite number ≥ 0",
                a.turnaround_s,
            );
        }
        if a.max_taxi_kts <= a.taxi_start_kts {
            return bad(
                "adapter.max_taxi_kts",
                &format!("more than taxi_start_kts ({})", a.taxi_start_kts),
                a.max_taxi_kts,
            );
        }
        if !(-14 * 60..=14 * 60).contains(&a.sbs_utc_offset_minutes) {
            return bad(
                "adapter.sbs_utc_offset_minutes",
                "an offset within ±840 minutes",
                a.sbs_utc_offset_minutes as f64,
            );
        }
        if !(a.max_time_jump_s.is_finite() && a.max_time_jump_s >= 0.0) {
            return bad(
                "adapter.max_time_jump_s",
                "a finite number of seconds ≥ 0",
                a.max_time_jump_s,
            );
        }
        if a.flow_change_operations == 0 {
            return bad("adapter.flow_change_operations", "at least 1", 0.0);
        }
        if a.time_jump_confirmations == 0 {
            return bad("adapter.time_jump_confirmations", "at least 1", 0.0);
        }
        if a.raw_batch_lines == 0 || a.reconnect_initial_ms == 0 {
            return bad(
                "adapter.raw_batch_lines / reconnect_initial_ms",
                "at least 1",
                0.0,
            );
        }
        Ok(())
    }
}

impl Default for AdapterConfig {
    fn default() -> Self {
        AdapterConfig {
            sbs_utc_offset_minutes: 0,
            aircraft_db: String::new(),
            flight_plans: String::new(),
            update_threshold_s: 30.0,
            lost_timeout_s: 120.0,
            departure_trigger: DepartureTrigger::TaxiStart,
            taxi_start_kts: 5.0,
            max_taxi_kts: 40.0,
            turnaround_s: 1200.0,
            exit_margin_nm: 5.0,
            raw_batch_lines: 2000,
            reconnect_initial_ms: 500,
            reconnect_max_ms: 30_000,
            max_time_jump_s: 600.0,
            time_jump_confirmations: 3,
            flow_detection: true,
            flow_change_operations: 2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_are_written_as_feeds_write_them() {
        assert_eq!(icao_hex(0xa1b2c3), "a1b2c3");
        assert_eq!(icao_hex(0x00000f), "00000f");
        assert_eq!(icao_hex(0xa1b2c3 | snapshot::NON_ICAO), "~a1b2c3");
    }
}
