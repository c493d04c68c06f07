//! `rosa study`: the SPEC §5 comparison of FCFS, the deterministic optimizer and SbO, as
//! JSON (`StudyReport`) and as the table printed from it.

use std::collections::BTreeMap;

use serde::Serialize;

use rosa_core::optimizer::SearchBudget;
use rosa_core::settings::FcfsTiming;
use rosa_core::sim::metrics::Summary;
use rosa_core::study::{FLOOR_METRICS, METHODS, MethodResult, Study, TABLE_METRICS, WindowResult};

/// The per-window compute time, a column of the table beside the simulated metrics.
const COMPUTE: &str = "compute_s_per_window";

/// `rosa study --json`. Methods, metrics and plans are keyed by name (`fcfs`,
/// `deterministic`, `sbo`; the simulation's metric names).
#[derive(Debug, Clone, Serialize)]
pub struct StudyReport {
    pub scenario: u32,
    pub seed: u64,
    pub reps: u64,
    pub window_minutes: f64,
    pub budget: SearchBudget,
    pub fcfs_timing: FcfsTiming,
    /// Flights of the generated day, the margins around the studied period included.
    pub flights: usize,
    pub flights_in_period: usize,
    /// Each metric's floor (`Study::floor`): no schedule measures lower on the same draws.
    pub floors: BTreeMap<String, Option<f64>>,
    pub methods: BTreeMap<String, MethodReport>,
    pub per_flight: Vec<FlightRow>,
    /// The paper's figures for this scenario (`null` where it published none).
    pub published: Option<BTreeMap<String, BTreeMap<String, f64>>>,
}

/// One method's joined day, simulated.
#[derive(Debug, Clone, Serialize)]
pub struct MethodReport {
    /// Each metric's mean over the replications, at the top level of the method.
    #[serde(flatten)]
    pub means: BTreeMap<String, f64>,
    pub summaries: BTreeMap<String, Summary>,
    pub compute_s_per_window: f64,
    pub windows: Vec<WindowResult>,
    /// Checker findings on the joined day.
    pub day_violations: Vec<String>,
    /// This method minus FCFS, paired replication by replication (absent for FCFS itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vs_fcfs: Option<BTreeMap<String, PairedChange>>,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct PairedChange {
    pub mean: f64,
    /// Half-width of the 95 % interval of the paired difference.
    pub ci95: f64,
}

/// One flight of the studied period, with each method's plan for it (keyed by method name)
/// and its mean simulated delay: which flights a method moved, and what it cost them.
#[derive(Debug, Clone, Serialize)]
pub struct FlightRow {
    pub id: String,
    pub operation: String,
    pub wake_class: String,
    pub ready_s: f64,
    pub target_s: f64,
    #[serde(flatten)]
    pub plans: BTreeMap<String, FlightPlan>,
}

#[derive(Debug, Clone, Serialize)]
pub struct FlightPlan {
    pub runway: Option<String>,
    pub position: Option<usize>,
    pub planned_s: Option<f64>,
    pub mean_delay_s: Option<f64>,
}

impl StudyReport {
    pub fn new(study: &Study) -> StudyReport {
        let p = &study.params;
        let fcfs = study.methods.first();
        let methods = study
            .methods
            .iter()
            .map(|m| {
                let base = fcfs.filter(|f| f.method != m.method);
                (m.method.name().to_string(), MethodReport::new(m, base))
            })
            .collect();
        let published = rosa_core::study::published(p.scenario).map(|rows| {
            METHODS
                .iter()
                .zip(rows)
                .map(|(m, row)| {
                    let names = TABLE_METRICS.iter().chain([&COMPUTE]);
                    let values = names.zip(row).map(|(n, v)| (n.to_string(), v)).collect();
                    (m.name().to_string(), values)
                })
                .collect()
        });
        StudyReport {
            scenario: p.scenario,
            seed: p.seed,
            reps: p.replications,
            window_minutes: p.window_s / 60.0,
            budget: p.budget,
            fcfs_timing: study.fcfs_timing,
            flights: study.day.flights().len(),
            flights_in_period: study.in_period.iter().filter(|x| **x).count(),
            floors: FLOOR_METRICS
                .iter()
                .map(|m| (m.to_string(), study.floor(m)))
                .collect(),
            methods,
            per_flight: per_flight(study),
            published,
        }
    }

    /// As printed: keys sorted at every level, as the output always was.
    pub fn to_json(&self) -> serde_json::Value {
        super::sorted_keys(self)
    }

    /// The methods in the study's order (FCFS first), those the study ran.
    fn in_order(&self) -> impl Iterator<Item = (&'static str, &MethodReport)> {
        METHODS
            .iter()
            .filter_map(|m| self.methods.get(m.name()).map(|r| (m.name(), r)))
    }
}

impl MethodReport {
    fn new(m: &MethodResult, fcfs: Option<&MethodResult>) -> MethodReport {
        let summaries = &m.evaluation.summaries;
        MethodReport {
            means: summaries
                .iter()
                .map(|(n, s)| (n.to_string(), s.mean))
                .collect(),
            summaries: summaries.iter().map(|(n, s)| (n.to_string(), *s)).collect(),
            compute_s_per_window: m.compute_s_per_window(),
            windows: m.windows.clone(),
            day_violations: m.day_violations.clone(),
            vs_fcfs: fcfs.map(|base| {
                TABLE_METRICS
                    .iter()
                    .filter_map(|name| {
                        let d = m.difference(base, name)?;
                        let change = PairedChange {
                            mean: d.mean,
                            ci95: d.ci95,
                        };
                        Some((name.to_string(), change))
                    })
                    .collect()
            }),
        }
    }

    /// A table cell: the metric's mean, or the compute time per window.
    fn value(&self, name: &str) -> f64 {
        if name == COMPUTE {
            self.compute_s_per_window
        } else {
            self.means.get(name).copied().unwrap_or(f64::NAN)
        }
    }
}

fn per_flight(study: &Study) -> Vec<FlightRow> {
    let day = &study.day;
    day.flights()
        .iter()
        .enumerate()
        .filter(|(j, _)| study.in_period[*j])
        .map(|(j, f)| FlightRow {
            id: f.id.clone(),
            operation: f.operation.to_string(),
            wake_class: day.classes().name(f.wake_class).to_string(),
            ready_s: f.ready_s,
            target_s: f.target_s,
            plans: study
                .methods
                .iter()
                .map(|m| {
                    let slot = m.schedule.slot_of(j);
                    let plan = FlightPlan {
                        runway: slot.map(|s| day.runways()[s.runway].id.clone()),
                        position: slot.map(|s| s.position),
                        planned_s: slot.map(|s| s.time_s),
                        mean_delay_s: m.evaluation.mean_delay_s.get(j).copied(),
                    };
                    (m.method.name().to_string(), plan)
                })
                .collect(),
        })
        .collect()
}

/// `rosa study` without `--json`: the SPEC §5 table, rosa beside the published figures.
pub fn study_table(r: &StudyReport) -> String {
    let budget = match (r.budget.evaluations, r.budget.wall_ms) {
        (Some(e), Some(ms)) => format!("{e} evaluations or {ms} ms"),
        (Some(e), None) => format!("{e} evaluations"),
        (None, Some(ms)) => format!("{ms} ms"),
        (None, None) => "none".into(),
    };
    let windows = r.in_order().next().map_or(0, |(_, m)| m.windows.len());
    let mut out = format!(
        "scenario {} · seed {} · {} flights in the period ({} with margins) · {} windows of {} min · {} replications · budget {} per window · FCFS {}\n\n",
        r.scenario,
        r.seed,
        r.flights_in_period,
        r.flights,
        windows,
        r.window_minutes,
        r.reps,
        budget,
        match r.fcfs_timing {
            FcfsTiming::Earliest => "from ready times",
            FcfsTiming::Target => "never before targets",
        }
    );
    out += &format!(
        "{:<22} {:>10} {:>10} {:>10}",
        "metric", "FCFS", "det", "SbO"
    );
    if r.published.is_some() {
        out += &format!(" │ {:>10} {:>10} {:>10}", "pub FCFS", "pub det", "pub SbO");
    }
    out += "\n";
    for name in TABLE_METRICS.iter().chain([&COMPUTE]) {
        out += &format!("{name:<22}");
        for (_, m) in r.in_order() {
            out += &format!(" {:>10.1}", m.value(name));
        }
        if let Some(published) = &r.published {
            out += " │";
            for m in METHODS {
                let v = published.get(m.name()).and_then(|row| row.get(*name));
                out += &format!(" {:>10.1}", v.copied().unwrap_or(f64::NAN));
            }
        }
        out += "\n";
    }
    let mut methods = r.in_order();
    if let Some((_, fcfs)) = methods.next() {
        let others: Vec<_> = methods.collect();
        out += &changes_vs_fcfs(fcfs, &others);
        out += "\nfloors (every flight unimpeded on the same draws; no schedule measures lower):\n";
        for name in FLOOR_METRICS {
            let floor = r.floors.get(name).copied().flatten().unwrap_or(f64::NAN);
            let base = fcfs.value(name);
            out += &format!(
                "{name:<24} {floor:>9.1}   {:+.1}% vs FCFS at best\n",
                100.0 * (floor - base) / base.abs()
            );
        }
    }
    for (name, m) in r.in_order() {
        if let Some(first) = m.day_violations.first() {
            out += &format!(
                "\n{name}: the joined day breaks {} rule(s); first: {first}\n",
                m.day_violations.len()
            );
        }
    }
    out
}

/// The other methods' change against FCFS in percent, with the 95 % interval of the paired
/// difference (same streams), which says whether the change is real.
fn changes_vs_fcfs(fcfs: &MethodReport, others: &[(&str, &MethodReport)]) -> String {
    let mut out = "\nchange vs FCFS          ".to_string();
    for (name, _) in others {
        out += &format!(" {name:>24}");
    }
    out += "   (± 95 % interval of the paired difference)\n";
    for name in [
        "makespan_s",
        "avg_landing_delay_s",
        "avg_takeoff_delay_s",
        "max_landing_delay_s",
        "max_takeoff_delay_s",
    ] {
        out += &format!("{name:<24}");
        let base = fcfs.value(name);
        for (_, m) in others {
            let ci = m
                .vs_fcfs
                .as_ref()
                .and_then(|d| d.get(name))
                .map_or(f64::NAN, |d| d.ci95);
            let cell = format!(
                "{:+.1}% ±{:.1}",
                100.0 * (m.value(name) - base) / base.abs(),
                100.0 * ci / base.abs()
            );
            out += &format!(" {cell:>24}");
        }
        out += "\n";
    }
    out
}
