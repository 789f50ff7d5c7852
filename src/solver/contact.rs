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
//! On the coarser scales a local Coulomb law ([`friction_terms`], [`super::law::LocalLaw`])
//! adds the tangential force `T t_i`, `T = mu(p) lambda_i phi(w)`, to the same node rows, with a
//! regularised sign `phi` of the road's slip `w = (s - s^n) t_x,i - (x_i - x_i^n) . t_i`
//! relative to the node; its unsymmetric tangent enters the node's `2x2` block and the
//! `(u, mu)` column already in the pattern, so the sparse structure does not change (faer's LU
//! factorises the unsymmetric matrix).

use super::law::{LocalLaw, slip_factor};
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

/// The small-slope (linearised) terms of a node at reference abscissa `x` with current height
/// `y`, the contact of the small-strain model: the vertical gap `g = y - z(x - s)` at the
/// reference position, the force `lambda e_y` on the rubber (vertical), no curvature term.
/// `proj.n` holds the linearised normal `(-z', 1)` for the force sums: `F_z = sum lambda`,
/// `F_x = -sum lambda z'`, which is the road's work rate over `v` (the gaps of the contact nodes
/// stay closed while the road moves, `dg/dt = z' v`), so the friction from the forces and from
/// the dissipated energy agree in periodic steady state, as in the linear theory of the exact
/// solutions (PHYSICS.md section 7). `proj.t = (1, 0)`: a local friction law's traction is
/// horizontal, at the local pressure `lambda / h` ([`friction_terms`] with `kappa = 0`), as in
/// the steady small-strain solver (`steady`): the linear theory's friction, `F_x = sum (lambda
/// z' + T)`, `F_z = sum lambda`.
pub(crate) fn node_terms_linear(
    road: &Road,
    x: f64,
    y: f64,
    mu: f64,
    s: f64,
    e_ref: f64,
) -> NodeTerms {
    let (z, dz, _) = road.eval(x - s);
    let g = y - z;
    let lambda = e_ref * mu;
    let active = mu - g >= 0.0;
    let (rc, k_mu, k_mm) = if active {
        (e_ref * g, [0.0, e_ref], 0.0)
    } else {
        (e_ref * mu, [0.0, 0.0], e_ref)
    };
    NodeTerms {
        r: [0.0, -lambda],
        rc,
        k_uu: [[0.0; 2]; 2],
        k_um: [0.0, -e_ref],
        k_mu,
        k_mm,
        active,
        lambda,
        proj: Projection {
            g,
            n: [-dz, 1.0],
            t: [1.0, 0.0],
            kappa: 0.0,
        },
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
    if active.iter().all(|a| *a) {
        return period;
    }
    patches(xs, period, active, gaps)
        .iter()
        .map(|p| (p.right - p.left).max(0.0))
        .sum::<f64>()
        .min(period)
}

/// One contact patch: edges (unwrapped, m) and its active node indices `first..=last`
/// (unwrapped: node `k` is node `k mod n` shifted by `(k div n) L`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Patch {
    pub left: f64,
    pub right: f64,
    pub first: isize,
    pub last: isize,
}

/// The contact patches with edges placed as documented on [`contact_length`]. Empty when no
/// node is active; one patch spanning the period (edges half an element outside the end
/// nodes, `right - left = L`) when every node is.
pub(crate) fn patches(xs: &[f64], period: f64, active: &[bool], gaps: &[f64]) -> Vec<Patch> {
    let n = xs.len();
    // unwrapped position of node index k + m n
    let pos = |k: isize| -> f64 {
        let m = k.div_euclid(n as isize);
        let i = k.rem_euclid(n as isize) as usize;
        xs[i] + m as f64 * period
    };
    if active.iter().all(|a| *a) {
        let h = period / n as f64;
        return vec![Patch {
            left: pos(0) - 0.5 * h,
            right: pos(0) - 0.5 * h + period,
            first: 0,
            last: n as isize - 1,
        }];
    }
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
    let mut out = Vec::new();
    let mut k = start;
    let end = start + n as isize;
    while k < end {
        if act(k) {
            let first = k;
            while act(k) {
                k += 1;
            }
            let last = k - 1;
            out.push(Patch {
                left: pos(first - 1) + offset(first - 1, -1),
                right: pos(last + 1) - offset(last + 1, 1),
                first,
                last,
            });
        } else {
            k += 1;
        }
    }
    out
}

/// `integral over the contact zone of f(p(x)) dx` (m) for nodal values `values` (e.g. the local
/// pressure) of the bottom nodes: on each patch of [`patches`], `p(x)` is piecewise linear
/// through the active nodes that lie between the patch edges and falls linearly to 0 at the
/// edges (a patch narrower than its nodes: a triangle with the largest nodal value at its
/// middle). Simpson's rule on each linear piece. With `f = 1` it is [`contact_length`].
pub(crate) fn contact_integral(
    xs: &[f64],
    period: f64,
    active: &[bool],
    gaps: &[f64],
    values: &[f64],
    f: impl Fn(f64) -> f64,
) -> f64 {
    let n = xs.len() as isize;
    let pos = |k: isize| xs[k.rem_euclid(n) as usize] + k.div_euclid(n) as f64 * period;
    let val = |k: isize| values[k.rem_euclid(n) as usize];
    let all = active.iter().all(|a| *a);
    let mut total = 0.0;
    for p in patches(xs, period, active, gaps) {
        if p.right <= p.left {
            continue;
        }
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity((p.last - p.first + 3) as usize);
        if all {
            // periodic: close the loop through the first node
            pts.extend((p.first..=p.last + 1).map(|k| (pos(k), val(k))));
        } else {
            pts.push((p.left, 0.0));
            pts.extend(
                (p.first..=p.last)
                    .map(|k| (pos(k), val(k)))
                    .filter(|(x, _)| *x > p.left && *x < p.right),
            );
            if pts.len() == 1 {
                let vmax = (p.first..=p.last).map(val).fold(0.0f64, f64::max);
                pts.push((0.5 * (p.left + p.right), vmax));
            }
            pts.push((p.right, 0.0));
        }
        for w in pts.windows(2) {
            let ((x0, v0), (x1, v1)) = (w[0], w[1]);
            total += (x1 - x0) / 6.0 * (f(v0) + 4.0 * f(0.5 * (v0 + v1)) + f(v1));
        }
    }
    total
}

/// Residual and tangent contributions of the local friction law at one active contact node
/// (PHYSICS.md section 5; law in [`super::law`]).
///
/// Slip of the road relative to the rubber node over the step, along the road tangent:
/// `w = (s - s^n) t_x - (x - x^n) . t` (the road moves by `s - s^n` along `+x`). Local
/// pressure `p = lambda t_x / h`: the node's normal force over its tributary length along the
/// road, `h sqrt(1 + z'^2)` (`h` the node spacing). The tangential force on the rubber is
/// `T t` with `T = mu(p) lambda phi(w)`, `phi` the regularised sign [`slip_factor`] with
/// `eps = slip_regularisation * v * dt` (the regularisation of the slip rate `w / dt` below
/// `slip_regularisation * v`), so the traction opposes the rubber's slip and equals
/// `mu(p) p` in sliding. The force row gets `-T t`; its exact derivatives (unsymmetric) use
/// `dt/dx = c n t^T`, `dn/dx = -c t t^T`, `c = kappa / (1 - kappa g)`:
///
/// * `dp/dx = (lambda / h) c n_x t^T`, `dp/dmu = E_ref t_x / h`;
/// * `dw/dx = ((s - s^n) c n_x - 1 - c (x - x^n) . n) t^T`;
/// * `dT = lambda phi mu'(p) dp + mu lambda phi'(w) dw + E_ref mu phi dmu`;
/// * `d(-T t)/dx = -t dT/dx - T c n t^T`, `d(-T t)/dmu = -t dT/dmu`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FrictionTerms {
    /// Force-row residual `-T t` (N/m).
    pub r: [f64; 2],
    /// `d r / d x_node`.
    pub k_uu: [[f64; 2]; 2],
    /// `d r / d mu`.
    pub k_um: [f64; 2],
    /// Tangential force `T` (N/m), positive along the road tangent `t`.
    pub force: f64,
    /// Slip `w` over the step (m).
    pub slip: f64,
}

/// The friction terms of a node with terms `nt` at current position `x`, position `x_n` at the
/// start of the step, road advance `ds` over the step, regularisation `eps` (m of slip), node
/// spacing `h`, the law's `mu(p)` times `scale` (the onset ramp of the time-stepped solver, 1
/// once sliding is under way). Zero for an inactive node.
#[allow(clippy::too_many_arguments)]
pub(crate) fn friction_terms(
    law: &LocalLaw,
    scale: f64,
    nt: &NodeTerms,
    x: [f64; 2],
    x_n: [f64; 2],
    ds: f64,
    eps: f64,
    h: f64,
    e_ref: f64,
) -> FrictionTerms {
    if !nt.active {
        return FrictionTerms::default();
    }
    let p = &nt.proj;
    let (t, n) = (p.t, p.n);
    let lambda = nt.lambda;
    let c = p.kappa / (1.0 - p.kappa * p.g).max(0.1);
    let dxs = [x[0] - x_n[0], x[1] - x_n[1]];
    let w = ds * t[0] - (dxs[0] * t[0] + dxs[1] * t[1]);
    let (phi, dphi) = slip_factor(w, eps, law.slip_regularisation);
    let pr = lambda * t[0] / h;
    let (mu, dmu) = law.mu(pr);
    let (mu, dmu) = (scale * mu, scale * dmu);
    let force = mu * lambda * phi;
    let cw = ds * c * n[0] - 1.0 - c * (dxs[0] * n[0] + dxs[1] * n[1]);
    let ct = lambda * phi * dmu * (lambda / h) * c * n[0] + mu * lambda * dphi * cw;
    let dt_dmu = e_ref * mu * phi + lambda * phi * dmu * e_ref * t[0] / h;
    let mut k_uu = [[0.0; 2]; 2];
    for (a, row) in k_uu.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            *v = -(ct * t[a] + force * c * n[a]) * t[b];
        }
    }
    FrictionTerms {
        r: [-force * t[0], -force * t[1]],
        k_uu,
        k_um: [-t[0] * dt_dmu, -t[1] * dt_dmu],
        force,
        slip: w,
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::Profile;

    /// The force row of a frictional contact node, `-lambda n - T t`, at node position `x` and
    /// multiplier `m`.
    fn force(road: &Road, law: &LocalLaw, x: [f64; 2], m: f64, s: ProbeStep) -> [f64; 2] {
        let nt = node_terms(road, x[0], x[1], m, s.s, s.e_ref);
        let f = friction_terms(law, 0.7, &nt, x, s.x_n, s.ds, s.eps, s.h, s.e_ref);
        [nt.r[0] + f.r[0], nt.r[1] + f.r[1]]
    }

    #[derive(Clone, Copy)]
    struct ProbeStep {
        s: f64,
        x_n: [f64; 2],
        ds: f64,
        eps: f64,
        h: f64,
        e_ref: f64,
    }

    /// The friction terms' tangent (`d r / d x`, `d r / d mu`, with the normal terms') against
    /// central differences of the force row, on a curved road (a sinusoid of slope 0.6) with a
    /// pressure-dependent law, in sliding and in the regularised stick.
    #[test]
    fn friction_tangent_matches_differences() {
        let wavelength = 1.0e-3;
        let road = Road::new(&Profile::sinusoid(1.0e-4, wavelength, 256));
        let law = LocalLaw::new(vec![1.0e5, 1.0e7], vec![0.4, 0.15], vec![0.2, 0.9]).unwrap();
        let h = wavelength / 64.0;
        let e_ref = 1.0e6;
        for (x0, slip) in [
            (0.13e-3, 1.0),
            (0.41e-3, 1.0),
            (0.13e-3, 0.02),
            (0.77e-3, -0.05),
        ] {
            let s = 2.0e-5;
            let (z, _, _) = road.eval(x0 - s);
            // a node 1e-7 m inside the road, which moved by `ds (1 - slip)` over the step
            let ds = h;
            let eps = 0.1 * ds;
            let x = [x0, z - 1.0e-7];
            let step = ProbeStep {
                s,
                x_n: [x0 - ds * (1.0 - slip), z - 1.0e-7],
                ds,
                eps,
                h,
                e_ref,
            };
            // lambda = e_ref m = 15 N/m over h: p = 1 MPa, inside the table
            let m = 1.5e-5;
            let nt = node_terms(&road, x[0], x[1], m, s, e_ref);
            assert!(nt.active);
            let f = friction_terms(&law, 0.7, &nt, x, step.x_n, ds, eps, h, e_ref);
            assert!(f.force.abs() > 0.0);
            let hx = 1.0e-10;
            for b in 0..2 {
                let mut xp = x;
                let mut xm = x;
                xp[b] += hx;
                xm[b] -= hx;
                let (rp, rm) = (
                    force(&road, &law, xp, m, step),
                    force(&road, &law, xm, m, step),
                );
                for a in 0..2 {
                    let fd = (rp[a] - rm[a]) / (2.0 * hx);
                    let an = nt.k_uu[a][b] + f.k_uu[a][b];
                    assert!(
                        (fd - an).abs() <= 1e-5 * (fd.abs() + an.abs()) + 1e-3,
                        "x0 {x0} slip {slip}: d r{a} / d x{b}: analytic {an:.6e}, differences {fd:.6e}"
                    );
                }
            }
            let hm = 1.0e-13;
            let (rp, rm) = (
                force(&road, &law, x, m + hm, step),
                force(&road, &law, x, m - hm, step),
            );
            for a in 0..2 {
                let fd = (rp[a] - rm[a]) / (2.0 * hm);
                let an = nt.k_um[a] + f.k_um[a];
                assert!(
                    (fd - an).abs() <= 1e-5 * (fd.abs() + an.abs()) + 1e-3,
                    "x0 {x0} slip {slip}: d r{a} / d mu: analytic {an:.6e}, differences {fd:.6e}"
                );
            }
        }
    }
}
