//! Exact OR-Library earliness/tardiness cost (`et-cost`), where the cost of landing early
//! rules out the start-time-order search of the other objectives: an operation's best time
//! may be before the earliest it could go, to make room for a costlier one.
//!
//! The incumbent comes from the sequence search ([`crate::sequence_search`]). On one runway
//! the bound is dynamic programming over (flights landed, last flight), each state holding
//! the cheapest cost of its flights as a function of the last one's landing time. With
//! integer data the cheapest times of a fixed sequence are integers (the timing program's
//! constraints are differences: its matrix is totally unimodular), so the function is kept
//! on whole seconds. A state extends by any flight whose predecessors-by-window have landed:
//! its cost at each time plus the state's cheapest cost at least one gap earlier. Only the
//! last flight's gap is applied (earlier ones' too where separations are triangular), which
//! makes the program a relaxation: its optimum bounds the true one from below. Times (and
//! whole states) whose cost plus the lateness every remaining flight must then take (it lands
//! a gap after the last at least) reach the incumbent's are dropped; when no state survives
//! to the end nothing beats the incumbent, which is then proven optimal.
//!
//! Several runways: a zero-cost incumbent is optimal; otherwise no bound is computed yet
//! (the report says so).

use std::collections::HashMap;
use std::time::Instant;

use super::{ExactBudget, ExactReport, IMPROVEMENT, gap_percent};
use crate::model::{Instance, Schedule};
use crate::objectives::evaluate;
use crate::retime;
use crate::search::Budget;
use crate::timetable::Timetable;

/// Evaluations of the sequence search that finds the incumbent (airland1–8 reach their
/// optima within this on every runway count and seed tried).
const INCUMBENT_EVALUATIONS: u64 = 50_000;
/// Flights at most (the landed set is a bit mask).
const MAX_FLIGHTS: usize = 128;

/// Why et-cost cannot be handled for an instance.
pub(super) fn out_of_scope(instance: &Instance) -> Option<&'static str> {
    (!retime::applies(instance)).then_some(
        "et-cost needs cost weights on every flight, runways that do not constrain each other and nothing frozen",
    )
}

/// The best schedule the sequence search finds from `incumbent` and what is proven of it.
pub(super) fn et_cost(
    instance: &Instance,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
) -> (Option<Timetable>, ExactReport) {
    let started = Instant::now();
    let starts: Vec<&Schedule> = incumbent.into_iter().collect();
    let search_budget = Budget {
        evaluations: INCUMBENT_EVALUATIONS,
        wall: None,
    };
    let found = crate::sequence_search::search(instance, &starts, search_budget, 1)
        .map(|(timetable, _)| timetable)
        .into_iter()
        .chain(incumbent.map(|s| Timetable {
            schedule: s.clone(),
            late: Vec::new(),
        }))
        .filter(|t| t.is_feasible())
        .min_by(|a, b| cost(instance, &a.schedule).total_cmp(&cost(instance, &b.schedule)));
    let value = found.as_ref().map(|t| cost(instance, &t.schedule));
    let upper = value.unwrap_or(f64::INFINITY);
    let outcome = if upper <= IMPROVEMENT {
        Bound {
            lower: 0.0,
            nodes: 0,
            stopped_by: None,
        }
    } else if instance.runways().len() == 1 {
        match Grid::new(instance) {
            Some(grid) => grid.bound(upper, budget, started),
            None => Bound::unknown("fractional times"),
        }
    } else {
        Bound::unknown("runways")
    };
    let proven = outcome.stopped_by.is_none() && outcome.lower >= upper - IMPROVEMENT;
    let lower_bound = if proven { upper } else { outcome.lower };
    let stopped_by = match outcome.stopped_by {
        None if !proven => Some("relaxation"),
        why => why,
    };
    let report = ExactReport {
        objective: "et-cost",
        nodes: outcome.nodes,
        proven,
        value,
        lower_bound,
        gap_percent: value.map(|v| gap_percent(v, lower_bound, proven)),
        stopped_by,
        budget,
    };
    (found, report)
}

fn cost(instance: &Instance, schedule: &Schedule) -> f64 {
    evaluate(instance, schedule)
        .et_cost
        .unwrap_or(f64::INFINITY)
}

/// What the dynamic program proved: no schedule costs less than `lower` (unless it stopped).
struct Bound {
    lower: f64,
    nodes: u64,
    /// "nodes" or "time" when the budget ran out; "runways" or "fractional times" when no
    /// bound is computed for such instances (see [`ExactReport::stopped_by`]).
    stopped_by: Option<&'static str>,
}

impl Bound {
    fn unknown(why: &'static str) -> Bound {
        Bound {
            lower: 0.0,
            nodes: 0,
            stopped_by: Some(why),
        }
    }
}

/// One runway's data on whole seconds.
struct Grid<'a> {
    instance: &'a Instance,
    ready: Vec<i64>,
    target: Vec<i64>,
    due: Vec<i64>,
    /// `gap[i * n + j]`: leader i to follower j.
    gap: Vec<i64>,
    /// Flights that must land before each (the other order misses a due time).
    before: Vec<u128>,
}

/// A state's cost as a function of its last flight's time: `values[k]` at `first + k`
/// (infinite where no schedule of the state lands it then).
#[derive(Clone)]
struct Costs {
    first: i64,
    values: Vec<f64>,
}

impl<'a> Grid<'a> {
    fn new(instance: &'a Instance) -> Option<Grid<'a>> {
        let n = instance.flights().len();
        if n > MAX_FLIGHTS {
            return None;
        }
        let whole = |x: f64| (x.fract() == 0.0 && x.abs() < 1e15).then_some(x as i64);
        let flights = instance.flights();
        let ready = flights
            .iter()
            .map(|f| whole(f.ready_s))
            .collect::<Option<Vec<_>>>()?;
        let target = flights
            .iter()
            .map(|f| whole(f.target_s))
            .collect::<Option<Vec<_>>>()?;
        let due = flights
            .iter()
            .map(|f| whole(f.due_s))
            .collect::<Option<Vec<_>>>()?;
        let gap = (0..n * n)
            .map(|k| whole(retime::gap(instance, 0, k / n, k % n)))
            .collect::<Option<Vec<_>>>()?;
        let before = (0..n)
            .map(|j| {
                (0..n)
                    .filter(|&i| i != j && due[i] < ready[j] + gap[j * n + i])
                    .fold(0u128, |mask, i| mask | 1 << i)
            })
            .collect();
        Some(Grid {
            instance,
            ready,
            target,
            due,
            gap,
            before,
        })
    }

    fn own_cost(&self, flight: usize, t: i64) -> f64 {
        let weights = self.instance.flights()[flight]
            .cost
            .expect("in scope: every flight has weights");
        let d = (t - self.target[flight]) as f64;
        if d < 0.0 {
            -d * weights.early
        } else {
            d * weights.late
        }
    }

    /// Layer by layer (one more flight landed each), every state's costs below `upper`
    /// with the remaining flights' forced lateness; the cheapest complete state, or
    /// `upper` when none survives.
    fn bound(&self, upper: f64, budget: ExactBudget, started: Instant) -> Bound {
        let n = self.ready.len();
        let all: u128 = if n == 128 {
            u128::MAX
        } else {
            (1u128 << n) - 1
        };
        let mut layer: HashMap<(u128, usize), Costs> = HashMap::new();
        let mut nodes = 0u64;
        let start = Costs {
            first: i64::MIN / 4,
            values: vec![0.0],
        };
        for j in 0..n {
            if self.before[j] == 0 {
                nodes += 1;
                if let Some(costs) = self.extend(None, &start, j, 0, upper) {
                    merge(&mut layer, (1u128 << j, j), costs);
                }
            }
        }
        for _ in 1..n {
            let mut next: HashMap<(u128, usize), Costs> = HashMap::new();
            // A fixed order of the states: the bound must not depend on hashing.
            let mut states: Vec<_> = layer.into_iter().collect();
            states.sort_unstable_by_key(|(key, _)| *key);
            for ((landed, last), costs) in &states {
                let spent = budget.nodes.is_some_and(|limit| nodes >= limit)
                    || budget
                        .wall_ms
                        .is_some_and(|ms| started.elapsed().as_millis() >= u128::from(ms));
                if spent {
                    // Every schedule better than `upper` passes through one of this layer's
                    // states, and costs at least its cheapest.
                    let lower = states
                        .iter()
                        .flat_map(|(_, c)| c.values.iter().copied())
                        .fold(upper, f64::min);
                    let why = if budget.nodes.is_some_and(|limit| nodes >= limit) {
                        "nodes"
                    } else {
                        "time"
                    };
                    return Bound {
                        lower,
                        nodes,
                        stopped_by: Some(why),
                    };
                }
                let prefix_min = running_min(&costs.values);
                let reduced = Costs {
                    first: costs.first,
                    values: prefix_min,
                };
                let rest = all & !landed;
                for j in (0..n).filter(|&j| rest & 1 << j != 0) {
                    if self.before[j] & !landed != 0 {
                        continue;
                    }
                    nodes += 1;
                    let landed = landed | 1 << j;
                    if let Some(extended) = self.extend(Some(*last), &reduced, j, landed, upper) {
                        merge(&mut next, (landed, j), extended);
                    }
                }
            }
            layer = next;
        }
        let lower = layer
            .values()
            .flat_map(|c| c.values.iter().copied())
            .fold(upper, f64::min);
        Bound {
            lower,
            nodes,
            stopped_by: None,
        }
    }

    /// Flight `j` after `last` (None: first) whose state's running-minimum costs are
    /// `before`: j's costs at each time it may land, kept where they and the remaining
    /// flights' forced lateness stay below `upper`; None if no time does.
    fn extend(
        &self,
        last: Option<usize>,
        before: &Costs,
        j: usize,
        landed: u128,
        upper: f64,
    ) -> Option<Costs> {
        let n = self.ready.len();
        let gap = last.map_or(0, |l| self.gap[l * n + j]);
        let landed = landed | 1 << j;
        let remaining: Vec<usize> = (0..n).filter(|&k| landed & 1 << k == 0).collect();
        // Every remaining flight lands at least its gap after j, before its due time.
        let latest_for_rest = remaining
            .iter()
            .map(|&k| self.due[k] - self.gap[j * n + k])
            .min()
            .unwrap_or(i64::MAX);
        let lo = self.ready[j].max(before.first.saturating_add(gap));
        let hi = self.due[j].min(latest_for_rest);
        if lo > hi {
            return None;
        }
        // Forced lateness of the rest at time t: Σ late_k · (t + gap(j, k) − target_k)⁺,
        // swept upwards from lo by its slope.
        let mut kinks: Vec<(i64, f64)> = remaining
            .iter()
            .map(|&k| {
                let late = self.instance.flights()[k].cost.map_or(0.0, |c| c.late);
                (self.target[k] - self.gap[j * n + k], late)
            })
            .collect();
        kinks.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut rest = 0.0;
        let mut slope = 0.0;
        let mut next_kink = 0;
        while next_kink < kinks.len() && kinks[next_kink].0 <= lo {
            rest += kinks[next_kink].1 * (lo - kinks[next_kink].0) as f64;
            slope += kinks[next_kink].1;
            next_kink += 1;
        }
        let mut kept: Vec<f64> = Vec::new();
        let mut first = None;
        let last_index = before.values.len() as i64 - 1;
        for t in lo..=hi {
            if t > lo {
                rest += slope;
                while next_kink < kinks.len() && kinks[next_kink].0 <= t {
                    slope += kinks[next_kink].1;
                    next_kink += 1;
                }
            }
            let at = (t - gap - before.first).min(last_index);
            let value = self.own_cost(j, t) + before.values[at as usize];
            if value + rest < upper - IMPROVEMENT {
                if first.is_none() {
                    first = Some(t);
                }
                let offset = (t - first.expect("set")) as usize;
                kept.resize(offset, f64::INFINITY);
                kept.push(value);
            } else if t >= self.target[j] && t - gap - before.first >= last_index {
                // From here on j's own cost, the state's and the rest's only grow.
                break;
            }
        }
        first.map(|first| Costs {
            first,
            values: kept,
        })
    }
}

/// The running minimum of `values` from the left (the cheapest landing no later than each
/// time).
fn running_min(values: &[f64]) -> Vec<f64> {
    let mut best = f64::INFINITY;
    values
        .iter()
        .map(|&v| {
            best = best.min(v);
            best
        })
        .collect()
}

/// Pointwise minimum of a state's costs with `costs`.
fn merge(layer: &mut HashMap<(u128, usize), Costs>, key: (u128, usize), costs: Costs) {
    match layer.get_mut(&key) {
        None => {
            layer.insert(key, costs);
        }
        Some(old) => {
            let first = old.first.min(costs.first);
            let end =
                (old.first + old.values.len() as i64).max(costs.first + costs.values.len() as i64);
            let mut values = vec![f64::INFINITY; (end - first) as usize];
            for c in [&*old, &costs] {
                for (k, &v) in c.values.iter().enumerate() {
                    let slot = &mut values[(c.first - first) as usize + k];
                    *slot = slot.min(v);
                }
            }
            *old = Costs { first, values };
        }
    }
}
