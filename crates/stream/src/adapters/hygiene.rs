//! Plausibility of each aircraft's reports before they reach its track (ARCHITECTURE:
//! adapters). Real feeds repeat an aircraft's last state after contact is lost (OpenSky keeps
//! sending it for minutes, sometimes with a junk altitude), send positions that jump,
//! altitudes no aircraft flies at, and an on-ground flag that contradicts altitude and speed.
//! None of that may become a movement or move an estimate:
//!
//! - a **repeated state** — the same position again while the aircraft reports moving
//!   faster than a walk — is dropped whole (it is not a sign of life either, so a track whose
//!   feed only repeats itself is lost on time);
//! - a **position jump** — farther from the last accepted position than the reported speeds
//!   allow — is dropped (the rest of the report is kept); a new position that the next
//!   reports confirm replaces the old one;
//! - an **altitude** outside physical limits, or changing faster than any aircraft climbs
//!   or descends, is dropped;
//! - an **on-ground flag** that says "ground" at airliner speed or far above the airport is
//!   dropped (the altitude decides instead).
//!
//! Every drop is counted; the raw report stays in the recorded feed.

use std::collections::HashMap;

use serde::Serialize;

use super::Observation;
use rosa_core::airport::surveillance::{LatLon, distance_nm};

/// Faster than this over the ground is flying, whatever the on-ground flag says.
const GROUND_MAX_KT: f64 = 220.0;
/// A report of "ground" more than this above the airport is wrong.
const GROUND_MAX_HEIGHT_FT: f64 = 2500.0;
/// A repeated position while reporting more than this is a stale report.
const STILL_MAX_KT: f64 = 30.0;
/// No aircraft climbs or descends faster than this.
const MAX_VERTICAL_FPM: f64 = 12_000.0;
/// Altitudes outside this band (feet, barometric) are junk.
const MIN_ALTITUDE_FT: f64 = -2000.0;
const MAX_ALTITUDE_FT: f64 = 60_000.0;
/// A position is accepted when the distance from the last one fits this speed (knots): the
/// larger reported ground speed, times a margin, plus a floor for reports without speed.
const JUMP_SPEED_FACTOR: f64 = 1.5;
const JUMP_SPEED_FLOOR_KT: f64 = 150.0;
/// This many rejected positions in a row that agree with each other replace the old one.
const JUMP_CONFIRMATIONS: u32 = 3;

#[derive(Debug, Clone, Default, Serialize, PartialEq, Eq)]
pub struct HygieneStats {
    /// Reports that repeated the last position of a moving aircraft (dropped whole).
    pub repeated_states: u64,
    /// Positions farther from the last one than the speeds allow (position dropped).
    pub position_jumps: u64,
    /// Altitudes outside physical limits or changing impossibly fast (altitude dropped).
    pub altitude_rejected: u64,
    /// On-ground flags contradicted by speed or altitude (flag dropped).
    pub ground_flag_rejected: u64,
}

#[derive(Debug, Clone, Default)]
struct Last {
    /// The latest report of it, used or not.
    heard_ms: i64,
    position: Option<(LatLon, i64)>,
    altitude: Option<(f64, i64)>,
    speed_kt: Option<f64>,
    /// Rejected positions in a row, the latest of them.
    jumps: u32,
    jumped_to: Option<(LatLon, i64)>,
}

/// The plausibility filter; one per feed, keyed by aircraft.
#[derive(Debug, Default)]
pub struct Hygiene {
    elevation_ft: f64,
    last: HashMap<u32, Last>,
    stats: HygieneStats,
}

impl Hygiene {
    /// A filter for an airport at `elevation_ft` (on-ground flags are judged against it).
    pub fn new(elevation_ft: f64) -> Hygiene {
        Hygiene {
            elevation_ft,
            ..Hygiene::default()
        }
    }

    pub fn stats(&self) -> &HygieneStats {
        &self.stats
    }

    /// Forgets aircraft last heard before `before_ms`. A feed repeats a lost aircraft's last
    /// state for minutes after its track ended, so the memory must outlive the track.
    pub fn forget_before(&mut self, before_ms: i64) {
        self.last.retain(|_, l| l.heard_ms >= before_ms);
    }

    /// The report with what is implausible removed; None when nothing of it can be used.
    pub fn check(&mut self, o: &Observation) -> Option<Observation> {
        let mut o = o.clone();
        let last = self.last.entry(o.icao24).or_default();
        last.heard_ms = last.heard_ms.max(o.time_ms);
        let speed = o.ground_speed_kt.or(last.speed_kt);
        if let (Some(lat), Some(lon)) = (o.lat, o.lon) {
            let p = LatLon { lat, lon };
            let moving = speed.is_some_and(|v| v > STILL_MAX_KT);
            if moving && last.position.is_some_and(|(q, t)| q == p && o.time_ms > t) {
                self.stats.repeated_states += 1;
                return None;
            }
            if let Some((q, t)) = last.position
                && o.time_ms > t
            {
                let hours = (o.time_ms - t) as f64 / 3_600_000.0;
                let fastest = o
                    .ground_speed_kt
                    .unwrap_or(0.0)
                    .max(last.speed_kt.unwrap_or(0.0));
                let allowed = (fastest * JUMP_SPEED_FACTOR + JUMP_SPEED_FLOOR_KT) * hours + 0.05;
                if distance_nm(p, q) > allowed {
                    let agrees = last.jumped_to.is_some_and(|(j, tj)| {
                        let h = (o.time_ms - tj).max(0) as f64 / 3_600_000.0;
                        distance_nm(p, j)
                            <= (fastest * JUMP_SPEED_FACTOR + JUMP_SPEED_FLOOR_KT) * h + 0.05
                    });
                    last.jumps = if agrees { last.jumps + 1 } else { 1 };
                    last.jumped_to = Some((p, o.time_ms));
                    if last.jumps < JUMP_CONFIRMATIONS {
                        self.stats.position_jumps += 1;
                        o.lat = None;
                        o.lon = None;
                    }
                }
            }
            if o.lat.is_some() {
                last.position = Some((p, o.time_ms));
                last.jumps = 0;
                last.jumped_to = None;
            }
        }
        if let Some(a) = o.altitude_ft {
            let impossible = !(MIN_ALTITUDE_FT..=MAX_ALTITUDE_FT).contains(&a)
                || last.altitude.is_some_and(|(b, t)| {
                    let minutes = (o.time_ms - t) as f64 / 60_000.0;
                    minutes > 0.0 && (a - b).abs() > MAX_VERTICAL_FPM * minutes + 200.0
                });
            if impossible {
                self.stats.altitude_rejected += 1;
                o.altitude_ft = None;
            } else {
                last.altitude = Some((a, o.time_ms));
            }
        }
        if o.ground_speed_kt.is_some() {
            last.speed_kt = o.ground_speed_kt;
        }
        if o.on_ground == Some(true) {
            let fast = speed.is_some_and(|v| v > GROUND_MAX_KT);
            let high = o
                .altitude_ft
                .or(last.altitude.map(|(a, _)| a))
                .is_some_and(|a| a > self.elevation_ft + GROUND_MAX_HEIGHT_FT);
            if fast || high {
                self.stats.ground_flag_rejected += 1;
                o.on_ground = None;
            }
        }
        let nothing = o.lat.is_none()
            && o.altitude_ft.is_none()
            && o.ground_speed_kt.is_none()
            && o.track_deg.is_none()
            && o.vertical_rate_fpm.is_none()
            && o.on_ground.is_none()
            && o.callsign.is_none();
        (!nothing).then_some(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(t_s: i64, lat: f64, lon: f64, alt: f64, gs: f64) -> Observation {
        Observation {
            time_ms: t_s * 1000,
            icao24: 0xabc123,
            lat: Some(lat),
            lon: Some(lon),
            altitude_ft: Some(alt),
            ground_speed_kt: Some(gs),
            on_ground: Some(false),
            ..Observation::default()
        }
    }

    #[test]
    fn a_moving_aircraft_repeating_its_position_is_a_stale_report() {
        let mut h = Hygiene::new(400.0);
        assert!(h.check(&report(0, 49.0, 2.5, 3000.0, 160.0)).is_some());
        assert!(h.check(&report(1, 49.0, 2.5, 3000.0, 160.0)).is_none());
        assert!(h.check(&report(2, 49.0, 2.5, 27000.0, 160.0)).is_none());
        assert_eq!(h.stats().repeated_states, 2);
        // Standing still on the ground, the same position is news.
        let mut parked = report(3, 49.1, 2.5, 400.0, 0.0);
        parked.icao24 = 0x111111;
        parked.on_ground = Some(true);
        assert!(h.check(&parked).is_some());
        parked.time_ms += 1000;
        assert!(h.check(&parked).is_some());
    }

    #[test]
    fn a_repeat_is_known_long_after_the_track_ended() {
        let mut h = Hygiene::new(400.0);
        h.check(&report(0, 49.0, 2.5, 3000.0, 160.0)).unwrap();
        h.forget_before(-1);
        assert!(h.check(&report(200, 49.0, 2.5, 3000.0, 160.0)).is_none());
        h.forget_before(1000 * 1000);
        assert!(h.check(&report(1001, 49.0, 2.5, 3000.0, 160.0)).is_some());
    }

    #[test]
    fn a_jump_is_dropped_until_the_next_reports_confirm_it() {
        let mut h = Hygiene::new(400.0);
        h.check(&report(0, 49.0, 2.5, 3000.0, 180.0)).unwrap();
        // 0.05 NM in a second at 180 kt is fine.
        assert!(
            h.check(&report(1, 49.0008, 2.5, 3000.0, 180.0))
                .unwrap()
                .lat
                .is_some()
        );
        // 30 NM in a second is not; its altitude and speed stay.
        let jumped = h.check(&report(2, 49.5, 2.5, 3000.0, 180.0)).unwrap();
        assert_eq!((jumped.lat, jumped.altitude_ft), (None, Some(3000.0)));
        assert!(
            h.check(&report(3, 49.5008, 2.5, 3000.0, 180.0))
                .unwrap()
                .lat
                .is_none()
        );
        // The third report in a row that agrees wins.
        assert!(
            h.check(&report(4, 49.5016, 2.5, 3000.0, 180.0))
                .unwrap()
                .lat
                .is_some()
        );
        assert_eq!(h.stats().position_jumps, 2);
    }

    #[test]
    fn junk_altitudes_and_contradicted_ground_flags_are_dropped() {
        let mut h = Hygiene::new(400.0);
        h.check(&report(0, 49.0, 2.5, 3000.0, 180.0)).unwrap();
        let up = h.check(&report(1, 49.0008, 2.5, 9000.0, 180.0)).unwrap();
        assert_eq!(up.altitude_ft, None);
        let below = h.check(&report(2, 49.0016, 2.5, -5000.0, 180.0)).unwrap();
        assert_eq!(below.altitude_ft, None);
        let mut ground = report(3, 49.0024, 2.5, 2990.0, 180.0);
        ground.on_ground = Some(true);
        assert_eq!(h.check(&ground).unwrap().on_ground, None);
        assert_eq!(h.stats().altitude_rejected, 2);
        assert_eq!(h.stats().ground_flag_rejected, 1);
    }
}
