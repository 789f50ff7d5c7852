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
use std::cell::RefCell;
use std::sync::{Arc, LazyLock, Mutex};

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use super::constitutive::MatStep;
use super::element::Geo;
use super::element::residual_tangent;
use super::mesh::BlockMesh;
use super::numerics::Model;

type M2 = [[C64; 2]; 2];

/// A face's real FFT plans, forward and inverse.
pub(crate) type FftPlans = (
    std::sync::Arc<dyn RealToComplex<f64>>,
    std::sync::Arc<dyn ComplexToReal<f64>>,
);

const ZERO2: M2 = [[C64::new(0.0, 0.0); 2]; 2];

fn inv2(a: &M2) -> M2 {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

fn mul2(a: &M2, b: &M2) -> M2 {
    let mut c = ZERO2;
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

fn apply2(m: &M2, u: &[C64; 2]) -> [C64; 2] {
    [
        m[0][0] * u[0] + m[0][1] * u[1],
        m[1][0] * u[0] + m[1][1] * u[1],
    ]
}

/// A mode's node-row displacements below the face are cut off (taken as zero, the clamped
/// top's value) from the first row where their amplitude falls below this fraction of the
/// face's: its strain energy there is below `1e-20` of that at the face. High modes die out
/// within a few rows of a graded mesh, so the passes over the modes (the dissipation, the drawn
/// and checked fields) visit a few rows for them instead of the whole block.
const DEPTH_FLOOR: f64 = 1e-10;

/// Element node `a` (counter-clockwise from bottom left) -> (node row offset, node column
/// offset) within its element.
pub(crate) const ELEMENT_NODES: [(usize, usize); 4] = [(0, 0), (0, 1), (1, 1), (1, 0)];

/// Most transfer matrices `M_j(k)` kept in memory (64 bytes each): past this the field
/// recovery recomputes each mode's elimination instead of storing it (wide windows: the face
/// responses are all the contact solve needs).
const MAX_STORED_TRANSFERS: usize = 1 << 22;

/// The 2x2 nodal blocks of one element row, per unit shear modulus (`[0]`, deviatoric tangent)
/// and per unit bulk modulus (`[1]`), for the node-row pairs bottom-bottom, top-top,
/// bottom-top and top-bottom, split by the column offset `d = c_b - c_a` of the two nodes
/// (index `d + 1`): the block of mode `theta` is `sum_d exp(i theta d) B_d`, kept as
/// `[B_0, B_1 + B_-1, B_1 - B_-1]` so that it is `B_0 + cos(theta) (B_1 + B_-1) + i sin(theta)
/// (B_1 - B_-1)`.
#[derive(Debug, Clone)]
struct RowBlocks {
    b: [[[[[f64; 2]; 2]; 3]; 4]; 2],
}

const DIAG_BOTTOM: usize = 0;
const DIAG_TOP: usize = 1;
const UPPER: usize = 2;
const LOWER: usize = 3;

impl RowBlocks {
    fn new(kd: &Tangent, kv: &Tangent) -> RowBlocks {
        let mut b = [[[[[0.0; 2]; 2]; 3]; 4]; 2];
        for (part, k) in [kd, kv].iter().enumerate() {
            for (a, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
                for (bn, (rb, cb)) in ELEMENT_NODES.iter().enumerate() {
                    let which = match (ra, rb) {
                        (0, 0) => DIAG_BOTTOM,
                        (1, 1) => DIAG_TOP,
                        (0, 1) => UPPER,
                        _ => LOWER,
                    };
                    let d = (*cb as isize - *ca as isize + 1) as usize;
                    for p in 0..2 {
                        for q in 0..2 {
                            b[part][which][d][p][q] += k[2 * a + p][2 * bn + q];
                        }
                    }
                }
            }
        }
        // [B_-1, B_0, B_1] -> [B_0, B_1 + B_-1, B_1 - B_-1]
        for part in b.iter_mut() {
            for blocks in part.iter_mut() {
                let [lo, mid, hi] = *blocks;
                for p in 0..2 {
                    for q in 0..2 {
                        blocks[0][p][q] = mid[p][q];
                        blocks[1][p][q] = hi[p][q] + lo[p][q];
                        blocks[2][p][q] = hi[p][q] - lo[p][q];
                    }
                }
            }
        }
        RowBlocks { b }
    }

    /// Block `which` of the mode with phase `e = exp(i theta)`, shear modulus `g`, bulk `bulk`.
    #[inline]
    fn block(&self, which: usize, g: C64, bulk: f64, e: C64) -> M2 {
        let (dev, vol) = (&self.b[0][which], &self.b[1][which]);
        let mut m = ZERO2;
        for p in 0..2 {
            for q in 0..2 {
                let d = C64::new(dev[0][p][q] + e.re * dev[1][p][q], e.im * dev[2][p][q]);
                let v = C64::new(vol[0][p][q] + e.re * vol[1][p][q], e.im * vol[2][p][q]);
                m[p][q] = g * d + v * bulk;
            }
        }
        m
    }
}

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
    /// Clamped node row of each mode's elimination (the top row `ny`).
    top: Vec<usize>,
    /// Shear modulus of each mode (Pa) and the bulk modulus, for recomputing eliminations.
    shear: Vec<C64>,
    bulk: f64,
    rows: Vec<RowBlocks>,
    /// `M_j(k)` (`U_j+1 = M_j U_j`, `j < top(k) - 1`) of every mode, from `offsets[k]`; `None`
    /// past [`MAX_STORED_TRANSFERS`] (recomputed when needed).
    transfer: Option<Vec<M2>>,
    offsets: Vec<usize>,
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

/// The forward and inverse real transforms of length `n`, planned once per process (a face
/// of a few hundred nodes, factored into large primes, is planned as a Bluestein transform,
/// whose planning costs more than the transform) and shared by every face of that length.
pub(crate) fn real_fft(n: usize) -> (Arc<dyn RealToComplex<f64>>, Arc<dyn ComplexToReal<f64>>) {
    static PLANNER: LazyLock<Mutex<RealFftPlanner<f64>>> =
        LazyLock::new(|| Mutex::new(RealFftPlanner::new()));
    let mut planner = PLANNER.lock().unwrap_or_else(|e| e.into_inner());
    (planner.plan_fft_forward(n), planner.plan_fft_inverse(n))
}

/// `f` with this thread's transform scratch of at least `len` entries (kept between calls:
/// the transforms of one face are called thousands of times per run).
pub(crate) fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [C64]) -> R) -> R {
    thread_local! {
        static SCRATCH: RefCell<Vec<C64>> = const { RefCell::new(Vec::new()) };
    }
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut v) => {
            if v.len() < len {
                v.resize(len, C64::new(0.0, 0.0));
            }
            f(&mut v[..len])
        }
        // a transform inside a transform's callback: a scratch of its own
        Err(_) => f(&mut vec![C64::new(0.0, 0.0); len]),
    })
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
        let rows: Vec<RowBlocks> = row_tangents(mesh)?
            .iter()
            .map(|(kd, kv)| RowBlocks::new(kd, kv))
            .collect();
        let modes = nx / 2 + 1;
        // every mode is eliminated through the whole block: the discrete modes near the Nyquist
        // wavenumber decay far more slowly with depth than `exp(-q y)` in the graded rows (a
        // mode clamped 32 wavelengths down still misses its compliance by 1e-5)
        let top = vec![ny; modes];
        let mut offsets = Vec::with_capacity(modes + 1);
        let mut total = 0;
        for t in &top {
            offsets.push(total);
            total += t.saturating_sub(1);
        }
        offsets.push(total);
        let (r2c, c2r) = real_fft(nx);
        let mut fc = FaceCompliance {
            nx,
            ny,
            c: Vec::with_capacity(modes),
            cyx: Vec::with_capacity(modes),
            face: Vec::with_capacity(modes),
            face_x: Vec::with_capacity(modes),
            shear: (0..modes).map(shear).collect(),
            bulk,
            rows,
            top,
            transfer: None,
            offsets,
            r2c,
            c2r,
        };
        let store = total <= MAX_STORED_TRANSFERS;
        let mut transfer = if store {
            vec![ZERO2; total]
        } else {
            Vec::new()
        };
        let mut scratch = vec![ZERO2; ny];
        for mode in 0..modes {
            let m = if store {
                &mut transfer[fc.offsets[mode]..fc.offsets[mode + 1]]
            } else {
                let n = fc.top[mode].saturating_sub(1);
                &mut scratch[..n]
            };
            let s0 = fc.eliminate(mode, m);
            let mut cy = s0[1][1];
            if !(cy.re > 0.0 && cy.re.is_finite() && cy.im.is_finite()) {
                return None;
            }
            if hermitian {
                cy.im = 0.0;
            }
            fc.c.push(cy);
            fc.cyx.push(s0[1][0]);
            fc.face.push([s0[0][1], cy]);
            fc.face_x.push([s0[0][0], s0[1][0]]);
        }
        if store {
            fc.transfer = Some(transfer);
        }
        Some(fc)
    }

    /// Eliminates mode `k` from its clamped row `top(k)` down to the face: fills `transfer`
    /// (`top(k) - 1` entries, `M_j` at `j`) and returns the face compliance `S_0^-1`.
    fn eliminate(&self, mode: usize, transfer: &mut [M2]) -> M2 {
        let theta = 2.0 * std::f64::consts::PI * mode as f64 / self.nx as f64;
        let e = C64::from_polar(1.0, theta);
        let (g, bulk) = (self.shear[mode], self.bulk);
        let diag = |j: usize| {
            let mut d = self.rows[j].block(DIAG_BOTTOM, g, bulk, e);
            if j > 0 {
                let t = self.rows[j - 1].block(DIAG_TOP, g, bulk, e);
                for p in 0..2 {
                    for q in 0..2 {
                        d[p][q] += t[p][q];
                    }
                }
            }
            d
        };
        let top = self.top[mode];
        // node rows 0 .. top - 1 free, row top clamped; eliminate from the top
        let mut s = diag(top - 1);
        for j in (0..top - 1).rev() {
            let si = inv2(&s);
            let mut mj = mul2(&si, &self.rows[j].block(LOWER, g, bulk, e));
            for row in mj.iter_mut() {
                for v in row.iter_mut() {
                    *v = -*v;
                }
            }
            let add = mul2(&self.rows[j].block(UPPER, g, bulk, e), &mj);
            transfer[j] = mj;
            s = diag(j);
            for p in 0..2 {
                for q in 0..2 {
                    s[p][q] += add[p][q];
                }
            }
        }
        inv2(&s)
    }

    /// The face seen through a linear contact layer of nodal compliance `d` (m per N/m, `>= 0`)
    /// in series: a node's vertical force `F_i` compresses the layer by `d F_i`, so the vertical
    /// operator becomes `C + d I`, i.e. every mode's response `c(k) + d` (the layer is local: the
    /// same for all wavelengths). The horizontal forces' vertical response and the block's own
    /// face and row modes are the block's: the layer changes where the road meets the face,
    /// not how the block deforms under given forces.
    pub fn with_interface(mut self, d: f64) -> FaceCompliance {
        for c in &mut self.c {
            c.re += d;
        }
        self
    }

    /// The complex vertical face responses `c(k)`, `k = 0 ..= nx/2`, and the face's real FFT
    /// plans (forward, inverse): what an operator with its own buffers needs to apply `C`
    /// ([`super::steady_krylov`]).
    pub(crate) fn responses(&self) -> (&[C64], FftPlans) {
        (&self.c, (self.r2c.clone(), self.c2r.clone()))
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
        with_scratch(self.r2c.get_scratch_len(), |scratch| {
            let _ = self.r2c.process_with_scratch(&mut input, &mut out, scratch);
        });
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
        with_scratch(self.c2r.get_scratch_len(), |scratch| {
            let _ = self.c2r.process_with_scratch(&mut spec, &mut out, scratch);
        });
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

    /// `(C F, S F)`: the vertical face displacements of `f` under the full response and under
    /// its symmetric part, from one forward transform.
    pub fn apply_both(&self, f: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let spec = self.spectrum(f);
        let full = spec.iter().zip(&self.c).map(|(s, c)| s * c).collect();
        let sym = spec.iter().zip(&self.c).map(|(s, c)| s * c.re).collect();
        (self.inverse(full), self.inverse(sym))
    }

    /// The inverse of the symmetric part of the whole face's compliance (the circulant of
    /// symbol `1 / Re c(k)`) applied to `f`: the preconditioner of the contact iterations.
    pub fn apply_symmetric_inverse(&self, f: &[f64]) -> Vec<f64> {
        self.multiply(f, |k| C64::new(1.0 / self.c[k].re, 0.0))
    }

    /// `max_k |Im c(k)| / Re c(k)` over the modes the face carries as travelling waves (the
    /// Nyquist term of an even face is real, see [`FaceCompliance::inverse`]): the norm of the
    /// skew part of the compliance in the metric of its symmetric part (0 for an elastic block).
    pub fn skew_ratio(&self) -> f64 {
        let modes = self.c.len();
        let nyquist = self.nx.is_multiple_of(2).then_some(modes - 1);
        self.c
            .iter()
            .enumerate()
            .filter(|(k, _)| Some(*k) != nyquist)
            .map(|(_, c)| (c.im / c.re).abs())
            .fold(0.0, f64::max)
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

    /// Slope `d u_c / d x` (`c` = 0: `u_x`, 1: `u_y`) at the nodes of a face of length
    /// `length` (m) whose modal displacements are `face` ([`FaceCompliance::face_modes`]), by
    /// spectral differentiation (the Nyquist term has none: its derivative vanishes at the
    /// nodes).
    pub(crate) fn face_slope(&self, face: &[[C64; 2]], length: f64, c: usize) -> Vec<f64> {
        let modes = face.len();
        let spec = face
            .iter()
            .enumerate()
            .map(|(k, u)| {
                if k == 0 || (self.nx.is_multiple_of(2) && k == modes - 1) {
                    C64::new(0.0, 0.0)
                } else {
                    u[c] * C64::new(0.0, 2.0 * std::f64::consts::PI * k as f64 / length)
                }
            })
            .collect();
        self.inverse(spec)
    }

    /// Displacements `[u_x, u_y]` of every node row `j = 0 ..= ny` (top clamped: zeros), node
    /// `i` of row `j` at `j nx + i`, under the vertical bottom-node forces `f`.
    pub fn field(&self, f: &[f64]) -> Vec<[f64; 2]> {
        let fs = self.spectrum(f);
        self.field_of_rows(&self.modal_rows(&fs, None, fs.len()))
    }

    /// Modal face displacements `U_0(k)` (`[u_x, u_y]`, unnormalised DFT of the bottom node
    /// row) under the vertical force spectrum `fs` and the optional horizontal one `fxs`.
    pub(crate) fn face_modes(&self, fs: &[C64], fxs: Option<&[C64]>) -> Vec<[C64; 2]> {
        (0..fs.len())
            .map(|k| {
                let mut u = [self.face[k][0] * fs[k], self.face[k][1] * fs[k]];
                if let Some(x) = fxs {
                    u[0] += self.face_x[k][0] * x[k];
                    u[1] += self.face_x[k][1] * x[k];
                }
                u
            })
            .collect()
    }

    /// Calls `visit(k, rows)` for every mode `k` with its modal node-row displacements
    /// `rows[j] = U_j(k)`, `j = 0 ..= top(k)` or fewer (the last one zero: the mode's clamped
    /// row, or the row where it has died out, [`DEPTH_FLOOR`]; every row above carries none of
    /// the mode), under the force spectra `fs` and `fxs`. One mode's
    /// rows at a time: `O(ny)` memory whatever the window.
    pub(crate) fn for_each_mode(
        &self,
        fs: &[C64],
        fxs: Option<&[C64]>,
        mut visit: impl FnMut(usize, &[[C64; 2]]),
    ) {
        self.for_each_mode_of(&[(fs, fxs)], |k, _, rows| visit(k, rows));
    }

    /// [`FaceCompliance::for_each_mode`] for several loads `(fs, fxs)` at once: `visit(k, o,
    /// rows)` for load `o`. Where the transfer blocks are not stored, each mode is eliminated
    /// once for all the loads.
    pub(crate) fn for_each_mode_of(
        &self,
        loads: &[(&[C64], Option<&[C64]>)],
        mut visit: impl FnMut(usize, usize, &[[C64; 2]]),
    ) {
        let faces: Vec<Vec<[C64; 2]>> = loads
            .iter()
            .map(|(fs, fxs)| self.face_modes(fs, *fxs))
            .collect();
        let zero = C64::new(0.0, 0.0);
        let mut rows = vec![[zero; 2]; self.ny + 1];
        let mut scratch = vec![ZERO2; self.ny];
        for k in 0..self.c.len() {
            let top = self.top[k];
            let m: &[M2] = match &self.transfer {
                Some(t) => &t[self.offsets[k]..self.offsets[k + 1]],
                None => {
                    self.eliminate(k, &mut scratch[..top - 1]);
                    &scratch[..top - 1]
                }
            };
            for (o, face) in faces.iter().enumerate() {
                rows[0] = face[k];
                let floor =
                    DEPTH_FLOOR * DEPTH_FLOOR * (rows[0][0].norm_sqr() + rows[0][1].norm_sqr());
                // the rows below which the mode has died out carry none of it (see
                // `DEPTH_FLOOR`)
                let mut last = top;
                for j in 0..top - 1 {
                    let u = apply2(&m[j], &rows[j]);
                    if u[0].norm_sqr() + u[1].norm_sqr() <= floor {
                        last = j + 1;
                        break;
                    }
                    rows[j + 1] = u;
                }
                rows[last] = [zero; 2];
                visit(k, o, &rows[..=last]);
            }
        }
    }

    /// Modal displacements `U_j(k)` of all node rows `j = 0 ..= ny` (the clamped top row and
    /// every row past a mode's clamped row are zero), index `[j][k]`, of the first `modes`
    /// modes, under the force spectra `fs` and `fxs`.
    pub(crate) fn modal_rows(
        &self,
        fs: &[C64],
        fxs: Option<&[C64]>,
        modes: usize,
    ) -> Vec<Vec<[C64; 2]>> {
        let zero = C64::new(0.0, 0.0);
        let mut out = vec![vec![[zero; 2]; modes]; self.ny + 1];
        self.for_each_mode(fs, fxs, |k, rows| {
            if k < modes {
                for (j, u) in rows.iter().enumerate() {
                    out[j][k] = *u;
                }
            }
        });
        out
    }

    /// The displacements of [`FaceCompliance::field`] from modal node rows of every mode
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

    /// Element rows.
    pub fn rows(&self) -> usize {
        self.ny
    }

    /// The clamped node row of mode `k`'s elimination.
    pub fn mode_top(&self, k: usize) -> usize {
        self.top[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layer adds `d F` to the face's vertical displacements, `d` to every mode's
    /// compliance, and lowers the skew ratio to `max |Im c| / (Re c + d)`; the symmetric
    /// inverse is that of the sum.
    #[test]
    fn interface_layer_adds_a_local_compliance() {
        let mesh = BlockMesh::new(1e-2, 1e-2, 32, 1.15);
        let g = |k: usize| C64::new(1e6, 3e5 * (k as f64).min(4.0));
        let plain = FaceCompliance::viscoelastic(&mesh, 1e9, &g).expect("block");
        let d = 0.5 * plain.mode(3);
        let layered = FaceCompliance::viscoelastic(&mesh, 1e9, &g)
            .expect("block")
            .with_interface(d);
        let f: Vec<f64> = (0..32)
            .map(|i| 1.0 + (i as f64 * 0.7).sin() + 0.3 * (i as f64 * 2.1).cos())
            .collect();
        let (a, b) = (plain.apply(&f), layered.apply(&f));
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..32 {
            assert!((b[i] - a[i] - d * f[i]).abs() <= 1e-12 * scale, "node {i}");
        }
        for k in 0..=16 {
            assert!((layered.mode(k) - plain.mode(k) - d).abs() <= 1e-12 * plain.mode(k));
            let c = plain.mode_response(k);
            assert_eq!(layered.mode_response(k).im, c.im);
        }
        let skew = (0..16)
            .map(|k| {
                let c = plain.mode_response(k);
                (c.im / (c.re + d)).abs()
            })
            .fold(0.0, f64::max);
        assert!((layered.skew_ratio() - skew).abs() <= 1e-12 * skew);
        assert!(layered.skew_ratio() < plain.skew_ratio());
        // S^-1 (S F) = F with the layer's symmetric part
        let back = layered.apply_symmetric_inverse(&layered.apply_symmetric(&f));
        for i in 0..32 {
            assert!((back[i] - f[i]).abs() <= 1e-10, "node {i}");
        }
    }
}
