//! Synthetic historical days (`rosa generate day`): a full IAD day of flight announcements
//! written as MCAP, the same format a recording uses, so `rosa run` replays it like any
//! recorded day. It is synthetic: Poisson traffic whose hourly rates follow the hub's
//! arrival and departure banks (config `[day]`), classes from the annual fleet mix, and the
//! runway times of `rosa generate scenario`. Flights are announced when the sources know
//! them: an arrival when it enters the arrival manager's horizon (the terminal-area ring by
//! default, or `arrival_horizon_s` before its target), a departure when its target off-block
//! time is known (`departure_lead_s` before take-off, A-CDM), with an estimate that is off by
//! `departure_estimate_sd_s` and corrected by an update at pushback (`pushback_lead_s`
//! before take-off).

use std::collections::BTreeMap;
use std::path::Path;

use rand::Rng;
use rand_distr::{Distribution, Exp, Normal, weighted::WeightedIndex};
use serde::{Deserialize, Serialize};

use rosa_bus::keys::{Keys, Topic};
use rosa_bus::messages::{FlightAnnouncement, FlightUpdate, Header, OperationKind};
use rosa_bus::recording::{RecordingError, RecordingWriter, ms_to_ns};
use rosa_core::airport::Airport;
use rosa_core::model::{Operation, WakeClass};
use rosa_core::settings::CoreConfig;
use rosa_core::traffic::{entry_and_ready, stream_seed};

use crate::disruptions::DisruptionMessage;

/// `[day]` in rosa.toml.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DayConfig {
    /// Local hours of the day's traffic, `[start_hour, end_hour)`.
    pub start_hour: u32,
    pub end_hour: u32,
    /// Runway targets per local hour from `start_hour` (the banks).
    pub arrivals_per_hour: Vec<f64>,
    pub departures_per_hour: Vec<f64>,
    /// Fleet mix in the airport's class order, percent (IAD 2014 annual mix).
    pub fleet_mix: Vec<f64>,
    /// Local standard time offset from UTC, minutes.
    pub utc_offset_minutes: i64,
    /// Apply US daylight saving (second Sunday of March to first Sunday of November).
    pub us_daylight_saving: bool,
    /// The day's time zone (IANA name, e.g. "America/New_York"); when given, the two keys
    /// above are not used (they remain for configurations recorded before it). Absent from
    /// a file = absent (not the default's zone), so an older recording's configuration
    /// rebuilds to its digest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_zone: Option<String>,
    /// Arrivals are announced this long before their target (an extended arrival-manager
    /// horizon); absent = when they enter the terminal area.
    pub arrival_horizon_s: Option<f64>,
    /// A departure is announced when its target off-block time is known: uniformly this
    /// long before take-off, `[min, max]` seconds.
    pub departure_lead_s: [f64; 2],
    /// Error of that first take-off estimate (normal, seconds; bounded at 3 sd).
    pub departure_estimate_sd_s: f64,
    /// At pushback, uniformly this long before take-off (`[min, max]` seconds), an update
    /// brings the estimate to the flight's runway time.
    pub pushback_lead_s: [f64; 2],
}

impl Default for DayConfig {
    fn default() -> Self {
        DayConfig {
            start_hour: 7,
            end_hour: 23,
            arrivals_per_hour: vec![
                30.0, 55.0, 68.0, 42.0, 62.0, 72.0, 45.0, 64.0, 76.0, 48.0, 74.0, 55.0, 68.0, 45.0,
                52.0, 38.0,
            ],
            departures_per_hour: vec![
                62.0, 45.0, 40.0, 74.0, 50.0, 46.0, 82.0, 55.0, 50.0, 86.0, 55.0, 78.0, 50.0, 64.0,
                36.0, 26.0,
            ],
            fleet_mix: vec![10.1, 3.8, 74.3, 11.8],
            utc_offset_minutes: -300,
            us_daylight_saving: true,
            time_zone: Some("America/New_York".into()),
            arrival_horizon_s: None,
            departure_lead_s: [900.0, 1200.0],
            departure_estimate_sd_s: 60.0,
            pushback_lead_s: [600.0, 840.0],
        }
    }
}

/// Parses `YYYY-MM-DD` (a real date).
pub fn parse_date(text: &str) -> Result<jiff::civil::Date, DayError> {
    text.trim()
        .parse::<jiff::civil::Date>()
        .ok()
        .filter(|d| (1..=9999).contains(&d.year()) && text.trim().len() == 10)
        .ok_or_else(|| DayError::Input(format!("--date: expected YYYY-MM-DD, found \"{text}\"")))
}

impl DayConfig {
    /// Checks the section (the fleet mix's length is checked against the airport when a
    /// day is generated); the error names the key.
    pub fn validate(&self) -> Result<(), DayError> {
        let day = self;
        check_range("departure_lead_s", day.departure_lead_s)?;
        check_range("pushback_lead_s", day.pushback_lead_s)?;
        if !(day.departure_estimate_sd_s.is_finite() && day.departure_estimate_sd_s >= 0.0) {
            return Err(DayError::Input(format!(
                "day.departure_estimate_sd_s: expected seconds ≥ 0, found {}",
                day.departure_estimate_sd_s
            )));
        }
        if let Some(h) = day.arrival_horizon_s
            && !(h.is_finite() && h >= 0.0)
        {
            return Err(DayError::Input(format!(
                "day.arrival_horizon_s: expected seconds ≥ 0, found {h}"
            )));
        }
        if !(day.start_hour < day.end_hour && day.end_hour <= 48) {
            return Err(DayError::Input(format!(
                "day.end_hour: expected start_hour < end_hour ≤ 48, found {}–{}",
                day.start_hour, day.end_hour
            )));
        }
        let hours = (day.end_hour - day.start_hour) as usize;
        if day.arrivals_per_hour.len() != hours || day.departures_per_hour.len() != hours {
            return Err(DayError::Input(format!(
                "day.arrivals_per_hour and day.departures_per_hour need {hours} values ({}:00–{}:00)",
                day.start_hour, day.end_hour
            )));
        }
        let rates = day.arrivals_per_hour.iter().chain(&day.departures_per_hour);
        if let Some(r) = rates
            .copied()
            .find(|r| !(r.is_finite() && (0.0..=1000.0).contains(r)))
        {
            return Err(DayError::Input(format!(
                "day.arrivals_per_hour / departures_per_hour: expected 0 to 1000 an hour, found {r}"
            )));
        }
        self.zone().map(|_| ())
    }

    /// The day's local time: `time_zone` (an IANA name, from the compiled-in database) or,
    /// in configurations that predate it, the standard offset with or without US daylight
    /// saving (second Sunday of March to first Sunday of November, at 02:00 local).
    pub fn zone(&self) -> Result<jiff::tz::TimeZone, DayError> {
        let bad = |key: &str, e: jiff::Error| DayError::Input(format!("day.{key}: {e}"));
        if let Some(name) = &self.time_zone {
            return jiff::tz::TimeZone::get(name).map_err(|e| bad("time_zone", e));
        }
        let minutes = self.utc_offset_minutes;
        if !(-18 * 60..=18 * 60).contains(&minutes) {
            return Err(DayError::Input(format!(
                "day.utc_offset_minutes: expected −1080 to 1080, found {minutes}"
            )));
        }
        if !self.us_daylight_saving {
            let offset = jiff::tz::Offset::from_seconds(minutes as i32 * 60)
                .map_err(|e| bad("utc_offset_minutes", e))?;
            return Ok(jiff::tz::TimeZone::fixed(offset));
        }
        // POSIX writes the offset west of Greenwich as positive.
        let west = -minutes;
        let sign = if west < 0 { "-" } else { "" };
        let rule = format!(
            "<STD>{sign}{}:{:02}<DST>,M3.2.0,M11.1.0",
            west.abs() / 60,
            west.abs() % 60
        );
        jiff::tz::TimeZone::posix(&rule).map_err(|e| bad("utc_offset_minutes", e))
    }
}

/// UTC milliseconds of local midnight of the date.
pub fn local_midnight_ms(config: &DayConfig, date: jiff::civil::Date) -> Result<i64, DayError> {
    let zone = config.zone()?;
    let midnight = date
        .to_zoned(zone)
        .map_err(|e| DayError::Input(format!("--date {date}: {e}")))?;
    Ok(midnight.timestamp().as_millisecond())
}

/// Representative ICAO types per class (Heavy, B757, Large, Small).
const TYPES: [&[&str]; 4] = [
    &["B77W", "B772", "A333", "B744", "B789", "A359"],
    &["B752", "B753"],
    &["A320", "B738", "A321", "B739", "E75L", "CRJ9", "A319"],
    &["C208", "BE20", "PC12", "E545"],
];

const AIRLINES: [&str; 6] = ["UAL", "AAL", "DAL", "SWA", "JBU", "RPA"];

/// What `generate` wrote.
#[derive(Debug, Clone, Serialize)]
pub struct DaySummary {
    pub date: String,
    pub origin_utc_ms: i64,
    pub arrivals: usize,
    pub departures: usize,
    /// Updates of departure estimates at pushback.
    pub updates: usize,
    /// Disruptions written (closures, go-arounds, missed slots, priorities, reversals).
    pub disruptions: usize,
    /// The hourly rates' factor.
    pub traffic_level: f64,
    pub first_ms: i64,
    pub last_ms: i64,
}

/// One message of a generated day.
#[derive(Debug, Clone, PartialEq)]
pub enum DayEvent {
    Announcement(FlightAnnouncement),
    Update(FlightUpdate),
    Disruption(crate::disruptions::DisruptionMessage),
}

impl DayEvent {
    pub fn bus_time_ms(&self) -> i64 {
        match self {
            DayEvent::Announcement(a) => a.header.bus_time_ms,
            DayEvent::Update(u) => u.header.bus_time_ms,
            DayEvent::Disruption(d) => d.bus_time_ms(),
        }
    }

    fn flight_id(&self) -> &str {
        match self {
            DayEvent::Announcement(a) => &a.flight_id,
            DayEvent::Update(u) => &u.flight_id,
            DayEvent::Disruption(_) => "",
        }
    }
}

fn check_range(name: &str, [lo, hi]: [f64; 2]) -> Result<(), DayError> {
    if lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi {
        Ok(())
    } else {
        Err(DayError::Input(format!(
            "day.{name}: expected [min, max] seconds with 0 ≤ min ≤ max, found [{lo}, {hi}]"
        )))
    }
}

/// The day's announcements and updates, in bus-time order.
pub fn events(
    settings: &DayConfig,
    core: &CoreConfig,
    airport: &Airport,
    date: jiff::civil::Date,
    seed: u64,
) -> Result<Vec<DayEvent>, DayError> {
    let day = settings;
    day.validate()?;
    if day.fleet_mix.len() != airport.classes().len() {
        return Err(DayError::Input(format!(
            "day.fleet_mix has {} values for {} wake classes",
            day.fleet_mix.len(),
            airport.classes().len()
        )));
    }
    let mix = WeightedIndex::new(&day.fleet_mix)
        .map_err(|e| DayError::Input(format!("day.fleet_mix: {e}")))?;
    let midnight = local_midnight_ms(day, date)?;
    // The announcement times draw from a stream of their own: the traffic is the same
    // whatever they are.
    let mut lead_rng = rosa_core::rng::seeded(stream_seed(seed, 13));
    let estimate_error = Normal::new(0.0, day.departure_estimate_sd_s.max(1e-9))
        .map_err(|e| DayError::Input(e.to_string()))?;
    let max_error = 3.0 * day.departure_estimate_sd_s;
    let max_delay_ms = (core.scheduling.max_delay_s * 1000.0).round() as i64;
    let mut out = Vec::new();
    for (op, rates, stream, prefix) in [
        (Operation::Arrival, &day.arrivals_per_hour, 11, "A"),
        (Operation::Departure, &day.departures_per_hour, 12, "D"),
    ] {
        let mut rng = rosa_core::rng::seeded(stream_seed(seed, stream));
        let mut number = 0;
        for (h, &rate) in rates.iter().enumerate() {
            if rate <= 0.0 {
                continue;
            }
            let hour_start = (day.start_hour as f64 + h as f64) * 3600.0;
            let gaps = Exp::new(rate / 3600.0).map_err(|e| DayError::Input(e.to_string()))?;
            let mut t = hour_start;
            loop {
                t += gaps.sample(&mut rng);
                if t >= hour_start + 3600.0 {
                    break;
                }
                number += 1;
                let class = WakeClass(mix.sample(&mut rng) as u8);
                let types = TYPES.get(class.index()).copied().unwrap_or(&["ZZZZ"]);
                let icao_type = types[rng.random_range(0..types.len())];
                let airline = AIRLINES[rng.random_range(0..AIRLINES.len())];
                let (entry, ready) = entry_and_ready(airport, &core.traffic, op, class, t);
                let ms = |s: f64| midnight + (s * 1000.0).round() as i64;
                let target_ms = ms(t);
                let flight_id = format!("{prefix}{number:04}");
                let source = format!("rosa generate day --seed {seed}");
                let mut announcement = FlightAnnouncement {
                    header: Header::at(ms(entry)),
                    flight_id: flight_id.clone(),
                    callsign: Some(format!("{airline}{}", 100 + rng.random_range(0..9000))),
                    icao_type: Some(icao_type.into()),
                    operation: OperationKind::from(op),
                    wake_class: airport.classes().name(class).to_owned(),
                    wake_class_assumed: false,
                    system_arrival_ms: ms(entry),
                    ready_ms: ms(ready),
                    target_ms,
                    due_ms: Some(target_ms + max_delay_ms),
                    source: source.clone(),
                };
                match op {
                    Operation::Arrival => {
                        if let Some(h) = day.arrival_horizon_s {
                            announcement.header = Header::at(ms((t - h).min(entry)));
                        }
                    }
                    Operation::Departure => {
                        let [lo, hi] = day.departure_lead_s;
                        let lead = lo + (hi - lo) * lead_rng.random::<f64>();
                        let error = estimate_error
                            .sample(&mut lead_rng)
                            .clamp(-max_error, max_error);
                        let [plo, phi] = day.pushback_lead_s;
                        let pushback = plo + (phi - plo) * lead_rng.random::<f64>();
                        let shift = |v: i64| v + (error * 1000.0).round() as i64;
                        // Known before it reaches the holding area, with the first estimate.
                        announcement.header = Header::at(ms(t - lead).min(ms(entry)));
                        // The holding-area arrival estimate never after the real one: the
                        // pushback update moves ready, not the system arrival.
                        announcement.system_arrival_ms =
                            shift(announcement.system_arrival_ms).min(ms(entry));
                        announcement.ready_ms = shift(announcement.ready_ms);
                        announcement.target_ms = shift(target_ms);
                        announcement.due_ms = Some(shift(target_ms) + max_delay_ms);
                        if error != 0.0 {
                            out.push(DayEvent::Update(FlightUpdate {
                                header: Header::at(
                                    ms(t - pushback).max(announcement.header.bus_time_ms),
                                ),
                                flight_id,
                                ready_ms: Some(ms(ready)),
                                target_ms: Some(target_ms),
                                due_ms: Some(target_ms + max_delay_ms),
                                source,
                            }));
                        }
                    }
                }
                out.push(DayEvent::Announcement(announcement));
            }
        }
    }
    // Time order; a flight's announcement before its update at the same time.
    out.sort_by(|a, b| {
        a.bus_time_ms()
            .cmp(&b.bus_time_ms())
            .then(a.flight_id().cmp(b.flight_id()))
            .then(matches!(a, DayEvent::Update(_)).cmp(&matches!(b, DayEvent::Update(_))))
    });
    Ok(out)
}

#[derive(Debug, thiserror::Error)]
pub enum DayError {
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

/// What a generated day holds besides the configured traffic.
#[derive(Debug, Clone, Copy)]
pub struct DayOptions<'a> {
    /// Every hourly rate times this (1.0: the configured traffic).
    pub traffic_level: f64,
    pub disruptions: Option<&'a crate::disruptions::DisruptionPlan>,
}

impl Default for DayOptions<'_> {
    fn default() -> Self {
        DayOptions {
            traffic_level: 1.0,
            disruptions: None,
        }
    }
}

/// Writes the day to `out` as MCAP.
#[allow(clippy::too_many_arguments)]
pub fn generate(
    settings: &DayConfig,
    core: &CoreConfig,
    airport: &Airport,
    airport_name: &str,
    date_text: &str,
    seed: u64,
    options: DayOptions,
    out: &Path,
) -> Result<DaySummary, DayError> {
    let date = parse_date(date_text)?;
    let level = options.traffic_level;
    if !(level.is_finite() && level > 0.0) {
        return Err(DayError::Input(format!(
            "traffic level {level}: a factor of the hourly rates > 0"
        )));
    }
    let mut scaled = settings.clone();
    for rate in scaled
        .arrivals_per_hour
        .iter_mut()
        .chain(scaled.departures_per_hour.iter_mut())
    {
        *rate *= level;
    }
    let settings = &scaled;
    let mut list = events(settings, core, airport, date, seed)?;
    let flights_only = list.len();
    if let Some(plan) = options.disruptions {
        let announced: Vec<&FlightAnnouncement> = list
            .iter()
            .filter_map(|e| match e {
                DayEvent::Announcement(a) => Some(a),
                _ => None,
            })
            .collect();
        let midnight = local_midnight_ms(settings, date)?;
        let source = format!("rosa generate day --seed {seed} --disruptions");
        let messages = plan
            .messages(airport, midnight, &announced, &source)
            .map_err(DayError::Input)?;
        list.extend(messages.into_iter().map(DayEvent::Disruption));
        // After the flights at the same time (a flight is known before its disruption).
        list.sort_by_key(|e| (e.bus_time_ms(), matches!(e, DayEvent::Disruption(_))));
    }
    let keys = Keys::new(airport_name);
    let mut meta = BTreeMap::new();
    meta.insert("airport".to_string(), airport_name.to_string());
    meta.insert("date".to_string(), date_text.to_string());
    meta.insert("seed".to_string(), seed.to_string());
    meta.insert("synthetic".to_string(), "true".to_string());
    meta.insert("traffic_level".to_string(), level.to_string());
    meta.insert(
        "disruptions".to_string(),
        (list.len() - flights_only).to_string(),
    );
    meta.insert(
        "generator".to_string(),
        format!("rosa {} generate day", env!("CARGO_PKG_VERSION")),
    );
    let mut writer = RecordingWriter::create(out, meta)?;
    for (i, event) in list.iter().enumerate() {
        let t = ms_to_ns(event.bus_time_ms());
        let (topic, bytes) = match event {
            DayEvent::Announcement(a) => (Topic::FlightArrival, rosa_bus::encode(a)),
            DayEvent::Update(u) => (Topic::FlightUpdate, rosa_bus::encode(u)),
            DayEvent::Disruption(DisruptionMessage::Event(d)) => {
                (Topic::Disruption, rosa_bus::encode(d))
            }
            DayEvent::Disruption(DisruptionMessage::Reversal(c)) => {
                (Topic::RunwayConfig, rosa_bus::encode(c))
            }
        };
        writer.write(&keys.key(topic), Some(topic), &bytes, t, t)?;
        // Small chunks, as the recorder writes them: a damaged file loses little.
        if i % 100 == 99 {
            writer.flush()?;
        }
    }
    writer.finish()?;
    let count = |k: OperationKind| {
        list.iter()
            .filter(|e| matches!(e, DayEvent::Announcement(a) if a.operation == k))
            .count()
    };
    Ok(DaySummary {
        date: date_text.to_string(),
        origin_utc_ms: local_midnight_ms(settings, date)?,
        arrivals: count(OperationKind::Arrival),
        departures: count(OperationKind::Departure),
        updates: list
            .iter()
            .filter(|e| matches!(e, DayEvent::Update(_)))
            .count(),
        disruptions: list.len() - flights_only,
        traffic_level: level,
        first_ms: list.first().map_or(0, DayEvent::bus_time_ms),
        last_ms: list.last().map_or(0, DayEvent::bus_time_ms),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn date(text: &str) -> jiff::civil::Date {
        parse_date(text).unwrap()
    }

    #[test]
    fn local_midnight_in_new_york_and_by_the_older_rule() {
        let zoned = DayConfig::default();
        let legacy = DayConfig {
            time_zone: None,
            ..DayConfig::default()
        };
        for c in [&zoned, &legacy] {
            // Winter: EST, UTC−5 → local midnight is 05:00 UTC.
            let winter = local_midnight_ms(c, date("2026-12-13")).unwrap();
            assert_eq!(winter % 86_400_000, 5 * 3_600_000);
            // Summer: EDT, UTC−4.
            let summer = local_midnight_ms(c, date("2026-07-04")).unwrap();
            assert_eq!(summer % 86_400_000, 4 * 3_600_000);
            // 2026: daylight saving from 8 March 02:00 to 1 November 02:00, so both
            // midnights are still on the earlier offset.
            let spring = local_midnight_ms(c, date("2026-03-08")).unwrap();
            assert_eq!(spring % 86_400_000, 5 * 3_600_000);
            let autumn = local_midnight_ms(c, date("2026-11-01")).unwrap();
            assert_eq!(autumn % 86_400_000, 4 * 3_600_000);
        }
        let fixed = DayConfig {
            time_zone: None,
            us_daylight_saving: false,
            utc_offset_minutes: 330,
            ..DayConfig::default()
        };
        let kolkata = local_midnight_ms(&fixed, date("2026-07-04")).unwrap();
        assert_eq!(kolkata.rem_euclid(86_400_000), (24 * 60 - 330) * 60_000);
        let unknown = DayConfig {
            time_zone: Some("Mars/Olympus_Mons".into()),
            ..DayConfig::default()
        };
        assert!(unknown.zone().is_err());
    }

    #[test]
    fn a_day_section_written_before_time_zone_keeps_its_rule_and_its_digest() {
        // What recordings made before `time_zone` existed hold: no such key.
        let older: DayConfig = toml::from_str("utc_offset_minutes = -300").unwrap();
        assert_eq!(older.time_zone, None);
        assert!(!serde_json::to_string(&older).unwrap().contains("time_zone"));
        let shipped = DayConfig::default();
        assert_eq!(shipped.time_zone.as_deref(), Some("America/New_York"));
        assert!(
            serde_json::to_string(&shipped)
                .unwrap()
                .contains("time_zone")
        );
    }

    #[test]
    fn only_real_dates_are_accepted() {
        assert!(parse_date("2026-02-30").is_err());
        assert!(parse_date("2026-02-31").is_err());
        assert!(parse_date("2024-02-29").is_ok());
        assert!(parse_date("2023-02-29").is_err());
        assert!(parse_date("yesterday").is_err());
        assert!(parse_date("+002026-03-01").is_err());
    }
}
