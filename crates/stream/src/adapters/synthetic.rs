//! Synthetic surveillance: aircraft flown along simple paths through the airport's
//! geography, written as SBS lines the way a receiver would report them (position and
//! velocity every second, identification every ten). Used for the test captures in
//! `tests/data/` (`rosa generate sbs`) and the adapter benchmark.

use crate::adapters::{FeedFormat, Observation};
use rosa_core::airport::surveillance::{
    LatLon, Surveillance, bearing_deg, destination, distance_nm,
};

/// A point of a path and the state there; speeds and altitudes vary linearly between points.
#[derive(Debug, Clone, Copy)]
pub struct Waypoint {
    pub at: LatLon,
    pub altitude_ft: f64,
    pub speed_kt: f64,
    pub on_ground: bool,
    /// Stay here this long (speed 0) before going on.
    pub dwell_s: f64,
}

/// One aircraft's flight through the capture.
#[derive(Debug, Clone)]
pub struct Flight {
    pub icao24: u32,
    pub callsign: String,
    /// Written on JSON lines (an SBS feed does not carry it).
    pub icao_type: Option<String>,
    pub start_ms: i64,
    pub path: Vec<Waypoint>,
    /// Stop transmitting this many seconds after the start (a lost track).
    pub silent_after_s: Option<f64>,
}

fn wp(at: LatLon, altitude_ft: f64, speed_kt: f64, on_ground: bool) -> Waypoint {
    Waypoint {
        at,
        altitude_ft,
        speed_kt,
        on_ground,
        dwell_s: 0.0,
    }
}

/// An arrival from `from_nm` out on bearing `from_deg`, via the final gate of `end`, landing
/// and taxiing to the terminal.
pub fn arrival(
    geo: &Surveillance,
    end: &str,
    from_deg: f64,
    from_nm: f64,
    altitude_ft: f64,
) -> Vec<Waypoint> {
    let e = geo.end(end).expect("a runway end with a threshold");
    let inbound = (e.course_deg + 180.0).rem_euclid(360.0);
    let elev = geo.elevation_ft;
    vec![
        wp(
            destination(geo.reference, from_deg, from_nm),
            altitude_ft,
            260.0,
            false,
        ),
        wp(
            destination(e.threshold, inbound, geo.final_gate_nm + 10.0),
            elev + 4000.0,
            200.0,
            false,
        ),
        wp(
            destination(e.threshold, inbound, geo.final_gate_nm),
            elev + 1600.0,
            170.0,
            false,
        ),
        wp(e.threshold, elev + 50.0, 135.0, false),
        wp(
            destination(e.threshold, e.course_deg, 0.25),
            elev,
            125.0,
            true,
        ),
        wp(
            destination(e.threshold, e.course_deg, 1.3),
            elev,
            20.0,
            true,
        ),
        Waypoint {
            dwell_s: 60.0,
            ..wp(geo.reference, elev, 15.0, true)
        },
    ]
}

/// A departure from a stand near the terminal, taxiing to the holding area of `end`,
/// holding `hold_s`, taking off and climbing out.
pub fn departure(geo: &Surveillance, end: &str, stand_dwell_s: f64, hold_s: f64) -> Vec<Waypoint> {
    let e = geo.end(end).expect("a runway end with a threshold");
    let elev = geo.elevation_ft;
    let stand = destination(geo.reference, 45.0, 0.3);
    let holding = destination(e.threshold, (e.course_deg + 90.0).rem_euclid(360.0), 0.12);
    vec![
        Waypoint {
            dwell_s: stand_dwell_s,
            ..wp(stand, elev, 0.0, true)
        },
        wp(stand, elev, 15.0, true),
        Waypoint {
            dwell_s: hold_s,
            ..wp(holding, elev, 15.0, true)
        },
        wp(e.threshold, elev, 5.0, true),
        wp(
            destination(e.threshold, e.course_deg, 1.0),
            elev,
            160.0,
            true,
        ),
        wp(
            destination(e.threshold, e.course_deg, 1.3),
            elev + 300.0,
            170.0,
            false,
        ),
        wp(
            destination(e.threshold, e.course_deg, 12.0),
            elev + 6000.0,
            250.0,
            false,
        ),
        wp(
            destination(e.threshold, e.course_deg, 45.0),
            elev + 17000.0,
            300.0,
            false,
        ),
    ]
}

/// A straight line at constant altitude and speed.
pub fn straight(from: LatLon, to: LatLon, altitude_ft: f64, speed_kt: f64) -> Vec<Waypoint> {
    vec![
        wp(from, altitude_ft, speed_kt, false),
        wp(to, altitude_ft, speed_kt, false),
    ]
}

/// Seconds between a flight's reports.
pub const STEP_S: f64 = 4.0;

/// The flight's reports every [`STEP_S`]: (observation, SBS type) — type 3 airborne / 2
/// surface position, 4 velocity, 1 identification every 20 seconds.
pub fn observations(f: &Flight) -> Vec<(Observation, u8)> {
    let mut out = Vec::new();
    let mut t = 0.0f64;
    let end_s = f.silent_after_s.unwrap_or(f64::INFINITY);
    let mut emit = |t: f64, p: LatLon, alt: f64, gs: f64, trk: f64, vr: f64, ground: bool| {
        if t > end_s {
            return;
        }
        let time_ms = f.start_ms + (t * 1000.0).round() as i64;
        let base = Observation {
            time_ms,
            icao24: f.icao24,
            icao_type: f.icao_type.clone(),
            ..Observation::default()
        };
        let step = (t / STEP_S).round() as i64;
        if step % 5 == 0 {
            out.push((
                Observation {
                    callsign: Some(f.callsign.clone()),
                    ..base.clone()
                },
                1,
            ));
        }
        out.push((
            Observation {
                altitude_ft: (!ground).then_some(alt.round()),
                lat: Some(p.lat),
                lon: Some(p.lon),
                on_ground: Some(ground),
                ground_speed_kt: ground.then_some(gs.round()),
                track_deg: ground.then_some(trk.round()),
                ..base.clone()
            },
            if ground { 2 } else { 3 },
        ));
        if !ground {
            out.push((
                Observation {
                    ground_speed_kt: Some(gs.round()),
                    track_deg: Some(trk.round()),
                    vertical_rate_fpm: Some((vr / 64.0).round() * 64.0),
                    on_ground: Some(false),
                    ..base
                },
                4,
            ));
        }
    };
    for leg in f.path.windows(2) {
        let (a, b) = (leg[0], leg[1]);
        let course = bearing_deg(a.at, b.at);
        let mut dwell = 0.0;
        while dwell < a.dwell_s {
            emit(t, a.at, a.altitude_ft, 0.0, course, 0.0, a.on_ground);
            t += STEP_S;
            dwell += STEP_S;
        }
        let length = distance_nm(a.at, b.at);
        let mean_kt = ((a.speed_kt + b.speed_kt) / 2.0).max(3.0);
        let duration = length / mean_kt * 3600.0;
        let steps = (duration / STEP_S).ceil().max(1.0) as usize;
        let vr = (b.altitude_ft - a.altitude_ft) / duration.max(1.0) * 60.0;
        for i in 0..steps {
            let x = i as f64 / steps as f64;
            // Distance covered with linearly changing speed.
            let covered = x * (a.speed_kt + (b.speed_kt - a.speed_kt) * x / 2.0) / mean_kt * length;
            let p = destination(a.at, course, covered);
            let speed = a.speed_kt + (b.speed_kt - a.speed_kt) * x;
            let alt = a.altitude_ft + (b.altitude_ft - a.altitude_ft) * x;
            emit(t, p, alt, speed, course, vr, a.on_ground && b.on_ground);
            t += duration / steps as f64;
        }
    }
    if let Some(last) = f.path.last() {
        emit(t, last.at, last.altitude_ft, 0.0, 0.0, 0.0, last.on_ground);
    }
    out
}

/// All flights' SBS lines in time order (ties by address), receiver clock `utc_offset_min`.
pub fn sbs_lines(flights: &[Flight], utc_offset_min: i32) -> Vec<String> {
    let mut all: Vec<(Observation, u8)> = flights.iter().flat_map(observations).collect();
    all.sort_by_key(|(o, kind)| (o.time_ms, o.icao24, *kind));
    all.iter()
        .map(|(o, kind)| crate::adapters::sbs::format(o, *kind, utc_offset_min))
        .collect()
}

/// All flights' observations as JSON lines (one merged record per aircraft and second).
pub fn jsonl_lines(flights: &[Flight]) -> Vec<String> {
    // Positions become records; velocity reports of the same instant are merged into them.
    let mut all = Vec::new();
    let mut velocity = std::collections::HashMap::new();
    for (o, kind) in flights.iter().flat_map(observations) {
        match kind {
            4 => {
                velocity.insert((o.icao24, o.time_ms), o);
            }
            1 => {}
            _ => all.push(o),
        }
    }
    all.sort_by_key(|o| (o.time_ms, o.icao24));
    let callsign: std::collections::HashMap<u32, String> = flights
        .iter()
        .map(|f| (f.icao24, f.callsign.clone()))
        .collect();
    all.iter()
        .map(|o| {
            let v = velocity.get(&(o.icao24, o.time_ms));
            let value = serde_json::json!({
                "time": o.time_ms as f64 / 1000.0,
                "icao24": format!("{:06x}", o.icao24),
                "callsign": callsign.get(&o.icao24),
                "icao_type": o.icao_type,
                "lat": o.lat,
                "lon": o.lon,
                "altitude_ft": o.altitude_ft,
                "ground_speed_kt": o.ground_speed_kt.or(v.and_then(|v| v.ground_speed_kt)),
                "track_deg": o.track_deg.or(v.and_then(|v| v.track_deg)),
                "vertical_rate_fpm": v.and_then(|v| v.vertical_rate_fpm),
                "on_ground": o.on_ground,
            });
            value.to_string()
        })
        .collect()
}

/// Washington National, the neighbour whose traffic passes through IAD's terminal area.
const DCA: LatLon = LatLon {
    lat: 38.8512,
    lon: -77.0402,
};

/// Writes `lines` as a capture file, CR LF terminated as receivers send them.
pub fn write_capture(path: &std::path::Path, lines: &[String]) -> std::io::Result<()> {
    let mut text = lines.join("\r\n");
    text.push_str("\r\n");
    std::fs::write(path, text)
}

/// The test scene around IAD (scenario 2: arrivals 19C/19L, departures 19L/30), from
/// `start_ms`: two arrivals, two departures, an overflight, two arrivals for Washington
/// National that pass over IAD at 6,500–8,000 ft, an arrival whose track is lost, and a
/// ground movement at National.
pub fn demo_scene(geo: &Surveillance, start_ms: i64) -> Vec<Flight> {
    let flight = |icao24: u32, callsign: &str, icao_type: &str, start_s: i64, path| Flight {
        icao24,
        callsign: callsign.to_owned(),
        icao_type: Some(icao_type.to_owned()),
        start_ms: start_ms + start_s * 1000,
        path,
        silent_after_s: None,
    };
    let ground =
        |from: LatLon, to: LatLon| vec![wp(from, 10.0, 12.0, true), wp(to, 10.0, 12.0, true)];
    vec![
        flight(
            0xA00001,
            "UAL1234",
            "B738",
            0,
            arrival(geo, "19C", 350.0, 45.0, 13_000.0),
        ),
        flight(
            0xA00002,
            "DAL567",
            "A321",
            60,
            arrival(geo, "19L", 200.0, 46.0, 12_000.0),
        ),
        flight(
            0xA00003,
            "AAL89",
            "B772",
            0,
            departure(geo, "30", 120.0, 60.0),
        ),
        flight(
            0xA00004,
            "N123AB",
            "ZZZZ",
            300,
            departure(geo, "19L", 60.0, 30.0),
        ),
        flight(
            0xA00005,
            "BAW217",
            "B77W",
            0,
            straight(
                destination(geo.reference, 270.0, 60.0),
                destination(geo.reference, 90.0, 60.0),
                35_000.0,
                480.0,
            ),
        ),
        // National's arrivals from the west keep 8,000 ft over IAD, then descend.
        flight(
            0xA00006,
            "JBU1",
            "A320",
            420,
            to_national(
                geo,
                300.0,
                45.0,
                11_000.0,
                destination(geo.reference, 0.0, 3.0),
                8_000.0,
            ),
        ),
        Flight {
            silent_after_s: Some(400.0),
            ..flight(
                0xA00007,
                "SWA22",
                "B737",
                600,
                arrival(geo, "19C", 80.0, 45.0, 12_000.0),
            )
        },
        flight(
            0xA00008,
            "N99DC",
            "C56X",
            0,
            ground(DCA, destination(DCA, 180.0, 0.5)),
        ),
        flight(
            0xA00009,
            "RPA4410",
            "E75L",
            200,
            to_national(
                geo,
                235.0,
                42.0,
                9_000.0,
                destination(geo.reference, 180.0, 4.0),
                6_500.0,
            ),
        ),
    ]
}

/// South flow, then runway 30 alone (north-west flow), from `start_ms`: in the first part
/// arrivals land on 19C and 19L and departures leave from 30 and 19L; from about 25 minutes
/// in, every landing and take-off uses runway 30 (the first two operations of the new flow
/// are a landing and a take-off on 30, which south flow also takes off from).
pub fn flow_change_scene(geo: &Surveillance, start_ms: i64) -> Vec<Flight> {
    let flight = |icao24: u32, callsign: &str, start_s: i64, path| Flight {
        icao24,
        callsign: callsign.to_owned(),
        icao_type: Some("A320".to_owned()),
        start_ms: start_ms + start_s * 1000,
        path,
        silent_after_s: None,
    };
    // (address, callsign, start s, path): south flow, then runway 30 alone (landings from
    // the south-east, take-offs to the north-west).
    let scene = [
        (
            0xA10001,
            "SFL1",
            0,
            arrival(geo, "19C", 350.0, 45.0, 13_000.0),
        ),
        (0xA10002, "SFL2", 30, departure(geo, "30", 60.0, 30.0)),
        (
            0xA10003,
            "SFL3",
            120,
            arrival(geo, "19L", 20.0, 45.0, 12_000.0),
        ),
        (0xA10004, "SFL4", 400, departure(geo, "19L", 60.0, 30.0)),
        (
            0xA10005,
            "SFL5",
            300,
            arrival(geo, "19C", 330.0, 45.0, 12_500.0),
        ),
        (
            0xA10006,
            "NWF1",
            900,
            arrival(geo, "30", 150.0, 45.0, 12_000.0),
        ),
        (0xA10007, "NWF2", 1450, departure(geo, "30", 60.0, 0.0)),
        (
            0xA10008,
            "NWF3",
            1150,
            arrival(geo, "30", 170.0, 45.0, 12_000.0),
        ),
        (0xA10009, "NWF4", 2150, departure(geo, "30", 60.0, 0.0)),
        (
            0xA1000A,
            "NWF5",
            1500,
            arrival(geo, "30", 130.0, 45.0, 12_500.0),
        ),
    ];
    scene
        .into_iter()
        .map(|(icao24, callsign, start_s, path)| flight(icao24, callsign, start_s, path))
        .collect()
}

/// An arrival for Washington National: from `from_nm` out on bearing `from_deg`, over `over`
/// at `over_ft` (descending slowly, as National's arrivals do over IAD), then down to
/// National's runway 19 from the north.
fn to_national(
    geo: &Surveillance,
    from_deg: f64,
    from_nm: f64,
    from_ft: f64,
    over: LatLon,
    over_ft: f64,
) -> Vec<Waypoint> {
    let final_fix = destination(DCA, 0.0, 10.0);
    vec![
        wp(
            destination(geo.reference, from_deg, from_nm),
            from_ft,
            280.0,
            false,
        ),
        wp(over, over_ft, 260.0, false),
        wp(final_fix, 3_000.0, 180.0, false),
        wp(DCA, 20.0, 130.0, true),
        wp(destination(DCA, 180.0, 0.5), 20.0, 30.0, true),
    ]
}

/// A busy period for benchmarks: arrivals from random bearings to the active arrival ends,
/// departures from the terminal to the active departure ends, and overflights, at the given
/// hourly rates, drawn from `seed`.
pub fn busy_traffic(
    geo: &Surveillance,
    arrival_ends: &[String],
    departure_ends: &[String],
    start_ms: i64,
    hours: f64,
    per_hour: [f64; 3],
    seed: u64,
) -> Vec<Flight> {
    use rand::Rng;
    let mut rng = rosa_core::rng::seeded(seed);
    let span_s = hours * 3600.0;
    let mut flights = Vec::new();
    let mut next_address = 0xB00000u32;
    for (kind, rate) in per_hour.iter().enumerate() {
        let count = (rate * hours).round() as usize;
        for _ in 0..count {
            let start_s = rng.random_range(0.0..span_s);
            let path = match kind {
                0 => {
                    let end = &arrival_ends[rng.random_range(0..arrival_ends.len())];
                    let from = rng.random_range(0.0..360.0);
                    arrival(geo, end, from, 45.0, rng.random_range(10_000.0..15_000.0))
                }
                1 => {
                    let end = &departure_ends[rng.random_range(0..departure_ends.len())];
                    departure(
                        geo,
                        end,
                        rng.random_range(60.0..600.0),
                        rng.random_range(0.0..180.0),
                    )
                }
                _ => {
                    let course: f64 = rng.random_range(0.0..360.0);
                    let offset = rng.random_range(-30.0..30.0);
                    let centre = destination(geo.reference, course + 90.0, offset);
                    straight(
                        destination(centre, course + 180.0, 60.0),
                        destination(centre, course, 60.0),
                        rng.random_range(25_000.0..41_000.0),
                        rng.random_range(400.0..500.0),
                    )
                }
            };
            flights.push(Flight {
                icao24: next_address,
                callsign: format!("TST{}", next_address & 0xFFFF),
                icao_type: Some("B738".into()),
                start_ms: start_ms + (start_s * 1000.0) as i64,
                path,
                silent_after_s: None,
            });
            next_address += 1;
        }
    }
    flights
}

/// JSON-lines records (as [`jsonl_lines`] writes them) as snapshots, one document per line,
/// the way a receiver's picture is polled: at each snapshot time every aircraft heard in
/// the last minute with its last report and that report's age. Snapshots are taken every
/// `period_ms`, or with `None` at every report time (so no report is lost between two).
pub fn snapshot_lines(
    records: &[String],
    format: FeedFormat,
    period_ms: Option<i64>,
) -> Vec<String> {
    use serde_json::{Value, json};
    let records: Vec<Value> = records
        .iter()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let time = |r: &Value| (r["time"].as_f64().unwrap_or(0.0) * 1000.0).round() as i64;
    let mut last: std::collections::BTreeMap<String, Value> = Default::default();
    let mut out = Vec::new();
    let mut i = 0;
    let mut next_ms = records.first().map_or(0, time);
    while i < records.len() {
        let now_ms = match period_ms {
            Some(_) => next_ms,
            None => time(&records[i]),
        };
        while i < records.len() && time(&records[i]) <= now_ms {
            let key = records[i]["icao24"].as_str().unwrap_or("").to_owned();
            last.insert(key, records[i].clone());
            i += 1;
        }
        next_ms = now_ms + period_ms.unwrap_or(0).max(1);
        last.retain(|_, r| now_ms - time(r) <= 60_000);
        let now = now_ms as f64 / 1000.0;
        let age = |r: &Value| (now_ms - time(r)) as f64 / 1000.0;
        let callsign = |r: &Value| format!("{:<8}", r["callsign"].as_str().unwrap_or(""));
        let doc = match format {
            FeedFormat::Opensky => {
                let per = |v: &Value, per: f64| v.as_f64().map(|x| x / per);
                let states: Vec<Value> = last
                    .values()
                    .map(|r| {
                        json!([
                            r["icao24"],
                            callsign(r),
                            "United States",
                            r["time"],
                            now,
                            r["lon"],
                            r["lat"],
                            per(&r["altitude_ft"], 3.280_839_895),
                            r["on_ground"],
                            per(&r["ground_speed_kt"], 1.943_844_492),
                            r["track_deg"],
                            per(&r["vertical_rate_fpm"], 196.850_393_7),
                            null,
                            null,
                            null,
                            false,
                            0
                        ])
                    })
                    .collect();
                json!({"time": now, "states": states})
            }
            _ => {
                let aircraft: Vec<Value> = last
                    .values()
                    .map(|r| {
                        let altitude = if r["on_ground"] == json!(true) {
                            json!("ground")
                        } else {
                            r["altitude_ft"].clone()
                        };
                        json!({
                            "hex": r["icao24"], "type": "adsb_icao", "flight": callsign(r),
                            "alt_baro": altitude, "gs": r["ground_speed_kt"],
                            "track": r["track_deg"], "baro_rate": r["vertical_rate_fpm"],
                            "lat": r["lat"], "lon": r["lon"], "seen_pos": age(r),
                            "seen": age(r), "t": r["icao_type"],
                        })
                    })
                    .collect();
                json!({"now": now, "aircraft": aircraft})
            }
        };
        out.push(doc.to_string());
    }
    out
}
