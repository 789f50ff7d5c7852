//! Material panel: preset or editable Prony table (or a master curve fitted by the library),
//! adhesion law, and the moduli E', E'', tan delta vs frequency at the scene's temperature, and
//! the adhesive shear stress tau(v).
//!
//! Curves are evaluated by [`crate::material::Material`] (complex moduli with the WLF shift) and
//! [`crate::material::AdhesionLaw`]; the fit is [`crate::material::fit_prony`].

use eframe::egui;
use std::path::Path;

use egui::{Color32, RichText, Ui};
use egui_plot::{Legend, Line, PlotPoints, Points};

use super::PanelOutput;
use super::export::Table;
use super::files::FileTarget;
use super::widgets::{Ax, ERROR_COLOR, NumField, format_number, heading, plot, show_plot};
use crate::material::{self, AdhesionLaw, Branch, MasterCurve, Material, Wlf};
use crate::scene::{AdhesionFile, MaterialFile, Scene, SceneFile};

/// Frequencies of the modulus plots: 1e-4 .. 1e10 Hz, 10 per decade.
fn frequencies() -> Vec<f64> {
    (0..=140)
        .map(|i| 10f64.powf(-4.0 + i as f64 / 10.0))
        .collect()
}

/// Velocities of the adhesion plot: 1e-8 .. 1e2 m/s, 10 per decade.
fn velocities() -> Vec<f64> {
    (0..=100)
        .map(|i| 10f64.powf(-8.0 + i as f64 / 10.0))
        .collect()
}

/// One editable Prony branch.
pub struct BranchRow {
    pub modulus: NumField,
    pub tau: NumField,
}

impl BranchRow {
    fn new(b: &Branch) -> Self {
        BranchRow {
            modulus: NumField::new("G_i", "MPa", 1e6, (0.0, 1e12), b.shear_modulus).wide(150.0),
            // wide enough for a full exponent: 5.0329212e-14
            tau: NumField::new("τ_i", "s", 1.0, (1e-15, 1e12), b.relaxation_time).wide(150.0),
        }
    }
}

pub struct MaterialPanel {
    /// Preset name, or `None` for the inline (custom) form.
    pub preset: Option<String>,
    pub g_eq: NumField,
    pub bulk: NumField,
    pub c1: NumField,
    pub c2: NumField,
    pub t_ref: NumField,
    pub rows: Vec<BranchRow>,
    pub override_adhesion: bool,
    pub tau0: NumField,
    pub v0: NumField,
    pub c: NumField,
    /// The imported master curve, shown as points over the fitted curve.
    pub master: Option<MasterCurve>,
    /// Summary of the last fit.
    pub fit_note: Option<String>,
}

impl MaterialPanel {
    pub fn new(doc: &SceneFile) -> Self {
        let m = &doc.material;
        // The custom fields start from the inline values, else from the preset's.
        let base: Option<Material> = m.preset.as_deref().and_then(material::preset);
        let g = m
            .shear_modulus
            .or(base.as_ref().map(|b| b.shear_modulus))
            .unwrap_or(1e6);
        let k = m
            .bulk_modulus
            .or(base.as_ref().map(|b| b.bulk_modulus))
            .unwrap_or(2e9);
        let branches = m
            .branches
            .clone()
            .or(base.as_ref().map(|b| b.branches.clone()))
            .unwrap_or_default();
        let wlf = m.wlf.or(base.as_ref().map(|b| b.wlf)).unwrap_or_default();
        let law = base.as_ref().and_then(|b| b.adhesion);
        let a = doc.adhesion.clone().unwrap_or_default();
        MaterialPanel {
            preset: m.preset.clone(),
            g_eq: NumField::new("G_eq (equilibrium)", "MPa", 1e6, (1e-3, 1e12), g),
            bulk: NumField::new("K (bulk)", "MPa", 1e6, (1e-3, 1e13), k),
            c1: NumField::new("WLF C1", "", 1.0, (0.0, 1e3), wlf.c1),
            c2: NumField::new("WLF C2", "K", 1.0, (1e-6, 1e4), wlf.c2),
            t_ref: NumField::new(
                "T_ref",
                "°C",
                1.0,
                (-150.0, 300.0),
                wlf.reference_temperature,
            ),
            rows: branches.iter().map(BranchRow::new).collect(),
            override_adhesion: doc.adhesion.is_some(),
            tau0: NumField::new(
                "τ0 (peak shear stress)",
                "MPa",
                1e6,
                (0.0, 1e10),
                a.tau0.or(law.map(|l| l.tau0)).unwrap_or(4e6),
            ),
            v0: NumField::new(
                "v0 (peak velocity)",
                "m/s",
                1.0,
                (1e-15, 1e6),
                a.v0.or(law.map(|l| l.v0)).unwrap_or(1e-3),
            ),
            c: NumField::new(
                "c (bell width)",
                "",
                1.0,
                (1e-6, 1e3),
                a.c.or(law.map(|l| l.c)).unwrap_or(0.1),
            ),
            master: None,
            fit_note: None,
        }
    }

    pub fn field_error(&self) -> Option<String> {
        let mut f: Vec<&NumField> = Vec::new();
        if self.preset.is_none() {
            f.extend([&self.g_eq, &self.bulk, &self.c1, &self.c2, &self.t_ref]);
            for r in &self.rows {
                f.push(&r.modulus);
                f.push(&r.tau);
            }
        }
        if self.override_adhesion {
            f.extend([&self.tau0, &self.v0, &self.c]);
        }
        f.iter().find_map(|x| x.error().map(str::to_string))
    }

    /// Write the custom form into the document (when every field is valid).
    fn apply_custom(&self, doc: &mut SceneFile) -> bool {
        let branches: Option<Vec<Branch>> = self
            .rows
            .iter()
            .map(|r| {
                Some(Branch {
                    shear_modulus: r.modulus.value()?,
                    relaxation_time: r.tau.value()?,
                })
            })
            .collect();
        let (Some(g), Some(k), Some(c1), Some(c2), Some(t), Some(branches)) = (
            self.g_eq.value(),
            self.bulk.value(),
            self.c1.value(),
            self.c2.value(),
            self.t_ref.value(),
            branches,
        ) else {
            return false;
        };
        doc.material = MaterialFile {
            preset: None,
            shear_modulus: Some(g),
            bulk_modulus: Some(k),
            branches: Some(branches),
            wlf: Some(Wlf {
                c1,
                c2,
                reference_temperature: t,
            }),
        };
        true
    }

    fn apply_adhesion(&self, doc: &mut SceneFile) {
        doc.adhesion = if self.override_adhesion {
            Some(AdhesionFile {
                tau0: self.tau0.value(),
                v0: self.v0.value(),
                c: self.c.value(),
            })
        } else {
            None
        };
    }

    /// Fill the adhesion law's fields with `tau0`, `v0`, `c` (SI) and write them into the
    /// document, the override of the compound's law ticked (what the fit does).
    pub fn set_adhesion(&mut self, doc: &mut SceneFile, tau0: f64, v0: f64, c: f64) {
        self.override_adhesion = true;
        self.tau0.set_si(tau0);
        self.v0.set_si(v0);
        self.c.set_si(c);
        self.apply_adhesion(doc);
    }

    /// Import a master curve (f, E', E'') and fit a Prony series with the library; the fit
    /// becomes the custom material. Returns a summary line.
    pub fn import_master_curve(
        &mut self,
        doc: &mut SceneFile,
        path: &Path,
    ) -> Result<String, String> {
        let curve = material::load_master_curve(path, None).map_err(|e| e.to_string())?;
        let k = self.bulk.value().unwrap_or(2e9);
        let fit = material::fit_prony(&curve, k, &material::PronyFitOptions::default())
            .map_err(|e| e.to_string())?;
        let wlf = Wlf {
            c1: self.c1.value().unwrap_or(8.86),
            c2: self.c2.value().unwrap_or(101.6),
            reference_temperature: self.t_ref.value().unwrap_or(20.0),
        };
        self.preset = None;
        self.g_eq.set_si(fit.shear_modulus);
        self.rows = fit.branches.iter().map(BranchRow::new).collect();
        self.c1.set_si(wlf.c1);
        self.c2.set_si(wlf.c2);
        self.t_ref.set_si(wlf.reference_temperature);
        self.apply_custom(doc);
        let note = format!(
            "fitted {} Prony terms to {} points of {}: rms |E*| error {:.2} %, max {:.2} %",
            fit.branches.len(),
            curve.points.len(),
            path.display(),
            100.0 * fit.rms_modulus_error,
            100.0 * fit.max_modulus_error
        );
        self.fit_note = Some(note.clone());
        self.master = Some(curve);
        Ok(note)
    }

    pub fn ui(
        &mut self,
        ui: &mut Ui,
        doc: &mut SceneFile,
        scene: Option<&Scene>,
        _generation: u64,
        fit: &super::fit_panel::FitPanel,
    ) -> PanelOutput {
        let mut out = PanelOutput::default();
        heading(ui, "Rubber compound");
        let before = self.preset.clone();
        egui::ComboBox::from_label("Compound")
            .selected_text(
                self.preset
                    .clone()
                    .unwrap_or_else(|| "custom (Prony table)".into()),
            )
            .show_ui(ui, |ui| {
                for name in material::PRESET_NAMES {
                    ui.selectable_value(&mut self.preset, Some(name.to_string()), *name);
                }
                ui.selectable_value(&mut self.preset, None, "custom (Prony table)");
            });
        if self.preset != before {
            match &self.preset {
                Some(name) => {
                    doc.material = MaterialFile {
                        preset: Some(name.clone()),
                        ..Default::default()
                    };
                    // Show the preset's moduli in the custom fields, ready for editing.
                    let keep = self.override_adhesion;
                    let (c, a) = (self.master.take(), self.fit_note.take());
                    *self = MaterialPanel::new(doc);
                    self.override_adhesion = keep;
                    self.master = c;
                    self.fit_note = a;
                }
                None => {
                    self.apply_custom(doc);
                    // a Prony table has no adhesion law of its own: keep the compound's as an
                    // override, so a dry scene stays valid
                    if doc.adhesion.is_none() && !doc.conditions.wet {
                        self.override_adhesion = true;
                        self.apply_adhesion(doc);
                    }
                }
            }
            out.changed = true;
        }
        if self.preset.is_none() && !self.override_adhesion && !doc.conditions.wet {
            ui.colored_label(
                ERROR_COLOR,
                "a custom compound has no adhesion law: tick \"Override the compound's adhesion \
                 law\" below, or \"Wet road (no adhesion)\" in the Conditions tab",
            );
        }

        if self.preset.is_none() {
            let mut changed = false;
            for f in [
                &mut self.g_eq,
                &mut self.bulk,
                &mut self.c1,
                &mut self.c2,
                &mut self.t_ref,
            ] {
                changed |= f.ui(ui);
            }
            ui.label(RichText::new("Maxwell branches (G_i, τ_i at T_ref)").small());
            let mut remove = None;
            for (i, r) in self.rows.iter_mut().enumerate() {
                ui.push_id(i, |ui| {
                    ui.horizontal(|ui| {
                        ui.label(format!("{}", i + 1));
                        ui.vertical(|ui| {
                            changed |= r.modulus.ui(ui);
                            changed |= r.tau.ui(ui);
                        });
                        if ui
                            .small_button("Remove")
                            .on_hover_text("remove branch")
                            .clicked()
                        {
                            remove = Some(i);
                        }
                    });
                });
            }
            if let Some(i) = remove {
                self.rows.remove(i);
                changed = true;
            }
            ui.horizontal(|ui| {
                if ui.button("Add branch").clicked() {
                    let tau = self
                        .rows
                        .last()
                        .and_then(|r| r.tau.value())
                        .map_or(1e-3, |t| t * 10.0);
                    self.rows.push(BranchRow::new(&Branch {
                        shear_modulus: 1e6,
                        relaxation_time: tau,
                    }));
                    changed = true;
                }
            });
            if changed && self.apply_custom(doc) {
                out.changed = true;
            }
        }
        ui.horizontal(|ui| {
            if ui
                .button("Import master curve…")
                .on_hover_text(
                    "CSV with f (Hz), E' (Pa), E'' (Pa) at T_ref; a Prony series is fitted",
                )
                .clicked()
            {
                out.request = Some(FileTarget::MasterCurve);
            }
        });
        if let Some(n) = &self.fit_note {
            ui.label(RichText::new(n).small());
        }

        heading(ui, "Adhesion τ(v) = τ0 exp(-c log10²(v aT / v0))");
        if ui
            .checkbox(
                &mut self.override_adhesion,
                "Override the compound's adhesion law",
            )
            .changed()
        {
            self.apply_adhesion(doc);
            out.changed = true;
        }
        if self.override_adhesion {
            let mut ch = false;
            for f in [&mut self.tau0, &mut self.v0, &mut self.c] {
                ch |= f.ui(ui);
            }
            if ch {
                self.apply_adhesion(doc);
                out.changed = true;
            }
        }
        out.fit = fit.ui(ui, scene);

        let Some(scene) = scene else {
            ui.colored_label(ERROR_COLOR, "the scene is invalid: see the tool bar");
            return out;
        };
        self.plots(ui, scene, &mut out);
        out
    }

    fn plots(&self, ui: &mut Ui, scene: &Scene, out: &mut PanelOutput) {
        let m = &scene.material;
        let t = scene.conditions.temperature;
        let f = frequencies();
        let e: Vec<_> = f
            .iter()
            .map(|f| m.complex_youngs_modulus(2.0 * std::f64::consts::PI * f, t))
            .collect();
        ui.horizontal(|ui| {
            heading(ui, &format!("E', E'' at T = {} °C", format_number(t)));
            super::export_button(ui, "moduli", &mut out.export);
        });
        let lg = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
        let (xa, ya) = (Ax::log("f", "Hz"), Ax::log("E", "Pa"));
        let pl = plot("moduli_plot", &xa, &ya)
            .height(170.0)
            .legend(Legend::default().position(egui_plot::Corner::LeftTop));
        show_plot(ui, "moduli_plot", pl, |pu| {
            let pts = |g: &dyn Fn(usize) -> f64| {
                PlotPoints::new((0..f.len()).map(|i| [f[i].log10(), lg(g(i))]).collect())
            };
            pu.line(Line::new("E'", pts(&|i| e[i].re)).color(Color32::LIGHT_BLUE));
            pu.line(Line::new("E''", pts(&|i| e[i].im)).color(Color32::LIGHT_RED));
            if let Some(c) = &self.master {
                // Data are at T_ref: shift them to T for the comparison (f_T = f / a_T).
                let a = m.shift_factor(t);
                let p1 = c
                    .points
                    .iter()
                    .map(|p| [(p.frequency / a).log10(), lg(p.storage)]);
                let p2 = c
                    .points
                    .iter()
                    .map(|p| [(p.frequency / a).log10(), lg(p.loss)]);
                pu.points(
                    Points::new("data E'", PlotPoints::new(p1.collect()))
                        .radius(2.5)
                        .color(Color32::LIGHT_BLUE),
                );
                pu.points(
                    Points::new("data E''", PlotPoints::new(p2.collect()))
                        .radius(2.5)
                        .color(Color32::LIGHT_RED),
                );
            }
        });
        ui.horizontal(|ui| {
            heading(ui, "tan δ");
        });
        let (xa, ya) = (Ax::log("f", "Hz"), Ax::lin("tan δ", ""));
        let pl = plot("tan_delta_plot", &xa, &ya)
            .height(130.0)
            .include_y(0.0);
        show_plot(ui, "tan_delta_plot", pl, |pu| {
            pu.line(
                Line::new(
                    "tan δ",
                    PlotPoints::new(
                        (0..f.len())
                            .map(|i| [f[i].log10(), e[i].im / e[i].re])
                            .collect(),
                    ),
                )
                .color(Color32::GOLD),
            );
        });
        ui.horizontal(|ui| {
            heading(ui, "Adhesive shear stress τ(v)");
            super::export_button(ui, "adhesion", &mut out.export);
        });
        match self.law(scene) {
            Some(law) => {
                let a = m.shift_factor(t);
                let v = velocities();
                if scene.conditions.wet {
                    ui.label(
                        RichText::new("wet road: adhesion is not used")
                            .small()
                            .italics(),
                    );
                }
                let (xa, ya) = (Ax::log("v", "m/s"), Ax::lin("τ", "MPa"));
                let pl = plot("adhesion_plot", &xa, &ya).height(130.0).include_y(0.0);
                show_plot(ui, "adhesion_plot", pl, |pu| {
                    pu.line(
                        Line::new(
                            "τ(v)",
                            PlotPoints::new(
                                v.iter()
                                    .map(|v| [v.log10(), law.shear_stress(*v, a) * 1e-6])
                                    .collect(),
                            ),
                        )
                        .color(Color32::LIGHT_GREEN),
                    );
                });
            }
            None => {
                ui.label("this compound has no adhesion law (set one above for dry scenes)");
            }
        }
    }

    /// The law shown: the scene's (dry) or what it would be (wet).
    fn law(&self, scene: &Scene) -> Option<AdhesionLaw> {
        scene.adhesion.or_else(|| {
            let base = scene.material.adhesion;
            if self.override_adhesion {
                Some(AdhesionLaw {
                    tau0: self.tau0.value().or(base.map(|b| b.tau0))?,
                    v0: self.v0.value().or(base.map(|b| b.v0))?,
                    c: self.c.value().or(base.map(|b| b.c))?,
                })
            } else {
                base
            }
        })
    }

    /// The tables behind this panel's plots.
    pub fn tables(&self, scene: &Scene) -> Vec<Table> {
        let m = &scene.material;
        let t = scene.conditions.temperature;
        let mut moduli = Table::new(
            "moduli",
            &[
                "frequency_hz",
                "storage_modulus_pa",
                "loss_modulus_pa",
                "tan_delta",
            ],
        );
        for f in frequencies() {
            let e = m.complex_youngs_modulus(2.0 * std::f64::consts::PI * f, t);
            moduli.push(vec![f, e.re, e.im, e.im / e.re]);
        }
        let mut out = vec![moduli];
        if let Some(c) = &self.master {
            // the imported points as the plot shows them: shifted from T_ref to T
            let a = m.shift_factor(t);
            let mut data = Table::new(
                "master_curve",
                &[
                    "frequency_hz",
                    "frequency_at_t_ref_hz",
                    "storage_modulus_pa",
                    "loss_modulus_pa",
                ],
            );
            for p in &c.points {
                data.push(vec![p.frequency / a, p.frequency, p.storage, p.loss]);
            }
            out.push(data);
        }
        if let Some(law) = self.law(scene) {
            let a = m.shift_factor(t);
            let mut ad = Table::new("adhesion", &["velocity_m_per_s", "shear_stress_pa"]);
            for v in velocities() {
                ad.push(vec![v, law.shear_stress(v, a)]);
            }
            out.push(ad);
        }
        out
    }
}
