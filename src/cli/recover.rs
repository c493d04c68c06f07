//! `rosa recover`: rebuild a recording cut off by a crash.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

#[derive(Args)]
pub struct RecoverArgs {
    pub input: PathBuf,
    pub output: PathBuf,
}

/// Exit 0: nothing lost; 3: what followed the damage is lost; 1: nothing recovered.
pub fn run(args: RecoverArgs) -> anyhow::Result<ExitCode> {
    match rosa::audit::recover::recover(&args.input, &args.output) {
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
