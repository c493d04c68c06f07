//! The command line: one module per command, each parsing its arguments, calling one
//! library entry point and rendering the result. What they share is here.

use std::path::Path;

use clap::Args;
use rosa_core::optimizer::SearchBudget;
use rosa_stream::config::RosaConfig;

/// Where the bus session listens and connects (overrides `[bus]`).
#[derive(Args, Clone)]
pub struct BusArgs {
    /// zenoh endpoint to listen on (repeatable), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// The secure bus profile with the certificates in DIR (`rosa certs --out DIR`): TLS
    /// endpoints only, mutual authentication, rosa's access rules (`[bus.security]`).
    #[arg(long, value_name = "DIR")]
    pub secure: Option<std::path::PathBuf>,
}

impl BusArgs {
    /// Applies the flags and checks the resulting `[bus]` (exit 2 naming the key).
    pub fn apply(&self, config: &mut RosaConfig) -> anyhow::Result<()> {
        if !self.listen.is_empty() {
            config.bus.listen = self.listen.clone();
        }
        if !self.connect.is_empty() {
            config.bus.connect = self.connect.clone();
        }
        if let Some(dir) = &self.secure {
            let kept = config.bus.security.take();
            config.bus.security = Some(rosa_bus::config::BusSecurity {
                certificates: dir.display().to_string(),
                identity: kept.as_ref().and_then(|s| s.identity.clone()),
                access_control: kept.and_then(|s| s.access_control),
            });
        }
        config
            .bus
            .validate()
            .map_err(|e| bad(format!("{}: {}", e.key, e.expected)))
    }
}

/// Search budgets (deterministic and sbo methods).
#[derive(Args, Clone, Copy)]
pub struct BudgetArgs {
    /// Evaluation budget (objective samples; branch-and-bound nodes for the exact method): the
    /// result is a pure function of the seed.
    #[arg(long)]
    pub budget_evals: Option<u64>,
    /// Wall-clock budget in milliseconds (default: `optimizer.budget_ms` when neither is given;
    /// the quality benchmarks default to an evaluation budget instead).
    #[arg(long)]
    pub budget_ms: Option<u64>,
}

impl BudgetArgs {
    /// For a benchmark of quality: `default_evaluations` when no budget is given, so its
    /// result is the same on any machine (a wall-clock budget only when asked for).
    pub fn resolve_for_quality(self, default_evaluations: u64) -> anyhow::Result<SearchBudget> {
        let evaluations = self
            .budget_evals
            .or(self.budget_ms.is_none().then_some(default_evaluations));
        BudgetArgs {
            budget_evals: evaluations,
            ..self
        }
        .resolve_with_default_ms(0)
    }

    pub fn resolve(self, config: &RosaConfig) -> anyhow::Result<SearchBudget> {
        self.resolve_with_default_ms(config.optimizer.budget_ms)
    }

    fn resolve_with_default_ms(self, default_ms: u64) -> anyhow::Result<SearchBudget> {
        if self.budget_evals == Some(0) || self.budget_ms == Some(0) {
            return Err(bad("--budget-evals and --budget-ms must be at least 1"));
        }
        Ok(SearchBudget::resolve(
            self.budget_evals,
            self.budget_ms,
            default_ms,
        ))
    }
}

/// An error that is the user's input, not rosa's fault (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(String);

pub fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// A file the user named is not there: an I/O failure (exit 1) like any unreadable file.
pub fn missing(what: String) -> anyhow::Error {
    std::io::Error::new(std::io::ErrorKind::NotFound, what).into()
}

/// A library error about what the user gave: bad input (exit 2), unless a file could not be
/// read or written (an I/O failure, exit 1), which keeps its cause.
pub fn input<E: std::error::Error + Send + Sync + 'static>(e: E) -> anyhow::Error {
    if caused_by_io(&e) {
        anyhow::Error::new(e)
    } else {
        bad(e)
    }
}

/// The error and its causes, each cause once (many messages already end with their cause).
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !out.ends_with(&text) {
            if !out.is_empty() {
                out += ": ";
            }
            out += &text;
        }
    }
    out
}

/// Whether `e` or any error behind it is an I/O error.
pub fn caused_by_io(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut next = Some(e);
    while let Some(e) = next {
        if e.is::<std::io::Error>() {
            return true;
        }
        next = e.source();
    }
    false
}

/// Prints `value` as pretty JSON, or the table `text` renders.
pub fn emit<T: serde::Serialize>(
    json: bool,
    value: &T,
    text: impl FnOnce() -> String,
) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(value)?);
    } else {
        print!("{}", text());
    }
    Ok(())
}

pub fn load_config(path: Option<&Path>) -> anyhow::Result<RosaConfig> {
    match path {
        Some(p) => RosaConfig::load(p).map_err(input),
        None => RosaConfig::discover().map_err(input),
    }
}

pub fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?)
}

pub mod audit;
pub mod bench;
pub mod bench_days;
pub mod calibrate;
pub mod certs;
pub mod check;
pub mod convert;
pub mod disrupt;
pub mod export;
pub mod generate;
pub mod info;
pub mod instance;
pub mod node;
pub mod optimize;
pub mod recover;
pub mod resolve;
pub mod run;
pub mod runway_config;
pub mod simulate;
pub mod study;

/// Publishes one message on `key` as the tower supervisor, once a subscriber (the horizon
/// manager, a recorder) is there; an error when none comes within `wait_s` seconds.
pub fn publish_as_supervisor(
    config: &RosaConfig,
    key: &str,
    bytes: Vec<u8>,
    wait_s: f64,
) -> anyhow::Result<()> {
    let wait = std::time::Duration::from_secs_f64(wait_s.max(0.0));
    runtime()?.block_on(async {
        let session = rosa_nodes::session::open(&config.bus, "supervisor").await?;
        let deadline = std::time::Instant::now() + wait;
        if !rosa_nodes::replay::wait_for_match(&session, key, true, deadline).await? {
            anyhow::bail!(
                "nobody subscribes to {key} (no horizon manager or recorder reached within {:.0} s); nothing was sent",
                wait.as_secs_f64()
            );
        }
        rosa_nodes::session::publish(&session, key, bytes).await?;
        session.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
        anyhow::Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(budget_evals: Option<u64>, budget_ms: Option<u64>) -> BudgetArgs {
        BudgetArgs {
            budget_evals,
            budget_ms,
        }
    }

    #[test]
    fn a_quality_benchmark_counts_evaluations_unless_told_otherwise() {
        let b = args(None, None).resolve_for_quality(20_000).unwrap();
        assert_eq!((b.evaluations, b.wall_ms), (Some(20_000), None));
        assert!(b.reproducible());
        let b = args(Some(300), None).resolve_for_quality(20_000).unwrap();
        assert_eq!((b.evaluations, b.wall_ms), (Some(300), None));
        let b = args(None, Some(5000)).resolve_for_quality(20_000).unwrap();
        assert_eq!((b.evaluations, b.wall_ms), (None, Some(5000)));
        assert!(args(Some(0), None).resolve_for_quality(1).is_err());
    }
}
