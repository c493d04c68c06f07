//! SVG plots (plotters, SVG backend): generic charts — Pareto sets per window in real units,
//! lines over time, runway Gantt charts with each flight labelled, arrivals vs departures per
//! hour, histograms — and the study's set of them.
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

/// The members of a set no other member dominates (both objectives minimised; equal
/// points both kept), sorted along the front by the first objective: what a front's line
/// may join. Everything else in the set is drawn apart, as dominated.
pub fn front_line(points: &[(f64, f64, bool)]) -> Vec<usize> {
    let dominates = |a: &(f64, f64, bool), b: &(f64, f64, bool)| {
        a.0 <= b.0 && a.1 <= b.1 && (a.0 < b.0 || a.1 < b.1)
    };
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| !points.iter().any(|q| dominates(q, &points[i])))
        .collect();
    front.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    front
}

/// One window's set for a panel of [`front_panels`]: the front's members (first objective,
/// second objective, recommended), the schedule with the best planned makespan where the set
/// adds it off the front, and reference points to show beside them (e.g. FCFS), one per
/// reference label of the chart.
#[derive(Debug, Clone)]
pub struct FrontPanel {
    pub title: String,
    pub points: Vec<(f64, f64, bool)>,
    pub best_planned: Option<(f64, f64)>,
    pub references: Vec<(f64, f64)>,
}

impl FrontPanel {
    /// A panel of `members` (first objective, second, recommended, on the front).
    pub fn of_members(
        title: String,
        members: impl Iterator<Item = (f64, f64, bool, bool)>,
        references: Vec<(f64, f64)>,
    ) -> FrontPanel {
        let (mut points, mut best_planned) = (Vec::new(), None);
        for (x, y, recommended, on_front) in members {
            if on_front {
                points.push((x, y, recommended));
            } else {
                best_planned = Some((x, y));
            }
        }
        FrontPanel {
            title,
            points,
            best_planned,
            references,
        }
    }
}

/// The mark of the schedule with the best planned makespan, added off the front.
const BEST_PLANNED_COLOUR: RGBColor = RGBColor(44, 160, 44);

/// The unfairness axis: Σ |shift|·(start − target)² over the window's flights.
pub const UNFAIRNESS_AXIS: &str = "unfairness, Σ |position shift from FCFS|·delay², s²";

/// The crosses of the reference points, in order.
const REFERENCE_COLOURS: [RGBColor; 2] = [BLACK, RGBColor(214, 39, 40)];

/// Small multiples, one panel per window in real units: the front's members joined in order
/// along the front, dominated members hollow and grey, the recommended member ringed in
/// red, the reference points crosses (black, red). `about` says what the estimates are.
pub fn front_panels(
    path: &Path,
    title: &str,
    about: &str,
    axes: (&str, &str),
    reference_labels: &[&str],
    panels: &[FrontPanel],
) -> PlotResult<()> {
    const COLUMNS: usize = 4;
    const PANEL: (u32, u32) = (330, 250);
    let rows = panels.len().div_ceil(COLUMNS).max(1);
    let header = 96u32;
    let root = SVGBackend::new(
        path,
        (PANEL.0 * COLUMNS as u32, header + PANEL.1 * rows as u32),
    )
    .into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(header);
    let text = |size: u32| ("sans-serif", size).into_font().color(&BLACK);
    top.draw(&Text::new(title.to_owned(), (12, 8), text(18)))?;
    top.draw(&Text::new(about.to_owned(), (12, 34), text(13)))?;
    top.draw(&Text::new(
        format!("x: {}    y: {}", axes.0, axes.1),
        (12, 54),
        text(13),
    ))?;
    // The legend, drawn with the same marks as the panels.
    let y = 80;
    top.draw(&Circle::new((18, y), 4, PALETTE[0].filled()))?;
    top.draw(&Text::new(
        "front member (joined along the front)",
        (28, y - 7),
        text(12),
    ))?;
    top.draw(&Circle::new(
        (290, y),
        4,
        RGBColor(150, 150, 150).stroke_width(1),
    ))?;
    top.draw(&Text::new(
        "dominated on these estimates",
        (300, y - 7),
        text(12),
    ))?;
    top.draw(&Circle::new((510, y), 8, PALETTE[3].stroke_width(2)))?;
    top.draw(&Text::new("recommended", (524, y - 7), text(12)))?;
    top.draw(&TriangleMarker::new(
        (640, y),
        6,
        BEST_PLANNED_COLOUR.filled(),
    ))?;
    top.draw(&Text::new(
        "best planned makespan (off the front)",
        (652, y - 7),
        text(12),
    ))?;
    for (k, label) in reference_labels.iter().enumerate() {
        let x = 900 + 240 * k as i32;
        let colour = REFERENCE_COLOURS[k % REFERENCE_COLOURS.len()];
        top.draw(&Cross::new((x, y), 5, colour.stroke_width(2)))?;
        top.draw(&Text::new(label.to_string(), (x + 12, y - 7), text(12)))?;
    }
    let cells = body.split_evenly((rows, COLUMNS));
    for (panel, area) in panels.iter().zip(cells.iter()) {
        front_panel(panel, area)?;
    }
    root.present()?;
    Ok(())
}

fn front_panel(panel: &FrontPanel, area: &DrawingArea<SVGBackend<'_>, Shift>) -> PlotResult<()> {
    let all: Vec<(f64, f64)> = panel
        .points
        .iter()
        .map(|p| (p.0, p.1))
        .chain(panel.best_planned)
        .chain(panel.references.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.08).max(lo.abs() * 0.002).max(1e-3);
        (lo - pad, hi + pad)
    };
    let (x0, x1) = span(&mut all.iter().map(|p| p.0));
    let (y0, y1) = span(&mut all.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 13))
        .margin(8)
        .x_label_area_size(22)
        .y_label_area_size(48)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_labels(4)
        .y_labels(4)
        .label_style(("sans-serif", 10))
        .x_label_formatter(&|v| tick(*v, x1 - x0))
        .y_label_formatter(&|v| tick(*v, y1 - y0))
        .draw()?;
    let line = front_line(&panel.points);
    let grey = RGBColor(150, 150, 150);
    chart.draw_series(
        panel
            .points
            .iter()
            .enumerate()
            .filter(|(i, _)| !line.contains(i))
            .map(|(_, p)| Circle::new((p.0, p.1), 3, grey.stroke_width(1))),
    )?;
    chart.draw_series(LineSeries::new(
        line.iter().map(|&i| (panel.points[i].0, panel.points[i].1)),
        PALETTE[0].stroke_width(2),
    ))?;
    chart.draw_series(line.iter().map(|&i| {
        Circle::new(
            (panel.points[i].0, panel.points[i].1),
            3,
            PALETTE[0].filled(),
        )
    }))?;
    chart.draw_series(
        panel
            .points
            .iter()
            .filter(|p| p.2)
            .map(|p| Circle::new((p.0, p.1), 7, PALETTE[3].stroke_width(2))),
    )?;
    chart.draw_series(
        panel
            .best_planned
            .iter()
            .map(|&p| TriangleMarker::new(p, 6, BEST_PLANNED_COLOUR.filled())),
    )?;
    for (k, r) in panel.references.iter().enumerate() {
        let colour = REFERENCE_COLOURS[k % REFERENCE_COLOURS.len()];
        chart.draw_series(std::iter::once(Cross::new(*r, 5, colour.stroke_width(2))))?;
    }
    Ok(())
}

/// A tick label with as many decimals as the axis' span needs (large values with thousands
/// in `k`).
fn tick(v: f64, span: f64) -> String {
    if span >= 20_000.0 {
        format!("{:.0}k", v / 1000.0)
    } else if span >= 10.0 {
        format!("{v:.0}")
    } else if span >= 0.1 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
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

/// One planned operation: runway row, start and end (x units), landing or take-off, and
/// the text written above it (flight and wake class; empty = none).
#[derive(Debug, Clone)]
pub struct Bar {
    pub runway: usize,
    pub start: f64,
    pub end: f64,
    pub arrival: bool,
    pub label: String,
}

/// Each runway's operations as bars: blue landings, orange take-offs, each bar's label
/// written upwards above it. `span` fixes the x range (else the bars' own).
pub fn gantt_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    runways: &[String],
    bars: &[Bar],
    span: Option<(f64, f64)>,
) -> PlotResult<()> {
    let t0 = bars.iter().map(|b| b.start).fold(f64::INFINITY, f64::min);
    let t1 = bars.iter().map(|b| b.end).fold(f64::NEG_INFINITY, f64::max);
    let (t0, t1) = match span {
        Some(s) => s,
        None if t0.is_finite() => (t0, t1.max(t0 + 1.0)),
        None => (0.0, 1.0),
    };
    let n = runways.len().max(1);
    let labelled = bars.iter().any(|b| !b.label.is_empty());
    let row = if labelled { 120 } else { 70 };
    let root = SVGBackend::new(path, (1100, 120 + row * n as u32)).into_drawing_area();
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
        .x_labels(13)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .x_desc(x_desc)
        .draw()?;
    // Labelled: the bar low in its row, the text above it.
    let (low, high) = if labelled { (0.08, 0.3) } else { (0.2, 0.8) };
    chart.draw_series(bars.iter().map(|b| {
        let colour = if b.arrival { PALETTE[0] } else { PALETTE[1] };
        let y = b.runway as f64;
        Rectangle::new([(b.start, y + low), (b.end, y + high)], colour.filled())
    }))?;
    let font = ("sans-serif", 10)
        .into_font()
        .transform(FontTransform::Rotate270)
        .color(&BLACK);
    chart.draw_series(bars.iter().filter(|b| !b.label.is_empty()).map(|b| {
        Text::new(
            b.label.clone(),
            (b.start, b.runway as f64 + high + 0.04),
            font.clone(),
        )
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

/// How the study's plots read its Pareto sets: which first objective the search ranked on
/// (`optimizer.throughput`) and how many replications re-scored each member.
#[derive(Debug, Clone, Copy)]
pub struct FrontEstimates {
    pub throughput: rosa_core::problems::runway::Throughput,
    pub replications: u64,
}

/// Writes every plot of the study into `dir` (created if missing); returns the files.
pub fn study_plots(
    study: &Study,
    estimates: FrontEstimates,
    dir: &Path,
) -> PlotResult<Vec<PathBuf>> {
    use rosa_core::problems::runway::Throughput;
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let pareto = dir.join("pareto.svg");
    // Drawn on the objectives the search ranked on, so its set is a front there.
    let throughput = estimates.throughput;
    let first = |p: &ParetoPoint| match throughput {
        Throughput::Makespan => p.makespan_s,
        Throughput::MeanDelay => p.mean_delay_s,
    };
    let x_desc = match throughput {
        Throughput::Makespan => "makespan, s",
        Throughput::MeanDelay => "mean delay, s",
    };
    let panels: Vec<FrontPanel> = study
        .methods
        .iter()
        .filter(|m| m.method == rosa_core::solve::Method::Sbo)
        .flat_map(|m| &m.windows)
        .map(|w| {
            FrontPanel::of_members(
                format!(
                    "window {} · {} flights · {} points",
                    w.index,
                    w.flights,
                    w.pareto.len()
                ),
                w.pareto
                    .iter()
                    .map(|p| (first(p), p.unfairness, p.recommended, p.on_front)),
                Vec::new(),
            )
        })
        .collect();
    front_panels(
        &pareto,
        &format!(
            "SbO Pareto set per window, scenario {} seed {}",
            study.params.scenario, study.params.seed
        ),
        &format!(
            "Each member's estimates: means over {} simulation replications on fresh streams (the search's final re-scoring).",
            estimates.replications
        ),
        (x_desc, UNFAIRNESS_AXIS),
        &[],
        &panels,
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
                label: bar_label(&study.day, s.flight),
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
            None,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// A Gantt bar's text: the flight (callsign, else id) and its wake class.
pub fn bar_label(instance: &rosa_core::model::Instance, flight: usize) -> String {
    let f = &instance.flights()[flight];
    format!(
        "{} {}",
        f.callsign.as_deref().unwrap_or(&f.id),
        instance.classes().name(f.wake_class)
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_front_line_joins_only_undominated_members_in_order() {
        // (1, 0.75) is dominated by (0, 0): the study's old plot joined it into the front.
        let points = [(1.0, 0.75, false), (0.0, 0.0, true), (0.5, 0.5, false)];
        assert_eq!(front_line(&points), vec![1]);
        let points = [
            (3.0, 1.0, false),
            (1.0, 3.0, true),
            (2.0, 2.0, false),
            (2.5, 2.5, false),
            (2.0, 2.0, false),
        ];
        // Sorted along the front; equal members both kept; (2.5, 2.5) left out.
        assert_eq!(front_line(&points), vec![1, 2, 4, 0]);
        assert!(front_line(&[]).is_empty());
    }

    #[test]
    fn the_best_planned_schedule_is_marked_apart_from_the_front() {
        // (0.5, 0.5) is off the front: not joined into the line, drawn as its own mark.
        let panel = FrontPanel::of_members(
            "window 0".into(),
            [
                (1.0, 0.0, true, true),
                (0.0, 1.0, false, true),
                (0.5, 0.5, false, false),
            ]
            .into_iter(),
            Vec::new(),
        );
        assert_eq!(panel.points, vec![(1.0, 0.0, true), (0.0, 1.0, false)]);
        assert_eq!(panel.best_planned, Some((0.5, 0.5)));
        let dir = tempfile::tempdir().unwrap();
        let draw = |panel: &FrontPanel, name: &str| {
            let path = dir.path().join(name);
            front_panels(
                &path,
                "t",
                "a",
                ("x", "y"),
                &[],
                std::slice::from_ref(panel),
            )
            .unwrap();
            let svg = std::fs::read_to_string(path).unwrap();
            svg.matches("#2CA02C").count()
        };
        let without = FrontPanel {
            best_planned: None,
            ..panel.clone()
        };
        // The legend's mark, and the panel's only where the set has the point.
        assert_eq!(draw(&without, "without.svg"), 1);
        assert_eq!(draw(&panel, "with.svg"), 2);
    }

    #[test]
    fn ticks_carry_the_decimals_their_axis_needs() {
        assert_eq!(tick(125_000.0, 60_000.0), "125k");
        assert_eq!(tick(1034.4, 120.0), "1034");
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(0.0012, 0.002), "0.0012");
    }
}
