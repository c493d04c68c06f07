//! Settings of the scheduling core: the `[scheduling]`, `[greedy]`, `[traffic]`,
//! `[simulation]`, `[sedr]`, `[search]`, `[optimizer]` and `[study]` sections of rosa.toml,
//! and where airport files are found. The core's features take these (`CoreConfig` or one
//! section), never `config::RosaConfig`, which adds the streaming system's sections on top.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::airport::{Airport, ConfigError};

/// The shipped IAD airport file, compiled in as the fallback for `airport = "iad"`.
pub const DEFAULT_IAD_TOML: &str = include_str!("../../../config/airports/iad.toml");

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SchedulingConfig {
    pub max_delay_s: f64,
}

impl Default for SchedulingConfig {
    fn default() -> Self {
        SchedulingConfig { max_delay_s: 600.0 }
    }
}

/// Which time plays d_j in the greedy rule's due-date term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DueTerm {
    Target,
    Due,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GreedyConfig {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub due_term: DueTerm,
}

impl Default for GreedyConfig {
    fn default() -> Self {
        GreedyConfig {
            k1: 2.0,
            k2: 0.75,
            k3: 1.7,
            due_term: DueTerm::Target,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrafficConfig {
    pub airport: String,
    pub period_s: f64,
    pub margin_s: f64,
    pub window_s: f64,
    pub arrival_max_speedup: f64,
    pub departure_ready_margin_s: f64,
}

impl Default for TrafficConfig {
    fn default() -> Self {
        TrafficConfig {
            airport: "iad".into(),
            period_s: 3600.0,
            margin_s: 1800.0,
            window_s: 1200.0,
            arrival_max_speedup: 0.10,
            departure_ready_margin_s: 120.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    pub replications: u64,
    pub seed: u64,
    pub antithetic: bool,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            replications: 50,
            seed: 1,
            antithetic: true,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SedrConfig {
    pub t_min: u64,
    pub cap: u64,
    pub threshold: f64,
}

impl Default for SedrConfig {
    fn default() -> Self {
        SedrConfig {
            t_min: 10,
            cap: 50,
            threshold: 0.05,
        }
    }
}

/// The search-based runway methods (`--method deterministic|sbo`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizerConfig {
    /// SbO's first objective: "makespan" (SPEC §1) or "mean-delay".
    pub throughput: crate::problems::runway::Throughput,
    /// Wall-clock budget per window when no evaluation budget is given.
    pub budget_ms: u64,
    /// Weights of the normalised (makespan, unfairness) choosing the recommended schedule.
    pub recommend_weights: [f64; 2],
    /// Penalty per offending flight or infeasible replication (seconds on the makespan).
    pub penalty_s: f64,
    /// How many positions of its runway's sequence a move takes a flight at most.
    pub move_span: usize,
    /// Constrained position shifting (|shift| ≤ this); absent = off.
    pub max_position_shift: Option<usize>,
    /// No flight planned later than its FCFS start plus this (seconds, per operation type);
    /// absent = off. Not a key of `[optimizer]`: the horizon sets it (`horizon.…`).
    #[serde(skip)]
    pub max_delay_over_fcfs_s: Option<PerOperation>,
    /// Weight of a second of landing delay against one of take-off delay in "mean-delay";
    /// set by the horizon like the cap.
    #[serde(skip)]
    pub arrival_delay_weight: f64,
    /// Replications re-scoring the final Pareto candidates on fresh streams.
    pub final_replications: u64,
    /// Branch-and-bound nodes the deterministic optimizer spends first on proving the
    /// window's optimum (makespan, deviation); the search runs only when that budget does not
    /// close it, seeded with the best found. 0 = search only.
    pub exact_nodes: u64,
    /// Engine parameters for runway schedules (SEDR comes from `[sedr]`).
    pub search: crate::search::SearchParams,
}

impl Default for OptimizerConfig {
    fn default() -> Self {
        OptimizerConfig {
            throughput: crate::problems::runway::Throughput::MeanDelay,
            budget_ms: 5000,
            recommend_weights: [0.75, 0.25],
            penalty_s: 3600.0,
            move_span: 4,
            max_position_shift: None,
            max_delay_over_fcfs_s: None,
            arrival_delay_weight: 1.0,
            final_replications: 20,
            exact_nodes: 500_000,
            search: crate::search::SearchParams {
                population: 120,
                refset: 22,
                refset_diverse: 11,
                tabu_threshold: 6,
                tabu_tenure: 6,
                threshold_distance: 14.0,
                archive: 45,
                neighbours: 4,
                local_search_steps: 10,
                tabu_max_iterations: None,
                improve_combined: true,
                sedr: None,
            },
        }
    }
}

/// `rosa study` and `rosa bench study`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// When the FCFS baseline plans each flight (SPEC §4.1 leaves "earliest feasible" open).
    pub fcfs_timing: FcfsTiming,
}

/// When the FCFS baseline plans each flight. SPEC §4.1's "earliest feasible time" read as the
/// flight's ready time asks every arrival to fly its approach faster and every departure to go
/// early whenever the runway allows — already an optimisation. "target" is what a tower does
/// without a planner: the FCFS order, nobody before its estimate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FcfsTiming {
    /// From the ready time (the default, SPEC §4.1).
    #[default]
    Earliest,
    /// Never before the target.
    Target,
}

/// A duration per operation type (seconds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerOperation {
    pub arrival: f64,
    pub departure: f64,
}

impl PerOperation {
    /// The value for an operation type (the model's or the bus's).
    pub fn of(&self, op: impl Into<crate::model::Operation>) -> f64 {
        match op.into() {
            crate::model::Operation::Arrival => self.arrival,
            crate::model::Operation::Departure => self.departure,
        }
    }

    pub fn ms(&self, op: impl Into<crate::model::Operation>) -> i64 {
        (self.of(op) * 1000.0).round() as i64
    }
}

/// A key of a section with a value it cannot take (the section's own validation; the
/// loader adds the file).
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidKey {
    pub key: String,
    pub expected: String,
    pub value: f64,
}

/// The core's sections of rosa.toml.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoreConfig {
    pub scheduling: SchedulingConfig,
    pub greedy: GreedyConfig,
    pub traffic: TrafficConfig,
    pub simulation: SimulationConfig,
    pub sedr: SedrConfig,
    pub search: crate::search::SearchParams,
    pub optimizer: OptimizerConfig,
    pub study: StudyConfig,
    /// Directory holding `airports/`; None = the shipped defaults compiled into the binary.
    #[serde(skip)]
    pub dir: Option<PathBuf>,
}

impl CoreConfig {
    /// The core's sections of a rosa.toml, validated; the sections of the layers above
    /// (horizon, bus, day, run, adapter) are left to them. For users of the core alone (its
    /// benchmarks and tests), which read the shipped file without knowing the whole run.
    pub fn load_sections(path: &Path) -> Result<CoreConfig, ConfigError> {
        const SECTIONS: [&str; 8] = [
            "scheduling",
            "greedy",
            "traffic",
            "simulation",
            "sedr",
            "search",
            "optimizer",
            "study",
        ];
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        let parse = |message: String| ConfigError::Parse {
            file: file.clone(),
            message,
        };
        let mut table: toml::Table = toml::from_str(&text).map_err(|e| parse(e.to_string()))?;
        table.retain(|key, _| SECTIONS.contains(&key));
        let mut config: CoreConfig = table.try_into().map_err(|e| parse(e.to_string()))?;
        config.validate(&file)?;
        config.dir = path.parent().map(Path::to_path_buf);
        Ok(config)
    }

    /// Checks every core section; the error names the key.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        let fail = |key: &str, expected: &str, value: f64| {
            Err(ConfigError::Invalid {
                file: file.to_owned(),
                key: key.to_owned(),
                expected: format!("{expected}, found {value}"),
            })
        };
        let checks: [(&str, f64, bool); 9] = [
            (
                "scheduling.max_delay_s",
                self.scheduling.max_delay_s,
                self.scheduling.max_delay_s >= 0.0,
            ),
            ("greedy.k1", self.greedy.k1, self.greedy.k1 > 0.0),
            ("greedy.k2", self.greedy.k2, self.greedy.k2 > 0.0),
            ("greedy.k3", self.greedy.k3, self.greedy.k3 > 0.0),
            (
                "traffic.period_s",
                self.traffic.period_s,
                self.traffic.period_s > 0.0,
            ),
            (
                "traffic.margin_s",
                self.traffic.margin_s,
                self.traffic.margin_s >= 0.0,
            ),
            (
                "traffic.window_s",
                self.traffic.window_s,
                self.traffic.window_s > 0.0,
            ),
            (
                "traffic.arrival_max_speedup",
                self.traffic.arrival_max_speedup,
                self.traffic.arrival_max_speedup >= 0.0,
            ),
            (
                "traffic.departure_ready_margin_s",
                self.traffic.departure_ready_margin_s,
                self.traffic.departure_ready_margin_s >= 0.0,
            ),
        ];
        if self.simulation.replications == 0 {
            return fail("simulation.replications", "at least 1", 0.0);
        }
        if self.sedr.t_min == 0 || self.sedr.cap < self.sedr.t_min {
            return fail(
                "sedr.cap",
                &format!("t_min ≥ 1 and cap ≥ t_min ({})", self.sedr.t_min),
                self.sedr.cap as f64,
            );
        }
        if !(self.sedr.threshold.is_finite() && self.sedr.threshold > 0.0) {
            return fail("sedr.threshold", "a finite number > 0", self.sedr.threshold);
        }
        let o = &self.optimizer;
        if !(o.penalty_s.is_finite() && o.penalty_s > 0.0) {
            return fail("optimizer.penalty_s", "a finite number > 0", o.penalty_s);
        }
        if o.recommend_weights
            .iter()
            .any(|w| !w.is_finite() || *w < 0.0)
        {
            return fail(
                "optimizer.recommend_weights",
                "two finite numbers ≥ 0",
                o.recommend_weights[0].min(o.recommend_weights[1]),
            );
        }
        if o.final_replications == 0 || o.budget_ms == 0 {
            return fail(
                "optimizer.final_replications / budget_ms",
                "at least 1",
                0.0,
            );
        }
        for (key, value, ok) in checks {
            if !value.is_finite() || !ok {
                let expected = if key.starts_with("greedy")
                    || key.ends_with("period_s")
                    || key.ends_with("window_s")
                {
                    "a finite number > 0"
                } else {
                    "a finite number ≥ 0"
                };
                return fail(key, expected, value);
            }
        }
        Ok(())
    }

    /// Loads an airport by name (`airports/<name>.toml` beside this config) or by path
    /// (anything ending in `.toml`, relative to `relative_to` when given).
    pub fn airport(&self, name: &str, relative_to: Option<&Path>) -> Result<Airport, ConfigError> {
        let (text, file) = self.airport_text(name, relative_to)?;
        Airport::from_toml(&text, &file)
    }

    /// The TOML text `airport` would load, and the file it names in errors (a study job
    /// carries both, so that a worker needs no files of its own).
    pub fn airport_text(
        &self,
        name: &str,
        relative_to: Option<&Path>,
    ) -> Result<(String, String), ConfigError> {
        let path = if name.ends_with(".toml") {
            match relative_to {
                Some(dir) => dir.join(name),
                None => PathBuf::from(name),
            }
        } else {
            match &self.dir {
                Some(dir) => dir.join("airports").join(format!("{name}.toml")),
                None if name == "iad" => {
                    return Ok((
                        DEFAULT_IAD_TOML.to_owned(),
                        "<built-in airports/iad.toml>".to_owned(),
                    ));
                }
                None => {
                    return Err(ConfigError::Invalid {
                        file: "<built-in rosa.toml>".into(),
                        key: "airport".into(),
                        expected: format!(
                            "a shipped airport (iad) or a path to a .toml file, found \"{name}\""
                        ),
                    });
                }
            }
        };
        let file = path.display().to_string();
        if !name.ends_with(".toml") && !path.is_file() {
            // A name, not a path: the user's word for an airport rosa does not ship.
            let dir = path.parent().unwrap_or(Path::new("."));
            return Err(ConfigError::Invalid {
                file,
                key: "airport".into(),
                expected: format!(
                    "an airport of {} ({}) or a path to a .toml file, found \"{name}\"",
                    dir.display(),
                    shipped_airports(dir).join(", ")
                ),
            });
        }
        let text = std::fs::read_to_string(&path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        Ok((text, file))
    }
}

/// The airports a config directory ships (`airports/<name>.toml`), sorted.
fn shipped_airports(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let path = e.path();
            let stem = path.file_stem()?.to_str()?.to_owned();
            (path.extension()? == "toml").then_some(stem)
        })
        .collect();
    names.sort();
    names
}
