//! rosa's settings (`config/rosa.toml`): the core's sections (`settings::CoreConfig`) and
//! the streaming system's — the horizon, the bus, the day generator, `rosa run` and the
//! adapters, each section owned by its feature. Unknown keys are errors; missing keys take
//! defaults; the file's layout is flat (one table per section).

use serde::{Deserialize, Serialize};
use std::ops::{Deref, DerefMut};
use std::path::{Path, PathBuf};

use rosa_core::airport::ConfigError;
pub use rosa_core::settings::{
    CoreConfig, DEFAULT_IAD_TOML, DueTerm, FcfsTiming, GreedyConfig, InvalidKey, OptimizerConfig,
    PerOperation, SchedulingConfig, SedrConfig, SimulationConfig, StudyConfig, TrafficConfig,
};

/// The defaults shipped in `config/rosa.toml`, compiled in so the binary works anywhere.
pub const DEFAULT_ROSA_TOML: &str = include_str!("../../../config/rosa.toml");

/// `rosa run` and the recorder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// The day replayed by `rosa run` without `--replay` (relative to the working directory).
    pub replay: String,
    /// Where recordings go (`<dir>/<timestamp>.mcap`).
    pub record_dir: String,
    /// The recorder closes a chunk at least this often (a crash loses at most this much).
    pub flush_ms: u64,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            replay: "replay/iad-day.mcap".into(),
            record_dir: "runs".into(),
            flush_ms: 1000,
        }
    }
}

/// The whole configuration: the core's sections (reached through `Deref`, so
/// `config.optimizer` reads as before) and the streaming system's.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "RosaToml", into = "RosaToml")]
pub struct RosaConfig {
    pub core: CoreConfig,
    pub horizon: crate::horizon::HorizonConfig,
    pub bus: rosa_bus::BusConfig,
    pub day: crate::day::DayConfig,
    pub run: RunConfig,
    pub adapter: crate::adapters::AdapterConfig,
}

impl Deref for RosaConfig {
    type Target = CoreConfig;
    fn deref(&self) -> &CoreConfig {
        &self.core
    }
}

impl DerefMut for RosaConfig {
    fn deref_mut(&mut self) -> &mut CoreConfig {
        &mut self.core
    }
}

/// rosa.toml as written: one flat table per section, in this order (the order serialised
/// configs and their digests have always had).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RosaToml {
    scheduling: SchedulingConfig,
    greedy: GreedyConfig,
    traffic: TrafficConfig,
    simulation: SimulationConfig,
    sedr: SedrConfig,
    search: rosa_core::search::SearchParams,
    optimizer: OptimizerConfig,
    horizon: crate::horizon::HorizonConfig,
    bus: rosa_bus::BusConfig,
    day: crate::day::DayConfig,
    run: RunConfig,
    adapter: crate::adapters::AdapterConfig,
    study: StudyConfig,
    #[serde(skip)]
    dir: Option<PathBuf>,
}

impl From<RosaToml> for RosaConfig {
    fn from(t: RosaToml) -> RosaConfig {
        RosaConfig {
            core: CoreConfig {
                scheduling: t.scheduling,
                greedy: t.greedy,
                traffic: t.traffic,
                simulation: t.simulation,
                sedr: t.sedr,
                search: t.search,
                optimizer: t.optimizer,
                study: t.study,
                dir: t.dir,
            },
            horizon: t.horizon,
            bus: t.bus,
            day: t.day,
            run: t.run,
            adapter: t.adapter,
        }
    }
}

impl From<RosaConfig> for RosaToml {
    fn from(c: RosaConfig) -> RosaToml {
        let core = c.core;
        RosaToml {
            scheduling: core.scheduling,
            greedy: core.greedy,
            traffic: core.traffic,
            simulation: core.simulation,
            sedr: core.sedr,
            search: core.search,
            optimizer: core.optimizer,
            horizon: c.horizon,
            bus: c.bus,
            day: c.day,
            run: c.run,
            adapter: c.adapter,
            study: core.study,
            dir: core.dir,
        }
    }
}

impl RosaConfig {
    /// Reads and validates a rosa.toml.
    pub fn load(path: &Path) -> Result<RosaConfig, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        let mut config = RosaConfig::from_toml(&text, &file)?;
        config.dir = path.parent().map(Path::to_path_buf);
        if let (Some(security), Some(dir)) = (&mut config.bus.security, &config.core.dir) {
            security.resolve(dir);
        }
        Ok(config)
    }

    pub fn from_toml(text: &str, file: &str) -> Result<RosaConfig, ConfigError> {
        let config: RosaConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        config.validate(file)?;
        Ok(config)
    }

    /// The configuration to use when none is named: `config/rosa.toml` under the current
    /// directory if present, else the compiled-in defaults.
    pub fn discover() -> Result<RosaConfig, ConfigError> {
        let local = Path::new("config/rosa.toml");
        if local.is_file() {
            RosaConfig::load(local)
        } else {
            RosaConfig::from_toml(DEFAULT_ROSA_TOML, "<built-in rosa.toml>")
        }
    }

    /// The sections the adapters read.
    pub fn adapter_settings(&self) -> crate::adapters::AdapterSettings<'_> {
        crate::adapters::AdapterSettings {
            adapter: &self.adapter,
            horizon: &self.horizon,
            traffic: &self.traffic,
        }
    }

    /// Checks every section; the error names the file and the key.
    pub fn validate(&self, file: &str) -> Result<(), ConfigError> {
        // A key whose value is not a number says what it found itself (value NaN).
        let named = |e: InvalidKey| ConfigError::Invalid {
            file: file.to_owned(),
            key: e.key,
            expected: if e.value.is_nan() {
                e.expected
            } else {
                format!("{}, found {}", e.expected, e.value)
            },
        };
        self.core.validate(file)?;
        self.horizon.validate().map_err(named)?;
        self.adapter.validate().map_err(named)?;
        self.bus.validate().map_err(named)?;
        if self.run.flush_ms == 0 {
            return Err(named(InvalidKey {
                key: "run.flush_ms".into(),
                expected: "at least 1 millisecond".into(),
                value: 0.0,
            }));
        }
        self.day.validate().map_err(|e| ConfigError::Parse {
            file: file.to_owned(),
            message: e.to_string(),
        })?;
        Ok(())
    }
}
