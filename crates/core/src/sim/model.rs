//! The simulation model of one instance and schedule: each flight's release, path, planned
//! time and runway-occupancy law, prepared once so that a replication only draws and runs.

use std::sync::Arc;

use crate::airport::{Airport, Segment, TransitMode, Uncertainty};
use crate::model::{Instance, Operation, Schedule, Seconds};
use crate::sim::random::{BetaQuantiles, TruncatedNormal, flight_key};

/// The arrival path's segments, in flying order, ending at the runway threshold.
pub const ARRIVAL_PATH: [Segment; 5] = Segment::APPROACH;
/// After wheels-off, a departure climbs through these.
pub const DEPARTURE_CLIMB: [Segment; 3] = [
    Segment::TakeoffToInitialClimb,
    Segment::InitialClimbToEnrouteClimb,
    Segment::EnrouteClimbToDepartureFix,
];

/// What a replication needs to know about one flight.
#[derive(Debug, Clone)]
pub struct SimFlight {
    pub key: u64,
    pub operation: Operation,
    pub runway: usize,
    pub planned_s: Seconds,
    pub ready_s: Seconds,
    pub target_s: Seconds,
    pub due_s: Seconds,
    /// Nominal release (system-arrival) time.
    pub release_s: Seconds,
    /// Nominal time from release to the runway (target − release).
    pub transit_s: Seconds,
    /// Fractions of the path per segment (one entry for a departure's taxi).
    pub path_fractions: Vec<f64>,
    /// Nominal climb segment times after wheels-off (departures).
    pub climb_s: Vec<Seconds>,
    pub rot_mean_s: Seconds,
    /// Beta law of the ROT, by class (None: the ROT is its mean).
    pub rot_law: Option<usize>,
    pub fcfs_rank: usize,
    /// Whether the replication's measures include this flight (all by default; a study
    /// simulates traffic before and after its period but measures only the period).
    pub measured: bool,
}

/// The airport's random laws and path shapes, built once and shared by every model
/// (tabulating the Beta quantiles is the expensive part).
#[derive(Debug, Clone)]
pub struct SimLaws {
    pub classes: crate::model::ClassSet,
    pub release: [TruncatedNormal; 2],
    pub transit: TruncatedNormal,
    pub transit_mode: TransitMode,
    pub transit_applies: [bool; 2],
    /// Beta law of the ROT per class.
    pub rot_laws: Vec<BetaQuantiles>,
    /// Per class: fractions of the arrival path per segment, and the climb segment times.
    pub approach_fractions: Vec<Vec<f64>>,
    pub climb_s: Vec<Vec<Seconds>>,
    pub max_simultaneous_holding: u32,
    pub max_hold_s: Seconds,
    pub due_is_hard: bool,
}

impl SimLaws {
    pub fn new(airport: &Airport) -> SimLaws {
        let u: &Uncertainty = airport.uncertainty();
        let law = |p: &crate::airport::Perturbation| {
            TruncatedNormal::new(p.mean_s, p.sd_s, p.truncate_sd)
        };
        let approach_fractions = airport
            .classes()
            .iter()
            .map(|c| {
                let times: Vec<f64> = ARRIVAL_PATH
                    .iter()
                    .map(|s| airport.segment_s(*s, c))
                    .collect();
                let total: f64 = times.iter().sum();
                times
                    .iter()
                    .map(|t| {
                        if total > 0.0 {
                            t / total
                        } else {
                            1.0 / times.len() as f64
                        }
                    })
                    .collect()
            })
            .collect();
        let climb_s = airport
            .classes()
            .iter()
            .map(|c| {
                DEPARTURE_CLIMB
                    .iter()
                    .map(|s| airport.segment_s(*s, c))
                    .collect()
            })
            .collect();
        SimLaws {
            classes: airport.classes().clone(),
            release: [law(&u.release[0]), law(&u.release[1])],
            transit: law(&u.transit),
            transit_mode: u.transit_mode,
            transit_applies: u.transit_applies,
            rot_laws: airport
                .rot()
                .iter()
                .map(|r| BetaQuantiles::new(r.beta_alpha, r.beta_beta))
                .collect(),
            approach_fractions,
            climb_s,
            max_simultaneous_holding: u.max_simultaneous_holding,
            max_hold_s: u.max_hold_s,
            due_is_hard: u.due_is_hard,
        }
    }
}

/// Everything fixed across replications of one schedule.
#[derive(Debug, Clone)]
pub struct SimModel {
    pub flights: Vec<SimFlight>,
    /// Flight indices per runway in sequence order.
    pub sequences: Vec<Vec<usize>>,
    pub laws: Arc<SimLaws>,
    /// Every random variable at its mean.
    pub deterministic: bool,
}

/// A schedule the simulation cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("flight {0} has no slot in the schedule")]
    Unscheduled(String),
    #[error("the schedule refers to a flight or runway the instance does not have")]
    Unknown,
}

impl SimModel {
    /// Prepares `schedule` of `instance` under the airport's uncertainty (builds the laws;
    /// use [`SimModel::with_laws`] to share them across many schedules).
    pub fn new(
        instance: &Instance,
        schedule: &Schedule,
        airport: &Airport,
    ) -> Result<SimModel, ModelError> {
        SimModel::with_laws(instance, schedule, Arc::new(SimLaws::new(airport)))
    }

    /// Prepares `schedule` of `instance`. The laws give the segment proportions and the Beta
    /// ROT shapes when their classes are the instance's; otherwise the path is one segment
    /// and the ROT is its mean.
    pub fn with_laws(
        instance: &Instance,
        schedule: &Schedule,
        laws: Arc<SimLaws>,
    ) -> Result<SimModel, ModelError> {
        let same_classes = laws.classes == *instance.classes();
        let mut fcfs_rank = vec![0; instance.flights().len()];
        for (rank, &f) in instance.fcfs_order().iter().enumerate() {
            fcfs_rank[f] = rank;
        }
        let mut flights = Vec::with_capacity(instance.flights().len());
        for (i, f) in instance.flights().iter().enumerate() {
            let slot = schedule
                .slot_of(i)
                .ok_or_else(|| ModelError::Unscheduled(f.id.clone()))?;
            if slot.runway >= instance.runways().len() {
                return Err(ModelError::Unknown);
            }
            let class = f.wake_class.index();
            let (path_fractions, climb_s) = match (f.operation, same_classes) {
                (Operation::Arrival, true) => (laws.approach_fractions[class].clone(), Vec::new()),
                (Operation::Departure, true) => (vec![1.0], laws.climb_s[class].clone()),
                _ => (vec![1.0], Vec::new()),
            };
            flights.push(SimFlight {
                key: flight_key(&f.id),
                operation: f.operation,
                runway: slot.runway,
                planned_s: slot.time_s,
                ready_s: f.ready_s,
                target_s: f.target_s,
                due_s: f.due_s,
                release_s: f.system_arrival_s,
                transit_s: (f.target_s - f.system_arrival_s).max(0.0),
                path_fractions,
                climb_s,
                rot_mean_s: instance.occupancy_s()[i],
                rot_law: same_classes.then_some(class),
                fcfs_rank: fcfs_rank[i],
                measured: true,
            });
        }
        Ok(SimModel {
            flights,
            sequences: schedule.sequences(instance.runways().len()),
            laws,
            deterministic: false,
        })
    }

    /// Measures only the flights for which `measured` is true (the others still fly and
    /// constrain).
    pub fn measuring(mut self, measured: impl Fn(usize) -> bool) -> SimModel {
        for (i, f) in self.flights.iter_mut().enumerate() {
            f.measured = measured(i);
        }
        self
    }

    /// The same model with every random variable at its mean (releases at their nominal
    /// times, nominal transit, mean ROT): a replication then reproduces the timetable.
    pub fn deterministic(mut self) -> SimModel {
        self.deterministic = true;
        self
    }
}
