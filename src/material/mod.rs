//! Rubber: a generalized Maxwell (Prony) model on an equilibrium branch, WLF time-temperature
//! superposition, complex moduli, and the adhesion law of PHYSICS.md section 6.
//!
//! Small-strain limit (PHYSICS.md section 3):
//!
//! `G*(w) = G_eq + sum_i G_i (i w tau_i) / (1 + i w tau_i)`, with `tau_i(T) = a_T tau_i(T_ref)` and
//! `log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref)`.
//!
//! The plane-strain contact modulus is `E*(w) = 4 G (3K + G) / (3K + 4G)` with the complex `G`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// One Maxwell branch: a spring of shear modulus `shear_modulus` (Pa) in series with a dashpot,
/// relaxation time `relaxation_time` (s) at the reference temperature.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Branch {
    pub shear_modulus: f64,
    pub relaxation_time: f64,
}

/// Williams-Landel-Ferry shift: `log10 a_T = -c1 (T - T_ref) / (c2 + T - T_ref)`, T in degrees C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wlf {
    pub c1: f64,
    pub c2: f64,
    pub reference_temperature: f64,
}

impl Default for Wlf {
    fn default() -> Self {
        Wlf {
            c1: 8.86,
            c2: 101.6,
            reference_temperature: 20.0,
        }
    }
}

impl Wlf {
    /// The shift factor `a_T` at temperature `t` (degrees C). Finite for `t - T_ref > -c2`.
    pub fn shift_factor(&self, t: f64) -> f64 {
        let dt = t - self.reference_temperature;
        10f64.powf(-self.c1 * dt / (self.c2 + dt))
    }
}

/// Adhesive shear stress law `tau(v) = tau0 exp(-c (log10(v a_T / v0))^2)` (PHYSICS.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdhesionLaw {
    /// Peak interfacial shear stress (Pa).
    pub tau0: f64,
    /// Velocity of the peak at the reference temperature (m/s).
    pub v0: f64,
    /// Width parameter of the bell in log10 v (dimensionless).
    pub c: f64,
}

impl AdhesionLaw {
    /// Shear stress (Pa) at sliding velocity `v` (m/s) with WLF shift factor `a_t`.
    pub fn shear_stress(&self, v: f64, a_t: f64) -> f64 {
        let l = (v * a_t / self.v0).log10();
        self.tau0 * (-self.c * l * l).exp()
    }
}

/// A rubber compound. Moduli in Pa, times in s at `wlf.reference_temperature`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Display name (preset name or "custom").
    pub name: String,
    /// Equilibrium (long-time) shear modulus `G_eq` (Pa).
    pub shear_modulus: f64,
    /// Bulk modulus `K` (Pa).
    pub bulk_modulus: f64,
    /// Maxwell branches, at the reference temperature.
    pub branches: Vec<Branch>,
    pub wlf: Wlf,
    /// The material's own adhesion law, if it has one.
    pub adhesion: Option<AdhesionLaw>,
}

impl Material {
    /// A purely elastic material (no branches): no hysteresis at all.
    pub fn is_elastic(&self) -> bool {
        self.branches.iter().all(|b| b.shear_modulus == 0.0)
    }

    /// The WLF shift factor at temperature `t` (degrees C).
    pub fn shift_factor(&self, t: f64) -> f64 {
        self.wlf.shift_factor(t)
    }

    /// The relaxation times shifted to temperature `t`: `tau_i(T) = a_T tau_i(T_ref)`.
    pub fn at_temperature(&self, t: f64) -> Material {
        let a = self.shift_factor(t);
        let mut m = self.clone();
        for b in &mut m.branches {
            b.relaxation_time *= a;
        }
        m.wlf.reference_temperature = t;
        m
    }

    /// Glassy (instantaneous) shear modulus `G_eq + sum G_i` (Pa).
    pub fn glassy_shear_modulus(&self) -> f64 {
        self.shear_modulus + self.branches.iter().map(|b| b.shear_modulus).sum::<f64>()
    }

    /// Complex shear modulus `G*(w)` (Pa) at angular frequency `omega` (rad/s), temperature `t`.
    pub fn complex_shear_modulus(&self, omega: f64, t: f64) -> Complex64 {
        let a = self.shift_factor(t);
        let mut g = Complex64::new(self.shear_modulus, 0.0);
        for b in &self.branches {
            let iwt = Complex64::new(0.0, omega * b.relaxation_time * a);
            g += b.shear_modulus * iwt / (1.0 + iwt);
        }
        g
    }

    /// Complex Young's modulus `E* = 9 K G / (3 K + G)` (Pa).
    pub fn complex_youngs_modulus(&self, omega: f64, t: f64) -> Complex64 {
        let g = self.complex_shear_modulus(omega, t);
        let k = self.bulk_modulus;
        9.0 * k * g / (3.0 * k + g)
    }

    /// Plane-strain contact modulus `E*(w) = 4 G (3K + G) / (3K + 4G)` (Pa), PHYSICS.md section 3.
    pub fn plane_strain_modulus(&self, omega: f64, t: f64) -> Complex64 {
        let g = self.complex_shear_modulus(omega, t);
        let k = self.bulk_modulus;
        4.0 * g * (3.0 * k + g) / (3.0 * k + 4.0 * g)
    }
}
