//! The bilinear quadrilateral with mean dilatation (Q1/P0), plane strain.
//!
//! Internal force of element `e` (total Lagrangian, `2x2` Gauss quadrature):
//!
//! `f_a = sum_g P(H_g, theta_bar_e) . grad N_a(X_g) w_g det J_g`,
//!
//! with `theta_bar_e` the element mean of the Gauss-point dilatation (`tr eps` or `J`), which
//! carries the whole pressure `K (theta_bar - theta_0)`: the Q1/P0 three-field element of Simo,
//! Taylor and Pister (1985) with the element pressure eliminated. It passes the patch test and
//! does not lock as `K/G -> inf`. The tangent is exact, from [`Dual`] numbers.

use super::constitutive::{MatStep, dilatation, dissipation, stress};
use super::dual::{Dual, Scalar};
use super::numerics::Model;
use crate::material::Material;

/// 2x2 Gauss points in the parent square, counter-clockwise node order
/// `(-1,-1), (1,-1), (1,1), (-1,1)`.
const GP: f64 = 0.577_350_269_189_625_8;
const GAUSS: [[f64; 2]; 4] = [[-GP, -GP], [GP, -GP], [GP, GP], [-GP, GP]];
const CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// Reference geometry of one element: shape-function gradients and weights at the Gauss points.
#[derive(Debug, Clone)]
pub(crate) struct Geo {
    /// `dn[g][a] = grad_X N_a` at Gauss point `g`.
    pub dn: [[[f64; 2]; 4]; 4],
    /// `w[g] = weight * det J` (m^2).
    pub w: [f64; 4],
    /// Reference area (m^2).
    pub vol: f64,
}

impl Geo {
    /// Geometry of the quad with corner coordinates `x` (counter-clockwise). `None` when the
    /// element is inverted or degenerate.
    pub fn new(x: &[[f64; 2]; 4]) -> Option<Geo> {
        let mut dn = [[[0.0; 2]; 4]; 4];
        let mut w = [0.0; 4];
        for (g, xi) in GAUSS.iter().enumerate() {
            let mut dxi = [[0.0; 2]; 4];
            for (a, c) in CORNERS.iter().enumerate() {
                dxi[a] = [
                    0.25 * c[0] * (1.0 + c[1] * xi[1]),
                    0.25 * c[1] * (1.0 + c[0] * xi[0]),
                ];
            }
            // jac[i][j] = dX_i / dxi_j
            let mut jac = [[0.0; 2]; 2];
            for a in 0..4 {
                for i in 0..2 {
                    for j in 0..2 {
                        jac[i][j] += x[a][i] * dxi[a][j];
                    }
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            if det.is_nan() || det <= 0.0 || !det.is_finite() {
                return None;
            }
            let inv = [
                [jac[1][1] / det, -jac[0][1] / det],
                [-jac[1][0] / det, jac[0][0] / det],
            ];
            for a in 0..4 {
                // grad_X N = J^-T grad_xi N
                dn[g][a] = [
                    dxi[a][0] * inv[0][0] + dxi[a][1] * inv[1][0],
                    dxi[a][0] * inv[0][1] + dxi[a][1] * inv[1][1],
                ];
            }
            w[g] = det;
        }
        let vol = w.iter().sum();
        Some(Geo { dn, w, vol })
    }

    /// Displacement gradient `H[i][j] = du_i / dX_j` at Gauss point `g`.
    #[inline]
    pub fn grad<S: Scalar>(&self, g: usize, u: &[S; 8]) -> [[S; 2]; 2] {
        let mut h = [[S::cst(0.0); 2]; 2];
        for a in 0..4 {
            let d = self.dn[g][a];
            for i in 0..2 {
                h[i][0] = h[i][0] + u[2 * a + i] * d[0];
                h[i][1] = h[i][1] + u[2 * a + i] * d[1];
            }
        }
        h
    }
}

/// Internal force of one element; history `hist` holds `4 * m.nstate()` values (Gauss point
/// major). The new state goes to `new` when given.
pub(crate) fn residual<S: Scalar>(
    geo: &Geo,
    m: &MatStep,
    u: &[S; 8],
    hist: &[f64],
    mut new: Option<&mut [f64]>,
) -> [S; 8] {
    let ns = m.nstate();
    let hs = [
        geo.grad(0, u),
        geo.grad(1, u),
        geo.grad(2, u),
        geo.grad(3, u),
    ];
    let mut theta = S::cst(0.0);
    for (h, w) in hs.iter().zip(geo.w) {
        theta = theta + dilatation(m.model, h) * w;
    }
    theta = theta / geo.vol;
    let mut f = [S::cst(0.0); 8];
    for g in 0..4 {
        let out = new.as_deref_mut().map(|n| &mut n[g * ns..(g + 1) * ns]);
        let p = stress(m, &hs[g], theta, &hist[g * ns..(g + 1) * ns], out);
        for a in 0..4 {
            let d = geo.dn[g][a];
            for i in 0..2 {
                f[2 * a + i] = f[2 * a + i] + (p[i][0] * d[0] + p[i][1] * d[1]) * geo.w[g];
            }
        }
    }
    f
}

/// Internal force and exact tangent `K[a][b] = d f_a / d u_b`.
pub(crate) fn residual_tangent(
    geo: &Geo,
    m: &MatStep,
    u: &[f64; 8],
    hist: &[f64],
) -> ([f64; 8], [[f64; 8]; 8]) {
    let mut ud = [Dual::<8>::cst(0.0); 8];
    for (i, v) in u.iter().enumerate() {
        ud[i] = Dual::var(*v, i);
    }
    let fd = residual(geo, m, &ud, hist, None);
    let mut f = [0.0; 8];
    let mut k = [[0.0; 8]; 8];
    for a in 0..8 {
        f[a] = fd[a].v;
        k[a] = fd[a].d;
    }
    (f, k)
}

/// Dissipation of a committed element state (W per m of thickness).
pub(crate) fn element_dissipation(geo: &Geo, m: &MatStep, u: &[f64; 8], state: &[f64]) -> f64 {
    let ns = m.nstate();
    (0..4)
        .map(|g| dissipation(m, &geo.grad(g, u), &state[g * ns..(g + 1) * ns]) * geo.w[g])
        .sum()
}

/// Internal force and exact tangent of a single virgin element (no history) with corners `coords`
/// (counter-clockwise, m) and nodal displacements `u = [ux0, uy0, ux1, ...]` (m), after a time
/// step `dt` (s) from the undeformed state: `dt = f64::INFINITY` gives the relaxed (equilibrium)
/// response, `dt -> 0` the glassy one. For patch and locking tests. `None` for an inverted
/// element.
pub fn element_force_tangent(
    coords: &[[f64; 2]; 4],
    u: &[f64; 8],
    material: &Material,
    model: Model,
    dt: f64,
) -> Option<([f64; 8], [[f64; 8]; 8])> {
    let geo = Geo::new(coords)?;
    let m = MatStep::new(model, material, dt);
    let hist = vec![0.0; 4 * m.nstate()];
    Some(residual_tangent(&geo, &m, u, &hist))
}
