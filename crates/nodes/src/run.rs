//! `rosa run`: every node in one process on one zenoh session — recorder, optimizer, horizon
//! manager, replay — with a progress line and a summary at the end.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;
use zenoh::Session;

use crate::adapter::{AdapterError, AdapterOptions, AdapterStats};
use crate::recorder::{Recorder, RecorderError};
use crate::replay::{ReplayError, ReplayOptions, ReplayStats};
use crate::session::BusError;
use crate::{Inbox, optimizer};
use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{BudgetSpec, FlightAnnouncement, PlanningWindow, RecommendedSchedule};
use rosa_core::airport::Airport;
use rosa_stream::config::RosaConfig;
use rosa_stream::decide::DecisionContext;
use rosa_stream::horizon::{Horizon, HorizonStats};
use rosa_stream::recorded_config::{RunInput, recording_metadata};
use rosa_stream::template::{TemplateError, window_template};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Setup(String),
    #[error("the {node} failed: {reason}")]
    Node { node: &'static str, reason: String },
    #[error(transparent)]
    Template(#[from] TemplateError),
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(transparent)]
    Recorder(#[from] RecorderError),
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error(transparent)]
    Adapter(#[from] AdapterError),
}

/// A node task's end as the run's: its error or its panic fails the run, naming the node.
fn node_outcome<T, E: std::fmt::Display>(
    node: &'static str,
    joined: Result<Result<T, E>, tokio::task::JoinError>,
) -> Result<T, RunError> {
    let reason = match joined {
        Ok(Ok(value)) => return Ok(value),
        Ok(Err(e)) => e.to_string(),
        Err(e) if e.is_panic() => {
            let payload = e.into_panic();
            let text = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            format!("panicked: {text}")
        }
        Err(e) => e.to_string(),
    };
    Err(RunError::Node { node, reason })
}

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub replay: ReplayOptions,
    /// A surveillance feed instead of the replay.
    pub feed: Option<AdapterOptions>,
    /// Where to record (None: no recording).
    pub record: Option<PathBuf>,
    pub budget: BudgetSpec,
    pub progress: bool,
    /// Before replaying, wait this long for a subscriber in another process to the
    /// recommended schedules (a display, a test client).
    pub wait_remote: Option<Duration>,
}

/// Seal-to-publication latency and compute time, per window.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timing {
    pub compute_ms_mean: f64,
    pub compute_ms_max: f64,
    pub latency_ms_p50: f64,
    pub latency_ms_p99: f64,
    pub latency_ms_max: f64,
}

/// `rosa run`'s summary.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Planning windows decided.
    pub windows: u64,
    /// Flights advised.
    pub flights: u64,
    pub schedules_published: u64,
    /// Flights that could not be served in time (`advice.late` says why).
    pub late_flights: u64,
    /// Flights whose final slot misses their due time.
    pub due_missed: u64,
    pub rejected: u64,
    pub fell_back: u64,
    pub deadlines_missed: u64,
    pub recording: Option<String>,
    pub recorded_messages: u64,
    /// Mean over windows with flights of (FCFS − recommended) / FCFS makespan, percent.
    pub makespan_gain_vs_fcfs_pct: f64,
    /// Mean planned delay (start − target) of the recommended schedules and of FCFS.
    pub mean_delay_s: f64,
    pub fcfs_mean_delay_s: f64,
    pub timing: Timing,
    /// Whether the advice came in time, judged from the messages.
    pub advice: rosa_stream::advice::AdviceReport,
    pub budget: BudgetSpec,
    pub method: String,
    pub bus_start_ms: Option<i64>,
    pub bus_end_ms: Option<i64>,
    pub wall_s: f64,
    pub horizon: HorizonStats,
    pub replay: ReplayStats,
    /// With a surveillance feed: what the adapter read and announced.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adapter: Option<AdapterStats>,
}

/// What the input task (replay or adapter) reports.
enum InputStats {
    Replay(ReplayStats),
    Adapter(Box<AdapterStats>),
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let k = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

/// What the run watches on the bus, folded as it comes: memory grows with the day's flights
/// (the advice judge's per-flight state) and a number per decision, not with the messages.
struct Monitor {
    inbox: Inbox,
    issued_at: HashMap<i64, Instant>,
    latencies: Vec<f64>,
    announcements: u64,
    advice: rosa_stream::advice::AdviceJudge,
    decisions: DecisionTotals,
    rejected: u64,
    last_seen: bool,
}

/// The sums over the decisions that the run's summary reports.
#[derive(Default)]
struct DecisionTotals {
    count: u64,
    last_window_start_ms: Option<i64>,
    /// Decisions with at least one slot, and their sums.
    with_flights: u64,
    makespan_gain_pct_sum: f64,
    slots: u64,
    mean_delay_slot_sum: f64,
    fcfs_mean_delay_slot_sum: f64,
    compute_ms: Vec<f64>,
    fell_back: u64,
    deadlines_missed: u64,
    /// Each flight's last recommendation: does it say the flight misses its due time?
    final_late: HashMap<String, bool>,
}

impl DecisionTotals {
    fn add(&mut self, r: &RecommendedSchedule) {
        self.count += 1;
        self.last_window_start_ms = Some(r.window_start_ms);
        if !r.slots.is_empty() {
            self.with_flights += 1;
            let f = r.fcfs_objectives.makespan_s;
            self.makespan_gain_pct_sum += if f.abs() > 0.0 {
                100.0 * (f - r.objectives.makespan_s) / f.abs()
            } else {
                0.0
            };
            let n = r.slots.len() as f64;
            self.mean_delay_slot_sum += r.objectives.mean_delay_s * n;
            self.fcfs_mean_delay_slot_sum += r.fcfs_objectives.mean_delay_s * n;
        }
        self.slots += r.slots.len() as u64;
        self.compute_ms.push(r.stats.compute_ms);
        self.fell_back += u64::from(r.stats.fell_back);
        self.deadlines_missed += u64::from(!r.stats.deadline_met);
        for s in &r.slots {
            self.final_late
                .insert(s.flight_id.clone(), r.late_flights.contains(&s.flight_id));
        }
    }
}

impl Monitor {
    async fn subscribe(
        session: &Session,
        keys: &Keys,
        states: Option<rosa_stream::horizon::StatesConfig>,
    ) -> Result<Monitor, RunError> {
        let topics = [
            Topic::FlightArrival,
            Topic::Window,
            Topic::Recommended,
            Topic::Errors,
        ];
        Ok(Monitor {
            inbox: Inbox::subscribe(session, &topics.map(|t| keys.key(t))).await?,
            issued_at: HashMap::new(),
            latencies: Vec::new(),
            announcements: 0,
            advice: rosa_stream::advice::AdviceJudge::with_states(states),
            decisions: DecisionTotals::default(),
            rejected: 0,
            last_seen: false,
        })
    }

    /// Takes the bus's messages until the input has ended and the last window is decided
    /// (or the optimizer has stopped); returns what the input reported.
    async fn follow(
        &mut self,
        keys: &Keys,
        mut input: tokio::task::JoinHandle<Result<InputStats, RunError>>,
        optimizer: &tokio::task::JoinHandle<Result<crate::optimizer::OptimizerStats, BusError>>,
        bar: Option<&indicatif::ProgressBar>,
    ) -> Result<InputStats, RunError> {
        let failed =
            |e: tokio::task::JoinError| RunError::Setup(format!("the replay task failed: {e}"));
        let mut input_result = None;
        loop {
            tokio::select! {
                m = self.inbox.recv() => match m {
                    Some(m) => self.take(keys, m),
                    None => break,
                },
                r = &mut input, if input_result.is_none() => {
                    input_result = Some(r.map_err(failed)??);
                }
            }
            if let Some(bar) = bar {
                bar.set_message(self.progress());
            }
            if input_result.is_some() && self.last_seen {
                break;
            }
            if input_result.is_some() && optimizer.is_finished() {
                // The optimizer ended (e.g. it could not decide the last window): take what
                // is still queued, then stop.
                while let Some(m) = self.inbox.try_recv() {
                    self.take(keys, m);
                }
                break;
            }
        }
        match input_result {
            Some(r) => Ok(r),
            None => input.await.map_err(failed)?,
        }
    }

    fn progress(&self) -> String {
        let bus = self
            .decisions
            .last_window_start_ms
            .map(format_utc)
            .unwrap_or_default();
        format!(
            "bus {bus} · windows decided {} · flights announced {} · rejects {}",
            self.decisions.count, self.announcements, self.rejected
        )
    }

    fn take(&mut self, keys: &Keys, m: crate::Incoming) {
        match keys.topic_of(&m.key) {
            Some(Topic::FlightArrival) => {
                if let Ok(a) = rosa_bus::decode::<FlightAnnouncement>(&m.payload) {
                    self.announcements += 1;
                    self.advice.announced(&a.flight_id, a.header.bus_time_ms);
                }
            }
            Some(Topic::Window) => {
                if let Ok(w) = rosa_bus::decode::<PlanningWindow>(&m.payload) {
                    self.issued_at.insert(w.index, Instant::now());
                    self.advice.window(&w);
                }
            }
            Some(Topic::Recommended) => {
                if let Ok(r) = rosa_bus::decode::<RecommendedSchedule>(&m.payload) {
                    if let Some(t) = self.issued_at.remove(&r.window_index) {
                        self.latencies.push(t.elapsed().as_secs_f64() * 1e3);
                    }
                    self.issued_at.retain(|index, _| *index > r.window_index);
                    self.last_seen |= r.last;
                    self.advice.decision(&r);
                    self.decisions.add(&r);
                }
            }
            Some(Topic::Errors) => self.rejected += 1,
            _ => {}
        }
    }
}

/// Runs every node on `session` until the replay has ended and its last window is decided.
pub async fn run(
    session: Session,
    config: &RosaConfig,
    airport: Airport,
    airport_name: &str,
    options: RunOptions,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let keys = Keys::new(airport_name);
    let (template, classes) = window_template(config, &airport, airport_name, options.budget)?;
    let method = template.method.clone();
    let mut monitor = Monitor::subscribe(&session, &keys, config.horizon.stability.states).await?;
    let recorder = match &options.record {
        Some(path) => Some(
            start_recorder(
                &session,
                &keys,
                path,
                config,
                &airport,
                airport_name,
                &options,
            )
            .await?,
        ),
        None => None,
    };
    let (stop_tx, stop_rx) = tokio::sync::watch::channel(false);
    // A feed's tracker (its aircraft database read) before any node starts.
    let tracker = match &options.feed {
        Some(f) => Some(crate::adapter::tracker_for(config, &airport, f)?),
        None => None,
    };
    let ctx = Arc::new(DecisionContext::new(config.clone(), airport));
    let optimizer_task = tokio::spawn(optimizer::run(
        session.clone(),
        keys.clone(),
        ctx,
        stop_rx.clone(),
    ));
    let horizon = Horizon::new(config.horizon.clone(), template, classes);
    let horizon_task = tokio::spawn(crate::horizon::run(
        session.clone(),
        keys.clone(),
        horizon,
        stop_rx.clone(),
    ));
    let bar = options.progress.then(progress_bar);
    // The horizon manager and the optimizer hold their tokens once subscribed.
    if !crate::replay::wait_for_subscribers(&session, &keys, Duration::from_secs(30)).await? {
        return Err(RunError::Setup(
            "the horizon manager and the optimizer did not come up within 30 s".into(),
        ));
    }
    if let Some(wait) = options.wait_remote {
        let key = keys.key(Topic::Recommended);
        let deadline = Instant::now() + wait;
        if !crate::replay::wait_for_match(&session, &key, true, deadline).await? {
            tracing::warn!("no remote subscriber to {key} within {wait:?}; replaying anyway");
        }
    }
    let replay_task = spawn_input(&session, &keys, config, &options, tracker);
    let replay_stats = monitor
        .follow(&keys, replay_task, &optimizer_task, bar.as_ref())
        .await?;
    let _ = stop_tx.send(true);
    // A failed node fails the run (the recorder, dropped on the way out, still finishes
    // the file).
    let horizon_stats = node_outcome("horizon manager", horizon_task.await)?;
    node_outcome("optimizer", optimizer_task.await)?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let (recording, recorded_messages) = match recorder {
        Some(r) => {
            let path = r.path().display().to_string();
            (Some(path), r.close().await?)
        }
        None => (None, 0),
    };
    let (replay_stats, adapter_stats) = match replay_stats {
        InputStats::Replay(r) => (r, None),
        InputStats::Adapter(a) => (ReplayStats::default(), Some(*a)),
    };
    Ok(summarise(
        monitor,
        horizon_stats,
        replay_stats,
        adapter_stats,
        recording,
        recorded_messages,
        options.budget,
        method,
        started.elapsed().as_secs_f64(),
    ))
}

/// The recorder, started with the run's metadata (config, airport, input) before any node.
async fn start_recorder(
    session: &Session,
    keys: &Keys,
    path: &std::path::Path,
    config: &RosaConfig,
    airport: &Airport,
    airport_name: &str,
    options: &RunOptions,
) -> Result<Recorder, RunError> {
    let input = match &options.feed {
        Some(feed) => RunInput::Feed(feed.source.describe()),
        None => RunInput::Replay(&options.replay.file),
    };
    let records = recording_metadata(config, airport, airport_name, input);
    let flush = Duration::from_millis(config.run.flush_ms.max(1));
    Ok(Recorder::start(session, keys, path, records, flush).await?)
}

fn progress_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .expect("a valid template"),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// The run's input, the replay of a day or a surveillance feed's adapter, as a task.
fn spawn_input(
    session: &Session,
    keys: &Keys,
    config: &RosaConfig,
    options: &RunOptions,
    tracker: Option<rosa_stream::adapters::tracker::Tracker>,
) -> tokio::task::JoinHandle<Result<InputStats, RunError>> {
    let (session, keys) = (session.clone(), keys.clone());
    let replay = options.replay.clone();
    let feed = options.feed.clone().zip(tracker);
    let config = config.clone();
    tokio::spawn(async move {
        match feed {
            Some((feed, tracker)) => crate::adapter::run(&session, &keys, &config, tracker, &feed)
                .await
                .map(|a| InputStats::Adapter(Box::new(a)))
                .map_err(RunError::from),
            None => crate::replay::run(&session, &keys, &replay)
                .await
                .map(InputStats::Replay)
                .map_err(RunError::from),
        }
    })
}

#[allow(clippy::too_many_arguments)]
fn summarise(
    mut monitor: Monitor,
    horizon: HorizonStats,
    replay: ReplayStats,
    adapter: Option<AdapterStats>,
    recording: Option<String>,
    recorded_messages: u64,
    budget: BudgetSpec,
    method: String,
    wall_s: f64,
) -> RunSummary {
    let d = &monitor.decisions;
    let advice = monitor.advice.report();
    let compute = &d.compute_ms;
    monitor.latencies.sort_by(f64::total_cmp);
    RunSummary {
        windows: d.count,
        flights: advice.flights_advised,
        schedules_published: d.count,
        late_flights: advice.late.len() as u64,
        due_missed: d.final_late.values().filter(|l| **l).count() as u64,
        rejected: monitor.rejected,
        fell_back: d.fell_back,
        deadlines_missed: d.deadlines_missed,
        recording,
        recorded_messages,
        makespan_gain_vs_fcfs_pct: d.makespan_gain_pct_sum / d.with_flights.max(1) as f64,
        mean_delay_s: d.mean_delay_slot_sum / d.slots.max(1) as f64,
        fcfs_mean_delay_s: d.fcfs_mean_delay_slot_sum / d.slots.max(1) as f64,
        timing: Timing {
            compute_ms_mean: compute.iter().sum::<f64>() / compute.len().max(1) as f64,
            compute_ms_max: compute.iter().copied().fold(0.0, f64::max),
            latency_ms_p50: percentile(&monitor.latencies, 0.5),
            latency_ms_p99: percentile(&monitor.latencies, 0.99),
            latency_ms_max: monitor.latencies.last().copied().unwrap_or(0.0),
        },
        advice,
        budget,
        method,
        bus_start_ms: adapter.as_ref().map_or(replay.first_ms, |a| a.first_ms),
        bus_end_ms: adapter.as_ref().map_or(replay.last_ms, |a| a.last_ms),
        wall_s,
        horizon,
        replay,
        adapter,
    }
}

use rosa_core::utc::format_utc;

/// A file name for a new recording: `runs/20261213T150301Z.mcap`.
pub fn default_recording(dir: &str) -> PathBuf {
    let stamp: String = format_utc(rosa_bus::messages::wall_clock_ms())
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    PathBuf::from(dir).join(format!("{stamp}.mcap"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_node_that_fails_or_panics_fails_the_run_by_name() {
        let rt = tokio::runtime::Runtime::new().unwrap();
        let panicked = rt.block_on(rt.spawn(async {
            if true {
                panic!("the window had no runways");
            }
            Ok::<u32, BusError>(1)
        }));
        let e = node_outcome("optimizer", panicked).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the optimizer failed: panicked: the window had no runways"
        );
        let failed = rt
            .block_on(rt.spawn(async { Err::<u32, BusError>(BusError::Open("no route".into())) }));
        let e = node_outcome("horizon manager", failed).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the horizon manager failed: cannot open the zenoh session: no route"
        );
        let fine = rt.block_on(rt.spawn(async { Ok::<u32, BusError>(7) }));
        assert_eq!(node_outcome("optimizer", fine).unwrap(), 7);
    }
}
