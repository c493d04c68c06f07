//! The study shared over the bus: study workers (`rosa node study-worker`) answer queries
//! for one (scenario, seed) of the study each, and a coordinator (`rosa bench study
//! --workers N`) hands its jobs out to them.
//!
//! zenoh has no work queue, so every worker has its own key
//! (`rosa/<airport>/study/worker/<zid>`, a queryable and a liveliness token of the same
//! name); the coordinator finds them by liveliness and keeps one job in flight per worker.
//! Workers that come up later join in. A worker that vanishes (its query ends without an
//! answer) loses its job to the others, or to the next worker to come up;
//! a job the worker refuses ends the run with the worker's reason, since another worker
//! would refuse it too. Under an evaluation budget the outcome is the same bit for bit as
//! the study run in one process.

use std::collections::{BTreeSet, VecDeque};
use std::time::{Duration, Instant};

use zenoh::Session;
use zenoh::query::{ConsolidationMode, QueryTarget};

use crate::session::BusError;
use rosa_bus::keys::Keys;
use rosa_bus::messages::{Header, StudyDone, StudyJob, StudyRefused};
use rosa_bus::{decode, encode};
use rosa_core::airport::Airport;
use rosa_core::optimizer::SearchBudget;
use rosa_core::settings::CoreConfig;
use rosa_core::study::{SeedOutcome, seed_outcome};
use rosa_stream::decide::core_digest;

/// What a worker did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct WorkerStats {
    pub worker: String,
    pub done: u64,
    pub refused: u64,
    /// Jobs left unfinished when the worker was stopped.
    pub abandoned: u64,
}

/// Runs one job: the config and airport rebuilt from the job alone, checked against the
/// digest the coordinator computed, then the study.
pub fn run_job(job: &StudyJob) -> Result<SeedOutcome, JobError> {
    let airport =
        Airport::from_toml(&job.airport_toml, &job.airport_file).map_err(JobError::Airport)?;
    let digest = core_digest(&job.config, &airport);
    if digest != job.config_digest {
        return Err(JobError::NotIntact {
            digest,
            coordinator: job.config_digest.clone(),
        });
    }
    seed_outcome(
        &job.config,
        &airport,
        job.scenario,
        job.seed,
        job.replications,
        job.budget,
    )
    .map_err(JobError::Study)
}

/// Why a worker refuses or fails a job.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error("the job's airport does not load: {0}")]
    Airport(rosa_core::airport::ConfigError),
    #[error(
        "the job's configuration did not arrive intact (digest {digest}, the coordinator's {coordinator})"
    )]
    NotIntact { digest: String, coordinator: String },
    #[error("{0}")]
    Study(rosa_core::study::StudyError),
}

/// What a worker tells about itself as it goes (for its log).
#[derive(Debug, Clone, PartialEq)]
pub enum WorkerEvent {
    Ready { worker: String },
    Started { job: u64, scenario: u32, seed: u64 },
    Refused { job: Option<u64>, reason: String },
}

/// Serves study jobs, one at a time, until `stop` fires. Bad requests are refused with the
/// reason; the worker stays up.
pub async fn serve(
    session: Session,
    keys: Keys,
    mut stop: tokio::sync::watch::Receiver<bool>,
    mut on_event: impl FnMut(WorkerEvent),
) -> Result<WorkerStats, BusError> {
    let worker = session.zid().to_string();
    let key = keys.study_worker(&worker);
    let queryable =
        session
            .declare_queryable(key.as_str())
            .await
            .map_err(|e| BusError::Subscribe {
                key: key.clone(),
                reason: e.to_string(),
            })?;
    let _token = crate::declare_token(&session, key.clone()).await?;
    on_event(WorkerEvent::Ready {
        worker: worker.clone(),
    });
    let mut stats = WorkerStats {
        worker: worker.clone(),
        ..WorkerStats::default()
    };
    loop {
        let query = tokio::select! {
            q = queryable.recv_async() => match q { Ok(q) => q, Err(_) => break },
            _ = stop.changed() => break,
        };
        let bytes = query
            .payload()
            .map(|p| p.to_bytes().into_owned())
            .unwrap_or_default();
        let answer = match decode::<StudyJob>(&bytes) {
            Err(e) => Err((None, format!("not a study job: {e}"))),
            Ok(job) => {
                on_event(WorkerEvent::Started {
                    job: job.job,
                    scenario: job.scenario,
                    seed: job.seed,
                });
                let started = Instant::now();
                let running = tokio::task::spawn_blocking(move || (run_job(&job), job));
                // Stopping does not wait for the job: its query ends unanswered, and the
                // coordinator gives it to another worker.
                let ran = tokio::select! {
                    r = running => r.map_err(|e| (None, format!("the study panicked: {e}"))),
                    _ = stop.changed() => {
                        stats.abandoned += 1;
                        break;
                    }
                };
                match ran {
                    Ok((Ok(outcome), job)) => Ok(StudyDone {
                        header: Header::now(),
                        job: job.job,
                        worker: worker.clone(),
                        config_digest: job.config_digest.clone(),
                        code_version: env!("CARGO_PKG_VERSION").into(),
                        wall_s: started.elapsed().as_secs_f64(),
                        outcome,
                    }),
                    Ok((Err(reason), job)) => Err((Some(job.job), reason.to_string())),
                    Err(e) => Err(e),
                }
            }
        };
        let sent = match answer {
            Ok(done) => {
                stats.done += 1;
                query.reply(key.as_str(), encode(&done)).await
            }
            Err((job, reason)) => {
                stats.refused += 1;
                on_event(WorkerEvent::Refused {
                    job,
                    reason: reason.clone(),
                });
                let refused = StudyRefused {
                    header: Header::now(),
                    job,
                    worker: worker.clone(),
                    reason,
                };
                query.reply_err(encode(&refused)).await
            }
        };
        if let Err(e) = sent {
            tracing::warn!("the answer to a study job was not sent: {e}");
        }
    }
    Ok(stats)
}

/// Why a shared study did not finish.
#[derive(Debug, thiserror::Error)]
pub enum DispatchError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("{found} of the {wanted} study workers asked for answered on {key} within {wait_s} s")]
    TooFewWorkers {
        found: usize,
        wanted: usize,
        key: String,
        wait_s: f64,
    },
    #[error("worker {worker} refused scenario {scenario} seed {seed}: {reason}")]
    Refused {
        worker: String,
        scenario: u32,
        seed: u64,
        reason: String,
    },
    #[error("every study worker was lost; {undone} jobs are undone")]
    AllWorkersLost { undone: usize },
}

/// What the coordinator tells about the run as it goes (for its log).
#[derive(Debug, Clone, PartialEq)]
pub enum DispatchEvent {
    Found {
        workers: Vec<String>,
    },
    Joined {
        worker: String,
    },
    Sent {
        worker: String,
        scenario: u32,
        seed: u64,
    },
    Done {
        worker: String,
        scenario: u32,
        seed: u64,
        wall_s: f64,
    },
    Lost {
        worker: String,
        scenario: u32,
        seed: u64,
        why: String,
    },
}

impl std::fmt::Display for DispatchEvent {
    /// The coordinator's log line for this step.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DispatchEvent::Found { workers } => write!(f, "study workers: {}", workers.join(", ")),
            DispatchEvent::Joined { worker } => write!(f, "study worker {worker} joined"),
            DispatchEvent::Sent {
                worker,
                scenario,
                seed,
            } => write!(f, "scenario {scenario} seed {seed} → {worker}"),
            DispatchEvent::Done {
                worker,
                scenario,
                seed,
                wall_s,
            } => write!(
                f,
                "scenario {scenario} seed {seed} done by {worker} in {wall_s:.1} s"
            ),
            DispatchEvent::Lost {
                worker,
                scenario,
                seed,
                why,
            } => write!(
                f,
                "worker {worker} lost ({why}); scenario {scenario} seed {seed} goes to another"
            ),
        }
    }
}

/// A study cannot be shared out as asked.
#[derive(Debug, thiserror::Error)]
pub enum JobsError {
    #[error(transparent)]
    Airport(#[from] rosa_core::airport::ConfigError),
    #[error("--scenarios: {airport} has no scenario {scenario}")]
    UnknownScenario { airport: String, scenario: u32 },
}

/// Every (scenario, seed 1..=seeds) of a study as a job for the workers: the core's settings
/// (all a study depends on), the airport's text to rebuild it from, and their digest.
pub fn jobs(
    config: &CoreConfig,
    airport_name: &str,
    airport: &Airport,
    scenarios: &[u32],
    seeds: u64,
    replications: u64,
    budget: SearchBudget,
) -> Result<Vec<StudyJob>, JobsError> {
    let (airport_toml, airport_file) = config.airport_text(airport_name, None)?;
    if let Some(&scenario) = scenarios.iter().find(|&&s| airport.scenario(s).is_none()) {
        return Err(JobsError::UnknownScenario {
            airport: airport.icao().to_owned(),
            scenario,
        });
    }
    let config_digest = core_digest(config, airport);
    let mut jobs = Vec::new();
    for &scenario in scenarios {
        for seed in 1..=seeds {
            jobs.push(StudyJob {
                header: Header::now(),
                job: jobs.len() as u64,
                config: config.clone(),
                airport_toml: airport_toml.clone(),
                airport_file: airport_file.clone(),
                config_digest: config_digest.clone(),
                scenario,
                seed,
                replications,
                budget,
            });
        }
    }
    Ok(jobs)
}

/// The ids of the study workers alive now.
async fn live_workers(session: &Session, keys: &Keys) -> Result<BTreeSet<String>, BusError> {
    let prefix = keys.study_worker("");
    Ok(crate::live_tokens(session, &keys.study_worker("*"))
        .await?
        .iter()
        .filter_map(|key| key.strip_prefix(&prefix).map(str::to_owned))
        .collect())
}

/// Live workers not in `known`, waiting up to `wait` until there are at least `wanted`.
async fn wait_for_workers(
    session: &Session,
    keys: &Keys,
    known: &BTreeSet<String>,
    wanted: usize,
    wait: Duration,
) -> Result<Vec<String>, BusError> {
    let deadline = Instant::now() + wait;
    loop {
        let fresh: Vec<String> = live_workers(session, keys)
            .await?
            .difference(known)
            .cloned()
            .collect();
        if fresh.len() >= wanted || Instant::now() >= deadline {
            return Ok(fresh);
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// How one query to a worker ended.
enum Answer {
    Done(StudyDone),
    Refused(String),
    /// No answer: the worker went away, timed out or answered with something else.
    Lost(String),
}

async fn ask(session: Session, key: String, job: &StudyJob, timeout: Duration) -> Answer {
    let replies = match session
        .get(key.as_str())
        .payload(encode(job))
        .target(QueryTarget::BestMatching)
        .consolidation(ConsolidationMode::None)
        .timeout(timeout)
        .await
    {
        Ok(r) => r,
        Err(e) => return Answer::Lost(format!("the query was not sent: {e}")),
    };
    let Ok(reply) = replies.recv_async().await else {
        return Answer::Lost("no answer".into());
    };
    match reply.result() {
        Ok(sample) => match decode::<StudyDone>(&sample.payload().to_bytes()) {
            Ok(done) => match answers(job, &done) {
                Ok(()) => Answer::Done(done),
                Err(why) => Answer::Lost(why),
            },
            Err(e) => Answer::Lost(format!("an answer that does not decode: {e}")),
        },
        // Only a worker's own refusal is final; zenoh's errors (a timeout) are not.
        Err(err) => match decode::<StudyRefused>(&err.payload().to_bytes()) {
            Ok(refused) => Answer::Refused(refused.reason),
            Err(_) => Answer::Lost(
                err.payload()
                    .try_to_string()
                    .map_or_else(|_| "an error reply".to_owned(), |s| s.into_owned()),
            ),
        },
    }
}

/// Whether `done` answers `job`: the same job, scenario, seed and configuration, and an
/// outcome of the shape the table reads (a worker of another build may differ).
pub fn answers(job: &StudyJob, done: &StudyDone) -> Result<(), String> {
    let o = &done.outcome;
    let metrics = rosa_core::study::TABLE_METRICS.len();
    let checks = [
        (
            done.job == job.job,
            format!("an answer to job {} instead of {}", done.job, job.job),
        ),
        (
            (o.scenario, o.seed) == (job.scenario, job.seed),
            format!(
                "scenario {} seed {} instead of scenario {} seed {}",
                o.scenario, o.seed, job.scenario, job.seed
            ),
        ),
        (
            done.config_digest == job.config_digest,
            format!(
                "config digest {} instead of {} (code version {})",
                done.config_digest, job.config_digest, done.code_version
            ),
        ),
        (
            o.values.len() == metrics + 1
                && o.floors.len() == metrics
                && o.differences.len() == metrics,
            format!(
                "{} values, {} floors, {} differences instead of {}, {metrics}, {metrics} (code version {})",
                o.values.len(),
                o.floors.len(),
                o.differences.len(),
                metrics + 1,
                done.code_version
            ),
        ),
    ];
    match checks.into_iter().find(|(ok, _)| !ok) {
        Some((_, why)) => Err(format!("worker {}: {why}", done.worker)),
        None => Ok(()),
    }
}

/// Hands `jobs` out to `wanted` study workers, one job in flight per worker, and returns
/// the outcomes in the jobs' order.
pub async fn dispatch(
    session: &Session,
    keys: &Keys,
    jobs: Vec<StudyJob>,
    wanted: usize,
    wait: Duration,
    job_timeout: Duration,
    mut on_event: impl FnMut(DispatchEvent),
) -> Result<Vec<SeedOutcome>, DispatchError> {
    let mut idle = wait_for_workers(session, keys, &BTreeSet::new(), wanted, wait).await?;
    if idle.len() < wanted {
        return Err(DispatchError::TooFewWorkers {
            found: idle.len(),
            wanted,
            key: keys.study_worker("*"),
            wait_s: wait.as_secs_f64(),
        });
    }
    on_event(DispatchEvent::Found {
        workers: idle.clone(),
    });
    // Every worker ever seen: a lost one is not asked again (a restarted one has a new id).
    let mut known: BTreeSet<String> = idle.iter().cloned().collect();
    idle.reverse(); // hand out in id order (popped from the back)
    let mut outcomes: Vec<Option<SeedOutcome>> = vec![None; jobs.len()];
    let mut queue: VecDeque<usize> = (0..jobs.len()).collect();
    let mut in_flight = tokio::task::JoinSet::new();
    loop {
        // Workers that joined since take jobs too. With none left at all, wait for one as
        // long as for the first ones.
        if !queue.is_empty() {
            let stranded = idle.is_empty() && in_flight.is_empty();
            let wait_now = if stranded { wait } else { Duration::ZERO };
            for worker in wait_for_workers(session, keys, &known, 1, wait_now).await? {
                on_event(DispatchEvent::Joined {
                    worker: worker.clone(),
                });
                known.insert(worker.clone());
                idle.insert(0, worker);
            }
        }
        while !queue.is_empty() && !idle.is_empty() {
            let (index, worker) = (queue.pop_front().unwrap(), idle.pop().unwrap());
            let job = jobs[index].clone();
            on_event(DispatchEvent::Sent {
                worker: worker.clone(),
                scenario: job.scenario,
                seed: job.seed,
            });
            let (session, key) = (session.clone(), keys.study_worker(&worker));
            in_flight.spawn(async move {
                let answer = ask(session, key, &job, job_timeout).await;
                (index, worker, answer)
            });
        }
        let Some(finished) = in_flight.join_next().await else {
            break;
        };
        let (index, worker, answer) = finished.expect("a study query task does not panic");
        let (scenario, seed) = (jobs[index].scenario, jobs[index].seed);
        match answer {
            Answer::Done(done) => {
                on_event(DispatchEvent::Done {
                    worker: worker.clone(),
                    scenario,
                    seed,
                    wall_s: done.wall_s,
                });
                outcomes[index] = Some(done.outcome);
                idle.push(worker);
            }
            Answer::Refused(reason) => {
                return Err(DispatchError::Refused {
                    worker,
                    scenario,
                    seed,
                    reason,
                });
            }
            Answer::Lost(why) => {
                on_event(DispatchEvent::Lost {
                    worker,
                    scenario,
                    seed,
                    why,
                });
                queue.push_front(index);
            }
        }
    }
    if !queue.is_empty() {
        return Err(DispatchError::AllWorkersLost {
            undone: queue.len(),
        });
    }
    Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every job is done when none is queued or in flight"))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reply a worker of this build gives to `job`, with an outcome of the right shape.
    fn done_for(job: &StudyJob) -> StudyDone {
        let metrics = rosa_core::study::TABLE_METRICS.len();
        StudyDone {
            header: Header::at(0),
            job: job.job,
            worker: "w1".into(),
            config_digest: job.config_digest.clone(),
            code_version: "0.1.0".into(),
            wall_s: 1.0,
            outcome: SeedOutcome {
                scenario: job.scenario,
                seed: job.seed,
                values: vec![[1.0; 3]; metrics + 1],
                floors: vec![None; metrics],
                differences: vec![[[0.0; 2]; 2]; metrics],
            },
        }
    }

    #[test]
    fn a_reply_is_checked_against_what_was_asked() {
        let config = rosa_stream::config::RosaConfig::default();
        let airport = config.airport("iad", None).unwrap();
        let budget = SearchBudget {
            evaluations: Some(10),
            wall_ms: None,
        };
        let jobs = jobs(&config.core, "iad", &airport, &[2], 2, 5, budget).unwrap();
        let job = &jobs[1];
        assert!(answers(job, &done_for(job)).is_ok());
        type Edit = fn(&mut StudyDone);
        let wrong: [(&str, Edit); 5] = [
            ("instead of 1", |d| d.job = 0),
            ("seed", |d| d.outcome.seed += 1),
            ("config digest", |d| d.config_digest = "0".repeat(16)),
            ("values", |d| {
                d.outcome.values.pop();
            }),
            ("differences", |d| d.outcome.differences.clear()),
        ];
        for (said, edit) in wrong {
            let mut d = done_for(job);
            edit(&mut d);
            let why = answers(job, &d).unwrap_err();
            assert!(why.contains(said) && why.starts_with("worker w1"), "{why}");
        }
    }
}
