//! Identifying the adhesion law from measured friction (PHYSICS.md section 6, the paper's
//! route): `rfx fit-adhesion`, and the same fit for the explorer.
//!
//! The wet friction curve is (nearly) hysteresis alone, so the adhesive part of a measured
//! dry point is `mu_adh = mu_dry - mu_wet` when wet points are given (the wet curve
//! interpolated linearly in `log10 v` at the dry point; dry points outside the wet points'
//! velocity range are left out), else `mu_adh = mu_dry - mu_hys` with the computed hysteresis.
//! With the computed real contact area `A/A0(v)`, `tau = mu_adh p0 / (A/A0)`, to which
//!
//! ```text
//! tau(v) = tau0 exp(-c (log10(v a_T / v0))^2)
//! ```
//!
//! is fitted. Every point is first shifted to the scene temperature (`v_s = v a_T(T) /
//! a_T(T_s)`, [`crate::measured`]), so one sweep of the scene at the shifted velocities gives
//! the computed `mu_hys` and `A/A0` of all of them, and `x = log10(v_s a_T(T_s))` is the law's
//! argument.
//!
//! **The least squares.** Weighted, in `x = log10 v`: the residuals are `tau_model(x_i) -
//! tau_i`, weighted by `1/sigma_i^2` with `sigma_i = p0 sqrt(mu_dry_i^2 [+ mu_wet_i^2]) /
//! (A/A0)_i`, the scatter of `tau` from a relative scatter of the measured `mu` (a friction
//! tester's error is a fraction of the reading); so the bell's tails, where `mu_adh` is a small
//! difference of large readings, weigh little. The parameters `(ln tau0, log10 v0, c)` start
//! from the linear least-squares fit of `ln tau` as a parabola in `x` (over the points with
//! `tau > 0`) and are refined by Levenberg-Marquardt. Standard errors from the covariance
//! `s^2 (J^T W J)^-1`, `s^2` the weighted residual variance (`n - 3` degrees of freedom);
//! `tau0_error = tau0 se(ln tau0)`, `v0_error = v0 ln 10 se(log10 v0)`. `residual_rms` is the
//! rms of `mu_adh(model) - mu_adh` over the points used.
//!
//! Refused with a message (no numbers): fewer than [`MIN_FIT_POINTS`] usable points; no peak
//! (`c <= 0`: the data do not bend down on both sides); a peak velocity more than
//! [`MAX_V0_EXTRAPOLATION`] decades outside the data; a singular or non-finite covariance.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use super::{SweepError, SweepEvent, run_scene};
use crate::measured::{Condition, MeasuredError, MeasuredFriction};
use crate::scene::{AdhesionFile, Scene};

/// Fewest points of a fit (three parameters and one degree of freedom).
pub const MIN_FIT_POINTS: usize = 4;

/// Largest distance (decades) of the fitted `v0` from the data's velocity range.
pub const MAX_V0_EXTRAPOLATION: f64 = 2.0;

/// The computed hysteresis and contact area at one velocity (scene temperature).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComputedPoint {
    pub velocity: f64,
    pub mu_hys: f64,
    pub contact_area_ratio: f64,
}

/// Where the adhesive friction of the data comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitSource {
    /// Measured dry minus the computed `mu_hys`.
    DryMinusComputed,
    /// Measured dry minus measured wet.
    DryMinusWet,
}

/// One point of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitPoint {
    /// Line of the measured file.
    pub line: usize,
    /// Velocity at the scene temperature (m/s).
    pub velocity: f64,
    pub mu_dry: f64,
    /// What was subtracted: the computed `mu_hys` or the interpolated wet `mu`.
    pub mu_reference: f64,
    pub mu_adh: f64,
    pub contact_area_ratio: f64,
    /// `mu_adh p0 / (A/A0)` (Pa).
    pub tau: f64,
    /// The fitted law there (Pa).
    pub tau_fit: f64,
}

/// The fitted adhesion law (the `fit.json` of CONTRACT.md, with the data).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdhesionFit {
    pub tau0: f64,
    pub v0: f64,
    pub c: f64,
    pub tau0_error: f64,
    pub v0_error: f64,
    pub c_error: f64,
    /// Rms of `mu_adh(model) - mu_adh` over the points used.
    pub residual_rms: f64,
    /// Points used.
    pub points: usize,
    pub source: FitSource,
    /// Dry points left out (outside the wet curve's velocity range, or without a computed
    /// contact area).
    pub excluded: usize,
    /// Standard error of `log10 v0`.
    pub log10_v0_error: f64,
    /// The scene temperature (C) the velocities are shifted to (`v0` is at the material's
    /// reference temperature, as in the law).
    pub temperature: f64,
    pub data: Vec<FitPoint>,
}

/// Why no law was fitted. `Input` and `Data` are the user's to fix (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("{0}")]
    Input(String),
    /// Too few points or a degenerate fit: the message says which and why.
    #[error("{0}")]
    Data(String),
    #[error("{0}")]
    Solver(String),
    #[error("cancelled")]
    Cancelled,
}

impl From<MeasuredError> for FitError {
    fn from(e: MeasuredError) -> Self {
        FitError::Input(e.to_string())
    }
}

/// The velocities (m/s, at the scene temperature, ascending, distinct) at which the scene must
/// be computed for the fit: those of the dry points, shifted.
pub fn fit_velocities(scene: &Scene, measured: &MeasuredFriction) -> Result<Vec<f64>, FitError> {
    let mut v: Vec<f64> = measured
        .shifted(&scene.material, scene.conditions.temperature)?
        .into_iter()
        .filter(|s| s.point.condition == Condition::Dry)
        .map(|s| s.velocity)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a / *b - 1.0).abs() < 1e-12);
    if v.is_empty() {
        return Err(FitError::Data(format!(
            "{}: no dry points: the adhesion law is fitted to dry friction",
            measured.path.display()
        )));
    }
    Ok(v)
}

/// Linear interpolation of `(x, y)` (x ascending) at `x0`; `None` outside `[x_first, x_last]`
/// (with a relative tolerance of 1e-9 of the span).
fn interpolate(pts: &[(f64, f64)], x0: f64) -> Option<f64> {
    let (first, last) = (pts.first()?.0, pts.last()?.0);
    let tol = 1e-9 * (last - first).abs().max(1e-300);
    if x0 < first - tol || x0 > last + tol {
        return None;
    }
    if pts.len() == 1 {
        return Some(pts[0].1);
    }
    let k = pts.partition_point(|p| p.0 < x0).clamp(1, pts.len() - 1);
    let ((xa, ya), (xb, yb)) = (pts[k - 1], pts[k]);
    Some(ya + (yb - ya) * (x0 - xa) / (xb - xa))
}

/// Solves the 3x3 system `a x = b` (Gaussian elimination with partial pivoting); `None` when
/// singular. (Index loops: the textbook form of the elimination is the clearest here.)
#[allow(clippy::needless_range_loop)]
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        let p = a[piv][col].abs();
        if p.is_nan() || p <= 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..3 {
            let f = a[r][col] / a[col][col];
            for k in col..3 {
                a[r][k] -= f * a[col][k];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

fn inverse3(a: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let mut inv = [[0.0; 3]; 3];
    for c in 0..3 {
        let mut e = [0.0; 3];
        e[c] = 1.0;
        let x = solve3(a, e)?;
        for r in 0..3 {
            inv[r][c] = x[r];
        }
    }
    Some(inv)
}

/// The law `exp(L - c (x - u)^2)` and its gradient in `(L, u, c)`.
fn model(th: [f64; 3], x: f64) -> (f64, [f64; 3]) {
    let [l, u, c] = th;
    let d = x - u;
    let f = (l - c * d * d).exp();
    (f, [f, f * 2.0 * c * d, -f * d * d])
}

/// Weighted least squares of the law to `(x, tau, weight)` (see the module doc): the
/// parameters `(ln tau0, log10 v0, c)`, their covariance and the weighted residual variance.
fn least_squares(pts: &[(f64, f64, f64)]) -> Result<([f64; 3], [[f64; 3]; 3]), FitError> {
    let n = pts.len();
    // start: ln tau as a parabola in x over the points with tau > 0
    let pos: Vec<(f64, f64, f64)> = pts
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|&(x, t, w)| (x, t.ln(), w * t * t))
        .collect();
    let mut start = None;
    if pos.len() >= 3 {
        let mut a = [[0.0; 3]; 3];
        let mut b = [0.0; 3];
        for &(x, y, w) in &pos {
            let phi = [1.0, x, x * x];
            for r in 0..3 {
                for k in 0..3 {
                    a[r][k] += w * phi[r] * phi[k];
                }
                b[r] += w * phi[r] * y;
            }
        }
        if let Some([a0, b1, c2]) = solve3(a, b)
            && c2 < 0.0
        {
            let c = -c2;
            let u = b1 / (2.0 * c);
            start = Some([a0 + c * u * u, u, c]);
        }
    }
    let th0 = start.unwrap_or_else(|| {
        let best = pts
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .copied()
            .unwrap_or((0.0, 1.0, 1.0));
        [best.1.max(1e-300).ln(), best.0, 0.1]
    });
    let cost = |th: [f64; 3]| -> f64 {
        pts.iter()
            .map(|&(x, t, w)| w * (model(th, x).0 - t).powi(2))
            .sum()
    };
    let normal = |th: [f64; 3]| {
        let mut a = [[0.0; 3]; 3];
        let mut g = [0.0; 3];
        for &(x, t, w) in pts {
            let (f, j) = model(th, x);
            for r in 0..3 {
                for k in 0..3 {
                    a[r][k] += w * j[r] * j[k];
                }
                g[r] += w * j[r] * (t - f);
            }
        }
        (a, g)
    };
    let mut th = th0;
    let mut s = cost(th);
    let mut lambda = 1e-3;
    for _ in 0..500 {
        let (a, g) = normal(th);
        let mut damped = a;
        for (k, row) in damped.iter_mut().enumerate() {
            row[k] += lambda * a[k][k].max(1e-300);
        }
        let Some(step) = solve3(damped, g) else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
            continue;
        };
        let trial = [th[0] + step[0], th[1] + step[1], th[2] + step[2]];
        let st = cost(trial);
        if st.is_finite() && st <= s {
            let done = (s - st) <= 1e-14 * s.max(1e-300) && step.iter().all(|d| d.abs() < 1e-10);
            th = trial;
            s = st;
            lambda = (lambda * 0.3).max(1e-12);
            if done {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    let (a, _) = normal(th);
    let inv = inverse3(a).ok_or_else(|| {
        FitError::Data(
            "degenerate fit: the data do not determine tau0, v0 and c (a singular normal matrix)"
                .into(),
        )
    })?;
    let s2 = s / (n - 3) as f64;
    let mut cov = inv;
    for row in cov.iter_mut() {
        for v in row.iter_mut() {
            *v *= s2;
        }
    }
    Ok((th, cov))
}

/// Fits the adhesion law of the module doc to `measured` with the computed `mu_hys`, `A/A0` of
/// `scene` at its temperature (`computed`, ascending in velocity; interpolated linearly in
/// `log10 v`, so it must span the dry points' shifted velocities: [`fit_velocities`]).
pub fn fit_adhesion(
    scene: &Scene,
    measured: &MeasuredFriction,
    computed: &[ComputedPoint],
) -> Result<AdhesionFit, FitError> {
    let t = scene.conditions.temperature;
    let p0 = scene.conditions.pressure;
    let a_s = scene.material.shift_factor(t);
    let shifted = measured.shifted(&scene.material, t)?;
    let mut comp: Vec<ComputedPoint> = computed.to_vec();
    comp.sort_by(|a, b| a.velocity.total_cmp(&b.velocity));
    let lg = |v: f64| v.log10();
    let hys: Vec<(f64, f64)> = comp.iter().map(|c| (lg(c.velocity), c.mu_hys)).collect();
    let area: Vec<(f64, f64)> = comp
        .iter()
        .map(|c| (lg(c.velocity), c.contact_area_ratio))
        .collect();
    let mut wet: Vec<(f64, f64)> = shifted
        .iter()
        .filter(|s| s.point.condition == Condition::Wet)
        .map(|s| (lg(s.velocity), s.point.mu))
        .collect();
    wet.sort_by(|a, b| a.0.total_cmp(&b.0));
    let source = if wet.len() >= 2 {
        FitSource::DryMinusWet
    } else {
        FitSource::DryMinusComputed
    };
    let mut data = Vec::new();
    let mut weights = Vec::new();
    let mut excluded = 0;
    for s in shifted
        .iter()
        .filter(|s| s.point.condition == Condition::Dry)
    {
        let x = lg(s.velocity);
        let Some(a) = interpolate(&area, x).filter(|a| *a > 0.0) else {
            excluded += 1;
            continue;
        };
        let (reference, sigma_mu) = match source {
            FitSource::DryMinusWet => match interpolate(&wet, x) {
                Some(w) => (w, (s.point.mu.powi(2) + w * w).sqrt()),
                None => {
                    excluded += 1;
                    continue;
                }
            },
            FitSource::DryMinusComputed => match interpolate(&hys, x) {
                Some(h) => (h, s.point.mu),
                None => {
                    excluded += 1;
                    continue;
                }
            },
        };
        let mu_adh = s.point.mu - reference;
        let tau = mu_adh * p0 / a;
        let sigma = (sigma_mu * p0 / a).max(f64::MIN_POSITIVE);
        data.push(FitPoint {
            line: s.point.line,
            velocity: s.velocity,
            mu_dry: s.point.mu,
            mu_reference: reference,
            mu_adh,
            contact_area_ratio: a,
            tau,
            tau_fit: f64::NAN,
        });
        weights.push(1.0 / (sigma * sigma));
    }
    let what = match source {
        FitSource::DryMinusWet => "dry points inside the wet points' velocity range",
        FitSource::DryMinusComputed => "dry points inside the computed velocity range",
    };
    if data.len() < MIN_FIT_POINTS {
        return Err(FitError::Data(format!(
            "{}: too few points to fit tau0, v0 and c: {} {what} ({excluded} left out), at \
             least {MIN_FIT_POINTS} needed",
            measured.path.display(),
            data.len()
        )));
    }
    // the law's argument: x = log10(v a_T), v at the scene temperature
    let xs: Vec<f64> = data.iter().map(|d| (d.velocity * a_s).log10()).collect();
    let pts: Vec<(f64, f64, f64)> = data
        .iter()
        .zip(&xs)
        .zip(&weights)
        .map(|((d, &x), &w)| (x, d.tau, w))
        .collect();
    let (th, cov) = least_squares(&pts)?;
    let [l, u, c] = th;
    let se = [cov[0][0].sqrt(), cov[1][1].sqrt(), cov[2][2].sqrt()];
    let (xmin, xmax) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !(c > 0.0 && c.is_finite()) {
        return Err(FitError::Data(format!(
            "degenerate fit: the adhesive friction of the {} points does not peak (c = {c:.3e} \
             <= 0); v0 and c are not identified: measure over a wider velocity range",
            data.len()
        )));
    }
    if u < xmin - MAX_V0_EXTRAPOLATION || u > xmax + MAX_V0_EXTRAPOLATION {
        return Err(FitError::Data(format!(
            "degenerate fit: the peak of the law lies more than {MAX_V0_EXTRAPOLATION} decades \
             outside the measured velocities (log10(v a_T) from {xmin:.2} to {xmax:.2}): v0 is \
             not identified: measure over a wider velocity range"
        )));
    }
    if !se.iter().all(|e| e.is_finite()) || !l.is_finite() {
        return Err(FitError::Data(
            "degenerate fit: the standard errors of the fitted law are not finite".into(),
        ));
    }
    let tau0 = l.exp();
    let v0 = 10f64.powf(u);
    let mut ss = 0.0;
    for (d, &x) in data.iter_mut().zip(&xs) {
        d.tau_fit = model(th, x).0;
        ss += (d.tau_fit * d.contact_area_ratio / p0 - d.mu_adh).powi(2);
    }
    Ok(AdhesionFit {
        tau0,
        v0,
        c,
        tau0_error: tau0 * se[0],
        v0_error: v0 * std::f64::consts::LN_10 * se[1],
        c_error: se[2],
        residual_rms: (ss / data.len() as f64).sqrt(),
        points: data.len(),
        source,
        excluded,
        log10_v0_error: se[1],
        temperature: t,
        data,
    })
}

/// [`fit_adhesion`] with the computed values from a sweep of `scene` at [`fit_velocities`]
/// ([`run_scene`], `observer` and `cancel` as there).
pub fn run_fit(
    scene: &Scene,
    measured: &MeasuredFriction,
    observer: &(dyn Fn(&SweepEvent) + Sync),
    cancel: &AtomicBool,
) -> Result<AdhesionFit, FitError> {
    let velocities = fit_velocities(scene, measured)?;
    let mut s = scene.clone();
    s.conditions.velocities = velocities.clone();
    s.file.conditions.velocities = velocities;
    let run = run_scene(&s, None, observer, cancel).map_err(|e| match e {
        SweepError::Cancelled => FitError::Cancelled,
        e => FitError::Solver(e.to_string()),
    })?;
    // a fit on the points that happened to solve would be a fit to other velocities
    if let Some(f) = run.failures.first() {
        return Err(FitError::Solver(format!(
            "velocity {} m/s: {}",
            f.velocity, f.reason
        )));
    }
    let computed: Vec<ComputedPoint> = run
        .results
        .iter()
        .map(|r| ComputedPoint {
            velocity: r.velocity,
            mu_hys: r.mu_hys,
            contact_area_ratio: r.contact_area_ratio,
        })
        .collect();
    fit_adhesion(scene, measured, &computed)
}

/// The input scene with the fitted `[adhesion]`, its relative paths made absolute (the file is
/// written elsewhere than the scene it came from).
pub fn fitted_scene(scene: &Scene, fit: &AdhesionFit) -> crate::scene::SceneFile {
    let mut f = scene.file.clone();
    f.adhesion = Some(AdhesionFile {
        tau0: Some(fit.tau0),
        v0: Some(fit.v0),
        c: Some(fit.c),
    });
    let absolute = |p: &str| {
        let q = crate::scene::relative_to(&scene.origin, p);
        std::fs::canonicalize(&q)
            .unwrap_or(q)
            .to_string_lossy()
            .into_owned()
    };
    if let Some(p) = f.surface.path.as_deref() {
        f.surface.path = Some(absolute(p));
    }
    if let Some(m) = f.measured.as_mut() {
        m.path = absolute(&m.path);
    }
    f
}

/// Writes `fit.json` and `scene.toml` ([`fitted_scene`]) into `dir`, atomically as a pair
/// ([`crate::results::Staging`]).
pub fn write_fit(scene: &Scene, fit: &AdhesionFit, dir: &Path) -> std::io::Result<()> {
    let mut st = crate::results::Staging::new(dir)?;
    let text = fitted_scene(scene, fit).to_toml();
    st.write("scene.toml", text.as_bytes())?;
    let json = serde_json::to_string_pretty(fit).map_err(std::io::Error::other)?;
    st.write("fit.json", json.as_bytes())?;
    st.commit()
}
