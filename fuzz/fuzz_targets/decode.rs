//! Any bytes through the bus codec, as every node receives them: a clear error or a
//! message, never a panic; what decodes re-encodes stably.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rosa_bus::messages::*;

fn check<T: serde::de::DeserializeOwned + serde::Serialize>(data: &[u8]) {
    if let Ok(m) = rosa_bus::decode::<T>(data) {
        // Non-canonical varints decode too, so compare the canonical encodings.
        let canonical = rosa_bus::encode(&m);
        let again: T = rosa_bus::decode(&canonical).expect("a canonical encoding decodes");
        assert_eq!(
            rosa_bus::encode(&again),
            canonical,
            "decode/encode is not stable"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let _ = rosa_bus::codec::header(data);
    check::<FlightAnnouncement>(data);
    check::<FlightUpdate>(data);
    check::<FlightCancellation>(data);
    check::<PlanningWindow>(data);
    check::<RecommendedSchedule>(data);
    check::<ParetoSet>(data);
    check::<Rejected>(data);
    check::<ClockTick>(data);
    check::<FeedBatch>(data);
    check::<StudyJob>(data);
    check::<StudyDone>(data);
    check::<StudyRefused>(data);
});
