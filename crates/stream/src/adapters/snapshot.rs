//! Snapshot feeds: a receiver's (or a network's) whole picture at one instant, one JSON
//! document per poll, instead of one message per line.
//!
//! - **readsb / dump1090 `aircraft.json`** (`/run/readsb/aircraft.json`, tar1090's
//!   `data/aircraft.json`): `now` (epoch seconds) and `aircraft`, each with `hex` (24-bit
//!   address, 6 hex digits; a leading `~` marks an address that is not an ICAO one, e.g.
//!   TIS-B), `flight` (callsign, space-padded), `alt_baro` (feet, or `"ground"`), `gs`
//!   (knots), `track` (degrees true), `baro_rate` (ft/min), `lat`, `lon`, `seen_pos` and
//!   `seen` (seconds before `now` of the last position and of the last message), and `t`
//!   (ICAO type, where tar1090's database adds it). An aircraft's time is `now − seen_pos`
//!   when it has a position, else `now − seen`.
//! - **OpenSky Network state vectors** (REST `GET /api/states/all`): `time` (epoch seconds)
//!   and `states`, arrays of 17 fields (18 with `extended=1`): icao24, callsign,
//!   origin_country, time_position, last_contact, longitude, latitude, baro_altitude (m),
//!   on_ground, velocity (m/s), true_track (°), vertical_rate (m/s), sensors, geo_altitude,
//!   squawk, spi, position_source[, category]. Metres and m/s are converted to feet, knots and
//!   ft/min; an aircraft's time is `time_position` when it has one, else `last_contact`.
//!
//! A snapshot that is not such a document is refused whole; an aircraft entry that cannot be
//! used is refused alone (its index, the field, the reason) and the others are kept. A
//! non-ICAO address (`~`) is kept apart from the ICAO address with the same digits by bit 24
//! of `icao24` (its flight ids then have seven hex digits).

use std::collections::HashMap;

use serde_json::Value;

use super::{LineError, Observation};

/// What one snapshot says.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The snapshot's own time, UTC epoch milliseconds.
    pub time_ms: i64,
    pub observations: Vec<Observation>,
    /// Entries that could not be used, by their index in the snapshot's list.
    pub refused: Vec<(usize, LineError)>,
}

/// Drops the reports a snapshot repeats: readsb and OpenSky show an aircraft's last
/// position until a new one comes, so a report no newer than the last one taken from that
/// aircraft says nothing new. Each aircraft is remembered for ten minutes of feed time.
#[derive(Debug, Default)]
pub struct RepeatFilter {
    last: HashMap<u32, i64>,
}

const REMEMBER_MS: i64 = 600_000;

impl RepeatFilter {
    /// The snapshot's new reports, and how many it repeated.
    pub fn new_reports(&mut self, snapshot: Snapshot) -> (Vec<Observation>, u64) {
        self.last.retain(|_, t| *t > snapshot.time_ms - REMEMBER_MS);
        let mut repeated = 0;
        let mut fresh = Vec::with_capacity(snapshot.observations.len());
        for o in snapshot.observations {
            if self.last.get(&o.icao24).is_some_and(|t| *t >= o.time_ms) {
                repeated += 1;
            } else {
                self.last.insert(o.icao24, o.time_ms);
                fresh.push(o);
            }
        }
        (fresh, repeated)
    }
}

/// Marks an address that is not an ICAO 24-bit address (readsb's `~`).
pub const NON_ICAO: u32 = 1 << 24;

const FEET_PER_METRE: f64 = 3.280_839_895;
const KNOTS_PER_MPS: f64 = 1.943_844_492;
const FPM_PER_MPS: f64 = 196.850_393_7;

/// Parses a readsb/dump1090 `aircraft.json` document.
pub fn readsb(text: &str) -> Result<Snapshot, LineError> {
    let doc = document(text)?;
    let now = seconds(doc.get("now"), "now")?;
    let list = doc
        .get("aircraft")
        .and_then(Value::as_array)
        .ok_or_else(|| LineError::new("aircraft", "a list of aircraft"))?;
    let mut snapshot = Snapshot {
        time_ms: epoch_ms(now, "now")?,
        observations: Vec::new(),
        refused: Vec::new(),
    };
    for (i, entry) in list.iter().enumerate() {
        match readsb_entry(entry, now) {
            Ok(o) => snapshot.observations.push(o),
            Err(e) => snapshot.refused.push((i, e)),
        }
    }
    Ok(snapshot)
}

fn readsb_entry(a: &Value, now: f64) -> Result<Observation, LineError> {
    let hex = a
        .get("hex")
        .and_then(Value::as_str)
        .ok_or_else(|| LineError::new("hex", "the aircraft's address"))?;
    let (digits, marker) = match hex.strip_prefix('~') {
        Some(d) => (d, NON_ICAO),
        None => (hex, 0),
    };
    let icao24 = address(digits, "hex")? | marker;
    let (on_ground, altitude_ft) = match a.get("alt_baro") {
        Some(Value::String(s)) if s == "ground" => (Some(true), None),
        Some(Value::String(s)) => {
            return Err(LineError::new(
                "alt_baro",
                format!("feet or \"ground\", found \"{s}\""),
            ));
        }
        other => {
            let feet = number(other, "alt_baro")?;
            (feet.map(|_| false), feet)
        }
    };
    let lat = number(a.get("lat"), "lat")?;
    let lon = number(a.get("lon"), "lon")?;
    check_position(lat, lon)?;
    let age_s = if lat.is_some() {
        number(a.get("seen_pos"), "seen_pos")?
    } else {
        number(a.get("seen"), "seen")?
    }
    .unwrap_or(0.0);
    if !(0.0..=86_400.0).contains(&age_s) {
        return Err(LineError::new(
            "seen",
            format!("seconds before `now` (0 to a day), found {age_s}"),
        ));
    }
    Ok(Observation {
        time_ms: epoch_ms(now - age_s, "seen")?,
        icao24,
        callsign: text(a.get("flight")),
        icao_type: text(a.get("t")).map(|t| t.to_ascii_uppercase()),
        altitude_ft,
        ground_speed_kt: number(a.get("gs"), "gs")?,
        track_deg: number(a.get("track"), "track")?,
        lat,
        lon,
        vertical_rate_fpm: number(a.get("baro_rate"), "baro_rate")?,
        on_ground,
    })
}

/// Parses an OpenSky `/states/all` response.
pub fn opensky(text: &str) -> Result<Snapshot, LineError> {
    let doc = document(text)?;
    let time = seconds(doc.get("time"), "time")?;
    let mut snapshot = Snapshot {
        time_ms: epoch_ms(time, "time")?,
        observations: Vec::new(),
        refused: Vec::new(),
    };
    // No aircraft in the box: `states` is null.
    let list = match doc.get("states") {
        Some(Value::Array(list)) => list.as_slice(),
        Some(Value::Null) | None => &[],
        Some(_) => return Err(LineError::new("states", "a list of state vectors or null")),
    };
    for (i, state) in list.iter().enumerate() {
        match opensky_state(state) {
            Ok(o) => snapshot.observations.push(o),
            Err(e) => snapshot.refused.push((i, e)),
        }
    }
    Ok(snapshot)
}

fn opensky_state(state: &Value) -> Result<Observation, LineError> {
    let s = state
        .as_array()
        .filter(|s| s.len() == 17 || s.len() == 18)
        .ok_or_else(|| LineError::new("state", "an array of 17 (or 18) fields"))?;
    let field = |i: usize| Some(&s[i]);
    let icao24 = address(
        s[0].as_str()
            .ok_or_else(|| LineError::new("icao24", "the aircraft's address"))?,
        "icao24",
    )?;
    let time_s = match number(field(3), "time_position")? {
        Some(t) => t,
        None => number(field(4), "last_contact")?
            .ok_or_else(|| LineError::new("last_contact", "epoch seconds"))?,
    };
    let lon = number(field(5), "longitude")?;
    let lat = number(field(6), "latitude")?;
    check_position(lat, lon)?;
    let on_ground = match &s[8] {
        Value::Bool(b) => Some(*b),
        Value::Null => None,
        other => {
            return Err(LineError::new(
                "on_ground",
                format!("true or false, found {other}"),
            ));
        }
    };
    Ok(Observation {
        time_ms: epoch_ms(time_s, "time_position")?,
        icao24,
        callsign: text(field(1)),
        icao_type: None,
        altitude_ft: number(field(7), "baro_altitude")?.map(|m| m * FEET_PER_METRE),
        ground_speed_kt: number(field(9), "velocity")?.map(|v| v * KNOTS_PER_MPS),
        track_deg: number(field(10), "true_track")?,
        lat,
        lon,
        vertical_rate_fpm: number(field(11), "vertical_rate")?.map(|v| v * FPM_PER_MPS),
        on_ground,
    })
}

fn document(text: &str) -> Result<serde_json::Map<String, Value>, LineError> {
    match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(_) => Err(LineError::new("json", "a JSON object")),
        Err(e) => Err(LineError::new("json", e.to_string())),
    }
}

/// A number, absent or null as None; anything else is an error naming the field.
fn number(v: Option<&Value>, field: &str) -> Result<Option<f64>, LineError> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(Value::Number(n)) => Ok(n.as_f64()),
        Some(other) => Err(LineError::new(field, format!("a number, found {other}"))),
    }
}

fn seconds(v: Option<&Value>, field: &str) -> Result<f64, LineError> {
    number(v, field)?.ok_or_else(|| LineError::new(field, "epoch seconds"))
}

/// Epoch seconds → milliseconds, within the years 1–9999 (checked as a float, so a huge
/// value cannot saturate into a time).
fn epoch_ms(s: f64, field: &str) -> Result<i64, LineError> {
    let ms = s * 1000.0;
    let range = &rosa_core::utc::WRITABLE_MS;
    if ms.is_finite() && ms >= *range.start() as f64 && ms <= *range.end() as f64 {
        Ok(ms.round() as i64)
    } else {
        Err(LineError::new(
            field,
            format!("epoch seconds within the years 1–9999, found {s}"),
        ))
    }
}

fn address(digits: &str, field: &str) -> Result<u32, LineError> {
    let digits = digits.trim();
    u32::from_str_radix(digits, 16)
        .ok()
        .filter(|_| digits.len() == 6)
        .ok_or_else(|| LineError::new(field, format!("6 hex digits, found \"{digits}\"")))
}

fn check_position(lat: Option<f64>, lon: Option<f64>) -> Result<(), LineError> {
    match (lat, lon) {
        (None, None) => Ok(()),
        (Some(la), Some(lo)) if (-90.0..=90.0).contains(&la) && (-180.0..=180.0).contains(&lo) => {
            Ok(())
        }
        (Some(la), Some(lo)) => Err(LineError::new(
            "lat/lon",
            format!("a position on Earth, found {la}, {lo}"),
        )),
        _ => Err(LineError::new("lat/lon", "both or neither")),
    }
}

/// A trimmed, non-empty string.
fn text(v: Option<&Value>) -> Option<String> {
    v.and_then(Value::as_str)
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
}
