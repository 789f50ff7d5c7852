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

    /// Displacement gradients at the four Gauss points.
    #[inline]
    pub fn grads<S: Scalar>(&self, u: &[S; 8]) -> [[[S; 2]; 2]; 4] {
        [
            self.grad(0, u),
            self.grad(1, u),
            self.grad(2, u),
            self.grad(3, u),
        ]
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
    new: Option<&mut [f64]>,
) -> [S; 8] {
    residual_with(geo, m, u, hist, new, None)
}

/// [`residual`], optionally with the element pressure's value taken from `pressure` (Pa) instead
/// of `K (theta_bar - 1)`, its derivative kept (`K d theta_bar`): the tangent of the two-field
/// (u, p) Newton with the element pressure condensed out (see [`residual_tangent_mixed`]).
fn residual_with<S: Scalar>(
    geo: &Geo,
    m: &MatStep,
    u: &[S; 8],
    hist: &[f64],
    mut new: Option<&mut [f64]>,
    pressure: Option<f64>,
) -> [S; 8] {
    let ns = m.nstate();
    let hs = geo.grads(u);
    let mut theta = S::cst(0.0);
    for (h, w) in hs.iter().zip(geo.w) {
        theta = theta + dilatation(m.model, h) * w;
    }
    theta = theta / geo.vol;
    if let Some(p) = pressure {
        // value 1 + p/K (finite strain: the pressure is K (theta - 1)), derivative unchanged
        theta = theta - S::cst(theta.re()) + S::cst(1.0 + p / m.k);
    }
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
    assemble_tangent(geo, m, u, hist, None)
}

/// Internal force (with the displacement pressure `K (theta_bar - 1)`) and the tangent of the
/// mixed Newton (finite strain): the element pressure is an unknown of its own, condensed out, with
/// its Newton iterate `pressure` (Pa). The condensed tangent differs from the displacement one only
/// in the geometric volumetric term, `p D^2 theta_bar` with the pressure iterate instead of
/// `K (theta_bar - 1)`: at a trial state with a volume error `d` the latter is `K d`, `K/G` times
/// any physical stress for a nearly incompressible rubber, and Newton's basin shrinks like `G/K`.
/// The right-hand side of the condensed system is the displacement residual itself (the residual
/// is linear in the pressure). At convergence both Newtons have the same solution.
pub(crate) fn residual_tangent_mixed(
    geo: &Geo,
    m: &MatStep,
    u: &[f64; 8],
    hist: &[f64],
    pressure: f64,
) -> ([f64; 8], [[f64; 8]; 8]) {
    assemble_tangent(geo, m, u, hist, Some(pressure))
}

/// The force and tangent of [`residual_tangent`] (`pressure = None`) or
/// [`residual_tangent_mixed`], by the chain rule through the Gauss points instead of dual numbers
/// over the element's 8 dofs: at each Gauss point `g` the stress `P(H_g, theta_bar)` is evaluated
/// with [`Dual`]`<5>` seeded on the four components of `H_g` and on `theta_bar` (5 derivatives
/// instead of 8, and the displacement gradients and the force sum stay in `f64`), then
///
/// `K[ai][bj] = sum_g w_g sum_k dN_a/dX_k (sum_l dP_ik/dH_jl dN_b/dX_l + dP_ik/dtheta T_bj)`,
/// `T_bj = d theta_bar / d u_bj = (1/V_e) sum_g w_g sum_l d(dil)/dH_jl dN_b/dX_l`,
///
/// with `d(dil)/dH = I` (small strain) or `cof F` (finite strain, `dil = J`). The same tangent as
/// the 8-dof dual evaluation of [`residual_with`] up to round-off (unit test below). With a
/// `pressure`, `theta_bar`'s value in the tangent is `1 + p/K` (its derivative unchanged) and the
/// force is evaluated at the displacement `theta_bar`.
fn assemble_tangent(
    geo: &Geo,
    m: &MatStep,
    u: &[f64; 8],
    hist: &[f64],
    pressure: Option<f64>,
) -> ([f64; 8], [[f64; 8]; 8]) {
    let ns = m.nstate();
    let hs = geo.grads(u);
    let mut theta = 0.0;
    let mut tb = [0.0; 8];
    for (g, h) in hs.iter().enumerate() {
        theta += dilatation(m.model, h) * geo.w[g];
        // ddil[j][l] = d dil / d H_jl
        let ddil = match m.model {
            Model::SmallStrain => [[1.0, 0.0], [0.0, 1.0]],
            Model::FiniteStrain => [[1.0 + h[1][1], -h[1][0]], [-h[0][1], 1.0 + h[0][0]]],
        };
        let wv = geo.w[g] / geo.vol;
        for b in 0..4 {
            let d = geo.dn[g][b];
            for j in 0..2 {
                tb[2 * b + j] += (ddil[j][0] * d[0] + ddil[j][1] * d[1]) * wv;
            }
        }
    }
    theta /= geo.vol;
    let theta_t = match pressure {
        Some(p) => 1.0 + p / m.k,
        None => theta,
    };
    let mut f = [0.0; 8];
    let mut k = [[0.0; 8]; 8];
    for (g, h) in hs.iter().enumerate() {
        let gh = &hist[g * ns..(g + 1) * ns];
        let hd = [
            [Dual::<5>::var(h[0][0], 0), Dual::var(h[0][1], 1)],
            [Dual::var(h[1][0], 2), Dual::var(h[1][1], 3)],
        ];
        let pd = stress(m, &hd, Dual::var(theta_t, 4), gh, None);
        let p = if pressure.is_some() {
            stress(m, h, theta, gh, None)
        } else {
            [[pd[0][0].v, pd[0][1].v], [pd[1][0].v, pd[1][1].v]]
        };
        let w = geo.w[g];
        let dn = &geo.dn[g];
        // gk[i][k][bj] = d P_ik / d u_bj
        let mut gk = [[[0.0; 8]; 2]; 2];
        for i in 0..2 {
            for kk in 0..2 {
                let dp = &pd[i][kk].d;
                let row = &mut gk[i][kk];
                for b in 0..4 {
                    let d = dn[b];
                    for j in 0..2 {
                        row[2 * b + j] =
                            dp[2 * j] * d[0] + dp[2 * j + 1] * d[1] + dp[4] * tb[2 * b + j];
                    }
                }
            }
        }
        for a in 0..4 {
            let d = dn[a];
            for i in 0..2 {
                f[2 * a + i] += (p[i][0] * d[0] + p[i][1] * d[1]) * w;
                let (r0, r1) = (&gk[i][0], &gk[i][1]);
                let krow = &mut k[2 * a + i];
                for c in 0..8 {
                    krow[c] += (d[0] * r0[c] + d[1] * r1[c]) * w;
                }
            }
        }
    }
    (f, k)
}

/// Mean dilatation `theta_bar = v_e / V_e` (finite strain) of an element at displacements `u`,
/// and the mean of `det grad(du)` over the element (`J` is quadratic in 2D:
/// `theta_bar(u + du) = theta_bar(u) + D theta_bar(u) du + mean det grad(du)`).
pub(crate) fn mean_dilatation(geo: &Geo, u: &[f64; 8], du: Option<&[f64; 8]>) -> (f64, f64) {
    let mut t = 0.0;
    let mut d = 0.0;
    for g in 0..4 {
        let h = geo.grad(g, u);
        t += ((h[0][0] + 1.0) * (h[1][1] + 1.0) - h[0][1] * h[1][0]) * geo.w[g];
        if let Some(du) = du {
            let q = geo.grad(g, du);
            d += (q[0][0] * q[1][1] - q[0][1] * q[1][0]) * geo.w[g];
        }
    }
    (t / geo.vol, d / geo.vol)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Branch;

    /// The reference: the 8-dof dual evaluation of the element residual.
    fn dual8(
        geo: &Geo,
        m: &MatStep,
        u: &[f64; 8],
        hist: &[f64],
        pressure: Option<f64>,
    ) -> ([f64; 8], [[f64; 8]; 8]) {
        let mut ud = [Dual::<8>::cst(0.0); 8];
        for (i, v) in u.iter().enumerate() {
            ud[i] = Dual::var(*v, i);
        }
        let fd = residual_with(geo, m, &ud, hist, None, pressure);
        let f = residual(geo, m, u, hist, None);
        let mut k = [[0.0; 8]; 8];
        for a in 0..8 {
            k[a] = fd[a].d;
        }
        (f, k)
    }

    #[test]
    fn gauss_point_chain_rule_tangent_equals_dual8() {
        let mut material = crate::material::presets::preset("filled_sbr").expect("preset");
        material.branches.push(Branch {
            shear_modulus: 2e5,
            relaxation_time: 1e-3,
        });
        let coords = [
            [0.0, 0.0],
            [1.1e-3, 0.1e-3],
            [1.2e-3, 0.9e-3],
            [-0.1e-3, 1.0e-3],
        ];
        let geo = Geo::new(&coords).expect("valid quad");
        let u = [1e-5, -2e-5, 3e-5, 1e-5, -4e-5, 6e-5, 2e-5, -1e-5];
        for model in [Model::SmallStrain, Model::FiniteStrain] {
            let m = MatStep::new(model, &material, 1e-4);
            let hist: Vec<f64> = (0..4 * m.nstate())
                .map(|i| 1e-2 * ((i as f64) * 0.7).sin())
                .collect();
            for pressure in [None, Some(3e5)] {
                let (f0, k0) = dual8(&geo, &m, &u, &hist, pressure);
                let (f1, k1) = assemble_tangent(&geo, &m, &u, &hist, pressure);
                let fs = f0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let ks = k0.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
                for a in 0..8 {
                    assert!((f0[a] - f1[a]).abs() <= 1e-12 * fs, "{model:?} f[{a}]");
                    for b in 0..8 {
                        assert!(
                            (k0[a][b] - k1[a][b]).abs() <= 1e-11 * ks,
                            "{model:?} {pressure:?} k[{a}][{b}]: {} vs {}",
                            k0[a][b],
                            k1[a][b]
                        );
                    }
                }
            }
        }
    }
}
