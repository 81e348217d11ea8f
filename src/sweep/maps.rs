//! Design-space maps from a result directory: a heat map (PNG and SVG) of one output
//! over two axes with the other axes reduced by max/mean/min, or a line plot over
//! one axis (max, mean and min over the others). Axes with many distinct values
//! (Latin hypercubes) are binned.

use super::spec::lookup;
use super::SweepError;
use crate::plot::{register_font, write_figure, Panel, Series};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Default output of the maps: the largest dynamic coefficient over the gauges.
pub const DEFAULT_OUTPUT: &str = "dynamic_coefficient_max";

/// Axes with more distinct values than this are binned into [`BINS`] intervals.
const MAX_DISTINCT: usize = 60;
/// Bins of a binned axis.
const BINS: usize = 20;

/// How the cases falling on one cell combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduce {
    /// Largest value.
    Max,
    /// Mean.
    Mean,
    /// Smallest value.
    Min,
}

impl std::str::FromStr for Reduce {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, SweepError> {
        match s {
            "max" => Ok(Reduce::Max),
            "mean" => Ok(Reduce::Mean),
            "min" => Ok(Reduce::Min),
            other => Err(SweepError::Request {
                key: "--reduce".into(),
                value: other.into(),
                problem: "choose max, mean or min".into(),
            }),
        }
    }
}

impl Reduce {
    fn name(self) -> &'static str {
        match self {
            Reduce::Max => "max",
            Reduce::Mean => "mean",
            Reduce::Min => "min",
        }
    }

    fn apply(self, v: &[f64]) -> f64 {
        if v.is_empty() {
            return f64::NAN;
        }
        match self {
            Reduce::Max => v.iter().copied().fold(f64::MIN, f64::max),
            Reduce::Min => v.iter().copied().fold(f64::MAX, f64::min),
            Reduce::Mean => v.iter().sum::<f64>() / v.len() as f64,
        }
    }
}

/// What to draw.
#[derive(Debug, Clone)]
pub struct MapRequest {
    /// x axis: a swept config path, or a unique suffix of one (`bearing_spacing_mm`).
    pub x: String,
    /// y axis (heat map); none: a line plot over x.
    pub y: Option<String>,
    /// Output key: a dotted path in the records' `outputs` (`dte_rms_um`, `bearings.0.temperature_c`).
    pub output: String,
    /// How the other axes are reduced.
    pub reduce: Reduce,
}

/// What was drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSummary {
    /// The PNG and SVG written.
    pub files: Vec<PathBuf>,
    /// Cases with a finite value of the output.
    pub cases_used: usize,
    /// Cells (heat map) or points (line plot).
    pub cells: (usize, usize),
    /// Range of the plotted values.
    pub range: (f64, f64),
}

/// Finds the swept path that `name` means (exact, or unique dotted suffix).
pub fn resolve_axis(paths: &[String], key: &str, name: &str) -> Result<usize, SweepError> {
    if let Some(i) = paths.iter().position(|p| p == name) {
        return Ok(i);
    }
    let hits: Vec<usize> = (0..paths.len())
        .filter(|&i| paths[i].ends_with(&format!(".{name}")))
        .collect();
    match hits.as_slice() {
        [i] => Ok(*i),
        [] => Err(SweepError::Request {
            key: key.into(),
            value: name.into(),
            problem: format!("not a swept axis; the axes are: {}", paths.join(", ")),
        }),
        _ => Err(SweepError::Request {
            key: key.into(),
            value: name.into(),
            problem: format!(
                "matches several axes: {}",
                hits.iter().map(|&i| paths[i].as_str()).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}

/// Cell edges and the cell of each value along one axis.
struct Binning {
    edges: Vec<f64>,
    centres: Vec<f64>,
}

impl Binning {
    fn new(values: &[f64]) -> Binning {
        let mut d: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        d.sort_by(f64::total_cmp);
        d.dedup();
        if d.is_empty() {
            d.push(0.0);
        }
        if d.len() > MAX_DISTINCT {
            let (a, b) = (d[0], d[d.len() - 1]);
            let edges: Vec<f64> = (0..=BINS).map(|i| a + (b - a) * i as f64 / BINS as f64).collect();
            let centres = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
            return Binning { edges, centres };
        }
        let mut edges = Vec::with_capacity(d.len() + 1);
        let half = if d.len() > 1 {
            0.5 * (d[1] - d[0])
        } else {
            0.5 * d[0].abs().max(1.0)
        };
        edges.push(d[0] - half);
        for w in d.windows(2) {
            edges.push(0.5 * (w[0] + w[1]));
        }
        let last_half = if d.len() > 1 {
            0.5 * (d[d.len() - 1] - d[d.len() - 2])
        } else {
            half
        };
        edges.push(d[d.len() - 1] + last_half);
        Binning { edges, centres: d }
    }

    fn cell(&self, x: f64) -> usize {
        let n = self.centres.len();
        let i = self.edges.partition_point(|&e| e <= x);
        i.saturating_sub(1).min(n - 1)
    }
}

/// Viridis-like colour for t in [0, 1].
fn colour(t: f64) -> RGBColor {
    crate::plot::viridis(t)
}

/// Draws the map (or line plot) of `req` from the results in `dir` to `out_stem`.png/.svg.
pub fn plot(dir: &Path, req: &MapRequest, out_stem: &Path) -> Result<MapSummary, SweepError> {
    let m = super::runner::Manifest::read(dir)?;
    let sweep = m.sweep(dir)?;
    let paths = sweep.paths.clone();
    let ix = resolve_axis(&paths, "--x", &req.x)?;
    let iy = match &req.y {
        Some(y) => {
            let iy = resolve_axis(&paths, "--y", y)?;
            if iy == ix {
                return Err(SweepError::Request {
                    key: "--y".into(),
                    value: y.clone(),
                    problem: "is the same axis as --x".into(),
                });
            }
            Some(iy)
        }
        None => None,
    };
    let Scanned {
        pts,
        known,
        with_outputs,
        n_in_dir,
        n_failed,
    } = scan_points(dir, &sweep, (ix, iy), &req.output)?;
    if !known {
        let mut keys = Vec::new();
        if let Some(l) = &with_outputs {
            keys = super::export::flatten_numbers(&l["outputs"])
                .into_iter()
                .map(|(k, _)| k)
                .filter(|k| !k.contains(".1"))
                .take(40)
                .collect();
        }
        return Err(SweepError::Request {
            key: "--output".into(),
            value: req.output.clone(),
            problem: if keys.is_empty() {
                "no case has outputs yet".into()
            } else {
                format!("not an output key; some are: {}", keys.join(", "))
            },
        });
    }
    if pts.is_empty() {
        return Err(SweepError::Request {
            key: "--output".into(),
            value: req.output.clone(),
            problem: "no successful case has a finite value of it".into(),
        });
    }
    if let Some(parent) = out_stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| SweepError::io(parent, e))?;
    }
    let caption = map_caption(&m, n_in_dir, n_failed, pts.len());
    let bx = Binning::new(&pts.iter().map(|p| p.0).collect::<Vec<_>>());
    let title = format!(
        "{}: {} ({} over the other axes)",
        m.spec.name,
        req.output,
        req.reduce.name()
    );
    let png = out_stem.with_extension("png");
    let svg = out_stem.with_extension("svg");
    let Some(iy) = iy else {
        return line_plot(out_stem, &m, req, &sweep.axis_label(ix), bx, &pts, &caption);
    };
    let by = Binning::new(&pts.iter().map(|p| p.1).collect::<Vec<_>>());
    let (nx, ny) = (bx.centres.len(), by.centres.len());
    let mut cells = vec![Vec::new(); nx * ny];
    for &(x, y, v) in &pts {
        cells[by.cell(y) * nx + bx.cell(x)].push(v);
    }
    let grid: Vec<f64> = cells.iter().map(|c| req.reduce.apply(c)).collect();
    let fin: Vec<f64> = grid.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = fin.iter().copied().fold(f64::MAX, f64::min);
    let hi = fin.iter().copied().fold(f64::MIN, f64::max);
    let map = Heat {
        title,
        x_label: sweep.axis_label(ix),
        y_label: sweep.axis_label(iy),
        value_label: req.output.clone(),
        bx,
        by,
        grid,
        lo,
        hi,
        caption,
    };
    register_font().map_err(|e| SweepError::dir(out_stem, e))?;
    let size = (1100, 800);
    map.draw(BitMapBackend::new(&png, size).into_drawing_area())
        .map_err(|e| SweepError::dir(&png, e))?;
    map.draw(SVGBackend::new(&svg, size).into_drawing_area())
        .map_err(|e| SweepError::dir(&svg, e))?;
    Ok(MapSummary {
        files: vec![png, svg],
        cases_used: pts.len(),
        cells: (nx, ny),
        range: (lo, hi),
    })
}

/// What one pass over a result directory's records gives a plot.
struct Scanned {
    /// (x, y, value) of the ok cases with a finite output (y = 0 for a line plot).
    pts: Vec<(f64, f64, f64)>,
    /// Whether any case has the output key at all.
    known: bool,
    /// The first record with outputs (to list the keys there are).
    with_outputs: Option<Value>,
    /// Distinct cases in the directory.
    n_in_dir: usize,
    /// Of them, failed.
    n_failed: usize,
}

/// Scans the results of `dir` (the cases of `sweep`, its axes' coordinates)
/// for `output` at axes `ix` (and `iy`), each case once.
fn scan_points(
    dir: &Path,
    sweep: &super::Sweep,
    (ix, iy): (usize, Option<usize>),
    output: &str,
) -> Result<Scanned, SweepError> {
    // Streamed: memory holds these points (24 bytes per case), not the records.
    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
    let mut known = false;
    let mut seen = vec![false; sweep.count];
    let mut with_outputs: Option<Value> = None;
    let (mut n_in_dir, mut n_failed) = (0usize, 0usize);
    super::records::scan(&dir.join(super::runner::RESULTS), |line| {
        let l = &line.value;
        let i = l["index"].as_u64().unwrap_or(u64::MAX) as usize;
        if i >= seen.len() || std::mem::replace(&mut seen[i], true) {
            return Ok(());
        }
        n_in_dir += 1;
        if l["status"] != "ok" {
            n_failed += 1;
        }
        let out = lookup(&l["outputs"], output);
        if out.is_some() {
            known = true;
        }
        if with_outputs.is_none() && !l["outputs"].is_null() {
            with_outputs = Some(l.clone());
        }
        if l["status"] != "ok" {
            return Ok(());
        }
        let Some(v) = out.and_then(Value::as_f64).filter(|v| v.is_finite()) else {
            return Ok(());
        };
        let x = sweep.input_coordinate(ix, &l["inputs"][&sweep.paths[ix]]);
        let y = iy.map_or(0.0, |iy| sweep.input_coordinate(iy, &l["inputs"][&sweep.paths[iy]]));
        pts.push((x, y, v));
        Ok(())
    })?;
    Ok(Scanned {
        pts,
        known,
        with_outputs,
        n_in_dir,
        n_failed,
    })
}

/// The line plot of a one-axis request: max, mean and min of `req.output` over the
/// other axes in each cell of `bx`, against the axis `x_path`.
fn line_plot(
    out_stem: &Path,
    m: &super::runner::Manifest,
    req: &MapRequest,
    x_path: &str,
    bx: Binning,
    pts: &[(f64, f64, f64)],
    caption: &[String],
) -> Result<MapSummary, SweepError> {
    let png = out_stem.with_extension("png");
    let svg = out_stem.with_extension("svg");
    let n = bx.centres.len();
    let mut cells = vec![Vec::new(); n];
    for &(x, _, v) in pts {
        cells[bx.cell(x)].push(v);
    }
    let series = [Reduce::Max, Reduce::Mean, Reduce::Min]
        .iter()
        .map(|r| Series {
            label: r.name().into(),
            points: bx.centres.iter().zip(&cells).map(|(&x, c)| (x, r.apply(c))).collect(),
            ..Default::default()
        })
        .collect::<Vec<_>>();
    let vals: Vec<f64> = cells
        .iter()
        .map(|c| req.reduce.apply(c))
        .filter(|v| v.is_finite())
        .collect();
    let range = (
        vals.iter().copied().fold(f64::MAX, f64::min),
        vals.iter().copied().fold(f64::MIN, f64::max),
    );
    let panel = Panel {
        title: format!("{}: {} over the other axes", m.spec.name, req.output),
        x_label: x_path.to_string(),
        y_label: req.output.clone(),
        series,
        ..Default::default()
    };
    write_figure(out_stem, &[panel], 1, (1000, 650), caption).map_err(|e| SweepError::dir(out_stem, e))?;
    Ok(MapSummary {
        files: vec![png, svg],
        cases_used: pts.len(),
        cells: (n, 1),
        range,
    })
}

/// A heat map ready to draw.
struct Heat {
    title: String,
    x_label: String,
    y_label: String,
    value_label: String,
    bx: Binning,
    by: Binning,
    grid: Vec<f64>,
    lo: f64,
    hi: f64,
    caption: Vec<String>,
}

/// The caption of a map: which cases it holds (a shard's share, failed and null ones),
/// the spec, the backend.
fn map_caption(m: &super::Manifest, in_dir: usize, failed: usize, used: usize) -> Vec<String> {
    let shard = m.shard.map_or(String::new(), |s| {
        format!(
            " — shard {}/{}: this directory holds 1/{} of the spec's cases",
            s.index, s.count, s.count
        )
    });
    vec![
        format!(
            "{} of {} cases drawn ({} in this directory, {failed} failed, {} without a finite value){shard}",
            used,
            m.cases,
            in_dir,
            (in_dir - failed).saturating_sub(used)
        ),
        format!(
            "spec `{}` (hash {}), backend {}; grey cells: no data (no case, failed, or null)",
            m.spec.name, m.spec_hash, m.backend
        ),
    ]
}

impl Heat {
    fn t(&self, v: f64) -> f64 {
        if self.hi > self.lo {
            (v - self.lo) / (self.hi - self.lo)
        } else {
            0.5
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let root = crate::plot::split_caption(root, &self.caption)?;
        let (w, _) = root.dim_in_pixel();
        let (main, bar) = root.split_horizontally(w.saturating_sub(170));
        // Cells on index coordinates (one unit each), ticks labelled with the axis values.
        let nx = self.bx.centres.len();
        let ny = self.by.centres.len();
        let tick = |c: &[f64], v: f64| -> String {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < c.len() {
                short(c[i as usize])
            } else {
                String::new()
            }
        };
        let xt = |v: &f64| tick(&self.bx.centres, *v);
        let yt = |v: &f64| tick(&self.by.centres, *v);
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx.min(25) + 1)
            .y_labels(ny.min(25) + 1)
            .x_label_formatter(&xt)
            .y_label_formatter(&yt)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e)?;
        let mut rects = Vec::with_capacity(self.grid.len());
        let mut texts = Vec::new();
        for (k, &v) in self.grid.iter().enumerate() {
            let (i, j) = (k % nx, k / nx);
            let c = if v.is_finite() {
                colour(self.t(v)).filled()
            } else {
                RGBColor(200, 200, 200).filled()
            };
            let (x, y) = (i as f64, j as f64);
            rects.push(Rectangle::new([(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)], c));
            if nx <= 12 && ny <= 16 && v.is_finite() {
                let ink = if self.t(v) > 0.6 { BLACK } else { WHITE };
                texts.push(Text::new(
                    short(v),
                    (x, y),
                    ("sans-serif", 14)
                        .into_font()
                        .color(&ink)
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                ));
            }
        }
        chart.draw_series(rects).map_err(e)?;
        chart.draw_series(texts).map_err(e)?;
        // Colour bar.
        let (lo, hi) = if self.hi > self.lo {
            (self.lo, self.hi)
        } else {
            (self.lo - 0.5, self.lo + 0.5)
        };
        let layout = crate::plot::BarLayout {
            top: 50,
            bottom: 62,
            labels: 80,
        };
        crate::plot::colour_bar(&bar, &self.value_label, lo, hi, layout)?;
        // The no-data swatch under the colour bar, when some cell has no value.
        if self.grid.iter().any(|v| !v.is_finite()) {
            let (_, bh) = bar.dim_in_pixel();
            let y = bh as i32 - 40;
            bar.draw(&Rectangle::new(
                [(84, y), (104, y + 14)],
                RGBColor(200, 200, 200).filled(),
            ))
            .map_err(e)?;
            bar.draw(&Text::new("no data", (110, y), ("sans-serif", 13).into_font()))
                .map_err(e)?;
        }
        root.present().map_err(e)
    }
}

/// A number in at most 4 significant digits.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let t = format!("{v:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// `DIR/maps/<output>__<x>[__<y>]`: the default file stem of a map.
pub fn default_stem(dir: &Path, req: &MapRequest) -> PathBuf {
    let short = |s: &str| s.rsplit('.').next().unwrap_or(s).to_string();
    let mut name = format!("{}__{}", req.output.replace('.', "_"), short(&req.x));
    if let Some(y) = &req.y {
        name += &format!("__{}", short(y));
    }
    name += &format!("__{}", req.reduce.name());
    dir.join("maps").join(name)
}
