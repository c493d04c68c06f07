//! Any bytes through the bus codec, as every node receives them: a clear error or a
//! message, never a panic; what decodes re-encodes stably.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rosa::bus::messages::*;

fn check<T: serde::de::DeserializeOwned + serde::Serialize>(data: &[u8]) {
    if let Ok(m) = rosa::bus::decode::<T>(data) {
        // Non-canonical varints decode too, so compare the canonical encodings.
        let canonical = rosa::bus::encode(&m);
        let again: T = rosa::bus::decode(&canonical).expect("a canonical encoding decodes");
        assert_eq!(
            rosa::bus::encode(&again),
            canonical,
            "decode/encode is not stable"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let _ = rosa::bus::codec::header(data);
    check::<FlightAnnouncement>(data);
    check::<FlightUpdate>(data);
    check::<FlightCancellation>(data);
    check::<SealedWindow>(data);
    check::<RecommendedSchedule>(data);
    check::<ParetoSet>(data);
    check::<Rejected>(data);
    check::<ClockTick>(data);
});
