//! `rosa resolve`: an instance with its airport's rules resolved, as JSON for other solvers.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use rosa_core::io::resolved::resolve;
use rosa_stream::config::RosaConfig;

use super::instance::{InstanceArgs, load};

#[derive(Args)]
pub struct ResolveArgs {
    #[command(flatten)]
    pub instance: InstanceArgs,
    /// Write the JSON here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: ResolveArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let text = serde_json::to_string(&resolve(&instance))? + "\n";
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
