//! The tracker fed any sequence of observations (any aircraft, positions, speeds, times
//! within what the parsers accept, in any order), through the feed-time gate as the adapter
//! feeds it, with clock advances and sweeps between: never a panic, and every flight it
//! announces is announced once, with times in order (ready ≤ target).
#![no_main]

use std::collections::HashSet;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use rosa_stream::adapters::aircraft_db::AircraftDb;
use rosa_stream::adapters::time_gate::TimeGate;
use rosa_stream::adapters::tracker::{TrackEvent, Tracker};
use rosa_stream::adapters::Observation;
use rosa_stream::config::RosaConfig;

/// The shipped day's date: observations mostly fall near it.
const BASE_MS: i64 = 1_781_000_000_000;
const DATES_MS: std::ops::RangeInclusive<i64> = -62_135_596_800_000..=253_402_300_799_999;

#[derive(Arbitrary, Debug)]
enum Time {
    /// Seconds and tenths after the base (most tracks).
    Near(u16, u8),
    /// Anywhere the parsers accept.
    Anywhere(i64),
}

impl Time {
    fn ms(&self) -> i64 {
        match *self {
            Time::Near(s, t) => BASE_MS + i64::from(s) * 1000 + i64::from(t % 10) * 100,
            Time::Anywhere(t) => t.clamp(*DATES_MS.start(), *DATES_MS.end()),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Step {
    Observe {
        time: Time,
        aircraft: u8,
        callsign: Option<u8>,
        icao_type: Option<u8>,
        altitude_ft: Option<i16>,
        ground_speed_kt: Option<u16>,
        track_deg: Option<u16>,
        /// Offsets from the airport's reference point, in 1/1000 degree.
        position: Option<(i16, i16)>,
        vertical_rate_fpm: Option<i16>,
        on_ground: Option<bool>,
    },
    Advance(Time),
    Sweep(Time),
}

const TYPES: [&str; 5] = ["A320", "B738", "B77W", "A388", "ZZZZ"];

/// The shipped config and airport, read once (parsing them dominates a run otherwise).
fn shipped() -> &'static (RosaConfig, rosa_core::airport::Airport) {
    static SHIPPED: std::sync::OnceLock<(RosaConfig, rosa_core::airport::Airport)> =
        std::sync::OnceLock::new();
    SHIPPED.get_or_init(|| {
        let config = RosaConfig::default();
        let airport = config.airport("iad", None).expect("the shipped airport");
        (config, airport)
    })
}

fuzz_target!(|steps: Vec<Step>| {
    let (config, airport) = shipped();
    let Ok(mut tracker) = Tracker::new(
        config.adapter_settings(),
        airport,
        AircraftDb::default(),
        "fuzz",
    ) else {
        return;
    };
    let (lat0, lon0) = (38.9445, -77.4558);
    let mut gate: TimeGate<()> = TimeGate::new(
        (config.adapter.max_time_jump_s * 1000.0) as i64,
        config.adapter.time_jump_confirmations,
    );
    let mut events = Vec::new();
    for step in &steps {
        match step {
            Step::Observe {
                time,
                aircraft,
                callsign,
                icao_type,
                altitude_ft,
                ground_speed_kt,
                track_deg,
                position,
                vertical_rate_fpm,
                on_ground,
            } => {
                let o = Observation {
                    time_ms: time.ms(),
                    icao24: 0xA0_0000 + u32::from(*aircraft),
                    callsign: callsign.map(|c| format!("FZ{c}")),
                    icao_type: icao_type.map(|t| TYPES[usize::from(t) % TYPES.len()].to_owned()),
                    altitude_ft: altitude_ft.map(f64::from),
                    ground_speed_kt: ground_speed_kt.map(f64::from),
                    track_deg: track_deg.map(|t| f64::from(t % 3600) / 10.0),
                    lat: position.map(|(la, _)| lat0 + f64::from(la) / 1000.0),
                    lon: position.map(|(_, lo)| lon0 + f64::from(lo) / 1000.0),
                    vertical_rate_fpm: vertical_rate_fpm.map(f64::from),
                    on_ground: *on_ground,
                };
                for (o, ()) in gate.offer(o, ()).released {
                    tracker.observe(&o, &mut events);
                }
            }
            Step::Advance(t) => tracker.advance_clock(t.ms(), &mut events),
            Step::Sweep(t) => tracker.sweep(t.ms(), &mut events),
        }
    }
    for (o, ()) in gate.finish().released {
        tracker.observe(&o, &mut events);
    }
    let mut announced = HashSet::new();
    for e in &events {
        if let TrackEvent::Announce(a) = e {
            assert!(announced.insert(a.flight_id.clone()), "{} twice", a.flight_id);
            assert!(a.ready_ms <= a.target_ms, "{a:?}");
        }
    }
});
