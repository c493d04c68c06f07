//! `rosa study`: the published IAD study for one scenario and seed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rosa::report;
use rosa_stream::config::RosaConfig;

use super::{BudgetArgs, bad, emit, input};

#[derive(Args)]
pub struct StudyArgs {
    #[arg(long)]
    pub scenario: u32,
    /// Seed of the traffic (the searches and the evaluation derive their streams from it).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Replications of each joined schedule's evaluation.
    #[arg(long, default_value_t = 50)]
    pub reps: u64,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Planning-window length in minutes (the published sensitivity: 20, 25, 30, 35, 40).
    #[arg(long, default_value_t = 20.0)]
    pub window_minutes: f64,
    /// Airport name or .toml path (default: `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Write SVG plots (Pareto fronts, delay over time, runway Gantt charts) to this directory.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    #[command(flatten)]
    pub overrides: StudyOverrides,
    #[arg(long)]
    pub json: bool,
}

/// The study's config overrides: SbO's first objective (`optimizer.throughput`) and the FCFS
/// baseline's timing (`study.fcfs_timing`).
#[derive(Args, Clone)]
pub struct StudyOverrides {
    /// SbO's f1: mean-delay (the default) or makespan (SPEC §1).
    #[arg(long, value_parser = ["makespan", "mean-delay"])]
    pub throughput: Option<String>,
    /// FCFS plans each flight from its ready time (earliest, the default) or never before its
    /// target (target: the tower without a planner).
    #[arg(long, value_parser = ["earliest", "target"])]
    pub fcfs_timing: Option<String>,
}

impl StudyOverrides {
    pub fn apply(&self, config: &mut RosaConfig) -> anyhow::Result<()> {
        if let Some(name) = &self.throughput {
            config.optimizer.throughput = serde_json::from_value(serde_json::json!(name))?;
        }
        if let Some(name) = &self.fcfs_timing {
            config.study.fcfs_timing = serde_json::from_value(serde_json::json!(name))?;
        }
        Ok(())
    }
}

/// A progress bar over the study's seeds on stderr (hidden when stderr is not a terminal).
pub fn seeds_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed} [{bar:30}] {pos}/{len} seeds {msg}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    bar
}

/// Bad study input is the user's (exit 2); an unsafe schedule is rosa's (exit 1).
pub fn study_error(e: rosa_core::study::StudyError) -> anyhow::Error {
    match e {
        rosa_core::study::StudyError::Input(m) => bad(m),
        rosa_core::study::StudyError::Unsafe(u) => anyhow::Error::from(u),
    }
}

pub fn run(args: StudyArgs, mut config: RosaConfig) -> anyhow::Result<ExitCode> {
    args.overrides.apply(&mut config)?;
    let config = &config;
    if args.reps == 0 {
        return Err(bad("--reps must be at least 1"));
    }
    if !(args.window_minutes.is_finite() && args.window_minutes > 0.0) {
        return Err(bad(format!(
            "--window-minutes must be a positive number, found {}",
            args.window_minutes
        )));
    }
    let name = args
        .airport
        .clone()
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config.airport(&name, None).map_err(input)?;
    let params = rosa_core::study::StudyParams {
        scenario: args.scenario,
        seed: args.seed,
        replications: args.reps,
        budget: args.budget.resolve(config)?,
        window_s: args.window_minutes * 60.0,
    };
    let study = rosa_core::study::run_study(config, &airport, &params).map_err(study_error)?;
    if let Some(dir) = &args.plots {
        let written = rosa::plots::study_plots(
            &study,
            rosa::plots::FrontEstimates {
                throughput: config.optimizer.throughput,
                replications: config.optimizer.final_replications,
            },
            dir,
        )
        .map_err(|e| anyhow::anyhow!("writing plots to {}: {e}", dir.display()))?;
        for path in written {
            eprintln!("wrote {}", path.display());
        }
    }
    let report = report::StudyReport::new(&study);
    emit(args.json, &report.to_json(), || {
        report::study_table(&report)
    })?;
    Ok(ExitCode::SUCCESS)
}
