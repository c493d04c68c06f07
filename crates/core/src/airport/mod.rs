//! Airport configuration: wake classes, separation tables, parallel-runway dependence,
//! runway occupancy, speeds, node-network geometry, runways and scenarios.
//!
//! [`Airport::load`] reads a TOML file (see `config/airports/iad.toml`) and validates all of
//! it; every error names the file, the key and what was expected. The validated airport turns
//! a choice of active runway ends into the [`SeparationModel`] the schedulers use.

mod raw;
pub mod surveillance;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::model::{
    ClassSet, CrossRule, Operation, PairRule, Runway, Seconds, SeparationModel, WakeClass,
    WakeTables, parse_operations,
};
use raw::{ClassRows, RawAirport, RawRule};

const KNOTS_TO_NM_PER_S: f64 = 1.0 / 3600.0;
const MAX_RATE_PER_HOUR: f64 = 1000.0;

/// A configuration file that cannot be used, and why.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: cannot read the file: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}: key `{key}`: expected {expected}")]
    Invalid {
        file: String,
        key: String,
        expected: String,
    },
}

/// Segments of the simulation's node network, in flying order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Segment {
    EntryToMeterFix,
    MeterFixToIaf,
    IafToFaf,
    FafToSaf,
    SafToThreshold,
    ThresholdToExit,
    TakeoffToInitialClimb,
    InitialClimbToEnrouteClimb,
    EnrouteClimbToDepartureFix,
}

impl Segment {
    pub const ALL: [Segment; 9] = [
        Segment::EntryToMeterFix,
        Segment::MeterFixToIaf,
        Segment::IafToFaf,
        Segment::FafToSaf,
        Segment::SafToThreshold,
        Segment::ThresholdToExit,
        Segment::TakeoffToInitialClimb,
        Segment::InitialClimbToEnrouteClimb,
        Segment::EnrouteClimbToDepartureFix,
    ];
    /// Arrival segments from terminal-area entry to the runway threshold.
    pub const APPROACH: [Segment; 5] = [
        Segment::EntryToMeterFix,
        Segment::MeterFixToIaf,
        Segment::IafToFaf,
        Segment::FafToSaf,
        Segment::SafToThreshold,
    ];

    pub fn key(self) -> &'static str {
        match self {
            Segment::EntryToMeterFix => "entry_to_meter_fix",
            Segment::MeterFixToIaf => "meter_fix_to_iaf",
            Segment::IafToFaf => "iaf_to_faf",
            Segment::FafToSaf => "faf_to_saf",
            Segment::SafToThreshold => "saf_to_threshold",
            Segment::ThresholdToExit => "threshold_to_exit",
            Segment::TakeoffToInitialClimb => "takeoff_to_initial_climb",
            Segment::InitialClimbToEnrouteClimb => "initial_climb_to_enroute_climb",
            Segment::EnrouteClimbToDepartureFix => "enroute_climb_to_departure_fix",
        }
    }

    fn index(self) -> usize {
        Segment::ALL.iter().position(|s| *s == self).unwrap_or(0)
    }
}

/// Runway occupancy of one class: mean per operation and the Beta shape of its spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotParams {
    pub arrival_mean_s: Seconds,
    pub departure_mean_s: Seconds,
    pub beta_alpha: f64,
    pub beta_beta: f64,
}

impl RotParams {
    pub fn mean_s(&self, operation: Operation) -> Seconds {
        match operation {
            Operation::Arrival => self.arrival_mean_s,
            Operation::Departure => self.departure_mean_s,
        }
    }
}

/// The rules for parallel runways whose spacing is below `below_spacing_ft` (None: any).
#[derive(Debug, Clone, PartialEq)]
pub struct ParallelBand {
    pub below_spacing_ft: Option<f64>,
    pub rule: CrossRule,
}

/// How two physical runways relate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunwayRelation {
    Parallel { spacing_ft: f64 },
    Independent,
}

/// One end of a physical runway (the designator in use, e.g. "19L").
#[derive(Debug, Clone, PartialEq)]
pub struct RunwayEnd {
    pub id: String,
    pub arrivals: bool,
    pub departures: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalRunway {
    pub id: String,
    pub ends: Vec<RunwayEnd>,
}

/// A truncated-normal perturbation, seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    pub mean_s: Seconds,
    pub sd_s: Seconds,
    /// Truncation half-width in standard deviations.
    pub truncate_sd: f64,
}

/// Where the transit perturbation applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TransitMode {
    /// One draw per flight for its whole path, spread over the segments.
    WholePath,
    /// An independent draw on every segment.
    PerSegment,
}

/// The simulation's random variables (SPEC §3) and feasibility limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Release (system-arrival) perturbation, indexed by `Operation::index`.
    pub release: [Perturbation; 2],
    pub transit: Perturbation,
    pub transit_mode: TransitMode,
    /// Which operations' paths the transit perturbation applies to.
    pub transit_applies: [bool; 2],
    pub max_simultaneous_holding: u32,
    pub max_hold_s: Seconds,
    pub due_is_hard: bool,
}

/// One of the airport's traffic configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub id: u32,
    pub name: String,
    pub arrival_runways: Vec<String>,
    pub departure_runways: Vec<String>,
    pub arrivals_per_hour: f64,
    pub departures_per_hour: f64,
    /// Fleet-mix fractions per class, normalised to sum to 1.
    pub fleet_mix: Vec<f64>,
}

/// A runway configuration (flow): which runway ends take arrivals and which departures.
/// The airport file's `[[configuration]]`s, and each scenario's runways as
/// `scenario-<id>`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunwayConfiguration {
    pub id: String,
    pub name: String,
    pub used: String,
    pub arrival_runways: Vec<String>,
    pub departure_runways: Vec<String>,
}

impl RunwayConfiguration {
    /// Whether this configuration gives runway end `end` to `operation`.
    pub fn takes(&self, operation: Operation, end: &str) -> bool {
        match operation {
            Operation::Arrival => &self.arrival_runways,
            Operation::Departure => &self.departure_runways,
        }
        .iter()
        .any(|e| e == end)
    }

    /// The configuration id a scenario's runways go by.
    pub fn scenario_id(scenario: u32) -> String {
        format!("scenario-{scenario}")
    }
}

#[derive(Debug, Clone)]
pub struct Airport {
    icao: String,
    name: String,
    classes: ClassSet,
    class_descriptions: Vec<String>,
    default_class: WakeClass,
    same_runway: WakeTables,
    parallel_bands: Vec<ParallelBand>,
    /// Occupancy per class, in class order.
    rot: Vec<RotParams>,
    /// Final-approach speed per class, `[operation][class]`.
    final_approach_kts: [Vec<f64>; 2],
    /// Transit ground speed `[segment][class]`.
    transit_kts: Vec<Vec<f64>>,
    /// Length of each segment, in `Segment::ALL` order.
    segment_nm: Vec<f64>,
    holding_to_roll_nm: f64,
    taxi_speed_kts: f64,
    runways: Vec<PhysicalRunway>,
    relations: BTreeMap<(usize, usize), RunwayRelation>,
    scenarios: Vec<Scenario>,
    configurations: Vec<RunwayConfiguration>,
    uncertainty: Uncertainty,
    /// ICAO type designator → wake class (`[wake.types]`).
    type_classes: BTreeMap<String, WakeClass>,
    /// Geography for the surveillance adapters, when the file has it.
    surveillance: Option<surveillance::Surveillance>,
    /// The file it came from.
    source: PathBuf,
}

/// Collects the context of a validation failure.
struct Checker<'a> {
    file: &'a str,
}

impl Checker<'_> {
    fn fail<T>(
        &self,
        key: impl Into<String>,
        expected: impl Into<String>,
    ) -> Result<T, ConfigError> {
        Err(ConfigError::Invalid {
            file: self.file.to_owned(),
            key: key.into(),
            expected: expected.into(),
        })
    }

    fn non_negative(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            self.fail(key, format!("a finite value ≥ 0, found {value}"))
        }
    }

    fn positive(&self, key: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            self.fail(key, format!("a finite value > 0, found {value}"))
        }
    }

    /// One value per class, all passing `check`.
    fn per_class(
        &self,
        key: &str,
        values: &[f64],
        classes: &ClassSet,
        check: fn(&Self, &str, f64) -> Result<f64, ConfigError>,
    ) -> Result<Vec<f64>, ConfigError> {
        if values.len() != classes.len() {
            return self.fail(
                key,
                format!(
                    "{} values, one per wake class ({}), found {}",
                    classes.len(),
                    classes.names().join(", "),
                    values.len()
                ),
            );
        }
        values
            .iter()
            .enumerate()
            .map(|(i, v)| check(self, &format!("{key}[{i}] ({})", classes.names()[i]), *v))
            .collect()
    }

    /// A full leader × follower table: a row for every class and nothing else.
    fn class_table(
        &self,
        key: &str,
        rows: &ClassRows,
        classes: &ClassSet,
    ) -> Result<Vec<f64>, ConfigError> {
        if let Some(unknown) = rows.keys().find(|k| {
            classes
                .lookup(k)
                .is_none_or(|c| classes.name(c) != k.as_str())
        }) {
            return self.fail(
                format!("{key}.{unknown}"),
                format!("a leader class among {}", classes.names().join(", ")),
            );
        }
        let mut table = Vec::with_capacity(classes.len() * classes.len());
        for name in classes.names() {
            let Some(row) = rows.get(name) else {
                return self.fail(format!("{key}.{name}"), "a row for this leader class");
            };
            table.extend(self.per_class(
                &format!("{key}.{name}"),
                row,
                classes,
                Self::non_negative,
            )?);
        }
        Ok(table)
    }

    fn rule(&self, key: &str, rule: &RawRule) -> Result<PairRule, ConfigError> {
        match rule {
            RawRule::Keyword(k) if k == "same-runway" => Ok(PairRule::SameRunway),
            RawRule::Keyword(k) if k == "independent" => Ok(PairRule::Independent),
            RawRule::Seconds(s) => Ok(PairRule::Fixed(self.non_negative(key, *s)?)),
            RawRule::Keyword(k) => self.fail(
                key,
                format!("\"same-runway\", \"independent\" or seconds, found \"{k}\""),
            ),
        }
    }

    fn operations(&self, key: &str, names: &[String]) -> Result<(bool, bool), ConfigError> {
        parse_operations(names).or_else(|e| self.fail(key, e.to_string()))
    }
}

/// Per-class final-approach speeds (arrival, departure), transit speeds per segment and
/// class, segment lengths.
type Speeds = ([Vec<f64>; 2], Vec<Vec<f64>>, Vec<f64>);

/// The sections of an airport file, each checked on its own (`Airport::from_toml`).
impl Checker<'_> {
    fn wake_classes(&self, raw: &RawAirport) -> Result<(ClassSet, WakeClass), ConfigError> {
        let c = self;
        let classes = ClassSet::new(raw.wake.classes.clone())
            .or_else(|e| c.fail("wake.classes", e.to_string()))?;
        if !raw.wake.descriptions.is_empty() && raw.wake.descriptions.len() != classes.len() {
            return c.fail(
                "wake.descriptions",
                format!("{} descriptions, one per class", classes.len()),
            );
        }
        let default_class = match classes.lookup(&raw.wake.default_class) {
            Some(class) => class,
            None => {
                return c.fail(
                    "wake.default_class",
                    format!("one of {}", classes.names().join(", ")),
                );
            }
        };
        Ok((classes, default_class))
    }

    fn same_runway(&self, raw: &RawAirport, classes: &ClassSet) -> Result<WakeTables, ConfigError> {
        let c = self;
        let s = &raw.separation.same_runway;
        let key = |pair: &str| format!("separation.same_runway.{pair}");
        let aa = match (&s.arrival_arrival, &s.arrival_arrival_nm) {
            (Some(seconds), None) => c.class_table(&key("arrival_arrival"), seconds, classes)?,
            (None, Some(nm)) => {
                // A distance on final takes the follower this long to fly at its
                // final-approach speed (still air, the leader at the threshold).
                let speeds = c.per_class(
                    "speeds.final_approach_kts.arrival",
                    &raw.speeds.final_approach_kts.arrival,
                    classes,
                    Checker::positive,
                )?;
                let distances = c.class_table(&key("arrival_arrival_nm"), nm, classes)?;
                distances
                    .iter()
                    .enumerate()
                    .map(|(i, d)| (d / speeds[i % classes.len()] * 36_000.0).round() / 10.0)
                    .collect()
            }
            _ => {
                return c.fail(
                    key("arrival_arrival"),
                    "one table of arrival-after-arrival minima: in seconds \
                     (arrival_arrival) or in NM on final (arrival_arrival_nm)",
                );
            }
        };
        let ad = c.class_table(&key("arrival_departure"), &s.arrival_departure, classes)?;
        let da = c.class_table(&key("departure_arrival"), &s.departure_arrival, classes)?;
        let dd = c.class_table(&key("departure_departure"), &s.departure_departure, classes)?;
        let same_runway = WakeTables::new(classes.len(), [[aa, ad], [da, dd]])
            .or_else(|e| c.fail("separation.same_runway", e.to_string()))?;
        Ok(same_runway)
    }

    fn parallel_bands(&self, raw: &RawAirport) -> Result<Vec<ParallelBand>, ConfigError> {
        let c = self;
        let mut parallel_bands = Vec::new();
        for (i, band) in raw.separation.parallel.iter().enumerate() {
            let key = |k: &str| format!("separation.parallel[{i}].{k}");
            let below = match band.below_spacing_ft {
                Some(ft) => Some(c.positive(&key("below_spacing_ft"), ft)?),
                None if i + 1 == raw.separation.parallel.len() => None,
                None => {
                    return c.fail(
                        key("below_spacing_ft"),
                        "a spacing bound (only the last band may omit it)",
                    );
                }
            };
            if let (
                Some(b),
                Some(ParallelBand {
                    below_spacing_ft: Some(prev),
                    ..
                }),
            ) = (below, parallel_bands.last())
                && b <= *prev
            {
                return c.fail(
                    key("below_spacing_ft"),
                    format!("bands in increasing spacing, {b} ≤ {prev}"),
                );
            }
            let rule = CrossRule {
                rules: [
                    [
                        c.rule(&key("arrival_arrival"), &band.arrival_arrival)?,
                        c.rule(&key("arrival_departure"), &band.arrival_departure)?,
                    ],
                    [
                        c.rule(&key("departure_arrival"), &band.departure_arrival)?,
                        c.rule(&key("departure_departure"), &band.departure_departure)?,
                    ],
                ],
            };
            parallel_bands.push(ParallelBand {
                below_spacing_ft: below,
                rule,
            });
        }
        Ok(parallel_bands)
    }

    fn rot(&self, raw: &RawAirport, classes: &ClassSet) -> Result<Vec<RotParams>, ConfigError> {
        let c = self;
        if let Some(unknown) = raw.rot.keys().find(|k| classes.lookup(k).is_none()) {
            return c.fail(
                format!("rot.{unknown}"),
                format!("a wake class among {}", classes.names().join(", ")),
            );
        }
        let mut rot = Vec::new();
        for name in classes.names() {
            let Some(r) = raw.rot.get(name) else {
                return c.fail(format!("rot.{name}"), "occupancy parameters for this class");
            };
            let key = |k: &str| format!("rot.{name}.{k}");
            rot.push(RotParams {
                arrival_mean_s: c.positive(&key("arrival_mean_s"), r.arrival_mean_s)?,
                departure_mean_s: c.positive(&key("departure_mean_s"), r.departure_mean_s)?,
                beta_alpha: c.positive(&key("beta_alpha"), r.beta_alpha)?,
                beta_beta: c.positive(&key("beta_beta"), r.beta_beta)?,
            });
        }
        Ok(rot)
    }

    fn speeds(&self, raw: &RawAirport, classes: &ClassSet) -> Result<Speeds, ConfigError> {
        let c = self;
        let fa = &raw.speeds.final_approach_kts;
        let final_approach_kts = [
            c.per_class(
                "speeds.final_approach_kts.arrival",
                &fa.arrival,
                classes,
                Checker::positive,
            )?,
            c.per_class(
                "speeds.final_approach_kts.departure",
                &fa.departure,
                classes,
                Checker::positive,
            )?,
        ];
        let known_segment = |k: &String| Segment::ALL.iter().any(|s| s.key() == k);
        if let Some(unknown) = raw.speeds.transit_kts.keys().find(|k| !known_segment(k)) {
            return c.fail(format!("speeds.transit_kts.{unknown}"), segment_list());
        }
        if let Some(unknown) = raw.geometry.segment_nm.keys().find(|k| !known_segment(k)) {
            return c.fail(format!("geometry.segment_nm.{unknown}"), segment_list());
        }
        let mut transit_kts = Vec::new();
        let mut segment_nm = Vec::new();
        for segment in Segment::ALL {
            let key = format!("speeds.transit_kts.{}", segment.key());
            let Some(speeds) = raw.speeds.transit_kts.get(segment.key()) else {
                return c.fail(key, "a speed per class for this segment");
            };
            transit_kts.push(c.per_class(&key, speeds, classes, Checker::positive)?);
            let key = format!("geometry.segment_nm.{}", segment.key());
            let Some(length) = raw.geometry.segment_nm.get(segment.key()) else {
                return c.fail(key, "the segment length in NM");
            };
            segment_nm.push(c.non_negative(&key, *length)?);
        }
        Ok((final_approach_kts, transit_kts, segment_nm))
    }

    fn runways(&self, raw: &RawAirport) -> Result<Vec<PhysicalRunway>, ConfigError> {
        let c = self;
        let mut runways: Vec<PhysicalRunway> = Vec::new();
        let mut end_names: BTreeMap<String, usize> = BTreeMap::new();
        for (i, r) in raw.runway.iter().enumerate() {
            let key = |k: &str| format!("runway[{i}] ({}).{k}", r.id);
            if r.id.trim().is_empty() || runways.iter().any(|p| p.id == r.id) {
                return c.fail(format!("runway[{i}].id"), "a unique, non-empty runway id");
            }
            if r.ends.is_empty() || r.ends.len() > 2 {
                return c.fail(key("ends"), "one or two runway-end designators");
            }
            if r.operations.len() != r.ends.len() {
                return c.fail(
                    key("operations"),
                    format!("one operation list per end ({})", r.ends.len()),
                );
            }
            let mut ends = Vec::new();
            for (e, (end, ops)) in r.ends.iter().zip(&r.operations).enumerate() {
                if end_names.insert(end.clone(), i).is_some() || end.trim().is_empty() {
                    return c.fail(
                        format!("{}[{e}]", key("ends")),
                        "a runway-end designator used once in the airport",
                    );
                }
                let (arrivals, departures) =
                    c.operations(&format!("{}[{e}]", key("operations")), ops)?;
                ends.push(RunwayEnd {
                    id: end.clone(),
                    arrivals,
                    departures,
                });
            }
            runways.push(PhysicalRunway {
                id: r.id.clone(),
                ends,
            });
        }
        Ok(runways)
    }

    fn relations(
        &self,
        raw: &RawAirport,
        runways: &[PhysicalRunway],
        parallel_bands: &[ParallelBand],
    ) -> Result<BTreeMap<(usize, usize), RunwayRelation>, ConfigError> {
        let c = self;
        let mut relations = BTreeMap::new();
        for (i, pair) in raw.runway_pair.iter().enumerate() {
            let key = |k: &str| format!("runway_pair[{i}].{k}");
            if pair.runways.len() != 2 {
                return c.fail(key("runways"), "two runway ids");
            }
            let mut idx = [0; 2];
            for (slot, id) in idx.iter_mut().zip(&pair.runways) {
                *slot = match runways.iter().position(|r| &r.id == id) {
                    Some(p) => p,
                    None => {
                        return c.fail(
                            key("runways"),
                            format!("a runway declared under [[runway]], found \"{id}\""),
                        );
                    }
                };
            }
            if idx[0] == idx[1] {
                return c.fail(key("runways"), "two different runways");
            }
            let relation = match (pair.relation.as_str(), pair.spacing_ft) {
                ("parallel", Some(ft)) => RunwayRelation::Parallel {
                    spacing_ft: c.positive(&key("spacing_ft"), ft)?,
                },
                ("parallel", None) => {
                    return c.fail(
                        key("spacing_ft"),
                        "the centre-line spacing of a parallel pair",
                    );
                }
                ("independent", _) => RunwayRelation::Independent,
                (other, _) => {
                    return c.fail(
                        key("relation"),
                        format!("\"parallel\" or \"independent\", found \"{other}\""),
                    );
                }
            };
            let ordered = (idx[0].min(idx[1]), idx[0].max(idx[1]));
            if relations.insert(ordered, relation).is_some() {
                return c.fail(key("runways"), "each runway pair listed once");
            }
        }
        for a in 0..runways.len() {
            for b in a + 1..runways.len() {
                if !relations.contains_key(&(a, b)) {
                    return c.fail(
                        "runway_pair",
                        format!(
                            "a [[runway_pair]] entry for {} and {} (spacing or relation)",
                            runways[a].id, runways[b].id
                        ),
                    );
                }
            }
        }
        if relations
            .values()
            .any(|r| matches!(r, RunwayRelation::Parallel { .. }))
            && parallel_bands.is_empty()
        {
            return c.fail(
                "separation.parallel",
                "spacing bands for the parallel runway pairs",
            );
        }
        Ok(relations)
    }

    fn scenarios(
        &self,
        raw: &RawAirport,
        runways: &[PhysicalRunway],
        classes: &ClassSet,
    ) -> Result<Vec<Scenario>, ConfigError> {
        let c = self;
        let mut scenarios: Vec<Scenario> = Vec::new();
        for (i, s) in raw.scenario.iter().enumerate() {
            let key = |k: &str| format!("scenario[{i}] (id {}).{k}", s.id);
            if scenarios.iter().any(|p| p.id == s.id) {
                return c.fail(key("id"), "a unique scenario id");
            }
            c.runway_ends(&key, runways, &s.arrival_runways, &s.departure_runways)?;
            let rate_a = c.non_negative(&key("arrivals_per_hour"), s.arrivals_per_hour)?;
            let rate_d = c.non_negative(&key("departures_per_hour"), s.departures_per_hour)?;
            // No runway system moves more than a few hundred operations an hour; a larger
            // number is a typo that would make the generator run out of memory.
            for (field, rate) in [
                ("arrivals_per_hour", rate_a),
                ("departures_per_hour", rate_d),
            ] {
                if rate > MAX_RATE_PER_HOUR {
                    return c.fail(
                        key(field),
                        format!("at most {MAX_RATE_PER_HOUR} per hour, found {rate}"),
                    );
                }
            }
            if (rate_a > 0.0 && s.arrival_runways.is_empty())
                || (rate_d > 0.0 && s.departure_runways.is_empty())
            {
                return c.fail(
                    key("arrival_runways"),
                    "a runway for every operation with traffic",
                );
            }
            let mix = c.per_class(
                &key("fleet_mix_percent"),
                &s.fleet_mix_percent,
                classes,
                Checker::non_negative,
            )?;
            let total: f64 = mix.iter().sum();
            // Published mixes are rounded (scenario 1 adds up to 100.6 %): accept ±1 %, normalise.
            if (total - 100.0).abs() > 1.0 {
                return c.fail(
                    key("fleet_mix_percent"),
                    format!("percentages adding up to 100 (±1), found {total}"),
                );
            }
            scenarios.push(Scenario {
                id: s.id,
                name: s.name.clone(),
                arrival_runways: s.arrival_runways.clone(),
                departure_runways: s.departure_runways.clone(),
                arrivals_per_hour: rate_a,
                departures_per_hour: rate_d,
                fleet_mix: mix.iter().map(|p| p / total).collect(),
            });
        }
        Ok(scenarios)
    }

    /// Checks that every end listed is one of the airport's and may take the operation.
    fn runway_ends(
        &self,
        key: &dyn Fn(&str) -> String,
        runways: &[PhysicalRunway],
        arrival_runways: &[String],
        departure_runways: &[String],
    ) -> Result<(), ConfigError> {
        for (field, list, op) in [
            ("arrival_runways", arrival_runways, Operation::Arrival),
            ("departure_runways", departure_runways, Operation::Departure),
        ] {
            for end in list {
                let Some(end_ref) = runways.iter().flat_map(|r| &r.ends).find(|e| &e.id == end)
                else {
                    return self.fail(
                        key(field),
                        format!("a runway end of this airport, found \"{end}\""),
                    );
                };
                let takes = match op {
                    Operation::Arrival => end_ref.arrivals,
                    Operation::Departure => end_ref.departures,
                };
                if !takes {
                    return self.fail(
                        key(field),
                        format!("runway {end} to take {op}s (see its `operations`)"),
                    );
                }
            }
        }
        Ok(())
    }

    /// The file's configurations, then each scenario's runways as `scenario-<id>`.
    fn configurations(
        &self,
        raw: &RawAirport,
        runways: &[PhysicalRunway],
        scenarios: &[Scenario],
    ) -> Result<Vec<RunwayConfiguration>, ConfigError> {
        let mut out: Vec<RunwayConfiguration> = Vec::new();
        for (i, r) in raw.configuration.iter().enumerate() {
            let key = |k: &str| format!("configuration[{i}] ({}).{k}", r.id);
            let id = r.id.trim();
            if id.is_empty() || id.starts_with("scenario-") || out.iter().any(|c| c.id == id) {
                return self.fail(
                    key("id"),
                    "a unique, non-empty id not starting with \"scenario-\"",
                );
            }
            if r.arrival_runways.is_empty() && r.departure_runways.is_empty() {
                return self.fail(key("arrival_runways"), "at least one runway end");
            }
            self.runway_ends(&key, runways, &r.arrival_runways, &r.departure_runways)?;
            out.push(RunwayConfiguration {
                id: id.to_owned(),
                name: r.name.clone(),
                used: r.used.clone(),
                arrival_runways: r.arrival_runways.clone(),
                departure_runways: r.departure_runways.clone(),
            });
        }
        out.extend(scenarios.iter().map(|s| RunwayConfiguration {
            id: RunwayConfiguration::scenario_id(s.id),
            name: s.name.clone(),
            used: format!("the runways of scenario {}", s.id),
            arrival_runways: s.arrival_runways.clone(),
            departure_runways: s.departure_runways.clone(),
        }));
        Ok(out)
    }

    fn uncertainty(&self, raw: &RawAirport) -> Result<Uncertainty, ConfigError> {
        let c = self;
        let perturbation =
            |key: &str, p: &raw::RawPerturbation| -> Result<Perturbation, ConfigError> {
                if !p.mean_s.is_finite() {
                    return c.fail(
                        format!("{key}.mean_s"),
                        format!("a finite number, found {}", p.mean_s),
                    );
                }
                Ok(Perturbation {
                    mean_s: p.mean_s,
                    sd_s: c.non_negative(&format!("{key}.sd_s"), p.sd_s)?,
                    truncate_sd: c.positive(&format!("{key}.truncate_sd"), p.truncate_sd)?,
                })
            };
        let u = &raw.uncertainty;
        let transit_mode = match u.transit.applies_to.as_str() {
            "whole-path" => TransitMode::WholePath,
            "per-segment" => TransitMode::PerSegment,
            other => {
                return c.fail(
                    "uncertainty.transit.applies_to",
                    format!("\"whole-path\" or \"per-segment\", found \"{other}\""),
                );
            }
        };
        let (transit_arrivals, transit_departures) =
            c.operations("uncertainty.transit.operations", &u.transit.operations)?;
        let uncertainty = Uncertainty {
            release: [
                perturbation("uncertainty.arrival_release", &u.arrival_release)?,
                perturbation("uncertainty.departure_release", &u.departure_release)?,
            ],
            transit: perturbation(
                "uncertainty.transit",
                &raw::RawPerturbation {
                    mean_s: 0.0,
                    sd_s: u.transit.sd_s,
                    truncate_sd: u.transit.truncate_sd,
                },
            )?,
            transit_mode,
            transit_applies: [transit_arrivals, transit_departures],
            max_simultaneous_holding: raw.holding.max_simultaneous,
            max_hold_s: c.positive("holding.max_hold_s", raw.holding.max_hold_s)?,
            due_is_hard: raw.holding.due_is_hard,
        };
        Ok(uncertainty)
    }
}

// The airport as validated by `from_toml`: read-only from outside.
impl Airport {
    /// The airport's rules as text, for digests of what shapes a schedule: everything but
    /// where the file was read from and the adapters' surveillance geometry.
    pub fn rules_text(&self) -> String {
        let rules = Airport {
            source: PathBuf::new(),
            surveillance: None,
            ..self.clone()
        };
        format!("{rules:?}")
    }

    pub fn icao(&self) -> &str {
        &self.icao
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn classes(&self) -> &ClassSet {
        &self.classes
    }

    pub fn class_descriptions(&self) -> &[String] {
        &self.class_descriptions
    }

    pub fn default_class(&self) -> WakeClass {
        self.default_class
    }

    pub fn same_runway(&self) -> &WakeTables {
        &self.same_runway
    }

    pub fn parallel_bands(&self) -> &[ParallelBand] {
        &self.parallel_bands
    }

    /// Occupancy per class, in class order.
    pub fn rot(&self) -> &[RotParams] {
        &self.rot
    }

    /// Final-approach speed per class, `[operation][class]`.
    pub fn final_approach_kts(&self) -> &[Vec<f64>; 2] {
        &self.final_approach_kts
    }

    pub fn holding_to_roll_nm(&self) -> f64 {
        self.holding_to_roll_nm
    }

    pub fn taxi_speed_kts(&self) -> f64 {
        self.taxi_speed_kts
    }

    pub fn runways(&self) -> &[PhysicalRunway] {
        &self.runways
    }

    pub fn scenarios(&self) -> &[Scenario] {
        &self.scenarios
    }

    pub fn uncertainty(&self) -> &Uncertainty {
        &self.uncertainty
    }

    /// ICAO type designator → wake class (`[wake.types]`).
    pub fn type_classes(&self) -> &BTreeMap<String, WakeClass> {
        &self.type_classes
    }

    /// Geography for the surveillance adapters, when the file has it.
    pub fn surveillance(&self) -> Option<&surveillance::Surveillance> {
        self.surveillance.as_ref()
    }

    /// The file it came from.
    pub fn source(&self) -> &Path {
        &self.source
    }
}

impl Airport {
    /// Reads and validates an airport file.
    pub fn load(path: &Path) -> Result<Airport, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: file.clone(),
            source,
        })?;
        let mut airport = Airport::from_toml(&text, &file)?;
        airport.source = path.to_path_buf();
        Ok(airport)
    }

    /// Reads and validates an airport file's text; `file` names it in errors. Each section
    /// is checked by its own `Checker` method, in file order.
    pub fn from_toml(text: &str, file: &str) -> Result<Airport, ConfigError> {
        let raw: RawAirport = toml::from_str(text).map_err(|e| ConfigError::Parse {
            file: file.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let c = Checker { file };
        let (classes, default_class) = c.wake_classes(&raw)?;
        let same_runway = c.same_runway(&raw, &classes)?;
        let parallel_bands = c.parallel_bands(&raw)?;
        let rot = c.rot(&raw, &classes)?;
        let (final_approach_kts, transit_kts, segment_nm) = c.speeds(&raw, &classes)?;
        let dep = &raw.geometry.departure;
        let holding_to_roll_nm = c.non_negative(
            "geometry.departure.holding_to_roll_nm",
            dep.holding_to_roll_nm,
        )?;
        let taxi_speed_kts = c.positive("geometry.departure.taxi_speed_kts", dep.taxi_speed_kts)?;

        let runways = c.runways(&raw)?;
        let relations = c.relations(&raw, &runways, &parallel_bands)?;
        let scenarios = c.scenarios(&raw, &runways, &classes)?;
        let configurations = c.configurations(&raw, &runways, &scenarios)?;
        let uncertainty = c.uncertainty(&raw)?;
        let type_classes = surveillance::type_classes(&c, &raw.wake, &classes)?;
        let surveillance = match &raw.surveillance {
            Some(s) => Some(surveillance::validate(&c, s, &runways, &relations)?),
            None => None,
        };
        Ok(Airport {
            type_classes,
            surveillance,
            uncertainty,
            icao: raw.airport.icao,
            name: raw.airport.name,
            class_descriptions: raw.wake.descriptions,
            classes,
            default_class,
            same_runway,
            parallel_bands,
            rot,
            final_approach_kts,
            transit_kts,
            segment_nm,
            holding_to_roll_nm,
            taxi_speed_kts,
            runways,
            relations,
            scenarios,
            configurations,
            source: PathBuf::from(file),
        })
    }

    pub fn scenario(&self, id: u32) -> Option<&Scenario> {
        self.scenarios.iter().find(|s| s.id == id)
    }

    /// The runway configurations: the file's, then each scenario's (`scenario-<id>`).
    pub fn configurations(&self) -> &[RunwayConfiguration] {
        &self.configurations
    }

    pub fn configuration(&self, id: &str) -> Option<&RunwayConfiguration> {
        self.configurations.iter().find(|c| c.id == id)
    }

    /// The runways a configuration uses, arrival ends first (as [`Self::scenario_runways`]).
    pub fn configuration_runways(&self, c: &RunwayConfiguration) -> Vec<Runway> {
        runways_taking(&c.arrival_runways, &c.departure_runways)
    }

    /// Mean runway occupancy of an operation of this class.
    pub fn rot_mean_s(&self, operation: Operation, class: WakeClass) -> Seconds {
        self.rot[class.index()].mean_s(operation)
    }

    pub fn segment_nm(&self, segment: Segment) -> f64 {
        self.segment_nm[segment.index()]
    }

    pub fn transit_kts(&self, segment: Segment, class: WakeClass) -> f64 {
        self.transit_kts[segment.index()][class.index()]
    }

    /// Nominal time to fly a segment.
    pub fn segment_s(&self, segment: Segment, class: WakeClass) -> Seconds {
        self.segment_nm(segment) / (self.transit_kts(segment, class) * KNOTS_TO_NM_PER_S)
    }

    /// Nominal time from terminal-area entry to the runway threshold.
    pub fn approach_s(&self, class: WakeClass) -> Seconds {
        Segment::APPROACH
            .iter()
            .map(|s| self.segment_s(*s, class))
            .sum()
    }

    /// Nominal taxi time from the holding area to the start of the take-off roll.
    pub fn holding_to_roll_s(&self) -> Seconds {
        self.holding_to_roll_nm / (self.taxi_speed_kts * KNOTS_TO_NM_PER_S)
    }

    /// The wake class of an ICAO aircraft type, if `[wake.types]` lists it.
    pub fn class_of_type(&self, icao_type: &str) -> Option<WakeClass> {
        self.type_classes
            .get(&icao_type.trim().to_ascii_uppercase())
            .copied()
    }

    /// The physical runway an end belongs to, and the end.
    pub fn find_end(&self, end: &str) -> Option<(usize, &RunwayEnd)> {
        self.runways
            .iter()
            .enumerate()
            .find_map(|(i, r)| r.ends.iter().find(|e| e.id == end).map(|e| (i, e)))
    }

    fn relation(&self, a: usize, b: usize) -> RunwayRelation {
        self.relations
            .get(&(a.min(b), a.max(b)))
            .copied()
            .unwrap_or(RunwayRelation::Independent)
    }

    fn cross_rule(&self, a: usize, b: usize) -> CrossRule {
        match self.relation(a, b) {
            RunwayRelation::Independent => CrossRule::INDEPENDENT,
            RunwayRelation::Parallel { spacing_ft } => self
                .parallel_bands
                .iter()
                .find(|band| band.below_spacing_ft.is_none_or(|b| spacing_ft < b))
                .map(|band| band.rule)
                .unwrap_or(CrossRule::INDEPENDENT),
        }
    }

    /// The active runways of a scenario: each end once, with the operations the scenario gives it.
    pub fn scenario_runways(&self, scenario: &Scenario) -> Vec<Runway> {
        runways_taking(&scenario.arrival_runways, &scenario.departure_runways)
    }

    /// The separation model for a set of active runway ends. Refuses an unknown end, an end
    /// asked for an operation it does not take, and two ends of one physical runway.
    pub fn separation_for(
        &self,
        active: &[Runway],
    ) -> Result<SeparationModel, RunwaySelectionError> {
        let mut physical = Vec::with_capacity(active.len());
        for runway in active {
            let Some((p, end)) = self.find_end(&runway.id) else {
                let known: Vec<&str> = self
                    .runways
                    .iter()
                    .flat_map(|r| &r.ends)
                    .map(|e| e.id.as_str())
                    .collect();
                return Err(RunwaySelectionError::Unknown {
                    runway: runway.id.clone(),
                    airport: self.icao.clone(),
                    known: known.join(", "),
                });
            };
            if (runway.arrivals && !end.arrivals) || (runway.departures && !end.departures) {
                return Err(RunwaySelectionError::Operation(runway.id.clone()));
            }
            if let Some(other) = physical.iter().position(|q| *q == p) {
                return Err(RunwaySelectionError::TwoEnds {
                    first: active[other].id.clone(),
                    second: runway.id.clone(),
                    runway: self.runways[p].id.clone(),
                });
            }
            physical.push(p);
        }
        let n = active.len();
        let mut cross = vec![CrossRule::INDEPENDENT; n * n];
        for a in 0..n {
            for b in 0..n {
                if a != b {
                    cross[a * n + b] = self.cross_rule(physical[a], physical[b]);
                }
            }
        }
        Ok(SeparationModel::Wake {
            tables: self.same_runway.clone(),
            runways: n,
            cross,
        })
    }
}

/// A set of active runway ends the airport cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunwaySelectionError {
    #[error("unknown runway \"{runway}\" at {airport} (known: {known})")]
    Unknown {
        runway: String,
        airport: String,
        known: String,
    },
    #[error("runway {0} does not take every operation asked of it")]
    Operation(String),
    #[error("runways {first} and {second} are two ends of runway {runway}; activate one end")]
    TwoEnds {
        first: String,
        second: String,
        runway: String,
    },
}

fn segment_list() -> String {
    let keys: Vec<&str> = Segment::ALL.iter().map(|s| s.key()).collect();
    format!("one of the network segments: {}", keys.join(", "))
}

/// One runway per end listed, taking the operations it is listed for, arrival ends first.
fn runways_taking(arrival_runways: &[String], departure_runways: &[String]) -> Vec<Runway> {
    let mut runways: Vec<Runway> = Vec::new();
    for (list, op) in [
        (arrival_runways, Operation::Arrival),
        (departure_runways, Operation::Departure),
    ] {
        for id in list {
            let index = match runways.iter().position(|r| &r.id == id) {
                Some(i) => i,
                None => {
                    runways.push(Runway {
                        id: id.clone(),
                        arrivals: false,
                        departures: false,
                    });
                    runways.len() - 1
                }
            };
            match op {
                Operation::Arrival => runways[index].arrivals = true,
                Operation::Departure => runways[index].departures = true,
            }
        }
    }
    runways
}
