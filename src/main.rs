//! The `rosa` command line: parses arguments, loads configuration and calls the library.
//! Exit codes: 0 success, 1 internal error, 2 bad input (reason on stderr),
//! 3 no feasible schedule (the result is still printed).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};

use rosa::report;
use rosa_core::bench;
use rosa_core::checker::check;
use rosa_core::io::{Format, InputError, LoadError, load_instance, rosa_json, schedule_file};
use rosa_core::model::{Instance, Schedule};
use rosa_core::optimizer::SearchBudget;
use rosa_core::sim::{SimModel, Simulator, evaluate};
use rosa_core::solve::{Method, Objective, Request, solve};
use rosa_core::traffic;
use rosa_stream::config::RosaConfig;

#[derive(Parser)]
#[command(name = "rosa", version, about = "Runway Operations Scheduling Advisor")]
struct Cli {
    /// rosa.toml to use (default: ./config/rosa.toml if present, else the built-in defaults).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Schedule an instance and print the schedule.
    Optimize(OptimizeArgs),
    /// Check a schedule file against an instance with the independent separation checker.
    Check(CheckArgs),
    /// Simulate a method's schedule (or a schedule file) under uncertainty and summarise it.
    Simulate(SimulateArgs),
    /// Generate synthetic traffic.
    #[command(subcommand)]
    Generate(GenerateCommand),
    /// The streaming system in one process: replay a day through every node, record it.
    Run(RunArgs),
    /// One node of the streaming system on its own (join others through `[bus]` endpoints).
    #[command(subcommand)]
    Node(NodeCommand),
    /// What a recording holds (like `mcap info`, plus rosa's view of it).
    Info {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Audit a recording: windows and decisions, the checker again, re-decisions, day KPIs.
    Audit {
        file: PathBuf,
        /// Re-run the independent checker on every decision and on the joined day.
        #[arg(long)]
        verify: bool,
        /// Re-decide every evaluation-budgeted window and compare bit for bit.
        #[arg(long)]
        redecide: bool,
        /// Skip the day KPIs by simulation.
        #[arg(long)]
        no_kpis: bool,
        /// Write a self-contained HTML report (index.html, SVG plots) into this directory.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Audit under the current configuration (--config) even when the recording holds
        /// the one it was made with.
        #[arg(long)]
        current_config: bool,
        #[arg(long)]
        json: bool,
    },
    /// Rebuild a recording cut off by a crash (exit 0 nothing lost, 3 some loss, 1 nothing).
    Recover { input: PathBuf, output: PathBuf },
    /// Decoded messages as JSON lines or CSV on standard output.
    Export {
        file: PathBuf,
        #[arg(long, value_enum, default_value_t = ExportFormat::Jsonl)]
        format: ExportFormat,
        /// Topics (suffixes after rosa/<airport>/), comma-separated; default all.
        #[arg(long, value_delimiter = ',')]
        topics: Vec<String>,
        /// Instead: the raw surveillance lines an adapter recorded, as its input file.
        #[arg(long, conflicts_with_all = ["format", "topics"])]
        feed: bool,
    },
    /// The published IAD study: FCFS, deterministic and SbO in rolling horizon, simulated.
    Study(StudyArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(BenchCommand),
}

/// Where the bus session listens and connects (overrides `[bus]`).
#[derive(Args, Clone)]
struct BusArgs {
    /// zenoh endpoint to listen on (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    connect: Vec<String>,
}

impl BusArgs {
    fn apply(&self, config: &mut RosaConfig) {
        if !self.listen.is_empty() {
            config.bus.listen = self.listen.clone();
        }
        if !self.connect.is_empty() {
            config.bus.connect = self.connect.clone();
        }
    }
}

#[derive(Args, Clone)]
struct ReplayArgs {
    /// MCAP file to replay (default: `run.replay`, the shipped day).
    #[arg(long)]
    replay: Option<PathBuf>,
    /// Bus seconds per wall second (default: as fast as the pipeline allows).
    #[arg(long, conflicts_with = "max")]
    rate: Option<f64>,
    /// As fast as the pipeline allows, waiting for each window's decision (the default).
    #[arg(long)]
    max: bool,
    /// Skip this many bus seconds from the file's first message.
    #[arg(long, default_value_t = 0.0)]
    start_offset: f64,
    /// Stop this many bus seconds after the file's first message.
    #[arg(long)]
    until: Option<f64>,
    /// Topics to replay (suffixes after rosa/<airport>/), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "flight-arrival,flight-update,flight-cancel"
    )]
    topics: Vec<String>,
    /// Play the file this many times, each pass shifted in time (ids suffixed #n).
    #[arg(long = "loop", default_value_t = 1)]
    passes: u32,
}

/// A surveillance feed: a capture file (`-` = stdin) or `tcp://HOST:PORT`.
#[derive(Args, Clone, Default)]
struct FeedArgs {
    /// SBS-1 (BaseStation) feed instead of a replay: FILE, `-`, or tcp://HOST:PORT
    /// (dump1090/readsb serve it on port 30003).
    #[arg(long, value_name = "FILE|tcp://HOST:PORT", conflicts_with_all = ["jsonl", "replay"])]
    sbs: Option<String>,
    /// JSON-lines surveillance feed instead of a replay: FILE, `-`, or tcp://HOST:PORT.
    #[arg(long, value_name = "FILE|tcp://HOST:PORT", conflicts_with = "replay")]
    jsonl: Option<String>,
    #[command(flatten)]
    tuning: FeedTuning,
}

/// How a feed is read, for `rosa run` and the adapter nodes alike.
#[derive(Args, Clone, Default)]
struct FeedTuning {
    /// CSV mapping ICAO 24-bit addresses to aircraft types (default: `adapter.aircraft_db`).
    #[arg(long)]
    aircraft_db: Option<PathBuf>,
    /// The SBS receiver's clock offset from UTC, minutes (default:
    /// `adapter.sbs_utc_offset_minutes`; dump1090 writes local time).
    #[arg(long, allow_hyphen_values = true)]
    utc_offset_minutes: Option<i32>,
    /// TCP feeds: stop after this many failed reconnection attempts in a row (default: never).
    #[arg(long)]
    give_up_after: Option<u32>,
}

impl FeedTuning {
    fn apply(&self, config: &mut RosaConfig) {
        if let Some(m) = self.utc_offset_minutes {
            config.adapter.sbs_utc_offset_minutes = m;
        }
    }
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    replay: ReplayArgs,
    #[command(flatten)]
    feed: FeedArgs,
    /// Recording to write (default: run.record_dir/<UTC timestamp>.mcap).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Do not record.
    #[arg(long, conflicts_with = "record")]
    no_record: bool,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    bus: BusArgs,
    /// Airport (default: `traffic.airport`).
    #[arg(long)]
    airport: Option<String>,
    /// Before replaying, wait up to this many seconds for a subscriber in another process
    /// to the recommended schedules.
    #[arg(long)]
    wait_remote: Option<f64>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct AdapterArgs {
    /// A capture file (`-` = standard input).
    #[arg(long, conflicts_with = "connect", required_unless_present = "connect")]
    file: Option<PathBuf>,
    /// HOST:PORT of a server streaming lines (dump1090's SBS port is 30003).
    #[arg(long)]
    connect: Option<String>,
    /// Files: bus seconds per wall second (default: as fast as the pipeline allows,
    /// waiting for each window's decision). TCP feeds are live.
    #[arg(long)]
    rate: Option<f64>,
    #[command(flatten)]
    tuning: FeedTuning,
    /// Seconds to wait for the horizon manager and optimizer before starting.
    #[arg(long, default_value_t = 30.0)]
    wait_for_subscribers: f64,
    /// zenoh endpoint to listen on (repeatable; `--connect` is the feed's here).
    #[arg(long)]
    bus_listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    bus_connect: Vec<String>,
}

/// Adapter options from a format, a source spec (FILE, `-`, tcp://HOST:PORT) and a rate.
fn adapter_options(
    format: rosa_stream::adapters::FeedFormat,
    spec: &str,
    rate: Option<f64>,
    tuning: &FeedTuning,
) -> anyhow::Result<rosa_nodes::adapter::AdapterOptions> {
    let (aircraft_db, give_up_after) = (tuning.aircraft_db.clone(), tuning.give_up_after);
    use rosa_nodes::clock::Pacing;
    use rosa_nodes::source::LineSource;
    let source = match spec.strip_prefix("tcp://") {
        Some(address) => {
            if !address.contains(':') {
                return Err(bad(format!("{spec}: expected tcp://HOST:PORT")));
            }
            LineSource::Tcp(address.to_owned())
        }
        None => {
            let path = PathBuf::from(spec);
            if spec != "-" && !path.is_file() {
                return Err(bad(format!("{spec}: no such feed file")));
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
        (LineSource::Tcp(_), _) => Pacing::Live,
        (LineSource::File(_), Some(r)) => Pacing::Rate(r),
        (LineSource::File(_), None) => Pacing::Max,
    };
    if let Some(db) = &aircraft_db
        && !db.is_file()
    {
        return Err(bad(format!("{}: no such aircraft database", db.display())));
    }
    Ok(rosa_nodes::adapter::AdapterOptions {
        format,
        source,
        pacing,
        give_up_after,
        aircraft_db,
    })
}

#[derive(Subcommand)]
enum NodeCommand {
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

/// Sharing `rosa bench study` out to study workers on the bus.
#[derive(Args)]
struct SharedStudyArgs {
    /// Run the seeds on this many `rosa node study-worker` processes instead of here.
    #[arg(long)]
    workers: Option<usize>,
    /// With --workers: seconds to wait for that many workers to be up.
    #[arg(long, default_value_t = 30.0)]
    wait_for_workers: f64,
    /// With --workers: seconds one seed may take on a worker before it is given to another.
    #[arg(long, default_value_t = 3600.0)]
    job_timeout: f64,
    #[command(flatten)]
    bus: BusArgs,
}

#[derive(Args)]
struct StudyArgs {
    #[arg(long)]
    scenario: u32,
    /// Seed of the traffic (the searches and the evaluation derive their streams from it).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Replications of each joined schedule's evaluation.
    #[arg(long, default_value_t = 50)]
    reps: u64,
    #[command(flatten)]
    budget: BudgetArgs,
    /// Planning-window length in minutes (the published sensitivity: 20, 25, 30, 35, 40).
    #[arg(long, default_value_t = 20.0)]
    window_minutes: f64,
    /// Airport name or .toml path (default: `traffic.airport`).
    #[arg(long)]
    airport: Option<String>,
    /// Write SVG plots (Pareto fronts, delay over time, runway Gantt charts) to this directory.
    #[arg(long)]
    plots: Option<PathBuf>,
    #[command(flatten)]
    overrides: StudyOverrides,
    #[arg(long)]
    json: bool,
}

/// The study's config overrides: SbO's first objective (`optimizer.throughput`) and the FCFS
/// baseline's timing (`study.fcfs_timing`).
#[derive(Args, Clone)]
struct StudyOverrides {
    /// SbO's f1: mean-delay (the default) or makespan (SPEC §1).
    #[arg(long, value_parser = ["makespan", "mean-delay"])]
    throughput: Option<String>,
    /// FCFS plans each flight from its ready time (earliest, the default) or never before its
    /// target (target: the tower without a planner).
    #[arg(long, value_parser = ["earliest", "target"])]
    fcfs_timing: Option<String>,
}

impl StudyOverrides {
    fn apply(&self, config: &mut RosaConfig) -> anyhow::Result<()> {
        if let Some(name) = &self.throughput {
            config.optimizer.throughput = serde_json::from_value(serde_json::json!(name))?;
        }
        if let Some(name) = &self.fcfs_timing {
            config.study.fcfs_timing = serde_json::from_value(serde_json::json!(name))?;
        }
        Ok(())
    }
}

#[derive(Args)]
struct InstanceArgs {
    /// Instance file (rosa JSON or OR-Library airland text).
    #[arg(long)]
    instance: PathBuf,
    #[arg(long, value_enum, default_value_t = FormatArg::Auto)]
    format: FormatArg,
    /// Number of identical runways (airland instances only; default 1).
    #[arg(long)]
    runways: Option<usize>,
}

#[derive(Args)]
struct OptimizeArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Default: et-cost when every flight has cost weights, else makespan.
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    /// Seed for randomised methods (recorded in the output).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    budget: BudgetArgs,
    /// Airport whose uncertainty model SbO simulates (default: the instance's, else
    /// `traffic.airport`).
    #[arg(long)]
    airport: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write the JSON result to this file (a schedule file `rosa check` reads).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Search budgets (deterministic and sbo methods).
#[derive(Args, Clone, Copy)]
struct BudgetArgs {
    /// Evaluation budget (objective samples): the result is a pure function of the seed.
    #[arg(long)]
    budget_evals: Option<u64>,
    /// Wall-clock budget in milliseconds (default: `optimizer.budget_ms` when neither is given).
    #[arg(long)]
    budget_ms: Option<u64>,
}

impl BudgetArgs {
    fn resolve(self, config: &RosaConfig) -> anyhow::Result<SearchBudget> {
        if self.budget_evals == Some(0) || self.budget_ms == Some(0) {
            return Err(bad("--budget-evals and --budget-ms must be at least 1"));
        }
        Ok(SearchBudget::resolve(
            self.budget_evals,
            self.budget_ms,
            config.optimizer.budget_ms,
        ))
    }
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    /// Method whose schedule is simulated (ignored with --schedule).
    #[arg(long, value_enum, default_value_t = MethodArg::Fcfs)]
    method: MethodArg,
    /// Simulate this schedule file instead of running a method.
    #[arg(long)]
    schedule: Option<PathBuf>,
    /// Timing of the method's schedule (default as for `optimize`).
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    #[command(flatten)]
    budget: BudgetArgs,
    /// Replications (default: `simulation.replications` of the config).
    #[arg(long)]
    reps: Option<u64>,
    /// Seed of the random streams (default: `simulation.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Independent replications instead of antithetic pairs.
    #[arg(long)]
    no_antithetic: bool,
    /// Every random variable at its mean: reproduces the timetable.
    #[arg(long)]
    deterministic: bool,
    /// Airport whose uncertainty model applies (default: the instance's, else `traffic.airport`).
    #[arg(long)]
    airport: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct CheckArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    /// Schedule file: a JSON object with `slots` (e.g. the output of `rosa optimize --json`).
    #[arg(long)]
    schedule: PathBuf,
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum GenerateCommand {
    /// A synthetic IAD day of flight announcements as MCAP (what `rosa run` replays).
    Day {
        /// Local date, YYYY-MM-DD.
        #[arg(long)]
        date: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Airport name or .toml path (default: `traffic.airport`).
        #[arg(long)]
        airport: Option<String>,
        #[arg(long)]
        out: PathBuf,
    },
    /// A synthetic surveillance capture (the scene of tests/data/): SBS or JSON lines.
    Feed {
        /// UTC start, e.g. 2026-12-14T16:50:00Z.
        #[arg(long)]
        start: String,
        #[arg(long, value_parser = ["sbs", "jsonl"], default_value = "sbs")]
        format: String,
        /// SBS: the receiver clock's offset from UTC, minutes.
        #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
        utc_offset_minutes: i32,
        #[arg(long)]
        out: PathBuf,
    },
    /// Poisson traffic for one of the airport's scenarios (SPEC §2.5).
    Scenario {
        #[arg(long)]
        scenario: u32,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Keep only the flights whose target lies in window K (0-based) of the period.
        #[arg(long)]
        window: Option<u32>,
        /// Airport name or .toml path (default: `traffic.airport` of the config).
        #[arg(long)]
        airport: Option<String>,
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Scores other optimisers' final solutions with the `bench moo` measure (for peers).
    Score {
        #[arg(long)]
        problem: String,
        /// JSON: an array of runs, each an array of decision vectors.
        #[arg(long)]
        solutions: PathBuf,
    },
    /// The Tabu/Scatter Search on noisy benchmark functions: hypervolume ratio to the true front.
    Moo {
        /// ff2, zdt3-2, ff3, zdt3-30 (comma-separated) or all; zdt1-2 and zdt1-30 also work.
        #[arg(long, default_value = "all")]
        problem: String,
        /// Noise variances σ², comma-separated.
        #[arg(long, default_value = "0.01,0.05,0.1,0.15,0.2", value_delimiter = ',')]
        noise: Vec<f64>,
        #[arg(long, default_value_t = 10000)]
        evals: u64,
        #[arg(long, default_value_t = 30)]
        runs: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// The study over several seeds and scenarios: SbO against FCFS and deterministic.
    Study {
        /// Scenarios, comma-separated.
        #[arg(long, default_value = "1,2,3", value_delimiter = ',')]
        scenarios: Vec<u32>,
        /// Seeds 1..=N per scenario.
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        #[arg(long, default_value_t = 50)]
        reps: u64,
        #[command(flatten)]
        budget: BudgetArgs,
        #[command(flatten)]
        overrides: StudyOverrides,
        #[command(flatten)]
        shared: SharedStudyArgs,
        #[arg(long)]
        json: bool,
    },
    /// The recorder under a synthetic publisher: messages per second into MCAP, and losses.
    Recorder {
        #[arg(long, default_value_t = 200_000)]
        messages: u64,
        /// The recording to write (default: a temporary file, removed afterwards).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// SBS lines per second parsed, and parsed and tracked, on one core (synthetic busy
    /// period around the airport).
    Adapter {
        /// Hours of traffic.
        #[arg(long, default_value_t = 2.0)]
        hours: f64,
        /// Arrivals, departures and overflights per hour.
        #[arg(long, value_delimiter = ',', default_value = "60,60,40")]
        per_hour: Vec<f64>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Timing rounds (the best is reported).
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// Also write the capture here (to time `rosa node adapter-sbs` on it).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Replications per second of the simulation for a generated IAD window.
    Sim {
        #[arg(long, default_value_t = 50)]
        aircraft: usize,
        #[arg(long, default_value_t = 20000)]
        reps: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// FCFS and greedy et-cost on OR-Library airland1–8 against the published optima (and the
    /// deterministic search with --deterministic).
    Airland {
        /// Directory with airlandN.txt and the README.md optima table.
        #[arg(long, default_value = "../shared/data/airland")]
        data: PathBuf,
        /// Timed repeats per run (the median is reported).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        /// Also run `--method deterministic --objective et-cost` on seeds 1..=--seeds, with
        /// the budget given (default: `optimizer.budget_ms`).
        #[arg(long)]
        deterministic: bool,
        #[arg(long, default_value_t = 1)]
        seeds: u64,
        #[command(flatten)]
        budget: BudgetArgs,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ExportFormat {
    Jsonl,
    Csv,
}

#[derive(Clone, Copy, ValueEnum)]
enum FormatArg {
    Auto,
    Rosa,
    Airland,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Fcfs,
    Greedy,
    /// Tabu/Scatter Search on total |t − δ| (or et-cost) of the deterministic timetable.
    Deterministic,
    /// Simulation-based optimisation of makespan and unfairness.
    Sbo,
}

#[derive(Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    Makespan,
    EtCost,
    Deviation,
}

/// An error that is the user's input, not rosa's fault (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) if e.downcast_ref::<BadInput>().is_some() => {
            eprintln!("rosa: error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("rosa: internal error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Prints `value` as pretty JSON, or the table `text` renders.
fn emit<T: serde::Serialize>(
    json: bool,
    value: &T,
    text: impl FnOnce() -> String,
) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(value)?);
    } else {
        print!("{}", text());
    }
    Ok(())
}

fn load_config(path: Option<&Path>) -> anyhow::Result<RosaConfig> {
    match path {
        Some(p) => RosaConfig::load(p).map_err(bad),
        None => RosaConfig::discover().map_err(bad),
    }
}

fn load(args: &InstanceArgs, config: &RosaConfig) -> anyhow::Result<Instance> {
    let format = match args.format {
        FormatArg::Auto => Format::Auto,
        FormatArg::Rosa => Format::Rosa,
        FormatArg::Airland => Format::Airland,
    };
    load_instance(&args.instance, format, args.runways, config).map_err(|e: LoadError| bad(e))
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let config = load_config(cli.config.as_deref())?;
    match cli.command {
        Command::Optimize(args) => optimize(args, &config),
        Command::Check(args) => check_schedule(args, &config),
        Command::Simulate(args) => simulate(args, &config),
        Command::Study(args) => {
            let mut config = config;
            args.overrides.apply(&mut config)?;
            study(args, &config)
        }
        Command::Run(args) => run_all(args, config),
        Command::Info { file, json } => {
            let loaded = rosa::audit::read::load(&file).map_err(bad)?;
            let info = rosa::audit::info::info(&loaded);
            emit(json, &info, || rosa::audit::info::info_text(&info))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Audit {
            file,
            verify,
            redecide,
            no_kpis,
            report,
            current_config,
            json,
        } => audit(
            &file,
            rosa::audit::AuditOptions {
                verify,
                redecide,
                kpis: !no_kpis,
            },
            report.as_deref(),
            current_config,
            json,
            &config,
        ),
        Command::Recover { input, output } => {
            match rosa::audit::recover::recover(&input, &output) {
                Ok(r) => {
                    println!("{}", serde_json::to_string_pretty(&r)?);
                    if r.complete {
                        Ok(ExitCode::SUCCESS)
                    } else {
                        eprintln!(
                            "rosa: recovered {} messages; lost what followed: {}",
                            r.messages,
                            r.damage.as_deref().unwrap_or("the footer")
                        );
                        Ok(ExitCode::from(3))
                    }
                }
                Err(e) => {
                    eprintln!("rosa: error: {e}");
                    Ok(ExitCode::from(1))
                }
            }
        }
        Command::Export {
            file, feed: true, ..
        } => {
            let loaded = rosa::audit::read::load(&file).map_err(bad)?;
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let written = rosa::audit::export::export_feed(&loaded, &mut out).map_err(bad)?;
            std::io::Write::flush(&mut out)?;
            for (a, b) in &written.gaps {
                eprintln!("rosa: warning: feed lines {a}–{b} are not in the recording");
            }
            eprintln!("wrote {} feed lines", written.lines);
            Ok(ExitCode::SUCCESS)
        }
        Command::Export {
            file,
            format,
            topics,
            ..
        } => {
            let loaded = rosa::audit::read::load(&file).map_err(bad)?;
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            rosa::audit::export::export(
                &loaded,
                matches!(format, ExportFormat::Csv),
                &topics,
                &mut out,
            )?;
            std::io::Write::flush(&mut out)?;
            if let Some(d) = &loaded.damage {
                eprintln!(
                    "rosa: warning: {}: {d}; exported what precedes it (see `rosa recover`)",
                    loaded.path
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Node(node) => run_node(node, config),
        Command::Generate(GenerateCommand::Feed {
            start,
            format,
            utc_offset_minutes,
            out,
        }) => {
            let name = config.traffic.airport.clone();
            let airport = config.airport(&name, None).map_err(bad)?;
            let geo = airport.surveillance.as_ref().ok_or_else(|| {
                bad(format!(
                    "{}: no [surveillance] section",
                    airport.source.display()
                ))
            })?;
            let start_ms = rosa_stream::adapters::jsonl::parse_time(&start).map_err(bad)?;
            let flights = rosa_stream::adapters::synthetic::demo_scene(geo, start_ms);
            let lines = match format.as_str() {
                "jsonl" => rosa_stream::adapters::synthetic::jsonl_lines(&flights),
                _ => rosa_stream::adapters::synthetic::sbs_lines(&flights, utc_offset_minutes),
            };
            let mut text = lines.join("\r\n");
            text.push_str("\r\n");
            std::fs::write(&out, text)
                .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
            eprintln!(
                "wrote {} lines ({} aircraft) to {}",
                lines.len(),
                flights.len(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate(GenerateCommand::Day {
            date,
            seed,
            airport,
            out,
        }) => {
            let name = airport.unwrap_or_else(|| config.traffic.airport.clone());
            let airport = config.airport(&name, None).map_err(bad)?;
            let summary = rosa_stream::day::generate(
                &config.day,
                &config,
                &airport,
                &name,
                &date,
                seed,
                &out,
            )
            .map_err(|e| match e {
                rosa_stream::day::DayError::Input(m) => bad(m),
                other => anyhow::Error::from(other),
            })?;
            eprintln!(
                "wrote {} arrivals and {} departures ({} to {}) to {}",
                summary.arrivals,
                summary.departures,
                rosa_core::utc::format_utc(summary.first_ms),
                rosa_core::utc::format_utc(summary.last_ms),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Score { problem, solutions }) => {
            use rosa_core::problems::benchmarks::{Function, Quality};
            let function = Function::parse(&problem).ok_or_else(|| {
                bad(format!(
                    "--problem: unknown problem \"{problem}\" (known: {})",
                    Function::NAMES.join(", ")
                ))
            })?;
            let file = solutions.display().to_string();
            let text = std::fs::read_to_string(&solutions)
                .map_err(|e| bad(format!("{file}: cannot read the file: {e}")))?;
            let runs: Vec<Vec<Vec<f64>>> = serde_json::from_str(&text).map_err(|e| {
                bad(format!(
                    "{file}:{}: expected an array of runs of decision vectors: {e}",
                    e.line()
                ))
            })?;
            let n = function.variables();
            if let Some(bad_len) = runs.iter().flatten().find(|x| x.len() != n) {
                return Err(bad(format!(
                    "{file}: a decision vector has {} values, {problem} has {n} variables",
                    bad_len.len()
                )));
            }
            let quality = Quality::new(&function);
            let truth = |run: &Vec<Vec<f64>>| {
                run.iter()
                    .map(|x| function.evaluate(x).to_vec())
                    .collect::<Vec<_>>()
            };
            let ratios: Vec<f64> = runs.iter().map(|r| quality.ratio(&truth(r))).collect();
            let raw: Vec<f64> = runs
                .iter()
                .map(|r| quality.normalised_hv(&truth(r)))
                .collect();
            let (mean, sd) = rosa_core::sim::metrics::mean_sd(&ratios);
            let value = serde_json::json!({
                "problem": problem, "runs": runs.len(), "hv_ratio_mean": mean, "hv_ratio_sd": sd,
                "hv_raw_mean": raw.iter().sum::<f64>() / raw.len().max(1) as f64, "ratios": ratios,
            });
            println!("{}", serde_json::to_string_pretty(&value)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Moo {
            problem,
            noise,
            evals,
            runs,
            seed,
            json,
        }) => {
            use rosa_core::problems::benchmarks::Function;
            let names: Vec<&str> = if problem == "all" {
                Function::NAMES.to_vec()
            } else {
                problem.split(',').collect()
            };
            let mut functions = Vec::new();
            for name in names {
                functions.push(Function::parse(name.trim()).ok_or_else(|| {
                    bad(format!(
                        "--problem: unknown problem \"{name}\" (known: {}, all)",
                        Function::NAMES.join(", ")
                    ))
                })?);
            }
            if let Some(v) = noise.iter().find(|v| !v.is_finite() || **v < 0.0) {
                return Err(bad(format!(
                    "--noise: variances must be finite and ≥ 0, found {v}"
                )));
            }
            if runs == 0 || evals == 0 {
                return Err(bad("--runs and --evals must be at least 1"));
            }
            let rows = bench::moo(&functions, &noise, evals, runs, seed, &config.search);
            emit(json, &rows, || report::moo_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Study {
            scenarios,
            seeds,
            reps,
            budget,
            overrides,
            shared,
            json,
        }) => {
            let mut config = config;
            overrides.apply(&mut config)?;
            if seeds == 0 || reps == 0 {
                return Err(bad("--seeds and --reps must be at least 1"));
            }
            let airport = config.airport(&config.traffic.airport, None).map_err(bad)?;
            let budget = budget.resolve(&config)?;
            let bar = seeds_bar(scenarios.len() as u64 * seeds);
            let rows = match shared.workers {
                None => bench::study(
                    &config,
                    &airport,
                    &scenarios,
                    seeds,
                    reps,
                    budget,
                    |sc, seed| {
                        bar.set_message(format!("scenario {sc} seed {seed} done"));
                        bar.inc(1);
                    },
                )
                .map_err(study_error)?,
                Some(workers) => shared_study(
                    shared, workers, config, &scenarios, seeds, reps, budget, &airport, &bar,
                )?,
            };
            bar.finish_and_clear();
            emit(json, &rows, || report::study_bench_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Adapter {
            hours,
            per_hour,
            seed,
            rounds,
            out,
            json,
        }) => {
            let [a, d, o] = per_hour[..] else {
                return Err(bad(
                    "--per-hour takes three rates: arrivals,departures,overflights",
                ));
            };
            if !(hours.is_finite() && hours > 0.0) {
                return Err(bad(format!("--hours must be positive, found {hours}")));
            }
            let name = config.traffic.airport.clone();
            let airport = config.airport(&name, None).map_err(bad)?;
            let (lines, aircraft) = rosa_stream::adapters::bench::capture(
                config.horizon.scenario,
                &airport,
                hours,
                [a, d, o],
                seed,
            )
            .map_err(bad)?;
            if let Some(path) = &out {
                let mut text = lines.join("\r\n");
                text.push_str("\r\n");
                std::fs::write(path, text)
                    .map_err(|e| anyhow::anyhow!("writing {}: {e}", path.display()))?;
            }
            let result = rosa_stream::adapters::bench::run(
                config.adapter_settings(),
                &airport,
                &lines,
                aircraft,
                rounds,
            )
            .map_err(bad)?;
            emit(json, &result, || report::adapter_bench_table(&result))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Recorder {
            messages,
            out,
            json,
        }) => {
            let path = out.clone().unwrap_or_else(|| {
                std::env::temp_dir()
                    .join(format!("rosa-bench-recorder-{}.mcap", std::process::id()))
            });
            let keys = rosa_bus::Keys::new(&config.traffic.airport);
            let result = runtime()?.block_on(async {
                let mut bus = config.bus.clone();
                bus.listen.clear();
                let session = rosa_nodes::session::open(&bus).await?;
                let r = rosa_nodes::recorder::bench(&session, &keys, &path, messages).await;
                let _ = session.close().await;
                anyhow::Ok(r?)
            })?;
            if out.is_none() {
                let _ = std::fs::remove_file(&path);
            }
            emit(json, &result, || {
                format!(
                    "sent {} · recorded {} · lost {} · {} B each · {:.2} s · {:.0} messages/s · file {} B\n",
                    result.sent,
                    result.recorded,
                    result.lost,
                    result.payload_bytes,
                    result.seconds,
                    result.messages_per_s,
                    result.file_bytes
                )
            })?;
            Ok(if result.lost == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(3)
            })
        }
        Command::Bench(BenchCommand::Sim {
            aircraft,
            reps,
            seed,
            json,
        }) => {
            if reps == 0 || aircraft == 0 {
                return Err(bad("--reps and --aircraft must be at least 1"));
            }
            let result = bench::sim(&config, aircraft, reps, seed).map_err(bad)?;
            emit(json, &result, || report::sim_bench_text(&result))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate(GenerateCommand::Scenario {
            scenario,
            seed,
            window,
            airport,
            out,
        }) => {
            let name = airport.unwrap_or_else(|| config.traffic.airport.clone());
            let airport = config.airport(&name, None).map_err(bad)?;
            let Some(spec) = airport.scenario(scenario) else {
                let known: Vec<String> =
                    airport.scenarios.iter().map(|s| s.id.to_string()).collect();
                return Err(bad(format!(
                    "--scenario {scenario}: {} has scenarios {}",
                    airport.icao,
                    known.join(", ")
                )));
            };
            let instance = traffic::generate(&airport, spec, &config, seed, window).map_err(bad)?;
            let raw = rosa_json::to_raw(&instance, &name, Some(scenario), Some(seed));
            let text = serde_json::to_string_pretty(&raw)?;
            std::fs::write(&out, text + "\n")
                .with_context(|| format!("writing {}", out.display()))?;
            eprintln!(
                "wrote {} flights ({}) to {}",
                instance.flights.len(),
                instance.name,
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Airland {
            data,
            repeat,
            deterministic,
            seeds,
            budget,
            json,
        }) => {
            if !deterministic
                && (seeds != 1 || budget.budget_evals.is_some() || budget.budget_ms.is_some())
            {
                return Err(bad(
                    "--seeds, --budget-evals and --budget-ms apply to the search: add --deterministic",
                ));
            }
            if seeds == 0 {
                return Err(bad("--seeds must be at least 1"));
            }
            let search = if deterministic {
                Some(bench::AirlandSearch {
                    seeds,
                    budget: budget.resolve(&config)?,
                })
            } else {
                None
            };
            let rows = bench::airland(&data, &config, repeat, search).map_err(|e| match e {
                bench::BenchError::Unsafe(u) => anyhow::Error::from(u),
                other => bad(other),
            })?;
            emit(json, &rows, || report::airland_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn method_of(arg: MethodArg) -> Method {
    match arg {
        MethodArg::Fcfs => Method::Fcfs,
        MethodArg::Greedy => Method::Greedy,
        MethodArg::Deterministic => Method::Deterministic,
        MethodArg::Sbo => Method::Sbo,
    }
}

fn objective_of(
    arg: Option<ObjectiveArg>,
    method: Method,
    instance: &Instance,
) -> anyhow::Result<Objective> {
    match (method, arg) {
        (Method::Sbo, None | Some(ObjectiveArg::Makespan)) => return Ok(Objective::Makespan),
        (Method::Sbo, Some(_)) => {
            return Err(bad(
                "--objective: sbo optimises makespan and unfairness (leave --objective out)",
            ));
        }
        (Method::Deterministic, Some(ObjectiveArg::Makespan)) => {
            return Err(bad(
                "--objective makespan: deterministic minimises deviation or et-cost",
            ));
        }
        (Method::Deterministic, None) if !instance.has_cost_weights() => {
            return Ok(Objective::Deviation);
        }
        _ => {}
    }
    Ok(match arg {
        None => Objective::default_for(instance),
        Some(ObjectiveArg::Makespan) => Objective::Makespan,
        Some(ObjectiveArg::Deviation) => Objective::Deviation,
        Some(ObjectiveArg::EtCost) if instance.has_cost_weights() => Objective::EtCost,
        Some(ObjectiveArg::EtCost) => {
            return Err(bad(format!(
                "--objective et-cost: instance {} has flights without cost weights",
                instance.name
            )));
        }
    })
}

/// The simulation laws of the airport named on the command line, the instance's, or
/// `traffic.airport`.
fn laws_for(
    airport: Option<&str>,
    instance: &Instance,
    instance_path: &Path,
    config: &RosaConfig,
) -> anyhow::Result<(String, rosa_core::airport::Airport)> {
    let name = airport
        .map(str::to_owned)
        .or_else(|| instance.airport.clone())
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, instance_path.parent()).map_err(bad)?;
    Ok((name, airport))
}

fn request_for(
    method: Method,
    objective: Objective,
    seed: u64,
    budget: BudgetArgs,
    laws: Option<std::sync::Arc<rosa_core::sim::model::SimLaws>>,
    config: &RosaConfig,
) -> anyhow::Result<Request> {
    Ok(Request {
        method,
        objective,
        seed,
        budget: budget.resolve(config)?,
        laws,
        warm: None,
    })
}

fn optimize(args: OptimizeArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let method = method_of(args.method);
    let objective = objective_of(args.objective, method, &instance)?;
    let laws = if method == Method::Sbo {
        let (_, airport) = laws_for(
            args.airport.as_deref(),
            &instance,
            &args.instance.instance,
            config,
        )?;
        Some(std::sync::Arc::new(rosa_core::sim::model::SimLaws::new(
            &airport,
        )))
    } else {
        None
    };
    let request = request_for(method, objective, args.seed, args.budget, laws, config)?;
    let outcome = solve(&instance, &request, config)?;
    let json = report::outcome_json(&instance, &outcome, args.seed);
    if let Some(path) = &args.out {
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    emit(args.json, &json, || {
        report::outcome_table(&instance, &outcome)
    })?;
    if outcome.feasible() {
        Ok(ExitCode::SUCCESS)
    } else {
        for late in &outcome.timetable.late {
            eprintln!("rosa: infeasible: {}", late.describe(&instance));
        }
        Ok(ExitCode::from(3))
    }
}

fn read_schedule(path: &Path, instance: &Instance) -> anyhow::Result<Schedule> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        bad(InputError::new(
            &file,
            None,
            None,
            format!("cannot read the file: {e}"),
        ))
    })?;
    schedule_file::parse(&text, &file, instance).map_err(bad)
}

fn simulate(args: SimulateArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let (airport_name, airport) = laws_for(
        args.airport.as_deref(),
        &instance,
        &args.instance.instance,
        config,
    )?;
    let (schedule, source) = match &args.schedule {
        Some(path) => {
            let schedule = read_schedule(path, &instance)?;
            let violations = check(&instance, &schedule);
            if !violations.is_empty() {
                eprintln!(
                    "rosa: warning: the schedule breaks {} rule(s) (first: {}); the simulation still keeps every separation",
                    violations.len(),
                    violations[0]
                );
            }
            (schedule, path.display().to_string())
        }
        None => {
            let method = method_of(args.method);
            let objective = objective_of(args.objective, method, &instance)?;
            let laws = std::sync::Arc::new(rosa_core::sim::model::SimLaws::new(&airport));
            let request = request_for(
                method,
                objective,
                args.seed.unwrap_or(config.simulation.seed),
                args.budget,
                Some(laws),
                config,
            )?;
            let outcome = solve(&instance, &request, config)?;
            (outcome.timetable.schedule, method.name().to_string())
        }
    };
    let mut model = SimModel::new(&instance, &schedule, &airport).map_err(bad)?;
    if args.deterministic {
        model = model.deterministic();
    }
    let reps = args.reps.unwrap_or(config.simulation.replications);
    if reps == 0 {
        return Err(bad("--reps must be at least 1"));
    }
    let seed = args.seed.unwrap_or(config.simulation.seed);
    let antithetic = config.simulation.antithetic && !args.no_antithetic;
    let simulator = Simulator::new(&instance, &model);
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build()?;
    let evaluation = pool.install(|| evaluate(&simulator, seed, antithetic, reps));
    let threads = pool.current_num_threads();
    if args.json {
        let value = report::evaluation_json(
            &instance,
            &source,
            &airport_name,
            &evaluation,
            args.deterministic,
            threads,
        );
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!(
            "{}",
            report::evaluation_table(&instance, &source, &evaluation, args.deterministic)
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn audit(
    file: &Path,
    options: rosa::audit::AuditOptions,
    html: Option<&Path>,
    current_config: bool,
    json: bool,
    current: &RosaConfig,
) -> anyhow::Result<ExitCode> {
    let loaded = rosa::audit::read::load(file).map_err(bad)?;
    if let Some(d) = &loaded.damage {
        return Err(bad(format!(
            "{}: the recording is damaged ({d}); run `rosa recover {} FIXED.mcap` and audit the result",
            loaded.path,
            file.display()
        )));
    }
    // The configuration the recording was made with, when it holds it.
    let recorded = match rosa_stream::recorded_config::load(&loaded.metadata) {
        Some(Ok(found)) if !current_config => Some(found),
        Some(Err(e)) => {
            eprintln!(
                "rosa: warning: {}: {e}; auditing under the current configuration",
                loaded.path
            );
            None
        }
        _ => None,
    };
    let config_source = if recorded.is_some() {
        "recording"
    } else {
        "current"
    };
    let (config, airport) = match recorded {
        Some(found) => found,
        None => (current.clone(), current_airport(&loaded, current)?),
    };
    let config = &config;
    let mut report = rosa::audit::audit(&loaded, config, &airport, options).map_err(bad)?;
    report.config_source = config_source.to_string();
    if let Some(r) = report.redecided.as_ref().filter(|r| r.config_differs) {
        eprintln!(
            "rosa: warning: {}: decided with config digest {}, the {} configuration's is {}: \
             decisions are only reproduced with the configuration they were made with (--config)",
            loaded.path,
            r.config_digest_recorded.join(", "),
            config_source,
            r.config_digest_now
        );
    }
    if let Some(dir) = html {
        let contents = rosa::audit::contents(&loaded);
        let day = rosa::audit::joined_day(&contents, &airport).map_err(bad)?;
        let page = rosa::audit::html::write_report(&report, &contents, day.as_ref(), dir)
            .map_err(|e| anyhow::anyhow!("writing the report to {}: {e}", dir.display()))?;
        eprintln!("wrote {}", page.display());
    }
    emit(json, &report, || report::audit_table(&report))?;
    Ok(if report.separation_violations.unwrap_or(0) > 0 {
        ExitCode::from(4)
    } else {
        ExitCode::SUCCESS
    })
}

/// The recording's airport as the current configuration loads it.
fn current_airport(
    loaded: &rosa::audit::read::Loaded,
    config: &RosaConfig,
) -> anyhow::Result<rosa_core::airport::Airport> {
    let recorded_airport = rosa::audit::airport_of(loaded);
    let name = recorded_airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    config
        .airport(&name, None)
        .map_err(|e| match &recorded_airport {
            Some(a) => bad(format!(
                "{}: the recording is for airport \"{a}\", which this configuration cannot load \
             ({e}); pass the configuration it was made with (--config)",
                loaded.path
            )),
            None => bad(e),
        })
}

fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?)
}

fn topics_of(names: &[String]) -> anyhow::Result<Vec<rosa_bus::Topic>> {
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

fn replay_options(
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
        return Err(bad(format!("{}: no such replay file", file.display())));
    }
    // Refuse what is not MCAP before any node starts.
    rosa_bus::recording::RecordingReader::open(&file).map_err(bad)?;
    replay_settings(args, config, file)
}

/// The replay's settings for `file` (checked by the caller).
fn replay_settings(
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
fn window_budget(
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

fn run_all(args: RunArgs, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    args.bus.apply(&mut config);
    let name = args
        .airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(bad)?;
    args.feed.tuning.apply(&mut config);
    let feed = match (&args.feed.sbs, &args.feed.jsonl) {
        (Some(spec), _) => Some((rosa_stream::adapters::FeedFormat::Sbs, spec)),
        (None, Some(spec)) => Some((rosa_stream::adapters::FeedFormat::Jsonl, spec)),
        (None, None) => None,
    };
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
        let session = rosa_nodes::session::open(&config.bus).await?;
        let summary = rosa_nodes::run::run(session.clone(), &config, airport, &name, options).await;
        let _ = session.close().await;
        anyhow::Ok(summary?)
    })?;
    emit(args.json, &summary, || report::run_table(&summary))?;
    Ok(ExitCode::SUCCESS)
}

fn run_node(node: NodeCommand, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    use rosa_bus::keys::Keys;
    let name = config.traffic.airport.clone();
    let airport = config.airport(&name, None).map_err(bad)?;
    let keys = Keys::new(&name);
    let rt = runtime()?;
    let sbs_node = matches!(node, NodeCommand::AdapterSbs { .. });
    match node {
        NodeCommand::Horizon { bus, budget } => {
            bus.apply(&mut config);
            let budget = window_budget(budget, &config)?;
            let (template, classes) =
                rosa_stream::template::window_template(&config, &airport, &name, budget)
                    .map_err(bad)?;
            let horizon =
                rosa_stream::horizon::Horizon::new(config.horizon.clone(), template, classes);
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus).await?;
                let (_stop, rx) = tokio::sync::watch::channel(false);
                let stats = rosa_nodes::horizon::run(session.clone(), keys, horizon, rx).await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!("{}", serde_json::to_string(&stats)?);
        }
        NodeCommand::Optimizer { bus } => {
            bus.apply(&mut config);
            let ctx = std::sync::Arc::new(rosa_stream::decide::DecisionContext::new(
                config.clone(),
                airport,
            ));
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus).await?;
                let (_stop, rx) = tokio::sync::watch::channel(false);
                let stats = rosa_nodes::optimizer::run(session.clone(), keys, ctx, rx).await?;
                let _ = session.close().await;
                anyhow::Ok(stats)
            })?;
            println!(
                "{{\"decided\": {}, \"failed\": {}}}",
                stats.decided, stats.failed
            );
        }
        NodeCommand::Recorder {
            bus,
            out,
            stop_after_last,
        } => {
            bus.apply(&mut config);
            let flush = std::time::Duration::from_millis(config.run.flush_ms.max(1));
            let count = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus).await?;
                let mut meta = std::collections::BTreeMap::new();
                meta.insert("airport".to_string(), name.to_lowercase());
                meta.insert(
                    "code_version".to_string(),
                    env!("CARGO_PKG_VERSION").to_string(),
                );
                let recorder = rosa_nodes::recorder::Recorder::start(
                    &session,
                    &keys,
                    &out,
                    [("rosa".to_string(), meta)].into(),
                    flush,
                )
                .await?;
                eprintln!("recording {} to {}", keys.all(), out.display());
                if stop_after_last {
                    let mut inbox = rosa_nodes::Inbox::subscribe(
                        &session,
                        &[keys.key(rosa_bus::Topic::Recommended)],
                    )
                    .await?;
                    while let Some(m) = inbox.rx.recv().await {
                        if rosa_bus::decode::<rosa_bus::messages::RecommendedSchedule>(&m.payload)
                            .is_ok_and(|r| r.last)
                        {
                            break;
                        }
                    }
                    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
                } else {
                    tokio::signal::ctrl_c().await?;
                }
                let count = recorder.stop()?;
                let _ = session.close().await;
                anyhow::Ok(count)
            })?;
            eprintln!("recorded {count} messages to {}", out.display());
        }
        NodeCommand::StudyWorker { bus } => {
            bus.apply(&mut config);
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus).await?;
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
        NodeCommand::AdapterSbs { adapter } | NodeCommand::AdapterJsonl { adapter } => {
            let format = if sbs_node {
                rosa_stream::adapters::FeedFormat::Sbs
            } else {
                rosa_stream::adapters::FeedFormat::Jsonl
            };
            run_adapter(format, adapter, config, &airport, &keys, &rt)?
        }
        NodeCommand::Replay {
            replay,
            bus,
            wait_for_subscribers,
        } => {
            bus.apply(&mut config);
            let options = replay_options(&replay, &config)?;
            let stats = rt.block_on(async {
                let session = rosa_nodes::session::open(&config.bus).await?;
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

fn run_adapter(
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
    }
    .apply(&mut config);
    args.tuning.apply(&mut config);
    let spec = match (&args.file, &args.connect) {
        (Some(f), _) => f.display().to_string(),
        (None, Some(a)) => format!("tcp://{a}"),
        (None, None) => return Err(bad("--file or --connect is needed")),
    };
    let options = adapter_options(format, &spec, args.rate, &args.tuning)?;
    // Refuse a config the tracker cannot use before touching the bus.
    let tracker = rosa_nodes::adapter::tracker_for(
        &config,
        airport,
        options.aircraft_db.as_deref(),
        &options.node_name(),
    )
    .map_err(bad)?;
    let stats = rt.block_on(async {
        let session = rosa_nodes::session::open(&config.bus).await?;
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

/// `rosa bench study --workers N`: every (scenario, seed) as a job for the study workers on
/// the bus, with this process's config and airport text, and the table from their outcomes.
#[allow(clippy::too_many_arguments)]
fn shared_study(
    shared: SharedStudyArgs,
    workers: usize,
    mut config: RosaConfig,
    scenarios: &[u32],
    seeds: u64,
    replications: u64,
    budget: rosa_core::optimizer::SearchBudget,
    airport: &rosa_core::airport::Airport,
    bar: &indicatif::ProgressBar,
) -> anyhow::Result<Vec<bench::StudyBenchRow>> {
    use rosa_nodes::study::DispatchEvent;
    let seconds = |name: &str, s: f64| {
        (s.is_finite() && s > 0.0)
            .then(|| std::time::Duration::from_secs_f64(s))
            .ok_or_else(|| bad(format!("{name} must be a positive number of seconds")))
    };
    if workers == 0 {
        return Err(bad("--workers must be at least 1"));
    }
    let wait = seconds("--wait-for-workers", shared.wait_for_workers)?;
    let job_timeout = seconds("--job-timeout", shared.job_timeout)?;
    shared.bus.apply(&mut config);
    let name = config.traffic.airport.clone();
    // The text the workers rebuild the airport from (the digest says it is the same one).
    let (airport_toml, airport_file) = config.airport_text(&name, None).map_err(bad)?;
    for &scenario in scenarios {
        if airport.scenario(scenario).is_none() {
            return Err(bad(format!(
                "--scenarios: {} has no scenario {scenario}",
                airport.icao
            )));
        }
    }
    // A study depends on the core's settings only; the job carries those.
    let config_digest = rosa_stream::decide::config_digest(&config.core, airport);
    let mut jobs = Vec::new();
    for &scenario in scenarios {
        for seed in 1..=seeds {
            jobs.push(rosa_bus::messages::StudyJob {
                header: rosa_bus::messages::Header::now(),
                job: jobs.len() as u64,
                config: config.core.clone(),
                airport_toml: airport_toml.clone(),
                airport_file: airport_file.clone(),
                config_digest: config_digest.clone(),
                scenario,
                seed,
                replications,
                budget,
            });
        }
    }
    let keys = rosa_bus::keys::Keys::new(&name);
    let outcomes = runtime()?.block_on(async {
        let session = rosa_nodes::session::open(&config.bus).await?;
        let outcomes = rosa_nodes::study::dispatch(
            &session,
            &keys,
            jobs,
            workers,
            wait,
            job_timeout,
            |event| {
                if let DispatchEvent::Done { scenario, seed, .. } = &event {
                    bar.set_message(format!("scenario {scenario} seed {seed} done"));
                    bar.inc(1);
                }
                bar.suspend(|| eprintln!("{}", describe(&event)));
            },
        )
        .await;
        let _ = session.close().await;
        outcomes
    });
    let outcomes = outcomes.map_err(|e| match e {
        rosa_nodes::study::DispatchError::Refused { .. } => bad(e),
        other => anyhow::Error::from(other),
    })?;
    Ok(bench::study_rows(scenarios, &outcomes))
}

/// The coordinator's log line for a step of a shared study.
fn describe(event: &rosa_nodes::study::DispatchEvent) -> String {
    use rosa_nodes::study::DispatchEvent;
    match event {
        DispatchEvent::Found { workers } => format!("study workers: {}", workers.join(", ")),
        DispatchEvent::Joined { worker } => format!("study worker {worker} joined"),
        DispatchEvent::Sent {
            worker,
            scenario,
            seed,
        } => format!("scenario {scenario} seed {seed} → {worker}"),
        DispatchEvent::Done {
            worker,
            scenario,
            seed,
            wall_s,
        } => format!("scenario {scenario} seed {seed} done by {worker} in {wall_s:.1} s"),
        DispatchEvent::Lost {
            worker,
            scenario,
            seed,
            why,
        } => {
            format!("worker {worker} lost ({why}); scenario {scenario} seed {seed} goes to another")
        }
    }
}

/// A progress bar over the study's seeds on stderr (hidden when stderr is not a terminal).
fn seeds_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed} [{bar:30}] {pos}/{len} seeds {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    bar
}

/// Bad study input is the user's (exit 2); an unsafe schedule is rosa's (exit 1).
fn study_error(e: rosa_core::study::StudyError) -> anyhow::Error {
    match e {
        rosa_core::study::StudyError::Input(m) => bad(m),
        rosa_core::study::StudyError::Unsafe(u) => anyhow::Error::from(u),
    }
}

fn study(args: StudyArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    if args.reps == 0 {
        return Err(bad("--reps must be at least 1"));
    }
    if !(args.window_minutes.is_finite() && args.window_minutes > 0.0) {
        return Err(bad(format!(
            "--window-minutes must be a positive number, found {}",
            args.window_minutes
        )));
    }
    let name = args
        .airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(bad)?;
    let params = rosa_core::study::StudyParams {
        scenario: args.scenario,
        seed: args.seed,
        replications: args.reps,
        budget: args.budget.resolve(config)?,
        window_s: args.window_minutes * 60.0,
    };
    let study = rosa_core::study::run_study(config, &airport, &params).map_err(study_error)?;
    if let Some(dir) = &args.plots {
        let written = rosa::plots::study_plots(&study, dir)
            .map_err(|e| anyhow::anyhow!("writing plots to {}: {e}", dir.display()))?;
        for path in written {
            eprintln!("wrote {}", path.display());
        }
    }
    emit(args.json, &report::study_json(&study), || {
        report::study_table(&study)
    })?;
    Ok(ExitCode::SUCCESS)
}

fn check_schedule(args: CheckArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let schedule = read_schedule(&args.schedule, &instance)?;
    let violations = check(&instance, &schedule);
    if args.json {
        let list: Vec<String> = violations.iter().map(ToString::to_string).collect();
        let value = serde_json::json!({ "instance": instance.name, "passed": violations.is_empty(), "violations": list });
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", report::violations_text(&violations));
    }
    Ok(if violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(4)
    })
}
