//! The explorer's "Fit adhesion to measured" (issue 15), driven through the real UI: the button
//! is disabled until a measured file with dry points is loaded (its hover text says why), runs
//! the library's fit (`rfx::sweep::fit::run_fit`) on the worker thread with progress and
//! Cancel, fills the adhesion law's fields with values near a known law, and on a refused fit
//! shows the message and leaves the fields as they were.
//!
//! The synthetic measured friction is the scene's own computed `mu_hys` plus a known law of this
//! test (not the compound's) times `A/A0 / p0`, with 2 % noise from a fixed seed, some points
//! measured at another temperature (their velocity chosen so they shift onto the grid).
#![cfg(feature = "gui")]

mod common;
mod gui_common;

use common::Normal;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use egui_kittest::kittest::{NodeT, Queryable};
use gui_common::{harness, step_until};
use rfx::app::files::Picker;
use rfx::app::fit_panel::{FIT_BUTTON, FitOutcome};
use rfx::app::{RfxApp, Tab};
use rfx::scene::Scene;

/// The known law (this test's own): tau0 = 2.4 MPa, v0 = 4e-3 m/s, c = 0.16; the compound's
/// (filled_sbr) is 4 MPa, 1e-3 m/s, 0.10, so a fit that changed nothing cannot pass.
const LAW: (f64, f64, f64) = (2.4e6, 4e-3, 0.16);
const PRESSURE: f64 = 2.5e5;

/// A small steady scene (seconds for a dozen velocities).
fn scene_text() -> String {
    format!(
        "[surface]\nkind = \"self_affine\"\nhurst = 0.8\nrms = 1.5e-5\nlength = 0.004\n\
         points = 512\nroll_off = 1.5e-3\nseed = 11\n\
         [scales]\nshortest_wavelength = 2.5e-4\n\
         [material]\npreset = \"filled_sbr\"\n\
         [conditions]\npressure = {PRESSURE:e}\nvelocities = [1.0e-3]\ntemperature = 20.0\n\
         [numerics]\nmodel = \"small_strain\"\nelements_per_wavelength = 16\n"
    )
}

/// Dry friction at 13 velocities over 6 decades: computed `mu_hys` plus the law, 2 % noise;
/// every third point measured at 32 C.
fn measured_file(dir: &Path, scene: &Scene) -> PathBuf {
    let grid: Vec<f64> = (0..13).map(|i| 1e-6 * 10f64.powf(i as f64 * 0.5)).collect();
    let mut s = scene.clone();
    s.conditions.velocities = grid;
    let run = rfx::sweep::run_scene(&s, None, &|_| {}, &AtomicBool::new(false)).unwrap();
    let (tau0, v0, c) = LAW;
    let m = &scene.material;
    let (a20, a32) = (m.shift_factor(20.0), m.shift_factor(32.0));
    let mut noise = Normal(7_150_113);
    let mut text = String::from("velocity,mu,temperature,condition\n");
    for (i, r) in run.results.iter().enumerate() {
        let x = (r.velocity * a20 / v0).log10();
        let tau = tau0 * (-c * x * x).exp();
        let dry = (r.mu_hys + tau * r.contact_area_ratio / PRESSURE) * (1.0 + 0.02 * noise.next());
        let (v, t) = if i % 3 == 1 {
            (r.velocity * a20 / a32, "32")
        } else {
            (r.velocity, "")
        };
        text += &format!("{v:e},{dry:e},{t},dry\n");
    }
    let p = dir.join("road_dry.csv");
    std::fs::write(&p, text).unwrap();
    p
}

/// The explorer on `scene.toml` in `dir`, its file dialog answering `paths` in turn.
fn app_on_scene(dir: &Path, paths: Vec<PathBuf>) -> (RfxApp, Scene) {
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, scene_text()).unwrap();
    let mut a = RfxApp::new(Picker::Scripted(VecDeque::from(paths)));
    a.open_scene(&scene_path);
    let scene = Scene::load(&scene_path).unwrap();
    assert!(a.scene.is_ok(), "{:?}", a.scene.as_ref().err());
    (a, scene)
}

type H = egui_kittest::Harness<'static, RfxApp>;

fn fit_button_disabled(h: &H) -> bool {
    h.get_by_label(FIT_BUTTON).accesskit_node().is_disabled()
}

/// The adhesion fields as typed (text) and the document's law.
fn fields(
    a: &RfxApp,
) -> (
    String,
    String,
    String,
    bool,
    Option<rfx::scene::AdhesionFile>,
) {
    let m = &a.material;
    (
        m.tau0.text.clone(),
        m.v0.text.clone(),
        m.c.text.clone(),
        m.override_adhesion,
        a.doc.adhesion.clone(),
    )
}

fn wait_for_fit(h: &mut H) {
    assert!(
        step_until(h, Duration::from_secs(180), |a| !a.fit.is_running()
            && a.fit.outcome.is_some()),
        "the fit did not end"
    );
    h.run_steps(3);
}

#[test]
fn the_button_fits_the_measured_friction_and_fills_the_adhesion_fields() {
    let dir = tempfile::tempdir().unwrap();
    let scene = {
        let p = dir.path().join("scene.toml");
        std::fs::write(&p, scene_text()).unwrap();
        Scene::load(&p).unwrap()
    };
    let measured = measured_file(dir.path(), &scene);
    let (a, _) = app_on_scene(dir.path(), vec![measured]);
    let mut h = harness(a);
    h.state_mut().tab = Tab::Material;
    h.run_steps(3);

    // no measured file yet: disabled, and the hover text says why
    assert!(fit_button_disabled(&h));
    h.get_by_label(FIT_BUTTON).hover();
    h.run_steps(40);
    h.get_by_label_contains("load a measured friction file first");

    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    h.get_by_label("Measured friction…").click();
    h.run_steps(4);
    assert!(
        h.state().last_error().is_none(),
        "{:?}",
        h.state().last_error()
    );
    // beside the measured file, enabled
    assert!(!fit_button_disabled(&h));
    h.state_mut().tab = Tab::Material;
    h.run_steps(3);
    assert!(!fit_button_disabled(&h));
    let before = fields(h.state());
    assert!(!before.3, "the compound's own law at the start");

    // cancelled at once: the fields stay
    h.get_by_label(FIT_BUTTON).click();
    h.run_steps(2);
    assert!(h.state().fit.is_running(), "the fit runs on the worker");
    h.get_by_label("Cancel fit").click();
    wait_for_fit(&mut h);
    assert_eq!(h.state().fit.outcome, Some(FitOutcome::Cancelled));
    assert_eq!(fields(h.state()), before);
    h.get_by_label("fit cancelled: the adhesion fields are unchanged");

    // the fit itself: progress while it runs, the fields filled at the end
    h.get_by_label(FIT_BUTTON).click();
    h.run_steps(2);
    assert!(h.state().fit.is_running());
    h.get_by_label_contains("fitting:");
    wait_for_fit(&mut h);
    let app = h.state();
    let fit = match &app.fit.outcome {
        Some(FitOutcome::Fitted(f)) => f.clone(),
        other => panic!("expected a fit, got {other:?}"),
    };
    assert_eq!(
        app.fit.total, 13,
        "the scene computed at the 13 dry velocities"
    );
    assert_eq!(app.fit.done, 13);
    let (tau0, v0, c) = LAW;
    let m = &app.material;
    let (t, v, cc) = (
        m.tau0.value().unwrap(),
        m.v0.value().unwrap(),
        m.c.value().unwrap(),
    );
    println!(
        "fields: tau0 {t:.4e} ({:+.1} %), v0 {v:.4e} (x {:.3}), c {cc:.4} ({:+.1} %); fit \
         {} points, rms {:.2e}",
        100.0 * (t / tau0 - 1.0),
        v / v0,
        100.0 * (cc / c - 1.0),
        fit.points,
        fit.residual_rms
    );
    assert!((t / tau0 - 1.0).abs() < 0.1, "tau0 {t}");
    assert!(v / v0 < 1.5 && v0 / v < 1.5, "v0 {v}");
    assert!((cc / c - 1.0).abs() < 0.2, "c {cc}");
    // the fields hold the fit (to the digits they show)
    assert!((t / fit.tau0 - 1.0).abs() < 1e-5);
    assert!((v / fit.v0 - 1.0).abs() < 1e-3);
    assert!((cc / fit.c - 1.0).abs() < 1e-5);
    // the scene is edited as typing the fields would: override ticked, law in the document
    // and in the validated scene
    assert!(m.override_adhesion);
    let law = app.doc.adhesion.clone().expect("[adhesion] written");
    assert_eq!((law.tau0, law.v0, law.c), (Some(t), Some(v), Some(cc)));
    let s = app.scene.as_ref().expect("the scene stays valid");
    let sl = s.adhesion.expect("the scene's law");
    assert_eq!((sl.tau0, sl.v0, sl.c), (t, v, cc));
    assert!(fit.tau0_error > 0.0 && fit.v0_error > 0.0 && fit.c_error > 0.0);
    // the report under the button, line by line
    let lines = rfx::app::fit_panel::report_lines(&fit);
    assert!(
        lines[1].starts_with("τ0 = ") && lines[1].contains(" ± "),
        "{}",
        lines[1]
    );
    assert!(
        lines[4].starts_with("13 point(s) used, 0 left out; μ_adh = measured dry − computed μ_hys")
    );
    assert!(lines[5].starts_with("rms residual of μ_adh"));
    for l in &lines {
        h.get_by_label(l);
    }
}

#[test]
fn too_few_dry_points_give_the_message_and_leave_the_fields() {
    let dir = tempfile::tempdir().unwrap();
    let few = dir.path().join("few.csv");
    std::fs::write(
        &few,
        "velocity,mu,condition\n1e-3,0.9,dry\n1e-2,1.0,dry\n1e-1,0.8,dry\n1e-2,0.5,wet\n",
    )
    .unwrap();
    let wet_only = dir.path().join("wet_only.csv");
    std::fs::write(
        &wet_only,
        "velocity,mu,condition\n1e-3,0.4,wet\n1e-2,0.5,wet\n",
    )
    .unwrap();
    let (a, _) = app_on_scene(dir.path(), vec![wet_only, few]);
    let mut h = harness(a);
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);

    // wet points only: disabled, the hover text says why
    h.get_by_label("Measured friction…").click();
    h.run_steps(4);
    assert!(fit_button_disabled(&h));
    h.get_by_label(FIT_BUTTON).hover();
    h.run_steps(40);
    h.get_by_label_contains("has no dry points");

    // three dry points: the fit runs and is refused
    h.get_by_label("Measured friction…").click();
    h.run_steps(4);
    h.state_mut().tab = Tab::Material;
    h.run_steps(3);
    let before = fields(h.state());
    let doc_before = h.state().doc.to_toml();
    assert!(!fit_button_disabled(&h));
    h.get_by_label(FIT_BUTTON).click();
    wait_for_fit(&mut h);
    let app = h.state();
    match &app.fit.outcome {
        Some(FitOutcome::Failed(m)) => {
            assert!(m.contains("too few points") && m.contains("few.csv"), "{m}")
        }
        other => panic!("expected a refused fit, got {other:?}"),
    }
    assert_eq!(fields(app), before);
    assert_eq!(app.doc.to_toml(), doc_before, "no field changed");
    assert!(
        app.last_error()
            .is_some_and(|e| e.contains("too few points"))
    );
    h.get_by_label_contains("no fit: ");
    h.get_by_label_contains("The adhesion fields are unchanged.");
}
