//! The shipped compounds (PHYSICS.md section 3): three Havriliak-Negami master curves at
//! `T_ref = 20 C` with WLF `C1 = 8.86`, `C2 = 101.6 K`, `K = 2000 MPa`, each fitted by a Prony
//! series of 1.5 terms per decade (see [`PronyFitOptions::terms_per_decade`] for why not 1) ([`fit_preset`]) and stored in
//! `assets/materials/<name>.toml` by `cargo run --no-default-features --example fit_presets`.
//!
//! The curves are of the Young's modulus `E*`; the table's "`G = E/3`" is the incompressible
//! approximation. The fit instead uses the exact conversion with the given `K`,
//! `G* = 3 K E* / (9 K - E*)` (see [`super::fit`]), so the Prony material's `E*` reproduces the
//! Havriliak-Negami `E*` itself: relaxed shear modulus `3 K E_r / (9 K - E_r)` (1.00017 MPa for
//! `soft_tread`, against `E_r/3 = 1` MPa) and glassy shear modulus `3 K E_g / (9 K - E_g)`
//! (353 MPa against 333 MPa for `soft_tread`).

use super::fit::{FitError, MasterCurve, PronyFit, PronyFitOptions, fit_prony};
use super::{AdhesionLaw, HavriliakNegami, Material, Wlf};

/// A preset's definition: the analytic curve and the other parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HnPreset {
    pub name: &'static str,
    /// Young's modulus master curve at `wlf.reference_temperature`.
    pub curve: HavriliakNegami,
    /// `K` (Pa).
    pub bulk_modulus: f64,
    pub wlf: Wlf,
    pub adhesion: AdhesionLaw,
}

const PRESET_WLF: Wlf = Wlf {
    c1: 8.86,
    c2: 101.6,
    reference_temperature: 20.0,
};

/// The three compounds of the PHYSICS.md table (moduli converted to Pa).
pub const HN_PRESETS: [HnPreset; 3] = [
    HnPreset {
        name: "soft_tread",
        curve: HavriliakNegami {
            relaxed_modulus: 3e6,
            glassy_modulus: 1000e6,
            tau: 1e-8,
            alpha: 0.50,
            beta: 0.40,
        },
        bulk_modulus: 2000e6,
        wlf: PRESET_WLF,
        adhesion: AdhesionLaw {
            tau0: 5e6,
            v0: 3e-3,
            c: 0.10,
        },
    },
    HnPreset {
        name: "filled_sbr",
        curve: HavriliakNegami {
            relaxed_modulus: 6e6,
            glassy_modulus: 1500e6,
            tau: 1e-7,
            alpha: 0.45,
            beta: 0.35,
        },
        bulk_modulus: 2000e6,
        wlf: PRESET_WLF,
        adhesion: AdhesionLaw {
            tau0: 4e6,
            v0: 1e-3,
            c: 0.10,
        },
    },
    HnPreset {
        name: "high_tg_tread",
        curve: HavriliakNegami {
            relaxed_modulus: 9e6,
            glassy_modulus: 2000e6,
            tau: 1e-5,
            alpha: 0.40,
            beta: 0.35,
        },
        bulk_modulus: 2000e6,
        wlf: PRESET_WLF,
        adhesion: AdhesionLaw {
            tau0: 3e6,
            v0: 3e-4,
            c: 0.12,
        },
    },
];

/// Frequency range (Hz) of the sampled curve the presets are fitted to: two decades beyond the
/// checked range `1e-2..1e10` Hz at each end, so the fit's edge terms do not bend the checked band.
pub const PRESET_FIT_RANGE: (f64, f64) = (1e-4, 1e12);

/// Samples per decade of the fitted curve.
pub const PRESET_SAMPLES_PER_DECADE: usize = 10;

/// The definition of preset `name`.
pub fn hn_preset(name: &str) -> Option<&'static HnPreset> {
    HN_PRESETS.iter().find(|p| p.name == name)
}

/// Fits a preset's Havriliak-Negami curve: [`PRESET_SAMPLES_PER_DECADE`] points per decade over
/// [`PRESET_FIT_RANGE`], default [`PronyFitOptions`] (1.5 terms per decade, half a decade beyond).
pub fn fit_preset(p: &HnPreset) -> Result<PronyFit, FitError> {
    let curve = MasterCurve::sample(
        format!("havriliak-negami `{}`", p.name),
        PRESET_FIT_RANGE.0,
        PRESET_FIT_RANGE.1,
        PRESET_SAMPLES_PER_DECADE,
        |w| p.curve.modulus(w),
    );
    fit_prony(&curve, p.bulk_modulus, &PronyFitOptions::default())
}

/// The names of the shipped presets.
pub const PRESET_NAMES: &[&str] = &["soft_tread", "filled_sbr", "high_tg_tread"];

/// The TOML text of each shipped preset, in [`PRESET_NAMES`] order.
const PRESET_TOML: [&str; 3] = [
    include_str!("../../assets/materials/soft_tread.toml"),
    include_str!("../../assets/materials/filled_sbr.toml"),
    include_str!("../../assets/materials/high_tg_tread.toml"),
];

/// The shipped preset `name` (see [`PRESET_NAMES`]), parsed from its TOML asset; `None` for an
/// unknown name. The assets are checked by the test suite, so parsing cannot fail at run time.
pub fn preset(name: &str) -> Option<Material> {
    let i = PRESET_NAMES.iter().position(|n| *n == name)?;
    toml::from_str(PRESET_TOML[i]).ok()
}

/// The TOML asset text of preset `name`, as shipped.
pub fn preset_toml(name: &str) -> Option<&'static str> {
    let i = PRESET_NAMES.iter().position(|n| *n == name)?;
    Some(PRESET_TOML[i])
}

/// Writes a material in the asset format (inline branch tables). Floats are written in Rust's
/// shortest round-trip form, so parsing the text gives back exactly the same numbers.
pub fn material_to_toml(m: &Material) -> String {
    let mut s = String::new();
    s.push_str(&format!("name = {:?}\n", m.name));
    s.push_str(&format!("shear_modulus = {:?}\n", m.shear_modulus));
    s.push_str(&format!("bulk_modulus = {:?}\n", m.bulk_modulus));
    s.push_str("branches = [\n");
    for b in &m.branches {
        s.push_str(&format!(
            "    {{ shear_modulus = {:?}, relaxation_time = {:?} }},\n",
            b.shear_modulus, b.relaxation_time
        ));
    }
    s.push_str("]\n");
    s.push_str(&format!(
        "wlf = {{ c1 = {:?}, c2 = {:?}, reference_temperature = {:?} }}\n",
        m.wlf.c1, m.wlf.c2, m.wlf.reference_temperature
    ));
    if let Some(a) = &m.adhesion {
        s.push_str(&format!(
            "adhesion = {{ tau0 = {:?}, v0 = {:?}, c = {:?} }}\n",
            a.tau0, a.v0, a.c
        ));
    }
    s
}
