//! `rosa info`: what a recording holds.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::{emit, input};

#[derive(Args)]
pub struct InfoArgs {
    pub file: PathBuf,
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: InfoArgs) -> anyhow::Result<ExitCode> {
    let loaded = rosa::audit::read::load(&args.file).map_err(input)?;
    let info = rosa::audit::info::info(&loaded);
    emit(args.json, &info, || rosa::audit::info::info_text(&info))?;
    Ok(ExitCode::SUCCESS)
}
