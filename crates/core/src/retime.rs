//! Exact start times for fixed runway sequences under the OR-Library earliness/tardiness
//! cost. The timetabler times a sequence greedily ("never before target" for cost
//! objectives), which can never land a flight early to make room for a costlier one; most
//! airland optima need exactly that. With the sequences fixed, the best times are a linear
//! program: minimise Σ g·earliness + h·tardiness subject to every flight in [ready, due] and
//! every ordered pair on a runway at least its separation (and the leader's occupancy) apart.
//!
//! Two solvers, fastest first. With only consecutive gaps the problem is a chain, solved
//! exactly by dynamic programming over convex piecewise-linear costs (microseconds); when
//! its times happen to keep every other pair's gap too, they are optimal for the whole
//! program. Otherwise (separations that are not triangular, as in airland8) a linear program
//! with the consecutive gaps is solved with `microlp`, and each violated pair's gap is added
//! as a cutting plane, warm-started, until none is violated.
//!
//! Only for instances where runways do not constrain each other and nothing is frozen (the
//! OR-Library case); elsewhere the timetabler's times stand. The solved times are then pushed
//! forward once more in sequence order so that every gap holds exactly despite rounding, and
//! the result is accepted only if it is complete, within every due time and cheaper.

use microlp::{ComparisonOp, OptimizationDirection, Problem};

use crate::model::Instance;
use crate::objectives::evaluate;
use crate::timetable::Timetable;

/// Whether [`retime_et_cost`] applies to `instance`.
pub fn applies(instance: &Instance) -> bool {
    instance.nothing_fixed()
        && instance.has_cost_weights()
        && (0..instance.runways().len()).all(|r| instance.dependent_runways(r).is_empty())
}

/// The timetable with the cheapest start times for its runway sequences, or None when the
/// instance is out of scope, the program fails, or nothing improves.
pub fn retime_et_cost(instance: &Instance, timetable: &Timetable) -> Option<Timetable> {
    if !applies(instance) || !timetable.is_feasible() {
        return None;
    }
    let schedule = &timetable.schedule;
    let before = evaluate(instance, schedule).et_cost?;
    if before <= 0.0 {
        return None; // nothing to gain
    }
    let mut times: Vec<f64> = vec![f64::NAN; instance.flights().len()];
    for (runway, sequence) in schedule
        .sequences(instance.runways().len())
        .iter()
        .enumerate()
    {
        let runway_times = solve_runway(instance, runway, sequence)?;
        for (&f, t) in sequence.iter().zip(runway_times) {
            times[f] = t;
        }
    }
    let mut retimed = schedule.clone();
    for slot in &mut retimed.slots {
        slot.time_s = times[slot.flight];
    }
    let after = evaluate(instance, &retimed).et_cost?;
    (after < before - 1e-9).then_some(Timetable {
        schedule: retimed,
        late: Vec::new(),
    })
}

/// The required gap from leader `a` to follower `b` on `runway` (separation and the
/// leader's occupancy).
pub(crate) fn gap(instance: &Instance, runway: usize, a: usize, b: usize) -> f64 {
    let sep = instance
        .separation()
        .required_gap(&instance.op_ref(a, runway), &instance.op_ref(b, runway))
        .unwrap_or(0.0);
    sep.max(instance.occupancy_s()[a])
}

/// Optimal times of one runway's sequence, in sequence order: by the chain algorithm when
/// its answer keeps every pair's gap (then it is optimal for the full program too, having
/// solved a relaxation of it), else by the linear program.
fn solve_runway(instance: &Instance, runway: usize, sequence: &[usize]) -> Option<Vec<f64>> {
    let m = sequence.len();
    if m == 0 {
        return Some(Vec::new());
    }
    let gaps: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| {
                    if i < j {
                        gap(instance, runway, sequence[i], sequence[j])
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    exact_times(instance, sequence, &gaps)
}

/// Optimal times of `sequence` (in its order) given every ordered pair's gap
/// (`gaps[i][j]`, i before j): [`solve_runway`] once the gaps are known.
pub(crate) fn exact_times(
    instance: &Instance,
    sequence: &[usize],
    gaps: &[Vec<f64>],
) -> Option<Vec<f64>> {
    let m = sequence.len();
    let consecutive: Vec<f64> = (1..m).map(|j| gaps[j - 1][j]).collect();
    let relaxed = chain_times(instance, sequence, &consecutive);
    let times = match relaxed {
        Some(times) if keeps_every_gap(&times, gaps) => times,
        relaxed => solve_lp(instance, sequence, gaps, relaxed.as_deref())?,
    };
    push_forward(instance, sequence, gaps, &times)
}

/// The ordered pairs `(i, j)`, i before j, whose gap `times` (in sequence order) break.
fn violated_pairs<'a>(
    times: &'a [f64],
    gaps: &'a [Vec<f64>],
) -> impl Iterator<Item = (usize, usize)> + 'a {
    (0..times.len())
        .flat_map(|j| (0..j).map(move |i| (i, j)))
        .filter(|&(i, j)| times[j] - times[i] < gaps[i][j] - 1e-6)
}

/// Whether `times` (in sequence order) keep every ordered pair's gap.
fn keeps_every_gap(times: &[f64], gaps: &[Vec<f64>]) -> bool {
    violated_pairs(times, gaps).next().is_none()
}

/// Every flight at least at its solved time, its ready time and each leader's gap, so every
/// gap holds exactly despite the solver's rounding; None if that passes a due time.
fn push_forward(
    instance: &Instance,
    sequence: &[usize],
    gaps: &[Vec<f64>],
    solved: &[f64],
) -> Option<Vec<f64>> {
    let mut times: Vec<f64> = Vec::with_capacity(sequence.len());
    for (j, &f) in sequence.iter().enumerate() {
        let flight = &instance.flights()[f];
        let mut tj = solved[j].max(flight.ready_s);
        for (i, &ti) in times.iter().enumerate() {
            tj = tj.max(ti + gaps[i][j]);
        }
        if tj > flight.due_s + 1e-6 {
            return None;
        }
        times.push(tj);
    }
    Some(times)
}

/// A convex piecewise-linear function of one time on `[lo, hi]`: its slope just right of
/// `lo` and its kinks (time, slope increase) in time order, all strictly inside. Kink times
/// are stored less `offset`, so that moving the function right costs nothing; `rises` is the
/// sum of the kinks' increases (the slope at the right end is `slope + rises`). Each step
/// of the chain touches only the kinks it removes and those after its minimiser, which is
/// near the end (the targets of a sequence mostly increase), so a step costs amortised
/// constant time instead of a pass over every kink.
struct Convex {
    lo: f64,
    hi: f64,
    slope: f64,
    kinks: std::collections::VecDeque<(f64, f64)>,
    offset: f64,
    rises: f64,
}

/// Slopes this close to zero count as zero: the running sums drift by rounding, and the
/// smallest real slope (cost weights of two decimals) is far larger.
const FLAT: f64 = 1e-9;

impl Convex {
    fn unbounded() -> Convex {
        Convex {
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            slope: 0.0,
            kinks: std::collections::VecDeque::new(),
            offset: 0.0,
            rises: 0.0,
        }
    }

    fn x(&self, k: usize) -> f64 {
        self.kinks[k].0 + self.offset
    }

    fn add_kink(&mut self, x: f64, rise: f64) {
        if x <= self.lo {
            self.slope += rise;
        } else if x < self.hi {
            // After every kink at or before x, searching from the back.
            let mut at = self.kinks.len();
            while at > 0 && self.x(at - 1) > x {
                at -= 1;
            }
            self.kinks.insert(at, (x - self.offset, rise));
            self.rises += rise;
        }
    }

    /// Restricts the domain to `[lo, hi]`; false if nothing is left.
    fn clip(&mut self, lo: f64, hi: f64) -> bool {
        self.lo = self.lo.max(lo);
        self.hi = self.hi.min(hi);
        if self.lo > self.hi {
            return false;
        }
        while !self.kinks.is_empty() && self.x(0) <= self.lo {
            let (_, rise) = self.kinks.pop_front().expect("not empty");
            self.slope += rise;
            self.rises -= rise;
        }
        while !self.kinks.is_empty() && self.x(self.kinks.len() - 1) >= self.hi {
            let (_, rise) = self.kinks.pop_back().expect("not empty");
            self.rises -= rise;
        }
        if self.kinks.is_empty() {
            self.rises = 0.0;
        }
        true
    }

    /// The leftmost minimiser, and how many kinks lie before it: from the right end, back
    /// to the first kink left of which the slope is negative.
    fn argmin(&self) -> (f64, usize) {
        let mut right = self.slope + self.rises;
        if right < -FLAT {
            return (self.hi, self.kinks.len());
        }
        for n in (0..self.kinks.len()).rev() {
            let left = right - self.kinks[n].1;
            if left < -FLAT {
                return (self.x(n), n);
            }
            right = left;
        }
        (self.lo, 0)
    }

    /// `t ↦ min over s ≤ t − shift` of the function: flat from the minimiser on, moved
    /// right by `shift`, with no upper end.
    fn prefix_min_shifted(&mut self, shift: f64) {
        let (at, before) = self.argmin();
        while self.kinks.len() > before {
            let (_, rise) = self.kinks.pop_back().expect("not empty");
            self.rises -= rise;
        }
        if self.kinks.is_empty() {
            self.rises = 0.0;
        }
        let slope_at_min = self.slope + self.rises;
        if at > self.lo && slope_at_min < -FLAT {
            self.kinks.push_back((at - self.offset, -slope_at_min));
            self.rises += -slope_at_min;
        } else if at <= self.lo {
            self.slope = 0.0;
        }
        self.lo += shift;
        self.hi = f64::INFINITY;
        self.offset += shift;
    }
}

/// Optimal times of a sequence when only consecutive flights' gaps bind: dynamic
/// programming over convex piecewise-linear costs, O(m²) at worst and about linear in
/// practice. `F_k(t)`, the cheapest cost of flights 0..=k with flight k at t, is flight
/// k's own cost plus the prefix minimum of `F_(k-1)` shifted by the gap; the times follow
/// backwards from each `F_k`'s minimiser.
pub(crate) fn chain_times(
    instance: &Instance,
    sequence: &[usize],
    consecutive: &[f64],
) -> Option<Vec<f64>> {
    let mut f = Convex::unbounded();
    let mut minimisers = Vec::with_capacity(sequence.len());
    for (k, &flight) in sequence.iter().enumerate() {
        if k > 0 {
            f.prefix_min_shifted(consecutive[k - 1]);
        }
        let flight = &instance.flights()[flight];
        let cost = flight.cost?;
        if !f.clip(flight.ready_s, flight.due_s) {
            return None;
        }
        // Slope −early before the target, +late after it.
        f.slope -= cost.early;
        f.add_kink(flight.target_s, cost.early + cost.late);
        let (at, _) = f.argmin();
        if !at.is_finite() {
            return None;
        }
        minimisers.push(at);
    }
    // Backwards: each flight at its own minimiser unless its follower needs it earlier.
    let mut times = minimisers;
    for k in (0..times.len().saturating_sub(1)).rev() {
        times[k] = times[k].min(times[k + 1] - consecutive[k]);
    }
    Some(times)
}

/// Optimal times of a sequence by a linear program in each flight's earliness e and
/// tardiness l (t = target − e + l, both bounded so that t stays in its window), with the
/// consecutive gaps and, as cutting planes, the other pairs' gaps only once violated:
/// first those `hint` (the chain's times) violates, then any the solution violates, each
/// added to the solved program (warm-started) until none is.
fn solve_lp(
    instance: &Instance,
    sequence: &[usize],
    gaps: &[Vec<f64>],
    hint: Option<&[f64]>,
) -> Option<Vec<f64>> {
    let m = sequence.len();
    let mut lp = Problem::new(OptimizationDirection::Minimize);
    let mut vars = Vec::with_capacity(m);
    for &f in sequence {
        let flight = &instance.flights()[f];
        let cost = flight.cost?;
        let (ready, target, due) = (flight.ready_s, flight.target_s, flight.due_s);
        let early = lp.add_var(
            cost.early,
            ((target - due).max(0.0), (target - ready).max(0.0)),
        );
        let late = lp.add_var(
            cost.late,
            ((ready - target).max(0.0), (due - target).max(0.0)),
        );
        vars.push((early, late, target));
    }
    // t_j − t_i ≥ gap, in e and l.
    let pair = |i: usize, j: usize| {
        let ((ei, li, ti), (ej, lj, tj)) = (vars[i], vars[j]);
        (
            [(ei, 1.0), (li, -1.0), (ej, -1.0), (lj, 1.0)],
            gaps[i][j] - tj + ti,
        )
    };
    // The consecutive gaps are constraints from the start.
    let violated = |times: &[f64]| -> Vec<(usize, usize)> {
        violated_pairs(times, gaps)
            .filter(|&(i, j)| j > i + 1)
            .collect()
    };
    let mut cuts: Vec<(usize, usize)> = (1..m).map(|j| (j - 1, j)).collect();
    cuts.extend(hint.map(&violated).unwrap_or_default());
    for (i, j) in cuts {
        let (expr, rhs) = pair(i, j);
        lp.add_constraint(expr, ComparisonOp::Ge, rhs);
    }
    let times_of = |solution: &microlp::Solution| -> Vec<f64> {
        vars.iter()
            .map(|&(e, l, target)| target - solution[e] + solution[l])
            .collect()
    };
    let mut solution = lp.solve().ok()?.into_solution().ok()?;
    loop {
        let times = times_of(&solution);
        let cuts = violated(&times);
        if cuts.is_empty() {
            return Some(times);
        }
        for (i, j) in cuts {
            let (expr, rhs) = pair(i, j);
            solution = solution
                .add_constraint(expr, ComparisonOp::Ge, rhs)
                .ok()?
                .into_solution()
                .ok()?;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checker::check;
    use crate::io::airland;

    /// Two planes, one runway, 10 s apart: both want t = 100; the second is costlier late,
    /// so the first should land early. The timetabler, never before target, lands the first
    /// at 100 and the second at 110 (cost 10·5 = 50); the optimum lands the first at 90
    /// (cost 10·1 = 10).
    #[test]
    fn an_early_landing_that_makes_room_is_found_and_stays_clean() {
        let text = "2 0\n0 50 100 200 1 1\n99999 10\n0 50 100 200 5 5\n10 99999\n";
        let instance = airland::parse(text, "two.txt", "two", 1).unwrap();
        let sequences = vec![vec![0, 1]];
        let timetable = crate::timetable::timetable_sequences(
            &instance,
            &sequences,
            crate::timetable::TimingPolicy::NotBeforeTarget,
        )
        .unwrap();
        assert_eq!(evaluate(&instance, &timetable.schedule).et_cost, Some(50.0));
        let better = retime_et_cost(&instance, &timetable).expect("cheaper times exist");
        let times: Vec<f64> = (0..2)
            .map(|f| better.schedule.slot_of(f).unwrap().time_s)
            .collect();
        assert!(
            (times[0] - 90.0).abs() < 1e-6 && (times[1] - 100.0).abs() < 1e-6,
            "{times:?}"
        );
        assert_eq!(evaluate(&instance, &better.schedule).et_cost, Some(10.0));
        assert!(check(&instance, &better.schedule).is_empty());
        // Already optimal times are left alone.
        assert!(retime_et_cost(&instance, &better).is_none());
    }

    /// The E/T cost of `times` (in sequence order).
    fn cost(instance: &Instance, sequence: &[usize], times: &[f64]) -> f64 {
        sequence
            .iter()
            .zip(times)
            .map(|(&f, &t)| {
                let flight = &instance.flights()[f];
                flight.cost.map_or(0.0, |c| {
                    c.early * (flight.target_s - t).max(0.0)
                        + c.late * (t - flight.target_s).max(0.0)
                })
            })
            .sum()
    }

    /// One runway of `n` planes with random windows, weights and separations (all equal, so
    /// triangular, or independent per pair).
    fn random_instance(n: usize, seed: u64, uniform: bool) -> Instance {
        use rand::Rng;
        let mut rng = crate::rng::seeded(seed);
        let sep = rng.random_range(0..90);
        let mut text = format!("{n} 0\n");
        for i in 0..n {
            let target = rng.random_range(200..800);
            let earliest = target - rng.random_range(0..120);
            let latest = target + 400 + rng.random_range(0..600) + 90 * n as i64;
            let (g, h) = (rng.random_range(1..10), rng.random_range(1..10));
            text += &format!("0 {earliest} {target} {latest} {g} {h}\n");
            let row: Vec<String> = (0..n)
                .map(|j| match (i == j, uniform) {
                    (true, _) => "99999".to_string(),
                    (false, true) => sep.to_string(),
                    (false, false) => rng.random_range(0..90).to_string(),
                })
                .collect();
            text += &(row.join(" ") + "\n");
        }
        airland::parse(&text, "random.txt", "random", 1).unwrap()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

        /// The linear program keeps every gap, with or without the chain's hint, at the same
        /// cost; the chain never costs more, and exactly as much where its times keep every
        /// gap, which they always do with uniform separations.
        #[test]
        fn the_chain_algorithm_matches_the_linear_program(
            n in 1usize..14, seed in proptest::prelude::any::<u64>(), uniform in proptest::prelude::any::<bool>()
        ) {
            let instance = random_instance(n, seed, uniform);
            let mut sequence: Vec<usize> = (0..n).collect();
            sequence.sort_by_key(|&f| ((instance.flights()[f].target_s as u64) ^ seed) % 97);
            let gaps: Vec<Vec<f64>> = (0..n)
                .map(|i| (0..n).map(|j| if i < j { gap(&instance, 0, sequence[i], sequence[j]) } else { 0.0 }).collect())
                .collect();
            let consecutive: Vec<f64> = (1..n).map(|j| gaps[j - 1][j]).collect();
            // A sequence whose windows cannot hold its gaps: the relaxation says so, and
            // then the program must too.
            let Some(chain) = chain_times(&instance, &sequence, &consecutive) else {
                proptest::prop_assert!(solve_lp(&instance, &sequence, &gaps, None).is_none());
                return Ok(());
            };
            let lp = solve_lp(&instance, &sequence, &gaps, Some(&chain)).unwrap();
            proptest::prop_assert!(keeps_every_gap(&lp, &gaps));
            let (a, b) = (cost(&instance, &sequence, &chain), cost(&instance, &sequence, &lp));
            // The chain solves a relaxation: never dearer, and equal where it keeps every gap.
            proptest::prop_assert!(a <= b + 1e-6, "chain {} vs lp {}", a, b);
            proptest::prop_assert!(!uniform || keeps_every_gap(&chain, &gaps));
            if keeps_every_gap(&chain, &gaps) {
                proptest::prop_assert!((a - b).abs() < 1e-6, "chain {} vs lp {}", a, b);
            }
            let cold = solve_lp(&instance, &sequence, &gaps, None).unwrap();
            proptest::prop_assert!((cost(&instance, &sequence, &cold) - b).abs() < 1e-6);
            // The chain is exactly the program of the consecutive gaps alone.
            let only_consecutive: Vec<Vec<f64>> = (0..n)
                .map(|i| (0..n).map(|j| if j == i + 1 { gaps[i][j] } else { 0.0 }).collect())
                .collect();
            let relaxed = solve_lp(&instance, &sequence, &only_consecutive, None).unwrap();
            let c = cost(&instance, &sequence, &relaxed);
            proptest::prop_assert!((a - c).abs() < 1e-6, "chain {} vs its program {}", a, c);
        }
    }
}
