//! `rosa export`: a recording's messages as JSON lines or CSV, or its raw feed lines.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};

use super::input;

#[derive(Args)]
pub struct ExportArgs {
    pub file: PathBuf,
    #[arg(long, value_enum, default_value_t = ExportFormat::Jsonl)]
    pub format: ExportFormat,
    /// Topics (suffixes after rosa/<airport>/), comma-separated; default all.
    #[arg(long, value_delimiter = ',')]
    pub topics: Vec<String>,
    /// Instead: the raw surveillance lines an adapter recorded, as its input file.
    #[arg(long, conflicts_with_all = ["format", "topics"])]
    pub feed: bool,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ExportFormat {
    Jsonl,
    Csv,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let loaded = rosa::audit::read::load(&args.file).map_err(input)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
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
    if let Some(d) = &loaded.damage {
        eprintln!(
            "rosa: warning: {}: {d}; exported what precedes it (see `rosa recover`)",
            loaded.path
        );
    }
    Ok(ExitCode::SUCCESS)
}
