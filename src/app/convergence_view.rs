//! The "Convergence" window: error against run time for the current scene.
//!
//! The study itself is [`crate::convergence::study`] (what `rfx convergence` runs) on its own
//! background job ([`worker::start_convergence`]); each finished level arrives as a
//! [`WorkerMsg::ConvergenceLevel`], the Richardson estimates with [`WorkerMsg::ConvergenceDone`].
//! The window names the velocity, pressure and temperature studied (the scene's first velocity),
//! plots the estimated error (and the true error, where the scene has an exact answer) against
//! wall seconds on log axes, with the table of levels below and its CSV. A steady solve has no
//! time steps, so its table gives elements per wavelength only.

use eframe::egui;
use egui::{Color32, RichText, Ui};
use egui_plot::{Legend, Line, LineStyle, MarkerShape, PlotPoints, Points};

use super::export::Table;
use super::widgets::{
    Ax, ERROR_COLOR, fmt_pressure, format_number, non_degenerate, plot, show_plot, sig,
};
use super::worker::{self, RunHandle, WorkerMsg};
use crate::convergence::{Level, Study};
use crate::scene::Scene;

/// State of the convergence window.
#[derive(Default)]
pub struct ConvergencePanel {
    /// Whether the window is shown.
    pub open: bool,
    /// The running (or last) study job.
    pub run: Option<RunHandle>,
    /// Levels finished so far (coarsest first); their estimates are filled in when the study ends.
    pub levels: Vec<Level>,
    /// The finished study (estimates, observed order).
    pub study: Option<Study>,
    /// Last status line ("level 2 of 5 …", "finished", the failure).
    pub status: String,
    /// Whether the last study failed.
    pub failed: bool,
    /// What was studied: "v = 1e-3 m/s, p0 = 500 kPa, 20 °C, <scene>".
    pub subject: String,
    /// The study's velocity (m/s) and pressure (Pa).
    pub velocity: f64,
    pub pressure: f64,
    /// The scene is solved for its steady state (no time steps).
    pub steady: bool,
    /// An export of the table was asked for.
    pub export: Option<&'static str>,
}

impl ConvergencePanel {
    pub fn is_running(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.is_finished())
    }

    /// Open the window and start the study of `scene` (a running one is cancelled first).
    pub fn start(&mut self, scene: Scene, ctx: &egui::Context) {
        self.cancel();
        self.open = true;
        self.levels.clear();
        self.study = None;
        self.failed = false;
        self.velocity = scene.conditions.velocities[0];
        self.pressure = scene.conditions.pressure;
        self.steady = crate::solver::steady::solves(&scene.numerics);
        self.subject = format!(
            "v = {} m/s (the scene's first velocity), p0 = {}, T = {} °C, {}",
            format_number(self.velocity),
            fmt_pressure(self.pressure),
            format_number(scene.conditions.temperature),
            super::scene_title(&scene.file)
        );
        self.status = format!(
            "running {} levels …",
            crate::convergence::LEVEL_FACTORS.len()
        );
        self.run = Some(worker::start_convergence(scene, ctx.clone()));
    }

    pub fn cancel(&mut self) {
        if let Some(r) = &mut self.run
            && !r.is_finished()
        {
            r.cancel();
        }
    }

    /// Take in the job's messages (never blocks).
    pub fn drain(&mut self) {
        let Some(run) = &mut self.run else {
            return;
        };
        let elapsed = run.elapsed();
        for m in run.drain() {
            match m {
                WorkerMsg::ConvergenceLevel(l) => {
                    self.status = format!(
                        "level {} of {} done ({:.1} s)",
                        l.level + 1,
                        crate::convergence::LEVEL_FACTORS.len(),
                        elapsed
                    );
                    self.levels.push(*l);
                }
                WorkerMsg::ConvergenceDone(st) => {
                    self.levels = st.levels.clone();
                    self.study = Some(*st);
                }
                WorkerMsg::Finished { wall_seconds } => {
                    self.status = format!("finished in {wall_seconds:.1} s");
                }
                WorkerMsg::Failed(e) => {
                    self.failed = true;
                    self.status = format!("failed: {e}");
                }
                WorkerMsg::Cancelled => self.status = format!("cancelled after {elapsed:.1} s"),
                _ => {}
            }
        }
    }

    /// Draw the window (when open).
    pub fn window(&mut self, ctx: &egui::Context, scene: Option<&Scene>) {
        self.drain();
        if self.is_running() {
            ctx.request_repaint_after(std::time::Duration::from_millis(250));
        }
        let mut open = self.open;
        // to the right, below the tool bar: the Run button and the friction plot's header stay
        // free
        let screen = ctx.content_rect();
        egui::Window::new("Convergence")
            .open(&mut open)
            .default_pos([screen.max.x - 700.0, screen.min.y + 130.0])
            .default_size([680.0, 560.0])
            .show(ctx, |ui| self.ui(ui, scene));
        self.open = open;
    }

    fn ui(&mut self, ui: &mut Ui, scene: Option<&Scene>) {
        let ctx = ui.ctx().clone();
        ui.horizontal(|ui| {
            let running = self.is_running();
            if ui
                .add_enabled(
                    !running && scene.is_some(),
                    egui::Button::new("Start study"),
                )
                .on_hover_text(
                    "The current scene at 5 resolutions (x0.5 … x2 mesh and time step), first velocity",
                )
                .clicked()
                && let Some(s) = scene
            {
                self.start(s.clone(), &ctx);
            }
            if ui
                .add_enabled(running, egui::Button::new("Cancel study"))
                .clicked()
            {
                self.cancel();
            }
            let colour = if self.failed {
                ERROR_COLOR
            } else {
                Color32::GRAY
            };
            ui.label(RichText::new(&self.status).color(colour));
            if !self.levels.is_empty() {
                super::export_button(ui, "convergence", &mut self.export);
            }
        });
        if !self.subject.is_empty() {
            ui.label(format!("study at {}", self.subject));
        }
        if let Some(st) = &self.study {
            ui.label(format!(
                "observed order {} · extrapolated μ_hys {}{}",
                st.observed_order
                    .map_or("none".into(), |p| format!("{p:.2}")),
                sig(st.extrapolated_mu_hys, 5),
                st.exact_mu_hys
                    .map_or(String::new(), |x| format!(" · exact {}", sig(x, 5)))
            ));
        }
        self.plot(ui);
        self.table(ui);
    }

    /// Error against seconds, log10 on both axes.
    fn plot(&self, ui: &mut Ui) {
        let lg = |v: f64| v.log10();
        let series = |f: &dyn Fn(&Level) -> Option<f64>| -> Vec<[f64; 2]> {
            self.levels
                .iter()
                .filter_map(|l| f(l).map(|e| (l.wall_seconds, e)))
                .filter(|(s, e)| *s > 0.0 && *e > 1e-12 && e.is_finite())
                .map(|(s, e)| [lg(s), lg(e)])
                .collect()
        };
        let est = series(&|l| Some(l.error_estimate));
        let truth = series(&|l| l.exact_error);
        let area_est = series(&|l| Some(l.area_error_estimate));
        let area_truth = series(&|l| l.area_exact_error);
        let all: Vec<[f64; 2]> = [&est, &truth, &area_est, &area_truth]
            .iter()
            .flat_map(|v| v.iter().copied())
            .collect();
        ui.label(RichText::new("relative error against wall time (log-log)").strong());
        let (xa, ya) = (Ax::log("wall time", "s"), Ax::log("relative error", ""));
        let pl = non_degenerate(plot("convergence_plot", &xa, &ya), &all)
            .legend(Legend::default().position(egui_plot::Corner::RightTop))
            .height(260.0);
        show_plot(ui, "convergence_plot", pl, move |p| {
            let blue = Color32::from_rgb(0, 114, 178);
            let orange = Color32::from_rgb(213, 94, 0);
            for (name, pts, colour, dashed) in [
                ("μ_hys estimated error", &est, blue, false),
                ("μ_hys true error", &truth, blue, true),
                ("A/A0 estimated error", &area_est, orange, false),
                ("A/A0 true error", &area_truth, orange, true),
            ] {
                if pts.is_empty() {
                    continue;
                }
                let mut line = Line::new(name, PlotPoints::new(pts.clone())).color(colour);
                if dashed {
                    line = line.style(LineStyle::dashed_loose());
                }
                p.line(line);
                p.points(
                    Points::new(name, PlotPoints::new(pts.clone()))
                        .color(colour)
                        .shape(MarkerShape::Circle)
                        .radius(3.0),
                );
            }
        });
    }

    /// One row per level: resolution, seconds, values, estimates, true errors.
    fn table(&self, ui: &mut Ui) {
        let pct = |v: f64| {
            if v.is_finite() {
                format!("{} %", sig(100.0 * v, 3))
            } else {
                "…".into()
            }
        };
        egui::ScrollArea::both()
            .id_salt("convergence_table")
            .max_height(180.0)
            .show(ui, |ui| {
                egui::Grid::new("convergence_grid")
                    .striped(true)
                    .show(ui, |ui| {
                        let resolution = if self.steady {
                            "elements per λ"
                        } else {
                            "elements / steps per λ"
                        };
                        for h in [
                            "level",
                            resolution,
                            "wall (s)",
                            "μ_hys",
                            "A/A0",
                            "μ_hys estimated error",
                            "μ_hys true error",
                            "A/A0 estimated error",
                            "A/A0 true error",
                        ] {
                            ui.label(RichText::new(h).strong());
                        }
                        ui.end_row();
                        for l in &self.levels {
                            ui.label(format!("level {}", l.level));
                            ui.label(if self.steady {
                                l.elements_per_wavelength.to_string()
                            } else {
                                format!(
                                    "{} / {}",
                                    l.elements_per_wavelength, l.steps_per_wavelength
                                )
                            });
                            ui.label(format!("{:.2}", l.wall_seconds));
                            ui.label(sig(l.mu_hys, 5));
                            ui.label(sig(l.contact_area_ratio, 5));
                            ui.label(pct(l.error_estimate));
                            ui.label(l.exact_error.map_or("–".into(), pct));
                            ui.label(pct(l.area_error_estimate));
                            ui.label(l.area_exact_error.map_or("–".into(), pct));
                            ui.end_row();
                        }
                    });
            });
    }

    /// The study's table (`convergence.csv` of `rfx convergence`, with the velocity and pressure
    /// studied as columns).
    pub fn tables(&self) -> Vec<Table> {
        if self.levels.is_empty() {
            return Vec::new();
        }
        let mut t = Table::new(
            "convergence",
            &[
                "level",
                "velocity_m_per_s",
                "pressure_pa",
                "refinement",
                "elements_per_wavelength",
                "steps_per_wavelength",
                "dofs",
                "wall_seconds",
                "mu_hys",
                "contact_area_ratio",
                "error_estimate",
                "exact_error",
                "area_error_estimate",
                "area_exact_error",
            ],
        );
        for l in &self.levels {
            t.push(vec![
                l.level as f64,
                self.velocity,
                self.pressure,
                l.refinement,
                l.elements_per_wavelength as f64,
                if self.steady {
                    f64::NAN
                } else {
                    l.steps_per_wavelength as f64
                },
                l.dofs as f64,
                l.wall_seconds,
                l.mu_hys,
                l.contact_area_ratio,
                l.error_estimate,
                l.exact_error.unwrap_or(f64::NAN),
                l.area_error_estimate,
                l.area_exact_error.unwrap_or(f64::NAN),
            ]);
        }
        vec![t]
    }
}
