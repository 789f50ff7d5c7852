//! The FE block condensed onto its contact face, per Fourier mode: the face compliance that the
//! condensed elastic solver ([`super::condensed`]) and the steady sliding solver
//! ([`super::steady`]) solve their contact with.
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

use num_complex::Complex64 as C64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use super::constitutive::MatStep;
use super::element::Geo;
use super::element::residual_tangent;
use super::mesh::BlockMesh;
use super::numerics::Model;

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
