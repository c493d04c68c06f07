//! The one codec of the bus: bincode 2 (standard configuration) over serde. The schema
//! version is the first field of every message, so a reader checks it before decoding the
//! rest: a message of an older version it still reads is decoded in that version's layout
//! and upgraded (see [`crate::legacy`]), and an unknown version is a clear error, never a
//! misread.

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::messages::{Header, OLDEST_READABLE_SCHEMA, SCHEMA_VERSION, readable_schema};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CodecError {
    #[error("the message does not decode as {type_name}: {reason}")]
    Malformed {
        type_name: &'static str,
        reason: String,
    },
    #[error(
        "schema version {found} is not supported (this build reads versions {oldest} to {expected}), or the bytes are not a rosa message"
    )]
    UnknownSchema {
        found: u16,
        oldest: u16,
        expected: u16,
    },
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

/// A message type of the bus, and how a message of an older schema version is read as it.
pub trait BusMessage: Serialize + DeserializeOwned {
    /// The schema version in which this type's layout last changed: a message of this
    /// version or a later one decodes as the type itself.
    const LAYOUT_SINCE: u16;

    /// Decodes a message of readable `version` older than [`Self::LAYOUT_SINCE`] in that
    /// version's layout and upgrades it. Only types that changed implement it.
    fn decode_older(version: u16, _bytes: &[u8]) -> Result<(Self, usize), CodecError> {
        Err(CodecError::UnknownSchema {
            found: version,
            oldest: Self::LAYOUT_SINCE,
            expected: SCHEMA_VERSION,
        })
    }
}

/// The header of any message (schema checked: a version this build reads).
pub fn header(bytes: &[u8]) -> Result<Header, CodecError> {
    let (header, _): (Header, usize) =
        bincode::serde::decode_from_slice(bytes, config()).map_err(|e| CodecError::Malformed {
            type_name: "a message header",
            reason: e.to_string(),
        })?;
    if !readable_schema(header.schema) {
        return Err(CodecError::UnknownSchema {
            found: header.schema,
            oldest: OLDEST_READABLE_SCHEMA,
            expected: SCHEMA_VERSION,
        });
    }
    Ok(header)
}

/// Decodes a whole message of type `T`, of any schema version this build reads.
pub fn decode<T: BusMessage>(bytes: &[u8]) -> Result<T, CodecError> {
    let version = header(bytes)?.schema;
    let (value, used) = if version >= T::LAYOUT_SINCE {
        decode_layout::<T>(bytes)?
    } else {
        T::decode_older(version, bytes)?
    };
    if used != bytes.len() {
        return Err(CodecError::Trailing(bytes.len() - used));
    }
    Ok(value)
}

/// The bytes decoded in the layout of `T`, and how many of them it took.
pub(crate) fn decode_layout<T: DeserializeOwned>(bytes: &[u8]) -> Result<(T, usize), CodecError> {
    bincode::serde::decode_from_slice(bytes, config()).map_err(|e| CodecError::Malformed {
        type_name: short_type_name::<T>(),
        reason: e.to_string(),
    })
}

/// `rosa::bus::messages::FlightAnnouncement` → `FlightAnnouncement`.
pub fn short_type_name<T>() -> &'static str {
    let full = std::any::type_name::<T>();
    full.rsplit("::").next().unwrap_or(full)
}
