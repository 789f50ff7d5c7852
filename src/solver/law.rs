//! The local friction law of a coarser scale (PHYSICS.md section 5): the finer scale's
//! homogenised friction `mu(p)` and real contact area ratio `a(p)` as functions of the local
//! contact pressure `p`, tabulated at one sliding velocity.
//!
//! Interpolation is piecewise linear in log-log space between the table points
//! `p_0 < p_1 < ... < p_n` (Pa): `ln mu` and `ln a` linear in `ln p`, i.e. a power law
//! `mu = mu_k (p / p_k)^beta_k` on each interval. Hysteresis friction of a rough band behaves
//! like a power of `p` (constant at low pressure, `~ 1/p` in full contact; Persson), and so does
//! the area (`~ p` at low pressure), so few points suffice. Where a table value is `<= 0` (an
//! elastic finer scale has `mu = 0`), that quantity is interpolated linearly in `ln p` instead.
//!
//! Outside the table:
//! * `mu`: constant (`mu(p_0)` below, `mu(p_n)` above);
//! * `a`: below `p_0` the first interval's power law with its exponent clamped to `[0, 1]`
//!   (`a = a_0 (p / p_0)^beta`: `beta = 1`, `a` linear through the origin, is the low-pressure
//!   limit of rough contact; `beta = 0` keeps a table that starts in full contact at `a = 1`;
//!   one table point: `beta = 1`, or 0 if it is in full contact), the last interval's power
//!   law above `p_n`; always clamped to `[0, 1]`.
//!
//! The frictional traction the law gives (see [`super::contact`]) is
//! `t_T = mu(p) p phi(w)`, along the road's motion relative to the rubber, with the sign of the
//! slip rate `w` regularised at `eps = slip_regularisation * v` and normalised to 1 at the
//! sliding rate `v` ([`slip_factor`]).

/// Default `eps / v` of the slip regularisation: slip rates well below a tenth of the sliding
/// speed are a viscous stick (`sqrt(1 + 0.01) mu p / eps` per unit slip rate at rest), the
/// sliding rate gets the law's friction exactly ([`slip_factor`]).
///
/// Why a tenth (it was `1e-2`): the frictional coarse scale of the default scene with the
/// finite-strain model (`ms_diag` on its scale 4 at 1 MPa, 0.1 mm/s, a constant law 0.2)
/// failed in its first sliding steps with `1e-2` and `3e-2` (25 to 50 Newton iterations a
/// step, then a contact set that never settles) and ran to the end with `5e-2` and `1e-1`.
/// A regularisation that reaches `+-1` exactly at `|w| = eps` (a C1 cubic) failed at `1e-1`:
/// with no tangential stiffness in sliding the iterates cross between stick and slip.
pub const DEFAULT_SLIP_REGULARISATION: f64 = 0.1;

/// The regularised sign `phi(w)` of a slip (or slip rate) `w` with regularisation `eps > 0` at
/// the regularisation ratio `reg = eps / w_s` of the sliding slip `w_s`, and `d phi / d w`:
/// `phi = sqrt(1 + reg^2) w / sqrt(w^2 + eps^2)`, normalised so that `phi(w_s) = 1`: the
/// friction at the sliding rate is the law's `mu(p)` exactly (the law is the finer scale's
/// friction at that speed); slower slip gets less, down to a viscous stick, faster slip up to
/// `sqrt(1 + reg^2)` times it (0.5 % at the default `reg`). Odd, increasing, smooth.
pub fn slip_factor(w: f64, eps: f64, reg: f64) -> (f64, f64) {
    let c = (1.0 + reg * reg).sqrt();
    let root = (w * w + eps * eps).sqrt();
    (c * w / root, c * eps * eps / (root * root * root))
}

/// A tabulated local law `mu(p)`, `a(p)` from the finer scale.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocalLaw {
    /// Local contact pressures (Pa), strictly increasing, positive.
    pub pressures: Vec<f64>,
    /// Friction coefficient of the finer scale(s) at each pressure.
    pub mu: Vec<f64>,
    /// Real contact area ratio `A/A0` of the finer scale(s) at each pressure.
    pub area: Vec<f64>,
    /// `eps / v` of the slip-rate regularisation ([`slip_factor`]).
    pub slip_regularisation: f64,
}

impl LocalLaw {
    /// A law from table points sorted by pressure; checks them. The message names the problem.
    pub fn new(pressures: Vec<f64>, mu: Vec<f64>, area: Vec<f64>) -> Result<LocalLaw, String> {
        let law = LocalLaw {
            pressures,
            mu,
            area,
            slip_regularisation: DEFAULT_SLIP_REGULARISATION,
        };
        law.validate()?;
        Ok(law)
    }

    /// Checks the table: at least one point, equal lengths, pressures positive and increasing,
    /// `mu >= 0`, `a` in `[0, 1]`, all finite, regularisation in `(0, 1]`.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.pressures.len();
        if n == 0 {
            return Err("local law: empty table".into());
        }
        if self.mu.len() != n || self.area.len() != n {
            return Err(format!(
                "local law: {n} pressures, {} mu and {} area values",
                self.mu.len(),
                self.area.len()
            ));
        }
        for i in 0..n {
            let (p, m, a) = (self.pressures[i], self.mu[i], self.area[i]);
            if !(p > 0.0 && p.is_finite()) {
                return Err(format!("local law: pressure {i} = {p} Pa is not positive"));
            }
            if i > 0 && p <= self.pressures[i - 1] {
                return Err(format!("local law: pressures not increasing at point {i}"));
            }
            if !(m >= 0.0 && m.is_finite()) {
                return Err(format!(
                    "local law: mu {i} = {m} is not a finite value >= 0"
                ));
            }
            if !((0.0..=1.0).contains(&a)) {
                return Err(format!("local law: area {i} = {a} is not in [0, 1]"));
            }
        }
        if !(self.slip_regularisation > 0.0 && self.slip_regularisation <= 1.0) {
            return Err(format!(
                "local law: slip_regularisation = {} is not in (0, 1]",
                self.slip_regularisation
            ));
        }
        Ok(())
    }

    /// `(mu, d mu / d p)` at the pressure `p` (Pa).
    pub fn mu(&self, p: f64) -> (f64, f64) {
        let (v, d) = interp(&self.pressures, &self.mu, p, Extrapolate::Constant);
        (v, d)
    }

    /// `(a, d a / d p)` at the pressure `p` (Pa), clamped to `[0, 1]`.
    pub fn area(&self, p: f64) -> (f64, f64) {
        let (v, d) = interp(&self.pressures, &self.area, p, Extrapolate::Area);
        if v <= 0.0 {
            (0.0, 0.0)
        } else if v >= 1.0 {
            (1.0, 0.0)
        } else {
            (v, d)
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Extrapolate {
    /// Constant on both sides.
    Constant,
    /// Linear through the origin below, last interval above.
    Area,
}

/// Piecewise log-log (or lin-log where a value is `<= 0`) interpolation with its derivative.
fn interp(ps: &[f64], ys: &[f64], p: f64, ex: Extrapolate) -> (f64, f64) {
    let n = ps.len();
    if p <= ps[0] || n == 1 {
        if p <= ps[0] {
            return match ex {
                Extrapolate::Constant => (ys[0], 0.0),
                Extrapolate::Area => {
                    // the first interval's power law, its exponent clamped to [0, 1]: `a ~ p`
                    // (rough contact at low pressure) or flatter; `a = a_0` below a table that
                    // starts in full contact
                    let beta = if n >= 2 && ys[0] > 0.0 && ys[1] > 0.0 {
                        ((ys[1] / ys[0]).ln() / (ps[1] / ps[0]).ln()).clamp(0.0, 1.0)
                    } else if ys[0] >= 1.0 {
                        0.0
                    } else {
                        1.0
                    };
                    let a = ys[0] * (p.max(0.0) / ps[0]).powf(beta);
                    (a, if p > 0.0 { beta * a / p } else { 0.0 })
                }
            };
        }
        // one point, above it
        return (ys[0], 0.0);
    }
    if p >= ps[n - 1] && ex == Extrapolate::Constant {
        return (ys[n - 1], 0.0);
    }
    // interval k: ps[k] <= p < ps[k+1] (the last interval above the table)
    let k = match ps.partition_point(|&q| q <= p) {
        0 => 0,
        i => (i - 1).min(n - 2),
    };
    let (p0, p1, y0, y1) = (ps[k], ps[k + 1], ys[k], ys[k + 1]);
    let t = (p / p0).ln() / (p1 / p0).ln();
    let dt = 1.0 / (p * (p1 / p0).ln());
    if y0 > 0.0 && y1 > 0.0 {
        let beta = (y1 / y0).ln() / (p1 / p0).ln();
        let y = y0 * (y1 / y0).powf(t);
        (y, beta * y / p)
    } else {
        (y0 + (y1 - y0) * t, (y1 - y0) * dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_law_is_exact_and_extrapolation_as_documented() {
        let ps = vec![1e5, 3e5, 1e6];
        let mu: Vec<f64> = ps.iter().map(|p| 0.2 * (1e5 / p)).collect();
        let area: Vec<f64> = ps.iter().map(|p| (p / 2e6f64).powf(0.8)).collect();
        let law = LocalLaw::new(ps, mu, area).unwrap();
        let (m, dm) = law.mu(5e5);
        assert!((m - 0.2 * 1e5 / 5e5).abs() < 1e-12);
        assert!((dm - (-0.2 * 1e5 / 25e10)).abs() < 1e-18);
        assert_eq!(law.mu(1e4), (0.2, 0.0));
        // Above the table: the last value, 0.2 (1e5 / 1e6) as tabulated (compared to round-off).
        assert!((law.mu(1e7).0 - 0.2 * (1e5 / 1e6)).abs() < 1e-15);
        assert_eq!(law.mu(1e7).1, 0.0);
        // Below the table: the first interval's power law (here the exact one, exponent 0.8).
        let (a, da) = law.area(5e4);
        assert!((a - (5e4 / 2e6f64).powf(0.8)).abs() < 1e-12);
        assert!((da - 0.8 * a / 5e4).abs() < 1e-15);
        // A table in full contact stays in full contact below it.
        let full = LocalLaw::new(vec![6e5, 8e5], vec![0.1, 0.08], vec![1.0, 1.0]).unwrap();
        assert_eq!(full.area(3e5), (1.0, 0.0));
        // Steeper than linear is clamped to linear through the origin.
        let steep = LocalLaw::new(vec![1e5, 2e5], vec![0.1, 0.1], vec![0.1, 0.4]).unwrap();
        assert!((steep.area(5e4).0 - 0.05).abs() < 1e-15);
        let (a, da) = law.area(1.5e6);
        assert!((a - (1.5e6 / 2e6f64).powf(0.8)).abs() < 1e-12);
        assert!((da - 0.8 * a / 1.5e6).abs() < 1e-15);
        assert_eq!(law.area(1e8), (1.0, 0.0));
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let law = LocalLaw::new(
            vec![1e5, 4e5, 9e5],
            vec![0.3, 0.2, 0.0],
            vec![0.1, 0.3, 0.5],
        )
        .unwrap();
        for p in [1.5e5, 6e5, 8e5, 1.2e6] {
            let h = p * 1e-6;
            let fd = (law.mu(p + h).0 - law.mu(p - h).0) / (2.0 * h);
            assert!(
                (law.mu(p).1 - fd).abs() <= 1e-6 * fd.abs().max(1e-12),
                "{p}"
            );
            let fd = (law.area(p + h).0 - law.area(p - h).0) / (2.0 * h);
            assert!(
                (law.area(p).1 - fd).abs() <= 1e-6 * fd.abs().max(1e-12),
                "{p}"
            );
        }
    }

    #[test]
    fn bad_tables_are_refused() {
        assert!(LocalLaw::new(vec![], vec![], vec![]).is_err());
        assert!(LocalLaw::new(vec![2.0, 1.0], vec![0.1, 0.1], vec![0.1, 0.1]).is_err());
        assert!(LocalLaw::new(vec![1.0], vec![-0.1], vec![0.1]).is_err());
        assert!(LocalLaw::new(vec![1.0], vec![0.1], vec![1.1]).is_err());
    }
}
