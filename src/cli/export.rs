//! `rosa export`: a recording's messages as JSON lines, CSV or an MCAP file viewers decode,
//! or its raw feed lines.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use super::{bad, emit, input};

#[derive(Args)]
pub struct ExportArgs {
    /// The recording (MCAP).
    pub file: PathBuf,
    #[arg(long, value_enum, default_value_t = ExportFormat::Jsonl)]
    pub format: ExportFormat,
    /// Topics (suffixes after rosa/<airport>/), comma-separated; default all.
    #[arg(long, value_delimiter = ',')]
    pub topics: Vec<String>,
    /// Write to this file instead of standard output (needed for mcap-json).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With mcap-json: print what the view holds as JSON.
    #[arg(long)]
    pub json: bool,
    /// Instead: the raw surveillance lines an adapter recorded, as its input file.
    #[arg(long, conflicts_with_all = ["format", "topics"])]
    pub feed: bool,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ExportFormat {
    Jsonl,
    Csv,
    /// An MCAP file viewers (Foxglove) decode: JSON messages with a JSON Schema per channel,
    /// the aircraft tracks as foxglove.LocationFix, the schedules as tables.
    McapJson,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let loaded = rosa::audit::read::load(&args.file).map_err(input)?;
    if matches!(args.format, ExportFormat::McapJson) && !args.feed {
        return view(&loaded, &args);
    }
    let mut out: Box<dyn Write> = match &args.out {
        Some(path) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(path).map_err(|e| {
                anyhow::Error::new(e).context(format!("{}: cannot create it", path.display()))
            })?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    if args.feed {
        let written = rosa::audit::export::export_feed(&loaded, &mut out).map_err(input)?;
        out.flush()?;
        for (a, b) in &written.gaps {
            eprintln!("rosa: warning: feed lines {a}–{b} are not in the recording");
        }
        eprintln!("wrote {} feed lines", written.lines);
        return Ok(ExitCode::SUCCESS);
    }
    let csv = matches!(args.format, ExportFormat::Csv);
    rosa::audit::export::export(&loaded, csv, &args.topics, &mut out)?;
    out.flush()?;
    warn_damage(&loaded);
    Ok(ExitCode::SUCCESS)
}

fn warn_damage(loaded: &rosa::audit::read::Loaded) {
    if let Some(d) = &loaded.damage {
        eprintln!(
            "rosa: warning: {}: {d}; exported what precedes it (see `rosa recover`)",
            loaded.path
        );
    }
}

/// `--format mcap-json`: the viewer's MCAP file.
fn view(loaded: &rosa::audit::read::Loaded, args: &ExportArgs) -> anyhow::Result<ExitCode> {
    let Some(out) = &args.out else {
        return Err(bad(
            "--format mcap-json writes an MCAP file: name it with --out VIEW.mcap",
        ));
    };
    if out.exists() && out.canonicalize().ok() == args.file.canonicalize().ok() {
        return Err(bad(format!(
            "--out {} is the recording itself; name another file",
            out.display()
        )));
    }
    let v = rosa::audit::view::export_view(loaded, &args.topics, out).map_err(input)?;
    warn_damage(loaded);
    emit(args.json, &v, || {
        format!(
            "wrote {}: {} messages on {} channels (JSON, a JSON Schema each), {} positions of {} aircraft, {} schedule tables, {} undecodable kept\n",
            v.output, v.messages, v.channels, v.track_points, v.aircraft, v.tables, v.undecodable
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
