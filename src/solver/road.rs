//! The rigid road as the rubber sees it, and the normal gap to it.
//!
//! The road surface is the periodic C2 cubic spline through the profile samples (period
//! `L = n dx`), so that its normal and curvature are continuous and the contact tangent is
//! consistent. (The profile's own linear interpolation has slope jumps at every sample.) At
//! sliding distance `s` the road is `z(x - s)`: it moves in `+x` under the block.
//!
//! Normal gap of a point `x = (x, y)` (rubber above the road): with the closest point
//! `c = (xi, z(xi - s))`, unit normal `n = (-z', 1)/w`, tangent `t = (1, z')/w`,
//! `w = sqrt(1 + z'^2)`, `g = n . (x - c)`, positive when open. Its derivatives: `dg/dx = n`,
//! `dn/dx = -kappa / (1 - kappa g) t t^T` with the curvature `kappa = z'' / w^3`.

use crate::surface::Profile;

/// A periodic cubic spline `z(x)`, `x` from the window start.
#[derive(Debug, Clone)]
pub(crate) struct Road {
    dx: f64,
    z: Vec<f64>,
    /// Second derivatives at the samples.
    m: Vec<f64>,
}

/// The closest-point projection of a point onto the road.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Projection {
    /// Signed normal gap (m), positive open.
    pub g: f64,
    /// Outward (upward, into the rubber) unit normal of the road.
    pub n: [f64; 2],
    /// Unit tangent (`+x` direction).
    pub t: [f64; 2],
    /// Curvature `z'' / w^3` (1/m), positive in a valley.
    pub kappa: f64,
}

impl Road {
    /// The spline through `profile`'s samples. Requires at least 3 samples.
    pub fn new(profile: &Profile) -> Road {
        let n = profile.z.len();
        let dx = profile.dx;
        let z = profile.z.clone();
        // (M_{j-1} + 4 M_j + M_{j+1}) = 6 (z_{j+1} - 2 z_j + z_{j-1}) / dx^2, cyclic; Jacobi
        // iteration contracts by 1/2 per sweep.
        let rhs: Vec<f64> = (0..n)
            .map(|j| 6.0 * (z[(j + 1) % n] - 2.0 * z[j] + z[(j + n - 1) % n]) / (dx * dx))
            .collect();
        let scale = rhs.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let mut m: Vec<f64> = rhs.iter().map(|r| r / 6.0).collect();
        let mut next = m.clone();
        for _ in 0..200 {
            let mut change = 0.0f64;
            for j in 0..n {
                let v = (rhs[j] - m[(j + n - 1) % n] - m[(j + 1) % n]) / 4.0;
                change = change.max((v - m[j]).abs());
                next[j] = v;
            }
            std::mem::swap(&mut m, &mut next);
            if change <= 1e-15 * scale {
                break;
            }
        }
        Road { dx, z, m }
    }

    /// `(z, z', z'')` at `x` (periodic).
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let n = self.z.len();
        let s = (x / self.dx).rem_euclid(n as f64);
        let j = (s.floor() as usize).min(n - 1);
        let t = s - j as f64;
        let k = (j + 1) % n;
        let (z0, z1, m0, m1) = (self.z[j], self.z[k], self.m[j], self.m[k]);
        let h = self.dx;
        let u = 1.0 - t;
        let f = u * z0 + t * z1 + h * h / 6.0 * ((u * u * u - u) * m0 + (t * t * t - t) * m1);
        let d = (z1 - z0) / h + h / 6.0 * (-(3.0 * u * u - 1.0) * m0 + (3.0 * t * t - 1.0) * m1);
        let dd = u * m0 + t * m1;
        (f, d, dd)
    }

    /// Largest slope `|z'|` of the spline (at the samples and the interval midpoints).
    pub fn max_slope(&self) -> f64 {
        (0..2 * self.z.len())
            .map(|k| self.eval(0.5 * k as f64 * self.dx).1.abs())
            .fold(0.0, f64::max)
    }

    /// Highest value of the spline at the points `x_i` (m).
    pub fn max_at(&self, xs: impl Iterator<Item = f64>) -> f64 {
        xs.map(|x| self.eval(x).0).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Closest-point projection of `(x, y)` onto the road shifted by `s`. Newton on the
    /// stationarity condition `(xi - x) + (z - y) z' = 0`, started at `xi = x`, steps limited to
    /// one sample spacing; falls back to the vertical projection where the condition is not
    /// convex (points far from a strongly curved road, where only the sign of the gap matters).
    pub fn project(&self, x: f64, y: f64, s: f64) -> Projection {
        let mut xi = x;
        let mut ok = false;
        for _ in 0..40 {
            let (f, d, dd) = self.eval(xi - s);
            let phi = (xi - x) + (f - y) * d;
            let dphi = 1.0 + d * d + (f - y) * dd;
            if dphi <= 0.05 {
                break;
            }
            let step = (-phi / dphi).clamp(-self.dx, self.dx);
            xi += step;
            if step.abs() <= 1e-13 * self.dx {
                ok = true;
                break;
            }
        }
        if !ok || !xi.is_finite() {
            xi = x;
        }
        let (f, d, dd) = self.eval(xi - s);
        let w = (1.0 + d * d).sqrt();
        let n = [-d / w, 1.0 / w];
        let t = [1.0 / w, d / w];
        let g = n[0] * (x - xi) + n[1] * (y - f);
        Projection {
            g,
            n,
            t,
            kappa: dd / (w * w * w),
        }
    }
}
