//! Numerical settings of a scene's `[numerics]` table. Every key is optional; the defaults
//! (quality `standard`) must already be accurate.
//!
//! Each optional key has a resolved accessor (`elements_per_wavelength()`, ...) that applies the
//! quality preset when the key is absent. The defaults were chosen by the convergence study in
//! `tests/solver_convergence.rs` (mesh and time step) and by the exact references in
//! `tests/solver_reference.rs`: at `standard`, the elastic Westergaard area and the full-contact
//! viscoelastic friction of a sinusoid are within 1 % of their closed forms.

use serde::{Deserialize, Serialize};

/// Constitutive model of the rubber block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// Simo-type finite-strain viscoelasticity on a Neo-Hooke equilibrium branch.
    #[default]
    FiniteStrain,
    /// Small-strain linear viscoelasticity.
    SmallStrain,
}

/// How a small-strain scene is solved (`numerics.small_strain_solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElasticSolver {
    /// The FE block condensed exactly onto its contact face (one 2x2 block-tridiagonal solve per
    /// Fourier mode of the periodic mesh), the contact solved on the face with small-slope
    /// kinematics (vertical gap at the reference node position, vertical contact force), as in
    /// the linear theory of Westergaard and of boundary-element codes. An elastic frictionless
    /// scene is solved quasi-statically (`solver::condensed`); a sliding one (Prony branches or
    /// a local friction law) for its periodic steady state, with the complex modulus of each
    /// mode's sliding frequency (`solver::steady`): no time step, no transient.
    #[default]
    Condensed,
    /// The full FE system with the linear theory's contact (the vertical gap at the reference
    /// node positions, a local law's friction horizontal, as the steady solver), time-stepped
    /// through compression, hold and sliding like every finite-strain scene.
    Full,
}

/// Resolution preset: sets mesh and time-step defaults that explicit keys override.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quality {
    Draft,
    #[default]
    Standard,
    Fine,
}

/// The `[numerics]` table.
///
/// The time-axis keys (`steps_per_wavelength`, `ramp_steps`, `ramp_time`, `hold_time`,
/// `sliding_periods`, `periodic_tolerance`, `max_newton_iterations`, `jacobian_reuse`,
/// `lump_spectrum`, `max_cutbacks`) govern the time-stepped solver. The steady solver of a
/// sliding small-strain scene (`solver::steady`) has no time axis and does not read them: its
/// result is the periodic steady state itself, which no compression history or hold changes
/// (the limit of the time-stepped run after many periods). The condensed elastic solver reads
/// `ramp_steps` and `ramp_time` (its load steps).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    pub model: Model,
    pub quality: Quality,
    /// Relative error target of `mu_hys` and `A/A0` (the face solvers: small strain). Unless
    /// `elements_per_wavelength` is set, the mesh is refined by factors of 2 from 16 elements
    /// per shortest wavelength until the Richardson estimate of the finest level's error meets
    /// it (`solver::resolution`); the estimate is the result's `discretisation_error`. A
    /// sampled profile (a file or the generator) is never meshed finer than one element per
    /// sample: past that the data hold nothing more, and an unmet target is a warning.
    /// Default: draft 0.05, standard 0.01, fine 0.002.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Sampling step (m) of the profile the scene's windows come from, for the resolution cap
    /// above; set by the scale chain for sampled profiles, not a scene key.
    #[serde(skip)]
    pub sample_spacing: Option<f64>,
    /// Leave out the steady solver's time-domain energy check (`mu_energy` is then the modal
    /// dissipation): set for the coarse level that estimates a fixed resolution's error, whose
    /// `mu_hys` and `A/A0` are all it gives; not a scene key.
    #[serde(skip)]
    pub skip_energy_check: bool,
    /// Leave out the steady solver's drawn fields (the deformed block and the instantaneous
    /// dissipation of the micro view; the result's mesh is then empty): set for the coarse
    /// level that estimates a fixed resolution's error, which nobody draws; not a scene key.
    #[serde(skip)]
    pub skip_fields: bool,
    // (with `skip_energy_check` too, the steady solver computes no dissipation at all: the run
    // only estimates another's error, its `mu_energy` is NaN)
    /// Keep what the drawn fields need instead of drawing them (the steady solver: the result's
    /// `pending_fields`, drawn by [`super::MicroResult::with_fields`]): set for every run of a
    /// scale chain, whose fields only a view draws (the explorer draws the one it shows; a
    /// command-line run none). Not a scene key.
    #[serde(skip)]
    pub defer_fields: bool,
    /// Columns exactly `round(L / lambda_min * elements_per_wavelength)`, not moved to a
    /// transform-friendly count (`problem::face_columns`): set by the convergence study,
    /// whose levels between the powers of two would otherwise be moved unlike the others.
    /// Not a scene key.
    #[serde(skip)]
    pub exact_columns: bool,
    /// The contact pressure `(x, p)` of the same problem solved at another resolution (the
    /// resolution study's level before), from which the steady solver starts its first road
    /// offset's contact instead of the symmetric part's solution; every solution is still
    /// certified on its own. Set by [`super::resolution`]; not a scene key.
    #[serde(skip)]
    pub start_pressure: Option<std::sync::Arc<Vec<(f64, f64)>>>,
    /// The finer scales' local law at their own check resolution (a table of their runs'
    /// coarse levels, see [`super::resolution::solve_fixed`]): the coarse level of a fixed
    /// resolution's error estimate uses it instead of `local_law`, so that the estimate is the
    /// whole chain's at half the elements against the whole chain at the fixed ones. Set by
    /// the scale chain; not a scene key.
    #[serde(skip)]
    pub check_law: Option<std::sync::Arc<super::LocalLaw>>,
    /// Normal compliance (m/Pa) of a contact layer between the block's face and the road, in
    /// series with the block: a face node at the local pressure `p` stands `d p` further from
    /// the road than the block's face alone (a linear Winkler layer; the steady solver's
    /// contact operator gets `C + (d / h) I`, `h` the node spacing). The interfacial stiffness
    /// `1 / d = -dp/d u_mean` of a finer roughness (the effective-modulus coupling of
    /// `examples/coupling_corrected.rs`, docs/multiscale.md); read by the steady solver only,
    /// not a scene key.
    #[serde(skip)]
    pub interface_compliance: Option<f64>,
    /// A nonlinear contact layer in series instead: points `[p, delta]` (Pa, m) of the layer's
    /// compression `delta(p)` at the local pressure `p`, from `[0, 0]`, `p` increasing and
    /// `delta` nondecreasing, piecewise linear between them and continued with the last
    /// interval's slope. The steady solver splits it as `delta(p) = D p + (delta(p) - D p)`
    /// with `D` half its largest slope: the linear part in the contact operator, the rest in
    /// the heights, by fixed-point rounds (with the local law's): the remainder's slope is in
    /// `[-D, D]`, so each round contracts the error by `D / (c_min + D) < 1`. Read by the
    /// steady solver only, not a scene key.
    #[serde(skip)]
    pub interface_layer: Option<Vec<[f64; 2]>>,
    /// Surface elements per shortest wavelength (horizontal element size `lambda_min / n`).
    /// Set: a fixed resolution (no error estimate). Unset: the face solvers choose it from
    /// `tolerance`; the time-stepped solver takes draft 32, standard 64, fine 128 (see
    /// `docs/stability.md` for the error each reaches: the contact area of partial contact
    /// needs the finer mesh, the full-contact friction of a sinusoid is within 0.2 % already at
    /// 32).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements_per_wavelength: Option<usize>,
    /// Time steps per shortest wavelength of sliding (`dt = lambda_min / (n v)`).
    /// Default: draft 16, standard 32, fine 64. The time step, not the mesh, limits the
    /// accuracy of `mu_hys` on a sinusoid (second order in `dt`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_wavelength: Option<usize>,
    /// The time step is the rough-window default, not the scene's: a time-stepped run whose
    /// energy gap exceeds `limits::ENERGY_GAP_WARNING` is repeated with twice the steps, up to
    /// `limits::STEP_REFINEMENTS` times (`solver::solve`). Set by
    /// `multiscale::rough_numerics` where `steps_per_wavelength` is unset; not a scene key.
    #[serde(skip)]
    pub refine_steps: bool,
    /// The wall time a repetition of that refinement may take, in units of the run it repeats
    /// (default `limits::REPETITION_TIME`, and at least `limits::REPETITION_FLOOR` s; set, no
    /// floor); not a scene key (a scene that wants the finer step whatever it costs sets
    /// `steps_per_wavelength`).
    #[serde(skip)]
    pub repetition_time: Option<f64>,
    /// Block depth as a multiple of the window length, `H = depth_factor * L` (>= 1).
    /// Default 1: the deformation of a wavelength `lambda <= L` decays like `exp(-2 pi y / lambda)`,
    /// so at `y = L` it is below 0.2 % of its surface value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_factor: Option<f64>,
    /// Geometric growth ratio of the element heights from the contact face to the top (>= 1).
    /// Default 1.15.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grading: Option<f64>,
    /// Load steps of the compression ramp. Default 10.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_steps: Option<usize>,
    /// Duration of the compression ramp (s). Default: `ramp_steps` sliding time steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_time: Option<f64>,
    /// Hold time at full load before sliding starts (s). Default: 5 times the longest relaxation
    /// time at the scene temperature (every branch relaxed to below 1 %), taken with geometrically
    /// growing steps so that a long hold costs only a few dozen steps. 0 for an elastic material.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_time: Option<f64>,
    /// Most sliding periods (whole windows) to run. Default: draft 8, standard 20, fine 40.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sliding_periods: Option<usize>,
    /// Sliding stops once the estimated remaining change of the per-period friction is below this
    /// fraction of it (geometric (Aitken) estimate from three successive periods). Default: draft
    /// 3e-3, standard 1e-3, fine 2e-4.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periodic_tolerance: Option<f64>,
    /// Newton tolerance on the residual, relative to the nodal contact force `p0 h`. Default 1e-9.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub newton_tolerance: Option<f64>,
    /// Newton iterations before a step is cut back. Default 25.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_newton_iterations: Option<usize>,
    /// Reuse the last LU factorisation while it contracts the residual by 10x per iteration
    /// (modified Newton); `false` refactorises the exact tangent every iteration. Default true.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jacobian_reuse: Option<bool>,
    /// Lump the Prony branches far outside the run's time scales (relaxation times below
    /// `0.01 / omega_max`, `omega_max = pi v / h` the mesh's highest sliding frequency, into one
    /// branch, and above `1000 / omega_min`, `omega_min = 2 pi v / L` the window's lowest, into
    /// another; see `Material::lumped`): the loss modulus changes by well under 0.1 % at the
    /// frequencies the mesh resolves, at a fraction of the cost for a broad spectrum (27 branches
    /// of a preset become 10 to 14). Default true.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lump_spectrum: Option<bool>,
    /// Successive halvings of a step before the solver gives up. Default 6.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_cutbacks: Option<usize>,
    /// Solver of a small-strain scene: `"condensed"` (default), the FE block condensed onto its
    /// contact face (an elastic frictionless scene: `solver::condensed`, quasi-static; a
    /// sliding one, viscoelastic or with a local friction law: `solver::steady`, its periodic
    /// steady state directly), or `"full"`, the full FE system time-stepped like a
    /// finite-strain scene. Finite-strain scenes always use the full FE system. The older name
    /// `elastic_solver` is accepted.
    #[serde(skip_serializing_if = "Option::is_none", alias = "elastic_solver")]
    pub small_strain_solver: Option<ElasticSolver>,
    /// Target of the checked interpolation error of each finer scale's table `mu(p)`, `a(p)`
    /// (relative, log-log interpolation; CONTRACT.md). A table is refined, one FE run at each
    /// checked interval's log-midpoint, until every interval's check meets it or the table's run
    /// budget (`multiscale::MAX_TABLE_POINTS` points) is spent; then the result gets a warning
    /// with the figure.
    /// Default 0.02.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table_tolerance: Option<f64>,
    /// Wall-time budget (s) of each finer scale's time-stepped table (finite strain, or
    /// `small_strain_solver = "full"`). Its runs are stopped once the table has run this long,
    /// or once one of them, at its own pace, cannot end within four times the budget (the pace
    /// of its compression and hold) or twice (of its sliding steps), counting the least steps a
    /// run takes: its compression, hold and three sliding periods; the scale's table is
    /// then solved with the small-strain model's steady solver, and every result says so in a
    /// warning with the figures. 0 solves every finer scale that way at once (finite strain on
    /// the coarsest scale alone). Default 900.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table_time_budget: Option<f64>,
}

impl Numerics {
    /// Surface elements per shortest wavelength.
    pub fn elements_per_wavelength(&self) -> usize {
        self.elements_per_wavelength.unwrap_or(match self.quality {
            Quality::Draft => 32,
            Quality::Standard => 64,
            Quality::Fine => 128,
        })
    }

    /// Time steps per shortest wavelength of sliding.
    pub fn steps_per_wavelength(&self) -> usize {
        self.steps_per_wavelength.unwrap_or(match self.quality {
            Quality::Draft => 16,
            Quality::Standard => 32,
            Quality::Fine => 64,
        })
    }

    /// `H / L`.
    pub fn depth_factor(&self) -> f64 {
        self.depth_factor.unwrap_or(1.0)
    }

    /// Growth ratio of the element heights.
    pub fn grading(&self) -> f64 {
        self.grading.unwrap_or(1.15)
    }

    /// Load steps of the ramp.
    pub fn ramp_steps(&self) -> usize {
        self.ramp_steps.unwrap_or(10)
    }

    /// Most sliding periods.
    pub fn sliding_periods(&self) -> usize {
        self.sliding_periods.unwrap_or(match self.quality {
            Quality::Draft => 8,
            Quality::Standard => 20,
            Quality::Fine => 40,
        })
    }

    /// Relative tolerance of the periodic steady state.
    pub fn periodic_tolerance(&self) -> f64 {
        self.periodic_tolerance.unwrap_or(match self.quality {
            Quality::Draft => 3e-3,
            Quality::Standard => 1e-3,
            Quality::Fine => 2e-4,
        })
    }

    /// The relative error target of `mu_hys` and `A/A0` (see the `tolerance` key).
    pub fn tolerance(&self) -> f64 {
        self.tolerance.unwrap_or(match self.quality {
            Quality::Draft => 0.05,
            Quality::Standard => 0.01,
            Quality::Fine => 0.002,
        })
    }

    /// Relative Newton tolerance.
    pub fn newton_tolerance(&self) -> f64 {
        self.newton_tolerance.unwrap_or(1e-9)
    }

    /// Newton iteration cap.
    pub fn max_newton_iterations(&self) -> usize {
        self.max_newton_iterations.unwrap_or(25)
    }

    /// Jacobian reuse.
    pub fn jacobian_reuse(&self) -> bool {
        self.jacobian_reuse.unwrap_or(true)
    }

    /// Whether far-off branches are lumped.
    pub fn lump_spectrum(&self) -> bool {
        self.lump_spectrum.unwrap_or(true)
    }

    /// Cut-back cap.
    pub fn max_cutbacks(&self) -> usize {
        self.max_cutbacks.unwrap_or(6)
    }

    /// Target interpolation error of a finer scale's table.
    pub fn table_tolerance(&self) -> f64 {
        self.table_tolerance.unwrap_or(0.02)
    }

    /// Wall-time budget (s) of a finer scale's time-stepped table.
    pub fn table_time_budget(&self) -> f64 {
        self.table_time_budget.unwrap_or(900.0)
    }

    /// Solver of an elastic small-strain frictionless scene.
    pub fn small_strain_solver(&self) -> ElasticSolver {
        self.small_strain_solver.unwrap_or_default()
    }

    /// Checks every explicitly set key; the error names the key (`numerics.<key>`) and the problem.
    pub fn validate(&self) -> Result<(), String> {
        fn int_range(key: &str, v: Option<usize>, lo: usize, hi: usize) -> Result<(), String> {
            match v {
                Some(n) if n < lo || n > hi => Err(format!(
                    "numerics.{key} = {n} is out of range (expected {lo} ..= {hi})"
                )),
                _ => Ok(()),
            }
        }
        fn real_range(key: &str, v: Option<f64>, lo: f64, hi: f64) -> Result<(), String> {
            match v {
                Some(x) if !x.is_finite() || x < lo || x > hi => Err(format!(
                    "numerics.{key} = {x} is out of range (expected {lo} ..= {hi})"
                )),
                _ => Ok(()),
            }
        }
        int_range(
            "elements_per_wavelength",
            self.elements_per_wavelength,
            2,
            1 << 20,
        )?;
        int_range("steps_per_wavelength", self.steps_per_wavelength, 4, 4096)?;
        real_range("tolerance", self.tolerance, 1e-6, 0.5)?;
        real_range("depth_factor", self.depth_factor, 1.0, 20.0)?;
        real_range("grading", self.grading, 1.0, 2.0)?;
        int_range("ramp_steps", self.ramp_steps, 1, 10_000)?;
        real_range("ramp_time", self.ramp_time, 0.0, f64::MAX)?;
        if self.ramp_time == Some(0.0) {
            return Err("numerics.ramp_time must be positive".into());
        }
        real_range("hold_time", self.hold_time, 0.0, f64::MAX)?;
        int_range("sliding_periods", self.sliding_periods, 1, 10_000)?;
        real_range("periodic_tolerance", self.periodic_tolerance, 1e-12, 0.5)?;
        real_range("newton_tolerance", self.newton_tolerance, 1e-14, 1e-2)?;
        int_range("max_newton_iterations", self.max_newton_iterations, 2, 1000)?;
        int_range("max_cutbacks", self.max_cutbacks, 0, 30)?;
        real_range("table_tolerance", self.table_tolerance, 1e-4, 0.5)?;
        real_range("table_time_budget", self.table_time_budget, 0.0, 1e9)?;
        Ok(())
    }
}
