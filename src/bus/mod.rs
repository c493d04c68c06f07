//! rosa's bus: message types, the bincode codec, key expressions and the zenoh session.

pub mod codec;
pub mod keys;
pub mod messages;
pub mod session;

pub use codec::{CodecError, decode, encode};
pub use keys::{Keys, Topic};
