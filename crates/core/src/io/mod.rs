//! Instance and schedule files: the rosa JSON instance, the OR-Library `airland` text format,
//! and schedule files (the `slots` of `rosa optimize --json`). Every error names the file,
//! the line where it can be known, the field and the reason.

pub mod airland;
pub mod airland_generator;
pub mod resolved;
pub mod rosa_json;
pub mod schedule_file;

use std::fmt;
use std::path::Path;

use crate::airport::ConfigError;
use crate::model::Instance;
use crate::settings::CoreConfig;

/// Malformed input: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    pub file: String,
    pub line: Option<usize>,
    pub field: Option<String>,
    pub reason: String,
}

impl InputError {
    pub fn new(
        file: &str,
        line: Option<usize>,
        field: Option<String>,
        reason: impl Into<String>,
    ) -> InputError {
        InputError {
            file: file.to_owned(),
            line,
            field,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": {field}")?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for InputError {}

/// Anything that makes an instance unloadable.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{file}: cannot read the file: {source}")]
    Read {
        file: String,
        source: std::io::Error,
    },
    #[error("{0}")]
    Input(#[from] InputError),
    #[error("{0}")]
    Config(#[from] ConfigError),
}

/// Instance file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Auto,
    Rosa,
    Airland,
}

/// Reads an instance. `runways` applies to airland files (default 1); `Auto` picks rosa JSON
/// for `.json` files or text starting with `{`, airland otherwise.
pub fn load_instance(
    path: &Path,
    format: Format,
    runways: Option<usize>,
    config: &CoreConfig,
) -> Result<Instance, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read {
        file: file.clone(),
        source,
    })?;
    let format = match format {
        Format::Auto
            if path.extension().is_some_and(|e| e == "json")
                || text.trim_start().starts_with('{') =>
        {
            Format::Rosa
        }
        Format::Auto => Format::Airland,
        other => other,
    };
    match format {
        Format::Rosa => {
            if runways.is_some() {
                return Err(InputError::new(
                    &file,
                    None,
                    Some("--runways".into()),
                    "applies to airland instances only; a rosa instance lists its runways",
                )
                .into());
            }
            rosa_json::parse(&text, &file, path.parent(), config)
        }
        _ => {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            Ok(airland::parse(&text, &file, &name, runways.unwrap_or(1))?)
        }
    }
}
