//! Disruptions on the bus-free horizon: a runway closure re-plans the flights it touches
//! and only those, a go-around puts the arrival back into the sequence after its circuit, a
//! departure that misses its slot keeps it while the slot still serves it, a priority flight
//! goes first, an unplanned flow reversal releases the slots it takes away, and a frozen
//! flight moves only with an explicit "unfrozen" entry. Bad disruptions are refused with
//! the reason.

use rosa_bus::messages::*;
use rosa_stream::config::RosaConfig;
use rosa_stream::decide::{DecisionContext, decide};
use rosa_stream::horizon::Horizon;

const MIN: i64 = 60_000;
/// A bus time on the cadence grid.
const T0: i64 = 1_781_000_000_000 - 1_781_000_000_000 % (60 * MIN);

fn setup() -> (Horizon, DecisionContext) {
    let shipped = format!("{}/../../config/rosa.toml", env!("CARGO_MANIFEST_DIR"));
    let mut config = RosaConfig::load(std::path::Path::new(&shipped)).unwrap();
    config.horizon.method = "greedy".into();
    let airport = config.airport("iad", None).unwrap();
    let budget = BudgetSpec {
        evaluations: Some(100),
        wall_ms: None,
    };
    let (template, classes) =
        rosa_stream::template::window_template(&config, &airport, "iad", budget).unwrap();
    let h = Horizon::new(config.horizon.clone(), template, classes);
    (h, DecisionContext::new(config, airport))
}

fn flight(id: &str, op: OperationKind, now: i64, target: i64) -> FlightAnnouncement {
    FlightAnnouncement {
        header: Header::at(now),
        flight_id: id.into(),
        callsign: None,
        icao_type: Some("A320".into()),
        operation: op,
        wake_class: "L".into(),
        wake_class_assumed: false,
        system_arrival_ms: now,
        ready_ms: target - MIN,
        target_ms: target,
        due_ms: None,
        source: "test".into(),
    }
}

fn disruption(id: &str, now: i64, event: DisruptionEvent) -> Disruption {
    Disruption {
        header: Header::at(now),
        id: id.into(),
        event,
        reason: format!("{id} for the test"),
        source: "test".into(),
    }
}

/// Runs the epochs up to `t`, deciding each window; returns the windows and decisions.
fn run_until(
    h: &mut Horizon,
    ctx: &DecisionContext,
    t: i64,
) -> Vec<(PlanningWindow, RecommendedSchedule)> {
    let mut out = Vec::new();
    while let Some(w) = h.epochs_until(t) {
        let r = decide(&w, ctx).unwrap();
        h.on_decision(&r);
        out.push((w, r));
    }
    out
}

fn slot<'a>(r: &'a RecommendedSchedule, id: &str) -> &'a SlotSpec {
    r.slots.iter().find(|s| s.flight_id == id).unwrap()
}

/// A morning of six arrivals and four departures, planned and partly frozen by T0 + 9 min.
fn morning() -> (Horizon, DecisionContext) {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    for k in 0..6 {
        let a = flight(
            &format!("A{k}"),
            OperationKind::Arrival,
            T0,
            T0 + (14 + 3 * k) * MIN,
        );
        h.on_announcement(&a).unwrap();
    }
    for k in 0..4 {
        let d = flight(
            &format!("D{k}"),
            OperationKind::Departure,
            T0,
            T0 + (9 + 4 * k) * MIN,
        );
        h.on_announcement(&d).unwrap();
    }
    run_until(&mut h, &ctx, T0 + 9 * MIN);
    (h, ctx)
}

fn frozen(h: &Horizon, ids: &[&str]) -> Vec<(String, Option<(String, i64)>)> {
    ids.iter()
        .map(|id| (id.to_string(), h.frozen_slot(id)))
        .collect()
}

const ALL: [&str; 10] = ["A0", "A1", "A2", "A3", "A4", "A5", "D0", "D1", "D2", "D3"];

#[test]
fn a_closure_replans_the_flights_it_touches_and_only_those() {
    let (mut h, ctx) = morning();
    let (runway, slot_ms) = h.frozen_slot("A0").expect("A0 froze");
    let before = frozen(&h, &ALL);
    let now = T0 + 9 * MIN + 10_000;
    let (from, until) = (slot_ms - 30_000, slot_ms + 6 * MIN);
    // Closed by its other end's name: the physical runway closes.
    let other_end = match runway.as_str() {
        "19C" => "01C",
        "19L" => "01R",
        "19R" => "01L",
        "30" => "12",
        e => panic!("unexpected runway {e}"),
    };
    let close = DisruptionEvent::RunwayClosure {
        runway: other_end.into(),
        from_ms: from,
        until_ms: until,
    };
    h.on_disruption(&disruption("close-1", now, close)).unwrap();
    // Answered at once, not at the next cadence epoch.
    let w = h.poll().expect("an epoch for the disruption");
    assert_eq!(w.header.bus_time_ms, now);
    assert!(w.trigger.starts_with("disruption close-1"), "{}", w.trigger);
    assert!(
        w.closures
            .iter()
            .any(|c| c.runway == runway && c.from_ms == from && c.until_ms == until),
        "{:?}",
        w.closures
    );
    // The frozen flights whose slot starts in the closure are released, with the reason;
    // every other frozen slot stays where it was.
    let touched: Vec<&str> = before
        .iter()
        .filter(|(_, z)| {
            z.as_ref()
                .is_some_and(|(r, t)| *r == runway && (from..until).contains(t))
        })
        .map(|(id, _)| id.as_str())
        .collect();
    assert!(touched.contains(&"A0"));
    let mut released: Vec<&str> = w.unfrozen.iter().map(|u| u.flight_id.as_str()).collect();
    released.sort();
    assert_eq!(released, touched);
    for u in &w.unfrozen {
        assert!(
            u.reason.contains(&format!("runway {other_end} closed")),
            "{}",
            u.reason
        );
        assert_eq!(u.runway, runway);
    }
    let r = decide(&w, &ctx).unwrap();
    h.on_decision(&r);
    for (id, z) in &before {
        if !touched.contains(&id.as_str()) {
            assert_eq!(
                h.frozen_slot(id),
                *z,
                "{id} moved without an unfrozen entry"
            );
        }
    }
    // Every flight re-advised after the minimum lead, none on the closed runway while closed.
    for s in &r.slots {
        assert!(s.time_ms >= now + w.min_lead.of(s.operation), "{s:?}");
        assert!(
            !(s.runway == runway && (from - 120_000..until).contains(&s.time_ms)),
            "{s:?} in the closure {from}..{until}"
        );
    }
    let a0 = slot(&r, "A0");
    assert_eq!(
        a0.state,
        SlotState::Frozen,
        "due within the freeze horizon again"
    );
    assert_eq!(h.stats().unfrozen, touched.len() as u64);
    assert_eq!(h.stats().disruptions, 1);
}

#[test]
fn a_frozen_slot_still_on_the_runway_when_it_closes_is_released() {
    let (mut h, ctx) = morning();
    let (runway, slot_ms) = h.frozen_slot("A0").expect("A0 froze");
    let now = T0 + 9 * MIN + 10_000;
    // A0 lands before the closure starts but still occupies the runway when it does.
    let (from, until) = (slot_ms + 20_000, slot_ms + 6 * MIN);
    let close = DisruptionEvent::RunwayClosure {
        runway: runway.clone(),
        from_ms: from,
        until_ms: until,
    };
    h.on_disruption(&disruption("close-2", now, close)).unwrap();
    let w = h.poll().expect("an epoch for the disruption");
    assert!(
        w.unfrozen.iter().any(|u| u.flight_id == "A0"),
        "{:?}",
        w.unfrozen
    );
    let r = decide(&w, &ctx).unwrap();
    let a0 = slot(&r, "A0");
    assert!(
        a0.runway != runway || a0.time_ms >= until,
        "A0 re-advised into the closure: {a0:?}"
    );
}

#[test]
fn a_closure_reopened_early_frees_the_runway_again() {
    let (mut h, ctx) = morning();
    let now = T0 + 9 * MIN + 10_000;
    let close = |until| DisruptionEvent::RunwayClosure {
        runway: "19C".into(),
        from_ms: now,
        until_ms: until,
    };
    h.on_disruption(&disruption("close-2", now, close(now + 40 * MIN)))
        .unwrap();
    let w = h.poll().unwrap();
    let r = decide(&w, &ctx).unwrap();
    h.on_decision(&r);
    assert!(r.slots.iter().all(|s| s.runway != "19C"), "{:?}", r.slots);
    // Reopened at once: the same id replaces the closure, the next window has none.
    let later = now + MIN;
    h.on_disruption(&disruption("close-2", later, close(later)))
        .unwrap();
    let w = h.poll().unwrap();
    assert!(w.closures.is_empty(), "{:?}", w.closures);
    h.on_decision(&decide(&w, &ctx).unwrap());
}

#[test]
fn a_go_around_puts_the_arrival_back_in_the_sequence_after_its_circuit() {
    let (mut h, ctx) = morning();
    run_until(&mut h, &ctx, T0 + 14 * MIN);
    let (_, slot_ms) = h.frozen_slot("A0").expect("A0 froze");
    let at = slot_ms - 20_000;
    let now = at + 5_000;
    run_until(&mut h, &ctx, now);
    let go = DisruptionEvent::GoAround {
        flight_id: "A0".into(),
        at_ms: at,
    };
    h.on_disruption(&disruption("ga-1", now, go)).unwrap();
    let w = h.poll().expect("an epoch for the go-around");
    assert!(w.trigger.starts_with("disruption ga-1"), "{}", w.trigger);
    let u = w.unfrozen.iter().find(|u| u.flight_id == "A0").unwrap();
    assert!(u.reason.starts_with("go-around at"), "{}", u.reason);
    assert_eq!(u.time_ms, slot_ms);
    let f = w.flights.iter().find(|f| f.flight_id == "A0").unwrap();
    let circuit = (h.config().go_around_s * 1000.0) as i64;
    assert_eq!(f.ready_ms, at + circuit);
    assert!(
        w.previous.iter().all(|p| p.flight_id != "A0"),
        "its old slot is gone"
    );
    let r = decide(&w, &ctx).unwrap();
    h.on_decision(&r);
    assert!(slot(&r, "A0").time_ms >= at + circuit);
    // A go-around of a departure, or of a flight never announced, is refused.
    for (flight, why) in [("D3", "not an arrival"), ("X9", "never announced")] {
        let go = DisruptionEvent::GoAround {
            flight_id: flight.into(),
            at_ms: now,
        };
        let e = h.on_disruption(&disruption("ga-2", now, go)).unwrap_err();
        assert!(e.reason.contains(why), "{}", e.reason);
        assert_eq!(e.flight_id.as_deref(), Some(flight));
    }
}

#[test]
fn a_departure_not_ready_keeps_its_frozen_slot_while_it_still_serves() {
    let (mut h, ctx) = morning();
    let (_, slot_ms) = h.frozen_slot("D0").expect("D0 froze");
    let now = T0 + 9 * MIN + 10_000;
    let late = |ready_ms| DisruptionEvent::NotReady {
        flight_id: "D0".into(),
        ready_ms,
    };
    // Ready before its slot: the slot stands.
    h.on_disruption(&disruption("nr-1", now, late(slot_ms - 1_000)))
        .unwrap();
    let w = h.poll().unwrap();
    assert!(w.unfrozen.is_empty());
    h.on_decision(&decide(&w, &ctx).unwrap());
    assert_eq!(h.frozen_slot("D0").unwrap().1, slot_ms);
    // Ready four minutes after it: released, and planned from its new ready time.
    let ready = slot_ms + 4 * MIN;
    h.on_disruption(&disruption("nr-2", now, late(ready)))
        .unwrap();
    let w = h.poll().unwrap();
    let u = &w.unfrozen[0];
    assert_eq!(u.flight_id, "D0");
    assert!(u.reason.starts_with("not ready before"), "{}", u.reason);
    let r = decide(&w, &ctx).unwrap();
    h.on_decision(&r);
    assert!(slot(&r, "D0").time_ms >= ready);
    // For an arrival it is refused.
    let e = h
        .on_disruption(&disruption(
            "nr-3",
            now,
            DisruptionEvent::NotReady {
                flight_id: "A3".into(),
                ready_ms: ready,
            },
        ))
        .unwrap_err();
    assert!(e.reason.contains("not a departure"), "{}", e.reason);
}

#[test]
fn a_priority_flight_goes_first_at_its_earliest() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    // Six heavy arrivals for the same minute: whoever goes last waits minutes.
    for k in 0..6 {
        let mut a = flight(&format!("H{k}"), OperationKind::Arrival, T0, T0 + 18 * MIN);
        a.wake_class = "H".into();
        h.on_announcement(&a).unwrap();
    }
    let first = run_until(&mut h, &ctx, T0 + MIN);
    let (_, r) = first.last().unwrap();
    let last = r
        .slots
        .iter()
        .max_by_key(|s| s.time_ms)
        .unwrap()
        .flight_id
        .clone();
    let now = T0 + MIN + 5_000;
    let priority = DisruptionEvent::Priority {
        flight_id: last.clone(),
        level: PriorityLevel::Medical,
    };
    h.on_disruption(&disruption("prio-1", now, priority))
        .unwrap();
    let w = h.poll().unwrap();
    let f = w.flights.iter().find(|f| f.flight_id == last).unwrap();
    assert_eq!(f.priority, Some(PriorityLevel::Medical));
    let r = decide(&w, &ctx).unwrap();
    let s = slot(&r, &last);
    // At its earliest (its ready time, or the minimum lead if that is later) …
    assert_eq!(
        s.time_ms,
        f.ready_ms.max(now + w.min_lead.arrival_ms),
        "{s:?}"
    );
    // … and ahead of every other arrival on its runway.
    assert!(
        r.slots
            .iter()
            .filter(|o| o.runway == s.runway && o.flight_id != last)
            .all(|o| o.time_ms > s.time_ms),
        "{:?}",
        r.slots
    );
    // The priority stays with the flight through later updates.
    h.on_decision(&r);
    let u = FlightUpdate {
        header: Header::at(now + 1_000),
        flight_id: last.clone(),
        ready_ms: None,
        target_ms: Some(T0 + 18 * MIN + 30_000),
        due_ms: None,
        source: "test".into(),
    };
    h.on_update(&u).unwrap();
    let w = run_until(&mut h, &ctx, T0 + 2 * MIN);
    let (w, _) = w.last().unwrap();
    let f = w.flights.iter().find(|f| f.flight_id == last).unwrap();
    assert_eq!(f.priority, Some(PriorityLevel::Medical));
}

#[test]
fn an_unplanned_flow_reversal_releases_the_frozen_slots_it_takes_away() {
    let (mut h, ctx) = morning();
    let before = frozen(&h, &ALL);
    let now = T0 + 9 * MIN + 10_000;
    let change = RunwayConfigChange {
        header: Header::at(now),
        configuration: "north".into(),
        effective_ms: now + MIN,
        reason: "wind shift".into(),
        source: "test".into(),
    };
    h.on_runway_config(&change).unwrap();
    // Planned again at the next epoch (before the change takes effect).
    let mut windows = run_until(&mut h, &ctx, now + 3 * MIN);
    let (w, _) = windows.remove(0);
    assert!(w.header.bus_time_ms < now + MIN);
    // Frozen slots after the change on a 19 end (not used by the north flow) are released;
    // those before it, and departures on 30 (used by both flows), stay.
    let expect: Vec<&str> = before
        .iter()
        .filter(|(_, z)| {
            z.as_ref()
                .is_some_and(|(r, t)| r.starts_with("19") && *t >= now + MIN)
        })
        .map(|(id, _)| id.as_str())
        .collect();
    assert!(!expect.is_empty(), "{before:?}");
    let mut released: Vec<&str> = w.unfrozen.iter().map(|u| u.flight_id.as_str()).collect();
    released.sort();
    assert_eq!(released, expect);
    assert!(
        w.unfrozen
            .iter()
            .all(|u| u.reason.contains("configuration north")),
        "{:?}",
        w.unfrozen
    );
    // From the change on, nothing is planned on a 19 end.
    let after = windows;
    assert!(after.iter().any(|(w, _)| w.start_ms >= now + MIN));
    for (w, r) in after.iter().filter(|(w, _)| w.start_ms >= now + MIN) {
        for s in &r.slots {
            assert!(!s.runway.starts_with("19"), "window {}: {s:?}", w.index);
        }
    }
}

#[test]
fn bad_disruptions_are_refused_with_the_reason_and_the_day_goes_on() {
    let (mut h, ctx) = morning();
    let now = T0 + 9 * MIN + 10_000;
    let close = |runway: &str, from_ms, until_ms| DisruptionEvent::RunwayClosure {
        runway: runway.into(),
        from_ms,
        until_ms,
    };
    let cases = [
        (close("19X", now, now + MIN), "unknown runway 19X"),
        (close("19C", now + MIN, now), "before it closes"),
        (close("19C", now - 9 * MIN, now - 5 * MIN), "which is past"),
        (
            DisruptionEvent::Priority {
                flight_id: "Z1".into(),
                level: PriorityLevel::Emergency,
            },
            "never announced",
        ),
    ];
    let rejected = h.stats().rejected;
    for (event, why) in cases {
        let e = h.on_disruption(&disruption("bad", now, event)).unwrap_err();
        assert!(e.reason.contains(why), "{why}: {}", e.reason);
    }
    assert_eq!(h.stats().rejected, rejected + 4);
    assert_eq!(h.stats().disruptions, 0);
    // Nothing urgent came of them; the day goes on at the cadence.
    assert!(h.poll().is_none());
    let a = flight("A9", OperationKind::Arrival, now, now + 15 * MIN);
    h.on_announcement(&a).unwrap();
    let (_, r) = run_until(&mut h, &ctx, now + MIN).remove(0);
    assert!(r.slots.iter().any(|s| s.flight_id == "A9"));
}
