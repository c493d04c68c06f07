//! A lower bound on the makespan from a time-indexed flow relaxation, for the windows the
//! branch and bound leaves open.
//!
//! Time runs on a grid of tenths of a second. Flights that the rules cannot tell apart as
//! leaders or followers (same operation, class, occupancy, usable runways) are one kind. Each
//! runway is a path through (kind, tick): an operation of kind `i` at tick `t` may be followed
//! by one of kind `j` from `t + gap(i, j)` on, the same-runway gap floored to the grid. Per
//! kind, the operations before each tick are at most the flights of that kind ready before it.
//! Flooring every start of a schedule to the grid keeps each gap at least its floor and each
//! start at least its ready time's floor, so a schedule of makespan `M` is such a set of paths
//! ending by `⌊10·M⌋`. If no set of paths (even fractional) ending by tick `C` holds every
//! flight, every schedule ends after `C`: the bound is `(C + 1) / 10`. Left out: rules between
//! runways, gaps between operations that are not consecutive, due times and which flight of a
//! kind is which.
//!
//! "Can every flight be placed by `C`?" is a linear program over the paths, solved by column
//! generation: the restricted master's dual is solved with `microlp`, each new column is a
//! runway's most profitable path under those duals (dynamic programming backwards over ticks),
//! and any duals give a Lagrangian upper bound on the flights the paths can hold — below the
//! flight count, `C` is proven too early. Its budget counts rounds (from the node budget), so
//! the bound is the same on any machine.

use std::time::Instant;

use microlp::{ComparisonOp, OptimizationDirection, Problem};

use crate::model::{Instance, Seconds};

use super::same_runway_gap;

/// Ticks per second of the grid (generated IAD times have one decimal).
const TICKS_PER_S: f64 = 10.0;
/// Kinds a runway may take beyond which the relaxation is not tried (its program grows with
/// their square).
const MAX_KINDS_PER_RUNWAY: usize = 16;
/// Ticks of one window beyond which it is not tried (a day is split into windows).
const MAX_TICKS: i64 = 100_000;
/// Numerical slack of the certificates.
const EPS: f64 = 1e-6;

/// What is known of one kind: its flights' ready ticks (sorted) and the rows of the master
/// that count its operations (`before`: operations at ticks before it are at most `limit`).
struct Kind {
    ready: Vec<i64>,
    rows: Vec<Row>,
}

struct Row {
    before: i64,
    limit: f64,
}

/// The instance on the grid.
struct Grid {
    kinds: Vec<Kind>,
    /// Per runway, the kinds it takes and the gaps between them in ticks
    /// (`gaps[a][b]`: kind `kinds[b]` after kind `kinds[a]`).
    runways: Vec<(Vec<usize>, Vec<Vec<i64>>)>,
    first_tick: i64,
    flights: usize,
    /// Column-generation rounds still allowed.
    rounds_left: u64,
}

/// The largest makespan bound the relaxation proves between `lower` (already proven) and
/// `value` (a schedule's makespan), or None where it does not apply (frozen operations,
/// separations per pair of flights, a gap under a tenth of a second, too many kinds or
/// ticks) or proves nothing above `lower`. When the bound reaches `value` the
/// schedule is optimal. It may use `rounds` of column generation in all (each prices every
/// runway once); a test cut short, or past `deadline` (live use), proves nothing.
pub fn makespan_bound(
    instance: &Instance,
    lower: Seconds,
    value: Seconds,
    rounds: u64,
    deadline: Option<Instant>,
) -> Option<f64> {
    if lower >= value - EPS || !lower.is_finite() {
        return None; // nothing left to prove, or nothing to start from
    }
    let mut grid = Grid::new(instance)?;
    grid.rounds_left = rounds;
    let top = (value * TICKS_PER_S - EPS).ceil() as i64 - 1;
    if top - grid.first_tick > MAX_TICKS {
        return None;
    }
    // The schedule is optimal when the tick before its end is too early.
    if !grid.holds_everyone_by(top, deadline) {
        return Some(value);
    }
    // The largest tick proven too early (at first assumed, harmlessly: a bound at or below
    // `lower` is not returned) and the smallest not proven so.
    let mut early = ((lower * TICKS_PER_S + EPS).floor() as i64 - 1).max(grid.first_tick - 1);
    let mut late = top;
    while late - early > 1 {
        let mid = early + (late - early) / 2;
        if grid.holds_everyone_by(mid, deadline) {
            late = mid;
        } else {
            early = mid;
        }
    }
    let bound = (early + 1) as f64 / TICKS_PER_S;
    (bound > lower + EPS).then_some(bound.min(value))
}

impl Grid {
    fn new(instance: &Instance) -> Option<Grid> {
        if !instance.frozen().is_empty() {
            return None;
        }
        // Kinds stand for their flights only where separations follow classes.
        if !matches!(
            instance.separation(),
            crate::model::SeparationModel::Wake { .. }
        ) {
            return None;
        }
        let flights = instance.flights();
        let mut keys: Vec<_> = Vec::new();
        let mut member: Vec<usize> = Vec::new(); // one flight of each kind
        let mut kinds: Vec<Kind> = Vec::new();
        for (f, flight) in flights.iter().enumerate() {
            let k = (
                flight.operation,
                flight.wake_class,
                instance.occupancy_s()[f].to_bits(),
                instance.runways_for(f).collect::<Vec<_>>(),
            );
            let id = keys.iter().position(|x| *x == k).unwrap_or_else(|| {
                keys.push(k);
                member.push(f);
                kinds.push(Kind {
                    ready: Vec::new(),
                    rows: Vec::new(),
                });
                kinds.len() - 1
            });
            kinds[id]
                .ready
                .push((flight.ready_s * TICKS_PER_S + EPS).floor() as i64);
        }
        for kind in &mut kinds {
            kind.ready.sort_unstable();
            let m = kind.ready.len();
            // Before the (i+1)-th ready tick at most i operations (where it differs from the
            // i-th: ties are implied by the earlier row), and at most all of them.
            for i in 1..m {
                if kind.ready[i] > kind.ready[i - 1] {
                    kind.rows.push(Row {
                        before: kind.ready[i],
                        limit: i as f64,
                    });
                }
            }
            kind.rows.push(Row {
                before: i64::MAX,
                limit: m as f64,
            });
        }
        let runways = (0..instance.runways().len())
            .map(|r| {
                let taken: Vec<usize> = (0..kinds.len())
                    .filter(|&k| keys[k].3.contains(&r))
                    .collect();
                let gaps: Vec<Vec<i64>> = taken
                    .iter()
                    .map(|&a| {
                        taken
                            .iter()
                            .map(|&b| {
                                let gap = same_runway_gap(instance, member[a], member[b], r);
                                (gap * TICKS_PER_S + EPS).floor() as i64
                            })
                            .collect()
                    })
                    .collect();
                (taken, gaps)
            })
            .collect::<Vec<_>>();
        // Paths run forward in time: two operations in one tick are beyond this model.
        if runways.iter().any(|(taken, gaps)| {
            taken.len() > MAX_KINDS_PER_RUNWAY || gaps.iter().flatten().any(|&g| g < 1)
        }) {
            return None;
        }
        let first_tick = kinds
            .iter()
            .filter_map(|k| k.ready.first())
            .min()
            .copied()?;
        Some(Grid {
            kinds,
            runways,
            first_tick,
            flights: flights.len(),
            rounds_left: 0,
        })
    }

    /// Whether the relaxation may place every flight by tick `end` (false: proven it cannot;
    /// true also when the column generation did not finish or the LP solver failed).
    fn holds_everyone_by(&mut self, end: i64, deadline: Option<Instant>) -> bool {
        self.too_early(end, deadline) != Some(true)
    }

    /// Some(true) when tick `end` is proven too early for every flight, Some(false) when the
    /// relaxation holds them all, None when the column generation did not finish.
    fn too_early(&mut self, end: i64, deadline: Option<Instant>) -> Option<bool> {
        let n = self.flights as f64;
        // The dual of the restricted master: a price per row (≥ 0) and per runway (≥ 0),
        // minimising the rows' limits times their prices plus the runways' prices, with every
        // column's price at least the operations it holds.
        let mut dual = Problem::new(OptimizationDirection::Minimize);
        let row_prices: Vec<Vec<microlp::Variable>> = self
            .kinds
            .iter()
            .map(|k| {
                k.rows
                    .iter()
                    .map(|row| dual.add_var(row.limit, (0.0, f64::INFINITY)))
                    .collect()
            })
            .collect();
        let runway_prices: Vec<microlp::Variable> = self
            .runways
            .iter()
            .map(|_| dual.add_var(1.0, (0.0, f64::INFINITY)))
            .collect();
        let mut prices: Vec<Vec<f64>> =
            self.kinds.iter().map(|k| vec![0.0; k.rows.len()]).collect();
        let mut runway_price = vec![0.0; self.runways.len()];
        let mut solution: Option<microlp::Solution> = None;
        loop {
            if self.rounds_left == 0 || deadline.is_some_and(|d| Instant::now() >= d) {
                return None;
            }
            self.rounds_left -= 1;
            // Lagrangian bound with these prices: what the rows allow plus each runway's best.
            let mut columns = Vec::new();
            let mut lagrangian: f64 = self
                .kinds
                .iter()
                .zip(&prices)
                .map(|(k, p)| k.rows.iter().zip(p).map(|(r, p)| r.limit * p).sum::<f64>())
                .sum();
            for (r, (taken, gaps)) in self.runways.iter().enumerate() {
                let Some((profit, path)) = self.best_path(taken, gaps, &prices, end) else {
                    continue;
                };
                lagrangian += profit.max(0.0);
                if profit > runway_price[r] + EPS {
                    columns.push((r, path));
                }
            }
            if lagrangian < n - EPS {
                return Some(true);
            }
            if columns.is_empty() {
                return Some(false); // the master's optimum holds every flight
            }
            for (r, path) in columns {
                let mut expr: Vec<(microlp::Variable, f64)> = vec![(runway_prices[r], 1.0)];
                for (k, kind) in self.kinds.iter().enumerate() {
                    for (i, row) in kind.rows.iter().enumerate() {
                        let count = path
                            .iter()
                            .filter(|&&(pk, t)| pk == k && t < row.before)
                            .count();
                        if count > 0 {
                            expr.push((row_prices[k][i], count as f64));
                        }
                    }
                }
                let held = path.len() as f64;
                solution = Some(match solution.take() {
                    None => {
                        dual.add_constraint(expr.as_slice(), ComparisonOp::Ge, held);
                        dual.solve().ok()?.into_solution().ok()?
                    }
                    Some(s) => s
                        .add_constraint(expr.as_slice(), ComparisonOp::Ge, held)
                        .ok()?
                        .into_solution()
                        .ok()?,
                });
            }
            let s = solution.as_ref()?;
            if s.objective() >= n - EPS {
                return Some(false); // the master already holds every flight
            }
            for (k, p) in prices.iter_mut().enumerate() {
                for (i, price) in p.iter_mut().enumerate() {
                    *price = s[row_prices[k][i]].max(0.0);
                }
            }
            for (r, price) in runway_price.iter_mut().enumerate() {
                *price = s[runway_prices[r]].max(0.0);
            }
        }
    }

    /// The most profitable path on one runway ending by tick `end`: each operation of kind
    /// `k` at tick `t` earns 1 less the prices of the rows of `k` that count it. Returns the
    /// profit and the path's (kind, tick) operations, or None when the runway takes no kind.
    fn best_path(
        &self,
        taken: &[usize],
        gaps: &[Vec<i64>],
        prices: &[Vec<f64>],
        end: i64,
    ) -> Option<(f64, Vec<(usize, i64)>)> {
        let start = self.first_tick;
        let len = (end - start + 1).max(0) as usize;
        if taken.is_empty() || len == 0 {
            return None;
        }
        // earn[a][t]: what an operation of kind taken[a] at tick start + t earns.
        let earn: Vec<Vec<f64>> = taken
            .iter()
            .map(|&k| {
                let kind = &self.kinds[k];
                // charged[j]: the prices of rows j.. (the rows still counting an operation
                // before their tick; rows are in ascending tick order).
                let mut charged = vec![0.0; kind.rows.len() + 1];
                for j in (0..kind.rows.len()).rev() {
                    charged[j] = charged[j + 1] + prices[k][j];
                }
                let mut j = 0;
                (0..len)
                    .map(|t| {
                        let tick = start + t as i64;
                        while j < kind.rows.len() && kind.rows[j].before <= tick {
                            j += 1;
                        }
                        if tick < kind.ready[0] {
                            f64::NEG_INFINITY // no flight of this kind is ready yet
                        } else {
                            1.0 - charged[j]
                        }
                    })
                    .collect()
            })
            .collect();
        // best[a][t]: the most a path starting with kind a at tick t earns; tail[a][t]: the
        // most over ticks from t on, and where.
        let kinds = taken.len();
        let mut best = vec![vec![f64::NEG_INFINITY; len]; kinds];
        let mut tail = vec![vec![(f64::NEG_INFINITY, usize::MAX); len + 1]; kinds];
        let mut next: Vec<Vec<Option<(usize, usize)>>> = vec![vec![None; len]; kinds];
        for t in (0..len).rev() {
            for a in 0..kinds {
                if earn[a][t] == f64::NEG_INFINITY {
                    continue;
                }
                let mut follow = (0.0, None);
                for b in 0..kinds {
                    let t2 = t + gaps[a][b] as usize;
                    if t2 < len && tail[b][t2].0 > follow.0 {
                        follow = (tail[b][t2].0, Some((b, tail[b][t2].1)));
                    }
                }
                best[a][t] = earn[a][t] + follow.0;
                next[a][t] = follow.1;
            }
            for a in 0..kinds {
                tail[a][t] = if best[a][t] > tail[a][t + 1].0 {
                    (best[a][t], t)
                } else {
                    tail[a][t + 1]
                };
            }
        }
        let (mut a, mut t) = (0..kinds)
            .map(|a| (a, tail[a][0].1))
            .filter(|&(_, t)| t != usize::MAX)
            .max_by(|x, y| best[x.0][x.1].total_cmp(&best[y.0][y.1]))?;
        let profit = best[a][t];
        let mut path = vec![(taken[a], start + t as i64)];
        while let Some((b, t2)) = next[a][t] {
            (a, t) = (b, t2);
            path.push((taken[a], start + t as i64));
        }
        Some((profit, path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{
        ClassSet, CrossRule, Flight, Operation, Runway, SeparationModel, WakeClass, WakeTables,
    };

    /// Departures on one runway; classes 0 ("H") and 1 ("L"): L after H 120 s, anything else
    /// 60 s. `flights` are (class, ready).
    fn departures(flights: &[(u8, f64)]) -> Instance {
        let departure_departure = vec![60.0, 120.0, 60.0, 60.0];
        let zero = vec![0.0; 4];
        let tables = WakeTables::new(
            2,
            [[zero.clone(), zero.clone()], [zero, departure_departure]],
        )
        .unwrap();
        let flights: Vec<Flight> = flights
            .iter()
            .enumerate()
            .map(|(i, &(class, ready))| Flight {
                id: format!("D{i}"),
                callsign: None,
                icao_type: None,
                operation: Operation::Departure,
                wake_class: WakeClass(class),
                system_arrival_s: ready,
                ready_s: ready,
                target_s: ready,
                due_s: ready + 3600.0,
                cost: None,
            })
            .collect();
        let n = flights.len();
        Instance::new(
            "flow".into(),
            ClassSet::new(vec!["H".into(), "L".into()]).unwrap(),
            vec![Runway {
                id: "R".into(),
                arrivals: false,
                departures: true,
            }],
            flights,
            Vec::new(),
            SeparationModel::Wake {
                tables,
                runways: 1,
                cross: vec![CrossRule::INDEPENDENT],
            },
            vec![30.0; n],
            None,
        )
        .unwrap()
    }

    #[test]
    fn a_queue_of_one_class_is_bounded_by_its_chain_of_gaps() {
        // Ready within the first second (on the grid's tenths): 0, 60, 120 is optimal.
        let instance = departures(&[(1, 0.0), (1, 0.35), (1, 0.7)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 120.0, 2_000, None),
            Some(120.0)
        );
        // A later ready time sets the end where the chain is shorter.
        let late = departures(&[(1, 0.0), (1, 0.0), (1, 300.25)]);
        assert_eq!(makespan_bound(&late, 0.0, 300.25, 2_000, None), Some(300.2));
    }

    #[test]
    fn the_paths_choose_the_cheaper_order_of_classes() {
        // H then L needs 120 s, L then H 60: the bound is the better order's, not the worse
        // schedule's, and it proves that order optimal.
        let instance = departures(&[(0, 0.0), (1, 0.0)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 120.0, 2_000, None),
            Some(60.0)
        );
        assert_eq!(
            makespan_bound(&instance, 0.0, 60.0, 2_000, None),
            Some(60.0)
        );
        // Nothing above what is already proven.
        assert_eq!(makespan_bound(&instance, 60.0, 120.0, 2_000, None), None);
    }

    #[test]
    fn ready_times_count_per_kind() {
        // Two H ready at 0 and two L ready at 200: H, H at 0 and 60 cannot both push L
        // later than 200 + 60 (H → L is 120 from 60: 180 < 200), so the end is 260.
        let instance = departures(&[(0, 0.0), (0, 0.0), (1, 200.0), (1, 200.0)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 400.0, 2_000, None),
            Some(260.0)
        );
    }
}
