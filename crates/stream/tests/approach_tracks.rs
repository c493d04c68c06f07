//! The tracker on synthetic approaches to Paris-Charles de Gaulle's 26L, made here report by
//! report: a track lost on short final landed, one that climbs away from final did not, and
//! its estimated landing time follows the way in; a flight plan's destination decides whether
//! a track is an arrival, whatever its geometry says.

use rosa_core::airport::Airport;
use rosa_core::airport::surveillance::{LatLon, destination};
use rosa_stream::adapters::Observation;
use rosa_stream::adapters::flight_plans::{FlightPlan, FlightPlans};
use rosa_stream::adapters::tracker::{TrackEvent, Tracker};
use rosa_stream::config::RosaConfig;

const START_MS: i64 = 1_633_608_000_000;

fn lfpg() -> (RosaConfig, Airport) {
    let dir = format!("{}/../../config", env!("CARGO_MANIFEST_DIR"));
    let airport =
        Airport::load(std::path::Path::new(&format!("{dir}/airports/lfpg.toml"))).unwrap();
    let mut config = RosaConfig::default();
    config.horizon.scenario = 1;
    config.horizon.runway_configuration = Some("west".into());
    (config, airport)
}

/// Reports once a second along 26L's extended centre line: from `from_nm` out, at 150 kt,
/// on a 3° path above the threshold, until `to_nm` (negative: past the threshold); then,
/// with `climb_fpm`, climbing away from where it got to.
fn final_approach(
    airport: &Airport,
    from_nm: f64,
    to_nm: f64,
    climb_fpm: Option<f64>,
) -> Vec<Observation> {
    let end = airport.surveillance().unwrap().end("26L").unwrap().clone();
    let inbound = (end.course_deg + 180.0).rem_euclid(360.0);
    let at = |nm: f64| -> LatLon { destination(end.landing, inbound, nm) };
    let speed_nm_s = 150.0 / 3600.0;
    let mut out = Vec::new();
    let mut nm = from_nm;
    let mut t = START_MS;
    let mut altitude = end.elevation_ft + 318.0 * from_nm;
    while nm > to_nm {
        let p = at(nm);
        out.push(Observation {
            time_ms: t,
            icao24: 0x3c6601,
            callsign: Some("TEST1".into()),
            lat: Some(p.lat),
            lon: Some(p.lon),
            altitude_ft: Some(altitude),
            ground_speed_kt: Some(150.0),
            track_deg: Some(end.course_deg),
            vertical_rate_fpm: Some(-795.0),
            on_ground: Some(false),
            ..Observation::default()
        });
        nm -= speed_nm_s;
        altitude -= 318.0 * speed_nm_s;
        t += 1000;
    }
    if let Some(rate) = climb_fpm {
        for _ in 0..120 {
            let p = at(nm);
            altitude += rate / 60.0;
            out.push(Observation {
                time_ms: t,
                icao24: 0x3c6601,
                lat: Some(p.lat),
                lon: Some(p.lon),
                altitude_ft: Some(altitude),
                ground_speed_kt: Some(150.0),
                track_deg: Some(end.course_deg),
                vertical_rate_fpm: Some(rate),
                on_ground: Some(false),
                ..Observation::default()
            });
            nm -= speed_nm_s;
            t += 1000;
        }
    }
    out
}

fn track(observations: &[Observation]) -> (Vec<TrackEvent>, Tracker) {
    track_with(observations, FlightPlans::default())
}

fn track_with(observations: &[Observation], plans: FlightPlans) -> (Vec<TrackEvent>, Tracker) {
    let (config, airport) = lfpg();
    let mut tracker = Tracker::new(
        config.adapter_settings(),
        &airport,
        Default::default(),
        "test",
    )
    .unwrap()
    .with_flight_plans(plans);
    let mut events = Vec::new();
    for o in observations {
        tracker.observe(o, &mut events);
    }
    let last = observations.last().unwrap().time_ms;
    tracker.advance_clock(last + 60_000, &mut events);
    (events, tracker)
}

fn landings(events: &[TrackEvent]) -> Vec<(Option<String>, i64)> {
    events
        .iter()
        .filter_map(|e| match e {
            TrackEvent::Movement(m) => Some((m.runway.clone(), m.time_ms)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_track_lost_on_short_final_landed_where_it_was_heading_at_its_speed() {
    let reports = final_approach(&lfpg().1, 8.0, 1.5, None);
    let (events, tracker) = track(&reports);
    let last = reports.last().unwrap().time_ms;
    // The last report's distance out, and from there to the aiming point 450 m in.
    let last_nm = 8.0 - (reports.len() - 1) as f64 * 150.0 / 3600.0;
    let touchdown_s = (last_nm + 450.0 / 1852.0) / 150.0 * 3600.0;
    let found = landings(&events);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].0.as_deref(), Some("26L"));
    let error_s = (found[0].1 - last) as f64 / 1000.0 - touchdown_s;
    assert!(error_s.abs() < 0.5, "{error_s}");
    assert_eq!(tracker.stats().landings_from_final, 1);
}

#[test]
fn a_go_around_from_final_is_no_landing_and_is_published_once() {
    let reports = final_approach(&lfpg().1, 8.0, 1.0, Some(1500.0));
    let (events, tracker) = track(&reports);
    assert_eq!(landings(&events), []);
    assert_eq!(tracker.stats().landings_from_final, 0);
    let announced = announcements(&events);
    assert_eq!(announced.len(), 1);
    let go_arounds: Vec<_> = events
        .iter()
        .filter_map(|e| match e {
            TrackEvent::Disruption(d) => Some(d.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(go_arounds.len(), 1, "{go_arounds:?}");
    let rosa_bus::messages::DisruptionEvent::GoAround { flight_id, at_ms } = &go_arounds[0].event
    else {
        panic!("{:?}", go_arounds[0]);
    };
    assert_eq!(*flight_id, announced[0].flight_id);
    // Seen within seconds of turning away (1 NM out, where the climb begins).
    let turned_ms = START_MS + ((8.0 - 1.0) / 150.0 * 3_600_000.0) as i64;
    assert!(
        (turned_ms..turned_ms + 15_000).contains(at_ms),
        "{at_ms} vs {turned_ms}"
    );
    assert!(
        go_arounds[0]
            .reason
            .contains("climbing away from final 26L")
    );
    assert_eq!(tracker.stats().go_arounds, 1);
    // A track that lands does not go around.
    let (events, tracker) = track(&final_approach(&lfpg().1, 8.0, 1.5, None));
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, TrackEvent::Disruption(_)))
    );
    assert_eq!(tracker.stats().go_arounds, 0);
}

#[test]
fn the_estimate_of_an_arrival_on_final_is_its_distance_at_its_speed_slowing_to_the_threshold() {
    // Announced on final: its target is now + the time down the rest of the final, between
    // the time at its own 150 kt and at the final-approach speed of the default class.
    let reports = final_approach(&lfpg().1, 8.0, 1.5, None);
    let (events, _) = track(&reports);
    let announced = announcements(&events);
    assert_eq!(announced.len(), 1, "{announced:?}");
    let a = &announced[0];
    let at = a.header.bus_time_ms;
    let nm_left = 8.0 - (at - START_MS) as f64 / 1000.0 * 150.0 / 3600.0;
    let ahead_s = (a.target_ms - at) as f64 / 1000.0;
    assert!(
        ahead_s > nm_left / 150.0 * 3600.0 && ahead_s < nm_left / 140.0 * 3600.0,
        "{nm_left:.2} NM left, {ahead_s:.1} s ahead"
    );
}

/// A flight plan for TEST1 to `destination`.
fn plan_to(destination: &str) -> FlightPlans {
    let plan = FlightPlan {
        destination: Some(destination.into()),
        origin: Some("LFML".into()),
        icao_type: Some("A320".into()),
    };
    [("TEST1".to_owned(), plan)].into_iter().collect()
}

fn announcements(events: &[TrackEvent]) -> Vec<rosa_bus::messages::FlightAnnouncement> {
    events
        .iter()
        .filter_map(|e| match e {
            TrackEvent::Announce(a) => Some(a.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn a_flight_planned_here_is_announced_while_its_geometry_still_says_nothing() {
    // Level at 7,000 ft 25 NM out on 26L's centre line: too high and not descending for the
    // geometry, which waits; its plan names LFPG, so it is announced on its first report.
    let mut reports = final_approach(&lfpg().1, 25.0, 20.0, None);
    for o in &mut reports {
        o.altitude_ft = Some(7000.0);
        o.vertical_rate_fpm = Some(0.0);
    }
    let (events, _) = track(&reports);
    assert_eq!(announcements(&events), []);

    let (events, tracker) = track_with(&reports, plan_to("LFPG"));
    let announced = announcements(&events);
    assert_eq!(announced.len(), 1, "{announced:?}");
    assert_eq!(announced[0].header.bus_time_ms, START_MS);
    // The plan's type gives the wake class (A320: RECAT-EU upper medium, D).
    assert_eq!(announced[0].icao_type.as_deref(), Some("A320"));
    assert!(!announced[0].wake_class_assumed);
    let stats = tracker.stats();
    assert_eq!(
        (stats.flight_plans, stats.planned_arrivals_announced),
        (1, 1)
    );
}

#[test]
fn a_flight_planned_elsewhere_is_never_announced_even_on_final() {
    let reports = final_approach(&lfpg().1, 8.0, 1.5, None);
    let (events, tracker) = track_with(&reports, plan_to("LFPB"));
    assert_eq!(announcements(&events), []);
    assert_eq!(tracker.stats().planned_elsewhere_ignored, 1);
    // It landed on 26L all the same (a diversion): the movement is seen, and counted as
    // one never announced.
    assert_eq!(landings(&events).len(), 1);
    assert_eq!(tracker.stats().unannounced_landings, 1);
}

#[test]
fn an_arrival_whose_callsign_comes_late_with_a_plan_elsewhere_is_cancelled() {
    let mut reports = final_approach(&lfpg().1, 8.0, 1.5, None);
    for o in &mut reports[..60] {
        o.callsign = None;
    }
    let (events, _) = track_with(&reports, plan_to("LFPB"));
    let announced = announcements(&events);
    assert_eq!(announced.len(), 1);
    let cancelled: Vec<_> = events
        .iter()
        .filter_map(|e| match e {
            TrackEvent::Cancel(c) => Some(c.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(cancelled.len(), 1, "{cancelled:?}");
    assert_eq!(cancelled[0].flight_id, announced[0].flight_id);
    assert_eq!(cancelled[0].reason, "flight plan: destination LFPB");
    assert_eq!(cancelled[0].header.bus_time_ms, reports[60].time_ms);
}

#[test]
fn an_arrival_can_be_ready_early_only_by_speeding_up_to_the_approach_limits() {
    // 14 NM out at 250 kt, faster than the approach's limits there (165–195 kt): no time
    // to gain, though it is still short of the final gate.
    let mut reports = final_approach(&lfpg().1, 14.0, 11.0, None);
    for o in &mut reports {
        o.ground_speed_kt = Some(250.0);
    }
    let (events, _) = track_with(&reports, plan_to("LFPG"));
    let fast = &announcements(&events)[0];
    assert!(fast.target_ms - fast.header.bus_time_ms > 200_000);
    assert_eq!(fast.ready_ms, fast.target_ms);
    // 25 NM out at 150 kt, well below the limits there: it can gain, at most the
    // speed-up share (`traffic.arrival_max_speedup`, 10 %) of what is left before the final.
    let mut reports = final_approach(&lfpg().1, 25.0, 20.0, None);
    for o in &mut reports {
        o.altitude_ft = Some(7000.0);
        o.vertical_rate_fpm = Some(0.0);
    }
    let (events, _) = track_with(&reports, plan_to("LFPG"));
    let far = &announcements(&events)[0];
    let gain_s = (far.target_ms - far.ready_ms) as f64 / 1000.0;
    let ahead_s = (far.target_ms - far.header.bus_time_ms) as f64 / 1000.0;
    assert!(gain_s > 30.0, "{gain_s} s of {ahead_s} s");
    assert!(gain_s <= ahead_s * 0.1 / 1.1, "{gain_s} s of {ahead_s} s");
}
