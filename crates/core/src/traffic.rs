//! Synthetic traffic for an airport scenario (SPEC §2.5): the studied period plus margins
//! before and after, arrivals and departures as independent Poisson processes of runway
//! target times at the scenario's hourly rates, classes drawn from its fleet mix.
//!
//! From each target δ: an arrival entered the terminal area the nominal approach time
//! earlier and can be ready when flying the approach `arrival_max_speedup` faster; a
//! departure can be ready `departure_ready_margin_s` before δ and reached the holding area
//! the nominal taxi time before that. Due = δ + `max_delay_s`. Times are rounded to 0.1 s.
//! Everything is a pure function of (airport, scenario, config, seed).

use rand_distr::{Distribution, Exp, weighted::WeightedIndex};

use crate::airport::{Airport, Scenario};
use crate::model::{Flight, Instance, Operation, WakeClass, Window};
use crate::settings::CoreConfig;
use crate::sim::random::mix64;

/// An independent stream per purpose, derived from the user's seed.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    mix64(seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

fn round_tenth(t: f64) -> f64 {
    (t * 10.0).round() / 10.0
}

/// When a flight with runway target `target` enters the system (terminal area or holding
/// area) and the earliest it can use the runway.
pub fn entry_and_ready(
    airport: &Airport,
    traffic: &crate::settings::TrafficConfig,
    operation: Operation,
    class: WakeClass,
    target: f64,
) -> (f64, f64) {
    match operation {
        Operation::Arrival => {
            let approach = airport.approach_s(class);
            let entry = target - approach;
            (
                entry,
                entry + approach / (1.0 + traffic.arrival_max_speedup),
            )
        }
        Operation::Departure => {
            let ready = target - traffic.departure_ready_margin_s;
            (ready - airport.holding_to_roll_s(), ready)
        }
    }
}

/// Traffic that cannot be generated as asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrafficError {
    #[error("window {window} is outside the {period_s} s period ({} windows: 0..{last})", last + 1.0)]
    WindowOutside {
        window: u32,
        period_s: f64,
        last: f64,
    },
    #[error(transparent)]
    Runways(#[from] crate::airport::RunwaySelectionError),
    #[error("scenario {scenario} fleet mix: {reason}")]
    FleetMix { scenario: u32, reason: String },
    #[error("scenario {scenario} rate: {reason}")]
    Rate { scenario: u32, reason: String },
    #[error(transparent)]
    Instance(#[from] crate::model::InstanceError),
}

/// Generates the scenario's traffic. `window` keeps only the flights whose target lies in
/// that window of the period.
pub fn generate(
    airport: &Airport,
    scenario: &Scenario,
    config: &CoreConfig,
    seed: u64,
    window: Option<u32>,
) -> Result<Instance, TrafficError> {
    let traffic = &config.traffic;
    let window = match window {
        Some(k) => {
            let w = Window::nth(0.0, traffic.window_s, k);
            if w.start_s >= traffic.period_s {
                let count = (traffic.period_s / traffic.window_s).ceil();
                return Err(TrafficError::WindowOutside {
                    window: k,
                    period_s: traffic.period_s,
                    last: count - 1.0,
                });
            }
            Some(w)
        }
        None => None,
    };
    let runways = airport.scenario_runways(scenario);
    let separation = airport.separation_for(&runways)?;
    let mix = WeightedIndex::new(&scenario.fleet_mix).map_err(|e| TrafficError::FleetMix {
        scenario: scenario.id,
        reason: e.to_string(),
    })?;
    let (start, end) = (-traffic.margin_s, traffic.period_s + traffic.margin_s);

    let mut flights = Vec::new();
    for (operation, rate, stream, prefix) in [
        (Operation::Arrival, scenario.arrivals_per_hour, 1, "A"),
        (Operation::Departure, scenario.departures_per_hour, 2, "D"),
    ] {
        if rate <= 0.0 {
            continue;
        }
        let mut rng = crate::rng::seeded(stream_seed(seed, stream));
        let gaps = Exp::new(rate / 3600.0).map_err(|e| TrafficError::Rate {
            scenario: scenario.id,
            reason: e.to_string(),
        })?;
        let mut t = start;
        let mut number = 0;
        loop {
            t += gaps.sample(&mut rng);
            if t >= end {
                break;
            }
            let class = WakeClass(mix.sample(&mut rng) as u8);
            number += 1;
            let target = round_tenth(t);
            let (system_arrival, ready) =
                entry_and_ready(airport, traffic, operation, class, target);
            if window.is_some_and(|w| !w.contains(target)) {
                continue;
            }
            flights.push(Flight {
                id: format!("{prefix}{number:03}"),
                callsign: None,
                icao_type: None,
                operation,
                wake_class: class,
                system_arrival_s: round_tenth(system_arrival),
                ready_s: round_tenth(ready),
                target_s: target,
                due_s: round_tenth(target + config.scheduling.max_delay_s),
                cost: None,
            });
        }
    }
    flights.sort_by(|a, b| {
        a.target_s
            .total_cmp(&b.target_s)
            .then_with(|| a.id.cmp(&b.id))
    });
    let occupancy = flights
        .iter()
        .map(|f| airport.rot_mean_s(f.operation, f.wake_class))
        .collect();
    let name = match window {
        Some(w) => format!(
            "{}-s{}-seed{seed}-w{}",
            airport.icao().to_lowercase(),
            scenario.id,
            w.index
        ),
        None => format!(
            "{}-s{}-seed{seed}",
            airport.icao().to_lowercase(),
            scenario.id
        ),
    };
    Instance::new(
        name,
        airport.classes().clone(),
        runways,
        flights,
        Vec::new(),
        separation,
        occupancy,
        None,
    )
    .map_err(TrafficError::from)
}
