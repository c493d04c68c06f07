//! The greedy composite dispatching rule. Repeatedly: take the runway that frees up first
//! (the later of its last start plus occupancy and the earliest ready time among the flights
//! it takes), score every unscheduled flight j that runway takes at that time t, with i the
//! runway's last operation,
//!
//! `η_j = w_j · exp(−max(d_j − t, 0)/(k1·s̄)) · exp(−s_ij/(k2·s̄)) · exp(−max(r_j − t, 0)/(k3·s̄))`,
//!
//! and place the best one on whichever runway gives it the earliest start. s̄ is the mean
//! same-runway separation of the instance, so the exponents are dimensionless; d_j is the
//! target or the due time (config `greedy.due_term`); w_j is the late-cost weight where the
//! instance has one, else 1. Scores are compared as logarithms so that no term underflows;
//! ties go to the earlier FCFS rank. A deadline guard (below) keeps the rule from pushing
//! another flight past a due time it could still meet.

use crate::model::{Instance, OpRef};
use crate::settings::{DueTerm, GreedyConfig};
use crate::timetable::{TIME_EPS, Timetable, TimetableBuilder, TimingPolicy};

/// Mean separation over all ordered pairs of distinct flights as if on one runway (1 s when
/// there are fewer than two flights or every gap is zero).
pub fn mean_separation(instance: &Instance) -> f64 {
    let n = instance.flights().len();
    let view = |i: usize| OpRef {
        runway: 0,
        ..instance.op_ref(i, 0)
    };
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..n {
        for j in 0..n {
            if i != j
                && let Some(g) = instance.separation().required_gap(&view(i), &view(j))
            {
                sum += g;
                count += 1;
            }
        }
    }
    if count == 0 || sum <= 0.0 {
        1.0
    } else {
        sum / count as f64
    }
}

pub fn greedy(instance: &Instance, config: &GreedyConfig, policy: TimingPolicy) -> Timetable {
    let n = instance.flights().len();
    let s_bar = mean_separation(instance);
    let mut fcfs_rank = vec![0usize; n];
    for (rank, &f) in instance.fcfs_order().iter().enumerate() {
        fcfs_rank[f] = rank;
    }
    let mut builder = TimetableBuilder::new(instance, policy);
    let mut left: Vec<usize> = (0..n).collect();
    while !left.is_empty() {
        // The runway that frees up first, among those taking some unscheduled flight.
        let free_at = |runway: usize| -> Option<f64> {
            let takes =
                |&&f: &&usize| instance.runways()[runway].takes(instance.flights()[f].operation);
            let earliest_ready = left
                .iter()
                .filter(takes)
                .map(|&f| instance.flights()[f].ready_s)
                .reduce(f64::min)?;
            Some(match builder.last_on(runway) {
                Some((_, start, occupancy)) => (start + occupancy).max(earliest_ready),
                None => earliest_ready,
            })
        };
        let (runway, t) = (0..instance.runways().len())
            .filter_map(|r| free_at(r).map(|t| (r, t)))
            .reduce(|a, b| if b.1 < a.1 { b } else { a })
            .expect("every unscheduled flight has a runway");
        let last = builder.last_on(runway).map(|(op, _, _)| op);
        let mut best: Option<(f64, usize, usize)> = None; // (log η, FCFS rank, index in `left`)
        for (k, &j) in left.iter().enumerate() {
            let f = &instance.flights()[j];
            if !instance.runways()[runway].takes(f.operation) {
                continue;
            }
            let d = match config.due_term {
                DueTerm::Target => f.target_s,
                DueTerm::Due => f.due_s,
            };
            let s_ij = last
                .and_then(|i| {
                    instance
                        .separation()
                        .required_gap(&i, &instance.op_ref(j, runway))
                })
                .unwrap_or(0.0);
            let w = f.cost.map_or(1.0, |c| c.late).max(1e-12);
            let log_eta = w.ln()
                - (d - t).max(0.0) / (config.k1 * s_bar)
                - s_ij / (config.k2 * s_bar)
                - (f.ready_s - t).max(0.0) / (config.k3 * s_bar);
            let better = match best {
                None => true,
                Some((b, rank, _)) => log_eta > b || (log_eta == b && fcfs_rank[j] < rank),
            };
            if better {
                best = Some((log_eta, fcfs_rank[j], k));
            }
        }
        let (_, _, k) = best.expect("the chosen runway takes an unscheduled flight");
        let k = deadline_guard(&builder, &left, k, &fcfs_rank);
        let flight = left.swap_remove(k);
        let placement = builder.best_runway(flight);
        builder.commit(flight, placement);
    }
    builder.finish()
}

/// The rule alone ignores hard due times. If placing the chosen flight would push another
/// unscheduled flight past a due time it could still meet, place that flight instead (the one
/// with the earliest due time, ties by FCFS rank). Returns an index into `left`.
fn deadline_guard(
    builder: &TimetableBuilder,
    left: &[usize],
    chosen: usize,
    fcfs_rank: &[usize],
) -> usize {
    let flights = &builder.instance().flights();
    let mut trial = builder.clone();
    trial.commit(left[chosen], builder.best_runway(left[chosen]));
    let meets =
        |b: &TimetableBuilder, f: usize| b.best_runway(f).time_s <= flights[f].due_s + TIME_EPS;
    left.iter()
        .enumerate()
        .filter(|&(k, &f)| k != chosen && meets(builder, f) && !meets(&trial, f))
        .min_by(|a, b| {
            flights[*a.1]
                .due_s
                .total_cmp(&flights[*b.1].due_s)
                .then(fcfs_rank[*a.1].cmp(&fcfs_rank[*b.1]))
        })
        .map_or(chosen, |(k, _)| k)
}
