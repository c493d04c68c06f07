//! Any line as SBS-1 and as JSON lines, and as a readsb or OpenSky snapshot: observations or
//! a clear error naming the field, never a panic; what parses is dated within the years the
//! parsers promise (1–9999) and carries no non-finite number.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rosa_stream::adapters::{FeedFormat, Observation, Parsed};

/// Year 1 to the end of year 9999, in epoch milliseconds.
const DATES_MS: std::ops::RangeInclusive<i64> = -62_135_596_800_000..=253_402_300_799_999;

fn sound(o: &Observation) {
    assert!(DATES_MS.contains(&o.time_ms), "time {} out of range", o.time_ms);
    for v in [
        o.altitude_ft,
        o.ground_speed_kt,
        o.track_deg,
        o.lat,
        o.lon,
        o.vertical_rate_fpm,
    ]
    .into_iter()
    .flatten()
    {
        assert!(v.is_finite(), "a non-finite value in {o:?}");
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&offset, rest)) = data.split_first() else {
        return;
    };
    let line = String::from_utf8_lossy(rest);
    // UTC offsets of -12 h to +14 h, as `adapter.sbs_utc_offset_min` allows.
    let offset_min = (i32::from(offset) - 128) * 6;
    let formats = [
        FeedFormat::Sbs,
        FeedFormat::Jsonl,
        FeedFormat::Readsb,
        FeedFormat::Opensky,
    ];
    for format in formats {
        match format.parse(&line, offset_min) {
            Ok(Parsed::Observation(o)) => sound(&o),
            Ok(Parsed::Snapshot(s)) => {
                s.observations.iter().for_each(sound);
                assert!(s.refused.iter().all(|(_, e)| !e.field.is_empty()));
            }
            Ok(Parsed::Nothing) => {}
            Err(e) => assert!(!e.field.is_empty(), "an error naming no field: {e}"),
        }
    }
});
