//! The explorer driven through its real UI with egui_kittest (no GPU, no window).
//!
//! File dialogs are replaced by a scripted picker: clicking "Browse…" takes the next path of the
//! script through the same code path a dialog answer takes.
#![cfg(feature = "gui")]

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rfx::app::files::Picker;
use rfx::app::{RfxApp, Tab};
use rfx::scene::{SceneFile, SurfaceKind};

fn harness(app: RfxApp) -> Harness<'static, RfxApp> {
    Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut RfxApp| app.show(ui), app)
}

fn scripted(paths: &[&Path]) -> RfxApp {
    RfxApp::new(Picker::Scripted(
        paths
            .iter()
            .map(|p| p.to_path_buf())
            .collect::<VecDeque<PathBuf>>(),
    ))
}

/// A small deterministic scene: one sinusoid, filled_sbr, two velocities, draft resolution.
fn small_scene() -> SceneFile {
    let text = r#"
[surface]
kind = "sinusoid"
amplitude = 5.0e-6
wavelength = 1.0e-3

[material]
preset = "filled_sbr"

[conditions]
pressure = 5.0e5
velocities = [1.0e-3, 1.0e-2]
temperature = 20.0
wet = false

[numerics]
quality = "draft"
model = "small_strain"
"#;
    toml::from_str(text).expect("test scene parses")
}

/// Step frames (in real time) until `done` holds or `timeout` passes; returns whether it held.
fn step_until(
    h: &mut Harness<'_, RfxApp>,
    timeout: Duration,
    done: impl Fn(&RfxApp) -> bool,
) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        h.step();
        if done(h.state()) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

/// Drags with the primary button from `start` by `dx` pixels along x, in six moves, and lets
/// the app settle.
fn drag(h: &mut Harness<'_, RfxApp>, start: egui::Pos2, dx: f32) {
    h.event(egui::Event::PointerMoved(start));
    h.step();
    h.event(egui::Event::PointerButton {
        pos: start,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Default::default(),
    });
    h.step();
    for k in 1..=6 {
        h.event(egui::Event::PointerMoved(
            start + egui::vec2(dx * k as f32 / 6.0, 0.0),
        ));
        h.step();
    }
    h.event(egui::Event::PointerButton {
        pos: start + egui::vec2(dx, 0.0),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Default::default(),
    });
    h.run_steps(3);
}

#[test]
fn default_scene_opens_valid() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(2);
    let app = h.state();
    assert!(
        app.scene.is_ok(),
        "default scene invalid: {:?}",
        app.scene.as_ref().err()
    );
    assert!(app.doc.conditions.velocities.len() >= 3, "a velocity sweep");
    assert_eq!(app.doc.material.preset.as_deref(), Some("filled_sbr"));
    h.get_by_label("Run");
    h.get_by_label("Surface");
}

/// The scene the explorer opens with (two scales on the bundled fine asphalt, five velocities,
/// the small-strain steady state) runs to the end well within a minute, and its friction rises
/// with velocity below the compound's loss peak while the real contact area falls.
#[test]
fn default_scene_runs_in_seconds() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(2);
    let t0 = Instant::now();
    h.get_by_label("Run").click();
    // frames at a display's 60 Hz, as a window repaints while the worker streams results (a
    // faster loop would measure the harness: each frame lays out the plots, about 2 ms of a
    // core that the solver then lacks)
    let frame = Duration::from_secs_f64(1.0 / 60.0);
    let (mut frames, mut ui) = (0usize, 0.0f64);
    let mut done = false;
    while t0.elapsed() < Duration::from_secs(60) {
        let f0 = Instant::now();
        h.step();
        ui += f0.elapsed().as_secs_f64();
        frames += 1;
        if !h.state().is_running() && h.state().run.is_some() {
            done = true;
            break;
        }
        std::thread::sleep(frame.saturating_sub(f0.elapsed()));
    }
    assert!(done, "the default scene did not finish within 60 s");
    println!(
        "default scene: 5 velocities in {:.2} s ({frames} frames, {:.1} ms each)",
        t0.elapsed().as_secs_f64(),
        1e3 * ui / frames as f64
    );
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    let pts = &app.results.points;
    assert_eq!(pts.len(), 5);
    let mut pts: Vec<_> = pts.iter().collect();
    pts.sort_by(|a, b| a.velocity.total_cmp(&b.velocity));
    for w in pts.windows(2) {
        assert!(w[1].mu_hys > w[0].mu_hys, "mu_hys rises with v");
        assert!(
            w[1].contact_area_ratio < w[0].contact_area_ratio,
            "A/A0 falls with v"
        );
    }
    // the time-series plot says what it shows: one node passage of a steady state
    h.run_steps(2);
    h.get_by_label_contains("steady state, one node passage");
}

#[test]
fn run_small_scene_and_see_results() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    app.set_doc(small_scene(), PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(2);
    h.get_by_label("Run").click();
    assert!(
        step_until(&mut h, Duration::from_secs(120), |a| !a.is_running()
            && a.run.is_some()),
        "run did not finish"
    );
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    assert_eq!(app.results.points.len(), 2);
    for p in &app.results.points {
        assert!(p.mu_hys.is_finite() && p.mu_hys >= 0.0);
        assert!((p.mu_total - (p.mu_hys + p.mu_adh)).abs() < 1e-12);
    }
    // The finished run is in the log and the mu(v) table has one row per point.
    assert!(app.notices.iter().any(|n| n.text.contains("run finished")));
    let mu = app.tables().into_iter().find(|t| t.name == "mu_v").unwrap();
    assert_eq!(mu.rows.len(), 2);
}

#[test]
fn cancel_stops_within_100_ms() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    let mut doc = small_scene();
    doc.conditions.velocities = vec![1e-4, 1e-3, 1e-2, 1e-1, 1.0];
    doc.numerics.quality = rfx::solver::Quality::Standard;
    // time-stepped, so that the run lasts (the small-strain steady state takes milliseconds)
    doc.numerics.model = rfx::solver::Model::FiniteStrain;
    app.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(1);
    h.get_by_label("Run").click();
    // Wait until the solver is really working on a point.
    assert!(step_until(&mut h, Duration::from_secs(60), |a| !a
        .results
        .running
        .is_empty()));
    h.get_by_label("Cancel").click();
    let t0 = Instant::now();
    assert!(step_until(&mut h, Duration::from_secs(5), |a| !a.is_running()));
    let dt = t0.elapsed();
    assert!(dt < Duration::from_millis(100), "cancel took {dt:?}");
    let app = h.state();
    assert!(app.notices.iter().any(|n| n.text.contains("cancelled")));
    assert!(app.results.points.len() < 5);
}

#[test]
fn change_material_preset() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.state_mut().tab = Tab::Material;
    h.run_steps(2);
    h.get_by_label("Compound").click();
    h.run_steps(2);
    h.get_by_label("soft_tread").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.doc.material.preset.as_deref(), Some("soft_tread"));
    let scene = app.scene.as_ref().expect("valid");
    assert_eq!(scene.material.name, "soft_tread");
}

#[test]
fn invalid_field_shows_message_and_blocks_run() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    let field = h.get_by_label("Nominal pressure p0");
    field.click();
    h.run_steps(1);
    h.get_by_label("Nominal pressure p0").type_text("x");
    h.run_steps(2);
    h.get_by_label_contains("is not a number (in kPa)");
    h.get_by_label("Run").click();
    h.run_steps(2);
    let app = h.state();
    assert!(!app.is_running());
    assert!(app.last_error().unwrap().contains("Nominal pressure p0"));
}

#[test]
fn broken_profile_file_shows_message_and_keeps_scene() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.csv");
    std::fs::write(&bad, "x,z\n0.0,1e-6\n0.001,oops\n0.002\n").unwrap();
    let mut h = harness(scripted(&[&bad]));
    h.run_steps(2);
    let before = h.state().doc.surface.clone();
    h.get_by_label("Profile file").click();
    h.run_steps(2);
    h.get_by_label("Browse…").click();
    h.run_steps(3);
    let app = h.state();
    let e = app.last_error().expect("an error message");
    assert!(e.contains("broken.csv"), "message names the file: {e}");
    assert_eq!(app.doc.surface, before, "the scene keeps its surface");
    assert!(app.scene.is_ok());
    // The message is on screen.
    h.get_by_label_contains("broken.csv");
}

#[test]
fn load_profile_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("road.csv");
    let mut text = String::from("x,z\n");
    for i in 0..2048 {
        let x = i as f64 * 5e-6;
        let z = 20e-6 * (2.0 * std::f64::consts::PI * x / 1e-3).sin()
            + 5e-6 * (2.0 * std::f64::consts::PI * x / 2.5e-4).cos();
        text.push_str(&format!("{x},{z}\n"));
    }
    std::fs::write(&good, text).unwrap();
    let mut h = harness(scripted(&[&good]));
    h.run_steps(2);
    h.get_by_label("Profile file").click();
    h.run_steps(2);
    h.get_by_label("Browse…").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    assert_eq!(app.doc.surface.kind, SurfaceKind::File);
    let scene = app.scene.as_ref().expect("valid scene");
    assert_eq!(scene.profile.points(), 2048);
    assert!((scene.profile.dx - 5e-6).abs() < 1e-12);
}

#[test]
fn export_csv_to_temp_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mu_v.csv");
    let all = dir.path().join("all");
    let mut app = scripted(&[&out, &all]);
    app.set_doc(small_scene(), PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(1);
    h.get_by_label("Run").click();
    assert!(step_until(&mut h, Duration::from_secs(120), |a| !a.is_running()));
    h.get_by_label("CSV mu_v").click();
    h.run_steps(2);
    let text = std::fs::read_to_string(&out).expect("mu_v.csv written");
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("velocity_m_per_s,pressure_pa,mu_hys")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 2);
    let v: f64 = rows[1].split(',').next().unwrap().parse().unwrap();
    assert!((v - 1e-2).abs() < 1e-15);
    // Export all into a folder.
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Export all…").click();
    h.run_steps(3);
    for f in [
        "mu_v.csv",
        "profile.csv",
        "psd.csv",
        "moduli.csv",
        "scene.toml",
    ] {
        assert!(all.join(f).is_file(), "{f} missing");
    }
    // The saved scene is the same file `rfx run` reads.
    let back = rfx::scene::Scene::load(&all.join("scene.toml")).expect("scene reloads");
    assert_eq!(back.conditions.velocities, vec![1e-3, 1e-2]);
    // No temporary files are left behind.
    let stray: Vec<_> = std::fs::read_dir(&all)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".tmp"))
        .collect();
    assert!(stray.is_empty());
}

#[test]
fn move_cutoff_by_dragging() {
    // on a one-scale scene (the default has a cut-off already)
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    let (doc, origin) = rfx::app::teaching::sinusoid_scene();
    app.set_doc(doc, origin);
    let mut h = harness(app);
    h.run_steps(2);
    h.get_by_label("Add cut-off").click();
    h.run_steps(3);
    let before = h.state().doc.scales.cutoffs.clone();
    assert_eq!(before.len(), 1);
    // Bring the PSD plot into view in the scrolling panel.
    h.get_by_label("drag the dashed lines: cut-offs (orange), λmin (red)")
        .scroll_to_me();
    h.run_steps(3);
    let start = h
        .state()
        .surface
        .line_screen
        .iter()
        .find(|(i, _)| *i == 0)
        .map(|(_, p)| *p)
        .expect("cut-off line drawn");
    // Drag the line 60 px to the right (higher q, shorter wavelength).
    drag(&mut h, start, 60.0);
    let after = h.state().doc.scales.cutoffs.clone();
    assert_eq!(after.len(), 1);
    assert!(
        after[0] < before[0] * 0.9,
        "cut-off moved to a shorter wavelength: {before:?} -> {after:?}"
    );
}

#[test]
fn load_bundled_sample() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(2);
    h.get_by_label("Bundled sample").click();
    h.run_steps(2);
    h.get_by_label("Sample").click();
    h.run_steps(2);
    h.get_by_label("fine_asphalt.csv").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    assert_eq!(app.doc.surface.kind, SurfaceKind::File);
    assert!(
        app.doc
            .surface
            .path
            .as_deref()
            .unwrap()
            .ends_with("fine_asphalt.csv")
    );
    let scene = app.scene.as_ref().expect("valid scene");
    assert!(scene.profile.points() > 1000);
    // The statistics come from the library and are on screen.
    let stats = rfx::surface::surface_stats(&scene.profile);
    assert!(stats.rq > 0.0);
    h.get_by_label("Statistics");
}

#[test]
fn import_master_curve_fits_prony_series() {
    // A broad Havriliak-Negami master curve (what DMA data of a filled rubber look like):
    // E* = E_g + (E_r - E_g) / (1 + (i w t)^a)^b.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("dma.csv");
    let hn = |f: f64| {
        let (er, eg, t, a, b) = (6e6, 600e6, 1e-3, 0.5, 0.4);
        let iwt = num_complex::Complex64::new(0.0, 2.0 * std::f64::consts::PI * f * t);
        eg + (er - eg) / (1.0 + iwt.powf(a)).powf(b)
    };
    let mut text = String::from("f (Hz),E' (Pa),E'' (Pa)\n");
    for k in 0..=60 {
        let f = 10f64.powf(-2.0 + k as f64 / 10.0);
        let e = hn(f);
        text.push_str(&format!("{f},{},{}\n", e.re, e.im));
    }
    std::fs::write(&csv, text).unwrap();
    // on a wet scene: a fitted compound has no adhesion law of its own, and a dry scene needs one
    let mut app = scripted(&[&csv]);
    let (doc, origin) = rfx::app::teaching::sinusoid_scene();
    app.set_doc(doc, origin);
    let mut h = harness(app);
    h.state_mut().tab = Tab::Material;
    h.run_steps(2);
    h.get_by_label("Import master curve…").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    assert!(
        app.doc.material.preset.is_none(),
        "the fit is a custom material"
    );
    let scene = app.scene.as_ref().expect("valid scene");
    // The fitted material reproduces the data it was fitted to at 20 °C (T_ref): |E*| within
    // 3 %, E'' within 10 %.
    for f in [0.1, 10.0, 1000.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let want = hn(f);
        let got = scene.material.complex_youngs_modulus(w, 20.0);
        let rel = (got.norm() - want.norm()).abs() / want.norm();
        assert!(
            rel < 0.03,
            "|E*({f} Hz)| off by {rel}; {:?}",
            app.material.fit_note
        );
        let rel2 = (got.im - want.im).abs() / want.im;
        assert!(rel2 < 0.1, "E''({f} Hz) = {}, want {}", got.im, want.im);
    }
    // The fit summary is on screen (in the panel and in the log).
    assert!(h.query_all_by_label_contains("fitted").count() >= 1);
    // The plot's data points are in its export beside the fitted curve.
    let data = h
        .state()
        .tables()
        .into_iter()
        .find(|t| t.name == "master_curve")
        .expect("the imported points are exported");
    assert_eq!(data.rows.len(), 61);
}

/// Regression: a one-velocity run (and a running point whose trace has a single sample) made
/// egui_plot abort on degenerate plot bounds.
#[test]
fn single_point_plots_do_not_panic() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    let mut doc = small_scene();
    doc.conditions.velocities = vec![1e-3];
    app.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(1);
    h.get_by_label("Run").click();
    assert!(step_until(&mut h, Duration::from_secs(120), |a| !a.is_running()));
    h.run_steps(3);
    assert_eq!(h.state().results.points.len(), 1);
}

#[test]
fn save_and_open_scene_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.toml");
    let mut app = scripted(&[&path, &path]);
    let mut doc = small_scene();
    doc.conditions.temperature = 35.0;
    app.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(1);
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Save scene…").click();
    h.run_steps(2);
    // The saved file is a valid scene for `rfx run`.
    let saved = rfx::scene::Scene::load(&path).expect("saved scene loads");
    assert_eq!(saved.conditions.temperature, 35.0);
    // Change the document, then open the saved file again.
    h.state_mut()
        .set_doc(small_scene(), PathBuf::from("other.toml"));
    h.run_steps(1);
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Open scene…").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.last_error().is_none(), "{:?}", app.last_error());
    assert_eq!(app.doc.conditions.temperature, 35.0);
    assert_eq!(app.origin, path);
}

/// A lesson runs its scenes one after the other and ends with one labelled curve per scene on
/// the comparison plot; Cancel ends a lesson.
#[test]
fn teaching_lesson_runs_its_scenes() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(1);
    h.get_by_label("Teaching scenes").click();
    h.run_steps(2);
    h.get_by_label("Three compounds on one road").click();
    h.run_steps(1);
    assert!(
        step_until(&mut h, Duration::from_secs(120), |a| !a.is_running()
            && a.queue.is_empty()),
        "the lesson did not finish"
    );
    {
        let app = h.state();
        assert!(app.last_error().is_none(), "{:?}", app.last_error());
        let labels: Vec<&str> = app
            .results
            .history
            .iter()
            .map(|r| r.label.as_str())
            .collect();
        assert_eq!(labels, ["soft_tread", "filled_sbr", "high_tg_tread"]);
        assert!(
            app.results
                .history
                .iter()
                .all(|r| r.wet && r.points.len() == 4)
        );
        assert_eq!(app.doc.material.preset.as_deref(), Some("high_tg_tread"));
    }
    // started again and cancelled at once: the lesson ends (nothing left queued)
    h.get_by_label("Teaching scenes").click();
    h.run_steps(2);
    h.get_by_label("Three compounds on one road").click();
    h.run_steps(1);
    if h.state().is_running() {
        h.get_by_label("Cancel").click();
    }
    assert!(step_until(&mut h, Duration::from_secs(60), |a| !a.is_running()));
    assert!(h.state().queue.is_empty(), "cancel ends the lesson");
}

/// The "Convergence" action runs `rfx convergence`'s study of the current scene on the worker
/// (frames keep coming while it runs) and shows the error-against-seconds plot and one table row
/// per level.
#[test]
fn convergence_window_shows_plot_and_rows() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    let mut doc = small_scene();
    doc.conditions.velocities = vec![1.0e-2];
    doc.numerics.elements_per_wavelength = Some(8);
    doc.numerics.steps_per_wavelength = Some(8);
    // time-stepped: the study lasts several frames
    doc.numerics.model = rfx::solver::Model::FiniteStrain;
    app.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(2);
    h.get_by_label("Convergence").click();
    let t0 = Instant::now();
    let mut frames = 0usize;
    let mut slowest = Duration::ZERO;
    while t0.elapsed() < Duration::from_secs(120) {
        let tf = Instant::now();
        h.step();
        slowest = slowest.max(tf.elapsed());
        frames += 1;
        let c = &h.state().convergence;
        if c.study.is_some() && !c.is_running() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let c = &h.state().convergence;
    assert!(c.study.is_some(), "study did not finish: {}", c.status);
    assert!(frames > 2, "no frames while the study ran");
    assert!(
        slowest < Duration::from_millis(500),
        "a frame blocked for {slowest:?}"
    );
    let n = rfx::convergence::LEVEL_FACTORS.len();
    assert_eq!(c.levels.len(), n);
    assert!(
        c.levels
            .iter()
            .all(|l| l.error_estimate.is_finite() && l.wall_seconds > 0.0)
    );
    h.run_steps(2);
    h.get_by_label("relative error against wall time (log-log)");
    h.get_by_label("level 0");
    h.get_by_label(&format!("level {}", n - 1));
    h.get_by_label_contains("finished in");
}

/// Cancelling the study stops it: the window reports it, no study result appears.
#[test]
fn convergence_study_cancels() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    let mut doc = small_scene();
    doc.numerics.quality = rfx::solver::Quality::Standard;
    doc.numerics.model = rfx::solver::Model::FiniteStrain;
    app.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(app);
    h.run_steps(2);
    h.get_by_label("Convergence").click();
    h.run_steps(2);
    h.get_by_label("Cancel study").click();
    assert!(
        step_until(&mut h, Duration::from_secs(5), |a| !a
            .convergence
            .is_running()),
        "the study did not stop"
    );
    h.run_steps(1);
    let c = &h.state().convergence;
    assert!(c.study.is_none());
    assert!(c.status.contains("cancelled"), "{}", c.status);
}

/// A continued scene (the default: continued to 10 um) draws its PSD fit, the continuation and
/// its extent on the PSD plot; dragging the extent's line to longer wavelengths sets
/// `scales.extend_to` there.
#[test]
fn continuation_extent_drags_on_the_psd() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(2);
    let before = h
        .state()
        .doc
        .scales
        .extend_to
        .expect("the default scene is continued");
    h.get_by_label(
        "drag the dashed lines: cut-offs (orange), λmin (red), the continuation's end (blue)",
    )
    .scroll_to_me();
    h.run_steps(3);
    let start = h
        .state()
        .surface
        .line_screen
        .iter()
        .find(|(i, _)| *i == rfx::app::surface_panel::EXTEND_LINE)
        .map(|(_, p)| *p)
        .expect("the continuation's extent is drawn");
    let [fit, continued, _] = h.state().surface.continuation_drawn;
    assert!(
        fit > 10 && continued > 10,
        "fit {fit}, continued {continued} points drawn"
    );
    drag(&mut h, start, -60.0);
    let after = h.state().doc.scales.extend_to.expect("still continued");
    assert!(
        after > before * 1.1,
        "extent moved to a longer wavelength: {before:e} -> {after:e}"
    );
    assert!(
        h.state().scene.is_ok(),
        "{:?}",
        h.state().scene.as_ref().err()
    );
}

/// The file options of issue 15 in the surface panel: a record's periodicity (auto, periodic,
/// not periodic) and whether its mean is removed go into the scene's `[surface] periodic` and
/// `detrend`, and the scene stays valid.
#[test]
fn periodic_and_detrend_of_a_file_record() {
    let mut h = harness(RfxApp::new(Picker::Scripted(VecDeque::new())));
    h.run_steps(2);
    assert_eq!(h.state().doc.surface.periodic, None);
    h.get_by_label("not periodic").click();
    h.run_steps(3);
    assert_eq!(
        h.state().doc.surface.periodic,
        Some(rfx::surface::Periodic::No)
    );
    h.get_by_label("keep").click();
    h.run_steps(3);
    assert_eq!(h.state().doc.surface.detrend, Some(false));
    assert!(
        h.state().scene.is_ok(),
        "{:?}",
        h.state().scene.as_ref().err()
    );
    h.get_by_label("auto").click();
    h.get_by_label("by periodicity").click();
    h.run_steps(3);
    assert_eq!(h.state().doc.surface.periodic, None);
    assert_eq!(h.state().doc.surface.detrend, None);
}
