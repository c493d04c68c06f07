//! Large aircraft-landing instances in the OR-Library `airland` text format, for measuring
//! the optimizers where the published files stop (50 planes).
//!
//! The structure follows airland1–8: planes appear over time, each can land from
//! `appearance + 75` (earliest) and is aimed at a target 7–252 later, with a latest time
//! 238–558 after the target; a plane belongs to one of three types (heavy, large, small:
//! 20 / 50 / 30 %) and the separation after it is the type's (15 after a heavy leader,
//! 8 after the others, 3 between two planes of the same type), so the matrix is not
//! triangular; a tenth of the entries are lengthened by 1–5 units (as in airland8, whose
//! rows mostly differ). Earliness and lateness cost the same per unit, 10–30 by type. Planes
//! appear at `density` per time unit on average (airland8: about 0.1).

use rand::Rng;

use crate::rng::seeded;

/// Appearance to earliest landing (every airland1–8 plane has 75).
const EARLIEST_AFTER_APPEARANCE: u32 = 75;
/// The file's freeze time (the published files' second number; the problem does not use it).
const FREEZE: u32 = 10;

/// The instance as OR-Library text: `planes freeze`, then per plane its six numbers and its
/// row of separations (the diagonal 99999, as in the published files).
pub fn generate(planes: usize, density: f64, seed: u64) -> String {
    let mut rng = seeded(seed);
    let span = (planes as f64 / density.max(1e-3)).round() as u32;
    let mut appearance: Vec<u32> = (0..planes).map(|_| rng.random_range(0..=span)).collect();
    appearance.sort_unstable();
    // Types: heavy 0, large 1, small 2.
    let kinds: Vec<usize> = (0..planes)
        .map(|_| match rng.random_range(0..10) {
            0 | 1 => 0,
            2..=6 => 1,
            _ => 2,
        })
        .collect();
    let mut out = format!("{planes} {FREEZE}\n");
    for i in 0..planes {
        let earliest = appearance[i] + EARLIEST_AFTER_APPEARANCE;
        let target = earliest + rng.random_range(7..=252);
        let latest = target + rng.random_range(238..=558);
        let penalty = match kinds[i] {
            0 => rng.random_range(25..=30),
            1 => rng.random_range(15..=25),
            _ => rng.random_range(10..=15),
        };
        out += &format!(
            "{} {earliest} {target} {latest} {penalty}.00 {penalty}.00\n",
            appearance[i]
        );
        let row: Vec<String> = (0..planes)
            .map(|j| {
                if i == j {
                    return "99999".to_owned();
                }
                let base = if kinds[i] == kinds[j] {
                    3
                } else if kinds[i] == 0 {
                    15
                } else {
                    8
                };
                let longer = if rng.random_range(0..10) == 0 {
                    rng.random_range(1..=5)
                } else {
                    0
                };
                (base + longer).to_string()
            })
            .collect();
        out += &row.join(" ");
        out += "\n";
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::airland::parse;

    #[test]
    fn a_generated_instance_reads_back_with_the_airland_structure() {
        let text = generate(120, 0.1, 7);
        assert_eq!(text, generate(120, 0.1, 7), "a seed gives one instance");
        let instance = parse(&text, "gen.txt", "gen", 2).unwrap();
        assert_eq!(instance.flights().len(), 120);
        assert_eq!(instance.runways().len(), 2);
        for f in instance.flights() {
            assert!(f.ready_s < f.target_s && f.target_s < f.due_s);
            assert!(f.cost.is_some());
        }
        // Not triangular somewhere: a gap longer than going through a third plane.
        let n = 120;
        let gap = |i: usize, j: usize| match instance.separation() {
            crate::model::SeparationModel::PerPair { gaps, .. } => gaps[i * n + j],
            _ => unreachable!("airland instances have per-pair gaps"),
        };
        let violated = (0..20).any(|i| {
            (0..n).any(|j| {
                (0..n).any(|k| i != j && j != k && i != k && gap(i, k) > gap(i, j) + gap(j, k))
            })
        });
        assert!(violated);
    }
}
