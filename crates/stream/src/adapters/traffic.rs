//! Exports of the `traffic` Python library (and of OpenSky's historical database through it):
//! one JSON array of state records, as pandas writes a flight table with
//! `to_json(orient="records")`, optionally gzip-compressed:
//!
//! ```json
//! [{"timestamp": 1633608773000, "icao24": "0101de", "callsign": "MSR799",
//!   "latitude": 48.48, "longitude": 3.83, "altitude": 13650.0, "groundspeed": 325.0,
//!   "track": 311.1, "vertical_rate": -896.0, "onground": false, "squawk": "1000"}, …]
//! ```
//!
//! Units are the library's: feet, knots, feet per minute; `timestamp` is epoch milliseconds
//! (or an ISO 8601 text). The records come grouped by flight, not in time order, so
//! [`convert`] sorts them by time (ties keep the file's order) and writes the JSON lines
//! [`super::jsonl`] reads: the feed then goes through the same time gate, hygiene and tracker
//! as every other. A record that cannot be used is reported with its index in the array and
//! the field, and left out; the file itself stays the raw input.

use std::io::{BufRead, Read, Write};

use serde::{Deserialize, Serialize};

use super::Observation;

/// One record as the library writes it; extra columns are ignored.
#[derive(Debug, Deserialize)]
struct Record {
    timestamp: Option<serde_json::Value>,
    icao24: Option<String>,
    #[serde(default)]
    callsign: Option<String>,
    #[serde(default, alias = "typecode")]
    icao_type: Option<String>,
    #[serde(default)]
    latitude: Option<f64>,
    #[serde(default)]
    longitude: Option<f64>,
    #[serde(default)]
    altitude: Option<f64>,
    #[serde(default)]
    groundspeed: Option<f64>,
    #[serde(default)]
    track: Option<f64>,
    #[serde(default)]
    vertical_rate: Option<f64>,
    #[serde(default)]
    onground: Option<bool>,
}

/// A record left out: where it is and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejected {
    /// Position in the array, from 0.
    pub index: usize,
    pub icao24: Option<String>,
    pub field: String,
    pub reason: String,
}

/// What a conversion read and wrote.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ConversionReport {
    pub records: usize,
    pub written: usize,
    pub aircraft: usize,
    pub first_ms: Option<i64>,
    pub last_ms: Option<i64>,
    pub rejected: Vec<Rejected>,
}

/// Why a file could not be converted at all.
#[derive(Debug, thiserror::Error)]
pub enum ConversionError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: not a JSON array of records: {message}")]
    Format { file: String, message: String },
}

/// Reads a whole export (gzip is recognised by its magic bytes, whatever the name).
pub fn read(
    file: &str,
    input: impl Read,
) -> Result<(Vec<Observation>, ConversionReport), ConversionError> {
    let io = |source| ConversionError::Io {
        file: file.to_owned(),
        source,
    };
    let mut buffered = std::io::BufReader::new(input);
    let gzip = buffered.fill_buf().map_err(io)?.starts_with(&[0x1f, 0x8b]);
    let mut text = Vec::new();
    if gzip {
        flate2::read::MultiGzDecoder::new(buffered)
            .read_to_end(&mut text)
            .map_err(io)?;
    } else {
        buffered.read_to_end(&mut text).map_err(io)?;
    }
    let records: Vec<serde_json::Value> =
        serde_json::from_slice(&text).map_err(|e| ConversionError::Format {
            file: file.to_owned(),
            message: e.to_string(),
        })?;
    let mut report = ConversionReport {
        records: records.len(),
        ..ConversionReport::default()
    };
    let mut observations = Vec::with_capacity(records.len());
    for (index, value) in records.into_iter().enumerate() {
        match observation(value) {
            Ok(o) => observations.push(o),
            Err((icao24, field, reason)) => report.rejected.push(Rejected {
                index,
                icao24,
                field: field.to_owned(),
                reason,
            }),
        }
    }
    // Stable: records of one instant keep the file's order.
    observations.sort_by_key(|o| o.time_ms);
    report.written = observations.len();
    report.first_ms = observations.first().map(|o| o.time_ms);
    report.last_ms = observations.last().map(|o| o.time_ms);
    let mut aircraft: Vec<u32> = observations.iter().map(|o| o.icao24).collect();
    aircraft.sort_unstable();
    aircraft.dedup();
    report.aircraft = aircraft.len();
    Ok((observations, report))
}

type RecordError = (Option<String>, &'static str, String);

fn observation(value: serde_json::Value) -> Result<Observation, RecordError> {
    let icao_hint = value
        .get("icao24")
        .and_then(|v| v.as_str())
        .map(str::to_owned);
    let r: Record =
        serde_json::from_value(value).map_err(|e| (icao_hint.clone(), "record", e.to_string()))?;
    let fail = |field, reason: String| (r.icao24.clone(), field, reason);
    let hex = r
        .icao24
        .as_deref()
        .map(|h| h.trim().trim_start_matches('~'))
        .ok_or_else(|| fail("icao24", "missing".into()))?;
    let icao24 = u32::from_str_radix(hex, 16)
        .ok()
        .filter(|_| hex.len() == 6)
        .ok_or_else(|| fail("icao24", format!("6 hex digits, found \"{hex}\"")))?;
    let time_ms = match &r.timestamp {
        Some(serde_json::Value::Number(n)) => n
            .as_f64()
            .filter(|ms| {
                ms.is_finite()
                    && (*rosa_core::utc::WRITABLE_MS.start() as f64
                        ..=*rosa_core::utc::WRITABLE_MS.end() as f64)
                        .contains(ms)
            })
            .map(|ms| ms.round() as i64)
            .ok_or_else(|| fail("timestamp", format!("epoch milliseconds, found {n}")))?,
        Some(serde_json::Value::String(t)) => {
            super::jsonl::parse_time(t).map_err(|e| fail("timestamp", e.reason))?
        }
        other => {
            return Err(fail(
                "timestamp",
                format!("epoch milliseconds or an ISO 8601 time, found {other:?}"),
            ));
        }
    };
    let finite = |field: &'static str, v: Option<f64>| match v {
        Some(x) if !x.is_finite() => Err(fail(field, format!("a finite number, found {x}"))),
        _ => Ok(v),
    };
    let (lat, lon) = (
        finite("latitude", r.latitude)?,
        finite("longitude", r.longitude)?,
    );
    if lat.is_some() != lon.is_some() {
        return Err(fail("latitude/longitude", "both or neither".into()));
    }
    if let (Some(la), Some(lo)) = (lat, lon)
        && !((-90.0..=90.0).contains(&la) && (-180.0..=180.0).contains(&lo))
    {
        return Err(fail(
            "latitude/longitude",
            format!("degrees within ±90 / ±180, found {la}, {lo}"),
        ));
    }
    let callsign = r
        .callsign
        .as_deref()
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(str::to_owned);
    let icao_type = r
        .icao_type
        .as_deref()
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(str::to_owned);
    Ok(Observation {
        time_ms,
        icao24,
        callsign,
        icao_type,
        altitude_ft: finite("altitude", r.altitude)?,
        ground_speed_kt: finite("groundspeed", r.groundspeed)?,
        track_deg: finite("track", r.track)?,
        lat,
        lon,
        vertical_rate_fpm: finite("vertical_rate", r.vertical_rate)?,
        on_ground: r.onground,
    })
}

/// One observation as a line of rosa's JSON-lines format ([`super::jsonl`]).
pub fn jsonl_line(o: &Observation) -> String {
    serde_json::json!({
        "time": o.time_ms as f64 / 1000.0,
        "icao24": super::icao_hex(o.icao24),
        "callsign": o.callsign,
        "icao_type": o.icao_type,
        "lat": o.lat,
        "lon": o.lon,
        "altitude_ft": o.altitude_ft,
        "ground_speed_kt": o.ground_speed_kt,
        "track_deg": o.track_deg,
        "vertical_rate_fpm": o.vertical_rate_fpm,
        "on_ground": o.on_ground,
    })
    .to_string()
}

/// Converts an export to JSON lines in time order; returns what it read and wrote.
pub fn convert(
    file: &str,
    input: impl Read,
    mut output: impl Write,
) -> Result<ConversionReport, ConversionError> {
    let (observations, report) = read(file, input)?;
    let io = |source| ConversionError::Io {
        file: file.to_owned(),
        source,
    };
    for o in &observations {
        writeln!(output, "{}", jsonl_line(o)).map_err(io)?;
    }
    output.flush().map_err(io)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"[
      {"timestamp": 1633608774000, "icao24": "0101de", "callsign": "MSR799 ", "latitude": 48.4833,
       "longitude": 3.8273, "altitude": 13650.0, "groundspeed": 324.0, "track": 311.1,
       "vertical_rate": -832.0, "onground": false, "squawk": "1000"},
      {"timestamp": 1633608773000, "icao24": "39b002", "callsign": "FHMAC", "latitude": null,
       "longitude": null, "altitude": 700.0, "groundspeed": 63.0, "track": 58.6,
       "vertical_rate": -1600.0, "onground": false},
      {"timestamp": 1633608775000, "icao24": "xyz", "latitude": 1.0, "longitude": 2.0},
      {"timestamp": "2021-10-07T12:00:00Z", "icao24": "39b002", "latitude": 95.0, "longitude": 2.0}
    ]"#;

    #[test]
    fn records_come_out_in_time_order_and_bad_ones_are_named() {
        let (obs, report) = read("sample.json", SAMPLE.as_bytes()).unwrap();
        assert_eq!(report.records, 4);
        assert_eq!(report.written, 2);
        assert_eq!(report.aircraft, 2);
        assert_eq!(obs[0].icao24, 0x39b002);
        assert_eq!(obs[0].lat, None);
        assert_eq!(obs[1].callsign.as_deref(), Some("MSR799"));
        assert_eq!(obs[1].vertical_rate_fpm, Some(-832.0));
        let fields: Vec<(usize, &str)> = report
            .rejected
            .iter()
            .map(|r| (r.index, r.field.as_str()))
            .collect();
        assert_eq!(fields, [(2, "icao24"), (3, "latitude/longitude")]);
    }

    #[test]
    fn a_gzip_export_reads_the_same_and_converts_to_lines_jsonl_parses() {
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(SAMPLE.as_bytes()).unwrap();
        let compressed = gz.finish().unwrap();
        let mut out = Vec::new();
        let report = convert("sample.json.gz", compressed.as_slice(), &mut out).unwrap();
        assert_eq!(report.written, 2);
        let text = String::from_utf8(out).unwrap();
        let parsed: Vec<Observation> = text
            .lines()
            .map(|l| super::super::jsonl::parse(l).unwrap().unwrap())
            .collect();
        let (direct, _) = read("sample.json", SAMPLE.as_bytes()).unwrap();
        assert_eq!(parsed, direct);
    }

    #[test]
    fn a_file_that_is_not_an_array_is_refused_whole() {
        let e = read("x.json", &b"{\"a\": 1}"[..]).unwrap_err();
        assert!(e.to_string().starts_with("x.json: not a JSON array"), "{e}");
    }
}
