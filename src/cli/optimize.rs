//! `rosa optimize`: schedule an instance with one method.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use rosa::report;
use rosa_core::solve::{Method, solve};
use rosa_stream::config::RosaConfig;

use super::instance::{
    InstanceArgs, MethodArg, ObjectiveArg, laws_for, load, method_of, objective_of, request_for,
};
use super::{BudgetArgs, emit};

#[derive(Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub instance: InstanceArgs,
    #[arg(long, value_enum)]
    pub method: MethodArg,
    /// Default: et-cost when every flight has cost weights, else makespan.
    #[arg(long, value_enum)]
    pub objective: Option<ObjectiveArg>,
    /// Seed for randomised methods (recorded in the output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Airport whose uncertainty model SbO simulates (default: the instance's, else
    /// `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the JSON result to this file (a schedule file `rosa check` reads).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: OptimizeArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let method = method_of(args.method);
    let objective = objective_of(args.objective, method, &instance)?;
    let laws = if method == Method::Sbo {
        let (_, airport) = laws_for(
            args.airport.as_deref(),
            &instance,
            &args.instance.instance,
            config,
        )?;
        Some(std::sync::Arc::new(rosa_core::sim::model::SimLaws::new(
            &airport,
        )))
    } else {
        None
    };
    let request = request_for(method, objective, args.seed, args.budget, laws, config)?;
    let outcome = solve(&instance, &request, config)?;
    let json = report::OptimizeReport::new(&instance, &outcome, args.seed).to_json();
    if let Some(path) = &args.out {
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    emit(args.json, &json, || {
        report::outcome_table(&instance, &outcome)
    })?;
    if outcome.feasible() {
        Ok(ExitCode::SUCCESS)
    } else {
        for late in &outcome.timetable.late {
            eprintln!("rosa: infeasible: {}", late.describe(&instance));
        }
        Ok(ExitCode::from(3))
    }
}
