//! Exact start times for fixed runway sequences under the OR-Library earliness/tardiness
//! cost. The timetabler times a sequence greedily ("never before target" for cost
//! objectives), which can never land a flight early to make room for a costlier one; most
//! airland optima need exactly that. With the sequences fixed, the best times are a linear
//! program: minimise Σ g·earliness + h·tardiness subject to every flight in [ready, due] and
//! every ordered pair on a runway at least its separation (and the leader's occupancy) apart.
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
    instance.frozen.is_empty()
        && instance.has_cost_weights()
        && (0..instance.runways.len()).all(|r| instance.dependent_runways(r).is_empty())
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
    let mut times: Vec<f64> = vec![f64::NAN; instance.flights.len()];
    for (runway, sequence) in schedule
        .sequences(instance.runways.len())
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
fn gap(instance: &Instance, runway: usize, a: usize, b: usize) -> f64 {
    let sep = instance
        .separation
        .required_gap(&instance.op_ref(a, runway), &instance.op_ref(b, runway))
        .unwrap_or(0.0);
    sep.max(instance.occupancy_s[a])
}

/// Optimal times of one runway's sequence, in sequence order.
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
    let mut lp = Problem::new(OptimizationDirection::Minimize);
    let mut t = Vec::with_capacity(m);
    for &f in sequence {
        let flight = &instance.flights[f];
        let cost = flight.cost?;
        let time = lp.add_var(0.0, (flight.ready_s, flight.due_s));
        let early = lp.add_var(cost.early, (0.0, f64::INFINITY));
        let late = lp.add_var(cost.late, (0.0, f64::INFINITY));
        // early ≥ target − t, late ≥ t − target.
        lp.add_constraint(
            [(time, 1.0), (early, 1.0)],
            ComparisonOp::Ge,
            flight.target_s,
        );
        lp.add_constraint(
            [(time, 1.0), (late, -1.0)],
            ComparisonOp::Le,
            flight.target_s,
        );
        t.push(time);
    }
    for j in 0..m {
        for i in 0..j {
            // Implied when some flight in between already forces at least this gap.
            let implied = (i + 1..j).any(|k| gaps[i][k] + gaps[k][j] >= gaps[i][j]);
            if gaps[i][j] > 0.0 && !implied {
                lp.add_constraint([(t[j], 1.0), (t[i], -1.0)], ComparisonOp::Ge, gaps[i][j]);
            }
        }
    }
    let solution = match lp.solve().ok()? {
        microlp::SolveOutcome::Solution(s) => s,
        microlp::SolveOutcome::Interrupted(_) => return None,
    };
    // Push forward in sequence order so every gap holds exactly.
    let mut times: Vec<f64> = Vec::with_capacity(m);
    for j in 0..m {
        let flight = &instance.flights[sequence[j]];
        let mut tj = solution[t[j]].max(flight.ready_s);
        for i in 0..j {
            tj = tj.max(times[i] + gaps[i][j]);
        }
        if tj > flight.due_s + 1e-6 {
            return None;
        }
        times.push(tj);
    }
    Some(times)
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
}
