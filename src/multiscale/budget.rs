//! The error budget of one velocity point through the chain (CONTRACT.md `diagnostics`): every
//! FE run's own diagnostics, the finer scales' table errors and the small-strain model's limits
//! per scale, merged into the point's.
//!
//! * Each run's diagnostics (time-stepped: periodic error, energy gap and their status; see
//!   `solver::limits`) are merged with their warnings prefixed by the scale and, for a table
//!   point, its pressure; `periodic_error` is the worst over the runs. (The elastic pressure
//!   estimates of the top-down pass are not results and are not merged.)
//! * `table_error`: the largest checked interpolation error of the finer scales' tables
//!   (`None` for one scale); above `numerics.table_tolerance` a warning that says why the
//!   refinement stopped (the run budget). A table run that failed (the solver's error, with the
//!   scale, pressure and reason) leaves a hole in its table and makes the point
//!   `not_converged`: the sweep goes on and writes it with the others.
//! * `discretisation_error`: on a chain whose every run was checked at half its fixed elements
//!   with the finer scales' check-level tables (`solver::resolution::solve_fixed`), the
//!   coarsest run's estimate: the whole chain at half the elements against the whole chain, the
//!   scales' errors added with their signs. Otherwise (a resolution refined to the tolerance,
//!   a check that failed) the largest of the runs' own estimates, which overstates the point's
//!   where the runs' errors partly cancel.
//! * `energy_gap`: the point's own, `mu_energy / mu_hys - 1` of the coarsest scale (whose
//!   `mu_energy` holds the finer scales' dissipation as the local law's work).
//! * A table over its time budget (`numerics.table_time_budget`), solved with the small-strain
//!   steady solver instead: a warning with the figures, and that model's limits on the scale.
//! * The small-strain model's limits (`solver::limits::small_strain_limits`) per scale: the
//!   window's rms slope and the largest spread `p_98 - p_2` of the local contact pressures of
//!   the scale's runs over `|G*|` at the band's shortest wavelength.

use crate::results::Diagnostics;
use crate::solver::{self, MicroResult, limits};

use super::{Chain, table::Table};

impl Chain<'_> {
    /// The diagnostics of a velocity point: the coarsest run `coarsest` and the finer scales'
    /// `tables` (index as the windows, `None` on the coarsest), at velocity `velocity`.
    pub(super) fn point_diagnostics(
        &self,
        velocity: f64,
        coarsest: &MicroResult,
        tables: &[Option<Table>],
    ) -> Diagnostics {
        let n = self.windows.len();
        let mut d = Diagnostics::default();
        let prefix = |number: usize| {
            if n > 1 {
                format!("scale {number}: ")
            } else {
                String::new()
            }
        };
        merge_prefixed(&mut d, &coarsest.diagnostics, &prefix(self.number(0)));
        self.scale_limits(
            &mut d,
            0,
            self.windows[0].numerics.model,
            velocity,
            limits::pressure_spread(coarsest),
            &prefix(self.number(0)),
        );
        let mut table_error: Option<f64> = None;
        for (index, table) in tables.iter().enumerate() {
            let Some(t) = table else { continue };
            let number = self.number(index);
            // the resolution warnings of a table's runs, one per scale: how many, the worst
            let mut coarse: Vec<(f64, f64)> = Vec::new();
            for p in t.points() {
                let mut part = p.diagnostics.clone();
                part.warnings.retain(|w| {
                    let resolution = w.starts_with(solver::resolution::WARNING_PREFIX);
                    if resolution {
                        coarse.push((
                            p.pressure,
                            p.diagnostics.discretisation_error.unwrap_or(0.0),
                        ));
                    }
                    !resolution
                });
                merge_prefixed(
                    &mut d,
                    &part,
                    &format!("scale {number} at p = {:.3e} Pa: ", p.pressure),
                );
            }
            if let Some(&(pw, worst)) = coarse.iter().max_by(|a, b| a.1.total_cmp(&b.1)) {
                d.warn(format!(
                    "scale {number}: resolution: the error estimate exceeds numerics.tolerance \
                     = {} % in {} of its {} table runs, at most {:.2} % (p = {pw:.3e} Pa); \
                     raise numerics.elements_per_wavelength or lower numerics.tolerance",
                    100.0 * self.scene.numerics.tolerance(),
                    coarse.len(),
                    t.points().len(),
                    100.0 * worst
                ));
            }
            let local = t
                .points()
                .iter()
                .map(|p| p.local_pressure_quantiles[3] - p.local_pressure_quantiles[1])
                .fold(0.0, f64::max);
            if let Some(why) = &t.fallback {
                d.warn(why.clone());
            }
            let model = t.model(&self.windows[index]);
            self.scale_limits(&mut d, index, model, velocity, local, &prefix(number));
            for (_, reason) in &t.failures {
                d.not_converged(format!(
                    "{reason} (the table goes on without this point; the coarser scale's law \
                     interpolates or extrapolates across it)"
                ));
            }
            table_error = Some(table_error.unwrap_or(0.0).max(t.error));
            if t.error > t.tolerance {
                let why = if t.spent {
                    format!(
                        "the run budget of {} points was spent",
                        super::MAX_TABLE_POINTS
                    )
                } else {
                    "an interval was left unchecked".to_string()
                };
                d.warn(format!(
                    "scale {number}: table interpolation error {:.2} % above \
                     numerics.table_tolerance = {:.2} % ({} points; {why})",
                    100.0 * t.error,
                    100.0 * t.tolerance,
                    t.points().len()
                ));
            }
        }
        d.table_error = table_error;
        if n > 1 && coarsest.stats.check.is_some_and(|c| c.chained) {
            d.discretisation_error = coarsest.diagnostics.discretisation_error;
        }
        d.energy_gap = limits::energy_gap(coarsest.mu_hys, coarsest.mu_energy);
        d
    }

    /// The small-strain limits of window `index`, solved with `model`, whose runs' local
    /// pressures spread over `local` (Pa).
    fn scale_limits(
        &self,
        d: &mut Diagnostics,
        index: usize,
        model: solver::Model,
        velocity: f64,
        local: f64,
        prefix: &str,
    ) {
        let w = &self.windows[index];
        let m = &self.scene.material;
        let omega = 2.0 * std::f64::consts::PI * velocity / w.shortest_wavelength;
        let g = m
            .complex_shear_modulus(omega, self.scene.conditions.temperature)
            .norm();
        // a scale the scene meant to solve with finite strain (its table over the time budget)
        let remedy = if model == w.numerics.model {
            solver::limits::FINITE_STRAIN_REMEDY
        } else {
            solver::limits::TABLE_BUDGET_REMEDY
        };
        for msg in solver::limits::small_strain_limits(
            model,
            limits::rms_slope(&w.profile),
            local,
            g,
            remedy,
        ) {
            d.warn(format!("{prefix}{msg}"));
        }
    }
}

/// Merges `part` into `d` with every warning prefixed.
fn merge_prefixed(d: &mut Diagnostics, part: &Diagnostics, prefix: &str) {
    let mut p = part.clone();
    for w in &mut p.warnings {
        *w = format!("{prefix}{w}");
    }
    d.merge(&p);
}
