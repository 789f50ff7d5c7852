//! The desktop explorer (egui/eframe).
//!
//! The app edits a scene document — the very [`SceneFile`] that `rfx run` reads — and shows what
//! the library computes from it. It does no physics of its own: the profile, its statistics, PSD
//! and scales come from [`crate::surface`], the moduli from [`crate::material`], the analytic
//! curves from [`crate::theory`], the friction from [`crate::sweep::run_scene`] on a background
//! thread ([`worker`]).
//!
//! Layout: a menu bar, a tool bar (Run / Cancel, the state of the current run, the scene), the
//! input panels on the left (one file each: [`surface_panel`], [`material_panel`],
//! [`conditions`]), the live results in the centre ([`results`], under the running lesson's
//! text, [`lesson_panel`]) and a message log at the bottom. [`RfxApp::show`] draws it all into
//! any `egui::Ui`, which is what both the eframe window and the `egui_kittest` tests drive.
//!
//! State is never shown out of date without saying so: the tool bar tells the current run's
//! state (running with what the solver does and an estimate of the time left, finished, failed,
//! cancelled), and once the scene is edited after a run its plots carry a stale mark until the
//! next run.

pub mod conditions;
pub mod convergence_view;
pub mod curves;
pub mod export;
pub mod files;
pub mod fit_panel;
pub mod lesson_panel;
pub mod material_panel;
pub mod micro_view;
pub mod results;
pub mod samples;
pub mod surface_panel;
pub mod teaching;
pub mod whole_band_view;
pub mod widgets;
pub mod worker;

use eframe::egui;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use egui::{Color32, RichText, Ui};

use crate::scene::{Scene, SceneFile};
use export::Table;
use files::{FileTarget, Files, Picker};
use widgets::{ERROR_COLOR, WARN_COLOR, fmt_len, format_number};
use worker::{RunHandle, WorkerMsg};

/// Open the explorer window on `scene` (or the built-in default scene) and block until it is
/// closed. The error names what failed (no display, no OpenGL).
pub fn run_app(scene: Option<PathBuf>) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([900.0, 600.0])
            .with_title("rfx: rubber friction explorer"),
        ..Default::default()
    };
    eframe::run_native(
        "rfx",
        options,
        Box::new(move |cc| {
            let mut app = RfxApp::new(Picker::Dialog);
            match &scene {
                Some(p) => app.open_scene(p),
                None => app.autostart = true,
            }
            app.ctx = Some(cc.egui_ctx.clone());
            Ok(Box::new(Window(app)))
        }),
    )
    .map_err(|e| format!("cannot open the window: {e}"))
}

/// The eframe wrapper: all state and drawing live in [`RfxApp`].
struct Window(RfxApp);

impl eframe::App for Window {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.0.show(ui);
    }
}

/// Which input panel is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    Surface,
    Material,
    Conditions,
}

/// The state of the current (or last) run, as the tool bar tells it.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    Idle,
    Running,
    Finished { points: usize, seconds: f64 },
    Failed(String),
    Cancelled { points: usize, seconds: f64 },
}

/// A line of the message log.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    pub error: bool,
    pub text: String,
}

/// The whole explorer state.
pub struct RfxApp {
    /// The scene being edited (what Save writes, what Run validates).
    pub doc: SceneFile,
    /// Where the scene file lives; relative profile paths are resolved against its folder.
    pub origin: PathBuf,
    /// The validated scene, or the validation message, for the current `doc`.
    pub scene: Result<Scene, String>,
    /// Incremented every time `scene` is re-validated (panels cache derived views on it).
    pub generation: u64,
    dirty: bool,
    pub surface: surface_panel::SurfacePanel,
    pub material: material_panel::MaterialPanel,
    pub conditions: conditions::ConditionsPanel,
    pub results: results::ResultsPanel,
    /// The "Convergence" window (error against run time of the current scene).
    pub convergence: convergence_view::ConvergencePanel,
    /// The adhesion law fitted to the measured friction ("Fit adhesion to measured").
    pub fit: fit_panel::FitPanel,
    pub files: Files,
    pub run: Option<RunHandle>,
    pub notices: Vec<Notice>,
    pub tab: Tab,
    /// Start a run on the first frame (the default scene gives plots at once).
    pub autostart: bool,
    /// The context, once known (to wake the UI from other threads).
    pub ctx: Option<egui::Context>,
    /// Scenes still to run in the current lesson, with their curve labels.
    pub queue: VecDeque<(String, SceneFile)>,
    /// Label of the running scene's curve in the comparison.
    pub run_label: Option<String>,
    /// The lesson whose text is shown above the plots.
    pub lesson: Option<teaching::Lesson>,
    /// The state of the current run.
    pub status: RunStatus,
}

impl RfxApp {
    /// The explorer on the built-in default scene (see [`teaching::default_scene`]).
    pub fn new(picker: Picker) -> Self {
        let (doc, origin) = teaching::default_scene();
        let mut app = RfxApp {
            scene: Err("not validated yet".into()),
            generation: 0,
            dirty: true,
            surface: surface_panel::SurfacePanel::new(&doc),
            material: material_panel::MaterialPanel::new(&doc),
            conditions: conditions::ConditionsPanel::new(&doc),
            results: results::ResultsPanel::default(),
            convergence: convergence_view::ConvergencePanel::default(),
            fit: fit_panel::FitPanel::default(),
            files: Files::new(picker),
            run: None,
            notices: Vec::new(),
            tab: Tab::Surface,
            autostart: false,
            ctx: None,
            queue: VecDeque::new(),
            run_label: None,
            lesson: None,
            status: RunStatus::Idle,
            doc,
            origin,
        };
        app.revalidate();
        app
    }

    /// Replace the document (scene opened, teaching scene chosen): panels reload their fields,
    /// old results are cleared, a running job is cancelled.
    pub fn set_doc(&mut self, doc: SceneFile, origin: PathBuf) {
        self.cancel_run();
        self.run = None;
        self.fit.reset();
        self.surface = surface_panel::SurfacePanel::new(&doc);
        self.material = material_panel::MaterialPanel::new(&doc);
        self.conditions = conditions::ConditionsPanel::new(&doc);
        self.results.clear_current();
        self.doc = doc;
        self.origin = origin;
        self.dirty = true;
        self.revalidate();
    }

    /// Open a scene file; a bad file leaves the current scene and logs the message.
    pub fn open_scene(&mut self, path: &Path) {
        match Scene::load(path) {
            Ok(s) => {
                let file = s.file.clone();
                self.queue.clear();
                self.run_label = None;
                self.lesson = None;
                self.set_doc(file, path.to_path_buf());
                self.info(format!("opened scene {}", path.display()));
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    /// Save the document as TOML, atomically.
    pub fn save_scene(&mut self, path: &Path) {
        let text = self.doc.to_toml();
        match files::write_atomic(path, text.as_bytes()) {
            Ok(()) => self.info(format!("saved scene {}", path.display())),
            Err(e) => self.error(e.to_string()),
        }
    }

    /// Mark the document changed; it is re-validated before the next frame is drawn.
    pub fn touch(&mut self) {
        self.dirty = true;
    }

    /// Validate the document into a scene if it changed.
    pub fn revalidate(&mut self) {
        if !self.dirty {
            return;
        }
        self.dirty = false;
        self.generation += 1;
        let text = self.doc.to_toml();
        self.scene = Scene::from_toml(&text, &self.origin).map_err(|e| e.to_string());
        self.results.scene_changed(&text);
        self.results.set_measured(self.scene.as_ref().ok());
    }

    pub fn info(&mut self, text: String) {
        self.notices.push(Notice { error: false, text });
    }

    pub fn error(&mut self, text: String) {
        self.notices.push(Notice { error: true, text });
    }

    /// The last error message, if any (what the tests look for).
    pub fn last_error(&self) -> Option<&str> {
        self.notices
            .iter()
            .rev()
            .find(|n| n.error)
            .map(|n| n.text.as_str())
    }

    pub fn is_running(&self) -> bool {
        self.run.as_ref().is_some_and(|r| !r.is_finished())
    }

    /// Validate and start a run of the current scene on the solver thread.
    pub fn start_run(&mut self, ctx: &egui::Context) {
        self.revalidate();
        if self.is_running() {
            return;
        }
        if let Some(e) = self.first_field_error() {
            self.error(format!("cannot run: {e}"));
            return;
        }
        let scene = match &self.scene {
            Ok(s) => s.clone(),
            Err(e) => {
                let msg = format!("cannot run: {e}");
                self.error(msg);
                return;
            }
        };
        let label = self.run_label.take().unwrap_or_else(|| {
            // what tells this run from the earlier ones on the plot, unique among them
            let base = run_label(&self.doc, &scene);
            let taken = |l: &str| self.results.history.iter().any(|h| h.label == l);
            (1..)
                .map(|k| {
                    if k == 1 {
                        base.clone()
                    } else {
                        format!("{base} ({k})")
                    }
                })
                .find(|l| !taken(l))
                .unwrap_or(base)
        });
        self.info(format!(
            "run started: {label}: {} · {} velocities",
            scene_title(&self.doc),
            scene.conditions.velocities.len()
        ));
        self.results.begin(&scene, Some(label), self.doc.to_toml());
        self.status = RunStatus::Running;
        self.run = Some(worker::start_run(scene, ctx.clone()));
    }

    /// Validate the scene, open the "Convergence" window and start the study on its own job.
    pub fn start_convergence(&mut self, ctx: &egui::Context) {
        self.revalidate();
        if let Some(e) = self.first_field_error() {
            self.error(format!("cannot run the convergence study: {e}"));
            return;
        }
        match &self.scene {
            Ok(s) => {
                let s = s.clone();
                self.convergence.start(s, ctx);
            }
            Err(e) => {
                let msg = format!("cannot run the convergence study: {e}");
                self.error(msg);
            }
        }
    }

    /// Fit the adhesion law to the scene's measured friction on its own job
    /// ([`fit_panel`], what `rfx fit-adhesion` computes); the fields are filled when it ends.
    pub fn start_fit(&mut self, ctx: &egui::Context) {
        self.revalidate();
        if self.fit.is_running() {
            return;
        }
        if let Err(why) = fit_panel::availability(self.scene.as_ref().ok()) {
            self.error(format!("cannot fit the adhesion law: {why}"));
            return;
        }
        if let Some(e) = self.first_field_error() {
            self.error(format!("cannot fit the adhesion law: {e}"));
            return;
        }
        let Ok(scene) = self.scene.clone() else {
            return;
        };
        if let Some(m) = &scene.measured {
            let n = crate::sweep::fit::fit_velocities(&scene, m).map_or(0, |v| v.len());
            self.info(format!(
                "fitting the adhesion law to {}: the scene at its {n} dry velocities",
                m.path.display()
            ));
        }
        self.fit.start(scene, &self.doc, ctx);
    }

    /// Take in the fit's messages; a finished fit fills the adhesion fields (as typing them
    /// would: the document is edited and re-validated, the results marked stale).
    fn drain_fit(&mut self) {
        let before = self.fit.outcome.clone();
        if let Some(fit) = self.fit.drain(&self.doc) {
            self.material
                .set_adhesion(&mut self.doc, fit.tau0, fit.v0, fit.c);
            self.touch();
            self.revalidate();
            self.info(format!(
                "fitted adhesion law written into the fields: {}",
                fit_panel::report_lines(&fit)[1..].join("; ")
            ));
        } else if self.fit.outcome != before {
            match &self.fit.outcome {
                Some(fit_panel::FitOutcome::Failed(e)) => {
                    let e = format!("no adhesion fit: {e}");
                    self.error(e);
                }
                Some(fit_panel::FitOutcome::Cancelled) => {
                    self.info("adhesion fit cancelled".into())
                }
                _ => {}
            }
        }
    }

    /// Ask the running job to stop.
    pub fn cancel_run(&mut self) {
        if let Some(r) = &mut self.run
            && !r.is_finished()
        {
            r.cancel();
        }
    }

    /// The first invalid field of any panel.
    pub fn first_field_error(&self) -> Option<String> {
        self.surface
            .field_error()
            .or_else(|| self.material.field_error())
            .or_else(|| self.conditions.field_error())
    }

    /// Take in the worker's messages (never blocks).
    fn drain_worker(&mut self) {
        let Some(run) = &mut self.run else {
            return;
        };
        let msgs = run.drain();
        let elapsed = run.elapsed();
        for m in msgs {
            match m {
                WorkerMsg::Finished { wall_seconds } => {
                    self.results.finish(true);
                    let points = self.results.points.len();
                    self.status = RunStatus::Finished {
                        points,
                        seconds: wall_seconds,
                    };
                    self.info(format!(
                        "run finished: {points} point(s) in {}",
                        fmt_seconds(wall_seconds)
                    ));
                    self.next_in_queue();
                }
                WorkerMsg::Failed(e) => {
                    self.results.finish(false);
                    self.queue.clear();
                    self.status = RunStatus::Failed(e.clone());
                    self.error(format!("run failed: {e}"));
                }
                WorkerMsg::Cancelled => {
                    self.results.finish(false);
                    self.queue.clear();
                    self.status = RunStatus::Cancelled {
                        points: self.results.points.len(),
                        seconds: elapsed,
                    };
                    self.info(format!("run cancelled after {elapsed:.1} s"));
                }
                WorkerMsg::Notice(t) => self.info(t),
                other => self.results.receive(other),
            }
        }
    }

    /// Start a lesson: its first scene now, the others as each run finishes.
    pub fn start_lesson(&mut self, lesson: teaching::Lesson) {
        self.results.history.clear();
        self.results.hidden.clear();
        self.queue = lesson.scenes().into();
        self.lesson = Some(lesson);
        self.info(format!(
            "lesson \"{}\": {} run(s); its explanation is above the plots",
            lesson.title(),
            self.queue.len()
        ));
        self.origin = lesson.origin();
        self.next_in_queue();
    }

    /// Run the next queued scene, if any.
    fn next_in_queue(&mut self) {
        let Some((label, doc)) = self.queue.pop_front() else {
            return;
        };
        let origin = self.origin.clone();
        let queue = std::mem::take(&mut self.queue);
        self.set_doc(doc, origin);
        self.queue = queue;
        self.run_label = Some(label);
        if let Some(ctx) = self.ctx.clone() {
            self.start_run(&ctx);
        } else {
            self.autostart = true;
        }
    }

    /// Handle chosen paths (dialog answers or scripted ones).
    fn handle_files(&mut self) {
        let answers = self.files.poll();
        for n in self.files.take_notices() {
            self.error(n);
        }
        for (target, path) in answers {
            let Some(path) = path else {
                continue; // dialog cancelled
            };
            self.use_path(target, &path);
        }
    }

    /// What a chosen path does. Public so that tests and scripts can feed paths directly.
    pub fn use_path(&mut self, target: FileTarget, path: &Path) {
        match target {
            FileTarget::Profile => match self.surface.load_file(&mut self.doc, path) {
                Err(e) => self.error(e),
                Ok(note) => {
                    self.touch();
                    self.revalidate();
                    match &self.scene {
                        Ok(_) => self.info(format!("loaded profile {}", path.display())),
                        Err(e) => {
                            let e = e.clone();
                            self.error(e);
                        }
                    }
                    if let Some(n) = note {
                        self.info(n);
                    }
                }
            },
            FileTarget::MasterCurve => match self.material.import_master_curve(&mut self.doc, path)
            {
                Ok(msg) => {
                    self.touch();
                    self.info(msg);
                }
                Err(e) => self.error(e),
            },
            FileTarget::Measured => {
                // checked before it enters the scene: a bad file names its line and changes
                // nothing
                match crate::measured::MeasuredFriction::load(path) {
                    Err(e) => self.error(e.to_string()),
                    Ok(m) => {
                        self.doc.measured = Some(crate::scene::MeasuredFile {
                            path: path.display().to_string(),
                        });
                        self.touch();
                        self.revalidate();
                        match &self.scene {
                            Ok(_) => self.info(format!(
                                "loaded measured friction {} ({} points)",
                                path.display(),
                                m.points.len()
                            )),
                            Err(e) => {
                                let e = e.clone();
                                self.error(e);
                            }
                        }
                    }
                }
            }
            FileTarget::OpenScene => self.open_scene(path),
            FileTarget::SaveScene => self.save_scene(path),
            FileTarget::ExportFolder => self.export_all(path),
            FileTarget::ExportPlot(name) => {
                let tables = self.tables();
                match tables.iter().find(|t| t.name == name) {
                    Some(t) if t.rows.is_empty() => {
                        self.error(format!("no data for {name} yet: nothing written"))
                    }
                    Some(t) => match t.write(path) {
                        Ok(()) => {
                            self.info(format!("wrote {} ({} rows)", path.display(), t.rows.len()))
                        }
                        Err(e) => self.error(e.to_string()),
                    },
                    None => self.error(format!("no data for {name} yet: nothing written")),
                }
            }
        }
    }

    /// Every plot's data.
    pub fn tables(&self) -> Vec<Table> {
        let mut t = Vec::new();
        if let Ok(scene) = &self.scene {
            t.extend(self.surface.tables(scene));
            t.extend(self.material.tables(scene));
        }
        t.extend(self.results.tables());
        t.extend(self.convergence.tables());
        t
    }

    /// Write every plot's data and the scene into `dir`.
    pub fn export_all(&mut self, dir: &Path) {
        if let Err(e) = std::fs::create_dir_all(dir) {
            self.error(format!("{}: cannot create folder: {e}", dir.display()));
            return;
        }
        let tables: Vec<Table> = self
            .tables()
            .into_iter()
            .filter(|t| !t.rows.is_empty())
            .collect();
        let scene = self.doc.to_toml();
        match export::write_all(dir, &tables, &[("scene.toml", scene.as_bytes())]) {
            Ok(paths) => self.info(format!(
                "exported {} CSV file(s) and scene.toml into {}",
                paths.len() - 1,
                dir.display()
            )),
            Err(e) => self.error(e.to_string()),
        }
    }

    /// Draw the whole explorer into `ui` (the eframe window's root, or a test harness).
    pub fn show(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        if self.ctx.is_none() {
            self.ctx = Some(ctx.clone());
        }
        self.handle_files();
        self.drain_worker();
        self.drain_fit();
        self.files.ui(&ctx);
        self.revalidate();
        if self.autostart {
            self.autostart = false;
            self.start_run(&ctx);
        }
        if self.is_running() || self.fit.is_running() {
            // Keep the elapsed-time display ticking between solver messages.
            ctx.request_repaint_after(std::time::Duration::from_millis(250));
        }

        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::top("toolbar").show(ui, |ui| self.tool_bar(ui));
        egui::Panel::bottom("log")
            .resizable(true)
            .default_size(70.0)
            .show(ui, |ui| self.log(ui));
        egui::Panel::left("inputs")
            .resizable(true)
            .default_size(460.0)
            .min_size(320.0)
            .show(ui, |ui| self.inputs(ui));
        let scene = self.scene.as_ref().ok();
        self.convergence.window(&ctx, scene);
        if let Some(name) = self.convergence.export.take() {
            self.files.request(FileTarget::ExportPlot(name), &ctx);
        }
        egui::CentralPanel::default_margins().show(ui, |ui| {
            let mut export = None;
            if let Some(l) = self.lesson
                && !lesson_panel::ui(ui, l, &self.results, self.queue.len())
            {
                self.lesson = None;
            }
            self.results.ui(ui, &mut export);
            if let Some(name) = export {
                self.files.request(FileTarget::ExportPlot(name), &ctx);
            }
        });
    }

    fn menu_bar(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open scene…").clicked() {
                    self.files.request(FileTarget::OpenScene, &ctx);
                    ui.close();
                }
                if ui.button("Save scene…").clicked() {
                    self.files.request(FileTarget::SaveScene, &ctx);
                    ui.close();
                }
                if ui.button("Export all…").clicked() {
                    self.files.request(FileTarget::ExportFolder, &ctx);
                    ui.close();
                }
                if ui.button("Default scene").clicked() {
                    let (doc, origin) = teaching::default_scene();
                    self.queue.clear();
                    self.lesson = None;
                    self.set_doc(doc, origin);
                    ui.close();
                }
            });
            ui.menu_button("Teaching scenes", |ui| {
                for lesson in teaching::ALL {
                    if ui
                        .button(lesson.title())
                        .on_hover_text(lesson.explanation())
                        .clicked()
                    {
                        self.start_lesson(lesson);
                        ui.close();
                    }
                }
            });
        });
    }

    fn tool_bar(&mut self, ui: &mut Ui) {
        let ctx = ui.ctx().clone();
        ui.horizontal(|ui| {
            let running = self.is_running();
            if ui
                .add_enabled(!running, egui::Button::new(RichText::new("Run").strong()))
                .on_hover_text("Validate the scene and run the velocity sweep")
                .clicked()
            {
                self.start_run(&ctx);
            }
            if ui
                .add_enabled(running, egui::Button::new("Cancel"))
                .clicked()
            {
                self.cancel_run();
            }
            if ui
                .add_enabled(
                    !self.convergence.is_running(),
                    egui::Button::new("Convergence"),
                )
                .on_hover_text(
                    "Error against run time: the current scene at rising resolution (rfx convergence)",
                )
                .clicked()
            {
                self.start_convergence(&ctx);
            }
            self.status_ui(ui, running);
            ui.separator();
            match &self.scene {
                Ok(s) => {
                    let title = scene_title(&self.doc);
                    ui.label(format!(
                        "scene: {title} · {} · {} · {} velocities · {}",
                        s.material.name,
                        if s.conditions.wet { "wet" } else { "dry" },
                        s.conditions.velocities.len(),
                        if crate::solver::steady::solves(&s.numerics) {
                            "small strain, steady"
                        } else {
                            "finite strain, time-stepped"
                        }
                    ))
                    .on_hover_text(&s.profile.source);
                }
                Err(e) => {
                    let text = match widget_hint(e) {
                        Some(h) => format!("scene invalid: {h}  ({e})"),
                        None => format!("scene invalid: {e}"),
                    };
                    ui.label(RichText::new(text).color(ERROR_COLOR));
                }
            }
        });
    }

    /// The progress bar and the state of the current run in words.
    fn status_ui(&self, ui: &mut Ui, running: bool) {
        let (done, total) = self.results.progress_counts();
        let frac = self.results.overall_fraction();
        let (text, colour) = match &self.status {
            _ if running => {
                let text = if self.run.as_ref().is_some_and(|r| r.is_cancel_requested()) {
                    "cancelling…".to_string()
                } else {
                    let elapsed = self.run.as_ref().map_or(0.0, |r| r.elapsed());
                    // once a point is done, the points' mean time; before, the fraction
                    let left = if done > 0 && total > done {
                        time_left(elapsed, done as f64 / total as f64)
                    } else {
                        time_left(elapsed, frac)
                    };
                    format!(
                        "running point {}/{} · {elapsed:.1} s{left}",
                        (done + 1).min(total.max(1)),
                        total,
                    )
                };
                (text, None)
            }
            RunStatus::Idle => ("not run yet".to_string(), None),
            RunStatus::Running => (format!("{done}/{total} points"), None),
            RunStatus::Finished { points, seconds } => (
                format!("finished: {points} point(s) in {}", fmt_seconds(*seconds)),
                None,
            ),
            RunStatus::Failed(e) => {
                let short: String = e.chars().take(80).collect();
                (format!("failed: {short}"), Some(ERROR_COLOR))
            }
            RunStatus::Cancelled { points, seconds } => (
                format!("cancelled after {seconds:.1} s ({points} point(s) done)"),
                Some(WARN_COLOR),
            ),
        };
        let bar = egui::ProgressBar::new(frac as f32)
            .desired_width(330.0)
            .text(RichText::new(text).color(colour.unwrap_or(ui.visuals().text_color())));
        ui.add(bar);
        if running && let Some(a) = self.results.activity() {
            ui.label(a);
        }
        if self.results.stale && !running {
            ui.label(RichText::new("stale: scene edited, Run to update").color(WARN_COLOR));
        }
    }

    fn log(&mut self, ui: &mut Ui) {
        egui::ScrollArea::vertical()
            .stick_to_bottom(true)
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for n in &self.notices {
                    let color = if n.error { ERROR_COLOR } else { Color32::GRAY };
                    ui.label(RichText::new(&n.text).color(color));
                }
            });
    }

    fn inputs(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tab, Tab::Surface, "Surface");
            ui.selectable_value(&mut self.tab, Tab::Material, "Material");
            ui.selectable_value(&mut self.tab, Tab::Conditions, "Conditions & numerics");
        });
        ui.separator();
        let ctx = ui.ctx().clone();
        let mut fit_start = false;
        egui::ScrollArea::vertical()
            .auto_shrink([false, false])
            .show(ui, |ui| {
                let scene = self.scene.as_ref().ok();
                let out = match self.tab {
                    Tab::Surface => self.surface.ui(ui, &mut self.doc, scene, self.generation),
                    Tab::Material => {
                        self.material
                            .ui(ui, &mut self.doc, scene, self.generation, &self.fit)
                    }
                    Tab::Conditions => self.conditions.ui(ui, &mut self.doc, scene, &self.fit),
                };
                match out.fit {
                    Some(fit_panel::FitAction::Start) => fit_start = true,
                    Some(fit_panel::FitAction::Cancel) => self.fit.cancel(),
                    None => {}
                }
                if out.changed {
                    self.touch();
                }
                if let Some(t) = out.request {
                    self.files.request(t, &ctx);
                }
                if let Some(name) = out.export {
                    self.files.request(FileTarget::ExportPlot(name), &ctx);
                }
                if let Some(e) = out.error {
                    self.error(e);
                }
                if let Some(n) = out.note {
                    self.info(n);
                }
            });
        if fit_start {
            self.start_fit(&ctx);
        }
    }
}

/// What a panel's frame asks of the app.
#[derive(Debug, Default)]
pub struct PanelOutput {
    /// The document changed.
    pub changed: bool,
    /// Open a file dialog for this.
    pub request: Option<FileTarget>,
    /// Save this plot's table.
    pub export: Option<&'static str>,
    /// A message to log.
    pub error: Option<String>,
    /// Something the user should know (logged as information).
    pub note: Option<String>,
    /// Start or cancel the adhesion fit ([`fit_panel`]).
    pub fit: Option<fit_panel::FitAction>,
}

/// Seconds as read: `0.046 s`, `3.2 s`, `74 s`.
pub fn fmt_seconds(s: f64) -> String {
    if s < 10.0 {
        format!(
            "{} s",
            widgets::short(widgets::sig(s, 2).parse().unwrap_or(s))
        )
    } else {
        format!("{s:.0} s")
    }
}

/// ", about 12 s left", from the time so far and the fraction done (once it means something).
pub fn time_left(elapsed: f64, fraction: f64) -> String {
    if !(0.02..1.0).contains(&fraction) || elapsed < 1.0 {
        return String::new();
    }
    let left = elapsed * (1.0 - fraction) / fraction;
    if left < 1.0 {
        String::new()
    } else if left < 120.0 {
        format!(", about {left:.0} s left")
    } else {
        format!(", about {:.0} min left", left / 60.0)
    }
}

/// A scene's title in words and units: "sinusoid h0 = 5 µm, λ = 1 mm",
/// "fine_asphalt.csv, window 0–20 mm", "self-affine H = 0.8, Rq = 20 µm, L = 4 mm".
pub fn scene_title(doc: &SceneFile) -> String {
    use crate::scene::SurfaceKind;
    let s = &doc.surface;
    match s.kind {
        SurfaceKind::Sinusoid => {
            let a = s.amplitude.as_ref().map(|n| n.to_vec()).unwrap_or_default();
            let l = s
                .wavelength
                .as_ref()
                .map(|n| n.to_vec())
                .unwrap_or_default();
            match (a.as_slice(), l.as_slice()) {
                ([a], [l]) => format!("sinusoid h0 = {}, λ = {}", fmt_len(*a), fmt_len(*l)),
                (_, l) if !l.is_empty() => format!(
                    "{} sinusoids, λ = {} … {}",
                    l.len(),
                    fmt_len(l.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
                    fmt_len(l.iter().copied().fold(f64::INFINITY, f64::min))
                ),
                _ => "sinusoid".into(),
            }
        }
        SurfaceKind::SelfAffine => format!(
            "self-affine H = {}, Rq = {}, L = {}",
            s.hurst.map_or("?".into(), format_number),
            s.rms.map_or("?".into(), fmt_len),
            s.length.map_or("?".into(), fmt_len)
        ),
        SurfaceKind::File => {
            let name = s
                .path
                .as_deref()
                .map(|p| {
                    Path::new(p)
                        .file_name()
                        .map_or(p.to_string(), |f| f.to_string_lossy().into_owned())
                })
                .unwrap_or_else(|| "profile file".into());
            match s.window.as_deref() {
                Some([a, b]) => format!(
                    "{name}, window {}–{} mm",
                    format_number(a * 1e3),
                    format_number((a + b) * 1e3)
                ),
                _ => format!("{name}, whole record"),
            }
        }
    }
}

/// The default label of a run's curves: the road, the compound and dry or wet
/// ("fine_asphalt · filled_sbr · dry").
pub fn run_label(doc: &SceneFile, scene: &Scene) -> String {
    use crate::scene::SurfaceKind;
    let road = match doc.surface.kind {
        SurfaceKind::File => doc
            .surface
            .path
            .as_deref()
            .and_then(|p| Path::new(p).file_stem())
            .map_or("profile".into(), |s| s.to_string_lossy().into_owned()),
        SurfaceKind::Sinusoid => "sinusoid".into(),
        SurfaceKind::SelfAffine => "self-affine".into(),
    };
    format!(
        "{road} · {} · {}",
        scene.material.name,
        if scene.conditions.wet { "wet" } else { "dry" }
    )
}

/// The widgets that set what a scene validation message names (its TOML key), so the message
/// points at the explorer's own fields.
pub fn widget_hint(message: &str) -> Option<&'static str> {
    let hints: [(&str, &str); 9] = [
        (
            "no adhesion law",
            "this dry scene needs an adhesion law: tick \"Override the compound's adhesion law\" \
             (Material tab) or \"Wet road (no adhesion)\" (Conditions tab)",
        ),
        ("adhesion.", "Material tab: the adhesion law's fields"),
        ("conditions.pressure", "Conditions tab: Nominal pressure p0"),
        (
            "conditions.velocities",
            "Conditions tab: the velocity range",
        ),
        ("conditions.temperature", "Conditions tab: Temperature T"),
        ("surface.window", "Surface tab: Window start and length"),
        (
            "scales.",
            "Surface tab: Scales (cut-offs, shortest wavelength)",
        ),
        ("material.", "Material tab: the compound's fields"),
        ("surface.", "Surface tab: the profile source"),
    ];
    hints
        .iter()
        .find(|(k, _)| message.contains(k))
        .map(|(_, h)| *h)
}

/// A small "CSV" button that asks to export the named plot's data.
pub fn export_button(ui: &mut Ui, name: &'static str, out: &mut Option<&'static str>) {
    if ui
        .small_button(format!("CSV {name}"))
        .on_hover_text("Save this plot's data as CSV")
        .clicked()
    {
        *out = Some(name);
    }
}
