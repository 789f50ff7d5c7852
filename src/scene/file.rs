//! The scene file as written: every table and key of CONTRACT.md, unknown keys refused.

use serde::{Deserialize, Serialize};

use crate::material::{Branch, Wlf};
use crate::solver::Numerics;

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub surface: SurfaceFile,
    #[serde(default)]
    pub scales: ScalesFile,
    pub material: MaterialFile,
    pub conditions: ConditionsFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adhesion: Option<AdhesionFile>,
    #[serde(default)]
    pub numerics: Numerics,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<MeasuredFile>,
}

/// `[measured]`: a measured friction curve drawn and exported beside the computed one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredFile {
    /// The measured friction CSV ([`crate::measured`]), relative to the scene file.
    pub path: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceKind {
    Sinusoid,
    File,
    SelfAffine,
}

/// `[surface]`. Which keys apply depends on `kind`; keys of another kind are refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceFile {
    pub kind: SurfaceKind,
    // sinusoid: `z = sum_i amplitude_i cos(2 pi x / wavelength_i)`; one number each for a single
    // sinusoid, or equally long lists (the window is the longest wavelength, which every other
    // wavelength must divide).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<Numbers>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wavelength: Option<Numbers>,
    // file
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// `[x_start, length]` (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<Vec<f64>>,
    /// Column units of a plain profile file: `"mm"` (both), `["mm", "um"]` (x, z) or
    /// `{ x = "mm", z = "um" }`; units m, mm, um, nm, in. CAPTIF files read theirs from the header.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<crate::surface::Units>,
    /// Negate heights (for files that give depth).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub invert: Option<bool>,
    /// Remove the mean (and a non-periodic record's tilt): default on for a non-periodic record,
    /// off for a periodic one ([`crate::surface::LoadOptions::detrend`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detrend: Option<bool>,
    /// `"auto"` (default), `true` or `false`: whether the record's heights join periodically
    /// ([`crate::surface::LoadOptions::periodic`]). A periodic record is used as it is, a
    /// non-periodic one end-matched.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<crate::surface::Periodic>,
    /// Longest run of missing heights (m) bridged by linear interpolation; default
    /// `min(10 mm, 5 % of the window)` ([`crate::surface::LoadOptions::max_gap`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_gap: Option<f64>,
    // self_affine
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hurst: Option<f64>,
    /// rms height (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms: Option<f64>,
    /// Window length (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
    /// Roll-off wavelength (m): the PSD is flat above it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_off: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl SurfaceFile {
    /// An empty `[surface]` of the given kind (every optional key unset).
    pub fn of_kind(kind: SurfaceKind) -> SurfaceFile {
        SurfaceFile {
            kind,
            amplitude: None,
            wavelength: None,
            path: None,
            window: None,
            units: None,
            invert: None,
            detrend: None,
            periodic: None,
            max_gap: None,
            hurst: None,
            rms: None,
            length: None,
            points: None,
            roll_off: None,
            seed: None,
        }
    }
}

/// One number or a list of numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Numbers {
    One(f64),
    Many(Vec<f64>),
}

impl Numbers {
    pub fn to_vec(&self) -> Vec<f64> {
        match self {
            Numbers::One(x) => vec![*x],
            Numbers::Many(v) => v.clone(),
        }
    }
}

/// `[scales]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalesFile {
    /// Cut-off wavelengths (m), largest first; empty = one scale.
    #[serde(default)]
    pub cutoffs: Vec<f64>,
    /// lambda_min (m) kept on the finest scale.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shortest_wavelength: Option<f64>,
    /// What a multi-scale scene's result is: `"tables"` (the paper's chain, default) or
    /// `"whole_band"` (the whole band in one steady solve); see `multiscale` and
    /// `diagnostics.coupling_error`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<Coupling>,
    /// Continue the measured PSD self-affinely below `shortest_wavelength` down to this
    /// wavelength (m), as further scales ([`crate::surface::continuation`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_to: Option<f64>,
    /// Hurst exponent of the continuation (default: fitted on the measured PSD).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_hurst: Option<f64>,
    /// Seed of the continuation's random phases (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_seed: Option<u64>,
    /// Phase realisations run (seeds `extend_seed`, `extend_seed + 1`, ...); more than 1
    /// reports their mean and spread (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extend_realisations: Option<usize>,
}

/// `[scales] coupling`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// The scale chain of PHYSICS.md section 5: each finer scale's table is the coarser
    /// scale's friction law. The whole band is solved beside it where it fits, for the
    /// coupling error.
    #[default]
    Tables,
    /// The whole band in one small-strain steady solve on the coarsest window is the result
    /// (the chain beside it, for the coupling error).
    WholeBand,
}

/// `[material]`: a preset name, or the inline Prony form.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk_modulus: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branches: Option<Vec<Branch>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wlf: Option<Wlf>,
}

/// `[conditions]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionsFile {
    /// Nominal pressure p0 (Pa).
    pub pressure: f64,
    /// Sliding velocities (m/s).
    pub velocities: Vec<f64>,
    /// Temperature (degrees C).
    pub temperature: f64,
    /// Wet road: no adhesion.
    #[serde(default)]
    pub wet: bool,
}

/// `[adhesion]`: overrides the preset's law key by key.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdhesionFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<f64>,
}

impl SceneFile {
    /// The file as TOML text (what the GUI saves; `rfx run` reads it back unchanged).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# could not serialise: {e}\n"))
    }
}
