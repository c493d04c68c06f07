//! The airport's geography as the surveillance adapters see it: where the airport is, the
//! terminal-area ring arrivals cross, where each runway end's threshold lies, the holding
//! areas, and which ICAO aircraft types belong to which wake class.

use std::collections::BTreeMap;

use super::raw::{RawSurveillance, RawWake};
use super::{Checker, ConfigError, PhysicalRunway};
use crate::model::{ClassSet, WakeClass};

/// A position in degrees (WGS-84 latitude, longitude).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    pub lat: f64,
    pub lon: f64,
}

/// A runway end as seen from the air: its threshold and the direction it is landed on or
/// taken off from (true course, degrees).
#[derive(Debug, Clone, PartialEq)]
pub struct RunwayEndGeo {
    pub id: String,
    pub threshold: LatLon,
    pub course_deg: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Surveillance {
    pub reference: LatLon,
    pub elevation_ft: f64,
    /// Arrivals are announced when they cross this circle around the reference point.
    pub terminal_ring_nm: f64,
    /// Ground tracks farther than this from the reference point are at another airport.
    pub airport_radius_nm: f64,
    /// Above this altitude a track crossing the ring is an overflight.
    pub max_arrival_altitude_ft: f64,
    /// How far a track's course may point off the airport and still count as inbound.
    pub inbound_tolerance_deg: f64,
    /// The final-approach gate on the extended centre line, this far from the threshold.
    pub final_gate_nm: f64,
    /// A departure's holding area: this close to its runway end's threshold.
    pub holding_radius_nm: f64,
    /// Taxi distance ÷ straight-line distance, for estimates made at the start of taxi.
    pub taxi_route_factor: f64,
    pub ends: Vec<RunwayEndGeo>,
}

impl Surveillance {
    pub fn end(&self, id: &str) -> Option<&RunwayEndGeo> {
        self.ends.iter().find(|e| e.id == id)
    }
}

/// Initial true course from `a` to `b`, degrees in [0, 360).
pub fn bearing_deg(a: LatLon, b: LatLon) -> f64 {
    let (p1, p2) = (a.lat.to_radians(), b.lat.to_radians());
    let dl = (b.lon - a.lon).to_radians();
    let y = dl.sin() * p2.cos();
    let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
    y.atan2(x).to_degrees().rem_euclid(360.0)
}

/// Earth radius in nautical miles (mean radius 6371.0088 km).
pub const EARTH_RADIUS_NM: f64 = 6371.0088 / 1.852;

/// Great-circle distance, nautical miles (haversine).
pub fn distance_nm(a: LatLon, b: LatLon) -> f64 {
    let (p1, p2) = (a.lat.to_radians(), b.lat.to_radians());
    let dp = p2 - p1;
    let dl = (b.lon - a.lon).to_radians();
    let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_NM * h.sqrt().min(1.0).asin()
}

/// The point `distance_nm` from `from` along true course `course_deg`.
pub fn destination(from: LatLon, course_deg: f64, distance_nm: f64) -> LatLon {
    let d = distance_nm / EARTH_RADIUS_NM;
    let c = course_deg.to_radians();
    let p1 = from.lat.to_radians();
    let l1 = from.lon.to_radians();
    let p2 = (p1.sin() * d.cos() + p1.cos() * d.sin() * c.cos()).asin();
    let l2 = l1 + (c.sin() * d.sin() * p1.cos()).atan2(d.cos() - p1.sin() * p2.sin());
    LatLon {
        lat: p2.to_degrees(),
        lon: (l2.to_degrees() + 540.0).rem_euclid(360.0) - 180.0,
    }
}

/// Smallest angle between two courses, degrees in [0, 180].
pub fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn position(c: &Checker, key: &str, v: [f64; 2]) -> Result<LatLon, ConfigError> {
    let [lat, lon] = v;
    if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
        return c.fail(key, format!("a latitude in [-90, 90] first, found {lat}"));
    }
    if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
        return c.fail(
            key,
            format!("a longitude in [-180, 180] second, found {lon}"),
        );
    }
    Ok(LatLon { lat, lon })
}

pub(super) fn validate(
    c: &Checker,
    raw: &RawSurveillance,
    runways: &[PhysicalRunway],
) -> Result<Surveillance, ConfigError> {
    let key = |k: &str| format!("surveillance.{k}");
    let reference = position(c, &key("reference"), raw.reference)?;
    let positive = |k: &str, v: f64| c.positive(&key(k), v);
    let mut thresholds = BTreeMap::new();
    for (id, v) in &raw.thresholds {
        if !runways.iter().any(|r| r.ends.iter().any(|e| &e.id == id)) {
            return c.fail(
                key(&format!("thresholds.{id}")),
                "a runway end listed under [[runway]]",
            );
        }
        thresholds.insert(
            id.clone(),
            position(c, &key(&format!("thresholds.{id}")), *v)?,
        );
    }
    let mut ends = Vec::new();
    for runway in runways {
        for (i, end) in runway.ends.iter().enumerate() {
            let Some(&here) = thresholds.get(&end.id) else {
                return c.fail(
                    key(&format!("thresholds.{}", end.id)),
                    "a threshold position",
                );
            };
            // Landing or taking off on an end means moving towards the other end.
            let other = &runway.ends[1 - i.min(1)];
            let Some(&there) = thresholds.get(&other.id).filter(|_| runway.ends.len() == 2) else {
                return c.fail(
                    key(&format!("thresholds.{}", other.id)),
                    "a threshold position for the runway's other end",
                );
            };
            if distance_nm(here, there) < 0.1 {
                return c.fail(
                    key(&format!("thresholds.{}", end.id)),
                    format!("a threshold at least 0.1 NM from {}'s", other.id),
                );
            }
            ends.push(RunwayEndGeo {
                id: end.id.clone(),
                threshold: here,
                course_deg: bearing_deg(here, there),
            });
        }
    }
    let factor = positive("taxi_route_factor", raw.taxi_route_factor)?;
    if factor < 1.0 {
        return c.fail(key("taxi_route_factor"), format!("≥ 1, found {factor}"));
    }
    if !raw.elevation_ft.is_finite() {
        return c.fail(key("elevation_ft"), "a finite altitude in feet");
    }
    let tolerance = positive("inbound_tolerance_deg", raw.inbound_tolerance_deg)?;
    if tolerance > 90.0 {
        return c.fail(
            key("inbound_tolerance_deg"),
            format!("at most 90, found {tolerance}"),
        );
    }
    Ok(Surveillance {
        reference,
        elevation_ft: raw.elevation_ft,
        terminal_ring_nm: positive("terminal_ring_nm", raw.terminal_ring_nm)?,
        airport_radius_nm: positive("airport_radius_nm", raw.airport_radius_nm)?,
        max_arrival_altitude_ft: positive("max_arrival_altitude_ft", raw.max_arrival_altitude_ft)?,
        inbound_tolerance_deg: tolerance,
        final_gate_nm: positive("final_gate_nm", raw.final_gate_nm)?,
        holding_radius_nm: positive("holding_radius_nm", raw.holding_radius_nm)?,
        taxi_route_factor: factor,
        ends,
    })
}

/// `[wake.types]`: type designator (upper case) → class; a type may be listed once.
pub(super) fn type_classes(
    c: &Checker,
    raw: &RawWake,
    classes: &ClassSet,
) -> Result<BTreeMap<String, WakeClass>, ConfigError> {
    let mut map = BTreeMap::new();
    for (class_name, types) in &raw.types {
        let Some(class) = classes
            .lookup(class_name)
            .filter(|k| classes.name(*k) == class_name.as_str())
        else {
            return c.fail(
                format!("wake.types.{class_name}"),
                format!("a class among {}", classes.names().join(", ")),
            );
        };
        for t in types {
            let designator = t.trim().to_ascii_uppercase();
            if designator.is_empty() || designator.len() > 4 {
                return c.fail(
                    format!("wake.types.{class_name}"),
                    format!("ICAO type designators of 1-4 characters, found \"{t}\""),
                );
            }
            if let Some(previous) = map.insert(designator.clone(), class) {
                return c.fail(
                    format!("wake.types.{class_name}"),
                    format!(
                        "each type once: {designator} is also listed under {}",
                        classes.name(previous)
                    ),
                );
            }
        }
    }
    Ok(map)
}
