//! One aircraft's track: what its reports say, merged (empty fields mean "not in this
//! message"), with a short history of positions and altitudes for what a feed does not send
//! (a course, a climb rate, a speed derived from the positions).

use rosa_core::airport::surveillance::{LatLon, bearing_deg, distance_nm};

use super::Announced;
use crate::adapters::Observation;
use crate::adapters::movement::FinalFix;

#[derive(Debug, Clone, Default)]
/// What the tracker knows of one aircraft.
pub(super) struct Track {
    pub(super) callsign: Option<String>,
    pub(super) icao_type: Option<String>,
    pub(super) last_seen_ms: i64,
    pub(super) position: Option<(LatLon, i64)>,
    /// Recent positions, for the course when the feed gives none.
    pub(super) positions: History<LatLon>,
    pub(super) distance_nm: Option<f64>,
    pub(super) altitude: Option<(f64, i64)>,
    /// Recent altitudes, for descent when the feed gives no vertical rate.
    pub(super) altitudes: History<f64>,
    pub(super) ground_speed_kt: Option<f64>,
    pub(super) track_deg: Option<f64>,
    /// When the feed last gave the speed and the course (not derived from positions).
    pub(super) speed_ms: i64,
    pub(super) track_ms: i64,
    pub(super) vertical_rate: Option<(f64, i64)>,
    pub(super) on_ground: Option<bool>,
    /// When the track was first seen airborne inside the ring (its system arrival).
    pub(super) inside_ring_since: Option<i64>,
    pub(super) crossing_counted: bool,
    pub(super) elsewhere_counted: bool,
    pub(super) deferred_counted: bool,
    pub(super) neighbour_counted: bool,
    pub(super) plan_counted: bool,
    /// Airborne at the last assessment (None: not known yet).
    pub(super) was_airborne: Option<bool>,
    /// The last position on the ground (where a take-off roll ends).
    pub(super) ground_fix: Option<LatLon>,
    /// The last position in the air (where a landing flare ends).
    pub(super) air_fix: Option<LatLon>,
    pub(super) no_runway_counted: bool,
    pub(super) landed_ms: Option<i64>,
    /// The last position on a runway end's final approach (cleared off it).
    pub(super) final_fix: Option<FinalFix>,
    pub(super) flight: Option<Announced>,
    /// The flight has used the runway; nothing more to say about it.
    pub(super) done: bool,
    /// When it was last seen going around (its next approach is a new one).
    pub(super) went_around_ms: Option<i64>,
}

/// A speed or course the feed has not sent for this long is derived from the positions of
/// the last `DERIVED_OVER_MS` or more.
const FEED_VALUE_STALE_MS: i64 = 10_000;
const DERIVED_OVER_MS: i64 = 8_000;

impl Track {
    /// Climb rate in ft/min (negative: descending): the feed's, else from the altitudes.
    pub(super) fn climb_fpm(&self) -> f64 {
        if let Some((rate, _)) = self.vertical_rate {
            return rate;
        }
        match self.altitude {
            Some((now_ft, now)) => self
                .altitudes
                .aged(now, 10_000)
                .map_or(0.0, |(before, at)| {
                    (now_ft - before) / ((now - at) as f64 / 60_000.0)
                }),
            None => 0.0,
        }
    }

    pub(super) fn descending(&self) -> bool {
        if let Some((rate, _)) = self.vertical_rate {
            return rate <= -200.0;
        }
        match self.altitude {
            Some((now_ft, now)) => self
                .altitudes
                .aged(now, 20_000)
                .is_some_and(|(before, _)| now_ft < before - 100.0),
            None => false,
        }
    }

    /// Course over ground: the feed's, else from two positions at least 5 s apart.
    pub(super) fn course(&self) -> Option<f64> {
        self.track_deg.or_else(|| {
            let (b, now) = self.position?;
            let (a, _) = self.positions.aged(now, 5_000)?;
            (distance_nm(a, b) > 0.02).then(|| bearing_deg(a, b))
        })
    }
}

/// Recent samples of a value, thinned to one every 2 s, at most a minute or so back.
#[derive(Debug, Clone)]
pub(super) struct History<T: Copy> {
    samples: std::collections::VecDeque<(T, i64)>,
}

impl<T: Copy> Default for History<T> {
    fn default() -> Self {
        History {
            samples: Default::default(),
        }
    }
}

impl<T: Copy> History<T> {
    const SPACING_MS: i64 = 2_000;
    const KEEP: usize = 40;

    pub(super) fn push(&mut self, value: T, at: i64) {
        if self
            .samples
            .back()
            .is_some_and(|(_, last)| at - last < Self::SPACING_MS)
        {
            return;
        }
        if self.samples.len() == Self::KEEP {
            self.samples.pop_front();
        }
        self.samples.push_back((value, at));
    }

    /// The newest sample at least `min_age_ms` older than `now`.
    pub(super) fn aged(&self, now: i64, min_age_ms: i64) -> Option<(T, i64)> {
        self.samples
            .iter()
            .rev()
            .find(|(_, at)| now - at >= min_age_ms)
            .copied()
    }
}

/// Folds an observation into a track.
pub(super) fn merge(t: &mut Track, o: &Observation, reference: LatLon, ring_nm: f64) {
    let now = o.time_ms;
    t.last_seen_ms = t.last_seen_ms.max(now);
    if o.callsign.is_some() {
        t.callsign.clone_from(&o.callsign);
    }
    if o.icao_type.is_some() {
        t.icao_type.clone_from(&o.icao_type);
    }
    if let Some(a) = o.altitude_ft {
        t.altitude = Some((a, now));
        t.altitudes.push(a, now);
    }
    if o.ground_speed_kt.is_some() {
        t.ground_speed_kt = o.ground_speed_kt;
        t.speed_ms = now;
    }
    if o.track_deg.is_some() {
        t.track_deg = o.track_deg;
        t.track_ms = now;
    }
    if let Some(v) = o.vertical_rate_fpm {
        t.vertical_rate = Some((v, now));
    }
    if o.on_ground.is_some() {
        t.on_ground = o.on_ground;
    }
    if let (Some(lat), Some(lon)) = (o.lat, o.lon) {
        let p = LatLon { lat, lon };
        let d = distance_nm(p, reference);
        let before = t.position.zip(t.distance_nm);
        match o.on_ground.or(t.on_ground) {
            Some(true) => t.ground_fix = Some(p),
            Some(false) => t.air_fix = Some(p),
            None => {}
        }
        t.position = Some((p, now));
        t.positions.push(p, now);
        t.distance_nm = Some(d);
        // Feeds that stop sending velocity (OpenSky on the ground): from the positions.
        if let Some((a, at)) = t.positions.aged(now, DERIVED_OVER_MS) {
            let hours = (now - at) as f64 / 3_600_000.0;
            let moved = distance_nm(a, p);
            if now - t.speed_ms > FEED_VALUE_STALE_MS {
                t.ground_speed_kt = Some(moved / hours);
            }
            if now - t.track_ms > FEED_VALUE_STALE_MS && moved > 0.02 {
                t.track_deg = Some(bearing_deg(a, p));
            }
        }
        if d > ring_nm {
            t.inside_ring_since = None;
        } else if t.inside_ring_since.is_none() && t.on_ground != Some(true) {
            // Crossed since the last position: interpolate the crossing time.
            t.inside_ring_since = Some(match before {
                Some(((_, t0), d0)) if d0 > ring_nm && d0 > d => {
                    t0 + ((now - t0) as f64 * (d0 - ring_nm) / (d0 - d)).round() as i64
                }
                _ => now,
            });
        }
    }
}
