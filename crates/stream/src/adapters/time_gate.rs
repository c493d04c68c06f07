//! The feed's clock, guarded. A feed's observations drive bus time; one line dated years
//! ahead (a receiver's bad clock, a hostile TCP peer) must not move it. An observation
//! more than `max_jump` ahead of the feed's time is held until enough others agree with it
//! (a feed that really resumed after a gap); one nothing confirms is rejected. The clock
//! starts the same way: from the first observations that agree, not from the first line.

/// What became of the observations offered so far.
#[derive(Debug, PartialEq)]
pub struct Verdicts<T> {
    /// To track now, in feed-time order.
    pub released: Vec<(super::Observation, T)>,
    /// Refused, with the reason (the caller reports them with their raw lines).
    pub rejected: Vec<(T, String)>,
}

impl<T> Default for Verdicts<T> {
    fn default() -> Self {
        Verdicts {
            released: Vec::new(),
            rejected: Vec::new(),
        }
    }
}

#[derive(Debug)]
pub struct TimeGate<T> {
    max_jump_ms: i64,
    confirmations: usize,
    clock_ms: Option<i64>,
    held: Vec<(super::Observation, T)>,
}

/// Held observations beyond this many are rejected, oldest first: a stream of lines that
/// never agree must not grow memory.
const MAX_HELD: usize = 256;

impl<T> TimeGate<T> {
    /// `max_jump_ms` ≥ 0; `confirmations` ≥ 1 (1: every line moves the clock, as without a
    /// gate).
    pub fn new(max_jump_ms: i64, confirmations: usize) -> TimeGate<T> {
        TimeGate {
            max_jump_ms: max_jump_ms.max(0),
            confirmations: confirmations.max(1),
            clock_ms: None,
            held: Vec::new(),
        }
    }

    /// The feed's time: the latest observation released.
    pub fn clock_ms(&self) -> Option<i64> {
        self.clock_ms
    }

    /// Observations held, waiting for confirmation.
    pub fn held(&self) -> usize {
        self.held.len()
    }

    pub fn offer(&mut self, observation: super::Observation, tag: T) -> Verdicts<T> {
        let mut out = Verdicts::default();
        let t = observation.time_ms;
        if t < 0 {
            let reason = format!("time {t} ms is before 1970 (the epoch)");
            out.rejected.push((tag, reason));
            return out;
        }
        if let Some(clock) = self.clock_ms
            && t <= clock.saturating_add(self.max_jump_ms)
        {
            self.clock_ms = Some(clock.max(t));
            out.released.push((observation, tag));
            self.release_reachable(&mut out);
            return out;
        }
        self.held.push((observation, tag));
        // Enough held observations agree with this one: the feed's time is really there.
        if self.near(t).count() >= self.confirmations {
            let start = self.near(t).min().unwrap_or(t);
            self.clock_ms = Some(self.clock_ms.map_or(start, |c| c.max(start)));
            self.release_reachable(&mut out);
        } else if self.held.len() > MAX_HELD {
            let (o, tag) = self.held.remove(0);
            out.rejected.push((tag, self.unconfirmed(&o)));
        }
        out
    }

    /// The feed ended: what is still held is rejected, unless the clock never started (a
    /// feed shorter than the confirmations needed), when the largest agreeing group
    /// starts it.
    pub fn finish(&mut self) -> Verdicts<T> {
        let mut out = Verdicts::default();
        if self.clock_ms.is_none()
            && let Some(start) = self.best_start()
        {
            self.clock_ms = Some(start);
            self.release_reachable(&mut out);
        }
        for (o, tag) in std::mem::take(&mut self.held) {
            let reason = self.unconfirmed(&o);
            out.rejected.push((tag, reason));
        }
        out
    }

    /// The times of the held observations that agree with `t` (within `max_jump`).
    fn near(&self, t: i64) -> impl Iterator<Item = i64> + '_ {
        self.held
            .iter()
            .map(|(o, _)| o.time_ms)
            .filter(move |u| (u - t).abs() <= self.max_jump_ms)
    }

    /// The earliest time of the largest group of held observations that agree.
    fn best_start(&self) -> Option<i64> {
        let (_, t) = self
            .held
            .iter()
            .map(|(o, _)| (self.near(o.time_ms).count(), o.time_ms))
            .max_by_key(|&(n, t)| (n, std::cmp::Reverse(t)))?;
        self.near(t).min()
    }

    /// Releases, in time order, the held observations the clock now reaches.
    fn release_reachable(&mut self, out: &mut Verdicts<T>) {
        let Some(clock) = self.clock_ms else {
            return;
        };
        let limit = clock.saturating_add(self.max_jump_ms);
        let (mut reachable, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.held)
            .into_iter()
            .partition(|(o, _)| o.time_ms <= limit);
        self.held = rest;
        reachable.sort_by_key(|(o, _)| o.time_ms);
        if let Some((o, _)) = reachable.last() {
            self.clock_ms = Some(clock.max(o.time_ms));
        }
        out.released.extend(reachable);
    }

    fn unconfirmed(&self, o: &super::Observation) -> String {
        let when = rosa_core::utc::format_utc(o.time_ms);
        match self.clock_ms {
            Some(c) => format!(
                "dated {when}, {:.0} s ahead of the feed's time {} (more than adapter.max_time_jump_s = {:.0}), and no other observation confirmed it",
                (o.time_ms - c) as f64 / 1000.0,
                rosa_core::utc::format_utc(c),
                self.max_jump_ms as f64 / 1000.0
            ),
            None => format!("dated {when}, and no other observation confirmed the feed's time"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Observation;
    use super::*;

    const T0: i64 = 1_797_267_000_000;
    const JUMP: i64 = 600_000;

    fn at(t: i64) -> Observation {
        Observation {
            time_ms: t,
            ..Observation::default()
        }
    }

    fn released(v: &Verdicts<u32>) -> Vec<u32> {
        v.released.iter().map(|(_, tag)| *tag).collect()
    }

    /// Offers lines 1.. at `times`; returns the tags released and rejected along the way.
    fn feed(gate: &mut TimeGate<u32>, times: &[i64]) -> (Vec<u32>, Vec<u32>) {
        let (mut ok, mut no) = (Vec::new(), Vec::new());
        for (k, &t) in times.iter().enumerate() {
            let v = gate.offer(at(t), k as u32 + 1);
            ok.extend(released(&v));
            no.extend(v.rejected.iter().map(|(tag, _)| *tag));
        }
        (ok, no)
    }

    #[test]
    fn the_clock_starts_when_three_lines_agree_and_then_follows_the_feed() {
        let mut gate = TimeGate::new(JUMP, 3);
        let (ok, no) = feed(&mut gate, &[T0, T0 + 1_000, T0 + 2_000, T0 + 3_000]);
        assert_eq!((ok, no), (vec![1, 2, 3, 4], vec![]));
        assert_eq!(gate.clock_ms(), Some(T0 + 3_000));
    }

    #[test]
    fn one_line_dated_years_ahead_never_moves_the_clock() {
        let mut gate = TimeGate::new(JUMP, 3);
        let years = 50 * 365 * 86_400_000;
        let times = [
            T0,
            T0 + 1_000,
            T0 + 2_000,
            T0 + years,
            T0 + 3_000,
            T0 + 4_000,
        ];
        let (ok, no) = feed(&mut gate, &times);
        assert_eq!((ok, no), (vec![1, 2, 3, 5, 6], vec![]));
        assert_eq!(gate.clock_ms(), Some(T0 + 4_000));
        assert_eq!(gate.held(), 1);
        let end = gate.finish();
        assert!(end.released.is_empty());
        assert_eq!(end.rejected.len(), 1);
        assert_eq!(end.rejected[0].0, 4);
        assert!(end.rejected[0].1.contains("no other observation confirmed"));
        // A hostile first line does not start the clock either.
        let mut gate = TimeGate::new(JUMP, 3);
        let (ok, _) = feed(&mut gate, &[T0 + years, T0, T0 + 1_000, T0 + 2_000]);
        assert_eq!(ok, vec![2, 3, 4]);
        assert_eq!(gate.clock_ms(), Some(T0 + 2_000));
    }

    #[test]
    fn a_feed_that_resumes_after_a_gap_moves_the_clock_once_confirmed() {
        let mut gate = TimeGate::new(JUMP, 3);
        let gap = 2 * 3_600_000;
        let times = [
            T0,
            T0 + 1,
            T0 + 2,
            T0 + gap,
            T0 + gap + 1_000,
            T0 + gap + 2_000,
        ];
        let (ok, no) = feed(&mut gate, &times);
        assert_eq!((ok, no), (vec![1, 2, 3, 4, 5, 6], vec![]));
        assert_eq!(gate.clock_ms(), Some(T0 + gap + 2_000));
    }

    #[test]
    fn times_before_the_epoch_are_rejected_and_short_feeds_still_start() {
        let mut gate = TimeGate::new(JUMP, 3);
        let v = gate.offer(at(-5), 1);
        assert_eq!(v.rejected.len(), 1);
        assert!(v.rejected[0].1.contains("before 1970"));
        // Two lines only: the end of the feed starts the clock from them.
        let (ok, _) = feed(&mut gate, &[T0, T0 + 1_000]);
        assert!(ok.is_empty());
        let end = gate.finish();
        assert_eq!(released(&end), vec![1, 2]);
        assert!(end.rejected.is_empty());
    }

    #[test]
    fn lines_that_never_agree_do_not_grow_memory() {
        let mut gate = TimeGate::new(JUMP, 3);
        feed(&mut gate, &[T0, T0 + 1, T0 + 2]);
        let day = 86_400_000;
        let times: Vec<i64> = (1..=1000).map(|k| T0 + k * day).collect();
        let (ok, no) = feed(&mut gate, &times);
        assert!(ok.is_empty());
        assert_eq!(no.len(), 1000 - MAX_HELD);
        assert_eq!(gate.held(), MAX_HELD);
    }
}
