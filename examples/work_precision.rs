//! Work-precision of the two reference cases of PHYSICS.md section 7, true error against the exact
//! solution: `cargo run --release --no-default-features --example work_precision [OUT.png]`.
//!
//! * Westergaard: an elastic sinusoid (`G` = 0.8 MPa, `K` = 2 GPa, `h0` = 1 um, `lambda` = 1 mm)
//!   at `p0 = 0.4 p*`, quantity `A/A0`, exact `(2/pi) arcsin(sqrt(p0/p*))`.
//! * Full-contact viscoelastic sinusoid: a standard linear solid (`G_eq` = 0.8 MPa, one branch
//!   7.2 MPa / 2 ms) sliding at `k v tau = 1` under `p0 = 1.5 (k h0 / 2) |E*(k v)|`, quantity
//!   `mu_hys`, exact `k^2 h0^2 Im E*(k v) / (4 p0)`.
//!
//! Each with the default solver of a small-strain scene (the block condensed onto its contact
//! face: quasi-static for Westergaard, the steady state for the sliding case) and with the full FE
//! system time-stepped (`small_strain_solver = "full"`). All with the small-strain model (the exact formulas are small-strain half-space results) and a
//! block two wavelengths deep (`depth_factor = 2`: the sinusoid's field decays like `exp(-k y)`,
//! `exp(-4 pi)` ~ 3e-6 at the plate). Each case runs [`rfx::convergence::study_levels`] at seven
//! levels from 16/8 to 128/64 surface elements / time steps per wavelength (factors 1/4 ... 2 of
//! the `standard` preset), prints the table (level, resolution, seconds, value, Richardson estimate,
//! true error, estimate / true) and the seconds to reach 10 %, 1 % and 0.1 % true error, and writes
//! the error-against-seconds figure (default `docs/work_precision.png`).

use std::f64::consts::PI;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use rfx::convergence::{Level, Study, study_levels};
use rfx::material::{Branch, Material, Wlf};
use rfx::plot::{Figure, Series, palette, write_png};
use rfx::scene::Scene;

const H0: f64 = 1.0e-6;
const LAMBDA: f64 = 1.0e-3;
const TAU: f64 = 2.0e-3;
/// Factors of the `standard` preset (64 elements / 32 steps per wavelength).
const FACTORS: [f64; 7] = [
    0.25,
    0.353_553_390_593_273_8,
    0.5,
    std::f64::consts::FRAC_1_SQRT_2,
    1.0,
    std::f64::consts::SQRT_2,
    2.0,
];

fn sls() -> Material {
    Material {
        name: "sls".into(),
        shear_modulus: 0.8e6,
        bulk_modulus: 2.0e9,
        branches: vec![Branch {
            shear_modulus: 7.2e6,
            relaxation_time: TAU,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

/// `solver`: `small_strain_solver`, `"condensed"` (the default: the condensed face, quasi-static
/// for Westergaard, the steady state for the sliding case) or `"full"` (the full FE system,
/// time-stepped).
fn scene(branches: &str, pressure: f64, velocity: f64, solver: &str) -> Scene {
    let text = format!(
        "[surface]\nkind = \"sinusoid\"\namplitude = {H0:e}\nwavelength = {LAMBDA:e}\n\n\
         [material]\nshear_modulus = 0.8e6\nbulk_modulus = 2.0e9\nbranches = {branches}\n\n\
         [conditions]\npressure = {pressure:e}\nvelocities = [{velocity:e}]\n\
         temperature = 20.0\nwet = true\n\n\
         [numerics]\nmodel = \"small_strain\"\nquality = \"standard\"\ndepth_factor = 2.0\n\
         small_strain_solver = \"{solver}\"\n"
    );
    Scene::from_toml(&text, Path::new(".")).expect("reference scene is valid")
}

/// Seconds of the first level (in run time) whose error is at most `tol`.
fn seconds_to(levels: &[(f64, f64)], tol: f64) -> Option<f64> {
    levels
        .iter()
        .filter(|(_, e)| *e <= tol)
        .map(|(s, _)| *s)
        .fold(None, |a: Option<f64>, s| Some(a.map_or(s, |a| a.min(s))))
}

struct Case {
    name: &'static str,
    /// Short name for the figure's legend.
    short: &'static str,
    quantity: &'static str,
    study: Study,
    exact: f64,
    value: fn(&Level) -> f64,
    estimate: fn(&Level) -> f64,
    truth: fn(&Level) -> Option<f64>,
}

fn run(
    name: &'static str,
    short: &'static str,
    quantity: &'static str,
    s: &Scene,
    area: bool,
) -> Result<Case, String> {
    eprintln!("{name}: {} levels ...", FACTORS.len());
    let mut on_level = |l: &Level| {
        eprintln!(
            "  level {} ({}/{}): {:.2} s",
            l.level, l.elements_per_wavelength, l.steps_per_wavelength, l.wall_seconds
        )
    };
    let study = study_levels(s, &FACTORS, &mut on_level, &AtomicBool::new(false))
        .map_err(|e| format!("{name}: {e}"))?;
    let exact = if area {
        study.exact_area
    } else {
        study.exact_mu_hys
    }
    .ok_or_else(|| format!("{name}: no exact value"))?;
    Ok(if area {
        Case {
            name,
            short,
            quantity,
            study,
            exact,
            value: |l| l.contact_area_ratio,
            estimate: |l| l.area_error_estimate,
            truth: |l| l.area_exact_error,
        }
    } else {
        Case {
            name,
            short,
            quantity,
            study,
            exact,
            value: |l| l.mu_hys,
            estimate: |l| l.error_estimate,
            truth: |l| l.exact_error,
        }
    })
}

fn print(c: &Case) {
    let st = &c.study;
    let (order, ext) = if c.quantity == "A/A0" {
        (st.area_observed_order, st.extrapolated_area)
    } else {
        (st.observed_order, st.extrapolated_mu_hys)
    };
    println!(
        "\n### {} ({}; exact {:.6e}, Richardson limit {:.6e} ({:+.3} % from exact), observed order {})\n",
        c.name,
        c.quantity,
        c.exact,
        ext,
        100.0 * (ext - c.exact) / c.exact,
        order.map_or("none".into(), |p| format!("{p:.2}"))
    );
    println!(
        "| level | elements / steps per wavelength | s | {} | Richardson estimate | true error | estimate / true |",
        c.quantity
    );
    println!("|---|---|---|---|---|---|---|");
    for l in &st.levels {
        let t = (c.truth)(l).unwrap_or(f64::NAN);
        let e = (c.estimate)(l);
        println!(
            "| {} | {} / {} | {:.4} | {:.6e} | {:.3} % | {:.3} % | {:.2} |",
            l.level,
            l.elements_per_wavelength,
            l.steps_per_wavelength,
            l.wall_seconds,
            (c.value)(l),
            100.0 * e,
            100.0 * t,
            e / t
        );
    }
    let truth: Vec<(f64, f64)> = st
        .levels
        .iter()
        .map(|l| (l.wall_seconds, (c.truth)(l).unwrap_or(f64::INFINITY)))
        .collect();
    let est: Vec<(f64, f64)> = st
        .levels
        .iter()
        .map(|l| (l.wall_seconds, (c.estimate)(l)))
        .collect();
    println!();
    for tol in [0.1, 0.01, 0.001] {
        let fmt = |v: Option<f64>| v.map_or("not reached".to_string(), |s| format!("{s:.4} s"));
        println!(
            "seconds to {:>5} % error: true {}, by the estimate {}",
            100.0 * tol,
            fmt(seconds_to(&truth, tol)),
            fmt(seconds_to(&est, tol))
        );
    }
    let best = truth.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    if best > 0.001 {
        println!(
            "0.1 % not reached: the finest level is {:.3} % off the exact value; the Richardson \
             limit is {:+.3} % from it (the FE model's own limit: block, contact discretisation)",
            100.0 * best,
            100.0 * (ext - c.exact) / c.exact
        );
    }
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/work_precision.png".into());
    let m = sls();
    let k = 2.0 * PI / LAMBDA;
    // Westergaard at 0.4 p* (relaxed = elastic modulus E* = 4 G (3K + G) / (3K + 4G))
    let mut elastic = m.clone();
    elastic.branches.clear();
    let e0 = elastic.plane_strain_modulus(0.0, 20.0).re;
    let p_star = PI * e0 * H0 / LAMBDA;
    let v = 1.0 / (k * TAU);
    let es = m.plane_strain_modulus(k * v, 20.0);
    let p0 = 1.5 * (k * H0 / 2.0) * es.norm();
    let sls_branch = "[ { shear_modulus = 7.2e6, relaxation_time = 2.0e-3 } ]";
    let cases = [
        run(
            "Westergaard, p0 = 0.4 p*, condensed face",
            "Westergaard, condensed",
            "A/A0",
            &scene("[]", 0.4 * p_star, 1.0e-2, "condensed"),
            true,
        ),
        run(
            "Westergaard, p0 = 0.4 p*, full FE",
            "Westergaard, full FE",
            "A/A0",
            &scene("[]", 0.4 * p_star, 1.0e-2, "full"),
            true,
        ),
        run(
            "full-contact viscoelastic sinusoid, k v tau = 1, steady state",
            "full contact, steady",
            "mu_hys",
            &scene(sls_branch, p0, v, "condensed"),
            false,
        ),
        run(
            "full-contact viscoelastic sinusoid, k v tau = 1, full FE time-stepped",
            "full contact, time-stepped",
            "mu_hys",
            &scene(sls_branch, p0, v, "full"),
            false,
        ),
    ];
    let mut fig = Figure::new(
        "work-precision of the reference cases (small strain)",
        "wall time (s)",
        "relative error (-)",
    )
    .log_x()
    .log_y();
    let mut failed = false;
    for (i, c) in cases.iter().enumerate() {
        match c {
            Ok(c) => {
                print(c);
                let pts = |f: &dyn Fn(&Level) -> f64| -> Vec<(f64, f64)> {
                    c.study
                        .levels
                        .iter()
                        // a log axis: the condensed runs take a millisecond or less
                        .map(|l| (l.wall_seconds.max(1e-4), f(l)))
                        .collect()
                };
                fig = fig
                    .with_series(
                        Series::new(
                            format!("{} {}: estimate", c.short, c.quantity),
                            pts(&|l| (c.estimate)(l)),
                        )
                        .with_markers()
                        .with_colour(palette(i)),
                    )
                    .with_series(
                        Series::new(
                            format!("{} {}: true error", c.short, c.quantity),
                            pts(&|l| (c.truth)(l).unwrap_or(f64::NAN)),
                        )
                        .with_markers()
                        .with_colour(palette(i))
                        .dashed(),
                    );
            }
            Err(e) => {
                eprintln!("{e}");
                failed = true;
            }
        }
    }
    match write_png(&fig, Path::new(&out), 1100, 650) {
        Ok(_) => eprintln!("wrote {out}"),
        Err(e) => {
            eprintln!("{e}");
            failed = true;
        }
    }
    if failed {
        std::process::exit(1);
    }
}
