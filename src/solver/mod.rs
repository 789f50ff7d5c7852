//! The micro-scale finite-element solver (PHYSICS.md section 4): a viscoelastic block in plane
//! strain sliding over a rigid periodic profile.

pub mod numerics;

pub use numerics::{Model, Numerics, Quality};
