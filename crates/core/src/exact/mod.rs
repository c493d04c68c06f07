//! Exact runway scheduling by branch and bound: proves the optimum of a window, or returns
//! the best schedule found with a lower bound and the gap between them.
//!
//! Both objectives it handles only grow when an operation moves later — makespan (every
//! operation from its ready time) and total deviation never before target (`Σ t − δ` with
//! `t ≥ δ`). For such objectives it is enough to build schedules one operation at a time in
//! start-time order, each at the earliest its ready time, every operation before it and the
//! frozen ones allow, and not before the one before it: retiming any optimal schedule that
//! way, in its own time order, can only move operations earlier. A node is such a prefix; a
//! child appends one unscheduled flight on one runway. Every pair in the prefix is separated
//! by the instance's rules (all pairs, not only neighbours: separations need not be
//! triangular, nor symmetric — a pair may constrain each other in one order only), and
//! operations frozen by earlier windows are fixed in time, so a new one may go before or
//! after them.
//!
//! What keeps the tree small:
//! - **Order of independent operations.** A flight that neither constrains nor is
//!   constrained by the prefix's last operation, and could start strictly earlier before it
//!   (or at the same time, first in a fixed order), is only explored there.
//! - **Same-class dominance.** Two flights that the rules cannot tell apart (same operation,
//!   wake class and occupancy, class-based separations) are interchangeable; if one is ready,
//!   due (and, for deviation, targeted) no later than the other, some optimum starts it first,
//!   so the other is not a candidate while it waits.
//! - **Twin runways.** Of two runways that take the same operations and meet every other
//!   runway under the same rules, a flight goes on the second only once the first is in use.
//! - **Runway relaxation bound.** Drop every rule between runways and between arrivals and
//!   departures, and give every gap its smallest value: each operation is then a unit job of
//!   that length on the runways taking it, released at its earliest start now. Among any
//!   schedule's starts sorted ascending, the k-th is at least the k-th release and, with m
//!   runways, at least the (k−m)-th start plus the gap; that recurrence bounds the last start
//!   (makespan) and the sum of starts (deviation) of what remains.
//! - **Due times.** A node where some flight can no longer start by its due time is cut, and
//!   so is one where the runways, each from its earliest free start on, cannot start all the
//!   flights due by some time by then ([`capacity`]: it sees that a runway shared by arrivals
//!   and departures serves one of them at a time). For the makespan every flight is due just
//!   before the incumbent's makespan.
//! - **Memo of prefixes** ([`memo`]). Two prefixes of the same flights, ending in the same
//!   operation with the same runways idle, are compared by their last two starts and, for each
//!   runway and kind of flight still to place, the earliest start each allows it there (every
//!   earlier operation counted): one no later in all and no costlier cuts the other.
//!
//! The budget counts nodes (reproducible), optionally capped by wall-clock time for live use.
//! For the makespan the incumbent comes from the sequence search, and where the tree is not
//! closed that search runs again from the best schedule found (its evaluations scale with the
//! node budget): the bound stands, a better schedule narrows the gap. Then a time-indexed flow
//! relaxation ([`flow_bound`]) may raise the bound, up to proving the schedule optimal; where it
//! applies, it runs after a first stage of the tree with up to 150 000 nodes, and the rest of
//! the nodes go where it leaves the window open ([`staged`]): to deadline tests on the window
//! mirrored in time ([`mirror`]; first on its latest-ready flights alone, [`ends_by`]), or
//! where the mirror does not apply to the rest of the tree.

mod capacity;
mod cost;
mod flow_bound;
mod flow_paths;
mod memo;
mod mirror;

pub use cost::et_cost_proof;
pub use flow_bound::makespan_bound as makespan_flow_bound;

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::model::{Instance, Operation, Schedule, Seconds, SeparationModel, Slot};
use crate::objectives::Objective;
use crate::timetable::{
    Cause, Placed, Placement, TIME_EPS, Timetable, TimingPolicy, frozen_by_runway, step_past_fixed,
    timetable_sequences,
};
use capacity::Capacity;
use memo::{Memo, State};

/// How much the branch and bound may explore: nodes (reproducible) and/or wall-clock time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExactBudget {
    pub nodes: Option<u64>,
    pub wall_ms: Option<u64>,
}

impl ExactBudget {
    /// What a proof of an IAD window or an airland instance needs, with room to spare.
    pub const DEFAULT_NODES: u64 = 2_000_000;

    /// What is left of this budget after `used` nodes and the time since `started`.
    fn left_after(&self, used: u64, started: Instant) -> ExactBudget {
        ExactBudget {
            nodes: self.nodes.map(|n| n.saturating_sub(used)),
            wall_ms: self
                .wall_ms
                .map(|ms| ms.saturating_sub(started.elapsed().as_millis() as u64)),
        }
    }
}

/// What the branch and bound did and proved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExactReport {
    pub objective: &'static str,
    pub nodes: u64,
    /// True when the search finished: the value is optimal, or no schedule keeps every due time.
    pub proven: bool,
    /// The objective of the returned schedule when it keeps every due time.
    pub value: Option<f64>,
    /// No schedule is better than this (the value itself when proven).
    pub lower_bound: f64,
    /// `(value − lower bound) / value`, percent (0 when proven; None without a value).
    pub gap_percent: Option<f64>,
    /// Why it is not proven: the budget ran out ("nodes" or "time"), or for et-cost the
    /// exact program ends on a cheaper schedule too large to rebuild ("not rebuilt": its cost
    /// is the bound) or the bound is not computed:
    /// runways that are not interchangeable ("runways"), data not on whole seconds
    /// ("fractional times"), more than 128 flights ("flights").
    pub stopped_by: Option<&'static str>,
    pub budget: ExactBudget,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExactError {
    #[error("the exact method cannot take this instance: {0}")]
    OutOfScope(&'static str),
}

/// One flight placed in the prefix.
#[derive(Debug, Clone, Copy)]
struct Step {
    flight: usize,
    runway: usize,
    time_s: Seconds,
}

struct Search<'a> {
    instance: &'a Instance,
    objective: Objective,
    /// Earliest start allowed by the objective's timing: ready, or max(ready, target).
    release: Vec<Seconds>,
    /// Flights each flight must precede (same-class dominance).
    dominated: Vec<Vec<usize>>,
    /// Per flight, how many unscheduled flights must still go before it.
    waiting_for: Vec<usize>,
    /// Position in a total order that agrees with dominance (ties in start time follow it).
    rank: Vec<usize>,
    /// Per runway, a lower-index twin (see the module comment).
    twin: Vec<Option<usize>>,
    /// Per flight, the smallest gap it needs after a flight of its operation on its runway.
    min_gap_before: Vec<Seconds>,
    /// Per operation (arrival, departure), how many runways take it (at least 1).
    runways_taking: [usize; 2],
    frozen: Vec<Vec<Placed>>,
    prefix: Vec<Step>,
    scheduled: Vec<bool>,
    in_use: Vec<usize>,
    cost: f64,
    best: Option<(f64, Vec<Step>)>,
    nodes: u64,
    node_limit: u64,
    deadline: Option<Instant>,
    stopped_by: Option<&'static str>,
    /// A lower bound on the whole instance known before the search (see
    /// [`subset_floor`]).
    floor: f64,
    memo: Memo,
    /// Per flight, a random key; `placed_set` is the xor of those placed.
    zobrist: Vec<u128>,
    placed_set: u128,
    /// Per flight, what the rules see of it: flights with the same kind are interchangeable
    /// as leaders (class-based separations), else each is its own.
    kind: Vec<u32>,
    /// What the runways can start by a time at best (the due-time check of each node).
    capacity: Capacity,
    /// Stop at the first complete schedule (a yes-or-no question, not an optimum).
    first_only: bool,
    /// Buffers reused from node to node (the tree visits millions): per depth the children
    /// (they live while the subtree below is explored), and what one node computes.
    children_at: Vec<Vec<(Seconds, usize, usize)>>,
    buffers: NodeBuffers,
}

/// What [`Search::expand`] and [`Search::seen_no_worse`] compute at one node.
#[derive(Default)]
struct NodeBuffers {
    releases: [Vec<(Seconds, Seconds)>; 2],
    free: Vec<Seconds>,
    latest: Vec<(Seconds, usize)>,
    shape: Vec<u32>,
    times: Vec<Seconds>,
    seen: Vec<(usize, u32)>,
}

/// How many prefixes the memo remembers (a few hundred bytes each).
const MEMO_ENTRIES: usize = 500_000;

/// Tolerance for pruning: a node must promise at least this much better than the incumbent.
const IMPROVEMENT: f64 = 1e-6;

/// Branch and bound on `instance` for `objective`. `incumbent` (a schedule keeping every due
/// time) starts the upper bound; a schedule is returned whenever one keeping every due time
/// is known, with the report saying whether it is proven optimal.
pub fn exact(
    instance: &Instance,
    objective: Objective,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
) -> Result<(Option<Timetable>, ExactReport), ExactError> {
    if objective != Objective::Makespan || !flow_bound::applies(instance) {
        return exact_schedule(instance, objective, incumbent, budget);
    }
    staged(instance, incumbent, budget)
}

/// The makespan where the flow bound applies, in two stages: the tree with up to
/// [`FIRST_STAGE_NODES`] (every IAD window it proves needs fewer), then, if open, the flow
/// bound; only if that leaves it open too, the rest of the nodes: where the mirror applies,
/// the sequence search from the best schedule and the deadline tests ([`deadline_tests`]),
/// else the tree from the best schedule; and the flow bound again if the schedule improved. A
/// window only the flow bound closes is proven in the time of the first stage (scenario 3 seed
/// 4 window 0).
fn staged(
    instance: &Instance,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
) -> Result<(Option<Timetable>, ExactReport), ExactError> {
    let started = Instant::now();
    let objective = Objective::Makespan;
    let nodes = budget.nodes.unwrap_or(ExactBudget::DEFAULT_NODES);
    let mut rounds = nodes / NODES_PER_FLOW_ROUND;
    let first_budget = ExactBudget {
        nodes: Some(nodes.min(FIRST_STAGE_NODES)),
        ..budget
    };
    let (timetable, report) = exact_schedule(instance, objective, incumbent, first_budget)?;
    let report = flow_bounded(instance, report, &mut rounds, budget, started);
    let left = nodes.saturating_sub(report.nodes);
    if report.proven || left == 0 {
        return Ok((timetable, ExactReport { budget, ..report }));
    }
    let rest = ExactBudget {
        nodes: Some(nodes),
        ..budget
    }
    .left_after(report.nodes, started);
    if mirror::applies(instance) {
        // The forward tree closes none of the IAD windows it leaves open here, however many
        // nodes it gets; the mirrored deadline tests narrow them (module comment).
        let before = report.value;
        let (timetable, report) = polished(instance, objective, timetable, report, rest, started);
        let report = if report.value < before {
            flow_bounded(instance, report, &mut rounds, budget, started)
        } else {
            report
        };
        let deadline = budget.wall_ms.map(|ms| started + Duration::from_millis(ms));
        let (timetable, report) = deadline_tests(instance, timetable, report, left, deadline);
        return Ok((timetable, ExactReport { budget, ..report }));
    }
    let best = timetable.as_ref().map(|t| &t.schedule).or(incumbent);
    let (second, second_report) = exact_schedule(instance, objective, best, rest)?;
    let improved = second_report
        .value
        .is_some_and(|v| report.value.is_none_or(|first| v < first - IMPROVEMENT));
    let (timetable, mut merged) = if improved {
        (second, second_report.with_lower_bound(report.lower_bound))
    } else {
        (
            timetable,
            report.with_lower_bound(second_report.lower_bound),
        )
    };
    merged.nodes = report.nodes + second_report.nodes;
    merged.stopped_by = if merged.proven {
        None
    } else {
        second_report.stopped_by
    };
    if improved {
        merged = flow_bounded(instance, merged, &mut rounds, budget, started);
    }
    Ok((timetable, ExactReport { budget, ..merged }))
}

/// Between the bound and the best schedule's makespan, by halves: whether every flight can
/// start by the midpoint, asked of the tree on the instance mirrored there ([`mirror`]), each
/// test with the nodes the others left. No schedule: the bound rises to the midpoint. A
/// schedule: it is the new best. A test cut short ends them. Within [`CLOSING_S`] of the
/// best, the test is whether a schedule ends [`CLOSING_MARGIN_S`] before it; none proves it
/// optimal (every time comparison in rosa allows a microsecond).
fn deadline_tests(
    instance: &Instance,
    mut timetable: Option<Timetable>,
    mut report: ExactReport,
    mut nodes: u64,
    deadline: Option<Instant>,
) -> (Option<Timetable>, ExactReport) {
    while let Some(value) = report.value.filter(|_| !report.proven && nodes > 0) {
        let low = report.lower_bound;
        let closing = value - low <= CLOSING_S;
        let horizon = if closing {
            value - CLOSING_MARGIN_S
        } else {
            (low + value) / 2.0
        };
        let wall_ms =
            deadline.map(|d| d.saturating_duration_since(Instant::now()).as_millis() as u64);
        let Some((answer, used)) = ends_by(
            instance,
            horizon,
            ExactBudget {
                nodes: Some(nodes),
                wall_ms,
            },
        ) else {
            break;
        };
        nodes = nodes.saturating_sub(used);
        report.nodes += used;
        match answer {
            EndsBy::Yes(found) => {
                report =
                    report.for_value(Some(Objective::Makespan.value(instance, &found.schedule)));
                timetable = Some(found);
            }
            EndsBy::No => report = report.with_lower_bound(if closing { value } else { horizon }),
            EndsBy::Open(why) => {
                report.stopped_by = Some(why);
                break;
            }
        }
    }
    (timetable, report)
}

/// The answer of [`ends_by`].
#[derive(Debug)]
pub enum EndsBy {
    /// A schedule (of the instance, checked like every other) that does.
    Yes(Timetable),
    /// None does: the makespan is later.
    No,
    /// The budget ran out ("nodes" or "time") before an answer.
    Open(&'static str),
}

/// Whether some schedule of `instance` starts every flight by `horizon`, and the nodes it
/// took to say: the branch and bound on the instance mirrored about `horizon` ([`mirror`]),
/// stopping at its first schedule. First on the latest-ready flights alone, more of them each
/// time ([`ladder`]): where those cannot all start by `horizon`, neither can every flight, and
/// the mirror of a few says so with far fewer nodes than the mirror of all, which also tries
/// the early flights among the last operations (IAD scenario 3 seed 5 window 1: no schedule
/// of its 34 latest flights by 2 299.1 s in 81 716 nodes, of all 64 in 3.6 M). Each takes at
/// most half the nodes left; a schedule of a few asks the next size, one cut short goes on to
/// all the flights. None where the mirror does not apply (frozen operations, runways that
/// constrain each other, flights of one class occupying the runway differently) or some
/// flight is ready after `horizon`.
pub fn ends_by(
    instance: &Instance,
    horizon: Seconds,
    budget: ExactBudget,
) -> Option<(EndsBy, u64)> {
    let mirror = mirror::mirrored(instance, horizon)?;
    let started = Instant::now();
    let left = |used: u64| budget.left_after(used, started);
    let flights = instance.flights();
    let mut latest_first: Vec<usize> = (0..flights.len()).collect();
    latest_first.sort_by(|&a, &b| {
        flights[b]
            .ready_s
            .total_cmp(&flights[a].ready_s)
            .then(a.cmp(&b))
    });
    let mut used = 0;
    for size in ladder(flights.len()) {
        let mut few = latest_first[..size].to_vec();
        few.sort_unstable();
        let name = format!("{} ({size} latest flights)", instance.name());
        let Some(mirror) = instance
            .subset(&few, name)
            .ok()
            .and_then(|sub| mirror::mirrored(&sub, horizon))
        else {
            break;
        };
        let half = ExactBudget {
            nodes: left(used).nodes.map(|n| n / 2),
            ..left(used)
        };
        let (found, stopped_by, nodes) = first_schedule(&mirror, half);
        used += nodes;
        match (found, stopped_by) {
            (Some(_), _) => continue,
            (None, None) => return Some((EndsBy::No, used)),
            (None, Some(_)) => break, // cut short: all the flights have the rest
        }
    }
    let (found, stopped_by, nodes) = first_schedule(&mirror, left(used));
    let answer = match (found, stopped_by) {
        (Some(steps), _) => {
            let mut steps: Vec<Step> = steps
                .into_iter()
                .map(|s| Step {
                    time_s: horizon - s.time_s,
                    ..s
                })
                .collect();
            steps.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.flight.cmp(&b.flight)));
            // The mirror starts each operation as late as it may: the same sequences from
            // their earliest starts end no later.
            let mut sequences = vec![Vec::new(); instance.runways().len()];
            for step in &steps {
                sequences[step.runway].push(step.flight);
            }
            let earliest = timetable_sequences(instance, &sequences, TimingPolicy::Earliest)
                .ok()
                .filter(|t| t.late.is_empty());
            EndsBy::Yes(earliest.unwrap_or_else(|| timetable_of(instance, &steps)))
        }
        (None, None) => EndsBy::No,
        (None, Some(why)) => EndsBy::Open(why),
    };
    Some((answer, used + nodes))
}

/// The tree on a mirrored instance, stopping at its first schedule: that schedule's steps (in
/// the mirror's time), or why it stopped short (None: there is no schedule), and its nodes.
fn first_schedule(
    mirror: &Instance,
    budget: ExactBudget,
) -> (Option<Vec<Step>>, Option<&'static str>, u64) {
    let mut search = Search::new(mirror, Objective::Makespan, budget);
    search.first_only = true;
    search.expand();
    let stopped_by = search.stopped_by.filter(|&why| why != "found");
    (
        search.best.map(|(_, steps)| steps),
        stopped_by,
        search.nodes,
    )
}

/// The sizes of the latest-ready subsets [`ends_by`] tries before all `flights`: from a third
/// of them up by an eighth each time (at least one more), all fewer than `flights`.
fn ladder(flights: usize) -> impl Iterator<Item = usize> {
    std::iter::successors(Some((flights / 3).max(2)), |&k| Some(k + (k / 8).max(1)))
        .take_while(move |&k| k < flights)
}

/// How close the bound must come to the best makespan before the deadline tests try to prove
/// it (a second): near the optimum each test costs about as much, and one that finds no
/// schedule a hair before the best proves it at once, where halving on would take several
/// (scenario 3 seed 5 window 1: five tests instead of nine).
const CLOSING_S: Seconds = 1.0;
/// How far before the best makespan the closing test asks for a schedule.
const CLOSING_MARGIN_S: Seconds = 1e-5;

/// The nodes of the first stage of [`staged`] (of the default 2 000 000; the IAD windows the
/// tree proves need at most 134 452 with the capacity check, 226 965 without).
const FIRST_STAGE_NODES: u64 = 150_000;

/// [`exact`] without the flow bound for the makespan: the same schedule, reported against
/// the tree's bound only (for callers that use the schedule and not its proof, as SbO's seed).
pub fn exact_schedule(
    instance: &Instance,
    objective: Objective,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
) -> Result<(Option<Timetable>, ExactReport), ExactError> {
    if objective == Objective::EtCost {
        if let Some(why) = cost::out_of_scope(instance) {
            return Err(ExactError::OutOfScope(why));
        }
        return Ok(cost::et_cost(instance, incumbent, budget));
    }
    let started = Instant::now();
    let searched = searched_incumbent(instance, objective, incumbent, INCUMBENT_EVALUATIONS, None);
    let incumbent = searched.as_ref().or(incumbent);
    let groups = independent_groups(instance);
    let (timetable, report) = if groups.len() <= 1 {
        branch_and_bound(instance, objective, incumbent, budget)
    } else {
        by_groups(instance, objective, incumbent, budget, &groups)
    };
    Ok(polished(
        instance, objective, timetable, report, budget, started,
    ))
}

/// Where the makespan is not proven, the bound raised by the time-indexed flow relaxation
/// ([`flow_bound`]): the tree's bound sees each flight's release but not how the queues of
/// the whole window must fit together in time, which the flow does (IAD scenario 3 seed 2
/// window 2: 3587.7 → 3614.5, proven). Past the wall-clock budget it is skipped.
fn flow_bounded(
    instance: &Instance,
    report: ExactReport,
    rounds: &mut u64,
    budget: ExactBudget,
    started: Instant,
) -> ExactReport {
    let deadline = budget.wall_ms.map(|ms| started + Duration::from_millis(ms));
    let bound = report.value.filter(|_| !report.proven).and_then(|value| {
        flow_bound::makespan_bound(instance, report.lower_bound, value, rounds, deadline)
    });
    match bound {
        Some(bound) => report.with_lower_bound(bound),
        None => report,
    }
}

/// The node budget buys one column-generation round of the flow bound per this many nodes
/// (2 000 rounds for the default budget; one round prices every runway once).
const NODES_PER_FLOW_ROUND: u64 = 1_000;

/// Evaluations of the makespan sequence search that gives the branch and bound its incumbent
/// (a fraction of a second on an IAD window).
const INCUMBENT_EVALUATIONS: u64 = 100_000;

/// Where the branch and bound proves nothing, the makespan sequence search runs longer from
/// its best schedule, with this many evaluations per node of the budget (1 000 000 for the
/// default 2 000 000 nodes): the bound stands, a better schedule narrows the gap (on the
/// open IAD windows of scenario 3, seed 3 window 1: 2365.9 → 2363.2 s, seed 5 window 1:
/// 2315.7 → 2310.7 s, CP-SAT's best).
const POLISH_EVALUATIONS_PER_NODE: f64 = 0.5;

/// The branch and bound's result, or, where it proved nothing, a better schedule of the
/// makespan sequence search started from its best, reported against the same bound.
fn polished(
    instance: &Instance,
    objective: Objective,
    timetable: Option<Timetable>,
    report: ExactReport,
    budget: ExactBudget,
    started: Instant,
) -> (Option<Timetable>, ExactReport) {
    let Some(found) = timetable.as_ref().filter(|_| !report.proven) else {
        return (timetable, report);
    };
    let evaluations = (budget.nodes.unwrap_or(ExactBudget::DEFAULT_NODES) as f64
        * POLISH_EVALUATIONS_PER_NODE) as u64;
    let wall = budget
        .wall_ms
        .map(|ms| Duration::from_millis(ms).saturating_sub(started.elapsed()));
    match searched_incumbent(
        instance,
        objective,
        Some(&found.schedule),
        evaluations,
        wall,
    ) {
        Some(better) => {
            let report = report.for_value(Some(objective.value(instance, &better)));
            let timetable = Timetable {
                schedule: better,
                late: Vec::new(),
            };
            (Some(timetable), report)
        }
        None => (timetable, report),
    }
}

/// For the makespan, where the sequence search applies, its best schedule from `incumbent`
/// in `evaluations` when it is better: a tight incumbent prunes most of the tree, and where no
/// proof comes it is the schedule returned. An evaluation budget keeps the result
/// machine-independent (`wall` caps it in live use).
fn searched_incumbent(
    instance: &Instance,
    objective: Objective,
    incumbent: Option<&Schedule>,
    evaluations: u64,
    wall: Option<Duration>,
) -> Option<Schedule> {
    use crate::sequence_search::{Goal, applies, search};
    if objective != Objective::Makespan || !applies(instance, Goal::Makespan) {
        return None;
    }
    let starts: Vec<&Schedule> = incumbent.into_iter().collect();
    let budget = crate::search::Budget { evaluations, wall };
    let (found, _) = search(instance, Goal::Makespan, &starts, budget, 1)?;
    let makespan = |s: &Schedule| objective.value(instance, s);
    let better = found.is_feasible()
        && incumbent.is_none_or(|s| makespan(&found.schedule) < makespan(s) - IMPROVEMENT);
    better.then_some(found.schedule)
}

/// The flights in groups that share no runway and whose runways do not constrain each other
/// (IAD scenario 1: arrivals on 19C/19L, departures on 30): each is its own problem.
fn independent_groups(instance: &Instance) -> Vec<Vec<usize>> {
    let group_of = instance.runway_groups();
    let count = group_of.iter().max().map_or(0, |g| g + 1);
    let mut groups = vec![Vec::new(); count];
    for flight in 0..instance.flights().len() {
        let runway = instance.runways_for(flight).next().unwrap_or(0);
        groups[group_of[runway]].push(flight);
    }
    groups.retain(|g| !g.is_empty());
    groups
}

/// Each independent group solved on its own, under what is left of the budget; the makespan
/// is the largest of theirs, the deviation the sum.
fn by_groups(
    instance: &Instance,
    objective: Objective,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
    groups: &[Vec<usize>],
) -> (Option<Timetable>, ExactReport) {
    let started = Instant::now();
    let combine = |a: f64, b: f64| match objective {
        Objective::Makespan => a.max(b),
        _ => a + b,
    };
    let (mut nodes, mut proven, mut stopped_by) = (0, true, None);
    let (mut value, mut lower_bound) = (Some(0.0), 0.0);
    let mut slots: Vec<Slot> = Vec::new();
    for flights in groups {
        let name = format!(
            "{} ({} flights of one runway group)",
            instance.name(),
            flights.len()
        );
        let Ok(sub) = instance.subset(flights, name) else {
            return branch_and_bound(instance, objective, incumbent, budget);
        };
        let own_incumbent = incumbent.map(|s| Schedule {
            slots: s
                .slots
                .iter()
                .filter_map(|slot| {
                    let k = flights.iter().position(|&f| f == slot.flight)?;
                    Some(Slot { flight: k, ..*slot })
                })
                .collect(),
        });
        let left = budget.left_after(nodes, started);
        let (timetable, report) = branch_and_bound(&sub, objective, own_incumbent.as_ref(), left);
        nodes += report.nodes;
        proven &= report.proven;
        stopped_by = stopped_by.or(report.stopped_by);
        lower_bound = combine(lower_bound, report.lower_bound);
        value = value.zip(report.value).map(|(a, b)| combine(a, b));
        if let Some(t) = timetable {
            slots.extend(t.schedule.slots.iter().map(|slot| Slot {
                flight: flights[slot.flight],
                ..*slot
            }));
        }
    }
    let timetable = (value.is_some() && slots.len() == instance.flights().len()).then(|| {
        slots.sort_by_key(|s| s.flight);
        Timetable {
            schedule: Schedule { slots },
            late: Vec::new(),
        }
    });
    let report = report_of(
        objective,
        nodes,
        value,
        lower_bound,
        proven,
        stopped_by,
        budget,
    );
    (timetable, report)
}

fn branch_and_bound(
    instance: &Instance,
    objective: Objective,
    incumbent: Option<&Schedule>,
    budget: ExactBudget,
) -> (Option<Timetable>, ExactReport) {
    let mut search = Search::new(instance, objective, budget);
    if let Some(schedule) = incumbent {
        search.offer(schedule);
    }
    let (floor, nodes) = subset_floor(instance, objective, &search.release, budget);
    search.floor = floor;
    search.nodes = nodes;
    let root = search.expand();
    let value = search.best.as_ref().map(|b| b.0);
    let lower_bound = root.min(value.unwrap_or(f64::INFINITY));
    let proven = search.stopped_by.is_none();
    let report = report_of(
        objective,
        search.nodes,
        value,
        lower_bound,
        proven,
        search.stopped_by,
        budget,
    );
    let timetable = search.best.map(|(_, steps)| timetable_of(instance, &steps));
    (timetable, report)
}

fn report_of(
    objective: Objective,
    nodes: u64,
    value: Option<f64>,
    lower_bound: f64,
    proven: bool,
    stopped_by: Option<&'static str>,
    budget: ExactBudget,
) -> ExactReport {
    let gap_percent = value.map(|v| gap_percent(v, lower_bound, proven));
    ExactReport {
        objective: objective.name(),
        nodes,
        proven,
        value,
        lower_bound: if proven {
            value.unwrap_or(f64::INFINITY)
        } else {
            lower_bound
        },
        gap_percent,
        stopped_by,
        budget,
    }
}

/// `(value − lower bound) / value` in percent; 0 when proven (or the value is not positive).
fn gap_percent(value: f64, lower_bound: f64, proven: bool) -> f64 {
    if proven || value <= 0.0 {
        0.0
    } else {
        ((value - lower_bound) / value * 100.0).max(0.0)
    }
}

impl ExactReport {
    /// The same schedule against a lower bound proven another way (the larger counts).
    fn with_lower_bound(&self, lower_bound: f64) -> ExactReport {
        let lower_bound = self.lower_bound.max(lower_bound);
        let proven = self.value.is_some_and(|v| v <= lower_bound + IMPROVEMENT);
        ExactReport {
            lower_bound: if proven {
                self.value.unwrap_or(lower_bound)
            } else {
                lower_bound
            },
            gap_percent: self.value.map(|v| gap_percent(v, lower_bound, proven)),
            proven,
            stopped_by: if proven { None } else { self.stopped_by },
            ..self.clone()
        }
    }

    /// What this report's bound proves of another schedule of the same instance with
    /// `value` on its objective (None: it misses a due time).
    pub fn for_value(&self, value: Option<f64>) -> ExactReport {
        let proven = value.is_some_and(|v| v <= self.lower_bound + IMPROVEMENT);
        ExactReport {
            value,
            lower_bound: match value {
                Some(v) if proven => v,
                _ => self.lower_bound,
            },
            gap_percent: value.map(|v| gap_percent(v, self.lower_bound, proven)),
            proven,
            ..self.clone()
        }
    }
}

/// How many of the latest-ready flights the floor's sub-instances hold (each is solved with
/// the floors of the smaller ones).
const FLOOR_SIZES: [usize; 5] = [6, 10, 14, 18, 24];
/// The node budget of each of them.
const FLOOR_NODES: u64 = 250_000;
/// The node budget of each operation's flights alone: where both share a runway (IAD's 19L)
/// one alone can take longer to prove (arrivals of scenario 3 seed 4 window 0: 524 329 nodes).
const ONE_OPERATION_FLOOR_NODES: u64 = 600_000;

/// A lower bound from some of the flights alone: the latest-ready few, and each operation's.
/// Leaving flights out can only help, so such a subset's optimum bounds the makespan of all
/// (for deviation, with the others at their earliest). The search's own bound sees each
/// flight's release but not how the last few fit together, nor a queue of one operation
/// whose wake classes cost more than its smallest gaps, which is what pins a congested
/// window's makespan.
fn subset_floor(
    instance: &Instance,
    objective: Objective,
    release: &[Seconds],
    budget: ExactBudget,
) -> (f64, u64) {
    let n = instance.flights().len();
    let mut by_release: Vec<usize> = (0..n).collect();
    by_release.sort_by(|&a, &b| release[b].total_cmp(&release[a]).then(a.cmp(&b)));
    let latest = FLOOR_SIZES
        .into_iter()
        .filter(|&k| k < n)
        .map(|size| by_release[..size].to_vec());
    // Then each operation's flights alone: where a queue of one kind sets the makespan.
    let one_operation = Operation::ALL.into_iter().filter_map(|op| {
        let of: Vec<usize> = (0..n)
            .filter(|&f| instance.flights()[f].operation == op)
            .collect();
        (of.len() > 1 && of.len() < n).then_some(of)
    });
    let (mut floor, mut nodes) = (f64::NEG_INFINITY, 0);
    let mut latest_proven = true;
    for (kind, mut late) in latest
        .map(|s| (true, s))
        .chain(one_operation.map(|s| (false, s)))
    {
        if kind && !latest_proven {
            continue; // a larger one would not be proven either
        }
        let size = late.len();
        late.sort_unstable();
        let Ok(sub) = instance.subset(
            &late,
            format!("{} ({size} of its flights)", instance.name()),
        ) else {
            continue;
        };
        let left = budget.nodes.unwrap_or(u64::MAX).saturating_sub(nodes);
        if left == 0 {
            break;
        }
        let sub_budget = ExactBudget {
            nodes: Some(
                if kind {
                    FLOOR_NODES
                } else {
                    ONE_OPERATION_FLOOR_NODES
                }
                .min(left),
            ),
            wall_ms: budget.wall_ms,
        };
        let (_, report) = branch_and_bound(&sub, objective, None, sub_budget);
        nodes += report.nodes;

        let others: f64 = match objective {
            Objective::Makespan => 0.0,
            _ => (0..n)
                .filter(|f| late.binary_search(f).is_err())
                .map(|f| release[f] - instance.flights()[f].target_s)
                .sum(),
        };
        floor = floor.max(report.lower_bound + others);
        latest_proven &= report.proven || !kind;
    }
    (floor, nodes)
}

fn timetable_of(instance: &Instance, steps: &[Step]) -> Timetable {
    let mut count = vec![0usize; instance.runways().len()];
    let mut slots: Vec<Slot> = steps
        .iter()
        .map(|s| {
            count[s.runway] += 1;
            Slot {
                flight: s.flight,
                runway: s.runway,
                position: count[s.runway] - 1,
                time_s: s.time_s,
            }
        })
        .collect();
    slots.sort_by_key(|s| s.flight);
    Timetable {
        schedule: Schedule { slots },
        late: Vec::new(),
    }
}

impl<'a> Search<'a> {
    fn new(instance: &'a Instance, objective: Objective, budget: ExactBudget) -> Search<'a> {
        let flights = instance.flights();
        let n = flights.len();
        let release: Vec<Seconds> = flights
            .iter()
            .map(|f| match objective {
                Objective::Makespan => f.ready_s,
                _ => f.ready_s.max(f.target_s),
            })
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        let key = |i: usize| (release[i], flights[i].due_s, flights[i].target_s);
        order.sort_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.total_cmp(&kb.0)
                .then(ka.1.total_cmp(&kb.1))
                .then(ka.2.total_cmp(&kb.2))
                .then(a.cmp(&b))
        });
        let mut rank = vec![0; n];
        for (r, &f) in order.iter().enumerate() {
            rank[f] = r;
        }
        let class_based = matches!(instance.separation(), SeparationModel::Wake { .. });
        let dominated: Vec<Vec<usize>> = (0..n)
            .map(|a| {
                (0..n)
                    .filter(|&b| {
                        class_based
                            && a != b
                            && precedes(instance, objective, &release, &rank, a, b)
                    })
                    .collect()
            })
            .collect();
        let mut waiting_for = vec![0; n];
        for &b in dominated.iter().flatten() {
            waiting_for[b] += 1;
        }
        let runways = instance.runways().len();
        let frozen = frozen_by_runway(instance);
        let twin = (0..runways)
            .map(|r| (0..r).rev().find(|&q| twins(instance, &frozen, q, r)))
            .collect();
        let min_gap_before = (0..n)
            .map(|b| {
                let runway = instance.runways_for(b).next().unwrap_or(0);
                (0..n)
                    .filter(|&a| a != b && flights[a].operation == flights[b].operation)
                    .map(|a| same_runway_gap(instance, a, b, runway))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let started = Instant::now();
        Search {
            instance,
            objective,
            release,
            dominated,
            waiting_for,
            rank,
            twin,
            min_gap_before,
            runways_taking: Operation::ALL.map(|op| {
                instance
                    .runways()
                    .iter()
                    .filter(|r| r.takes(op))
                    .count()
                    .max(1)
            }),
            frozen,
            prefix: Vec::with_capacity(n),
            scheduled: vec![false; n],
            in_use: vec![0; runways],
            cost: 0.0,
            best: None,
            nodes: 0,
            node_limit: budget.nodes.unwrap_or(u64::MAX),
            deadline: budget.wall_ms.map(|ms| started + Duration::from_millis(ms)),
            stopped_by: None,
            floor: f64::NEG_INFINITY,
            memo: Memo::new(MEMO_ENTRIES),
            zobrist: zobrist_keys(n),
            placed_set: 0,
            kind: kinds(instance, class_based),
            capacity: Capacity::new(instance),
            first_only: false,
            children_at: vec![Vec::new(); n + 1],
            buffers: NodeBuffers::default(),
        }
    }

    /// Takes a complete schedule as the incumbent if it keeps every due time and the
    /// objective's timing, and is better.
    fn offer(&mut self, schedule: &Schedule) {
        let flights = self.instance.flights();
        if schedule.slots.len() != flights.len() {
            return;
        }
        let mut steps: Vec<Step> = schedule
            .slots
            .iter()
            .map(|s| Step {
                flight: s.flight,
                runway: s.runway,
                time_s: s.time_s,
            })
            .collect();
        let within = steps.iter().all(|s| {
            s.time_s >= self.release[s.flight] - TIME_EPS
                && s.time_s <= flights[s.flight].due_s + TIME_EPS
        });
        if !within {
            return;
        }
        steps.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.flight.cmp(&b.flight)));
        let value = self.value_of(&steps);
        if self.best.as_ref().is_none_or(|b| value < b.0) {
            self.best = Some((value, steps));
        }
    }

    fn value_of(&self, steps: &[Step]) -> f64 {
        match self.objective {
            Objective::Makespan => steps.iter().map(|s| s.time_s).fold(0.0, f64::max),
            _ => steps
                .iter()
                .map(|s| self.delay_cost(s.flight, s.time_s))
                .sum(),
        }
    }

    fn delay_cost(&self, flight: usize, time_s: Seconds) -> f64 {
        time_s - self.instance.flights()[flight].target_s
    }

    fn last_time(&self) -> Seconds {
        self.prefix.last().map_or(f64::NEG_INFINITY, |s| s.time_s)
    }

    /// The earliest start of `flight` on `runway` that its release and every operation of
    /// the prefix that constrains it allow (frozen operations aside).
    fn after_prefix(&self, flight: usize, runway: usize) -> Seconds {
        self.prefix_allows(flight, runway, self.release[flight])
    }

    /// The earliest start of `flight` on `runway`, not before `from`, that every operation of
    /// the prefix that constrains it allows (frozen operations aside).
    fn prefix_allows(&self, flight: usize, runway: usize, from: Seconds) -> Seconds {
        let instance = self.instance;
        let sep = instance.separation();
        let reach_s = instance.reach_s();
        let me = instance.op_ref(flight, runway);
        let mut time_s = from;
        for step in self.prefix.iter().rev() {
            if step.time_s + reach_s <= time_s {
                break; // the prefix is in time order: nothing earlier can bind
            }
            let gap = if step.runway == runway {
                Some(same_runway_gap(instance, step.flight, flight, runway))
            } else {
                sep.required_gap(&instance.op_ref(step.flight, step.runway), &me)
            };
            if let Some(gap) = gap {
                time_s = time_s.max(step.time_s + gap);
            }
        }
        time_s
    }

    /// The earliest start of `flight` on `runway` from `time_s` on that keeps clear of the
    /// frozen operations.
    fn clear_of_frozen(&self, flight: usize, runway: usize, time_s: Seconds) -> Seconds {
        if self.frozen.iter().all(Vec::is_empty) && !self.instance.has_closures() {
            return time_s;
        }
        let start = Placement {
            runway,
            time_s,
            cause: Cause::Ready,
            leader_time_s: None,
        };
        let instance = self.instance;
        let lists = std::iter::once((self.frozen[runway].as_slice(), true)).chain(
            instance
                .dependent_runways(runway)
                .iter()
                .map(|&o| (self.frozen[o].as_slice(), false)),
        );
        step_past_fixed(instance, flight, start, lists).time_s
    }

    fn out_of_budget(&mut self) -> bool {
        if self.stopped_by.is_some() {
            return true;
        }
        if self.nodes >= self.node_limit {
            self.stopped_by = Some("nodes");
        } else if self.nodes % 512 == 0 && self.deadline.is_some_and(|d| Instant::now() >= d) {
            self.stopped_by = Some("time");
        }
        self.stopped_by.is_some()
    }

    /// Explores the node of the current prefix. Returns a lower bound on every schedule
    /// below it that is better than the incumbent and was not explored (infinity when the
    /// whole subtree was).
    fn expand(&mut self) -> f64 {
        let flights = self.instance.flights();
        let n = flights.len();
        if self.prefix.len() == n {
            let value = self.value_of(&self.prefix);
            if self.best.as_ref().is_none_or(|b| value < b.0 - IMPROVEMENT) {
                self.best = Some((value, self.prefix.clone()));
            }
            if self.first_only {
                self.stopped_by = Some("found");
            }
            return f64::INFINITY;
        }
        self.nodes += 1;
        if self.stopped_by.is_none() && self.seen_no_worse() {
            return f64::INFINITY;
        }
        // The children and the node's buffers are taken out while the node is assessed and
        // its subtree explored, and put back for the next node at this depth.
        let depth = self.prefix.len();
        let mut children = std::mem::take(&mut self.children_at[depth]);
        let mut buffers = std::mem::take(&mut self.buffers);
        let assessed = self.assess(&mut children, &mut buffers);
        self.buffers = buffers;
        let explored = match assessed {
            None => f64::INFINITY,
            Some(bound) if self.out_of_budget() => bound,
            Some(bound) => {
                let mut unexplored = f64::INFINITY;
                for &(time_s, flight, runway) in &children {
                    if self.out_of_budget() {
                        unexplored = unexplored.min(bound);
                        break;
                    }
                    self.push(flight, runway, time_s);
                    unexplored = unexplored.min(self.expand());
                    self.pop();
                }
                unexplored.max(bound)
            }
        };
        self.children_at[depth] = children;
        explored
    }

    /// The current prefix's children, sorted in the order they are explored, and its lower
    /// bound; None where the node is cut (a due time it can no longer keep, runways that
    /// cannot start what is left in time, a bound no better than the incumbent).
    fn assess(
        &self,
        children: &mut Vec<(Seconds, usize, usize)>,
        buffers: &mut NodeBuffers,
    ) -> Option<f64> {
        let flights = self.instance.flights();
        let last = self.last_time();
        // Each unscheduled flight's earliest start on each runway it may use.
        children.clear();
        let NodeBuffers {
            releases,
            free,
            latest,
            ..
        } = buffers;
        releases.iter_mut().for_each(Vec::clear);
        let mut targets = 0.0;
        // For the capacity check: each runway's earliest start for any flight left, and each
        // flight's latest start (a better makespan starts every flight before the best's).
        free.clear();
        free.resize(self.in_use.len(), f64::INFINITY);
        latest.clear();
        let better_than = match (&self.best, self.objective) {
            (Some(best), Objective::Makespan) => best.0 - IMPROVEMENT,
            _ => f64::INFINITY,
        };
        for flight in (0..flights.len()).filter(|&f| !self.scheduled[f]) {
            let candidate = self.waiting_for[flight] == 0;
            let mut soonest = f64::INFINITY;
            for runway in self.instance.runways_for(flight) {
                let after_prefix = self.after_prefix(flight, runway);
                let time_s = self.clear_of_frozen(flight, runway, after_prefix.max(last));
                soonest = soonest.min(time_s);
                free[runway] = free[runway].min(time_s);
                let twin_idle = self.twin[runway].is_some_and(|q| self.in_use[q] == 0);
                if candidate
                    && !twin_idle
                    && time_s <= flights[flight].due_s + TIME_EPS
                    && !self.better_before_last(flight, runway, after_prefix, time_s)
                {
                    children.push((time_s, flight, runway));
                }
            }
            let soonest = soonest.max(last);
            if soonest > flights[flight].due_s + TIME_EPS {
                return None; // it can no longer keep its due time
            }
            let op = flights[flight].operation.index();
            releases[op].push((soonest, self.min_gap_before[flight]));
            targets += flights[flight].target_s;
            latest.push((flights[flight].due_s.min(better_than), op));
        }
        if !self.capacity.holds(free, latest) {
            return None; // the runways cannot start them all in time
        }
        let bound = self.bound(releases, targets).max(self.floor);
        if self
            .best
            .as_ref()
            .is_some_and(|b| bound >= b.0 - IMPROVEMENT)
        {
            return None;
        }
        children.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(self.rank[a.1].cmp(&self.rank[b.1]))
                .then(a.2.cmp(&b.2))
        });
        Some(bound)
    }

    /// Whether a prefix explored before holds the same flights and leaves every completion at
    /// least as early and cheap (see [`memo`]); remembers this one otherwise.
    fn seen_no_worse(&mut self) -> bool {
        let Some(&last) = self.prefix.last() else {
            return false;
        };
        // What the rest of the search sees of a prefix: the flights placed (the key), the
        // last operation and the idle runways (which children are explored), and then only
        // times — its last start, the one before (where a flight may go before the last), and
        // for every runway and kind of flight still to place, the earliest start the prefix
        // allows it there (from the one before the last on: what a child or a move before the
        // last can use). Completions only ever take the later of those and their own
        // releases, so a prefix no later in any of them is no worse.
        let mut buffers = std::mem::take(&mut self.buffers);
        let NodeBuffers {
            shape, times, seen, ..
        } = &mut buffers;
        shape.clear();
        shape.extend([last.flight as u32, last.runway as u32]);
        shape.extend(self.in_use.chunks(32).map(|c| {
            c.iter()
                .enumerate()
                .fold(0u32, |m, (i, &u)| m | ((u == 0) as u32) << i)
        }));
        let horizon = last.time_s - self.instance.reach_s();
        let before_last = self
            .prefix
            .len()
            .checked_sub(2)
            .map_or(horizon, |i| self.prefix[i].time_s.max(horizon));
        times.clear();
        times.extend([last.time_s, before_last]);
        seen.clear();
        for flight in (0..self.scheduled.len()).filter(|&f| !self.scheduled[f]) {
            for runway in self.instance.runways_for(flight) {
                let kind = (runway, self.kind[flight]);
                if !seen.contains(&kind) {
                    seen.push(kind);
                    times.push(self.prefix_allows(flight, runway, before_last));
                }
            }
        }
        let cost = match self.objective {
            Objective::Makespan => 0.0,
            _ => self.cost,
        };
        let dominated = self.memo.dominated(&State {
            set: self.placed_set,
            shape,
            times,
            cost,
        });
        self.buffers = buffers;
        dominated
    }

    /// Whether appending `flight` on `runway` at `time_s` (its earliest after the prefix is
    /// `after_prefix`) is no better than putting it before the prefix's last operation,
    /// which is explored instead: the two do not constrain each other in either order, the
    /// last one need not go first (dominance), and there the flight starts strictly earlier,
    /// or at the same time and first in `rank` (so of two equal schedules one is explored).
    fn better_before_last(
        &self,
        flight: usize,
        runway: usize,
        after_prefix: Seconds,
        time_s: Seconds,
    ) -> bool {
        let Some(&last) = self.prefix.last() else {
            return false;
        };
        if runway == last.runway || self.dominated[last.flight].contains(&flight) {
            return false;
        }
        let instance = self.instance;
        let sep = instance.separation();
        let (a, b) = (
            instance.op_ref(last.flight, last.runway),
            instance.op_ref(flight, runway),
        );
        if sep.required_gap(&a, &b).is_some() || sep.required_gap(&b, &a).is_some() {
            return false;
        }
        let before_last = self
            .prefix
            .len()
            .checked_sub(2)
            .map_or(f64::NEG_INFINITY, |i| self.prefix[i].time_s);
        let there = self.clear_of_frozen(flight, runway, after_prefix.max(before_last));
        there < last.time_s - TIME_EPS
            || (there - last.time_s).abs() <= TIME_EPS
                && (time_s - last.time_s).abs() <= TIME_EPS
                && self.rank[flight] < self.rank[last.flight]
    }

    /// The runway relaxation (module comment): a lower bound on the objective of any
    /// completion of the prefix, from each remaining flight's earliest start now and the
    /// smallest gap it needs behind another of its operation.
    fn bound(&self, releases: &mut [Vec<(Seconds, Seconds)>; 2], targets: f64) -> f64 {
        let mut last_start = self.last_time().max(0.0);
        let mut sum_of_starts = 0.0;
        for op in Operation::ALL {
            let jobs = &mut releases[op.index()];
            if jobs.is_empty() {
                continue;
            }
            let runways = self.runways_taking[op.index()];
            jobs.sort_by(|a, b| a.0.total_cmp(&b.0));
            last_start = last_start.max(last_start_bound(jobs, runways));
            if self.objective != Objective::Makespan {
                sum_of_starts += starts_bound(jobs, runways).iter().sum::<f64>();
            }
        }
        match self.objective {
            Objective::Makespan => last_start,
            _ => self.cost + sum_of_starts - targets,
        }
    }

    fn push(&mut self, flight: usize, runway: usize, time_s: Seconds) {
        self.prefix.push(Step {
            flight,
            runway,
            time_s,
        });
        self.scheduled[flight] = true;
        self.placed_set ^= self.zobrist[flight];
        self.in_use[runway] += 1;
        self.cost += self.delay_cost(flight, time_s);
        for &b in &self.dominated[flight] {
            self.waiting_for[b] -= 1;
        }
    }

    fn pop(&mut self) {
        let step = self.prefix.pop().expect("a step to undo");
        self.scheduled[step.flight] = false;
        self.placed_set ^= self.zobrist[step.flight];
        self.in_use[step.runway] -= 1;
        self.cost -= self.delay_cost(step.flight, step.time_s);
        for &b in &self.dominated[step.flight] {
            self.waiting_for[b] += 1;
        }
    }
}

/// Order statistics of the starts of unit jobs `(release, gap)` sorted by release on
/// `runways` machines: the k-th start is at least the k-th release and the (k − m)-th start
/// plus the smallest gap.
fn starts_bound(jobs: &[(Seconds, Seconds)], runways: usize) -> Vec<Seconds> {
    let gap = jobs.iter().map(|j| j.1).fold(f64::INFINITY, f64::min);
    let gap = if gap.is_finite() { gap } else { 0.0 };
    let mut starts: Vec<Seconds> = Vec::with_capacity(jobs.len());
    for (k, &(release, _)) in jobs.iter().enumerate() {
        let start = if k >= runways {
            release.max(starts[k - runways] + gap)
        } else {
            release
        };
        starts.push(start);
    }
    starts
}

/// A lower bound on the last start of jobs `(release, gap before)` sorted by release on
/// `runways` machines. For each release time τ, the jobs released from τ on all start after
/// it: the busiest machine takes ⌈n/m⌉ of them, so after τ it needs at least the sum of the
/// ⌈n/m⌉ − 1 smallest gaps; and all machines together need every gap but the m largest
/// (the first job on each machine may follow the prefix), shared among m.
fn last_start_bound(jobs: &[(Seconds, Seconds)], runways: usize) -> Seconds {
    let mut best = jobs.last().map_or(0.0, |j| j.0);
    let mut gaps: Vec<Seconds> = Vec::with_capacity(jobs.len());
    let mut total = 0.0;
    for &(release, gap) in jobs.iter().rev() {
        let gap = if gap.is_finite() { gap } else { 0.0 };
        let at = gaps.partition_point(|&g| g < gap);
        gaps.insert(at, gap);
        total += gap;
        let n = gaps.len();
        let busiest = n.div_ceil(runways) - 1;
        let smallest: Seconds = gaps[..busiest].iter().sum();
        let largest: Seconds = gaps[n.saturating_sub(runways)..].iter().sum();
        let shared = (total - largest).max(0.0) / runways as f64;
        best = best.max(release + smallest.max(shared));
    }
    best
}

/// Fixed pseudo-random keys (splitmix64), so runs are reproducible.
fn zobrist_keys(n: usize) -> Vec<u128> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    (0..n)
        .map(|_| ((next() as u128) << 64) | next() as u128)
        .collect()
}

/// Per flight, an id shared by the flights the rules cannot tell apart as leaders: same
/// operation, class and occupancy under class-based separations; per-pair separations tell
/// every flight apart.
fn kinds(instance: &Instance, class_based: bool) -> Vec<u32> {
    let mut seen: Vec<(Operation, u8, u64)> = Vec::new();
    instance
        .flights()
        .iter()
        .enumerate()
        .map(|(i, f)| {
            if !class_based {
                return i as u32;
            }
            let key = (
                f.operation,
                f.wake_class.0,
                instance.occupancy_s()[i].to_bits(),
            );
            let id = seen.iter().position(|k| *k == key).unwrap_or_else(|| {
                seen.push(key);
                seen.len() - 1
            });
            id as u32
        })
        .collect()
}

/// The gap a follower needs after a leader on the same runway: separation and the leader's
/// occupancy.
fn same_runway_gap(instance: &Instance, leader: usize, follower: usize, runway: usize) -> f64 {
    let sep = instance
        .separation()
        .required_gap(
            &instance.op_ref(leader, runway),
            &instance.op_ref(follower, runway),
        )
        .unwrap_or(0.0);
    sep.max(instance.occupancy_s()[leader])
}

/// Whether some optimum has `a` before `b`: the rules cannot tell them apart (class-based
/// separations, same operation, class and occupancy) and `a` is ready, due and (for
/// deviation) targeted no later; exact ties go by rank.
fn precedes(
    instance: &Instance,
    objective: Objective,
    release: &[Seconds],
    rank: &[usize],
    a: usize,
    b: usize,
) -> bool {
    let (fa, fb) = (&instance.flights()[a], &instance.flights()[b]);
    let alike = fa.operation == fb.operation
        && fa.wake_class == fb.wake_class
        && instance.occupancy_s()[a] == instance.occupancy_s()[b];
    let no_later = |x: f64, y: f64| x <= y;
    alike
        && no_later(release[a], release[b])
        && no_later(fa.due_s, fb.due_s)
        && (objective == Objective::Makespan || no_later(fa.target_s, fb.target_s))
        && rank[a] < rank[b]
}

/// Runways `q < r` that nothing tells apart: the same operations, nothing frozen on either,
/// and the same rules towards every other runway and between themselves.
fn twins(instance: &Instance, frozen: &[Vec<Placed>], q: usize, r: usize) -> bool {
    let runways = instance.runways();
    if runways[q].arrivals != runways[r].arrivals
        || runways[q].departures != runways[r].departures
        || !frozen[q].is_empty()
        || !frozen[r].is_empty()
    {
        return false;
    }
    match instance.separation() {
        SeparationModel::PerPair { .. } => true,
        SeparationModel::Wake {
            runways: count,
            cross,
            ..
        } => {
            let rule = |a: usize, b: usize| cross[a * count + b];
            (0..*count)
                .filter(|&o| o != q && o != r)
                .all(|o| rule(q, o) == rule(r, o) && rule(o, q) == rule(o, r))
                && rule(q, r) == rule(r, q)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The deadline tests from a poor schedule and a low bound on an IAD window the tree
    /// proves (scenario 1 seed 1 window 0, optimum 1158.6 s): halving finds better schedules
    /// and raises the bound until the closing test proves the optimum.
    #[test]
    fn deadline_tests_halve_their_way_to_the_optimum() {
        let airport = crate::airport::Airport::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../config/airports/iad.toml"),
        )
        .unwrap();
        let spec = airport.scenario(1).unwrap().clone();
        let config = crate::settings::CoreConfig::default();
        let instance = crate::traffic::generate(&airport, &spec, &config, 1, Some(0)).unwrap();
        let budget = ExactBudget {
            nodes: Some(1_000_000),
            wall_ms: None,
        };
        let start = || {
            report_of(
                Objective::Makespan,
                0,
                Some(1400.0),
                900.0,
                false,
                None,
                budget,
            )
        };
        let (timetable, report) = deadline_tests(&instance, None, start(), 1_000_000, None);
        assert!(report.proven, "{report:?}");
        assert_eq!(report.value, Some(1158.6));
        assert_eq!(report.lower_bound, 1158.6);
        assert!(report.nodes > 0 && report.nodes < 1_000_000);
        let schedule = timetable.expect("the schedule the tests found").schedule;
        assert!(crate::checker::check(&instance, &schedule).is_empty());
        assert!((Objective::Makespan.value(&instance, &schedule) - 1158.6).abs() < 1e-6);
        // Without nodes nothing changes.
        let (_, report) = deadline_tests(&instance, None, start(), 0, None);
        assert_eq!((report.value, report.lower_bound), (Some(1400.0), 900.0));
    }

    #[test]
    fn the_relaxation_bounds_follow_the_busiest_runway_and_the_shared_load() {
        // Four jobs released at 0 with gaps 60 on two runways: two per runway, one gap each.
        let jobs = [(0.0, 60.0); 4];
        assert_eq!(last_start_bound(&jobs, 2), 60.0);
        assert_eq!(starts_bound(&jobs, 2), vec![0.0, 0.0, 60.0, 60.0]);
        // One runway: a chain of three gaps; a late release dominates when it is late enough.
        assert_eq!(last_start_bound(&jobs, 1), 180.0);
        let late = [(0.0, 60.0), (0.0, 60.0), (500.0, 60.0)];
        assert_eq!(last_start_bound(&late, 1), 500.0);
        // Different gaps: the busiest runway pays its smallest ones (60 + 60 of 60, 60, 150).
        let mixed = [(0.0, 150.0), (0.0, 60.0), (0.0, 60.0)];
        assert_eq!(last_start_bound(&mixed, 1), 120.0);
    }
}
