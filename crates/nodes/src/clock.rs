//! The bus clock an input node (replay, surveillance adapter) drives: it publishes a clock
//! tick at every decision epoch (`horizon.replan_s`) its input passes, so the horizon
//! manager re-plans on time when the input is quiet, and paces the input.
//!
//! - `Max`: as fast as the pipeline allows. The horizon manager holds input while a
//!   decision is outstanding, so decisions do not depend on speed; at the end the clock
//!   waits for the last decision (as long as decisions keep coming).
//! - `Rate(r)`: `r` bus seconds per wall second.
//! - `Live`: the input is real time already (a live feed); no sleeping.

use std::time::{Duration, Instant};

use zenoh::Session;

use crate::Inbox;
use crate::session::{BusError, publish};
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{ClockTick, Header, RecommendedSchedule};
use rosa_bus::{decode, encode};
use rosa_stream::horizon::HorizonConfig;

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
    last_decided: bool,
    /// Bus time of the last tick or input.
    bus_ms: Option<i64>,
    started: Option<(Instant, i64)>,
    /// Clock ticks published at decision epochs.
    pub epochs_ticked: u64,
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
            last_decided: false,
            bus_ms: None,
            started: None,
            epochs_ticked: 0,
            decisions_missed: 0,
        })
    }

    pub fn bus_ms(&self) -> Option<i64> {
        self.bus_ms
    }

    /// The next epoch tick after the current bus time (None before the first input).
    pub fn next_tick_ms(&self) -> Option<i64> {
        self.bus_ms.map(|t| self.horizon.cadence_after(t))
    }

    fn note(&mut self, payload: &[u8]) {
        if let Ok(r) = decode::<RecommendedSchedule>(payload) {
            self.last_decided |= r.last;
        }
    }

    /// Waits until `done`, for as long as decisions keep coming: the timeout counts from
    /// the last decision seen.
    async fn wait_for(&mut self, done: impl Fn(&Self) -> bool) -> bool {
        let mut deadline = Instant::now() + self.decision_timeout;
        loop {
            while let Some(m) = self.decisions.try_recv() {
                self.note(&m.payload);
                deadline = Instant::now() + self.decision_timeout;
            }
            if done(self) {
                return true;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return false;
            }
            match tokio::time::timeout(left, self.decisions.recv()).await {
                Ok(Some(m)) => {
                    self.note(&m.payload);
                    deadline = Instant::now() + self.decision_timeout;
                }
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

    /// Moves bus time to `t`: paces (with a rate) and ticks at every epoch passed (one
    /// tick for a jump over many quiet epochs: the horizon manager holds each epoch it needs
    /// from any later time). Time never goes back.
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
        let next = self.horizon.cadence_after(prev);
        if next <= t_ms {
            let last = t_ms.div_euclid(self.horizon.replan_ms()) * self.horizon.replan_ms();
            // Every epoch passed, unless the jump is long (then the last one stands for all).
            let step = self.horizon.replan_ms();
            let first = if (last - next) / step > 64 {
                last
            } else {
                next
            };
            let mut k = first;
            while k <= last {
                self.tick(k, false).await?;
                self.epochs_ticked += 1;
                k += step;
            }
        }
        self.bus_ms = Some(t_ms.max(prev));
        while let Some(m) = self.decisions.try_recv() {
            self.note(&m.payload);
        }
        Ok(())
    }

    /// The input has ended: a final tick (the horizon plans what is left), then the wait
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
