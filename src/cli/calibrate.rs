//! `rosa calibrate FEED`: an airport's approach speeds and taxi factor fitted from a recorded
//! feed of its own traffic, beside the values its airport file has.

use std::io::BufRead;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rosa_stream::adapters::calibrate::{CalibrationReport, Calibrator};
use rosa_stream::adapters::{FeedFormat, Parsed};
use rosa_stream::config::RosaConfig;

use super::{bad, emit, input, missing};

#[derive(Args)]
pub struct CalibrateArgs {
    /// The recorded feed (a file in the format `--format` names).
    pub feed: PathBuf,
    /// sbs, jsonl, readsb or opensky.
    #[arg(long, default_value = "jsonl")]
    pub format: String,
    /// The SBS receiver's clock offset from UTC, minutes (default: `adapter.sbs_utc_offset_minutes`).
    #[arg(long)]
    pub utc_offset_minutes: Option<i32>,
    /// Airport (default: `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Print the fitted values as airport-file lines instead of the table.
    #[arg(long, conflicts_with = "json")]
    pub toml: bool,
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: CalibrateArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let format = FeedFormat::ALL
        .into_iter()
        .find(|f| f.name() == args.format)
        .ok_or_else(|| {
            bad(format!(
                "--format {}: one of sbs, jsonl, readsb, opensky",
                args.format
            ))
        })?;
    let name = args
        .airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(input)?;
    let offset = args
        .utc_offset_minutes
        .unwrap_or(config.adapter.sbs_utc_offset_minutes);
    let shown = args.feed.display().to_string();
    let file = std::fs::File::open(&args.feed)
        .map_err(|e| missing(format!("{shown}: cannot read the file: {e}")))?;
    let mut calibrator = Calibrator::new(config.adapter_settings(), &airport).map_err(input)?;
    let mut refused = 0u64;
    for (n, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| anyhow::anyhow!("{shown}: line {}: {e}", n + 1))?;
        match format.parse(&line, offset) {
            Ok(Parsed::Observation(o)) => calibrator.observe(&o),
            Ok(Parsed::Snapshot(s)) => s.observations.iter().for_each(|o| calibrator.observe(o)),
            Ok(Parsed::Nothing) => {}
            Err(e) => {
                refused += 1;
                if refused <= 5 {
                    eprintln!("rosa: {shown}: line {}: {}: {}", n + 1, e.field, e.reason);
                }
            }
        }
    }
    if refused > 5 {
        eprintln!("rosa: {shown}: {refused} lines refused in all");
    }
    let report = calibrator.finish();
    if args.toml {
        print!("{}", report.toml(airport.classes().len()));
        return Ok(ExitCode::SUCCESS);
    }
    emit(args.json, &report, || table(&report))?;
    Ok(ExitCode::SUCCESS)
}

fn table(r: &CalibrationReport) -> String {
    let f = |x: Option<f64>| x.map_or("—".into(), |v| format!("{v:.0}"));
    let mut out = format!(
        "{}: {} observations, {} landings, {} take-offs\n\n{:<32} {:>9} {:>8} {:>8} {:>11}\n",
        r.airport,
        r.observations,
        r.landings,
        r.takeoffs,
        "approach segment",
        "NM out",
        "fitted",
        "samples",
        "configured"
    );
    for s in &r.approach {
        out += &format!(
            "{:<32} {:>4.0}–{:<4.0} {:>8} {:>8} {:>11.0}\n",
            s.segment,
            s.from_nm,
            s.to_nm,
            f(s.median_kt),
            s.samples,
            s.configured_kt
        );
    }
    out += &format!(
        "{:<32} {:>9} {:>8} {:>8} {:>11.0}\n",
        "final approach (last 0.5 NM)",
        "",
        f(r.final_approach_kt),
        "",
        r.configured_final_approach_kt
    );
    if let Some(t) = &r.taxi {
        out += &format!(
            "\ntaxi: {} departures, median {:.0} s from taxi start to lift-off; taxi route factor {:.2} at the median (configured {:.2}), {:.2} unimpeded (20th percentile)\n",
            t.samples,
            t.median_taxi_s,
            t.taxi_route_factor,
            t.configured_factor,
            t.unimpeded_factor
        );
    }
    out
}
