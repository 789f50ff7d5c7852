//! The steady contact on the face: the linear complementarity problem of steady sliding.
//!
//! Small-slope kinematics as in the condensed elastic solver: vertical
//! nodal forces `F_i >= 0` at the reference positions, gap `g = w + C F + C_x T - h >= 0`,
//! `g F = 0`, `sum F = p0 L`, with `C` the circulant vertical face response (no longer
//! symmetric: the delay of the rubber shifts the pressure towards the asperities' flanks that
//! meet it) and `T` the horizontal nodal forces of a local friction law. The linear
//! complementarity problem has a positive definite symmetric part (`Re c(k) > 0`: the block
//! stores and dissipates energy, it never gives any back) and is solved by block principal
//! pivoting (Judice and Pires 1994, with Murty's single-pivot rule as the safeguard that makes
//! it finite): each iteration solves the dense system of the current contact set by LU, then
//! swaps the nodes that pull or penetrate. It starts from the contact set of the symmetric part
//! (Polonsky-Keer conjugate gradient). A full contact is solved by Fourier division.
//!

use std::sync::atomic::{AtomicBool, Ordering};

use faer::Mat;
use faer::linalg::solvers::Solve;
use num_complex::Complex64 as C64;

use super::face_compliance::FaceCompliance;

/// Largest contact set solved by dense LU (about 10 s per factorisation on one core).
const MAX_DENSE: usize = 6000;
/// The converged steady contact on the face.
#[derive(Debug, Clone)]
pub struct SteadyContact {
    /// Vertical bottom-node forces (N/m), nonnegative.
    pub force: Vec<f64>,
    /// Gaps (m), zero on the contact nodes to round-off.
    pub gap: Vec<f64>,
    /// Plate displacement `w` (m).
    pub approach: f64,
    /// Pivoting iterations (dense solves).
    pub iterations: usize,
}

/// Block principal pivoting for `F >= 0`, `sum F = load`, `g = w + C F - h >= 0`, `g F = 0`
/// (`C` = `comp`'s vertical response, `h` = `heights`), from the contact set `start`. A node
/// counts as penetrating below `-tol H` (`H` the height range), as pulling below
/// `-1e-10 load / n`.
pub fn steady_contact(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    start: &[bool],
    tol: f64,
    cancel: &AtomicBool,
) -> Result<SteadyContact, String> {
    let n = heights.len();
    let mut e0 = vec![0.0; n];
    e0[0] = 1.0;
    // circulant: (C f)_i = sum_j col[(i - j) mod n] f_j
    let col = comp.apply(&e0);
    let range = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heights.iter().copied().fold(f64::INFINITY, f64::min);
    let gap_tol = tol * range.max(f64::MIN_POSITIVE);
    let force_tol = 1e-10 * load / n as f64;
    let mut active = start.to_vec();
    if !active.iter().any(|a| *a) {
        let top = (0..n)
            .max_by(|a, b| heights[*a].total_cmp(&heights[*b]))
            .unwrap_or(0);
        active[top] = true;
    }
    let mut best = usize::MAX;
    let mut tries = 3;
    let max_iterations = 3 * n + 50;
    for it in 1..=max_iterations {
        if cancel.load(Ordering::Relaxed) {
            return Err("cancelled".into());
        }
        let idx: Vec<usize> = (0..n).filter(|i| active[*i]).collect();
        let m = idx.len();
        let (f, w) = if m == n {
            full_contact(comp, heights, load)
        } else {
            if m > MAX_DENSE {
                return Err(format!(
                    "{m} contact nodes: more than the {MAX_DENSE} the steady solver's dense \
                     contact solve accepts (use a shorter window, or numerics.small_strain_solver \
                     = \"full\")"
                ));
            }
            let a = Mat::<f64>::from_fn(m + 1, m + 1, |r, c| match (r < m, c < m) {
                (true, true) => col[(idx[r] + n - idx[c]) % n],
                (false, false) => 0.0,
                _ => 1.0,
            });
            let mut b =
                Mat::<f64>::from_fn(m + 1, 1, |r, _| if r < m { heights[idx[r]] } else { load });
            a.partial_piv_lu().solve_in_place(&mut b);
            let mut f = vec![0.0; n];
            for (r, i) in idx.iter().enumerate() {
                f[*i] = b[(r, 0)];
            }
            (f, b[(m, 0)])
        };
        if !(w.is_finite() && f.iter().all(|v| v.is_finite())) {
            return Err(format!("contact iteration {it}: singular contact system"));
        }
        let u = comp.apply(&f);
        let gap: Vec<f64> = (0..n).map(|i| w + u[i] - heights[i]).collect();
        let bad: Vec<usize> = (0..n)
            .filter(|&i| {
                if active[i] {
                    f[i] < -force_tol
                } else {
                    gap[i] < -gap_tol
                }
            })
            .collect();
        if bad.is_empty() {
            let force = f.iter().map(|v| v.max(0.0)).collect();
            return Ok(SteadyContact {
                force,
                gap,
                approach: w,
                iterations: it,
            });
        }
        if bad.len() < best || tries > 0 {
            if bad.len() < best {
                best = bad.len();
                tries = 3;
            } else {
                tries -= 1;
            }
            for i in &bad {
                active[*i] = !active[*i];
            }
        } else if let Some(i) = bad.last() {
            active[*i] = !active[*i];
        }
    }
    Err(format!(
        "{max_iterations} pivoting iterations without a consistent contact set"
    ))
}

/// Every node in contact: `C F + w = h` with `sum F = load`, by Fourier division.
fn full_contact(comp: &FaceCompliance, heights: &[f64], load: f64) -> (Vec<f64>, f64) {
    let n = heights.len();
    let mut spec = comp.spectrum(heights);
    let modes = spec.len();
    for (k, s) in spec.iter_mut().enumerate() {
        let c = comp.mode_response(k);
        *s = if k == 0 {
            C64::new(load, 0.0)
        } else if n.is_multiple_of(2) && k == modes - 1 {
            // the Nyquist term is kept real (see `FaceCompliance::inverse`)
            C64::new(s.re / c.re, 0.0)
        } else {
            *s / c
        };
    }
    let f = comp.inverse(spec);
    let u = comp.apply(&f);
    let w = heights.iter().zip(&u).map(|(h, u)| h - u).sum::<f64>() / n as f64;
    (f, w)
}
