//! The maps of a sweep: per task and algorithm, the score (IQM over the map's seeds) and the mean per-update
//! KL(old‖new) of every point, as a grid of cells over the first two keys (a categorical heat map with each cell's
//! value written in it), or as a line over the one key when only one varies. The references' levels on the same
//! seeds are marked: on a heat map, a cell that reaches a reference names it, and the colour bar carries a line at
//! each reference's level; on a line plot, each reference is a dashed horizontal line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{CellSummary, Row, SweepSpec};
use crate::ReportError;
use crate::error::DrawError;
use crate::figures::{
    self, ColourScale, Figure, Formats, LegendEntry, LegendMark, algo_colour, caption_size,
    draw_gradient, plot_err, tick_label, with_legend_below,
};

/// Which quantity a map shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    /// The IQM of the evaluation means.
    Return,
    /// The mean per-update KL(old‖new).
    Kl,
}

impl Quantity {
    fn of(self, cell: &CellSummary) -> Option<f64> {
        match self {
            Quantity::Return => cell.score(),
            Quantity::Kl => cell.kl,
        }
    }

    fn file_part(self) -> &'static str {
        match self {
            Quantity::Return => "return",
            Quantity::Kl => "kl",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Quantity::Return => "IQM of the evaluation return",
            Quantity::Kl => "mean KL(old‖new) per update",
        }
    }

    /// Whether a point "reaches" a reference: a return at least as high, a KL at most as large.
    fn reaches(self, value: f64, reference: f64) -> bool {
        match self {
            Quantity::Return => value >= reference,
            Quantity::Kl => value <= reference,
        }
    }

    fn format(self, v: f64) -> String {
        match self {
            Quantity::Return => format!("{v:.0}"),
            Quantity::Kl => format!("{v:.1e}"),
        }
    }
}

/// A reference's level on a map: its name, value and colour.
#[derive(Debug, Clone)]
struct Level {
    name: String,
    value: f64,
    colour: RGBColor,
}

/// A categorical heat map: `cells[y][x]` over the values of two keys.
#[derive(Debug, Clone)]
struct CellMap {
    title: String,
    x_label: String,
    y_label: String,
    x_values: Vec<String>,
    y_values: Vec<String>,
    cells: Vec<Vec<Option<f64>>>,
    scale: ColourScale,
    quantity: Quantity,
    levels: Vec<Level>,
}

fn centred(size: u32) -> TextStyle<'static> {
    TextStyle::from(("sans-serif", size).into_font()).pos(Pos::new(HPos::Center, VPos::Center))
}

impl Figure for CellMap {
    fn size(&self) -> (u32, u32) {
        (900, 720)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (main, bar) = root.split_horizontally(740);
        let (nx, ny) = (self.x_values.len(), self.y_values.len());
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 19))
            .margin(12)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(plot_err)?;
        let x_values = self.x_values.clone();
        let y_values = self.y_values.clone();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_labels(nx * 2 + 1)
            .y_labels(ny * 2 + 1)
            .x_label_formatter(&move |v| category(&x_values, *v))
            .y_label_formatter(&move |v| category(&y_values, *v))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(plot_err)?;
        for (j, row) in self.cells.iter().enumerate() {
            for (i, value) in row.iter().enumerate() {
                let (x, y) = (i as f64, j as f64);
                let fill = value.map_or(RGBColor(235, 235, 235), |v| self.scale.colour(v));
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(plot_err)?;
                let Some(v) = value else {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            "not run".to_owned(),
                            (x + 0.5, y + 0.5),
                            centred(12),
                        )))
                        .map_err(plot_err)?;
                    continue;
                };
                // Light text on the dark end of viridis, dark text on the light end.
                let (lo, hi) = self.scale.axis();
                let t = (self.scale.forward(*v) - lo) / (hi - lo);
                let ink = if t < 0.55 { WHITE } else { BLACK };
                chart
                    .draw_series(std::iter::once(Text::new(
                        self.quantity.format(*v),
                        (x + 0.5, y + 0.58),
                        centred(15).color(&ink),
                    )))
                    .map_err(plot_err)?;
                let reached: Vec<&str> = self
                    .levels
                    .iter()
                    .filter(|l| self.quantity.reaches(*v, l.value))
                    .map(|l| l.name.as_str())
                    .collect();
                if !reached.is_empty() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("≥ {}", reached.join(", ")),
                            (x + 0.5, y + 0.3),
                            centred(11).color(&ink),
                        )))
                        .map_err(plot_err)?;
                }
            }
        }
        self.draw_colour_bar(&bar)
    }
}

impl CellMap {
    /// The colour bar beside the map, with its ticks and the references' levels as coloured strokes.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawError> {
        let (lo, hi) = self.scale.axis();
        let mut legend = ChartBuilder::on(bar)
            .margin_top(50)
            .margin_bottom(67)
            .margin_right(4)
            .caption(self.quantity.file_part(), ("sans-serif", 14))
            .build_cartesian_2d(0.0..2.6, lo..hi)
            .map_err(plot_err)?;
        draw_gradient(&mut legend, &self.scale, lo, hi)?;
        let left =
            TextStyle::from(("sans-serif", 12).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        for value in self.scale.ticks() {
            let y = self.scale.forward(value);
            legend
                .draw_series([PathElement::new(
                    vec![(1.0, y), (1.2, y)],
                    BLACK.stroke_width(1),
                )])
                .map_err(plot_err)?;
            legend
                .draw_series(std::iter::once(Text::new(
                    tick_label(value),
                    (1.3, y),
                    left.clone(),
                )))
                .map_err(plot_err)?;
        }
        for level in &self.levels {
            let y = self.scale.forward(level.value).clamp(lo, hi);
            legend
                .draw_series([PathElement::new(
                    vec![(0.0, y), (1.0, y)],
                    level.colour.stroke_width(3),
                )])
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

/// The value label of the category whose cell `v` is the centre of (`i + 0.5`), or nothing between centres.
fn category(values: &[String], v: f64) -> String {
    let centre = v - 0.5;
    let i = centre.round();
    if (centre - i).abs() > 1e-6 || i < 0.0 {
        return String::new();
    }
    values.get(i as usize).cloned().unwrap_or_default()
}

/// A line over the one key: each point's value with its IQM interval, and the references' levels.
#[derive(Debug, Clone)]
struct KeyLine {
    title: String,
    x_label: String,
    x_values: Vec<String>,
    /// `(value, low, high)` per x, when run.
    points: Vec<Option<(f64, f64, f64)>>,
    quantity: Quantity,
    colour: RGBColor,
    levels: Vec<Level>,
}

impl Figure for KeyLine {
    fn size(&self) -> (u32, u32) {
        (900, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let log = self.quantity == Quantity::Kl;
        let forward = |v: f64| if log { v.max(1e-12).log10() } else { v };
        let (lo, hi) = self.y_range(forward);
        let n = self.x_values.len();
        // The legend goes below the chart, where it cannot cover a reference's level or the line.
        let entries: Vec<LegendEntry> = self
            .levels
            .iter()
            .map(|level| LegendEntry {
                name: format!("{} ({})", level.name, self.quantity.format(level.value)),
                colour: level.colour,
                mark: LegendMark::Dashed,
            })
            .chain(std::iter::once(LegendEntry {
                name: "this algorithm at each value".to_owned(),
                colour: self.colour,
                mark: LegendMark::Line,
            }))
            .collect();
        let area = with_legend_below(root, &entries)?;
        let mut chart = ChartBuilder::on(&area)
            .caption(
                &self.title,
                ("sans-serif", caption_size(root, &self.title, 19)),
            )
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..n as f64, lo..hi)
            .map_err(plot_err)?;
        let x_values = self.x_values.clone();
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(if log {
                "log10 mean KL(old‖new) per update"
            } else {
                self.quantity.label()
            })
            .x_labels(n * 2 + 1)
            .x_label_formatter(&move |v| category(&x_values, *v))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(plot_err)?;
        for level in &self.levels {
            let colour = level.colour;
            let y = forward(level.value);
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, y), (n as f64, y)],
                    8,
                    5,
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?;
        }
        self.draw_points(&mut chart, forward)
    }
}

impl KeyLine {
    /// The y axis's range (on the forward scale): every point, interval end and level, with 8 % room at each end.
    fn y_range(&self, forward: impl Fn(f64) -> f64) -> (f64, f64) {
        let mut values: Vec<f64> = self
            .points
            .iter()
            .flatten()
            .flat_map(|&(v, a, b)| [v, a, b])
            .chain(self.levels.iter().map(|l| l.value))
            .map(forward)
            .filter(|v| v.is_finite())
            .collect();
        values.sort_by(f64::total_cmp);
        match (values.first(), values.last()) {
            (Some(&a), Some(&b)) if b > a => (a - 0.08 * (b - a), b + 0.08 * (b - a)),
            (Some(&a), _) => (a - 1.0, a + 1.0),
            _ => (0.0, 1.0),
        }
    }

    /// This algorithm's line through the values it has, each point with its interval as an error bar.
    fn draw_points<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        forward: impl Fn(f64) -> f64,
    ) -> Result<(), DrawError> {
        let placed: Vec<(f64, (f64, f64, f64))> = self
            .points
            .iter()
            .enumerate()
            .filter_map(|(i, p)| p.map(|p| (i as f64 + 0.5, p)))
            .collect();
        let colour = self.colour;
        chart
            .draw_series(LineSeries::new(
                placed.iter().map(|&(x, (v, _, _))| (x, forward(v))),
                colour.stroke_width(2),
            ))
            .map_err(plot_err)?;
        for &(x, (v, a, b)) in &placed {
            chart
                .draw_series([
                    PathElement::new(
                        vec![(x, forward(a)), (x, forward(b))],
                        colour.stroke_width(1),
                    ),
                    PathElement::new(
                        vec![(x - 0.05, forward(a)), (x + 0.05, forward(a))],
                        colour.stroke_width(1),
                    ),
                    PathElement::new(
                        vec![(x - 0.05, forward(b)), (x + 0.05, forward(b))],
                        colour.stroke_width(1),
                    ),
                ])
                .map_err(plot_err)?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, forward(v)),
                    4,
                    colour.filled(),
                )))
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

/// The colour scale of a map: linear for returns, log for KL (which spans decades across a sweep).
fn scale_for(quantity: Quantity, values: &[f64], levels: &[Level]) -> ColourScale {
    let all: Vec<f64> = values
        .iter()
        .copied()
        .chain(levels.iter().map(|l| l.value))
        .filter(|v| v.is_finite())
        .collect();
    let min = all.iter().copied().fold(f64::INFINITY, f64::min);
    let max = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    match quantity {
        Quantity::Return if min.is_finite() => ColourScale::Linear { min, max },
        Quantity::Return => ColourScale::Linear { min: 0.0, max: 1.0 },
        Quantity::Kl => {
            let positive = all
                .iter()
                .copied()
                .filter(|v| *v > 0.0)
                .fold(f64::INFINITY, f64::min);
            if positive.is_finite() {
                ColourScale::Log {
                    min: positive,
                    max: max.max(positive),
                }
            } else {
                ColourScale::Log {
                    min: 1e-4,
                    max: 1.0,
                }
            }
        }
    }
}

/// Draws every map of the sweep into `out`: per task and algorithm, the return and the KL, as a heat map over the
/// first two keys or a line over the first. Returns each figure's caption and path.
pub fn draw_all(
    spec: &SweepSpec,
    rows: &[Row],
    references: &BTreeMap<(String, String), CellSummary>,
    out: &Path,
) -> Result<Vec<(String, PathBuf)>, ReportError> {
    let mut drawn = Vec::new();
    if spec.keys.is_empty() || spec.points.is_empty() {
        return Ok(drawn);
    }
    let xs = distinct_values(spec, 0);
    let ys = if spec.keys.len() >= 2 {
        distinct_values(spec, 1)
    } else {
        Vec::new()
    };
    for task in &spec.tasks {
        for algo in &spec.algos {
            let cells: Vec<&Row> = rows
                .iter()
                .filter(|r| &r.task == task && &r.algo == algo)
                .collect();
            if cells.iter().all(|r| r.cell.seeds.is_empty()) {
                continue;
            }
            for quantity in [Quantity::Return, Quantity::Kl] {
                let levels = reference_levels(spec, references, task, quantity);
                let title = figure_title(spec, task, algo, quantity, &levels);
                let stem = out.join(format!("sweep_{task}_{algo}_{}", quantity.file_part()));
                let saved = if ys.is_empty() {
                    let line = KeyLine {
                        title: title.clone(),
                        x_label: spec.keys[0].clone(),
                        x_values: xs.clone(),
                        points: line_points(spec, &cells, &xs, quantity),
                        quantity,
                        colour: algo_colour(algo),
                        levels,
                    };
                    figures::save(&line, &stem, Formats::Png)?
                } else {
                    let values: Vec<f64> =
                        cells.iter().filter_map(|r| quantity.of(&r.cell)).collect();
                    let map = CellMap {
                        title: title.clone(),
                        x_label: spec.keys[0].clone(),
                        y_label: spec.keys[1].clone(),
                        x_values: xs.clone(),
                        y_values: ys.clone(),
                        cells: map_cells(spec, &cells, &xs, &ys, quantity),
                        scale: scale_for(quantity, &values, &levels),
                        quantity,
                        levels,
                    };
                    figures::save(&map, &stem, Formats::Png)?
                };
                drawn.push((title, saved.png));
            }
        }
    }
    Ok(drawn)
}

/// The distinct values of key `k` over the sweep's points, in the product's order.
fn distinct_values(spec: &SweepSpec, k: usize) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    for point in &spec.points {
        if let Some(v) = point.values.get(k)
            && !seen.contains(v)
        {
            seen.push(v.clone());
        }
    }
    seen
}

/// The references' levels of `quantity` on `task`, as the figures mark them.
fn reference_levels(
    spec: &SweepSpec,
    references: &BTreeMap<(String, String), CellSummary>,
    task: &str,
    quantity: Quantity,
) -> Vec<Level> {
    spec.references
        .iter()
        .filter_map(|reference| {
            let cell = references.get(&(task.to_owned(), reference.clone()))?;
            Some(Level {
                name: reference.clone(),
                value: quantity.of(cell)?,
                colour: algo_colour(reference),
            })
        })
        .collect()
}

/// A figure's title: the cell, the quantity, the map's seeds and the references' marked levels.
fn figure_title(
    spec: &SweepSpec,
    task: &str,
    algo: &str,
    quantity: Quantity,
    levels: &[Level],
) -> String {
    let seeds = spec
        .seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ");
    let marks = levels
        .iter()
        .map(|l| format!("{} {}", l.name, quantity.format(l.value)))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "{task} {algo}: {} over seeds {seeds}{}",
        match quantity {
            Quantity::Return => "IQM return",
            Quantity::Kl => "KL(old‖new) per update",
        },
        if marks.is_empty() {
            String::new()
        } else {
            format!(" (marked: {marks})")
        }
    )
}

/// A one-key sweep's points: (value, interval low, interval high) per value of the key, the IQM's interval for
/// returns; `None` where the point has no finished run.
fn line_points(
    spec: &SweepSpec,
    cells: &[&Row],
    xs: &[String],
    quantity: Quantity,
) -> Vec<Option<(f64, f64, f64)>> {
    xs.iter()
        .map(|x| {
            let row = cells
                .iter()
                .find(|r| spec.points[r.point].values[0] == *x)?;
            let v = quantity.of(&row.cell)?;
            Some(match (quantity, &row.cell.iqm) {
                (Quantity::Return, Some(i)) => (v, i.lower, i.upper),
                _ => (v, v, v),
            })
        })
        .collect()
}

/// A two-key sweep's cells, row by row of the second key's values; `None` where the point has no finished run.
fn map_cells(
    spec: &SweepSpec,
    cells: &[&Row],
    xs: &[String],
    ys: &[String],
    quantity: Quantity,
) -> Vec<Vec<Option<f64>>> {
    ys.iter()
        .map(|y| {
            xs.iter()
                .map(|x| {
                    let row = cells.iter().find(|r| {
                        let v = &spec.points[r.point].values;
                        v[0] == *x && v[1] == *y
                    })?;
                    quantity.of(&row.cell)
                })
                .collect()
        })
        .collect()
}

/// The per-output change δ, in units of the kernel width σ, at which the exact Gaussian term gives the recorded
/// output-space CIM² `c` (`cim2_outputs`, which every run measures with its own `cim.kernel` and `cim.sigma`, here
/// the Gaussian): c = κ₀(1 − exp(−δ²/(2σ²))) with κ₀ = 1/(√(2π)σ), so δ/σ = √(−2 ln(1 − c/κ₀)). It is one
/// summary of the batch's changes (the δ at which a batch of equal changes would give the same CIM²), not any one
/// output's. `None` where c ≥ κ₀: the kernel is saturated and δ/σ is beyond what CIM² can tell.
pub fn effective_delta_over_sigma(cim2_outputs: f64, sigma: f64) -> Option<f64> {
    let kappa0 = 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * sigma);
    let share = cim2_outputs / kappa0;
    (sigma > 0.0 && (0.0..1.0).contains(&share)).then(|| (-2.0 * (-share).ln_1p()).sqrt())
}

/// The spread of a run set's effective δ/σ (over every bin of every run): its 10 %, 50 % and 90 % quantiles and the
/// share of bins whose kernel was saturated.
#[derive(Debug, Clone, PartialEq)]
pub struct DeltaSpread {
    /// What the row shows, e.g. `ppo-cim σ = 0.3`.
    pub label: String,
    /// The 10 %, 50 % and 90 % quantiles of δ/σ over the unsaturated bins.
    pub quantiles: Option<[f64; 3]>,
    /// Bins whose CIM² was at or above κ₀ (saturated), and all bins.
    pub saturated: (usize, usize),
}

/// A penalty form: its legend, its colour, and the penalty / κ(0) at δ/σ.
type Shape = (&'static str, RGBColor, fn(f64) -> f64);

/// The effective δ/σ of one algorithm and kernel width: the values, the saturated bins, all bins.
#[derive(Debug, Default)]
struct Pooled {
    values: Vec<f64>,
    saturated: usize,
    total: usize,
}

/// One figure of the three penalty shapes against δ/σ with the runs' effective δ/σ below them.
#[derive(Debug, Clone)]
struct PenaltyShapes {
    rows: Vec<DeltaSpread>,
}

const SHAPES_X: (f64, f64) = (1e-3, 10.0);

/// The left label area of both panels, so that their δ/σ axes line up.
const SHAPES_LEFT: u32 = 170;

impl Figure for PenaltyShapes {
    fn size(&self) -> (u32, u32) {
        (960, 460 + 26 * self.rows.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (top, bottom) = root.split_vertically(430);
        self.draw_shapes(&top)?;
        self.draw_spreads(&bottom)
    }
}

impl PenaltyShapes {
    /// The exact Gaussian term and its Taylor forms, each divided by κ₀: 1 − e^(−x²/2), x²/2, x²/2 − x⁴/8.
    fn draw_shapes<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawError> {
        let mut chart = ChartBuilder::on(area)
            .caption(
                "Per-output penalty (κ(0) − κ(δ²))/κ(0) of each kernel form, against δ/σ",
                ("sans-serif", 18),
            )
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(SHAPES_LEFT)
            .build_cartesian_2d((SHAPES_X.0..SHAPES_X.1).log_scale(), -1.0..2.5)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("δ / σ (log scale)")
            .y_desc("penalty / κ(0)")
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(plot_err)?;
        let xs: Vec<f64> = (0..=400)
            .map(|i| SHAPES_X.0 * (SHAPES_X.1 / SHAPES_X.0).powf(f64::from(i) / 400.0))
            .collect();
        let shapes: [Shape; 3] = [
            (
                "exact Gaussian (PPO-CIM): bounded by κ(0)",
                algo_colour("ppo-cim"),
                |x| -(-x * x / 2.0).exp_m1(),
            ),
            (
                "first order (PPO-CIM-1): x²/2",
                algo_colour("ppo-cim-1"),
                |x| x * x / 2.0,
            ),
            (
                "second order (PPO-CIM-2): x²/2 − x⁴/8",
                algo_colour("ppo-cim-2"),
                |x| x * x / 2.0 - x.powi(4) / 8.0,
            ),
        ];
        for (name, colour, f) in shapes {
            chart
                .draw_series(LineSeries::new(
                    xs.iter()
                        .map(|&x| (x, f(x)))
                        .filter(|(_, y)| (-1.0..=2.5).contains(y)),
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        for (x, text) in [
            (2f64.sqrt(), "√2: CIM-2 pushes away"),
            (2.0, "2: CIM-2 is a bonus"),
        ] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x, -1.0), (x, 2.5)],
                    5,
                    4,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(plot_err)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    text.to_owned(),
                    (x * 1.05, if x < 1.9 { 2.2 } else { 1.9 }),
                    ("sans-serif", 12),
                )))
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }

    /// One row per run set: the 10–90 % range of its effective δ/σ with the median marked, and its saturated share.
    fn draw_spreads<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawError> {
        let n = self.rows.len().max(1);
        let mut chart = ChartBuilder::on(area)
            .margin_left(14)
            .margin_right(14)
            .margin_bottom(10)
            .x_label_area_size(20)
            .y_label_area_size(SHAPES_LEFT)
            .build_cartesian_2d((SHAPES_X.0..SHAPES_X.1).log_scale(), 0.0..n as f64)
            .map_err(plot_err)?;
        let labels: Vec<String> = self.rows.iter().map(|r| r.label.clone()).collect();
        chart
            .configure_mesh()
            .disable_mesh()
            .y_labels(2 * n + 1)
            .y_label_formatter(&move |v| {
                let i = (v - 0.5).round();
                if (v - 0.5 - i).abs() > 1e-6 || i < 0.0 {
                    return String::new();
                }
                labels
                    .get(labels.len().saturating_sub(1 + i as usize))
                    .cloned()
                    .unwrap_or_default()
            })
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(plot_err)?;
        for (k, row) in self.rows.iter().enumerate() {
            let y = (n - 1 - k) as f64 + 0.5;
            let colour = algo_colour(row.label.split_whitespace().next().unwrap_or(""));
            if let Some([lo, mid, hi]) = row.quantiles {
                let clamp = |v: f64| v.clamp(SHAPES_X.0, SHAPES_X.1);
                chart
                    .draw_series([PathElement::new(
                        vec![(clamp(lo), y), (clamp(hi), y)],
                        colour.stroke_width(3),
                    )])
                    .map_err(plot_err)?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (clamp(mid), y),
                        4,
                        colour.filled(),
                    )))
                    .map_err(plot_err)?;
            }
            if row.saturated.0 > 0 {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{} of {} bins saturated", row.saturated.0, row.saturated.1),
                        (SHAPES_X.1 * 0.12, y),
                        TextStyle::from(("sans-serif", 11).into_font())
                            .pos(Pos::new(HPos::Left, VPos::Center)),
                    )))
                    .map_err(plot_err)?;
            }
        }
        Ok(())
    }
}

/// The effective δ/σ of the map's runs, one row per algorithm and kernel width (pooled over the other keys and the
/// seeds), for the points whose kernel is the Gaussian.
pub fn delta_spreads(spec: &SweepSpec, runs: &[&crate::load::Run]) -> Vec<DeltaSpread> {
    // Keyed by σ's bits, which order as the numbers do for the positive σ a config allows (0.1, 0.3, 1, 3, 10, not
    // the text order 0.1, 0.3, 1, 10, 3); the text is kept for the label.
    let mut groups: BTreeMap<(usize, String, u64), (String, Pooled)> = BTreeMap::new();
    for run in runs {
        if run.config.get("cim.kernel").map(|k| k.trim_matches('"')) != Some("gaussian") {
            continue;
        }
        let Some(sigma_text) = run.config.get("cim.sigma") else {
            continue;
        };
        let Ok(sigma) = sigma_text.parse::<f64>() else {
            continue;
        };
        let Some(column) = run
            .binned
            .metrics
            .as_ref()
            .and_then(|m| m.columns.get("cim2_outputs"))
        else {
            continue;
        };
        let algo_index = spec
            .algos
            .iter()
            .position(|a| *a == run.key.algo)
            .unwrap_or(usize::MAX);
        let (_, entry) = groups
            .entry((algo_index, run.key.algo.clone(), sigma.to_bits()))
            .or_insert_with(|| (sigma_text.clone(), Pooled::default()));
        for c in column.mean.iter().flatten() {
            entry.total += 1;
            match effective_delta_over_sigma(*c, sigma) {
                Some(d) => entry.values.push(d),
                None => entry.saturated += 1,
            }
        }
    }
    groups
        .into_iter()
        .map(|((_, algo, _), (sigma, pooled))| {
            let Pooled {
                mut values,
                saturated,
                total,
            } = pooled;
            values.sort_by(f64::total_cmp);
            let q = |p: f64| values[((values.len() - 1) as f64 * p).round() as usize];
            DeltaSpread {
                label: format!("{algo} σ = {sigma}"),
                quantiles: (!values.is_empty()).then(|| [q(0.1), q(0.5), q(0.9)]),
                saturated: (saturated, total),
            }
        })
        .collect()
}

/// Draws `sweep_penalty.png` into `out` when any run has a Gaussian-kernel CIM² to read.
pub fn draw_penalty(
    rows: Vec<DeltaSpread>,
    out: &Path,
) -> Result<Option<(String, PathBuf)>, ReportError> {
    if rows.is_empty() {
        return Ok(None);
    }
    let saved = figures::save(
        &PenaltyShapes { rows },
        &out.join("sweep_penalty"),
        Formats::Png,
    )?;
    Ok(Some((
        "Each kernel form's penalty against δ/σ, and the effective δ/σ the map's runs took (10–90 % of their \
         training's bins, median marked)"
            .to_owned(),
        saved.png,
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// δ/σ inverts the exact Gaussian term: at δ = σ the share is 1 − e^(−1/2) (tolerance 1e-12); at or past κ₀
    /// (saturated) there is no δ; zero CIM² is zero change.
    #[test]
    fn the_effective_change_inverts_the_gaussian_term() {
        for sigma in [0.1, 1.0, 10.0] {
            let kappa0 = 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * sigma);
            let c = kappa0 * -(-0.5f64).exp_m1();
            let d = effective_delta_over_sigma(c, sigma).unwrap();
            assert!((d - 1.0).abs() < 1e-12, "{sigma}: {d}");
            assert_eq!(effective_delta_over_sigma(kappa0, sigma), None);
            assert_eq!(effective_delta_over_sigma(0.0, sigma), Some(0.0));
        }
        assert_eq!(effective_delta_over_sigma(0.1, 0.0), None);
    }
}
