//! Rubber constitutive update at a Gauss point, plane strain, both models (PHYSICS.md section 3).
//!
//! Stress components are 3D tensors with the out-of-plane `zz` component kept (plane strain:
//! `F_zz = 1`, `eps_zz = 0`). Internal state per point, 4 components each in the order
//! `(xx, yy, zz, xy)`: first the previous deviatoric driver, then one overstress per branch.
//!
//! Small strain (linear viscoelasticity, Prony series):
//!
//! `sigma = K theta_bar I + 2 G_eq e + sum_i q_i`, `e = dev eps` (3D deviator of the plane-strain
//! strain), `dq_i/dt + q_i / tau_i = 2 G_i de/dt`, integrated by the exponential recursion
//!
//! `q_i(n+1) = a_i q_i(n) + 2 G_i g_i (e(n+1) - e(n))`, `a_i = exp(-dt/tau_i)`,
//! `g_i = (1 - a_i) / (dt/tau_i)`,
//!
//! exact for strain piecewise linear in time, hence second-order accurate for smooth loading and
//! unconditionally stable for any `dt/tau_i`.
//!
//! Finite strain (Simo 1987 / Holzapfel 1996), total Lagrangian, second Piola-Kirchhoff stress
//!
//! `S = p J C^-1 + G_eq Siso + sum_i Q_i`, `Siso = J^(-2/3) (I - I1/3 C^-1)` (the isochoric
//! Neo-Hooke stress of `psi = G/2 (I1bar - 3)` per unit modulus), `p = K (theta_bar - 1)` from
//! `psi_vol = K/2 (J - 1)^2`, and `dQ_i/dt + Q_i/tau_i = G_i d/dt Siso`, integrated by the same
//! recursion `Q_i(n+1) = a_i Q_i(n) + G_i g_i (Siso(n+1) - Siso(n))`. In the small-strain limit
//! `Siso -> 2 e` and the two models coincide.
//!
//! `theta_bar` is the element's mean dilatation (Q1/P0): mean `tr eps` (small strain) or the
//! volume ratio `v_e / V_e` (finite strain), so the element does not lock at `K/G = 1e5`.
//!
//! Dissipation density (W/m^3): `D = sum_i |dev tau_i|^2 / (2 G_i tau_i)`, with `tau_i = q_i`
//! (small strain: the model's dissipation exactly; over a periodic steady state it equals the
//! friction work, which the tests check) or the push-forward `F Q_i F^T` (finite strain: exact
//! only in the small-strain limit, +4.7 % over a cycle of simple shear of amplitude 0.3, +13 %
//! at 0.5; the test below). The finite-strain time-stepped solver therefore takes its energy
//! check from the branches' stress power `sum_i Q_i : dE/dt` (`transient::observe::BulkState`)
//! and uses this rate only for the instantaneous dissipation drawn in the block view.

use super::dual::Scalar;
use super::numerics::Model;
use crate::material::Material;

/// Components per stored tensor.
pub(crate) const NC: usize = 4;

/// One Maxwell branch with its step factors for the current time step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BranchStep {
    pub g: f64,
    pub tau: f64,
    pub a: f64,
    pub gamma: f64,
}

/// The material with the step factors of one time step `dt`.
#[derive(Debug, Clone)]
pub(crate) struct MatStep {
    pub model: Model,
    pub g_eq: f64,
    pub k: f64,
    pub branches: Vec<BranchStep>,
}

impl MatStep {
    /// Step factors for `dt` (s); `dt = inf` gives the fully relaxed response. Branches with a
    /// zero modulus are dropped.
    pub fn new(model: Model, material: &Material, dt: f64) -> MatStep {
        let branches = material
            .branches
            .iter()
            .filter(|b| b.shear_modulus > 0.0)
            .map(|b| BranchStep {
                g: b.shear_modulus,
                tau: b.relaxation_time,
                a: 0.0,
                gamma: 0.0,
            })
            .collect();
        MatStep {
            model,
            g_eq: material.shear_modulus,
            k: material.bulk_modulus,
            branches,
        }
        .with_dt(dt)
    }

    /// Stored values per Gauss point.
    pub fn nstate(&self) -> usize {
        NC * (1 + self.branches.len())
    }

    /// The same material with the step factors of another `dt`.
    pub fn with_dt(&self, dt: f64) -> MatStep {
        let mut m = self.clone();
        for b in &mut m.branches {
            let xi = dt / b.tau;
            let (a, gamma) = if xi < 1e-6 {
                (1.0 - xi, 1.0 - 0.5 * xi)
            } else if xi.is_finite() {
                ((-xi).exp(), -(-xi).exp_m1() / xi)
            } else {
                (0.0, 0.0)
            };
            b.a = a;
            b.gamma = gamma;
        }
        m
    }
}

/// The branch sum of one Gauss point for the current step: the overstress total
/// `sum_i Q_i(n+1) = (sum_i f G_i g_i) (D(n+1) - D(n)) + sum_i a_i Q_i(n)` is linear in the new
/// driver `D(n+1)` (`D = Siso` with `f = 1`, or `D = e` with `f = 2`), so the stress and its
/// tangent need only `C = sum_i f G_i g_i` and the history sum `sum_i a_i Q_i(n)` (per
/// component `(xx, yy, zz, xy)`), not every branch: the cost of the Newton assembly does not grow
/// with the number of branches. The branches themselves are updated once per converged step
/// ([`update_branches`]).
#[inline]
fn branch_sums(m: &MatStep, hist: &[f64], f: f64) -> (f64, [f64; NC]) {
    let mut c = 0.0;
    let mut q = [0.0; NC];
    for (bi, b) in m.branches.iter().enumerate() {
        let off = NC * (1 + bi);
        c += f * b.g * b.gamma;
        for k in 0..NC {
            q[k] += b.a * hist[off + k];
        }
    }
    (c, q)
}

/// The exponential update of every branch to the new driver `d` (see [`branch_sums`]), into
/// `new` (the driver first, then one overstress per branch).
fn update_branches(m: &MatStep, hist: &[f64], d: &[f64; NC], f: f64, new: &mut [f64]) {
    for (bi, b) in m.branches.iter().enumerate() {
        let off = NC * (1 + bi);
        let c = f * b.g * b.gamma;
        for k in 0..NC {
            new[off + k] = (d[k] - hist[k]) * c + b.a * hist[off + k];
        }
    }
    new[..NC].copy_from_slice(d);
}

/// Mean-dilatation measure of one Gauss point: `tr eps` (small) or `J = det F` (finite).
#[inline]
pub(crate) fn dilatation<S: Scalar>(model: Model, h: &[[S; 2]; 2]) -> S {
    match model {
        Model::SmallStrain => h[0][0] + h[1][1],
        Model::FiniteStrain => (h[0][0] + 1.0) * (h[1][1] + 1.0) - h[0][1] * h[1][0],
    }
}

/// In-plane first Piola-Kirchhoff stress `P` (small strain: Cauchy stress) at a Gauss point with
/// displacement gradient `h`, element mean dilatation `theta`, previous state `hist`. Writes the
/// new state into `new` when given.
pub(crate) fn stress<S: Scalar>(
    m: &MatStep,
    h: &[[S; 2]; 2],
    theta: S,
    hist: &[f64],
    new: Option<&mut [f64]>,
) -> [[S; 2]; 2] {
    match m.model {
        Model::SmallStrain => {
            let exy = (h[0][1] + h[1][0]) * 0.5;
            let tr = h[0][0] + h[1][1];
            let e = [h[0][0] - tr / 3.0, h[1][1] - tr / 3.0, -tr / 3.0, exy];
            let mut dev = [
                e[0] * (2.0 * m.g_eq),
                e[1] * (2.0 * m.g_eq),
                e[3] * (2.0 * m.g_eq),
            ];
            let (csum, qsum) = branch_sums(m, hist, 2.0);
            for (k, slot) in [(0usize, 0usize), (1, 1), (3, 2)] {
                dev[slot] = dev[slot] + (e[k] - hist[k]) * csum + qsum[k];
            }
            if let Some(n) = new {
                let er = [e[0].re(), e[1].re(), e[2].re(), e[3].re()];
                update_branches(m, hist, &er, 2.0, n);
            }
            let p = theta * m.k;
            [[dev[0] + p, dev[2]], [dev[2], dev[1] + p]]
        }
        Model::FiniteStrain => {
            let f = [[h[0][0] + 1.0, h[0][1]], [h[1][0], h[1][1] + 1.0]];
            let j = f[0][0] * f[1][1] - f[0][1] * f[1][0];
            let c00 = f[0][0] * f[0][0] + f[1][0] * f[1][0];
            let c11 = f[0][1] * f[0][1] + f[1][1] * f[1][1];
            let c01 = f[0][0] * f[0][1] + f[1][0] * f[1][1];
            let i1 = c00 + c11 + 1.0;
            let j2 = j * j;
            let ci = [c11 / j2, c00 / j2, -c01 / j2];
            let j23 = j.powf(-2.0 / 3.0);
            let i13 = i1 / 3.0;
            // Siso per unit modulus, (xx, yy, zz, xy).
            let su = [
                j23 * (-(i13 * ci[0]) + 1.0),
                j23 * (-(i13 * ci[1]) + 1.0),
                j23 * (-i13 + 1.0),
                -(j23 * i13 * ci[2]),
            ];
            let mut s = [su[0] * m.g_eq, su[1] * m.g_eq, su[3] * m.g_eq];
            let (csum, qsum) = branch_sums(m, hist, 1.0);
            for (k, slot) in [(0usize, 0usize), (1, 1), (3, 2)] {
                s[slot] = s[slot] + (su[k] - hist[k]) * csum + qsum[k];
            }
            if let Some(n) = new {
                let sr = [su[0].re(), su[1].re(), su[2].re(), su[3].re()];
                update_branches(m, hist, &sr, 1.0, n);
            }
            let pj = (theta - 1.0) * m.k * j;
            let s00 = s[0] + pj * ci[0];
            let s11 = s[1] + pj * ci[1];
            let s01 = s[2] + pj * ci[2];
            [
                [f[0][0] * s00 + f[0][1] * s01, f[0][0] * s01 + f[0][1] * s11],
                [f[1][0] * s00 + f[1][1] * s01, f[1][0] * s01 + f[1][1] * s11],
            ]
        }
    }
}

/// Dissipation density (W/m^3 of reference volume) of a committed state at displacement
/// gradient `h`.
pub(crate) fn dissipation(m: &MatStep, h: &[[f64; 2]; 2], state: &[f64]) -> f64 {
    let mut d = 0.0;
    for (bi, b) in m.branches.iter().enumerate() {
        let q = &state[NC * (1 + bi)..NC * (2 + bi)];
        let t = match m.model {
            Model::SmallStrain => [q[0], q[1], q[2], q[3]],
            Model::FiniteStrain => {
                let f = [[h[0][0] + 1.0, h[0][1]], [h[1][0], h[1][1] + 1.0]];
                // F Q F^T, in-plane.
                let fq = [
                    [
                        f[0][0] * q[0] + f[0][1] * q[3],
                        f[0][0] * q[3] + f[0][1] * q[1],
                    ],
                    [
                        f[1][0] * q[0] + f[1][1] * q[3],
                        f[1][0] * q[3] + f[1][1] * q[1],
                    ],
                ];
                let t00 = fq[0][0] * f[0][0] + fq[0][1] * f[0][1];
                let t11 = fq[1][0] * f[1][0] + fq[1][1] * f[1][1];
                let t01 = fq[0][0] * f[1][0] + fq[0][1] * f[1][1];
                [t00, t11, q[2], t01]
            }
        };
        let tr = (t[0] + t[1] + t[2]) / 3.0;
        let n2 =
            (t[0] - tr).powi(2) + (t[1] - tr).powi(2) + (t[2] - tr).powi(2) + 2.0 * t[3] * t[3];
        d += n2 / (2.0 * b.g * b.tau);
    }
    d
}

/// A single material point driven by a homogeneous displacement gradient: the constitutive law
/// on its own, for relaxation tests and material views. Its mean dilatation is its own.
#[derive(Debug, Clone)]
pub struct MaterialPoint {
    material: Material,
    model: Model,
    state: Vec<f64>,
    time: f64,
}

impl MaterialPoint {
    /// A virgin point (stress free, no history) of `material` at its reference temperature.
    pub fn new(material: &Material, model: Model) -> MaterialPoint {
        let m = MatStep::new(model, material, 1.0);
        MaterialPoint {
            material: material.clone(),
            model,
            state: vec![0.0; m.nstate()],
            time: 0.0,
        }
    }

    /// Time since the start (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Advances by `dt` (s) to the in-plane displacement gradient `grad_u[i][j] = du_i/dX_j`
    /// (plane strain) and returns the Cauchy stress `[sigma_xx, sigma_yy, sigma_xy]` (Pa).
    pub fn step(&mut self, grad_u: [[f64; 2]; 2], dt: f64) -> [f64; 3] {
        let m = MatStep::new(self.model, &self.material, dt);
        let theta = dilatation(self.model, &grad_u);
        let mut new = vec![0.0; m.nstate()];
        let p = stress(&m, &grad_u, theta, &self.state, Some(&mut new));
        self.state = new;
        self.time += dt;
        match self.model {
            Model::SmallStrain => [p[0][0], p[1][1], p[0][1]],
            Model::FiniteStrain => {
                let f = [
                    [grad_u[0][0] + 1.0, grad_u[0][1]],
                    [grad_u[1][0], grad_u[1][1] + 1.0],
                ];
                let j = f[0][0] * f[1][1] - f[0][1] * f[1][0];
                // sigma = P F^T / J
                let s00 = (p[0][0] * f[0][0] + p[0][1] * f[0][1]) / j;
                let s11 = (p[1][0] * f[1][0] + p[1][1] * f[1][1]) / j;
                let s01 = (p[0][0] * f[1][0] + p[0][1] * f[1][1]) / j;
                [s00, s11, s01]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Branch, Material, Wlf};

    /// Why the finite-strain time-stepped solver takes the branches' stress power, not
    /// [`dissipation`], for its energy check: over a cycle of simple shear `gamma0 sin(w t)`
    /// (SLS, `w tau = 1`, 6 cycles of 4000 steps to the periodic state) the push-forward rate
    /// meets the work the branches absorb, `oint Q : dE`, only in the small-strain limit. Measured:
    /// ratio 1.00005, 1.0052, 1.047, 1.134, 1.59 at `gamma0` 0.01, 0.1, 0.3, 0.5, 1; with the
    /// small-strain model 1.000000 at every amplitude.
    #[test]
    fn push_forward_dissipation_is_exact_only_at_small_strain() {
        let m = Material {
            name: "sls".into(),
            shear_modulus: 1.0e6,
            bulk_modulus: 2.0e9,
            branches: vec![Branch {
                shear_modulus: 9.0e6,
                relaxation_time: 1.0e-3,
            }],
            wlf: Wlf::default(),
            adhesion: None,
        };
        let ratio = |model: Model, g0: f64| {
            let mut pt = MaterialPoint::new(&m, model);
            let w = 1.0 / 1.0e-3;
            let n = 4000;
            let dt = 2.0 * std::f64::consts::PI / w / n as f64;
            let ms = MatStep::new(model, &m, dt);
            let (mut work, mut diss) = (0.0, 0.0);
            let (mut e_prev, mut q_prev, mut d_prev) = ([0.0; 3], [0.0; 3], 0.0);
            for cycle in 0..6 {
                (work, diss) = (0.0, 0.0);
                for k in 1..=n {
                    let g = g0 * (w * (cycle * n + k) as f64 * dt).sin();
                    let h = [[0.0, g], [0.0, 0.0]];
                    pt.step(h, dt);
                    let st = &pt.state;
                    let q = [st[NC], st[NC + 1], st[NC + 3]];
                    // Green-Lagrange strain of simple shear (`xx, yy, 2 xy`), or the small one
                    let e = match model {
                        Model::FiniteStrain => [0.0, 0.5 * g * g, g],
                        Model::SmallStrain => [0.0, 0.0, g],
                    };
                    let d = dissipation(&ms, &h, st);
                    work += (0..3)
                        .map(|c| 0.5 * (q[c] + q_prev[c]) * (e[c] - e_prev[c]))
                        .sum::<f64>();
                    diss += 0.5 * (d + d_prev) * dt;
                    (e_prev, q_prev, d_prev) = (e, q, d);
                }
            }
            diss / work
        };
        for g0 in [0.01, 0.3, 1.0] {
            let r = ratio(Model::SmallStrain, g0);
            assert!((r - 1.0).abs() < 1e-5, "small strain, gamma0 {g0}: {r}");
        }
        let r = ratio(Model::FiniteStrain, 0.01);
        assert!((r - 1.0).abs() < 2e-4, "finite strain, gamma0 0.01: {r}");
        let r = ratio(Model::FiniteStrain, 0.3);
        assert!(r > 1.03, "finite strain, gamma0 0.3: {r}");
    }
}
