//! `rosa recover IN OUT`: rebuilds a recording cut off by a crash (no footer, a partial last
//! chunk) into a valid, indexed file with every complete record, and says what was lost.

use std::borrow::Cow;
use std::io::BufWriter;
use std::path::Path;

use serde::Serialize;

use crate::audit::read::{LoadError, load};

#[derive(Debug, Clone, Serialize)]
pub struct Recovered {
    pub input: String,
    pub output: String,
    pub messages: usize,
    pub channels: usize,
    /// The input was complete: nothing was lost.
    pub complete: bool,
    /// What stopped the reading (the loss), if anything.
    pub damage: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error("{0}: nothing recoverable (no complete message)")]
    Nothing(String),
    #[error("{path}: {reason}")]
    Write { path: String, reason: String },
}

pub fn recover(input: &Path, output: &Path) -> Result<Recovered, RecoverError> {
    let loaded = load(input)?;
    if loaded.entries.is_empty() && loaded.damage.is_some() {
        return Err(RecoverError::Nothing(loaded.path));
    }
    let out = output.display().to_string();
    let werr = |e: String| RecoverError::Write {
        path: out.clone(),
        reason: e,
    };
    let file = std::fs::File::create(output).map_err(|e| werr(e.to_string()))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .profile("rosa")
        .create(BufWriter::new(file))
        .map_err(|e| werr(e.to_string()))?;
    loaded
        .write_metadata(&mut writer)
        .map_err(|e| werr(e.to_string()))?;
    let mut topics = std::collections::HashSet::new();
    for e in &loaded.entries {
        topics.insert(e.channel.topic.clone());
        writer
            .write(&mcap::Message {
                channel: e.channel.clone(),
                sequence: e.sequence,
                log_time: e.log_time_ns,
                publish_time: e.publish_time_ns,
                data: Cow::Borrowed(&e.data),
            })
            .map_err(|e| werr(e.to_string()))?;
    }
    writer.finish().map_err(|e| werr(e.to_string()))?;
    let complete = loaded.complete && loaded.damage.is_none();
    Ok(Recovered {
        input: loaded.path,
        output: out,
        messages: loaded.entries.len(),
        channels: topics.len(),
        complete,
        damage: loaded.damage,
    })
}
