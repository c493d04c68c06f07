//! Generic JSON lines, for exports of other surveillance systems: one object per line,
//!
//! ```json
//! {"time": "2026-12-14T17:02:03.5Z", "icao24": "a1b2c3", "callsign": "UAL123",
//!  "icao_type": "B738", "lat": 38.95, "lon": -77.46, "altitude_ft": 3200,
//!  "ground_speed_kt": 160, "track_deg": 185, "vertical_rate_fpm": -700, "on_ground": false}
//! ```
//!
//! `time` is RFC 3339 in UTC (`Z`) or epoch seconds; `time` and `icao24` are required, every
//! other field may be missing or null. Unknown fields are ignored (exports carry more).

use serde::Deserialize;

use super::{LineError, Observation};

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Time {
    Seconds(f64),
    Text(String),
}

#[derive(Debug, Deserialize)]
struct Line {
    time: Time,
    icao24: String,
    #[serde(default)]
    callsign: Option<String>,
    #[serde(default, alias = "type")]
    icao_type: Option<String>,
    #[serde(default)]
    lat: Option<f64>,
    #[serde(default)]
    lon: Option<f64>,
    #[serde(default)]
    altitude_ft: Option<f64>,
    #[serde(default)]
    ground_speed_kt: Option<f64>,
    #[serde(default)]
    track_deg: Option<f64>,
    #[serde(default)]
    vertical_rate_fpm: Option<f64>,
    #[serde(default)]
    on_ground: Option<bool>,
}

/// Parses one line; a blank line is nothing.
pub fn parse(line: &str) -> Result<Option<Observation>, LineError> {
    if line.trim().is_empty() {
        return Ok(None);
    }
    let l: Line = serde_json::from_str(line).map_err(|e| {
        let field = if e.is_data() { "field" } else { "json" };
        LineError::new(field, e.to_string())
    })?;
    let time_ms = match &l.time {
        Time::Seconds(s) => {
            let ms = s * 1000.0;
            let range = &rosa_core::utc::WRITABLE_MS;
            // Checked as a float: 1e300 s must not saturate into a time.
            if !(ms.is_finite() && ms >= *range.start() as f64 && ms <= *range.end() as f64) {
                return Err(LineError::new(
                    "time",
                    format!("epoch seconds within the years 1–9999, found {s:?}"),
                ));
            }
            ms.round() as i64
        }
        Time::Text(t) => rfc3339_ms(t)?,
    };
    let hex = l.icao24.trim().trim_start_matches('~');
    let icao24 = u32::from_str_radix(hex, 16)
        .ok()
        .filter(|_| hex.len() == 6)
        .ok_or_else(|| LineError::new("icao24", format!("6 hex digits, found \"{}\"", l.icao24)))?;
    if l.lat.is_some() != l.lon.is_some() {
        return Err(LineError::new("lat/lon", "both or neither"));
    }
    if let (Some(la), Some(lo)) = (l.lat, l.lon)
        && !((-90.0..=90.0).contains(&la) && (-180.0..=180.0).contains(&lo))
    {
        return Err(LineError::new(
            "lat/lon",
            format!("a position on Earth, found {la}, {lo}"),
        ));
    }
    let text = |s: Option<String>| s.map(|s| s.trim().to_owned()).filter(|s| !s.is_empty());
    Ok(Some(Observation {
        time_ms,
        icao24,
        callsign: text(l.callsign),
        icao_type: text(l.icao_type).map(|t| t.to_ascii_uppercase()),
        altitude_ft: l.altitude_ft,
        ground_speed_kt: l.ground_speed_kt,
        track_deg: l.track_deg,
        lat: l.lat,
        lon: l.lon,
        vertical_rate_fpm: l.vertical_rate_fpm,
        on_ground: l.on_ground,
    }))
}

/// An RFC 3339 time (`2026-12-14T17:02:03.5Z`, any offset) → epoch milliseconds (for
/// command-line arguments).
pub fn parse_time(t: &str) -> Result<i64, LineError> {
    rfc3339_ms(t)
}

/// An RFC 3339 time → epoch milliseconds; years 1–9999, real dates only.
fn rfc3339_ms(t: &str) -> Result<i64, LineError> {
    let bad = || {
        LineError::new(
            "time",
            format!("RFC 3339 UTC (2026-12-14T17:02:03.5Z) or epoch seconds, found \"{t}\""),
        )
    };
    let time: jiff::Timestamp = t.trim().parse().map_err(|_| bad())?;
    Some(time.as_millisecond())
        .filter(|ms| rosa_core::utc::WRITABLE_MS.contains(ms))
        .ok_or_else(bad)
}
