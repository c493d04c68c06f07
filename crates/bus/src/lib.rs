//! rosa-bus: what travels on rosa's bus and how it is kept. The message types (the wire
//! contract), their bincode codec and JSON form, the key expressions, `[bus]`'s settings, and MCAP
//! recordings of the messages. No zenoh here: the session is opened by `rosa-nodes`, so
//! the planning logic that speaks these messages builds and tests without it.

pub mod codec;
pub mod config;
pub mod json;
pub mod keys;
pub mod legacy;
pub mod messages;
pub mod recording;

pub use codec::{BusMessage, CodecError, decode, encode};
pub use config::BusConfig;
pub use keys::{Keys, Topic};
