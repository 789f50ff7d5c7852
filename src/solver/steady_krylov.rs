//! Block principal pivoting without a matrix: the contact sets of large faces, each solved by
//! preconditioned GMRES with every product by FFT.
//!
//! The pivoting of [`super::steady_contact`] (Judice and Pires 1994) guesses the contact set
//! `A`, solves the equations of that set exactly, `(C F)_A + w = h_A`, `F = 0` off `A`,
//! `sum F = load`, and flips the nodes that contradict the guess (a negative force on `A`, a
//! penetration off it). The dense pivoting factors `C_AA`; past a few thousand nodes in contact
//! that costs more than the projection method, so here each set is solved matrix-free:
//!
//! * unknowns `F_A = F_0 + Z y`, with `Z` the projected preconditioner of
//!   [`super::polonsky_keer::polonsky_keer_preconditioned`] (the whole face's inverse of the
//!   symmetric part `S`, restricted to `A` and projected onto `sum = 0` in its own metric), so
//!   every iterate carries the load;
//! * right-preconditioned restarted GMRES on `Pi R_A C Z y = Pi (h_A - (C F_0)_A)`, `Pi` the
//!   removal of the mean over `A` (the approach `w` is that mean), so GMRES minimises the true
//!   gap residual of the set. The preconditioned operator is `I + S^-1 N` on the whole face,
//!   the skew part `N` of norm `t` in the `S`-norm: its spectrum lies on the segment
//!   `1 + i [-t, t]`, where GMRES contracts by about `t / (1 + sqrt(1 + t^2))` per iteration
//!   (0.41 at `t = 1`, against `t / sqrt(1 + t^2)` = 0.71 per step of the projection method);
//! * warm starts: the forces of the last set (and of the last road offset or friction round),
//!   so after the first set each solve only corrects the nodes that flipped.
//!
//! A set's solve stops when the rms gap residual over the set is below [`SET_GAP`] times the
//! heights' range and the largest below [`MAX_GAP_RATIO`] times that. A run that needs more than [`MAX_SETS`] sets, or a set solve that stalls,
//! hands over to the projection method (the caller says so in the warnings); every returned
//! solution passes the same certificate as the other methods.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use num_complex::Complex64 as C64;
use realfft::{ComplexToReal, RealToComplex};

use super::face_compliance::FaceCompliance;
use super::steady_contact::{
    CERTIFICATE, ContactMethod, FlipRule, NESTED_ABOVE, PivotFail, SteadyContact, certify,
    coarse_heights, contradictions, fine_forces, height_range, nested_symmetric,
};

/// Most contact sets one run tries before it hands over to the projection method.
pub(super) const MAX_SETS: usize = 40;

/// Rms gap residual over the set (relative to the heights' range) at which a set is solved:
/// the certificate asks for 1e-9 of the complementarity and the penetration.
const SET_GAP: f64 = 1e-11;

/// Times the set tolerances are tightened tenfold when a consistent set fails the
/// certificate.
const MAX_TIGHTENINGS: usize = 2;

/// Largest gap residual of a solved set over its rms target [`SET_GAP`].
const MAX_GAP_RATIO: f64 = 10.0;

/// GMRES restart length.
const RESTART: usize = 40;

/// Most GMRES iterations for one set.
const MAX_SET_ITERATIONS: usize = 2000;

/// The face operators with their own FFT buffers: `C` and the inverse of its symmetric part.
pub(super) struct FaceOps {
    n: usize,
    c: Vec<C64>,
    inv_s: Vec<f64>,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    input: Vec<f64>,
    spec: Vec<C64>,
    scratch: Vec<C64>,
}

impl FaceOps {
    pub(super) fn new(comp: &FaceCompliance) -> FaceOps {
        let (c, (r2c, c2r)) = comp.responses();
        FaceOps::with(comp.nodes(), c.to_vec(), r2c, c2r)
    }

    fn with(
        n: usize,
        c: Vec<C64>,
        r2c: Arc<dyn RealToComplex<f64>>,
        c2r: Arc<dyn ComplexToReal<f64>>,
    ) -> FaceOps {
        let scratch = r2c.get_scratch_len().max(c2r.get_scratch_len());
        FaceOps {
            n,
            inv_s: c.iter().map(|c| 1.0 / c.re).collect(),
            c,
            input: r2c.make_input_vec(),
            spec: r2c.make_output_vec(),
            scratch: vec![C64::new(0.0, 0.0); scratch],
            r2c,
            c2r,
        }
    }

    /// The same operator on a face of `nc <= n` nodes: its low modes, each node
    /// standing for `n / nc` of the fine ones (the coarse DFT of the forces matches the fine
    /// one on the shared modes).
    pub(super) fn coarse(&self, nc: usize) -> FaceOps {
        let ratio = nc as f64 / self.n as f64;
        let c = (0..=nc / 2).map(|k| self.c[k] * ratio).collect();
        let (r2c, c2r) = super::face_compliance::real_fft(nc);
        FaceOps::with(nc, c, r2c, c2r)
    }

    /// The operator of the real parts of the mode symbol: the symmetric part `S` (its
    /// `precondition` is then `S^-1` too).
    pub(super) fn symmetric_part(&self) -> FaceOps {
        let c = self.c.iter().map(|c| C64::new(c.re, 0.0)).collect();
        FaceOps::with(self.n, c, self.r2c.clone(), self.c2r.clone())
    }

    /// `out = K f`, `K` the circulant of the mode symbol `symbol(k)`.
    fn multiply(&mut self, f: &[f64], out: &mut [f64], symbol: impl Fn(&FaceOps, usize) -> C64) {
        self.input.copy_from_slice(f);
        // lengths match by construction
        let _ = self
            .r2c
            .process_with_scratch(&mut self.input, &mut self.spec, &mut self.scratch);
        for k in 0..self.spec.len() {
            let s = symbol(self, k);
            self.spec[k] *= s;
        }
        self.spec[0].im = 0.0;
        if self.n.is_multiple_of(2) {
            let last = self.spec.len() - 1;
            self.spec[last].im = 0.0;
        }
        let _ = self
            .c2r
            .process_with_scratch(&mut self.spec, out, &mut self.scratch);
        let scale = 1.0 / self.n as f64;
        out.iter_mut().for_each(|v| *v *= scale);
    }

    /// `out = C f`.
    pub(super) fn apply(&mut self, f: &[f64], out: &mut [f64]) {
        self.multiply(f, out, |o, k| o.c[k]);
    }

    /// `out = C f` less its mean mode (a constant: the set's equations hold up to one, the
    /// approach, and on a thick block it is large enough that its round-off would floor their
    /// residual).
    fn apply_without_mean(&mut self, f: &[f64], out: &mut [f64]) {
        self.multiply(
            f,
            out,
            |o, k| if k == 0 { C64::new(0.0, 0.0) } else { o.c[k] },
        );
    }

    /// `out = S^-1 f`.
    pub(super) fn precondition(&mut self, f: &[f64], out: &mut [f64]) {
        self.multiply(f, out, |o, k| C64::new(o.inv_s[k], 0.0));
    }
}

/// One contact set's linear system: its nodes, and the buffers of the whole face.
struct SetSystem<'a> {
    idx: &'a [usize],
    full: Vec<f64>,
    out: Vec<f64>,
    /// `P 1` on the set (`P = R_A S^-1 R_A`) and its sum
    p_one: Vec<f64>,
    s_one: f64,
}

impl<'a> SetSystem<'a> {
    fn new(ops: &mut FaceOps, idx: &'a [usize]) -> SetSystem<'a> {
        let n = ops.n;
        let mut s = SetSystem {
            idx,
            full: vec![0.0; n],
            out: vec![0.0; n],
            p_one: Vec::new(),
            s_one: 0.0,
        };
        let ones = vec![1.0; idx.len()];
        s.p_one = s.precondition_raw(ops, &ones);
        s.s_one = s.p_one.iter().sum();
        s
    }

    fn scatter(&mut self, v: &[f64]) {
        self.full.iter_mut().for_each(|x| *x = 0.0);
        for (r, &i) in self.idx.iter().enumerate() {
            self.full[i] = v[r];
        }
    }

    fn gather(&self) -> Vec<f64> {
        self.idx.iter().map(|&i| self.out[i]).collect()
    }

    fn precondition_raw(&mut self, ops: &mut FaceOps, v: &[f64]) -> Vec<f64> {
        self.scatter(v);
        ops.precondition(&self.full, &mut self.out);
        self.gather()
    }

    /// `Z v`: the preconditioned force correction, of zero sum.
    fn z(&mut self, ops: &mut FaceOps, v: &[f64]) -> Vec<f64> {
        let mut p = self.precondition_raw(ops, v);
        let lambda = if self.s_one != 0.0 {
            p.iter().sum::<f64>() / self.s_one
        } else {
            0.0
        };
        p.iter_mut()
            .zip(&self.p_one)
            .for_each(|(p, o)| *p -= lambda * o);
        p
    }

    /// `(C F)_A` of forces `x` on the set, up to a constant.
    fn c(&mut self, ops: &mut FaceOps, x: &[f64]) -> Vec<f64> {
        self.scatter(x);
        ops.apply_without_mean(&self.full, &mut self.out);
        self.gather()
    }
}

fn remove_mean(v: &mut [f64]) {
    let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
    v.iter_mut().for_each(|x| *x -= m);
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The forces on the set `idx` (starting from `x`, which carries the load) whose gaps over the
/// set are equal to an rms of `gap_tol`, by restarted right-preconditioned GMRES; the
/// iterations it took. `Err` when it stalls or is cancelled.
fn solve_set(
    ops: &mut FaceOps,
    heights: &[f64],
    idx: &[usize],
    mut x: Vec<f64>,
    gap_tol: f64,
    cancel: &AtomicBool,
) -> Result<(Vec<f64>, usize), PivotFail> {
    let m = idx.len();
    let mut sys = SetSystem::new(ops, idx);
    let h: Vec<f64> = idx.iter().map(|&i| heights[i]).collect();
    // rms `gap_tol` in the 2-norm GMRES minimises, tightened while the largest gap is above
    // `MAX_GAP_RATIO gap_tol` (the certificate bounds the largest penetration)
    let rms = gap_tol * (m as f64).sqrt();
    let mut target = rms;
    let residual = |sys: &mut SetSystem, ops: &mut FaceOps, x: &[f64]| -> Vec<f64> {
        let mut r: Vec<f64> = h.iter().zip(sys.c(ops, x)).map(|(h, u)| h - u).collect();
        remove_mean(&mut r);
        r
    };
    let mut iterations = 0;
    let mut last = f64::INFINITY;
    loop {
        let r = residual(&mut sys, ops, &x);
        let beta = dot(&r, &r).sqrt();
        let largest = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if beta <= rms && largest <= MAX_GAP_RATIO * gap_tol {
            return Ok((x, iterations));
        }
        if beta <= target {
            target = beta * 0.5 * (MAX_GAP_RATIO * gap_tol / largest).min(1.0);
        }
        if !beta.is_finite() {
            return Err(PivotFail::Stalled(format!(
                "a set of {m} nodes: a residual of {beta}"
            )));
        }
        // a restart that gained less than a tenth: at the round-off floor of the largest gap
        // (the rms met: the certificate decides), or not converging
        if iterations > 0 && beta > 0.9 * last && beta <= rms {
            return Ok((x, iterations));
        }
        if iterations > 0 && beta > 0.9 * last {
            return Err(PivotFail::Stalled(format!(
                "GMRES on a set of {m} nodes stalled at {:.1e} times its gap target",
                beta / target
            )));
        }
        last = beta;
        if iterations >= MAX_SET_ITERATIONS {
            return Err(PivotFail::Stalled(format!(
                "{iterations} GMRES iterations on a set of {m} nodes"
            )));
        }
        let mut basis: Vec<Vec<f64>> = vec![r.iter().map(|v| v / beta).collect()];
        // Hessenberg columns after the rotations, the rotations, and the residual vector
        let mut hess: Vec<Vec<f64>> = Vec::new();
        let mut rot: Vec<(f64, f64)> = Vec::new();
        let mut g = vec![beta];
        for j in 0..RESTART {
            if cancel.load(Ordering::Relaxed) {
                return Err(PivotFail::Cancelled);
            }
            iterations += 1;
            let zv = sys.z(ops, &basis[j]);
            let mut w = sys.c(ops, &zv);
            remove_mean(&mut w);
            let mut col = vec![0.0; j + 2];
            for (i, b) in basis.iter().enumerate() {
                let hij = dot(&w, b);
                col[i] = hij;
                w.iter_mut().zip(b).for_each(|(w, b)| *w -= hij * b);
            }
            let norm = dot(&w, &w).sqrt();
            col[j + 1] = norm;
            for (i, &(cs, sn)) in rot.iter().enumerate() {
                let (a, b) = (col[i], col[i + 1]);
                col[i] = cs * a + sn * b;
                col[i + 1] = -sn * a + cs * b;
            }
            let (a, b) = (col[j], col[j + 1]);
            let d = a.hypot(b);
            let (cs, sn) = if d > 0.0 { (a / d, b / d) } else { (1.0, 0.0) };
            col[j] = d;
            col[j + 1] = 0.0;
            rot.push((cs, sn));
            let gj = g[j];
            g[j] = cs * gj;
            g.push(-sn * gj);
            hess.push(col);
            let converged = g[j + 1].abs() <= target;
            if converged || norm <= f64::MIN_POSITIVE || j + 1 == RESTART {
                break;
            }
            basis.push(w.iter().map(|v| v / norm).collect());
        }
        // y from the triangle, then x += Z (V y)
        let k = hess.len();
        let mut y = vec![0.0; k];
        for i in (0..k).rev() {
            let mut s = g[i];
            for (jj, yj) in y.iter().enumerate().skip(i + 1) {
                s -= hess[jj][i] * yj;
            }
            y[i] = if hess[i][i] != 0.0 {
                s / hess[i][i]
            } else {
                0.0
            };
        }
        let mut vy = vec![0.0; m];
        for (b, yj) in basis.iter().zip(&y) {
            vy.iter_mut().zip(b).for_each(|(v, b)| *v += yj * b);
        }
        let dz = sys.z(ops, &vy);
        x.iter_mut().zip(&dz).for_each(|(x, d)| *x += d);
    }
}

/// Block principal pivoting from the forces `start` (their positive nodes are the first set),
/// every set solved by [`solve_set`]. Same flip rule as the dense pivoting; past [`MAX_SETS`]
/// sets it stalls. `iterations` of the result counts the GMRES iterations, `projection_steps`
/// stays 0.
pub(super) fn krylov_pivoting(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    start: Option<&[f64]>,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<SteadyContact, PivotFail> {
    let mut ops = FaceOps::new(comp);
    let (c, coarse) = match start {
        Some(f) => (pivot_sets(&mut ops, heights, load, f, tol, cancel)?, 0),
        None => nested(&mut ops, heights, load, tol, cancel)?,
    };
    Ok(SteadyContact {
        iterations: c.iterations + coarse,
        ..c
    })
}

/// A cold solve: on a face above [`NESTED_ABOVE`] nodes, first the same problem on a face of a
/// quarter of the nodes (the operator's low modes, the heights sampled, recursively), whose
/// forces, interpolated, start the pivoting on the whole face; below it, from the symmetric
/// part's solution (Polonsky-Keer). Returns the solution and the GMRES iterations of the coarser faces.
fn nested(
    ops: &mut FaceOps,
    heights: &[f64],
    load: f64,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<(SteadyContact, usize), PivotFail> {
    let n = heights.len();
    if n <= NESTED_ABOVE || !n.is_multiple_of(4) {
        // the coarsest face: from the symmetric part's contact (Polonsky-Keer)
        let f = nested_symmetric(ops, heights, load, tol.min(1e-6), cancel).map_err(|e| {
            if e == "cancelled" {
                PivotFail::Cancelled
            } else {
                PivotFail::Stalled(format!("the symmetric start: {e}"))
            }
        })?;
        return Ok((pivot_sets(ops, heights, load, &f, tol, cancel)?, 0));
    }
    let nc = n / 4;
    let hc = coarse_heights(heights, nc);
    let (c, deeper) = nested(&mut ops.coarse(nc), &hc, load, tol, cancel)?;
    let f = fine_forces(&c.force, n, load);
    let fine = pivot_sets(ops, heights, load, &f, tol, cancel)?;
    Ok((fine, deeper + c.iterations))
}

/// [`krylov_pivoting`] on the operator `ops` from the forces `start`.
fn pivot_sets(
    ops: &mut FaceOps,
    heights: &[f64],
    load: f64,
    start: &[f64],
    tol: f64,
    cancel: &AtomicBool,
) -> Result<SteadyContact, PivotFail> {
    let n = heights.len();
    let range = height_range(heights);
    let mut gap_tol = tol * range;
    let mut force_tol = 1e-10 * load / n as f64;
    let set_gap = SET_GAP * range;
    let mut tightened = 0;
    let mut f: Vec<f64> = start.iter().map(|v| v.max(0.0)).collect();
    let mut active: Vec<bool> = f.iter().map(|v| *v > 0.0).collect();
    if !active.iter().any(|a| *a) {
        let top = (0..n)
            .max_by(|a, b| heights[*a].total_cmp(&heights[*b]))
            .unwrap_or(0);
        active[top] = true;
    }
    let mut rule = FlipRule::new();
    let mut iterations = 0;
    let mut u = vec![0.0; n];
    for _ in 0..MAX_SETS {
        let idx: Vec<usize> = (0..n).filter(|i| active[*i]).collect();
        let m = idx.len();
        // the last forces on the set, shifted to carry the load
        let mut x: Vec<f64> = idx.iter().map(|&i| f[i]).collect();
        let shift = (load - x.iter().sum::<f64>()) / m as f64;
        x.iter_mut().for_each(|v| *v += shift);
        let (x, its) = solve_set(ops, heights, &idx, x, set_gap, cancel)?;
        iterations += its;
        f.iter_mut().for_each(|v| *v = 0.0);
        for (r, &i) in idx.iter().enumerate() {
            f[i] = x[r];
        }
        ops.apply(&f, &mut u);
        let (gap, _, _) = certify(&u, heights, load, &f);
        let bad = contradictions(&active, &f, &gap, force_tol, gap_tol);
        if bad.is_empty() {
            let force: Vec<f64> = f.iter().map(|v| v.max(0.0)).collect();
            ops.apply(&force, &mut u);
            let (gap, w, residuals) = certify(&u, heights, load, &force);
            if residuals.max() > CERTIFICATE {
                // the set is consistent within tolerances that the certificate does not
                // leave room for (a penetration or a force just inside them): tighter ones
                if tightened < MAX_TIGHTENINGS {
                    tightened += 1;
                    gap_tol *= 0.1;
                    force_tol *= 0.1;
                    continue;
                }
                return Err(PivotFail::Stalled(format!(
                    "its contact set of {m} nodes solves to a residual of {:.1e} (penetration \
                     {:.1e}, tension {:.1e}, complementarity {:.1e}, load {:.1e})",
                    residuals.max(),
                    residuals.penetration,
                    residuals.tension,
                    residuals.complementarity,
                    residuals.load
                )));
            }
            return Ok(SteadyContact {
                force,
                gap,
                approach: w,
                iterations,
                projection_steps: 0,
                method: ContactMethod::KrylovPivoting,
                residuals,
                warnings: Vec::new(),
            });
        }
        rule.flip(&mut active, &bad);
        // nodes that left the set carry no force into the next
        for i in 0..n {
            if !active[i] || f[i] < 0.0 {
                f[i] = 0.0;
            }
        }
    }
    Err(PivotFail::Stalled(format!(
        "{MAX_SETS} contact sets without a consistent one"
    )))
}

#[cfg(test)]
mod tests {
    use super::super::mesh::BlockMesh;
    use super::super::steady_contact::{
        ContactCache, ContactResiduals, pivoting, projection, steady_contact,
    };
    use super::*;

    /// A block of `nx` columns sliding at 5 cm/s on an SLS (`G_eq` 1 MPa, `G_1` = `g_1`,
    /// `tau` 1 ms) over 10 mm: the modes near the loss peak are strongly skewed (`t` 1.5 for
    /// `g_1` = 10 MPa).
    fn face(nx: usize, g_1: f64) -> FaceCompliance {
        let mesh = BlockMesh::new(1e-2, 5e-3, nx, 1.15);
        let (g_eq, tau, v) = (1e6, 1e-3, 0.05);
        let g = move |k: usize| {
            let omega = 2.0 * std::f64::consts::PI * k as f64 * v / 1e-2;
            let iwt = C64::new(0.0, omega * tau);
            C64::new(g_eq, 0.0) + iwt / (1.0 + iwt) * g_1
        };
        FaceCompliance::viscoelastic(&mesh, 1e9, &g).expect("block")
    }

    /// A rough periodic line (deterministic phases, amplitudes falling like `q^-1.8`), its
    /// highest point at 0, moved on by `shift` node spacings.
    fn heights(nx: usize, shift: f64) -> Vec<f64> {
        let h: Vec<f64> = (0..nx)
            .map(|i| {
                let x = (i as f64 - shift) / nx as f64;
                (1..200)
                    .map(|k| {
                        let phase = (k as f64 * 2.399_963).rem_euclid(std::f64::consts::TAU);
                        2e-4 * (k as f64).powf(-1.8)
                            * (std::f64::consts::TAU * k as f64 * x + phase).cos()
                    })
                    .sum::<f64>()
            })
            .collect();
        let top = h.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        h.iter().map(|z| z - top).collect()
    }

    fn difference(a: &[f64], b: &[f64], load: f64) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / load
    }

    fn certified(r: &ContactResiduals) {
        assert!(r.max() <= CERTIFICATE, "residuals {r:?}");
    }

    /// On a face small enough for the dense pivoting, the matrix-free pivoting finds the same
    /// forces (to the certificate) from the symmetric start, and again, in fewer iterations,
    /// from the last solution moved with the road by a quarter node (the warm start of the
    /// next road offset).
    #[test]
    fn matrix_free_pivoting_matches_the_dense_pivoting() {
        let nx = 2048;
        let (comp, h) = (face(nx, 1e7), heights(nx, 0.0));
        assert!(comp.skew_ratio() > 1.0, "skew {}", comp.skew_ratio());
        let load = 0.1e6 * 1e-2;
        let cancel = AtomicBool::new(false);
        let k = krylov_pivoting(&comp, &h, load, None, 1e-9, &cancel)
            .unwrap_or_else(|_| panic!("matrix-free pivoting"));
        certified(&k.residuals);
        assert_eq!(k.method, ContactMethod::KrylovPivoting);
        let m = k.force.iter().filter(|f| **f > 0.0).count();
        assert!(m > 100 && m < nx / 2, "{m} nodes in contact");
        let set: Vec<bool> = k.force.iter().map(|f| *f > 0.0).collect();
        let d = pivoting(
            &comp,
            &h,
            load,
            &set,
            1e-9,
            &cancel,
            &mut ContactCache::default(),
        )
        .unwrap_or_else(|_| panic!("dense pivoting"));
        certified(&d.residuals);
        assert!(difference(&k.force, &d.force, load) < 1e-8);
        // the next offset: the road a quarter node on, from the forces moved with it
        let moved = heights(nx, 0.25);
        let start: Vec<f64> = (0..nx)
            .map(|i| 0.75 * k.force[i] + 0.25 * k.force[(i + nx - 1) % nx])
            .collect();
        let warm = krylov_pivoting(&comp, &moved, load, Some(&start), 1e-9, &cancel)
            .unwrap_or_else(|_| panic!("warm"));
        certified(&warm.residuals);
        assert!(
            warm.iterations < k.iterations,
            "{} vs {}",
            warm.iterations,
            k.iterations
        );
        let dense = steady_contact(
            &comp,
            &moved,
            load,
            None,
            1e-9,
            &cancel,
            &mut Default::default(),
        )
        .expect("steady contact");
        assert!(difference(&warm.force, &dense.force, load) < 1e-8);
    }

    /// Past `NESTED_ABOVE` nodes a cold solve starts from the coarser faces; it agrees with the
    /// projection method (the certain method it falls back to) to the certificate.
    #[test]
    fn nested_cold_start_matches_the_projection_method() {
        let nx = 4 * NESTED_ABOVE;
        let (comp, h) = (face(nx, 2e6), heights(nx, 0.0));
        assert!(comp.skew_ratio() > 0.4, "skew {}", comp.skew_ratio());
        let load = 0.1e6 * 1e-2;
        let cancel = AtomicBool::new(false);
        let k = krylov_pivoting(&comp, &h, load, None, 1e-9, &cancel)
            .unwrap_or_else(|_| panic!("matrix-free pivoting"));
        certified(&k.residuals);
        let m = k.force.iter().filter(|f| **f > 0.0).count();
        assert!(m > 2000, "{m} nodes in contact");
        let p = projection(&comp, &h, load, None, 1e-9, &cancel).expect("projection");
        certified(&p.residuals);
        assert!(difference(&k.force, &p.force, load) < 1e-7);
        // the front door takes this path and says nothing
        let c = steady_contact(
            &comp,
            &h,
            load,
            None,
            1e-9,
            &cancel,
            &mut Default::default(),
        )
        .expect("steady contact");
        assert_eq!(c.method, ContactMethod::KrylovPivoting);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
    }
}
