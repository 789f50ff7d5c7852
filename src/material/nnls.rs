//! Non-negative least squares by the active-set method of Lawson & Hanson ("Solving Least Squares
//! Problems", 1974, chapter 23, algorithm NNLS):
//!
//! `minimise ||A x - b||_2 subject to x >= 0`.
//!
//! The passive set `P` holds the free (positive) variables, the rest are held at zero. The outer
//! loop moves into `P` the variable with the largest positive dual `w = A^T (b - A x)`; the inner
//! loop solves the unconstrained least-squares problem on `P` and, if some free variable would
//! become non-positive, steps back along the segment to the first bound it hits and releases those
//! variables. At the end the KKT conditions hold: `x >= 0`, `w <= tol` where `x = 0`, `w = 0` on `P`.
//!
//! The subproblems are solved by an SVD (`nalgebra`) with a relative rank threshold, so nearly
//! collinear columns (neighbouring Prony terms) do not blow up. Columns are scaled to unit norm
//! first (a positive scaling keeps the sign constraint), which makes the tolerance scale-free.

use nalgebra::{DMatrix, DVector};

/// Why NNLS could not produce a solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NnlsError {
    #[error("nnls: matrix has {rows} rows but the right-hand side has {rhs} entries")]
    DimensionMismatch { rows: usize, rhs: usize },
    #[error("nnls: the matrix or the right-hand side holds a non-finite value")]
    NonFinite,
    #[error("nnls: no convergence after {iterations} iterations")]
    NoConvergence { iterations: usize },
}

/// The solution of an NNLS problem.
#[derive(Debug, Clone, PartialEq)]
pub struct NnlsSolution {
    /// The minimiser, all entries `>= 0`.
    pub x: DVector<f64>,
    /// `||A x - b||_2`.
    pub residual_norm: f64,
    /// Inner iterations (least-squares solves) used.
    pub iterations: usize,
}

/// Solves `min ||A x - b||` subject to `x >= 0` (Lawson-Hanson).
pub fn nnls(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<NnlsSolution, NnlsError> {
    let (m, n) = a.shape();
    if b.len() != m {
        return Err(NnlsError::DimensionMismatch {
            rows: m,
            rhs: b.len(),
        });
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(NnlsError::NonFinite);
    }
    // Unit-norm columns; a zero column stays zero and its variable stays at zero.
    let scale: Vec<f64> = (0..n)
        .map(|j| {
            let c = a.column(j).norm();
            if c > 0.0 { 1.0 / c } else { 0.0 }
        })
        .collect();
    let mut s = a.clone();
    for (j, &sj) in scale.iter().enumerate() {
        s.column_mut(j).scale_mut(sj);
    }
    let b_norm = b.norm();
    // Dual tolerance: rounding level of A^T r for unit columns.
    let tol = 10.0 * f64::EPSILON * (m.max(n) as f64) * b_norm.max(f64::MIN_POSITIVE);

    let mut x = DVector::<f64>::zeros(n);
    let mut passive = vec![false; n];
    let max_iterations = 3 * n.max(1) + 30;
    let mut iterations = 0usize;

    loop {
        let residual = b - &s * &x;
        let mut w = s.transpose() * residual;
        // Variables tried in this outer step whose trial value came out non-positive.
        let mut excluded = vec![false; n];
        let mut chosen = None;
        loop {
            let t = (0..n)
                .filter(|&j| !passive[j] && !excluded[j] && scale[j] > 0.0 && w[j] > tol)
                .max_by(|&i, &j| w[i].total_cmp(&w[j]));
            let Some(t) = t else { break };
            passive[t] = true;
            let z = solve_passive(&s, b, &passive);
            if z[t] > 0.0 {
                chosen = Some(z);
                break;
            }
            // Rounding made the new variable non-positive: it cannot improve the fit.
            passive[t] = false;
            excluded[t] = true;
            w[t] = 0.0;
        }
        let Some(mut z) = chosen else { break };
        // Inner loop: keep z feasible.
        loop {
            iterations += 1;
            if iterations > max_iterations {
                return Err(NnlsError::NoConvergence { iterations });
            }
            let infeasible = (0..n).any(|j| passive[j] && z[j] <= 0.0);
            if !infeasible {
                break;
            }
            // Step length to the first bound hit on the segment x -> z; `blocking` hits it.
            let mut alpha = f64::INFINITY;
            let mut blocking = None;
            for j in 0..n {
                if passive[j] && z[j] <= 0.0 {
                    let denominator = x[j] - z[j];
                    let ratio = if denominator > 0.0 {
                        x[j] / denominator
                    } else {
                        0.0
                    };
                    if ratio < alpha {
                        alpha = ratio;
                        blocking = Some(j);
                    }
                }
            }
            let alpha = alpha.clamp(0.0, 1.0);
            let x_max = x.amax();
            for j in 0..n {
                if passive[j] {
                    x[j] += alpha * (z[j] - x[j]);
                    let at_bound = blocking == Some(j)
                        || x[j] <= 0.0
                        || (z[j] <= 0.0 && x[j] <= 4.0 * f64::EPSILON * x_max);
                    if at_bound {
                        x[j] = 0.0;
                        passive[j] = false;
                    }
                }
            }
            z = solve_passive(&s, b, &passive);
        }
        x = z;
    }

    let mut out = DVector::<f64>::zeros(n);
    for j in 0..n {
        out[j] = x[j].max(0.0) * scale[j];
    }
    let residual_norm = (a * &out - b).norm();
    Ok(NnlsSolution {
        x: out,
        residual_norm,
        iterations,
    })
}

/// Unconstrained least squares on the passive columns (SVD, relative rank threshold); the other
/// entries of the result are zero.
fn solve_passive(s: &DMatrix<f64>, b: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let (m, n) = s.shape();
    let cols: Vec<usize> = (0..n).filter(|&j| passive[j]).collect();
    let mut z = DVector::<f64>::zeros(n);
    if cols.is_empty() {
        return z;
    }
    let mut sub = DMatrix::<f64>::zeros(m, cols.len());
    for (k, &j) in cols.iter().enumerate() {
        sub.set_column(k, &s.column(j));
    }
    let svd = sub.svd(true, true);
    let sigma_max = svd.singular_values.max();
    let eps = sigma_max * f64::EPSILON * (m.max(cols.len()) as f64);
    if let Ok(y) = svd.solve(b, eps) {
        for (k, &j) in cols.iter().enumerate() {
            z[j] = y[k];
        }
    }
    z
}
