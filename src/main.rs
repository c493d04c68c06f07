//! The `rosa` command line: parses arguments, loads configuration and hands each command to
//! its module under `cli/`. Exit codes: 0 success, 1 internal error, 2 bad input (reason on
//! stderr), 3 no feasible schedule or something lost (the result is still printed), 4 a
//! separation broken.

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::BadInput;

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
    Optimize(cli::optimize::OptimizeArgs),
    /// An instance with its airport's rules resolved (flights, runways, frozen operations,
    /// separation tables and runway rules), as JSON for other solvers.
    Resolve(cli::resolve::ResolveArgs),
    /// Check a schedule file against an instance with the independent separation checker.
    Check(cli::check::CheckArgs),
    /// Simulate a method's schedule (or a schedule file) under uncertainty and summarise it.
    Simulate(cli::simulate::SimulateArgs),
    /// Generate synthetic traffic.
    #[command(subcommand)]
    Generate(cli::generate::GenerateCommand),
    /// The streaming system in one process: replay a day through every node, record it.
    Run(Box<cli::run::RunArgs>),
    /// One node of the streaming system on its own (join others through `[bus]` endpoints).
    #[command(subcommand)]
    Node(cli::node::NodeCommand),
    /// What a recording holds (like `mcap info`, plus rosa's view of it).
    Info(cli::info::InfoArgs),
    /// Audit a recording: windows and decisions, the checker again, re-decisions, day KPIs.
    Audit(cli::audit::AuditArgs),
    /// Rebuild a recording cut off by a crash (exit 0 nothing lost, 3 some loss, 1 nothing).
    Recover(cli::recover::RecoverArgs),
    /// Decoded messages as JSON lines or CSV, or an MCAP file viewers decode.
    Export(cli::export::ExportArgs),
    /// The published IAD study: FCFS, deterministic and SbO in rolling horizon, simulated.
    Study(cli::study::StudyArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(cli::bench::BenchCommand),
    /// A test certificate authority and node certificates for the secure bus (`--secure`).
    Certs(cli::certs::CertsArgs),
    /// Set the runway configuration (flow) in use from a time on, on the bus.
    RunwayConfig(cli::runway_config::RunwayConfigArgs),
    /// Tell rosa of a disruption on the bus: a runway closure, a go-around, a departure not
    /// ready, a priority flight.
    Disrupt(cli::disrupt::DisruptArgs),
    /// Fit an airport's approach speeds and taxi factor from a recorded feed of its traffic.
    Calibrate(cli::calibrate::CalibrateArgs),
    /// Convert a surveillance export to the JSON lines the adapters read.
    #[command(subcommand)]
    Convert(cli::convert::ConvertCommand),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    match dispatch(Cli::parse()) {
        Ok(code) => code,
        Err(e) if e.downcast_ref::<BadInput>().is_some() => {
            eprintln!("rosa: error: {e}");
            ExitCode::from(2)
        }
        Err(e) if cli::caused_by_io(e.as_ref()) => {
            eprintln!("rosa: error: {}", cli::error_chain(&e));
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("rosa: internal error: {}", cli::error_chain(&e));
            ExitCode::from(1)
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    let config = cli::load_config(cli.config.as_deref())?;
    match cli.command {
        Command::Optimize(args) => cli::optimize::run(args, &config),
        Command::Check(args) => cli::check::run(args, &config),
        Command::Resolve(args) => cli::resolve::run(args, &config),
        Command::Simulate(args) => cli::simulate::run(args, &config),
        Command::Generate(command) => cli::generate::run(command, config),
        Command::Run(args) => cli::run::run(*args, config),
        Command::Node(command) => cli::node::run(command, config),
        Command::Info(args) => cli::info::run(args),
        Command::Audit(args) => cli::audit::run(args, &config),
        Command::Recover(args) => cli::recover::run(args),
        Command::Export(args) => cli::export::run(args),
        Command::Certs(args) => cli::certs::run(args),
        Command::RunwayConfig(args) => cli::runway_config::run(args, config),
        Command::Disrupt(args) => cli::disrupt::run(args, config),
        Command::Convert(command) => cli::convert::run(command),
        Command::Calibrate(args) => cli::calibrate::run(args, &config),
        Command::Study(args) => cli::study::run(args, config),
        Command::Bench(command) => cli::bench::run(command, config, cli.config.as_deref()),
    }
}
