//! Calibration from a recorded feed (`rosa calibrate FEED`): what an airport's own traffic
//! shows of the speeds its arrivals fly and the time its departures take to taxi, so a new
//! airport gets its estimates from a day of its own traffic instead of nominal values.
//!
//! The feed runs through the tracker as in a live run. For every landing it tells (on the
//! runway, or from a track that ended on final), the aircraft's reports before it give ground
//! speed against the distance it still flew to the threshold; the median per approach
//! segment of the airport's geometry is that segment's speed, the median over the last half
//! mile its final-approach speed. For every take-off of an aircraft seen taxiing, the time from
//! the start of its taxi to lift-off against its straight-line distance to the runway end
//! gives the taxi route factor that the tracker's taxi estimate (at the airport's taxi
//! speed) needs to match it.

use std::collections::{HashMap, VecDeque};

use serde::Serialize;

use super::aircraft_db::AircraftDb;
use super::tracker::{TrackEvent, Tracker};
use super::{AdapterSettings, Observation, SetupError};
use rosa_bus::messages::OperationKind;
use rosa_core::airport::surveillance::{LatLon, distance_nm};
use rosa_core::airport::{Airport, Segment};

/// Reports kept per aircraft: one every `SPACING_MS`, for `KEEP_MS`.
const SPACING_MS: i64 = 2_000;
const KEEP_MS: i64 = 45 * 60_000;
/// The final-approach speed is the median over this last part of the approach.
const OVER_THRESHOLD_NM: f64 = 0.5;

#[derive(Debug, Clone, Copy)]
struct Report {
    time_ms: i64,
    at: LatLon,
    speed_kt: Option<f64>,
    on_ground: Option<bool>,
}

/// The median ground speed flown over one approach segment.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SegmentSpeed {
    /// The segment's key in the airport file (`speeds.transit_kts`).
    pub segment: String,
    /// From and to this far from the threshold (NM).
    pub from_nm: f64,
    pub to_nm: f64,
    pub median_kt: Option<f64>,
    pub samples: usize,
    /// The airport file's value for its default class, for comparison.
    pub configured_kt: f64,
}

/// What the feed says of taxiing.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TaxiFit {
    pub samples: usize,
    /// Median time from the start of taxi to lift-off.
    pub median_taxi_s: f64,
    /// The factor on the straight-line distance that makes the tracker's estimate (at the
    /// airport's taxi speed, plus the holding-to-roll leg) match the median departure, the
    /// queue at the runway included (estimates then centre on the real take-offs; with the
    /// unimpeded factor they came out two minutes early at Orly, and so did the plan).
    pub taxi_route_factor: f64,
    /// The unimpeded taxi's factor: the 20th percentile of the departures', as Eurocontrol's
    /// performance review takes unimpeded taxi-out times (the median less this is the
    /// airport's typical queue).
    pub unimpeded_factor: f64,
    pub configured_factor: f64,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CalibrationReport {
    pub airport: String,
    pub observations: u64,
    pub landings: usize,
    pub takeoffs: usize,
    pub approach: Vec<SegmentSpeed>,
    /// Median ground speed over the last half mile before the threshold.
    pub final_approach_kt: Option<f64>,
    pub configured_final_approach_kt: f64,
    pub taxi: Option<TaxiFit>,
}

impl CalibrationReport {
    /// The fitted values as airport-file lines to paste (every class gets the fitted speed:
    /// a feed without types cannot tell them apart).
    pub fn toml(&self, classes: usize) -> String {
        let row = |v: f64| {
            let one = format!("{:.0}", v);
            vec![one; classes].join(", ")
        };
        let mut out = String::from("[speeds.transit_kts]\n");
        for s in &self.approach {
            if let Some(v) = s.median_kt {
                out += &format!("{} = [{}]\n", s.segment, row(v));
            }
        }
        if let Some(v) = self.final_approach_kt {
            out += &format!("\n[speeds.final_approach_kts]\narrival = [{}]\n", row(v));
        }
        if let Some(t) = &self.taxi {
            out += &format!(
                "\n[surveillance]\ntaxi_route_factor = {:.2}\n",
                t.taxi_route_factor
            );
        }
        out
    }
}

/// Runs a feed through the tracker and keeps what calibrates the airport.
pub struct Calibrator {
    tracker: Tracker,
    airport: Airport,
    reports: HashMap<u32, VecDeque<Report>>,
    /// (distance still flown to the threshold, ground speed) of every landing's reports.
    speeds: Vec<(f64, f64)>,
    /// (straight-line distance to the runway end at taxi start, taxi start to lift-off s).
    taxis: Vec<(f64, f64)>,
    landings: usize,
    takeoffs: usize,
    observations: u64,
    events: Vec<TrackEvent>,
}

impl Calibrator {
    pub fn new(config: AdapterSettings, airport: &Airport) -> Result<Calibrator, SetupError> {
        Ok(Calibrator {
            tracker: Tracker::new(config, airport, AircraftDb::default(), "calibrate")?,
            airport: airport.clone(),
            reports: HashMap::new(),
            speeds: Vec::new(),
            taxis: Vec::new(),
            landings: 0,
            takeoffs: 0,
            observations: 0,
            events: Vec::new(),
        })
    }

    pub fn observe(&mut self, o: &Observation) {
        self.observations += 1;
        if let (Some(lat), Some(lon)) = (o.lat, o.lon) {
            let kept = self.reports.entry(o.icao24).or_default();
            if kept
                .back()
                .is_none_or(|r| o.time_ms - r.time_ms >= SPACING_MS)
            {
                let at = LatLon { lat, lon };
                // Without a speed (OpenSky on the ground), the speed since a report 8 s back.
                let derived = || {
                    let before = kept.iter().rev().find(|r| o.time_ms - r.time_ms >= 8_000)?;
                    let hours = (o.time_ms - before.time_ms) as f64 / 3_600_000.0;
                    Some(distance_nm(before.at, at) / hours)
                };
                let speed_kt = o.ground_speed_kt.or_else(derived);
                kept.push_back(Report {
                    time_ms: o.time_ms,
                    at,
                    speed_kt,
                    on_ground: o.on_ground,
                });
                while kept
                    .front()
                    .is_some_and(|r| o.time_ms - r.time_ms > KEEP_MS)
                {
                    kept.pop_front();
                }
            }
        }
        self.tracker.observe(o, &mut self.events);
        self.take_events();
    }

    /// The feed ended: tracks still open are swept as at the lost timeout.
    pub fn finish(mut self) -> CalibrationReport {
        if let Some(now) = self.tracker.now_ms() {
            self.tracker
                .advance_clock(now + 3_600_000, &mut self.events);
            self.take_events();
        }
        self.report()
    }

    fn take_events(&mut self) {
        for e in std::mem::take(&mut self.events) {
            let TrackEvent::Movement(m) = e else { continue };
            let (Some(end), Ok(icao24)) = (
                m.runway.as_deref(),
                u32::from_str_radix(m.icao24.trim_start_matches('~'), 16),
            ) else {
                continue;
            };
            let Some(geo) = self
                .airport
                .surveillance()
                .and_then(|g| g.end(end))
                .cloned()
            else {
                continue;
            };
            let reports: Vec<Report> = self
                .reports
                .get(&icao24)
                .map(|r| {
                    r.iter()
                        .copied()
                        .filter(|r| r.time_ms <= m.time_ms)
                        .collect()
                })
                .unwrap_or_default();
            match m.operation {
                OperationKind::Arrival => {
                    self.landings += 1;
                    // Distance still flown, summed back from the threshold.
                    let mut to_go = 0.0;
                    let mut next = geo.landing;
                    for r in reports.iter().rev() {
                        if r.on_ground == Some(true) {
                            continue;
                        }
                        to_go += distance_nm(r.at, next);
                        next = r.at;
                        if let Some(v) = r.speed_kt.filter(|v| *v > 40.0) {
                            self.speeds.push((to_go, v));
                        }
                    }
                }
                OperationKind::Departure => {
                    self.takeoffs += 1;
                    // The taxi as the tracker sees it start: in the last stretch on the ground
                    // before the roll (gaps in coverage of up to three minutes allowed), the
                    // first report moving at taxi speed (stops at the holding point later on
                    // are part of the taxi).
                    let taxi_start_kts = 5.0;
                    let mut ground: Vec<&Report> = Vec::new();
                    for r in reports.iter().rev() {
                        let gap = ground.last().map_or(0, |g| g.time_ms - r.time_ms);
                        if (r.on_ground != Some(true) && !ground.is_empty()) || gap > 180_000 {
                            break;
                        }
                        if r.on_ground == Some(true) {
                            ground.push(r);
                        }
                    }
                    let Some(start) = ground
                        .iter()
                        .rev()
                        .find(|r| r.speed_kt.is_some_and(|v| v >= taxi_start_kts))
                    else {
                        continue;
                    };
                    let taxi_s = (m.time_ms - start.time_ms) as f64 / 1000.0;
                    if taxi_s > 0.0 {
                        self.taxis
                            .push((distance_nm(start.at, geo.threshold), taxi_s));
                    }
                }
            }
        }
    }

    fn report(&self) -> CalibrationReport {
        let class = self.airport.default_class();
        let mut approach = Vec::new();
        let mut out = 0.0;
        for segment in Segment::APPROACH.iter().rev() {
            let length = self.airport.segment_nm(*segment);
            let (from, to) = (out, out + length);
            let mut in_band: Vec<f64> = self
                .speeds
                .iter()
                .filter(|(d, _)| *d >= from && *d < to)
                .map(|(_, v)| *v)
                .collect();
            approach.push(SegmentSpeed {
                segment: segment.key().to_owned(),
                from_nm: from,
                to_nm: to,
                median_kt: median(&mut in_band),
                samples: in_band.len(),
                configured_kt: self.airport.transit_kts(*segment, class),
            });
            out = to;
        }
        let mut over: Vec<f64> = self
            .speeds
            .iter()
            .filter(|(d, _)| *d < OVER_THRESHOLD_NM)
            .map(|(_, v)| *v)
            .collect();
        let geo = self.airport.surveillance();
        let taxi = geo.filter(|_| !self.taxis.is_empty()).map(|geo| {
            let v = self.airport.taxi_speed_kts();
            let roll_s = self.airport.holding_to_roll_s();
            let mut factors: Vec<f64> = self
                .taxis
                .iter()
                .filter(|(d, _)| *d > geo.holding_radius_nm)
                .map(|(d, t)| {
                    ((t - roll_s).max(0.0) / 3600.0 * v / (d - geo.holding_radius_nm)).max(1.0)
                })
                .collect();
            let mut times: Vec<f64> = self.taxis.iter().map(|(_, t)| *t).collect();
            TaxiFit {
                samples: self.taxis.len(),
                median_taxi_s: median(&mut times).unwrap_or(0.0),
                taxi_route_factor: median(&mut factors).unwrap_or(geo.taxi_route_factor),
                unimpeded_factor: percentile(&mut factors, UNIMPEDED_PERCENTILE)
                    .unwrap_or(geo.taxi_route_factor),
                configured_factor: geo.taxi_route_factor,
            }
        });
        CalibrationReport {
            airport: self.airport.icao().to_owned(),
            observations: self.observations,
            landings: self.landings,
            takeoffs: self.takeoffs,
            approach,
            final_approach_kt: median(&mut over),
            configured_final_approach_kt: self.airport.final_approach_kts()
                [rosa_core::model::Operation::Arrival.index()][class.index()],
            taxi,
        }
    }
}

/// The share of departures at or below the unimpeded taxi time.
const UNIMPEDED_PERCENTILE: f64 = 0.2;

/// The `p` quantile (nearest rank) of `v`, to a tenth.
fn percentile(v: &mut [f64], p: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some((v[rank - 1] * 10.0).round() / 10.0)
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let m = if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    };
    Some((m * 10.0).round() / 10.0)
}
