//! Any bytes as a recording, through what `rosa info`, `audit` and `recover` read: a clear
//! error or the messages before the damage, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(loaded) = rosa::audit::read::load_bytes("fuzz input", data.to_vec()) {
        let _ = rosa::audit::info::info(&loaded);
        let _ = rosa::audit::contents(&loaded);
    }
});
