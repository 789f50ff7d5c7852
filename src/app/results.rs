//! Live results: friction against velocity growing point by point (with the analytic overlay,
//! the whole-band check, the scene's measured friction (`[measured]`, dry and wet apart, at the
//! scene temperature by WLF) and earlier runs for comparison, each point marked with its
//! status),
//! the real contact area against velocity, `mu(t)` or `A/A0(t)` of the running point, and the
//! micro block of a finished point.
//!
//! Every curve of a plot comes from one list of labelled curves ([`super::curves`]) that is
//! both drawn and exported, so a plot's CSV holds exactly what is on the screen. The friction
//! axis is logarithmic when one part of the friction dwarfs another (the largest curve more
//! than [`LOG_RATIO`] times the smallest), else linear; the user can fix either. A legend beside
//! the plot (not over it) names each curve and hides it on a click.

use eframe::egui;
use std::collections::{BTreeMap, HashSet};
use std::sync::Arc;

use egui::{Color32, RichText, Ui, vec2};
use egui_plot::{LineStyle, PlotPoints};

use super::curves::{self, Curve, CurvePoint};
use super::export::{Cell, Table};
use super::micro_view::{LazyView, MicroMeta, MicroView};
use super::whole_band_view::{SpanChoice, WholeBandView};
use super::widgets::{
    Ax, Dash, ERROR_COLOR, LegendEntry, WARN_COLOR, fmt_len, fmt_pressure, format_number, heading,
    legend, non_degenerate, plot, show_plot, sig, with_hover_texts,
};
use super::worker::WorkerMsg;
use crate::results::{Diagnostics, Status};
use crate::scene::Scene;
use crate::solver::{Phase, Progress, Sample};
use crate::sweep::VelocityResult;
use crate::theory::TheoryPoint;

/// The friction axis turns logarithmic (in [`AxisMode::Auto`]) when the largest curve's
/// maximum exceeds the smallest's by this factor.
pub const LOG_RATIO: f64 = 5.0;

/// Most `mu(t)` traces kept per running point (one per FE run: a multi-scale point runs one per
/// table pressure).
const MAX_TRACES: usize = 12;

/// Width of the legend beside the friction plot.
const LEGEND_W: f32 = 250.0;

/// One FE run's trace of a running point.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// [`Progress::run`] of the FE run.
    pub run: u64,
    pub scale: usize,
    /// Nominal pressure of the run (Pa).
    pub pressure: f64,
    pub samples: Vec<Sample>,
    pub finished: bool,
    /// When its first report arrived (for the estimate of the time it has left).
    pub started: Option<std::time::Instant>,
}

/// The point being computed.
#[derive(Debug, Clone, Default)]
pub struct RunningPoint {
    pub velocity: f64,
    pub fraction: f64,
    /// What the solver is doing, in words ("steady state, offset 2 of 4").
    pub phase: String,
    /// The traces of its FE runs, oldest first; each run keeps its own (a multi-scale point
    /// runs several, one per table pressure, some at once).
    pub traces: Vec<Trace>,
    /// Scale number and nominal pressure (Pa) of the latest report.
    pub scale: usize,
    pub pressure: f64,
}

/// A finished run kept for comparison.
#[derive(Debug, Clone)]
pub struct RunSeries {
    pub label: String,
    pub wet: bool,
    pub points: Vec<VelocityResult>,
    /// The run's analytic curves (drawn with it while the theory overlay is on).
    pub theory: Vec<TheoryPoint>,
}

/// How the friction axis is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisMode {
    Auto,
    Linear,
    Log,
}

/// What the time-series plot shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesQuantity {
    Mu,
    Area,
}

pub struct ResultsPanel {
    /// Finished points of the current run, ordered by velocity index.
    pub points: Vec<VelocityResult>,
    /// Number of points of the current run.
    pub total: usize,
    /// Points in progress (index -> state).
    pub running: BTreeMap<usize, RunningPoint>,
    /// Index of the point whose time series and block are shown.
    pub shown: Option<usize>,
    pub theory: Vec<TheoryPoint>,
    pub show_theory: bool,
    /// Earlier runs, for comparison.
    pub history: Vec<RunSeries>,
    /// Label of the current run.
    pub label: String,
    pub wet: bool,
    pub active: bool,
    /// The block views of each finished point: (velocity index, scale number) -> view; the
    /// coarsest scale's and, on a multi-scale scene, each finer scale's at its representative
    /// pressure, each drawn when first shown.
    pub fields: BTreeMap<(usize, usize), LazyView>,
    /// The scale shown in the block view (PHYSICS.md numbering, 1 = finest); `None`: the finest
    /// the point has.
    pub scale: Option<usize>,
    /// The whole band's views of each finished point where it was solved beside the chain
    /// (velocity index -> view).
    pub whole_band: BTreeMap<usize, WholeBandView>,
    /// The block view shows the whole band (one steady solve), not a scale of the chain.
    pub show_whole_band: bool,
    /// The whole band's view spans the window of this finer scale (its number); `None`: the
    /// whole window.
    pub whole_band_span: Option<usize>,
    /// Scales of the current run's scene.
    pub n_scales: usize,
    /// The current run's scene is solved for its steady state (small strain): its time series
    /// is one node passage of a state that does not change otherwise.
    pub steady: bool,
    /// Scale of the friction axis.
    pub mu_axis: AxisMode,
    /// Curves hidden from the plots (by label; clicked in the legend).
    pub hidden: HashSet<String>,
    /// The scene was edited after the current results were computed.
    pub stale: bool,
    /// The time-series plot's quantity.
    pub series: SeriesQuantity,
    /// Log colour scale of the block's dissipation.
    pub log_colour: bool,
    /// The scene document (TOML) the current results are of.
    pub run_doc: Option<String>,
    /// The current run is also the last entry of `history` (drawn once, as the current run).
    archived: bool,
    /// The scene's measured friction, one series per condition (drawn whether or not a run is
    /// shown).
    pub measured: Vec<MeasuredSeries>,
    /// Why the scene's measured friction is not drawn, if it is not.
    pub measured_error: Option<String>,
}

/// A measured friction series: the points of one condition, at the scene temperature.
#[derive(Debug, Clone)]
pub struct MeasuredSeries {
    pub label: String,
    pub condition: crate::measured::Condition,
    pub points: Vec<crate::measured::ShiftedPoint>,
}

impl Default for ResultsPanel {
    fn default() -> Self {
        ResultsPanel {
            points: Vec::new(),
            total: 0,
            running: BTreeMap::new(),
            shown: None,
            theory: Vec::new(),
            show_theory: true,
            history: Vec::new(),
            label: String::new(),
            wet: false,
            active: false,
            fields: BTreeMap::new(),
            scale: None,
            whole_band: BTreeMap::new(),
            show_whole_band: false,
            whole_band_span: None,
            n_scales: 1,
            steady: false,
            mu_axis: AxisMode::Auto,
            hidden: HashSet::new(),
            stale: false,
            series: SeriesQuantity::Mu,
            log_colour: true,
            run_doc: None,
            archived: false,
            measured: Vec::new(),
            measured_error: None,
        }
    }
}

/// Colours of the runs in a comparison (Okabe-Ito, distinguishable with most colour vision).
const PALETTE: [Color32; 7] = [
    Color32::from_rgb(230, 159, 0),
    Color32::from_rgb(86, 180, 233),
    Color32::from_rgb(0, 158, 115),
    Color32::from_rgb(204, 121, 167),
    Color32::from_rgb(240, 228, 66),
    Color32::from_rgb(0, 114, 178),
    Color32::from_rgb(213, 94, 0),
];

/// Colours of the quantities of a single run.
const HYS: Color32 = Color32::from_rgb(86, 180, 233);
const ADH: Color32 = Color32::from_rgb(90, 200, 120);
const TOTAL: Color32 = Color32::from_gray(235);
const WHOLE: Color32 = Color32::from_rgb(204, 121, 167);
/// Measured friction: dry near white (on the dark plot), wet in the blue of water.
const MEASURED_DRY: Color32 = Color32::from_gray(235);
const MEASURED_WET: Color32 = Color32::from_rgb(86, 160, 255);
const PERSSON: Color32 = Color32::from_gray(165);
const EXACT: Color32 = Color32::from_rgb(230, 90, 60);

/// The traces of the shown point: its velocity and, per FE run, (label, samples, still running).
type Traces<'a> = (f64, Vec<(String, &'a [Sample], bool)>);
/// [`Traces`] owned.
type OwnedTraces = (f64, Vec<(String, Vec<Sample>, bool)>);

/// A run as the plots see it.
struct RunView<'a> {
    label: &'a str,
    wet: bool,
    points: &'a [VelocityResult],
    theory: &'a [TheoryPoint],
    color: Color32,
    /// Extra width of its lines and markers (points): earlier runs of a comparison are drawn
    /// wider, so that a later run on top of an earlier one leaves it visible as a halo.
    extra: f32,
}

/// Words for what the solver reports: "steady state, offset 2 of 4" for a steady solve (nothing
/// slides there: the road is placed at a few offsets of a node spacing), "sliding 40 %" for a
/// time-stepped one, "compression step 3" while loading; a repetition of the energy-gap
/// refinement adds ", repeated at 32 steps per wavelength".
pub fn phase_text(p: &Progress, steady: bool) -> String {
    let text = match p.phase {
        Phase::Sliding if steady => {
            let total = if p.fraction > 0.0 {
                (p.step as f64 / p.fraction).round() as usize
            } else {
                p.step
            };
            format!("steady state, offset {} of {}", p.step, total.max(p.step))
        }
        Phase::Sliding => format!("sliding {:.0} %", 100.0 * p.fraction.clamp(0.0, 1.0)),
        Phase::Hold => format!("hold {:.0} %", 100.0 * p.fraction.clamp(0.0, 1.0)),
        Phase::Compression => format!("compression step {}", p.step),
    };
    match p.repeated_at {
        Some(n) => format!("{text}, repeated at {n} steps per wavelength"),
        None => text,
    }
}

/// The error budget of a point in words (its status, the figures it has, its warnings).
pub fn diagnostics_text(d: &Diagnostics) -> String {
    let pct = |v: Option<f64>| {
        v.map_or("–".to_string(), |v| {
            format!("{} %", super::widgets::short(100.0 * v))
        })
    };
    let mut t = format!(
        "status: {}\nerror budget: energy gap {} · periodic {} · tables {} · discretisation {} · coupling {} · contact residual {}",
        match d.status {
            Status::Ok => "ok",
            Status::Warning => "warning",
            Status::NotConverged => "NOT CONVERGED",
        },
        pct(d.energy_gap),
        pct(d.periodic_error),
        pct(d.table_error),
        pct(d.discretisation_error),
        pct(d.coupling_error),
        d.contact_residual.map_or("–".to_string(), |v| sig(v, 2)),
    );
    if let Some(w) = &d.whole_band {
        t.push_str(&format!(
            "\nwhole band (one solve): μ_hys {}, A/A0 {}",
            sig(w.mu_hys, 4),
            sig(w.contact_area_ratio, 4)
        ));
    }
    for w in &d.warnings {
        t.push_str(&format!("\n• {w}"));
    }
    t
}

/// The hover text of a computed point of curve `label`.
fn point_hover(label: &str, value: f64, p: &VelocityResult) -> String {
    format!(
        "{label} = {}\nv = {} m/s · p0 = {}\nμ_hys {} · μ_adh {} · μ_total {} · A/A0 {}\n{}",
        sig(value, 4),
        format_number(p.velocity),
        fmt_pressure(p.pressure),
        sig(p.mu_hys, 4),
        sig(p.mu_adh, 4),
        sig(p.mu_total, 4),
        sig(p.contact_area_ratio, 4),
        diagnostics_text(&p.diagnostics)
    )
}

impl ResultsPanel {
    /// A new run of `scene` (document `doc`) begins.
    pub fn begin(&mut self, scene: &Scene, label: Option<String>, doc: String) {
        self.points.clear();
        self.running.clear();
        self.theory.clear();
        self.fields.clear();
        self.whole_band.clear();
        self.shown = None;
        self.stale = false;
        self.run_doc = Some(doc);
        self.total = scene.conditions.velocities.len();
        self.n_scales = scene.scales.cutoffs.len() + 1;
        // an elastic single scale is a compression only (its series is the load ramp)
        self.steady = crate::solver::steady::solves(&scene.numerics)
            && (self.n_scales > 1 || !scene.material.is_elastic());
        self.wet = scene.conditions.wet;
        self.label = label.unwrap_or_else(|| {
            format!(
                "{}, {}",
                scene.material.name,
                if scene.conditions.wet { "wet" } else { "dry" }
            )
        });
        self.active = true;
        self.archived = false;
    }

    /// Forget the current run's results (a new scene was set); the comparison stays.
    pub fn clear_current(&mut self) {
        self.archived = false;
        self.points.clear();
        self.running.clear();
        self.theory.clear();
        self.fields.clear();
        self.whole_band.clear();
        self.shown = None;
        self.total = 0;
        self.active = false;
        self.stale = false;
        self.run_doc = None;
    }

    /// The scene document changed to `doc`: the current results are stale unless it is the
    /// document they were computed for.
    pub fn scene_changed(&mut self, doc: &str) {
        self.stale = self.run_doc.as_deref().is_some_and(|d| d != doc);
    }

    /// The measured friction of `scene` (`[measured]`), shifted to its temperature with its
    /// material's WLF factor, one series per condition; none without a scene or a table.
    pub fn set_measured(&mut self, scene: Option<&Scene>) {
        self.measured.clear();
        self.measured_error = None;
        let Some(scene) = scene else { return };
        let Some(m) = &scene.measured else { return };
        let file = m.path.file_name().map_or_else(
            || m.path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        match m.shifted(&scene.material, scene.conditions.temperature) {
            Err(e) => self.measured_error = Some(e.to_string()),
            Ok(points) => {
                for condition in [
                    crate::measured::Condition::Dry,
                    crate::measured::Condition::Wet,
                ] {
                    let pts: Vec<_> = points
                        .iter()
                        .filter(|p| p.point.condition == condition)
                        .copied()
                        .collect();
                    if !pts.is_empty() {
                        self.measured.push(MeasuredSeries {
                            label: format!("measured μ, {} ({file})", condition.name()),
                            condition,
                            points: pts,
                        });
                    }
                }
            }
        }
    }

    /// The run ended; a complete run joins the comparison (without its fields).
    pub fn finish(&mut self, complete: bool) {
        self.active = false;
        self.running.clear();
        if complete && !self.points.is_empty() {
            self.archived = true;
            let mut points = self.points.clone();
            for p in &mut points {
                for s in &mut p.scales {
                    s.fields = None;
                }
            }
            self.history.push(RunSeries {
                label: self.label.clone(),
                wet: self.wet,
                points,
                theory: self.theory.clone(),
            });
            if self.history.len() > PALETTE.len() {
                self.history.remove(0);
            }
        }
    }

    pub fn receive(&mut self, m: WorkerMsg) {
        match m {
            WorkerMsg::Started { points } => self.total = points,
            WorkerMsg::Theory(t) => self.theory = t,
            WorkerMsg::Progress {
                index,
                velocity,
                scale,
                progress,
            } => {
                let steady = self.steady;
                let r = self.running.entry(index).or_default();
                r.velocity = velocity;
                r.fraction = progress.fraction;
                r.phase = phase_text(&progress, steady);
                r.scale = scale;
                r.pressure = progress.pressure;
                let k = match r.traces.iter().position(|t| t.run == progress.run) {
                    Some(k) => k,
                    None => {
                        if r.traces.len() >= MAX_TRACES {
                            let old = r.traces.iter().position(|t| t.finished).unwrap_or(0);
                            r.traces.remove(old);
                        }
                        r.traces.push(Trace {
                            run: progress.run,
                            scale,
                            pressure: progress.pressure,
                            started: Some(std::time::Instant::now()),
                            ..Default::default()
                        });
                        r.traces.len() - 1
                    }
                };
                let t = &mut r.traces[k];
                t.finished |= progress.finished;
                // The running point's trace, from the instantaneous values of each step (the
                // forces themselves arrive with the finished point).
                t.samples.push(Sample {
                    time: progress.time,
                    sliding_distance: progress.sliding_distance,
                    fx: f64::NAN,
                    fz: f64::NAN,
                    mu: progress.mu,
                    area: progress.area,
                });
                // with points solved side by side, the first running one is shown (not
                // whichever sent the last message)
                self.shown = self.running.keys().next().copied().or(Some(index));
            }
            WorkerMsg::PointDone {
                result,
                fields,
                whole_band,
            } => {
                self.running.remove(&result.index);
                if let (Some(w), Some(top)) = (whole_band, result.scales.first()) {
                    let shortest = result
                        .scales
                        .iter()
                        .map(|s| s.shortest_wavelength)
                        .fold(f64::INFINITY, f64::min);
                    self.whole_band.insert(
                        result.index,
                        WholeBandView::new(
                            Arc::from(w),
                            result.velocity,
                            top.scale,
                            result.pressure,
                            (top.window_length, shortest),
                        ),
                    );
                }
                if let (Some(f), Some(top)) = (fields, result.scales.first()) {
                    let meta = MicroMeta {
                        velocity: result.velocity,
                        scale: top.scale,
                        pressure: result.pressure,
                        whole_band: false,
                    };
                    self.fields
                        .insert((result.index, top.scale), LazyView::new(Arc::from(f), meta));
                }
                for sc in result.scales.iter().skip(1) {
                    if let Some(f) = &sc.fields {
                        let meta = MicroMeta {
                            velocity: result.velocity,
                            scale: sc.scale,
                            pressure: sc.pressure,
                            whole_band: false,
                        };
                        self.fields
                            .insert((result.index, sc.scale), LazyView::new(f.clone(), meta));
                    }
                }
                let i = self.points.partition_point(|p| p.index < result.index);
                self.points.insert(i, *result);
            }
            WorkerMsg::Finished { .. }
            | WorkerMsg::Failed(_)
            | WorkerMsg::Cancelled
            | WorkerMsg::Notice(_)
            | WorkerMsg::ConvergenceLevel(_)
            | WorkerMsg::ConvergenceDone(_)
            | WorkerMsg::FitDone(_) => {}
        }
    }

    /// (finished, total) points.
    pub fn progress_counts(&self) -> (usize, usize) {
        (self.points.len(), self.total)
    }

    /// Fraction of the whole run done.
    pub fn overall_fraction(&self) -> f64 {
        if self.total == 0 {
            return 0.0;
        }
        let running: f64 = self
            .running
            .values()
            .map(|r| r.fraction.clamp(0.0, 1.0))
            .sum();
        ((self.points.len() as f64 + running) / self.total as f64).min(1.0)
    }

    /// What the running point is doing, for the status line: "v = 1e-3 m/s · scale 1 table
    /// at 2.1 MPa · steady state, offset 2 of 4".
    pub fn activity(&self) -> Option<String> {
        let r = self.running.values().next_back()?;
        let scale = if self.n_scales > 1 {
            if r.scale < self.n_scales {
                format!(" · scale {} table at {}", r.scale, fmt_pressure(r.pressure))
            } else {
                format!(" · scale {} (coarsest)", r.scale)
            }
        } else {
            String::new()
        };
        // the solve reported last: its fraction and time so far give its time left
        let left = r
            .traces
            .iter()
            .rev()
            .find(|t| !t.finished)
            .and_then(|t| t.started)
            .map(|t0| super::time_left(t0.elapsed().as_secs_f64(), r.fraction))
            .filter(|l| !l.is_empty())
            .map(|l| format!(" (this solve{l})"))
            .unwrap_or_default();
        Some(format!(
            "v = {} m/s{scale} · {}{left}",
            format_number(r.velocity),
            r.phase
        ))
    }

    /// The finished point shown (the chosen one, else the last).
    fn shown_point(&self) -> Option<&VelocityResult> {
        self.shown
            .and_then(|i| self.points.iter().find(|p| p.index == i))
            .or(self.points.last())
    }

    /// The traces of the shown point: (velocity, [(label, samples, active)]).
    fn shown_traces(&self) -> Option<Traces<'_>> {
        let i = self.shown?;
        if let Some(r) = self.running.get(&i) {
            let traces = r
                .traces
                .iter()
                .map(|t| {
                    let label = if self.n_scales > 1 {
                        if t.scale < self.n_scales {
                            format!("scale {} at {}", t.scale, fmt_pressure(t.pressure))
                        } else {
                            format!("scale {} (coarsest)", t.scale)
                        }
                    } else {
                        "this run".to_string()
                    };
                    (label, t.samples.as_slice(), !t.finished)
                })
                .collect();
            return Some((r.velocity, traces));
        }
        self.points.iter().find(|p| p.index == i).map(|p| {
            let label = if self.n_scales > 1 {
                format!("scale {} (coarsest)", self.n_scales)
            } else {
                "this run".to_string()
            };
            (p.velocity, vec![(label, p.timeseries.as_slice(), true)])
        })
    }

    /// The runs on the plots: the comparison (without the current run's archived copy), then
    /// the current run.
    fn runs(&self) -> Vec<RunView<'_>> {
        let mut out = Vec::new();
        let n = self.history.len();
        for (k, h) in self.history.iter().enumerate() {
            if self.archived && k + 1 == n {
                continue;
            }
            out.push(RunView {
                label: &h.label,
                wet: h.wet,
                points: &h.points,
                theory: &h.theory,
                color: PALETTE[k % PALETTE.len()],
                extra: 0.0,
            });
        }
        if !self.points.is_empty() || self.active || !self.theory.is_empty() {
            let k = if self.archived { n - 1 } else { n };
            out.push(RunView {
                label: &self.label,
                wet: self.wet,
                points: &self.points,
                theory: &self.theory,
                color: PALETTE[k % PALETTE.len()],
                extra: 0.0,
            });
        }
        let n = out.len();
        for (i, r) in out.iter_mut().enumerate() {
            r.extra = (1.2 * (n - 1 - i) as f32).min(3.6);
        }
        out
    }

    /// Every curve of the friction plot, in drawing order.
    pub fn friction_curves(&self) -> Vec<Curve> {
        let runs = self.runs();
        let comparison = runs.len() > 1;
        // hysteresis dashed where it must be told from the total of a dry run
        let any_dry = runs.iter().any(|r| !r.wet);
        let mut out = Vec::new();
        for r in &runs {
            let name = |q: &str| {
                if comparison {
                    format!("{}: {q}", r.label)
                } else {
                    q.to_string()
                }
            };
            let pick = |single: Color32| if comparison { r.color } else { single };
            let mut measured =
                |q: &str, quantity: &str, color, dash, f: &dyn Fn(&VelocityResult) -> f64| {
                    let label = name(q);
                    out.push(Curve {
                        points: r
                            .points
                            .iter()
                            .map(|p| CurvePoint {
                                x: p.velocity,
                                y: f(p),
                                status: Some(p.diagnostics.status),
                                hover: Some(point_hover(&label, f(p), p)),
                            })
                            .collect(),
                        label,
                        quantity: quantity.into(),
                        run: r.label.to_string(),
                        color,
                        dash,
                        width: 2.0 + r.extra,
                        markers: true,
                        marker_radius: 3.5 + r.extra,
                        band: false,
                    });
                };
            let dash = |d: Dash| {
                if comparison && any_dry {
                    d
                } else {
                    Dash::Solid
                }
            };
            measured("μ_hys", "mu_hys", pick(HYS), dash(Dash::Dashed), &|p| {
                p.mu_hys
            });
            if !r.wet {
                measured("μ_adh", "mu_adh", pick(ADH), dash(Dash::Dotted), &|p| {
                    p.mu_adh
                });
                measured("μ_total", "mu_total", pick(TOTAL), Dash::Solid, &|p| {
                    p.mu_total
                });
            }
            let whole: Vec<CurvePoint> = r
                .points
                .iter()
                .filter_map(|p| {
                    p.diagnostics.whole_band.map(|w| CurvePoint {
                        x: p.velocity,
                        y: w.mu_hys,
                        status: None,
                        hover: None,
                    })
                })
                .collect();
            if !whole.is_empty() {
                out.push(Curve {
                    label: name("whole band μ_hys (one solve)"),
                    quantity: "mu_hys_whole_band".into(),
                    run: r.label.to_string(),
                    color: pick(WHOLE),
                    dash: Dash::Dashed,
                    width: 1.5,
                    markers: false,
                    marker_radius: 3.5,
                    band: false,
                    points: whole,
                });
            }
            if self.show_theory && !r.theory.is_empty() {
                out.push(Curve {
                    label: name("Persson 1D μ_hys"),
                    quantity: "mu_persson_1d".into(),
                    run: r.label.to_string(),
                    color: pick(PERSSON),
                    dash: Dash::Dotted,
                    width: 1.2,
                    markers: false,
                    marker_radius: 3.5,
                    band: false,
                    points: r
                        .theory
                        .iter()
                        .map(|t| CurvePoint {
                            x: t.velocity,
                            y: t.mu_persson_1d,
                            status: None,
                            hover: None,
                        })
                        .collect(),
                });
                let exact: Vec<CurvePoint> = r
                    .theory
                    .iter()
                    .filter_map(|t| {
                        t.mu_exact.map(|m| CurvePoint {
                            x: t.velocity,
                            y: m,
                            status: None,
                            hover: None,
                        })
                    })
                    .collect();
                if !exact.is_empty() {
                    out.push(Curve {
                        label: name("exact μ_hys (full contact)"),
                        quantity: "mu_exact".into(),
                        run: r.label.to_string(),
                        color: pick(EXACT),
                        dash: Dash::Solid,
                        width: 8.0 + r.extra,
                        markers: false,
                        marker_radius: 3.5,
                        band: true,
                        points: exact,
                    });
                }
            }
        }
        for m in &self.measured {
            let color = match m.condition {
                crate::measured::Condition::Dry => MEASURED_DRY,
                crate::measured::Condition::Wet => MEASURED_WET,
            };
            out.push(Curve {
                label: m.label.clone(),
                quantity: format!("mu_measured_{}", m.condition.name()),
                run: "measured".into(),
                color,
                dash: Dash::Solid,
                width: 0.0,
                markers: true,
                marker_radius: 4.0,
                band: false,
                points: m
                    .points
                    .iter()
                    .map(|p| CurvePoint {
                        x: p.velocity,
                        y: p.point.mu,
                        status: None,
                        hover: Some(format!(
                            "{}: μ = {} at v = {} m/s{} (file line {})",
                            m.label,
                            sig(p.point.mu, 4),
                            sig(p.velocity, 4),
                            match p.point.temperature {
                                Some(t) if (p.velocity / p.point.velocity - 1.0).abs() > 1e-12 => {
                                    format!(
                                        ", measured at {} m/s and {t} °C, shifted by WLF",
                                        sig(p.point.velocity, 4)
                                    )
                                }
                                _ => String::new(),
                            },
                            p.point.line
                        )),
                    })
                    .collect(),
            });
        }
        out
    }

    /// Every curve of the contact-area plot.
    pub fn area_curves(&self) -> Vec<Curve> {
        let runs = self.runs();
        let comparison = runs.len() > 1;
        let mut out = Vec::new();
        for r in &runs {
            let name = |q: &str| {
                if comparison {
                    format!("{}: {q}", r.label)
                } else {
                    q.to_string()
                }
            };
            let pick = |single: Color32| if comparison { r.color } else { single };
            let label = name("A/A0");
            out.push(Curve {
                points: r
                    .points
                    .iter()
                    .map(|p| CurvePoint {
                        x: p.velocity,
                        y: p.contact_area_ratio,
                        status: Some(p.diagnostics.status),
                        hover: Some(point_hover(&label, p.contact_area_ratio, p)),
                    })
                    .collect(),
                label,
                quantity: "contact_area_ratio".into(),
                run: r.label.to_string(),
                color: pick(HYS),
                dash: Dash::Solid,
                width: 2.0 + r.extra,
                markers: true,
                marker_radius: 3.5 + r.extra,
                band: false,
            });
            let whole: Vec<CurvePoint> = r
                .points
                .iter()
                .filter_map(|p| {
                    p.diagnostics.whole_band.map(|w| CurvePoint {
                        x: p.velocity,
                        y: w.contact_area_ratio,
                        status: None,
                        hover: None,
                    })
                })
                .collect();
            if !whole.is_empty() {
                out.push(Curve {
                    label: name("whole band A/A0 (one solve)"),
                    quantity: "contact_area_ratio_whole_band".into(),
                    run: r.label.to_string(),
                    color: pick(WHOLE),
                    dash: Dash::Dashed,
                    width: 1.5,
                    markers: false,
                    marker_radius: 3.5,
                    band: false,
                    points: whole,
                });
            }
            if self.show_theory && !r.theory.is_empty() {
                out.push(Curve {
                    label: name("Persson 1D A/A0"),
                    quantity: "area_persson_1d".into(),
                    run: r.label.to_string(),
                    color: pick(PERSSON),
                    dash: Dash::Dotted,
                    width: 1.2,
                    markers: false,
                    marker_radius: 3.5,
                    band: false,
                    points: r
                        .theory
                        .iter()
                        .map(|t| CurvePoint {
                            x: t.velocity,
                            y: t.area_persson_1d,
                            status: None,
                            hover: None,
                        })
                        .collect(),
                });
                let exact: Vec<CurvePoint> = r
                    .theory
                    .iter()
                    .filter_map(|t| {
                        t.area_exact.map(|a| CurvePoint {
                            x: t.velocity,
                            y: a,
                            status: None,
                            hover: None,
                        })
                    })
                    .collect();
                if !exact.is_empty() {
                    out.push(Curve {
                        label: name("exact A/A0"),
                        quantity: "area_exact".into(),
                        run: r.label.to_string(),
                        color: pick(EXACT),
                        dash: Dash::Solid,
                        width: 8.0 + r.extra,
                        markers: false,
                        marker_radius: 3.5,
                        band: true,
                        points: exact,
                    });
                }
            }
        }
        out
    }

    /// Whether the friction axis is logarithmic for these curves.
    pub fn friction_log(&self, curves: &[Curve]) -> bool {
        match self.mu_axis {
            AxisMode::Linear => false,
            AxisMode::Log => true,
            AxisMode::Auto => {
                let maxima: Vec<f64> = curves
                    .iter()
                    .filter(|c| c.markers && !self.hidden.contains(&c.label))
                    .map(|c| {
                        c.points
                            .iter()
                            .map(|p| p.y)
                            .filter(|y| y.is_finite())
                            .fold(0.0, f64::max)
                    })
                    .filter(|m| *m > 0.0)
                    .collect();
                let hi = maxima.iter().copied().fold(0.0, f64::max);
                let lo = maxima.iter().copied().fold(f64::INFINITY, f64::min);
                lo.is_finite() && hi > LOG_RATIO * lo
            }
        }
    }

    /// Paint the stale mark over a plot.
    fn stale_mark(&self, ui: &Ui, rect: egui::Rect) {
        if self.stale {
            ui.painter().text(
                rect.left_top() + vec2(48.0, 4.0),
                egui::Align2::LEFT_TOP,
                "stale: the scene was edited after this run",
                egui::FontId::proportional(13.0),
                WARN_COLOR,
            );
        }
    }

    pub fn ui(&mut self, ui: &mut Ui, export: &mut Option<&'static str>) {
        let total_h = ui.available_height();
        ui.horizontal(|ui| {
            heading(ui, "Friction vs sliding velocity");
            ui.checkbox(&mut self.show_theory, "theory overlay")
                .on_hover_text(
                    "Persson (1D line form) and, for a sinusoid in full contact, the exact result",
                );
            egui::ComboBox::new("mu_axis", "μ axis")
                .selected_text(match self.mu_axis {
                    AxisMode::Auto => "auto",
                    AxisMode::Linear => "linear",
                    AxisMode::Log => "log",
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.mu_axis, AxisMode::Auto, "auto")
                        .on_hover_text(format!(
                            "logarithmic when one curve exceeds another more than {LOG_RATIO}-fold"
                        ));
                    ui.selectable_value(&mut self.mu_axis, AxisMode::Linear, "linear");
                    ui.selectable_value(&mut self.mu_axis, AxisMode::Log, "log");
                });
            super::export_button(ui, "mu_v", export);
            super::export_button(ui, "mu_v_plot", export);
            if !self.history.is_empty() && ui.small_button("clear comparison").clicked() {
                self.history.clear();
                self.archived = false;
            }
        });
        if let Some(e) = &self.measured_error {
            ui.colored_label(ERROR_COLOR, format!("measured friction not drawn: {e}"));
        }
        let curves = self.friction_curves();
        let h = (total_h * 0.34).max(150.0);
        ui.horizontal(|ui| {
            let w = (ui.available_width() - LEGEND_W).max(200.0);
            ui.allocate_ui(vec2(w, h), |ui| self.mu_plot(ui, &curves, w, h));
            ui.vertical(|ui| {
                ui.set_width(LEGEND_W - 12.0);
                egui::ScrollArea::vertical()
                    .id_salt("mu_legend")
                    .max_height(h)
                    .show(ui, |ui| {
                        let entries: Vec<LegendEntry> =
                            curves.iter().map(Curve::legend_entry).collect();
                        if let Some(l) = legend(ui, &entries, &self.hidden)
                            && !self.hidden.remove(&l)
                        {
                            self.hidden.insert(l);
                        }
                        super::widgets::status_key(ui);
                    });
            });
        });
        self.budget_summary(ui);

        ui.columns(2, |cols| {
            let h = (total_h * 0.19).max(90.0);
            self.series_ui(&mut cols[0], h, export);
            self.area_ui(&mut cols[1], h, export);
        });

        self.block_ui(ui, export);
    }

    fn mu_plot(&self, ui: &mut Ui, curves: &[Curve], w: f32, h: f32) {
        let log = self.friction_log(curves);
        let xa = Ax::log("v", "m/s");
        let ya = if log {
            Ax::log("μ", "")
        } else {
            Ax::lin("μ", "")
        };
        let mut prepared = curves::prepare(curves, true, log, &self.hidden);
        let hover = std::mem::take(&mut prepared.hover);
        let mut extent = prepared.extent.clone();
        let running: Vec<f64> = self.running.values().map(|r| r.velocity.log10()).collect();
        let y0 = extent.first().map_or(0.0, |p| p[1]);
        extent.extend(running.iter().map(|x| [*x, y0]));
        let mut p = with_hover_texts(plot("mu_v_plot", &xa, &ya), &xa, &ya, hover)
            .width(w)
            .height(h);
        if !log {
            p = p.include_y(0.0);
        }
        let not_drawn = prepared.not_drawn;
        let resp = show_plot(ui, "mu_v_plot", non_degenerate(p, &extent), move |pu| {
            prepared.draw(pu);
            // Where the running points are.
            for x in running {
                pu.vline(
                    egui_plot::VLine::new("running", x)
                        .color(Color32::from_gray(120))
                        .style(LineStyle::dotted_loose()),
                );
            }
        });
        self.stale_mark(ui, resp.response.rect);
        if not_drawn > 0 {
            ui.painter().text(
                resp.response.rect.left_bottom() + vec2(48.0, -36.0),
                egui::Align2::LEFT_BOTTOM,
                format!("{not_drawn} value(s) ≤ 0 not drawn on the log axis"),
                egui::FontId::proportional(11.0),
                WARN_COLOR,
            );
        }
    }

    /// One line with the status counts of the current run, and the error budget per point.
    fn budget_summary(&self, ui: &mut Ui) {
        if self.points.is_empty() {
            return;
        }
        let count = |s: Status| {
            self.points
                .iter()
                .filter(|p| p.diagnostics.status == s)
                .count()
        };
        let (ok, warn, bad) = (
            count(Status::Ok),
            count(Status::Warning),
            count(Status::NotConverged),
        );
        let colour = if bad > 0 {
            ERROR_COLOR
        } else if warn > 0 {
            WARN_COLOR
        } else {
            ui.visuals().text_color()
        };
        egui::CollapsingHeader::new(
            RichText::new(format!(
                "Error budget: {ok} ok, {warn} warning, {bad} not converged"
            ))
            .color(colour),
        )
        .id_salt("error_budget")
        .show(ui, |ui| {
            egui::ScrollArea::vertical()
                .id_salt("budget_scroll")
                .max_height(160.0)
                .show(ui, |ui| {
                    for p in &self.points {
                        ui.label(
                            RichText::new(format!(
                                "v = {} m/s: {}",
                                format_number(p.velocity),
                                diagnostics_text(&p.diagnostics).replace('\n', " · ")
                            ))
                            .small(),
                        );
                    }
                });
        });
    }

    fn series_ui(&mut self, ui: &mut Ui, h: f32, export: &mut Option<&'static str>) {
        let traces: Option<OwnedTraces> = self.shown_traces().map(|(v, t)| {
            (
                v,
                t.into_iter().map(|(l, s, a)| (l, s.to_vec(), a)).collect(),
            )
        });
        let phase = self
            .shown
            .and_then(|i| self.running.get(&i))
            .map(|r| format!(" ({})", r.phase))
            .unwrap_or_default();
        let q = match self.series {
            SeriesQuantity::Mu => "μ",
            SeriesQuantity::Area => "A/A0",
        };
        let title = match &traces {
            Some((v, _)) if self.steady => format!(
                "{q} at v = {} m/s: steady state, one node passage{phase}",
                format_number(*v)
            ),
            Some((v, _)) => format!("{q}(t) at v = {} m/s{phase}", format_number(*v)),
            None => format!("{q}(t) of the running point"),
        };
        ui.horizontal(|ui| {
            heading(ui, &title);
        });
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.series, SeriesQuantity::Mu, "μ");
            ui.radio_value(&mut self.series, SeriesQuantity::Area, "A/A0");
            super::export_button(ui, "timeseries", export);
        });
        let f: fn(&Sample) -> f64 = match self.series {
            SeriesQuantity::Mu => |s| s.mu,
            SeriesQuantity::Area => |s| s.area,
        };
        let mut lines: Vec<(String, Vec<[f64; 2]>, bool)> = Vec::new();
        if let Some((_, t)) = &traces {
            for (label, s, active) in t {
                let pts: Vec<[f64; 2]> = s
                    .iter()
                    .filter(|s| s.sliding_distance > 0.0 && f(s).is_finite())
                    .map(|s| [s.sliding_distance * 1e3, f(s)])
                    .collect();
                lines.push((label.clone(), pts, *active));
            }
        }
        let all: Vec<[f64; 2]> = lines.iter().flat_map(|l| l.1.iter().copied()).collect();
        let xa = Ax::lin("s = v t", "mm");
        let ya = Ax::lin(q, "");
        let p = non_degenerate(plot("series_plot", &xa, &ya), &all)
            .height(h)
            .include_y(0.0);
        let n = lines.len();
        let resp = show_plot(ui, "series_plot", p, move |pu| {
            for (k, (label, pts, active)) in lines.into_iter().enumerate() {
                let c = PALETTE[(n - 1 - k) % PALETTE.len()];
                let c = if active { c } else { c.gamma_multiply(0.55) };
                pu.line(
                    egui_plot::Line::new(label, PlotPoints::new(pts))
                        .color(c)
                        .width(if active { 1.8 } else { 1.0 }),
                );
            }
        });
        self.stale_mark(ui, resp.response.rect);
    }

    fn area_ui(&mut self, ui: &mut Ui, h: f32, export: &mut Option<&'static str>) {
        ui.horizontal(|ui| {
            heading(ui, "Real contact area A/A0 vs velocity");
        });
        ui.horizontal(|ui| {
            super::export_button(ui, "area_v_plot", export);
        });
        let curves = self.area_curves();
        let positive: Vec<f64> = curves
            .iter()
            .filter(|c| c.markers)
            .flat_map(|c| c.points.iter().map(|p| p.y))
            .filter(|y| *y > 0.0 && y.is_finite())
            .collect();
        let hi = positive.iter().copied().fold(0.0, f64::max);
        let lo = positive.iter().copied().fold(f64::INFINITY, f64::min);
        let log = lo.is_finite() && hi > 30.0 * lo;
        let xa = Ax::log("v", "m/s");
        let ya = if log {
            Ax::log("A/A0", "")
        } else {
            Ax::lin("A/A0", "")
        };
        let mut prepared = curves::prepare(&curves, true, log, &self.hidden);
        let hover = std::mem::take(&mut prepared.hover);
        let mut p = non_degenerate(
            with_hover_texts(plot("area_v_plot", &xa, &ya), &xa, &ya, hover),
            &prepared.extent,
        )
        .height(h);
        if !log {
            p = p.include_y(0.0);
        }
        let resp = show_plot(ui, "area_v_plot", p, move |pu| prepared.draw(pu));
        self.stale_mark(ui, resp.response.rect);
    }

    /// The finer scales' windows of the shown point, offered as spans of the whole band's
    /// view (finest first).
    pub fn span_choices(&self) -> Vec<SpanChoice> {
        let Some(p) = self.shown_point() else {
            return Vec::new();
        };
        let window = p.scales.first().map_or(0.0, |s| s.window_length);
        let mut out: Vec<SpanChoice> = p
            .scales
            .iter()
            .skip(1)
            .filter(|s| s.window_length > 0.0 && s.window_length < window)
            .map(|s| SpanChoice {
                scale: s.scale,
                length: s.window_length,
            })
            .collect();
        out.sort_by_key(|c| c.scale);
        out
    }

    /// The span of the whole band's view chosen (of the shown point's finer scales).
    fn span_choice(&self) -> Option<SpanChoice> {
        let s = self.whole_band_span?;
        self.span_choices().into_iter().find(|c| c.scale == s)
    }

    /// Whether the block view shows the whole band (chosen, and the shown point has it).
    pub fn whole_band_shown(&self) -> bool {
        self.show_whole_band
            && self
                .shown_point()
                .is_some_and(|p| self.whole_band.contains_key(&p.index))
    }

    fn block_ui(&mut self, ui: &mut Ui, export: &mut Option<&'static str>) {
        let shown = self.shown_point().map(|p| (p.index, p.velocity));
        // the scales this point has views of, finest first
        let scales: Vec<usize> = shown
            .map(|(i, _)| {
                self.fields
                    .range((i, 0)..=(i, usize::MAX))
                    .map(|((_, s), _)| *s)
                    .collect()
            })
            .unwrap_or_default();
        let chosen = self
            .scale
            .filter(|s| scales.contains(s))
            .or(scales.first().copied());
        let whole = self.whole_band_shown();
        let whole_label = shown
            .and_then(|(i, _)| self.whole_band.get(&i))
            .map(|w| w.entry_label());
        let choices = self.span_choices();
        let span = self.span_choice();
        // the whole band's view of the chosen span, built (once per span) before its title
        let span_text = match (whole, shown) {
            (true, Some((i, _))) => self.whole_band.get_mut(&i).map(|w| {
                let (x0, x1) = w.view(span).x_range();
                match span {
                    Some(c) => format!(
                        " over {} at x = {} … {} (scale {}'s window)",
                        fmt_len(x1 - x0),
                        fmt_len(x0),
                        fmt_len(x1),
                        c.scale
                    ),
                    None => format!(" over the whole {} window", fmt_len(x1 - x0)),
                }
            }),
            _ => None,
        };
        ui.horizontal(|ui| {
            let title = match (shown, chosen, &span_text) {
                (Some((_, v)), _, Some(t)) => format!(
                    "Block of the whole band, one steady solve, at v = {} m/s{t}: dissipation \
                     density, road, contact pressure",
                    format_number(v)
                ),
                (Some((_, v)), Some(s), None) => format!(
                    "Block of scale {s} at v = {} m/s: dissipation density, road, contact pressure",
                    format_number(v)
                ),
                _ => "Micro block: dissipation density, road, contact pressure".into(),
            };
            heading(ui, &title);
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.log_colour, "log colour scale")
                .on_hover_text(format!(
                    "{} decades below the maximum: the weak dissipation of a coarse scale shows",
                    super::micro_view::LOG_DECADES
                ));
            super::export_button(ui, "pressure", export);
            super::export_button(ui, "dissipation", export);
            if !self.points.is_empty() {
                let current = shown.map_or(String::new(), |(_, v)| {
                    format!("v = {} m/s", format_number(v))
                });
                egui::ComboBox::new("micro_point", "point")
                    .selected_text(current)
                    .show_ui(ui, |ui| {
                        for p in &self.points {
                            ui.selectable_value(
                                &mut self.shown,
                                Some(p.index),
                                format!("v = {} m/s", format_number(p.velocity)),
                            );
                        }
                    });
            }
            if scales.len() > 1 || whole_label.is_some() {
                let point = self.shown_point();
                let label = |s: usize| {
                    let sr = point.and_then(|p| p.scales.iter().find(|x| x.scale == s));
                    match sr {
                        Some(x) => format!(
                            "scale {s}: {}–{} mm, p = {}",
                            sig(x.shortest_wavelength * 1e3, 3),
                            sig(x.longest_wavelength * 1e3, 3),
                            fmt_pressure(x.pressure)
                        ),
                        None => format!("scale {s}"),
                    }
                };
                let selected = match (&whole_label, chosen) {
                    (Some(w), _) if whole => w.clone(),
                    (_, Some(c)) => label(c),
                    _ => String::new(),
                };
                let mut pick = None;
                let mut pick_whole = false;
                egui::ComboBox::new("micro_scale", "scale")
                    .selected_text(selected)
                    .show_ui(ui, |ui| {
                        for &s in &scales {
                            if ui
                                .selectable_label(!whole && Some(s) == chosen, label(s))
                                .clicked()
                            {
                                pick = Some(s);
                            }
                        }
                        if let Some(w) = &whole_label
                            && ui
                                .selectable_label(whole, w)
                                .on_hover_text(
                                    "the whole band solved at once on the coarsest window \
                                     (beside the chain, for its coupling error)",
                                )
                                .clicked()
                        {
                            pick_whole = true;
                        }
                    });
                if pick.is_some() {
                    self.scale = pick;
                    self.show_whole_band = false;
                }
                if pick_whole {
                    self.show_whole_band = true;
                }
            }
        });
        if whole && let Some((i, _)) = shown {
            ui.horizontal(|ui| {
                let window = self.whole_band.get(&i).map_or(0.0, |w| {
                    let (a, b) = w.full.get().x_range();
                    b - a
                });
                let text = |c: Option<SpanChoice>| match c {
                    None => format!("whole window ({})", fmt_len(window)),
                    Some(c) => format!("scale {}'s window ({})", c.scale, fmt_len(c.length)),
                };
                let mut pick = None;
                egui::ComboBox::new("whole_band_span", "span")
                    .selected_text(text(span))
                    .show_ui(ui, |ui| {
                        for c in std::iter::once(None).chain(choices.iter().copied().map(Some)) {
                            if ui.selectable_label(c == span, text(c)).clicked() {
                                pick = Some(c.map(|c| c.scale));
                            }
                        }
                    })
                    .response
                    .on_hover_text(
                        "the whole band over the length of a finer scale's window, to set \
                         beside that scale's own block",
                    );
                if let Some(p) = pick {
                    self.whole_band_span = p;
                }
                if let (Some(c), Some(w)) = (self.span_choice(), self.whole_band.get_mut(&i)) {
                    w.place_ui(ui, c.length);
                }
            });
            if let Some(note) = self.whole_band.get(&i).and_then(|w| w.resolution_note()) {
                ui.label(RichText::new(note).small().weak());
            }
        }
        let (log, stale) = (self.log_colour, self.stale);
        let span = self.span_choice();
        let view = match shown {
            Some((i, _)) if whole => self.whole_band.get_mut(&i).map(|w| w.view(span)),
            Some((i, _)) => chosen.and_then(|s| self.fields.get_mut(&(i, s)).map(|v| v.get_mut())),
            None => None,
        };
        match view {
            Some(view) => {
                let h = ui.available_height().max(130.0);
                view.ui(ui, h, log, stale);
            }
            None => {
                ui.label(RichText::new("the fields appear when a point is finished").italics());
            }
        }
    }

    /// The block view on screen, if any.
    pub fn shown_view(&self) -> Option<&MicroView> {
        let p = self.shown_point()?;
        if self.whole_band_shown() {
            return self
                .whole_band
                .get(&p.index)
                .map(|w| w.shown(self.span_choice()));
        }
        let scales: Vec<usize> = self
            .fields
            .range((p.index, 0)..=(p.index, usize::MAX))
            .map(|((_, s), _)| *s)
            .collect();
        let s = self
            .scale
            .filter(|s| scales.contains(s))
            .or(scales.first().copied())?;
        self.fields.get(&(p.index, s)).map(|v| v.get())
    }

    /// The tables behind these plots: `mu_v` (the current run, as `rfx run` writes it, with its
    /// diagnostics), each plot's curves (`mu_v_plot`, `area_v_plot`), `theory`, the earlier
    /// runs (`comparison`, labelled, without the current run), the traces on screen
    /// (`timeseries`) and the block's fields (`pressure`, `dissipation`).
    pub fn tables(&self) -> Vec<Table> {
        let mut out = Vec::new();
        let mut mu = Table::new(
            "mu_v",
            &[
                "velocity_m_per_s",
                "pressure_pa",
                "mu_hys",
                "mu_adh",
                "mu_total",
                "contact_area_ratio",
                "mu_energy",
                "wall_seconds",
                "status",
                "energy_gap",
                "periodic_error",
                "table_error",
                "discretisation_error",
                "coupling_error",
                "whole_band_mu_hys",
                "whole_band_contact_area_ratio",
                "contact_residual",
                "warnings",
            ],
        );
        for p in &self.points {
            let d = &p.diagnostics;
            mu.push_cells(vec![
                p.velocity.into(),
                p.pressure.into(),
                p.mu_hys.into(),
                p.mu_adh.into(),
                p.mu_total.into(),
                p.contact_area_ratio.into(),
                p.mu_energy.into(),
                p.wall_seconds.into(),
                d.status.as_str().into(),
                d.energy_gap.into(),
                d.periodic_error.into(),
                d.table_error.into(),
                d.discretisation_error.into(),
                d.coupling_error.into(),
                d.whole_band.map(|w| w.mu_hys).into(),
                d.whole_band.map(|w| w.contact_area_ratio).into(),
                d.contact_residual.into(),
                d.warnings.join(" | ").into(),
            ]);
        }
        out.push(mu);
        out.push(curves::table(
            "mu_v_plot",
            "velocity_m_per_s",
            "mu",
            &self.friction_curves(),
        ));
        out.push(curves::table(
            "area_v_plot",
            "velocity_m_per_s",
            "contact_area_ratio",
            &self.area_curves(),
        ));
        if !self.theory.is_empty() {
            let mut t = Table::new(
                "theory",
                &[
                    "velocity_m_per_s",
                    "mu_persson_1d",
                    "area_persson_1d",
                    "mu_persson_2d",
                    "area_persson_2d",
                    "mu_exact",
                    "area_exact",
                ],
            );
            for p in &self.theory {
                t.push(vec![
                    p.velocity,
                    p.mu_persson_1d,
                    p.area_persson_1d,
                    p.mu_persson_2d,
                    p.area_persson_2d,
                    p.mu_exact.unwrap_or(f64::NAN),
                    p.area_exact.unwrap_or(f64::NAN),
                ]);
            }
            out.push(t);
        }
        let n = self.history.len();
        let earlier: Vec<&RunSeries> = self
            .history
            .iter()
            .enumerate()
            .filter(|(k, _)| !(self.archived && k + 1 == n))
            .map(|(_, h)| h)
            .collect();
        if !earlier.is_empty() {
            let mut t = Table::new(
                "comparison",
                &[
                    "run",
                    "velocity_m_per_s",
                    "pressure_pa",
                    "mu_hys",
                    "mu_adh",
                    "mu_total",
                    "contact_area_ratio",
                    "status",
                ],
            );
            for run in earlier {
                for p in &run.points {
                    t.push_cells(vec![
                        run.label.as_str().into(),
                        p.velocity.into(),
                        p.pressure.into(),
                        p.mu_hys.into(),
                        p.mu_adh.into(),
                        p.mu_total.into(),
                        p.contact_area_ratio.into(),
                        p.diagnostics.status.as_str().into(),
                    ]);
                }
            }
            out.push(t);
        }
        if let Some((v, traces)) = self.shown_traces() {
            let mut t = Table::new(
                "timeseries",
                &[
                    "trace",
                    "velocity_m_per_s",
                    "time_s",
                    "sliding_distance_m",
                    "fx_n_per_m",
                    "fz_n_per_m",
                    "mu",
                    "contact_area_ratio",
                ],
            );
            for (label, samples, _) in traces {
                for s in samples {
                    t.push_cells(vec![
                        Cell::from(label.as_str()),
                        v.into(),
                        s.time.into(),
                        s.sliding_distance.into(),
                        s.fx.into(),
                        s.fz.into(),
                        s.mu.into(),
                        s.area.into(),
                    ]);
                }
            }
            out.push(t);
        }
        match self.shown_view() {
            Some(view) => {
                out.push(view.pressure_table());
                out.push(view.dissipation_table());
            }
            None => {
                if let Some(p) = self.shown_point() {
                    // no fields kept: the coarsest scale's pressure of the result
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
                    let scale = p.scales.first().map_or(1, |s| s.scale) as f64;
                    for (x, pr) in &p.pressure_field {
                        t.push(vec![p.velocity, scale, p.pressure, *x, *pr, f64::NAN]);
                    }
                    out.push(t);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(run: u64, mu: f64, finished: bool) -> WorkerMsg {
        WorkerMsg::Progress {
            index: 0,
            velocity: 1e-3,
            scale: 1,
            progress: Progress {
                phase: Phase::Sliding,
                step: 1,
                fraction: 0.5,
                least_fraction: 1.0,
                time: mu,
                sliding_distance: mu,
                mu,
                area: 0.5,
                run,
                pressure: 1e5 * run as f64,
                finished,
                repeated_at: None,
            },
        }
    }

    /// Regression: the table points of a multi-scale point run in parallel, and their reports
    /// were drawn as one trace (lines jumping between runs); then every new table pressure
    /// cleared the trace of the one before. Each run keeps its own trace.
    #[test]
    fn each_run_keeps_its_own_trace() {
        let mut p = ResultsPanel::default();
        for (run, mu) in [(1, 0.1), (2, 0.9), (1, 0.2), (2, 0.8), (1, 0.3)] {
            p.receive(msg(run, mu, false));
        }
        let r = &p.running[&0];
        let mus = |k: usize| -> Vec<f64> { r.traces[k].samples.iter().map(|s| s.mu).collect() };
        assert_eq!(mus(0), vec![0.1, 0.2, 0.3]);
        assert_eq!(mus(1), vec![0.9, 0.8]);
        assert_eq!(r.traces[0].pressure, 1e5);
        // run 1 ends, run 3 starts: runs 1 and 2 stay
        p.receive(msg(1, 0.35, true));
        p.receive(msg(3, 0.7, false));
        let r = &p.running[&0];
        assert_eq!(r.traces.len(), 3);
        assert!(r.traces[0].finished);
        assert_eq!(r.traces[0].samples.len(), 4);
        assert_eq!(r.traces[2].pressure, 3e5);
    }

    #[test]
    fn steady_progress_says_offsets_not_sliding() {
        let p = Progress {
            phase: Phase::Sliding,
            step: 2,
            fraction: 0.5,
            least_fraction: 1.0,
            time: 0.0,
            sliding_distance: 0.0,
            mu: 0.1,
            area: 0.5,
            run: 1,
            pressure: 1e5,
            finished: false,
            repeated_at: None,
        };
        assert_eq!(phase_text(&p, true), "steady state, offset 2 of 4");
        assert_eq!(phase_text(&p, false), "sliding 50 %");
        let repeated = Progress {
            repeated_at: Some(32),
            ..p
        };
        assert_eq!(
            phase_text(&repeated, false),
            "sliding 50 %, repeated at 32 steps per wavelength"
        );
    }
}
