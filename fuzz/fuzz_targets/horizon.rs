//! The horizon manager fed any sequence of messages — announcements, updates, cancellations,
//! clock ticks and decisions (real greedy ones, altered ones, ones for other windows), with
//! any times — the way the horizon node feeds it: never a panic, windows in order, and a
//! frozen slot never moves.
#![no_main]

use std::collections::HashMap;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use rosa_bus::messages::*;
use rosa_stream::config::RosaConfig;
use rosa_stream::decide::{DecisionContext, decide};
use rosa_stream::horizon::Horizon;

/// The shipped day, on the cadence grid.
const T0: i64 = 1_781_000_000_000 - 1_781_000_000_000 % 3_600_000;

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Time {
    /// Seconds after T0.
    Near(u16),
    /// Seconds before or after T0, far.
    Far(i32),
    Raw(i64),
}

impl Time {
    fn ms(self) -> i64 {
        match self {
            Time::Near(s) => T0 + i64::from(s) * 1000,
            Time::Far(s) => T0 + i64::from(s) * 1000,
            Time::Raw(t) => t,
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Message {
    Announce {
        now: Time,
        flight: u8,
        departure: bool,
        class: u8,
        ready: Time,
        target: Time,
        due: Option<Time>,
    },
    Update {
        now: Time,
        flight: u8,
        ready: Option<Time>,
        target: Option<Time>,
        due: Option<Time>,
    },
    Cancel {
        now: Time,
        flight: u8,
    },
    Tick {
        now: Time,
        last: bool,
    },
    /// The awaited window's decision, its slots moved by these seconds.
    Decide { shifts: Vec<i16> },
    /// A decision for another window index.
    DecideOther { index: i64, flight: u8, time: Time },
    GiveUp,
}

const CLASSES: [&str; 5] = ["L", "M", "H", "J", "X"];

/// The shipped config (greedy decisions), its window template and decision context, made
/// once (reading them dominates a run otherwise).
struct Shipped {
    config: RosaConfig,
    template: rosa_stream::horizon::WindowTemplate,
    classes: rosa_core::model::ClassSet,
    ctx: DecisionContext,
}

fn shipped() -> &'static Shipped {
    static SHIPPED: std::sync::OnceLock<Shipped> = std::sync::OnceLock::new();
    SHIPPED.get_or_init(|| {
        let mut config = RosaConfig::default();
        config.horizon.method = "greedy".into();
        let airport = config.airport("iad", None).expect("the shipped airport");
        let budget = BudgetSpec {
            evaluations: Some(50),
            wall_ms: None,
        };
        let (template, classes) =
            rosa_stream::template::window_template(&config, &airport, "iad", budget)
                .expect("the shipped template");
        let ctx = DecisionContext::new(config.clone(), airport);
        Shipped {
            config,
            template,
            classes,
            ctx,
        }
    })
}

fuzz_target!(|messages: Vec<Message>| {
    let shipped = shipped();
    let ctx = &shipped.ctx;
    let mut h = Horizon::new(
        shipped.config.horizon.clone(),
        shipped.template.clone(),
        shipped.classes.clone(),
    );
    let mut bus = i64::MIN;
    let mut pending: Option<PlanningWindow> = None;
    let mut last_index = i64::MIN;
    let mut frozen: HashMap<String, (String, i64)> = HashMap::new();
    let mut issued = |w: PlanningWindow, pending: &mut Option<PlanningWindow>| {
        assert!(w.index > last_index, "window {} after {last_index}", w.index);
        last_index = w.index;
        *pending = Some(w);
    };
    let id = |f: u8| format!("F{f}");
    for m in &messages {
        if h.finished() {
            break;
        }
        if let Some(w) = h.poll() {
            issued(w, &mut pending);
        }
        let (now, tick) = match m {
            Message::Announce { now, .. }
            | Message::Update { now, .. }
            | Message::Cancel { now, .. } => (Some(now.ms()), false),
            Message::Tick { now, .. } => (Some(now.ms()), true),
            _ => (None, false),
        };
        if let Some(t) = now {
            if h.awaiting() {
                // The node reads no input while a decision is outstanding.
                continue;
            }
            if h.check_time(t, tick).is_err() {
                continue;
            }
            bus = bus.max(t);
            if let Some(w) = h.epochs_until(bus) {
                issued(w, &mut pending);
                continue;
            }
        }
        match m {
            Message::Announce {
                now,
                flight,
                departure,
                class,
                ready,
                target,
                due,
            } => {
                let _ = h.on_announcement(&FlightAnnouncement {
                    header: Header::at(now.ms()),
                    flight_id: id(*flight),
                    callsign: None,
                    icao_type: None,
                    operation: if *departure {
                        OperationKind::Departure
                    } else {
                        OperationKind::Arrival
                    },
                    wake_class: CLASSES[usize::from(*class) % CLASSES.len()].into(),
                    wake_class_assumed: false,
                    system_arrival_ms: now.ms(),
                    ready_ms: ready.ms(),
                    target_ms: target.ms(),
                    due_ms: due.map(Time::ms),
                    source: "fuzz".into(),
                });
            }
            Message::Update {
                now,
                flight,
                ready,
                target,
                due,
            } => {
                let _ = h.on_update(&FlightUpdate {
                    header: Header::at(now.ms()),
                    flight_id: id(*flight),
                    ready_ms: ready.map(Time::ms),
                    target_ms: target.map(Time::ms),
                    due_ms: due.map(Time::ms),
                    source: "fuzz".into(),
                });
            }
            Message::Cancel { now, flight } => {
                let _ = h.on_cancel(&FlightCancellation {
                    header: Header::at(now.ms()),
                    flight_id: id(*flight),
                    reason: "fuzz".into(),
                    source: "fuzz".into(),
                });
            }
            Message::Tick { now, last } => {
                if *last && let Some(w) = h.finish(bus.max(now.ms())) {
                    issued(w, &mut pending);
                }
            }
            Message::Decide { shifts } => {
                if let Some(w) = pending.take()
                    && let Ok(mut r) = decide(&w, ctx)
                {
                    for (slot, shift) in r.slots.iter_mut().zip(shifts) {
                        slot.time_ms = slot.time_ms.saturating_add(i64::from(*shift) * 1000);
                    }
                    h.on_decision(&r);
                }
            }
            Message::DecideOther { index, flight, time } => {
                if let Some(w) = &pending
                    && let Ok(mut r) = decide(w, ctx)
                {
                    r.window_index = *index;
                    if let Some(s) = r.slots.first_mut() {
                        s.flight_id = id(*flight);
                        s.time_ms = time.ms();
                    }
                    h.on_decision(&r);
                }
            }
            Message::GiveUp => h.give_up_waiting(),
        }
        // While a flight is frozen its slot stays (a flight that left may come back anew).
        for f in 0..=u8::MAX {
            let fid = id(f);
            match h.frozen_slot(&fid) {
                Some(slot) => {
                    let was = frozen.entry(fid.clone()).or_insert_with(|| slot.clone());
                    assert_eq!(*was, slot, "the frozen slot of {fid} moved");
                }
                None => {
                    frozen.remove(&fid);
                }
            }
        }
    }
});
