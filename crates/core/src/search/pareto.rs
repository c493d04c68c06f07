//! Pareto tools for minimisation: dominance, fast non-dominated sorting, crowding distance,
//! and hypervolume (exact in 2-D by a sweep; k-D by recursive slicing, exact and fine for the
//! small fronts of three or four objectives).

use std::cmp::Ordering;

/// How two objective vectors compare under Pareto dominance (all minimised).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dominance {
    /// The first dominates the second.
    Dominates,
    /// The second dominates the first.
    Dominated,
    /// Neither: equal, or each better somewhere.
    Neither,
}

/// Compares `a` with `b`. Equal vectors do not dominate each other.
pub fn compare(a: &[f64], b: &[f64]) -> Dominance {
    let (mut better, mut worse) = (false, false);
    for (x, y) in a.iter().zip(b) {
        if x < y {
            better = true;
        } else if x > y {
            worse = true;
        }
    }
    match (better, worse) {
        (true, false) => Dominance::Dominates,
        (false, true) => Dominance::Dominated,
        _ => Dominance::Neither,
    }
}

pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    compare(a, b) == Dominance::Dominates
}

/// Fast non-dominated sorting (Deb et al.): the fronts as lists of indices, best first, and
/// each point's rank (0 = non-dominated).
pub fn non_dominated_sort(points: &[Vec<f64>]) -> (Vec<Vec<usize>>, Vec<usize>) {
    let n = points.len();
    let mut dominated_by_me: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut domination_count = vec![0usize; n];
    for i in 0..n {
        for j in i + 1..n {
            match compare(&points[i], &points[j]) {
                Dominance::Dominates => {
                    dominated_by_me[i].push(j);
                    domination_count[j] += 1;
                }
                Dominance::Dominated => {
                    dominated_by_me[j].push(i);
                    domination_count[i] += 1;
                }
                Dominance::Neither => {}
            }
        }
    }
    let mut rank = vec![0usize; n];
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| domination_count[i] == 0).collect();
    let mut level = 0;
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            rank[i] = level;
            for &j in &dominated_by_me[i] {
                domination_count[j] -= 1;
                if domination_count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(std::mem::replace(&mut current, next));
        level += 1;
    }
    (fronts, rank)
}

/// Crowding distance of each member of one front: the sum over objectives of the gap between
/// its neighbours, normalised by the front's range; ∞ at each objective's extremes (so every
/// member of a front of one or two).
pub fn crowding_distance(points: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let m = front.len();
    let mut distance = vec![0.0; m];
    if m <= 2 {
        return vec![f64::INFINITY; m];
    }
    let k = points[front[0]].len();
    let mut order: Vec<usize> = (0..m).collect();
    let value = |member: usize, objective: usize| points[front[member]][objective];
    for objective in 0..k {
        order.sort_by(|&a, &b| {
            value(a, objective)
                .total_cmp(&value(b, objective))
                .then(a.cmp(&b))
        });
        let (lo, hi) = (value(order[0], objective), value(order[m - 1], objective));
        distance[order[0]] = f64::INFINITY;
        distance[order[m - 1]] = f64::INFINITY;
        let span = hi - lo;
        if span <= 0.0 || !span.is_finite() {
            continue;
        }
        for w in 1..m - 1 {
            distance[order[w]] +=
                (value(order[w + 1], objective) - value(order[w - 1], objective)) / span;
        }
    }
    distance
}

/// Hypervolume dominated by `points` and bounded by `reference` (minimisation). Points not
/// strictly better than the reference in every objective add nothing.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let inside: Vec<Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(reference).all(|(x, r)| x < r))
        .cloned()
        .collect();
    match reference.len() {
        0 => 0.0,
        1 => inside
            .iter()
            .map(|p| reference[0] - p[0])
            .fold(0.0, f64::max),
        2 => hypervolume_2d(&inside, reference),
        _ => hypervolume_slices(inside, reference),
    }
}

fn hypervolume_2d(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let mut sorted: Vec<&Vec<f64>> = points.iter().collect();
    sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut volume = 0.0;
    let mut best_y = reference[1];
    for p in sorted {
        if p[1] < best_y {
            volume += (reference[0] - p[0]) * (best_y - p[1]);
            best_y = p[1];
        }
    }
    volume
}

/// Slices along the last objective: between consecutive values the dominated region is the
/// (k−1)-D hypervolume of the points at or below the slice.
fn hypervolume_slices(mut points: Vec<Vec<f64>>, reference: &[f64]) -> f64 {
    let k = reference.len();
    points.sort_by(|a, b| a[k - 1].partial_cmp(&b[k - 1]).unwrap_or(Ordering::Equal));
    let mut volume = 0.0;
    for i in 0..points.len() {
        let upper = if i + 1 < points.len() {
            points[i + 1][k - 1]
        } else {
            reference[k - 1]
        };
        let depth = upper - points[i][k - 1];
        if depth <= 0.0 {
            continue;
        }
        let slice: Vec<Vec<f64>> = points[..=i].iter().map(|p| p[..k - 1].to_vec()).collect();
        volume += depth * hypervolume(&slice, &reference[..k - 1]);
    }
    volume
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominance_is_strict() {
        assert_eq!(compare(&[1.0, 2.0], &[2.0, 2.0]), Dominance::Dominates);
        assert_eq!(compare(&[2.0, 2.0], &[1.0, 2.0]), Dominance::Dominated);
        assert_eq!(compare(&[1.0, 3.0], &[2.0, 2.0]), Dominance::Neither);
        assert_eq!(compare(&[1.0, 1.0], &[1.0, 1.0]), Dominance::Neither);
    }

    #[test]
    fn sorting_finds_the_fronts() {
        let p = vec![
            vec![1.0, 5.0],
            vec![2.0, 2.0],
            vec![5.0, 1.0],
            vec![3.0, 3.0],
            vec![4.0, 4.0],
            vec![2.0, 2.0],
        ];
        let (fronts, rank) = non_dominated_sort(&p);
        assert_eq!(fronts, vec![vec![0, 1, 2, 5], vec![3], vec![4]]);
        assert_eq!(rank, vec![0, 0, 0, 1, 2, 0]);
    }

    #[test]
    fn crowding_marks_extremes_and_measures_gaps() {
        let p = vec![
            vec![0.0, 4.0],
            vec![1.0, 3.0],
            vec![3.0, 1.0],
            vec![4.0, 0.0],
        ];
        let d = crowding_distance(&p, &[0, 1, 2, 3]);
        assert!(d[0].is_infinite() && d[3].is_infinite());
        // Member 1: neighbours 0 and 2 → (3 − 0)/4 + (4 − 1)/4 = 1.5.
        assert!((d[1] - 1.5).abs() < 1e-12 && (d[2] - 1.5).abs() < 1e-12);
    }

    #[test]
    fn hypervolume_of_known_fronts() {
        // One point.
        assert!((hypervolume(&[vec![0.5, 0.5]], &[1.0, 1.0]) - 0.25).abs() < 1e-12);
        // Dominated and outside points add nothing.
        let hv = hypervolume(
            &[vec![0.5, 0.5], vec![0.6, 0.6], vec![1.5, 0.0]],
            &[1.0, 1.0],
        );
        assert!((hv - 0.25).abs() < 1e-12);
        // ZDT1's front f2 = 1 − √f1 dominates 1 − ∫√x = 2/3 of the unit square.
        let n = 20_000;
        let front: Vec<Vec<f64>> = (0..=n)
            .map(|i| {
                let f1 = i as f64 / n as f64;
                vec![f1, 1.0 - f1.sqrt()]
            })
            .collect();
        assert!((hypervolume(&front, &[1.0, 1.0]) - 2.0 / 3.0).abs() < 1e-3);
        // 3-D: a unit cube corner point, and two overlapping boxes.
        assert!((hypervolume(&[vec![0.0, 0.0, 0.0]], &[1.0, 1.0, 1.0]) - 1.0).abs() < 1e-12);
        let two = hypervolume(
            &[vec![0.0, 0.5, 0.5], vec![0.5, 0.0, 0.0]],
            &[1.0, 1.0, 1.0],
        );
        // Boxes 1×0.5×0.5 = 0.25 and 0.5×1×1 = 0.5, overlap 0.5×0.5×0.5 = 0.125.
        assert!((two - 0.625).abs() < 1e-12, "{two}");
        // The 3-D slicing agrees with 2-D when the third objective is constant.
        let flat: Vec<Vec<f64>> = front
            .iter()
            .step_by(100)
            .map(|p| vec![p[0], p[1], 0.0])
            .collect();
        let flat2: Vec<Vec<f64>> = front.iter().step_by(100).cloned().collect();
        assert!(
            (hypervolume(&flat, &[1.0, 1.0, 1.0]) - hypervolume(&flat2, &[1.0, 1.0])).abs() < 1e-12
        );
    }
}
