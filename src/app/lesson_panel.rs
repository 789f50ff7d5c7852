//! The lesson panel: the running lesson's explanation, what to look at, and the figures of each
//! of its runs (the range of `mu_hys`, the velocity of its peak, the largest `mu_total`, the
//! range of `A/A0`), above the plots, where it stays in view while the lesson runs (the log at
//! the bottom scrolls).

use eframe::egui;
use egui::{RichText, Ui};

use super::results::ResultsPanel;
use super::teaching::Lesson;
use super::widgets::{format_number, sig};
use crate::sweep::VelocityResult;

/// The figures of one run of a lesson.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFigures {
    pub label: String,
    pub mu_hys: (f64, f64),
    /// Velocity of the largest `mu_hys` (m/s).
    pub peak_velocity: f64,
    pub max_mu_total: f64,
    pub area: (f64, f64),
}

/// The figures of a run's points.
pub fn figures(label: &str, points: &[VelocityResult]) -> Option<RunFigures> {
    let first = points.first()?;
    let mut f = RunFigures {
        label: label.to_string(),
        mu_hys: (f64::INFINITY, f64::NEG_INFINITY),
        peak_velocity: first.velocity,
        max_mu_total: f64::NEG_INFINITY,
        area: (f64::INFINITY, f64::NEG_INFINITY),
    };
    for p in points {
        if p.mu_hys > f.mu_hys.1 {
            f.peak_velocity = p.velocity;
        }
        f.mu_hys = (f.mu_hys.0.min(p.mu_hys), f.mu_hys.1.max(p.mu_hys));
        f.max_mu_total = f.max_mu_total.max(p.mu_total);
        f.area = (
            f.area.0.min(p.contact_area_ratio),
            f.area.1.max(p.contact_area_ratio),
        );
    }
    Some(f)
}

/// The figures of every run on the plots (the comparison, then the current run).
pub fn all_figures(results: &ResultsPanel) -> Vec<RunFigures> {
    let mut out: Vec<RunFigures> = results
        .history
        .iter()
        .filter_map(|h| figures(&h.label, &h.points))
        .collect();
    let current_archived = results
        .history
        .last()
        .is_some_and(|h| h.points.len() == results.points.len() && h.label == results.label);
    if !current_archived && let Some(f) = figures(&results.label, &results.points) {
        out.push(f);
    }
    out
}

/// Draw the panel; returns `false` when the user closes it.
pub fn ui(ui: &mut Ui, lesson: Lesson, results: &ResultsPanel, remaining: usize) -> bool {
    let mut keep = true;
    egui::Frame::group(ui.style()).show(ui, |ui| {
        ui.set_width(ui.available_width());
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("Lesson: {}", lesson.title())).strong());
            if remaining > 0 {
                ui.label(
                    RichText::new(format!("({remaining} more run(s) queued)"))
                        .small()
                        .weak(),
                );
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui
                    .small_button("close")
                    .on_hover_text("hide the lesson text")
                    .clicked()
                {
                    keep = false;
                }
            });
        });
        let rows = all_figures(results);
        let text_w = if rows.is_empty() {
            ui.available_width()
        } else {
            (ui.available_width() * 0.6).max(300.0)
        };
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| {
                ui.set_width(text_w);
                ui.label(lesson.explanation());
                ui.label(RichText::new(lesson.look_at()).italics().weak());
            });
            if !rows.is_empty() {
                ui.add_space(12.0);
                ui.vertical(|ui| figures_grid(ui, rows));
            }
        });
    });
    keep
}

/// The figures of the lesson's runs, one row per run.
fn figures_grid(ui: &mut Ui, rows: Vec<RunFigures>) {
    egui::Grid::new("lesson_figures")
        .striped(true)
        .spacing([10.0, 2.0])
        .show(ui, |ui| {
            for h in ["run", "μ_hys", "peak at v", "max μ_total", "A/A0"] {
                ui.label(RichText::new(h).small().strong());
            }
            ui.end_row();
            for f in rows {
                ui.label(RichText::new(&f.label).small());
                ui.label(
                    RichText::new(format!("{} – {}", sig(f.mu_hys.0, 3), sig(f.mu_hys.1, 3)))
                        .small(),
                );
                ui.label(RichText::new(format!("{} m/s", format_number(f.peak_velocity))).small());
                ui.label(RichText::new(sig(f.max_mu_total, 3)).small());
                ui.label(
                    RichText::new(format!("{} – {}", sig(f.area.0, 3), sig(f.area.1, 3))).small(),
                );
                ui.end_row();
            }
        });
}
