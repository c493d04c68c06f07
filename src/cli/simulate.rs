//! `rosa simulate`: a schedule under uncertainty, summarised.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rosa::report;
use rosa_core::checker::check;
use rosa_core::sim::{SimModel, Simulator, evaluate};
use rosa_core::solve::solve;
use rosa_stream::config::RosaConfig;

use super::instance::{
    InstanceArgs, MethodArg, ObjectiveArg, laws_for, load, method_of, objective_of, read_schedule,
    request_for,
};
use super::{BudgetArgs, bad, input};

#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub instance: InstanceArgs,
    /// Method whose schedule is simulated (ignored with --schedule).
    #[arg(long, value_enum, default_value_t = MethodArg::Fcfs)]
    pub method: MethodArg,
    /// Simulate this schedule file instead of running a method.
    #[arg(long)]
    pub schedule: Option<PathBuf>,
    /// Timing of the method's schedule (default as for `optimize`).
    #[arg(long, value_enum)]
    pub objective: Option<ObjectiveArg>,
    #[command(flatten)]
    pub budget: BudgetArgs,
    /// Replications (default: `simulation.replications` of the config).
    #[arg(long)]
    pub reps: Option<u64>,
    /// Seed of the random streams (default: `simulation.seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Independent replications instead of antithetic pairs.
    #[arg(long)]
    pub no_antithetic: bool,
    /// Every random variable at its mean: reproduces the timetable.
    #[arg(long)]
    pub deterministic: bool,
    /// Airport whose uncertainty model applies (default: the instance's, else `traffic.airport`).
    #[arg(long)]
    pub airport: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SimulateArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let (airport_name, airport) = laws_for(
        args.airport.as_deref(),
        &instance,
        &args.instance.instance,
        config,
    )?;
    let (schedule, source) = match &args.schedule {
        Some(path) => {
            let schedule = read_schedule(path, &instance)?;
            let violations = check(&instance, &schedule);
            if !violations.is_empty() {
                eprintln!(
                    "rosa: warning: the schedule breaks {} rule(s) (first: {}); the simulation still keeps every separation",
                    violations.len(),
                    violations[0]
                );
            }
            (schedule, path.display().to_string())
        }
        None => {
            let method = method_of(args.method);
            let objective = objective_of(args.objective, method, &instance)?;
            let laws = std::sync::Arc::new(rosa_core::sim::model::SimLaws::new(&airport));
            let request = request_for(
                method,
                objective,
                args.seed.unwrap_or(config.simulation.seed),
                args.budget,
                Some(laws),
                config,
            )?;
            let outcome = solve(&instance, &request, config)?;
            (outcome.timetable.schedule, method.name().to_string())
        }
    };
    let mut model = SimModel::new(&instance, &schedule, &airport).map_err(input)?;
    if args.deterministic {
        model = model.deterministic();
    }
    let reps = args.reps.unwrap_or(config.simulation.replications);
    if reps == 0 {
        return Err(bad("--reps must be at least 1"));
    }
    let seed = args.seed.unwrap_or(config.simulation.seed);
    let antithetic = config.simulation.antithetic && !args.no_antithetic;
    let simulator = Simulator::new(&instance, &model);
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build()?;
    let evaluation = pool.install(|| evaluate(&simulator, seed, antithetic, reps));
    let threads = pool.current_num_threads();
    if args.json {
        let value = report::SimulateReport::new(
            &instance,
            &source,
            &airport_name,
            &evaluation,
            args.deterministic,
            threads,
        )
        .to_json();
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!(
            "{}",
            report::evaluation_table(&instance, &source, &evaluation, args.deterministic)
        );
    }
    Ok(ExitCode::SUCCESS)
}
