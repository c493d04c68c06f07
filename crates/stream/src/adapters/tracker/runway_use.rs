//! Landings and take-offs: published with the runway end used, whether seen on the runway or
//! told from the air (a track that ends on short final, one that starts climbing out).

use super::{TrackEvent, Tracker};
use crate::adapters::movement::{climbing_out, on_final, runway_at};
use rosa_bus::messages::{Disruption, DisruptionEvent, Header, OperationKind, RunwayMovement};
use rosa_core::model::Operation;

/// An announced arrival on its final approach that climbs at least this fast, still this
/// low, goes around (a stabilised approach descends at some 700–800 ft/min).
const GO_AROUND_CLIMB_FPM: f64 = 500.0;
const GO_AROUND_MAX_HEIGHT_FT: f64 = 3000.0;

impl Tracker {
    /// Keeps the track's position on a final approach; tells a take-off from a track that
    /// starts climbing out of a runway. True when that take-off ended the flight.
    pub(super) fn runway_use_from_the_air(
        &mut self,
        icao24: u32,
        t: i64,
        fresh: bool,
        events: &mut Vec<TrackEvent>,
    ) -> bool {
        let track = &self.tracks[&icao24];
        let (Some((p, _)), Some((altitude, _)), Some(course)) =
            (track.position, track.altitude, track.course())
        else {
            return false;
        };
        let height = self.datum.height_ft(altitude, self.geo.elevation_ft);
        let speed = track.ground_speed_kt.unwrap_or(140.0);
        let departing = track
            .flight
            .as_ref()
            .is_none_or(|f| f.operation == Operation::Departure);
        if fresh && departing && !track.done {
            let climb = track.climb_fpm();
            if let Some((end, lift_off)) = climbing_out(
                &self.geo.ends,
                self.geo.runway_match_nm,
                p,
                course,
                height,
                climb,
                t,
            ) {
                let flight_id = track.flight.as_ref().map(|f| f.flight_id.clone());
                match flight_id {
                    Some(_) => self.stats.took_off += 1,
                    None => self.stats.unannounced_takeoffs += 1,
                }
                self.stats.takeoffs_from_climb_out += 1;
                self.movement_at(
                    icao24,
                    t,
                    lift_off,
                    Operation::Departure,
                    Some(end),
                    flight_id,
                    events,
                );
                let track = self.tracks.get_mut(&icao24).expect("tracked");
                track.done = true;
                track.landed_ms = None;
                return true;
            }
        }
        if !track.done && self.went_around(icao24, t, height, events) {
            return false;
        }
        let track = &self.tracks[&icao24];
        let fix = on_final(
            &self.geo.ends,
            self.geo.runway_match_nm,
            p,
            course,
            height,
            speed,
            t,
        )
        // Still climbing away after a go-around: not on final again yet.
        .filter(|_| track.went_around_ms.is_none() || track.descending());
        self.tracks.get_mut(&icao24).expect("tracked").final_fix = fix;
        false
    }

    /// An announced arrival last seen on final, now climbing away low: publishes its
    /// go-around (once per approach) and clears the final fix. True when it did.
    fn went_around(
        &mut self,
        icao24: u32,
        t: i64,
        height_ft: f64,
        events: &mut Vec<TrackEvent>,
    ) -> bool {
        let track = &self.tracks[&icao24];
        let (Some(fix), Some(flight)) = (&track.final_fix, &track.flight) else {
            return false;
        };
        if flight.operation != Operation::Arrival
            || track.climb_fpm() < GO_AROUND_CLIMB_FPM
            || height_ft > GO_AROUND_MAX_HEIGHT_FT
        {
            return false;
        }
        let (end, flight_id) = (fix.end.clone(), flight.flight_id.clone());
        self.stats.go_arounds += 1;
        events.push(TrackEvent::Disruption(Disruption {
            header: Header::at(t),
            id: format!("go-around-{flight_id}-{t}"),
            event: DisruptionEvent::GoAround {
                flight_id: flight_id.clone(),
                at_ms: t,
            },
            reason: format!(
                "seen climbing away from final {end} at {height_ft:.0} ft ({:.0} ft/min)",
                track.climb_fpm()
            ),
            source: self.source.clone(),
        }));
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        track.final_fix = None;
        track.went_around_ms = Some(t);
        true
    }

    /// A track gone silent on short final landed there.
    pub(super) fn landed_on_final(&mut self, icao24: u32, now: i64, events: &mut Vec<TrackEvent>) {
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        let Some(fix) = track.final_fix.take() else {
            return;
        };
        let flight_id = track
            .flight
            .as_ref()
            .filter(|f| f.operation == Operation::Arrival)
            .map(|f| f.flight_id.clone());
        match flight_id {
            Some(_) => self.stats.landed += 1,
            None => self.stats.unannounced_landings += 1,
        }
        self.stats.landings_from_final += 1;
        let touchdown = fix.touchdown_ms();
        self.movement_at(
            icao24,
            now,
            touchdown,
            Operation::Arrival,
            Some(fix.end),
            flight_id,
            events,
        );
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        track.done = true;
        track.landed_ms = Some(touchdown);
    }

    /// Publishes a landing or take-off seen on the runway, with the runway end it used.
    pub(super) fn movement(
        &mut self,
        icao24: u32,
        now: i64,
        operation: Operation,
        flight_id: Option<String>,
        events: &mut Vec<TrackEvent>,
    ) {
        let track = &self.tracks[&icao24];
        let course = track.course();
        // On the runway: the roll before lift-off, the first position after touchdown.
        let fixes = match operation {
            Operation::Departure => [track.ground_fix, track.position.map(|(p, _)| p)],
            Operation::Arrival => [track.position.map(|(p, _)| p), track.air_fix],
        };
        let runway = fixes
            .into_iter()
            .flatten()
            .find_map(|p| runway_at(&self.geo, p, course))
            .map(|e| e.id.clone());
        if runway.is_none() {
            self.stats.movements_off_runway += 1;
        }
        self.movement_at(icao24, now, now, operation, runway, flight_id, events);
    }

    /// Publishes a landing or take-off that happened at `time_ms` on `runway`, told at `now`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn movement_at(
        &mut self,
        icao24: u32,
        now: i64,
        time_ms: i64,
        operation: Operation,
        runway: Option<String>,
        flight_id: Option<String>,
        events: &mut Vec<TrackEvent>,
    ) {
        let track = &self.tracks[&icao24];
        events.push(TrackEvent::Movement(RunwayMovement {
            header: Header::at(now),
            icao24: crate::adapters::icao_hex(icao24),
            callsign: track.callsign.clone(),
            operation: OperationKind::from(operation),
            runway: runway.clone(),
            time_ms,
            flight_id,
            source: self.source.clone(),
        }));
        if let Some(end) = runway {
            self.weigh_flow(operation, &end, now, events);
        }
    }
}
