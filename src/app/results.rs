//! Live results: mu_hys, mu_adh, mu_total vs velocity growing point by point (with the analytic
//! overlay and earlier runs for comparison), mu(t) and A/A0(t) of the running point, and the
//! micro block of a finished point.

use eframe::egui;
use std::collections::BTreeMap;

use egui::{Color32, RichText, Ui};
use egui_plot::{Legend, Line, LineStyle, MarkerShape, Plot, PlotPoints, Points};

use super::export::Table;
use super::micro_view::MicroView;
use super::widgets::{format_number, heading, log_x_plot, non_degenerate, sig};
use super::worker::WorkerMsg;
use crate::scene::Scene;
use crate::solver::Sample;
use crate::sweep::VelocityResult;
use crate::theory::TheoryPoint;

/// The point being computed.
#[derive(Debug, Clone, Default)]
pub struct RunningPoint {
    pub velocity: f64,
    pub fraction: f64,
    pub phase: String,
    pub samples: Vec<Sample>,
    /// The FE run the trace follows (a multi-scale point runs several at once: the trace keeps
    /// to one until it finishes, then takes up the next one that reports).
    pub follow: Option<u64>,
    /// Scale number and nominal pressure (Pa) of the followed run.
    pub scale: usize,
    pub pressure: f64,
}

/// A finished run kept for comparison.
#[derive(Debug, Clone)]
pub struct RunSeries {
    pub label: String,
    pub wet: bool,
    pub points: Vec<VelocityResult>,
}

pub struct ResultsPanel {
    /// Finished points of the current run, ordered by velocity index.
    pub points: Vec<VelocityResult>,
    /// Number of points of the current run.
    pub total: usize,
    /// Points in progress (index -> state).
    pub running: BTreeMap<usize, RunningPoint>,
    /// Index of the point whose time series is shown.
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
    /// pressure.
    pub fields: BTreeMap<(usize, usize), MicroView>,
    /// The scale shown in the block view (PHYSICS.md numbering, 1 = finest); `None`: the finest
    /// the point has.
    pub scale: Option<usize>,
    /// Scales of the current run's scene.
    pub n_scales: usize,
    /// The current run's scene is solved for its steady state (small strain): its time series
    /// is one node passage of a state that does not change otherwise.
    pub steady: bool,
    /// The current run is also the last entry of `history` (drawn once, as the current run).
    archived: bool,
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
            n_scales: 1,
            steady: false,
            archived: false,
        }
    }
}

const COLORS: [Color32; 6] = [
    Color32::from_rgb(230, 159, 0),
    Color32::from_rgb(86, 180, 233),
    Color32::from_rgb(0, 158, 115),
    Color32::from_rgb(204, 121, 167),
    Color32::from_rgb(240, 228, 66),
    Color32::from_rgb(213, 94, 0),
];

impl ResultsPanel {
    /// A new run of `scene` begins.
    pub fn begin(&mut self, scene: &Scene, label: Option<String>) {
        self.points.clear();
        self.running.clear();
        self.theory.clear();
        self.fields.clear();
        self.shown = None;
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
        self.shown = None;
        self.total = 0;
        self.active = false;
    }

    /// The run ended; a complete run joins the comparison.
    pub fn finish(&mut self, complete: bool) {
        self.active = false;
        self.running.clear();
        if complete && !self.points.is_empty() {
            self.archived = true;
            self.history.push(RunSeries {
                label: self.label.clone(),
                wet: self.wet,
                points: self.points.clone(),
            });
            if self.history.len() > COLORS.len() {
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
                let r = self.running.entry(index).or_default();
                r.velocity = velocity;
                if r.follow.is_none() {
                    r.follow = Some(progress.run);
                    r.samples.clear();
                    r.scale = scale;
                    r.pressure = progress.pressure;
                }
                if r.follow != Some(progress.run) {
                    return;
                }
                if progress.finished {
                    r.follow = None;
                    return;
                }
                r.fraction = progress.fraction;
                r.phase = progress.phase.to_string();
                // The running point's trace, from the instantaneous values of each step (the
                // forces themselves arrive with the finished point).
                r.samples.push(Sample {
                    time: progress.time,
                    sliding_distance: progress.sliding_distance,
                    fx: f64::NAN,
                    fz: f64::NAN,
                    mu: progress.mu,
                    area: progress.area,
                });
                self.shown = Some(index);
            }
            WorkerMsg::PointDone { result, fields } => {
                self.running.remove(&result.index);
                if let (Some(f), Some(top)) = (fields, result.scales.first()) {
                    self.fields
                        .insert((result.index, top.scale), MicroView::from_result(&f));
                }
                for sc in result.scales.iter().skip(1) {
                    if let Some(f) = &sc.fields {
                        self.fields
                            .insert((result.index, sc.scale), MicroView::from_result(f));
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
            | WorkerMsg::ConvergenceDone(_) => {}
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

    /// The time series of the shown point: live samples if running, else the finished result's.
    fn shown_series(&self) -> Option<(f64, &[Sample])> {
        let i = self.shown?;
        if let Some(r) = self.running.get(&i) {
            return Some((r.velocity, &r.samples));
        }
        self.points
            .iter()
            .find(|p| p.index == i)
            .map(|p| (p.velocity, p.timeseries.as_slice()))
    }

    pub fn ui(&mut self, ui: &mut Ui, export: &mut Option<&'static str>) {
        let total_h = ui.available_height();
        ui.horizontal(|ui| {
            heading(ui, "Friction vs sliding velocity");
            ui.checkbox(&mut self.show_theory, "theory overlay")
                .on_hover_text(
                    "Persson (1D line form) and, for a sinusoid in full contact, the exact result",
                );
            super::export_button(ui, "mu_v", export);
            if !self.history.is_empty() && ui.small_button("clear comparison").clicked() {
                self.history.clear();
            }
        });
        self.mu_plot(ui, (total_h * 0.34).max(180.0));

        ui.columns(2, |cols| {
            let h = (total_h * 0.18).max(110.0);
            let phase = self
                .shown
                .and_then(|i| self.running.get(&i))
                .map(|r| {
                    if self.n_scales > 1 {
                        format!(
                            " ({}, scale {} at {} MPa)",
                            r.phase,
                            r.scale,
                            sig(r.pressure * 1e-6, 3)
                        )
                    } else {
                        format!(" ({})", r.phase)
                    }
                })
                .unwrap_or_default();
            let title = match self.shown_series() {
                Some((v, _)) if self.steady => format!(
                    "μ at v = {} m/s: steady state, one node passage",
                    format_number(v)
                ),
                Some((v, _)) => format!("μ(t) at v = {} m/s{phase}", format_number(v)),
                None => "μ(t) of the running point".into(),
            };
            cols[0].horizontal(|ui| {
                heading(ui, &title);
                super::export_button(ui, "timeseries", export);
            });
            self.series_plot(&mut cols[0], "mu_t", "μ", h, |s| s.mu);
            cols[1].horizontal(|ui| {
                heading(ui, "Real contact area A/A0(t)");
            });
            self.series_plot(&mut cols[1], "area_t", "A/A0", h, |s| s.area);
        });

        ui.horizontal(|ui| {
            heading(
                ui,
                "Micro block: dissipation density, road, contact pressure",
            );
            super::export_button(ui, "pressure", export);
            if !self.points.is_empty() {
                let current = self
                    .shown
                    .and_then(|i| self.points.iter().find(|p| p.index == i))
                    .or(self.points.last())
                    .map_or(String::new(), |p| {
                        format!("v = {} m/s", format_number(p.velocity))
                    });
                egui::ComboBox::from_id_salt("micro_point")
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
        });
        let shown_done = self
            .shown
            .and_then(|i| self.points.iter().find(|p| p.index == i))
            .or(self.points.last());
        // the scales this point has views of, finest first
        let scales: Vec<usize> = shown_done
            .map(|p| {
                self.fields
                    .range((p.index, 0)..=(p.index, usize::MAX))
                    .map(|((_, s), _)| *s)
                    .collect()
            })
            .unwrap_or_default();
        if scales.len() > 1 {
            let chosen = self
                .scale
                .filter(|s| scales.contains(s))
                .unwrap_or(scales[0]);
            let label = |s: usize| {
                let sr = shown_done.and_then(|p| p.scales.iter().find(|x| x.scale == s));
                match sr {
                    Some(x) => format!(
                        "scale {s}: {}–{} mm, p = {} MPa",
                        sig(x.shortest_wavelength * 1e3, 3),
                        sig(x.longest_wavelength * 1e3, 3),
                        sig(x.pressure * 1e-6, 3)
                    ),
                    None => format!("scale {s}"),
                }
            };
            ui.horizontal(|ui| {
                egui::ComboBox::new("micro_scale", "block of scale")
                    .selected_text(label(chosen))
                    .show_ui(ui, |ui| {
                        for &s in &scales {
                            if ui.selectable_label(s == chosen, label(s)).clicked() {
                                self.scale = Some(s);
                            }
                        }
                    });
            });
        }
        let chosen = self
            .scale
            .filter(|s| scales.contains(s))
            .or(scales.first().copied());
        match shown_done.and_then(|p| chosen.and_then(|s| self.fields.get(&(p.index, s)))) {
            Some(view) => {
                let h = ui.available_height().max(160.0);
                view.ui(ui, h);
            }
            None => {
                ui.label(RichText::new("the fields appear when a point is finished").italics());
            }
        }
    }

    fn mu_plot(&self, ui: &mut Ui, height: f32) {
        let lg = |v: f64| v.log10();
        let all: Vec<[f64; 2]> = self
            .points
            .iter()
            .map(|p| [lg(p.velocity), p.mu_total])
            .chain(self.running.values().map(|r| [lg(r.velocity), 0.0]))
            .chain(
                self.theory
                    .iter()
                    .map(|t| [lg(t.velocity), t.mu_persson_1d]),
            )
            .chain(
                self.history
                    .iter()
                    .flat_map(|h| h.points.iter().map(|p| [lg(p.velocity), p.mu_total])),
            )
            .collect();
        non_degenerate(log_x_plot("mu_v_plot"), &all)
            .height(height)
            .x_axis_label("v (m/s)")
            .y_axis_label("μ")
            .legend(Legend::default())
            .include_y(0.0)
            .show(ui, |pu| {
                let skip = if self.archived {
                    self.history.len().checked_sub(1)
                } else {
                    None
                };
                for (k, run) in self.history.iter().enumerate() {
                    if Some(k) == skip {
                        continue;
                    }
                    let c = COLORS[k % COLORS.len()].gamma_multiply(0.7);
                    let pts: Vec<[f64; 2]> = run
                        .points
                        .iter()
                        .map(|p| [lg(p.velocity), p.mu_total])
                        .collect();
                    pu.line(
                        Line::new(format!("{} μ_total", run.label), PlotPoints::new(pts))
                            .color(c)
                            .style(LineStyle::dashed_dense()),
                    );
                }
                let series = |f: &dyn Fn(&VelocityResult) -> f64| -> Vec<[f64; 2]> {
                    self.points.iter().map(|p| [lg(p.velocity), f(p)]).collect()
                };
                let hys = series(&|p| p.mu_hys);
                pu.line(
                    Line::new("μ_hys", PlotPoints::new(hys.clone()))
                        .color(Color32::LIGHT_BLUE)
                        .width(2.0),
                );
                pu.points(
                    Points::new("μ_hys", PlotPoints::new(hys))
                        .color(Color32::LIGHT_BLUE)
                        .radius(3.5)
                        .shape(MarkerShape::Circle),
                );
                if !self.wet {
                    let adh = series(&|p| p.mu_adh);
                    pu.line(
                        Line::new("μ_adh", PlotPoints::new(adh.clone()))
                            .color(Color32::LIGHT_GREEN)
                            .width(2.0),
                    );
                    pu.points(
                        Points::new("μ_adh", PlotPoints::new(adh))
                            .color(Color32::LIGHT_GREEN)
                            .radius(3.5),
                    );
                    let tot = series(&|p| p.mu_total);
                    pu.line(
                        Line::new("μ_total", PlotPoints::new(tot.clone()))
                            .color(Color32::WHITE)
                            .width(2.5),
                    );
                    pu.points(
                        Points::new("μ_total", PlotPoints::new(tot))
                            .color(Color32::WHITE)
                            .radius(3.5),
                    );
                }
                if self.show_theory && !self.theory.is_empty() {
                    let p1: Vec<[f64; 2]> = self
                        .theory
                        .iter()
                        .map(|t| [lg(t.velocity), t.mu_persson_1d])
                        .collect();
                    pu.line(
                        Line::new("Persson 1D μ_hys", PlotPoints::new(p1))
                            .color(Color32::GOLD)
                            .style(LineStyle::dashed_loose()),
                    );
                    let ex: Vec<[f64; 2]> = self
                        .theory
                        .iter()
                        .filter_map(|t| t.mu_exact.map(|m| [lg(t.velocity), m]))
                        .collect();
                    if !ex.is_empty() {
                        pu.line(
                            Line::new("exact (full contact)", PlotPoints::new(ex))
                                .color(Color32::RED)
                                .style(LineStyle::dotted_dense()),
                        );
                    }
                }
                // Where the running points are.
                for r in self.running.values() {
                    pu.vline(
                        egui_plot::VLine::new("running", lg(r.velocity))
                            .color(Color32::from_gray(120))
                            .style(LineStyle::dotted_loose()),
                    );
                }
            });
    }

    fn series_plot(&self, ui: &mut Ui, id: &str, name: &str, height: f32, f: fn(&Sample) -> f64) {
        let pts: Vec<[f64; 2]> = self
            .shown_series()
            .map(|(_, s)| {
                s.iter()
                    .filter(|s| s.sliding_distance > 0.0)
                    .map(|s| [s.sliding_distance * 1e3, f(s)])
                    .collect()
            })
            .unwrap_or_default();
        non_degenerate(Plot::new(id.to_string()), &pts)
            .height(height)
            .x_axis_label("sliding distance s = v t (mm)")
            .y_axis_label(name)
            .include_y(0.0)
            .show(ui, |pu| {
                pu.line(
                    Line::new(name.to_string(), PlotPoints::new(pts)).color(Color32::LIGHT_BLUE),
                );
            });
    }

    /// The tables behind these plots.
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
            ],
        );
        for p in &self.points {
            mu.push(vec![
                p.velocity,
                p.pressure,
                p.mu_hys,
                p.mu_adh,
                p.mu_total,
                p.contact_area_ratio,
                p.mu_energy,
                p.wall_seconds,
            ]);
        }
        out.push(mu);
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
                ]);
            }
            out.push(t);
        }
        if let Some((_, s)) = self.shown_series() {
            let mut t = Table::new(
                "timeseries",
                &[
                    "time_s",
                    "sliding_distance_m",
                    "fx_n_per_m",
                    "fz_n_per_m",
                    "mu",
                    "contact_area_ratio",
                ],
            );
            for s in s {
                t.push(vec![s.time, s.sliding_distance, s.fx, s.fz, s.mu, s.area]);
            }
            out.push(t);
        }
        let shown = self
            .shown
            .and_then(|i| self.points.iter().find(|p| p.index == i))
            .or(self.points.last());
        if let Some(p) = shown {
            let mut t = Table::new("pressure", &["x_m", "pressure_pa"]);
            for (x, pr) in &p.pressure_field {
                t.push(vec![*x, *pr]);
            }
            out.push(t);
        }
        for (k, run) in self.history.iter().enumerate() {
            let mut t = Table::new(
                &format!("comparison_{}", k + 1),
                &[
                    "velocity_m_per_s",
                    "mu_hys",
                    "mu_adh",
                    "mu_total",
                    "contact_area_ratio",
                ],
            );
            for p in &run.points {
                t.push(vec![
                    p.velocity,
                    p.mu_hys,
                    p.mu_adh,
                    p.mu_total,
                    p.contact_area_ratio,
                ]);
            }
            out.push(t);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{Phase, Progress};

    fn msg(run: u64, mu: f64, finished: bool) -> WorkerMsg {
        WorkerMsg::Progress {
            index: 0,
            velocity: 1e-3,
            scale: 1,
            progress: Progress {
                phase: Phase::Sliding,
                step: 1,
                fraction: 0.5,
                time: mu,
                sliding_distance: mu,
                mu,
                area: 0.5,
                run,
                pressure: 1e5 * run as f64,
                finished,
            },
        }
    }

    /// Regression: the table points of a multi-scale point run in parallel, and their reports
    /// were drawn as one trace (lines jumping between runs).
    #[test]
    fn the_running_trace_follows_one_run_at_a_time() {
        let mut p = ResultsPanel::default();
        for (run, mu) in [(1, 0.1), (2, 0.9), (1, 0.2), (2, 0.8), (1, 0.3)] {
            p.receive(msg(run, mu, false));
        }
        let r = &p.running[&0];
        let mus: Vec<f64> = r.samples.iter().map(|s| s.mu).collect();
        assert_eq!(mus, vec![0.1, 0.2, 0.3]);
        assert_eq!(r.pressure, 1e5);
        // run 1 ends: the next report (run 2) starts a new trace
        p.receive(msg(1, 0.3, true));
        p.receive(msg(2, 0.7, false));
        let r = &p.running[&0];
        let mus: Vec<f64> = r.samples.iter().map(|s| s.mu).collect();
        assert_eq!(mus, vec![0.7]);
        assert_eq!(r.pressure, 2e5);
    }
}
