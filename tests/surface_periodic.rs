//! Input fidelity (issue 15): a periodic file is used as it is, a non-periodic record is
//! end-matched, so that no jump between a record's ends is ever solved.
//!
//! * one- and five-period sine files: `Rq` to 1e-6, and full-contact friction through the
//!   whole scene (loader, FE window, steady solver) within 0.5 % of the exact value;
//! * a random periodic line made here (its own cosine sum, not rfx's generator): `A/A0` within
//!   1 % of the `tamaas` boundary-element solver given the same line (skipped with a message
//!   when tamaas is missing, failed when env `CI` is set);
//! * the periodicity test and end matching on records that do not join.

mod common;

use std::f64::consts::PI;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use rfx::scene::Scene;
use rfx::surface::{
    LoadOptions, Periodic, Profile, load_profile_with_report, stats::rq, surface_stats,
};

fn write_csv(dir: &Path, name: &str, x: &[f64], z: &[f64]) -> PathBuf {
    let p = dir.join(name);
    let mut f = std::fs::File::create(&p).unwrap();
    writeln!(f, "x,z").unwrap();
    for (x, z) in x.iter().zip(z) {
        writeln!(f, "{x:.15e},{z:.15e}").unwrap();
    }
    p
}

/// `periods` periods of `a sin(2 pi x / lambda)` with `per_period` samples each, `x` from 0 to
/// the record length exclusive (`closed = false`) or inclusive (`closed = true`, as
/// `numpy.linspace` writes it).
fn sine_file(dir: &Path, name: &str, a: f64, lambda: f64, periods: usize, closed: bool) -> PathBuf {
    let n = 1024 * periods;
    let dx = lambda / 1024.0;
    let count = if closed { n + 1 } else { n };
    let x: Vec<f64> = (0..count).map(|i| i as f64 * dx).collect();
    let z: Vec<f64> = x
        .iter()
        .map(|x| a * (2.0 * PI * x / lambda).sin())
        .collect();
    write_csv(dir, name, &x, &z)
}

#[test]
fn sine_files_keep_their_rq() {
    let d = tempfile::tempdir().unwrap();
    let (a, lambda) = (6e-6, 1e-4);
    for (periods, closed) in [(1, false), (1, true), (5, false), (5, true)] {
        let name = format!("sine_{periods}_{closed}.csv");
        let path = sine_file(d.path(), &name, a, lambda, periods, closed);
        let (p, rep) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
        let want = a / 2f64.sqrt();
        let got = surface_stats(&p).rq;
        println!(
            "{name}: {} points, periodic {}, end mismatch {:.3} steps, closed {}, Rq {got:.6e} (exact {want:.6e})",
            p.points(),
            rep.periodic,
            rep.end_mismatch,
            rep.closed
        );
        assert!(
            rep.periodic,
            "{name}: a whole number of periods is periodic"
        );
        assert_eq!(rep.closed, closed, "{name}: the closing sample");
        assert_eq!(p.points(), 1024 * periods, "{name}");
        assert!((p.len() - periods as f64 * lambda).abs() < 1e-12 * lambda);
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "{name}: Rq {got} against {want}"
        );
        assert_eq!(rep.removed_trend, [0.0, 0.0], "{name}: used as it is");
    }
}

/// The scene of a sine file in full contact: filled SBR, small strain (steady state), one
/// scale keeping the sine's band.
fn sine_scene(path: &Path, lambda: f64, pressure: f64, velocity: f64) -> Scene {
    let text = format!(
        "[surface]\nkind = \"file\"\npath = \"{}\"\n\
         [scales]\nshortest_wavelength = {:e}\n\
         [material]\npreset = \"filled_sbr\"\n\
         [conditions]\npressure = {pressure:e}\nvelocities = [{velocity:e}]\ntemperature = 20.0\nwet = true\n\
         [numerics]\nmodel = \"small_strain\"\n",
        path.display(),
        0.5 * lambda
    );
    Scene::from_toml(&text, &path.with_extension("toml")).unwrap()
}

#[test]
fn sine_files_give_the_exact_full_contact_friction() {
    let d = tempfile::tempdir().unwrap();
    let (a, lambda, p0, v) = (2e-6, 1e-4, 5e6, 1e-4);
    for periods in [1, 5] {
        let name = format!("mu_sine_{periods}.csv");
        let path = sine_file(d.path(), &name, a, lambda, periods, false);
        let scene = sine_scene(&path, lambda, p0, v);
        // the FE window is the file's sine, with no ringing from the record's ends
        let chain = rfx::multiscale::Chain::new(&scene).unwrap();
        let w = &chain.windows[0].profile;
        let worst = (0..w.points())
            .map(|i| {
                let x = i as f64 * w.dx;
                (w.z[i] - a * (2.0 * PI * x / lambda).sin()).abs()
            })
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-9 * a,
            "{name}: FE window off the sine by {worst:e} m"
        );
        let exact = rfx::theory::exact_sinusoid_mu(&scene.material, a, lambda, p0, v, 20.0)
            .expect("full contact");
        let r = rfx::sweep::run_scene(&scene, None, &|_| {}, &AtomicBool::new(false)).unwrap();
        let mu = r.results[0].mu_hys;
        println!(
            "{name}: mu_hys {mu:.6e}, exact {exact:.6e}, {:+.3} %, A/A0 {:.4}",
            100.0 * (mu / exact - 1.0),
            r.results[0].contact_area_ratio
        );
        assert!(
            (mu / exact - 1.0).abs() < 5e-3,
            "{name}: mu {mu} against {exact}"
        );
        assert!(r.results[0].contact_area_ratio > 0.999);
    }
}

/// SplitMix64: the test's own random numbers.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random periodic line, made here: a sum of cosines of the modes `k = 1 .. 32` of the period
/// with amplitudes `~ k^-(1/2 + H)` (a self-affine PSD `C1 ~ q^-(1+2H)`, H = 0.7) and uniform
/// random phases, summed directly (no FFT). `modes()` gives `(amplitude, phase)` per mode.
struct OwnLine {
    modes: Vec<(f64, f64)>,
}

impl OwnLine {
    fn new(seed: u64) -> OwnLine {
        let mut rng = SplitMix(seed);
        let modes = (1..=32)
            .map(|k| ((k as f64).powf(-1.2), 2.0 * PI * rng.next()))
            .collect();
        OwnLine { modes }
    }

    /// `n` samples over one period, scaled by `scale`.
    fn sample(&self, n: usize, scale: f64) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = 2.0 * PI * i as f64 / n as f64;
                scale
                    * self
                        .modes
                        .iter()
                        .enumerate()
                        .map(|(j, (a, ph))| a * ((j + 1) as f64 * t + ph).cos())
                        .sum::<f64>()
            })
            .collect()
    }
}

#[test]
fn random_periodic_file_matches_tamaas() {
    let d = tempfile::tempdir().unwrap();
    // 1024 samples over 10 mm: 32 samples per shortest wavelength, rms height 20 um
    let (n, length) = (1024usize, 10e-3);
    let dx = length / n as f64;
    let line = OwnLine::new(2026);
    let scale = 20e-6 / rq(&line.sample(n, 1.0));
    let z = line.sample(n, scale);
    let x: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
    let path = write_csv(d.path(), "own_line.csv", &x, &z);
    // an elastic rubber, as the tamaas comparison of tests/tamaas.rs
    let material = common::tamaas::elastic_rubber();
    let (e, nu, estar) = common::tamaas::young_poisson(&material);
    let slope = rfx::surface::stats::rms_slope(&z, dx);
    // tamaas counts the grid points with a positive traction, which places each patch edge to
    // one grid step (on the file's own grid +1.2 % here, and +6 % on a line with 8 samples per
    // shortest wavelength); on the same line sampled 16 times finer its count has converged
    // (0.2012 at 4x, 0.2007 at 16x for the lighter load): that is the reference
    let fine = |r: usize| Profile {
        dx: dx / r as f64,
        z: line.sample(n * r, scale),
        x0: 0.0,
        dropouts: 0,
        source: "own_line.csv".into(),
    };
    for load in [0.1, 0.2] {
        let p0 = load * estar * slope;
        let tm = |r: usize| common::tamaas::tamaas_areas(&fine(r), e, nu, &[p0], 1);
        let (coarse, converged) = match (tm(1), tm(16)) {
            (Ok(a), Ok(b)) => (a[0].area, b[0].area),
            (Err(common::tamaas::TamaasError::NotInstalled(why)), _) => {
                assert!(
                    std::env::var_os("CI").is_none(),
                    "CI is set but tamaas is missing: {why}"
                );
                println!("skipped: tamaas not installed ({why})");
                return;
            }
            (Err(e), _) | (_, Err(e)) => panic!("tamaas failed: {e:?}"),
        };
        // the file through a scene as a user writes it: a plain CSV, one scale keeping every
        // mode, one surface element per sample
        let text = format!(
            "[surface]\nkind = \"file\"\npath = \"{}\"\n\
             [scales]\nshortest_wavelength = {:e}\n\
             [material]\nshear_modulus = {:e}\nbulk_modulus = {:e}\n\
             [conditions]\npressure = {p0:e}\nvelocities = [1e-3]\ntemperature = 20.0\nwet = true\n\
             [numerics]\nmodel = \"small_strain\"\nelements_per_wavelength = 4\n",
            path.display(),
            4.0 * dx,
            material.shear_modulus,
            material.bulk_modulus
        );
        let scene = Scene::from_toml(&text, &d.path().join("own_line.toml")).unwrap();
        let r = rfx::sweep::run_scene(&scene, None, &|_| {}, &AtomicBool::new(false)).unwrap();
        let area = r.results[0].contact_area_ratio;
        let diff = area / converged - 1.0;
        println!(
            "own random periodic line (rms slope {slope:.3}), p0/E* = {:.3e}: A/A0 rfx {area:.4}, \
             tamaas {converged:.4} (16x sampling; {coarse:.4} on the file's grid), {:+.2} %",
            p0 / estar,
            100.0 * diff
        );
        assert!(diff.abs() < 0.01, "rfx {area} against tamaas {converged}");
    }
}

#[test]
fn records_that_do_not_join_are_end_matched() {
    let d = tempfile::tempdir().unwrap();
    // 1.37 periods of a sine on a tilt: the ends differ by many steps
    let (a, lambda, n) = (5e-6, 1e-4, 1400usize);
    let dx = 1.37 * lambda / n as f64;
    let x: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
    let z: Vec<f64> = x
        .iter()
        .map(|x| a * (2.0 * PI * x / lambda).sin() + 0.01 * x)
        .collect();
    let path = write_csv(d.path(), "open.csv", &x, &z);
    let (p, rep) = load_profile_with_report(&path, &LoadOptions::default()).unwrap();
    println!("open record: end mismatch {:.1} steps", rep.end_mismatch);
    assert!(!rep.periodic && rep.end_mismatch > 3.0);
    assert!((p.z[0] - p.z[n - 1]).abs() < 1e-20, "ends level");
    // the line through the ends is what was removed: the residual is the record minus it
    let b = (z[n - 1] - z[0]) / (n - 1) as f64;
    for i in [0, 100, 700, n - 1] {
        let want = z[i] - b * (i as f64 - 0.5 * (n - 1) as f64) - rep.removed_trend[0];
        assert!((p.z[i] - want).abs() < 1e-15, "z[{i}]");
    }
    // `periodic = true` takes it as it is (the user's word), `detrend = false` keeps the mean
    let raw = LoadOptions {
        periodic: Periodic::Yes,
        detrend: Some(false),
        ..LoadOptions::default()
    };
    let (q, rep) = load_profile_with_report(&path, &raw).unwrap();
    assert!(rep.periodic);
    assert!(q.z.iter().zip(&z).all(|(a, b)| (a - b).abs() < 1e-18));
    // a periodic file forced non-periodic loses at most the line of its junction step
    let path = sine_file(d.path(), "forced.csv", a, lambda, 2, false);
    let forced = LoadOptions {
        periodic: Periodic::No,
        ..LoadOptions::default()
    };
    let (q, rep) = load_profile_with_report(&path, &forced).unwrap();
    assert!(!rep.periodic && rep.end_mismatch <= 3.0);
    let want = a / 2f64.sqrt();
    assert!((surface_stats(&q).rq / want - 1.0).abs() < 1e-2);
}

#[test]
fn periodicity_keys_in_scenes() {
    let d = tempfile::tempdir().unwrap();
    let path = sine_file(d.path(), "keys.csv", 2e-6, 1e-4, 2, false);
    let scene = |extra: &str| {
        format!(
            "[surface]\nkind = \"file\"\npath = \"{}\"\n{extra}\n\
             [material]\npreset = \"filled_sbr\"\n\
             [conditions]\npressure = 5e6\nvelocities = [1e-3]\ntemperature = 20.0\nwet = true\n",
            path.display()
        )
    };
    let origin = d.path().join("s.toml");
    for ok in [
        "periodic = \"auto\"",
        "periodic = true",
        "periodic = false",
        "detrend = true",
        "detrend = false\nperiodic = true",
    ] {
        Scene::from_toml(&scene(ok), &origin).unwrap_or_else(|e| panic!("{ok}: {e}"));
    }
    let s = Scene::from_toml(&scene("detrend = true\nperiodic = false"), &origin).unwrap();
    assert_eq!(s.file.surface.periodic, Some(Periodic::No));
    assert!(s.file.to_toml().contains("periodic = false"));
    for (bad, key) in [
        ("periodic = \"maybe\"", "periodic"),
        ("periodic = 1", "periodic"),
        ("detrend = \"yes\"", "detrend"),
        ("detrendd = true", "detrendd"),
    ] {
        let e = Scene::from_toml(&scene(bad), &origin)
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && e.contains("s.toml"), "{bad}: {e}");
    }
    // not a key of generated surfaces
    let e = Scene::from_toml(
        "[surface]\nkind = \"sinusoid\"\namplitude = 1e-6\nwavelength = 1e-4\nperiodic = true\n\
         [material]\npreset = \"filled_sbr\"\n\
         [conditions]\npressure = 5e6\nvelocities = [1e-3]\ntemperature = 20.0\nwet = true\n",
        &origin,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("surface.periodic"), "{e}");
}

#[test]
fn captif_windows_are_end_matched() {
    let Some(path) = common::captif_station("captif_station_0.dat") else {
        return;
    };
    for start in [0.1, 0.3, 0.5] {
        let opts = LoadOptions {
            window: Some([start, 0.02]),
            ..LoadOptions::default()
        };
        let (p, rep) = load_profile_with_report(&path, &opts).unwrap();
        println!(
            "station 0 window {start} m + 2 cm: end mismatch {:.1} rms steps, tilt removed {:.3e}",
            rep.end_mismatch, rep.removed_trend[1]
        );
        assert!(!rep.periodic, "a 2 cm road window does not join");
        assert!((p.z[0] - p.z[p.points() - 1]).abs() < 1e-15);
    }
}

/// `rfx surface` reports what the loader did and the PSD fit; `--periodic` overrides the test.
#[test]
fn rfx_surface_reports_periodicity_and_the_fit() {
    let d = tempfile::tempdir().unwrap();
    let path = sine_file(d.path(), "cli.csv", 2e-6, 1e-4, 3, true);
    let run = |extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_rfx"))
            .arg("surface")
            .arg(&path)
            .args(extra)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (code, out, err) = run(&[]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["load"]["periodic"], true);
    assert_eq!(v["load"]["closed"], true);
    assert_eq!(v["points"], 3 * 1024);
    assert!(v["psd_fit"].is_object());
    let (code, out, _) = run(&["--periodic", "false"]);
    assert_eq!(code, Some(0));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["load"]["periodic"], false);
    let (code, _, err) = run(&["--periodic", "sometimes"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("--periodic"), "{err}");
}
