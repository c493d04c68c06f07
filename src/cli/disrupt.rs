//! `rosa disrupt close|go-around|not-ready|priority`: a person (the tower supervisor) tells
//! rosa of a disruption. It goes on the bus as a `disruptions` message, which the horizon
//! manager answers at once and the recorder keeps like every message.

use std::process::ExitCode;

use clap::{Args, Subcommand};
use rosa_bus::Topic;
use rosa_bus::keys::Keys;
use rosa_bus::messages::{Disruption, DisruptionEvent, Header, PriorityLevel};
use rosa_stream::config::RosaConfig;

use super::{BusArgs, bad, input};

#[derive(Args)]
pub struct DisruptArgs {
    #[command(subcommand)]
    pub event: DisruptEvent,
    /// The disruption's id (default: made from the event and the time); a later message with
    /// the same id replaces a closure (reopen early, or cancel).
    #[arg(long, global = true)]
    pub id: Option<String>,
    /// Why; kept in the recording.
    #[arg(long, global = true, default_value = "set by the tower supervisor")]
    pub reason: String,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Seconds to wait for a subscriber (the horizon manager, a recorder) before giving up.
    #[arg(long, global = true, default_value_t = 30.0)]
    pub wait_for_subscribers: f64,
}

#[derive(Subcommand)]
pub enum DisruptEvent {
    /// A runway end (and its physical runway) closed from a time until another.
    Close {
        /// A runway end of the airport (19C, 01R, …).
        runway: String,
        /// When it closes, RFC 3339 UTC on the bus clock (2026-12-14T17:30:00Z).
        #[arg(long)]
        from: String,
        /// When it reopens (the same id with a new --until reopens it early).
        #[arg(long)]
        until: String,
    },
    /// An arrival missed its approach at a time.
    GoAround {
        /// The announced arrival's flight id.
        flight: String,
        /// When it missed its approach, RFC 3339 UTC.
        #[arg(long)]
        at: String,
    },
    /// A departure cannot go before a time.
    NotReady {
        /// The announced departure's flight id.
        flight: String,
        /// The earliest it can take off now, RFC 3339 UTC.
        #[arg(long)]
        ready: String,
    },
    /// A flight goes first.
    Priority {
        /// The announced flight's id.
        flight: String,
        #[arg(long, value_parser = ["emergency", "medical", "special"])]
        level: String,
    },
}

pub fn run(args: DisruptArgs, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    let name = config.traffic.airport.clone();
    let airport = config.airport(&name, None).map_err(input)?;
    let time = |flag: &str, text: &str| {
        rosa_stream::adapters::jsonl::parse_time(text)
            .map_err(|e| bad(format!("--{flag} {text}: {}", e.reason)))
    };
    // Refuse what the nodes would refuse and can be known here, before touching the bus.
    let (event, what) = match &args.event {
        DisruptEvent::Close {
            runway,
            from,
            until,
        } => {
            if airport.find_end(runway).is_none() {
                return Err(bad(format!(
                    "runway {runway}: {name} has no such runway end"
                )));
            }
            let (from_ms, until_ms) = (time("from", from)?, time("until", until)?);
            if until_ms < from_ms {
                return Err(bad(format!("--until {until} is before --from {from}")));
            }
            let event = DisruptionEvent::RunwayClosure {
                runway: runway.clone(),
                from_ms,
                until_ms,
            };
            (event, format!("closure-{runway}-{from_ms}"))
        }
        DisruptEvent::GoAround { flight, at } => {
            let at_ms = time("at", at)?;
            let event = DisruptionEvent::GoAround {
                flight_id: flight.clone(),
                at_ms,
            };
            (event, format!("go-around-{flight}-{at_ms}"))
        }
        DisruptEvent::NotReady { flight, ready } => {
            let ready_ms = time("ready", ready)?;
            let event = DisruptionEvent::NotReady {
                flight_id: flight.clone(),
                ready_ms,
            };
            (event, format!("not-ready-{flight}-{ready_ms}"))
        }
        DisruptEvent::Priority { flight, level } => {
            let level = match level.as_str() {
                "emergency" => PriorityLevel::Emergency,
                "medical" => PriorityLevel::Medical,
                _ => PriorityLevel::Special,
            };
            let event = DisruptionEvent::Priority {
                flight_id: flight.clone(),
                level,
            };
            (event, format!("priority-{flight}"))
        }
    };
    args.bus.apply(&mut config)?;
    let disruption = Disruption {
        header: Header::now(),
        id: args.id.clone().unwrap_or(what),
        event,
        reason: args.reason.clone(),
        source: "supervisor".into(),
    };
    let key = Keys::new(&name).key(Topic::Disruption);
    super::publish_as_supervisor(
        &config,
        &key,
        rosa_bus::encode(&disruption),
        args.wait_for_subscribers,
    )?;
    println!("{}", serde_json::to_string(&disruption)?);
    Ok(ExitCode::SUCCESS)
}
