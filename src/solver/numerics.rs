//! Numerical settings of a scene's `[numerics]` table. Every key is optional; the defaults
//! (quality `standard`) must already be accurate.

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
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    pub model: Model,
    pub quality: Quality,
}
