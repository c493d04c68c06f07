//! Per-aircraft tracks and the rules that turn them into flights (ARCHITECTURE: adapters).
//!
//! - **Arrival**: an airborne track inside the terminal-area ring, below the arrival
//!   ceiling, descending, whose course points at the airport (within the tolerance) is
//!   announced; its system arrival is the moment it crossed the ring (or was first seen
//!   inside it). Its estimated landing time follows the approach: to the final gate of the
//!   best active arrival runway end, then down the centre line, at the airport's nominal
//!   segment speeds for its wake class.
//! - **Departure**: a ground track within the airport reaches the holding area of an
//!   active departure runway end (or, with `departure_trigger = "taxi-start"`, starts to
//!   taxi). A track that landed less than `turnaround_s` ago is not a departure.
//! - **Flight intent**: with flight plans loaded ([`FlightPlans`]), a track whose callsign's
//!   plan names this airport as destination is an arrival as soon as it is airborne inside
//!   the ring (its runway and time still come from its geometry), and one whose plan names
//!   another destination is never one; a track without a plan is judged as below.
//! - **Not ours**: a track that would be an arrival but is higher than the approach it still
//!   has to fly allows, or descends too slowly to be down by the threshold, is not announced
//!   (yet); heading for a configured neighbouring airport, it is counted as that airport's.
//! - **Movements**: every landing and take-off seen (a track going from the air to the
//!   ground within the airport, or back) is published with the runway end it used and the
//!   announced flight it was; one never announced is counted (`unannounced_takeoffs`,
//!   `unannounced_landings`), so a gap in detection shows in every run.
//! - **Flow**: the runway configuration in use is set at the start (config), changed by
//!   `runway-config` messages from the time they name, and, with flow detection on, by the
//!   movements themselves: when `flow_change_operations` of them in a row use ends the
//!   configuration in use does not give their operation and another configuration does
//!   (movements both fit, or that no configuration takes, neither count nor break the run),
//!   that configuration is published (in effect at once) and used.
//! - **Update** when an estimate moves by more than `update_threshold_s`; **cancellation**
//!   when a track is lost for `lost_timeout_s`, or an arrival lands elsewhere or leaves the
//!   terminal area. Updates are not sent once the horizon may have frozen the flight (its
//!   ready time less the freeze horizon: the horizon would refuse them; counted);
//!   cancellations are, so the refusal is on record.
//!
//! Everything runs on the feed's clock: the same lines give the same flights.

mod arrival;
mod departure;
mod flow;
mod runway_use;
mod track;

use std::collections::{HashMap, HashSet};

use serde::Serialize;

use arrival::approach_limits;
use track::{Track, merge};

use crate::adapters::aircraft_db::AircraftDb;
use crate::adapters::flight_plans::FlightPlans;
use crate::adapters::hygiene::{Hygiene, HygieneStats};
use crate::adapters::movement::{AltitudeDatum, FinalFix};
use crate::adapters::predict::{ApproachGeometry, SpeedLimits, time_to_threshold_s};
use crate::adapters::{AdapterConfig, AdapterSettings, Observation, SetupError};
use crate::horizon::HorizonConfig;
use rosa_bus::messages::{
    FlightAnnouncement, FlightCancellation, FlightUpdate, Header, RunwayConfigChange,
    RunwayMovement,
};
use rosa_core::airport::surveillance::{LatLon, RunwayEndGeo, Surveillance, distance_nm};
use rosa_core::airport::{Airport, RunwayConfiguration};
use rosa_core::model::{Operation, WakeClass};

/// What the tracker asks to publish.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackEvent {
    Announce(FlightAnnouncement),
    Update(FlightUpdate),
    Cancel(FlightCancellation),
    Movement(RunwayMovement),
    Configuration(RunwayConfigChange),
    /// A go-around seen: an announced arrival climbing away from its final approach.
    Disruption(rosa_bus::messages::Disruption),
}

#[derive(Debug, Clone, Default, Serialize)]
pub struct TrackerStats {
    pub observations: u64,
    pub tracks_peak: usize,
    pub arrivals_announced: u64,
    pub departures_announced: u64,
    pub wake_class_assumed: u64,
    pub updates: u64,
    pub cancellations: u64,
    pub landed: u64,
    pub took_off: u64,
    /// Announced arrivals seen climbing away from their final approach (published as
    /// go-arounds).
    pub go_arounds: u64,
    /// Updates not sent because the flight was already inside its freeze horizon.
    pub suppressed_after_freeze: u64,
    /// Cancellations of flights already inside their freeze horizon (the horizon refuses
    /// those it froze).
    pub cancelled_after_freeze: u64,
    /// Tracks that crossed the ring inbound but were too high, climbing or pointed away.
    pub overflights_ignored: u64,
    /// Ground tracks seen outside the airport.
    pub ground_elsewhere_ignored: u64,
    /// Observations older than the feed's clock by more than the lost timeout.
    pub stale_observations: u64,
    /// Tracks that would have been announced, but no active runway takes their operation
    /// (a runway configuration without arrival or without departure runways).
    pub no_active_runway_ignored: u64,
    /// Take-offs and landings seen of flights never announced.
    pub unannounced_takeoffs: u64,
    pub unannounced_landings: u64,
    /// Landings and take-offs whose positions matched no runway end.
    pub movements_off_runway: u64,
    /// Tracks that crossed the ring inbound but were too high for the approach still to fly
    /// or descending too slowly, and headed for no neighbour (counted once per track; some
    /// are announced later, once they descend).
    pub arrivals_deferred: u64,
    /// Arrivals of neighbouring airports passing through, per airport (once per track).
    pub neighbour_arrivals_ignored: std::collections::BTreeMap<String, u64>,
    /// Runway configuration changes taken into effect (from the bus or detected).
    pub configuration_changes: u64,
    /// Of those, detected from the movements seen (and published).
    pub configurations_detected: u64,
    /// The configuration in use at the end.
    pub configuration: String,
    /// Implausible reports filtered before tracking.
    pub hygiene: HygieneStats,
    /// Reported − true altitude learnt from aircraft on the ground (feet; QNH above
    /// standard reads low).
    pub altitude_offset_ft: f64,
    /// Landings told from a track that ended on short final (no report on the runway).
    pub landings_from_final: u64,
    /// Take-offs told from a track first seen climbing out (no report of the roll).
    pub takeoffs_from_climb_out: u64,
    /// Flight plans loaded.
    pub flight_plans: usize,
    /// Arrivals announced on their flight plan's destination.
    pub planned_arrivals_announced: u64,
    /// Tracks that could have been arrivals here but whose flight plan names another
    /// destination (once per track).
    pub planned_elsewhere_ignored: u64,
}

/// What a track's flight plan says of this airport.
#[derive(Debug, Clone, PartialEq)]
enum Intent {
    /// Its destination is this airport.
    Here,
    /// Its destination is another airport (named).
    Elsewhere(String),
    /// No plan, no destination in it, or no callsign heard yet.
    Unknown,
}

/// When a flight is expected on the runway, and the earliest it physically can be there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Estimate {
    pub(super) target_ms: i64,
    /// Arrivals: the rest of the way flown at the approach's speed limits; departures: the
    /// target (the unimpeded taxi and roll).
    pub(super) earliest_ms: i64,
}

impl Estimate {
    pub(super) fn at(target_ms: i64) -> Estimate {
        Estimate {
            target_ms,
            earliest_ms: target_ms,
        }
    }
}

/// One announced flight.
#[derive(Debug, Clone)]
struct Announced {
    flight_id: String,
    operation: Operation,
    class: WakeClass,
    /// The announced system arrival (the horizon keeps it; ready may not precede it).
    system_arrival_ms: i64,
    /// The estimate last published.
    target_ms: i64,
    /// Bus time from which the horizon freezes it (its target less the freeze horizon).
    freeze_ms: i64,
    /// Reached its holding area (departures).
    at_holding: bool,
}

/// A track not heard for this long has gone silent: ended on final (landed), or new when
/// heard again.
const SILENCE_MS: i64 = 30_000;
/// How long the plausibility filter remembers an aircraft after its last report (OpenSky
/// repeats a lost aircraft's last state for up to about five minutes).
const HYGIENE_MEMORY_MS: i64 = 15 * 60_000;
/// An on-ground report this close to a neighbour's reference point is at that field; a track
/// this close and this low over it is landing there or leaving it.
const NEIGHBOUR_FIELD_NM: f64 = 2.0;
pub struct Tracker {
    geo: Surveillance,
    source: String,
    config: AdapterConfig,
    horizon: HorizonConfig,
    class_names: Vec<String>,
    default_class: WakeClass,
    type_classes: std::collections::BTreeMap<String, WakeClass>,
    /// Per class, the speed limits of the approach.
    speed_limits: Vec<SpeedLimits>,
    /// The way in to a runway end.
    approach: ApproachGeometry,
    holding_to_roll_ms: i64,
    taxi_kts: f64,
    arrival_max_speedup: f64,
    /// The final approach from the gate, flown at the set speed: no time to gain there.
    final_approach_ms: i64,
    arrival_ends: Vec<RunwayEndGeo>,
    departure_ends: Vec<RunwayEndGeo>,
    configurations: Vec<RunwayConfiguration>,
    active: usize,
    /// Changes from the bus still to come: (effective time, configuration), in time order.
    pending: Vec<(i64, usize)>,
    /// The run of movements pointing away from the configuration in use: the configurations
    /// all of them fit, and how many.
    evidence: (Vec<usize>, u32),
    db: AircraftDb,
    plans: FlightPlans,
    /// This airport's ICAO code, as flight plans name it.
    icao: String,
    hygiene: Hygiene,
    datum: AltitudeDatum,
    tracks: HashMap<u32, Track>,
    ids: HashSet<String>,
    now_ms: i64,
    last_sweep_ms: i64,
    stats: TrackerStats,
}

impl Tracker {
    /// A tracker for the configured airport and scenario; `source` names the feed on every
    /// message.
    pub fn new(
        config: AdapterSettings,
        airport: &Airport,
        db: AircraftDb,
        source: &str,
    ) -> Result<Tracker, SetupError> {
        let geo = airport
            .surveillance()
            .cloned()
            .ok_or_else(|| SetupError::NoSurveillance(airport.source().display().to_string()))?;
        let scenario = airport
            .scenario(config.horizon.scenario)
            .ok_or(SetupError::UnknownScenario(config.horizon.scenario))?;
        let initial = config
            .horizon
            .runway_configuration
            .clone()
            .unwrap_or_else(|| RunwayConfiguration::scenario_id(scenario.id));
        let configurations = airport.configurations().to_vec();
        let active = configurations
            .iter()
            .position(|c| c.id == initial)
            .ok_or(SetupError::UnknownConfiguration(initial))?;
        for c in &configurations {
            for id in c.arrival_runways.iter().chain(&c.departure_runways) {
                if geo.end(id).is_none() {
                    return Err(SetupError::NoThreshold(id.clone()));
                }
            }
        }
        let speed_limits: Vec<SpeedLimits> = airport
            .classes()
            .iter()
            .map(|class| approach_limits(airport, class))
            .collect();
        let elevation_ft = geo.elevation_ft;
        let approach = ApproachGeometry {
            gate_nm: geo.final_gate_nm,
            downwind_offset_nm: geo.downwind_offset_nm,
            base_turn_nm: geo.base_turn_nm,
        };
        // The default class's time down the final from the gate, at its nominal speeds.
        let nominal = &speed_limits[airport.default_class().index()];
        let final_approach_ms =
            (time_to_threshold_s(geo.final_gate_nm, nominal.at(geo.final_gate_nm), nominal)
                * 1000.0)
                .round() as i64;
        let mut tracker = Tracker {
            arrival_ends: Vec::new(),
            departure_ends: Vec::new(),
            configurations,
            active,
            pending: Vec::new(),
            evidence: (Vec::new(), 0),
            geo,
            source: source.to_owned(),
            config: config.adapter.clone(),
            horizon: config.horizon.clone(),
            class_names: airport.classes().names().to_vec(),
            default_class: airport.default_class(),
            type_classes: airport.type_classes().clone(),
            speed_limits,
            approach,
            holding_to_roll_ms: (airport.holding_to_roll_s() * 1000.0).round() as i64,
            taxi_kts: airport.taxi_speed_kts(),
            arrival_max_speedup: config.traffic.arrival_max_speedup,
            final_approach_ms,
            db,
            plans: FlightPlans::default(),
            icao: airport.icao().to_ascii_uppercase(),
            hygiene: Hygiene::new(elevation_ft),
            datum: AltitudeDatum::default(),
            tracks: HashMap::new(),
            ids: HashSet::new(),
            now_ms: i64::MIN,
            last_sweep_ms: i64::MIN,
            stats: TrackerStats::default(),
        };
        tracker.use_configuration(active);
        Ok(tracker)
    }

    /// Takes flight intent from `plans` (see the module's notes).
    pub fn with_flight_plans(mut self, plans: FlightPlans) -> Tracker {
        self.stats.flight_plans = plans.len();
        self.plans = plans;
        self
    }

    pub fn stats(&self) -> TrackerStats {
        TrackerStats {
            hygiene: self.hygiene.stats().clone(),
            altitude_offset_ft: self.datum.offset_ft(),
            ..self.stats.clone()
        }
    }

    /// The feed's clock: the latest observation time.
    pub fn now_ms(&self) -> Option<i64> {
        (self.now_ms != i64::MIN).then_some(self.now_ms)
    }

    pub fn tracks(&self) -> usize {
        self.tracks.len()
    }

    /// Takes one observation; returns what to publish, in order.
    pub fn observe(&mut self, o: &Observation, events: &mut Vec<TrackEvent>) {
        self.stats.observations += 1;
        let lost_ms = self.lost_ms();
        if self.now_ms != i64::MIN && o.time_ms < self.now_ms - lost_ms {
            self.stats.stale_observations += 1;
            return;
        }
        let Some(o) = self.hygiene.check(o) else {
            return;
        };
        let o = &o;
        self.now_ms = self.now_ms.max(o.time_ms);
        self.apply_due_configurations();
        let now = self.now_ms;
        let (reference, ring) = (self.geo.reference, self.geo.terminal_ring_nm);
        // Seen for the first time, or again after a gap: a track that starts in the air.
        let fresh = self
            .tracks
            .get(&o.icao24)
            .is_none_or(|t| o.time_ms - t.last_seen_ms > SILENCE_MS);
        self.learn_datum(o);
        let track = self.tracks.entry(o.icao24).or_default();
        merge(track, o, reference, ring);
        if track.icao_type.is_none() {
            track.icao_type = self.db.type_of(o.icao24).map(str::to_owned).or_else(|| {
                let plan = self.plans.of(track.callsign.as_deref()?)?;
                plan.icao_type.clone()
            });
        }
        self.stats.tracks_peak = self.stats.tracks_peak.max(self.tracks.len());
        self.assess(o.icao24, o.time_ms, fresh, events);
        if now >= self.last_sweep_ms.saturating_add(1000) {
            self.sweep(now, events);
        }
    }

    /// Moves the feed's clock to `now` without an observation (a live feed that is quiet)
    /// and sweeps.
    pub fn advance_clock(&mut self, now: i64, events: &mut Vec<TrackEvent>) {
        if now > self.now_ms {
            self.now_ms = now;
            self.apply_due_configurations();
            self.sweep(now, events);
        }
    }

    /// Cancels flights whose tracks were lost by bus time `now` and forgets old tracks.
    pub fn sweep(&mut self, now: i64, events: &mut Vec<TrackEvent>) {
        self.last_sweep_ms = now;
        let mut on_final: Vec<u32> = self
            .tracks
            .iter()
            .filter(|(_, t)| !t.done && now - t.last_seen_ms > SILENCE_MS)
            .filter(|(_, t)| t.final_fix.as_ref().is_some_and(FinalFix::landed_if_lost))
            .map(|(k, _)| *k)
            .collect();
        on_final.sort_unstable();
        for icao24 in on_final {
            self.landed_on_final(icao24, now, events);
        }
        let lost_ms = self.lost_ms();
        self.hygiene.forget_before(now - HYGIENE_MEMORY_MS);
        let mut lost: Vec<u32> = self
            .tracks
            .iter()
            .filter(|(_, t)| now - t.last_seen_ms > lost_ms)
            .map(|(k, _)| *k)
            .collect();
        // In address order: the same feed gives the same messages in the same order.
        lost.sort_unstable();
        for icao24 in lost {
            let track = self.tracks.remove(&icao24).expect("listed above");
            if let Some(f) = track.flight.filter(|_| !track.done) {
                let reason = format!(
                    "track lost: nothing heard for {:.0} s",
                    (now - track.last_seen_ms) as f64 / 1000.0
                );
                self.cancel(&f, now, reason, events);
            }
        }
    }

    fn intent(&self, t: &Track) -> Intent {
        let destination = t
            .callsign
            .as_deref()
            .and_then(|c| self.plans.of(c))
            .and_then(|p| p.destination.as_deref());
        match destination {
            Some(d) if d == self.icao => Intent::Here,
            Some(d) => Intent::Elsewhere(d.to_owned()),
            None => Intent::Unknown,
        }
    }

    fn lost_ms(&self) -> i64 {
        (self.config.lost_timeout_s * 1000.0).round() as i64
    }

    fn class_of(&self, icao_type: Option<&str>) -> (WakeClass, bool) {
        match icao_type.and_then(|t| self.type_classes.get(&t.to_ascii_uppercase())) {
            Some(c) => (*c, false),
            None => (self.default_class, true),
        }
    }

    /// The earliest the horizon can freeze a flight: its slot is never before its ready time,
    /// and it freezes `freeze_s` before its slot.
    fn freeze_ms(&self, operation: Operation, entry: i64, now: i64, estimate: Estimate) -> i64 {
        self.ready_ms(operation, entry, now, estimate) - self.horizon.freeze_s.ms(operation)
    }

    /// The earliest runway time that can still happen, seen at `now`: an arrival flying what
    /// is left of its approach up to `arrival_max_speedup` faster — but not the final
    /// approach, flown at its set speed, and nowhere faster than the approach's speed limits
    /// — a departure at its estimate (the unimpeded taxi and roll: it cannot take off before
    /// it gets there); never before the system arrival.
    fn ready_ms(&self, operation: Operation, entry: i64, now: i64, estimate: Estimate) -> i64 {
        let target = estimate.target_ms;
        let earliest = entry.max(now);
        match operation {
            Operation::Arrival => {
                let flexible = (target - now - self.final_approach_ms).max(0) as f64;
                let s = self.arrival_max_speedup;
                let sped_up = target - (flexible * s / (1.0 + s)).round() as i64;
                sped_up.max(estimate.earliest_ms)
            }
            Operation::Departure => target,
        }
        .clamp(earliest.min(target), target)
    }

    /// Announces a new flight of the track.
    #[allow(clippy::too_many_arguments)]
    fn announce(
        &mut self,
        icao24: u32,
        now: i64,
        operation: Operation,
        entry: i64,
        estimate: Estimate,
        at_holding: bool,
        events: &mut Vec<TrackEvent>,
    ) {
        let target = estimate.target_ms;
        let track = &self.tracks[&icao24];
        let (class, assumed) = self.class_of(track.icao_type.as_deref());
        let (callsign, icao_type) = (track.callsign.clone(), track.icao_type.clone());
        let flight_id = self.new_id(icao24, operation, now);
        match operation {
            Operation::Arrival => self.stats.arrivals_announced += 1,
            Operation::Departure => self.stats.departures_announced += 1,
        }
        self.stats.wake_class_assumed += assumed as u64;
        events.push(TrackEvent::Announce(FlightAnnouncement {
            header: Header::at(now),
            flight_id: flight_id.clone(),
            callsign,
            icao_type,
            operation: operation.into(),
            wake_class: self.class_names[class.index()].clone(),
            wake_class_assumed: assumed,
            system_arrival_ms: entry,
            ready_ms: self.ready_ms(operation, entry, now, estimate),
            target_ms: target,
            due_ms: None,
            source: self.source.clone(),
        }));
        let freeze_ms = self.freeze_ms(operation, entry, now, estimate);
        self.tracks.get_mut(&icao24).expect("tracked").flight = Some(Announced {
            flight_id,
            operation,
            class,
            system_arrival_ms: entry,
            target_ms: target,
            freeze_ms,
            at_holding,
        });
    }

    /// An on-ground report at this airport or a neighbour: evidence of today's altitude datum.
    fn learn_datum(&mut self, o: &Observation) {
        let (Some(true), Some(altitude), Some(lat), Some(lon)) =
            (o.on_ground, o.altitude_ft, o.lat, o.lon)
        else {
            return;
        };
        let p = LatLon { lat, lon };
        let field = if distance_nm(p, self.geo.reference) <= self.geo.airport_radius_nm {
            Some(self.geo.elevation_ft)
        } else {
            self.geo
                .neighbours
                .iter()
                .find(|n| distance_nm(p, n.reference) <= NEIGHBOUR_FIELD_NM)
                .map(|n| n.elevation_ft)
        };
        if let Some(elevation) = field {
            self.datum.ground_report(altitude, elevation);
        }
    }

    fn assess(&mut self, icao24: u32, t: i64, fresh: bool, events: &mut Vec<TrackEvent>) {
        let turnaround_ms = (self.config.turnaround_s * 1000.0) as i64;
        let ring = self.geo.terminal_ring_nm;
        let airborne = self.airborne(&self.tracks[&icao24]);
        if airborne == Some(true) && self.runway_use_from_the_air(icao24, t, fresh, events) {
            return;
        }
        let radius = self.geo.airport_radius_nm;
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        let before = track.was_airborne;
        if airborne.is_some() {
            track.was_airborne = airborne;
        }
        let at_airport = track.distance_nm.is_some_and(|d| d <= radius);
        let unannounced = track.flight.is_none() && !track.done && at_airport;
        match (before, airborne) {
            (Some(false), Some(true)) if unannounced => {
                self.stats.unannounced_takeoffs += 1;
                self.movement(icao24, t, Operation::Departure, None, events);
                let track = self.tracks.get_mut(&icao24).expect("tracked");
                track.done = true;
                track.landed_ms = None;
                return;
            }
            (Some(true), Some(false)) if unannounced => {
                self.stats.unannounced_landings += 1;
                self.movement(icao24, t, Operation::Arrival, None, events);
                let track = self.tracks.get_mut(&icao24).expect("tracked");
                track.done = true;
                track.landed_ms = Some(t);
                return;
            }
            _ => {}
        }
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        if track.done {
            // A flight that used the runway ends; the aircraft may fly again: after its
            // turnaround on the ground, or once a departure has left the terminal area.
            let turned_around = track.landed_ms.is_some_and(|l| t - l >= turnaround_ms);
            let departed = track.landed_ms.is_none() && track.distance_nm.is_some_and(|d| d > ring);
            if !(turned_around || departed) {
                return;
            }
            track.done = false;
            track.flight = None;
            track.inside_ring_since = None;
            track.crossing_counted = false;
        }
        let track = &self.tracks[&icao24];
        let Some((position, _)) = track.position else {
            return;
        };
        let distance = track.distance_nm.unwrap_or(f64::INFINITY);
        match (&track.flight, airborne) {
            (Some(f), _) if f.operation == Operation::Arrival => {
                self.follow_arrival(icao24, t, position, distance, airborne, events)
            }
            (Some(_), _) => self.follow_departure(icao24, t, position, airborne, events),
            (None, Some(true)) => self.consider_arrival(icao24, t, position, distance, events),
            (None, Some(false)) => self.consider_departure(icao24, t, position, distance, events),
            (None, None) => {}
        }
    }

    /// Some(true) airborne, Some(false) on the ground, None not known yet.
    fn airborne(&self, t: &Track) -> Option<bool> {
        match t.on_ground {
            Some(g) => Some(!g),
            None => t
                .altitude
                .map(|(alt, _)| self.datum.height_ft(alt, self.geo.elevation_ft) > 300.0),
        }
    }

    /// Publishes a new estimate if it moved enough and the flight is not frozen yet.
    fn maybe_update(
        &mut self,
        icao24: u32,
        now: i64,
        estimate: Estimate,
        events: &mut Vec<TrackEvent>,
    ) {
        let target = estimate.target_ms;
        let threshold_ms = (self.config.update_threshold_s * 1000.0) as i64;
        let freeze = {
            let f = self.tracks[&icao24].flight.as_ref().expect("announced");
            if (target - f.target_ms).abs() <= threshold_ms {
                return;
            }
            f.freeze_ms
        };
        if now >= freeze {
            // Count once per estimate that could not be sent, then keep quiet.
            let f = self
                .tracks
                .get_mut(&icao24)
                .and_then(|t| t.flight.as_mut())
                .expect("announced");
            f.target_ms = target;
            self.stats.suppressed_after_freeze += 1;
            return;
        }
        let (operation, entry) = {
            let f = self.tracks[&icao24].flight.as_ref().expect("announced");
            (f.operation, f.system_arrival_ms)
        };
        let target_freeze = self.freeze_ms(operation, entry, now, estimate);
        let f = self
            .tracks
            .get_mut(&icao24)
            .and_then(|t| t.flight.as_mut())
            .expect("announced");
        f.target_ms = target;
        f.freeze_ms = target_freeze;
        let (flight_id, operation, entry) = (f.flight_id.clone(), f.operation, f.system_arrival_ms);
        self.stats.updates += 1;
        events.push(TrackEvent::Update(FlightUpdate {
            header: Header::at(now),
            flight_id,
            // Ready moves with the estimate and with what is left to fly.
            ready_ms: Some(self.ready_ms(operation, entry, now, estimate)),
            target_ms: Some(target),
            due_ms: None,
            source: self.source.clone(),
        }));
    }

    /// Cancellations go out even after freezing: the horizon manager refuses them, but the
    /// refusal is on record and the slot is known to be free.
    fn cancel(&mut self, f: &Announced, now: i64, reason: String, events: &mut Vec<TrackEvent>) {
        if now >= f.freeze_ms {
            self.stats.cancelled_after_freeze += 1;
        }
        self.stats.cancellations += 1;
        events.push(TrackEvent::Cancel(FlightCancellation {
            header: Header::at(now),
            flight_id: f.flight_id.clone(),
            reason,
            source: self.source.clone(),
        }));
    }

    fn new_id(&mut self, icao24: u32, op: Operation, now: i64) -> String {
        let secs = now.div_euclid(1000).rem_euclid(86_400);
        let letter = match op {
            Operation::Arrival => 'A',
            Operation::Departure => 'D',
        };
        let base = format!(
            "{icao24:06X}-{letter}{:02}{:02}",
            secs / 3600,
            secs / 60 % 60
        );
        let mut id = base.clone();
        let mut n = 2;
        while !self.ids.insert(id.clone()) {
            id = format!("{base}.{n}");
            n += 1;
        }
        id
    }
}
