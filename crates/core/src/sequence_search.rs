//! Iterated local search over runway sequences, for the OR-Library earliness/tardiness cost
//! where runways do not constrain each other and nothing is frozen ([`applies`]), or for the
//! makespan, which steps past frozen operations and times runways that constrain each other
//! together ([`Goal`]).
//!
//! The general search re-times every runway of every candidate with the timetabler, never
//! before target. Here a candidate differs from the current schedule on one or two runways,
//! and only those are re-timed, each by the chain dynamic program of [`retime`] (optimal
//! times, early landings included, when only consecutive flights' gaps bind). Where the
//! chain's times leave a pair further apart too close (separations that are not
//! triangular), the gap before that pair's follower is widened until the gaps between them
//! add up to the pair's, and the chain is solved again: always feasible, optimal when
//! nothing needed widening. The unrepaired chain is a lower bound; a candidate whose bounds
//! straddle the gain it must beat is timed by the exact linear program where its runway is
//! short (see [`EXACT_TIMING_LEN`]). Moves: relocate a flight to any usable runway within a few
//! positions of where its target would put it, or swap two flights close in sequence. A
//! local optimum is perturbed (a short segment of one runway shuffled, one of its flights
//! moved to another runway) and the search goes on from the best found. The best is finally
//! timed by the exact program over all pairs.
//!
//! For the makespan every flight goes as early as its sequence allows (exact for a fixed
//! sequence, so the bounds coincide). Runways that constrain each other (close parallels)
//! are timed as one group whenever one of them changes, their sequences merged one head at
//! a time by a one-step lookahead ([`RunwayTimer::time_together`]); the search returns the
//! times it scored. The makespan alone is flat — most moves leave the
//! latest runway's end where it was — so a schedule's score adds, far below it, the sum of
//! the runways' ends and then of all start times: moves that free a runway earlier or
//! compact a queue count, and open the room a later move needs to lower the makespan.
//!
//! Every re-timed runway counts as one evaluation, so an evaluation budget gives the same
//! schedule on any machine; all choices come from the seeded stream.

use rand::Rng;
use rand::seq::SliceRandom;

use crate::model::{Instance, Schedule, Slot};
use crate::retime;
use crate::rng::seeded;
use crate::search::Budget;
use crate::timetable::{
    Cause, Placed, Placement, TIME_EPS, Timetable, TimetableBuilder, TimingPolicy,
    frozen_by_runway, step_past_fixed,
};

/// Positions either side of a flight's anchor that moves try.
const REACH: usize = 5;
/// Longest runway sequence whose candidates are timed by the exact program when the
/// repaired chain may be above it (beyond, the program's cost outgrows what it finds: on
/// 100–200-flight runways five times the time for no better schedule).
const EXACT_TIMING_LEN: usize = 64;
/// Longest runway sequence whose candidates are timed whole; longer ones are re-timed only
/// around their change ([`RunwayTimer::bounds_near`]): on 250–500-flight runways the whole
/// chain was most of an evaluation's cost.
const WHOLE_TIMING_LEN: usize = EXACT_TIMING_LEN;
/// A link is slack when its flights are further apart than their gap by more than this
/// (seconds): the solved times carry rounding.
const SLACK: f64 = 1e-6;
/// Longest segment a perturbation shuffles.
const SHUFFLE_LEN: usize = 6;
/// What the search minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    /// The OR-Library weighted earliness and tardiness; flights may go before target.
    EtCost,
    /// The latest start, every flight as early as its ready time and sequence allow.
    Makespan,
}

/// Weights of a makespan score: the latest end, then the sum of the runways' ends, then the
/// sum of start times (seconds). A second of makespan outweighs what one move can change
/// below it on the windows rosa plans.
const MAKESPAN_WEIGHTS: [f64; 3] = [1e4, 1e2, 1.0];

impl Goal {
    /// A change must gain at least this much to count (score units).
    fn eps(self) -> f64 {
        match self {
            Goal::EtCost => 1e-7,
            Goal::Makespan => 1e-6,
        }
    }

    /// The score of runways of these values (lower is better).
    fn score(self, values: impl Iterator<Item = RunwayValue>) -> f64 {
        match self {
            Goal::EtCost => values.map(|v| v.cost).sum(),
            Goal::Makespan => {
                let (mut latest, mut ends, mut starts) = (0.0, 0.0, 0.0);
                for v in values {
                    latest = f64::max(latest, v.last);
                    ends += v.last;
                    starts += v.cost;
                }
                let [a, b, c] = MAKESPAN_WEIGHTS;
                a * latest + b * ends + c * starts
            }
        }
    }
}

/// Whether the search applies: for the et-cost, runways that do not constrain each other,
/// nothing frozen and every flight with cost weights; the makespan always (it steps past
/// frozen operations and times dependent runways together).
pub fn applies(instance: &Instance, goal: Goal) -> bool {
    match goal {
        Goal::EtCost => retime::applies(instance),
        Goal::Makespan => true,
    }
}

/// The best schedule found from `starts` (complete schedules of `instance`), with the
/// evaluations used; None when the instance is out of scope or no start can be timed.
pub fn search(
    instance: &Instance,
    goal: Goal,
    starts: &[&Schedule],
    budget: Budget,
    seed: u64,
) -> Option<(Timetable, u64)> {
    if !applies(instance, goal) || instance.flights().is_empty() {
        return None;
    }
    let started = std::time::Instant::now();
    let mut timer = RunwayTimer::new(instance, goal, budget, started);
    let eps = goal.eps();
    let mut current = starts
        .iter()
        .map(|s| s.sequences(instance.runways().len()))
        .chain(std::iter::once(by_target_greedy(&mut timer)))
        .filter_map(|runs| State::new(&mut timer, runs))
        .min_by(|a, b| a.total(goal).total_cmp(&b.total(goal)))?;
    let mut rng = seeded(seed);
    let everyone: Vec<usize> = (0..instance.flights().len()).collect();
    descend(&mut timer, &mut current, &mut rng, everyone);
    let mut best = current.clone();
    while !timer.spent() && best.total(goal) > eps {
        let kicked = perturb(&mut timer, &mut current, &mut rng);
        if kicked.is_empty() {
            break; // no runway holds two flights: nothing to reorder or move
        }
        descend(&mut timer, &mut current, &mut rng, kicked);
        if current.total(goal) < best.total(goal) - eps {
            best = current.clone();
        } else if current.total(goal) > best.total(goal) + eps {
            current = best.clone();
        }
    }
    let timetable = best.timetable(&mut timer)?;
    Some((timetable, timer.evaluations))
}

/// Times runway sequences and counts it.
struct RunwayTimer<'a> {
    instance: &'a Instance,
    goal: Goal,
    /// Per runway, the required gap from leader a to follower b at `a * n + b`.
    gaps: Vec<Vec<f64>>,
    /// Per runway, the longest gap: pairs further apart than that in time never bind.
    longest: Vec<f64>,
    /// Per runway, the operations frozen by earlier windows, in time order.
    frozen: Vec<Vec<Placed>>,
    /// Per runway, the runways timed with it (ascending): those it constrains or is
    /// constrained by, directly or through another; just itself on independent runways.
    linked: Vec<Vec<usize>>,
    evaluations: u64,
    budget: Budget,
    started: std::time::Instant,
}

impl<'a> RunwayTimer<'a> {
    fn new(
        instance: &'a Instance,
        goal: Goal,
        budget: Budget,
        started: std::time::Instant,
    ) -> Self {
        let n = instance.flights().len();
        let gaps: Vec<Vec<f64>> = (0..instance.runways().len())
            .map(|r| {
                (0..n * n)
                    .map(|k| retime::gap(instance, r, k / n, k % n))
                    .collect()
            })
            .collect();
        let longest = gaps
            .iter()
            .map(|g| g.iter().copied().fold(0.0, f64::max))
            .collect();
        RunwayTimer {
            instance,
            goal,
            gaps,
            longest,
            frozen: frozen_by_runway(instance),
            linked: linked_runways(instance),
            evaluations: 0,
            budget,
            started,
        }
    }

    /// Whether `runway` is timed together with others.
    fn is_linked(&self, runway: usize) -> bool {
        self.linked[runway].len() > 1
    }

    /// The earliest times of `runs`, the sequences of the dependent runways `group`
    /// (ascending), merged one head at a time: the one after which the heads' latest start
    /// (it ahead of the others, each pushed past it where their pair's rule forbids) is
    /// earliest; ties to the one that can start first ([`crate::timetable::timetable_sequences`]'s
    /// rule), then to the lower runway. With each runway's value; None past a due time. One
    /// evaluation per runway.
    fn time_together(
        &mut self,
        group: &[usize],
        runs: &[&[usize]],
    ) -> Option<Vec<(Vec<f64>, RunwayValue)>> {
        self.evaluations += group.len() as u64;
        let mut builder = TimetableBuilder::new(self.instance, TimingPolicy::Earliest);
        let mut times: Vec<Vec<f64>> = runs
            .iter()
            .map(|run| Vec::with_capacity(run.len()))
            .collect();
        loop {
            let heads: Vec<(usize, usize, Placement)> = group
                .iter()
                .zip(runs)
                .enumerate()
                .filter_map(|(i, (&runway, run))| {
                    run.get(times[i].len())
                        .map(|&flight| (i, flight, builder.earliest(flight, runway)))
                })
                .collect();
            // The head after which the latest of the heads' starts is earliest, then the one
            // that can start first (the timetabler's rule): close parallels often separate a
            // pair in one order only (IAD's 2 500 ft rule: departure then arrival as on one
            // runway, arrival then departure free), so the head that can go first may hold
            // the other back longer than it would wait itself.
            let sep = self.instance.separation();
            let mut next: Option<((usize, usize, Placement), f64)> = None;
            for &(i, flight, at) in &heads {
                let me = self.instance.op_ref(flight, at.runway);
                let latest = heads
                    .iter()
                    .filter(|h| h.0 != i)
                    .map(|&(_, other, its)| {
                        let them = self.instance.op_ref(other, its.runway);
                        let ahead = sep.required_gap(&me, &them);
                        let behind = sep.required_gap(&them, &me);
                        let lo = at.time_s - behind.unwrap_or(0.0);
                        let hi = at.time_s + ahead.unwrap_or(0.0);
                        let inside = (ahead.is_some() || behind.is_some())
                            && its.time_s > lo + TIME_EPS
                            && its.time_s < hi - TIME_EPS;
                        if inside { hi } else { its.time_s }
                    })
                    .fold(at.time_s, f64::max);
                let better = next.is_none_or(|(n, n_latest)| {
                    latest < n_latest - TIME_EPS
                        || latest <= n_latest + TIME_EPS && at.time_s < n.2.time_s - TIME_EPS
                });
                if better {
                    next = Some(((i, flight, at), latest));
                }
            }
            let Some(((i, flight, at), _)) = next else {
                break;
            };
            if at.time_s > self.instance.flights()[flight].due_s + 1e-6 {
                return None;
            }
            builder.commit(flight, at);
            times[i].push(at.time_s);
        }
        Some(
            runs.iter()
                .zip(times)
                .map(|(run, times)| {
                    let value = self.cost_of(run, &times);
                    (times, value)
                })
                .collect(),
        )
    }

    /// [`Self::time_together`] of the group of `runway` at its sequences in `runs` (every
    /// runway's): each member with its times and value.
    fn time_group(
        &mut self,
        runway: usize,
        runs: &[Vec<usize>],
    ) -> Option<Vec<(usize, Vec<f64>, RunwayValue)>> {
        let group = self.linked[runway].clone();
        let members: Vec<&[usize]> = group.iter().map(|&g| runs[g].as_slice()).collect();
        let timed = self.time_together(&group, &members)?;
        Some(
            group
                .into_iter()
                .zip(timed)
                .map(|(g, (times, value))| (g, times, value))
                .collect(),
        )
    }

    /// The parts of the change that puts the runways of `changed` (distinct) at their new
    /// sequences: each runway timed around its change, or, where runways constrain each
    /// other, every runway of its group timed together (the unchanged ones at their current
    /// sequences, their times moved by the change). None if no times fit.
    fn retimed(&mut self, state: &State, changed: Vec<(usize, Vec<usize>)>) -> Option<Vec<Part>> {
        let mut parts: Vec<Part> = Vec::with_capacity(changed.len());
        let mut groups: Vec<usize> = Vec::new();
        for (r, run) in &changed {
            if !self.is_linked(*r) {
                let (bounds, times) = self.bounds_near(*r, state.timed(*r), run)?;
                parts.push((*r, run.clone(), bounds, times));
            } else if !groups.contains(&self.linked[*r][0]) {
                groups.push(self.linked[*r][0]);
            }
        }
        for leader in groups {
            let group = self.linked[leader].clone();
            let runs: Vec<&[usize]> = group
                .iter()
                .map(|&g| {
                    changed
                        .iter()
                        .find(|c| c.0 == g)
                        .map_or(state.runs[g].as_slice(), |c| c.1.as_slice())
                })
                .collect();
            let timed = self.time_together(&group, &runs)?;
            for ((&g, run), (times, value)) in group.iter().zip(runs).zip(timed) {
                let bounds = Bounds {
                    lower: value,
                    upper: value,
                };
                parts.push((g, run.to_vec(), bounds, times));
            }
        }
        Some(parts)
    }

    /// The time a flight's natural place in a sequence is ordered by: its target for the
    /// et-cost, its ready time for the makespan.
    fn key(&self, flight: usize) -> f64 {
        let flight = &self.instance.flights()[flight];
        match self.goal {
            Goal::EtCost => flight.target_s,
            Goal::Makespan => flight.ready_s,
        }
    }

    fn spent(&self) -> bool {
        self.evaluations >= self.budget.evaluations
            || self
                .budget
                .wall
                .is_some_and(|wall| self.started.elapsed() >= wall)
    }

    /// Consecutive gaps of `sequence` on `runway`, each widened so that with them every
    /// earlier flight is at least its own gap ahead.
    fn consecutive_gaps(&self, runway: usize, sequence: &[usize]) -> Vec<f64> {
        let n = self.instance.flights().len();
        let gaps = &self.gaps[runway];
        let longest = self.longest[runway];
        let mut consecutive: Vec<f64> = Vec::with_capacity(sequence.len().saturating_sub(1));
        for j in 1..sequence.len() {
            let follower = sequence[j];
            let mut i = j - 1;
            let mut needed = gaps[sequence[i] * n + follower];
            // `between`: the consecutive gaps from i to j − 1.
            let mut between = 0.0;
            while i > 0 && between < longest {
                between += consecutive[i - 1];
                i -= 1;
                needed = f64::max(needed, gaps[sequence[i] * n + follower] - between);
            }
            consecutive.push(needed);
        }
        consecutive
    }

    /// What `times` for `sequence` cost (for the makespan, the sum of the times).
    fn cost_of(&self, sequence: &[usize], times: &[f64]) -> RunwayValue {
        let flights = self.instance.flights();
        let last = times.iter().copied().fold(0.0, f64::max);
        let cost = match self.goal {
            Goal::Makespan => times.iter().sum(),
            Goal::EtCost => sequence
                .iter()
                .zip(times)
                .map(|(&f, &t)| {
                    let flight = &flights[f];
                    let weights = flight.cost.expect("in scope: every flight has weights");
                    weights.early * (flight.target_s - t).max(0.0)
                        + weights.late * (t - flight.target_s).max(0.0)
                })
                .sum(),
        };
        RunwayValue { cost, last }
    }

    /// Each flight of `sequence` on `runway` as early as its ready time and every flight
    /// ahead of it allow (the optimal times for the makespan), or None past a due time.
    fn earliest_times(&self, runway: usize, sequence: &[usize]) -> Option<Vec<f64>> {
        let n = self.instance.flights().len();
        let (gaps, longest) = (&self.gaps[runway], self.longest[runway]);
        let mut times: Vec<f64> = Vec::with_capacity(sequence.len());
        for (j, &f) in sequence.iter().enumerate() {
            let flight = &self.instance.flights()[f];
            let mut t = flight.ready_s;
            for i in (0..j).rev() {
                t = t.max(times[i] + gaps[sequence[i] * n + f]);
                if times[j - 1] - times[i] >= longest {
                    break; // anything earlier is further ahead than any gap
                }
            }
            if !self.frozen[runway].is_empty() || !self.instance.closures_on(runway).is_empty() {
                // Later only: every gap to the flights ahead still holds.
                let start = Placement {
                    runway,
                    time_s: t,
                    cause: Cause::Ready,
                    leader_time_s: None,
                };
                let own = std::iter::once((self.frozen[runway].as_slice(), true));
                t = step_past_fixed(self.instance, f, start, own).time_s;
            }
            if t > flight.due_s + 1e-6 {
                return None;
            }
            times.push(t);
        }
        Some(times)
    }

    /// Feasible times of `sequence` on `runway` (optimal when the separations are
    /// triangular, always for the makespan) and their cost, or None if none were found.
    fn time(&mut self, runway: usize, sequence: &[usize]) -> Option<(Vec<f64>, RunwayValue)> {
        self.evaluations += 1;
        if self.goal == Goal::Makespan {
            let times = self.earliest_times(runway, sequence)?;
            let value = self.cost_of(sequence, &times);
            return Some((times, value));
        }
        let consecutive = self.raw_gaps(runway, sequence);
        let relaxed = retime::chain_times(self.instance, sequence, &consecutive)?;
        self.repaired(runway, sequence, consecutive, relaxed)
    }

    /// The consecutive gaps of `sequence` on `runway`.
    fn raw_gaps(&self, runway: usize, sequence: &[usize]) -> Vec<f64> {
        let n = self.instance.flights().len();
        let gaps = &self.gaps[runway];
        sequence.windows(2).map(|w| gaps[w[0] * n + w[1]]).collect()
    }

    /// Feasible times from the chain's `times` under `consecutive` gaps: while some pair
    /// further apart is too close, the gap just before its follower grows until the gaps
    /// between them add up to that pair's (so it holds whatever the times), and the chain is
    /// solved again. Widening only where a pair is broken stays closer to the optimum than
    /// widening every pair that could be; after a few rounds every pair is widened.
    fn repaired(
        &self,
        runway: usize,
        sequence: &[usize],
        mut consecutive: Vec<f64>,
        mut times: Vec<f64>,
    ) -> Option<(Vec<f64>, RunwayValue)> {
        const ROUNDS: usize = 6;
        let n = self.instance.flights().len();
        let (gaps, longest) = (&self.gaps[runway], self.longest[runway]);
        for _ in 0..ROUNDS {
            let mut widened = false;
            for j in 2..sequence.len() {
                let mut between = consecutive[j - 2];
                for i in (0..j - 1).rev() {
                    if times[j] - times[i] >= longest {
                        break;
                    }
                    let needed = gaps[sequence[i] * n + sequence[j]];
                    if times[j] - times[i] < needed - 1e-6 {
                        consecutive[j - 1] = consecutive[j - 1].max(needed - between);
                        widened = true;
                    }
                    if i > 0 {
                        between += consecutive[i - 1];
                    }
                }
            }
            if !widened {
                let cost = self.cost_of(sequence, &times);
                return Some((times, cost));
            }
            times = retime::chain_times(self.instance, sequence, &consecutive)?;
        }
        let consecutive = self.consecutive_gaps(runway, sequence);
        let times = retime::chain_times(self.instance, sequence, &consecutive)?;
        let cost = self.cost_of(sequence, &times);
        Some((times, cost))
    }

    /// The optimal times of `sequence` on `runway` over all pairs (the relaxation where it
    /// keeps them, else the linear program). For the makespan these are the earliest times the
    /// search already scored, so finding them again costs no evaluation.
    fn exact_times(&mut self, runway: usize, sequence: &[usize]) -> Option<Vec<f64>> {
        if self.goal == Goal::Makespan {
            return self.earliest_times(runway, sequence);
        }
        self.evaluations += 1;
        let n = self.instance.flights().len();
        let gaps = &self.gaps[runway];
        let pairs: Vec<Vec<f64>> = sequence
            .iter()
            .map(|&a| sequence.iter().map(|&b| gaps[a * n + b]).collect())
            .collect();
        retime::exact_times(self.instance, sequence, &pairs)
    }

    /// The feasible-times cost of `sequence` (widened gaps; triangular-exact, cheap).
    fn cost(&mut self, runway: usize, sequence: &[usize]) -> Option<RunwayValue> {
        self.time(runway, sequence).map(|(_, cost)| cost)
    }

    /// The cost of `sequence` on `runway` between a lower bound (the consecutive gaps alone:
    /// a relaxation) and an upper one (the repaired, feasible times; infinite when those fit
    /// no window); equal when nothing needed repair. None if not even the relaxation fits.
    /// With the times of the upper one (the relaxation's where none are feasible).
    fn bounds_timed(&mut self, runway: usize, sequence: &[usize]) -> Option<(Bounds, Vec<f64>)> {
        if self.goal == Goal::Makespan {
            let (times, value) = self.time(runway, sequence)?;
            let bounds = Bounds {
                lower: value,
                upper: value,
            };
            return Some((bounds, times));
        }
        self.evaluations += 1;
        let consecutive = self.raw_gaps(runway, sequence);
        let relaxed = retime::chain_times(self.instance, sequence, &consecutive)?;
        let lower = self.cost_of(sequence, &relaxed);
        Some(
            match self.repaired(runway, sequence, consecutive, relaxed.clone()) {
                Some((times, upper)) => (Bounds { lower, upper }, times),
                None => {
                    let upper = RunwayValue::INFEASIBLE;
                    (Bounds { lower, upper }, relaxed)
                }
            },
        )
    }

    /// [`Self::bounds_timed`] of `new`, a change to `current` (timed by the chain), re-timing
    /// only the flights around the change: the shortest stretch that contains it and is
    /// bounded by links where `current`'s times are slack. Past such a link the flights on
    /// either side are optimal on their own, so when the stretch, timed on its own, keeps its
    /// gaps to the unchanged flights, the times together are optimal for `new` (they are
    /// optimal for the problem without those two links and fit them). Otherwise the stretch
    /// grows to the next slack link and is timed again. Exact where the chain is (triangular
    /// separations); elsewhere the repaired times, feasible over all pairs. Short runways
    /// and the makespan are timed whole.
    fn bounds_near(
        &mut self,
        runway: usize,
        current: (&[usize], &[f64]),
        new: &[usize],
    ) -> Option<(Bounds, Vec<f64>)> {
        let (old, old_times) = current;
        if self.goal != Goal::EtCost
            || new.len() <= WHOLE_TIMING_LEN
            || old.len() != old_times.len()
        {
            return self.bounds_timed(runway, new);
        }
        let common = old.len().min(new.len());
        let first = (0..common).find(|&k| old[k] != new[k]).unwrap_or(common);
        let same_tail = (0..common - first)
            .take_while(|&k| old[old.len() - 1 - k] == new[new.len() - 1 - k])
            .count();
        // The stretch is new[from..to], in place of old[from..old_to].
        let mut from = self.slack_link_at_or_before(runway, current, first);
        let mut old_to = self.slack_link_at_or_after(runway, current, old.len() - same_tail);
        self.evaluations += 1;
        loop {
            let to = old_to + new.len() - old.len();
            let stretch = &new[from..to];
            let consecutive = self.raw_gaps(runway, stretch);
            let relaxed = retime::chain_times(self.instance, stretch, &consecutive)?;
            let lower = self.cost_of(stretch, &relaxed).cost;
            let Some((times, upper)) = self.repaired(runway, stretch, consecutive, relaxed.clone())
            else {
                self.evaluations -= 1; // counted again by the whole timing
                return self.bounds_timed(runway, new);
            };
            let mut all = Vec::with_capacity(new.len());
            all.extend_from_slice(&old_times[..from]);
            all.extend_from_slice(&times);
            all.extend_from_slice(&old_times[old_to..]);
            let left_holds = from == 0 || self.keeps_gaps_across(runway, new, &all, from);
            let right_holds = old_to == old.len() || self.keeps_gaps_across(runway, new, &all, to);
            if left_holds && right_holds {
                let value = self.cost_of(new, &all);
                let lower = RunwayValue {
                    cost: value.cost - upper.cost + lower,
                    ..value
                };
                return Some((
                    Bounds {
                        lower,
                        upper: value,
                    },
                    all,
                ));
            }
            if !left_holds {
                from = self.slack_link_at_or_before(runway, current, from - 1);
            }
            if !right_holds {
                old_to = self.slack_link_at_or_after(runway, current, old_to + 1);
            }
        }
    }

    /// Whether the link before position `k` of `run` (timed `times`) is slack: every pair
    /// across it further apart than its gap. Always at either end.
    fn slack_link(&self, runway: usize, run: &[usize], times: &[f64], k: usize) -> bool {
        k >= run.len() || self.room_across(runway, run, times, k) > SLACK
    }

    /// Whether `times` keep every gap between a flight of `run` before position `k` and one
    /// from `k` on.
    fn keeps_gaps_across(&self, runway: usize, run: &[usize], times: &[f64], k: usize) -> bool {
        self.room_across(runway, run, times, k) >= -1e-6
    }

    /// The least time beyond its gap between a flight of `run` before position `k` and one
    /// from `k` on (infinite when none is that close, or at either end).
    fn room_across(&self, runway: usize, run: &[usize], times: &[f64], k: usize) -> f64 {
        let n = self.instance.flights().len();
        let (gaps, longest) = (&self.gaps[runway], self.longest[runway]);
        let mut room = f64::INFINITY;
        if k == 0 {
            return room;
        }
        for j in k..run.len() {
            if times[j] - times[k - 1] >= longest {
                break;
            }
            for i in (0..k).rev() {
                let apart = times[j] - times[i];
                if apart >= longest {
                    break;
                }
                room = room.min(apart - gaps[run[i] * n + run[j]]);
            }
        }
        room
    }

    /// The last slack link of `current` at or before position `k`.
    fn slack_link_at_or_before(
        &self,
        runway: usize,
        current: (&[usize], &[f64]),
        k: usize,
    ) -> usize {
        self.first_slack_link(runway, current, (0..=k).rev(), 0)
    }

    /// The first slack link of `current` at or after position `k` (at most its length).
    fn slack_link_at_or_after(
        &self,
        runway: usize,
        current: (&[usize], &[f64]),
        k: usize,
    ) -> usize {
        let len = current.0.len();
        self.first_slack_link(runway, current, k.min(len)..=len, len)
    }

    /// The first of `positions` whose link in `current` is slack, else `otherwise`.
    fn first_slack_link(
        &self,
        runway: usize,
        current: (&[usize], &[f64]),
        mut positions: impl Iterator<Item = usize>,
        otherwise: usize,
    ) -> usize {
        let (run, times) = current;
        positions
            .find(|&k| self.slack_link(runway, run, times, k))
            .unwrap_or(otherwise)
    }

    /// The optimal cost of `sequence` over all pairs: the exact program where the bounds
    /// differ and the runway is short enough for it to be cheap, else the upper bound.
    fn settle(&mut self, runway: usize, sequence: &[usize], bounds: Bounds) -> RunwayValue {
        let eps = self.goal.eps();
        if bounds.upper.cost <= bounds.lower.cost + eps || sequence.len() > EXACT_TIMING_LEN {
            return bounds.upper;
        }
        let exact = self
            .exact_times(runway, sequence)
            .map_or(RunwayValue::INFEASIBLE, |times| {
                self.cost_of(sequence, &times)
            });
        if exact.cost < bounds.upper.cost {
            exact
        } else {
            bounds.upper
        }
    }
}

/// What one runway's timing costs (for the makespan, the sum of its start times) and its
/// last start.
#[derive(Debug, Clone, Copy)]
struct RunwayValue {
    cost: f64,
    last: f64,
}

impl RunwayValue {
    /// No times fit.
    const INFEASIBLE: RunwayValue = RunwayValue {
        cost: f64::INFINITY,
        last: f64::INFINITY,
    };
}

/// What timing one runway's sequence costs at least and at most.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lower: RunwayValue,
    upper: RunwayValue,
}

/// Runway sequences, their costs and the times those costs are of (for the makespan and
/// the et-cost's feasible times; a short runway's cost may be the exact program's, below).
#[derive(Clone)]
struct State {
    runs: Vec<Vec<usize>>,
    costs: Vec<RunwayValue>,
    times: Vec<Vec<f64>>,
}

impl State {
    fn new(timer: &mut RunwayTimer, runs: Vec<Vec<usize>>) -> Option<State> {
        let placed: usize = runs.iter().map(Vec::len).sum();
        if placed != timer.instance.flights().len() {
            return None;
        }
        let mut costs = vec![RunwayValue::INFEASIBLE; runs.len()];
        let mut times = vec![Vec::new(); runs.len()];
        for (r, run) in runs.iter().enumerate() {
            if timer.is_linked(r) {
                if timer.linked[r][0] == r {
                    for (g, t, value) in timer.time_group(r, &runs)? {
                        costs[g] = value;
                        times[g] = t;
                    }
                }
                continue;
            }
            let (bounds, timed) = timer.bounds_timed(r, run)?;
            let cost = timer.settle(r, run, bounds);
            if !cost.cost.is_finite() {
                return None;
            }
            costs[r] = cost;
            times[r] = timed;
        }
        Some(State { runs, costs, times })
    }

    /// Runway `r`'s sequence and times.
    fn timed(&self, r: usize) -> (&[usize], &[f64]) {
        (&self.runs[r], &self.times[r])
    }

    /// Puts runway `r` at `run`, timed `times` at `cost`.
    fn set(&mut self, r: usize, run: Vec<usize>, cost: RunwayValue, times: Vec<f64>) {
        self.runs[r] = run;
        self.costs[r] = cost;
        self.times[r] = times;
    }

    /// Makes the change of `parts` at their feasible costs, if every one has them.
    fn apply(&mut self, parts: Option<Vec<Part>>) {
        let Some(parts) = parts else { return };
        if parts.iter().all(|p| p.2.upper.cost.is_finite()) {
            for (r, run, bounds, times) in parts {
                self.set(r, run, bounds.upper, times);
            }
        }
    }

    fn total(&self, goal: Goal) -> f64 {
        goal.score(self.costs.iter().copied())
    }

    /// The score with the runways of `changed` at these values instead.
    fn total_with(&self, goal: Goal, changed: &[(usize, RunwayValue)]) -> f64 {
        goal.score((0..self.costs.len()).map(|r| {
            changed
                .iter()
                .rev()
                .find(|c| c.0 == r)
                .map_or(self.costs[r], |c| c.1)
        }))
    }

    fn timetable(&self, timer: &mut RunwayTimer) -> Option<Timetable> {
        let mut slots = Vec::with_capacity(timer.instance.flights().len());
        for (r, run) in self.runs.iter().enumerate() {
            let times = if timer.is_linked(r) {
                // Kept in step with the sequences by every change (the earliest times).
                self.times[r].clone()
            } else {
                match timer.exact_times(r, run) {
                    Some(times) => times,
                    None => timer.time(r, run)?.0,
                }
            };
            // Positions are the sequence's: with a zero gap two flights may share a time,
            // and their order is then the one the gaps were kept in.
            slots.extend(
                run.iter()
                    .zip(times)
                    .enumerate()
                    .map(|(position, (&flight, time_s))| Slot {
                        flight,
                        runway: r,
                        position,
                        time_s,
                    }),
            );
        }
        slots.sort_by_key(|s| s.flight);
        Some(Timetable {
            schedule: Schedule { slots },
            late: Vec::new(),
        })
    }
}

/// Per runway, the runways linked to it by separations across them, directly or through
/// others, itself included (ascending).
fn linked_runways(instance: &Instance) -> Vec<Vec<usize>> {
    let n = instance.runways().len();
    let mut linked: Vec<Vec<usize>> = Vec::with_capacity(n);
    for r in 0..n {
        let mut group = vec![r];
        let mut k = 0;
        while k < group.len() {
            for &d in instance.dependent_runways(group[k]) {
                if !group.contains(&d) {
                    group.push(d);
                }
            }
            k += 1;
        }
        group.sort_unstable();
        linked.push(group);
    }
    linked
}

/// Flights in order of their [`RunwayTimer::key`], each appended to the runway where it adds
/// the least cost.
fn by_target_greedy(timer: &mut RunwayTimer) -> Vec<Vec<usize>> {
    let instance = timer.instance;
    let mut order: Vec<usize> = (0..instance.flights().len()).collect();
    order.sort_by(|&a, &b| timer.key(a).total_cmp(&timer.key(b)).then(a.cmp(&b)));
    let mut runs: Vec<Vec<usize>> = vec![Vec::new(); instance.runways().len()];
    // Per runway group (at its first runway), what its runways cost together.
    let mut costs = vec![0.0; runs.len()];
    for f in order {
        let mut best: Option<(f64, usize, f64)> = None;
        for r in instance.runways_for(f) {
            // Checked per try: on dependent runways one try times the whole group.
            if timer.spent() {
                return Vec::new(); // rejected as incomplete: the seeds are the starts
            }
            runs[r].push(f);
            let leader = timer.linked[r][0];
            if let Some(cost) = group_cost(timer, &runs, r) {
                let added = cost - costs[leader];
                if best.is_none_or(|b| added < b.0) {
                    best = Some((added, r, cost));
                }
            }
            runs[r].pop();
        }
        // A flight no runway can take keeps the first usable one: the start is then
        // rejected as a whole.
        match best {
            Some((_, r, cost)) => {
                runs[r].push(f);
                costs[timer.linked[r][0]] = cost;
            }
            None => match instance.runways_for(f).next() {
                Some(r) => runs[r].push(f),
                None => return Vec::new(),
            },
        }
    }
    runs
}

/// What the runways timed with `runway` cost together at `runs` (just `runway`'s cost where
/// it is independent); None if no times fit.
fn group_cost(timer: &mut RunwayTimer, runs: &[Vec<usize>], runway: usize) -> Option<f64> {
    if !timer.is_linked(runway) {
        return timer.cost(runway, &runs[runway]).map(|v| v.cost);
    }
    let timed = timer.time_group(runway, runs)?;
    Some(timed.iter().map(|(_, _, value)| value.cost).sum())
}

/// Where `flight` would go in `run` by its key (before the first flight of a later key).
fn anchor(timer: &RunwayTimer, run: &[usize], flight: usize) -> usize {
    let key = timer.key(flight);
    run.iter()
        .position(|&g| timer.key(g) > key)
        .unwrap_or(run.len())
}

/// Positions within [`REACH`] of `around` in a run of `len` slots where one may insert.
fn near(around: usize, len: usize) -> std::ops::RangeInclusive<usize> {
    around.saturating_sub(REACH)..=(around + REACH).min(len)
}

/// A change to one or two runways, with every runway timed with them (each: runway,
/// sequence, cost, times), and what it gains.
struct Change {
    runs: Vec<(usize, Vec<usize>, RunwayValue, Vec<f64>)>,
    gain: f64,
}

/// First-improvement descent: each flight of `focus` in turn (random order) takes its best
/// improving relocation or swap; a change puts the flights near it on either runway back in
/// the queue (only they can gain from it), until the queue is empty or the budget spent.
/// After a kick only the kicked flights start in the queue, so one round costs what the kick
/// disturbed, not a pass over every flight.
fn descend(timer: &mut RunwayTimer, state: &mut State, rng: &mut impl Rng, mut focus: Vec<usize>) {
    let n = timer.instance.flights().len();
    focus.shuffle(rng);
    let mut queued = vec![false; n];
    let mut queue = std::collections::VecDeque::with_capacity(n);
    for f in focus {
        if !queued[f] {
            queued[f] = true;
            queue.push_back(f);
        }
    }
    while let Some(flight) = queue.pop_front() {
        queued[flight] = false;
        if timer.spent() {
            return;
        }
        let Some(change) = best_change(timer, state, flight) else {
            continue;
        };
        for (r, run, cost, times) in change.runs {
            let old = &state.runs[r];
            if run == *old {
                // Only re-timed, as a runway constraining a changed one.
                state.set(r, run, cost, times);
                continue;
            }
            let first = (0..run.len().min(old.len()))
                .find(|&k| run[k] != old[k])
                .unwrap_or(run.len().min(old.len()));
            let last = (0..run.len().min(old.len()))
                .find(|&k| run[run.len() - 1 - k] != old[old.len() - 1 - k])
                .map_or(first, |k| run.len() - 1 - k);
            let near =
                first.saturating_sub(REACH + 1)..(last.max(first) + REACH + 2).min(run.len());
            for &f in &run[near] {
                if !queued[f] {
                    queued[f] = true;
                    queue.push_back(f);
                }
            }
            state.set(r, run, cost, times);
        }
    }
}

/// The best improving relocation or swap of `flight`, if any.
fn best_change(timer: &mut RunwayTimer, state: &State, flight: usize) -> Option<Change> {
    let instance = timer.instance;
    let (home, at) = locate(state, flight);
    let mut best: Option<Change> = None;
    let mut without = state.runs[home].clone();
    without.remove(at);
    // What taking the flight off its runway changes, settled once here rather than in every
    // relocation that needs it.
    let left: Option<Vec<Part>> = if instance.runways().len() > 1 {
        timer
            .retimed(state, vec![(home, without.clone())])
            .map(|parts| {
                parts
                    .into_iter()
                    .map(|(r, run, bounds, times)| {
                        let upper = timer.settle(r, &run, bounds);
                        (r, run, Bounds { upper, ..bounds }, times)
                    })
                    .collect()
            })
    } else {
        None
    };
    let mut candidates: Vec<Vec<(usize, Vec<usize>)>> = Vec::new();
    for r in instance.runways_for(flight).collect::<Vec<_>>() {
        candidates.clear();
        // Relocations.
        if r == home {
            let mut base = state.runs[home].clone();
            base.remove(at);
            let mut positions: Vec<usize> = near(anchor(timer, &base, flight), base.len())
                .chain(near(at, base.len()))
                .filter(|&p| p != at)
                .collect();
            positions.sort_unstable();
            positions.dedup();
            for p in positions {
                let mut run = base.clone();
                run.insert(p, flight);
                candidates.push(vec![(r, run)]);
            }
        } else if left.is_some() {
            let base = &state.runs[r];
            for p in near(anchor(timer, base, flight), base.len()) {
                let mut run = base.clone();
                run.insert(p, flight);
                candidates.push(vec![(r, run)]);
            }
        }
        // Swaps with a flight close by (later on the same runway; around the anchor on
        // another), which must be able to use this flight's runway.
        if r == home {
            for j in at + 1..(at + 1 + REACH).min(state.runs[r].len()) {
                let mut run = state.runs[r].clone();
                run.swap(at, j);
                candidates.push(vec![(r, run)]);
            }
        } else {
            let run = &state.runs[r];
            let around = anchor(timer, run, flight);
            for j in around.saturating_sub(REACH)..(around + REACH).min(run.len()) {
                let other = run[j];
                if !instance.runways_for(other).any(|x| x == home) {
                    continue;
                }
                let mut mine = state.runs[home].clone();
                mine[at] = other;
                let mut theirs = run.clone();
                theirs[j] = flight;
                candidates.push(vec![(home, mine), (r, theirs)]);
            }
        }
        for runs in candidates.drain(..) {
            if timer.spent() {
                break;
            }
            let mut parts = Vec::with_capacity(2);
            let mut runs = runs;
            // A relocation to another runway also empties this flight's place at home: timed
            // with it where the two runways constrain each other.
            if runs.len() == 1 && runs[0].0 != home {
                if timer.linked[home].contains(&runs[0].0) {
                    runs.push((home, without.clone()));
                } else {
                    parts.extend(left.clone().expect("relocations need it"));
                }
            }
            let Some(changed) = timer.retimed(state, runs) else {
                continue;
            };
            parts.extend(changed);
            let eps = timer.goal.eps();
            let to_beat = best.as_ref().map_or(eps, |b| b.gain + eps);
            if let Some(change) = assess(timer, state, parts, to_beat) {
                best = Some(change);
            }
        }
    }
    best
}

/// A runway, its sequence after a change (unchanged where it is only timed with a changed
/// runway), its cost bounds and the times of the upper one.
type Part = (usize, Vec<usize>, Bounds, Vec<f64>);

/// The change to `parts` if it gains more than `to_beat`: by the feasible costs when they
/// suffice, else by the exact costs where those are cheap to find; None at once when even
/// the lower bounds gain too little.
fn assess(
    timer: &mut RunwayTimer,
    state: &State,
    parts: Vec<Part>,
    to_beat: f64,
) -> Option<Change> {
    let goal = timer.goal;
    let lower: Vec<(usize, RunwayValue)> = parts.iter().map(|p| (p.0, p.2.lower)).collect();
    if gain(goal, state, &lower) <= to_beat {
        return None;
    }
    let upper: Vec<(usize, RunwayValue)> = parts.iter().map(|p| (p.0, p.2.upper)).collect();
    let settle = gain(goal, state, &upper) <= to_beat;
    let mut runs = Vec::with_capacity(parts.len());
    for (r, run, bounds, times) in parts {
        let cost = if settle {
            timer.settle(r, &run, bounds)
        } else {
            bounds.upper
        };
        runs.push((r, run, cost, times));
    }
    let changed: Vec<(usize, RunwayValue)> = runs.iter().map(|p| (p.0, p.2)).collect();
    let gain = gain(goal, state, &changed);
    (gain > to_beat).then_some(Change { runs, gain })
}

/// What putting the runways of `changed` (distinct) at these values gains over `state`. For
/// the et-cost, the difference on those runways alone (the others' costs cancel).
fn gain(goal: Goal, state: &State, changed: &[(usize, RunwayValue)]) -> f64 {
    match goal {
        Goal::EtCost => {
            let current: f64 = changed.iter().map(|c| state.costs[c.0].cost).sum();
            current - changed.iter().map(|c| c.1.cost).sum::<f64>()
        }
        Goal::Makespan => state.total(goal) - state.total_with(goal, changed),
    }
}

/// The runway and position of `flight`.
fn locate(state: &State, flight: usize) -> (usize, usize) {
    state
        .runs
        .iter()
        .enumerate()
        .find_map(|(r, run)| run.iter().position(|&f| f == flight).map(|p| (r, p)))
        .expect("every flight is on a runway")
}

/// A kick out of a local optimum: a short segment of a random runway shuffled and, with
/// several runways, one of its flights moved to another runway by its target. Changes that
/// no times fit are not made. Returns the flights kicked.
fn perturb(timer: &mut RunwayTimer, state: &mut State, rng: &mut impl Rng) -> Vec<usize> {
    let instance = timer.instance;
    let busy: Vec<usize> = (0..state.runs.len())
        .filter(|&r| state.runs[r].len() >= 2)
        .collect();
    let Some(&r) = busy.get(rng.random_range(0..busy.len().max(1))) else {
        return Vec::new();
    };
    let len = rng.random_range(2..=SHUFFLE_LEN.min(state.runs[r].len()));
    let start = rng.random_range(0..=state.runs[r].len() - len);
    let mut run = state.runs[r].clone();
    run[start..start + len].shuffle(rng);
    let kicked = run[start..start + len].to_vec();
    let shuffled = timer.retimed(state, vec![(r, run)]);
    state.apply(shuffled);
    if state.runs.len() < 2 {
        return kicked;
    }
    let flight = state.runs[r][start + rng.random_range(0..len)];
    let others: Vec<usize> = instance.runways_for(flight).filter(|&x| x != r).collect();
    let Some(&to) = others.get(rng.random_range(0..others.len().max(1))) else {
        return kicked;
    };
    let mut from = state.runs[r].clone();
    from.retain(|&f| f != flight);
    let mut into = state.runs[to].clone();
    into.insert(anchor(timer, &into, flight), flight);
    let moved = timer.retimed(state, vec![(r, from), (to, into)]);
    state.apply(moved);
    kicked
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checker::check;
    use crate::io::airland;
    use crate::objectives::evaluate;

    fn budget(evaluations: u64) -> Budget {
        Budget {
            evaluations,
            wall: None,
        }
    }

    /// airland1 on one runway: the published optimum 700 is reached from FCFS, the schedule
    /// passes the checker, and the same seed gives the same schedule.
    #[test]
    fn reaches_airland1s_optimum_and_is_reproducible() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/airland/airland1.txt"
        );
        let text = std::fs::read_to_string(path).expect("the shared benchmark data");
        let instance = airland::parse(&text, path, "airland1", 1).expect("parses");
        let fcfs =
            crate::heuristics::fcfs(&instance, crate::timetable::TimingPolicy::NotBeforeTarget);
        let (found, evaluations) = search(
            &instance,
            Goal::EtCost,
            &[&fcfs.schedule],
            budget(20_000),
            1,
        )
        .expect("in scope");
        assert!(evaluations <= 20_000 + 2 * instance.flights().len() as u64);
        assert!(check(&instance, &found.schedule).is_empty());
        let cost = evaluate(&instance, &found.schedule).et_cost.unwrap();
        assert!((cost - 700.0).abs() < 1e-6, "cost {cost}");
        let (again, _) = search(
            &instance,
            Goal::EtCost,
            &[&fcfs.schedule],
            budget(20_000),
            1,
        )
        .unwrap();
        assert_eq!(again.schedule, found.schedule);
    }

    /// A long runway as OR-Library text: targets about 40 apart with windows around them;
    /// separations a leader's plus a follower's part (triangular) or drawn per pair.
    fn long_runway(n: usize, seed: u64, triangular: bool) -> Instance {
        let mut rng = seeded(seed);
        let parts: Vec<(u32, u32)> = (0..n)
            .map(|_| (rng.random_range(0..30), rng.random_range(0..30)))
            .collect();
        let mut text = format!("{n} 0\n");
        for (i, leader) in parts.iter().enumerate() {
            let target = 200 + 40 * i as u32 + rng.random_range(0..60);
            let earliest = target - rng.random_range(0..120);
            let costs = (rng.random_range(1..10), rng.random_range(1..10));
            text += &format!(
                "0 {earliest} {target} {} {} {}\n",
                target + 600,
                costs.0,
                costs.1
            );
            let row: Vec<String> = parts
                .iter()
                .enumerate()
                .map(|(j, follower)| match (i == j, triangular) {
                    (true, _) => "99999".into(),
                    (false, true) => (leader.0 + follower.1).to_string(),
                    (false, false) => rng.random_range(1..60).to_string(),
                })
                .collect();
            text += &row.join(" ");
            text += "\n";
        }
        airland::parse(&text, "long.txt", "long", 1).expect("parses")
    }

    /// Timing only the flights around a change gives what timing the whole runway gives
    /// where separations are triangular, and times that keep every pair's gap where they
    /// are not; along a walk of random relocations and swaps on 120-flight runways.
    #[test]
    fn timing_around_a_change_matches_timing_the_whole_runway() {
        let mut around = 0;
        for seed in 0..30 {
            for triangular in [true, false] {
                let instance = long_runway(120, seed, triangular);
                let n = instance.flights().len();
                let mut timer = RunwayTimer::new(
                    &instance,
                    Goal::EtCost,
                    budget(u64::MAX),
                    std::time::Instant::now(),
                );
                let mut rng = seeded(seed);
                let mut run: Vec<usize> = (0..n).collect();
                let (_, mut times) = timer.bounds_timed(0, &run).expect("fits in target order");
                for _ in 0..60 {
                    let i = rng.random_range(0..n);
                    let j = (i + rng.random_range(1..=REACH)).min(n - 1);
                    let mut new = run.clone();
                    if rng.random_bool(0.5) {
                        new.swap(i, j);
                    } else {
                        let f = new.remove(i);
                        new.insert(j, f);
                    }
                    if timer.slack_link_at_or_before(0, (&run, &times), i) > 0 {
                        around += 1;
                    }
                    let whole = timer.bounds_timed(0, &new);
                    let near = timer.bounds_near(0, (&run, &times), &new);
                    let (Some((whole, _)), Some((near, near_times))) = (whole, near) else {
                        assert!(
                            timer.bounds_timed(0, &new).is_none(),
                            "seed {seed}: only the whole runway timed"
                        );
                        continue;
                    };
                    if triangular {
                        assert!(
                            (near.upper.cost - whole.upper.cost).abs() < 1e-6,
                            "seed {seed}: {} around the change, {} whole",
                            near.upper.cost,
                            whole.upper.cost
                        );
                    }
                    if !near.upper.cost.is_finite() {
                        continue;
                    }
                    for a in 0..n {
                        let flight = &instance.flights()[new[a]];
                        assert!(near_times[a] >= flight.ready_s - 1e-6);
                        assert!(near_times[a] <= flight.due_s + 1e-6);
                        for b in a + 1..n {
                            let gap = timer.gaps[0][new[a] * n + new[b]];
                            assert!(
                                near_times[b] - near_times[a] >= gap - 1e-6,
                                "seed {seed}: {} then {} too close",
                                new[a],
                                new[b]
                            );
                        }
                    }
                    run = new;
                    times = near_times;
                }
            }
        }
        assert!(
            around >= 1000,
            "only {around} changes had a slack link before them"
        );
    }

    /// Widened consecutive gaps keep every pair: a leader 3 → 1 apart needs 20 from the
    /// flight two behind it, so the second gap grows to 20 − 3.
    #[test]
    fn consecutive_gaps_keep_every_pair() {
        let text = "3 10\n\
                    0 0 100 1000 1 1\n99999 3 20\n\
                    0 0 100 1000 1 1\n3 99999 3\n\
                    0 0 100 1000 1 1\n3 3 99999\n";
        let instance = airland::parse(text, "t.txt", "t", 1).expect("parses");
        let timer = RunwayTimer::new(
            &instance,
            Goal::EtCost,
            budget(10),
            std::time::Instant::now(),
        );
        assert_eq!(timer.consecutive_gaps(0, &[0, 1, 2]), vec![3.0, 17.0]);
        assert_eq!(timer.consecutive_gaps(0, &[2, 1, 0]), vec![3.0, 3.0]);
    }
}
