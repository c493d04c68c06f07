//! Departures: a ground track at the airport that starts to taxi (or reaches a holding area)
//! is announced, its take-off estimated from the taxi still to go, and followed until it
//! takes off.

use super::{Estimate, TrackEvent, Tracker};
use crate::adapters::DepartureTrigger;
use rosa_core::airport::surveillance::{LatLon, RunwayEndGeo, distance_nm};
use rosa_core::model::Operation;

impl Tracker {
    pub(super) fn consider_departure(
        &mut self,
        icao24: u32,
        now: i64,
        position: LatLon,
        distance: f64,
        events: &mut Vec<TrackEvent>,
    ) {
        let track = &self.tracks[&icao24];
        if distance > self.geo.airport_radius_nm {
            if !track.elsewhere_counted {
                self.tracks
                    .get_mut(&icao24)
                    .expect("tracked")
                    .elsewhere_counted = true;
                self.stats.ground_elsewhere_ignored += 1;
            }
            return;
        }
        let turnaround_ms = (self.config.turnaround_s * 1000.0) as i64;
        if track.landed_ms.is_some_and(|l| now - l < turnaround_ms) {
            return;
        }
        let speed = track.ground_speed_kt.unwrap_or(0.0);
        if speed > self.config.max_taxi_kts {
            return;
        }
        let Some((_, end_nm)) = self.nearest_departure_end(position) else {
            self.no_active_runway(icao24);
            return;
        };
        let at_holding = end_nm <= self.geo.holding_radius_nm;
        let taxiing = speed >= self.config.taxi_start_kts;
        let (holding_ms, trigger) = match self.config.departure_trigger {
            _ if at_holding => (now, true),
            DepartureTrigger::TaxiStart if taxiing => (now + self.taxi_ms(end_nm), true),
            _ => (now, false),
        };
        if !trigger {
            return;
        }
        let target = holding_ms + self.holding_to_roll_ms;
        self.announce(
            icao24,
            now,
            Operation::Departure,
            holding_ms,
            Estimate::at(target),
            at_holding,
            events,
        );
    }

    pub(super) fn follow_departure(
        &mut self,
        icao24: u32,
        now: i64,
        position: LatLon,
        airborne: Option<bool>,
        events: &mut Vec<TrackEvent>,
    ) {
        if airborne == Some(true) {
            let flight_id = self.tracks[&icao24]
                .flight
                .as_ref()
                .map(|f| f.flight_id.clone());
            self.movement(icao24, now, Operation::Departure, flight_id, events);
            let track = self.tracks.get_mut(&icao24).expect("tracked");
            track.done = true;
            // Its next flight starts when it leaves the terminal area.
            track.landed_ms = None;
            self.stats.took_off += 1;
            return;
        }
        let Some((_, end_nm)) = self.nearest_departure_end(position) else {
            return;
        };
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        let flight = track.flight.as_mut().expect("announced");
        if flight.at_holding {
            return;
        }
        let speed = track.ground_speed_kt.unwrap_or(0.0);
        if speed > self.config.max_taxi_kts {
            return; // rolling: it takes off next
        }
        let holding_ms = if end_nm <= self.geo.holding_radius_nm {
            flight.at_holding = true;
            now
        } else {
            now + self.taxi_ms(end_nm)
        };
        let estimate = holding_ms + self.holding_to_roll_ms;
        self.maybe_update(icao24, now, Estimate::at(estimate), events);
    }

    /// The nearest active departure end and its distance; None when the runway
    /// configuration has no departure runway.
    pub(super) fn nearest_departure_end(&self, p: LatLon) -> Option<(&RunwayEndGeo, f64)> {
        self.departure_ends
            .iter()
            .map(|e| (e, distance_nm(p, e.threshold)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    pub(super) fn taxi_ms(&self, straight_nm: f64) -> i64 {
        let nm = (straight_nm - self.geo.holding_radius_nm).max(0.0) * self.geo.taxi_route_factor;
        (nm / self.taxi_kts * 3_600_000.0).round() as i64
    }

    /// Counts, once per track, a flight no active runway can take.
    pub(super) fn no_active_runway(&mut self, icao24: u32) {
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        if !track.no_runway_counted {
            track.no_runway_counted = true;
            self.stats.no_active_runway_ignored += 1;
        }
    }
}
