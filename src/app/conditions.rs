//! Conditions & numerics: pressure, velocity range, temperature, wet/dry, model, resolution.
//! Each field is validated as typed (the message names the field, the range and the unit); valid
//! values go straight into the scene document.

use eframe::egui;
use egui::Ui;

use super::PanelOutput;
use super::teaching::log_velocities;
use super::widgets::{NumField, format_number, heading};
use crate::scene::{Scene, SceneFile};
use crate::solver::{Model, Quality};

pub struct ConditionsPanel {
    pub pressure: NumField,
    pub v_min: NumField,
    pub v_max: NumField,
    pub v_count: NumField,
    pub temperature: NumField,
    /// The accuracy target `numerics.tolerance` (relative error of `mu_hys` and `A/A0`), shown
    /// in percent; the presets set it, typing a value overrides them.
    pub tolerance: NumField,
    range_error: Option<String>,
}

impl ConditionsPanel {
    pub fn new(doc: &SceneFile) -> Self {
        let c = &doc.conditions;
        let lo = c.velocities.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = c.velocities.iter().cloned().fold(0.0, f64::max);
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (1e-3, 1e-3)
        };
        ConditionsPanel {
            // the range the scene file accepts (scene::validate: conditions.pressure)
            pressure: NumField::new("Nominal pressure p0", "kPa", 1e3, (1e-3, 1e9), c.pressure),
            v_min: NumField::new("Lowest velocity", "m/s", 1.0, (1e-12, 1e3), lo),
            v_max: NumField::new("Highest velocity", "m/s", 1.0, (1e-12, 1e3), hi),
            v_count: NumField::new(
                "Velocity points",
                "(log-spaced)",
                1.0,
                (1.0, 200.0),
                c.velocities.len().max(1) as f64,
            ),
            temperature: NumField::new("Temperature T", "°C", 1.0, (-100.0, 300.0), c.temperature),
            // the range the scene file accepts (Numerics::validate: numerics.tolerance)
            tolerance: NumField::new(
                "Accuracy target",
                "% (mu_hys, A/A0)",
                0.01,
                (1e-6, 0.5),
                doc.numerics.tolerance(),
            ),
            range_error: None,
        }
    }

    pub fn field_error(&self) -> Option<String> {
        [
            &self.pressure,
            &self.v_min,
            &self.v_max,
            &self.v_count,
            &self.temperature,
            &self.tolerance,
        ]
        .iter()
        .find_map(|f| f.error().map(str::to_string))
        .or_else(|| self.range_error.clone())
    }

    fn update_velocities(&mut self, doc: &mut SceneFile) -> bool {
        let (Some(lo), Some(hi), Some(n)) =
            (self.v_min.value(), self.v_max.value(), self.v_count.value())
        else {
            return false;
        };
        if n.fract() != 0.0 {
            self.range_error = Some(format!(
                "Velocity points: must be a whole number, got {}",
                format_number(n)
            ));
            return false;
        }
        if n >= 2.0 && hi <= lo {
            self.range_error = Some(format!(
                "Lowest velocity ({} m/s) must be below the highest ({} m/s) for {} points \
                 (or set Velocity points to 1)",
                format_number(lo),
                format_number(hi),
                n
            ));
            return false;
        }
        self.range_error = None;
        doc.conditions.velocities = log_velocities(lo, hi, n as usize);
        true
    }

    pub fn ui(
        &mut self,
        ui: &mut Ui,
        doc: &mut SceneFile,
        scene: Option<&Scene>,
        fit: &super::fit_panel::FitPanel,
    ) -> PanelOutput {
        let mut out = PanelOutput::default();
        heading(ui, "Operating conditions");
        if self.pressure.ui(ui)
            && let Some(p) = self.pressure.value()
        {
            doc.conditions.pressure = p;
            out.changed = true;
        }
        let mut v_changed = self.v_min.ui(ui);
        v_changed |= self.v_max.ui(ui);
        v_changed |= self.v_count.ui(ui);
        if v_changed && self.update_velocities(doc) {
            out.changed = true;
        }
        if let Some(e) = &self.range_error {
            ui.colored_label(super::widgets::ERROR_COLOR, e);
        } else {
            ui.label(
                egui::RichText::new(format!(
                    "velocities (m/s): {}",
                    doc.conditions
                        .velocities
                        .iter()
                        .map(|v| format_number(*v))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
                .small(),
            );
        }
        if self.temperature.ui(ui)
            && let Some(t) = self.temperature.value()
        {
            doc.conditions.temperature = t;
            out.changed = true;
        }
        if ui
            .checkbox(&mut doc.conditions.wet, "Wet road (no adhesion)")
            .on_hover_text("A water-detergent film: mu_adh = 0, only hysteresis")
            .changed()
        {
            out.changed = true;
        }
        ui.horizontal(|ui| {
            if ui
                .button("Measured friction…")
                .on_hover_text(
                    "A CSV with a header: velocity (m/s), mu, and optionally temperature (°C) \
                     and condition (dry | wet); drawn over the computed friction, each point \
                     shifted to the scene temperature by the material's WLF factor",
                )
                .clicked()
            {
                out.request = Some(super::files::FileTarget::Measured);
            }
            if let Some(m) = &doc.measured {
                ui.label(egui::RichText::new(&m.path).small());
                if ui.small_button("remove").clicked() {
                    doc.measured = None;
                    out.changed = true;
                }
            }
        });
        if doc.measured.is_some() {
            out.fit = fit.ui(ui, scene);
        }

        heading(ui, "Numerics");
        ui.horizontal(|ui| {
            ui.label("Model");
            let m = &mut doc.numerics.model;
            let before = *m;
            egui::ComboBox::from_id_salt("model")
                .selected_text(model_name(*m))
                .show_ui(ui, |ui| {
                    ui.label(
                        "Small strain: linear viscoelasticity, its steady sliding solved \
                         directly (no time step): a sweep in seconds. Finite strain: the Simo \
                         model, time-stepped over several periods: minutes.",
                    );
                    ui.selectable_value(m, Model::FiniteStrain, model_name(Model::FiniteStrain));
                    ui.selectable_value(m, Model::SmallStrain, model_name(Model::SmallStrain));
                });
            out.changed |= *m != before;
        });
        ui.label(
            egui::RichText::new(match doc.numerics.model {
                Model::SmallStrain => {
                    "time: the steady state of each point directly, about a second for the \
                     default scene's five points"
                }
                Model::FiniteStrain => {
                    "time: finite strain is time-stepped over several periods, typically 50 to \
                     100 times the small-strain run (minutes for the default scene); the tool \
                     bar estimates the time left while it runs"
                }
            })
            .small()
            .italics(),
        );
        ui.horizontal(|ui| {
            ui.label("Resolution");
            let q = &mut doc.numerics.quality;
            let before = *q;
            for (v, name, hover) in [
                (Quality::Draft, "draft", "accuracy target 5 %"),
                (Quality::Standard, "standard", "accuracy target 1 %"),
                (Quality::Fine, "fine", "accuracy target 0.2 %"),
            ] {
                ui.radio_value(q, v, name).on_hover_text(hover);
            }
            if *q != before {
                // a preset is a tolerance: choosing one drops a typed target
                doc.numerics.tolerance = None;
                self.tolerance.set_si(doc.numerics.tolerance());
                out.changed = true;
            }
        });
        if self.tolerance.ui(ui)
            && let Some(t) = self.tolerance.value()
        {
            doc.numerics.tolerance = Some(t);
            out.changed = true;
        }
        let fixed = doc.numerics.elements_per_wavelength;
        ui.label(
            egui::RichText::new(match (doc.numerics.model, fixed) {
                (_, Some(n)) => format!(
                    "the scene fixes {n} elements per shortest wavelength: no error estimate, \
                     the target is not used"
                ),
                (Model::SmallStrain, None) => "the mesh is refined until its own error \
                    estimate meets the target (each result's discretisation_error)"
                    .to_string(),
                (Model::FiniteStrain, None) => "finite strain: the preset sets the mesh and \
                    time step; the target applies to small-strain scenes"
                    .to_string(),
            })
            .small()
            .italics(),
        );
        out
    }
}

fn model_name(m: Model) -> &'static str {
    match m {
        Model::FiniteStrain => "finite strain (Simo viscoelastic)",
        Model::SmallStrain => "small strain (linear viscoelastic, steady state)",
    }
}
