//! Surface panel: where the profile comes from (bundled sample, file, sinusoid, generator),
//! window and sign, the scales, the PSD with its draggable cut-offs right under them (in view
//! on the first screen), the profile, its statistics, and each scale.
//!
//! Everything shown is computed by [`crate::surface`] from the validated scene's profile; the
//! panel caches it per scene generation, decimated to what a plot can show (a min/max envelope
//! of the profile, the PSD's extremes per bin of log q), so a frame only draws.

use eframe::egui;
use std::path::{Path, PathBuf};

use egui::{Color32, RichText, Ui};
use egui_plot::{Legend, Line, PlotPoints, VLine};

use super::PanelOutput;
use super::export::Table;
use super::files::FileTarget;
use super::samples::bundled_samples;
use super::widgets::{Ax, ERROR_COLOR, NumField, heading, non_degenerate, plot, show_plot, sig};
use crate::scene::{Numbers, Scene, SceneFile, SurfaceFile, SurfaceKind};
use crate::surface::{self, Profile, Psd};

/// Most points drawn per profile curve; longer profiles are shown as a min/max envelope.
const MAX_DRAWN: usize = 4000;
/// Bins of log q the PSD is drawn in (its smallest and largest value in each).
const PSD_BINS: usize = 800;
/// The continuation on the PSD plot (its law and its draggable extent).
const CONTINUED: Color32 = Color32::from_rgb(86, 160, 255);

/// Source choice in the panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Sample,
    File,
    Sinusoid,
    SelfAffine,
}

/// Derived views of one scene generation.
struct Derived {
    generation: u64,
    report: Result<surface::SurfaceReport, String>,
    psd: Psd,
    scales: Result<Vec<Profile>, String>,
    /// The drawn profile (mm, µm), the drawn PSD (log10 q, log10 C1) and each scale's drawn
    /// profile.
    profile_pts: Vec<[f64; 2]>,
    psd_pts: Vec<[f64; 2]>,
    scale_pts: Vec<Vec<[f64; 2]>>,
    /// A continued scene's PSD fit, continuation and noise floor, drawn (log10 q, log10 C1),
    /// and the fitted `H`.
    continuation: Option<ContinuationPts>,
}

/// What the PSD plot draws of a continuation ([`surface::continuation::psd_curves`]).
struct ContinuationPts {
    hurst: f64,
    fit: Vec<[f64; 2]>,
    continued: Vec<[f64; 2]>,
    noise: Option<Vec<[f64; 2]>>,
}

fn log_pts(v: &[(f64, f64)]) -> Vec<[f64; 2]> {
    v.iter()
        .filter(|(q, c)| *q > 0.0 && *c > 0.0)
        .map(|(q, c)| [q.log10(), c.log10()])
        .collect()
}

/// Index of the continuation's extent among the PSD plot's draggable lines.
pub const EXTEND_LINE: usize = usize::MAX - 1;

pub struct SurfacePanel {
    pub source: Source,
    /// Path typed or chosen for a file profile.
    pub path_text: String,
    pub amplitude: NumField,
    pub wavelength: NumField,
    pub hurst: NumField,
    pub rms: NumField,
    pub length: NumField,
    pub points: NumField,
    pub roll_off: NumField,
    pub seed: NumField,
    pub use_window: bool,
    pub window_start: NumField,
    pub window_length: NumField,
    pub cutoffs: Vec<NumField>,
    pub use_shortest: bool,
    pub shortest: NumField,
    /// Scale shown in the per-scale plot (index into the split, coarsest first).
    pub scale_shown: usize,
    /// Cut-off line being dragged in the PSD plot: index into `cutoffs`, or `usize::MAX` for
    /// lambda_min.
    dragging: Option<usize>,
    /// The continuation's extent (m) while its line is dragged.
    extend_drag: Option<f64>,
    /// Points of the continuation's curves drawn last frame (fit, continued, noise floor), for
    /// tests.
    pub continuation_drawn: [usize; 3],
    /// Screen x of each draggable PSD line last frame (cut-offs in order, then lambda_min, then
    /// a continued scene's extent, [`EXTEND_LINE`]), for tests that drag them.
    pub line_screen: Vec<(usize, egui::Pos2)>,
    derived: Option<Derived>,
}

fn len_field(label: &'static str, unit: &'static str, scale: f64, v: f64) -> NumField {
    NumField::new(label, unit, scale, (1e-9, 10.0), v)
}

/// The first number of a one-or-many value (a sum of sinusoids is edited by its first term).
fn first(n: &Option<Numbers>) -> Option<f64> {
    n.as_ref().and_then(|n| n.to_vec().first().copied())
}

impl SurfacePanel {
    pub fn new(doc: &SceneFile) -> Self {
        let s = &doc.surface;
        let samples = bundled_samples();
        let source = match s.kind {
            SurfaceKind::Sinusoid => Source::Sinusoid,
            SurfaceKind::SelfAffine => Source::SelfAffine,
            SurfaceKind::File => {
                let p = s.path.clone().unwrap_or_default();
                if samples.iter().any(|x| x.to_string_lossy() == p) {
                    Source::Sample
                } else {
                    Source::File
                }
            }
        };
        let w = s.window.clone().unwrap_or_default();
        let cutoffs = doc
            .scales
            .cutoffs
            .iter()
            .map(|&c| len_field("Cut-off wavelength", "mm", 1e-3, c))
            .collect();
        SurfacePanel {
            source,
            path_text: s.path.clone().unwrap_or_default(),
            amplitude: len_field(
                "Amplitude h0",
                "µm",
                1e-6,
                first(&s.amplitude).unwrap_or(10e-6),
            ),
            wavelength: len_field(
                "Wavelength λ",
                "mm",
                1e-3,
                first(&s.wavelength).unwrap_or(1e-3),
            ),
            hurst: NumField::new(
                "Hurst exponent H",
                "",
                1.0,
                (0.0, 1.0),
                s.hurst.unwrap_or(0.8),
            ),
            rms: len_field("rms height Rq", "µm", 1e-6, s.rms.unwrap_or(20e-6)),
            length: len_field("Length", "mm", 1e-3, s.length.unwrap_or(4e-3)),
            points: NumField::new(
                "Points",
                "",
                1.0,
                (16.0, 4194304.0),
                s.points.unwrap_or(512) as f64,
            ),
            roll_off: len_field(
                "Roll-off wavelength",
                "mm",
                1e-3,
                s.roll_off.unwrap_or(1e-3),
            ),
            seed: NumField::new("Seed", "", 1.0, (0.0, 1e15), s.seed.unwrap_or(1) as f64),
            use_window: s.window.is_some(),
            window_start: NumField::new(
                "Window start",
                "mm",
                1e-3,
                (0.0, 1e3),
                w.first().copied().unwrap_or(0.0),
            ),
            window_length: len_field(
                "Window length",
                "mm",
                1e-3,
                w.get(1).copied().unwrap_or(0.1),
            ),
            cutoffs,
            use_shortest: doc.scales.shortest_wavelength.is_some(),
            shortest: len_field(
                "Shortest wavelength λmin",
                "µm",
                1e-6,
                doc.scales.shortest_wavelength.unwrap_or(100e-6),
            ),
            scale_shown: 0,
            dragging: None,
            line_screen: Vec::new(),
            extend_drag: None,
            continuation_drawn: [0; 3],
            derived: None,
        }
    }

    /// The first invalid field shown for the current source.
    pub fn field_error(&self) -> Option<String> {
        let mut fields: Vec<&NumField> = match self.source {
            Source::Sinusoid => vec![&self.amplitude, &self.wavelength],
            Source::SelfAffine => vec![
                &self.hurst,
                &self.rms,
                &self.length,
                &self.points,
                &self.roll_off,
                &self.seed,
            ],
            Source::File | Source::Sample => {
                if self.use_window {
                    vec![&self.window_start, &self.window_length]
                } else {
                    vec![]
                }
            }
        };
        fields.extend(self.cutoffs.iter());
        if self.use_shortest {
            fields.push(&self.shortest);
        }
        fields.iter().find_map(|f| f.error().map(str::to_string))
    }

    /// Load a profile file: the library's loader reads it first, so a bad file is refused with
    /// its message and the document keeps its current surface. A window in use is kept when it
    /// fits into the new record; when it does not, the whole record is used and the returned
    /// note says so (never silently: a long record takes long to run).
    pub fn load_file(
        &mut self,
        doc: &mut SceneFile,
        path: &Path,
    ) -> Result<Option<String>, String> {
        let opts = surface::LoadOptions {
            invert: doc.surface.invert.unwrap_or(false),
            ..Default::default()
        };
        let p = surface::load_profile(path, &opts).map_err(|e| e.to_string())?;
        let invert = doc.surface.invert.filter(|&i| i);
        let window = if self.use_window {
            match (self.window_start.value(), self.window_length.value()) {
                (Some(a), Some(b)) => Some((a, b)),
                _ => None,
            }
        } else {
            None
        };
        let (start, end) = (p.x0, p.x0 + p.len());
        let mm = |v: f64| super::widgets::format_number(v * 1e3);
        let (kept, note) = match window {
            Some((a, b)) if a >= start - 1e-12 && a + b <= end + 1e-9 => (
                Some(vec![a, b]),
                Some(format!(
                    "kept the window {}–{} mm of the {} mm record (untick \"Use a window of the \
                     record\" for the whole record)",
                    mm(a),
                    mm(a + b),
                    mm(p.len())
                )),
            ),
            Some((a, b)) => (
                None,
                Some(format!(
                    "the window {}–{} mm does not fit into the {} mm record: the whole record \
                     is used",
                    mm(a),
                    mm(a + b),
                    mm(p.len())
                )),
            ),
            None => (None, None),
        };
        doc.surface = SurfaceFile {
            path: Some(path.to_string_lossy().into_owned()),
            invert,
            window: kept.clone(),
            ..SurfaceFile::of_kind(SurfaceKind::File)
        };
        self.path_text = path.to_string_lossy().into_owned();
        self.use_window = kept.is_some();
        if self.source != Source::Sample {
            self.source = Source::File;
        }
        Ok(note)
    }

    fn derived(&mut self, scene: &Scene, generation: u64) -> &Derived {
        if self
            .derived
            .as_ref()
            .is_none_or(|d| d.generation != generation)
        {
            let p = &scene.profile;
            let cut = &scene.scales.cutoffs;
            let report = surface::surface_report(p, cut, scene.scales.shortest_wavelength)
                .map_err(|e| e.to_string());
            let psd = surface::psd(p);
            let scales = surface::split_scales(p, cut, scene.scales.shortest_wavelength)
                .map_err(|e| e.to_string());
            let profile_pts = profile_points(p);
            let psd_pts = psd_points(&psd);
            let scale_pts = scales
                .as_ref()
                .map(|s| s.iter().map(profile_points).collect())
                .unwrap_or_default();
            self.derived = Some(Derived {
                generation,
                report,
                psd,
                scales,
                profile_pts,
                psd_pts,
                scale_pts,
                continuation: scene.scales.extension.as_ref().map(|e| {
                    let c = surface::continuation::psd_curves(p, &e.fit, e.from, e.to, 10);
                    ContinuationPts {
                        hurst: e.fit.hurst,
                        fit: log_pts(&c.fit),
                        continued: log_pts(&c.continuation),
                        noise: c.noise_floor.map(|n| log_pts(&n)),
                    }
                }),
            });
        }
        self.derived.as_ref().expect("just set")
    }

    /// Write the source fields into the document.
    fn apply_source(&self, doc: &mut SceneFile) {
        let s = &mut doc.surface;
        match self.source {
            Source::Sinusoid => {
                if let (Some(a), Some(l)) = (self.amplitude.value(), self.wavelength.value()) {
                    *s = SurfaceFile {
                        amplitude: Some(Numbers::One(a)),
                        wavelength: Some(Numbers::One(l)),
                        ..SurfaceFile::of_kind(SurfaceKind::Sinusoid)
                    };
                }
            }
            Source::SelfAffine => {
                if let (Some(h), Some(r), Some(l), Some(n), Some(ro), Some(seed)) = (
                    self.hurst.value(),
                    self.rms.value(),
                    self.length.value(),
                    self.points.value(),
                    self.roll_off.value(),
                    self.seed.value(),
                ) {
                    *s = SurfaceFile {
                        hurst: Some(h),
                        rms: Some(r),
                        length: Some(l),
                        points: Some(n as usize),
                        roll_off: Some(ro),
                        seed: Some(seed as u64),
                        ..SurfaceFile::of_kind(SurfaceKind::SelfAffine)
                    };
                }
            }
            Source::File | Source::Sample => {
                if s.kind == SurfaceKind::File {
                    s.window = if self.use_window {
                        match (self.window_start.value(), self.window_length.value()) {
                            (Some(a), Some(b)) => Some(vec![a, b]),
                            _ => s.window.clone(),
                        }
                    } else {
                        None
                    };
                }
            }
        }
    }

    fn apply_scales(&self, doc: &mut SceneFile) {
        let cut: Option<Vec<f64>> = self.cutoffs.iter().map(|f| f.value()).collect();
        if let Some(mut c) = cut {
            c.sort_by(|a, b| b.total_cmp(a));
            doc.scales.cutoffs = c;
        }
        doc.scales.shortest_wavelength = if self.use_shortest {
            self.shortest.value().or(doc.scales.shortest_wavelength)
        } else {
            None
        };
    }

    pub fn ui(
        &mut self,
        ui: &mut Ui,
        doc: &mut SceneFile,
        scene: Option<&Scene>,
        generation: u64,
    ) -> PanelOutput {
        let mut out = PanelOutput::default();
        heading(ui, "Profile source");
        let before = self.source;
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.source, Source::Sample, "Bundled sample");
            ui.radio_value(&mut self.source, Source::File, "Profile file");
            ui.radio_value(&mut self.source, Source::Sinusoid, "Sinusoid");
            ui.radio_value(&mut self.source, Source::SelfAffine, "Self-affine");
        });
        let mut changed =
            self.source != before && matches!(self.source, Source::Sinusoid | Source::SelfAffine);
        match self.source {
            Source::Sample => {
                let samples = bundled_samples();
                if samples.is_empty() {
                    ui.colored_label(ERROR_COLOR, "no bundled samples found (sample_surfaces/)");
                }
                let current = doc.surface.path.clone().unwrap_or_default();
                let shown = Path::new(&current)
                    .file_name()
                    .map(|f| f.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "choose…".into());
                let mut chosen = None;
                egui::ComboBox::from_label("Sample")
                    .selected_text(shown)
                    .show_ui(ui, |ui| {
                        for p in &samples {
                            let name = p.file_name().unwrap_or_default().to_string_lossy();
                            if ui
                                .selectable_label(p.to_string_lossy() == current, name)
                                .clicked()
                            {
                                chosen = Some(p.clone());
                            }
                        }
                    });
                if let Some(p) = chosen {
                    match self.load_file(doc, &p) {
                        Ok(note) => {
                            changed = true;
                            out.note = note;
                        }
                        Err(e) => out.error = Some(e),
                    }
                }
            }
            Source::File => {
                ui.horizontal(|ui| {
                    let l = ui.label("Path");
                    ui.add(egui::TextEdit::singleline(&mut self.path_text).desired_width(220.0))
                        .labelled_by(l.id);
                    if ui.button("Load").clicked() {
                        let p = PathBuf::from(self.path_text.trim());
                        match self.load_file(doc, &p) {
                            Ok(note) => {
                                changed = true;
                                out.note = note;
                            }
                            Err(e) => out.error = Some(e),
                        }
                    }
                    if ui.button("Browse…").clicked() {
                        out.request = Some(FileTarget::Profile);
                    }
                });
            }
            Source::Sinusoid => {
                changed |= self.amplitude.ui(ui);
                changed |= self.wavelength.ui(ui);
            }
            Source::SelfAffine => {
                for f in [
                    &mut self.hurst,
                    &mut self.rms,
                    &mut self.length,
                    &mut self.points,
                    &mut self.roll_off,
                    &mut self.seed,
                ] {
                    changed |= f.ui(ui);
                }
            }
        }
        if matches!(self.source, Source::File | Source::Sample)
            && doc.surface.kind == SurfaceKind::File
        {
            let mut inv = doc.surface.invert.unwrap_or(false);
            if ui
                .checkbox(&mut inv, "Invert heights (file gives depth)")
                .changed()
            {
                doc.surface.invert = inv.then_some(true);
                changed = true;
            }
            ui.horizontal(|ui| {
                ui.label("Periodic record");
                let mut per = doc.surface.periodic.unwrap_or_default();
                let before = per;
                for (v, name, hover) in [
                    (
                        surface::Periodic::Auto,
                        "auto",
                        "decided from the record: periodic when its ends join within 3 rms \
                         sample steps",
                    ),
                    (
                        surface::Periodic::Yes,
                        "periodic",
                        "used as it is (no tilt removed)",
                    ),
                    (
                        surface::Periodic::No,
                        "not periodic",
                        "end-matched: the line through its two end points removed, so that no \
                         jump between its ends is solved",
                    ),
                ] {
                    ui.radio_value(&mut per, v, name).on_hover_text(hover);
                }
                if per != before {
                    doc.surface.periodic = (per != surface::Periodic::Auto).then_some(per);
                    changed = true;
                }
            });
            ui.horizontal(|ui| {
                ui.label("Remove the mean");
                let mut d = doc.surface.detrend;
                let before = d;
                ui.radio_value(&mut d, None, "by periodicity")
                    .on_hover_text("removed from a non-periodic record, kept on a periodic one");
                ui.radio_value(&mut d, Some(true), "remove");
                ui.radio_value(&mut d, Some(false), "keep");
                if d != before {
                    doc.surface.detrend = d;
                    changed = true;
                }
            });
            changed |= ui
                .checkbox(&mut self.use_window, "Use a window of the record")
                .changed();
            if self.use_window {
                changed |= self.window_start.ui(ui);
                changed |= self.window_length.ui(ui);
            }
        }
        if changed {
            self.apply_source(doc);
            out.changed = true;
        }

        heading(ui, "Scales");
        let mut scales_changed = false;
        let mut remove = None;
        for (i, f) in self.cutoffs.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                scales_changed |= f.ui(ui);
                if ui
                    .small_button("Remove")
                    .on_hover_text("remove this cut-off")
                    .clicked()
                {
                    remove = Some(i);
                }
            });
        }
        if let Some(i) = remove {
            self.cutoffs.remove(i);
            scales_changed = true;
        }
        if ui.button("Add cut-off").clicked() {
            let len = scene.map_or(1e-3, |s| s.profile.len());
            let smallest = self
                .cutoffs
                .iter()
                .filter_map(|f| f.value())
                .fold(len, f64::min);
            self.cutoffs
                .push(len_field("Cut-off wavelength", "mm", 1e-3, smallest / 4.0));
            scales_changed = true;
        }
        scales_changed |= ui
            .checkbox(&mut self.use_shortest, "Set the shortest wavelength kept")
            .on_hover_text("lambda_min: shorter wavelengths are sensor noise; default a few steps")
            .changed();
        if self.use_shortest {
            scales_changed |= self.shortest.ui(ui);
        }
        if scales_changed {
            self.apply_scales(doc);
            out.changed = true;
        }

        let Some(scene) = scene else {
            ui.colored_label(ERROR_COLOR, "the scene is invalid: see the tool bar");
            return out;
        };
        self.views(ui, doc, scene, generation, &mut out);
        out
    }

    fn views(
        &mut self,
        ui: &mut Ui,
        doc: &mut SceneFile,
        scene: &Scene,
        generation: u64,
        out: &mut PanelOutput,
    ) {
        self.derived(scene, generation);
        let d = self.derived.take().expect("just derived");

        // The PSD first: its lines move the cut-offs set just above.
        ui.horizontal(|ui| {
            heading(ui, "PSD C1(q)");
            super::export_button(ui, "psd", &mut out.export);
            ui.label(
                RichText::new(if scene.scales.extension.is_some() {
                    "drag the dashed lines: cut-offs (orange), λmin (red), the continuation's \
                     end (blue)"
                } else {
                    "drag the dashed lines: cut-offs (orange), λmin (red)"
                })
                .small()
                .italics(),
            );
        });
        self.psd_plot(ui, doc, scene, &d.psd_pts, d.continuation.as_ref(), out);

        ui.horizontal(|ui| {
            heading(ui, "Profile");
            super::export_button(ui, "profile", &mut out.export);
        });
        let (xa, ya) = (Ax::lin("x", "mm"), Ax::lin("z", "µm"));
        let pts = d.profile_pts.clone();
        let pl = non_degenerate(plot("profile_plot", &xa, &ya), &pts).height(150.0);
        show_plot(ui, "profile_plot", pl, move |pu| {
            pu.line(Line::new("profile", PlotPoints::new(pts)).color(Color32::LIGHT_BLUE));
        });

        heading(ui, "Statistics");
        match &d.report {
            Ok(r) => stats_grid(ui, r),
            Err(e) => {
                ui.colored_label(ERROR_COLOR, e);
            }
        }

        let n_scales = d.scales.as_ref().map_or(0, |s| s.len());
        if n_scales > 1 {
            ui.horizontal(|ui| {
                heading(ui, "Scale profiles");
                egui::ComboBox::new("scale_shown", "shown")
                    .selected_text(format!(
                        "scale {}",
                        n_scales - self.scale_shown.min(n_scales - 1)
                    ))
                    .show_ui(ui, |ui| {
                        for i in 0..n_scales {
                            ui.selectable_value(
                                &mut self.scale_shown,
                                i,
                                format!("scale {}", n_scales - i),
                            );
                        }
                    });
                super::export_button(ui, "scales", &mut out.export);
            });
        }
        match &d.scales {
            Ok(s) if s.len() > 1 => {
                let i = self.scale_shown.min(s.len() - 1);
                let whole = d.profile_pts.clone();
                let part = d.scale_pts.get(i).cloned().unwrap_or_default();
                let label = format!("scale {}", s.len() - i);
                let pl = non_degenerate(plot("scale_plot", &xa, &ya), &whole)
                    .height(130.0)
                    .legend(Legend::default());
                show_plot(ui, "scale_plot", pl, move |pu| {
                    pu.line(
                        Line::new("whole profile", PlotPoints::new(whole))
                            .color(Color32::from_gray(110)),
                    );
                    pu.line(Line::new(label, PlotPoints::new(part)).color(Color32::GOLD));
                });
            }
            Ok(_) => {}
            Err(e) => {
                ui.colored_label(ERROR_COLOR, e);
            }
        }
        self.derived = Some(d);
    }

    fn psd_plot(
        &mut self,
        ui: &mut Ui,
        doc: &mut SceneFile,
        scene: &Scene,
        pts: &[[f64; 2]],
        continuation: Option<&ContinuationPts>,
        out: &mut PanelOutput,
    ) {
        let pts = pts.to_vec();
        // Lines: (index, log10 q) with usize::MAX for lambda_min.
        let mut lines: Vec<(usize, f64)> = self
            .cutoffs
            .iter()
            .enumerate()
            .filter_map(|(i, f)| {
                f.value()
                    .map(|l| (i, (2.0 * std::f64::consts::PI / l).log10()))
            })
            .collect();
        let lmin = scene
            .scales
            .shortest_wavelength
            .unwrap_or_else(|| surface::default_shortest_wavelength(scene.profile.dx));
        lines.push((usize::MAX, (2.0 * std::f64::consts::PI / lmin).log10()));
        let cont =
            continuation.map(|c| (c.hurst, c.fit.clone(), c.continued.clone(), c.noise.clone()));
        self.continuation_drawn = cont.as_ref().map_or([0; 3], |(_, f, c, n)| {
            [f.len(), c.len(), n.as_ref().map_or(0, Vec::len)]
        });
        if let Some(e) = &scene.scales.extension {
            let to = self.extend_drag.unwrap_or(e.to);
            lines.push((EXTEND_LINE, (2.0 * std::f64::consts::PI / to).log10()));
        }

        let dragging = self.dragging;
        let mut extent = pts.clone();
        if let Some((_, fit, continued, _)) = &cont {
            extent.extend(fit.iter().chain(continued));
        }
        extent.extend(
            lines
                .iter()
                .map(|(_, x)| [*x, pts.first().map_or(0.0, |p| p[1])]),
        );
        let (xa, ya) = (Ax::log("q", "rad/m"), Ax::log("C1", "m³"));
        let pl = non_degenerate(plot("psd_plot", &xa, &ya), &extent)
            .height(170.0)
            .allow_drag(false);
        let drawn_lines = lines.clone();
        let resp = show_plot(ui, "psd_plot", pl, move |pu| {
            if pts.len() < 64 {
                // A few spectral lines (a sinusoid, a sum of sinusoids): show them as points.
                pu.points(
                    egui_plot::Points::new("C1(q)", PlotPoints::new(pts.clone()))
                        .radius(3.0)
                        .color(Color32::LIGHT_GREEN),
                );
            }
            pu.line(Line::new("C1(q)", PlotPoints::new(pts)).color(Color32::LIGHT_GREEN));
            if let Some((hurst, fit, continued, noise)) = cont {
                pu.line(
                    Line::new(format!("fitted law, H = {hurst:.2}"), PlotPoints::new(fit))
                        .color(Color32::WHITE)
                        .width(2.0),
                );
                pu.line(
                    Line::new("continued (random phases)", PlotPoints::new(continued))
                        .color(CONTINUED)
                        .width(2.0)
                        .style(egui_plot::LineStyle::dashed_dense()),
                );
                if let Some(n) = noise {
                    pu.line(
                        Line::new("noise floor", PlotPoints::new(n))
                            .color(Color32::GRAY)
                            .style(egui_plot::LineStyle::dotted_dense()),
                    );
                }
            }
            for (i, x) in &drawn_lines {
                let (name, color) = if *i == usize::MAX {
                    ("λmin".to_string(), Color32::RED)
                } else if *i == EXTEND_LINE {
                    ("continued to".to_string(), CONTINUED)
                } else {
                    (format!("cut-off {}", i + 1), Color32::ORANGE)
                };
                let w = if dragging == Some(*i) { 3.0 } else { 1.5 };
                pu.vline(
                    VLine::new(name, *x)
                        .color(color)
                        .width(w)
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
            }
            pu.pointer_coordinate()
        });
        let resp = egui_plot::PlotResponse {
            inner: resp.inner.0,
            response: resp.response,
            transform: resp.transform,
            hovered_plot_item: resp.hovered_plot_item,
        };
        let r = &resp.response;
        let tf = &resp.transform;
        self.line_screen = lines
            .iter()
            .map(|(i, x)| {
                let pos =
                    tf.position_from_point(&egui_plot::PlotPoint::new(*x, tf.bounds().center().y));
                (*i, pos)
            })
            .collect();
        if r.drag_started()
            && let Some(pos) = ui.input(|i| i.pointer.press_origin())
        {
            self.dragging = self
                .line_screen
                .iter()
                .map(|(i, p)| (*i, (p.x - pos.x).abs()))
                .filter(|(_, d)| *d < 10.0)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i);
        }
        if let Some(i) = self.dragging {
            if let Some(coord) = resp.inner {
                let lambda = 2.0 * std::f64::consts::PI / 10f64.powf(coord.x);
                if i == usize::MAX {
                    self.use_shortest = true;
                    self.shortest.set_si(lambda);
                } else if i == EXTEND_LINE {
                    self.extend_drag = Some(lambda);
                } else if let Some(f) = self.cutoffs.get_mut(i) {
                    f.set_si(lambda);
                }
            }
            if r.drag_stopped() || !r.dragged() {
                self.dragging = None;
                if let Some(to) = self.extend_drag.take() {
                    doc.scales.extend_to = Some(to);
                }
                self.apply_scales(doc);
                out.changed = true;
            }
        }
    }

    /// The tables behind this panel's plots.
    pub fn tables(&self, scene: &Scene) -> Vec<Table> {
        let p = &scene.profile;
        let mut prof = Table::new("profile", &["x_m", "z_m"]);
        for (i, z) in p.z.iter().enumerate() {
            prof.push(vec![p.x0 + i as f64 * p.dx, *z]);
        }
        let mut out = vec![prof];
        if let Some(d) = &self.derived {
            let mut psd = Table::new("psd", &["q_rad_per_m", "c1_m3"]);
            for (q, c) in d.psd.q.iter().zip(&d.psd.c1) {
                psd.push(vec![*q, *c]);
            }
            out.push(psd);
            if let Ok(s) = &d.scales
                && s.len() > 1
            {
                let mut header = vec!["x_m".to_string()];
                header.extend((0..s.len()).map(|i| format!("z_scale{}_m", s.len() - i)));
                let mut t = Table {
                    name: "scales".into(),
                    header,
                    rows: Vec::new(),
                };
                for i in 0..p.points() {
                    let mut row = vec![p.x0 + i as f64 * p.dx];
                    row.extend(s.iter().map(|sp| sp.z.get(i).copied().unwrap_or(f64::NAN)));
                    t.push(row);
                }
                out.push(t);
            }
        }
        out
    }
}

/// The PSD as drawn: (log10 q, log10 C1) down to 1e-16 of the peak (below that is round-off:
/// a sampled sinusoid's PSD is one spike over a floor of ~1e-32 relative), its smallest and
/// largest value in each of [`PSD_BINS`] bins of log q where there are more points.
fn psd_points(psd: &Psd) -> Vec<[f64; 2]> {
    let floor = psd.c1.iter().cloned().fold(0.0, f64::max) * 1e-16;
    let pts: Vec<[f64; 2]> = psd
        .q
        .iter()
        .zip(&psd.c1)
        .filter(|(q, c)| **q > 0.0 && **c > floor)
        .map(|(q, c)| [q.log10(), c.log10()])
        .collect();
    if pts.len() <= 2 * PSD_BINS {
        return pts;
    }
    let (lo, hi) = (pts[0][0], pts[pts.len() - 1][0]);
    let w = (hi - lo) / PSD_BINS as f64;
    let mut out = Vec::with_capacity(2 * PSD_BINS);
    let mut i = 0;
    while i < pts.len() {
        let b = ((pts[i][0] - lo) / w).floor();
        let mut j = i;
        let (mut mn, mut mx) = (i, i);
        while j < pts.len() && ((pts[j][0] - lo) / w).floor() == b {
            if pts[j][1] < pts[mn][1] {
                mn = j;
            }
            if pts[j][1] > pts[mx][1] {
                mx = j;
            }
            j += 1;
        }
        let (f, s) = if mn <= mx { (mn, mx) } else { (mx, mn) };
        out.push(pts[f]);
        if s != f {
            out.push(pts[s]);
        }
        i = j;
    }
    out
}

/// A profile as plot points in mm / µm, decimated to a min/max envelope past [`MAX_DRAWN`].
fn profile_points(p: &Profile) -> Vec<[f64; 2]> {
    let n = p.points();
    let x = |i: usize| (p.x0 + i as f64 * p.dx) * 1e3;
    if n <= MAX_DRAWN {
        return (0..n).map(|i| [x(i), p.z[i] * 1e6]).collect();
    }
    let bins = MAX_DRAWN / 2;
    let mut v = Vec::with_capacity(2 * bins);
    for b in 0..bins {
        let (a, e) = (b * n / bins, ((b + 1) * n / bins).max(b * n / bins + 1));
        let (mut lo, mut hi) = ((a, p.z[a]), (a, p.z[a]));
        for i in a..e.min(n) {
            if p.z[i] < lo.1 {
                lo = (i, p.z[i]);
            }
            if p.z[i] > hi.1 {
                hi = (i, p.z[i]);
            }
        }
        let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
        v.push([x(first.0), first.1 * 1e6]);
        v.push([x(second.0), second.1 * 1e6]);
    }
    v
}

fn stats_grid(ui: &mut Ui, rep: &surface::SurfaceReport) {
    let r = &rep.stats;
    egui::Grid::new("stats")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            let um = |v: f64| format!("{} µm", sig(v * 1e6, 4));
            ui.label("points");
            ui.label(r.points.to_string());
            ui.label("step dx");
            ui.label(um(r.spacing));
            ui.end_row();
            ui.label("length");
            ui.label(format!("{} mm", sig(r.length * 1e3, 4)));
            ui.label("dropouts filled");
            ui.label(r.dropouts.to_string());
            ui.end_row();
            ui.label("Rq");
            ui.label(um(r.rq));
            ui.label("Ra");
            ui.label(um(r.ra));
            ui.end_row();
            ui.label("Rz");
            ui.label(um(r.rz));
            ui.label("rms slope");
            ui.label(sig(r.rms_slope, 4));
            ui.end_row();
            ui.label("rms curvature");
            ui.label(format!("{} 1/m", sig(r.rms_curvature, 4)));
            ui.label("λmin");
            ui.label(um(rep.shortest_wavelength));
            ui.end_row();
            let n = rep.scales.len();
            if n > 1 {
                for s in &rep.scales {
                    ui.label(format!("scale {} Rq", n - s.index));
                    ui.label(um(s.rq));
                    ui.label("band");
                    ui.label(format!(
                        "{} .. {} mm",
                        sig(s.shortest_wavelength * 1e3, 3),
                        sig(s.longest_wavelength * 1e3, 3)
                    ));
                    ui.end_row();
                }
            }
        });
}
