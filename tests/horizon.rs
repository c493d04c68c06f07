//! The horizon manager's rules without a bus, and the codec: decision epochs on bus time,
//! the planning horizon, flights that cannot wait, freezing (frozen slots never move, later
//! updates are refused), the minimum lead (clamped, checked, late flights flagged), and
//! what the codec refuses.

use rosa_bus::messages::*;
use rosa_bus::{CodecError, decode, encode};
use rosa_core::model::frozen_tail;
use rosa_stream::config::RosaConfig;
use rosa_stream::decide::{DecisionContext, decide, window_instance};
use rosa_stream::horizon::{Accepted, Horizon};

const MIN: i64 = 60_000;
/// A bus time on the cadence grid (the day of the shipped replay).
const T0: i64 = 1_781_000_000_000 - 1_781_000_000_000 % (60 * MIN);

fn setup() -> (Horizon, DecisionContext) {
    let mut config = RosaConfig::default();
    config.horizon.method = "greedy".into();
    setup_with(config)
}

fn setup_with(config: RosaConfig) -> (Horizon, DecisionContext) {
    let airport = config.airport("iad", None).unwrap();
    let (template, classes) = rosa_stream::template::window_template(
        &config,
        &airport,
        "iad",
        BudgetSpec {
            evaluations: Some(100),
            wall_ms: None,
        },
    )
    .unwrap();
    let h = Horizon::new(config.horizon.clone(), template, classes);
    (h, DecisionContext::new(config, airport))
}

fn horizon() -> Horizon {
    setup().0
}

fn arrival(id: &str, now: i64, target: i64) -> FlightAnnouncement {
    FlightAnnouncement {
        header: Header::at(now),
        flight_id: id.into(),
        callsign: None,
        icao_type: Some("A320".into()),
        operation: OperationKind::Arrival,
        wake_class: "L".into(),
        wake_class_assumed: false,
        system_arrival_ms: now,
        ready_ms: target - MIN,
        target_ms: target,
        due_ms: None,
        source: "test".into(),
    }
}

fn ids(w: &PlanningWindow) -> Vec<&str> {
    w.flights.iter().map(|f| f.flight_id.as_str()).collect()
}

fn slot<'a>(r: &'a RecommendedSchedule, id: &str) -> &'a SlotSpec {
    r.slots.iter().find(|s| s.flight_id == id).unwrap()
}

/// Decides the window and feeds the decision back.
fn answer(h: &mut Horizon, ctx: &DecisionContext, w: &PlanningWindow) -> RecommendedSchedule {
    let r = decide(w, ctx).unwrap();
    h.on_decision(&r);
    assert!(!h.awaiting());
    r
}

#[test]
fn flights_in_the_horizon_are_planned_at_the_next_epoch_and_later_ones_wait() {
    let (mut h, ctx) = setup();
    assert!(h.epochs_until(T0).is_none());
    h.on_announcement(&arrival("A1", T0 + 1_000, T0 + 19 * MIN))
        .unwrap();
    h.on_announcement(&arrival("A2", T0 + 2_000, T0 + 25 * MIN))
        .unwrap();
    // Nothing is urgent: the first window comes at the next cadence epoch.
    assert!(h.poll().is_none());
    let w0 = h.epochs_until(T0 + MIN).expect("an epoch at T0 + 1 min");
    assert_eq!(w0.header.bus_time_ms, T0 + MIN);
    assert_eq!((w0.index, w0.trigger.as_str()), (0, "cadence"));
    assert_eq!(
        ids(&w0),
        ["A1"],
        "A2's target lies beyond the 20-minute horizon"
    );
    assert!(w0.previous.is_empty());
    // One window at a time: nothing more until its decision is in.
    assert!(h.awaiting());
    assert!(h.epochs_until(T0 + 10 * MIN).is_none());
    let r0 = answer(&mut h, &ctx, &w0);
    assert!(slot(&r0, "A1").time_ms >= T0 + MIN + 300_000);
    // Nothing changed at T0 + 2..4 min; at T0 + 5 min A2 enters the horizon.
    let w1 = h
        .epochs_until(T0 + 10 * MIN)
        .expect("A2 enters the horizon");
    assert_eq!(w1.header.bus_time_ms, T0 + 5 * MIN);
    assert_eq!(ids(&w1), ["A1", "A2"]);
    // The previous slot, in the state its time ahead of the new epoch gives it.
    let mut advised = slot(&r0, "A1").clone();
    advised.state = h
        .config()
        .slot_state(advised.operation, advised.time_ms - w1.start_ms);
    assert_eq!(w1.previous, vec![advised]);
    // T0 itself (nothing announced yet) and T0 + 2..4 min (nothing changed).
    assert_eq!(h.stats().epochs_skipped, 4);
}

#[test]
fn a_flight_the_plan_cannot_serve_in_time_gets_an_epoch_at_once() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    // Landing in 8 minutes: by the next cadence epoch it would be inside its freeze horizon.
    h.on_announcement(&arrival("A1", T0 + 5_000, T0 + 8 * MIN))
        .unwrap();
    let w = h.poll().expect("an epoch at once");
    assert_eq!(w.header.bus_time_ms, T0 + 5_000);
    assert!(w.trigger.contains("A1"), "{}", w.trigger);
    assert_eq!(h.stats().urgent_windows, 1);
    let r = answer(&mut h, &ctx, &w);
    assert!(slot(&r, "A1").time_ms >= T0 + 5_000 + 300_000);
}

#[test]
fn frozen_flights_never_move_and_later_changes_are_refused() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    h.on_announcement(&arrival("A1", T0, T0 + 14 * MIN))
        .unwrap();
    let w0 = h.epochs_until(T0 + MIN).unwrap();
    let planned = slot(&answer(&mut h, &ctx, &w0), "A1").clone();
    // A new flight at every epoch makes every epoch re-plan; A1 freezes once its slot is
    // within 10 minutes of one.
    let mut frozen_at = None;
    for k in 2..20 {
        let now = T0 + k * MIN - 1;
        let id = format!("B{k}");
        h.on_announcement(&arrival(&id, now, now + 19 * MIN))
            .unwrap();
        let Some(w) = h.epochs_until(T0 + k * MIN) else {
            continue;
        };
        if let Some(z) = w.frozen.iter().find(|z| z.flight_id == "A1") {
            frozen_at.get_or_insert(w.header.bus_time_ms);
            assert_eq!(
                (z.runway.as_str(), z.time_ms),
                (planned.runway.as_str(), planned.time_ms)
            );
            assert!(!ids(&w).contains(&"A1"));
        } else if frozen_at.is_none() {
            assert!(planned.time_ms - w.header.bus_time_ms > 600_000);
        }
        let r = answer(&mut h, &ctx, &w);
        assert!(
            r.slots
                .iter()
                .all(|s| s.flight_id != "A1" || frozen_at.is_none())
        );
    }
    let frozen_at = frozen_at.expect("A1 froze");
    assert!(planned.time_ms - frozen_at <= 600_000);
    assert_eq!(
        h.frozen_slot("A1"),
        Some((planned.runway.clone(), planned.time_ms))
    );
    // Updates, cancellations and new data after freezing are refused with the reason.
    let now = T0 + 20 * MIN;
    let update = FlightUpdate {
        header: Header::at(now),
        flight_id: "A1".into(),
        ready_ms: None,
        target_ms: Some(planned.time_ms + 60_000),
        due_ms: None,
        source: "test".into(),
    };
    let refusal = h.on_update(&update).unwrap_err();
    assert_eq!(refusal.flight_id.as_deref(), Some("A1"));
    assert!(
        refusal.reason.contains("update after the flight froze"),
        "{}",
        refusal.reason
    );
    let cancel = FlightCancellation {
        header: Header::at(now),
        flight_id: "A1".into(),
        reason: "test".into(),
        source: "test".into(),
    };
    assert!(h.on_cancel(&cancel).unwrap_err().reason.contains("froze"));
    let mut again = arrival("A1", now, T0 + 30 * MIN);
    again.ready_ms = T0 + 29 * MIN;
    assert!(
        h.on_announcement(&again)
            .unwrap_err()
            .reason
            .contains("froze")
    );
    assert_eq!(h.frozen_slot("A1").unwrap().1, planned.time_ms);
}

#[test]
fn a_flight_inside_the_minimum_lead_is_planned_after_it_and_flagged_late() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    // Announced 30 s before its target, already in the past at the next epoch.
    let mut a = arrival("L1", T0 + 10_000, T0 + 40_000);
    a.ready_ms = T0 + 10_000;
    h.on_announcement(&a).unwrap();
    let w = h.poll().expect("urgent");
    assert!(w.flights[0].late);
    let r = answer(&mut h, &ctx, &w);
    let epoch = w.header.bus_time_ms;
    assert!(slot(&r, "L1").time_ms >= epoch + 300_000);
    let late = r
        .late
        .iter()
        .find(|l| l.flight_id == "L1")
        .expect("flagged");
    assert!(
        late.reason.contains("inside the minimum lead"),
        "{}",
        late.reason
    );
    assert_eq!(r.late_announced, ["L1"]);
    assert_eq!(h.stats().late, 1);
    // The checker refuses a slot inside the lead: the window's instance starts the flight
    // no earlier than the epoch plus the lead.
    let instance = window_instance(&w, &ctx.airport).unwrap();
    assert!((instance.flights()[0].ready_s - 300.0).abs() < 1e-9);
    let mut schedule = rosa_core::model::Schedule {
        slots: vec![rosa_core::model::Slot {
            flight: 0,
            runway: instance.runway_index(&slot(&r, "L1").runway).unwrap(),
            position: 0,
            time_s: 100.0,
        }],
    };
    let violations = rosa_core::checker::check(&instance, &schedule);
    assert!(
        violations.iter().any(|v| v.to_string().contains("ready")),
        "{violations:?}"
    );
    schedule.slots[0].time_s = 300.0;
    assert!(rosa_core::checker::check(&instance, &schedule).is_empty());
}

#[test]
fn duplicates_are_idempotent_and_updates_apply_until_freezing() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    let a = arrival("B1", T0, T0 + 18 * MIN);
    assert_eq!(h.on_announcement(&a), Ok(Accepted::New));
    let mut dup = a.clone();
    dup.header = Header::at(T0 + 500);
    dup.source = "other receiver".into();
    assert_eq!(h.on_announcement(&dup), Ok(Accepted::Duplicate));
    let w = h.epochs_until(T0 + MIN).unwrap();
    let r = answer(&mut h, &ctx, &w);
    assert!(slot(&r, "B1").time_ms >= T0 + 17 * MIN);
    // An update that the plan no longer serves (ready after the planned slot) is re-planned
    // at once if it could not wait: here it can (16 min ahead).
    let u = FlightUpdate {
        header: Header::at(T0 + MIN + 1),
        flight_id: "B1".into(),
        ready_ms: Some(T0 + 19 * MIN),
        target_ms: Some(T0 + 20 * MIN),
        due_ms: None,
        source: "test".into(),
    };
    assert_eq!(h.on_update(&u), Ok(Accepted::Updated));
    assert!(h.poll().is_none());
    let w = h
        .epochs_until(T0 + 2 * MIN)
        .expect("the update is re-planned");
    assert!(w.previous.is_empty(), "the old slot no longer serves B1");
    assert_eq!(w.flights[0].target_ms, T0 + 20 * MIN);
    let r = answer(&mut h, &ctx, &w);
    assert!(slot(&r, "B1").time_ms >= T0 + 19 * MIN);
    // Cancelled before freezing: gone from the next window.
    h.on_announcement(&arrival("B2", T0 + 2 * MIN, T0 + 19 * MIN))
        .unwrap();
    let c = FlightCancellation {
        header: Header::at(T0 + 2 * MIN + 1),
        flight_id: "B1".into(),
        reason: "diverted".into(),
        source: "test".into(),
    };
    assert_eq!(h.on_cancel(&c), Ok(Accepted::Cancelled));
    let w = h.epochs_until(T0 + 3 * MIN).unwrap();
    assert_eq!(ids(&w), ["B2"]);
    let s = h.stats();
    assert_eq!(
        (s.flights, s.duplicates, s.updates, s.cancellations),
        (2, 1, 1, 1)
    );
}

#[test]
fn a_far_move_of_advised_flights_must_save_enough_delay_or_the_advice_is_held() {
    // The hold rule of configurations recorded before the stability states.
    let mut config = RosaConfig::default();
    config.horizon.method = "greedy".into();
    config.horizon.stability.states = None;
    let (mut h, ctx) = setup_with(config);
    let mut strict = ctx.config.clone();
    strict.horizon.stability.min_gain_s = 300.0;
    let strict = DecisionContext::new(strict, ctx.airport.clone());
    h.epochs_until(T0);
    h.on_announcement(&arrival("S1", T0, T0 + 15 * MIN))
        .unwrap();
    h.on_announcement(&arrival("S2", T0, T0 + 16 * MIN))
        .unwrap();
    let mut w = h.epochs_until(T0 + MIN).unwrap();
    let fresh = decide(&w, &ctx).unwrap();
    assert!(!fresh.kept_previous);
    // Say the previous advice had S1 200 s later than the plan now found (S2 unchanged):
    // moving it back saves 200 s of delay, less than min_gain_s (300): the advice is held.
    let mut held_slot = slot(&fresh, "S1").clone();
    held_slot.time_ms += 200_000;
    w.previous = vec![held_slot.clone(), slot(&fresh, "S2").clone()];
    let r = decide(&w, &strict).unwrap();
    assert!(r.kept_previous);
    assert_eq!(slot(&r, "S1").time_ms, held_slot.time_ms);
    assert_eq!(slot(&r, "S2").time_ms, slot(&fresh, "S2").time_ms);
    assert_eq!(r.revisions, 0);
    // With a lower bar (the default, 0 s: a far move must not cost delay) the better plan
    // goes out, and the move is counted.
    let r = decide(&w, &ctx).unwrap();
    assert!(!r.kept_previous);
    assert_eq!(slot(&r, "S1").time_ms, slot(&fresh, "S1").time_ms);
    assert_eq!(r.revisions, 1);
}

/// Two arrivals a minute apart planned fresh by SbO (on two runways), then the same window
/// with S1's previous advice on S2's runway instead, where it waits for S2's separation;
/// decided under the stability states with S1 stable from `stable_s` out.
fn replanned_with_advice_behind_s2(
    stable_s: f64,
    stable_change_s: f64,
) -> (RecommendedSchedule, SlotSpec, RecommendedSchedule) {
    let mut config = RosaConfig::default();
    config.horizon.method = "sbo".into();
    let states = config.horizon.stability.states.as_mut().unwrap();
    states.stable_s.arrival = stable_s;
    states.super_stable_s.arrival = states.super_stable_s.arrival.min(stable_s);
    states.stable_change_s = stable_change_s;
    let (mut h, ctx) = setup_with(config);
    h.epochs_until(T0);
    h.on_announcement(&arrival("S1", T0, T0 + 16 * MIN))
        .unwrap();
    h.on_announcement(&arrival("S2", T0, T0 + 16 * MIN))
        .unwrap();
    let mut w = h.epochs_until(T0 + MIN).unwrap();
    let fresh = decide(&w, &ctx).unwrap();
    let (s1, s2) = (slot(&fresh, "S1"), slot(&fresh, "S2"));
    assert_ne!(s1.runway, s2.runway, "fresh, each on its own runway");
    let mut advised = s1.clone();
    advised.runway = s2.runway.clone();
    advised.time_ms = s2.time_ms + 2 * MIN;
    w.previous = vec![advised.clone(), s2.clone()];
    (fresh, advised, decide(&w, &ctx).unwrap())
}

#[test]
fn an_advised_flight_changes_runway_only_when_the_delay_saved_pays_for_it() {
    // Unstable (stable only from 10 minutes out): a change costs 30 s, and S1 on its own
    // runway saves more: it goes back there.
    let (fresh, _, r) = replanned_with_advice_behind_s2(700.0, 1800.0);
    assert_eq!(slot(&r, "S1").runway, slot(&fresh, "S1").runway);
    // Stable, at 1,800 s a change: it stays on the runway it was advised.
    let (_, advised, r) = replanned_with_advice_behind_s2(1080.0, 1800.0);
    assert_eq!(slot(&r, "S1").runway, advised.runway);
}

#[test]
fn bad_announcements_are_refused_with_the_flight_and_the_reason() {
    let mut h = horizon();
    let mut unknown_class = arrival("C1", T0, T0 + 10 * MIN);
    unknown_class.wake_class = "SUPER".into();
    let r = h.on_announcement(&unknown_class).unwrap_err();
    assert_eq!(r.flight_id.as_deref(), Some("C1"));
    assert!(r.reason.contains("wake_class \"SUPER\""), "{}", r.reason);
    let mut times = arrival("C2", T0, T0 + 10 * MIN);
    times.ready_ms = times.target_ms + 700_000;
    assert!(
        h.on_announcement(&times)
            .unwrap_err()
            .reason
            .contains("ready_ms is after the due time")
    );
    let mut empty = arrival(" ", T0, T0 + 10 * MIN);
    empty.flight_id = "  ".into();
    assert!(
        h.on_announcement(&empty)
            .unwrap_err()
            .reason
            .contains("flight_id is empty")
    );
    assert_eq!(h.stats().rejected, 3);
    assert_eq!(h.stats().flights, 0);
}

#[test]
fn messages_dated_absurdly_or_far_ahead_are_refused_before_they_move_anything() {
    let mut h = horizon();
    // Before any message, any real time may start bus time; none outside 1970..9999.
    assert!(h.check_time(T0, false).is_ok());
    for t in [-1, i64::MAX, i64::MIN] {
        let r = h.check_time(t, true).unwrap_err();
        assert!(
            r.reason.contains("outside 1970-01-01 to 9999-12-31"),
            "{}",
            r.reason
        );
    }
    h.epochs_until(T0);
    // A flight message more than horizon.max_time_ahead_s (6 h) ahead is refused; a clock
    // tick may jump (a replay skips a quiet night with one tick).
    let seven_hours = T0 + 7 * 60 * MIN;
    let r = h.check_time(seven_hours, false).unwrap_err();
    assert!(
        r.reason.contains("horizon.max_time_ahead_s"),
        "{}",
        r.reason
    );
    assert!(h.check_time(T0 + 5 * 60 * MIN, false).is_ok());
    assert!(h.check_time(seven_hours, true).is_ok());
    // Flight times that would overflow the planning arithmetic are refused, not a panic.
    for edit in [
        |a: &mut FlightAnnouncement| a.target_ms = i64::MAX,
        |a: &mut FlightAnnouncement| a.ready_ms = i64::MIN,
        |a: &mut FlightAnnouncement| a.due_ms = Some(i64::MAX),
        |a: &mut FlightAnnouncement| a.system_arrival_ms = -5,
    ] {
        let mut a = arrival("X1", T0, T0 + 10 * MIN);
        edit(&mut a);
        let r = h.on_announcement(&a).unwrap_err();
        assert!(r.reason.contains("outside 1970-01-01"), "{}", r.reason);
    }
    assert_eq!(h.stats().rejected, 4);
    assert_eq!(h.stats().flights, 0);
}

#[test]
fn the_end_of_the_input_plans_every_flight_left_and_a_jump_in_time_is_cheap() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    h.on_announcement(&arrival("D1", T0, T0 + 15 * MIN))
        .unwrap();
    h.on_announcement(&arrival("D2", T0, T0 + 45 * MIN))
        .unwrap();
    let w = h.epochs_until(T0 + MIN).unwrap();
    assert_eq!(ids(&w), ["D1"]);
    answer(&mut h, &ctx, &w);
    // One message dated ten years ahead: the epochs up to it still come in order (D1
    // freezes, D2 enters the horizon at T0 + 25 min and freezes later); then nothing is left
    // and the clock jumps instead of stepping through every epoch in between.
    let far = T0 + 10 * 365 * 24 * 60 * MIN;
    let w = h.epochs_until(far).unwrap();
    assert_eq!(w.header.bus_time_ms, T0 + 25 * MIN);
    assert_eq!(ids(&w), ["D2"]);
    assert!(h.frozen_slot("D1").is_some());
    answer(&mut h, &ctx, &w);
    assert!(
        h.epochs_until(far).is_none(),
        "D2 freezes; nothing is left to plan"
    );
    assert!(h.frozen_slot("D2").is_some());
    assert!(h.stats().epochs_skipped > 5_000_000);
    let w = h.finish(far).expect("a last window");
    assert!(w.last && w.flights.is_empty());
    assert!(h.finished());
}

#[test]
fn settings_that_cannot_work_exit_naming_the_key() {
    for (text, key) in [
        ("[horizon]\nreplan_s = 0.0\n", "horizon.replan_s"),
        (
            "[horizon]\nfreeze_s = { arrival = -1.0, departure = 300.0 }\n",
            "horizon.freeze_s.arrival",
        ),
        (
            "[horizon]\nmin_lead_s = { arrival = -5.0, departure = 120.0 }\n",
            "horizon.min_lead_s.arrival",
        ),
        (
            "[horizon]\nmin_lead_s = { arrival = 300.0, departure = 400.0 }\n",
            "horizon.freeze_s.departure",
        ),
        ("[horizon]\nwindow_s = 500.0\n", "horizon.window_s"),
        (
            "[horizon]\ndecision_timeout_s = inf\n",
            "horizon.decision_timeout_s",
        ),
        (
            "[horizon]\narrival_delay_weight = 0.0\n",
            "horizon.arrival_delay_weight",
        ),
        (
            "[horizon]\nmax_time_ahead_s = 0.0\n",
            "horizon.max_time_ahead_s",
        ),
        (
            "[horizon]\nrecommend_weights = [0.9, -0.1]\n",
            "horizon.recommend_weights",
        ),
        // Every section validates itself at load, not when it is first used.
        (
            "[day]\ntime_zone = \"Mars/Olympus_Mons\"\n",
            "day.time_zone",
        ),
        ("[day]\nstart_hour = 9\nend_hour = 8\n", "day.end_hour"),
        ("[bus]\nmode = \"router\"\n", "bus.mode"),
        ("[bus]\nlisten = [\"127.0.0.1:7447\"]\n", "bus.listen[0]"),
        ("[bus]\nmode = \"client\"\n", "bus.connect"),
        ("[run]\nflush_ms = 0\n", "run.flush_ms"),
        (
            "[adapter]\nmax_time_jump_s = -1.0\n",
            "adapter.max_time_jump_s",
        ),
        (
            "[horizon]\nmax_delay_over_fcfs_s = { arrival = 60.0, departure = -1.0 }\n",
            "horizon.max_delay_over_fcfs_s.departure",
        ),
        // Frozen ≤ super-stable ≤ stable ≤ the planning horizon.
        (
            "[horizon.stability.states]\nsuper_stable_s = { arrival = 500.0, departure = 420.0 }\n",
            "horizon.stability.states.super_stable_s.arrival",
        ),
        (
            "[horizon.stability.states]\nstable_s = { arrival = 1080.0, departure = 400.0 }\n",
            "horizon.stability.states.stable_s.departure",
        ),
        (
            "[horizon.stability.states]\nstable_s = { arrival = 1300.0, departure = 900.0 }\n",
            "horizon.stability.states.stable_s.arrival",
        ),
        (
            "[horizon.stability.states]\nstable_change_s = -1.0\n",
            "horizon.stability.states.stable_change_s",
        ),
        // The planning policy belongs to the horizon, not to the study's optimizer.
        (
            "[optimizer]\narrival_delay_weight = 2.0\n",
            "arrival_delay_weight",
        ),
    ] {
        let e = RosaConfig::from_toml(text, "test.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(key), "{text}: {e}");
    }
}

#[test]
fn the_shipped_settings_are_the_compiled_defaults() {
    let shipped =
        RosaConfig::from_toml(rosa_stream::config::DEFAULT_ROSA_TOML, "rosa.toml").unwrap();
    let mut defaults = RosaConfig::default();
    // `[search]` alone differs: the file holds the published benchmark tuning, the compiled
    // default is the engine's own (the benchmark functions use it).
    assert_ne!(shipped.search, defaults.search);
    defaults.core.search = shipped.search.clone();
    assert_eq!(shipped, defaults);
}

#[test]
fn the_frozen_tail_keeps_recent_operations_and_each_runways_last() {
    // (runway, time): runway 1's only op is old but is its last.
    let ops = [(0, 0.0), (0, 500.0), (1, 10.0), (0, 900.0)];
    assert_eq!(frozen_tail(&ops, 1000.0, 200.0), vec![2, 3]);
    assert_eq!(frozen_tail(&ops, 1000.0, 600.0), vec![1, 2, 3]);
}

#[test]
fn the_codec_round_trips_and_refuses_what_it_cannot_read() {
    let a = arrival("E1", 1_000, 900_000);
    let bytes = encode(&a);
    assert_eq!(decode::<FlightAnnouncement>(&bytes), Ok(a.clone()));
    // An unknown schema version is named.
    let mut future = a.clone();
    future.header.schema = 99;
    match decode::<FlightAnnouncement>(&encode(&future)) {
        Err(CodecError::UnknownSchema {
            found: 99,
            oldest: 2,
            expected: SCHEMA_VERSION,
        }) => {}
        other => panic!("{other:?}"),
    }
    // Garbage, truncation and trailing bytes.
    assert!(matches!(
        decode::<FlightAnnouncement>(b"\x01"),
        Err(CodecError::Malformed { .. })
    ));
    assert!(matches!(
        decode::<FlightAnnouncement>(&bytes[..bytes.len() - 3]),
        Err(CodecError::Malformed { .. })
    ));
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        decode::<FlightAnnouncement>(&longer),
        Err(CodecError::Trailing(1))
    );
    // A length prefix of 256 TB (what fuzzing found) is refused, not allocated.
    let mut huge = encode(&Header::at(5));
    huge.push(253);
    huge.extend_from_slice(&0xFFFF_FFFF_FFFFu64.to_le_bytes());
    huge.extend_from_slice(b"abc");
    assert!(matches!(
        decode::<FlightAnnouncement>(&huge),
        Err(CodecError::Malformed { .. })
    ));
    // Another type's bytes do not pass for this one.
    let tick = encode(&ClockTick {
        header: Header::at(5),
        final_tick: true,
    });
    assert!(decode::<FlightAnnouncement>(&tick).is_err());
    assert_eq!(rosa_bus::codec::header(&tick).unwrap().bus_time_ms, 5);
}

#[test]
fn a_study_job_carries_the_shipped_config_and_airport_exactly() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = RosaConfig::load(&root.join("config/rosa.toml")).unwrap();
    config.optimizer.recommend_weights = [0.6, 0.4];
    let (airport_toml, airport_file) = config.airport_text("iad", None).unwrap();
    let airport = rosa_core::airport::Airport::from_toml(&airport_toml, &airport_file).unwrap();
    let job = StudyJob {
        header: Header::at(5),
        job: 3,
        config: config.core.clone(),
        airport_toml,
        airport_file,
        config_digest: rosa_stream::decide::core_digest(&config.core, &airport),
        scenario: 2,
        seed: 4,
        replications: 50,
        budget: rosa_core::optimizer::SearchBudget {
            evaluations: None,
            wall_ms: Some(5000),
        },
    };
    let back: StudyJob = decode(&encode(&job)).unwrap();
    // Only where the config was read from stays behind; the worker needs none of it.
    let mut expected = job.clone();
    expected.config.dir = None;
    assert_eq!(back, expected);
    // What a worker rebuilds from the job is what the coordinator loaded.
    let rebuilt =
        rosa_core::airport::Airport::from_toml(&back.airport_toml, &back.airport_file).unwrap();
    let loaded = config.airport("iad", None).unwrap();
    assert_eq!(format!("{rebuilt:?}"), format!("{loaded:?}"));
    assert_eq!(
        rosa_stream::decide::core_digest(&back.config, &rebuilt),
        job.config_digest
    );
}

#[test]
fn no_flight_is_planned_later_than_the_windows_fcfs_plan_plus_the_cap() {
    // A bunch of arrivals alternating Heavy and Small: re-sequencing them saves separation
    // (Small behind Heavy costs most) at the expense of the Smalls.
    let mut config = RosaConfig::default();
    config.horizon.method = "sbo".into();
    let (mut h, ctx) = setup_with(config.clone());
    let airport = ctx.airport.clone();
    h.epochs_until(T0);
    for k in 0..16 {
        let mut a = arrival(&format!("B{k}"), T0, T0 + 12 * MIN + k * 20_000);
        a.wake_class = if k % 2 == 0 { "H" } else { "S" }.into();
        h.on_announcement(&a).unwrap();
    }
    let w = h.epochs_until(T0 + MIN).unwrap();
    let instance = window_instance(&w, &airport).unwrap();
    let fcfs = rosa_core::heuristics::fcfs(&instance, rosa_core::timetable::TimingPolicy::Earliest);
    // The most any flight is planned after its FCFS slot.
    let worst_over_fcfs = |r: &RecommendedSchedule| {
        r.slots
            .iter()
            .map(|s| {
                let f = instance.flight_index(&s.flight_id).unwrap();
                let own = w.start_ms + (fcfs.schedule.slot_of(f).unwrap().time_s * 1e3) as i64;
                s.time_ms - own
            })
            .max()
            .unwrap()
    };
    let capped = decide(&w, &ctx).unwrap();
    assert!(!capped.stats.fell_back);
    assert!(
        worst_over_fcfs(&capped) <= 60_000,
        "{}",
        worst_over_fcfs(&capped)
    );
    config.horizon.max_delay_over_fcfs_s = None;
    let free = decide(&w, &DecisionContext::new(config, airport)).unwrap();
    assert!(
        worst_over_fcfs(&free) > 60_000,
        "{}",
        worst_over_fcfs(&free)
    );
}

#[test]
fn an_overloaded_window_keeps_the_delay_cap_over_fcfs_whatever_is_late() {
    // The same bunch with due times a minute after their targets: some arrival is late in
    // every plan, so no candidate keeps every rule. The plan published is still the search's,
    // no flight later than FCFS plus the cap (the greedy rule, which knows no cap, would
    // keep passing over a flight at every re-plan).
    let mut config = RosaConfig::default();
    config.horizon.method = "sbo".into();
    let (mut h, ctx) = setup_with(config);
    let airport = ctx.airport.clone();
    h.epochs_until(T0);
    for k in 0..16 {
        let mut a = arrival(&format!("B{k}"), T0, T0 + 12 * MIN + k * 20_000);
        a.wake_class = if k % 2 == 0 { "H" } else { "S" }.into();
        a.due_ms = Some(a.target_ms + MIN);
        h.on_announcement(&a).unwrap();
    }
    let w = h.epochs_until(T0 + MIN).unwrap();
    let instance = window_instance(&w, &airport).unwrap();
    let fcfs = rosa_core::heuristics::fcfs(&instance, rosa_core::timetable::TimingPolicy::Earliest);
    let r = decide(&w, &ctx).unwrap();
    assert!(!r.late_flights.is_empty(), "the window is overloaded");
    assert!(!r.stats.fell_back);
    assert_eq!(r.method, "sbo");
    for s in &r.slots {
        let f = instance.flight_index(&s.flight_id).unwrap();
        let own = w.start_ms + (fcfs.schedule.slot_of(f).unwrap().time_s * 1e3) as i64;
        assert!(s.time_ms - own <= 60_000, "{s:?}: FCFS at {own}");
    }
}

fn runway_config(now: i64, configuration: &str, effective_ms: i64) -> RunwayConfigChange {
    RunwayConfigChange {
        header: Header::at(now),
        configuration: configuration.into(),
        effective_ms,
        reason: "test".into(),
        source: "test".into(),
    }
}

/// The runway ends a window lets take new flights.
fn active(w: &PlanningWindow) -> Vec<(&str, bool, bool)> {
    w.runways
        .iter()
        .filter(|r| r.arrivals || r.departures)
        .map(|r| (r.id.as_str(), r.arrivals, r.departures))
        .collect()
}

#[test]
fn a_runway_configuration_change_is_planned_from_its_time_on_and_frozen_slots_stay() {
    let (mut h, ctx) = setup();
    h.epochs_until(T0);
    h.on_announcement(&arrival("A1", T0, T0 + 14 * MIN))
        .unwrap();
    let w0 = h.epochs_until(T0 + MIN).unwrap();
    let scenario_2 = vec![
        ("19C", true, false),
        ("19L", true, true),
        ("30", false, true),
    ];
    assert_eq!(active(&w0), scenario_2);
    let a1 = slot(&answer(&mut h, &ctx, &w0), "A1").clone();
    // Unknown configurations and changes in the past are refused with the reason.
    let e = h
        .on_runway_config(&runway_config(T0 + MIN, "west", T0 + 20 * MIN))
        .unwrap_err();
    assert!(
        e.reason.contains("unknown runway configuration \"west\""),
        "{}",
        e.reason
    );
    assert!(e.reason.contains("north-west"), "{}", e.reason);
    let e = h
        .on_runway_config(&runway_config(T0 + MIN, "north-west", T0))
        .unwrap_err();
    assert!(e.reason.contains("cannot be in the past"), "{}", e.reason);
    // Runway 30 alone from T0 + 16 min; a flight due after it is announced before.
    h.on_runway_config(&runway_config(T0 + MIN, "north-west", T0 + 16 * MIN))
        .unwrap();
    h.on_announcement(&arrival("A2", T0 + MIN, T0 + 19 * MIN))
        .unwrap();
    let mut before = 0;
    let mut change_window = None;
    for k in 2..=30 {
        let Some(w) = h.epochs_until(T0 + k * MIN) else {
            continue;
        };
        let r = answer(&mut h, &ctx, &w);
        let epoch = w.header.bus_time_ms;
        if epoch < T0 + 16 * MIN {
            before += 1;
            assert_eq!(active(&w), scenario_2, "window {}", w.index);
            // No slot at or after the change froze on a runway the change takes away.
            assert!(
                w.frozen
                    .iter()
                    .all(|z| z.time_ms < T0 + 16 * MIN || z.runway == "30")
            );
        } else {
            change_window.get_or_insert(w.clone());
            assert_eq!(active(&w), vec![("30", true, true)], "window {}", w.index);
            assert!(r.slots.iter().all(|s| s.runway == "30"), "{r:?}");
            // A1 froze on its runway before the change and stays there.
            if let Some(z) = w.frozen.iter().find(|z| z.flight_id == "A1") {
                assert_eq!(
                    (z.runway.as_str(), z.time_ms),
                    (a1.runway.as_str(), a1.time_ms)
                );
                assert!(w.runways.iter().any(|r| r.id == a1.runway));
            }
        }
    }
    assert!(before > 0);
    let w = change_window.expect("windows after the change");
    assert_eq!(
        w.header.bus_time_ms,
        T0 + 16 * MIN,
        "an epoch at the change"
    );
    assert_eq!(w.trigger, "runway configuration north-west in effect");
    assert!(ids(&w).contains(&"A2"), "A2 planned again on 30");
    assert_eq!(h.frozen_slot("A1"), Some((a1.runway.clone(), a1.time_ms)));
    assert_eq!(h.frozen_slot("A2").unwrap().0, "30");
    let stats = h.stats();
    assert_eq!(stats.configuration_changes, 1);
    assert_eq!(stats.rejected, 2);
    assert!(
        stats.held_for_configuration > 0,
        "A2's slot did not freeze on 19C or 19L"
    );
}
