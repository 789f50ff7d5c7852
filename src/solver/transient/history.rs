//! The travelling-wave start of the Maxwell branches' history (see
//! [`Solver::travelling_wave_history`]).

use super::*;

impl Solver<'_> {
    /// Travelling-wave start of the branch history (`v` the sliding velocity).
    ///
    /// In periodic steady sliding every field is a wave travelling with the road:
    /// `f(X, t) = F(X - v t)` in reference coordinates (the mesh is uniform along `x` and the
    /// top is held), so the past of a material point is the present of the points downstream:
    /// `f(X, t - m dt) = f(X + m h, t)` with `dt = h / v`. The overstress of branch `i` at
    /// element `e` of a row (same Gauss point in every element) is then the periodic solution of
    /// the exponential recursion along the row,
    ///
    /// `Q_e = a Q_(e+1) + c (D_e - D_(e+1))`, `a = exp(-dt/tau_i)`, `c = f G_i g_i`
    ///
    /// (indices modulo `nx`; `D` the driver `Siso` or `e`), i.e. the discrete form of
    /// `Q = G_i (i k v tau_i) / (1 + i k v tau_i) D` per Fourier mode. With the general solution
    /// `Q_e = Y_e + a^(nx - e) X` (`Y` from `Y_nx = 0`), periodicity is equivalent to a zero row
    /// mean (`(1 - a) sum Q = a (X - Q_0)`, summing the recursion), which fixes
    /// `X = -sum Y / sum a^(nx - e)`: well conditioned also for `tau_i >> nx dt`, where the
    /// branch is a spring about the period mean of its driver.
    ///
    /// Applied to the state at the end of the hold, it replaces the slow transient of the
    /// branches with `tau_i >>` one period (which otherwise decays only like `exp(-t/tau_i)`:
    /// thousands of periods for the long branches of a filled compound) by the steady state of
    /// the current driver pattern. In full contact the surface displacement is the road's, the
    /// pattern is nearly material-independent and the start is nearly the steady state; in partial
    /// contact the remaining transient is the change of the pattern itself.
    pub(super) fn travelling_wave_history(&mut self, v: f64) {
        let nx = self.mesh.nx;
        let ns = self.base.nstate();
        let hn = 4 * ns;
        let f = match self.base.model {
            crate::solver::numerics::Model::SmallStrain => 2.0,
            crate::solver::numerics::Model::FiniteStrain => 1.0,
        };
        let m = self.base.with_dt(self.mesh.h() / v);
        let mut d = vec![0.0; nx];
        let mut y = vec![0.0; nx];
        for j in 0..self.mesh.ny {
            for g in 0..4 {
                for (bi, b) in m.branches.iter().enumerate() {
                    let c = f * b.g * b.gamma;
                    // sum_{e} a^(nx - e), e = 0..nx-1
                    let mut wsum = 0.0;
                    let mut p = 1.0;
                    for _ in 0..nx {
                        p *= b.a;
                        wsum += p;
                    }
                    for k in 0..NC_STATE {
                        let idx = |e: usize| (j * nx + e) * hn + g * ns;
                        for (e, de) in d.iter_mut().enumerate() {
                            *de = self.hist[idx(e) + k];
                        }
                        let mut q = 0.0;
                        let mut ysum = 0.0;
                        for e in (0..nx).rev() {
                            let dn = d[(e + 1) % nx];
                            q = b.a * q + c * (d[e] - dn);
                            y[e] = q;
                            ysum += q;
                        }
                        let x = if wsum > 0.0 { -ysum / wsum } else { 0.0 };
                        let mut w = 1.0;
                        for e in (0..nx).rev() {
                            w *= b.a;
                            self.hist[idx(e) + NC_STATE * (1 + bi) + k] = y[e] + w * x;
                        }
                    }
                }
            }
        }
    }
}

/// The state before a travelling-wave start ([`Solver::wave_snapshot`]): branch history,
/// solution, committed active set, time and sliding distance.
pub(super) struct WaveSnapshot {
    hist: Vec<f64>,
    x: Vec<f64>,
    active: Option<Vec<bool>>,
    time: f64,
    s: f64,
}

impl Solver<'_> {
    /// The state to go back to if the first step after a travelling-wave start fails.
    pub(super) fn wave_snapshot(&self) -> WaveSnapshot {
        WaveSnapshot {
            hist: self.hist.clone(),
            x: self.x.clone(),
            active: self.committed_active.clone(),
            time: self.time,
            s: self.s,
        }
    }

    /// Back to the time-integrated state `snap` (the travelling-wave start failed): the
    /// frictional state follows the solution, and the factorisation is dropped.
    pub(super) fn restore(&mut self, snap: WaveSnapshot) {
        self.hist = snap.hist;
        self.x = snap.x;
        self.committed_active = snap.active;
        self.time = snap.time;
        self.s = snap.s;
        let nb = 2 * self.mesh.nx;
        if let Some(fr) = &mut self.fric {
            fr.committed.copy_from_slice(&self.x[..nb]);
        }
        self.lu_active = None;
    }
}
