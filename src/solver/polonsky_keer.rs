//! The elastic contact on the face: the constrained conjugate gradient of Polonsky and Keer
//! (Wear 231, 1999) for nonnegative nodal forces of a given total against a symmetric positive
//! definite circulant compliance, applied by FFT. The condensed elastic solver solves its contact
//! with it; the steady solver starts its contact set from its solution for the symmetric part.

use std::sync::atomic::{AtomicBool, Ordering};

/// Result of one face contact solve.
#[derive(Debug, Clone)]
pub struct FaceContact {
    /// Bottom-node forces (N/m).
    pub force: Vec<f64>,
    /// Gaps (m), zero on the contact nodes to round-off.
    pub gap: Vec<f64>,
    /// Plate (rigid) displacement `w` (m).
    pub approach: f64,
    pub iterations: usize,
}

/// Mean of `v` over the `ns` nodes flagged in `support`.
fn support_mean(v: &[f64], support: &[bool], ns: f64) -> f64 {
    v.iter()
        .zip(support)
        .filter(|(_, s)| **s)
        .map(|(v, _)| v)
        .sum::<f64>()
        / ns
}

/// Polonsky-Keer constrained conjugate gradient (`apply` the symmetric compliance `C`): `F >= 0`, `sum F = load`, gap
/// `g = w + C F - h >= 0` (`h = z - y0`, the road heights below the face), `g F = 0`. `start`
/// (any nonnegative forces, e.g. the last load step's) is rescaled to the load. Converged when
/// the gaps of the loaded nodes are equal to within `tol` times the height range `H` (rms of
/// their deviation from their mean) and no unloaded node penetrates by more than `tol H`
/// (checked before each update: once the gaps are at round-off the conjugate-gradient step is
/// round-off over round-off), or when an update changes the forces by at most
/// `sum |dF| <= tol load`. `Err` with the last change when `max_iterations` do not reach it, or
/// when cancelled.
pub fn polonsky_keer(
    apply: &dyn Fn(&[f64]) -> Vec<f64>,
    heights: &[f64],
    load: f64,
    start: Option<&[f64]>,
    tol: f64,
    max_iterations: usize,
    cancel: &AtomicBool,
) -> Result<FaceContact, String> {
    let n = heights.len();
    let mut f: Vec<f64> = match start {
        Some(s) if s.iter().sum::<f64>() > 0.0 => s.iter().map(|v| v.max(0.0)).collect(),
        _ => vec![1.0; n],
    };
    let total: f64 = f.iter().sum();
    f.iter_mut().for_each(|v| *v *= load / total);
    let mut t = vec![0.0; n];
    let mut g_old = 1.0;
    let mut delta = 0.0;
    let mut change = f64::INFINITY;
    let range = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heights.iter().copied().fold(f64::INFINITY, f64::min);
    let gap_tol = tol * range.max(f64::MIN_POSITIVE);
    let finish = |f: Vec<f64>, iterations: usize| {
        let u = apply(&f);
        let act: Vec<usize> = (0..n).filter(|i| f[*i] > 0.0).collect();
        let w = act.iter().map(|i| heights[*i] - u[*i]).sum::<f64>() / act.len().max(1) as f64;
        let gap = u.iter().zip(heights).map(|(u, h)| w + u - h).collect();
        FaceContact {
            force: f,
            gap,
            approach: w,
            iterations,
        }
    };
    for it in 1..=max_iterations {
        if it % 64 == 0 && cancel.load(Ordering::Relaxed) {
            return Err("cancelled".into());
        }
        let u = apply(&f);
        let mut g: Vec<f64> = u.iter().zip(heights).map(|(u, h)| u - h).collect();
        let support: Vec<bool> = f.iter().map(|v| *v > 0.0).collect();
        let ns = support.iter().filter(|s| **s).count().max(1) as f64;
        let mean = support_mean(&g, &support, ns);
        g.iter_mut().for_each(|v| *v -= mean);
        let gg: f64 = g
            .iter()
            .zip(&support)
            .filter(|(_, s)| **s)
            .map(|(g, _)| g * g)
            .sum();
        let penetrating = (0..n).any(|i| !support[i] && g[i] < -gap_tol);
        if (gg / ns).sqrt() <= gap_tol && !penetrating {
            return Ok(finish(f, it - 1));
        }
        for i in 0..n {
            t[i] = if support[i] {
                g[i] + delta * (gg / g_old) * t[i]
            } else {
                0.0
            };
        }
        g_old = gg.max(f64::MIN_POSITIVE);
        let mut r = apply(&t);
        let rmean = support_mean(&r, &support, ns);
        r.iter_mut().for_each(|v| *v -= rmean);
        let num: f64 = (0..n).filter(|i| support[*i]).map(|i| g[i] * t[i]).sum();
        let den: f64 = (0..n).filter(|i| support[*i]).map(|i| r[i] * t[i]).sum();
        let tau = if den > 0.0 { num / den } else { 0.0 };
        let old = f.clone();
        for i in 0..n {
            if support[i] {
                f[i] = (f[i] - tau * t[i]).max(0.0);
            }
        }
        let mut entered = false;
        for i in 0..n {
            if !support[i] && g[i] < 0.0 {
                f[i] -= tau * g[i];
                entered = true;
            }
        }
        delta = if entered { 0.0 } else { 1.0 };
        let sum: f64 = f.iter().sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return Err(format!("contact iteration {it}: total force {sum} N/m"));
        }
        f.iter_mut().for_each(|v| *v *= load / sum);
        change = f.iter().zip(&old).map(|(a, b)| (a - b).abs()).sum::<f64>() / load;
        if change <= tol {
            return Ok(finish(f, it));
        }
    }
    Err(format!(
        "{max_iterations} contact iterations, last relative change {change:.3e}"
    ))
}

/// [`polonsky_keer`] with a preconditioner: `precondition(v)` applies an approximate inverse
/// of the compliance to `v` (nodal values, zero outside the loaded set), e.g. the inverse
/// circulant of the whole face, restricted to the set on return. The search directions are the
/// preconditioned gradients projected onto the load constraint in the preconditioner's metric
/// (projected preconditioned conjugate gradient, Gould, Hribar and Nocedal 2001): with the
/// whole face's inverse this is an operator of the opposite order to the compliance, so the
/// iteration count hardly grows with the number of nodes (Vollebregt, J. Comput. Phys. 2014,
/// for the same FFT-based preconditioner). Same stopping rules and result as
/// [`polonsky_keer`].
#[allow(clippy::too_many_arguments)]
pub fn polonsky_keer_preconditioned(
    apply: &dyn Fn(&[f64]) -> Vec<f64>,
    precondition: &dyn Fn(&[f64]) -> Vec<f64>,
    heights: &[f64],
    load: f64,
    start: Option<&[f64]>,
    tol: f64,
    max_iterations: usize,
    cancel: &AtomicBool,
) -> Result<FaceContact, String> {
    let n = heights.len();
    let mut f: Vec<f64> = match start {
        Some(s) if s.iter().sum::<f64>() > 0.0 => s.iter().map(|v| v.max(0.0)).collect(),
        _ => vec![1.0; n],
    };
    let total: f64 = f.iter().sum();
    f.iter_mut().for_each(|v| *v *= load / total);
    let mut t = vec![0.0; n];
    let mut gz_old = 1.0;
    let mut delta = 0.0;
    let mut change = f64::INFINITY;
    let range = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - heights.iter().copied().fold(f64::INFINITY, f64::min);
    let gap_tol = tol * range.max(f64::MIN_POSITIVE);
    // `P 1` on the current support, recomputed when the support changes
    let mut p_one: Option<(Vec<bool>, Vec<f64>)> = None;
    let finish = |f: Vec<f64>, iterations: usize| {
        let u = apply(&f);
        let act: Vec<usize> = (0..n).filter(|i| f[*i] > 0.0).collect();
        let w = act.iter().map(|i| heights[*i] - u[*i]).sum::<f64>() / act.len().max(1) as f64;
        let gap = u.iter().zip(heights).map(|(u, h)| w + u - h).collect();
        FaceContact {
            force: f,
            gap,
            approach: w,
            iterations,
        }
    };
    // `u = C F`, updated with the step where no force was clipped or entered (and recomputed
    // every 32 iterations against drift)
    let mut u = apply(&f);
    let restricted = |v: &[f64], support: &[bool]| -> Vec<f64> {
        v.iter()
            .zip(support)
            .map(|(v, s)| if *s { *v } else { 0.0 })
            .collect()
    };
    for it in 1..=max_iterations {
        if it % 16 == 0 && cancel.load(Ordering::Relaxed) {
            return Err("cancelled".into());
        }
        if it % 32 == 0 {
            u = apply(&f);
        }
        let mut g: Vec<f64> = u.iter().zip(heights).map(|(u, h)| u - h).collect();
        let support: Vec<bool> = f.iter().map(|v| *v > 0.0).collect();
        let ns = support.iter().filter(|s| **s).count().max(1) as f64;
        let mean = support_mean(&g, &support, ns);
        g.iter_mut().for_each(|v| *v -= mean);
        let gg: f64 = g
            .iter()
            .zip(&support)
            .filter(|(_, s)| **s)
            .map(|(g, _)| g * g)
            .sum();
        let penetrating = (0..n).any(|i| !support[i] && g[i] < -gap_tol);
        if (gg / ns).sqrt() <= gap_tol && !penetrating {
            return Ok(finish(f, it - 1));
        }
        // z = P (g - lambda 1) on the support, lambda such that sum z = 0
        let one = match &p_one {
            Some((s, p)) if *s == support => p.clone(),
            _ => {
                let ones: Vec<f64> = support.iter().map(|s| f64::from(u8::from(*s))).collect();
                let p = restricted(&precondition(&ones), &support);
                p_one = Some((support.clone(), p.clone()));
                p
            }
        };
        let pg = restricted(&precondition(&restricted(&g, &support)), &support);
        let s1: f64 = one.iter().sum();
        let lambda = if s1 != 0.0 {
            pg.iter().sum::<f64>() / s1
        } else {
            0.0
        };
        let z: Vec<f64> = pg.iter().zip(&one).map(|(p, o)| p - lambda * o).collect();
        let gz: f64 = (0..n).filter(|i| support[*i]).map(|i| g[i] * z[i]).sum();
        if gz.is_nan() || gz <= 0.0 {
            // the preconditioned direction is not a descent direction (round-off): converged
            // as far as this metric can tell
            return Ok(finish(f, it - 1));
        }
        for i in 0..n {
            t[i] = if support[i] {
                z[i] + delta * (gz / gz_old) * t[i]
            } else {
                0.0
            };
        }
        gz_old = gz;
        let r = apply(&t);
        let num: f64 = (0..n).filter(|i| support[*i]).map(|i| g[i] * t[i]).sum();
        let den: f64 = (0..n).filter(|i| support[*i]).map(|i| r[i] * t[i]).sum();
        let tau = if den > 0.0 { num / den } else { 0.0 };
        let old = f.clone();
        let mut clipped = false;
        for i in 0..n {
            if support[i] {
                let v = f[i] - tau * t[i];
                if v <= 0.0 {
                    clipped = true;
                }
                f[i] = v.max(0.0);
            }
        }
        let mut entered = false;
        for i in 0..n {
            if !support[i] && g[i] < 0.0 {
                f[i] -= tau * g[i];
                entered = true;
            }
        }
        delta = if entered || clipped { 0.0 } else { 1.0 };
        let sum: f64 = f.iter().sum();
        if !(sum > 0.0 && sum.is_finite()) {
            return Err(format!("contact iteration {it}: total force {sum} N/m"));
        }
        let scale = load / sum;
        f.iter_mut().for_each(|v| *v *= scale);
        if entered || clipped {
            u = apply(&f);
        } else {
            for (u, r) in u.iter_mut().zip(&r) {
                *u = (*u - tau * r) * scale;
            }
        }
        change = f.iter().zip(&old).map(|(a, b)| (a - b).abs()).sum::<f64>() / load;
        if change <= tol {
            return Ok(finish(f, it));
        }
    }
    Err(format!(
        "{max_iterations} contact iterations, last relative change {change:.3e}"
    ))
}
