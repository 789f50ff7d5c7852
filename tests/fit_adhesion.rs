//! Identifying the adhesion law from measured friction (issue 15, PHYSICS.md section 6):
//! synthetic measured curves made of the computed `mu_hys` plus a known law plus 2 % noise
//! (fixed seed, the test's own random numbers) give the law back; the CLI writes `fit.json`
//! and the fitted scene, and refuses bad files and degenerate data with a message.

mod common;

use common::Normal;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;

use rfx::measured::MeasuredFriction;
use rfx::scene::Scene;
use rfx::sweep::fit::{FitError, FitSource, run_fit};

/// The known law (own parameters): tau0 = 1.8 MPa, v0 = 2e-3 m/s, c = 0.14.
const LAW: (f64, f64, f64) = (1.8e6, 2e-3, 0.14);

fn scene_text() -> String {
    "[surface]\nkind = \"self_affine\"\nhurst = 0.75\nrms = 2.0e-5\nlength = 0.005\npoints = 512\n\
     roll_off = 2.0e-3\nseed = 5\n\
     [scales]\nshortest_wavelength = 2.5e-4\n\
     [material]\npreset = \"filled_sbr\"\n\
     [conditions]\npressure = 3.0e5\nvelocities = [1.0e-3]\ntemperature = 20.0\n\
     [numerics]\nmodel = \"small_strain\"\nelements_per_wavelength = 16\n"
        .to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::File::create(&p)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    p
}

/// The measured file: dry points at 13 velocities over 6 decades, every other one measured
/// at 35 C (its velocity chosen so that it shifts onto the grid at the scene's 20 C), and with
/// `wet` also the wet curve (the computed hysteresis plus noise).
fn measured_file(dir: &Path, scene: &Scene, wet: bool) -> PathBuf {
    let grid: Vec<f64> = (0..13).map(|i| 1e-6 * 10f64.powf(i as f64 * 0.5)).collect();
    let mut s = scene.clone();
    s.conditions.velocities = grid.clone();
    let run = rfx::sweep::run_scene(&s, None, &|_| {}, &AtomicBool::new(false)).unwrap();
    let (tau0, v0, c) = LAW;
    let m = &scene.material;
    let a20 = m.shift_factor(20.0);
    let a35 = m.shift_factor(35.0);
    let mut noise = Normal(20261);
    let mut text = String::from("velocity,mu,temperature,condition\n");
    for (i, r) in run.results.iter().enumerate() {
        let x = (r.velocity * a20 / v0).log10();
        let tau = tau0 * (-c * x * x).exp();
        let dry = (r.mu_hys + tau * r.contact_area_ratio / 3.0e5) * (1.0 + 0.02 * noise.next());
        let (v, t) = if i % 2 == 1 {
            (r.velocity * a20 / a35, "35")
        } else {
            (r.velocity, "")
        };
        text += &format!("{v:e},{dry:e},{t},dry\n");
        if wet {
            text += &format!(
                "{v:e},{:e},{t},wet\n",
                r.mu_hys * (1.0 + 0.02 * noise.next())
            );
        }
    }
    write(dir, if wet { "dry_wet.csv" } else { "dry.csv" }, &text)
}

fn check(fit: &rfx::sweep::fit::AdhesionFit) {
    let (tau0, v0, c) = LAW;
    println!(
        "{:?}: tau0 {:.4e} +- {:.1e} ({:+.1} %), v0 {:.4e} +- {:.1e} (x {:.3}), c {:.4} +- {:.4} ({:+.1} %), {} points, residual rms {:.2e}",
        fit.source,
        fit.tau0,
        fit.tau0_error,
        100.0 * (fit.tau0 / tau0 - 1.0),
        fit.v0,
        fit.v0_error,
        fit.v0 / v0,
        fit.c,
        fit.c_error,
        100.0 * (fit.c / c - 1.0),
        fit.points,
        fit.residual_rms
    );
    assert!((fit.tau0 / tau0 - 1.0).abs() < 0.1, "tau0 {}", fit.tau0);
    assert!(fit.v0 / v0 < 1.5 && v0 / fit.v0 < 1.5, "v0 {}", fit.v0);
    assert!((fit.c / c - 1.0).abs() < 0.2, "c {}", fit.c);
    assert!(fit.tau0_error > 0.0 && fit.v0_error > 0.0 && fit.c_error > 0.0);
}

#[test]
fn recovers_a_known_law_from_dry_minus_computed_and_dry_minus_wet() {
    let d = tempfile::tempdir().unwrap();
    let scene_path = write(d.path(), "scene.toml", &scene_text());
    let scene = Scene::load(&scene_path).unwrap();
    let cancel = AtomicBool::new(false);
    for wet in [false, true] {
        let path = measured_file(d.path(), &scene, wet);
        let data = MeasuredFriction::load(&path).unwrap();
        let fit = run_fit(&scene, &data, &|_| {}, &cancel).unwrap();
        assert_eq!(
            fit.source,
            if wet {
                FitSource::DryMinusWet
            } else {
                FitSource::DryMinusComputed
            }
        );
        assert_eq!(fit.points + fit.excluded, 13);
        check(&fit);
    }
}

#[test]
fn cli_writes_the_fit_and_the_fitted_scene() {
    let d = tempfile::tempdir().unwrap();
    let scene_path = write(d.path(), "scene.toml", &scene_text());
    let scene = Scene::load(&scene_path).unwrap();
    let measured = measured_file(d.path(), &scene, false);
    let out = d.path().join("fit");
    let rfx = env!("CARGO_BIN_EXE_rfx");
    let o = Command::new(rfx)
        .args(["fit-adhesion"])
        .arg(&scene_path)
        .arg("--measured")
        .arg(&measured)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    for key in [
        "tau0",
        "v0",
        "c",
        "tau0_error",
        "v0_error",
        "c_error",
        "residual_rms",
        "points",
    ] {
        assert!(fit[key].is_number(), "fit.json: {key}");
    }
    // the fitted scene loads from its new folder and carries the law
    let fitted = Scene::load(&out.join("scene.toml")).unwrap();
    let law = fitted.adhesion.unwrap();
    for (a, key) in [(law.tau0, "tau0"), (law.v0, "v0"), (law.c, "c")] {
        let b = fit[key].as_f64().unwrap();
        assert!((a / b - 1.0).abs() < 1e-14, "{key}: scene {a}, fit {b}");
    }
    assert_eq!(fitted.conditions.velocities, scene.conditions.velocities);

    // bad input: exit 2, the file and the line named, nothing written
    let run = |measured: &Path, out: &Path| {
        Command::new(rfx)
            .arg("fit-adhesion")
            .arg(&scene_path)
            .arg("--measured")
            .arg(measured)
            .arg("--out")
            .arg(out)
            .arg("--quiet")
            .output()
            .unwrap()
    };
    let bad = write(d.path(), "bad.csv", "velocity,mu\n1e-3,0.9\n1e-2,x\n");
    let o = run(&bad, &d.path().join("bad_out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.csv") && err.contains("line 3"), "{err}");
    assert!(!d.path().join("bad_out").join("fit.json").exists());
    // too few points: a message, no numbers
    let few = write(
        d.path(),
        "few.csv",
        "velocity,mu\n1e-3,0.9\n1e-2,1.0\n1e-1,0.8\n",
    );
    let o = run(&few, &d.path().join("few_out"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("too few points"), "{err}");
    assert!(!d.path().join("few_out").join("fit.json").exists());
}

/// Data that do not peak (friction falling monotonically over the range) are refused.
#[test]
fn a_law_without_a_peak_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let scene_path = write(d.path(), "scene.toml", &scene_text());
    let scene = Scene::load(&scene_path).unwrap();
    let mut text = String::from("velocity,mu\n");
    for i in 0..8 {
        let v = 1e-4 * 10f64.powf(i as f64 * 0.5);
        text += &format!("{v:e},{:e}\n", 3.0 * (1.0 + 0.3 * i as f64));
    }
    let path = write(d.path(), "rising.csv", &text);
    let data = MeasuredFriction::load(&path).unwrap();
    match run_fit(&scene, &data, &|_| {}, &AtomicBool::new(false)) {
        Err(FitError::Data(m)) => {
            println!("{m}");
            assert!(m.contains("degenerate"), "{m}")
        }
        other => panic!("expected a degenerate fit, got {other:?}"),
    }
}

/// `[measured] path` in a scene: read relative to the scene file, bad files refused with the
/// file and the line, and exported with the run as `measured.csv` (WLF-shifted velocities).
#[test]
fn measured_in_scenes_and_run_folders() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "m.csv",
        "velocity,mu,temperature,condition\n1e-3,1.1,40,dry\n1e-2,0.5,,wet\n",
    );
    write(d.path(), "broken.csv", "velocity,mu\n1e-3,-2\n");
    let text = scene_text() + "[measured]\npath = \"m.csv\"\n";
    let scene_path = write(d.path(), "with_measured.toml", &text);
    let scene = Scene::load(&scene_path).unwrap();
    assert_eq!(scene.measured.as_ref().unwrap().points.len(), 2);
    let e = Scene::from_toml(
        &(scene_text() + "[measured]\npath = \"broken.csv\"\n"),
        &d.path().join("b.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("measured.path") && e.contains("broken.csv") && e.contains("line 2"),
        "{e}"
    );
    let e = Scene::from_toml(
        &(scene_text() + "[measured]\npath = \"m.csv\"\ncolour = 1\n"),
        &d.path().join("b.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("colour"), "{e}");
    let run = rfx::sweep::run_scene(&scene, None, &|_| {}, &AtomicBool::new(false)).unwrap();
    let out = d.path().join("run");
    rfx::sweep::write_run(&scene, &run, &out).unwrap();
    let csv = std::fs::read_to_string(out.join("measured.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "line,condition,temperature,velocity,velocity_shifted,mu"
    );
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let shifted: f64 = first[4].parse().unwrap();
    let m = &scene.material;
    let want = 1e-3 * m.shift_factor(40.0) / m.shift_factor(20.0);
    assert!((shifted / want - 1.0).abs() < 1e-12);
    assert_eq!(first[1], "dry");
}
