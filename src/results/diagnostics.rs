//! How far to trust a result: the error budget and status every result carries
//! (CONTRACT.md, `diagnostics`).
//!
//! A solver fills what it knows of its own run (contact residuals, energy gap, periodic
//! error, warnings about the model's limits); the scale chain adds the tables' interpolation
//! error and the coupling error against the whole band; the sweep adds what concerns
//! adhesion. [`Diagnostics::merge`] joins the parts. The status is never better than its worst
//! part: any `not_converged` part makes the whole result `not_converged`; any warning makes an
//! `ok` result a `warning`.

use serde::{Deserialize, Serialize};

/// `ok`: every check met its threshold; `warning`: a result, but read the warnings;
/// `not_converged`: the solver stopped above a documented threshold: written with all results,
/// and `rfx run` exits 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    #[default]
    Ok,
    Warning,
    NotConverged,
}

impl Status {
    /// `ok`, `warning`, `not_converged` (the JSON and CSV spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Warning => "warning",
            Status::NotConverged => "not_converged",
        }
    }
}

/// The whole band solved at once beside the scale chain (CONTRACT.md `whole_band`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WholeBand {
    pub mu_hys: f64,
    pub contact_area_ratio: f64,
}

/// The error budget of one result (CONTRACT.md). `None` fields are written as `null`: not
/// computed for this kind of run (the field's doc says when).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    pub status: Status,
    /// Sentences, each naming what was met and its figure.
    pub warnings: Vec<String>,
    /// `mu_energy / mu_hys - 1`; `None` where `mu_hys` is zero by construction (an elastic
    /// frictionless scene).
    pub energy_gap: Option<f64>,
    /// Estimated remaining relative change of `mu` with more sliding periods (time-stepped
    /// runs); `None` otherwise.
    pub periodic_error: Option<f64>,
    /// Largest checked interpolation error of the finer scales' tables; `None` for one scale.
    pub table_error: Option<f64>,
    /// The resolution's own error estimate behind `numerics.tolerance`; `None` if not computed.
    pub discretisation_error: Option<f64>,
    /// `mu_hys(chain) / mu_hys(whole band) - 1` (multi-scale scenes); `None` with a warning
    /// where the whole band was not solved.
    pub coupling_error: Option<f64>,
    pub whole_band: Option<WholeBand>,
    /// Largest relative residual of the contact solution (penetration, tension,
    /// complementarity, load), where the solver certifies it; `None` otherwise.
    pub contact_residual: Option<f64>,
}

impl Diagnostics {
    /// Adds a warning (an `ok` status becomes `warning`).
    pub fn warn(&mut self, message: impl Into<String>) {
        self.warnings.push(message.into());
        self.status = self.status.max(Status::Warning);
    }

    /// Marks the result `not_converged`, with the reason among the warnings.
    pub fn not_converged(&mut self, message: impl Into<String>) {
        self.warnings.push(message.into());
        self.status = Status::NotConverged;
    }

    /// Joins another part's budget into this one: the worse status, both warnings, and each
    /// field this one does not have yet (or the larger error where both have one).
    pub fn merge(&mut self, other: &Diagnostics) {
        self.status = self.status.max(other.status);
        for w in &other.warnings {
            if !self.warnings.contains(w) {
                self.warnings.push(w.clone());
            }
        }
        let worst = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(if y.abs() > x.abs() { y } else { x }),
            (x, y) => x.or(y),
        };
        self.energy_gap = worst(self.energy_gap, other.energy_gap);
        self.periodic_error = worst(self.periodic_error, other.periodic_error);
        self.table_error = worst(self.table_error, other.table_error);
        self.discretisation_error = worst(self.discretisation_error, other.discretisation_error);
        self.contact_residual = worst(self.contact_residual, other.contact_residual);
        self.coupling_error = self.coupling_error.or(other.coupling_error);
        self.whole_band = self.whole_band.or(other.whole_band);
    }
}
