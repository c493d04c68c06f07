//! How many operations each runway can start by a time at best, for the branch and bound's
//! due-time check.
//!
//! A runway that takes one operation starts `k` of them no sooner than the cheapest chain of
//! `k − 1` same-runway gaps; a runway of arrivals and departures starts `x` arrivals and `y`
//! departures no sooner than the cheapest chain that mixes them so (mixing can be cheaper
//! than either alone, or dearer). The chains may use any kind of flight the instance has
//! (operation, class and occupancy; under per-pair separations one kind per operation with
//! the smallest gap between their flights), as often as they like, and keep only consecutive
//! gaps, so each span is a lower bound. At a node of
//! the tree, every flight left due by `τ` must start by `τ` on some runway from that runway's
//! earliest free start on: where the runways cannot hold that many arrivals and departures
//! together, the node can keep no schedule. This sees what the per-operation count cannot,
//! that one runway shared by arrivals and departures serves only one of them at a time.

use crate::model::{Instance, Operation, Seconds, SeparationModel};

use super::same_runway_gap;

/// Tolerance of the time comparisons (as the tree's).
const EPS: f64 = 1e-6;

pub(super) struct Capacity {
    runways: Vec<Spans>,
    /// The runways taking both operations.
    mixed: Vec<usize>,
    /// Per operation, how many flights the instance has (the tables' sizes).
    counts: [usize; 2],
}

/// One runway's cheapest spans.
struct Spans {
    takes: [bool; 2],
    /// `single[op][k]`: the cheapest span of `k` operations of `op` (`k ≥ 1`; index 0 unused).
    single: [Vec<Seconds>; 2],
    /// Where the runway takes both: `mixed[x * (departures + 1) + y]`, the cheapest span of
    /// `x` arrivals and `y` departures.
    mixed: Vec<Seconds>,
}

impl Capacity {
    pub fn new(instance: &Instance) -> Capacity {
        let flights = instance.flights();
        let occupancy = instance.occupancy_s();
        // The kinds of flight the rules tell apart: under class tables by operation, class and
        // occupancy; under per-pair separations only by operation, each pair of kinds then
        // taking the smallest gap between their flights (still a lower bound).
        let class_based = matches!(instance.separation(), SeparationModel::Wake { .. });
        let mut kinds: Vec<Vec<usize>> = Vec::new();
        for (i, f) in flights.iter().enumerate() {
            let alike = |k: &&mut Vec<usize>| {
                let g = k[0];
                flights[g].operation == f.operation
                    && (!class_based
                        || flights[g].wake_class == f.wake_class && occupancy[g] == occupancy[i])
            };
            match kinds.iter_mut().find(alike) {
                Some(kind) => kind.push(i),
                None => kinds.push(vec![i]),
            }
        }
        let counts = Operation::ALL.map(|op| flights.iter().filter(|f| f.operation == op).count());
        let runways: Vec<Spans> = instance
            .runways()
            .iter()
            .enumerate()
            .map(|(r, runway)| {
                let takes = Operation::ALL.map(|op| runway.takes(op));
                // Under class tables every flight of a kind has the same gaps: one stands for all.
                let here: Vec<&[usize]> = kinds
                    .iter()
                    .filter(|k| takes[flights[k[0]].operation.index()])
                    .map(|k| if class_based { &k[..1] } else { &k[..] })
                    .collect();
                let gaps: Vec<Vec<Seconds>> = here
                    .iter()
                    .map(|a| {
                        here.iter()
                            .map(|b| smallest_gap(instance, a, b, r))
                            .collect()
                    })
                    .collect();
                let gap = |a: usize, b: usize| gaps[a][b];
                let op_of = |a: usize| flights[here[a][0]].operation.index();
                let spans = cheapest_spans(here.len(), &gap, &op_of, counts);
                let single = Operation::ALL.map(|op| {
                    let o = op.index();
                    (0..=counts[o])
                        .map(|k| {
                            let (x, y) = if o == 0 { (k, 0) } else { (0, k) };
                            spans[x * (counts[1] + 1) + y]
                        })
                        .collect()
                });
                Spans {
                    takes,
                    single,
                    mixed: if takes[0] && takes[1] {
                        spans
                    } else {
                        Vec::new()
                    },
                }
            })
            .collect();
        let mixed = (0..runways.len())
            .filter(|&r| !runways[r].mixed.is_empty())
            .collect();
        Capacity {
            runways,
            mixed,
            counts,
        }
    }

    /// Whether the runways, each free from `free[r]` on (infinite: nothing left for it), can
    /// start every flight left by its due time: `left` holds (due, operation index) pairs and
    /// is sorted here.
    pub fn holds(&self, free: &[Seconds], left: &mut [(Seconds, usize)]) -> bool {
        left.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut needed = [0usize; 2];
        for (i, &(due, op)) in left.iter().enumerate() {
            needed[op] += 1;
            if left.get(i + 1).is_some_and(|next| next.0 <= due) {
                continue; // count every flight due by the same time first
            }
            if !self.holds_by(free, due, needed) {
                return false;
            }
        }
        true
    }

    /// Whether `needed` arrivals and departures can all start by `due`.
    fn holds_by(&self, free: &[Seconds], due: Seconds, needed: [usize; 2]) -> bool {
        let room = |r: usize| due - free[r] + EPS;
        // What the runways that take one operation hold.
        let mut single = [0usize; 2];
        for (r, spans) in self.runways.iter().enumerate() {
            if spans.mixed.is_empty() && free[r].is_finite() {
                for (o, held_here) in single.iter_mut().enumerate() {
                    if spans.takes[o] {
                        *held_here += held(&spans.single[o], room(r));
                    }
                }
            }
        }
        let rest = [
            needed[0].saturating_sub(single[0]),
            needed[1].saturating_sub(single[1]),
        ];
        // The mixed runways with flights left for them (no allocation: this runs per node).
        let mixed = || self.mixed.iter().copied().filter(|&m| free[m].is_finite());
        let mut first_two = mixed();
        match (first_two.next(), first_two.next()) {
            (None, _) => rest.iter().all(|&n| n == 0),
            (Some(m), None) => {
                let (x, y) = (rest[0], rest[1]);
                // Nothing left for it: however late it is free, it need hold nothing.
                (x, y) == (0, 0)
                    || x <= self.counts[0]
                        && y <= self.counts[1]
                        && self.runways[m].mixed[x * (self.counts[1] + 1) + y] <= room(m)
            }
            _ => {
                // Several mixed runways: each operation alone, and both together.
                let of = |o: usize| -> usize {
                    mixed()
                        .map(|m| held(&self.runways[m].single[o], room(m)))
                        .sum()
                };
                let together: usize = mixed()
                    .map(|m| held_together(&self.runways[m].mixed, self.counts, room(m)))
                    .sum();
                rest[0] <= of(0) && rest[1] <= of(1) && rest[0] + rest[1] <= together
            }
        }
    }
}

/// The smallest same-runway gap on `runway` from a flight of `leaders` to another of
/// `followers` (a kind of one flight towards itself: its own, which no sequence uses twice).
fn smallest_gap(
    instance: &Instance,
    leaders: &[usize],
    followers: &[usize],
    runway: usize,
) -> Seconds {
    let pairs = leaders
        .iter()
        .flat_map(|&a| followers.iter().map(move |&b| (a, b)))
        .filter(|(a, b)| a != b);
    pairs
        .map(|(a, b)| same_runway_gap(instance, a, b, runway))
        .fold(None, |m: Option<Seconds>, g| {
            Some(m.map_or(g, |m| m.min(g)))
        })
        .unwrap_or_else(|| same_runway_gap(instance, leaders[0], followers[0], runway))
}

/// How many operations fit in `room` after the first: the largest `k` whose span fits.
fn held(span: &[Seconds], room: Seconds) -> usize {
    if room < 0.0 {
        return 0;
    }
    // span[1] = 0 and spans grow with k.
    span[1..].partition_point(|&s| s <= room)
}

/// The most operations of either kind a mixed runway starts within `room`.
fn held_together(mixed: &[Seconds], counts: [usize; 2], room: Seconds) -> usize {
    if room < 0.0 {
        return 0;
    }
    (0..=counts[0])
        .flat_map(|x| (0..=counts[1]).map(move |y| (x, y)))
        .filter(|&(x, y)| mixed[x * (counts[1] + 1) + y] <= room)
        .map(|(x, y)| x + y)
        .max()
        .unwrap_or(0)
}

/// The cheapest span of `x` arrivals and `y` departures on one runway (`x ≤ counts[0]`,
/// `y ≤ counts[1]`), as `spans[x * (counts[1] + 1) + y]`, over chains of its `kinds` (local
/// indices, `op_of` each one's operation) with consecutive gaps `gap`. Unreachable
/// combinations (an operation the runway does not take) are infinite; the empty chain and a
/// single operation span nothing.
fn cheapest_spans(
    kinds: usize,
    gap: &dyn Fn(usize, usize) -> Seconds,
    op_of: &dyn Fn(usize) -> usize,
    counts: [usize; 2],
) -> Vec<Seconds> {
    let stride = counts[1] + 1;
    let cells = (counts[0] + 1) * stride;
    // last[cell * kinds + k]: the cheapest chain with that many of each ending in kind k.
    let mut last = vec![f64::INFINITY; cells * kinds];
    for k in 0..kinds {
        let cell = if op_of(k) == 0 { stride } else { 1 };
        if cell < cells {
            last[cell * kinds + k] = 0.0;
        }
    }
    // Cells in order of x then y: every chain extends one with one operation less.
    for x in 0..=counts[0] {
        for y in 0..=counts[1] {
            let cell = x * stride + y;
            for a in 0..kinds {
                let here = last[cell * kinds + a];
                if !here.is_finite() {
                    continue;
                }
                for b in 0..kinds {
                    let (nx, ny) = if op_of(b) == 0 {
                        (x + 1, y)
                    } else {
                        (x, y + 1)
                    };
                    if nx > counts[0] || ny > counts[1] {
                        continue;
                    }
                    let next = (nx * stride + ny) * kinds + b;
                    last[next] = last[next].min(here + gap(a, b));
                }
            }
        }
    }
    let mut spans: Vec<Seconds> = (0..cells)
        .map(|cell| {
            last[cell * kinds..(cell + 1) * kinds]
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    spans[0] = 0.0;
    // A runway may take more than it must: the cheapest span of at least so many of each.
    for x in (0..=counts[0]).rev() {
        for y in (0..=counts[1]).rev() {
            let mut best = spans[x * stride + y];
            if x < counts[0] {
                best = best.min(spans[(x + 1) * stride + y]);
            }
            if y < counts[1] {
                best = best.min(spans[x * stride + y + 1]);
            }
            spans[x * stride + y] = best;
        }
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Kinds 0 (arrival) and 1 (departure): 60 s within an operation, 40 s from an arrival
    /// to a departure, 50 s back.
    fn mixed_gap(a: usize, b: usize) -> Seconds {
        [[60.0, 40.0], [50.0, 60.0]][a][b]
    }

    #[test]
    fn mixing_is_priced_by_the_cheapest_chain_of_at_least_so_many() {
        let spans = cheapest_spans(2, &mixed_gap, &|k| k, [3, 3]);
        let at = |x: usize, y: usize| spans[x * 4 + y];
        assert_eq!(at(0, 0), 0.0);
        assert_eq!(at(1, 0), 0.0);
        assert_eq!(at(1, 1), 40.0, "arrival then departure");
        assert_eq!(at(2, 0), 60.0);
        assert_eq!(at(2, 1), 90.0, "arrival, departure, arrival");
        assert_eq!(at(3, 3), 40.0 + 50.0 + 40.0 + 50.0 + 40.0);
        // Two departures cost 60 alone, but 40 + 50 with an arrival between: holding at least
        // two departures costs the cheaper, 60 (an arrival more is not asked for).
        assert_eq!(at(0, 2), 60.0);
    }

    fn one_op(op: usize, gap: Seconds, counts: [usize; 2]) -> Spans {
        let mut single = [
            vec![f64::INFINITY; counts[0] + 1],
            vec![f64::INFINITY; counts[1] + 1],
        ];
        single[op] = (0..=counts[op])
            .map(|k| (k.max(1) - 1) as f64 * gap)
            .collect();
        let mut takes = [false; 2];
        takes[op] = true;
        Spans {
            takes,
            single,
            mixed: Vec::new(),
        }
    }

    fn shared(counts: [usize; 2]) -> Spans {
        let mixed = cheapest_spans(2, &mixed_gap, &|k| k, counts);
        let single = [0, 1].map(|o| {
            (0..=counts[o])
                .map(|k| mixed[if o == 0 { k * (counts[1] + 1) } else { k }])
                .collect()
        });
        Spans {
            takes: [true, true],
            single,
            mixed,
        }
    }

    /// An arrival runway, a departure runway and one taking both.
    fn three_runways(counts: [usize; 2]) -> Capacity {
        let runways = vec![
            one_op(0, 60.0, counts),
            one_op(1, 60.0, counts),
            shared(counts),
        ];
        Capacity {
            runways,
            mixed: vec![2],
            counts,
        }
    }

    #[test]
    fn a_shared_runway_serves_one_operation_at_a_time() {
        // All free at 0.
        let counts = [4, 4];
        let cap = three_runways(counts);
        let free = [0.0, 0.0, 0.0];
        // By 60 s: two arrivals on the arrival runway, two departures on theirs; the shared
        // runway holds an arrival and a departure 40 s apart, not two of each.
        let due = |a: usize, d: usize| -> Vec<(Seconds, usize)> {
            let mut v = vec![(60.0, 0); a];
            v.extend(vec![(60.0, 1); d]);
            v
        };
        assert!(cap.holds(&free, &mut due(3, 3)));
        assert!(cap.holds(&free, &mut due(4, 2)));
        assert!(
            !cap.holds(&free, &mut due(4, 3)),
            "the shared runway would hold three"
        );
        assert!(!cap.holds(&free, &mut due(4, 4)));
        // Those due by 30 s: one per runway at most.
        assert!(!cap.holds(&free, &mut [(30.0, 0), (30.0, 0), (30.0, 0)]));
        assert!(cap.holds(&free, &mut [(30.0, 0), (30.0, 0), (30.0, 1)]));
    }

    #[test]
    fn a_shared_runway_free_late_need_hold_nothing() {
        let counts = [2, 2];
        let cap = three_runways(counts);
        // The shared runway is free only at 500 s; what is due by 100 s fits the others.
        let free = [0.0, 0.0, 500.0];
        assert!(cap.holds(&free, &mut [(100.0, 0), (100.0, 1)]));
        assert!(!cap.holds(&free, &mut [(100.0, 0), (100.0, 0), (100.0, 0)]));
    }

    proptest! {
        /// Every sequence of operations on one runway spans at least the cheapest chain of its
        /// counts, whatever the gaps.
        #[test]
        fn no_sequence_is_cheaper_than_its_cheapest_chain(
            gaps in proptest::collection::vec(0.0f64..200.0, 16),
            ops in proptest::collection::vec(0usize..2, 4),
            sequence in proptest::collection::vec(0usize..4, 1..9),
        ) {
            let gap = |a: usize, b: usize| gaps[a * 4 + b];
            let op_of = |k: usize| ops[k];
            let counts = [8, 8];
            let spans = cheapest_spans(4, &gap, &op_of, counts);
            let span: Seconds = sequence.windows(2).map(|w| gap(w[0], w[1])).sum();
            let x = sequence.iter().filter(|&&k| ops[k] == 0).count();
            let y = sequence.len() - x;
            prop_assert!(spans[x * 9 + y] <= span + 1e-9);
        }
    }
}
