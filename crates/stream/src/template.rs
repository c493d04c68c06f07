//! The horizon manager's fixed part for a run: the airport, scenario, runways, method and
//! budget every window carries, built from the configuration (and checked against it).

use rosa_bus::messages::{BudgetSpec, RunwaySpec};
use rosa_core::airport::Airport;
use rosa_core::model::ClassSet;

use crate::config::RosaConfig;
use crate::horizon::{ConfigurationRunways, WindowTemplate};
use rosa_core::airport::RunwayConfiguration;

#[derive(Debug, thiserror::Error)]
pub enum TemplateError {
    #[error("horizon.scenario = {scenario}: {airport} has scenarios {known}")]
    UnknownScenario {
        scenario: u32,
        airport: String,
        known: String,
    },
    #[error(transparent)]
    Separation(#[from] rosa_core::airport::RunwaySelectionError),
    #[error("horizon.method = \"{0}\": expected fcfs, greedy, deterministic or sbo")]
    UnknownMethod(String),
    #[error("horizon.runway_configuration = \"{id}\": {airport} has configurations {known}")]
    UnknownConfiguration {
        id: String,
        airport: String,
        known: String,
    },
}

/// The horizon manager's fixed part, from config.
pub fn window_template(
    config: &RosaConfig,
    airport: &Airport,
    airport_name: &str,
    budget: BudgetSpec,
) -> Result<(WindowTemplate, ClassSet), TemplateError> {
    let scenario = airport.scenario(config.horizon.scenario).ok_or_else(|| {
        TemplateError::UnknownScenario {
            scenario: config.horizon.scenario,
            airport: airport.icao().to_owned(),
            known: airport
                .scenarios()
                .iter()
                .map(|s| s.id.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        }
    })?;
    let initial = config
        .horizon
        .runway_configuration
        .clone()
        .unwrap_or_else(|| RunwayConfiguration::scenario_id(scenario.id));
    let configuration = airport
        .configurations()
        .iter()
        .position(|c| c.id == initial)
        .ok_or_else(|| TemplateError::UnknownConfiguration {
            id: initial.clone(),
            airport: airport.icao().to_owned(),
            known: airport
                .configurations()
                .iter()
                .map(|c| c.id.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    let mut configurations = Vec::new();
    let mut max_gap = 0.0f64;
    for c in airport.configurations() {
        let runways = airport.configuration_runways(c);
        max_gap = max_gap.max(airport.separation_for(&runways)?.max_gap());
        configurations.push(ConfigurationRunways {
            id: c.id.clone(),
            runways: runways
                .iter()
                .map(|r| RunwaySpec {
                    id: r.id.clone(),
                    arrivals: r.arrivals,
                    departures: r.departures,
                })
                .collect(),
        });
    }
    let physical = airport
        .configurations()
        .iter()
        .flat_map(|c| c.arrival_runways.iter().chain(&c.departure_runways))
        .filter_map(|end| Some((end.clone(), airport.find_end(end)?.0)))
        .collect();
    let rot = airport
        .rot()
        .iter()
        .flat_map(|r| [r.arrival_mean_s, r.departure_mean_s])
        .fold(0.0f64, f64::max);
    let occupancy_ms = airport
        .classes()
        .iter()
        .flat_map(|class| {
            rosa_core::model::Operation::ALL.map(|op| {
                let ms = (airport.rot_mean_s(op, class) * 1000.0).round() as i64;
                ((op.into(), airport.classes().name(class).to_owned()), ms)
            })
        })
        .collect();
    if crate::decide::method_named(&config.horizon.method).is_none() {
        return Err(TemplateError::UnknownMethod(config.horizon.method.clone()));
    }
    Ok((
        WindowTemplate {
            airport: airport_name.to_lowercase(),
            scenario: scenario.id,
            configurations,
            configuration,
            physical,
            config_digest: crate::decide::config_digest(config, airport),
            seed: config.horizon.seed,
            budget,
            method: config.horizon.method.clone(),
            max_delay_ms: (config.scheduling.max_delay_s * 1000.0).round() as i64,
            reach_ms: (max_gap.max(rot) * 1000.0).ceil() as i64,
            occupancy_ms,
        },
        airport.classes().clone(),
    ))
}
