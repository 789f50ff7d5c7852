//! Homogenisation in time of the time-stepped solver (PHYSICS.md section 4): the period means of
//! one sliding period and the test of the periodic steady state over successive periods.
//!
//! Over one sliding period of duration `T` (the road moved by one window), with the trapezoidal
//! rule over the converged steps:
//!
//! * `mu_hys = int F_x dt / int F_z dt`;
//! * `mu_energy = (W_diss + W_fric) / (int F_z dt * v)`, `W_diss` the bulk dissipation of the
//!   Maxwell branches (`int int D dV dt`, or with finite strain the branches' stress power;
//!   [`super::observe::BulkState`]) and `W_fric` the work of a local friction law;
//! * `A/A0 = (1/T) int A/A0 dt`, the fine area `(1/T) int (1/L) int a(p(x)) dx dt` of a local
//!   law, and the per-element dissipation density (time mean, W/m^3) drawn in the block view.
//!
//! [`PeriodMeans`] accumulates one period step by step ([`PeriodMeans::add_step`]) and gives its
//! means ([`PeriodMeans::finish_period`]). [`PeriodicTest`] keeps the sequence of period means
//! `mu_k`, `mu_E,k` and estimates the remaining change of both by the geometric (Aitken)
//! extrapolation `|q_k - q_(k-1)| / (1 - r)`, `r = |q_k - q_(k-1)| / |q_(k-1) - q_(k-2)|`,
//! relative to `max(|mu_k|, |mu_E,k|)`: the run's `periodic_error`.

use super::Obs;

/// The integrals of one sliding period, step by step.
pub(super) struct PeriodMeans {
    fx: f64,
    fz: f64,
    /// Sum over the steps of the mean `A/A0` of the step (the period's steps are equal, so
    /// the time mean is this over the step count: a period in full contact gives exactly 1).
    area: f64,
    fine_area: f64,
    steps: usize,
    /// Bulk dissipation `int D dt` (J/m).
    diss: f64,
    /// Frictional work of a local law (J/m).
    friction_work: f64,
    /// Local pressures of the active nodes at every step of the period (Pa).
    pressures: Vec<f64>,
    /// Per-element dissipation `int D_e dt` (J/m).
    element_diss: Vec<f64>,
}

/// The means of one finished period.
pub(super) struct Period {
    pub mu_hys: f64,
    pub mu_energy: f64,
    /// The local law's share of `mu_energy`.
    pub mu_energy_friction: f64,
    /// Time mean of `A/A0`.
    pub area: f64,
    /// Time mean of the local law's fine area.
    pub fine_area: f64,
    /// Local pressures the period visited (Pa).
    pub pressures: Vec<f64>,
    /// Time-mean dissipation density per element (W/m^3).
    pub diss_density: Vec<f64>,
}

impl PeriodMeans {
    /// An empty period of a block of `elements` elements.
    pub(super) fn new(elements: usize) -> PeriodMeans {
        PeriodMeans {
            fx: 0.0,
            fz: 0.0,
            area: 0.0,
            fine_area: 0.0,
            steps: 0,
            diss: 0.0,
            friction_work: 0.0,
            pressures: Vec::new(),
            element_diss: vec![0.0; elements],
        }
    }

    /// One converged step of length `dt` (the same for every step of a period) from the state
    /// `last` to `now`: trapezoidal terms of the forces and areas, the step's bulk dissipation
    /// `(total, per element)` (J/m, [`super::observe::BulkState::step_energy`]) and the local
    /// law's work `friction_work` (J/m) over the step.
    pub(super) fn add_step(
        &mut self,
        dt: f64,
        last: &Obs,
        now: &Obs,
        bulk: (f64, Vec<f64>),
        friction_work: f64,
    ) {
        let h = 0.5 * dt;
        self.fx += h * (last.fx + now.fx);
        self.fz += h * (last.fz + now.fz);
        self.area += 0.5 * (last.area + now.area);
        self.fine_area += 0.5 * (last.fine_area + now.fine_area);
        self.steps += 1;
        self.diss += bulk.0;
        self.friction_work += friction_work;
        self.pressures.extend_from_slice(&now.pressures);
        for (a, d) in self.element_diss.iter_mut().zip(&bulk.1) {
            *a += d;
        }
    }

    /// The means of the period of duration `period` (s) at velocity `v`; `volume(e)` is the
    /// volume per unit thickness of element `e` (m^2).
    pub(super) fn finish_period(
        self,
        period: f64,
        v: f64,
        volume: impl Fn(usize) -> f64,
    ) -> Period {
        let diss_density = self
            .element_diss
            .iter()
            .enumerate()
            .map(|(e, d)| d / (period * volume(e)))
            .collect();
        Period {
            mu_hys: self.fx / self.fz,
            mu_energy: (self.diss + self.friction_work) / (self.fz * v),
            mu_energy_friction: self.friction_work / (self.fz * v),
            area: self.area / self.steps as f64,
            fine_area: self.fine_area / self.steps as f64,
            pressures: self.pressures,
            diss_density,
        }
    }
}

/// The sequence of period means and the estimate of their remaining change.
#[derive(Default)]
pub(super) struct PeriodicTest {
    /// `mu_hys` of each period.
    pub mu: Vec<f64>,
    /// `mu_energy` of each period.
    pub energy: Vec<f64>,
}

impl PeriodicTest {
    /// `max(|mu_k|, |mu_E,k|)` of the last period (at least 1e-12).
    fn scale(&self) -> f64 {
        let (m, e) = (self.mu.last(), self.energy.last());
        m.map_or(0.0, |m| m.abs())
            .max(e.map_or(0.0, |e| e.abs()))
            .max(1e-12)
    }

    /// Adds a period's means; returns the Aitken estimate of the remaining relative change of
    /// both sequences (`None` before three periods, infinite while the changes do not shrink).
    pub(super) fn push(&mut self, mu: f64, energy: f64) -> Option<f64> {
        self.mu.push(mu);
        self.energy.push(energy);
        let k = self.mu.len();
        if k < 3 {
            return None;
        }
        let scale = self.scale();
        // geometric (Aitken) estimate of the remaining change of a period sequence
        let remaining = |q: &[f64]| {
            let d1 = (q[k - 1] - q[k - 2]).abs();
            let d0 = (q[k - 2] - q[k - 3]).abs();
            if d1 <= 1e-14 * scale {
                0.0
            } else if d1 < d0 {
                d1 / (1.0 - d1 / d0) / scale
            } else {
                f64::INFINITY
            }
        };
        Some(remaining(&self.mu).max(remaining(&self.energy)))
    }

    /// Whether the last period's means still moved by more than `threshold` (relative) from the
    /// one before (always after the first period).
    pub(super) fn moving(&self, threshold: f64) -> bool {
        let k = self.mu.len();
        if k <= 1 {
            return true;
        }
        let scale = self.scale();
        (self.mu[k - 1] - self.mu[k - 2]).abs() > threshold * scale
            || (self.energy[k - 1] - self.energy[k - 2]).abs() > threshold * scale
    }

    /// The periodic error of a run that ended with `estimate` (the last [`PeriodicTest::push`]):
    /// where the geometric estimate is infinite (the changes did not shrink) the last change
    /// itself, relative (a lower bound of the remaining change).
    pub(super) fn final_error(&self, estimate: f64) -> f64 {
        let k = self.mu.len();
        if estimate.is_finite() || k < 2 {
            return estimate;
        }
        let scale = self.scale();
        ((self.mu[k - 1] - self.mu[k - 2]).abs())
            .max((self.energy[k - 1] - self.energy[k - 2]).abs())
            / scale
    }
}
