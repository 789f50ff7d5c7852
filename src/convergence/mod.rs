//! Error against run time (`rfx convergence`): the scene at rising resolution, mesh and time step
//! refined together by a factor 2 per level, with a Richardson error estimate.
//!
//! With results `m_l` at levels `l = 0..n-1` (spacing `h_l = h_0 / 2^l`), the observed order from
//! the last three levels is `p = log2((m_{n-3} - m_{n-2}) / (m_{n-2} - m_{n-1}))`, the extrapolated
//! value `m* = m_{n-1} + (m_{n-1} - m_{n-2}) / (2^p - 1)`, and the error estimate of level `l` is
//! `|m_l - m*| / |m*|`. When the differences do not shrink (no asymptotic range yet), the order
//! is reported as not observed and the estimate falls back to `|m_l - m_{n-1}|` with the finest
//! level's estimate set to the last difference: an upper bound rather than an optimistic guess.

use serde::Serialize;

/// One resolution level.
#[derive(Debug, Clone, Serialize)]
pub struct Level {
    pub level: usize,
    /// Refinement factor relative to level 0 (mesh and steps).
    pub refinement: f64,
    pub wall_seconds: f64,
    pub mu_hys: f64,
    pub contact_area_ratio: f64,
    /// Estimated relative error of `mu_hys`.
    pub error_estimate: f64,
    /// Relative error against the exact solution, where the scene has one.
    pub exact_error: Option<f64>,
    pub dofs: usize,
}

/// Richardson analysis of a sequence.
#[derive(Debug, Clone, Serialize)]
pub struct Richardson {
    pub observed_order: Option<f64>,
    pub extrapolated: f64,
    /// Relative error estimate per level.
    pub estimates: Vec<f64>,
}

/// Richardson extrapolation of values at levels refined by a factor 2 each.
pub fn richardson(values: &[f64]) -> Richardson {
    let n = values.len();
    let last = values.last().copied().unwrap_or(f64::NAN);
    let scale = |x: f64| x.abs().max(f64::MIN_POSITIVE);
    if n < 3 {
        let d = if n == 2 { (values[1] - values[0]).abs() } else { f64::NAN };
        let est = values
            .iter()
            .enumerate()
            .map(|(i, v)| if i + 1 == n { d / scale(last) } else { (v - last).abs() / scale(last) })
            .collect();
        return Richardson {
            observed_order: None,
            extrapolated: last,
            estimates: est,
        };
    }
    let (a, b, c) = (values[n - 3], values[n - 2], values[n - 1]);
    let d1 = a - b;
    let d2 = b - c;
    let ratio = d1 / d2;
    if d2 != 0.0 && ratio.is_finite() && ratio > 1.2 {
        let p = ratio.log2();
        let ext = c + (c - b) / (2f64.powf(p) - 1.0);
        let est = values.iter().map(|v| (v - ext).abs() / scale(ext)).collect();
        Richardson {
            observed_order: Some(p),
            extrapolated: ext,
            estimates: est,
        }
    } else if d1 == 0.0 && d2 == 0.0 {
        Richardson {
            observed_order: None,
            extrapolated: c,
            estimates: vec![0.0; n],
        }
    } else {
        let est = values
            .iter()
            .enumerate()
            .map(|(i, v)| if i + 1 == n { d2.abs() / scale(c) } else { (v - c).abs() / scale(c) })
            .collect();
        Richardson {
            observed_order: None,
            extrapolated: c,
            estimates: est,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ConvergenceError {
    #[error("{0}")]
    Io(String),
    #[error("{0}")]
    Solver(String),
}
