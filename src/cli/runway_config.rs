//! `rosa runway-config ID --at TIME`: a person (the tower supervisor) sets the runway
//! configuration in use from a time on. The change goes on the bus as a `runway-config`
//! message, which the horizon manager, the optimizer and the adapters honour from its time
//! and the recorder keeps like every message.

use std::process::ExitCode;

use clap::Args;
use rosa_bus::Topic;
use rosa_bus::keys::Keys;
use rosa_bus::messages::{Header, RunwayConfigChange};
use rosa_stream::config::RosaConfig;

use super::{BusArgs, bad, input};

#[derive(Args)]
pub struct RunwayConfigArgs {
    /// The configuration: an id of the airport file's `[[configuration]]` (e.g. north,
    /// south, north-west) or `scenario-<n>`.
    pub configuration: String,
    /// When it takes effect, RFC 3339 UTC (2026-12-14T17:00:00Z), on the bus clock (a
    /// replayed day's time in a replay). The horizon manager refuses a time already past.
    #[arg(long)]
    pub at: String,
    /// Why it changes (the wind, who decided); kept in the recording.
    #[arg(long, default_value = "set by the tower supervisor")]
    pub reason: String,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Seconds to wait for a subscriber (the horizon manager, a recorder) before giving up.
    #[arg(long, default_value_t = 30.0)]
    pub wait_for_subscribers: f64,
}

pub fn run(args: RunwayConfigArgs, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    let name = config.traffic.airport.clone();
    let airport = config.airport(&name, None).map_err(input)?;
    // Refuse what the nodes would refuse before touching the bus.
    let known = airport.configurations();
    if !known.iter().any(|c| c.id == args.configuration) {
        let ids: Vec<&str> = known.iter().map(|c| c.id.as_str()).collect();
        return Err(bad(format!(
            "runway configuration \"{}\": {name} has no such configuration (it has {})",
            args.configuration,
            ids.join(", ")
        )));
    }
    let effective_ms = rosa_stream::adapters::jsonl::parse_time(&args.at)
        .map_err(|e| bad(format!("--at {}: {}", args.at, e.reason)))?;
    args.bus.apply(&mut config)?;
    let change = RunwayConfigChange {
        header: Header::now(),
        configuration: args.configuration.clone(),
        effective_ms,
        reason: args.reason.clone(),
        source: "supervisor".into(),
    };
    let keys = Keys::new(&name);
    let key = keys.key(Topic::RunwayConfig);
    super::publish_as_supervisor(
        &config,
        &key,
        rosa_bus::encode(&change),
        args.wait_for_subscribers,
    )?;
    println!("{}", serde_json::to_string(&change)?);
    Ok(ExitCode::SUCCESS)
}
