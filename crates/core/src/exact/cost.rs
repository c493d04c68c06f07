//! Exact OR-Library earliness/tardiness cost (`et-cost`), where the cost of landing early
//! rules out the start-time-order search of the other objectives: an operation's best time
//! may be before the earliest it could go, to make room for a costlier one.
//!
//! The incumbent comes from the sequence search ([`crate::sequence_search`]). On one runway
//! the bound is dynamic programming over (flights landed, last flight, what the landings
//! before the last still ask of the flights to come), each state holding the cheapest cost of
//! its flights as a function of the last one's landing time. With integer data the cheapest
//! times of a fixed sequence are integers (the timing program's constraints are differences:
//! its matrix is totally unimodular), so the function is kept on whole seconds. A state
//! extends by any flight whose predecessors-by-window have landed: its cost at each time plus
//! the state's cheapest cost at least one gap earlier. Where separations are not triangular
//! (airland8) a landing before the last can bind a later flight more than the last does, so
//! the state carries, per flight still to land, the earliest that such landings allow it
//! (past what it could not land before anyway: every landing after the last one is at least
//! the last one's narrowest gap after it). A flight landing within that reach of the last
//! makes one state per whole second after it, each with what it passes on; later landings
//! pass nothing on and share the cheapest cost before. Of two states of the same flights and
//! last flight, one asking no more than the other makes the other's times where it costs no
//! less useless. The program is exact; times (and whole states) whose cost plus the lateness
//! every remaining flight must then take (it lands a gap after the last at least) reach the
//! incumbent's are dropped; when no state survives to the end nothing beats the incumbent,
//! which is then proven optimal. A state that survives is a cheaper schedule: the program runs
//! again keeping its layers and rebuilds it from the last landing back (each kept cost is what
//! one state before it passes on), checks it and returns it, proven. Only where the layers
//! would hold more than [`MAX_KEPT_VALUES`] costs is it not rebuilt (`stopped_by` "not
//! rebuilt", its cost the bound).
//!
//! Several identical runways: a best-first search gives each flight, in target order, a
//! runway; a node's bound adds up the one-runway program of each runway's flights so far and
//! a bound on the flights not yet given one (blocks of consecutive flights at their optimum
//! on all the runways). One runway: what the flights still to land must cost is bounded the
//! same way, by blocks of consecutive flights at their one-runway optimum. Both rest on one
//! fact: a schedule restricted to part of its flights is a schedule of that part (every gap
//! among them kept), so the optima of disjoint parts add up to at most the whole's.

use std::collections::HashMap;
use std::time::Instant;

use super::{ExactBudget, ExactReport, IMPROVEMENT, gap_percent};
use crate::checker::check;
use crate::model::{Instance, Schedule, Slot};
use crate::objectives::evaluate;
use crate::retime;
use crate::search::Budget;
use crate::timetable::Timetable;

/// Evaluations of the sequence search that finds the incumbent on up to
/// [`SMALL_INSTANCE`] flights. It only prunes there: where it is not optimal the program
/// rebuilds the cheaper schedule it ends on. (airland1–8 reach their optima within 2 000 on
/// every runway count tried.)
const INCUMBENT_EVALUATIONS: u64 = 5_000;
/// Flights up to which [`INCUMBENT_EVALUATIONS`] suffice. On larger instances the program
/// over all flights rarely closes (or cannot run: more than [`MAX_FLIGHTS`]), so the
/// incumbent is the answer and the bound from blocks around its deviations proves it only
/// where it is optimal: it gets [`LARGE_INCUMBENT_EVALUATIONS`] (airland9 on 2 runways:
/// 452.92 at 5 000 evaluations, the optimum 444.10 at 150 000).
const SMALL_INSTANCE: usize = 64;
/// Evaluations of the incumbent's search on larger instances: what the large-instance
/// bench gives the deterministic optimizer (2–6 s on 100–500 planes). With 2 000 per flight,
/// airland10 on 2 runways stayed at 1155.90 and airland12 on 3 at 228.38, above the bounds
/// (1143.70, 221.97) that prove the optimum this finds.
const LARGE_INCUMBENT_EVALUATIONS: u64 = 1_000_000;
/// Flights in the blocks whose one-runway optima bound what the flights still to land cost.
const FLOOR_BLOCK: usize = 4;
/// Flights in the blocks whose optima bound the flights not yet given a runway.
const TAIL_BLOCK: usize = 4;
/// Costs the program keeps at most to rebuild a schedule from (8 bytes each).
const MAX_KEPT_VALUES: usize = 20_000_000;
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
    searched_and_proven(instance, incumbent, budget, Blocks::AroundDeviations)
}

/// Whether a proof also bounds the cost by blocks around the incumbent's deviating flights
/// (see [`bound_around_deviations`]); not for those blocks themselves.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Blocks {
    AroundDeviations,
    Off,
}

/// [`et_cost`], with or without the bound from blocks.
fn searched_and_proven(
    instance: &Instance,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
    blocks: Blocks,
) -> (Option<Timetable>, ExactReport) {
    let starts: Vec<&Schedule> = incumbent.into_iter().collect();
    let n = instance.flights().len();
    let search_budget = Budget {
        evaluations: if n <= SMALL_INSTANCE {
            INCUMBENT_EVALUATIONS
        } else {
            LARGE_INCUMBENT_EVALUATIONS
        },
        wall: None,
    };
    let found = crate::sequence_search::search(
        instance,
        crate::sequence_search::Goal::EtCost,
        &starts,
        search_budget,
        1,
    )
    .map(|(timetable, _)| timetable)
    .into_iter()
    .chain(incumbent.map(|s| Timetable {
        schedule: s.clone(),
        late: Vec::new(),
    }))
    .filter(|t| t.is_feasible())
    .min_by(|a, b| cost(instance, &a.schedule).total_cmp(&cost(instance, &b.schedule)));
    let (report, cheaper) = proof(instance, found.as_ref(), budget, blocks);
    (cheaper.or(found), report)
}

/// What the bound proves of `found` (the best schedule known, keeping every due time), under
/// `budget`; and the cheaper schedule the program ends on where `found` is not optimal,
/// rebuilt and checked (the report is then of it).
pub fn et_cost_proof(
    instance: &Instance,
    found: Option<&Timetable>,
    budget: ExactBudget,
) -> (ExactReport, Option<Timetable>) {
    proof(instance, found, budget, Blocks::AroundDeviations)
}

/// [`et_cost_proof`], with or without the bound from blocks around the deviations: it runs
/// first, on [`BLOCK_SHARE`] of the nodes (all of them beyond [`MAX_FLIGHTS`]), and where it
/// does not reach the incumbent the program runs on what is left and the larger bound counts.
fn proof(
    instance: &Instance,
    found: Option<&Timetable>,
    budget: ExactBudget,
    blocks: Blocks,
) -> (ExactReport, Option<Timetable>) {
    let started = Instant::now();
    let value = found.map(|t| cost(instance, &t.schedule));
    let upper = value.unwrap_or(f64::INFINITY);
    let (around, around_nodes) = match found {
        Some(found) if blocks == Blocks::AroundDeviations && upper > IMPROVEMENT => {
            // All of it where the program over all flights cannot run.
            let share = ExactBudget {
                nodes: budget.nodes.map(|nodes| {
                    if instance.flights().len() > MAX_FLIGHTS {
                        nodes
                    } else {
                        nodes / BLOCK_SHARE.1 * BLOCK_SHARE.0
                    }
                }),
                ..budget
            };
            bound_around_deviations(instance, &found.schedule, upper, share)
        }
        _ => (0.0, 0),
    };
    let (outcome, rebuilt) = if upper <= IMPROVEMENT {
        let proven = Bound {
            cheaper: None,
            lower: 0.0,
            nodes: 0,
            stopped_by: None,
        };
        (proven, None)
    } else if around >= upper - IMPROVEMENT {
        let proven = Bound {
            cheaper: None,
            lower: around,
            nodes: around_nodes,
            stopped_by: None,
        };
        (proven, None)
    } else {
        let mut meter = Meter {
            nodes: around_nodes,
            budget,
            started,
        };
        let runways = instance.runways().len();
        match Grid::new(instance).map(|grid| grid.with_block_floors(&mut meter)) {
            Err(why) => (Bound::unknown(why), None),
            Ok(grid) => {
                let bound = if runways == 1 {
                    let (lower, complete) = grid.bound_of(grid.all(), upper, &mut meter);
                    Bound {
                        cheaper: (complete && lower < upper - IMPROVEMENT)
                            .then(|| vec![(grid.all(), lower)]),
                        lower,
                        nodes: meter.nodes,
                        stopped_by: if complete { None } else { meter.spent() },
                    }
                } else if !identical_runways(instance) {
                    Bound::unknown("runways")
                } else {
                    grid.bound_on_runways(runways, upper, &mut meter)
                };
                // A cheaper schedule than the incumbent, rebuilt and checked.
                let rebuilt = bound
                    .cheaper
                    .as_ref()
                    .and_then(|parts| grid.schedule_of(parts))
                    .filter(|s| {
                        check(instance, s).is_empty() && cost(instance, s) < upper - IMPROVEMENT
                    })
                    .map(|schedule| Timetable {
                        schedule,
                        late: Vec::new(),
                    });
                (bound, rebuilt)
            }
        }
    };
    let outcome = Bound {
        lower: outcome.lower.max(around),
        nodes: outcome.nodes.max(around_nodes),
        ..outcome
    };
    let value = rebuilt
        .as_ref()
        .map_or(value, |t| Some(cost(instance, &t.schedule)));
    let upper = value.unwrap_or(f64::INFINITY);
    let proven = outcome.stopped_by.is_none() && outcome.lower >= upper - IMPROVEMENT;
    let lower_bound = if proven { upper } else { outcome.lower };
    let stopped_by = match outcome.stopped_by {
        None if !proven => Some("not rebuilt"),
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
    (report, rebuilt)
}

/// Flights either side of a deviating one (in target order) that its block starts with.
const BLOCK_MARGIN: usize = 2;
/// The part of the node budget (numerator, denominator) the blocks around the deviations may
/// use up to [`MAX_FLIGHTS`] flights. Where they do not prove the incumbent they stop well
/// short of it (airland1–8 and generated 100–128 planes: the same proofs and node counts at a
/// quarter), and airland8 on one runway needs 349 477 nodes for its proof: three quarters of
/// the deterministic optimizer's 500 000 hold them, a quarter did not.
const BLOCK_SHARE: (u64, u64) = (3, 4);
/// Flights added on either side of a block whose bound is below the incumbent's cost of
/// its flights, one step after the other while the sum stays below the incumbent's.
const BLOCK_GROWTH: [usize; 3] = [2, 4, 8];

/// A lower bound from blocks around the flights `found` lands off target: the flights
/// within [`BLOCK_MARGIN`] of one in target order, merged where blocks meet, each block's
/// optimum alone (or its proven bound), summed. A schedule restricted to some flights is a
/// schedule of them, so disjoint blocks' optima add up to at most the whole's. A block
/// whose bound stays below what `found` costs on its flights grows by [`BLOCK_GROWTH`] on
/// either side, taking in the blocks it meets, and replaces them where its bound is larger.
/// Where an incumbent's costs lie in clusters (the OR-Library's 100–500-plane files on 2–4
/// runways), blocks of 5–20 flights reach it: proofs the program over all flights cannot
/// give (more than 128 flights) or gives only with many more nodes. Blocks of more than
/// 128 flights are not solved. Returns the bound and the nodes spent (at most the budget's).
fn bound_around_deviations(
    instance: &Instance,
    found: &Schedule,
    upper: f64,
    budget: ExactBudget,
) -> (f64, u64) {
    let flights = instance.flights();
    let n = flights.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        flights[a]
            .target_s
            .total_cmp(&flights[b].target_s)
            .then(a.cmp(&b))
    });
    let mut time = vec![f64::NAN; n];
    for slot in &found.slots {
        time[slot.flight] = slot.time_s;
    }
    let started = Instant::now();
    let mut nodes = 0_u64;
    // The block of flights `order[lo..hi]`: its bound and what `found` costs on it.
    // Set once a block shows the program cannot run on these data (times off whole seconds,
    // runways that differ): every block would.
    let mut out_of_scope = false;
    let mut solve = |lo: usize, hi: usize| -> Option<Block> {
        let left = ExactBudget {
            nodes: budget.nodes.map(|limit| limit.saturating_sub(nodes)),
            wall_ms: budget.wall_ms.map(|ms| {
                ms.saturating_sub(u64::try_from(started.elapsed().as_millis()).unwrap_or(ms))
            }),
        };
        if out_of_scope || hi - lo > MAX_FLIGHTS || left.nodes == Some(0) || left.wall_ms == Some(0)
        {
            return None;
        }
        let members = &order[lo..hi];
        let block = instance
            .subset(members, format!("{} block", instance.name()))
            .ok()?;
        let restricted = restricted_to(found, members);
        let (_, report) = searched_and_proven(&block, Some(&restricted), left, Blocks::Off);
        nodes += report.nodes;
        out_of_scope = matches!(report.stopped_by, Some("fractional times" | "runways"));
        Some(Block {
            lo,
            hi,
            lower: report.lower_bound,
            part: cost(&block, &restricted),
        })
    };
    let mut spans: Vec<(usize, usize)> = Vec::new();
    for rank in 0..n {
        if (time[order[rank]] - flights[order[rank]].target_s).abs() <= 1e-9 {
            continue;
        }
        let (lo, hi) = (
            rank.saturating_sub(BLOCK_MARGIN),
            (rank + BLOCK_MARGIN + 1).min(n),
        );
        match spans.last_mut() {
            Some(last) if lo <= last.1 => last.1 = hi,
            _ => spans.push((lo, hi)),
        }
    }
    if spans == [(0, n)] {
        return (0.0, 0); // the whole instance: the program over all flights does that
    }
    // Blocks not solved bound nothing (0).
    let mut blocks: Vec<Block> = spans
        .iter()
        .map(|&(lo, hi)| {
            solve(lo, hi).unwrap_or(Block {
                lo,
                hi,
                lower: 0.0,
                part: f64::INFINITY,
            })
        })
        .collect();
    let total = |blocks: &[Block]| blocks.iter().map(|b| b.lower).sum::<f64>();
    for growth in BLOCK_GROWTH {
        let mut k = 0;
        while k < blocks.len() && total(&blocks) < upper - IMPROVEMENT {
            if blocks[k].lower >= blocks[k].part - IMPROVEMENT {
                k += 1;
                continue;
            }
            let (lo, hi) = (
                blocks[k].lo.saturating_sub(growth),
                (blocks[k].hi + growth).min(n),
            );
            // The blocks it meets, merged into it.
            let first = blocks.iter().position(|b| b.hi >= lo).unwrap_or(k);
            let last = blocks.iter().rposition(|b| b.lo <= hi).unwrap_or(k);
            let (lo, hi) = (lo.min(blocks[first].lo), hi.max(blocks[last].hi));
            let replaced: f64 = blocks[first..=last].iter().map(|b| b.lower).sum();
            match solve(lo, hi) {
                Some(grown) if grown.lower > replaced + IMPROVEMENT => {
                    blocks.splice(first..=last, std::iter::once(grown));
                    k = first + 1;
                }
                _ => k += 1,
            }
        }
    }
    (total(&blocks), nodes)
}

/// A block of consecutive flights in target order (`lo..hi`): a lower bound on its
/// optimum alone and what the incumbent costs on its flights.
struct Block {
    lo: usize,
    hi: usize,
    lower: f64,
    part: f64,
}

/// `schedule`'s slots of `members`, renumbered as their positions in it (the flights of
/// [`Instance::subset`]), with positions again counted per runway by time.
fn restricted_to(schedule: &Schedule, members: &[usize]) -> Schedule {
    let mut slots: Vec<Slot> = schedule
        .slots
        .iter()
        .filter_map(|slot| {
            let flight = members.iter().position(|&f| f == slot.flight)?;
            Some(Slot { flight, ..*slot })
        })
        .collect();
    slots.sort_by(|a, b| {
        (a.runway, a.time_s, a.position)
            .partial_cmp(&(b.runway, b.time_s, b.position))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut position = 0;
    for k in 0..slots.len() {
        position = if k > 0 && slots[k - 1].runway == slots[k].runway {
            position + 1
        } else {
            0
        };
        slots[k].position = position;
    }
    slots.sort_by_key(|s| s.flight);
    Schedule { slots }
}

/// Whether every runway takes every flight with the same gaps (the runways are then
/// interchangeable).
fn identical_runways(instance: &Instance) -> bool {
    let n = instance.flights().len();
    (0..n).all(|f| instance.runways_for(f).count() == instance.runways().len())
        && (1..instance.runways().len()).all(|r| {
            (0..n * n).all(|k| {
                retime::gap(instance, r, k / n, k % n) == retime::gap(instance, 0, k / n, k % n)
            })
        })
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
    /// "nodes" or "time" when the budget ran out; "runways", "fractional times" or "flights"
    /// when no bound is computed for such instances (see [`ExactReport::stopped_by`]).
    stopped_by: Option<&'static str>,
    /// Where the program ends on a schedule cheaper than the incumbent: the flights of each
    /// runway, with what their schedule costs (to rebuild it from).
    cheaper: Option<Vec<(u128, f64)>>,
}

impl Bound {
    fn unknown(why: &'static str) -> Bound {
        Bound {
            cheaper: None,
            lower: 0.0,
            nodes: 0,
            stopped_by: Some(why),
        }
    }
}

/// Nodes expanded against the budget.
struct Meter {
    nodes: u64,
    budget: ExactBudget,
    started: Instant,
}

impl Meter {
    /// A meter that never runs out (rebuilding what a metered program found).
    fn unlimited() -> Meter {
        Meter {
            nodes: 0,
            budget: ExactBudget {
                nodes: None,
                wall_ms: None,
            },
            started: Instant::now(),
        }
    }

    fn spent(&self) -> Option<&'static str> {
        if self.budget.nodes.is_some_and(|limit| self.nodes >= limit) {
            Some("nodes")
        } else if self
            .budget
            .wall_ms
            .is_some_and(|ms| self.started.elapsed().as_millis() >= u128::from(ms))
        {
            Some("time")
        } else {
            None
        }
    }
}

/// The runways' data on whole seconds (they are identical).
struct Grid<'a> {
    instance: &'a Instance,
    ready: Vec<i64>,
    target: Vec<i64>,
    due: Vec<i64>,
    /// `gap[i * n + j]`: leader i to follower j.
    gap: Vec<i64>,
    /// Flights that must land before each (the other order misses a due time).
    before: Vec<u128>,
    /// Whether every gap is at most the sum of the two around any third flight: then only
    /// the last landing constrains the next one, and states carry no history.
    triangular: bool,
    /// Blocks of flights consecutive in target order, with the one-runway optimum of each
    /// part of each (by the part's bits among the block's members): see [`Grid::floor_of`].
    blocks: Vec<(Vec<usize>, Vec<f64>)>,
}

/// A state of the program: the flights landed, the last of them, and what the landings
/// before the last still ask of flights to come (see [`Pending`]).
type Key = (u128, usize, Pending);
/// Flights still to land that an earlier landing than the last binds beyond what every
/// landing after the last is anyway, by flight: the earliest each may land, in seconds
/// after the last. Empty where separations are triangular (the last's gap implies the rest).
type Pending = Vec<(u8, i64)>;

/// What the flights still to land after one ask of it.
struct Rest {
    /// The latest it may land: their due times less its gap to them.
    latest: i64,
    /// Where each starts to be late if it lands its gap after it: `(time, lateness cost per
    /// second)` ascending.
    kinks: Vec<(i64, f64)>,
    /// What they cost at least on their own ([`Grid::floor_of`]).
    floor: f64,
}

/// What [`Grid::program`] found: the cheapest complete state (or the cheapest of the layer
/// it stopped at, and `complete` false), and its layers when kept.
struct Program {
    value: f64,
    complete: bool,
    layers: Vec<Vec<(Key, Costs)>>,
}

/// How far after the state's last landing the next one lands: exactly, or at least.
#[derive(Debug, Clone, Copy)]
enum Link {
    Exactly(i64),
    AtLeast(i64),
}

/// A state's cost as a function of its last flight's time: `values[k]` at `first + k`
/// (infinite where no schedule of the state lands it then).
#[derive(Clone)]
struct Costs {
    first: i64,
    values: Vec<f64>,
}

impl<'a> Grid<'a> {
    /// The grid of `instance`, or why there is none ("fractional times", "flights": more
    /// than the landed-set mask holds).
    fn new(instance: &'a Instance) -> Result<Grid<'a>, &'static str> {
        let n = instance.flights().len();
        if n > MAX_FLIGHTS {
            return Err("flights");
        }
        Self::on_whole_seconds(instance).ok_or("fractional times")
    }

    fn on_whole_seconds(instance: &'a Instance) -> Option<Grid<'a>> {
        let n = instance.flights().len();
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
        let triangular = (0..n).all(|i| {
            (0..n).filter(|&j| j != i).all(|j| {
                (0..n)
                    .filter(|&k| k != i && k != j)
                    .all(|k| gap[i * n + k] <= gap[i * n + j] + gap[j * n + k])
            })
        });
        Some(Grid {
            instance,
            ready,
            target,
            due,
            gap,
            before,
            triangular,
            blocks: Vec::new(),
        })
    }

    /// Computes the blocks of [`Grid::floor_of`] (left without where the budget runs out).
    fn with_block_floors(mut self, meter: &mut Meter) -> Grid<'a> {
        let mut order: Vec<usize> = (0..self.ready.len()).collect();
        order.sort_by_key(|&f| (self.target[f], f));
        let mut blocks = Vec::new();
        for members in order.chunks(FLOOR_BLOCK) {
            let mut optima = vec![0.0; 1 << members.len()];
            for (part, optimum) in optima.iter_mut().enumerate().skip(1) {
                let set = members
                    .iter()
                    .enumerate()
                    .filter(|&(b, _)| part & 1 << b != 0)
                    .fold(0u128, |set, (_, &f)| set | 1 << f);
                let (value, complete) = self.bound_of(set, f64::INFINITY, meter);
                if !complete {
                    return self;
                }
                *optimum = value;
            }
            blocks.push((members.to_vec(), optima));
        }
        self.blocks = blocks;
        self
    }

    /// A lower bound on what the flights of `set` cost on one runway: the sum over blocks of
    /// flights consecutive in target order of the optimum of their flights in `set`. A
    /// schedule of a set restricted to part of it is a schedule of that part (every gap among
    /// them kept), so the costs of disjoint parts add up to at most the whole's.
    fn floor_of(&self, set: u128) -> f64 {
        self.blocks
            .iter()
            .map(|(members, optima)| {
                let part = members
                    .iter()
                    .enumerate()
                    .filter(|&(_, &f)| set & 1 << f != 0)
                    .fold(0usize, |part, (b, _)| part | 1 << b);
                optima[part]
            })
            .sum()
    }

    fn all(&self) -> u128 {
        let n = self.ready.len();
        if n == 128 {
            u128::MAX
        } else {
            (1u128 << n) - 1
        }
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

    /// Layer by layer (one more flight landed each), every state's costs below `upper` with
    /// the remaining flights' forced lateness, for the flights of `subset` alone: the
    /// cheapest complete state, or `upper` when none survives (nothing of `subset` costs
    /// less). When the meter runs out, the cheapest state of the layer (every schedule
    /// cheaper than `upper` passes through one) and false.
    fn bound_of(&self, subset: u128, upper: f64, meter: &mut Meter) -> (f64, bool) {
        let program = self.program(subset, upper, meter, false);
        (program.value, program.complete)
    }

    /// The cheapest schedule of the flights of `subset` on one runway if it costs less than
    /// `upper` (with its cost: `(flight, time)` in landing order), or None when none does or
    /// the meter runs out.
    fn optimum_of(
        &self,
        subset: u128,
        upper: f64,
        meter: &mut Meter,
    ) -> Option<(f64, Vec<(usize, i64)>)> {
        let program = self.program(subset, upper, meter, true);
        if !program.complete || program.value >= upper - IMPROVEMENT {
            return None;
        }
        Some((program.value, self.rebuilt(subset, &program.layers, upper)?))
    }

    /// The schedule of `parts` (per runway, its flights and what their cheapest schedule
    /// costs), each runway's rebuilt by the program; None where one holds more states than
    /// are kept ([`MAX_KEPT_VALUES`]).
    fn schedule_of(&self, parts: &[(u128, f64)]) -> Option<Schedule> {
        let mut meter = Meter::unlimited();
        let mut slots = Vec::with_capacity(self.ready.len());
        for (runway, &(set, optimum)) in parts.iter().enumerate() {
            if set == 0 {
                continue;
            }
            let (_, landings) = self.optimum_of(set, optimum + 1.0, &mut meter)?;
            slots.extend(
                landings
                    .into_iter()
                    .enumerate()
                    .map(|(position, (flight, t))| Slot {
                        flight,
                        runway,
                        position,
                        time_s: t as f64,
                    }),
            );
        }
        slots.sort_by_key(|s| s.flight);
        Some(Schedule { slots })
    }

    /// The program of [`Self::bound_of`], keeping every layer when `keep` (to rebuild the
    /// cheapest schedule from; it stops incomplete past [`MAX_KEPT_VALUES`]).
    fn program(&self, subset: u128, upper: f64, meter: &mut Meter, keep: bool) -> Program {
        let n = self.ready.len();
        let members: Vec<usize> = (0..n).filter(|&j| subset & 1 << j != 0).collect();
        let mut layer: HashMap<Key, Costs> = HashMap::new();
        for &j in &members {
            if self.before[j] & subset == 0 {
                meter.nodes += 1;
                if let Some((key, costs, _)) = self.first_landing(subset, j, upper) {
                    merge(&mut layer, key, costs);
                }
            }
        }
        let mut layers: Vec<Vec<(Key, Costs)>> = Vec::new();
        let mut kept = 0usize;
        let cheapest = |states: &[(Key, Costs)]| {
            states
                .iter()
                .flat_map(|(_, c)| c.values.iter().copied())
                .fold(upper, f64::min)
        };
        for depth in 0..members.len() {
            // A fixed order of the states: the bound must not depend on hashing.
            let mut states: Vec<_> = layer.into_iter().collect();
            states.sort_unstable_by(|(a, _), (b, _)| a.cmp(b));
            if !self.triangular {
                drop_dominated(&mut states);
            }
            if depth + 1 == members.len() || meter.spent().is_some() {
                let value = cheapest(&states);
                let complete = depth + 1 == members.len();
                if keep {
                    layers.push(states);
                }
                return Program {
                    value,
                    complete,
                    layers,
                };
            }
            let mut next: HashMap<Key, Costs> = HashMap::new();
            for (key, costs) in &states {
                let reduced = costs.running_min();
                for &j in &members {
                    let landings = self.landings(subset, (key, costs), &reduced, j, upper, meter);
                    for (key, costs, _) in landings {
                        merge(&mut next, key, costs);
                    }
                }
            }
            if keep {
                kept += states.iter().map(|(_, c)| c.values.len()).sum::<usize>();
                if kept > MAX_KEPT_VALUES {
                    return Program {
                        value: upper,
                        complete: false,
                        layers: Vec::new(),
                    };
                }
                layers.push(states);
            }
            layer = next;
        }
        Program {
            value: upper,
            complete: true,
            layers,
        }
    }

    /// The state of `j` landing first, with its costs (below `upper`).
    fn first_landing(&self, subset: u128, j: usize, upper: f64) -> Option<(Key, Costs, Link)> {
        let start = Costs {
            first: i64::MIN / 4,
            values: vec![0.0],
        };
        let rest = self.rest_after(j, subset, 1 << j);
        let costs = self.extend(&start, 0, false, j, &rest, upper)?;
        Some(((1u128 << j, j, Vec::new()), costs, Link::AtLeast(0)))
    }

    /// The states of `j` landing after the state `key` whose costs are `costs` (and their
    /// running minimum `reduced`, computed once per state), with their costs (below `upper`)
    /// and how far after its last landing j lands; none where j may not land next.
    fn landings(
        &self,
        subset: u128,
        (key, costs): (&Key, &Costs),
        reduced: &Costs,
        j: usize,
        upper: f64,
        meter: &mut Meter,
    ) -> Vec<(Key, Costs, Link)> {
        let n = self.ready.len();
        let (landed, last, pending) = key;
        let mut out = Vec::new();
        if landed & 1 << j != 0 || self.before[j] & subset & !landed != 0 {
            return out;
        }
        meter.nodes += 1;
        let landed = landed | 1 << j;
        let rest_after = self.rest_after(j, subset, landed);
        // j lands at least `gap` after the last, to keep every gap binding it.
        let gap = pending
            .binary_search_by_key(&(j as u8), |e| e.0)
            .map_or(0, |at| pending[at].1)
            .max(self.gap[*last * n + j]);
        // What the last and the landings before it ask of each flight still to come, from
        // the last's time; landed `shift` after the last, j passes on what exceeds its own
        // narrowest gap to them (every later landing is at least that after j). From
        // `unbound` on nothing does, and only the cheapest cost up to that long before
        // matters.
        let rest = subset & !landed;
        let narrowest = (0..n)
            .filter(|&k| rest & 1 << k != 0)
            .map(|k| self.gap[j * n + k])
            .min()
            .unwrap_or(0);
        let asks: Vec<(u8, i64)> = if self.triangular {
            Vec::new()
        } else {
            let mut earlier = pending.iter().peekable();
            (0..n)
                .filter(|&k| rest & 1 << k != 0)
                .filter_map(|k| {
                    while earlier.next_if(|e| (e.0 as usize) < k).is_some() {}
                    let before = earlier.next_if(|e| e.0 as usize == k).map_or(0, |e| e.1);
                    let ask = before.max(self.gap[*last * n + k]);
                    (ask > narrowest + gap).then_some((k as u8, ask))
                })
                .collect()
        };
        let unbound = asks.iter().map(|e| e.1 - narrowest).fold(gap, i64::max);
        for shift in gap..unbound {
            meter.nodes += 1; // one node per extension, as below
            let passed: Pending = asks
                .iter()
                .filter(|e| e.1 - shift > narrowest)
                .map(|&(k, ask)| (k, ask - shift))
                .collect();
            if let Some(extended) = self.extend(costs, shift, true, j, &rest_after, upper) {
                out.push(((landed, j, passed), extended, Link::Exactly(shift)));
            }
        }
        if let Some(extended) = self.extend(reduced, unbound, false, j, &rest_after, upper) {
            out.push(((landed, j, Vec::new()), extended, Link::AtLeast(unbound)));
        }
        out
    }

    /// The cheapest complete schedule of the program's `layers` (kept by
    /// [`Self::program`] for `subset` under `upper`), from the last landing back: each
    /// state's cost at its time is what one state before it passes on, recomputed (None if
    /// some is not, which would be a defect).
    fn rebuilt(
        &self,
        subset: u128,
        layers: &[Vec<(Key, Costs)>],
        upper: f64,
    ) -> Option<Vec<(usize, i64)>> {
        let at = |costs: &Costs, t: i64| {
            usize::try_from(t - costs.first)
                .ok()
                .and_then(|k| costs.values.get(k).copied())
                .unwrap_or(f64::INFINITY)
        };
        let last_layer = layers.last()?;
        let (mut key, mut t, mut value) = last_layer
            .iter()
            .flat_map(|(key, costs)| {
                costs
                    .values
                    .iter()
                    .enumerate()
                    .map(move |(k, &v)| (key, costs.first + k as i64, v))
            })
            .min_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(b.0)).then(a.1.cmp(&b.1)))
            .map(|(key, t, v)| (key.clone(), t, v))?;
        let mut landings = vec![(key.1, t)];
        let mut spare = Meter::unlimited();
        for layer in layers[..layers.len() - 1].iter().rev() {
            let j = key.1;
            let before = key.0 & !(1 << j);
            let mut found = None;
            for (earlier, costs) in layer.iter().filter(|(k, _)| k.0 == before) {
                let reduced = costs.running_min();
                for (next, extended, link) in
                    self.landings(subset, (earlier, costs), &reduced, j, upper, &mut spare)
                {
                    if next != key || at(&extended, t) > value {
                        continue;
                    }
                    // The landing before: exactly `shift` earlier, or the cheapest at least
                    // `unbound` earlier (the latest of equal ones).
                    let passes_on = |s: i64| at(costs, s) + self.own_cost(j, t) <= value;
                    let time = match link {
                        Link::Exactly(shift) => Some(t - shift).filter(|&s| passes_on(s)),
                        Link::AtLeast(unbound) => {
                            (costs.first..=t - unbound).rev().find(|&s| passes_on(s))
                        }
                    };
                    if let Some(time) = time {
                        found = Some((earlier.clone(), time, at(costs, time)));
                        break;
                    }
                }
                if found.is_some() {
                    break;
                }
            }
            // Every kept cost comes from a state before; None would be a defect, reported by
            // the caller as a schedule not rebuilt rather than a panic.
            (key, t, value) = found?;
            landings.push((key.1, t));
        }
        landings.reverse();
        Some(landings)
    }

    /// Several identical runways: best-first search over the runway of each flight in
    /// target order ([`Self::partition_bound`]), the flights not yet given a runway bounded
    /// by blocks of consecutive ones ([`Self::tail_bounds`]).
    fn bound_on_runways(&self, runways: usize, upper: f64, meter: &mut Meter) -> Bound {
        let n = self.ready.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&f| (self.target[f], f));
        let tail = self.tail_bounds(&order, runways, meter);
        self.partition_bound(&order, runways, upper, &tail, meter)
    }

    /// For each k, a lower bound on the cost of the flights `order[k..]` alone on `runways`
    /// runways: the costliest split of them into blocks of at most [`TAIL_BLOCK`] consecutive
    /// flights, each at its proven optimum. A schedule of a set restricted to part of it is a
    /// schedule of that part (every gap among them kept), so the costs of disjoint parts add
    /// up to at most the whole's.
    fn tail_bounds(&self, order: &[usize], runways: usize, meter: &mut Meter) -> Vec<f64> {
        let n = order.len();
        let mut tail = vec![0.0; n + 1];
        let none = vec![0.0; TAIL_BLOCK + 1];
        for k in (0..n).rev() {
            for end in k + 1..=n.min(k + TAIL_BLOCK) {
                let block = &order[k..end];
                let optimum = self.partition_bound(block, runways, f64::INFINITY, &none, meter);
                if optimum.stopped_by.is_some() {
                    return vec![0.0; n + 1]; // out of budget: no tail bound
                }
                tail[k] = f64::max(tail[k], optimum.lower + tail[end]);
            }
        }
        tail
    }

    /// Best-first search over the runway of each flight of `order`, in that order. A node's
    /// bound is the sum over runways of [`Self::bound_of`] the flights given to it so far
    /// (leaving the others out can only help, and the runways do not constrain each other)
    /// plus `tail[k]` for the flights from the k-th on not yet given one; a new runway is
    /// opened only in index order (they are interchangeable). When the cheapest open node
    /// reaches `upper`, nothing beats it.
    fn partition_bound(
        &self,
        order: &[usize],
        runways: usize,
        upper: f64,
        tail: &[f64],
        meter: &mut Meter,
    ) -> Bound {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let n = order.len();
        // Each subset's bound, with whether it is its optimum (else "at least": cut off).
        let mut known: HashMap<u128, (f64, bool)> = HashMap::new();
        let mut subset_bound = |grid: &Grid, set: u128, cutoff: f64, meter: &mut Meter| {
            if let Some(&(value, exact)) = known.get(&set) {
                if exact || value >= cutoff {
                    return value;
                }
            }
            let (value, complete) = grid.bound_of(set, cutoff, meter);
            if complete {
                known.insert(set, (value, value < cutoff));
            }
            value
        };
        // Open nodes: (bound, flights placed, serial) — the cheapest first, the deepest on
        // ties, then the oldest — and their runway sets and per-runway bounds by serial.
        let key = |bound: f64| Reverse(bound.max(0.0).to_bits());
        let mut nodes: Vec<(Vec<u128>, Vec<f64>)> = vec![(vec![0; runways], vec![0.0; runways])];
        let mut open = BinaryHeap::new();
        open.push((key(tail[0]), 0usize, Reverse(0usize)));
        while let Some((Reverse(bits), placed, Reverse(serial))) = open.pop() {
            let bound = f64::from_bits(bits);
            if bound >= upper - IMPROVEMENT {
                break;
            }
            if placed == n {
                // A partition cheaper than the incumbent: the optimum.
                let (sets, parts) = std::mem::take(&mut nodes[serial]);
                return Bound {
                    cheaper: Some(sets.into_iter().zip(parts).collect()),
                    lower: bound,
                    nodes: meter.nodes,
                    stopped_by: None,
                };
            }
            if let Some(why) = meter.spent() {
                return Bound {
                    cheaper: None,
                    lower: bound,
                    nodes: meter.nodes,
                    stopped_by: Some(why),
                };
            }
            let (sets, parts) = std::mem::take(&mut nodes[serial]);
            let flight = order[placed];
            let first_empty = sets.iter().position(|&s| s == 0).unwrap_or(runways);
            for r in 0..runways.min(first_empty + 1) {
                let others: f64 = parts
                    .iter()
                    .enumerate()
                    .filter(|&(q, _)| q != r)
                    .map(|(_, p)| p)
                    .sum();
                let set = sets[r] | 1 << flight;
                let rest = tail[placed + 1];
                let part = subset_bound(self, set, upper - others - rest, meter);
                // The parent's bound holds below it too: a program cut short by the budget
                // must not report less than was proven already.
                let child = (others + part + rest).max(bound);
                if child < upper - IMPROVEMENT {
                    let (mut sets, mut parts) = (sets.clone(), parts.clone());
                    sets[r] = set;
                    parts[r] = part;
                    open.push((key(child), placed + 1, Reverse(nodes.len())));
                    nodes.push((sets, parts));
                }
            }
        }
        Bound {
            cheaper: None,
            lower: upper,
            nodes: meter.nodes,
            stopped_by: None,
        }
    }

    /// What the flights of `subset` not yet `landed` ask of `j` landing before all of them.
    fn rest_after(&self, j: usize, subset: u128, landed: u128) -> Rest {
        let n = self.ready.len();
        let remaining = (0..n).filter(|&k| subset & !landed & 1 << k != 0);
        // Every remaining flight lands at least its gap after j, before its due time.
        let latest = remaining
            .clone()
            .map(|k| self.due[k] - self.gap[j * n + k])
            .min()
            .unwrap_or(i64::MAX);
        let mut kinks: Vec<(i64, f64)> = remaining
            .map(|k| {
                let late = self.instance.flights()[k].cost.map_or(0.0, |c| c.late);
                (self.target[k] - self.gap[j * n + k], late)
            })
            .collect();
        kinks.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let floor = self.floor_of(subset & !landed);
        Rest {
            latest,
            kinks,
            floor,
        }
    }

    /// Flight `j` after a state whose costs are `before`, making the flights `landed` of
    /// `subset`: j's costs at each time it may land, kept where they and what the remaining
    /// flights must cost stay below `upper`; None if no time does. j lands `gap` after the
    /// state's last landing `exactly`, or at least `gap` after it (then `before` is a running
    /// minimum: the cheapest landing no later than each time).
    fn extend(
        &self,
        before: &Costs,
        gap: i64,
        exactly: bool,
        j: usize,
        rest_after: &Rest,
        upper: f64,
    ) -> Option<Costs> {
        let lo = self.ready[j].max(before.first.saturating_add(gap));
        let hi = self.due[j].min(rest_after.latest);
        if lo > hi {
            return None;
        }
        // Forced lateness of the rest at time t: Σ late_k · (t + gap(j, k) − target_k)⁺,
        // swept upwards from lo by its slope.
        let kinks = &rest_after.kinks;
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
            let at = t - gap - before.first;
            if exactly && at > last_index {
                break; // the state has no landing that long before
            }
            let value = self.own_cost(j, t) + before.values[at.min(last_index) as usize];
            if value + rest.max(rest_after.floor) < upper - IMPROVEMENT {
                if first.is_none() {
                    first = Some(t);
                }
                let offset = (t - first.expect("set")) as usize;
                kept.resize(offset, f64::INFINITY);
                kept.push(value);
            } else if !exactly && t >= self.target[j] && at >= last_index {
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

impl Costs {
    /// The cheapest landing no later than each time.
    fn running_min(&self) -> Costs {
        Costs {
            first: self.first,
            values: running_min(&self.values),
        }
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

/// Of states of the same flights and last flight (adjacent in `states`), one asking no more
/// of the flights to come than another makes that one's times where it costs no less
/// useless; states left with none are dropped.
fn drop_dominated(states: &mut Vec<(Key, Costs)>) {
    let asks_no_more = |a: &Pending, b: &Pending| {
        a.iter().all(|&(k, ask)| {
            b.binary_search_by_key(&k, |e| e.0)
                .is_ok_and(|at| b[at].1 >= ask)
        })
    };
    let mut start = 0;
    while start < states.len() {
        let (landed, last) = (states[start].0.0, states[start].0.1);
        let end = start
            + states[start..]
                .iter()
                .take_while(|(key, _)| key.0 == landed && key.1 == last)
                .count();
        for b in start..end {
            for a in start..end {
                if a == b || !asks_no_more(&states[a].0.2, &states[b].0.2) {
                    continue;
                }
                // Equal asks are one state (merged), so this never drops both of two.
                let (weaker, stronger) = if a < b {
                    let (x, y) = states.split_at_mut(b);
                    (&x[a].1, &mut y[0].1)
                } else {
                    let (x, y) = states.split_at_mut(a);
                    (&y[0].1, &mut x[b].1)
                };
                for (k, value) in stronger.values.iter_mut().enumerate() {
                    let at = stronger.first + k as i64 - weaker.first;
                    if (0..weaker.values.len() as i64).contains(&at)
                        && weaker.values[at as usize] <= *value
                    {
                        *value = f64::INFINITY;
                    }
                }
            }
        }
        start = end;
    }
    states.retain(|(_, costs)| costs.values.iter().any(|v| v.is_finite()));
}

/// Pointwise minimum of a state's costs with `costs`.
fn merge(layer: &mut HashMap<Key, Costs>, key: Key, costs: Costs) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::airland;

    /// A small instance from `seed`: with triangular separations (a_i + b_j), or with each
    /// pair's gap drawn on its own (rarely triangular: a landing before the last often
    /// binds) and targets close enough for the gaps to matter.
    fn generated(n: usize, seed: u64, runways: usize, triangular: bool) -> Instance {
        generated_over(n, seed, runways, triangular, 0)
    }

    /// [`generated`] with the k-th flight's target `spacing · k` later.
    fn generated_over(
        n: usize,
        seed: u64,
        runways: usize,
        triangular: bool,
        spacing: u64,
    ) -> Instance {
        let mut x = seed | 1;
        let mut next = |m: u64| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 33) % m
        };
        let (a, b): (Vec<u64>, Vec<u64>) = (0..n).map(|_| (next(30), next(30))).unzip();
        let spread = if triangular { 200 } else { 40 };
        let mut text = format!("{n} 0\n");
        for (i, leader) in a.iter().enumerate() {
            let target = 100 + spacing * i as u64 + next(spread);
            text += &format!(
                "0 {} {target} {} {} {}\n",
                target - next(60),
                target + 300,
                1 + next(9),
                1 + next(9)
            );
            let row: Vec<String> = (0..n)
                .map(|j| match (i == j, triangular) {
                    (true, _) => "99999".into(),
                    (false, true) => (leader + b[j]).to_string(),
                    (false, false) => (1 + next(40)).to_string(),
                })
                .collect();
            text += &(row.join(" ") + "\n");
        }
        airland::parse(&text, "t.txt", "t", runways).expect("parses")
    }

    /// The cheapest schedule over every order and runway choice, each timed exactly.
    fn brute_force(instance: &Instance, runways: usize) -> f64 {
        let n = instance.flights().len();
        let mut best = f64::INFINITY;
        let mut order: Vec<usize> = (0..n).collect();
        permutations(&mut order, 0, &mut |order| {
            for choice in 0..runways.pow(n as u32) {
                let mut total = 0.0;
                for r in 0..runways {
                    let run: Vec<usize> = order
                        .iter()
                        .copied()
                        .filter(|&f| choice / runways.pow(f as u32) % runways == r)
                        .collect();
                    let gaps: Vec<Vec<f64>> = run
                        .iter()
                        .map(|&a| {
                            run.iter()
                                .map(|&b| retime::gap(instance, r, a, b))
                                .collect()
                        })
                        .collect();
                    total += match retime::exact_times(instance, &run, &gaps) {
                        Some(times) => run
                            .iter()
                            .zip(&times)
                            .map(|(&f, &t)| {
                                let flight = &instance.flights()[f];
                                let w = flight.cost.unwrap();
                                w.early * (flight.target_s - t).max(0.0)
                                    + w.late * (t - flight.target_s).max(0.0)
                            })
                            .sum(),
                        None => f64::INFINITY,
                    };
                }
                best = best.min(total);
            }
        });
        best
    }

    fn permutations(v: &mut Vec<usize>, k: usize, visit: &mut impl FnMut(&[usize])) {
        if k == v.len() {
            visit(v);
            return;
        }
        for i in k..v.len() {
            v.swap(k, i);
            permutations(v, k + 1, visit);
            v.swap(k, i);
        }
    }

    /// The bound of one runway, or of `runways`, with no incumbent to cut by.
    fn unbounded_program(instance: &Instance, runways: usize) -> f64 {
        let grid = Grid::new(instance).expect("whole seconds");
        let mut meter = Meter::unlimited();
        if runways == 1 {
            grid.bound_of(grid.all(), f64::INFINITY, &mut meter).0
        } else {
            grid.bound_on_runways(runways, f64::INFINITY, &mut meter)
                .lower
        }
    }

    /// With no incumbent to cut by, the bounds of one and of two runways are the optimum
    /// itself: never above it, and not below either.
    #[test]
    fn the_bounds_are_the_optimum_with_triangular_separations() {
        for seed in 0..40 {
            for runways in 1..=2 {
                let n = 2 + (seed as usize % 4);
                let instance = generated(n, seed, runways, true);
                let bound = unbounded_program(&instance, runways);
                let optimum = brute_force(&instance, runways);
                assert!(
                    (bound - optimum).abs() < 1e-6,
                    "seed {seed}, {runways} runway(s): bound {bound}, optimum {optimum}"
                );
            }
        }
    }

    /// Where separations are not triangular (the flights landed before the last carried in
    /// the state), too; most of these instances are not, and many have an optimum that a
    /// program applying the last landing's gap alone would undercut.
    #[test]
    fn the_bounds_are_the_optimum_with_separations_that_are_not_triangular() {
        let mut not_triangular = 0;
        for seed in 0..60 {
            for runways in 1..=2 {
                let n = 3 + (seed as usize % 4);
                let instance = generated(n, seed, runways, false);
                not_triangular += usize::from(!Grid::new(&instance).unwrap().triangular);
                let bound = unbounded_program(&instance, runways);
                let optimum = brute_force(&instance, runways);
                assert!(
                    (bound - optimum).abs() < 1e-6,
                    "seed {seed}, {runways} runway(s): bound {bound}, optimum {optimum}"
                );
            }
        }
        assert!(not_triangular >= 100, "{not_triangular} of 120");
    }

    /// Given a worse incumbent (first come, first served), the program ends on a cheaper
    /// schedule: it is rebuilt, passes the checker, costs the optimum and is proven, on one
    /// runway and two, separations triangular or not.
    #[test]
    fn a_cheaper_schedule_than_the_incumbent_is_rebuilt_checked_and_proven() {
        let unlimited = ExactBudget {
            nodes: None,
            wall_ms: None,
        };
        let mut rebuilt = 0;
        for seed in 0..40 {
            for runways in 1..=2 {
                let n = 3 + (seed as usize % 4);
                let instance = generated(n, seed, runways, seed % 2 == 0);
                let fcfs = crate::heuristics::fcfs(
                    &instance,
                    crate::timetable::TimingPolicy::NotBeforeTarget,
                );
                if !fcfs.is_feasible() {
                    continue;
                }
                let optimum = brute_force(&instance, runways);
                let (report, cheaper) = et_cost_proof(&instance, Some(&fcfs), unlimited);
                assert!(
                    report.proven,
                    "seed {seed}, {runways} runway(s): {report:?}"
                );
                assert!((report.value.unwrap() - optimum).abs() < 1e-6, "{report:?}");
                if cost(&instance, &fcfs.schedule) > optimum + 1e-6 {
                    let cheaper = cheaper.expect("a cheaper schedule, rebuilt");
                    assert!(check(&instance, &cheaper.schedule).is_empty());
                    assert!((cost(&instance, &cheaper.schedule) - optimum).abs() < 1e-6);
                    rebuilt += 1;
                } else {
                    assert!(cheaper.is_none());
                }
            }
        }
        assert!(rebuilt >= 20, "{rebuilt} rebuilt");
    }

    /// Blocks around an incumbent's deviating flights bound the cost from below: never above
    /// the optimum the program over all flights proves (around the optimal schedule's
    /// deviations and around first come, first served's), and on several runways of flights
    /// spread in time often at it, which is then proven without that program.
    #[test]
    fn blocks_around_the_deviations_bound_the_optimum() {
        let unlimited = ExactBudget {
            nodes: None,
            wall_ms: None,
        };
        let budget = ExactBudget {
            nodes: Some(200_000),
            wall_ms: None,
        };
        let (mut at_optimum, mut compared) = (0, 0);
        for seed in 0..30 {
            for runways in 2..=3 {
                let instance = generated_over(24, seed, runways, seed % 2 == 0, 25);
                let fcfs = crate::heuristics::fcfs(
                    &instance,
                    crate::timetable::TimingPolicy::NotBeforeTarget,
                );
                if !fcfs.is_feasible() {
                    continue;
                }
                let (optimal, report) =
                    searched_and_proven(&instance, Some(&fcfs.schedule), budget, Blocks::Off);
                if !report.proven {
                    continue;
                }
                let optimum = report.value.expect("a schedule");
                let optimal = optimal.expect("a schedule");
                for around in [&optimal.schedule, &fcfs.schedule] {
                    let upper = cost(&instance, around);
                    let (bound, _) = bound_around_deviations(&instance, around, upper, unlimited);
                    assert!(
                        bound <= optimum + 1e-6,
                        "seed {seed}, {runways} runways: bound {bound} above the optimum {optimum}"
                    );
                }
                let (bound, _) =
                    bound_around_deviations(&instance, &optimal.schedule, optimum, unlimited);
                compared += 1;
                if optimum > 0.0 && bound >= optimum - 1e-6 {
                    at_optimum += 1;
                }
            }
        }
        assert!(compared >= 30, "{compared} instances compared");
        assert!(
            at_optimum >= 10,
            "{at_optimum} of {compared} at a positive optimum"
        );
    }

    /// Beyond 128 flights, where the program over all flights cannot run, blocks around the
    /// incumbent's deviations still prove flights spread in time on three runways; where
    /// they do not, the bound stays below the schedule returned.
    #[test]
    fn more_than_128_flights_are_proven_by_blocks_around_the_deviations() {
        let budget = ExactBudget {
            nodes: Some(500_000),
            wall_ms: None,
        };
        let mut proven = 0;
        for seed in 0..6 {
            let instance = generated_over(150, seed, 3, true, 25);
            let (found, report) = et_cost(&instance, None, budget);
            let found = found.expect("the sequence search schedules it");
            assert!(check(&instance, &found.schedule).is_empty());
            let value = report.value.expect("a value");
            assert!((cost(&instance, &found.schedule) - value).abs() < 1e-6);
            assert!(report.lower_bound <= value + 1e-6, "{report:?}");
            if report.proven {
                proven += usize::from(value > 0.0);
            } else {
                assert_eq!(report.stopped_by, Some("flights"), "{report:?}");
            }
        }
        assert!(proven >= 3, "{proven} of 6 proven at a positive cost");
    }
}
