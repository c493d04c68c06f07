//! The `rosa` command line: parses arguments, loads configuration and calls the library.
//! Exit codes: 0 success, 1 internal error, 2 bad input (reason on stderr),
//! 3 no feasible schedule (the result is still printed).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand, ValueEnum};

use rosa::checker::check;
use rosa::config::RosaConfig;
use rosa::io::{Format, InputError, LoadError, load_instance, rosa_json, schedule_file};
use rosa::model::{Instance, Schedule};
use rosa::sim::{SimModel, Simulator, evaluate};
use rosa::solve::{Method, Objective, solve};
use rosa::{bench, report, traffic};

#[derive(Parser)]
#[command(name = "rosa", version, about = "Runway Operations Scheduling Advisor")]
struct Cli {
    /// rosa.toml to use (default: ./config/rosa.toml if present, else the built-in defaults).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Schedule an instance and print the schedule.
    Optimize(OptimizeArgs),
    /// Check a schedule file against an instance with the independent separation checker.
    Check(CheckArgs),
    /// Simulate a method's schedule (or a schedule file) under uncertainty and summarise it.
    Simulate(SimulateArgs),
    /// Generate synthetic traffic.
    #[command(subcommand)]
    Generate(GenerateCommand),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Args)]
struct InstanceArgs {
    /// Instance file (rosa JSON or OR-Library airland text).
    #[arg(long)]
    instance: PathBuf,
    #[arg(long, value_enum, default_value_t = FormatArg::Auto)]
    format: FormatArg,
    /// Number of identical runways (airland instances only; default 1).
    #[arg(long)]
    runways: Option<usize>,
}

#[derive(Args)]
struct OptimizeArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    #[arg(long, value_enum)]
    method: MethodArg,
    /// Default: et-cost when every flight has cost weights, else makespan.
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    /// Seed for randomised methods (recorded in the output).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Also write the JSON result to this file (a schedule file `rosa check` reads).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    /// Method whose schedule is simulated (ignored with --schedule).
    #[arg(long, value_enum, default_value_t = MethodArg::Fcfs)]
    method: MethodArg,
    /// Simulate this schedule file instead of running a method.
    #[arg(long)]
    schedule: Option<PathBuf>,
    /// Timing of the method's schedule (default as for `optimize`).
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    /// Replications (default: `simulation.replications` of the config).
    #[arg(long)]
    reps: Option<u64>,
    /// Seed of the random streams (default: `simulation.seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Independent replications instead of antithetic pairs.
    #[arg(long)]
    no_antithetic: bool,
    /// Every random variable at its mean: reproduces the timetable.
    #[arg(long)]
    deterministic: bool,
    /// Airport whose uncertainty model applies (default: the instance's, else `traffic.airport`).
    #[arg(long)]
    airport: Option<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct CheckArgs {
    #[command(flatten)]
    instance: InstanceArgs,
    /// Schedule file: a JSON object with `slots` (e.g. the output of `rosa optimize --json`).
    #[arg(long)]
    schedule: PathBuf,
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum GenerateCommand {
    /// Poisson traffic for one of the airport's scenarios (SPEC §2.5).
    Scenario {
        #[arg(long)]
        scenario: u32,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Keep only the flights whose target lies in window K (0-based) of the period.
        #[arg(long)]
        window: Option<u32>,
        /// Airport name or .toml path (default: `traffic.airport` of the config).
        #[arg(long)]
        airport: Option<String>,
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Scores other optimisers' final solutions with the `bench moo` measure (for peers).
    Score {
        #[arg(long)]
        problem: String,
        /// JSON: an array of runs, each an array of decision vectors.
        #[arg(long)]
        solutions: PathBuf,
    },
    /// The Tabu/Scatter Search on noisy benchmark functions: hypervolume ratio to the true front.
    Moo {
        /// ff2, zdt3-2, ff3, zdt3-30 (comma-separated) or all; zdt1-2 and zdt1-30 also work.
        #[arg(long, default_value = "all")]
        problem: String,
        /// Noise variances σ², comma-separated.
        #[arg(long, default_value = "0.01,0.05,0.1,0.15,0.2", value_delimiter = ',')]
        noise: Vec<f64>,
        #[arg(long, default_value_t = 10000)]
        evals: u64,
        #[arg(long, default_value_t = 30)]
        runs: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// Replications per second of the simulation for a generated IAD window.
    Sim {
        #[arg(long, default_value_t = 50)]
        aircraft: usize,
        #[arg(long, default_value_t = 20000)]
        reps: u64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// FCFS and greedy et-cost on OR-Library airland1–8 against the published optima.
    Airland {
        /// Directory with airlandN.txt and the README.md optima table.
        #[arg(long, default_value = "../shared/data/airland")]
        data: PathBuf,
        /// Timed repeats per run (the median is reported).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum FormatArg {
    Auto,
    Rosa,
    Airland,
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Fcfs,
    Greedy,
}

#[derive(Clone, Copy, ValueEnum)]
enum ObjectiveArg {
    Makespan,
    EtCost,
    Deviation,
}

/// An error that is the user's input, not rosa's fault (exit 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

fn bad(e: impl std::fmt::Display) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) if e.downcast_ref::<BadInput>().is_some() => {
            eprintln!("rosa: error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("rosa: internal error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Prints `value` as pretty JSON, or the table `text` renders.
fn emit<T: serde::Serialize>(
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

fn load_config(path: Option<&Path>) -> anyhow::Result<RosaConfig> {
    match path {
        Some(p) => RosaConfig::load(p).map_err(bad),
        None => RosaConfig::discover().map_err(bad),
    }
}

fn load(args: &InstanceArgs, config: &RosaConfig) -> anyhow::Result<Instance> {
    let format = match args.format {
        FormatArg::Auto => Format::Auto,
        FormatArg::Rosa => Format::Rosa,
        FormatArg::Airland => Format::Airland,
    };
    load_instance(&args.instance, format, args.runways, config).map_err(|e: LoadError| bad(e))
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let config = load_config(cli.config.as_deref())?;
    match cli.command {
        Command::Optimize(args) => optimize(args, &config),
        Command::Check(args) => check_schedule(args, &config),
        Command::Simulate(args) => simulate(args, &config),
        Command::Bench(BenchCommand::Score { problem, solutions }) => {
            use rosa::problems::benchmarks::{Function, Quality};
            let function = Function::parse(&problem).ok_or_else(|| {
                bad(format!(
                    "--problem: unknown problem \"{problem}\" (known: {})",
                    Function::NAMES.join(", ")
                ))
            })?;
            let file = solutions.display().to_string();
            let text = std::fs::read_to_string(&solutions)
                .map_err(|e| bad(format!("{file}: cannot read the file: {e}")))?;
            let runs: Vec<Vec<Vec<f64>>> = serde_json::from_str(&text).map_err(|e| {
                bad(format!(
                    "{file}:{}: expected an array of runs of decision vectors: {e}",
                    e.line()
                ))
            })?;
            let n = function.variables();
            if let Some(bad_len) = runs.iter().flatten().find(|x| x.len() != n) {
                return Err(bad(format!(
                    "{file}: a decision vector has {} values, {problem} has {n} variables",
                    bad_len.len()
                )));
            }
            let quality = Quality::new(&function);
            let truth = |run: &Vec<Vec<f64>>| {
                run.iter()
                    .map(|x| function.evaluate(x).to_vec())
                    .collect::<Vec<_>>()
            };
            let ratios: Vec<f64> = runs.iter().map(|r| quality.ratio(&truth(r))).collect();
            let raw: Vec<f64> = runs
                .iter()
                .map(|r| quality.normalised_hv(&truth(r)))
                .collect();
            let (mean, sd) = rosa::sim::metrics::mean_sd(&ratios);
            let value = serde_json::json!({
                "problem": problem, "runs": runs.len(), "hv_ratio_mean": mean, "hv_ratio_sd": sd,
                "hv_raw_mean": raw.iter().sum::<f64>() / raw.len().max(1) as f64, "ratios": ratios,
            });
            println!("{}", serde_json::to_string_pretty(&value)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Moo {
            problem,
            noise,
            evals,
            runs,
            seed,
            json,
        }) => {
            use rosa::problems::benchmarks::Function;
            let names: Vec<&str> = if problem == "all" {
                Function::NAMES.to_vec()
            } else {
                problem.split(',').collect()
            };
            let mut functions = Vec::new();
            for name in names {
                functions.push(Function::parse(name.trim()).ok_or_else(|| {
                    bad(format!(
                        "--problem: unknown problem \"{name}\" (known: {}, all)",
                        Function::NAMES.join(", ")
                    ))
                })?);
            }
            if let Some(v) = noise.iter().find(|v| !v.is_finite() || **v < 0.0) {
                return Err(bad(format!(
                    "--noise: variances must be finite and ≥ 0, found {v}"
                )));
            }
            if runs == 0 || evals == 0 {
                return Err(bad("--runs and --evals must be at least 1"));
            }
            let rows = bench::moo(&functions, &noise, evals, runs, seed, &config.search);
            emit(json, &rows, || report::moo_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Sim {
            aircraft,
            reps,
            seed,
            json,
        }) => {
            if reps == 0 || aircraft == 0 {
                return Err(bad("--reps and --aircraft must be at least 1"));
            }
            let result = bench::sim(&config, aircraft, reps, seed).map_err(bad)?;
            emit(json, &result, || report::sim_bench_text(&result))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate(GenerateCommand::Scenario {
            scenario,
            seed,
            window,
            airport,
            out,
        }) => {
            let name = airport.unwrap_or_else(|| config.traffic.airport.clone());
            let airport = config.airport(&name, None).map_err(bad)?;
            let Some(spec) = airport.scenario(scenario) else {
                let known: Vec<String> =
                    airport.scenarios.iter().map(|s| s.id.to_string()).collect();
                return Err(bad(format!(
                    "--scenario {scenario}: {} has scenarios {}",
                    airport.icao,
                    known.join(", ")
                )));
            };
            let instance = traffic::generate(&airport, spec, &config, seed, window).map_err(bad)?;
            let raw = rosa_json::to_raw(&instance, &name, Some(scenario), Some(seed));
            let text = serde_json::to_string_pretty(&raw)?;
            std::fs::write(&out, text + "\n")
                .with_context(|| format!("writing {}", out.display()))?;
            eprintln!(
                "wrote {} flights ({}) to {}",
                instance.flights.len(),
                instance.name,
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(BenchCommand::Airland { data, repeat, json }) => {
            let rows = bench::airland(&data, &config, repeat).map_err(|e| match e {
                bench::BenchError::Unsafe(u) => anyhow::Error::from(u),
                other => bad(other),
            })?;
            emit(json, &rows, || report::airland_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn method_of(arg: MethodArg) -> Method {
    match arg {
        MethodArg::Fcfs => Method::Fcfs,
        MethodArg::Greedy => Method::Greedy,
    }
}

fn objective_of(arg: Option<ObjectiveArg>, instance: &Instance) -> anyhow::Result<Objective> {
    Ok(match arg {
        None => Objective::default_for(instance),
        Some(ObjectiveArg::Makespan) => Objective::Makespan,
        Some(ObjectiveArg::Deviation) => Objective::Deviation,
        Some(ObjectiveArg::EtCost) if instance.has_cost_weights() => Objective::EtCost,
        Some(ObjectiveArg::EtCost) => {
            return Err(bad(format!(
                "--objective et-cost: instance {} has flights without cost weights",
                instance.name
            )));
        }
    })
}

fn optimize(args: OptimizeArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let method = method_of(args.method);
    let objective = objective_of(args.objective, &instance)?;
    let outcome = solve(&instance, method, objective, config)?;
    let json = report::outcome_json(&instance, &outcome, args.seed);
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

fn read_schedule(path: &Path, instance: &Instance) -> anyhow::Result<Schedule> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        bad(InputError::new(
            &file,
            None,
            None,
            format!("cannot read the file: {e}"),
        ))
    })?;
    schedule_file::parse(&text, &file, instance).map_err(bad)
}

fn simulate(args: SimulateArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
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
            let outcome = solve(
                &instance,
                method,
                objective_of(args.objective, &instance)?,
                config,
            )?;
            (outcome.timetable.schedule, method.name().to_string())
        }
    };
    let airport_name = args
        .airport
        .clone()
        .or_else(|| instance.airport.clone())
        .unwrap_or_else(|| config.traffic.airport.clone());
    let airport = config
        .airport(&airport_name, args.instance.instance.parent())
        .map_err(bad)?;
    let mut model = SimModel::new(&instance, &schedule, &airport).map_err(bad)?;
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
        let value = report::evaluation_json(
            &instance,
            &source,
            &airport_name,
            &evaluation,
            args.deterministic,
            threads,
        );
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!(
            "{}",
            report::evaluation_table(&instance, &source, &evaluation, args.deterministic)
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn check_schedule(args: CheckArgs, config: &RosaConfig) -> anyhow::Result<ExitCode> {
    let instance = load(&args.instance, config)?;
    let schedule = read_schedule(&args.schedule, &instance)?;
    let violations = check(&instance, &schedule);
    if args.json {
        let list: Vec<String> = violations.iter().map(ToString::to_string).collect();
        let value = serde_json::json!({ "instance": instance.name, "passed": violations.is_empty(), "violations": list });
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print!("{}", report::violations_text(&violations));
    }
    Ok(if violations.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(4)
    })
}
