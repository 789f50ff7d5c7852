//! "Fit adhesion to measured": the adhesion law `tau0`, `v0`, `c` identified from the scene's
//! measured friction, the explorer's `rfx fit-adhesion`.
//!
//! The fit is the library's, [`crate::sweep::fit::run_fit`]: the scene is computed at the dry
//! points' velocities (shifted to the scene temperature by WLF) for `mu_hys` and `A/A0`, and
//! `tau(v) = tau0 exp(-c log10^2(v a_T / v0))` is fitted by weighted least squares in `log10 v` to
//! `tau = mu_adh p0 / (A/A0)`, with `mu_adh = mu_dry - mu_wet` when the file has wet points, else
//! `mu_dry - mu_hys`. It needs solver runs, so it runs as a background job
//! ([`worker::start_fit`]) with a progress bar and a Cancel button; the UI never waits on it.
//!
//! The button sits both under the adhesion law's fields (Material tab), which it fills, and
//! beside the measured-friction file (Conditions tab). It is enabled only for a valid scene
//! with a measured file that has dry points; its hover text says why not otherwise. On success
//! the app writes the fitted values into the fields (ticking the override of the compound's law),
//! so the scene is edited exactly as typing them would edit it; the report (values with their
//! standard errors, points used and left out, what was subtracted, the rms residual of `mu_adh`)
//! stays under the button. A refused or failed fit shows its message and changes no field. A fit
//! whose scene was edited while it ran (other than its adhesion law) is discarded with a message:
//! its numbers belong to another scene.

use eframe::egui;
use egui::{RichText, Ui};

use super::widgets::{ERROR_COLOR, WARN_COLOR, sig};
use super::worker::{self, RunHandle, WorkerMsg};
use crate::measured::Condition;
use crate::scene::{Scene, SceneFile};
use crate::sweep::fit::{AdhesionFit, FitSource};

/// Label of the button (what the tests click).
pub const FIT_BUTTON: &str = "Fit adhesion to measured";

/// What a frame of the fit control asks of the app.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitAction {
    Start,
    Cancel,
}

/// How the last fit ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FitOutcome {
    /// Fitted and written into the adhesion fields.
    Fitted(Box<AdhesionFit>),
    /// Refused (too few points, a degenerate fit), failed (solver) or discarded: the message;
    /// no field was changed.
    Failed(String),
    Cancelled,
}

/// State of the fit: the running job and the last outcome.
#[derive(Default)]
pub struct FitPanel {
    pub run: Option<RunHandle>,
    /// The document (without its `[adhesion]`) the running fit computes.
    basis: String,
    /// Velocities the running fit computes, and how many are done.
    pub total: usize,
    pub done: usize,
    /// The fit sent by the job, applied once the job ends as finished (not cancelled).
    pending: Option<Box<AdhesionFit>>,
    pub outcome: Option<FitOutcome>,
}

/// The document as the fit sees it: everything but the adhesion law (which the fit replaces).
fn basis(doc: &SceneFile) -> String {
    let mut d = doc.clone();
    d.adhesion = None;
    d.to_toml()
}

/// Whether `scene` can be fitted: `Ok` with the numbers of dry and wet points, or why not.
pub fn availability(scene: Option<&Scene>) -> Result<(usize, usize), String> {
    let Some(scene) = scene else {
        return Err("the scene is invalid (see the tool bar): fix it first".into());
    };
    let Some(m) = &scene.measured else {
        return Err(
            "load a measured friction file first (Conditions tab: Measured friction…)".into(),
        );
    };
    let count = |c: Condition| m.points.iter().filter(|p| p.condition == c).count();
    let (dry, wet) = (count(Condition::Dry), count(Condition::Wet));
    if dry == 0 {
        return Err(format!(
            "{} has no dry points: the adhesion law is fitted to dry friction",
            m.path.display()
        ));
    }
    Ok((dry, wet))
}

impl FitPanel {
    pub fn is_running(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.is_finished())
    }

    /// Start the fit of `scene` (whose document is `doc`).
    pub fn start(&mut self, scene: Scene, doc: &SceneFile, ctx: &egui::Context) {
        self.cancel();
        self.basis = basis(doc);
        self.total = 0;
        self.done = 0;
        self.pending = None;
        self.outcome = None;
        self.run = Some(worker::start_fit(scene, ctx.clone()));
    }

    pub fn cancel(&mut self) {
        if let Some(r) = &mut self.run
            && !r.is_finished()
        {
            r.cancel();
        }
    }

    /// Forget the job and the outcome (a new scene was opened): a running job is cancelled.
    pub fn reset(&mut self) {
        self.cancel();
        *self = FitPanel::default();
    }

    /// Take in the job's messages (never blocks). Returns the fit to write into the fields once
    /// the job has finished, when `doc` is still the scene it was computed for; otherwise the
    /// outcome says why nothing was written.
    pub fn drain(&mut self, doc: &SceneFile) -> Option<AdhesionFit> {
        let run = self.run.as_mut()?;
        let mut apply = None;
        for m in run.drain() {
            match m {
                WorkerMsg::Started { points } => self.total = points,
                WorkerMsg::PointDone { .. } => self.done += 1,
                WorkerMsg::FitDone(fit) => self.pending = Some(fit),
                WorkerMsg::Finished { .. } => {
                    match self.pending.take() {
                        Some(fit) if basis(doc) == self.basis => {
                            self.outcome = Some(FitOutcome::Fitted(fit.clone()));
                            apply = Some(*fit);
                        }
                        Some(_) => self.outcome = Some(FitOutcome::Failed(
                            "the scene was edited while the fit ran: its numbers belong to the \
                             scene before the edit and were not written; press the button again"
                                .into(),
                        )),
                        None => {
                            self.outcome =
                                Some(FitOutcome::Failed("the fit ended without a result".into()))
                        }
                    }
                }
                WorkerMsg::Failed(e) => {
                    self.pending = None;
                    self.outcome = Some(FitOutcome::Failed(e));
                }
                WorkerMsg::Cancelled => {
                    self.pending = None;
                    self.outcome = Some(FitOutcome::Cancelled);
                }
                _ => {}
            }
        }
        apply
    }

    /// The button (or, while the fit runs, its progress and Cancel), and the last outcome.
    pub fn ui(&self, ui: &mut Ui, scene: Option<&Scene>) -> Option<FitAction> {
        let mut action = None;
        if self.is_running() {
            ui.horizontal(|ui| {
                let cancelling = self.run.as_ref().is_some_and(|r| r.is_cancel_requested());
                let elapsed = self.run.as_ref().map_or(0.0, |r| r.elapsed());
                let text = if cancelling {
                    "cancelling the fit…".to_string()
                } else if self.total == 0 {
                    format!("fitting: preparing the scene · {elapsed:.1} s")
                } else {
                    format!(
                        "fitting: μ_hys and A/A0 at {} of {} measured velocities · {elapsed:.1} s",
                        self.done, self.total
                    )
                };
                let frac = if self.total > 0 {
                    self.done as f32 / self.total as f32
                } else {
                    0.0
                };
                ui.add(
                    egui::ProgressBar::new(frac)
                        .desired_width(300.0)
                        .text(text)
                        .animate(true),
                );
                if ui
                    .add_enabled(!cancelling, egui::Button::new("Cancel fit"))
                    .on_hover_text("Stop the fit; the adhesion fields stay as they are")
                    .clicked()
                {
                    action = Some(FitAction::Cancel);
                }
            });
        } else {
            let avail = availability(scene);
            let hover = match &avail {
                Ok((dry, wet)) => format!(
                    "Fit the adhesion law τ0, v0, c to the measured friction (what rfx \
                     fit-adhesion does): the scene is computed at the {dry} dry points' \
                     velocities (shifted to its temperature), the adhesive part is {}, and \
                     τ = μ_adh p0 / (A/A0) is fitted by weighted least squares in log10 v. On \
                     success the fitted values fill the adhesion fields (Material tab).",
                    if *wet >= 2 {
                        "measured dry − measured wet"
                    } else {
                        "measured dry − computed μ_hys (the file has fewer than two wet points)"
                    }
                ),
                Err(why) => format!("Fit the adhesion law to measured friction: {why}"),
            };
            if ui
                .add_enabled(avail.is_ok(), egui::Button::new(FIT_BUTTON))
                .on_hover_text(&hover)
                .on_disabled_hover_text(&hover)
                .clicked()
            {
                action = Some(FitAction::Start);
            }
        }
        match &self.outcome {
            None => {}
            Some(FitOutcome::Cancelled) => {
                ui.colored_label(
                    WARN_COLOR,
                    "fit cancelled: the adhesion fields are unchanged",
                );
            }
            Some(FitOutcome::Failed(e)) => {
                ui.colored_label(
                    ERROR_COLOR,
                    format!("no fit: {e}. The adhesion fields are unchanged."),
                );
            }
            Some(FitOutcome::Fitted(fit)) => report(ui, fit),
        }
        action
    }
}

/// The fit's report: values with their standard errors, points, source, residual.
fn report(ui: &mut Ui, f: &AdhesionFit) {
    let lines = report_lines(f);
    egui::Frame::group(ui.style()).show(ui, |ui| {
        for (i, l) in lines.iter().enumerate() {
            let t = RichText::new(l);
            ui.label(if i == 0 { t.strong() } else { t.small() });
        }
    });
}

/// The report as text lines (also what the tests read).
pub fn report_lines(f: &AdhesionFit) -> Vec<String> {
    let source = match f.source {
        FitSource::DryMinusWet => "μ_adh = measured dry − measured wet",
        FitSource::DryMinusComputed => "μ_adh = measured dry − computed μ_hys",
    };
    vec![
        "fitted adhesion law (written into the fields; Run to update the friction)".to_string(),
        format!(
            "τ0 = {} ± {} MPa",
            sig(f.tau0 * 1e-6, 4),
            sig(f.tau0_error * 1e-6, 2)
        ),
        format!(
            "v0 = {} ± {} m/s (at the material's T_ref; ± {} in log10 v0)",
            sig(f.v0, 4),
            sig(f.v0_error, 2),
            sig(f.log10_v0_error, 2)
        ),
        format!("c = {} ± {}", sig(f.c, 4), sig(f.c_error, 2)),
        format!(
            "{} point(s) used, {} left out; {source}; velocities shifted to {} °C",
            f.points,
            f.excluded,
            sig(f.temperature, 3)
        ),
        format!("rms residual of μ_adh: {}", sig(f.residual_rms, 3)),
    ]
}
