//! The micro block: the deformed mesh coloured by dissipation density with a colour bar, the
//! road under it, and the contact pressure p(x) on the same x axis beneath, with axes in mm, µm
//! and MPa and a hover read-out of the element or the pressure under the pointer.
//!
//! Drawn with one painter so that the block, the road and p(x) share their x mapping exactly.
//!
//! What is drawn is decimated once, when the view is built: a screen shows at most a few
//! thousand columns, while a solution may have hundreds of thousands of surface nodes. The
//! structured block (`nx` element columns, `ny` rows, node `j (nx + 1) + i`) is drawn as at
//! most [`MAX_COLUMNS`] columns, each the mean dissipation density of the elements it covers
//! (the mean keeps the dissipated power per area of each column), with the nodes of its edges;
//! the road and `p(x)` are drawn as their minimum/maximum envelope over as many bins (the peaks
//! stay). The full-resolution fields stay in [`MicroView::result`] for the exports. The mesh is
//! built into an egui mesh once per size and colour scale and reused from frame to frame.

use std::cell::OnceCell;
use std::sync::Arc;

use eframe::egui;
use egui::epaint::{Mesh, Vertex};
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, Ui, Vec2, pos2};

use super::export::{Cell, Table};
use super::widgets::{WARN_COLOR, colormap, fmt_len, fmt_pressure, linear_label, nice_step, sig};
use crate::solver::MicroResult;

/// Most columns of elements drawn (about one per pixel of a wide window).
pub const MAX_COLUMNS: usize = 1200;
/// Most rows of elements drawn.
const MAX_ROWS: usize = 300;
/// Decades below the maximum shown by the log colour scale.
pub const LOG_DECADES: f64 = 4.0;
/// Largest field exported element by element; beyond it the export holds the drawn columns
/// (each the mean of the elements it covers, with their count).
pub const MAX_EXPORTED_ELEMENTS: usize = 250_000;

/// Which point and scale a view shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MicroMeta {
    /// Sliding velocity (m/s).
    pub velocity: f64,
    /// Scale number (1 = finest); of the whole band, the coarsest scale's (its window).
    pub scale: usize,
    /// Nominal pressure of this scale's run (Pa).
    pub pressure: f64,
    /// The whole band in one steady solve on the coarsest window, not a scale of the chain
    /// (the exports' `scale` column then says `whole band`).
    pub whole_band: bool,
}

/// The drawn (decimated) block.
#[derive(Debug, Clone, Default)]
struct Drawn {
    /// Drawn columns and rows (structured); for an unstructured mesh `cols` is the quad count.
    cols: usize,
    rows: usize,
    /// Element columns per drawn column (1: every element drawn).
    group: usize,
    /// Structured: `(cols + 1) (rows + 1)` nodes, index `j (cols + 1) + c`.
    nodes: Vec<[f64; 2]>,
    /// Unstructured fallback: the quads into `nodes`.
    quads: Option<Vec<[usize; 4]>>,
    /// Dissipation density per drawn element (W/m^3).
    value: Vec<f64>,
    road: Vec<[f64; 2]>,
    pressure: Vec<(f64, f64)>,
}

/// What the view draws, in metres (the solver's reference frame: x along the road, y up).
pub struct MicroView {
    /// The run's full result (fields at full resolution, for the exports).
    pub result: Arc<MicroResult>,
    pub meta: MicroMeta,
    /// Window length L (m): x runs over [x0, x0 + L].
    pub length: f64,
    x0: f64,
    /// Element columns `[i0, i1)` of a span view ([`MicroView::new_span`]); `None`: the
    /// whole block.
    columns: Option<(usize, usize)>,
    /// A span of the block, not the whole of it.
    span: bool,
    /// Written in the corner of the block (what the view is, e.g. "whole band, one steady
    /// solve").
    pub caption: Option<String>,
    drawn: Drawn,
    /// The mesh built for (rect, log scale).
    cache: Option<(Rect, bool, Arc<Mesh>)>,
}

/// A block view built when it is first shown: a point's views (every scale's, the whole
/// band's) come with each finished point, and only the one looked at is drawn (a steady run's
/// fields are drawn from its modes, tens of milliseconds on a wide face).
pub struct LazyView {
    result: Arc<MicroResult>,
    meta: MicroMeta,
    caption: Option<String>,
    view: OnceCell<MicroView>,
}

impl LazyView {
    pub fn new(result: Arc<MicroResult>, meta: MicroMeta) -> LazyView {
        LazyView {
            result,
            meta,
            caption: None,
            view: OnceCell::new(),
        }
    }

    /// The same with `caption` written on the block ([`MicroView::caption`]).
    pub fn with_caption(mut self, caption: &str) -> LazyView {
        self.caption = Some(caption.to_string());
        self
    }

    /// The run's result, drawn or not (the contact pressure, the statistics).
    pub fn result(&self) -> &Arc<MicroResult> {
        &self.result
    }

    pub fn meta(&self) -> MicroMeta {
        self.meta
    }

    /// The view, built on the first call.
    pub fn get(&self) -> &MicroView {
        self.view.get_or_init(|| {
            let mut v = MicroView::new(self.result.clone(), self.meta);
            v.caption.clone_from(&self.caption);
            v
        })
    }

    /// The view, built on the first call.
    pub fn get_mut(&mut self) -> &mut MicroView {
        self.get();
        self.view.get_mut().expect("built by get")
    }
}

/// The dissipation per element at the instant drawn (the road and the contact pressure of the
/// same state); results without it fall back to the period mean.
fn element_values(r: &MicroResult) -> &[f64] {
    let m = &r.mesh;
    if m.dissipation_now.len() == m.quads.len() {
        &m.dissipation_now
    } else {
        &m.dissipation
    }
}

/// Min/max envelope of `pts` (sorted by x) over at most `bins` bins, in order of x.
fn envelope<T: Copy>(pts: &[T], bins: usize, value: impl Fn(&T) -> f64) -> Vec<T> {
    let n = pts.len();
    if n <= 2 * bins {
        return pts.to_vec();
    }
    let mut out = Vec::with_capacity(2 * bins);
    for b in 0..bins {
        let (a, e) = (b * n / bins, ((b + 1) * n / bins).max(b * n / bins + 1));
        let (mut lo, mut hi) = (a, a);
        for i in a..e.min(n) {
            if value(&pts[i]) < value(&pts[lo]) {
                lo = i;
            }
            if value(&pts[i]) > value(&pts[hi]) {
                hi = i;
            }
        }
        let (f, s) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(pts[f]);
        if s != f {
            out.push(pts[s]);
        }
    }
    out
}

impl MicroView {
    /// The view of a finished run: its deformed mesh, dissipation and road at the end of the
    /// run, and the contact pressure, decimated for drawing.
    pub fn new(result: Arc<MicroResult>, meta: MicroMeta) -> MicroView {
        Self::build(result, meta, None)
    }

    /// The view of the part of a run's block over `[x_start, x_start + length]` (m, reference
    /// x): the element columns whose centres lie in it, decimated afresh (at most
    /// [`MAX_COLUMNS`] of them drawn), the road and `p(x)` over the same span. The drawn span
    /// is whole element columns (its ends within half an element of the asked ones); the
    /// exports hold the span only. A span past the block is moved inside it.
    pub fn new_span(
        result: Arc<MicroResult>,
        meta: MicroMeta,
        x_start: f64,
        length: f64,
    ) -> MicroView {
        Self::build(result, meta, Some((x_start, length)))
    }

    fn build(result: Arc<MicroResult>, meta: MicroMeta, span: Option<(f64, f64)>) -> MicroView {
        // a steady run's fields are drawn by the view that shows them
        let result = if result.pending_fields.is_some() {
            Arc::new(Arc::unwrap_or_clone(result).with_fields())
        } else {
            result
        };
        let m = &result.mesh;
        let (rlo, rhi) = m
            .reference
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[0]), b.max(p[0]))
            });
        let (mut x0, mut length) = if rhi > rlo {
            (rlo, rhi - rlo)
        } else {
            (0.0, 0.0)
        };
        let values = element_values(&result);
        let structured = m.nx > 0
            && m.ny > 0
            && m.nodes.len() == (m.nx + 1) * (m.ny + 1)
            && m.reference.len() == m.nodes.len()
            && m.quads.len() == m.nx * m.ny
            && values.len() == m.quads.len();
        // the span, inside the block
        let span = span
            .filter(|(_, l)| *l > 0.0 && length > 0.0)
            .map(|(a, l)| {
                let l = l.min(length);
                let a = a.clamp(x0, x0 + length - l);
                (a, a + l)
            });
        let mut columns = None;
        let mut drawn = if structured {
            // element columns [i0, i1): those whose centres lie in the span
            let xr = |i: usize| m.reference[i][0];
            let (i0, i1) = match span {
                None => (0, m.nx),
                Some((a, b)) => {
                    let centre = |i: usize| 0.5 * (xr(i) + xr(i + 1));
                    let first = |x: f64| {
                        let (mut lo, mut hi) = (0, m.nx);
                        while lo < hi {
                            let mid = (lo + hi) / 2;
                            if centre(mid) < x {
                                lo = mid + 1;
                            } else {
                                hi = mid;
                            }
                        }
                        lo
                    };
                    let (i0, i1) = (first(a), first(b));
                    let i1 = i1.max(i0 + 1).min(m.nx);
                    let i0 = i0.min(i1 - 1);
                    x0 = xr(i0);
                    length = xr(i1) - xr(i0);
                    columns = Some((i0, i1));
                    (i0, i1)
                }
            };
            let n = i1 - i0;
            let cols = n.min(MAX_COLUMNS);
            let rows = m.ny.min(MAX_ROWS);
            let cb: Vec<usize> = (0..=cols).map(|c| i0 + c * n / cols).collect();
            let rb: Vec<usize> = (0..=rows).map(|r| r * m.ny / rows).collect();
            let mut nodes = Vec::with_capacity((cols + 1) * (rows + 1));
            for &j in &rb {
                for &i in &cb {
                    nodes.push(m.nodes[j * (m.nx + 1) + i]);
                }
            }
            let mut value = Vec::with_capacity(cols * rows);
            for r in 0..rows {
                for c in 0..cols {
                    let (mut sum, mut n) = (0.0, 0usize);
                    for j in rb[r]..rb[r + 1] {
                        for i in cb[c]..cb[c + 1] {
                            let d = values[j * m.nx + i];
                            if d.is_finite() {
                                sum += d;
                                n += 1;
                            }
                        }
                    }
                    value.push(if n > 0 { sum / n as f64 } else { f64::NAN });
                }
            }
            Drawn {
                cols,
                rows,
                group: n.div_ceil(cols),
                nodes,
                quads: None,
                value,
                road: Vec::new(),
                pressure: Vec::new(),
            }
        } else {
            // not the structured block: every quad (of the span; every k-th past 60000)
            let inside: Vec<usize> = match span {
                None => (0..m.quads.len()).collect(),
                Some((a, b)) => {
                    x0 = a;
                    length = b - a;
                    (0..m.quads.len())
                        .filter(|&e| {
                            let x = m.quads[e]
                                .iter()
                                .map(|&n| m.reference.get(n).map_or(f64::NAN, |p| p[0]))
                                .sum::<f64>()
                                / 4.0;
                            x >= a && x < b
                        })
                        .collect()
                }
            };
            let k = inside.len().div_ceil(60_000).max(1);
            let quads: Vec<[usize; 4]> = inside.iter().step_by(k).map(|&e| m.quads[e]).collect();
            let value = inside
                .iter()
                .step_by(k)
                .map(|&e| values.get(e).copied().unwrap_or(f64::NAN))
                .collect();
            Drawn {
                cols: quads.len(),
                rows: 1,
                group: k,
                nodes: m.nodes.clone(),
                quads: Some(quads),
                value,
                road: Vec::new(),
                pressure: Vec::new(),
            }
        };
        match span {
            None => {
                drawn.road = envelope(&m.road, MAX_COLUMNS, |p| p[1]);
                drawn.pressure = envelope(&result.pressure, MAX_COLUMNS, |p| p.1);
            }
            Some(_) => {
                // the road a little past the ends (the block's painter clips it), p(x) inside
                let (a, b) = (x0, x0 + length);
                let margin = 0.02 * length;
                let road: Vec<[f64; 2]> = m
                    .road
                    .iter()
                    .filter(|p| p[0] >= a - margin && p[0] <= b + margin)
                    .copied()
                    .collect();
                let pressure: Vec<(f64, f64)> = result
                    .pressure
                    .iter()
                    .filter(|p| p.0 >= a && p.0 <= b)
                    .copied()
                    .collect();
                drawn.road = envelope(&road, MAX_COLUMNS, |p| p[1]);
                drawn.pressure = envelope(&pressure, MAX_COLUMNS, |p| p.1);
            }
        }
        MicroView {
            result: result.clone(),
            meta,
            length,
            x0,
            columns,
            span: span.is_some(),
            caption: None,
            drawn,
            cache: None,
        }
    }

    /// The x range drawn (m): the whole block, or a span view's whole element columns.
    pub fn x_range(&self) -> (f64, f64) {
        (self.x0, self.x0 + self.length)
    }

    /// Whether this is a span of the block ([`MicroView::new_span`]).
    pub fn is_span(&self) -> bool {
        self.span
    }

    /// Element columns `[i0, i1)` of the block a structured span view draws.
    pub fn column_range(&self) -> Option<(usize, usize)> {
        self.columns
    }

    /// Smallest and largest x (m) of the drawn nodes (deformed) and pressure points.
    pub fn drawn_x_extent(&self) -> (f64, f64) {
        self.drawn
            .nodes
            .iter()
            .filter(|_| self.drawn.quads.is_none())
            .map(|p| p[0])
            .chain(self.drawn.pressure.iter().map(|p| p.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    }

    /// Whether reference x lies in the drawn range (the exports of a span view).
    fn in_range(&self, x: f64) -> bool {
        !self.span || (x >= self.x0 && x <= self.x0 + self.length)
    }

    /// The exports' `scale` cell: the scale number, or `whole band`.
    fn scale_cell(&self) -> Cell {
        if self.meta.whole_band {
            Cell::from("whole band")
        } else {
            Cell::Num(self.meta.scale as f64)
        }
    }

    /// Element columns per drawn column (1: the mesh is drawn element by element).
    pub fn group(&self) -> usize {
        self.drawn.group
    }

    /// Drawn elements and road and pressure points (what a frame draws at most).
    pub fn drawn_counts(&self) -> (usize, usize, usize) {
        (
            self.drawn.value.len(),
            self.drawn.road.len(),
            self.drawn.pressure.len(),
        )
    }

    /// Lowest height of the nodes and the road (m).
    fn lowest(&self) -> f64 {
        let lo = self
            .drawn
            .nodes
            .iter()
            .chain(&self.drawn.road)
            .map(|p| p[1])
            .fold(f64::INFINITY, f64::min);
        if lo.is_finite() { lo } else { 0.0 }
    }

    /// Quads of the drawn block as node indices into `drawn.nodes`.
    fn quad(&self, e: usize) -> [usize; 4] {
        match &self.drawn.quads {
            Some(q) => q[e],
            None => {
                let w = self.drawn.cols + 1;
                let (r, c) = (e / self.drawn.cols, e % self.drawn.cols);
                [
                    r * w + c,
                    r * w + c + 1,
                    (r + 1) * w + c + 1,
                    (r + 1) * w + c,
                ]
            }
        }
    }

    /// Largest finite dissipation density drawn.
    fn dmax(&self) -> f64 {
        self.drawn
            .value
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max)
    }

    /// Position on the colour scale (0..1) of density `d`.
    fn scale_of(d: f64, dmax: f64, log: bool) -> f64 {
        if dmax.is_nan() || dmax <= 0.0 || !d.is_finite() || d <= 0.0 {
            return 0.0;
        }
        if log {
            ((d / dmax).log10() + LOG_DECADES) / LOG_DECADES
        } else {
            d / dmax
        }
    }

    /// Draw into a rect `height` points high: block and road above, p(x) strip beneath, with a
    /// colour bar (linear or `log`) and the axes. `stale` marks fields of an earlier scene.
    pub fn ui(&mut self, ui: &mut Ui, height: f32, log: bool, stale: bool) {
        let width = ui.available_width();
        let (rect, resp) = ui.allocate_exact_size(Vec2::new(width, height), Sense::hover());
        let painter = ui.painter_at(rect);
        let text = ui.visuals().text_color();
        let font = FontId::proportional(11.0);
        let bar_w = 96.0;
        let p_h = (height * 0.3).clamp(50.0, 90.0);
        let left = 58.0;
        let plot = Rect::from_min_max(
            rect.min + Vec2::new(left, 18.0),
            pos2(rect.max.x - bar_w, rect.max.y - p_h - 10.0),
        );
        let p_rect = Rect::from_min_max(
            pos2(plot.min.x, plot.max.y + 8.0),
            pos2(plot.max.x, rect.max.y - 30.0),
        );
        painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
        let (x0, x1) = (self.x0, self.x0 + self.length.max(1e-30));
        let sx = plot.width() as f64 / (x1 - x0);
        let sy = sx;
        let y_lo = self.lowest() - 0.02 * plot.height() as f64 / sy;
        let y_top = y_lo + plot.height() as f64 / sy;
        let to_screen = |p: [f64; 2]| -> Pos2 {
            pos2(
                plot.min.x + ((p[0] - x0) * sx) as f32,
                plot.max.y - ((p[1] - y_lo) * sy) as f32,
            )
        };
        let dmax = self.dmax();

        // The block (cached per size and scale).
        let fresh = self
            .cache
            .as_ref()
            .is_some_and(|(r, l, _)| *r == plot && *l == log);
        if !fresh {
            let mut mesh = Mesh::default();
            for e in 0..self.drawn.value.len() {
                let q = self.quad(e);
                let pts = q.map(|n| self.drawn.nodes.get(n).copied().unwrap_or([0.0, 0.0]));
                if pts.iter().all(|p| p[1] > y_top) {
                    continue;
                }
                let c = colormap(Self::scale_of(self.drawn.value[e], dmax, log));
                let base = mesh.vertices.len() as u32;
                for p in pts {
                    mesh.vertices.push(Vertex {
                        pos: to_screen(p),
                        uv: egui::epaint::WHITE_UV,
                        color: c,
                    });
                }
                mesh.add_triangle(base, base + 1, base + 2);
                mesh.add_triangle(base, base + 2, base + 3);
            }
            self.cache = Some((plot, log, Arc::new(mesh)));
        }
        let clip = ui.painter_at(plot);
        if let Some((_, _, mesh)) = &self.cache {
            clip.add(Shape::Mesh(mesh.clone()));
        }
        // Element edges, thin, when every element is drawn and they are big enough to see.
        if self.drawn.group == 1 && self.drawn.value.len() < 6000 {
            let stroke = Stroke::new(0.5, Color32::from_black_alpha(70));
            for e in 0..self.drawn.value.len() {
                let pts: Vec<Pos2> = self
                    .quad(e)
                    .iter()
                    .map(|&n| to_screen(self.drawn.nodes.get(n).copied().unwrap_or([0.0, 0.0])))
                    .collect();
                if pts.iter().all(|p| p.y >= plot.min.y) {
                    clip.add(Shape::closed_line(pts, stroke));
                }
            }
        }
        // The road.
        if self.drawn.road.len() > 1 {
            let line: Vec<Pos2> = self.drawn.road.iter().map(|p| to_screen(*p)).collect();
            clip.add(Shape::line(
                line,
                Stroke::new(2.0, Color32::from_rgb(200, 120, 60)),
            ));
        }

        // Height axis of the block (true scale), µm.
        let span_um = (y_top - y_lo) * 1e6;
        let step = nice_step(span_um / (plot.height() as f64 / 34.0).max(1.0));
        let mut z = (y_lo * 1e6 / step).ceil() * step;
        while z <= y_top * 1e6 {
            let y = plot.max.y - ((z * 1e-6 - y_lo) * sy) as f32;
            if y > plot.min.y + 6.0 && y < plot.max.y - 4.0 {
                painter.line_segment(
                    [pos2(plot.min.x - 4.0, y), pos2(plot.min.x, y)],
                    Stroke::new(1.0, Color32::GRAY),
                );
                painter.text(
                    pos2(plot.min.x - 6.0, y),
                    Align2::RIGHT_CENTER,
                    linear_label(egui_plot::GridMark {
                        value: z,
                        step_size: step,
                    }),
                    font.clone(),
                    text,
                );
            }
            z += step;
        }
        painter.text(
            pos2(rect.min.x + 4.0, rect.min.y + 2.0),
            Align2::LEFT_TOP,
            "z (µm), block at true scale",
            font.clone(),
            text,
        );

        // Colour bar with labelled ticks.
        let bar = Rect::from_min_max(
            pos2(plot.max.x + 10.0, plot.min.y + 4.0),
            pos2(plot.max.x + 24.0, plot.max.y),
        );
        let steps = 48;
        for i in 0..steps {
            let t0 = i as f32 / steps as f32;
            let t1 = (i + 1) as f32 / steps as f32;
            let r = Rect::from_min_max(
                pos2(bar.min.x, bar.max.y - bar.height() * t1),
                pos2(bar.max.x, bar.max.y - bar.height() * t0),
            );
            painter.rect_filled(r, 0.0, colormap(((t0 + t1) / 2.0) as f64));
        }
        painter.text(
            pos2(bar.min.x - 2.0, rect.min.y + 2.0),
            Align2::LEFT_TOP,
            if log { "W/m³ (log)" } else { "W/m³" },
            font.clone(),
            text,
        );
        let ticks = colour_ticks(dmax, log);
        // every k-th label where the bar is too short for all of them
        let every = ((ticks.len() as f32 * 14.0) / bar.height().max(1.0))
            .ceil()
            .max(1.0) as usize;
        for (k, (t, label)) in ticks.into_iter().enumerate() {
            if k % every != 0 {
                continue;
            }
            let y = bar.max.y - bar.height() * t as f32;
            painter.line_segment(
                [pos2(bar.max.x, y), pos2(bar.max.x + 4.0, y)],
                Stroke::new(1.0, text),
            );
            painter.text(
                pos2(bar.max.x + 6.0, y),
                Align2::LEFT_CENTER,
                label,
                font.clone(),
                text,
            );
        }

        // Pressure strip, same x mapping, with its axis in MPa.
        painter.rect_stroke(
            p_rect,
            0.0,
            Stroke::new(0.5, Color32::GRAY),
            egui::StrokeKind::Inside,
        );
        let pmax = self
            .drawn
            .pressure
            .iter()
            .map(|p| p.1)
            .filter(|p| p.is_finite())
            .fold(0.0, f64::max);
        // the strip's top: the first 1-2-5 tick at or above the maximum (MPa)
        let ps = nice_step(pmax * 1e-6 / 2.0);
        let p_top = if pmax > 0.0 {
            (pmax * 1e-6 / ps).ceil().max(1.0) * ps * 1e6
        } else {
            1.0
        };
        let p_y = |p: f64| p_rect.max.y - (p / p_top) as f32 * p_rect.height();
        if pmax > 0.0 && self.drawn.pressure.len() > 1 {
            let pts: Vec<Pos2> = self
                .drawn
                .pressure
                .iter()
                .map(|(x, p)| pos2(p_rect.min.x + ((x - x0) * sx) as f32, p_y(*p)))
                .collect();
            painter.add(Shape::line(pts, Stroke::new(1.5, Color32::LIGHT_BLUE)));
            let mut p = 0.0;
            while p * 1e6 <= p_top * (1.0 + 1e-9) {
                let y = p_y(p * 1e6);
                painter.line_segment(
                    [pos2(p_rect.min.x - 4.0, y), pos2(p_rect.min.x, y)],
                    Stroke::new(1.0, Color32::GRAY),
                );
                painter.text(
                    pos2(p_rect.min.x - 6.0, y),
                    Align2::RIGHT_CENTER,
                    linear_label(egui_plot::GridMark {
                        value: p,
                        step_size: ps,
                    }),
                    font.clone(),
                    text,
                );
                p += ps;
            }
        }
        painter.text(
            pos2(rect.min.x + 2.0, p_rect.center().y),
            Align2::LEFT_CENTER,
            "p\n(MPa)",
            font.clone(),
            text,
        );
        // x axis under the strip, mm.
        let len_mm = self.length * 1e3;
        let xs = nice_step(len_mm / (plot.width() as f64 / 70.0).max(1.0));
        let mut xm = (x0 * 1e3 / xs).ceil() * xs;
        while xm <= x1 * 1e3 + 1e-9 * xs {
            let x = plot.min.x + ((xm * 1e-3 - x0) * sx) as f32;
            painter.line_segment(
                [pos2(x, p_rect.max.y), pos2(x, p_rect.max.y + 4.0)],
                Stroke::new(1.0, Color32::GRAY),
            );
            painter.text(
                pos2(x, p_rect.max.y + 5.0),
                Align2::CENTER_TOP,
                linear_label(egui_plot::GridMark {
                    value: xm,
                    step_size: xs,
                }),
                font.clone(),
                text,
            );
            xm += xs;
        }
        painter.text(
            pos2(rect.min.x + 4.0, p_rect.max.y + 5.0),
            Align2::LEFT_TOP,
            "x (mm)",
            font.clone(),
            text,
        );
        painter.text(
            pos2(p_rect.max.x + 10.0, p_rect.min.y),
            Align2::LEFT_TOP,
            format!("contact pressure\np(x), max\n{}", fmt_pressure(pmax)),
            font.clone(),
            text,
        );
        if let Some(c) = &self.caption {
            painter.text(
                pos2(plot.max.x - 6.0, plot.min.y + 4.0),
                Align2::RIGHT_TOP,
                c,
                FontId::proportional(13.0),
                text,
            );
        }
        if stale {
            painter.text(
                pos2(plot.min.x + 6.0, plot.min.y + 4.0),
                Align2::LEFT_TOP,
                "stale: the scene was edited after this run",
                FontId::proportional(13.0),
                WARN_COLOR,
            );
        }

        // Hover read-out.
        if let Some(pos) = resp.hover_pos() {
            let x = x0 + ((pos.x - plot.min.x) as f64) / sx;
            let tip = if plot.contains(pos) {
                let y = y_lo + ((plot.max.y - pos.y) as f64) / sy;
                Some(self.element_text(x, y))
            } else if p_rect.contains(pos) {
                Some(self.pressure_text(x))
            } else {
                None
            };
            if let Some(t) = tip {
                resp.on_hover_text_at_pointer(t);
            }
        }
    }

    /// What the hover read-out says at (x, y) in the block.
    fn element_text(&self, x: f64, y: f64) -> String {
        let head = format!("x = {}, z = {}", fmt_len(x), fmt_len(y));
        if self.drawn.quads.is_some() || self.drawn.cols == 0 || self.length <= 0.0 {
            return head;
        }
        let c = (((x - self.x0) / self.length) * self.drawn.cols as f64).floor();
        if c < 0.0 || c as usize >= self.drawn.cols {
            return head;
        }
        let c = c as usize;
        let w = self.drawn.cols + 1;
        for r in 0..self.drawn.rows {
            let (b, t) = (
                self.drawn.nodes[r * w + c][1],
                self.drawn.nodes[(r + 1) * w + c][1],
            );
            if y >= b.min(t) && y <= b.max(t) {
                let d = self.drawn.value[r * self.drawn.cols + c];
                let of = if self.drawn.group > 1 {
                    format!(" (mean of {} element columns)", self.drawn.group)
                } else {
                    String::new()
                };
                return format!("{head}\ndissipation density {} W/m³{of}", sig(d, 3));
            }
        }
        format!("{head}\n(outside the rubber)")
    }

    /// What the hover read-out says at x over the pressure strip (the full-resolution field).
    fn pressure_text(&self, x: f64) -> String {
        let p = &self.result.pressure;
        if p.is_empty() {
            return format!("x = {}", fmt_len(x));
        }
        let i = p.partition_point(|q| q.0 < x).min(p.len() - 1);
        let j = if i > 0 && (p[i - 1].0 - x).abs() < (p[i].0 - x).abs() {
            i - 1
        } else {
            i
        };
        format!("x = {}\np = {}", fmt_len(p[j].0), fmt_pressure(p[j].1))
    }

    /// The contact pressure on screen as a table, with the point and scale it belongs to.
    pub fn pressure_table(&self) -> Table {
        let r = &self.result;
        let mut t = Table::new(
            "pressure",
            &[
                "velocity_m_per_s",
                "scale",
                "nominal_pressure_pa",
                "x_m",
                "pressure_pa",
                "gap_m",
            ],
        );
        for (k, (x, p)) in r.pressure.iter().enumerate() {
            if !self.in_range(*x) {
                continue;
            }
            t.push_cells(vec![
                Cell::Num(self.meta.velocity),
                self.scale_cell(),
                Cell::Num(self.meta.pressure),
                Cell::Num(*x),
                Cell::Num(*p),
                Cell::Num(r.gap.get(k).copied().unwrap_or(f64::NAN)),
            ]);
        }
        t
    }

    /// The dissipation field as a table: every element (centroid of its deformed nodes) up to
    /// [`MAX_EXPORTED_ELEMENTS`], else the drawn columns with the number of elements each
    /// averages.
    pub fn dissipation_table(&self) -> Table {
        let r = &self.result;
        let m = &r.mesh;
        let mut t = Table::new(
            "dissipation",
            &[
                "velocity_m_per_s",
                "scale",
                "nominal_pressure_pa",
                "column",
                "row",
                "x_m",
                "y_m",
                "dissipation_now_w_per_m3",
                "dissipation_mean_w_per_m3",
                "elements_averaged",
            ],
        );
        let meta = [
            Cell::Num(self.meta.velocity),
            self.scale_cell(),
            Cell::Num(self.meta.pressure),
        ];
        let centroid = |q: &[usize; 4], nodes: &[[f64; 2]]| {
            let (mut x, mut y) = (0.0, 0.0);
            for &n in q {
                let p = nodes.get(n).copied().unwrap_or([f64::NAN, f64::NAN]);
                x += p[0] / 4.0;
                y += p[1] / 4.0;
            }
            (x, y)
        };
        let now = element_values(r);
        // a span view's elements: those of its columns (structured) or with their reference
        // centroid in its range
        let inside = |e: usize| match self.columns {
            Some((i0, i1)) => (i0..i1).contains(&(e % m.nx.max(1))),
            None => self.in_range(centroid(&m.quads[e], &m.reference).0),
        };
        let count = if self.span {
            (0..m.quads.len()).filter(|&e| inside(e)).count()
        } else {
            m.quads.len()
        };
        if count <= MAX_EXPORTED_ELEMENTS {
            for (e, q) in m.quads.iter().enumerate() {
                if self.span && !inside(e) {
                    continue;
                }
                let (x, y) = centroid(q, &m.nodes);
                let (col, row) = if m.nx > 0 {
                    (e % m.nx, e / m.nx)
                } else {
                    (e, 0)
                };
                let mut row_cells = meta.to_vec();
                row_cells.extend([
                    Cell::from(col),
                    Cell::from(row),
                    Cell::Num(x),
                    Cell::Num(y),
                    Cell::Num(now.get(e).copied().unwrap_or(f64::NAN)),
                    Cell::Num(m.dissipation.get(e).copied().unwrap_or(f64::NAN)),
                    Cell::from(1usize),
                ]);
                t.push_cells(row_cells);
            }
        } else {
            let rows_group = m.ny.div_ceil(self.drawn.rows.max(1)).max(1);
            for e in 0..self.drawn.value.len() {
                let (x, y) = centroid(&self.quad(e), &self.drawn.nodes);
                let (col, row) = (e % self.drawn.cols.max(1), e / self.drawn.cols.max(1));
                let mut row_cells = meta.to_vec();
                row_cells.extend([
                    Cell::from(col),
                    Cell::from(row),
                    Cell::Num(x),
                    Cell::Num(y),
                    Cell::Num(self.drawn.value[e]),
                    Cell::Num(f64::NAN),
                    Cell::from(self.drawn.group * rows_group),
                ]);
                t.push_cells(row_cells);
            }
        }
        t
    }
}

/// Ticks of the colour bar: (position 0..1, label). Linear: 0 and a 1-2-5 step up to the
/// maximum; log: every decade of the [`LOG_DECADES`] below the maximum.
pub fn colour_ticks(dmax: f64, log: bool) -> Vec<(f64, String)> {
    if !(dmax > 0.0 && dmax.is_finite()) {
        return vec![(0.0, "0".into())];
    }
    let mut out = Vec::new();
    if log {
        let top = dmax.log10();
        let mut e = (top - LOG_DECADES).ceil();
        while e <= top + 1e-9 {
            out.push((
                (e - (top - LOG_DECADES)) / LOG_DECADES,
                super::widgets::decade_text(e as i32),
            ));
            e += 1.0;
        }
    } else {
        let s = nice_step(dmax / 4.0);
        let mut v = 0.0;
        while v <= dmax * (1.0 + 1e-9) {
            out.push((
                v / dmax,
                linear_label(egui_plot::GridMark {
                    value: v,
                    step_size: s,
                }),
            ));
            v += s;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::Diagnostics;
    use crate::solver::{DeformedMesh, Stats};

    /// A structured block of `nx` columns and `ny` rows over `[0, length]`, with the contact
    /// pressure at every surface node and the dissipation of element column `i` equal to `i`.
    fn block(nx: usize, ny: usize, length: f64) -> MicroResult {
        let dx = length / nx as f64;
        let mut nodes = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([i as f64 * dx, j as f64 * 1e-4]);
            }
        }
        let mut quads = Vec::new();
        let mut dissipation = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let n0 = j * (nx + 1) + i;
                quads.push([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1]);
                dissipation.push(i as f64);
            }
        }
        let pressure: Vec<(f64, f64)> = (0..nx).map(|i| (i as f64 * dx, 1e5)).collect();
        MicroResult {
            sub_band_mu: None,
            pending_fields: None,
            mu_hys: 0.1,
            mu_energy: 0.1,
            mu_energy_friction: 0.0,
            contact_area_ratio: 0.4,
            fine_contact_area_ratio: None,
            local_pressure_quantiles: [0.0; 5],
            period_mu: vec![0.1],
            periodic_error: 0.0,
            hold_time: 0.0,
            block_height: ny as f64 * 1e-4,
            timeseries: Vec::new(),
            gap: vec![0.0; pressure.len()],
            pressure,
            mesh: DeformedMesh {
                nx,
                ny,
                reference: nodes.clone(),
                nodes,
                quads,
                dissipation: dissipation.clone(),
                dissipation_now: dissipation,
                road: (0..=4 * nx).map(|k| [k as f64 * dx / 4.0, 0.0]).collect(),
            },
            stats: Stats::default(),
            diagnostics: Diagnostics::default(),
        }
    }

    const META: MicroMeta = MicroMeta {
        velocity: 1e-2,
        scale: 2,
        pressure: 4e4,
        whole_band: true,
    };

    #[test]
    fn a_span_is_decimated_afresh_over_its_own_element_columns() {
        let (nx, ny, l) = (4000, 4, 8e-3);
        let r = Arc::new(block(nx, ny, l));
        let full = MicroView::new(r.clone(), META);
        assert_eq!(full.group(), 4, "4000 columns drawn as 1200, of 3 or 4");
        assert_eq!(full.drawn_counts().0, MAX_COLUMNS * ny);
        assert!(!full.is_span());
        // 1 mm of 8 mm: the 500 element columns 1500..2000, every one drawn
        let v = MicroView::new_span(r.clone(), META, 3e-3, 1e-3);
        assert!(v.is_span());
        assert_eq!(v.column_range(), Some((1500, 2000)));
        assert_eq!(v.group(), 1);
        assert_eq!(v.drawn_counts().0, 500 * ny);
        let (a, b) = v.x_range();
        assert!(
            (a - 3e-3).abs() < 1e-12 && (b - 4e-3).abs() < 1e-12,
            "{a} {b}"
        );
        let (lo, hi) = v.drawn_x_extent();
        assert!(lo >= a - 1e-12 && hi <= b + 1e-12, "drawn {lo} .. {hi}");
        // the drawn columns are those elements: the mean dissipation of column c is 1500 + c
        assert_eq!(v.drawn.value[0], 1500.0);
        assert_eq!(v.drawn.value[499], 1999.0);
        // p(x) and the road over the span only
        assert!(v.drawn.pressure.iter().all(|p| p.0 >= a && p.0 <= b));
        assert_eq!(v.drawn.pressure.len(), 501);
        // the exports hold the span
        assert_eq!(v.pressure_table().rows.len(), 501);
        let d = v.dissipation_table();
        assert_eq!(d.rows.len(), 500 * ny);
        let csv = d.to_csv();
        assert!(
            csv.lines().nth(1).unwrap().contains("whole band"),
            "{csv:.300}"
        );
        // a longer span than MAX_COLUMNS columns is decimated again
        let v = MicroView::new_span(r.clone(), META, 1e-3, 3e-3);
        assert_eq!(v.column_range(), Some((500, 2000)));
        assert_eq!(v.group(), 2);
        assert_eq!(v.drawn_counts().0, MAX_COLUMNS * ny);
        // a span past the end is moved inside the block
        let v = MicroView::new_span(r, META, 7.5e-3, 1e-3);
        assert_eq!(v.column_range(), Some((3500, 4000)));
        let (a, b) = v.x_range();
        assert!((a - 7e-3).abs() < 1e-12 && (b - l).abs() < 1e-12);
    }

    #[test]
    fn colour_bar_has_several_labelled_ticks() {
        let lin = colour_ticks(3.67e9, false);
        assert!(lin.len() >= 3, "{lin:?}");
        assert_eq!(lin[0].1, "0");
        assert_eq!(lin[1].1, "1e9");
        let log = colour_ticks(3.67e9, true);
        assert_eq!(
            log.iter().map(|t| t.1.as_str()).collect::<Vec<_>>(),
            ["1e6", "1e7", "1e8", "1e9"]
        );
        assert!(log.iter().all(|t| (0.0..=1.0).contains(&t.0)));
    }

    #[test]
    fn envelope_keeps_the_peaks() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, if i == 4321 { 9.0 } else { (i % 7) as f64 }))
            .collect();
        let e = envelope(&pts, 100, |p| p.1);
        assert!(e.len() <= 200);
        assert!(e.iter().any(|p| p.1 == 9.0));
        assert!(e.windows(2).all(|w| w[0].0 <= w[1].0));
    }
}
