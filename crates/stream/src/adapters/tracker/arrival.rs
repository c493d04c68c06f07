//! Whose arrival a track is: announced here when its flight plan says so, or, without one,
//! when it can be landing on an active arrival runway (inbound, descending, low enough for
//! the way in and not too low for it) and no neighbour fits it better; followed until it lands, goes elsewhere or leaves; and when it
//! will land (`landing_in_ms`, along the way in at its speed under the approach's limits).

use super::track::Track;
use super::{Estimate, Intent, NEIGHBOUR_FIELD_NM, TrackEvent, Tracker};
use crate::adapters::predict::{SpeedLimits, approach_path_nm, time_to_threshold_s};
use rosa_core::airport::surveillance::{
    LatLon, angle_between, bearing_deg, destination, distance_nm,
};
use rosa_core::airport::{Airport, Segment};
use rosa_core::model::{Operation, WakeClass};

const NEIGHBOUR_LOW_FT: f64 = 2000.0;
/// A track pointing at a neighbour this many degrees more directly than at this airport is
/// the neighbour's, however far from both.
const NEIGHBOUR_CLEARLY_DEG: f64 = 30.0;

/// An announced arrival is cancelled as a neighbour's only when it is this much higher than
/// any approach here allows: an announcement is not withdrawn on a borderline profile.
const CANCEL_EXCESS_FT: f64 = 2000.0;

impl Tracker {
    pub(super) fn consider_arrival(
        &mut self,
        icao24: u32,
        now: i64,
        position: LatLon,
        distance: f64,
        events: &mut Vec<TrackEvent>,
    ) {
        let geo = &self.geo;
        let track = &self.tracks[&icao24];
        if distance > geo.terminal_ring_nm || distance < geo.airport_radius_nm {
            return;
        }
        match self.intent(track) {
            Intent::Here => {
                self.stats.planned_arrivals_announced += 1;
                return self.announce_arrival(icao24, now, position, events);
            }
            Intent::Elsewhere(destination) => {
                let track = self.tracks.get_mut(&icao24).expect("tracked");
                if !track.plan_counted {
                    track.plan_counted = true;
                    self.stats.planned_elsewhere_ignored += 1;
                    tracing::debug!(icao24 = %crate::adapters::icao_hex(icao24), "not announced: flight plan to {destination}");
                }
                return;
            }
            Intent::Unknown => {}
        }
        let low = track
            .altitude
            .is_some_and(|(a, _)| a <= geo.max_arrival_altitude_ft);
        let inbound = track.course().is_some_and(|c| {
            angle_between(c, bearing_deg(position, geo.reference)) <= geo.inbound_tolerance_deg
        });
        let descending = track.descending();
        let neighbour = self.neighbour_bound(track, position);
        if let Some(n) = neighbour
            .clone()
            .filter(|_| descending && !(low && inbound))
            .or_else(|| self.neighbour_preferred(track, position))
        {
            tracing::debug!(icao24 = %crate::adapters::icao_hex(icao24), "not announced: bound for {n}");
            self.count_neighbour(icao24, n);
            return;
        }
        if !(low && inbound && descending) {
            // Too high or pointed away is an overflight; level and inbound may descend yet.
            let known = track.altitude.is_some() && track.course().is_some();
            // A neighbour's arrival stays one as it flies on past the airport.
            let counted = track.crossing_counted || track.neighbour_counted;
            if known && !(low && inbound) && !counted {
                self.tracks
                    .get_mut(&icao24)
                    .expect("tracked")
                    .crossing_counted = true;
                self.stats.overflights_ignored += 1;
            }
            return;
        }
        if let Some((_, why)) = self.descent_issue(track, position) {
            tracing::debug!(icao24 = %crate::adapters::icao_hex(icao24), "not announced yet: {why}");
            match neighbour {
                Some(n) => self.count_neighbour(icao24, n),
                None => {
                    let track = self.tracks.get_mut(&icao24).expect("tracked");
                    if !track.deferred_counted {
                        track.deferred_counted = true;
                        self.stats.arrivals_deferred += 1;
                    }
                }
            }
            return;
        }
        self.announce_arrival(icao24, now, position, events);
    }

    /// Announces the track as an arrival, landing along the way in from `position`.
    fn announce_arrival(
        &mut self,
        icao24: u32,
        now: i64,
        position: LatLon,
        events: &mut Vec<TrackEvent>,
    ) {
        let track = &self.tracks[&icao24];
        let (class, _) = self.class_of(track.icao_type.as_deref());
        let entry = track.inside_ring_since.unwrap_or(now);
        let Some(landing) = self.landing(now, position, class, track.ground_speed_kt) else {
            self.no_active_runway(icao24);
            return;
        };
        self.announce(
            icao24,
            now,
            Operation::Arrival,
            entry,
            landing,
            false,
            events,
        );
    }

    pub(super) fn follow_arrival(
        &mut self,
        icao24: u32,
        now: i64,
        position: LatLon,
        distance: f64,
        airborne: Option<bool>,
        events: &mut Vec<TrackEvent>,
    ) {
        let geo_radius = self.geo.airport_radius_nm;
        let outer = self.geo.terminal_ring_nm + self.config.exit_margin_nm;
        // Planned for another airport (its callsign heard late), or, without a plan, far
        // higher than any approach allows and heading for a neighbour: not coming here.
        let track = &self.tracks[&icao24];
        let bound_elsewhere = match (self.intent(track), airborne) {
            (Intent::Elsewhere(destination), _) => {
                Some(format!("flight plan: destination {destination}"))
            }
            (Intent::Unknown, Some(true)) => self
                .neighbour_bound(track, position)
                .zip(self.descent_issue(track, position))
                .filter(|(_, (excess_ft, _))| *excess_ft > CANCEL_EXCESS_FT)
                .map(|(n, (_, why))| format!("bound for {n}: {why}")),
            _ => None,
        };
        if airborne == Some(false) && distance <= geo_radius {
            let flight_id = self.tracks[&icao24]
                .flight
                .as_ref()
                .map(|f| f.flight_id.clone());
            self.movement(icao24, now, Operation::Arrival, flight_id, events);
            let track = self.tracks.get_mut(&icao24).expect("tracked");
            track.done = true;
            track.landed_ms = Some(now);
            self.stats.landed += 1;
            return;
        }
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        let flight = track.flight.as_mut().expect("announced");
        // Downwind legs take arrivals past the airport and away from it, so only leaving
        // the terminal area, landing elsewhere or being too high while heading for a
        // neighbour says a flight is not coming.
        let gone = match airborne {
            _ if bound_elsewhere.is_some() => bound_elsewhere.unwrap_or_default(),
            Some(false) => {
                format!("landed elsewhere: on the ground {distance:.1} NM from the airport")
            }
            _ if distance > outer => {
                format!("left the terminal area without landing: {distance:.1} NM out")
            }
            _ => String::new(),
        };
        if !gone.is_empty() {
            let f = flight.clone();
            track.done = true;
            self.cancel(&f, now, gone, events);
            return;
        }
        let class = flight.class;
        let speed = self.tracks[&icao24].ground_speed_kt;
        if let Some(landing) = self.landing(now, position, class, speed) {
            self.maybe_update(icao24, now, landing, events);
        }
    }

    /// The neighbouring airport a track heads for: inside its ring, its course pointing at
    /// it, and low enough to land there.
    pub(super) fn neighbour_bound(&self, t: &Track, p: LatLon) -> Option<String> {
        let course = t.course()?;
        let (altitude, _) = t.altitude?;
        self.geo
            .neighbours
            .iter()
            .find(|n| {
                let d = distance_nm(p, n.reference);
                d <= n.ring_nm
                    && angle_between(course, bearing_deg(p, n.reference))
                        <= self.geo.inbound_tolerance_deg
                    && altitude - n.elevation_ft <= self.geo.max_descent_ft_per_nm * d
            })
            .map(|n| n.icao.clone())
    }

    /// The neighbour a track that could land here is bound for all the same: one it points
    /// at clearly more directly than at this airport (or more directly, being nearer to it),
    /// inside that neighbour's ring and low enough to land there; or one whose field it is
    /// low over.
    pub(super) fn neighbour_preferred(&self, t: &Track, p: LatLon) -> Option<String> {
        let course = t.course()?;
        let (altitude, _) = t.altitude?;
        // Towards this airport: at it, or at the gate of one of its active finals (the way
        // a downwind or base leg points).
        let here = self
            .arrival_ends
            .iter()
            .map(|e| {
                let inbound = (e.course_deg + 180.0).rem_euclid(360.0);
                destination(e.landing, inbound, self.geo.final_gate_nm)
            })
            .chain([self.geo.reference])
            // Over a gate the bearing to it says nothing.
            .filter(|target| distance_nm(p, *target) >= NEIGHBOUR_FIELD_NM)
            .map(|target| angle_between(course, bearing_deg(p, target)))
            .fold(f64::INFINITY, f64::min);
        self.geo
            .neighbours
            .iter()
            .find(|n| {
                let d = distance_nm(p, n.reference);
                let height = self.datum.height_ft(altitude, n.elevation_ft);
                let pointing = angle_between(course, bearing_deg(p, n.reference));
                let over_field = d <= NEIGHBOUR_FIELD_NM && height <= NEIGHBOUR_LOW_FT;
                // Pointing at it clearly better, or better and nearer to it than to here.
                let nearer = d < distance_nm(p, self.geo.reference);
                let clearly = pointing + NEIGHBOUR_CLEARLY_DEG <= here;
                let bound = d <= n.ring_nm
                    && (clearly || (nearer && pointing < here))
                    && pointing <= self.geo.inbound_tolerance_deg
                    && height <= self.geo.max_descent_ft_per_nm * d;
                over_field || bound
            })
            .map(|n| n.icao.clone())
    }

    /// Why a track cannot be landing on an active arrival runway yet: (feet too high, reason)
    /// — higher above the threshold than the approach still to fly allows, or (0 ft too high)
    /// descending too slowly to be down by the threshold at its present speed. None: it can be.
    pub(super) fn descent_issue(&self, t: &Track, p: LatLon) -> Option<(f64, String)> {
        let (altitude, now) = t.altitude?;
        let (path_nm, end) = self
            .arrival_ends
            .iter()
            .map(|e| (approach_path_nm(p, e, &self.approach), e))
            .min_by(|a, b| a.0.total_cmp(&b.0))?;
        let above = self.datum.height_ft(altitude, end.elevation_ft);
        let excess_ft = above - self.geo.max_descent_ft_per_nm * path_nm;
        let floor_ft = self.geo.min_approach_ft_per_nm * (path_nm - self.geo.final_gate_nm);
        if above < floor_ft {
            return Some((
                0.0,
                format!(
                    "{above:.0} ft above {}'s threshold with {path_nm:.1} NM to go: below any \
                     approach here",
                    end.id
                ),
            ));
        }
        if excess_ft > 0.0 {
            return Some((
                excess_ft,
                format!(
                    "{above:.0} ft above {}'s threshold with {path_nm:.1} NM to go",
                    end.id
                ),
            ));
        }
        let speed = t.ground_speed_kt.filter(|v| *v > 60.0).unwrap_or(250.0);
        let needed_fpm = above / (path_nm / speed * 60.0).max(0.5);
        let descent_fpm = match t.vertical_rate {
            Some((rate, _)) => -rate,
            None => t.altitudes.aged(now, 20_000).map_or(0.0, |(before, at)| {
                (before - altitude) / ((now - at) as f64 / 60_000.0)
            }),
        };
        (descent_fpm < self.geo.min_descent_share * needed_fpm).then(|| {
            (
                0.0,
                format!(
                    "descending {descent_fpm:.0} ft/min where {needed_fpm:.0} would reach {}'s \
                     threshold",
                    end.id
                ),
            )
        })
    }

    pub(super) fn count_neighbour(&mut self, icao24: u32, neighbour: String) {
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        if !track.neighbour_counted {
            track.neighbour_counted = true;
            *self
                .stats
                .neighbour_arrivals_ignored
                .entry(neighbour)
                .or_default() += 1;
        }
    }

    /// The landing seen at `now` from `p` at `ground_speed_kt`, over the best active arrival
    /// end: at that speed (slowing where the approach's limits are lower), and at the limits
    /// all the way (the earliest); None when the runway configuration has no arrival runway.
    pub(super) fn landing(
        &self,
        now: i64,
        p: LatLon,
        class: WakeClass,
        ground_speed_kt: Option<f64>,
    ) -> Option<Estimate> {
        let limits = &self.speed_limits[class.index()];
        let path = self
            .arrival_ends
            .iter()
            .map(|end| approach_path_nm(p, end, &self.approach))
            .fold(f64::INFINITY, f64::min);
        if !path.is_finite() {
            return None;
        }
        let now_kt = ground_speed_kt.unwrap_or(limits.at(path));
        let in_ms = |kt: f64| (time_to_threshold_s(path, kt, limits) * 1000.0).round() as i64;
        let target_ms = now + in_ms(now_kt);
        // At the limits: an aircraft slower than them can still speed up to them.
        let earliest_ms = (now + in_ms(limits.at(path).max(now_kt))).min(target_ms);
        Some(Estimate {
            target_ms,
            earliest_ms,
        })
    }
}

/// The approach's speed limits for `class`: its final-approach speed over the threshold and
/// each approach segment's transit speed at the segment's middle.
pub(super) fn approach_limits(airport: &Airport, class: WakeClass) -> SpeedLimits {
    let mut points = vec![(
        0.0,
        airport.final_approach_kts()[Operation::Arrival.index()][class.index()],
    )];
    let mut out = 0.0;
    for segment in Segment::APPROACH.iter().rev() {
        let length = airport.segment_nm(*segment);
        points.push((out + length / 2.0, airport.transit_kts(*segment, class)));
        out += length;
    }
    SpeedLimits::new(points)
}
