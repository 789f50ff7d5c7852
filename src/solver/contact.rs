//! Frictionless contact of the rubber's bottom nodes with the rigid road: normal gap to the curve,
//! Lagrange multipliers, semi-smooth Newton (primal-dual active set).
//!
//! Each bottom node `i` carries a multiplier `mu_i` (m); its contact force on the rubber is
//! `lambda_i n_i` with `lambda_i = E_ref mu_i` (N per m of thickness) and `n_i` the road normal at
//! the closest point. `E_ref` (the glassy plane-strain modulus) only scales the unknowns and the
//! complementarity function; the converged solution does not depend on it (no penalty).
//!
//! Non-penetration and non-adhesion, `g_i >= 0, lambda_i >= 0, g_i lambda_i = 0`, are the root of
//! the semi-smooth NCP function
//!
//! `C_i = E_ref (mu_i - max(0, mu_i - g_i))`: active (`mu_i - g_i >= 0`) `C_i = E_ref g_i`,
//! inactive `C_i = E_ref mu_i`,
//!
//! solved together with equilibrium in one Newton loop; its generalized derivative is exact, so
//! Newton converges quadratically once the active set is settled.
//!
//! Horizontal force: the road pushes the rubber along `n`, so the normal traction on sloped
//! flanks gives `F_x = sum lambda_i n_x,i`. Positive `F_x` points along the road's motion (`+x`):
//! it drags the rubber, i.e. it resists the relative sliding, and `mu = F_x / F_z > 0`.
//!
//! A tangential law (local Coulomb with `mu(p, v_slip)`, regularised at zero slip, for the
//! coarser scales) adds `lambda_T t_i` to the same node rows with `lambda_T = -mu(p, v) lambda_i`
//! times a regularised sign of the slip `(x_i - x_i^n) . t_i - (s - s^n) t_x,i`; its unsymmetric
//! tangent enters the node's `2x2` block and the `(u, mu)` column already in the pattern
//! ([`NodeTerms`] has every quantity it needs), so no change of the sparse structure is needed.

use super::road::{Projection, Road};

/// Residual and tangent contributions of one contact node.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodeTerms {
    /// Force-row residual `-lambda n` (N/m).
    pub r: [f64; 2],
    /// Complementarity row residual `C_i` (N/m).
    pub rc: f64,
    /// `d r / d x_node`.
    pub k_uu: [[f64; 2]; 2],
    /// `d r / d mu`.
    pub k_um: [f64; 2],
    /// `d C / d x_node`.
    pub k_mu: [f64; 2],
    /// `d C / d mu`.
    pub k_mm: f64,
    /// In the active set.
    pub active: bool,
    /// Normal force `lambda` (N/m).
    pub lambda: f64,
    /// The projection (gap, normal, tangent, curvature).
    pub proj: Projection,
}

/// The terms of the node at current position `(x, y)` with multiplier `mu`, road shifted by `s`.
pub(crate) fn node_terms(road: &Road, x: f64, y: f64, mu: f64, s: f64, e_ref: f64) -> NodeTerms {
    let p = road.project(x, y, s);
    let lambda = e_ref * mu;
    let active = mu - p.g >= 0.0;
    // d n / d x = -kappa / (1 - kappa g) t t^T; the force row is -lambda n.
    let den = (1.0 - p.kappa * p.g).max(0.1);
    let c = lambda * p.kappa / den;
    let k_uu = [
        [c * p.t[0] * p.t[0], c * p.t[0] * p.t[1]],
        [c * p.t[1] * p.t[0], c * p.t[1] * p.t[1]],
    ];
    let (rc, k_mu, k_mm) = if active {
        (e_ref * p.g, [e_ref * p.n[0], e_ref * p.n[1]], 0.0)
    } else {
        (e_ref * mu, [0.0, 0.0], e_ref)
    };
    NodeTerms {
        r: [-lambda * p.n[0], -lambda * p.n[1]],
        rc,
        k_uu,
        k_um: [-e_ref * p.n[0], -e_ref * p.n[1]],
        k_mu,
        k_mm,
        active,
        lambda,
        proj: p,
    }
}

/// Real contact length of the window (m) from the converged node states.
///
/// `xs` current horizontal node positions (unwrapped, increasing, period `period`), `active`
/// the contact flags, `gaps` the normal gaps. Contact patches are the runs of active nodes. With
/// node collocation the true contact edge lies anywhere between the last open node and up to one
/// element inside the last active node, so it is placed from the open side by the elastic edge
/// asymptotics `g ~ r^(3/2)` (gap a distance `r` outside the contact zone, `g^(2/3)` linear in
/// `r` to leading order): the quadratic through `g^(2/3)` of the second, third and fourth open
/// nodes is extrapolated to its zero nearest to the first open node `f`. (The gap at `f` itself
/// lies within the element-scale disturbance of the discrete edge and is skipped: with it the
/// estimate jumps by a few per cent as the edge passes a node.) Fallbacks for narrow gaps: the
/// quadratic through the first three open nodes, the line through the first two, the middle of
/// the edge. The edge is clamped to between `f` and one element inside the patch; a patch never
/// gets a negative length.
pub(crate) fn contact_length(xs: &[f64], period: f64, active: &[bool], gaps: &[f64]) -> f64 {
    let n = xs.len();
    if active.iter().all(|a| *a) {
        return period;
    }
    // unwrapped position of node index k + m n
    let pos = |k: isize| -> f64 {
        let m = k.div_euclid(n as isize);
        let i = k.rem_euclid(n as isize) as usize;
        xs[i] + m as f64 * period
    };
    let act = |k: isize| active[k.rem_euclid(n as isize) as usize];
    let gap = |k: isize| gaps[k.rem_euclid(n as isize) as usize];
    // edge offset r measured from the open node f toward the patch (direction dir = -1 or +1
    // from the patch to f)
    let offset = |f: isize, dir: isize| -> f64 {
        let l = (pos(f) - pos(f - dir)).abs();
        let open = |m: isize| (0..m).all(|k| !act(f + k * dir));
        // (distance outward from f, g^(2/3)) of the k-th open node
        let pt = |k: isize| {
            let m = f + k * dir;
            ((pos(m) - pos(f)).abs(), gap(m).max(0.0).powf(2.0 / 3.0))
        };
        let r = if open(4) {
            quadratic_root(pt(1), pt(2), pt(3)).map(|rho| -rho)
        } else if open(3) {
            quadratic_root(pt(0), pt(1), pt(2)).map(|rho| -rho)
        } else {
            None
        };
        let r = r.or_else(|| {
            let (p0, p1) = (pt(0), pt(1));
            (open(2) && p1.1 > p0.1).then(|| (p1.0 - p0.0) * p0.1 / (p1.1 - p0.1))
        });
        r.filter(|r| r.is_finite())
            .unwrap_or(0.5 * l)
            .clamp(0.0, 2.0 * l)
    };
    // start at an open node
    let start = (0..n).find(|&i| !active[i]).unwrap_or(0) as isize;
    let mut total = 0.0;
    let mut k = start;
    let end = start + n as isize;
    while k < end {
        if act(k) {
            let first = k;
            while act(k) {
                k += 1;
            }
            let last = k - 1;
            let left = pos(first - 1) + offset(first - 1, -1);
            let right = pos(last + 1) - offset(last + 1, 1);
            total += (right - left).max(0.0);
        } else {
            k += 1;
        }
    }
    total.min(period)
}

/// The root nearest to 0 of the quadratic through three points `(x, y)`.
fn quadratic_root(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> Option<f64> {
    let d1 = (b.1 - a.1) / (b.0 - a.0);
    let d2 = ((c.1 - b.1) / (c.0 - b.0) - d1) / (c.0 - a.0);
    // y = a.1 + d1 (x - a.0) + d2 (x - a.0)(x - b.0) = A x^2 + B x + C
    let qa = d2;
    let qb = d1 - d2 * (a.0 + b.0);
    let qc = a.1 - d1 * a.0 + d2 * a.0 * b.0;
    if qa.abs() <= 1e-12 * qb.abs() {
        return (qb != 0.0).then(|| -qc / qb);
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let r1 = (-qb + sq) / (2.0 * qa);
    let r2 = (-qb - sq) / (2.0 * qa);
    Some(if r1.abs() < r2.abs() { r1 } else { r2 })
}
