//! Down to the micrometre on CAPTIF (issue 15, release):
//! `cargo run --release --no-default-features --example captif_continued -- [part] [OUT_DIR]`
//! with `part` = `sweep`, `presets`, `all` (default) or `plot` (the sweep's figures again from
//! its CSV), `OUT_DIR` default `docs`.
//!
//! * `sweep`: `assets/scenes/captif_continued.toml` (CAPTIF station 0, 2 cm from x = 0.1 m,
//!   measured down to the laser's 0.225 mm, filled SBR, 0.3 MPa, dry) at 1 cm/s with the
//!   continuation's shortest wavelength `extend_to` = 225 um (none), 100, 30, 10, 3 and 1 um,
//!   each over 5 phase seeds (`extend_realisations = 5`): `A/A0`, `mu_hys`, `mu_adh` (mean,
//!   sample standard deviation, extremes) beside Persson's area and friction on the same
//!   continued spectrum (`rfx theory`), with the wall time of each run. Writes
//!   `OUT_DIR/captif_continued.csv`, `captif_continued_area.png` (with the smallest and largest
//!   `A/A0` of the 5 seeds), `captif_continued_mu.png`.
//! * `presets`: the three presets on the same scene continued to 1 um (one phase seed) at
//!   0.1 mm/s .. 0.1 m/s: the dry `mu_total` against the range of measured dry rubber friction
//!   on roads (about 0.5 to 1.5), with each preset's `tau(v)` and `A/A0`. Writes
//!   `OUT_DIR/captif_continued_presets.csv`.
//!
//! Prints the README's markdown tables.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rfx::plot::{Figure, Series, write_png};
use rfx::scene::Scene;
use rfx::sweep::{run_scene, theory_points};

const SCENE: &str = "assets/scenes/captif_continued.toml";
const PRESETS: [&str; 3] = ["soft_tread", "filled_sbr", "high_tg_tread"];

fn load(text: &str) -> Scene {
    match Scene::from_toml(text, &PathBuf::from(SCENE)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    }
}

/// The scene text with `extend_to` (None: no continuation), `realisations` and the velocities.
fn variant(base: &str, extend_to: Option<f64>, realisations: usize, velocities: &str) -> String {
    let mut t = String::new();
    for line in base.lines() {
        if line.starts_with("extend_to") || line.starts_with("extend_seed") {
            continue;
        }
        if line.starts_with("velocities") {
            t += &format!("velocities = {velocities}\n");
            continue;
        }
        t += line;
        t.push('\n');
        if line.starts_with("cutoffs")
            && let Some(to) = extend_to
        {
            t += &format!("extend_to = {to:e}\nextend_seed = 1\n");
            if realisations > 1 {
                t += &format!("extend_realisations = {realisations}\n");
            }
        }
    }
    t
}

fn sweep(base: &str, out: &std::path::Path) {
    let cancel = AtomicBool::new(false);
    let mut csv = String::from(
        "shortest_wavelength,scales,realisations,contact_area_ratio,contact_area_ratio_std,contact_area_ratio_min,contact_area_ratio_max,area_persson_1d,area_persson_2d,mu_hys,mu_hys_std,mu_persson_1d,mu_persson_2d,mu_adh,mu_adh_std,mu_total,wall_seconds\n",
    );
    println!(
        "| shortest wavelength (um) | scales (continued) | A/A0 FE, mean +- std (min .. max) | A/A0 Persson 1D / 2D | mu_hys FE, mean +- std | mu Persson 1D / 2D | mu_adh, mean +- std | mu_total | wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for to in [
        None,
        Some(1e-4),
        Some(3e-5),
        Some(1e-5),
        Some(3e-6),
        Some(1e-6),
    ] {
        let scene = load(&variant(base, to, 5, "[1.0e-2]"));
        let shortest =
            to.unwrap_or_else(|| rfx::surface::default_shortest_wavelength(scene.profile.dx));
        let t0 = Instant::now();
        let run = match run_scene(&scene, None, &|_| {}, &cancel) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("extend_to {to:?}: {e}");
                std::process::exit(1);
            }
        };
        let wall = t0.elapsed().as_secs_f64();
        let th = theory_points(&scene).unwrap_or_default();
        let r = &run.results[0];
        let (a_std, a_min, a_max, h_std, d_std) = match &r.realisations {
            Some(sp) => (
                sp.contact_area_ratio.std,
                sp.contact_area_ratio.min,
                sp.contact_area_ratio.max,
                sp.mu_hys.std,
                sp.mu_adh.std,
            ),
            None => (0.0, r.contact_area_ratio, r.contact_area_ratio, 0.0, 0.0),
        };
        let n_real = r.realisations.as_ref().map_or(1, |s| s.seeds.len());
        let continued = r.scales.iter().filter(|s| s.continued).count();
        let (p1a, p2a, p1m, p2m) =
            th.first()
                .map_or((f64::NAN, f64::NAN, f64::NAN, f64::NAN), |t| {
                    (
                        t.area_persson_1d,
                        t.area_persson_2d,
                        t.mu_persson_1d,
                        t.mu_persson_2d,
                    )
                });
        println!(
            "| {:.0} | {} ({continued}) | {:.4} +- {:.4} ({:.4} .. {:.4}) | {p1a:.4} / {p2a:.4} | {:.4} +- {:.4} | {p1m:.4} / {p2m:.4} | {:.3} +- {:.3} | {:.3} | {wall:.1} |",
            shortest * 1e6,
            r.scales.len(),
            r.contact_area_ratio,
            a_std,
            a_min,
            a_max,
            r.mu_hys,
            h_std,
            r.mu_adh,
            d_std,
            r.mu_total
        );
        csv += &format!(
            "{shortest:e},{},{n_real},{:e},{a_std:e},{a_min:e},{a_max:e},{p1a:e},{p2a:e},{:e},{h_std:e},{p1m:e},{p2m:e},{:e},{d_std:e},{:e},{wall:e}\n",
            r.scales.len(),
            r.contact_area_ratio,
            r.mu_hys,
            r.mu_adh,
            r.mu_total
        );
    }
    if let Err(e) = std::fs::write(out.join("captif_continued.csv"), csv) {
        eprintln!("cannot write: {e}");
    }
    plot(out);
}

/// The two figures of the sweep from `OUT_DIR/captif_continued.csv` (also: part `plot`).
fn plot(out: &std::path::Path) {
    let text = match std::fs::read_to_string(out.join("captif_continued.csv")) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", out.join("captif_continued.csv").display());
            std::process::exit(2);
        }
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or(0);
    let pts = |name: &str| {
        let c = col(name);
        rows.iter().map(|r| (r[0], r[c])).collect::<Vec<_>>()
    };
    let area = Figure::new(
        "A/A0, CAPTIF station 0, filled SBR, 1 cm/s",
        "shortest wavelength (m)",
        "A/A0",
    )
    .log_x()
    .log_y()
    .with_series(Series::new("FE, mean of 5 phase seeds", pts("contact_area_ratio")).with_markers())
    .with_series(Series::new("FE, min of 5", pts("contact_area_ratio_min")).dotted())
    .with_series(Series::new("FE, max of 5", pts("contact_area_ratio_max")).dotted())
    .with_series(Series::new("Persson 1D", pts("area_persson_1d")).dashed())
    .with_series(Series::new("Persson 2D", pts("area_persson_2d")).dashed());
    let mu = Figure::new(
        "friction, CAPTIF station 0, filled SBR, 1 cm/s, dry",
        "shortest wavelength (m)",
        "friction coefficient",
    )
    .log_x()
    .log_y()
    .with_series(Series::new("mu_hys FE (5 seeds)", pts("mu_hys")).with_markers())
    .with_series(Series::new("mu_adh FE (5 seeds)", pts("mu_adh")).with_markers())
    .with_series(Series::new("mu_total FE", pts("mu_total")).with_markers())
    .with_series(Series::new("mu Persson 1D", pts("mu_persson_1d")).dashed())
    .with_series(Series::new("mu Persson 2D", pts("mu_persson_2d")).dashed());
    for (fig, name) in [
        (area, "captif_continued_area.png"),
        (mu, "captif_continued_mu.png"),
    ] {
        if let Err(e) = write_png(&fig, &out.join(name), 1000, 650) {
            eprintln!("{name}: {e}");
        }
    }
}

fn presets(base: &str, out: &std::path::Path) {
    let cancel = AtomicBool::new(false);
    let mut csv = String::from(
        "preset,velocity,mu_hys,mu_adh,mu_total,contact_area_ratio,adhesion_shear_stress,wall_seconds\n",
    );
    println!(
        "| preset | v (m/s) | mu_hys | A/A0 | tau(v) (MPa) | mu_adh | mu_total | in 0.5 .. 1.5 | point wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for preset in PRESETS {
        let text = variant(base, Some(1e-6), 1, "[1.0e-4, 1.0e-3, 1.0e-2, 1.0e-1]")
            .replace("preset = \"filled_sbr\"", &format!("preset = \"{preset}\""));
        let scene = load(&text);
        let t0 = Instant::now();
        let run = match run_scene(&scene, None, &|_| {}, &cancel) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("{preset}: {e}");
                std::process::exit(1);
            }
        };
        eprintln!("{preset}: {:.1} s", t0.elapsed().as_secs_f64());
        for r in &run.results {
            let inside = (0.5..=1.5).contains(&r.mu_total);
            println!(
                "| {preset} | {:.0e} | {:.4} | {:.2e} | {:.2} | {:.3} | {:.3} | {} | {:.1} |",
                r.velocity,
                r.mu_hys,
                r.contact_area_ratio,
                r.adhesion_shear_stress * 1e-6,
                r.mu_adh,
                r.mu_total,
                if inside { "yes" } else { "no" },
                r.wall_seconds
            );
            csv += &format!(
                "{preset},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
                r.velocity,
                r.mu_hys,
                r.mu_adh,
                r.mu_total,
                r.contact_area_ratio,
                r.adhesion_shear_stress,
                r.wall_seconds
            );
        }
    }
    if let Err(e) = std::fs::write(out.join("captif_continued_presets.csv"), csv) {
        eprintln!("cannot write: {e}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let part = args.first().cloned().unwrap_or_else(|| "all".into());
    let out = PathBuf::from(args.get(1).cloned().unwrap_or_else(|| "docs".into()));
    let base = match std::fs::read_to_string(SCENE) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{SCENE}: {e}");
            std::process::exit(2);
        }
    };
    if let Some(e) = &load(&base).scales.extension {
        println!(
            "fit: H = {:.3} +- {:.3} on {:.3e} m .. {:.3e} m ({:?}), level {:.3e} m^3 +- {:.0} % at {:.3e} m (window), record level {:.3e} m^3; continued bands {:?}",
            e.fit.hurst,
            e.fit.hurst_error,
            e.fit.fit_long,
            e.fit.fit_short,
            e.fit.range_end,
            e.fit.level,
            100.0 * e.fit.level_error,
            e.fit.reference_wavelength,
            e.fit.record_level.unwrap_or(f64::NAN),
            e.bands
        );
    }
    if part == "sweep" || part == "all" {
        sweep(&base, &out);
    }
    if part == "presets" || part == "all" {
        presets(&base, &out);
    }
    if part == "plot" {
        plot(&out);
    }
}
