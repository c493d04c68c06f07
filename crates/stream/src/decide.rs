//! `decide(window) -> decision`: the optimizer node's whole job, as a pure function of a
//! planning window and the configuration (with an evaluation budget). Anytime: the greedy
//! schedule is computed first and published instead of the search's when the search fails
//! or finds nothing acceptable. Whatever is published has passed the independent checker
//! (only due-time misses of flights reported late may remain; they are listed).

use std::sync::Arc;
use std::time::Instant;

use crate::config::RosaConfig;
use rosa_bus::messages::{
    FrozenSlot, Header, LateFlight, ObjectivesSpec, ParetoSpec, PlanningWindow, Provenance,
    RecommendedSchedule, SlotSpec, SolverStats,
};
use rosa_core::airport::Airport;
use rosa_core::checker::check;
use rosa_core::model::{Closure, Flight, FrozenOp, Instance, Runway, Schedule};
use rosa_core::objectives::Objectives;
use rosa_core::optimizer::SearchBudget;
use rosa_core::sim::model::SimLaws;
use rosa_core::solve::{Method, Objective, Outcome, Request, solve};
use rosa_core::stability::{Anchor, Anchors};
use rosa_core::timetable::{Timetable, TimetableBuilder, TimingPolicy};

/// What every decision needs besides the window.
pub struct DecisionContext {
    /// The configuration, its optimizer with the horizon's planning policy applied.
    pub config: RosaConfig,
    pub airport: Airport,
    pub laws: Arc<SimLaws>,
    pub config_digest: String,
}

impl DecisionContext {
    pub fn new(mut config: RosaConfig, airport: Airport) -> DecisionContext {
        let laws = Arc::new(SimLaws::new(&airport));
        let config_digest = config_digest(&config, &airport);
        // The horizon's planning policy, for the searches of its windows only (the study's
        // one-window protocol keeps the optimizer as it is).
        config.optimizer.arrival_delay_weight = config.horizon.arrival_delay_weight;
        config.optimizer.max_delay_over_fcfs_s = config.horizon.max_delay_over_fcfs_s;
        if let Some(weights) = config.horizon.recommend_weights {
            config.optimizer.recommend_weights = weights;
        }
        DecisionContext {
            config,
            airport,
            laws,
            config_digest,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DecideError {
    #[error("window {window}: {reason}")]
    BadWindow { window: i64, reason: String },
    #[error("window {window}: no schedule passed the separation checker: {reason}")]
    Unsafe { window: i64, reason: String },
}

/// A stable digest of exactly what shapes a decision besides its window: the settings the
/// optimizer reads (greedy, optimizer with its search, SEDR, simulation), the horizon's
/// planning policy (stability, landing-delay weight, delay cap over FCFS) and the airport's
/// rules. Not the bus endpoints, recording and replay paths, the adapters' or the day
/// generator's settings, nor where the airport file lies: nodes that differ only there agree.
pub fn config_digest(config: &RosaConfig, airport: &Airport) -> String {
    #[derive(serde::Serialize)]
    struct Shaping<'a> {
        greedy: &'a rosa_core::settings::GreedyConfig,
        optimizer: &'a rosa_core::settings::OptimizerConfig,
        sedr: &'a rosa_core::settings::SedrConfig,
        simulation: &'a rosa_core::settings::SimulationConfig,
        stability: &'a crate::horizon::StabilityConfig,
        arrival_delay_weight: f64,
        max_delay_over_fcfs_s: Option<rosa_core::settings::PerOperation>,
        #[serde(skip_serializing_if = "Option::is_none")]
        recommend_weights: Option<[f64; 2]>,
    }
    let shaping = Shaping {
        greedy: &config.greedy,
        optimizer: &config.optimizer,
        sedr: &config.sedr,
        simulation: &config.simulation,
        stability: &config.horizon.stability,
        arrival_delay_weight: config.horizon.arrival_delay_weight,
        max_delay_over_fcfs_s: config.horizon.max_delay_over_fcfs_s,
        recommend_weights: config.horizon.recommend_weights,
    };
    digest_of(&shaping, airport)
}

/// The digest of recordings made before `config_digest` covered only what decides: the
/// configuration's JSON text as recorded (endpoints and paths included) and the airport as
/// loaded. Kept so that such a recording's `rosa-config` record still checks (from its
/// text: the configuration has gained keys since, so re-serialising it would differ).
pub fn legacy_config_digest(config_json: &str, airport: &Airport) -> String {
    fnv64_hex(&format!("{config_json}\n{airport:?}"))
}

/// The digest of a study job's configuration: every core section (a worker runs the whole
/// study from it) and the airport's rules.
pub fn core_digest(config: &rosa_core::settings::CoreConfig, airport: &Airport) -> String {
    digest_of(config, airport)
}

fn digest_of(settings: &impl serde::Serialize, airport: &Airport) -> String {
    fnv64_hex(&format!(
        "{}\n{}",
        serde_json::to_string(settings).expect("config serialises"),
        airport.rules_text()
    ))
}

fn fnv64_hex(text: &str) -> String {
    // FNV-1a, 64 bit: stable across builds and platforms.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

pub fn method_named(name: &str) -> Option<Method> {
    match name {
        "fcfs" => Some(Method::Fcfs),
        "greedy" => Some(Method::Greedy),
        "deterministic" => Some(Method::Deterministic),
        "sbo" => Some(Method::Sbo),
        _ => None,
    }
}

fn to_s(ms: i64, origin_ms: i64) -> f64 {
    (ms - origin_ms) as f64 / 1000.0
}

fn to_ms(s: f64, origin_ms: i64) -> i64 {
    origin_ms + (s * 1000.0).round() as i64
}

/// The window as the optimizer plans it: times in seconds from the epoch, and no flight
/// ready before the epoch plus its minimum lead (a due time before that lead moves to it;
/// the flight is reported late).
pub fn window_instance(w: &PlanningWindow, airport: &Airport) -> Result<Instance, DecideError> {
    instance_of(w, airport, true)
}

/// The window's flights with their announced times, no lead applied (the joined day of an
/// audit).
pub fn announced_instance(w: &PlanningWindow, airport: &Airport) -> Result<Instance, DecideError> {
    instance_of(w, airport, false)
}

fn instance_of(
    w: &PlanningWindow,
    airport: &Airport,
    clamp_to_lead: bool,
) -> Result<Instance, DecideError> {
    let bad = |reason: String| DecideError::BadWindow {
        window: w.index,
        reason,
    };
    let runways: Vec<Runway> = w
        .runways
        .iter()
        .map(|r| Runway {
            id: r.id.clone(),
            arrivals: r.arrivals,
            departures: r.departures,
        })
        .collect();
    let separation = airport
        .separation_for(&runways)
        .map_err(|e| bad(e.to_string()))?;
    let class = |name: &str, who: &str| {
        airport
            .classes()
            .lookup(name)
            .ok_or_else(|| bad(format!("{who}: unknown wake class \"{name}\"")))
    };
    let origin = w.start_ms;
    let mut flights = Vec::with_capacity(w.flights.len());
    let mut occupancy = Vec::with_capacity(w.flights.len());
    for f in &w.flights {
        let wake_class = class(&f.wake_class, &f.flight_id)?;
        let operation = f.operation.into();
        occupancy.push(airport.rot_mean_s(operation, wake_class));
        let mut ready_ms = f.ready_ms;
        if clamp_to_lead {
            ready_ms = ready_ms.max(w.start_ms + w.min_lead.of(f.operation));
        }
        flights.push(Flight {
            id: f.flight_id.clone(),
            callsign: f.callsign.clone(),
            icao_type: f.icao_type.clone(),
            operation,
            wake_class,
            system_arrival_s: to_s(f.system_arrival_ms.min(ready_ms), origin),
            ready_s: to_s(ready_ms, origin),
            target_s: to_s(f.target_ms, origin),
            due_s: to_s(f.due_ms.max(ready_ms), origin),
            cost: None,
        });
    }
    let mut frozen = Vec::with_capacity(w.frozen.len());
    for z in &w.frozen {
        // An operation frozen before a configuration change on an end no longer in use is
        // carried by the end of the same physical runway the window uses, if any.
        let physical = |end: &str| airport.find_end(end).map(|(i, _)| i);
        let runway = runways
            .iter()
            .position(|r| r.id == z.runway)
            .or_else(|| {
                let p = physical(&z.runway)?;
                runways.iter().position(|r| physical(&r.id) == Some(p))
            })
            .ok_or_else(|| {
                bad(format!(
                    "frozen {}: unknown runway {}",
                    z.flight_id, z.runway
                ))
            })?;
        let wake_class = class(&z.wake_class, &z.flight_id)?;
        let operation = z.operation.into();
        frozen.push(FrozenOp {
            id: z.flight_id.clone(),
            operation,
            wake_class,
            runway,
            time_s: to_s(z.time_ms, origin),
            occupancy_s: airport.rot_mean_s(operation, wake_class),
        });
    }
    // A frozen operation may share its id with a flight announced again later; the
    // frozen one wins and the flight is dropped from the frozen list's view.
    frozen.retain(|z| !flights.iter().any(|f| f.id == z.id));
    let mut instance = Instance::new(
        format!("{}-w{}", w.airport, w.index),
        airport.classes().clone(),
        runways,
        flights,
        frozen,
        separation,
        occupancy,
        Some(origin),
    )
    .map_err(|e| bad(e.to_string()))?;
    let closures = w
        .closures
        .iter()
        .filter_map(|c| {
            Some(Closure {
                runway: instance.runway_index(&c.runway)?,
                from_s: to_s(c.from_ms, origin),
                until_s: to_s(c.until_ms, origin),
            })
        })
        .collect();
    instance = instance
        .with_closures(closures)
        .map_err(|e| bad(e.to_string()))?
        .with_airport(Some(w.airport.clone()));
    Ok(instance)
}

/// Priority flights placed first, each at its earliest start around the frozen operations,
/// the closures and the priority flights before it (in order of ready time).
struct PriorityPlan {
    /// (flight, runway, start) in the window's instance.
    slots: Vec<(usize, usize, f64)>,
    /// Those that cannot start by their due time even so.
    late: Vec<rosa_core::timetable::Lateness>,
}

fn priority_slots(w: &PlanningWindow, instance: &Instance) -> PriorityPlan {
    let mut first: Vec<usize> = w
        .flights
        .iter()
        .filter(|f| f.priority.is_some())
        .filter_map(|f| instance.flight_index(&f.flight_id))
        .collect();
    first.sort_by(|&a, &b| {
        let (fa, fb) = (&instance.flights()[a], &instance.flights()[b]);
        fa.ready_s.total_cmp(&fb.ready_s).then(a.cmp(&b))
    });
    let mut builder = TimetableBuilder::new(instance, TimingPolicy::Earliest);
    let mut plan = PriorityPlan {
        slots: Vec::new(),
        late: Vec::new(),
    };
    for f in first {
        let p = builder.best_runway(f);
        builder.commit(f, p);
        let due_s = instance.flights()[f].due_s;
        if p.time_s > due_s + rosa_core::timetable::TIME_EPS {
            plan.late.push(rosa_core::timetable::Lateness {
                flight: f,
                placement: p,
                due_s,
            });
        }
        plan.slots.push((f, p.runway, p.time_s));
    }
    plan
}

/// The instance the search plans: the window's without its priority flights, which stand
/// in it as operations fixed at their slots.
fn around_priority(
    w: &PlanningWindow,
    instance: &Instance,
    priority: &PriorityPlan,
) -> Result<Instance, DecideError> {
    let bad = |e: rosa_core::model::InstanceError| DecideError::BadWindow {
        window: w.index,
        reason: e.to_string(),
    };
    let rest: Vec<usize> = (0..instance.flights().len())
        .filter(|f| !priority.slots.iter().any(|p| p.0 == *f))
        .collect();
    let mut frozen = instance.frozen().to_vec();
    frozen.extend(
        priority
            .slots
            .iter()
            .map(|&(f, runway, time_s)| instance.frozen_op(f, runway, time_s)),
    );
    instance
        .subset(&rest, instance.name().to_owned())
        .and_then(|sub| sub.with_frozen(frozen))
        .map_err(bad)
}

/// A timetable of the instance without the priority flights as one of the whole window.
fn with_priority(
    whole: &Instance,
    part: &Instance,
    priority: &PriorityPlan,
    timetable: &Timetable,
) -> Timetable {
    let index = |f: usize| {
        whole
            .flight_index(&part.flights()[f].id)
            .expect("a flight of the window")
    };
    let mut timed: Vec<(usize, usize, f64)> = priority.slots.clone();
    for slot in &timetable.schedule.slots {
        timed.push((index(slot.flight), slot.runway, slot.time_s));
    }
    Timetable {
        schedule: Schedule::from_timed(whole.runways().len(), &timed),
        late: timetable
            .late
            .iter()
            .map(|l| rosa_core::timetable::Lateness {
                flight: index(l.flight),
                ..l.clone()
            })
            .chain(priority.late.iter().cloned())
            .collect(),
    }
}

/// The previous recommendation as a schedule of this window's instance: advised flights
/// keep their runway and order, flights new to the plan go where the greedy schedule puts
/// them, merged by time. None when there is no previous plan.
fn warm_start(w: &PlanningWindow, instance: &Instance, greedy: &Schedule) -> Option<Schedule> {
    if w.previous.is_empty() {
        return None;
    }
    let mut keyed: Vec<(usize, usize, f64)> = Vec::with_capacity(instance.flights().len());
    for flight in 0..instance.flights().len() {
        let fallback = greedy.slot_of(flight)?;
        let previous = w
            .previous
            .iter()
            .find(|p| p.flight_id == instance.flights()[flight].id)
            .and_then(|p| Some((instance.runway_index(&p.runway)?, p.time_ms)))
            .filter(|&(runway, _)| {
                instance.runways()[runway].takes(instance.flights()[flight].operation)
            });
        keyed.push(match previous {
            Some((runway, time_ms)) => (flight, runway, to_s(time_ms, w.start_ms)),
            None => (flight, fallback.runway, fallback.time_s),
        });
    }
    Some(Schedule::from_timed(instance.runways().len(), &keyed))
}

/// Each advised flight's previous slot, in the state its time ahead of this epoch gives it.
fn anchors(w: &PlanningWindow, states: &crate::horizon::StatesConfig) -> Anchors {
    let anchors = w.previous.iter().map(|p| {
        let state = states.state(p.operation, p.time_ms - w.start_ms);
        let anchor = Anchor {
            runway: p.runway.clone(),
            time_s: to_s(p.time_ms, w.start_ms),
            state,
        };
        (p.flight_id.clone(), anchor)
    });
    Anchors::new(anchors, states.costs())
}

/// The largest move (seconds) of a previously advised flight between its previous slot and
/// `schedule`, counting a runway change as unbounded; and how many advised flights moved.
fn moves(w: &PlanningWindow, instance: &Instance, schedule: &Schedule) -> (f64, u32) {
    let mut largest = 0.0f64;
    let mut moved = 0;
    for p in &w.previous {
        let Some(slot) = instance
            .flight_index(&p.flight_id)
            .and_then(|f| schedule.slot_of(f))
        else {
            continue;
        };
        let time_ms = to_ms(slot.time_s, w.start_ms);
        let same_runway = instance.runways()[slot.runway].id == p.runway;
        if same_runway && time_ms == p.time_ms {
            continue;
        }
        moved += 1;
        largest = if same_runway {
            largest.max((time_ms - p.time_ms).abs() as f64 / 1000.0)
        } else {
            f64::INFINITY
        };
    }
    (largest, moved)
}

/// The previous advice held: every advised flight at exactly its previous slot (as a fixed
/// operation), the flights new to the plan placed around them by the window's method (the
/// same request; greedy where the search finds nothing). None when that plan does not pass
/// the checker whole (an advised slot no longer fits, or a flight would miss its due time).
fn held_plan(
    w: &PlanningWindow,
    instance: &Instance,
    ctx: &DecisionContext,
    request: &Request,
) -> Option<(Timetable, Objectives)> {
    if w.previous.is_empty() {
        return None;
    }
    let advised = |id: &str| w.previous.iter().find(|p| p.flight_id == id);
    let mut rest = w.clone();
    rest.flights.retain(|f| advised(&f.flight_id).is_none());
    for p in &w.previous {
        let f = w.flights.iter().find(|f| f.flight_id == p.flight_id)?;
        rest.frozen.push(FrozenSlot {
            flight_id: p.flight_id.clone(),
            operation: p.operation,
            wake_class: f.wake_class.clone(),
            runway: p.runway.clone(),
            time_ms: p.time_ms,
        });
    }
    let around = if rest.flights.is_empty() {
        None
    } else {
        let sub = window_instance(&rest, &ctx.airport).ok()?;
        let request = Request {
            warm: None,
            ..request.clone()
        };
        let t = match solve(&sub, &request, &ctx.config) {
            Ok(o) if o.feasible() => o.timetable,
            _ => rosa_core::heuristics::greedy(&sub, &ctx.config.greedy, TimingPolicy::Earliest),
        };
        Some((sub, t))
    };
    let mut timed = Vec::with_capacity(instance.flights().len());
    for (flight, f) in instance.flights().iter().enumerate() {
        let (runway, time_s) = match (advised(&f.id), &around) {
            (Some(p), _) => (
                instance.runway_index(&p.runway)?,
                to_s(p.time_ms, w.start_ms),
            ),
            (None, Some((sub, t))) => {
                let slot = t.schedule.slot_of(sub.flight_index(&f.id)?)?;
                (slot.runway, slot.time_s)
            }
            (None, None) => return None,
        };
        timed.push((flight, runway, time_s));
    }
    let schedule = Schedule::from_timed(instance.runways().len(), &timed);
    if !check(instance, &schedule).is_empty() {
        return None;
    }
    let objectives = rosa_core::objectives::evaluate(instance, &schedule);
    Some((
        Timetable {
            schedule,
            late: Vec::new(),
        },
        objectives,
    ))
}

/// Why each flight of the decision cannot be served in time.
fn late_reasons(w: &PlanningWindow, instance: &Instance, timetable: &Timetable) -> Vec<LateFlight> {
    let mut late = Vec::new();
    for f in &w.flights {
        let earliest = w.start_ms + w.min_lead.of(f.operation);
        if f.late {
            late.push(LateFlight {
                flight_id: f.flight_id.clone(),
                reason: format!(
                    "its target {} is {:.0} s after the recommendation, inside the minimum lead of {:.0} s: planned from {}",
                    rosa_core::utc::format_utc(f.target_ms),
                    (f.target_ms - w.start_ms) as f64 / 1000.0,
                    w.min_lead.of(f.operation) as f64 / 1000.0,
                    rosa_core::utc::format_utc(earliest)
                ),
            });
        }
    }
    for l in &timetable.late {
        let id = &instance.flights()[l.flight].id;
        let reason = l.describe(instance);
        match late.iter_mut().find(|x| x.flight_id == *id) {
            Some(x) => x.reason = format!("{}; {reason}", x.reason),
            None => late.push(LateFlight {
                flight_id: id.clone(),
                reason,
            }),
        }
    }
    late
}

fn objectives_spec(o: &Objectives) -> ObjectivesSpec {
    ObjectivesSpec {
        makespan_s: o.makespan_s,
        unfairness: o.unfairness,
        total_deviation_s: o.total_deviation_s,
        mean_delay_s: o.mean_delay_s,
    }
}

/// Decides a planning window.
pub fn decide(
    w: &PlanningWindow,
    ctx: &DecisionContext,
) -> Result<RecommendedSchedule, DecideError> {
    let started = Instant::now();
    let states = ctx.config.horizon.stability.states;
    let whole =
        window_instance(w, &ctx.airport)?.with_anchors(states.map(|s| Arc::new(anchors(w, &s))));
    let priority = priority_slots(w, &whole);
    let instance = if priority.slots.is_empty() {
        whole.clone()
    } else {
        around_priority(w, &whole, &priority)?
    };
    let planned = plan(w, ctx, &instance)?;
    let (part, mut objectives, kept_previous) = match states {
        // The states are in the search; nothing to hold afterwards.
        Some(_) => (
            planned.outcome.timetable.clone(),
            planned.outcome.objectives,
            false,
        ),
        None => stable_plan(w, ctx, &instance, &planned),
    };
    let mut fcfs_objectives = planned.fcfs.objectives;
    let timetable = if priority.slots.is_empty() {
        part.clone()
    } else {
        let whole_plan = with_priority(&whole, &instance, &priority, &part);
        objectives = rosa_core::objectives::evaluate(&whole, &whole_plan.schedule);
        let fcfs = with_priority(&whole, &instance, &priority, &planned.fcfs.timetable);
        fcfs_objectives = rosa_core::objectives::evaluate(&whole, &fcfs.schedule);
        whole_plan
    };
    // The gate at the point of publication (solve checked it too; this is what goes out).
    let remaining =
        rosa_core::solve::unexplained(&whole, &timetable, &check(&whole, &timetable.schedule));
    if !remaining.is_empty() {
        return Err(DecideError::Unsafe {
            window: w.index,
            reason: remaining[0].to_string(),
        });
    }
    let (_, revisions) = moves(w, &whole, &timetable.schedule);
    if let (Some(a), Some(s)) = (instance.anchors(), states)
        && tracing::enabled!(tracing::Level::DEBUG)
    {
        let resolved = rosa_core::stability::resolve(a, &instance);
        tracing::debug!(
            window = w.index,
            published_cost_s =
                rosa_core::stability::change_cost(&resolved, &timetable.schedule, s.big_move_s),
            method = planned.method.name(),
            "stability: what the published plan's big changes cost"
        );
    }
    let slots = slot_specs(&whole, &timetable, w.start_ms, &ctx.config.horizon);
    // After the announced due time (a due time inside the lead was moved to it).
    let late_flights = w
        .flights
        .iter()
        .filter(|f| {
            slots
                .iter()
                .any(|s| s.flight_id == f.flight_id && s.time_ms > f.due_ms)
        })
        .map(|f| f.flight_id.clone())
        .collect();
    let Planned {
        outcome,
        fcfs: _,
        method,
        fell_back,
        request,
    } = planned;
    let search = outcome.search.as_ref();
    let compute_ms = started.elapsed().as_secs_f64() * 1e3;
    let allowed_ms = (w.deadline_ms - w.header.bus_time_ms).max(0) as f64;
    Ok(RecommendedSchedule {
        header: Header::at(w.header.bus_time_ms),
        window_index: w.index,
        window_start_ms: w.start_ms,
        method: if fell_back || search.is_none() && method.searches() {
            "greedy".into()
        } else {
            method.name().into()
        },
        slots,
        objectives: objectives_spec(&objectives),
        fcfs_objectives: objectives_spec(&fcfs_objectives),
        pareto: search.map(pareto_specs).unwrap_or_default(),
        stats: SolverStats {
            evaluations: search.map_or(0, |s| s.evaluations),
            candidates: search.map_or(0, |s| s.candidates),
            sim_replications: search.map_or(0, |s| s.sim_replications),
            compute_ms,
            deadline_met: compute_ms <= allowed_ms,
            fell_back,
        },
        provenance: Provenance {
            code_version: env!("CARGO_PKG_VERSION").into(),
            config_digest: ctx.config_digest.clone(),
            seed: w.seed,
            budget: w.budget,
            reproducible: request.budget.reproducible(),
            checker_passed: true,
        },
        late_flights,
        late_announced: w
            .flights
            .iter()
            .filter(|f| f.late)
            .map(|f| f.flight_id.clone())
            .collect(),
        late: late_reasons(w, &instance, &part),
        revisions,
        kept_previous,
        last: w.last,
    })
}

/// The window's plan before stability: the method's outcome (greedy where the search
/// failed or came out later on due times), and FCFS for comparison.
struct Planned {
    outcome: Outcome,
    fcfs: Outcome,
    method: Method,
    fell_back: bool,
    /// What the search was (or would have been) asked.
    request: Request,
}

fn plan(
    w: &PlanningWindow,
    ctx: &DecisionContext,
    instance: &Instance,
) -> Result<Planned, DecideError> {
    let unsafe_err = |e: rosa_core::solve::SolveError| DecideError::Unsafe {
        window: w.index,
        reason: e.to_string(),
    };
    let constructive = |method| {
        solve(
            instance,
            &Request::simple(method, Objective::Makespan),
            &ctx.config,
        )
        .map_err(unsafe_err)
    };
    let greedy = constructive(Method::Greedy)?;
    let fcfs = constructive(Method::Fcfs)?;
    let method = method_named(&w.method).ok_or_else(|| DecideError::BadWindow {
        window: w.index,
        reason: format!(
            "unknown method \"{}\" (fcfs, greedy, deterministic, sbo)",
            w.method
        ),
    })?;
    let request = search_request(w, ctx, instance, method, &greedy);
    let searched = if instance.flights().is_empty() || !method.searches() {
        None
    } else {
        match solve(instance, &request, &ctx.config) {
            Ok(o) => Some(o),
            Err(e) => {
                tracing::error!(window = w.index, "{e}; publishing the greedy schedule");
                None
            }
        }
    };
    // The search's result unless it is missing or later than the greedy one on due times;
    // the constructive methods are what they are.
    let (outcome, fell_back) = match (method, searched) {
        (Method::Fcfs, _) => (fcfs.clone(), false),
        (Method::Greedy, _) => (greedy, false),
        (_, Some(o)) if o.feasible() || !greedy.feasible() => {
            let fell_back = o.search.as_ref().is_some_and(|s| s.fell_back);
            (o, fell_back)
        }
        (_, Some(_)) => (greedy, true),
        (_, None) => (greedy, !instance.flights().is_empty()),
    };
    Ok(Planned {
        outcome,
        fcfs,
        method,
        fell_back,
        request,
    })
}

/// The searching request of the window: its method, seed and budget, warm-started from the
/// advice still standing.
fn search_request(
    w: &PlanningWindow,
    ctx: &DecisionContext,
    instance: &Instance,
    method: Method,
    greedy: &Outcome,
) -> Request {
    Request {
        method,
        objective: if method == Method::Deterministic {
            Objective::Deviation
        } else {
            Objective::Makespan
        },
        seed: w.seed,
        budget: SearchBudget {
            evaluations: w.budget.evaluations,
            wall_ms: w.budget.wall_ms,
        },
        laws: Some(ctx.laws.clone()),
        warm: warm_start(w, instance, &greedy.timetable.schedule),
    }
}

/// Stability: a plan that moves an advised flight far must earn it, else the previous plan
/// (re-timed, new flights added) stands. Returns the plan to publish and whether it is the
/// previous one.
fn stable_plan(
    w: &PlanningWindow,
    ctx: &DecisionContext,
    instance: &Instance,
    planned: &Planned,
) -> (Timetable, Objectives, bool) {
    let outcome = &planned.outcome;
    let stability = &ctx.config.horizon.stability;
    let (largest, _) = moves(w, instance, &outcome.timetable.schedule);
    let kept = if largest <= stability.max_move_s {
        None
    } else {
        held_plan(w, instance, ctx, &planned.request).filter(|(_, held)| {
            // Total planned delay the search's plan saves over holding the advice.
            let n = instance.flights().len() as f64;
            let gain = (held.mean_delay_s - outcome.objectives.mean_delay_s) * n;
            gain < stability.min_gain_s
        })
    };
    match kept {
        Some((t, o)) => (t, o, true),
        None => (outcome.timetable.clone(), outcome.objectives, false),
    }
}

/// The published slots, in time order (runway order at equal times), each in the state
/// its time ahead of the epoch gives it.
fn slot_specs(
    instance: &Instance,
    timetable: &Timetable,
    origin_ms: i64,
    horizon: &crate::horizon::HorizonConfig,
) -> Vec<SlotSpec> {
    let mut slots: Vec<SlotSpec> = timetable
        .schedule
        .slots
        .iter()
        .map(|s| {
            let operation = instance.flights()[s.flight].operation.into();
            let time_ms = to_ms(s.time_s, origin_ms);
            SlotSpec {
                flight_id: instance.flights()[s.flight].id.clone(),
                operation,
                runway: instance.runways()[s.runway].id.clone(),
                position: s.position as u32 + 1,
                time_ms,
                state: horizon.slot_state(operation, time_ms - origin_ms),
            }
        })
        .collect();
    slots.sort_by(|a, b| a.time_ms.cmp(&b.time_ms).then(a.runway.cmp(&b.runway)));
    slots
}

fn pareto_specs(search: &rosa_core::optimizer::SearchReport) -> Vec<ParetoSpec> {
    search
        .pareto
        .iter()
        .map(|p| ParetoSpec {
            makespan_s: p.makespan_s,
            unfairness: p.unfairness,
            recommended: p.recommended,
            infeasible_fraction: p.infeasible_fraction,
            planned_makespan_s: p.planned_makespan_s,
            on_front: p.on_front,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> (RosaConfig, Airport) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml");
        let config = RosaConfig::load(&path).unwrap();
        let airport = config.airport("iad", None).unwrap();
        (config, airport)
    }

    #[test]
    fn the_digest_covers_what_decides_and_nothing_else() {
        let (config, airport) = shipped();
        let digest = config_digest(&config, &airport);
        // Where nodes listen and record, what they replay, how adapters read a feed and
        // where the airport file lies: the same decisions, the same digest.
        let mut elsewhere = config.clone();
        elsewhere.bus.listen = vec!["tcp/127.0.0.1:7999".into()];
        elsewhere.bus.connect = vec!["tcp/10.0.0.1:7447".into()];
        elsewhere.run.record_dir = "/var/log/rosa".into();
        elsewhere.run.replay = "/data/other-day.mcap".into();
        elsewhere.run.flush_ms += 500;
        elsewhere.adapter.sbs_utc_offset_minutes = 60;
        elsewhere.day.start_hour += 1;
        elsewhere.dir = Some("/opt/rosa/config".into());
        let copied_airport = Airport::from_toml(
            &std::fs::read_to_string(airport.source()).unwrap(),
            "/somewhere/else/iad.toml",
        )
        .unwrap();
        assert_eq!(config_digest(&elsewhere, &copied_airport), digest);
        // What the optimizer reads changes it.
        let mut tuned = config.clone();
        tuned.optimizer.recommend_weights = [0.9, 0.1];
        assert_ne!(config_digest(&tuned, &airport), digest);
        let mut held = config.clone();
        held.horizon.stability.max_move_s += 1.0;
        assert_ne!(config_digest(&held, &airport), digest);
        let mut noisier = config;
        noisier.simulation.replications += 1;
        assert_ne!(config_digest(&noisier, &airport), digest);
    }
}
