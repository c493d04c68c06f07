//! One runway's operations as paths for the flow bound ([`super::flow_bound`]), and its most
//! profitable path under the bound's prices.
//!
//! A path is a sequence of operations (kind, tick), each at least the same-runway gap after
//! the one before. Where the gaps are not triangular — on a runway of arrivals and
//! departures, a heavy arrival, then a departure, then a small arrival need more than the two
//! gaps in a row — the operation two back still matters. There an operation's state also
//! recalls the kind before it and, in a bucket of ticks, how long before: the follower must
//! keep both gaps, with the bucket's longest time standing for all of it. Every schedule is
//! still a path (its operations' states are the buckets they fall in), so the bound stays a
//! bound; a bucket's width is what it gives away. Gaps to operations three or more back are
//! left out.

use std::collections::VecDeque;

/// Width of a recall bucket in ticks (4 s), doubled while a runway would have more buckets
/// than [`MAX_RECALLS`]. On the IAD windows that reach the flow bound, 2 s buckets prove
/// nothing more at 1.7 times the cost; 8 s buckets leave scenario 3 seed 4 window 0 open.
const BUCKET_TICKS: i64 = 40;
/// Recall states a runway may have (each costs a pass over the ticks per path).
const MAX_RECALLS: usize = 256;

/// No successor: the path ends.
const END: u32 = u32::MAX;
/// A successor is packed into 32 bits: its state above these low bits, its tick in them
/// (the grid has at most 100 000 ticks, a runway at most 16 kinds and 256 recall states).
const TICK_BITS: u32 = 17;

pub(super) struct RunwayPaths {
    /// The grid's kinds this runway takes (the local kinds are their positions).
    pub taken: Vec<usize>,
    /// Per state, its operation's local kind. The first `taken.len()` states are plain (no
    /// gap from before them reaches past their own successors' gaps); the others recall a
    /// leader.
    kind_of: Vec<usize>,
    /// Per recall state: the ticks after its leader it covers, `[lo, hi)`, and the end of
    /// its group (the recall states of one leader and kind, in ascending `lo`).
    recall: Vec<Recall>,
    /// Per state, where its successors may go.
    moves: Vec<Vec<Move>>,
    /// The same-runway gaps between local kinds, and which the paths keep.
    gaps: Vec<Vec<i64>>,
    keep: Gaps,
}

struct Recall {
    lo: usize,
    hi: usize,
    group_end: usize,
}

/// A successor of local kind `to`: plain from `plain_after` ticks on; where the pair recalls,
/// also in the recall states `recall..` of its group (all of which end after the gap).
struct Move {
    to: usize,
    plain_after: usize,
    recall: Option<usize>,
}

/// Which gaps a path keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Gaps {
    /// Each operation's to the one before.
    Consecutive,
    /// Also the gap from two operations back, where it can bind (up to a bucket).
    TwoBack,
}

/// Buffers of [`RunwayPaths::best_path`], kept between calls.
#[derive(Default)]
pub(super) struct Scratch {
    value: Vec<f64>,
    next: Vec<u32>,
    tail: Vec<(f64, u32)>,
    windows: Vec<VecDeque<(f64, u32)>>,
    suffix: Vec<(f64, u32)>,
}

impl RunwayPaths {
    /// The paths of a runway taking `taken` with same-runway `gaps` in ticks (`gaps[a][b]`:
    /// local kind `b` after `a`, each at least 1), keeping `keep`.
    pub fn new(taken: Vec<usize>, gaps: &[Vec<i64>], keep: Gaps) -> RunwayPaths {
        let kinds = taken.len();
        // reach[q][r]: after an operation of kind r at δ ticks behind one of kind q, q's gaps
        // still bind some follower as long as δ < reach.
        let reach: Vec<Vec<i64>> = (0..kinds)
            .map(|q| {
                (0..kinds)
                    .map(|r| {
                        (0..kinds)
                            .map(|s| gaps[q][s] - gaps[r][s])
                            .max()
                            .unwrap_or(0)
                    })
                    .collect()
            })
            .collect();
        let recalls = |q: usize, r: usize| keep == Gaps::TwoBack && reach[q][r] > gaps[q][r];
        let span = |q: usize, r: usize| (reach[q][r] - gaps[q][r]).max(0);
        let mut width = BUCKET_TICKS;
        let buckets = |width: i64| -> usize {
            (0..kinds)
                .flat_map(|q| (0..kinds).map(move |r| (q, r)))
                .filter(|&(q, r)| recalls(q, r))
                .map(|(q, r)| ((span(q, r) + width - 1) / width) as usize)
                .sum()
        };
        // However wide, each recalling pair keeps one bucket.
        let pairs = (0..kinds * kinds)
            .filter(|&i| recalls(i / kinds, i % kinds))
            .count();
        while buckets(width) > MAX_RECALLS.max(pairs) {
            width *= 2;
        }
        let mut kind_of: Vec<usize> = (0..kinds).collect();
        let mut leader_of: Vec<usize> = vec![usize::MAX; kinds];
        let mut recall: Vec<Recall> = Vec::new();
        let mut group = vec![vec![None; kinds]; kinds];
        for q in 0..kinds {
            for r in (0..kinds).filter(|&r| recalls(q, r)) {
                let start = recall.len();
                let mut lo = gaps[q][r];
                while lo < reach[q][r] {
                    let hi = (lo + width).min(reach[q][r]);
                    recall.push(Recall {
                        lo: lo as usize,
                        hi: hi as usize,
                        group_end: 0,
                    });
                    kind_of.push(r);
                    leader_of.push(q);
                    lo = hi;
                }
                let end = recall.len();
                for c in &mut recall[start..] {
                    c.group_end = end;
                }
                group[q][r] = Some(start..end);
            }
        }
        let move_to = |r: usize, s: usize, after: i64| match &group[r][s] {
            Some(range) => Move {
                to: s,
                plain_after: after.max(reach[r][s]) as usize,
                recall: range.clone().find(|&c| recall[c].hi as i64 > after),
            },
            None => Move {
                to: s,
                plain_after: after as usize,
                recall: None,
            },
        };
        let moves = (0..kind_of.len())
            .map(|x| {
                let r = kind_of[x];
                (0..kinds)
                    .map(|s| {
                        let after = match x.checked_sub(kinds) {
                            None => gaps[r][s],
                            // The longest time in the bucket: the least the leader asks.
                            Some(c) => {
                                gaps[r][s].max(gaps[leader_of[x]][s] - (recall[c].hi as i64 - 1))
                            }
                        };
                        move_to(r, s, after)
                    })
                    .collect()
            })
            .collect();
        RunwayPaths {
            taken,
            kind_of,
            recall,
            moves,
            gaps: gaps.to_vec(),
            keep,
        }
    }

    /// Whether `path` ((grid kind, tick) in time order) keeps every gap between consecutive
    /// operations and, with the gap two back, between operations two apart: a path of these
    /// paths, whatever its states (a column of one test that another may start from).
    pub fn allows(&self, path: &[(usize, i64)]) -> bool {
        let local: Option<Vec<(usize, i64)>> = path
            .iter()
            .map(|&(k, t)| self.taken.iter().position(|&x| x == k).map(|a| (a, t)))
            .collect();
        let Some(local) = local else {
            return false;
        };
        let keeps = |back: usize| {
            local
                .windows(back + 1)
                .all(|w| w[back].1 - w[0].1 >= self.gaps[w[0].0][w[back].0])
        };
        keeps(1) && (self.keep == Gaps::Consecutive || keeps(2))
    }

    /// Whether some state recalls the operation before it (the gaps are not triangular).
    pub fn recalls(&self) -> bool {
        !self.recall.is_empty()
    }

    /// The most profitable path within the ticks of `earn` (one slice per local kind, all
    /// as long), an operation of local kind `a` at tick `t` earning `earn[a][t]` (−∞ where
    /// it cannot be): its profit and its operations as (local kind, tick); None when no
    /// operation can be anywhere.
    pub fn best_path(
        &self,
        earn: &[&[f64]],
        scratch: &mut Scratch,
    ) -> Option<(f64, Vec<(usize, usize)>)> {
        let len = earn.first().map_or(0, |e| e.len());
        let kinds = self.taken.len();
        let states = self.kind_of.len();
        if kinds == 0 || len == 0 {
            return None;
        }
        assert!(len < 1 << TICK_BITS && states < 1 << (32 - TICK_BITS));
        let Scratch {
            value,
            next,
            tail,
            windows,
            suffix,
        } = scratch;
        // value[x·len + t]: the most a path from state x at tick t earns; next: where it goes.
        // tail[a·(len+1) + t]: the best of plain kind a from tick t on, and its tick.
        value.resize(value.len().max(states * len), f64::NEG_INFINITY);
        next.resize(next.len().max(states * len), END);
        tail.clear();
        tail.resize(kinds * (len + 1), (f64::NEG_INFINITY, u32::MAX));
        windows.resize_with(self.recall.len(), VecDeque::new);
        windows.iter_mut().for_each(VecDeque::clear);
        suffix.clear();
        suffix.resize(self.recall.len(), (f64::NEG_INFINITY, END));
        let pack = |state: usize, tick: usize| ((state as u32) << TICK_BITS) | tick as u32;
        for t in (0..len).rev() {
            // Recall state c after an operation at t is at a tick in [t + lo, t + hi): the
            // window's best by a monotone queue (front: latest tick, values falling).
            for (c, window) in windows.iter_mut().enumerate() {
                let Recall { lo, hi, .. } = self.recall[c];
                let enter = t + lo;
                if enter < len {
                    let v = value[(kinds + c) * len + enter];
                    if v > f64::NEG_INFINITY {
                        while window.back().is_some_and(|&(w, _)| w <= v) {
                            window.pop_back();
                        }
                        window.push_back((v, enter as u32));
                    }
                }
                while window
                    .front()
                    .is_some_and(|&(_, tick)| tick as usize >= t + hi)
                {
                    window.pop_front();
                }
            }
            // suffix[c]: the best over recall states c.. of its group.
            for c in (0..self.recall.len()).rev() {
                let own = windows[c]
                    .front()
                    .map_or((f64::NEG_INFINITY, END), |&(v, tick)| {
                        (v, pack(kinds + c, tick as usize))
                    });
                suffix[c] = match suffix.get(c + 1) {
                    Some(&later) if c + 1 < self.recall[c].group_end && later.0 > own.0 => later,
                    _ => own,
                };
            }
            for x in 0..states {
                let e = earn[self.kind_of[x]][t];
                if e == f64::NEG_INFINITY {
                    value[x * len + t] = f64::NEG_INFINITY;
                    continue;
                }
                let mut follow = (0.0, END);
                for m in &self.moves[x] {
                    let t2 = t + m.plain_after;
                    if t2 < len {
                        let (v, tick) = tail[m.to * (len + 1) + t2];
                        if v > follow.0 {
                            follow = (v, pack(m.to, tick as usize));
                        }
                    }
                    if let Some(c) = m.recall {
                        if suffix[c].0 > follow.0 {
                            follow = suffix[c];
                        }
                    }
                }
                value[x * len + t] = e + follow.0;
                next[x * len + t] = follow.1;
            }
            for a in 0..kinds {
                let here = value[a * len + t];
                let later = tail[a * (len + 1) + t + 1];
                tail[a * (len + 1) + t] = if here > later.0 {
                    (here, t as u32)
                } else {
                    later
                };
            }
        }
        let (first, (profit, tick)) = (0..kinds)
            .map(|a| (a, tail[a * (len + 1)]))
            .filter(|&(_, (_, tick))| tick != u32::MAX)
            .max_by(|x, y| x.1.0.total_cmp(&y.1.0))?;
        let (mut x, mut t) = (first, tick as usize);
        let mut path = vec![(first, t)];
        while next[x * len + t] != END {
            let packed = next[x * len + t];
            (x, t) = (
                (packed >> TICK_BITS) as usize,
                (packed & ((1 << TICK_BITS) - 1)) as usize,
            );
            path.push((self.kind_of[x], t));
        }
        Some((profit, path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// IAD's gaps in ticks for an H departure, an S arrival and an S departure on one runway:
    /// the S departure is 1 200 after the H but only 650 + 400 through the arrival.
    fn mixed_gaps() -> Vec<Vec<i64>> {
        vec![
            vec![900, 650, 1200],
            vec![400, 820, 400],
            vec![600, 650, 600],
        ]
    }

    #[test]
    fn only_gaps_that_are_not_triangular_recall_the_operation_before() {
        let gaps = mixed_gaps();
        assert!(RunwayPaths::new(vec![0, 1, 2], &gaps, Gaps::TwoBack).recalls());
        assert!(!RunwayPaths::new(vec![0, 1, 2], &gaps, Gaps::Consecutive).recalls());
        // Departures alone (H, S) are triangular: nothing to recall.
        let departures = vec![vec![900, 1200], vec![600, 600]];
        assert!(!RunwayPaths::new(vec![0, 2], &departures, Gaps::TwoBack).recalls());
    }

    #[test]
    fn a_path_is_allowed_where_it_keeps_the_gaps_the_paths_keep() {
        // Grid kinds 5, 6, 7 are this runway's local kinds 0, 1, 2.
        let gaps = mixed_gaps();
        let consecutive = RunwayPaths::new(vec![5, 6, 7], &gaps, Gaps::Consecutive);
        let two_back = RunwayPaths::new(vec![5, 6, 7], &gaps, Gaps::TwoBack);
        let through_the_arrival = [(5, 0), (6, 650), (7, 1_050)];
        assert!(consecutive.allows(&through_the_arrival));
        assert!(
            !two_back.allows(&through_the_arrival),
            "1 050 < 1 200 after the H"
        );
        assert!(two_back.allows(&[(5, 0), (6, 650), (7, 1_200)]));
        assert!(
            !consecutive.allows(&[(5, 0), (6, 649)]),
            "the arrival 650 after the H"
        );
        assert!(
            !consecutive.allows(&[(5, 0), (4, 900)]),
            "a kind the runway does not take"
        );
    }

    #[test]
    fn the_best_path_keeps_the_gap_two_back() {
        // The H departure can only be at tick 0, the arrival only at 650, the S departure
        // from 600 to 1 149: with consecutive gaps all three fit (0, 650, 1 050), with the
        // gap two back the S departure would have to wait until about 1 200.
        let gaps = mixed_gaps();
        let len = 1_150;
        let only_at = |tick: usize| -> Vec<f64> {
            (0..len)
                .map(|t| if t == tick { 1.0 } else { f64::NEG_INFINITY })
                .collect()
        };
        let small: Vec<f64> = (0..len)
            .map(|t| if t >= 600 { 1.0 } else { f64::NEG_INFINITY })
            .collect();
        let (heavy, arrival) = (only_at(0), only_at(650));
        let earn: Vec<&[f64]> = vec![&heavy, &arrival, &small];
        let best = |keep| {
            RunwayPaths::new(vec![0, 1, 2], &gaps, keep)
                .best_path(&earn, &mut Scratch::default())
                .unwrap()
        };
        let (profit, path) = best(Gaps::Consecutive);
        assert_eq!(profit, 3.0);
        assert!(
            matches!(path[..], [(0, 0), (1, 650), (2, t)] if t >= 1050),
            "{path:?}"
        );
        let (profit, path) = best(Gaps::TwoBack);
        assert_eq!(profit, 2.0, "{path:?}");
        assert_eq!(path.len(), 2);
    }
}
