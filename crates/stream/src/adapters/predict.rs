//! When an arrival will land (ARCHITECTURE: adapters): the path still to fly to the runway
//! it will use, and the speeds it will fly it at. The path goes via the final gate on the
//! extended centre line unless the track is already on final. Along it the aircraft keeps
//! the ground speed it flies now until the approach's speed limits bring it down: the
//! airport's nominal speed at each distance from the threshold (the middle of each approach
//! segment at its transit speed, the threshold at the final-approach speed, linear in
//! between). A speed linear in distance, from `v₀` to `v₁` over `L`, takes
//! `L ÷ (v₀ − v₁) · ln(v₀ ÷ v₁)` hours (the limit `L ÷ v` when both are equal).

use rosa_core::airport::surveillance::{
    LatLon, RunwayEndGeo, angle_between, bearing_deg, destination, distance_nm,
};

/// Ground speeds are clamped to this band (knots): feeds report zero or junk at times.
const MIN_SPEED_KT: f64 = 60.0;
const MAX_SPEED_KT: f64 = 520.0;

/// The expected way in to a runway end: the final is joined at the gate `gate_nm` out on
/// the extended centre line; an arrival that is not already beyond the gate on the approach
/// side flies a downwind leg `downwind_offset_nm` beside the centre line (on its own side),
/// turns base `base_turn_nm` out and joins the final there. A zero offset: no downwind,
/// straight to the gate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachGeometry {
    pub gate_nm: f64,
    pub downwind_offset_nm: f64,
    pub base_turn_nm: f64,
}

/// Path length from `p` to the landing threshold along the expected way in.
pub fn approach_path_nm(p: LatLon, end: &RunwayEndGeo, g: &ApproachGeometry) -> f64 {
    let inbound_course = (end.course_deg + 180.0).rem_euclid(360.0);
    let to_threshold = distance_nm(p, end.landing);
    let on_final = to_threshold <= g.gate_nm + 0.5
        && angle_between(bearing_deg(end.landing, p), inbound_course) <= 30.0;
    if on_final {
        return to_threshold;
    }
    let (x, y) = super::movement::runway_frame(end.landing, end.course_deg, p);
    let (w, b) = (g.downwind_offset_nm, g.base_turn_nm.max(g.gate_nm));
    if w <= 0.0 || x <= -g.gate_nm {
        let gate = destination(end.landing, inbound_course, g.gate_nm);
        return distance_nm(p, gate) + g.gate_nm;
    }
    let side = if y >= 0.0 { 1.0 } else { -1.0 };
    if x <= 0.0 && y.abs() >= w / 2.0 {
        // On the downwind already: on to the base turn, along the base, down the final.
        (x + b).hypot(y - side * w) + w + b
    } else {
        // To the downwind abeam the threshold first.
        x.hypot(y - side * w) + b + w + b
    }
}

/// Hours to fly `length_nm` slowing linearly in distance from `from_kt` to `to_kt`.
fn slowing_h(length_nm: f64, from_kt: f64, to_kt: f64) -> f64 {
    if length_nm <= 0.0 {
        return 0.0;
    }
    if (from_kt - to_kt).abs() < 1e-6 {
        return length_nm / from_kt;
    }
    length_nm / (from_kt - to_kt) * (from_kt / to_kt).ln()
}

/// The approach's speed limits: nominal ground speed (knots) by distance from the
/// threshold (NM), increasing in distance; beyond the last, its speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedLimits {
    points: Vec<(f64, f64)>,
}

impl SpeedLimits {
    /// From (distance, speed) points; they are sorted by distance.
    pub fn new(mut points: Vec<(f64, f64)>) -> SpeedLimits {
        points.retain(|(d, v)| d.is_finite() && v.is_finite() && *v > 0.0);
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        SpeedLimits { points }
    }

    /// The limit at `distance_nm` from the threshold.
    pub fn at(&self, distance_nm: f64) -> f64 {
        let p = &self.points;
        match p.iter().position(|(d, _)| *d >= distance_nm) {
            None => p.last().map_or(f64::INFINITY, |x| x.1),
            Some(0) => p[0].1,
            Some(i) => {
                let ((d0, v0), (d1, v1)) = (p[i - 1], p[i]);
                v0 + (v1 - v0) * (distance_nm - d0) / (d1 - d0)
            }
        }
    }
}

/// Seconds to fly `path_nm` to the threshold from a ground speed of `now_kt`: at that speed,
/// or at the limit where the limit is lower.
pub fn time_to_threshold_s(path_nm: f64, now_kt: f64, limits: &SpeedLimits) -> f64 {
    let now_kt = now_kt.clamp(MIN_SPEED_KT, MAX_SPEED_KT);
    let path = path_nm.max(0.0);
    // Pieces between the limits' points, from the threshold out to the aircraft.
    let mut edges: Vec<f64> = limits
        .points
        .iter()
        .map(|(d, _)| *d)
        .filter(|d| *d > 0.0 && *d < path)
        .collect();
    edges.insert(0, 0.0);
    edges.push(path);
    let mut hours = 0.0;
    for w in edges.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let (va, vb) = (
            limits.at(a).max(MIN_SPEED_KT),
            limits.at(b).max(MIN_SPEED_KT),
        );
        // Where on this piece the limit crosses the aircraft's own speed, if it does.
        let cross = if (va - now_kt) * (vb - now_kt) < 0.0 {
            Some(a + (b - a) * (now_kt - va) / (vb - va))
        } else {
            None
        };
        let mut piece = |from: f64, to: f64| {
            let (v0, v1) = (
                limits.at(from).max(MIN_SPEED_KT),
                limits.at(to).max(MIN_SPEED_KT),
            );
            hours += if v0.min(v1) >= now_kt {
                (to - from) / now_kt
            } else {
                slowing_h(to - from, v1.min(now_kt), v0.min(now_kt))
            };
        };
        match cross {
            Some(c) => {
                piece(a, c);
                piece(c, b);
            }
            None => piece(a, b),
        }
    }
    hours * 3600.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 140 kt over the threshold, 180 kt at 10 NM, 250 kt from 25 NM out.
    fn limits() -> SpeedLimits {
        SpeedLimits::new(vec![(0.0, 140.0), (10.0, 180.0), (25.0, 250.0)])
    }

    fn end() -> RunwayEndGeo {
        let threshold = LatLon {
            lat: 49.0,
            lon: 2.5,
        };
        RunwayEndGeo {
            id: "27".into(),
            threshold,
            landing: threshold,
            elevation_ft: 300.0,
            course_deg: 270.0,
            length_nm: 2.0,
        }
    }

    #[test]
    fn without_limits_below_its_speed_the_time_is_distance_over_speed() {
        let flat = SpeedLimits::new(vec![(0.0, 150.0), (40.0, 150.0)]);
        let t = time_to_threshold_s(30.0, 150.0, &flat);
        assert!((t - 720.0).abs() < 1e-6, "{t}");
        // Slower than every limit: it keeps its own speed.
        let t = time_to_threshold_s(30.0, 120.0, &flat);
        assert!((t - 900.0).abs() < 1e-6, "{t}");
    }

    #[test]
    fn a_straight_in_arrival_slows_down_to_its_final_approach_speed() {
        // 30 NM straight in at 300 kt: the outer limit from the start, then down the limits.
        let t = time_to_threshold_s(30.0, 300.0, &limits());
        let expected = (5.0 / 250.0
            + 15.0 / 70.0 * (250.0f64 / 180.0).ln()
            + 10.0 / 40.0 * (180.0f64 / 140.0).ln())
            * 3600.0;
        assert!((t - expected).abs() < 1e-6, "{t} {expected}");
        // Nearer is sooner; faster is sooner where the limits allow it, and no sooner where
        // they do not.
        assert!(time_to_threshold_s(20.0, 300.0, &limits()) < t);
        assert!(
            time_to_threshold_s(30.0, 220.0, &limits())
                > time_to_threshold_s(30.0, 240.0, &limits())
        );
        assert_eq!(t, time_to_threshold_s(30.0, 350.0, &limits()));
    }

    #[test]
    fn a_slow_aircraft_keeps_its_speed_until_the_limits_are_lower() {
        // A turboprop at 170 kt, 20 NM out: 170 kt down to where the limit falls below it
        // (7.5 NM), then the limit.
        let t = time_to_threshold_s(20.0, 170.0, &limits());
        let expected = (12.5 / 170.0 + 7.5 / 30.0 * (170.0f64 / 140.0).ln()) * 3600.0;
        assert!((t - expected).abs() < 1e-6, "{t} {expected}");
    }

    #[test]
    fn an_arrival_from_the_far_side_flies_a_downwind_and_a_base() {
        let e = end();
        // Runway 27: the final comes from the east. Without a downwind the way in is straight
        // to the gate 10 NM east.
        let straight = ApproachGeometry {
            gate_nm: 10.0,
            downwind_offset_nm: 0.0,
            base_turn_nm: 0.0,
        };
        let abeam = destination(e.landing, 180.0, 3.0);
        let path = approach_path_nm(abeam, &e, &straight);
        assert!((path - (10.44 + 10.0)).abs() < 0.05, "{path}");
        // With a downwind 6 NM off and the base turn 15 NM out: from 20 NM west of the
        // airport (the far side), to abeam the threshold, 15 NM of downwind, 6 of base, 15 of
        // final.
        let pattern = ApproachGeometry {
            gate_nm: 10.0,
            downwind_offset_nm: 6.0,
            base_turn_nm: 15.0,
        };
        let west = destination(e.landing, 270.0, 20.0);
        let path = approach_path_nm(west, &e, &pattern);
        assert!(
            (path - (20.0f64.hypot(6.0) + 15.0 + 6.0 + 15.0)).abs() < 0.1,
            "{path}"
        );
        // On the downwind 6 NM south, 5 NM east of the threshold: 10 NM to the base turn.
        let downwind = destination(destination(e.landing, 90.0, 5.0), 180.0, 6.0);
        let path = approach_path_nm(downwind, &e, &pattern);
        assert!((path - (10.0 + 6.0 + 15.0)).abs() < 0.1, "{path}");
        // Beyond the gate on the approach side: straight to the gate, as without a downwind;
        // on final: straight to the threshold.
        let out = destination(e.landing, 90.0, 25.0);
        assert!((approach_path_nm(out, &e, &pattern) - 25.0).abs() < 0.05);
        let on_final = destination(e.landing, 90.0, 6.0);
        assert!((approach_path_nm(on_final, &e, &pattern) - 6.0).abs() < 1e-6);
    }
}
