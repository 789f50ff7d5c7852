//! Resolution from an accuracy target: the face solvers' mesh chosen by `numerics.tolerance`.
//!
//! Unless `numerics.elements_per_wavelength` is set, a face solve (the condensed elastic solver
//! or the steady sliding solver) runs at levels of 16, 32, 64, ... surface elements per
//! shortest wavelength and stops at the first level, from the third on, whose estimated
//! relative error of `mu_hys` and of `A/A0` both meet the tolerance. The estimate of level `m`
//! is Richardson's, `|q_m - q_(m-1)| / (r^p - 1)` with the level ratio `r`: `p` is the order
//! observed over the last three levels where their differences fall monotonically (clamped to
//! `[1, 3]`), otherwise 1.5 (between the first order of a contact edge that jumps node by node
//! and the second order of a resolved one: the steady solver's observed orders on rough windows
//! are 1.7 to 2.7, README), and where they do not fall monotonically the last change is
//! replaced by the one before it reduced at that order, if larger. The finest level's result is
//! returned with its estimate as `diagnostics.discretisation_error`.
//!
//! A fixed resolution (`numerics.elements_per_wavelength = n`) is estimated too: one more
//! solve at `n / 2` (from 4 elements up; it costs a quarter to a half of the fixed one) gives
//! the two-level estimate at the assumed order, reported as `discretisation_error` with a
//! warning above the tolerance. Two levels can agree by coincidence, so this estimate is the
//! weaker one; the fixed level's result is returned unchanged. On a scale of the chain with a
//! finer one, the check level's contact law is the finer scales' table of their own check
//! levels (`Numerics::check_law`, where the scale chain gives it): the estimate then compares
//! the whole chain below and at this scale at `n / 2` with the whole chain at `n`, so that the
//! scales' errors add with their signs (the estimate of the point, see `multiscale::budget`),
//! instead of each run's alone.
//!
//! Warm starts: each level's steady contact starts from the level before (its pressure,
//! interpolated: `Numerics::start_pressure`), and a fixed resolution's check at `n / 2` is
//! solved first and starts the fixed level; only the coarsest level starts from the symmetric
//! part's solution. Every solution is certified on its own, so the results are those of cold
//! starts (to the certificate); the cold start of a large face was its most expensive solve.
//!
//! The levels stop at the finest mesh the input can carry: a sampled profile (a file, the
//! generator) at one surface element per sample of its source (finer meshes resolve only the
//! interpolation between samples), and every face at `MAX_FACE_NODES` nodes. An estimate still
//! above the tolerance there is a warning naming the figure and the limit.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::problem::{FaceSolve, MAX_FACE_NODES, MicroProblem, MicroResult, Progress, SolverError};

/// How a resolution warning begins (the chain gathers its table runs' into one per scale).
pub const WARNING_PREFIX: &str = "resolution: estimated error";

/// The coarsest level tried (elements per shortest wavelength).
pub const FIRST_LEVEL: usize = 16;

/// Levels solved before the estimate may stop the refinement (fewer where the input holds
/// fewer).
const MIN_LEVELS: usize = 3;

/// The coarsest level of a fixed resolution's check (elements per shortest wavelength).
const MIN_FIXED_CHECK: usize = 4;

/// The order assumed where the levels show none.
const DEFAULT_ORDER: f64 = 1.5;

/// Largest `elements_per_wavelength` the numerics accept.
const MAX_LEVEL: usize = 1024;

/// The levels of `problem`'s resolution study, coarsest first (at least one).
pub fn levels(problem: &MicroProblem) -> Vec<usize> {
    let l = problem.profile.len();
    let lambda = problem.shortest_wavelength;
    let mut cap = MAX_LEVEL.min((MAX_FACE_NODES as f64 * lambda / l).floor() as usize);
    if let Some(dx) = problem.numerics.sample_spacing {
        cap = cap.min(((lambda / dx) * (1.0 + 1e-9)).floor() as usize);
    }
    let cap = cap.max(2);
    if cap < 2 * FIRST_LEVEL {
        return if cap >= 4 {
            vec![cap / 2, cap]
        } else {
            vec![cap]
        };
    }
    let mut out = Vec::new();
    let mut e = FIRST_LEVEL;
    while e <= cap {
        out.push(e);
        e *= 2;
    }
    out
}

/// The relative error estimate of the last of the values `q` at the levels `e` (see the
/// module doc); `None` with fewer than two levels or a zero value.
pub fn estimate(e: &[usize], q: &[f64]) -> Option<f64> {
    let m = q.len();
    if m < 2 || q[m - 1] == 0.0 {
        return None;
    }
    let d1 = q[m - 1] - q[m - 2];
    let r = e[m - 1] as f64 / e[m - 2] as f64;
    let mut p = DEFAULT_ORDER;
    let mut d = d1.abs();
    if m >= 3 {
        let d0 = q[m - 2] - q[m - 3];
        if d0 * d1 > 0.0 && d1.abs() < d0.abs() {
            p = ((d0.abs() / d1.abs()).ln() / r.ln()).clamp(1.0, 3.0);
        } else {
            // not (yet) asymptotic: a last change smaller than the one before, or of the other
            // sign, may be a coincidence (a contact edge crossing a node), so the estimate is
            // at least the change before, reduced at the assumed order
            d = d.max(d0.abs() / r.powf(p));
        }
    }
    Some(d / (r.powf(p) - 1.0) / q[m - 1].abs())
}

/// The larger of the estimates of `mu_hys` (`mu`) and `A/A0` (`area`) at the levels `e`, or
/// whichever exists.
fn estimate_both(e: &[usize], mu: &[f64], area: &[f64]) -> Option<f64> {
    match (estimate(e, mu), estimate(e, area)) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

/// Whether `problem` is solved to its tolerance: a face solve without a fixed resolution.
pub fn applies(problem: &MicroProblem) -> bool {
    problem.numerics.elements_per_wavelength.is_none()
}

/// Solves `problem` with `face_solve` at rising resolution until the error estimate meets
/// `numerics.tolerance` (see the module doc).
pub fn solve_to_tolerance(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
    face_solve: FaceSolve,
) -> Result<MicroResult, SolverError> {
    let start = Instant::now();
    let tol = problem.numerics.tolerance();
    let all = levels(problem);
    let mut done: Vec<usize> = Vec::new();
    let (mut mu, mut area) = (Vec::new(), Vec::new());
    let mut table: Vec<[f64; 4]> = Vec::new();
    let mut last: Option<MicroResult> = None;
    let mut est = None;
    for &e in &all {
        let mut p = problem.clone();
        p.numerics.elements_per_wavelength = Some(e);
        // each level's contact starts from the level before (a steady solve's pressure)
        if let Some(prev) = last.as_ref().filter(|r| r.stats.steady_state) {
            p.numerics.start_pressure = Some(Arc::new(prev.pressure.clone()));
        }
        let r = face_solve(&p, observer, cancel)?;
        done.push(e);
        mu.push(r.mu_hys);
        area.push(r.contact_area_ratio);
        table.push([
            e as f64,
            r.mu_hys,
            r.contact_area_ratio,
            r.stats.wall_seconds,
        ]);
        last = Some(r);
        est = estimate_both(&done, &mu, &area);
        // three levels at least where the input holds them: two agree by coincidence too
        // (Westergaard's edge at 16 and 32 elements: 0.5 % apart, 3.3 % off)
        let enough = done.len() >= MIN_LEVELS.min(all.len());
        if enough && est.is_some_and(|x| x <= tol) {
            break;
        }
    }
    let mut r = last.ok_or_else(|| SolverError::Invalid("no resolution level".into()))?;
    r.diagnostics.discretisation_error = est;
    match est {
        Some(x) if x > tol => {
            let finest = done.last().copied().unwrap_or(0);
            let why = if problem.numerics.sample_spacing.is_some() && finest == all[all.len() - 1] {
                "the profile's sampling: one element per sample"
            } else {
                "the finest mesh the face solvers hold"
            };
            r.diagnostics.warn(format!(
                "resolution: estimated error {:.2} % above numerics.tolerance = {} % at {finest} \
                 elements per shortest wavelength, the limit set by {why}",
                100.0 * x,
                100.0 * tol
            ));
        }
        None if done.len() < 2 => r.diagnostics.warn(format!(
            "resolution: one level only ({} elements per shortest wavelength, the profile's \
             sampling), no error estimate",
            done[0]
        )),
        _ => {}
    }
    if std::env::var_os("RFX_TRACE").is_some() {
        eprintln!(
            "resolution: levels {all:?}, ran {done:?}, estimate {est:?}, p = {:.3e} Pa",
            problem.pressure
        );
    }
    r.stats.levels = table;
    r.stats.wall_seconds = start.elapsed().as_secs_f64();
    Ok(r)
}

/// Solves `problem` at its fixed `numerics.elements_per_wavelength` and estimates the error
/// from one coarser level (see the module doc).
pub fn solve_fixed(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
    face_solve: FaceSolve,
) -> Result<MicroResult, SolverError> {
    let start = Instant::now();
    let Some(e) = problem
        .numerics
        .elements_per_wavelength
        .filter(|e| *e >= 2 * MIN_FIXED_CHECK)
    else {
        return face_solve(problem, observer, cancel);
    };
    let mut coarse = problem.clone();
    coarse.numerics.elements_per_wavelength = Some(e / 2);
    coarse.numerics.skip_energy_check = true;
    coarse.numerics.skip_fields = true;
    // the finer scales at their check level too (the chain's estimate), where given
    let chained = problem.local_law.is_none() || problem.numerics.check_law.is_some();
    if let Some(law) = coarse.numerics.check_law.take() {
        coarse.local_law = Some(law);
    }
    // the coarse level first: the fixed level's contact starts from its pressure; a coarse
    // level that fails says nothing about the fixed one: no estimate, and why
    let checked = face_solve(&coarse, &mut |_| {}, cancel);
    if let Err(SolverError::Cancelled) = checked {
        return Err(SolverError::Cancelled);
    }
    let mut fixed = problem.clone();
    if let Ok(c) = &checked
        && c.stats.steady_state
    {
        fixed.numerics.start_pressure = Some(Arc::new(c.pressure.clone()));
    }
    let mut r = face_solve(&fixed, observer, cancel)?;
    match checked {
        Ok(c) => {
            let levels = [e / 2, e];
            // the area the result reports: this scale's and the finer ones' together
            let area = |m: &MicroResult| m.fine_contact_area_ratio.unwrap_or(m.contact_area_ratio);
            let est = estimate_both(&levels, &[c.mu_hys, r.mu_hys], &[area(&c), area(&r)]);
            r.diagnostics.discretisation_error = est;
            r.stats.check = Some(super::CheckLevel {
                mu_hys: c.mu_hys,
                fine_contact_area_ratio: area(&c),
                chained,
            });
            let tol = problem.numerics.tolerance();
            if let Some(x) = est.filter(|x| *x > tol) {
                let from = if problem.local_law.is_some() && chained {
                    format!("{} elements, the finer scales' tables at theirs too", e / 2)
                } else {
                    format!("{} elements", e / 2)
                };
                r.diagnostics.warn(format!(
                    "resolution: estimated error {:.2} % above numerics.tolerance = {} % at the \
                     fixed {e} elements per shortest wavelength (from {from}; raise \
                     numerics.elements_per_wavelength, or remove it to refine to the tolerance)",
                    100.0 * x,
                    100.0 * tol,
                ));
            }
            r.stats.levels = vec![
                [
                    (e / 2) as f64,
                    c.mu_hys,
                    c.contact_area_ratio,
                    c.stats.wall_seconds,
                ],
                [
                    e as f64,
                    r.mu_hys,
                    r.contact_area_ratio,
                    r.stats.wall_seconds,
                ],
            ];
        }
        Err(SolverError::Cancelled) => return Err(SolverError::Cancelled),
        Err(err) => r.diagnostics.warn(format!(
            "resolution: no error estimate at the fixed {e} elements per shortest wavelength \
             (the check at {} failed: {err})",
            e / 2
        )),
    }
    r.stats.wall_seconds = start.elapsed().as_secs_f64();
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sequence with error `C h^2` is estimated exactly from three levels, and
    /// conservatively (order 1.5) from two.
    #[test]
    fn richardson_estimate() {
        let e = [16, 32, 64];
        let q: Vec<f64> = e.iter().map(|n| 1.0 + 5.0 / (*n as f64).powi(2)).collect();
        let true_err = (q[2] - 1.0) / q[2];
        let est = estimate(&e, &q).unwrap();
        assert!((est / true_err - 1.0).abs() < 1e-9, "{est} vs {true_err}");
        let two = estimate(&e[..2], &q[..2]).unwrap();
        assert!(two > (q[1] - 1.0) / q[1]);
    }

    /// Levels that do not converge monotonically keep the earlier, larger change in the
    /// estimate: a last change near zero by coincidence does not claim accuracy.
    #[test]
    fn non_monotone_levels_are_estimated_conservatively() {
        let e = [16, 32, 64];
        // the change 32 -> 64 is a thousandth of the change 16 -> 32, with the other sign
        // (the exact value 1: the last level is 3.5 % off)
        let q = [0.95, 1.035, 1.0349];
        let est = estimate(&e, &q).unwrap();
        let r = 2f64.powf(1.5);
        let at_order = (0.085 / r) / (r - 1.0) / 1.0349;
        assert!((est / at_order - 1.0).abs() < 1e-9, "{est} vs {at_order}");
        assert!(
            est > 0.035 / 3.0,
            "within a factor 3 of the true error: {est}"
        );
    }
}
