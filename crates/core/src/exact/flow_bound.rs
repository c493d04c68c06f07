//! A lower bound on the makespan from a time-indexed flow relaxation, for the windows the
//! branch and bound leaves open.
//!
//! Time runs on a grid of tenths of a second. Flights that the rules cannot tell apart as
//! leaders or followers (same operation, class, occupancy, usable runways) are one kind. Each
//! runway is a path through (kind, tick) ([`super::flow_paths`]): an operation of kind `i` at
//! tick `t` may be followed by one of kind `j` from `t + gap(i, j)` on, the same-runway gap
//! floored to the grid, and where the gaps are not triangular (arrivals and departures on one
//! runway) by the gap from the operation before `i` too, up to a bucket of ticks. Per kind,
//! the operations before each tick are at most the flights of that kind ready before it.
//! Flooring every start of a schedule to the grid keeps each gap at least its floor and each
//! start at least its ready time's floor, so a schedule of makespan `M` is such a set of paths
//! ending by `⌊10·M⌋`. If no set of paths (even fractional) ending by tick `C` holds every
//! flight, every schedule ends after `C`: the bound is `(C + 1) / 10`. Left out: rules between
//! runways, gaps to operations three or more back, due times and which flight of a kind is
//! which.
//!
//! "Can every flight be placed by `C`?" is a linear program over the paths, solved by column
//! generation: the restricted master's dual is solved with `microlp`, each new column is a
//! runway's most profitable path under those duals (dynamic programming backwards over ticks),
//! and any duals give a Lagrangian upper bound on the flights the paths can hold — below the
//! flight count, `C` is proven too early. Each test's master starts from the columns of the
//! test before it that are paths of its own (ending by its tick, keeping its gaps): the gap
//! two back at the tick consecutive gaps held, the next tick of a bisection. Its budget
//! counts rounds (from the node budget), so the bound is the same on any machine.

use std::time::Instant;

use microlp::{ComparisonOp, OptimizationDirection, Problem};

use crate::model::{Instance, Seconds};

use super::flow_paths::{Gaps, RunwayPaths, Scratch};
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
    /// Per runway, its operations as paths with consecutive gaps only, and with the gap two
    /// back too.
    consecutive: Vec<RunwayPaths>,
    two_back: Vec<RunwayPaths>,
    scratch: Scratch,
    first_tick: i64,
    flights: usize,
    /// Column-generation rounds still allowed.
    rounds_left: u64,
    /// The columns of the last test's master, (runway, its path of (kind, tick)): the next
    /// test starts from those its paths allow (the gap two back at the tick where consecutive
    /// gaps held, the next tick of a bisection), not from nothing.
    carried: Vec<(usize, Vec<(usize, i64)>)>,
}

/// The largest makespan bound the relaxation proves between `lower` (already proven) and
/// `value` (a schedule's makespan), or None where it does not apply (frozen operations,
/// separations per pair of flights, a gap under a tenth of a second, too many kinds or
/// ticks) or proves nothing above `lower`. When the bound reaches `value` the
/// schedule is optimal. It may use `rounds` of column generation in all (each prices every
/// runway once; what it uses is taken off); a test cut short, or past `deadline` (live
/// use), proves nothing.
pub fn makespan_bound(
    instance: &Instance,
    lower: Seconds,
    value: Seconds,
    rounds: &mut u64,
    deadline: Option<Instant>,
) -> Option<f64> {
    if lower >= value - EPS || !lower.is_finite() {
        return None; // nothing left to prove, or nothing to start from
    }
    let mut grid = Grid::new(instance)?;
    grid.rounds_left = *rounds;
    let bound = grid.bound_between(lower, value, deadline);
    *rounds = grid.rounds_left;
    bound
}

/// Whether [`makespan_bound`] can take `instance` at all.
pub fn applies(instance: &Instance) -> bool {
    Grid::new(instance).is_some()
}

impl Grid {
    /// [`makespan_bound`] on this grid.
    fn bound_between(
        &mut self,
        lower: Seconds,
        value: Seconds,
        deadline: Option<Instant>,
    ) -> Option<f64> {
        let top = (value * TICKS_PER_S - EPS).ceil() as i64 - 1;
        if top - self.first_tick > MAX_TICKS {
            return None;
        }
        // With consecutive gaps (cheaper) first, then, where a runway's gaps are not
        // triangular, with the gap two back too.
        let orders: &[Gaps] = if self.two_back.iter().any(RunwayPaths::recalls) {
            &[Gaps::Consecutive, Gaps::TwoBack]
        } else {
            &[Gaps::Consecutive]
        };
        // The schedule is optimal when the tick before its end is too early (IAD scenario 3
        // seed 4 window 0 only with the gap two back).
        for &gaps in orders {
            if !self.holds_everyone_by(top, gaps, deadline) {
                return Some(value);
            }
        }
        // The largest tick proven too early (at first assumed, harmlessly: a bound at or below
        // `lower` is not returned): by halving with consecutive gaps, then climbing from
        // there with the gap two back, which proves a few ticks more where it proves any.
        let mut early = ((lower * TICKS_PER_S + EPS).floor() as i64 - 1).max(self.first_tick - 1);
        for &gaps in orders {
            let first_step = (gaps == Gaps::TwoBack).then_some(1);
            early = self.last_too_early(early, top, gaps, first_step, deadline);
        }
        let bound = (early + 1) as f64 / TICKS_PER_S;
        (bound > lower + EPS).then_some(bound.min(value))
    }

    /// The largest tick proven too early between `early` (proven) and `late` (not): from
    /// `early` up in steps doubling from `first_step` (halving from the start without one)
    /// until one holds, then halving in between.
    fn last_too_early(
        &mut self,
        mut early: i64,
        mut late: i64,
        gaps: Gaps,
        first_step: Option<i64>,
        deadline: Option<Instant>,
    ) -> i64 {
        let mut step = first_step.unwrap_or((late - early) / 2).max(1);
        while early + step < late {
            if self.holds_everyone_by(early + step, gaps, deadline) {
                late = early + step;
                break;
            }
            early += step;
            step *= 2;
        }
        while late - early > 1 {
            let mid = early + (late - early) / 2;
            if self.holds_everyone_by(mid, gaps, deadline) {
                late = mid;
            } else {
                early = mid;
            }
        }
        early
    }

    fn new(instance: &Instance) -> Option<Grid> {
        if !instance.nothing_fixed() {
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
        // What the rules see of a flight (operation, class, occupancy) and where it may go.
        let seen_as = super::kinds(instance, true);
        for (f, flight) in flights.iter().enumerate() {
            let k = (seen_as[f], instance.runways_for(f).collect::<Vec<_>>());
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
        let consecutive = (0..instance.runways().len())
            .map(|r| {
                let taken: Vec<usize> = (0..kinds.len())
                    .filter(|&k| keys[k].1.contains(&r))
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
                // Paths run forward in time: two operations in one tick are beyond this model.
                let fits =
                    taken.len() <= MAX_KINDS_PER_RUNWAY && gaps.iter().flatten().all(|&g| g >= 1);
                fits.then(|| {
                    let two_back = RunwayPaths::new(taken.clone(), &gaps, Gaps::TwoBack);
                    (RunwayPaths::new(taken, &gaps, Gaps::Consecutive), two_back)
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let (consecutive, two_back) = consecutive.into_iter().unzip();
        let first_tick = kinds
            .iter()
            .filter_map(|k| k.ready.first())
            .min()
            .copied()?;
        Some(Grid {
            kinds,
            consecutive,
            two_back,
            scratch: Scratch::default(),
            first_tick,
            flights: flights.len(),
            rounds_left: 0,
            carried: Vec::new(),
        })
    }

    /// Whether the relaxation may place every flight by tick `end` (false: proven it cannot;
    /// true also when the column generation did not finish or the LP solver failed).
    fn holds_everyone_by(&mut self, end: i64, gaps: Gaps, deadline: Option<Instant>) -> bool {
        self.too_early(end, gaps, deadline) != Some(true)
    }

    /// Some(true) when tick `end` is proven too early for every flight, Some(false) when the
    /// relaxation holds them all, None when the column generation did not finish.
    fn too_early(&mut self, end: i64, gaps: Gaps, deadline: Option<Instant>) -> Option<bool> {
        let paths = match gaps {
            Gaps::Consecutive => &self.consecutive,
            Gaps::TwoBack => &self.two_back,
        };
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
        let runway_prices: Vec<microlp::Variable> = paths
            .iter()
            .map(|_| dual.add_var(1.0, (0.0, f64::INFINITY)))
            .collect();
        let kinds = &self.kinds;
        // A column's constraint: its runway's price and its rows' prices cover what it holds.
        let constraint = |r: usize, path: &[(usize, i64)]| {
            let mut expr: Vec<(microlp::Variable, f64)> = vec![(runway_prices[r], 1.0)];
            for (k, kind) in kinds.iter().enumerate() {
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
            expr
        };
        let mut master: Vec<(usize, Vec<(usize, i64)>)> = std::mem::take(&mut self.carried);
        master.retain(|(r, path)| {
            path.last().is_some_and(|&(_, t)| t <= end) && paths[*r].allows(path)
        });
        for (r, path) in &master {
            dual.add_constraint(
                constraint(*r, path).as_slice(),
                ComparisonOp::Ge,
                path.len() as f64,
            );
        }
        let mut solution: Option<microlp::Solution> = None;
        if !master.is_empty() {
            solution = Some(dual.solve().ok()?.into_solution().ok()?);
        }
        let mut prices: Vec<Vec<f64>> =
            self.kinds.iter().map(|k| vec![0.0; k.rows.len()]).collect();
        let mut runway_price = vec![0.0; paths.len()];
        let answer = loop {
            if let Some(s) = &solution {
                for (k, p) in prices.iter_mut().enumerate() {
                    for (i, price) in p.iter_mut().enumerate() {
                        *price = s[row_prices[k][i]].max(0.0);
                    }
                }
                for (r, price) in runway_price.iter_mut().enumerate() {
                    *price = s[runway_prices[r]].max(0.0);
                }
                if s.objective() >= n - EPS {
                    break Some(false); // the master already holds every flight
                }
            }
            if self.rounds_left == 0 || deadline.is_some_and(|d| Instant::now() >= d) {
                break None;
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
            let earn = self.earnings(&prices, end);
            for (r, runway) in paths.iter().enumerate() {
                let earn: Vec<&[f64]> = runway.taken.iter().map(|&k| earn[k].as_slice()).collect();
                let Some((profit, path)) = runway.best_path(&earn, &mut self.scratch) else {
                    continue;
                };
                lagrangian += profit.max(0.0);
                if profit > runway_price[r] + EPS {
                    let start = self.first_tick;
                    let path: Vec<(usize, i64)> = path
                        .into_iter()
                        .map(|(a, t)| (runway.taken[a], start + t as i64))
                        .collect();
                    columns.push((r, path));
                }
            }
            if lagrangian < n - EPS {
                break Some(true);
            }
            if columns.is_empty() {
                break Some(false); // the master's optimum holds every flight
            }
            for (r, path) in columns {
                let expr = constraint(r, &path);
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
                master.push((r, path));
            }
        };
        self.carried = master;
        answer
    }

    /// Per kind, what an operation of it at each tick from the first to `end` earns: 1 less
    /// the prices of the rows that count it, −∞ before any flight of the kind is ready.
    fn earnings(&self, prices: &[Vec<f64>], end: i64) -> Vec<Vec<f64>> {
        let start = self.first_tick;
        let len = (end - start + 1).max(0) as usize;
        self.kinds
            .iter()
            .zip(prices)
            .map(|(kind, prices)| {
                // charged[j]: the prices of rows j.. (the rows still counting an operation
                // before their tick; rows are in ascending tick order).
                let mut charged = vec![0.0; kind.rows.len() + 1];
                for j in (0..kind.rows.len()).rev() {
                    charged[j] = charged[j + 1] + prices[j];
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
            .collect()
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
        let flights: Vec<_> = flights
            .iter()
            .map(|&(class, ready)| (Operation::Departure, class, ready))
            .collect();
        one_runway(
            [[zero.clone(), zero.clone()], [zero, departure_departure]],
            false,
            &flights,
        )
    }

    /// `flights` (operation, class 0 "H" or 1 "L", ready) on one runway with `tables`
    /// (arrival and departure leaders, then followers; leader-major), taking arrivals too
    /// if `mixed`.
    fn one_runway(
        tables: [[Vec<f64>; 2]; 2],
        mixed: bool,
        flights: &[(Operation, u8, f64)],
    ) -> Instance {
        let tables = WakeTables::new(2, tables).unwrap();
        let flights: Vec<Flight> = flights
            .iter()
            .enumerate()
            .map(|(i, &(operation, class, ready))| Flight {
                id: format!("F{i}"),
                callsign: None,
                icao_type: None,
                operation,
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
                arrivals: mixed,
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
    fn a_gap_two_operations_back_counts_where_the_gaps_are_not_triangular() {
        // IAD's numbers on a mixed runway: L departs 120 s after an H departure, but an L
        // arrival 65 s after the H and the L departure 40 s after it would be only 105 s. The
        // optimum is the L arrival at 0, the L departure at 50, the H at 110; with
        // consecutive gaps alone the relaxation would take H, arrival, L at 0, 65, 105.
        let arrival_arrival = vec![96.0, 196.0, 60.0, 82.0];
        let arrival_departure = vec![75.0, 75.0, 40.0, 40.0];
        let departure_arrival = vec![50.0, 65.0, 50.0, 65.0];
        let departure_departure = vec![90.0, 120.0, 60.0, 60.0];
        let (arrival, departure) = (Operation::Arrival, Operation::Departure);
        let instance = one_runway(
            [
                [arrival_arrival, arrival_departure],
                [departure_arrival, departure_departure],
            ],
            true,
            &[(departure, 0, 0.0), (arrival, 1, 0.0), (departure, 1, 50.0)],
        );
        assert_eq!(
            makespan_bound(&instance, 0.0, 120.0, &mut 2_000, None),
            Some(110.0)
        );
        assert_eq!(
            makespan_bound(&instance, 0.0, 110.0, &mut 2_000, None),
            Some(110.0)
        );
    }

    #[test]
    fn a_queue_of_one_class_is_bounded_by_its_chain_of_gaps() {
        // Ready within the first second (on the grid's tenths): 0, 60, 120 is optimal.
        let instance = departures(&[(1, 0.0), (1, 0.35), (1, 0.7)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 120.0, &mut 2_000, None),
            Some(120.0)
        );
        // A later ready time sets the end where the chain is shorter.
        let late = departures(&[(1, 0.0), (1, 0.0), (1, 300.25)]);
        assert_eq!(
            makespan_bound(&late, 0.0, 300.25, &mut 2_000, None),
            Some(300.2)
        );
    }

    #[test]
    fn the_paths_choose_the_cheaper_order_of_classes() {
        // H then L needs 120 s, L then H 60: the bound is the better order's, not the worse
        // schedule's, and it proves that order optimal.
        let instance = departures(&[(0, 0.0), (1, 0.0)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 120.0, &mut 2_000, None),
            Some(60.0)
        );
        assert_eq!(
            makespan_bound(&instance, 0.0, 60.0, &mut 2_000, None),
            Some(60.0)
        );
        // Nothing above what is already proven.
        assert_eq!(
            makespan_bound(&instance, 60.0, 120.0, &mut 2_000, None),
            None
        );
    }

    #[test]
    fn ready_times_count_per_kind() {
        // Two H ready at 0 and two L ready at 200: H, H at 0 and 60 cannot both push L
        // later than 200 + 60 (H → L is 120 from 60: 180 < 200), so the end is 260.
        let instance = departures(&[(0, 0.0), (0, 0.0), (1, 200.0), (1, 200.0)]);
        assert_eq!(
            makespan_bound(&instance, 0.0, 400.0, &mut 2_000, None),
            Some(260.0)
        );
    }
}
