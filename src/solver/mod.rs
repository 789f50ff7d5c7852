//! The micro-scale finite-element solver (PHYSICS.md section 4): a viscoelastic block in plane
//! strain sliding over a rigid periodic profile.
//!
//! Reads like the method: [`mesh`] (graded periodic block, dof map) -> [`element`] (Q1/P0 with
//! [`constitutive`] update, tangent by [`dual`] numbers) -> [`contact`] (normal gap to the
//! [`road`], Lagrange multipliers, semi-smooth Newton) -> [`linsolve`] (faer sparse LU, symbolic
//! analysis once) -> [`micro`] (loading, time stepping, Newton, homogenisation).
//!
//! Small-strain scenes are by default solved on the block condensed onto its contact face:
//! [`condensed`] (elastic, frictionless: quasi-static) and [`steady`] (sliding: the periodic
//! steady state directly, per Fourier mode with the complex modulus).
//!
//! Entry point: [`solve`] on a [`MicroProblem`].

pub mod condensed;
pub mod constitutive;
pub mod contact;
pub mod dual;
pub mod element;
pub mod law;
mod linsolve;
pub mod mesh;
pub mod micro;
pub mod numerics;
mod road;
pub mod steady;

pub use constitutive::MaterialPoint;
pub use element::element_force_tangent;
pub use law::LocalLaw;
pub use micro::{
    DeformedMesh, LOCAL_PRESSURE_FRACTIONS, MicroProblem, MicroResult, Phase, Progress, Sample,
    SolverError, Stats, solve,
};
pub use numerics::{ElasticSolver, Model, Numerics, Quality};
