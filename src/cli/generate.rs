//! `rosa generate day|feed|scenario`: synthetic traffic to files.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};
use rosa_core::io::rosa_json;
use rosa_core::traffic;
use rosa_stream::config::RosaConfig;

use super::{bad, input};

#[derive(Subcommand)]
pub enum GenerateCommand {
    /// A synthetic IAD day of flight announcements as MCAP (what `rosa run` replays).
    Day(DayArgs),
    /// A synthetic surveillance capture (the scene of tests/data/): SBS or JSON lines.
    Feed(FeedArgs),
    /// Poisson traffic for one of the airport's scenarios (SPEC §2.5).
    Scenario(ScenarioArgs),
    /// A large aircraft-landing instance in the OR-Library airland format (the structure of
    /// airland1–8: three plane types, non-triangular separations, earliness/lateness costs).
    Airland(AirlandArgs),
}

#[derive(Args)]
pub struct AirlandArgs {
    /// Number of planes.
    #[arg(long)]
    pub planes: usize,
    /// Planes appearing per time unit on average (airland8: about 0.1).
    #[arg(long, default_value_t = 0.1)]
    pub density: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct DayArgs {
    /// Local date, YYYY-MM-DD.
    #[arg(long)]
    pub date: String,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Airport name or .toml path (default: `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Every hourly rate of `[day]` times this (1.2: 20 % more traffic).
    #[arg(long, default_value_t = 1.0)]
    pub traffic_level: f64,
    /// A TOML file of runway closures, go-arounds, missed departure slots, priority flights
    /// and flow reversals to write into the day (replay/README.md shows the format).
    #[arg(long)]
    pub disruptions: Option<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct FeedArgs {
    /// UTC start, e.g. 2026-12-14T16:50:00Z.
    #[arg(long)]
    pub start: String,
    /// readsb and opensky: one snapshot document per second, one per line.
    #[arg(long, value_parser = ["sbs", "jsonl", "readsb", "opensky"], default_value = "sbs")]
    pub format: String,
    /// SBS: the receiver clock's offset from UTC, minutes.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub utc_offset_minutes: i32,
    /// "demo": the test scene (two arrivals, two departures, an overflight, National's
    /// traffic, a lost track); "flow-change": south flow, then runway 30 alone (north-west).
    #[arg(long, value_parser = ["demo", "flow-change"], default_value = "demo")]
    pub scene: String,
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args)]
pub struct ScenarioArgs {
    #[arg(long)]
    pub scenario: u32,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Keep only the flights whose target lies in window K (0-based) of the period.
    #[arg(long)]
    pub window: Option<u32>,
    /// Airport name or .toml path (default: `traffic.airport` of the config).
    #[arg(long)]
    pub airport: Option<String>,
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(command: GenerateCommand, config: RosaConfig) -> anyhow::Result<ExitCode> {
    match command {
        GenerateCommand::Day(args) => day(args, config),
        GenerateCommand::Feed(args) => feed(args, config),
        GenerateCommand::Scenario(args) => scenario(args, config),
        GenerateCommand::Airland(args) => airland(args),
    }
}

fn airland(args: AirlandArgs) -> anyhow::Result<ExitCode> {
    if args.planes < 2 || args.planes > rosa_core::model::MAX_FLIGHTS {
        return Err(bad(format!(
            "--planes: between 2 and {}, found {}",
            rosa_core::model::MAX_FLIGHTS,
            args.planes
        )));
    }
    if !(args.density.is_finite() && args.density > 0.0) {
        return Err(bad(format!(
            "--density: planes per time unit > 0, found {}",
            args.density
        )));
    }
    let text = rosa_core::io::airland_generator::generate(args.planes, args.density, args.seed);
    std::fs::write(&args.out, text).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!(
        "wrote {} planes (seed {}) to {}",
        args.planes,
        args.seed,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn day(args: DayArgs, config: RosaConfig) -> anyhow::Result<ExitCode> {
    let DayArgs {
        date,
        seed,
        airport,
        traffic_level,
        disruptions,
        out,
    } = args;
    let name = airport.unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(input)?;
    let plan = disruptions
        .map(|path| rosa_stream::disruptions::DisruptionPlan::load(&path))
        .transpose()
        .map_err(bad)?;
    let options = rosa_stream::day::DayOptions {
        traffic_level,
        disruptions: plan.as_ref(),
    };
    let summary = rosa_stream::day::generate(
        &config.day,
        &config,
        &airport,
        &name,
        &date,
        seed,
        options,
        &out,
    )
    .map_err(|e| match e {
        rosa_stream::day::DayError::Input(m) => bad(m),
        other => anyhow::Error::from(other),
    })?;
    let extra = if summary.disruptions > 0 {
        format!(" and {} disruptions", summary.disruptions)
    } else {
        String::new()
    };
    eprintln!(
        "wrote {} arrivals and {} departures{extra} ({} to {}) to {}",
        summary.arrivals,
        summary.departures,
        rosa_core::utc::format_utc(summary.first_ms),
        rosa_core::utc::format_utc(summary.last_ms),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn feed(args: FeedArgs, config: RosaConfig) -> anyhow::Result<ExitCode> {
    let FeedArgs {
        start,
        format,
        utc_offset_minutes,
        scene,
        out,
    } = args;
    let name = config.traffic.airport.clone();
    let airport = config.airport(&name, None).map_err(input)?;
    let geo = airport.surveillance().ok_or_else(|| {
        bad(format!(
            "{}: no [surveillance] section",
            airport.source().display()
        ))
    })?;
    let start_ms = rosa_stream::adapters::jsonl::parse_time(&start).map_err(|e| bad(e.reason))?;
    let flights = match scene.as_str() {
        "flow-change" => rosa_stream::adapters::synthetic::flow_change_scene(geo, start_ms),
        _ => rosa_stream::adapters::synthetic::demo_scene(geo, start_ms),
    };
    use rosa_stream::adapters::{FeedFormat, synthetic};
    let snapshots =
        |format| synthetic::snapshot_lines(&synthetic::jsonl_lines(&flights), format, Some(1000));
    let lines = match format.as_str() {
        "jsonl" => synthetic::jsonl_lines(&flights),
        "readsb" => snapshots(FeedFormat::Readsb),
        "opensky" => snapshots(FeedFormat::Opensky),
        _ => synthetic::sbs_lines(&flights, utc_offset_minutes),
    };
    rosa_stream::adapters::synthetic::write_capture(&out, &lines)
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "wrote {} lines ({} aircraft) to {}",
        lines.len(),
        flights.len(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn scenario(args: ScenarioArgs, config: RosaConfig) -> anyhow::Result<ExitCode> {
    let ScenarioArgs {
        scenario,
        seed,
        window,
        airport,
        out,
    } = args;
    let name = airport.unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(input)?;
    let Some(spec) = airport.scenario(scenario) else {
        let known: Vec<String> = airport
            .scenarios()
            .iter()
            .map(|s| s.id.to_string())
            .collect();
        return Err(bad(format!(
            "--scenario {scenario}: {} has scenarios {}",
            airport.icao(),
            known.join(", ")
        )));
    };
    let instance = traffic::generate(&airport, spec, &config, seed, window).map_err(input)?;
    let raw = rosa_json::to_raw(&instance, &name, Some(scenario), Some(seed));
    let text = serde_json::to_string_pretty(&raw)?;
    std::fs::write(&out, text + "\n").with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "wrote {} flights ({}) to {}",
        instance.flights().len(),
        instance.name(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
