//! Observables of a converged state of the time-stepped solver: forces and contact area
//! ([`Solver::observe`]), the bulk dissipation rate, the interface pressure and gap, the
//! deformed mesh drawn.

use super::*;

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
}
