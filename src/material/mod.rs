//! Rubber: a generalized Maxwell (Prony) model on an equilibrium branch, WLF time-temperature
//! superposition, complex moduli, and the adhesion law of PHYSICS.md section 6.
//!
//! Small-strain limit (PHYSICS.md section 3):
//!
//! `G*(w) = G_eq + sum_i G_i (i w tau_i) / (1 + i w tau_i)`, with `tau_i(T) = a_T tau_i(T_ref)` and
//! `log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref)`.
//!
//! The plane-strain contact modulus is `E*(w) = 4 G (3K + G) / (3K + 4G)` with the complex `G`.

//! Submodules: [`havriliak_negami`] (the analytic master curves of the presets), [`nnls`]
//! (Lawson-Hanson non-negative least squares), [`fit`] (Prony fit to DMA master curves and the
//! CSV loader) and [`presets`] (the shipped compounds, `assets/materials/*.toml`).

pub mod fit;
pub mod havriliak_negami;
pub mod nnls;
pub mod presets;

pub use fit::{
    FitError, MasterCurve, MasterCurveError, MasterCurvePoint, ModulusUnit, PronyFit,
    PronyFitOptions, fit_prony, load_master_curve,
};
pub use havriliak_negami::HavriliakNegami;
pub use presets::{PRESET_NAMES, preset};

use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A material parameter that is out of range. `field` is the key path as in the TOML form, e.g.
/// `branches[2].relaxation_time` or `wlf.c2`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("material `{material}`: `{field}` {problem}")]
    Invalid {
        material: String,
        field: String,
        problem: String,
    },
    #[error(
        "material `{material}`: temperature {temperature} C is outside the WLF range: \
         `wlf.c2` + T - `wlf.reference_temperature` = {denominator} must be > 0 \
         (T > {limit} C)"
    )]
    Temperature {
        material: String,
        temperature: f64,
        denominator: f64,
        limit: f64,
    },
}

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

    /// The same material with the branches far outside the time scales of a run lumped, two
    /// groups into one branch each (the others unchanged):
    ///
    /// * fast, `tau_i < tau_fast` (`omega tau_i << 1` at every frequency the run resolves):
    ///   `G_i i w tau_i / (1 + i w tau_i) = G_i (i w tau_i + (w tau_i)^2) + O((w tau_i)^3)`, so
    ///   one branch with the same first two moments `sum G tau`, `sum G tau^2`
    ///   (`tau_f = sum G tau^2 / sum G tau`, `G_f = (sum G tau)^2 / sum G tau^2`) has the group's
    ///   `G*` to a relative `O((w tau_fast)^2)`;
    /// * slow, `tau_i > tau_slow` (`omega tau_i >> 1` at the lowest frequency): `G_i (1 - i /
    ///   (w tau_i)) + O((w tau_i)^-2)`, so one branch with `G_s = sum G` and `sum G / tau`
    ///   preserved (`tau_s = G_s / sum (G / tau)`) has the group's storage and loss to a relative
    ///   `O(1 / (w tau_slow))`.
    ///
    /// The glassy modulus `G_eq + sum G_i` and the relaxed one are unchanged. The solver uses
    /// this to skip the branches that only act as a damper below the time step or as a spring
    /// over the whole run (see `solver::transient`): the material update costs in proportion to
    /// the number of branches.
    pub fn lumped(&self, tau_fast: f64, tau_slow: f64) -> Material {
        let mut m = self.clone();
        let live: Vec<Branch> = self
            .branches
            .iter()
            .filter(|b| b.shear_modulus > 0.0)
            .copied()
            .collect();
        let fast: Vec<&Branch> = live
            .iter()
            .filter(|b| b.relaxation_time < tau_fast)
            .collect();
        let slow: Vec<&Branch> = live
            .iter()
            .filter(|b| b.relaxation_time > tau_slow && b.relaxation_time >= tau_fast)
            .collect();
        let mut out: Vec<Branch> = live
            .iter()
            .filter(|b| b.relaxation_time >= tau_fast && b.relaxation_time <= tau_slow)
            .copied()
            .collect();
        if fast.len() >= 2 {
            let m1: f64 = fast
                .iter()
                .map(|b| b.shear_modulus * b.relaxation_time)
                .sum();
            let m2: f64 = fast
                .iter()
                .map(|b| b.shear_modulus * b.relaxation_time * b.relaxation_time)
                .sum();
            out.push(Branch {
                shear_modulus: m1 * m1 / m2,
                relaxation_time: m2 / m1,
            });
        } else {
            out.extend(fast.iter().map(|b| **b));
        }
        if slow.len() >= 2 {
            let g: f64 = slow.iter().map(|b| b.shear_modulus).sum();
            let r: f64 = slow
                .iter()
                .map(|b| b.shear_modulus / b.relaxation_time)
                .sum();
            out.push(Branch {
                shear_modulus: g,
                relaxation_time: g / r,
            });
        } else {
            out.extend(slow.iter().map(|b| **b));
        }
        out.sort_by(|a, b| a.relaxation_time.total_cmp(&b.relaxation_time));
        m.branches = out;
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

    /// Complex Young's modulus at frequency `frequency` (Hz, `w = 2 pi f`), temperature `t` (C):
    /// the quantity a DMA in tension reports as `E' + i E''` (Pa).
    pub fn youngs_modulus_at_frequency(&self, frequency: f64, t: f64) -> Complex64 {
        self.complex_youngs_modulus(2.0 * PI * frequency, t)
    }

    /// Storage modulus `E'(f, T) = Re E*(2 pi f)` (Pa) of the Young's modulus
    /// `E* = 9 K G* / (3 K + G*)`; `frequency` in Hz, `t` in C.
    pub fn storage_modulus(&self, frequency: f64, t: f64) -> f64 {
        self.youngs_modulus_at_frequency(frequency, t).re
    }

    /// Loss modulus `E''(f, T) = Im E*(2 pi f)` (Pa); `frequency` in Hz, `t` in C.
    pub fn loss_modulus(&self, frequency: f64, t: f64) -> f64 {
        self.youngs_modulus_at_frequency(frequency, t).im
    }

    /// Loss factor `tan delta = E'' / E'` of the Young's modulus (dimensionless). With a finite
    /// `K` it differs slightly from the shear `G'' / G'` (by the `G/K` terms of `E*`).
    pub fn tan_delta(&self, frequency: f64, t: f64) -> f64 {
        let e = self.youngs_modulus_at_frequency(frequency, t);
        e.im / e.re
    }

    /// Shear relaxation modulus `G(t) = G_eq + sum_i G_i exp(-t / tau_i(T))` (Pa) at time `time`
    /// (s, `>= 0`) after a step strain, temperature `t` (C). `G(0) = G_eq + sum G_i` (glassy),
    /// `G(inf) = G_eq` (relaxed).
    pub fn relaxation_modulus(&self, time: f64, t: f64) -> f64 {
        let a = self.shift_factor(t);
        self.shear_modulus
            + self
                .branches
                .iter()
                .map(|b| b.shear_modulus * (-time / (b.relaxation_time * a)).exp())
                .sum::<f64>()
    }

    /// Checks every parameter once, naming the offending field:
    /// `shear_modulus` (`G_eq`) and `bulk_modulus` (`K`) positive and finite; each
    /// `branches[i].shear_modulus` finite and `>= 0` (a zero branch is allowed and inert),
    /// `branches[i].relaxation_time` positive and finite; `wlf.c1`, `wlf.c2`,
    /// `wlf.reference_temperature` finite with `wlf.c2 > 0` (so that `T = T_ref` is in range);
    /// `adhesion.tau0 >= 0`, `adhesion.v0 > 0`, `adhesion.c >= 0`, all finite. The WLF range at
    /// a particular temperature is checked by [`Material::validate_temperature`].
    pub fn validate(&self) -> Result<(), MaterialError> {
        let bad = |field: String, problem: String| MaterialError::Invalid {
            material: self.name.clone(),
            field,
            problem,
        };
        let positive = |field: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(bad(
                    field.to_string(),
                    format!("must be positive and finite, got {x}"),
                ))
            }
        };
        let non_negative = |field: &str, x: f64| {
            if x.is_finite() && x >= 0.0 {
                Ok(())
            } else {
                Err(bad(
                    field.to_string(),
                    format!("must be finite and >= 0, got {x}"),
                ))
            }
        };
        let finite = |field: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(bad(field.to_string(), format!("must be finite, got {x}")))
            }
        };
        positive("shear_modulus", self.shear_modulus)?;
        positive("bulk_modulus", self.bulk_modulus)?;
        for (i, b) in self.branches.iter().enumerate() {
            non_negative(&format!("branches[{i}].shear_modulus"), b.shear_modulus)?;
            positive(&format!("branches[{i}].relaxation_time"), b.relaxation_time)?;
        }
        finite("wlf.c1", self.wlf.c1)?;
        positive("wlf.c2", self.wlf.c2)?;
        finite("wlf.reference_temperature", self.wlf.reference_temperature)?;
        if let Some(a) = &self.adhesion {
            non_negative("adhesion.tau0", a.tau0)?;
            positive("adhesion.v0", a.v0)?;
            non_negative("adhesion.c", a.c)?;
        }
        Ok(())
    }

    /// Checks that temperature `t` (C) is finite and inside the WLF range,
    /// `c2 + t - T_ref > 0`, where `log10 a_T` is finite and the shift is monotone.
    pub fn validate_temperature(&self, t: f64) -> Result<(), MaterialError> {
        let denominator = self.wlf.c2 + t - self.wlf.reference_temperature;
        if t.is_finite() && denominator > 0.0 {
            Ok(())
        } else {
            Err(MaterialError::Temperature {
                material: self.name.clone(),
                temperature: t,
                denominator,
                limit: self.wlf.reference_temperature - self.wlf.c2,
            })
        }
    }
}
