//! Instances on the command line: the file, its format, the method and objective asked for.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use rosa_core::io::{Format, load_instance, schedule_file};
use rosa_core::model::{Instance, Schedule};
use rosa_core::solve::{Method, Objective, Request};
use rosa_stream::config::RosaConfig;

use super::{BudgetArgs, bad, input};

#[derive(Args)]
pub struct InstanceArgs {
    /// Instance file (rosa JSON or OR-Library airland text).
    #[arg(long)]
    pub instance: PathBuf,
    #[arg(long, value_enum, default_value_t = FormatArg::Auto)]
    pub format: FormatArg,
    /// Number of identical runways (airland instances only; default 1).
    #[arg(long)]
    pub runways: Option<usize>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum FormatArg {
    Auto,
    Rosa,
    Airland,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum MethodArg {
    Fcfs,
    Greedy,
    /// Tabu/Scatter Search on total |t − δ| or makespan of the deterministic timetable; et-cost by a sequence search with exact timing (OR-Library case).
    Deterministic,
    /// Simulation-based optimisation of makespan and unfairness.
    Sbo,
    /// Proves the optimum makespan, deviation or et-cost (identical runways), or reports the best
    /// found with its lower bound and gap (`--budget-evals` counts nodes).
    Exact,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ObjectiveArg {
    Makespan,
    EtCost,
    Deviation,
}

pub fn load(args: &InstanceArgs, config: &RosaConfig) -> anyhow::Result<Instance> {
    let format = match args.format {
        FormatArg::Auto => Format::Auto,
        FormatArg::Rosa => Format::Rosa,
        FormatArg::Airland => Format::Airland,
    };
    load_instance(&args.instance, format, args.runways, config).map_err(input)
}

pub fn method_of(arg: MethodArg) -> Method {
    match arg {
        MethodArg::Fcfs => Method::Fcfs,
        MethodArg::Greedy => Method::Greedy,
        MethodArg::Deterministic => Method::Deterministic,
        MethodArg::Sbo => Method::Sbo,
        MethodArg::Exact => Method::Exact,
    }
}

pub fn objective_of(
    arg: Option<ObjectiveArg>,
    method: Method,
    instance: &Instance,
) -> anyhow::Result<Objective> {
    match (method, arg) {
        (Method::Sbo, None | Some(ObjectiveArg::Makespan)) => return Ok(Objective::Makespan),
        (Method::Sbo, Some(_)) => {
            return Err(bad(
                "--objective: sbo optimises makespan and unfairness (leave --objective out)",
            ));
        }
        (Method::Deterministic, None) if !instance.has_cost_weights() => {
            return Ok(Objective::Deviation);
        }
        _ => {}
    }
    Ok(match arg {
        None => Objective::default_for(instance),
        Some(ObjectiveArg::Makespan) => Objective::Makespan,
        Some(ObjectiveArg::Deviation) => Objective::Deviation,
        Some(ObjectiveArg::EtCost) if instance.has_cost_weights() => Objective::EtCost,
        Some(ObjectiveArg::EtCost) => {
            return Err(bad(format!(
                "--objective et-cost: instance {} has flights without cost weights",
                instance.name()
            )));
        }
    })
}

/// The simulation laws of the airport named on the command line, the instance's, or
/// `traffic.airport`.
pub fn laws_for(
    airport: Option<&str>,
    instance: &Instance,
    instance_path: &Path,
    config: &RosaConfig,
) -> anyhow::Result<(String, rosa_core::airport::Airport)> {
    let name = airport
        .map(str::to_owned)
        .or_else(|| instance.airport().map(str::to_owned))
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config
        .airport(&name, instance_path.parent())
        .map_err(input)?;
    Ok((name, airport))
}

pub fn request_for(
    method: Method,
    objective: Objective,
    seed: u64,
    budget: BudgetArgs,
    laws: Option<std::sync::Arc<rosa_core::sim::model::SimLaws>>,
    config: &RosaConfig,
) -> anyhow::Result<Request> {
    Ok(Request {
        method,
        objective,
        seed,
        budget: if method == Method::Exact {
            budget.resolve_for_quality(rosa_core::exact::ExactBudget::DEFAULT_NODES)?
        } else {
            budget.resolve(config)?
        },
        laws,
        warm: None,
    })
}

pub fn read_schedule(path: &Path, instance: &Instance) -> anyhow::Result<Schedule> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).with_context(|| format!("{file}: cannot read the file"))?;
    schedule_file::parse(&text, &file, instance).map_err(input)
}
