//! Steady sliding of the small-strain block, solved directly for its periodic steady state.
//!
//! In periodic steady sliding every field of the small-strain model is a wave travelling with
//! the road, `f(x - v t)`: the transient solver (`super::micro`) time-steps towards this state
//! over several periods, and its time step (steps per shortest wavelength) limits the accuracy
//! of `mu_hys` on rough windows. Here the state is computed directly. A Fourier mode
//! `exp(i q x)` of the node rows (`q = 2 pi k / L`) then varies in time as
//! `exp(-i q v t)`, so each Maxwell branch answers it with its complex modulus at
//! `omega = -q v`, and the deviatoric stress of the mode is `2 G*(omega) e`
//! (`G*(omega) = G_eq + sum G_i i omega tau_i / (1 + i omega tau_i)`, PHYSICS.md section 3, at
//! the scene temperature). Mode by mode the FE block is the elastic one of
//! [`super::condensed`] with `G` replaced by `G*(omega_k)`: the same mesh, the same Q1/P0 element
//! tangents (`G K_dev + K K_vol`), the same boundary conditions, condensed exactly onto the
//! contact face. Nothing is time-stepped, so there is no time-step error, no compression or hold
//! history and no transient: the result is the limit of the transient small-strain solver as its
//! step goes to zero and its periods to infinity (checked in `tests/solver_steady.rs`).
//!
//! **Contact on the face**: see [`super::steady_contact`] (the linear complementarity problem
//! of the steady state and its solution).
//!
//! **Friction.** `mu_hys = F_x / F_z` with the road's force `F_x = -sum F_i du_i/dx`: its work
//! rate over `v`, the contact forces on the face times the face's velocity `du/dt = -v du/dx`
//! (spectral derivative of the face modes), the steady state's own time derivative. (The linear
//! theory's `-sum F_i z'(x_i)`, the road slope at the nodes, is the same where the contact is
//! resolved, since the contact nodes then follow the road; on a contact narrower than an element
//! it samples the slope beside the true contact point and gave a `mu` 200 times the
//! dissipation.) On a coarser scale the local law's tangential forces `T_i = mu(p_i) F_i phi(v)`
//! (every node slips at the sliding velocity) add to `F_x`; they are found by fixed-point
//! iteration with the normal contact. `mu_energy` is the time mean of the bulk dissipation
//! `sum_i |q_i|^2 / (2 G_i tau_i)` (the Maxwell overstresses
//! `q_i = 2 G_i (i omega tau_i / (1 + i omega tau_i)) e` of every mode at every Gauss point,
//! averaged over a period by Parseval's identity) plus the frictional work, over `F_z v`. The
//! two agree by the discrete energy balance of the steady state up to the sampling of the node
//! passage (a check of the solver, not of its resolution: `rfx convergence` measures that).

use std::sync::atomic::AtomicBool;

use num_complex::Complex64 as C64;

use super::contact::{contact_integral, contact_length};
use super::element::Geo;
use super::face_compliance::{ELEMENT_NODES, FaceCompliance};
use super::numerics::{ElasticSolver, Model, Numerics};
use super::polonsky_keer::polonsky_keer;
use super::problem::{
    DeformedMesh, FaceSetup, MicroProblem, MicroResult, Phase, Progress, Sample, SolverError,
    Stats, next_run, quantiles,
};
use super::steady_contact::{SteadyContact, steady_contact};

/// Road positions per node spacing whose steady states are averaged: the discrete state
/// depends on where the road's samples fall between the nodes, and its time mean over one
/// node passage (the whole period: a shift by a whole node spacing gives the same state) is
/// taken by this rule (rectangle rule of a periodic function, spectrally accurate).
pub const OFFSETS: usize = 4;

/// The steady state with the road advanced by `s`.
struct Offset {
    s: f64,
    y0: f64,
    mu: f64,
    friction: f64,
    energy: f64,
    area: f64,
    fine: Option<f64>,
    local: Vec<f64>,
    density: Vec<f64>,
    /// Modal node-row displacements (offset 0 only: the fields drawn).
    rows: Vec<Vec<[C64; 2]>>,
    contact: SteadyContact,
}

/// Whether `problem` is solved here: small strain, `numerics.small_strain_solver` not
/// `"full"`, and a block that dissipates (a branch with a modulus) or a local friction law.
pub fn applies(problem: &MicroProblem) -> bool {
    solves(&problem.numerics)
        && (problem.local_law.is_some()
            || problem
                .material
                .branches
                .iter()
                .any(|b| b.shear_modulus > 0.0))
}

/// Whether scenes with these numerics are solved here when they slide: small strain and
/// `numerics.small_strain_solver` not `"full"`.
pub fn solves(n: &Numerics) -> bool {
    n.model == Model::SmallStrain && n.small_strain_solver() == ElasticSolver::Condensed
}
/// Displacement gradients `H[i][j]` at the four Gauss points of an element.
type GaussGrads = [[[f64; 2]; 2]; 4];

/// Real and imaginary parts of the Gauss-point displacement gradients of the element of row
/// `j`, column 0, in mode `k` of the modal node rows `rows` (element `i` is this times
/// `exp(i theta_k i)`).
fn modal_grads(
    geo: &Geo,
    rows: &[Vec<[C64; 2]>],
    nx: usize,
    j: usize,
    k: usize,
) -> (GaussGrads, GaussGrads) {
    let theta = 2.0 * std::f64::consts::PI * k as f64 / nx as f64;
    let phase = [C64::new(1.0, 0.0), C64::from_polar(1.0, theta)];
    let mut re = [0.0; 8];
    let mut im = [0.0; 8];
    for (a, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
        for c in 0..2 {
            let u = rows[j + ra][k][c] * phase[*ca];
            re[2 * a + c] = u.re;
            im[2 * a + c] = u.im;
        }
    }
    (geo.grads(&re), geo.grads(&im))
}

/// Time-mean bulk dissipation (W/m^3) of each element row under the modal node-row
/// displacements `rows` (see [`FaceCompliance::modal_rows`]): Parseval over the modes of the
/// Maxwell overstresses at each Gauss point.
fn row_dissipation(
    mesh: &super::mesh::BlockMesh,
    rows: &[Vec<[C64; 2]>],
    branches: &[(f64, f64)],
    omega: &dyn Fn(usize) -> f64,
) -> Vec<f64> {
    let (nx, ny) = (mesh.nx, mesh.ny);
    let modes = rows[0].len();
    let nyquist = nx.is_multiple_of(2).then_some(modes - 1);
    let norm = 1.0 / (nx as f64 * nx as f64);
    let mut out = Vec::with_capacity(ny);
    for j in 0..ny {
        let Some(geo) = Geo::new(&mesh.row_corners(j)) else {
            out.push(0.0);
            continue;
        };
        let mut power = 0.0;
        for k in 1..modes {
            let (hr, hi) = modal_grads(&geo, rows, nx, j, k);
            let w_k = if Some(k) == nyquist { 1.0 } else { 2.0 };
            let om = omega(k);
            for g in 0..4 {
                let h = |a: usize, b: usize| C64::new(hr[g][a][b], hi[g][a][b]);
                let tr = h(0, 0) + h(1, 1);
                let e = [
                    h(0, 0) - tr / 3.0,
                    h(1, 1) - tr / 3.0,
                    -tr / 3.0,
                    (h(0, 1) + h(1, 0)) * 0.5,
                ];
                let mut d = 0.0;
                for (gi, tau) in branches {
                    let iwt = C64::new(0.0, om * tau);
                    let beta = iwt / (1.0 + iwt) * (2.0 * gi);
                    let q = e.map(|e| beta * e);
                    let n2 = if Some(k) == nyquist {
                        q[0].re.powi(2) + q[1].re.powi(2) + q[2].re.powi(2) + 2.0 * q[3].re.powi(2)
                    } else {
                        q[0].norm_sqr() + q[1].norm_sqr() + q[2].norm_sqr() + 2.0 * q[3].norm_sqr()
                    };
                    d += n2 / (2.0 * gi * tau);
                }
                power += w_k * norm * d * geo.w[g];
            }
        }
        out.push(power / geo.vol);
    }
    out
}

/// Instantaneous bulk dissipation density (W/m^3) of every element (index `j nx + i`) at the
/// state of the modal node rows `rows`, from the strain at the element centre (the mean of the
/// Gauss-point gradients): per branch the Maxwell overstress of every mode, back to the columns
/// by an inverse FFT.
fn element_dissipation_now(
    comp: &FaceCompliance,
    mesh: &super::mesh::BlockMesh,
    rows: &[Vec<[C64; 2]>],
    branches: &[(f64, f64)],
    omega: &dyn Fn(usize) -> f64,
) -> Vec<f64> {
    let (nx, ny) = (mesh.nx, mesh.ny);
    let mut out = vec![0.0; nx * ny];
    if branches.is_empty() || rows.len() < ny + 1 {
        return out;
    }
    let modes = rows[0].len();
    for j in 0..ny {
        let Some(geo) = Geo::new(&mesh.row_corners(j)) else {
            continue;
        };
        // centre strain deviator (xx, yy, xy) of each mode
        let e: Vec<[C64; 3]> = (0..modes)
            .map(|k| {
                let (hr, hi) = modal_grads(&geo, rows, nx, j, k);
                let h = |a: usize, b: usize| {
                    C64::new(
                        hr.iter().map(|g| g[a][b]).sum::<f64>() / 4.0,
                        hi.iter().map(|g| g[a][b]).sum::<f64>() / 4.0,
                    )
                };
                let tr = h(0, 0) + h(1, 1);
                [
                    h(0, 0) - tr / 3.0,
                    h(1, 1) - tr / 3.0,
                    (h(0, 1) + h(1, 0)) * 0.5,
                ]
            })
            .collect();
        let row = &mut out[j * nx..(j + 1) * nx];
        for (gi, tau) in branches {
            let q: Vec<Vec<f64>> = (0..3)
                .map(|c| {
                    let spec = (0..modes)
                        .map(|k| {
                            let iwt = C64::new(0.0, omega(k) * tau);
                            iwt / (1.0 + iwt) * (2.0 * gi) * e[k][c]
                        })
                        .collect();
                    comp.inverse(spec)
                })
                .collect();
            for (i, d) in row.iter_mut().enumerate() {
                let (xx, yy, xy) = (q[0][i], q[1][i], q[2][i]);
                let zz = -(xx + yy);
                *d += (xx * xx + yy * yy + zz * zz + 2.0 * xy * xy) / (2.0 * gi * tau);
            }
        }
    }
    out
}

/// Runs a small-strain sliding problem ([`applies`]) for its periodic steady state; the result
/// has the shape of the transient solver's, with a time series of the (constant) steady state
/// over one period.
pub fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    let FaceSetup {
        start,
        mesh,
        nx,
        ny,
        l,
        h,
        material,
        road,
        xs,
        load,
    } = FaceSetup::new(problem)?;
    let num = &problem.numerics;
    let v = problem.velocity;
    let t = problem.temperature;
    let omega = |k: usize| -2.0 * std::f64::consts::PI * k as f64 / l * v;
    let gstar = |k: usize| problem.material.complex_shear_modulus(omega(k), t);
    let comp = FaceCompliance::viscoelastic(&mesh, material.bulk_modulus, &gstar)
        .ok_or_else(|| SolverError::Invalid("degenerate element row".into()))?;
    let tol = num.newton_tolerance();
    let not_converged =
        |reason: String| SolverError::face_failure(cancel, Phase::Sliding, 1, 0.0, reason);
    // friction of a coarser scale: every node slips at v, phi(v) = 1 / sqrt(1 + eps^2)
    let law = problem.local_law.as_deref();
    let phi = law.map_or(0.0, |l| 1.0 / (1.0 + l.slip_regularisation.powi(2)).sqrt());
    let branches: Vec<(f64, f64)> = material
        .branches
        .iter()
        .filter(|b| b.shear_modulus > 0.0)
        .map(|b| (b.shear_modulus, b.relaxation_time))
        .collect();
    let mut iterations = 0;
    let mut set: Option<Vec<bool>> = None;
    let mut points: Vec<Offset> = Vec::with_capacity(OFFSETS);
    let run = next_run();
    for o in 0..OFFSETS {
        // the road advanced by o / OFFSETS of a node spacing
        let s = o as f64 / OFFSETS as f64 * h;
        let zs: Vec<f64> = xs.iter().map(|x| road.eval(x - s).0).collect();
        let y0 = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let heights: Vec<f64> = zs.iter().map(|z| z - y0).collect();
        let start = match set.take() {
            Some(set) => set,
            None => {
                // the contact set of the symmetric part starts the pivoting
                let symmetric = |f: &[f64]| comp.apply_symmetric(f);
                let first = polonsky_keer(
                    &symmetric,
                    &heights,
                    load,
                    None,
                    tol.min(1e-6),
                    50 * nx.max(20),
                    cancel,
                )
                .map_err(&not_converged)?;
                iterations += first.iterations;
                first.force.iter().map(|f| *f > 0.0).collect()
            }
        };
        let mut current = start;
        let mut fx = vec![0.0; nx];
        let mut rounds = 0;
        let contact = loop {
            rounds += 1;
            let shifted: Vec<f64> = if law.is_some() {
                let d = comp.apply_x(&fx);
                heights.iter().zip(&d).map(|(h, d)| h - d).collect()
            } else {
                heights.clone()
            };
            let c = steady_contact(&comp, &shifted, load, &current, tol, cancel)
                .map_err(&not_converged)?;
            iterations += c.iterations;
            current = c.force.iter().map(|f| *f > 0.0).collect();
            let Some(law) = law else { break c };
            let next: Vec<f64> = c.force.iter().map(|f| law.mu(f / h).0 * f * phi).collect();
            let change = next
                .iter()
                .zip(&fx)
                .map(|(a, b)| (a - b).abs())
                .sum::<f64>()
                / load;
            fx = next;
            if change <= tol.max(1e-12) {
                break c;
            }
            if rounds >= 100 {
                return Err(not_converged(format!(
                    "friction coupling: 100 rounds, last change {change:.3e}"
                )));
            }
        };
        set = Some(current);
        let rows = comp.modal_rows(&contact.force, law.map(|_| &fx[..]));
        // the road's work rate over v: the contact forces on the face times its velocity,
        // with the steady state's own time derivative d/dt = -v d/dx
        let fx_road = -contact
            .force
            .iter()
            .zip(comp.face_slope(&rows[0], l))
            .map(|(f, d)| f * d)
            .sum::<f64>();
        let fx_law: f64 = fx.iter().sum();
        let active: Vec<bool> = contact.force.iter().map(|f| *f > 0.0).collect();
        let area = contact_length(&xs, l, &active, &contact.gap) / l;
        let local: Vec<f64> = contact.force.iter().map(|f| f / h).collect();
        let fine = law.map(|law| {
            contact_integral(&xs, l, &active, &contact.gap, &local, |p| law.area(p).0) / l
        });
        let density = row_dissipation(&mesh, &rows, &branches, &omega);
        let rows = if o == 0 { rows } else { Vec::new() };
        let bulk: f64 = density
            .iter()
            .enumerate()
            .map(|(j, d)| d * (mesh.ys[j + 1] - mesh.ys[j]) * l)
            .sum();
        let mu = (fx_road + fx_law) / load;
        observer(&Progress {
            phase: Phase::Sliding,
            step: o + 1,
            fraction: (o + 1) as f64 / OFFSETS as f64,
            time: s / v,
            sliding_distance: s,
            mu,
            area,
            run,
            pressure: problem.pressure,
            finished: o + 1 == OFFSETS,
        });
        points.push(Offset {
            s,
            y0,
            mu,
            friction: fx_law / load,
            energy: bulk / (load * v),
            area,
            fine,
            local,
            density,
            rows,
            contact,
        });
    }
    let mean = |f: &dyn Fn(&Offset) -> f64| points.iter().map(f).sum::<f64>() / OFFSETS as f64;
    let mu_hys = mean(&|p| p.mu);
    let mu_energy_friction = mean(&|p| p.friction);
    let mu_energy = mean(&|p| p.energy) + mu_energy_friction;
    let area = mean(&|p| p.area);
    let fine = law.map(|_| mean(&|p| p.fine.unwrap_or(0.0)));
    let density: Vec<f64> = (0..ny).map(|j| mean(&|p| p.density[j])).collect();
    let visited: Vec<f64> = points
        .iter()
        .flat_map(|p| p.local.iter().copied().filter(|p| *p > 0.0))
        .collect();
    // the fields of the state at offset 0, the road in its place
    let first = &points[0];
    let c = &first.contact;
    let field = comp.field_of_rows(&first.rows);
    let dissipation = (0..ny)
        .flat_map(|j| std::iter::repeat_n(density[j], nx))
        .collect();
    let deformed = DeformedMesh::build(
        &mesh,
        first.y0,
        &road,
        0.0,
        |i, j| {
            let u = field[j * nx + i % nx];
            [u[0], u[1] + c.approach]
        },
        dissipation,
        element_dissipation_now(&comp, &mesh, &first.rows, &branches, &omega),
    );
    // one node passage: the state repeats after every whole node spacing
    let mut timeseries: Vec<Sample> = points
        .iter()
        .map(|p| Sample {
            time: p.s / v,
            sliding_distance: p.s,
            fx: p.mu * load,
            fz: load,
            mu: p.mu,
            area: p.area,
        })
        .collect();
    timeseries.push(Sample {
        time: h / v,
        sliding_distance: h,
        ..timeseries[0]
    });
    let stats = Stats {
        steps: 1,
        newton_iterations: iterations,
        wall_seconds: start.elapsed().as_secs_f64(),
        dofs: mesh.unknowns(),
        elements: mesh.elements(),
        condensed: true,
        steady_state: true,
        ..Stats::default()
    };
    Ok(MicroResult {
        mu_hys,
        mu_energy,
        mu_energy_friction,
        contact_area_ratio: area,
        fine_contact_area_ratio: fine,
        local_pressure_quantiles: quantiles(visited),
        period_mu: vec![mu_hys],
        periodic_error: 0.0,
        hold_time: 0.0,
        block_height: mesh.ys[ny],
        timeseries,
        pressure: xs.iter().zip(&first.local).map(|(x, p)| (*x, *p)).collect(),
        gap: c.gap.clone(),
        mesh: deformed,
        stats,
        diagnostics: crate::results::Diagnostics::default(),
    })
}
