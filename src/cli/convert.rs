//! `rosa convert traffic FILE`: a `traffic` library export (one JSON array of state records,
//! gzip or not) as the JSON lines the adapters read, in time order.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use rosa_stream::adapters::traffic;

use super::{input, missing};

#[derive(Subcommand)]
pub enum ConvertCommand {
    /// A `traffic` library export (`Traffic.to_json`, its samples, OpenSky history through
    /// it) to rosa's JSON lines, sorted by time (`rosa run --jsonl` reads the result).
    Traffic(TrafficArgs),
}

#[derive(Args)]
pub struct TrafficArgs {
    /// The export: a JSON array of records, optionally gzip-compressed.
    pub file: PathBuf,
    /// Where to write the JSON lines (default: standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print what was read and written as JSON (with `--out`).
    #[arg(long)]
    pub json: bool,
}

pub fn run(command: ConvertCommand) -> anyhow::Result<ExitCode> {
    let ConvertCommand::Traffic(args) = command;
    let name = args.file.display().to_string();
    let file = std::fs::File::open(&args.file)
        .map_err(|e| missing(format!("{name}: cannot read the file: {e}")))?;
    let report = match &args.out {
        Some(out) => {
            let writer = std::fs::File::create(out).map_err(|e| {
                anyhow::Error::new(e).context(format!("{}: cannot write the file", out.display()))
            })?;
            traffic::convert(&name, file, std::io::BufWriter::new(writer)).map_err(input)?
        }
        None => traffic::convert(&name, file, std::io::stdout().lock()).map_err(input)?,
    };
    for r in &report.rejected {
        eprintln!(
            "rosa: {name}: record {} (icao24 {}): {}: {}; left out",
            r.index,
            r.icao24.as_deref().unwrap_or("?"),
            r.field,
            r.reason
        );
    }
    let summary = format!(
        "{} records, {} written for {} aircraft ({} left out), {} to {}",
        report.records,
        report.written,
        report.aircraft,
        report.rejected.len(),
        time(report.first_ms),
        time(report.last_ms)
    );
    match (&args.out, args.json) {
        (Some(_), true) => println!("{}", serde_json::to_string_pretty(&report)?),
        (Some(_), false) => println!("{summary}"),
        (None, _) => {
            std::io::stdout().flush()?;
            eprintln!("rosa: {summary}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn time(ms: Option<i64>) -> String {
    ms.map_or_else(|| "-".into(), rosa_core::utc::format_utc)
}
