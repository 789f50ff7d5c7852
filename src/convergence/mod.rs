//! Error against run time (`rfx convergence`): the scene at rising resolution, mesh and time step
//! refined together, with a Richardson error estimate.
//!
//! The levels refine the scene's own numerics by [`LEVEL_FACTORS`] (surface elements per
//! wavelength and time steps per wavelength together, and the grading of the element heights
//! toward uniform, see [`refined`]); [`richardson`] estimates the error of
//! each level from the last three, for `mu_hys` and for `A/A0` (the quantity of an elastic
//! scene, whose `mu_hys` is zero). The study runs the scene's first velocity. [`figure`] draws
//! the error against wall seconds (log-log), the estimate and, where the scene has an exact
//! answer (PHYSICS.md section 7), the true error.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::Serialize;

use crate::plot::{Figure, Series, palette};
use crate::scene::Scene;
use crate::solver::Numerics;

/// One resolution level.
#[derive(Debug, Clone, Serialize)]
pub struct Level {
    pub level: usize,
    /// Refinement factor relative to level 0 (mesh and steps).
    pub refinement: f64,
    pub wall_seconds: f64,
    pub mu_hys: f64,
    pub contact_area_ratio: f64,
    /// Estimated relative error of `mu_hys`.
    pub error_estimate: f64,
    /// Relative error of `mu_hys` against the exact solution, where the scene has one.
    pub exact_error: Option<f64>,
    /// Estimated relative error of `A/A0` (Richardson on the `A/A0` sequence).
    pub area_error_estimate: f64,
    /// Relative error of `A/A0` against the exact solution, where the scene has one.
    pub area_exact_error: Option<f64>,
    pub dofs: usize,
    /// Surface elements and time steps per (shortest) wavelength of this level.
    pub elements_per_wavelength: usize,
    pub steps_per_wavelength: usize,
}

/// Richardson analysis of a sequence.
#[derive(Debug, Clone, Serialize)]
pub struct Richardson {
    pub observed_order: Option<f64>,
    pub extrapolated: f64,
    /// Relative error estimate per level.
    pub estimates: Vec<f64>,
    /// Without an observed order: the finest level's estimate (the last difference), the
    /// floor below which the sequence gives no information; every coarser level's estimate is
    /// its distance to the finest plus this floor.
    pub floor: Option<f64>,
}

/// Richardson extrapolation of `values[l]` computed at spacings `h[l]` (decreasing).
///
/// From the last three levels, the order `p` solves
/// `(m1 - m2) / (m2 - m3) = (h1^p - h2^p) / (h2^p - h3^p)` (bisection; for a constant ratio
/// `r` this is `r^p`), and `m* = m3 + (m3 - m2) h3^p / (h2^p - h3^p)`. Without an asymptotic
/// range (differences not shrinking monotonically), no order is claimed: the finest level's
/// estimate is the last difference (the stated floor, [`Richardson::floor`]), and a coarser
/// level's is its distance to the finest plus that floor (`|m_i - m*| <= |m_i - m_n| +
/// |m_n - m*|`: the distance alone says nothing of the finest level's own error, and where the
/// sequence jumps about its limit, as an elastic contact edge does node by node, it can be
/// three times below the true error).
pub fn richardson(h: &[f64], values: &[f64]) -> Richardson {
    let n = values.len();
    let last = values.last().copied().unwrap_or(f64::NAN);
    let rel = |x: f64, r: f64| x.abs() / r.abs().max(f64::MIN_POSITIVE);
    let fallback = |d_last: f64| Richardson {
        observed_order: None,
        extrapolated: last,
        floor: Some(rel(d_last, last)),
        estimates: values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                if i + 1 == n {
                    rel(d_last, last)
                } else {
                    rel(v - last, last) + rel(d_last, last)
                }
            })
            .collect(),
    };
    if n < 3 {
        return fallback(if n == 2 {
            values[1] - values[0]
        } else {
            f64::NAN
        });
    }
    let (m1, m2, m3) = (values[n - 3], values[n - 2], values[n - 1]);
    let (h1, h2, h3) = (h[n - 3], h[n - 2], h[n - 1]);
    if m1 == m2 && m2 == m3 {
        return Richardson {
            observed_order: None,
            extrapolated: m3,
            floor: None,
            estimates: vec![0.0; n],
        };
    }
    let ratio = (m1 - m2) / (m2 - m3);
    let g = |p: f64| (h1.powf(p) - h2.powf(p)) / (h2.powf(p) - h3.powf(p));
    let (lo, hi) = (0.25, 8.0);
    if !(ratio.is_finite() && ratio > g(lo) && ratio < g(hi)) {
        return fallback(m3 - m2);
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..100 {
        let mid = 0.5 * (a + b);
        if g(mid) < ratio { a = mid } else { b = mid }
    }
    let p = 0.5 * (a + b);
    let ext = m3 + (m3 - m2) * h3.powf(p) / (h2.powf(p) - h3.powf(p));
    Richardson {
        observed_order: Some(p),
        extrapolated: ext,
        floor: None,
        estimates: values.iter().map(|v| rel(v - ext, ext)).collect(),
    }
}

/// Refinement factors of the levels, relative to the scene's own numerics: a factor sqrt(2) in
/// mesh density and in time steps per level, the scene's resolution in the middle.
pub const LEVEL_FACTORS: [f64; 5] = [
    0.5,
    std::f64::consts::FRAC_1_SQRT_2,
    1.0,
    std::f64::consts::SQRT_2,
    2.0,
];

/// The scene's numerics refined by `factor`: surface elements and time steps per wavelength
/// times `factor`, and the grading of the element heights toward 1, `r -> 1 + (r - 1) / factor`.
///
/// The grading too: the element height at depth `y` is about `h + (r - 1) y`, so with `r`
/// fixed the rows in the bulk do not shrink when the surface elements do, and the sequence
/// converges to the solution of that graded mesh, not of the continuum. On the full-contact
/// viscoelastic sinusoid (`examples/steady_limit.rs`, steady solver, 64 to 512 elements per
/// wavelength) `mu_hys` settles at +0.094 % from the exact value at `r = 1.15`, +0.012 % at
/// 1.05 and +0.001 % at 1.02 (about `4 (r - 1)^2`), and converges to it with order 2 on a
/// uniform mesh; refining `r - 1` with `h` keeps every row's height proportional to `h`.
pub fn refined(n: &Numerics, factor: f64) -> Numerics {
    let mut r = n.clone();
    // every level at exactly its element count (the estimate takes the levels' ratios)
    r.exact_columns = true;
    r.grading = Some(1.0 + (n.grading() - 1.0) / factor);
    r.elements_per_wavelength = Some(
        ((n.elements_per_wavelength() as f64) * factor)
            .round()
            .max(4.0) as usize,
    );
    r.steps_per_wavelength = Some(
        ((n.steps_per_wavelength() as f64) * factor)
            .round()
            .max(4.0) as usize,
    );
    r
}

/// The work-precision study of a scene at its first velocity.
#[derive(Debug, Clone, Serialize)]
pub struct Study {
    pub velocity: f64,
    pub levels: Vec<Level>,
    pub observed_order: Option<f64>,
    pub extrapolated_mu_hys: f64,
    /// The exact mu where the scene has one (a sinusoid in full contact).
    pub exact_mu_hys: Option<f64>,
    /// Without an observed order of `mu_hys`: the estimate's floor ([`Richardson::floor`]).
    pub error_floor: Option<f64>,
    /// Observed order and extrapolated value of the `A/A0` sequence.
    pub area_observed_order: Option<f64>,
    pub extrapolated_area: f64,
    /// Without an observed order of `A/A0`: the estimate's floor.
    pub area_error_floor: Option<f64>,
    /// The exact `A/A0` where the scene has one (Westergaard's elastic sinusoid, or 1 in full
    /// contact).
    pub exact_area: Option<f64>,
}

/// Run the study: every level of [`LEVEL_FACTORS`], coarsest first.
pub fn study(
    scene: &Scene,
    on_level: &mut dyn FnMut(&Level),
    cancel: &AtomicBool,
) -> Result<Study, ConvergenceError> {
    study_levels(scene, &LEVEL_FACTORS, on_level, cancel)
}

/// The study at the refinement `factors` (increasing, relative to the scene's numerics; at
/// least three for an observed order), coarsest first.
pub fn study_levels(
    scene: &Scene,
    factors: &[f64],
    on_level: &mut dyn FnMut(&Level),
    cancel: &AtomicBool,
) -> Result<Study, ConvergenceError> {
    let velocity = scene.conditions.velocities[0];
    let theory = crate::sweep::theory_points(scene).ok();
    let first = theory.as_ref().and_then(|t| t.first());
    let exact = first.and_then(|p| p.mu_exact);
    let exact_area = first.and_then(|p| p.area_exact);
    let mut levels: Vec<Level> = Vec::new();
    let mut h = Vec::new();
    for (level, &f) in factors.iter().enumerate() {
        let mut s = scene.clone();
        s.numerics = refined(&scene.numerics, f);
        let e = s.numerics.elements_per_wavelength() as f64;
        let chain = crate::multiscale::Chain::new(&s).map_err(ConvergenceError::Solver)?;
        let start = Instant::now();
        let r = chain
            .solve_velocity(velocity, &mut |_, _| {}, cancel)
            .map_err(|e| match e {
                crate::multiscale::ChainError::Cancelled => ConvergenceError::Cancelled,
                e => ConvergenceError::Solver(format!("level {level} (x{f:.2} resolution): {e}")),
            })?;
        let lv = Level {
            level,
            refinement: f,
            wall_seconds: start.elapsed().as_secs_f64(),
            mu_hys: r.mu_hys,
            contact_area_ratio: r.contact_area_ratio,
            error_estimate: f64::NAN,
            exact_error: exact.map(|x| ((r.mu_hys - x) / x).abs()),
            area_error_estimate: f64::NAN,
            area_exact_error: exact_area.map(|x| ((r.contact_area_ratio - x) / x).abs()),
            dofs: r.fields.as_ref().map_or(0, |m| m.stats.dofs),
            elements_per_wavelength: s.numerics.elements_per_wavelength(),
            steps_per_wavelength: s.numerics.steps_per_wavelength(),
        };
        on_level(&lv);
        levels.push(lv);
        h.push(1.0 / e);
    }
    let mu: Vec<f64> = levels.iter().map(|l| l.mu_hys).collect();
    let rich = richardson(&h, &mu);
    let area: Vec<f64> = levels.iter().map(|l| l.contact_area_ratio).collect();
    let rich_area = richardson(&h, &area);
    for ((l, e), ea) in levels
        .iter_mut()
        .zip(&rich.estimates)
        .zip(&rich_area.estimates)
    {
        l.error_estimate = *e;
        l.area_error_estimate = *ea;
    }
    Ok(Study {
        velocity,
        levels,
        observed_order: rich.observed_order,
        extrapolated_mu_hys: rich.extrapolated,
        error_floor: rich.floor,
        exact_mu_hys: exact,
        area_observed_order: rich_area.observed_order,
        extrapolated_area: rich_area.extrapolated,
        area_error_floor: rich_area.floor,
        exact_area,
    })
}

/// The error-against-run-time figure of a study: relative error (log) against wall seconds
/// (log), the Richardson estimate of `mu_hys` and `A/A0` and, where the scene has an exact answer,
/// the true error, one marker per level. Series without a positive value (an elastic scene's
/// `mu_hys`, an area that is exactly 1) are left out, as a log axis cannot show a zero error.
pub fn figure(st: &Study, title: &str) -> Figure {
    let mut fig = Figure::new(title, "wall time (s)", "relative error (-)")
        .log_x()
        .log_y();
    let pick = |f: &dyn Fn(&Level) -> Option<f64>| -> Vec<(f64, f64)> {
        st.levels
            .iter()
            .filter_map(|l| f(l).map(|e| (l.wall_seconds, e)))
            // a round-off "error" (an area of exactly 1 computed as 1 - 1e-16) is no error
            .filter(|(_, e)| *e > ROUND_OFF)
            .collect()
    };
    let candidates = [
        (
            "mu_hys: Richardson estimate",
            pick(&|l| Some(l.error_estimate)),
            false,
            0,
        ),
        ("mu_hys: true error", pick(&|l| l.exact_error), true, 0),
        (
            "A/A0: Richardson estimate",
            pick(&|l| Some(l.area_error_estimate)),
            false,
            1,
        ),
        ("A/A0: true error", pick(&|l| l.area_exact_error), true, 1),
    ];
    for (label, pts, dashed, colour) in candidates {
        if pts
            .iter()
            .any(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        {
            let s = Series::new(label, pts)
                .with_markers()
                .with_colour(palette(colour));
            fig = fig.with_series(if dashed { s.dashed() } else { s });
        }
    }
    fig
}

/// `rfx convergence`: run the study and write `convergence.csv`, `convergence.png` (see
/// [`figure`]) and `convergence.json` (last), all staged and moved into place together.
pub fn run_and_write(
    scene: &Scene,
    out: &Path,
    quiet: bool,
    cancel: &AtomicBool,
) -> Result<(), ConvergenceError> {
    let mut on_level = |l: &Level| {
        if !quiet {
            let _ = writeln!(
                std::io::stderr(),
                "rfx: level {} (x{:.2} resolution): mu_hys = {:.6}, A/A0 = {:.5}, {:.2} s",
                l.level,
                l.refinement,
                l.mu_hys,
                l.contact_area_ratio,
                l.wall_seconds
            );
        }
    };
    let st = study(scene, &mut on_level, cancel)?;
    let io =
        |e: std::io::Error| ConvergenceError::Io(format!("{}: cannot write: {e}", out.display()));
    let csv = crate::results::csv_text(
        &[
            "level",
            "refinement",
            "wall_seconds",
            "mu_hys",
            "contact_area_ratio",
            "error_estimate",
            "exact_error",
            "area_error_estimate",
            "area_exact_error",
            "dofs",
            "elements_per_wavelength",
            "steps_per_wavelength",
        ],
        st.levels.iter().map(|l| {
            vec![
                Some(l.level as f64),
                Some(l.refinement),
                Some(l.wall_seconds),
                Some(l.mu_hys),
                Some(l.contact_area_ratio),
                Some(l.error_estimate),
                l.exact_error,
                Some(l.area_error_estimate),
                l.area_exact_error,
                Some(l.dofs as f64),
                Some(l.elements_per_wavelength as f64),
                Some(l.steps_per_wavelength as f64),
            ]
        }),
    );
    let json = serde_json::to_string_pretty(&st).unwrap_or_default();
    let mut staging = crate::results::Staging::new(out).map_err(io)?;
    staging
        .write("convergence.csv", csv.as_bytes())
        .map_err(io)?;
    let title = format!(
        "rfx convergence: error against run time, v = {:.3e} m/s",
        st.velocity
    );
    match crate::plot::render_rgb(&figure(&st, &title), PNG_SIZE.0, PNG_SIZE.1) {
        Ok((rgb, _)) => {
            let mut png = Vec::new();
            crate::plot::encode_png(&mut png, &rgb, PNG_SIZE.0, PNG_SIZE.1)
                .map_err(|e| ConvergenceError::Io(format!("convergence.png: {e}")))?;
            staging.write("convergence.png", &png).map_err(io)?;
        }
        // every error exactly zero (a converged elastic full-contact scene): nothing to draw
        Err(e) if !quiet => {
            let _ = writeln!(std::io::stderr(), "rfx: no convergence.png: {e}");
        }
        Err(_) => {}
    }
    staging
        .write("convergence.json", json.as_bytes())
        .map_err(io)?;
    staging.commit().map_err(io)
}

/// Relative errors below this are round-off, left out of [`figure`].
const ROUND_OFF: f64 = 1e-12;

/// Size of `convergence.png` (pixels).
pub const PNG_SIZE: (u32, u32) = (900, 600);

#[derive(Debug, thiserror::Error)]
pub enum ConvergenceError {
    #[error("{0}")]
    Io(String),
    #[error("{0}")]
    Solver(String),
    #[error("cancelled")]
    Cancelled,
}
