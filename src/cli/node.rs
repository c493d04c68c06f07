//! `rosa node …`: one node of the streaming system on its own.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use rosa_stream::config::RosaConfig;

use super::run::{FeedTuning, ReplayArgs, adapter_options, replay_options, window_budget};
use super::{BudgetArgs, BusArgs, bad, input, runtime};

#[derive(Args)]
pub struct AdapterArgs {
    /// A capture file (`-` = standard input).
    #[arg(long, conflicts_with = "connect", required_unless_present = "connect")]
    pub file: Option<PathBuf>,
    /// HOST:PORT of a server streaming lines (dump1090's SBS port is 30003).
    #[arg(long)]
    pub connect: Option<String>,
    /// Files: bus seconds per wall second (default: as fast as the pipeline allows,
    /// waiting for each window's decision). TCP feeds are live.
    #[arg(long)]
    pub rate: Option<f64>,
    #[command(flatten)]
    pub tuning: FeedTuning,
    /// Seconds to wait for the horizon manager and optimizer before starting.
    #[arg(long, default_value_t = 30.0)]
    pub wait_for_subscribers: f64,
    /// zenoh endpoint to listen on (repeatable; `--connect` is the feed's here).
    #[arg(long)]
    pub bus_listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    pub bus_connect: Vec<String>,
    /// The secure bus profile with the certificates in DIR (see `rosa node horizon --help`).
    #[arg(long, value_name = "DIR")]
    pub bus_secure: Option<std::path::PathBuf>,
}

#[derive(Subcommand)]
pub enum NodeCommand {
    /// Flight announcements in, planning windows out.
    Horizon {
        #[command(flatten)]
        bus: BusArgs,
        #[command(flatten)]
        budget: BudgetArgs,
    },
    /// Sealed windows in, checked recommendations out.
    Optimizer {
        #[command(flatten)]
        bus: BusArgs,
    },
    /// Everything under rosa/<airport>/** to MCAP.
    Recorder {
        #[command(flatten)]
        bus: BusArgs,
        /// The recording to write.
        #[arg(long)]
        out: PathBuf,
        /// Stop once the last window's decision is recorded (otherwise: on Ctrl-C).
        #[arg(long)]
        stop_after_last: bool,
    },
    /// SBS-1 surveillance lines in, flight announcements out (`--file` or `--connect`).
    AdapterSbs {
        #[command(flatten)]
        adapter: AdapterArgs,
    },
    /// JSON-lines surveillance records in, flight announcements out.
    AdapterJsonl {
        #[command(flatten)]
        adapter: AdapterArgs,
    },
    /// readsb/dump1090 `aircraft.json` snapshots in (one document per line), flight
    /// announcements out.
    AdapterReadsb {
        #[command(flatten)]
        adapter: AdapterArgs,
    },
    /// OpenSky `/api/states/all` responses in (one per line), flight announcements out.
    AdapterOpensky {
        #[command(flatten)]
        adapter: AdapterArgs,
    },
    /// `rosa bench recorder --remote`'s publisher: once a subscriber (the recorder in
    /// another process) matches, publishes this many clock ticks as fast as the bus takes
    /// them, then exits.
    #[command(hide = true)]
    BenchPublisher {
        #[command(flatten)]
        bus: BusArgs,
        #[arg(long)]
        messages: u64,
    },
    /// Runs study jobs for `rosa bench study --workers N` (one seed of one scenario at a
    /// time) until Ctrl-C; needs no files of its own.
    StudyWorker {
        #[command(flatten)]
        bus: BusArgs,
    },
    /// An MCAP file's inputs onto the bus.
    Replay {
        #[command(flatten)]
        replay: ReplayArgs,
        #[command(flatten)]
        bus: BusArgs,
        /// Seconds to wait for a subscriber of the flight announcements (the horizon
        /// manager) before starting.
        #[arg(long, default_value_t = 30.0)]
        wait_for_subscribers: f64,
    },
}

pub fn run(node: NodeCommand, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    use rosa_bus::keys::Keys;
    let name = config.traffic.airport.clone();
    let airport = config.airport(&name, None).map_err(input)?;
    let keys = Keys::new(&name);
    let rt = runtime()?;
    match node {
        NodeCommand::Horizon { bus, budget } => {
            bus.apply(&mut config)?;
            let budget = window_budget(budget, &config)?;
            let (template, classes) =
                rosa_stream::template::window_template(&config, &airport, &name, budget)
                    .map_err(input)?;
            let horizon =
                rosa_stream::horizon::Horizon::new(config.horizon.clone(), template, classes);
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "horizon").await?;
                let (_stop, rx) = tokio::sync::watch::channel(false);
                let stats = rosa_nodes::horizon::run(session.clone(), keys, horizon, rx).await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!("{}", serde_json::to_string(&stats)?);
        }
        NodeCommand::Optimizer { bus } => {
            bus.apply(&mut config)?;
            let ctx = std::sync::Arc::new(rosa_stream::decide::DecisionContext::new(
                config.clone(),
                airport,
            ));
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "optimizer").await?;
                let (_stop, rx) = tokio::sync::watch::channel(false);
                let stats = rosa_nodes::optimizer::run(session.clone(), keys, ctx, rx).await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!("{}", serde_json::to_string(&stats)?);
        }
        NodeCommand::Recorder {
            bus,
            out,
            stop_after_last,
        } => {
            bus.apply(&mut config)?;
            let flush = std::time::Duration::from_millis(config.run.flush_ms.max(1));
            let count = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "recorder").await?;
                let meta = rosa_stream::recorded_config::recording_metadata(
                    &config,
                    &airport,
                    &name,
                    rosa_stream::recorded_config::RunInput::Bus,
                );
                let mut recorder =
                    rosa_nodes::recorder::Recorder::start(&session, &keys, &out, meta, flush)
                        .await?;
                eprintln!("recording {} to {}", keys.all(), out.display());
                if stop_after_last {
                    recorder.last_decision_written().await;
                } else {
                    tokio::signal::ctrl_c().await?;
                }
                let count = recorder.close().await?;
                let _ = session.close().await;
                anyhow::Ok(count)
            })?;
            eprintln!("recorded {count} messages to {}", out.display());
        }
        NodeCommand::BenchPublisher { bus, messages } => {
            bus.apply(&mut config)?;
            rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "replay").await?;
                let key = keys.key(rosa_bus::Topic::Clock);
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
                if !rosa_nodes::replay::wait_for_match(&session, &key, true, deadline).await? {
                    anyhow::bail!("no recorder subscribed to {key} within 30 s");
                }
                rosa_nodes::recorder::publish_ticks(&session, &keys, messages).await?;
                session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
                anyhow::Ok(())
            })?;
        }
        NodeCommand::StudyWorker { bus } => {
            bus.apply(&mut config)?;
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "study-worker").await?;
                let (stop, rx) = tokio::sync::watch::channel(false);
                tokio::spawn(async move {
                    if tokio::signal::ctrl_c().await.is_ok() {
                        let _ = stop.send(true);
                    }
                });
                let stats = rosa_nodes::study::serve(session.clone(), keys, rx, |event| {
                    use rosa_nodes::study::WorkerEvent;
                    match event {
                        WorkerEvent::Ready { worker } => eprintln!("study worker {worker} ready"),
                        WorkerEvent::Started {
                            job,
                            scenario,
                            seed,
                        } => eprintln!("job {job}: scenario {scenario} seed {seed} started"),
                        WorkerEvent::Refused { job, reason } => match job {
                            Some(job) => eprintln!("job {job} refused: {reason}"),
                            None => eprintln!("a request refused: {reason}"),
                        },
                    }
                })
                .await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!("{}", serde_json::to_string(&stats)?);
            // An abandoned job's thread is still computing: do not wait for it.
            rt.shutdown_background();
        }
        NodeCommand::AdapterSbs { adapter } => {
            use rosa_stream::adapters::FeedFormat::Sbs;
            run_adapter(Sbs, adapter, config, &airport, &keys, &rt)?
        }
        NodeCommand::AdapterJsonl { adapter } => {
            use rosa_stream::adapters::FeedFormat::Jsonl;
            run_adapter(Jsonl, adapter, config, &airport, &keys, &rt)?
        }
        NodeCommand::AdapterReadsb { adapter } => {
            use rosa_stream::adapters::FeedFormat::Readsb;
            run_adapter(Readsb, adapter, config, &airport, &keys, &rt)?
        }
        NodeCommand::AdapterOpensky { adapter } => {
            use rosa_stream::adapters::FeedFormat::Opensky;
            run_adapter(Opensky, adapter, config, &airport, &keys, &rt)?
        }
        NodeCommand::Replay {
            replay,
            bus,
            wait_for_subscribers,
        } => {
            bus.apply(&mut config)?;
            let options = replay_options(&replay, &config)?;
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus, "replay").await?;
                if !rosa_nodes::replay::wait_for_subscribers(&session, &keys, std::time::Duration::from_secs_f64(wait_for_subscribers.max(0.0))).await? {
                    eprintln!("rosa: warning: nobody subscribes to the flight announcements; replaying anyway");
                }
                let stats = rosa_nodes::replay::run(&session, &keys, &options).await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!("{}", serde_json::to_string(&stats)?);
        }
    }
    Ok(ExitCode::SUCCESS)
}

pub fn run_adapter(
    format: rosa_stream::adapters::FeedFormat,
    args: AdapterArgs,
    mut config: RosaConfig,
    airport: &rosa_core::airport::Airport,
    keys: &rosa_bus::keys::Keys,
    rt: &tokio::runtime::Runtime,
) -> anyhow::Result<()> {
    BusArgs {
        listen: args.bus_listen.clone(),
        connect: args.bus_connect.clone(),
        secure: args.bus_secure.clone(),
    }
    .apply(&mut config)?;
    args.tuning.apply(&mut config);
    let spec = match (&args.file, &args.connect) {
        (Some(f), _) => f.display().to_string(),
        (None, Some(a)) => format!("tcp://{a}"),
        (None, None) => return Err(bad("--file or --connect is needed")),
    };
    let options = adapter_options(format, &spec, args.rate, &args.tuning)?;
    // Refuse a config the tracker cannot use before touching the bus.
    let tracker = rosa_nodes::adapter::tracker_for(&config, airport, &options).map_err(input)?;
    let stats = rt.block_on(async {
        let session = rosa_nodes::session::open(&config.bus, "adapter").await?;
        let wait = std::time::Duration::from_secs_f64(args.wait_for_subscribers.max(0.0));
        if !rosa_nodes::replay::wait_for_subscribers(&session, keys, wait).await? {
            eprintln!("rosa: warning: the horizon manager and optimizer are not up; going on");
        }
        let stats = rosa_nodes::adapter::run(&session, keys, &config, tracker, &options).await?;
        let _ = session.close().await;
        anyhow::Ok(stats)
    })?;
    println!("{}", serde_json::to_string(&stats)?);
    Ok(())
}
