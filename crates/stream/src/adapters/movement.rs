//! Where a track meets a runway (ARCHITECTURE: adapters): the runway end a position on the
//! ground is on, and the landings and take-offs a feed shows only from the air. Wide-area
//! feeds often lose aircraft a mile or two before the threshold and find departures only
//! once they climb out; a movement is then told from the approach or the climb-out:
//!
//! - **on final**: established on an end's extended centre line (across and along it),
//!   heading down it, low enough to be on the approach: if the track ends there, it landed
//!   on that end, when it would have reached the touchdown zone at its last ground speed;
//! - **climbing out**: first seen (or seen again) low over an end's centre line or its
//!   extension, heading along it and climbing: it took off from that end, when the climb
//!   traced back reaches the runway.

use rosa_core::airport::surveillance::{
    LatLon, RunwayEndGeo, Surveillance, angle_between, bearing_deg, distance_nm,
};

/// Aircraft touch down about this far past the landing threshold (the aiming point).
pub const TOUCHDOWN_NM: f64 = 450.0 / 1852.0;
/// On final: at most this far from the landing threshold …
pub const FINAL_MAX_NM: f64 = 4.0;
/// … at most this high above it …
pub const FINAL_MAX_HEIGHT_FT: f64 = 1500.0;
/// … heading within this of the runway's course, and within this of its centre line per NM
/// out (plus the runway's own match distance): approaches converge on the centre line.
pub const FINAL_MAX_COURSE_DEG: f64 = 15.0;
pub const FINAL_CROSS_PER_NM: f64 = 0.02;
/// A track that ends on final landed if it was at most this far from the threshold.
pub const LANDED_MAX_NM: f64 = 3.0;
/// Climbing out: at most this far past the end the roll started from, this high, climbing
/// at least this fast.
pub const CLIMB_OUT_MAX_NM: f64 = 5.0;
pub const CLIMB_OUT_MAX_HEIGHT_FT: f64 = 2000.0;
pub const CLIMB_OUT_MIN_FPM: f64 = 300.0;

/// `p` in flat coordinates from a runway end's point `from` (NM): along the end's course
/// (positive: past it, down the runway; negative: on the approach side) and across it
/// (positive: to the right).
pub fn runway_frame(from: LatLon, course_deg: f64, p: LatLon) -> (f64, f64) {
    let d = distance_nm(from, p);
    let off = (bearing_deg(from, p) - course_deg).to_radians();
    (d * off.cos(), d * off.sin())
}

/// Along and (unsigned) across, as [`runway_frame`].
fn along_across(from: LatLon, course_deg: f64, p: LatLon) -> (f64, f64) {
    let (along, across) = runway_frame(from, course_deg, p);
    (along, across.abs())
}

/// The runway end a position is on, moving on `course`: within the match distance of its
/// centre line, between its ends (a little beyond, for the overrun), heading along it.
pub fn runway_at(geo: &Surveillance, p: LatLon, course: Option<f64>) -> Option<&RunwayEndGeo> {
    let course = course?;
    geo.ends
        .iter()
        .filter(|e| angle_between(course, e.course_deg) <= 30.0)
        .filter_map(|e| {
            let (along, across) = along_across(e.threshold, e.course_deg, p);
            (across <= geo.runway_match_nm && (-0.3..=e.length_nm + 0.3).contains(&along))
                .then_some((e, across))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(e, _)| e)
}

/// A position on an end's final approach.
#[derive(Debug, Clone, PartialEq)]
pub struct FinalFix {
    pub end: String,
    /// Distance still to fly to the touchdown zone.
    pub to_touchdown_nm: f64,
    pub time_ms: i64,
    pub ground_speed_kt: f64,
}

impl FinalFix {
    /// When the aircraft reaches the touchdown zone at its ground speed.
    pub fn touchdown_ms(&self) -> i64 {
        let speed = self.ground_speed_kt.max(60.0);
        self.time_ms + (self.to_touchdown_nm / speed * 3_600_000.0).round() as i64
    }

    /// Close enough in for a track that ends here to have landed.
    pub fn landed_if_lost(&self) -> bool {
        self.to_touchdown_nm <= LANDED_MAX_NM + TOUCHDOWN_NM
    }
}

/// The final approach `p` is on, among `ends` (the nearest centre line wins); `height_ft` is
/// above the field.
pub fn on_final(
    ends: &[RunwayEndGeo],
    match_nm: f64,
    p: LatLon,
    course: f64,
    height_ft: f64,
    ground_speed_kt: f64,
    time_ms: i64,
) -> Option<FinalFix> {
    if height_ft > FINAL_MAX_HEIGHT_FT {
        return None;
    }
    ends.iter()
        .filter(|e| angle_between(course, e.course_deg) <= FINAL_MAX_COURSE_DEG)
        .filter_map(|e| {
            let (along, across) = along_across(e.landing, e.course_deg, p);
            let out = -along;
            (out > -0.2 && out <= FINAL_MAX_NM && across <= match_nm + FINAL_CROSS_PER_NM * out)
                .then_some((e, out, across))
        })
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(e, out, _)| FinalFix {
            end: e.id.clone(),
            to_touchdown_nm: out.max(0.0) + TOUCHDOWN_NM,
            time_ms,
            ground_speed_kt,
        })
}

/// The end a climbing track took off from and when it lifted off, if it is climbing out of
/// one of `ends`: over its centre line or the extension beyond the far end, heading along
/// it. The lift-off is traced back along the climb: height ÷ climb rate.
pub fn climbing_out(
    ends: &[RunwayEndGeo],
    match_nm: f64,
    p: LatLon,
    course: f64,
    height_ft: f64,
    climb_fpm: f64,
    time_ms: i64,
) -> Option<(String, i64)> {
    if !(climb_fpm >= CLIMB_OUT_MIN_FPM && height_ft <= CLIMB_OUT_MAX_HEIGHT_FT) {
        return None;
    }
    ends.iter()
        .filter(|e| angle_between(course, e.course_deg) <= FINAL_MAX_COURSE_DEG)
        .filter_map(|e| {
            let (along, across) = along_across(e.threshold, e.course_deg, p);
            let past_end = (along - e.length_nm).max(0.0);
            (along > 0.3
                && along <= e.length_nm + CLIMB_OUT_MAX_NM
                && across <= match_nm + FINAL_CROSS_PER_NM * past_end * 2.0)
                .then_some((e, across))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(e, _)| {
            let airborne_s = (height_ft.max(0.0) / climb_fpm * 60.0).min(120.0);
            (e.id.clone(), time_ms - (airborne_s * 1000.0).round() as i64)
        })
}

/// The offset of reported (pressure) altitudes from true ones today, learnt from aircraft on
/// the ground at known elevations: the median of reported altitude − field elevation.
/// Pressure altitudes read low on a high-pressure day (QNH 1027.6 hPa: about 390 ft), which
/// is a mile on a 3° glide path.
#[derive(Debug, Clone, Default)]
pub struct AltitudeDatum {
    samples: std::collections::VecDeque<f64>,
    offset_ft: f64,
}

impl AltitudeDatum {
    const KEEP: usize = 400;
    const MIN_SAMPLES: usize = 20;
    /// On-ground reports farther than this from the field's elevation are not altitudes.
    const PLAUSIBLE_FT: f64 = 1500.0;

    /// An on-ground report of `altitude_ft` at a field of `elevation_ft`.
    pub fn ground_report(&mut self, altitude_ft: f64, elevation_ft: f64) {
        let offset = altitude_ft - elevation_ft;
        if offset.abs() > Self::PLAUSIBLE_FT {
            return;
        }
        if self.samples.len() == Self::KEEP {
            self.samples.pop_front();
        }
        self.samples.push_back(offset);
        if self.samples.len() >= Self::MIN_SAMPLES {
            let mut sorted: Vec<f64> = self.samples.iter().copied().collect();
            sorted.sort_by(f64::total_cmp);
            self.offset_ft = sorted[sorted.len() / 2];
        }
    }

    /// Reported − true altitude (0 until enough aircraft were seen on the ground).
    pub fn offset_ft(&self) -> f64 {
        self.offset_ft
    }

    /// Height above a field at `elevation_ft` of a reported altitude.
    pub fn height_ft(&self, altitude_ft: f64, elevation_ft: f64) -> f64 {
        altitude_ft - self.offset_ft - elevation_ft
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosa_core::airport::surveillance::destination;

    fn end() -> RunwayEndGeo {
        let threshold = LatLon {
            lat: 49.0,
            lon: 2.5,
        };
        RunwayEndGeo {
            id: "09".into(),
            threshold,
            landing: destination(threshold, 90.0, 0.1),
            elevation_ft: 300.0,
            course_deg: 90.0,
            length_nm: 2.0,
        }
    }

    #[test]
    fn a_track_on_short_final_lands_at_its_speed_past_the_aiming_point() {
        let e = end();
        let p = destination(e.landing, 270.0, 2.0);
        let fix = on_final(std::slice::from_ref(&e), 0.08, p, 91.0, 640.0, 140.0, 0).unwrap();
        assert_eq!(fix.end, "09");
        assert!(fix.landed_if_lost());
        let expected_s = (2.0 + TOUCHDOWN_NM) / 140.0 * 3600.0;
        assert!((fix.touchdown_ms() as f64 / 1000.0 - expected_s).abs() < 1.0);
        // Abeam the final, or too high, or flying the other way: not on it.
        let abeam = destination(p, 0.0, 0.5);
        assert!(on_final(std::slice::from_ref(&e), 0.08, abeam, 90.0, 640.0, 140.0, 0).is_none());
        assert!(on_final(std::slice::from_ref(&e), 0.08, p, 90.0, 3000.0, 140.0, 0).is_none());
        assert!(on_final(std::slice::from_ref(&e), 0.08, p, 270.0, 640.0, 140.0, 0).is_none());
    }

    #[test]
    fn a_climb_out_traces_back_to_its_lift_off() {
        let e = end();
        let p = destination(e.threshold, 90.0, 2.6);
        let (id, at) = climbing_out(
            std::slice::from_ref(&e),
            0.08,
            p,
            90.0,
            500.0,
            2000.0,
            100_000,
        )
        .unwrap();
        assert_eq!(id, "09");
        assert_eq!(at, 100_000 - 15_000);
        // Descending over the same spot is no take-off.
        assert!(climbing_out(std::slice::from_ref(&e), 0.08, p, 90.0, 500.0, -700.0, 0).is_none());
    }
}
