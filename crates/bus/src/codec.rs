//! The one codec of the bus: bincode 2 (standard configuration) over serde. The schema
//! version is the first field of every message, so a reader checks it before decoding the
//! rest, and an unknown version is a clear error, never a misread.

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::messages::{Header, SCHEMA_VERSION};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CodecError {
    #[error("the message does not decode as {type_name}: {reason}")]
    Malformed {
        type_name: &'static str,
        reason: String,
    },
    #[error(
        "schema version {found} is not supported (this build reads version {expected}), or the bytes are not a rosa message"
    )]
    UnknownSchema { found: u16, expected: u16 },
    #[error("{0} trailing bytes after the message")]
    Trailing(usize),
}

/// The largest message a reader accepts. Far above any real one; a corrupt length prefix
/// cannot make a node allocate more than this (found by fuzzing: a length of 3.6 TB).
pub const MAX_MESSAGE_BYTES: usize = 16 * 1024 * 1024;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<MAX_MESSAGE_BYTES>()
}

pub fn encode<T: Serialize>(message: &T) -> Vec<u8> {
    bincode::serde::encode_to_vec(message, config()).expect("bus messages always encode")
}

/// The header of any message (schema checked).
pub fn header(bytes: &[u8]) -> Result<Header, CodecError> {
    let (header, _): (Header, usize) =
        bincode::serde::decode_from_slice(bytes, config()).map_err(|e| CodecError::Malformed {
            type_name: "a message header",
            reason: e.to_string(),
        })?;
    if header.schema != SCHEMA_VERSION {
        return Err(CodecError::UnknownSchema {
            found: header.schema,
            expected: SCHEMA_VERSION,
        });
    }
    Ok(header)
}

/// Decodes a whole message of type `T`.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CodecError> {
    header(bytes)?;
    let (value, used): (T, usize) =
        bincode::serde::decode_from_slice(bytes, config()).map_err(|e| CodecError::Malformed {
            type_name: short_type_name::<T>(),
            reason: e.to_string(),
        })?;
    if used != bytes.len() {
        return Err(CodecError::Trailing(bytes.len() - used));
    }
    Ok(value)
}

/// `rosa::bus::messages::FlightAnnouncement` → `FlightAnnouncement`.
pub fn short_type_name<T>() -> &'static str {
    let full = std::any::type_name::<T>();
    full.rsplit("::").next().unwrap_or(full)
}
