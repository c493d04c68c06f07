//! `rosa check`: a schedule file against the independent separation checker.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rosa::report;
use rosa_core::checker::check;
use rosa_stream::config::RosaConfig;

use super::emit;
use super::instance::{InstanceArgs, load, read_schedule};

#[derive(Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub instance: InstanceArgs,
    /// Schedule file: a JSON object with `slots` (e.g. the output of `rosa optimize --json`).
    #[arg(long)]
    pub schedule: PathBuf,
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: CheckArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let schedule = read_schedule(&args.schedule, &instance)?;
    let violations = check(&instance, &schedule);
    let verdict = report::CheckReport::new(instance.name(), &violations);
    emit(args.json, &verdict, || report::violations_text(&violations))?;
    Ok(if violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(4)
    })
}
