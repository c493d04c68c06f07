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

use std::collections::{HashMap, HashSet};

use serde::Serialize;

use super::aircraft_db::AircraftDb;
use super::hygiene::{Hygiene, HygieneStats};
use super::movement::{AltitudeDatum, FinalFix, climbing_out, on_final, runway_at};
use super::predict::{ApproachGeometry, SpeedLimits, approach_path_nm, time_to_threshold_s};
use super::{AdapterConfig, DepartureTrigger, Observation};
use crate::adapters::{AdapterSettings, SetupError};
use crate::horizon::HorizonConfig;
use rosa_bus::messages::{
    FlightAnnouncement, FlightCancellation, FlightUpdate, Header, OperationKind,
    RunwayConfigChange, RunwayMovement,
};
use rosa_core::airport::surveillance::{
    LatLon, RunwayEndGeo, Surveillance, angle_between, bearing_deg, destination, distance_nm,
};
use rosa_core::airport::{Airport, RunwayConfiguration, Segment};
use rosa_core::model::{Operation, WakeClass};

/// What the tracker asks to publish.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackEvent {
    Announce(FlightAnnouncement),
    Update(FlightUpdate),
    Cancel(FlightCancellation),
    Movement(RunwayMovement),
    Configuration(RunwayConfigChange),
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

#[derive(Debug, Clone, Default)]
struct Track {
    callsign: Option<String>,
    icao_type: Option<String>,
    last_seen_ms: i64,
    position: Option<(LatLon, i64)>,
    /// Recent positions, for the course when the feed gives none.
    positions: History<LatLon>,
    distance_nm: Option<f64>,
    altitude: Option<(f64, i64)>,
    /// Recent altitudes, for descent when the feed gives no vertical rate.
    altitudes: History<f64>,
    ground_speed_kt: Option<f64>,
    track_deg: Option<f64>,
    /// When the feed last gave the speed and the course (not derived from positions).
    speed_ms: i64,
    track_ms: i64,
    vertical_rate: Option<(f64, i64)>,
    on_ground: Option<bool>,
    /// When the track was first seen airborne inside the ring (its system arrival).
    inside_ring_since: Option<i64>,
    crossing_counted: bool,
    elsewhere_counted: bool,
    deferred_counted: bool,
    neighbour_counted: bool,
    /// Airborne at the last assessment (None: not known yet).
    was_airborne: Option<bool>,
    /// The last position on the ground (where a take-off roll ends).
    ground_fix: Option<LatLon>,
    /// The last position in the air (where a landing flare ends).
    air_fix: Option<LatLon>,
    no_runway_counted: bool,
    landed_ms: Option<i64>,
    /// The last position on a runway end's final approach (cleared off it).
    final_fix: Option<FinalFix>,
    flight: Option<Announced>,
    /// The flight has used the runway; nothing more to say about it.
    done: bool,
}

/// A track not heard for this long has gone silent: ended on final (landed), or new when
/// heard again.
const SILENCE_MS: i64 = 30_000;
/// A speed or course the feed has not sent for this long is derived from the positions of
/// the last `DERIVED_OVER_MS` or more.
const FEED_VALUE_STALE_MS: i64 = 10_000;
const DERIVED_OVER_MS: i64 = 8_000;
/// How long the plausibility filter remembers an aircraft after its last report (OpenSky
/// repeats a lost aircraft's last state for up to about five minutes).
const HYGIENE_MEMORY_MS: i64 = 15 * 60_000;
/// An on-ground report this close to a neighbour's reference point is at that field; a track
/// this close and this low over it is landing there or leaving it.
const NEIGHBOUR_FIELD_NM: f64 = 2.0;
const NEIGHBOUR_LOW_FT: f64 = 2000.0;
/// A track pointing at a neighbour this many degrees more directly than at this airport is
/// the neighbour's, however far from both.
const NEIGHBOUR_CLEARLY_DEG: f64 = 30.0;

/// An announced arrival is cancelled as a neighbour's only when it is this much higher than
/// any approach here allows: an announcement is not withdrawn on a borderline profile.
const CANCEL_EXCESS_FT: f64 = 2000.0;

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
    departure_margin_ms: i64,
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
            departure_margin_ms: (config.traffic.departure_ready_margin_s * 1000.0).round() as i64,
            arrival_max_speedup: config.traffic.arrival_max_speedup,
            final_approach_ms,
            db,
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

    /// Tracks with configuration `index` from now on.
    fn use_configuration(&mut self, index: usize) {
        let c = &self.configurations[index];
        let ends = |ids: &[String]| -> Vec<RunwayEndGeo> {
            ids.iter()
                .filter_map(|id| self.geo.end(id).cloned())
                .collect()
        };
        self.arrival_ends = ends(&c.arrival_runways);
        self.departure_ends = ends(&c.departure_runways);
        if index != self.active {
            self.stats.configuration_changes += 1;
        }
        self.active = index;
        self.stats.configuration = c.id.clone();
        self.evidence = (Vec::new(), 0);
    }

    /// A runway configuration change from the bus: used from its effective time on (by the
    /// feed's clock). An unknown configuration is an error (the horizon refuses it on record).
    pub fn schedule_configuration(&mut self, m: &RunwayConfigChange) -> Result<(), String> {
        let Some(index) = self
            .configurations
            .iter()
            .position(|c| c.id == m.configuration)
        else {
            return Err(format!(
                "unknown runway configuration \"{}\"",
                m.configuration
            ));
        };
        self.pending.retain(|(at, _)| *at < m.effective_ms);
        self.pending.push((m.effective_ms, index));
        self.apply_due_configurations();
        Ok(())
    }

    fn apply_due_configurations(&mut self) {
        while let Some(&(at, index)) = self.pending.first() {
            if self.now_ms == i64::MIN || at > self.now_ms {
                break;
            }
            self.pending.remove(0);
            if index != self.active {
                self.use_configuration(index);
            }
        }
    }

    /// Weighs a landing or take-off on `end` as evidence of the flow in use; publishes and
    /// uses another configuration once the evidence is clear.
    fn weigh_flow(
        &mut self,
        operation: Operation,
        end: &str,
        now: i64,
        events: &mut Vec<TrackEvent>,
    ) {
        if !self.config.flow_detection {
            return;
        }
        let fits = |c: &RunwayConfiguration| c.takes(operation, end);
        let (mut run, mut count) = std::mem::take(&mut self.evidence);
        if fits(&self.configurations[self.active]) {
            // Fits the flow in use: neutral for the configurations it fits too, else the
            // run is broken.
            run.retain(|&i| fits(&self.configurations[i]));
            self.evidence = if run.is_empty() {
                (run, 0)
            } else {
                (run, count)
            };
            return;
        }
        let fitting: Vec<usize> = (0..self.configurations.len())
            .filter(|&i| i != self.active && fits(&self.configurations[i]))
            .collect();
        if fitting.is_empty() {
            // No configuration takes it (a one-off, such as a landing on a departure
            // runway): it says nothing about the flow.
            self.evidence = (run, count);
            return;
        }
        run.retain(|i| fitting.contains(i));
        if run.is_empty() {
            (run, count) = (fitting, 0);
        }
        if run.is_empty() {
            return;
        }
        count += 1;
        if count < self.config.flow_change_operations {
            self.evidence = (run, count);
            return;
        }
        let (from, to) = (self.active, run[0]);
        let reason = format!(
            "detected: {count} landings and take-offs in a row on runways {} does not use for \
             them (the last a {} on {end})",
            self.configurations[from].id,
            match operation {
                Operation::Arrival => "landing",
                Operation::Departure => "take-off",
            }
        );
        tracing::info!(from = %self.configurations[from].id, to = %self.configurations[to].id, "{reason}");
        events.push(TrackEvent::Configuration(RunwayConfigChange {
            header: Header::at(now),
            configuration: self.configurations[to].id.clone(),
            effective_ms: now,
            reason,
            source: self.source.clone(),
        }));
        self.stats.configurations_detected += 1;
        self.pending.retain(|(at, _)| *at <= now);
        self.use_configuration(to);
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
            track.icao_type = self.db.type_of(o.icao24).map(str::to_owned);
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
    fn freeze_ms(&self, operation: Operation, entry: i64, now: i64, target_ms: i64) -> i64 {
        self.ready_ms(operation, entry, now, target_ms) - self.horizon.freeze_s.ms(operation)
    }

    /// The earliest runway time that can still happen, seen at `now`: an arrival flying what
    /// is left of its approach up to `arrival_max_speedup` faster — but not the final
    /// approach, flown at its set speed — a departure its margin before target; never before
    /// the system arrival.
    fn ready_ms(&self, operation: Operation, entry: i64, now: i64, target: i64) -> i64 {
        let earliest = entry.max(now);
        match operation {
            Operation::Arrival => {
                let flexible = (target - now - self.final_approach_ms).max(0) as f64;
                let s = self.arrival_max_speedup;
                target - (flexible * s / (1.0 + s)).round() as i64
            }
            Operation::Departure => target - self.departure_margin_ms,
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
        target: i64,
        at_holding: bool,
        events: &mut Vec<TrackEvent>,
    ) {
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
            ready_ms: self.ready_ms(operation, entry, now, target),
            target_ms: target,
            due_ms: None,
            source: self.source.clone(),
        }));
        let freeze_ms = self.freeze_ms(operation, entry, now, target);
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

    /// Keeps the track's position on a final approach; tells a take-off from a track that
    /// starts climbing out of a runway. True when that take-off ended the flight.
    fn runway_use_from_the_air(
        &mut self,
        icao24: u32,
        t: i64,
        fresh: bool,
        events: &mut Vec<TrackEvent>,
    ) -> bool {
        let track = &self.tracks[&icao24];
        let (Some((p, _)), Some((altitude, _)), Some(course)) =
            (track.position, track.altitude, Self::course(track))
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
            let climb = Self::climb_fpm(track);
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
        let fix = on_final(
            &self.geo.ends,
            self.geo.runway_match_nm,
            p,
            course,
            height,
            speed,
            t,
        );
        self.tracks.get_mut(&icao24).expect("tracked").final_fix = fix;
        false
    }

    /// Climb rate in ft/min (negative: descending): the feed's, else from the altitudes.
    fn climb_fpm(t: &Track) -> f64 {
        if let Some((rate, _)) = t.vertical_rate {
            return rate;
        }
        match t.altitude {
            Some((now_ft, now)) => t.altitudes.aged(now, 10_000).map_or(0.0, |(before, at)| {
                (now_ft - before) / ((now - at) as f64 / 60_000.0)
            }),
            None => 0.0,
        }
    }

    /// A track gone silent on short final landed there.
    fn landed_on_final(&mut self, icao24: u32, now: i64, events: &mut Vec<TrackEvent>) {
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

    fn descending(t: &Track) -> bool {
        if let Some((rate, _)) = t.vertical_rate {
            return rate <= -200.0;
        }
        match t.altitude {
            Some((now_ft, now)) => t
                .altitudes
                .aged(now, 20_000)
                .is_some_and(|(before, _)| now_ft < before - 100.0),
            None => false,
        }
    }

    /// Course over ground: the feed's, else from two positions at least 5 s apart.
    fn course(t: &Track) -> Option<f64> {
        t.track_deg.or_else(|| {
            let (b, now) = t.position?;
            let (a, _) = t.positions.aged(now, 5_000)?;
            (distance_nm(a, b) > 0.02).then(|| bearing_deg(a, b))
        })
    }

    fn consider_arrival(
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
        let low = track
            .altitude
            .is_some_and(|(a, _)| a <= geo.max_arrival_altitude_ft);
        let inbound = Self::course(track).is_some_and(|c| {
            angle_between(c, bearing_deg(position, geo.reference)) <= geo.inbound_tolerance_deg
        });
        let descending = Self::descending(track);
        let neighbour = self.neighbour_bound(track, position);
        if let Some(n) = neighbour
            .clone()
            .filter(|_| descending && !(low && inbound))
            .or_else(|| self.neighbour_preferred(track, position))
        {
            tracing::debug!(icao24 = %super::icao_hex(icao24), "not announced: bound for {n}");
            self.count_neighbour(icao24, n);
            return;
        }
        if !(low && inbound && descending) {
            // Too high or pointed away is an overflight; level and inbound may descend yet.
            let known = track.altitude.is_some() && Self::course(track).is_some();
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
            tracing::debug!(icao24 = %super::icao_hex(icao24), "not announced yet: {why}");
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
        let track = &self.tracks[&icao24];
        let (class, _) = self.class_of(track.icao_type.as_deref());
        let entry = track.inside_ring_since.unwrap_or(now);
        let Some(landing_in) = self.landing_in_ms(position, class, track.ground_speed_kt) else {
            self.no_active_runway(icao24);
            return;
        };
        let target = now + landing_in;
        self.announce(
            icao24,
            now,
            Operation::Arrival,
            entry,
            target,
            false,
            events,
        );
    }

    fn follow_arrival(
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
        // Far higher than any approach allows and heading for a neighbour: not coming here.
        let bound_elsewhere = match airborne {
            Some(true) => {
                let track = &self.tracks[&icao24];
                self.neighbour_bound(track, position)
                    .zip(self.descent_issue(track, position))
                    .filter(|(_, (excess_ft, _))| *excess_ft > CANCEL_EXCESS_FT)
                    .map(|(n, (_, why))| format!("bound for {n}: {why}"))
            }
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
        if let Some(landing_in) = self.landing_in_ms(position, class, speed) {
            self.maybe_update(icao24, now, now + landing_in, events);
        }
    }

    fn consider_departure(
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
        let target = holding_ms + self.holding_to_roll_ms + self.departure_margin_ms;
        self.announce(
            icao24,
            now,
            Operation::Departure,
            holding_ms,
            target,
            at_holding,
            events,
        );
    }

    fn follow_departure(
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
        let estimate = holding_ms + self.holding_to_roll_ms + self.departure_margin_ms;
        self.maybe_update(icao24, now, estimate, events);
    }

    /// Publishes a new estimate if it moved enough and the flight is not frozen yet.
    fn maybe_update(&mut self, icao24: u32, now: i64, estimate: i64, events: &mut Vec<TrackEvent>) {
        let threshold_ms = (self.config.update_threshold_s * 1000.0) as i64;
        let freeze = {
            let f = self.tracks[&icao24].flight.as_ref().expect("announced");
            if (estimate - f.target_ms).abs() <= threshold_ms {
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
            f.target_ms = estimate;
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
        f.target_ms = estimate;
        f.freeze_ms = target_freeze;
        let (flight_id, operation, entry) = (f.flight_id.clone(), f.operation, f.system_arrival_ms);
        self.stats.updates += 1;
        events.push(TrackEvent::Update(FlightUpdate {
            header: Header::at(now),
            flight_id,
            // Ready moves with the estimate and with what is left to fly.
            ready_ms: Some(self.ready_ms(operation, entry, now, estimate)),
            target_ms: Some(estimate),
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

    /// The nearest active departure end and its distance; None when the runway
    /// configuration has no departure runway.
    fn nearest_departure_end(&self, p: LatLon) -> Option<(&RunwayEndGeo, f64)> {
        self.departure_ends
            .iter()
            .map(|e| (e, distance_nm(p, e.threshold)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Counts, once per track, a flight no active runway can take.
    fn no_active_runway(&mut self, icao24: u32) {
        let track = self.tracks.get_mut(&icao24).expect("tracked");
        if !track.no_runway_counted {
            track.no_runway_counted = true;
            self.stats.no_active_runway_ignored += 1;
        }
    }

    /// The neighbouring airport a track heads for: inside its ring, its course pointing at
    /// it, and low enough to land there.
    fn neighbour_bound(&self, t: &Track, p: LatLon) -> Option<String> {
        let course = Self::course(t)?;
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
    fn neighbour_preferred(&self, t: &Track, p: LatLon) -> Option<String> {
        let course = Self::course(t)?;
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
    fn descent_issue(&self, t: &Track, p: LatLon) -> Option<(f64, String)> {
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

    fn count_neighbour(&mut self, icao24: u32, neighbour: String) {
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

    /// Publishes a landing or take-off seen on the runway, with the runway end it used.
    fn movement(
        &mut self,
        icao24: u32,
        now: i64,
        operation: Operation,
        flight_id: Option<String>,
        events: &mut Vec<TrackEvent>,
    ) {
        let track = &self.tracks[&icao24];
        let course = Self::course(track);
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
    fn movement_at(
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
            icao24: super::icao_hex(icao24),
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

    fn taxi_ms(&self, straight_nm: f64) -> i64 {
        let nm = (straight_nm - self.geo.holding_radius_nm).max(0.0) * self.geo.taxi_route_factor;
        (nm / self.taxi_kts * 3_600_000.0).round() as i64
    }

    /// Time to landing from `p` at `ground_speed_kt`, over the best active arrival end; None
    /// when the runway configuration has no arrival runway.
    fn landing_in_ms(
        &self,
        p: LatLon,
        class: WakeClass,
        ground_speed_kt: Option<f64>,
    ) -> Option<i64> {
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
        let s = time_to_threshold_s(path, now_kt, limits);
        Some((s * 1000.0).round() as i64)
    }
}

/// The approach's speed limits for `class`: its final-approach speed over the threshold and
/// each approach segment's transit speed at the segment's middle.
fn approach_limits(airport: &Airport, class: WakeClass) -> SpeedLimits {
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

/// Recent samples of a value, thinned to one every 2 s, at most a minute or so back.
#[derive(Debug, Clone)]
struct History<T: Copy> {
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

    fn push(&mut self, value: T, at: i64) {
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
    fn aged(&self, now: i64, min_age_ms: i64) -> Option<(T, i64)> {
        self.samples
            .iter()
            .rev()
            .find(|(_, at)| now - at >= min_age_ms)
            .copied()
    }
}

/// Folds an observation into a track.
fn merge(t: &mut Track, o: &Observation, reference: LatLon, ring_nm: f64) {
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
