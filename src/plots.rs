//! SVG plots (plotters, SVG backend): generic charts — normalised Pareto fronts, lines over
//! time, runway Gantt charts, arrivals vs departures per hour — and the study's set of them.
//! The audit report draws the same charts from a recording.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use rosa_core::model::Operation;
use rosa_core::optimizer::ParetoPoint;
use rosa_core::study::Study;

pub type PlotResult<T> = Result<T, PlotError>;

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("drawing: {0}")]
    Draw(String),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for PlotError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> PlotError {
        PlotError::Draw(e.to_string())
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// A labelled front: (makespan, unfairness, recommended) per member.
pub type Front = (String, Vec<(f64, f64, bool)>);

type Chart2d<'a> = ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the series legend and writes the file.
fn finish(chart: &mut Chart2d<'_>, root: &DrawingArea<SVGBackend<'_>, Shift>) -> PlotResult<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// (makespan, unfairness) normalised to [0, 1] over the set (a flat objective maps to 0),
/// with the recommended flag.
pub fn normalised(points: &[(f64, f64, bool)]) -> Vec<(f64, f64, bool)> {
    let range = |f: fn(&(f64, f64, bool)) -> f64| {
        let lo = points.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi - lo)
    };
    let (l1, s1) = range(|p| p.0);
    let (l2, s2) = range(|p| p.1);
    let scale = |v: f64, lo: f64, span: f64| if span > 0.0 { (v - lo) / span } else { 0.0 };
    let mut out: Vec<(f64, f64, bool)> = points
        .iter()
        .map(|p| (scale(p.0, l1, s1), scale(p.1, l2, s2), p.2))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Normalised Pareto fronts, one series per label; the recommended member ringed.
pub fn fronts_chart(path: &Path, title: &str, fronts: &[Front]) -> PlotResult<()> {
    let root = SVGBackend::new(path, (760, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.05f64..1.05f64, -0.05f64..1.05f64)?;
    chart
        .configure_mesh()
        .x_desc("makespan (normalised over the window's set)")
        .y_desc("unfairness (normalised)")
        .draw()?;
    let legend = fronts.len() <= 8;
    for (k, (label, points)) in fronts.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let pts = normalised(points);
        let series = chart.draw_series(LineSeries::new(
            pts.iter().map(|p| (p.0, p.1)),
            colour.mix(0.7),
        ))?;
        if legend {
            series
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        chart.draw_series(
            pts.iter()
                .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
        )?;
        chart.draw_series(
            pts.iter()
                .filter(|p| p.2)
                .map(|p| Circle::new((p.0, p.1), 8, colour.stroke_width(2))),
        )?;
    }
    if legend {
        finish(&mut chart, &root)
    } else {
        root.present()?;
        Ok(())
    }
}

/// Lines over a common x axis, one per named series.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> PlotResult<()> {
    let xs = series.iter().flat_map(|s| s.1.iter().map(|p| p.0));
    let ys = series.iter().flat_map(|s| s.1.iter().map(|p| p.1));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let (y0, y1) = ys.fold((0.0f64, 1.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let (x0, x1) = if x0.is_finite() {
        (x0, x1.max(x0 + 1.0))
    } else {
        (0.0, 1.0)
    };
    let pad = 0.05 * (y1 - y0).max(1.0);
    let root = SVGBackend::new(path, (760, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()?;
    for (k, (name, points)) in series.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        chart.draw_series(points.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    finish(&mut chart, &root)
}

/// One planned operation: runway row, start and end (x units), landing or take-off.
#[derive(Debug, Clone, Copy)]
pub struct Bar {
    pub runway: usize,
    pub start: f64,
    pub end: f64,
    pub arrival: bool,
}

/// Each runway's operations as bars: blue landings, orange take-offs.
pub fn gantt_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    runways: &[String],
    bars: &[Bar],
) -> PlotResult<()> {
    let t0 = bars.iter().map(|b| b.start).fold(f64::INFINITY, f64::min);
    let t1 = bars.iter().map(|b| b.end).fold(f64::NEG_INFINITY, f64::max);
    let (t0, t1) = if t0.is_finite() {
        (t0, t1.max(t0 + 1.0))
    } else {
        (0.0, 1.0)
    };
    let n = runways.len().max(1);
    let root = SVGBackend::new(path, (1100, 120 + 70 * n as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, 0.0..n as f64)?;
    let names = runways.to_vec();
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(n * 2 + 1)
        .y_label_formatter(&|y| {
            let k = (y - 0.5).round();
            if (y - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
                names[k as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc(x_desc)
        .draw()?;
    chart.draw_series(bars.iter().map(|b| {
        let colour = if b.arrival { PALETTE[0] } else { PALETTE[1] };
        let y = b.runway as f64;
        Rectangle::new([(b.start, y + 0.2), (b.end, y + 0.8)], colour.filled())
    }))?;
    root.present()?;
    Ok(())
}

/// Arrivals and departures per hour as side-by-side bars.
pub fn throughput_chart(
    path: &Path,
    title: &str,
    hours: &[(String, usize, usize)],
) -> PlotResult<()> {
    let top = hours.iter().map(|h| h.1.max(h.2)).max().unwrap_or(1) as f64 * 1.15;
    let root = SVGBackend::new(path, (900, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..hours.len().max(1) as f64, 0.0..top.max(1.0))?;
    let labels: Vec<String> = hours
        .iter()
        .map(|h| h.0.get(11..16).unwrap_or(&h.0).to_string())
        .collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(hours.len().max(1))
        .x_label_formatter(&|x| {
            let k = x.floor() as usize;
            labels.get(k).cloned().unwrap_or_default()
        })
        .x_desc("hour (UTC)")
        .y_desc("operations")
        .draw()?;
    for (k, colour, label) in [
        (1usize, PALETTE[0], "arrivals"),
        (2, PALETTE[1], "departures"),
    ] {
        chart
            .draw_series(hours.iter().enumerate().map(|(i, h)| {
                let v = if k == 1 { h.1 } else { h.2 } as f64;
                let x = i as f64 + if k == 1 { 0.1 } else { 0.5 };
                Rectangle::new([(x, 0.0), (x + 0.4, v)], colour.filled())
            }))?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], colour.filled()));
    }
    finish(&mut chart, &root)
}

/// How often values fall in each bin of `bin_width` (from the bin holding the smallest), as
/// bars; a dashed line marks `mark` (e.g. the minimum lead).
pub fn histogram_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    values: &[f64],
    bin_width: f64,
    mark: Option<f64>,
) -> PlotResult<()> {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() {
        ((lo / bin_width).floor() * bin_width, hi)
    } else {
        (0.0, bin_width)
    };
    let bins = (((hi - lo) / bin_width).floor() as usize + 1).max(1);
    let mut counts = vec![0usize; bins];
    for v in values {
        counts[(((v - lo) / bin_width) as usize).min(bins - 1)] += 1;
    }
    let x0 = mark.map_or(lo, |m| m.min(lo));
    let x1 = lo + bins as f64 * bin_width;
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let root = SVGBackend::new(path, (760, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, 0.0..top)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc(x_desc)
        .y_desc("count")
        .draw()?;
    chart.draw_series(counts.iter().enumerate().map(|(k, &c)| {
        let x = lo + k as f64 * bin_width;
        Rectangle::new(
            [(x, 0.0), (x + bin_width * 0.9, c as f64)],
            PALETTE[0].filled(),
        )
    }))?;
    if let Some(m) = mark {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(m, 0.0), (m, top)],
                6,
                4,
                PALETTE[1].stroke_width(2),
            ))?
            .label("minimum lead")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[1]));
    }
    finish(&mut chart, &root)
}

/// Writes every plot of the study into `dir` (created if missing); returns the files.
pub fn study_plots(study: &Study, dir: &Path) -> PlotResult<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let pareto = dir.join("pareto.svg");
    let fronts: Vec<Front> = study
        .methods
        .iter()
        .filter(|m| m.method == rosa_core::solve::Method::Sbo)
        .flat_map(|m| &m.windows)
        .map(|w| {
            (
                format!(
                    "window {} ({} flights, {} points)",
                    w.index,
                    w.flights,
                    w.pareto.len()
                ),
                w.pareto.iter().map(point).collect(),
            )
        })
        .collect();
    fronts_chart(
        &pareto,
        &format!(
            "SbO Pareto fronts per window, scenario {} (normalised; ring = recommended)",
            study.params.scenario
        ),
        &fronts,
    )?;
    written.push(pareto);
    let delay = dir.join("delay.svg");
    line_chart(
        &delay,
        &format!(
            "Average delay by target time, scenario {} ({} replications)",
            study.params.scenario, study.params.replications
        ),
        "minutes into the period (5-minute bins of target time)",
        "mean delay, s",
        &study_delays(study),
    )?;
    written.push(delay);
    for m in &study.methods {
        let path = dir.join(format!("gantt-{}.svg", m.method.name()));
        let bars: Vec<Bar> = m
            .schedule
            .slots
            .iter()
            .filter(|s| study.in_period[s.flight])
            .map(|s| Bar {
                runway: s.runway,
                start: s.time_s / 60.0,
                end: (s.time_s + study.day.occupancy_s()[s.flight].max(5.0)) / 60.0,
                arrival: study.day.flights()[s.flight].operation == Operation::Arrival,
            })
            .collect();
        let names: Vec<String> = study.day.runways().iter().map(|r| r.id.clone()).collect();
        gantt_chart(
            &path,
            &format!(
                "Runway schedule, {} (scenario {}; blue = landing, orange = take-off)",
                m.method.name(),
                study.params.scenario
            ),
            "minutes",
            &names,
            &bars,
        )?;
        written.push(path);
    }
    Ok(written)
}

fn point(p: &ParetoPoint) -> (f64, f64, bool) {
    (p.makespan_s, p.unfairness, p.recommended)
}

/// Mean simulated delay of `flights` per bin of target time: (bin centre, mean).
pub fn binned_delays(
    targets: &[f64],
    delays: &[f64],
    include: &dyn Fn(usize) -> bool,
    bin: f64,
    scale: f64,
) -> Vec<(f64, f64)> {
    let mut bins: std::collections::BTreeMap<i64, (f64, usize)> = Default::default();
    for (i, (t, d)) in targets.iter().zip(delays).enumerate() {
        if include(i) {
            let e = bins.entry((t / bin).floor() as i64).or_default();
            e.0 += d;
            e.1 += 1;
        }
    }
    bins.into_iter()
        .map(|(b, (s, n))| ((b as f64 + 0.5) * bin / scale, s / n as f64))
        .collect()
}

/// The study's per-method average delay per 5-minute bin of target time.
fn study_delays(study: &Study) -> Vec<(String, Vec<(f64, f64)>)> {
    let targets: Vec<f64> = study.day.flights().iter().map(|f| f.target_s).collect();
    study
        .methods
        .iter()
        .map(|m| {
            (
                m.method.name().to_string(),
                binned_delays(
                    &targets,
                    &m.evaluation.mean_delay_s,
                    &|i| study.in_period[i],
                    300.0,
                    60.0,
                ),
            )
        })
        .collect()
}
