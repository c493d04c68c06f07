//! The bus clock an input node (replay, surveillance adapter) drives: it publishes a clock
//! tick at every window's seal time its input passes and, when pacing allows, keeps the
//! input in step with the pipeline.
//!
//! - `Max`: as fast as the pipeline allows; at every seal tick it waits for that window's
//!   decision before going on, so decisions do not depend on speed.
//! - `Rate(r)`: `r` bus seconds per wall second.
//! - `Live`: the input is real time already (a live feed); no sleeping, no waiting.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use zenoh::Session;

use crate::bus::keys::{Keys, Topic};
use crate::bus::messages::{ClockTick, Header, RecommendedSchedule};
use crate::bus::session::{BusError, publish};
use crate::bus::{decode, encode};
use crate::horizon::HorizonConfig;
use crate::nodes::Inbox;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    Max,
    Rate(f64),
    Live,
}

pub struct BusClock<'a> {
    session: &'a Session,
    keys: &'a Keys,
    horizon: HorizonConfig,
    pacing: Pacing,
    decision_timeout: Duration,
    decisions: Inbox,
    decided: BTreeSet<i64>,
    last_decided: bool,
    /// Bus time of the last tick or input.
    bus_ms: Option<i64>,
    started: Option<(Instant, i64)>,
    pub windows_waited: u64,
    pub decisions_missed: u64,
}

impl<'a> BusClock<'a> {
    pub async fn new(
        session: &'a Session,
        keys: &'a Keys,
        horizon: HorizonConfig,
        pacing: Pacing,
        decision_timeout: Duration,
    ) -> Result<BusClock<'a>, BusError> {
        let decisions = Inbox::subscribe(session, &[keys.key(Topic::Recommended)]).await?;
        Ok(BusClock {
            session,
            keys,
            horizon,
            pacing,
            decision_timeout,
            decisions,
            decided: BTreeSet::new(),
            last_decided: false,
            bus_ms: None,
            started: None,
            windows_waited: 0,
            decisions_missed: 0,
        })
    }

    pub fn bus_ms(&self) -> Option<i64> {
        self.bus_ms
    }

    /// The next seal time after the current bus time (None before the first input).
    pub fn next_seal_ms(&self) -> Option<i64> {
        self.bus_ms
            .map(|t| self.horizon.seal_time(self.horizon.first_open(t)))
    }

    fn note(&mut self, payload: &[u8]) {
        if let Ok(r) = decode::<RecommendedSchedule>(payload) {
            self.decided.insert(r.window_index);
            self.last_decided |= r.last;
        }
    }

    async fn wait_for(&mut self, done: impl Fn(&Self) -> bool) -> bool {
        let deadline = Instant::now() + self.decision_timeout;
        loop {
            while let Ok(m) = self.decisions.rx.try_recv() {
                self.note(&m.payload);
            }
            if done(self) {
                return true;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            match tokio::time::timeout(left, self.decisions.rx.recv()).await {
                Ok(Some(m)) => self.note(&m.payload),
                Ok(None) | Err(_) => return false,
            }
        }
    }

    async fn tick(&mut self, t_ms: i64, final_tick: bool) -> Result<(), BusError> {
        let tick = ClockTick {
            header: Header::at(t_ms),
            final_tick,
        };
        publish(self.session, &self.keys.key(Topic::Clock), encode(&tick)).await
    }

    /// Moves bus time to `t`: paces (with a rate), ticks at every seal time passed and, at
    /// full speed, waits for each such window's decision. Time never goes back.
    pub async fn advance_to(&mut self, t_ms: i64) -> Result<(), BusError> {
        let Some(prev) = self.bus_ms else {
            self.bus_ms = Some(t_ms);
            self.started = Some((Instant::now(), t_ms));
            return self.tick(t_ms, false).await;
        };
        if let (Pacing::Rate(rate), Some((wall0, bus0))) = (self.pacing, self.started) {
            let due =
                wall0 + Duration::from_secs_f64(((t_ms - bus0).max(0) as f64 / 1000.0) / rate);
            tokio::time::sleep_until(due.into()).await;
        }
        let mut k = self.horizon.first_open(prev);
        while self.horizon.seal_time(k) <= t_ms {
            self.tick(self.horizon.seal_time(k), false).await?;
            if self.pacing == Pacing::Max {
                self.windows_waited += 1;
                if !self.wait_for(|c| c.decided.contains(&k)).await {
                    self.decisions_missed += 1;
                    tracing::warn!(window = k, "no decision within the timeout; going on");
                }
            }
            k += 1;
        }
        self.bus_ms = Some(t_ms.max(prev));
        Ok(())
    }

    /// The input has ended: a final tick (the horizon seals what is left), then the wait
    /// for the last decision.
    pub async fn finish(&mut self) -> Result<(), BusError> {
        let end = self.bus_ms.unwrap_or(0);
        self.tick(end, true).await?;
        if !self.wait_for(|c| c.last_decided).await {
            self.decisions_missed += 1;
            tracing::warn!("the last window's decision did not arrive within the timeout");
        }
        Ok(())
    }
}
