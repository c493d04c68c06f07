//! `rosa run`: the streaming system in one process (replay or a feed, every node, the recorder).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rosa::report;
use rosa_stream::config::RosaConfig;

use super::{BudgetArgs, BusArgs, bad, emit, input, missing, runtime};

#[derive(Args, Clone)]
pub struct ReplayArgs {
    /// MCAP file to replay (default: `run.replay`, the shipped day).
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Bus seconds per wall second (default: as fast as the pipeline allows).
    #[arg(long, conflicts_with = "max")]
    pub rate: Option<f64>,
    /// As fast as the pipeline allows, waiting for each window's decision (the default).
    #[arg(long)]
    pub max: bool,
    /// Skip this many bus seconds from the file's first message.
    #[arg(long, default_value_t = 0.0)]
    pub start_offset: f64,
    /// Stop this many bus seconds after the file's first message.
    #[arg(long)]
    pub until: Option<f64>,
    /// Topics to replay (suffixes after rosa/<airport>/), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "flight-arrival,flight-update,flight-cancel,runway-config,disruptions"
    )]
    pub topics: Vec<String>,
    /// Play the file this many times, each pass shifted in time (ids suffixed #n).
    #[arg(long = "loop", default_value_t = 1)]
    pub passes: u32,
}

/// A surveillance feed: a capture file (`-` = stdin) or `tcp://HOST:PORT`.
#[derive(Args, Clone, Default)]
pub struct FeedArgs {
    /// SBS-1 (BaseStation) feed instead of a replay: FILE, `-`, or tcp://HOST:PORT
    /// (dump1090/readsb serve it on port 30003).
    #[arg(long, value_name = "FILE|tcp://HOST:PORT", conflicts_with_all = ["jsonl", "readsb", "opensky", "replay"])]
    pub sbs: Option<String>,
    /// JSON-lines surveillance feed instead of a replay: FILE, `-`, or tcp://HOST:PORT.
    #[arg(long, value_name = "FILE|tcp://HOST:PORT", conflicts_with_all = ["readsb", "opensky", "replay"])]
    pub jsonl: Option<String>,
    /// readsb/dump1090 `aircraft.json` snapshots instead of a replay, one document per line:
    /// FILE, `-`, or tcp://HOST:PORT; with `--poll`, a live file or http:// URL read again
    /// every period.
    #[arg(long, value_name = "FILE|URL", conflicts_with_all = ["opensky", "replay"])]
    pub readsb: Option<String>,
    /// OpenSky `/api/states/all` responses instead of a replay, one per line: FILE, `-`, or
    /// tcp://HOST:PORT; with `--poll`, a file or http:// URL read again every period.
    #[arg(long, value_name = "FILE|URL", conflicts_with = "replay")]
    pub opensky: Option<String>,
    #[command(flatten)]
    pub tuning: FeedTuning,
}

/// How a feed is read, for `rosa run` and the adapter nodes alike.
#[derive(Args, Clone, Default)]
pub struct FeedTuning {
    /// CSV mapping ICAO 24-bit addresses to aircraft types (default: `adapter.aircraft_db`).
    #[arg(long)]
    pub aircraft_db: Option<PathBuf>,
    /// CSV of flight plans: callsign, destination, and optionally origin and icao_type
    /// (default: `adapter.flight_plans`). A plan's destination decides whether a track is an
    /// arrival here.
    #[arg(long)]
    pub flight_plans: Option<PathBuf>,
    /// The SBS receiver's clock offset from UTC, minutes (default:
    /// `adapter.sbs_utc_offset_minutes`; dump1090 writes local time).
    #[arg(long, allow_hyphen_values = true)]
    pub utc_offset_minutes: Option<i32>,
    /// TCP feeds: stop after this many failed reconnection attempts in a row (polled files:
    /// failed reads; default: never).
    #[arg(long)]
    pub give_up_after: Option<u32>,
    /// Snapshot feeds: re-read FILE or an http:// URL every this many seconds, each new
    /// content one snapshot (a receiver's live `aircraft.json`, e.g.
    /// /run/readsb/aircraft.json or http://HOST/tar1090/data/aircraft.json); live pacing.
    #[arg(long, value_name = "SECONDS")]
    pub poll: Option<f64>,
}

impl FeedTuning {
    pub fn apply(&self, config: &mut RosaConfig) {
        if let Some(m) = self.utc_offset_minutes {
            config.adapter.sbs_utc_offset_minutes = m;
        }
    }
}

#[derive(Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub replay: ReplayArgs,
    #[command(flatten)]
    pub feed: FeedArgs,
    /// Recording to write (default: run.record_dir/<UTC timestamp>.mcap).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Do not record.
    #[arg(long, conflicts_with = "record")]
    pub no_record: bool,
    #[command(flatten)]
    pub budget: BudgetArgs,
    #[command(flatten)]
    pub bus: BusArgs,
    /// Airport (default: `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Before replaying, wait up to this many seconds for a subscriber in another process
    /// to the recommended schedules.
    #[arg(long)]
    pub wait_remote: Option<f64>,
    #[arg(long)]
    pub json: bool,
}

/// Adapter options from a format, a source spec (FILE, `-`, tcp://HOST:PORT) and a rate.
pub fn adapter_options(
    format: rosa_stream::adapters::FeedFormat,
    spec: &str,
    rate: Option<f64>,
    tuning: &FeedTuning,
) -> anyhow::Result<rosa_nodes::adapter::AdapterOptions> {
    let (aircraft_db, give_up_after) = (tuning.aircraft_db.clone(), tuning.give_up_after);
    use rosa_nodes::clock::Pacing;
    use rosa_nodes::source::LineSource;
    let source = match (tuning.poll, spec.strip_prefix("tcp://")) {
        (Some(every), _) => {
            if !format.is_snapshot() {
                return Err(bad("--poll reads snapshot feeds (--readsb, --opensky)"));
            }
            if !(every.is_finite() && every > 0.0 && every <= 3600.0) {
                return Err(bad(format!(
                    "--poll must be 0 to 3600 seconds, found {every}"
                )));
            }
            use rosa_nodes::source::PollTarget;
            let target = if spec.starts_with("http://") {
                PollTarget::Http(spec.to_owned())
            } else if spec == "-" || spec.starts_with("tcp://") || spec.contains("://") {
                return Err(bad(format!(
                    "--poll reads a file or an http:// URL, found {spec}"
                )));
            } else {
                PollTarget::File(PathBuf::from(spec))
            };
            LineSource::Polled {
                target,
                every: std::time::Duration::from_secs_f64(every),
            }
        }
        (None, _) if spec.starts_with("http://") => {
            return Err(bad(format!(
                "{spec}: an http:// feed is polled (--poll SECONDS)"
            )));
        }
        (None, Some(address)) => {
            if !address.contains(':') {
                return Err(bad(format!("{spec}: expected tcp://HOST:PORT")));
            }
            LineSource::Tcp(address.to_owned())
        }
        (None, None) => {
            let path = PathBuf::from(spec);
            if spec != "-" && !path.is_file() {
                return Err(missing(format!("{spec}: no such feed file")));
            }
            LineSource::File(path)
        }
    };
    if let Some(r) = rate
        && !(r.is_finite() && r > 0.0)
    {
        return Err(bad(format!("--rate must be a positive number, found {r}")));
    }
    let pacing = match (&source, rate) {
        (LineSource::Tcp(_) | LineSource::Polled { .. }, _) => Pacing::Live,
        (LineSource::File(_), Some(r)) => Pacing::Rate(r),
        (LineSource::File(_), None) => Pacing::Max,
    };
    if let Some(db) = &aircraft_db
        && !db.is_file()
    {
        return Err(bad(format!("{}: no such aircraft database", db.display())));
    }
    let flight_plans = tuning.flight_plans.clone();
    if let Some(plans) = &flight_plans
        && !plans.is_file()
    {
        return Err(bad(format!(
            "{}: no such flight plan file",
            plans.display()
        )));
    }
    Ok(rosa_nodes::adapter::AdapterOptions {
        format,
        source,
        pacing,
        give_up_after,
        aircraft_db,
        flight_plans,
    })
}

pub fn topics_of(names: &[String]) -> anyhow::Result<Vec<rosa_bus::Topic>> {
    names
        .iter()
        .map(|n| {
            rosa_bus::Topic::ALL
                .into_iter()
                .find(|t| t.suffix() == n.trim())
                .ok_or_else(|| {
                    bad(format!(
                        "--topics: unknown topic \"{n}\" (known: {})",
                        rosa_bus::Topic::ALL.map(|t| t.suffix()).join(", ")
                    ))
                })
        })
        .collect()
}

pub fn replay_options(
    args: &ReplayArgs,
    config: &RosaConfig,
) -> anyhow::Result<rosa_nodes::replay::ReplayOptions> {
    if let Some(r) = args.rate
        && !(r.is_finite() && r > 0.0)
    {
        return Err(bad(format!("--rate must be a positive number, found {r}")));
    }
    let file = args
        .replay
        .clone()
        .unwrap_or_else(|| PathBuf::from(&config.run.replay));
    if !file.is_file() {
        return Err(missing(format!("{}: no such replay file", file.display())));
    }
    // Refuse what is not MCAP, or of another schema version, before any node starts.
    rosa_bus::recording::RecordingReader::open_to_replay(&file).map_err(input)?;
    replay_settings(args, config, file)
}

/// The replay's settings for `file` (checked by the caller).
pub fn replay_settings(
    args: &ReplayArgs,
    config: &RosaConfig,
    file: PathBuf,
) -> anyhow::Result<rosa_nodes::replay::ReplayOptions> {
    Ok(rosa_nodes::replay::ReplayOptions {
        file,
        rate: args.rate,
        start_offset_s: args.start_offset,
        until_s: args.until,
        topics: topics_of(&args.topics)?,
        passes: args.passes.max(1),
        horizon: config.horizon.clone(),
        decision_timeout: std::time::Duration::from_secs_f64(
            config.horizon.decision_timeout_s.max(1.0) * 2.0,
        ),
    })
}

/// The horizon's budget: the command line's, else `[horizon]`'s.
pub fn window_budget(
    args: BudgetArgs,
    config: &RosaConfig,
) -> anyhow::Result<rosa_bus::messages::BudgetSpec> {
    if args.budget_evals.is_none() && args.budget_ms.is_none() {
        return Ok(config.horizon.budget());
    }
    let b = args.resolve(config)?;
    Ok(rosa_bus::messages::BudgetSpec {
        evaluations: b.evaluations,
        wall_ms: b.wall_ms,
    })
}

pub fn run(args: RunArgs, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    args.bus.apply(&mut config)?;
    let name = args
        .airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(input)?;
    args.feed.tuning.apply(&mut config);
    use rosa_stream::adapters::FeedFormat;
    let f = &args.feed;
    let feed = [
        (FeedFormat::Sbs, &f.sbs),
        (FeedFormat::Jsonl, &f.jsonl),
        (FeedFormat::Readsb, &f.readsb),
        (FeedFormat::Opensky, &f.opensky),
    ]
    .into_iter()
    .find_map(|(format, spec)| spec.as_ref().map(|spec| (format, spec)));
    let feed = match feed {
        Some((format, spec)) => Some(adapter_options(
            format,
            spec,
            args.replay.rate,
            &args.feed.tuning,
        )?),
        None => None,
    };
    let replay = match feed {
        Some(_) => replay_settings(&args.replay, &config, PathBuf::new())?,
        None => replay_options(&args.replay, &config)?,
    };
    let options = rosa_nodes::run::RunOptions {
        feed,
        replay,
        record: if args.no_record {
            None
        } else {
            Some(
                args.record
                    .clone()
                    .unwrap_or_else(|| rosa_nodes::run::default_recording(&config.run.record_dir)),
            )
        },
        budget: window_budget(args.budget, &config)?,
        progress: !args.json,
        wait_remote: args
            .wait_remote
            .map(|s| std::time::Duration::from_secs_f64(s.max(0.0))),
    };
    let summary = runtime()?.block_on(async {
        let session = rosa_nodes::session::open(&config.bus, "run").await?;
        let summary = rosa_nodes::run::run(session.clone(), &config, airport, &name, options).await;
        let _ = session.close().await;
        anyhow::Ok(summary?)
    })?;
    emit(args.json, &summary, || report::run_table(&summary))?;
    Ok(ExitCode::SUCCESS)
}
