//! The elastic, small-strain, frictionless scene solved on the contact face of the FE block.
//!
//! Without Prony branches, with the small-strain model and without a local friction law the FE
//! block is linear: all the nonlinearity is the contact inequality on the bottom face. The block
//! is therefore condensed exactly onto that face (static condensation, a Schur complement of the
//! FE stiffness) and the contact is solved there. Nothing of the FE discretisation is replaced:
//! same mesh ([`super::micro::block_mesh`]), same Q1/P0 element ([`super::element`]), same
//! boundary conditions (periodic sides, top `u_x = 0`, `u_y = w` of the loaded plate).
//!
//! **Condensation by Fourier modes.** The mesh has `nx` equal columns, and every element of a row
//! is the same rectangle, so the stiffness commutes with the shift by one column. A Bloch field
//! `u(i, j) = U_j exp(i theta i)`, `theta = 2 pi k / nx`, `k = 0 ..= nx/2`, is mapped into itself:
//! per mode the FE equations are block tridiagonal in the node rows `j = 0 .. ny - 1` (`2 x 2`
//! complex blocks `A_jj`, `A_j,j+1`, assembled from the element tangent `K_e` of each row as
//! `sum P^H K_e P`, `P` the phases of the element's four nodes), with `U_ny = 0` for the clamped
//! top (the plate's translation `w` is added afterwards: it is a rigid body motion). Eliminating
//! the rows from the top, `M_j = -S_j+1^-1 A_j+1,j`, `S_j = A_jj + A_j,j+1 M_j`, leaves the face
//! stiffness `S_0(k)`; the vertical face compliance of mode `k` is `c(k) = (S_0^-1)_yy`, real and
//! positive (a diagonal entry of a Hermitian positive definite inverse). Work `O(nx ny)`; the
//! whole displacement field is recovered from the face forces by `U_j+1 = M_j U_j` and inverse
//! FFTs (the deformed mesh of the view).
//!
//! **Contact on the face**, small-slope kinematics (the consistent linearisation of the small
//! strain model, and the model of Westergaard's solution and of boundary-element codes such as
//! tamaas): vertical nodal forces `F_i >= 0` (N/m) on the bottom nodes at their reference
//! positions `x_i = i h`, the vertical face displacement `u = w + C F` (`C` the circulant
//! compliance, applied by FFT), the gap `g_i = y0 + u_i - z(x_i) >= 0`, `g_i F_i = 0`,
//! `sum F_i = p0 L`. This is the quadratic programme `min 1/2 F.C F - F.(z - y0)` over
//! `F >= 0, sum F = p0 L` (the approach `w` is its multiplier), solved by the constrained
//! conjugate gradient of Polonsky and Keer (Wear 231, 1999). The full FE of the same scene
//! (`numerics.small_strain_solver = "full"`) keeps the normal gap to the road at the current node
//! positions and the normal direction of the contact force; the two differ by terms of the order
//! of the squared slope.
//!
//! As in the full FE the load is applied in `ramp_steps` steps (each started from the last
//! solution) so that the time series shows the contact growing with the load; the result at full
//! load does not depend on the path (unique solution of a strictly convex programme). The
//! horizontal force is zero (vertical contact forces), and so is `mu_hys`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use num_complex::Complex64 as C64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use super::constitutive::MatStep;
use super::contact::contact_length;
use super::element::{Geo, residual_tangent};
use super::mesh::BlockMesh;
use super::micro::{
    DeformedMesh, MicroProblem, MicroResult, Phase, Progress, Sample, SolverError, Stats,
    block_mesh, next_run, quantiles, sliding_step,
};
use super::numerics::{ElasticSolver, Model};
use super::road::Road;

/// Whether `problem` is solved here: small strain, no branch with a modulus, no local friction
/// law, and `numerics.small_strain_solver` not `"full"`.
pub fn applies(problem: &MicroProblem) -> bool {
    let n = &problem.numerics;
    n.model == Model::SmallStrain
        && n.small_strain_solver() == ElasticSolver::Condensed
        && problem.local_law.is_none()
        && problem
            .material
            .branches
            .iter()
            .all(|b| b.shear_modulus <= 0.0)
}

type M2 = [[C64; 2]; 2];

fn inv2(a: &M2) -> M2 {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

fn mul2(a: &M2, b: &M2) -> M2 {
    let mut c = [[C64::new(0.0, 0.0); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

/// Element node `a` (counter-clockwise from bottom left) -> (node row offset, node column
/// offset) within its element.
pub(crate) const ELEMENT_NODES: [(usize, usize); 4] = [(0, 0), (0, 1), (1, 1), (1, 0)];

/// The FE block condensed onto its bottom face, per Fourier mode.
pub struct FaceCompliance {
    nx: usize,
    ny: usize,
    /// Vertical face response `c(k)` to a unit modal vertical nodal force (m per N/m),
    /// `k = 0 ..= nx/2`: real and positive for an elastic block, complex for the steady sliding
    /// of a viscoelastic one (see `super::steady`).
    c: Vec<C64>,
    /// Vertical face response to a unit modal horizontal nodal force, per mode.
    cyx: Vec<C64>,
    /// Face response `S_0^-1 [0, 1]^T` per mode (`[u_x, u_y]`).
    face: Vec<[C64; 2]>,
    /// Face response `S_0^-1 [1, 0]^T` per mode.
    face_x: Vec<[C64; 2]>,
    /// `M_j(k)`, index `k ny + j` (`j < ny - 1`): `U_j+1 = M_j U_j`.
    transfer: Vec<M2>,
    r2c: std::sync::Arc<dyn RealToComplex<f64>>,
    c2r: std::sync::Arc<dyn ComplexToReal<f64>>,
}

/// Element tangent of one row per unit shear modulus (`K = 0`) and per unit bulk modulus
/// (`G = 0`): the small-strain Q1/P0 tangent is `G K_dev + K K_vol`.
/// An element tangent `K[a][b]`.
type Tangent = [[f64; 8]; 8];

fn row_tangents(mesh: &BlockMesh) -> Option<Vec<(Tangent, Tangent)>> {
    let unit = |g: f64, k: f64| crate::material::Material {
        name: String::new(),
        shear_modulus: g,
        bulk_modulus: k,
        branches: Vec::new(),
        wlf: Default::default(),
        adhesion: None,
    };
    let dev = MatStep::new(Model::SmallStrain, &unit(1.0, 0.0), f64::INFINITY);
    let vol = MatStep::new(Model::SmallStrain, &unit(0.0, 1.0), f64::INFINITY);
    let hist = vec![0.0; 4 * dev.nstate()];
    (0..mesh.ny)
        .map(|j| {
            let geo = Geo::new(&mesh.row_corners(j))?;
            Some((
                residual_tangent(&geo, &dev, &[0.0; 8], &hist).1,
                residual_tangent(&geo, &vol, &[0.0; 8], &hist).1,
            ))
        })
        .collect()
}

impl FaceCompliance {
    /// Condenses the small-strain elastic block `mesh` of shear modulus `g` and bulk modulus
    /// `k` (Pa). `None` for a degenerate element row or a singular mode (not for a valid mesh
    /// and moduli).
    pub fn new(mesh: &BlockMesh, g: f64, k: f64) -> Option<FaceCompliance> {
        Self::build(mesh, k, &|_| C64::new(g, 0.0), true)
    }

    /// Condenses the block with a complex shear modulus per mode, `g(mode)` (Pa): the steady
    /// sliding of a linear viscoelastic block, `g(k) = G*(omega_k)` at the frequency with which
    /// the road drives mode `k` (see `super::steady`). `None` for a degenerate row or a mode
    /// whose vertical response has no positive real part.
    pub fn viscoelastic(
        mesh: &BlockMesh,
        k: f64,
        g: &dyn Fn(usize) -> C64,
    ) -> Option<FaceCompliance> {
        Self::build(mesh, k, g, false)
    }

    /// `hermitian`: the modal blocks are Hermitian (real moduli), so `c(k)` is real; its
    /// round-off imaginary part is dropped.
    fn build(
        mesh: &BlockMesh,
        bulk: f64,
        shear: &dyn Fn(usize) -> C64,
        hermitian: bool,
    ) -> Option<FaceCompliance> {
        let (nx, ny) = (mesh.nx, mesh.ny);
        let tangents = row_tangents(mesh)?;
        let modes = nx / 2 + 1;
        let zero = C64::new(0.0, 0.0);
        let mut c = Vec::with_capacity(modes);
        let mut cyx = Vec::with_capacity(modes);
        let mut face = Vec::with_capacity(modes);
        let mut face_x = Vec::with_capacity(modes);
        let mut transfer = vec![[[zero; 2]; 2]; modes * ny];
        let mut diag = vec![[[zero; 2]; 2]; ny + 1];
        let mut upper = vec![[[zero; 2]; 2]; ny];
        let mut lower = vec![[[zero; 2]; 2]; ny];
        for mode in 0..modes {
            let theta = 2.0 * std::f64::consts::PI * mode as f64 / nx as f64;
            let phase = [C64::new(1.0, 0.0), C64::from_polar(1.0, theta)];
            let g = shear(mode);
            for b in diag.iter_mut().chain(&mut upper).chain(&mut lower) {
                *b = [[zero; 2]; 2];
            }
            for (j, (kd, kv)) in tangents.iter().enumerate() {
                for (a, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
                    for (b, (rb, cb)) in ELEMENT_NODES.iter().enumerate() {
                        let f = phase[*ca].conj() * phase[*cb];
                        let block = match (ra, rb) {
                            (0, 0) => &mut diag[j],
                            (1, 1) => &mut diag[j + 1],
                            (0, 1) => &mut upper[j],
                            _ => &mut lower[j],
                        };
                        for (p, row) in block.iter_mut().enumerate() {
                            for (q, entry) in row.iter_mut().enumerate() {
                                let (r, s) = (2 * a + p, 2 * b + q);
                                *entry += f * (g * kd[r][s] + bulk * kv[r][s]);
                            }
                        }
                    }
                }
            }
            // rows 0 .. ny - 1 (row ny clamped); eliminate from the top
            let mut s = diag[ny - 1];
            for j in (0..ny - 1).rev() {
                let si = inv2(&s);
                let mut mj = mul2(&si, &lower[j]);
                for row in mj.iter_mut() {
                    for v in row.iter_mut() {
                        *v = -*v;
                    }
                }
                let add = mul2(&upper[j], &mj);
                transfer[mode * ny + j] = mj;
                s = diag[j];
                for p in 0..2 {
                    for q in 0..2 {
                        s[p][q] += add[p][q];
                    }
                }
            }
            let s0 = inv2(&s);
            let mut cy = s0[1][1];
            if !(cy.re > 0.0 && cy.re.is_finite() && cy.im.is_finite()) {
                return None;
            }
            if hermitian {
                cy.im = 0.0;
            }
            c.push(cy);
            cyx.push(s0[1][0]);
            face.push([s0[0][1], cy]);
            face_x.push([s0[0][0], s0[1][0]]);
        }
        let mut planner = RealFftPlanner::<f64>::new();
        Some(FaceCompliance {
            nx,
            ny,
            c,
            cyx,
            face,
            face_x,
            transfer,
            r2c: planner.plan_fft_forward(nx),
            c2r: planner.plan_fft_inverse(nx),
        })
    }

    /// Vertical face compliance of mode `k` (m per N/m).
    pub fn mode(&self, k: usize) -> f64 {
        self.c[k].re
    }

    /// Complex vertical face response of mode `k` to a vertical force (m per N/m).
    pub fn mode_response(&self, k: usize) -> C64 {
        self.c[k]
    }

    /// Nodes across the face.
    pub fn nodes(&self) -> usize {
        self.nx
    }

    pub(crate) fn spectrum(&self, f: &[f64]) -> Vec<C64> {
        let mut input = f.to_vec();
        let mut out = self.r2c.make_output_vec();
        // lengths match by construction
        let _ = self.r2c.process(&mut input, &mut out);
        out
    }

    pub(crate) fn inverse(&self, mut spec: Vec<C64>) -> Vec<f64> {
        // a real field: the mean and (even nx) the Nyquist term are real
        spec[0].im = 0.0;
        if self.nx.is_multiple_of(2) {
            let last = spec.len() - 1;
            spec[last].im = 0.0;
        }
        let mut out = self.c2r.make_output_vec();
        let _ = self.c2r.process(&mut spec, &mut out);
        let n = self.nx as f64;
        out.iter_mut().for_each(|v| *v /= n);
        out
    }

    /// Vertical face displacements `C F` (m) of the bottom-node forces `f` (N/m), top clamped.
    pub fn apply(&self, f: &[f64]) -> Vec<f64> {
        self.multiply(f, |k| self.c[k])
    }

    /// `C F` with the symmetric part of `C` (the real part of each mode's response): the
    /// compliance of the elastic energy alone.
    pub fn apply_symmetric(&self, f: &[f64]) -> Vec<f64> {
        self.multiply(f, |k| C64::new(self.c[k].re, 0.0))
    }

    /// Vertical face displacements (m) of horizontal bottom-node forces `fx` (N/m).
    pub fn apply_x(&self, fx: &[f64]) -> Vec<f64> {
        self.multiply(fx, |k| self.cyx[k])
    }

    /// The circulant operator of the mode symbol `symbol(k)` applied to the nodal values `f`.
    fn multiply(&self, f: &[f64], symbol: impl Fn(usize) -> C64) -> Vec<f64> {
        let mut spec = self.spectrum(f);
        for (k, s) in spec.iter_mut().enumerate() {
            *s *= symbol(k);
        }
        self.inverse(spec)
    }

    /// Slope `d u_y / d x` at the nodes of a face of length `length` (m) whose modal
    /// displacements are `face` (row 0 of [`FaceCompliance::modal_rows`]), by spectral
    /// differentiation (the Nyquist term has none: its derivative vanishes at the nodes).
    pub(crate) fn face_slope(&self, face: &[[C64; 2]], length: f64) -> Vec<f64> {
        let modes = face.len();
        let spec = face
            .iter()
            .enumerate()
            .map(|(k, u)| {
                if k == 0 || (self.nx.is_multiple_of(2) && k == modes - 1) {
                    C64::new(0.0, 0.0)
                } else {
                    u[1] * C64::new(0.0, 2.0 * std::f64::consts::PI * k as f64 / length)
                }
            })
            .collect();
        self.inverse(spec)
    }

    /// Displacements `[u_x, u_y]` of every node row `j = 0 ..= ny` (top clamped: zeros), node
    /// `i` of row `j` at `j nx + i`, under the vertical bottom-node forces `f`.
    pub fn field(&self, f: &[f64]) -> Vec<[f64; 2]> {
        self.field_of_rows(&self.modal_rows(f, None))
    }

    /// Modal displacements `U_j(k)` (`[u_x, u_y]`, unnormalised DFT of the node row) of the
    /// node rows `j = 0 .. ny` (the clamped top row is zero), index `[j][k]`, under vertical
    /// bottom-node forces `f` and optional horizontal ones `fx`.
    pub(crate) fn modal_rows(&self, f: &[f64], fx: Option<&[f64]>) -> Vec<Vec<[C64; 2]>> {
        let ny = self.ny;
        let fs = self.spectrum(f);
        let fxs = fx.map(|fx| self.spectrum(fx));
        let modes = fs.len();
        let mut rows = vec![vec![[C64::new(0.0, 0.0); 2]; modes]; ny + 1];
        for k in 0..modes {
            let mut u = [self.face[k][0] * fs[k], self.face[k][1] * fs[k]];
            if let Some(x) = &fxs {
                u[0] += self.face_x[k][0] * x[k];
                u[1] += self.face_x[k][1] * x[k];
            }
            rows[0][k] = u;
            for j in 0..ny - 1 {
                let m = &self.transfer[k * ny + j];
                u = [
                    m[0][0] * u[0] + m[0][1] * u[1],
                    m[1][0] * u[0] + m[1][1] * u[1],
                ];
                rows[j + 1][k] = u;
            }
        }
        rows
    }

    /// The displacements of [`FaceCompliance::field`] from modal node rows
    /// ([`FaceCompliance::modal_rows`]).
    pub(crate) fn field_of_rows(&self, rows: &[Vec<[C64; 2]>]) -> Vec<[f64; 2]> {
        let (nx, ny) = (self.nx, self.ny);
        let mut out = vec![[0.0; 2]; nx * (ny + 1)];
        for (j, row) in rows.iter().enumerate().take(ny) {
            for c in 0..2 {
                let v = self.inverse(row.iter().map(|u| u[c]).collect());
                for (i, x) in v.iter().enumerate() {
                    out[j * nx + i][c] = *x;
                }
            }
        }
        out
    }
}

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

/// Runs an elastic small-strain frictionless problem ([`applies`]) on the condensed face; the
/// result has the shape of the full solver's.
pub fn solve(
    problem: &MicroProblem,
    observer: &mut dyn FnMut(&Progress),
    cancel: &AtomicBool,
) -> Result<MicroResult, SolverError> {
    let start = Instant::now();
    problem.validate().map_err(SolverError::Invalid)?;
    let num = &problem.numerics;
    let mesh = block_mesh(problem)?;
    let (nx, ny, l) = (mesh.nx, mesh.ny, mesh.length);
    let h = mesh.h();
    let material = problem.material.at_temperature(problem.temperature);
    let comp = FaceCompliance::new(&mesh, material.shear_modulus, material.bulk_modulus)
        .ok_or_else(|| SolverError::Invalid("degenerate element row".into()))?;
    let road = Road::new(&problem.profile);
    let xs: Vec<f64> = (0..nx).map(|i| i as f64 * h).collect();
    let z: Vec<f64> = xs.iter().map(|x| road.eval(*x).0).collect();
    let y0 = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let heights: Vec<f64> = z.iter().map(|z| z - y0).collect();
    // the time axis of the full solver's ramp
    let n_ramp = num.ramp_steps();
    let ramp_time = num
        .ramp_time
        .unwrap_or(n_ramp as f64 * sliding_step(problem, l).1);
    let fz_target = problem.pressure * l;
    let tol = num.newton_tolerance();
    let max_it = 50 * nx.max(20);
    let run = next_run();
    let mut timeseries = Vec::with_capacity(n_ramp);
    let mut iterations = 0;
    let mut last: Option<FaceContact> = None;
    let mut report: Option<Progress> = None;
    let area_of = |c: &FaceContact| {
        let active: Vec<bool> = c.force.iter().map(|f| *f > 0.0).collect();
        contact_length(&xs, l, &active, &c.gap) / l
    };
    for k in 1..=n_ramp {
        if cancel.load(Ordering::Relaxed) {
            return Err(SolverError::Cancelled);
        }
        let load = fz_target * k as f64 / n_ramp as f64;
        let time = ramp_time * k as f64 / n_ramp as f64;
        let c = polonsky_keer(
            &|f| comp.apply(f),
            &heights,
            load,
            last.as_ref().map(|c| &c.force[..]),
            tol,
            max_it,
            cancel,
        )
        .map_err(|reason| {
            if cancel.load(Ordering::Relaxed) {
                SolverError::Cancelled
            } else {
                SolverError::NotConverged {
                    phase: Phase::Compression,
                    step: k,
                    time,
                    distance: 0.0,
                    cutbacks: 0,
                    reason,
                }
            }
        })?;
        iterations += c.iterations;
        let area = area_of(&c);
        timeseries.push(Sample {
            time,
            sliding_distance: 0.0,
            fx: 0.0,
            fz: load,
            mu: 0.0,
            area,
        });
        let p = Progress {
            phase: Phase::Compression,
            step: k,
            fraction: k as f64 / n_ramp as f64,
            time,
            sliding_distance: 0.0,
            mu: 0.0,
            area,
            run,
            pressure: problem.pressure,
            finished: false,
        };
        observer(&p);
        report = Some(p);
        last = Some(c);
    }
    let c = last.ok_or_else(|| SolverError::Invalid("numerics.ramp_steps = 0".into()))?;
    let area = area_of(&c);
    let pressure: Vec<(f64, f64)> = xs.iter().zip(&c.force).map(|(x, f)| (*x, f / h)).collect();
    let visited = c
        .force
        .iter()
        .filter(|f| **f > 0.0)
        .map(|f| f / h)
        .collect();
    // the deformed block: the clamped field plus the plate's translation
    let field = comp.field(&c.force);
    let deformed = DeformedMesh::build(
        &mesh,
        y0,
        &road,
        0.0,
        |i, j| {
            let u = field[j * nx + i % nx];
            [u[0], u[1] + c.approach]
        },
        vec![0.0; mesh.elements()],
        vec![0.0; mesh.elements()],
    );
    let stats = Stats {
        steps: n_ramp,
        newton_iterations: iterations,
        wall_seconds: start.elapsed().as_secs_f64(),
        dofs: mesh.unknowns(),
        elements: mesh.elements(),
        condensed: true,
        ..Stats::default()
    };
    if let Some(mut p) = report.take() {
        p.finished = true;
        p.fraction = 1.0;
        observer(&p);
    }
    Ok(MicroResult {
        mu_hys: 0.0,
        mu_energy: 0.0,
        mu_energy_friction: 0.0,
        contact_area_ratio: area,
        fine_contact_area_ratio: None,
        local_pressure_quantiles: quantiles(visited),
        period_mu: Vec::new(),
        periodic_error: 0.0,
        hold_time: 0.0,
        block_height: mesh.ys[ny],
        timeseries,
        pressure,
        gap: c.gap,
        mesh: deformed,
        stats,
    })
}
