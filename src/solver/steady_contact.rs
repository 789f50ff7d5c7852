//! The steady contact on the face: the linear complementarity problem of steady sliding.
//!
//! Small-slope kinematics as in the condensed elastic solver: vertical nodal forces `F_i >= 0`
//! at the reference positions, gap `g = w + C F + C_x T - h >= 0`, `g F = 0`, `sum F = p0 L`,
//! with `C` the circulant vertical face response (no longer symmetric: the delay of the rubber
//! shifts the pressure towards the asperities' flanks that meet it) and `T` the horizontal nodal
//! forces of a local friction law (the caller folds `C_x T` into the heights). Equivalently
//! the variational inequality: find `F` in `K = {F >= 0, sum F = load}` with
//! `(C F - h) . (F' - F) >= 0` for all `F'` in `K` (`w` is the multiplier of the load).
//!
//! `C` is real circulant with the mode symbol `c(k)`; its symmetric part `S` has the symbol
//! `Re c(k) > 0` (the block stores and dissipates energy, it never gives any back) and its
//! skew part `N` the symbol `i Im c(k)`. The operator is therefore strongly monotone in the
//! `S`-norm, with `S^-1/2 C S^-1/2 = I + S^-1/2 N S^-1/2`, a skew part of norm
//! `t = max_k |Im c(k)| / Re c(k)` (the circulants commute).
//!
//! **Methods, in order.** A full contact by Fourier division; small expected contact sets by
//! block principal pivoting with a dense LU (below); larger ones, and every cold start on a
//! face above `NESTED_ABOVE` (8192) nodes, by the same pivoting with each set solved matrix-free by
//! GMRES (`steady_krylov.rs`); the projection method below as the fallback.
//!
//! **Fallback: the projection method in the `S`-norm** (Cohen's auxiliary problem principle),
//! matrix-free: `F_(m+1) = P_K^S(F_m - gamma S^-1 (C F_m - h))`, i.e. each step is the
//! symmetric contact problem `min 1/2 F.S F - F.h'`, `h' = S F_m - gamma (C F_m - h)`, over
//! `K`, solved by the Polonsky-Keer conjugate gradient ([`super::polonsky_keer`]) warm-started
//! from `F_m`, every product by FFT (`O(N log N)`, no matrix of the contact set). The
//! projection is nonexpansive in the `S`-norm, so the error contracts by
//! `sqrt((1 - gamma)^2 + gamma^2 t^2)` per step; `gamma = 1 / (1 + t^2)` gives
//! `t / sqrt(1 + t^2) < 1`: convergence is guaranteed for every compound, at a rate known in
//! advance (0.37 per step at `t = 0.4`, 0.71 at `t = 1`). The iteration is accelerated by
//! Anderson mixing of the last few steps, safeguarded: an accelerated iterate is kept only
//! while the fixed-point residual keeps falling, otherwise the plain (guaranteed) step is taken
//! from the best iterate; the plain steps alone reach the tolerance within the iterations the
//! rate gives. Warm starts: the caller passes the last offset's or velocity's forces.
//!
//! **Small sets: block principal pivoting** (Judice and Pires 1994, with Murty's single-pivot
//! rule as the safeguard), a dense LU of the contact set per iteration, where it is faster
//! (expected contact sets, the warm start's or on a cold start the symmetric part's, of up
//! to [`MAX_DENSE`] nodes, up to [`dense_limit`] on larger faces); a pivoting run that exceeds its iteration budget
//! or fails its certificate hands over to a certain method, and the result says so in its
//! warnings: on a face of at most [`MAX_DENSE`] nodes a dense primal-dual interior-point method
//! (globally convergent for this strictly monotone problem; the pivoting finishes from its
//! contact set), otherwise the projection method.
//! A full contact is solved by Fourier division.
//!
//! **Certificate.** Every solution is checked against the nonsymmetric problem itself
//! ([`ContactResiduals`]: penetration, tension, complementarity and load, each relative) and
//! the residuals are kept in the result; a solution above [`CERTIFICATE`] is refused.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};

use faer::Mat;
use faer::linalg::solvers::Solve;
use num_complex::Complex64 as C64;

use super::face_compliance::FaceCompliance;
use super::polonsky_keer::polonsky_keer_preconditioned;
use super::steady_krylov::{FaceOps, krylov_pivoting};

/// Largest contact set solved by block principal pivoting (dense LU of the set) on a face of
/// up to 4096 nodes: above it the matrix-free projection method is faster
/// (`examples/bench_steady_contact.rs`). Larger faces raise it ([`dense_limit`]).
pub const MAX_DENSE: usize = 600;

/// The most a larger face raises [`MAX_DENSE`] to (a dense LU of 1500 nodes: about 0.15 s).
const MAX_DENSE_LARGE: usize = 1500;

/// Largest contact set solved by block principal pivoting on a face of `n` nodes. A pivoting
/// iteration costs a dense LU, `m^3 / 3`; the projection method a few hundred products of
/// `O(n log n)`: the sizes where the two cost the same grow like `(n log n)^(1/3)`. On the
/// default scene's whole band (32 000 nodes, 909 in contact) the pivoting took 0.10 s an offset
/// (3 to 4 iterations) against 0.36 to 0.90 s for the projection method.
pub fn dense_limit(n: usize) -> usize {
    if n <= 4096 {
        return MAX_DENSE;
    }
    let scale = (n as f64 * (n as f64).log2() / (4096.0 * 12.0)).cbrt();
    ((MAX_DENSE as f64 * scale) as usize).min(MAX_DENSE_LARGE)
}

/// Largest relative residual ([`ContactResiduals::max`]) a solution may have.
pub const CERTIFICATE: f64 = 1e-9;

/// Largest face accepted (surface nodes), the size the projection method was benchmarked to.
pub const MAX_NODES: usize = super::problem::MAX_FACE_NODES;

/// Inner tolerance floor (relative to the heights' range) of the projection steps: with the
/// step's gaps `gamma` times the problem's, a floor of `1e-11 gamma` certifies to about 1e-10.
const INNER_FLOOR: f64 = 1e-11;

/// Loosest inner tolerance of the first projection steps (far from the fixed point, a rough
/// projection moves as far as an exact one).
const INNER_CAP: f64 = 1e-7;

/// An accelerated iterate is dropped (plain steps from the best) when its fixed-point residual
/// exceeds the best one by this factor (below it: the inner solves' noise).
const SAFEGUARD: f64 = 2.0;

/// Fixed-point change (relative to the load) below which a projection iterate is certified.
const CERTIFY_BELOW: f64 = 1e-8;

/// Past the direct solve, Anderson mixing of this many previous steps.
const ANDERSON_DEPTH: usize = 5;

/// Relative residuals of a contact solution of the nonsymmetric problem, with `H` the range of
/// the heights and `n` the nodes: `penetration = max(-g_i)^+ / H`, `tension =
/// max(-F_i)^+ / (load / n)`, `complementarity = sum F_i |g_i| / (load H)`, `load =
/// |sum F - load| / load`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactResiduals {
    pub penetration: f64,
    pub tension: f64,
    pub complementarity: f64,
    pub load: f64,
}

impl ContactResiduals {
    /// The largest of the four.
    pub fn max(&self) -> f64 {
        self.penetration
            .max(self.tension)
            .max(self.complementarity)
            .max(self.load)
    }
}

/// How a steady contact was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactMethod {
    /// Every node in contact, by Fourier division.
    FullContact,
    /// Block principal pivoting with dense LU of the contact set.
    Pivoting,
    /// Block principal pivoting with each contact set solved by GMRES
    /// (`steady_krylov.rs`).
    KrylovPivoting,
    /// The matrix-free projection method.
    Projection,
    /// The dense interior-point method (the pivoting's fallback on small faces).
    InteriorPoint,
}

/// The converged steady contact on the face.
#[derive(Debug, Clone)]
pub struct SteadyContact {
    /// Vertical bottom-node forces (N/m), nonnegative.
    pub force: Vec<f64>,
    /// Gaps (m), zero on the contact nodes to round-off.
    pub gap: Vec<f64>,
    /// Plate displacement `w` (m).
    pub approach: f64,
    /// Iterations: dense solves (pivoting), or inner conjugate-gradient iterations (projection).
    pub iterations: usize,
    /// Outer steps of the projection method (0 otherwise).
    pub projection_steps: usize,
    pub method: ContactMethod,
    pub residuals: ContactResiduals,
    /// What the solve had to do beyond its first method (a fallback), for the diagnostics.
    pub warnings: Vec<String>,
}

/// Range of the heights (m), at least the smallest positive number.
pub(super) fn height_range(heights: &[f64]) -> f64 {
    let hi = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = heights.iter().copied().fold(f64::INFINITY, f64::min);
    (hi - lo).max(f64::MIN_POSITIVE)
}

/// Gaps, approach and residuals of the forces `f` (any sign) against `C` (`u = C f` given).
/// The approach is the mean of `h - u` over the loaded nodes (the plate position that closes
/// their gaps in the mean); with no loaded node, the one that closes the highest point.
pub(super) fn certify(
    u: &[f64],
    heights: &[f64],
    load: f64,
    f: &[f64],
) -> (Vec<f64>, f64, ContactResiduals) {
    let n = heights.len();
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..n {
        if f[i] > 0.0 {
            sum += heights[i] - u[i];
            count += 1;
        }
    }
    let w = if count > 0 {
        sum / count as f64
    } else {
        (0..n)
            .map(|i| heights[i] - u[i])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let gap: Vec<f64> = (0..n).map(|i| w + u[i] - heights[i]).collect();
    let range = height_range(heights);
    let total: f64 = f.iter().sum();
    let res = ContactResiduals {
        penetration: gap.iter().map(|g| (-g).max(0.0)).fold(0.0, f64::max) / range,
        tension: f.iter().map(|v| (-v).max(0.0)).fold(0.0, f64::max) / (load / n as f64),
        complementarity: f
            .iter()
            .zip(&gap)
            .map(|(f, g)| f.abs() * g.abs())
            .sum::<f64>()
            / (load * range),
        load: (total - load).abs() / load,
    };
    (gap, w, res)
}

/// What the pivoting keeps between the contact solves of one face compliance (the friction
/// rounds and road offsets of a steady solve): the face's circulant column and the LU of the
/// last contact set, reused while the set is the same (a friction round changes only the
/// heights, so its contact usually solves with the last round's factors). One cache per
/// [`FaceCompliance`].
#[derive(Default)]
pub struct ContactCache {
    col: Option<Vec<f64>>,
    lu: Option<(Vec<usize>, faer::linalg::solvers::PartialPivLu<f64>)>,
}

/// The steady contact `F >= 0`, `sum F = load`, `g = w + C F - h >= 0`, `g F = 0` (`C` =
/// `comp`'s vertical response, `h` = `heights`), started from the forces `start` (e.g. the
/// last road offset's; `None`: the solution of the symmetric part). `tol` is the inner
/// tolerance scale of the iterations; every returned solution is certified to
/// [`CERTIFICATE`].
/// `cache` keeps the pivoting's factors between the solves of one face ([`ContactCache`]).
pub fn steady_contact(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    start: Option<&[f64]>,
    tol: f64,
    cancel: &AtomicBool,
    cache: &mut ContactCache,
) -> Result<SteadyContact, String> {
    let n = heights.len();
    if n > MAX_NODES {
        return Err(format!(
            "{n} surface nodes: more than the {MAX_NODES} the steady contact solver was \
             benchmarked for (shorten the window, add scales.cutoffs or lengthen \
             scales.shortest_wavelength)"
        ));
    }
    // every node in contact: one Fourier division, the solution when no force pulls
    let (f, _) = full_contact(comp, heights, load);
    if f.iter().all(|v| *v >= 0.0) {
        let u = comp.apply(&f);
        let (gap, w, residuals) = certify(&u, heights, load, &f);
        if residuals.max() <= CERTIFICATE {
            return Ok(SteadyContact {
                force: f,
                gap,
                approach: w,
                iterations: 1,
                projection_steps: 0,
                method: ContactMethod::FullContact,
                residuals,
                warnings: Vec::new(),
            });
        }
    }
    let mut warnings = Vec::new();
    // a cold solve starts from the symmetric part's solution: its contact set tells whether
    // the pivoting (small sets, however large the face) or the projection method comes first
    // (past NESTED_ABOVE nodes the matrix-free pivoting starts from coarser faces instead)
    let cold: Option<Vec<f64>> = if start.is_none() && n <= NESTED_ABOVE {
        Some(symmetric_start(comp, heights, load, tol, cancel)?)
    } else {
        None
    };
    let given = start;
    let start = start.or(cold.as_deref());
    let set: Vec<bool> = match start {
        Some(f) => f.iter().map(|v| *v > 0.0).collect(),
        None => Vec::new(),
    };
    let m = set.iter().filter(|a| **a).count();
    if start.is_some() && m <= dense_limit(n) {
        match pivoting(comp, heights, load, &set, tol, cancel, cache) {
            Ok(c) => return Ok(c),
            Err(PivotFail::Cancelled) => return Err("cancelled".into()),
            Err(PivotFail::Stalled(why)) if n <= MAX_DENSE => {
                // the fast certain method of a small face: a path-following interior point;
                // where its certificate fails (ill-conditioned faces: glassy-to-rubbery ratios
                // near 1000), the projection method, whose contraction is proven
                match interior_point(comp, heights, load, tol, cancel) {
                    Ok(mut c) => {
                        c.warnings.push(format!(
                            "steady contact: block principal pivoting stopped ({why}); solved by \
                             the interior-point method instead"
                        ));
                        return Ok(c);
                    }
                    Err(e) if e == "cancelled" => return Err(e),
                    Err(e) => warnings.push(format!(
                        "steady contact: block principal pivoting stopped ({why}) and the \
                         interior-point method failed ({e}); solved by the projection method \
                         instead"
                    )),
                }
            }
            Err(PivotFail::Stalled(why)) => warnings.push(format!(
                "steady contact: block principal pivoting stopped ({why}); solved by the \
                 projection method instead"
            )),
        }
    }
    // large sets: the pivoting with matrix-free set solves, from the given start's forces
    // or, cold, nested from coarser faces
    match krylov_pivoting(comp, heights, load, given, tol, cancel) {
        Ok(mut c) => {
            c.warnings.splice(0..0, warnings);
            return Ok(c);
        }
        Err(PivotFail::Cancelled) => return Err("cancelled".into()),
        Err(PivotFail::Stalled(why)) => warnings.push(format!(
            "steady contact: the matrix-free pivoting stopped ({why}); solved by the \
             projection method instead"
        )),
    }
    let mut c = projection(comp, heights, load, start, tol, cancel).map_err(|e| {
        if warnings.is_empty() || e == "cancelled" {
            e
        } else {
            format!("{e} (after: {})", warnings.join("; "))
        }
    })?;
    c.warnings.splice(0..0, warnings);
    Ok(c)
}

/// The first column of the face's circulant compliance on `n` nodes: `(C f)_i = sum_j
/// col[(i - j) mod n] f_j`, the dense methods' matrix entries.
fn circulant_column(comp: &FaceCompliance, n: usize) -> Vec<f64> {
    let mut e0 = vec![0.0; n];
    e0[0] = 1.0;
    comp.apply(&e0)
}

/// The symmetric part's contact solution (Polonsky-Keer), the start of a cold solve.
fn symmetric_start(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, String> {
    nested_symmetric(&FaceOps::new(comp), heights, load, tol.min(1e-6), cancel)
}

/// Faces larger than this start their symmetric contact from the solution on a coarser face.
pub(super) const NESTED_ABOVE: usize = 8192;

/// `v` at the fractional node `x` of its periodic face, linearly interpolated.
fn periodic_lerp(v: &[f64], x: f64) -> f64 {
    let i = x.floor() as usize % v.len();
    let f = x - x.floor();
    v[i] * (1.0 - f) + v[(i + 1) % v.len()] * f
}

/// The heights of a face sampled on one of `nc` nodes (a nested solve's coarse face).
pub(super) fn coarse_heights(heights: &[f64], nc: usize) -> Vec<f64> {
    let ratio = nc as f64 / heights.len() as f64;
    (0..nc)
        .map(|i| periodic_lerp(heights, i as f64 / ratio))
        .collect()
}

/// A coarse face's forces interpolated onto `n` nodes and rescaled to `load` (the start of
/// the nested solve's finer face).
pub(super) fn fine_forces(coarse: &[f64], n: usize, load: f64) -> Vec<f64> {
    let ratio = coarse.len() as f64 / n as f64;
    let mut f: Vec<f64> = (0..n)
        .map(|i| periodic_lerp(coarse, i as f64 * ratio))
        .collect();
    let s: f64 = f.iter().sum();
    if s > 0.0 {
        f.iter_mut().for_each(|v| *v *= load / s);
    }
    f
}

/// The symmetric contact `min 1/2 F.S F - F.h` over `F >= 0, sum F = load` of the symmetric
/// part `S` of the operator `ops` (the real part of its mode symbol), by nested iteration: on
/// a face above [`NESTED_ABOVE`] nodes it is first solved on a face of a quarter of the nodes
/// (the same operator's low modes, [`FaceOps::coarse`], the heights sampled, recursively),
/// whose forces, interpolated, start the preconditioned Polonsky-Keer iteration on the whole
/// face. The contact set and the long-wavelength load distribution come from the coarse face,
/// where they cost a sixteenth.
pub(super) fn nested_symmetric(
    ops: &FaceOps,
    heights: &[f64],
    load: f64,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, String> {
    let n = heights.len();
    let start = if n > NESTED_ABOVE {
        let nc = n / 4;
        let hc = coarse_heights(heights, nc);
        let fc = nested_symmetric(&ops.coarse(nc), &hc, load, tol, cancel)?;
        Some(fine_forces(&fc, n, load))
    } else {
        None
    };
    let op = RefCell::new(ops.symmetric_part());
    let product = |f: &[f64], inverse: bool| {
        let mut out = vec![0.0; n];
        let mut op = op.borrow_mut();
        if inverse {
            op.precondition(f, &mut out);
        } else {
            op.apply(f, &mut out);
        }
        out
    };
    let symmetric = |f: &[f64]| product(f, false);
    let inverse = |f: &[f64]| product(f, true);
    Ok(polonsky_keer_preconditioned(
        &symmetric,
        &inverse,
        heights,
        load,
        start.as_deref(),
        tol,
        50 * n.max(20),
        cancel,
    )?
    .force)
}

pub(super) enum PivotFail {
    Cancelled,
    Stalled(String),
}

/// The nodes that contradict the trial set `active` of forces `f` and gaps `gap`: a force
/// below `-force_tol` on the set, a gap below `-gap_tol` off it.
pub(super) fn contradictions(
    active: &[bool],
    f: &[f64],
    gap: &[f64],
    force_tol: f64,
    gap_tol: f64,
) -> Vec<usize> {
    (0..active.len())
        .filter(|&i| {
            if active[i] {
                f[i] < -force_tol
            } else {
                gap[i] < -gap_tol
            }
        })
        .collect()
}

/// The pivoting's flip rule (Judice and Pires): every contradicting node is flipped while
/// their number falls (or within 3 tries of its best), otherwise only the last one (Murty's
/// single pivot, finite for this P-matrix problem).
pub(super) struct FlipRule {
    best: usize,
    tries: usize,
}

impl FlipRule {
    pub(super) fn new() -> FlipRule {
        FlipRule {
            best: usize::MAX,
            tries: 3,
        }
    }

    pub(super) fn flip(&mut self, active: &mut [bool], bad: &[usize]) {
        if bad.len() < self.best || self.tries > 0 {
            if bad.len() < self.best {
                self.best = bad.len();
                self.tries = 3;
            } else {
                self.tries -= 1;
            }
            for i in bad {
                active[*i] = !active[*i];
            }
        } else if let Some(i) = bad.last() {
            active[*i] = !active[*i];
        }
    }
}

/// Block principal pivoting from the contact set `start` (see the module doc). A node counts
/// as penetrating below `-tol H` (`H` the height range), as pulling below `-1e-10 load / n`.
pub(super) fn pivoting(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    start: &[bool],
    tol: f64,
    cancel: &AtomicBool,
    cache: &mut ContactCache,
) -> Result<SteadyContact, PivotFail> {
    let n = heights.len();
    if cache.col.as_ref().is_none_or(|c| c.len() != n) {
        cache.col = Some(circulant_column(comp, n));
        cache.lu = None;
    }
    let col: &[f64] = cache.col.as_deref().unwrap_or_default();
    let gap_tol = tol * height_range(heights);
    let force_tol = 1e-10 * load / n as f64;
    let mut active = start.to_vec();
    if !active.iter().any(|a| *a) {
        let top = (0..n)
            .max_by(|a, b| heights[*a].total_cmp(&heights[*b]))
            .unwrap_or(0);
        active[top] = true;
    }
    let mut rule = FlipRule::new();
    // Murty's single-pivot rule is finite for this P-matrix problem: on a small face (cheap
    // iterations) it is given room to finish (`3 n + 50` left 37 of 2987 random small faces
    // unsolved, `100 n + 50` none of 10 000 in `examples/steady_robustness.rs`)
    let max_iterations = if n <= MAX_DENSE {
        100 * n + 50
    } else {
        3 * n + 50
    };
    for it in 1..=max_iterations {
        if cancel.load(Ordering::Relaxed) {
            return Err(PivotFail::Cancelled);
        }
        let idx: Vec<usize> = (0..n).filter(|i| active[*i]).collect();
        let m = idx.len();
        let (f, full) = if m == n {
            (full_contact(comp, heights, load).0, true)
        } else {
            if m > 2 * dense_limit(n) {
                return Err(PivotFail::Stalled(format!(
                    "a trial contact set of {m} nodes"
                )));
            }
            let mut b =
                Mat::<f64>::from_fn(m + 1, 1, |r, _| if r < m { heights[idx[r]] } else { load });
            let updated = match &cache.lu {
                Some((set, lu)) if *set != idx => {
                    bordered_solve(col, n, set, lu, &idx, heights, load)
                }
                _ => None,
            };
            match (&cache.lu, updated) {
                (_, Some(x)) => {
                    for (r, v) in x.iter().enumerate() {
                        b[(r, 0)] = *v;
                    }
                }
                // the same set as the last solve: the same matrix
                (Some((set, lu)), None) if *set == idx => lu.solve_in_place(&mut b),
                _ => {
                    let a = Mat::<f64>::from_fn(m + 1, m + 1, |r, c| match (r < m, c < m) {
                        (true, true) => col[(idx[r] + n - idx[c]) % n],
                        (false, false) => 0.0,
                        _ => 1.0,
                    });
                    let lu = a.partial_piv_lu();
                    lu.solve_in_place(&mut b);
                    cache.lu = Some((idx.clone(), lu));
                }
            }
            let mut f = vec![0.0; n];
            for (r, i) in idx.iter().enumerate() {
                f[*i] = b[(r, 0)];
            }
            (f, false)
        };
        if !f.iter().all(|v| v.is_finite()) {
            return Err(PivotFail::Stalled(format!(
                "iteration {it}: singular contact system"
            )));
        }
        let u = comp.apply(&f);
        let (gap, w, _) = certify(&u, heights, load, &f);
        let bad = contradictions(&active, &f, &gap, force_tol, gap_tol);
        if bad.is_empty() {
            let force: Vec<f64> = f.iter().map(|v| v.max(0.0)).collect();
            let u = comp.apply(&force);
            let (gap, w2, residuals) = certify(&u, heights, load, &force);
            let _ = w;
            if residuals.max() > CERTIFICATE {
                return Err(PivotFail::Stalled(format!(
                    "its contact set solves to a residual of {:.1e}",
                    residuals.max()
                )));
            }
            return Ok(SteadyContact {
                force,
                gap,
                approach: w2,
                iterations: it,
                projection_steps: 0,
                method: if full {
                    ContactMethod::FullContact
                } else {
                    ContactMethod::Pivoting
                },
                residuals,
                warnings: Vec::new(),
            });
        }
        rule.flip(&mut active, &bad);
    }
    Err(PivotFail::Stalled(format!(
        "{max_iterations} iterations without a consistent contact set"
    )))
}

/// The contact set `idx`'s solution `(F_idx, w)` from the LU of another set `base` (sorted
/// node lists; `lu` factors `[[C_bb, 1], [1^T, 0]]`), by a bordered solve: the nodes that
/// entered are added as unknowns, the equations of the nodes that left are freed by a slack
/// and their forces held at zero, and the `e + r` new unknowns solve a dense system of that
/// size (the Schur complement of the factored block). Cost `2 m^2 (e + r)` instead of a fresh
/// LU's `m^3 / 3`; `None` where that would not be well under the fresh LU (more than
/// `m / 18` nodes changed) or the result is not finite (the caller factors the set afresh).
fn bordered_solve(
    col: &[f64],
    n: usize,
    base: &[usize],
    lu: &faer::linalg::solvers::PartialPivLu<f64>,
    idx: &[usize],
    heights: &[f64],
    load: f64,
) -> Option<Vec<f64>> {
    let m0 = base.len();
    let mut left = Vec::new(); // local indices in `base`
    let mut entered = Vec::new(); // node numbers
    let (mut i, mut j) = (0, 0);
    while i < m0 || j < idx.len() {
        match (base.get(i), idx.get(j)) {
            (Some(a), Some(b)) if a == b => {
                i += 1;
                j += 1;
            }
            (Some(a), Some(b)) if a < b => {
                left.push(i);
                i += 1;
            }
            (Some(_), None) => {
                left.push(i);
                i += 1;
            }
            (_, Some(b)) => {
                entered.push(*b);
                j += 1;
            }
            (None, None) => break,
        }
    }
    let (e, r) = (entered.len(), left.len());
    let d = e + r;
    if d == 0 || 18 * d > m0 {
        return None;
    }
    let c = |row: usize, column: usize| col[(row + n - column) % n];
    // y0 = M0^-1 b0, Y = M0^-1 [B, -P]
    let mut y0 = Mat::<f64>::from_fn(
        m0 + 1,
        1,
        |q, _| {
            if q < m0 { heights[base[q]] } else { load }
        },
    );
    lu.solve_in_place(&mut y0);
    let mut y = Mat::<f64>::from_fn(m0 + 1, d, |q, k| {
        if k < e {
            if q < m0 { c(base[q], entered[k]) } else { 1.0 }
        } else if q == left[k - e] {
            -1.0
        } else {
            0.0
        }
    });
    lu.solve_in_place(&mut y);
    // D_a y for the entered rows: D_a = [C(E_a, base), 1]
    let d_dot = |a: usize, v: &dyn Fn(usize) -> f64| -> f64 {
        (0..m0).map(|q| c(entered[a], base[q]) * v(q)).sum::<f64>() + v(m0)
    };
    let mut s = Mat::<f64>::zeros(d, d);
    let mut rhs = Mat::<f64>::zeros(d, 1);
    for a in 0..e {
        for k in 0..d {
            let own = if k < e {
                c(entered[a], entered[k])
            } else {
                0.0
            };
            s[(a, k)] = own - d_dot(a, &|q| y[(q, k)]);
        }
        rhs[(a, 0)] = heights[entered[a]] - d_dot(a, &|q| y0[(q, 0)]);
    }
    for (t, &q) in left.iter().enumerate() {
        for k in 0..d {
            s[(e + t, k)] = -y[(q, k)];
        }
        rhs[(e + t, 0)] = -y0[(q, 0)];
    }
    s.partial_piv_lu().solve_in_place(&mut rhs);
    // z0 = y0 - Y v, then the forces on `idx` in its order
    let mut z0 = y0;
    for q in 0..=m0 {
        let mut v = z0[(q, 0)];
        for k in 0..d {
            v -= y[(q, k)] * rhs[(k, 0)];
        }
        z0[(q, 0)] = v;
    }
    let mut out = Vec::with_capacity(idx.len() + 1);
    let (mut i, mut a) = (0, 0);
    for node in idx {
        while i < m0 && base[i] < *node {
            i += 1;
        }
        if i < m0 && base[i] == *node {
            out.push(z0[(i, 0)]);
        } else {
            out.push(rhs[(a, 0)]);
            a += 1;
        }
    }
    out.push(z0[(m0, 0)]);
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The steady contact of a small face by a primal-dual path-following interior-point method
/// (Kojima, Mizuno and Yoshise 1989 for monotone complementarity; the problem's operator is
/// strictly monotone, so the central path leads to its unique solution from any interior
/// start): unknowns `F > 0`, gaps `s > 0` and the approach `w`, Newton steps on
/// `s = C F + w - h`, `sum F = load`, `F_i s_i = sigma mu` with a dense LU of the condensed
/// `(n + 1)` system, steps kept inside by the fraction-to-boundary rule. Once `mu` is small
/// the pivoting finishes from its contact set (`F_i > s_i`), solved exactly and certified.
fn interior_point(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<SteadyContact, String> {
    let n = heights.len();
    let col = circulant_column(comp, n);
    let cm = |r: usize, c: usize| col[(r + n - c) % n];
    let range = height_range(heights);
    // an interior start: uniform forces, the plate high enough for positive gaps
    let mut f = vec![load / n as f64; n];
    let u = comp.apply(&f);
    let mut w = (0..n)
        .map(|i| heights[i] - u[i])
        .fold(f64::NEG_INFINITY, f64::max)
        + range;
    let mut s: Vec<f64> = (0..n).map(|i| u[i] + w - heights[i]).collect();
    let scale_f = load / n as f64;
    for it in 1..=200 {
        if cancel.load(Ordering::Relaxed) {
            return Err("cancelled".into());
        }
        let u = comp.apply(&f);
        let mu = f.iter().zip(&s).map(|(a, b)| a * b).sum::<f64>() / n as f64;
        if mu <= 1e-14 * scale_f * range {
            break;
        }
        let sigma = 0.1;
        // residuals: r_p = C F + w - h - s, r_l = sum F - load
        let rp: Vec<f64> = (0..n).map(|i| u[i] + w - heights[i] - s[i]).collect();
        let rl = f.iter().sum::<f64>() - load;
        // (S + F C) dF + F dw = sigma mu - F s - F r_p ; 1 . dF = -r_l
        let a = Mat::<f64>::from_fn(n + 1, n + 1, |r, c| match (r < n, c < n) {
            (true, true) => f[r] * cm(r, c) + if r == c { s[r] } else { 0.0 },
            (true, false) => f[r],
            (false, true) => 1.0,
            (false, false) => 0.0,
        });
        let mut b = Mat::<f64>::from_fn(n + 1, 1, |r, _| {
            if r < n {
                sigma * mu - f[r] * s[r] - f[r] * rp[r]
            } else {
                -rl
            }
        });
        a.partial_piv_lu().solve_in_place(&mut b);
        let df: Vec<f64> = (0..n).map(|i| b[(i, 0)]).collect();
        let dw = b[(n, 0)];
        let cdf = comp.apply(&df);
        let ds: Vec<f64> = (0..n).map(|i| cdf[i] + dw + rp[i]).collect();
        if !(df.iter().chain(&ds).all(|v| v.is_finite()) && dw.is_finite()) {
            return Err(format!(
                "interior point: singular Newton system at iteration {it}"
            ));
        }
        let mut alpha: f64 = 1.0;
        for i in 0..n {
            if df[i] < 0.0 {
                alpha = alpha.min(-0.99 * f[i] / df[i]);
            }
            if ds[i] < 0.0 {
                alpha = alpha.min(-0.99 * s[i] / ds[i]);
            }
        }
        for i in 0..n {
            f[i] += alpha * df[i];
            s[i] += alpha * ds[i];
        }
        w += alpha * dw;
    }
    // the contact set of the central path's end, solved exactly; on a glassy compound a
    // node at the edge of the contact can end with both its force and its gap tiny (a force
    // of 1e-9 of the mean moves by 1e-3 of it for a gap of 1e-6 of the heights), so the set is
    // finished by pivoting from there, which flips such nodes in a few dense solves
    let active: Vec<bool> = (0..n).map(|i| f[i] > s[i]).collect();
    let m = active.iter().filter(|a| **a).count();
    match pivoting(
        comp,
        heights,
        load,
        &active,
        tol,
        cancel,
        &mut ContactCache::default(),
    ) {
        Ok(mut c) => {
            c.method = ContactMethod::InteriorPoint;
            Ok(c)
        }
        Err(PivotFail::Cancelled) => Err("cancelled".into()),
        Err(PivotFail::Stalled(why)) => Err(format!(
            "interior point: pivoting from its contact set of {m} nodes stopped ({why})"
        )),
    }
}

/// Nonnegative forces of total `load`: negatives dropped, the rest rescaled.
fn feasible(f: &mut [f64], load: f64) {
    f.iter_mut().for_each(|v| *v = v.max(0.0));
    let s: f64 = f.iter().sum();
    if s > 0.0 && s.is_finite() {
        f.iter_mut().for_each(|v| *v *= load / s);
    } else {
        let n = f.len() as f64;
        f.iter_mut().for_each(|v| *v = load / n);
    }
}

/// Anderson mixing (type II) of the last iterates `xs` and their maps `gs` (`g = T(x)`):
/// the affine combination of the maps whose residual combination `g - x` is least in the
/// 2-norm (least squares on the differences, normal equations with a small Tikhonov term).
fn anderson(xs: &[Vec<f64>], gs: &[Vec<f64>]) -> Option<Vec<f64>> {
    let m = xs.len();
    if m < 2 {
        return None;
    }
    let n = xs[0].len();
    let r: Vec<Vec<f64>> = (0..m)
        .map(|k| (0..n).map(|i| gs[k][i] - xs[k][i]).collect())
        .collect();
    // differences against the newest
    let last = m - 1;
    let dr: Vec<Vec<f64>> = (0..last)
        .map(|k| (0..n).map(|i| r[k][i] - r[last][i]).collect())
        .collect();
    let p = last;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut a = Mat::<f64>::from_fn(p, p, |i, j| dot(&dr[i], &dr[j]));
    let scale = (0..p).map(|i| a[(i, i)]).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for i in 0..p {
        a[(i, i)] += 1e-10 * scale;
    }
    let mut b = Mat::<f64>::from_fn(p, 1, |i, _| -dot(&dr[i], &r[last]));
    a.partial_piv_lu().solve_in_place(&mut b);
    let alpha: Vec<f64> = (0..p).map(|i| b[(i, 0)]).collect();
    if !alpha.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut out = gs[last].clone();
    for (k, al) in alpha.iter().enumerate() {
        for i in 0..n {
            out[i] += al * (gs[k][i] - gs[last][i]);
        }
    }
    Some(out)
}

/// The matrix-free projection method (see the module doc), from `start` or the symmetric
/// part's solution.
pub(super) fn projection(
    comp: &FaceCompliance,
    heights: &[f64],
    load: f64,
    start: Option<&[f64]>,
    tol: f64,
    cancel: &AtomicBool,
) -> Result<SteadyContact, String> {
    let n = heights.len();
    let t = comp.skew_ratio();
    let gamma = 1.0 / (1.0 + t * t);
    let rate = t / (1.0 + t * t).sqrt();
    let mut inner = 0usize;
    let mut x: Vec<f64> = match start {
        Some(s) => s.to_vec(),
        None => symmetric_start(comp, heights, load, tol, cancel)?,
    };
    feasible(&mut x, load);
    // the plain steps reach a change of 1e-14 from the worst start (change <= 2) within
    // `log(1e-14 / 2) / log(rate)` steps; twice that, plus room for the inner tolerance
    let plain = if rate > 0.0 {
        ((1e-14f64 / 2.0).ln() / rate.ln()).ceil() as usize
    } else {
        1
    };
    let max_steps = 2 * plain + 50;
    let symmetric = |f: &[f64]| comp.apply_symmetric(f);
    let inverse = |f: &[f64]| comp.apply_symmetric_inverse(f);
    let max_inner = 50 * n.max(20);
    // the map T(x) = P_K^S(x - gamma S^-1 (C x - h)) and its residual |T(x) - x|_1 / load
    let map = |x: &[f64], inner_tol: f64, inner: &mut usize| -> Result<Vec<f64>, String> {
        let (u, us) = comp.apply_both(x);
        let hp: Vec<f64> = (0..n)
            .map(|i| us[i] - gamma * (u[i] - heights[i]))
            .collect();
        let c = polonsky_keer_preconditioned(
            &symmetric,
            &inverse,
            &hp,
            load,
            Some(x),
            inner_tol,
            max_inner,
            cancel,
        )
        .map_err(|e| format!("projection step: {e}"))?;
        *inner += c.iterations;
        Ok(c.force)
    };
    let change_of =
        |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q).abs()).sum::<f64>() / load;
    let mut xs: Vec<Vec<f64>> = Vec::new();
    let mut gs: Vec<Vec<f64>> = Vec::new();
    let mut best: (f64, Vec<f64>) = (f64::INFINITY, x.clone());
    let mut change = 1.0f64;
    let mut accelerate = true;
    let mut steps = 0;
    let mut last_certificate = f64::INFINITY;
    let mut floor = INNER_FLOOR;
    // the inner tolerance after a failed certificate
    let mut tight = f64::INFINITY;
    while steps < max_steps {
        if cancel.load(Ordering::Relaxed) {
            return Err("cancelled".into());
        }
        steps += 1;
        // the inner solve a hundred times finer than the last step, down to the level the
        // certificate needs (the problem's gaps are the inner ones over gamma)
        let inner_tol = (0.01 * change).min(tight).clamp(floor * gamma, INNER_CAP);
        let g = map(&x, inner_tol, &mut inner)?;
        let r = change_of(&g, &x);
        if r <= CERTIFY_BELOW {
            let u = comp.apply(&g);
            let (gap, w, residuals) = certify(&u, heights, load, &g);
            last_certificate = residuals.max();
            if last_certificate <= CERTIFICATE {
                return Ok(SteadyContact {
                    force: g,
                    gap,
                    approach: w,
                    iterations: inner,
                    projection_steps: steps,
                    method: ContactMethod::Projection,
                    residuals,
                    warnings: Vec::new(),
                });
            }
            // a fixed point of the inner tolerance, not yet of the problem: tighten the inner
            // solves and go on with plain steps from here
            if inner_tol <= 1e-15 {
                break;
            }
            tight = 0.1 * inner_tol;
            floor = floor.min(tight / gamma);
            change = r;
            xs.clear();
            gs.clear();
            best = (r, g.clone());
            x = g;
            continue;
        }
        if r < best.0 {
            best = (r, g.clone());
        } else if accelerate && !xs.is_empty() && r > SAFEGUARD * best.0 {
            // the accelerated iterate did not lower the residual: plain steps from the best
            accelerate = false;
            xs.clear();
            gs.clear();
            x = best.1.clone();
            continue;
        }
        change = r;
        xs.push(x.clone());
        gs.push(g.clone());
        if xs.len() > ANDERSON_DEPTH + 1 {
            xs.remove(0);
            gs.remove(0);
        }
        x = match accelerate.then(|| anderson(&xs, &gs)).flatten() {
            Some(mut a) => {
                feasible(&mut a, load);
                a
            }
            None => g,
        };
    }
    Err(format!(
        "projection method: {steps} steps (contraction {rate:.3} per step, skew ratio \
         {t:.3}), last change {change:.2e}, certificate {last_certificate:.2e}"
    ))
}

/// Every node in contact: `C F + w = h` with `sum F = load`, by Fourier division.
fn full_contact(comp: &FaceCompliance, heights: &[f64], load: f64) -> (Vec<f64>, f64) {
    let n = heights.len();
    let mut spec = comp.spectrum(heights);
    let modes = spec.len();
    for (k, s) in spec.iter_mut().enumerate() {
        let c = comp.mode_response(k);
        *s = if k == 0 {
            C64::new(load, 0.0)
        } else if n.is_multiple_of(2) && k == modes - 1 {
            // the Nyquist term is kept real (see `FaceCompliance::inverse`)
            C64::new(s.re / c.re, 0.0)
        } else {
            *s / c
        };
    }
    let f = comp.inverse(spec);
    let u = comp.apply(&f);
    let w = heights.iter().zip(&u).map(|(h, u)| h - u).sum::<f64>() / n as f64;
    (f, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The set's bordered system `[[C_AA, 1], [1^T, 0]]`, factored afresh.
    fn fresh(col: &[f64], idx: &[usize], heights: &[f64], load: f64) -> Vec<f64> {
        let (n, m) = (col.len(), idx.len());
        let a = Mat::<f64>::from_fn(m + 1, m + 1, |r, c| match (r < m, c < m) {
            (true, true) => col[(idx[r] + n - idx[c]) % n],
            (false, false) => 0.0,
            _ => 1.0,
        });
        let mut b =
            Mat::<f64>::from_fn(m + 1, 1, |r, _| if r < m { heights[idx[r]] } else { load });
        a.partial_piv_lu().solve_in_place(&mut b);
        (0..=m).map(|r| b[(r, 0)]).collect()
    }

    /// A set that differs from the factored one by a few nodes (two entered, one in between
    /// and one at the end left) solves by the bordered update to the fresh LU's solution; a set
    /// that differs by too many is left to a fresh LU.
    #[test]
    fn bordered_solve_matches_a_fresh_factorisation() {
        let n = 256;
        // a nonsymmetric circulant with a dominant diagonal (a face compliance's shape)
        let col: Vec<f64> = (0..n)
            .map(|k| {
                let d = k.min(n - k) as f64;
                let skew = if k > 0 && k < n / 2 { 0.2 } else { -0.2 };
                1.0 / (1.0 + d) + if k == 0 { 0.0 } else { skew / (1.0 + d * d) }
            })
            .collect();
        let heights: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() * 1e-4).collect();
        let load = 3.0;
        let base: Vec<usize> = (10..200).filter(|i| i % 3 != 0).collect();
        let a = Mat::<f64>::from_fn(base.len() + 1, base.len() + 1, |r, c| {
            match (r < base.len(), c < base.len()) {
                (true, true) => col[(base[r] + n - base[c]) % n],
                (false, false) => 0.0,
                _ => 1.0,
            }
        });
        let lu = a.partial_piv_lu();
        let mut idx: Vec<usize> = base
            .iter()
            .copied()
            .filter(|i| *i != 50 && *i != 199)
            .collect();
        idx.extend([3, 201]);
        idx.sort_unstable();
        let got = bordered_solve(&col, n, &base, &lu, &idx, &heights, load).expect("update");
        let want = fresh(&col, &idx, &heights, load);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-10 * scale, "{g} vs {w}");
        }
        // a third of the set changed: no update
        let far: Vec<usize> = (60..250).collect();
        assert!(bordered_solve(&col, n, &base, &lu, &far, &heights, load).is_none());
    }
}
