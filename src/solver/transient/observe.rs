//! Observables of a converged state of the time-stepped solver: forces and contact area
//! ([`Solver::observe`]), the bulk dissipation rate, the interface pressure and gap, the
//! deformed mesh drawn, and what a failed step says about where the block could not follow
//! the road ([`Solver::failure_context`]).

use super::*;
use crate::solver::numerics::Model;

impl Solver<'_> {
    pub(super) fn observe(&self) -> Obs {
        let nx = self.mesh.nx;
        let (mut fx, mut fz) = (0.0, 0.0);
        let mut xs = Vec::with_capacity(nx);
        let mut active = Vec::with_capacity(nx);
        let mut gaps = Vec::with_capacity(nx);
        let h = self.mesh.h();
        let mut local = Vec::with_capacity(nx);
        for i in 0..nx {
            let (px, t) = self.contact_terms(&self.x, i, self.s);
            fx += t.lambda * t.proj.n[0];
            fz += t.lambda * t.proj.n[1];
            if let Some(fr) = &self.fric {
                fx += fr.force[i] * t.proj.t[0];
                fz += fr.force[i] * t.proj.t[1];
            }
            xs.push(px);
            active.push(t.active);
            gaps.push(t.proj.g);
            local.push(if t.active {
                (t.lambda * t.proj.t[0] / h).max(0.0)
            } else {
                0.0
            });
        }
        let l = self.mesh.length;
        let area = contact_length(&xs, l, &active, &gaps) / l;
        let fine_area = match &self.fric {
            Some(fr) => contact_integral(&xs, l, &active, &gaps, &local, |p| fr.law.area(p).0) / l,
            None => 0.0,
        };
        let pressures = local
            .iter()
            .zip(&active)
            .filter(|(_, a)| **a)
            .map(|(p, _)| *p)
            .collect();
        Obs {
            fx,
            fz,
            area,
            fine_area,
            pressures,
        }
    }

    /// The committed state a step's bulk dissipation is computed from ([`BulkState`]).
    pub(super) fn bulk_state(&self) -> BulkState {
        if self.base.model != Model::FiniteStrain {
            let (total, per) = self.dissipation();
            return BulkState::Rate { total, per };
        }
        let ns = self.base.nstate();
        let hn = 4 * ns;
        let nb = self.base.branches.len();
        let nx = self.mesh.nx;
        let mut points = Vec::with_capacity(4 * self.edofs.len());
        for e in 0..self.edofs.len() {
            let u = self.elem_u(&self.x, e);
            let geo = &self.geo[e / nx];
            let hist = &self.hist[e * hn..(e + 1) * hn];
            for g in 0..4 {
                let h = geo.grad(g, &u);
                let st = &hist[g * ns..(g + 1) * ns];
                let mut q = [0.0; 3];
                for b in 0..nb {
                    let qb = &st[NC_STATE * (1 + b)..NC_STATE * (2 + b)];
                    q[0] += qb[0];
                    q[1] += qb[1];
                    q[2] += qb[3];
                }
                let w = geo.w[g];
                points.push([
                    h[0][0] + 0.5 * (h[0][0] * h[0][0] + h[1][0] * h[1][0]),
                    h[1][1] + 0.5 * (h[0][1] * h[0][1] + h[1][1] * h[1][1]),
                    0.5 * (h[0][1] + h[1][0] + h[0][0] * h[0][1] + h[1][0] * h[1][1]),
                    w * q[0],
                    w * q[1],
                    w * q[2],
                ]);
            }
        }
        BulkState::Power(points)
    }

    /// Total dissipation rate (W/m) and per-element rates (W/m).
    pub(super) fn dissipation(&self) -> (f64, Vec<f64>) {
        let hn = 4 * self.base.nstate();
        let nx = self.mesh.nx;
        let per: Vec<f64> = (0..self.edofs.len())
            .map(|e| {
                let u = self.elem_u(&self.x, e);
                element_dissipation(
                    &self.geo[e / nx],
                    &self.base,
                    &u,
                    &self.hist[e * hn..(e + 1) * hn],
                )
            })
            .collect();
        (per.iter().sum(), per)
    }

    /// `(x, p, g)` of the bottom nodes, sorted by `x`.
    pub(super) fn interface(&self) -> Vec<(f64, f64, f64)> {
        let nx = self.mesh.nx;
        let h = self.mesh.h();
        let l = self.mesh.length;
        let mut p: Vec<(f64, f64, f64)> = (0..nx)
            .map(|i| {
                let (px, t) = self.contact_terms(&self.x, i, self.s);
                (px.rem_euclid(l), t.lambda / h, t.proj.g)
            })
            .collect();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        p
    }

    pub(super) fn deformed_mesh(&self, dissipation: Vec<f64>) -> DeformedMesh {
        let nx = self.mesh.nx;
        let now = self
            .dissipation()
            .1
            .iter()
            .enumerate()
            .map(|(e, d)| d / self.geo[e / nx].vol)
            .collect();
        DeformedMesh::build(
            &self.mesh,
            self.y0,
            &self.road,
            self.s,
            |i, j| {
                let d = self.mesh.node_dofs(i, j);
                [
                    d[0].map_or(0.0, |k| self.x[k]),
                    d[1].map_or(0.0, |k| self.x[k]),
                ]
            },
            dissipation,
            now,
        )
    }

    /// Where the last converged state (road shift `s`) strains the block most at its contact
    /// face, for the message of a failed step: the contact node on the steepest road and the
    /// most stretched or squeezed bottom element edge. Where the road under a contact node is
    /// steeper than [`STEEP_SLOPE`] or an edge is stretched beyond [`FACE_STRETCH`] (or squeezed
    /// below its inverse), the block cannot follow the road there with this mesh: an asperity
    /// indents it, and the message names the position (m, in the profile's abscissa), the
    /// slope and the remedies. Empty otherwise.
    pub(super) fn failure_context(&self, s: f64) -> String {
        let nx = self.mesh.nx;
        let h = self.mesh.h();
        let l = self.mesh.length;
        let mut steepest: Option<(f64, f64)> = None; // (slope, road abscissa)
        for i in 0..nx {
            let (px, t) = self.contact_terms(&self.x, i, s);
            if !t.active {
                continue;
            }
            let xr = (px - s).rem_euclid(l);
            let slope = self.road.eval(xr).1;
            if steepest.is_none_or(|(m, _)| slope.abs() > m.abs()) {
                steepest = Some((slope, xr));
            }
        }
        let mut stretch: Option<(f64, f64)> = None; // (ratio, x of the edge's middle)
        for i in 0..nx {
            let (a, b) = (
                self.node_pos(&self.x, i),
                self.node_pos(&self.x, (i + 1) % nx),
            );
            let bx = if i + 1 == nx { b.0 + l } else { b.0 };
            let len = ((bx - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt() / h;
            let off = len.max(1.0 / len.max(1e-12));
            if stretch.is_none_or(|(m, _)| off > m.max(1.0 / m)) {
                stretch = Some((len, (0.5 * (a.0 + bx) - s).rem_euclid(l)));
            }
        }
        let x0 = self.x0;
        let mut out = String::new();
        if let Some((slope, xr)) = steepest
            && slope.abs() > STEEP_SLOPE
        {
            out.push_str(&format!(
                "; the block cannot follow the road at x = {:.6} m (road slope {slope:+.2} under a \
                 contact node, steeper than {STEEP_SLOPE})",
                x0 + xr
            ));
        }
        if let Some((len, xm)) = stretch
            && !(1.0 / FACE_STRETCH..=FACE_STRETCH).contains(&len)
        {
            out.push_str(&format!(
                "; the contact face is {} {:.1} times at x = {:.6} m (an asperity indents the \
                 block)",
                if len > 1.0 { "stretched" } else { "squeezed" },
                len.max(1.0 / len),
                x0 + xm
            ));
        }
        if !out.is_empty() {
            out.push_str(
                ": smooth the band (a longer scales.shortest_wavelength or another cut-off), check \
                 the profile there for an artefact (a plateau or a spike of the laser), or use \
                 numerics.model = \"small_strain\" (linearised contact)",
            );
        }
        out
    }
}

/// Road slope under a contact node beyond which a failed step is reported as the block not
/// following the road (56 degrees: on a flank this steep the contact force is mostly
/// horizontal and wedges the block).
pub(super) const STEEP_SLOPE: f64 = 1.5;

/// Stretch of a bottom element edge (current over reference length) beyond which a failed step
/// is reported as an asperity indenting the block.
pub(super) const FACE_STRETCH: f64 = 2.0;

/// What the bulk dissipation of a time step is computed from, at a committed state: with the
/// small-strain model the dissipation rate `sum_i |dev q_i|^2 / (2 G_i tau_i)` (W/m, total and
/// per element); with the finite-strain model, per element and Gauss point, the Green-Lagrange
/// strain `E` (`xx, yy, xy`) and the branch stresses `w sum_i Q_i` (`xx, yy, xy`, weighted by
/// the point's reference area `w`; `E_zz = 0` in plane strain).
///
/// Small strain: the step's dissipation is the trapezoidal rule on the rate, which is the
/// model's dissipation exactly (`q_i : de/dt - d/dt |q_i|^2 / (4 G_i) = |q_i|^2 / (2 G_i
/// tau_i)` by the branch law). Finite strain: the Simo/Holzapfel branch law `dQ_i/dt + Q_i/tau_i
/// = G_i dSiso/dt` has no dissipation of that closed form (the push-forward is exact only in the
/// small-strain limit, `constitutive::tests`). What holds for it is the balance of the
/// stress power: over a sliding period every element returns to its state, the equilibrium part
/// of `S` is hyperelastic, so the branches' power `int sum_i Q_i : dE/dt dt` is what the period
/// dissipates, whatever stored energy the branches carry. The step's share is
/// `1/2 (Q(n) + Q(n+1)) : (E(n+1) - E(n))` at each Gauss point, the trapezoidal rule in time.
/// It is computed from the stresses and strains at the Gauss points, not from the contact
/// forces; it meets the road work as the time step falls (the equilibrium part's discrete
/// power, the backward-Euler step's algorithmic dissipation, is part of the difference).
///
/// Measured on the fine window of CAPTIF station 1 at [1.00, 0.04] (2.5 .. 5 mm, 1 MPa, 1 cm/s,
/// `ms_diag ... 1 1e6 1e-2 finite=1 spw=N`): at 16, 32, 64 steps per wavelength `mu_hys`
/// 0.0632, 0.0649, 0.0654, the stress-power gap -4.3 %, -1.3 %, -0.35 % (of the order of
/// `mu_hys`'s own change), where the push-forward rate gave +12.6 %, +11.1 % and, at 32
/// elements, +13.2 %: its bias, not the run's error. What it does not see: a contact patch of
/// one or two elements whose steps sample one position between nodes (`limits::contact_patch`
/// warns there).
pub(super) enum BulkState {
    Rate { total: f64, per: Vec<f64> },
    Power(Vec<[f64; 6]>),
}

impl BulkState {
    /// The bulk dissipation (J/m) of the step of length `dt` from `self` to `now` (two states
    /// of one solver, hence of one model), total and per element.
    pub(super) fn step_energy(&self, now: &BulkState, dt: f64) -> (f64, Vec<f64>) {
        let h = 0.5 * dt;
        let (last, next) = match (self, now) {
            (BulkState::Rate { total: a, per: pa }, BulkState::Rate { total: b, per: pb }) => {
                let per = pa.iter().zip(pb).map(|(p, q)| h * (p + q)).collect();
                return (h * (a + b), per);
            }
            (BulkState::Power(a), BulkState::Power(b)) => (a, b),
            _ => unreachable!("the states of one time-stepped run share its model"),
        };
        let per: Vec<f64> = last
            .chunks_exact(4)
            .zip(next.chunks_exact(4))
            .map(|(a, b)| {
                a.iter()
                    .zip(b)
                    .map(|(p, n)| {
                        0.5 * ((p[3] + n[3]) * (n[0] - p[0])
                            + (p[4] + n[4]) * (n[1] - p[1])
                            + 2.0 * (p[5] + n[5]) * (n[2] - p[2]))
                    })
                    .sum()
            })
            .collect();
        (per.iter().sum(), per)
    }
}
