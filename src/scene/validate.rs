//! Validation: every value range-checked once, presets resolved, the profile loaded.

use std::path::{Path, PathBuf};

use super::SceneError;
use super::file::{SceneFile, SurfaceKind};
use crate::material::{self, AdhesionLaw, Material, Wlf};
use crate::solver::Numerics;
use crate::surface::Profile;

/// Samples per wavelength used to tabulate an analytic sinusoid (the solver interpolates
/// linearly between them: relative height error below `(pi/1024)^2/2 ~ 5e-6`).
pub const SINUSOID_POINTS: usize = 1024;
/// Largest ratio of the longest to the shortest wavelength of a sum of sinusoids: with
/// [`SINUSOID_POINTS`] per shortest wavelength the window holds at most 2^22 samples.
pub const MAX_SINUSOID_RATIO: usize = 4096;

/// Where the surface comes from, validated.
#[derive(Debug, Clone, PartialEq)]
pub enum SurfaceSpec {
    /// `z = sum_i a_i cos(2 pi x / lambda_i)`, terms `(a_i, lambda_i)` longest wavelength first;
    /// the window is the longest wavelength.
    Sinusoid { terms: Vec<(f64, f64)> },
    File {
        path: PathBuf,
        window: Option<[f64; 2]>,
        units: Option<crate::surface::Units>,
        invert: bool,
        /// `None`: by periodicity (see [`crate::surface::LoadOptions::detrend`]).
        detrend: Option<bool>,
        periodic: crate::surface::Periodic,
        /// Longest gap of missing heights bridged (m); `None`: the loader's default.
        max_gap: Option<f64>,
    },
    SelfAffine {
        hurst: f64,
        rms: f64,
        length: f64,
        points: usize,
        roll_off: Option<f64>,
        seed: u64,
    },
}

/// Scale separation, validated: cut-offs strictly decreasing and above `shortest_wavelength`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scales {
    pub cutoffs: Vec<f64>,
    pub shortest_wavelength: Option<f64>,
    pub coupling: super::Coupling,
    /// The continuation below the measured range (`extend_to`), if asked for.
    pub extension: Option<Extension>,
}

/// Largest `extend_realisations`.
pub const MAX_REALISATIONS: usize = 100;

/// The self-affine continuation of the measured PSD below the shortest measured wavelength
/// (`[scales] extend_*`, [`crate::surface::continuation`]), validated and fitted.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Extension {
    /// The measured chain's shortest wavelength (m): the continuation starts below it.
    pub from: f64,
    /// `extend_to` (m).
    pub to: f64,
    /// The fit of the measured PSD (with `extend_hurst` applied when given).
    pub fit: crate::surface::continuation::PsdFit,
    /// The continued scales' bands `[short, long)` (m), coarsest first.
    pub bands: Vec<(f64, f64)>,
    /// `extend_seed`: the phases of realisation `r` come from seed `seed + r`.
    pub seed: u64,
    /// `extend_realisations`.
    pub realisations: usize,
}

/// Operating conditions, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditions {
    /// p0 (Pa).
    pub pressure: f64,
    /// m/s, as given.
    pub velocities: Vec<f64>,
    /// degrees C.
    pub temperature: f64,
    pub wet: bool,
}

/// A validated scene: what the solver chain runs.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The file as written (echoed into results, saved by the GUI).
    pub file: SceneFile,
    /// Where it was read from (for messages).
    pub origin: PathBuf,
    pub surface: SurfaceSpec,
    /// The surface profile, loaded and cleaned (periodic, uniform step).
    pub profile: Profile,
    pub scales: Scales,
    /// The rubber at its reference temperature.
    pub material: Material,
    pub conditions: Conditions,
    /// The adhesion law in force: `None` on a wet road (adhesion is not computed at all).
    pub adhesion: Option<AdhesionLaw>,
    pub numerics: Numerics,
    /// The measured friction of `[measured] path`, read and checked (its temperatures against
    /// the material's WLF singularity).
    pub measured: Option<crate::measured::MeasuredFriction>,
}

struct Ctx<'a> {
    origin: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, key: &str, problem: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            file: self.origin.to_path_buf(),
            key: key.to_string(),
            problem: problem.into(),
        }
    }

    fn positive(&self, key: &str, v: f64, unit: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("must be a positive finite number ({unit}), got {v}"),
            ))
        }
    }

    fn non_negative(&self, key: &str, v: f64, unit: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("must be a finite number >= 0 ({unit}), got {v}"),
            ))
        }
    }

    fn range(&self, key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, SceneError> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(key, format!("must lie in [{lo}, {hi}] {unit}, got {v}")))
        }
    }

    fn required<T: Copy>(&self, key: &str, v: Option<T>, kind: &str) -> Result<T, SceneError> {
        v.ok_or_else(|| self.err(key, format!("is required for kind = \"{kind}\"")))
    }

    fn absent<T>(&self, key: &str, v: &Option<T>, kind: &str) -> Result<(), SceneError> {
        if v.is_some() {
            Err(self.err(key, format!("is not used with kind = \"{kind}\"")))
        } else {
            Ok(())
        }
    }
}

pub(super) fn validate(raw: SceneFile, origin: &Path) -> Result<Scene, SceneError> {
    let cx = Ctx { origin };
    let surface = validate_surface(&cx, &raw)?;
    let material = validate_material(&cx, &raw)?;
    let conditions = validate_conditions(&cx, &raw, &material)?;
    let adhesion = validate_adhesion(&cx, &raw, &material, conditions.wet)?;
    raw.numerics.validate().map_err(|m| cx.err("numerics", m))?;
    let profile = build_profile(&cx, &surface)?;
    let mut scales = validate_scales(&cx, &raw, &profile)?;
    scales.extension = validate_extension(&cx, &raw, &surface, &profile, &scales)?;
    let measured = match &raw.measured {
        None => None,
        Some(m) => {
            if m.path.trim().is_empty() {
                return Err(cx.err("measured.path", "is empty"));
            }
            let path = relative_to(origin, &m.path);
            let data = crate::measured::MeasuredFriction::load(&path)
                .map_err(|e| cx.err("measured.path", e.to_string()))?;
            data.shifted(&material, conditions.temperature)
                .map_err(|e| cx.err("measured.path", e.to_string()))?;
            Some(data)
        }
    };
    Ok(Scene {
        measured,
        numerics: raw.numerics.clone(),
        file: raw,
        origin: origin.to_path_buf(),
        surface,
        profile,
        scales,
        material,
        conditions,
        adhesion,
    })
}

fn validate_surface(cx: &Ctx, raw: &SceneFile) -> Result<SurfaceSpec, SceneError> {
    let s = &raw.surface;
    match s.kind {
        SurfaceKind::Sinusoid => {
            let k = "sinusoid";
            for (key, present) in [
                ("surface.path", s.path.is_some()),
                ("surface.window", s.window.is_some()),
                ("surface.units", s.units.is_some()),
                ("surface.invert", s.invert.is_some()),
                ("surface.detrend", s.detrend.is_some()),
                ("surface.periodic", s.periodic.is_some()),
                ("surface.max_gap", s.max_gap.is_some()),
                ("surface.hurst", s.hurst.is_some()),
                ("surface.rms", s.rms.is_some()),
                ("surface.length", s.length.is_some()),
                ("surface.points", s.points.is_some()),
                ("surface.roll_off", s.roll_off.is_some()),
                ("surface.seed", s.seed.is_some()),
            ] {
                cx.absent(key, &present.then_some(()), k)?;
            }
            let amplitudes = s
                .amplitude
                .as_ref()
                .ok_or_else(|| cx.err("surface.amplitude", "is required for kind = \"sinusoid\""))?
                .to_vec();
            let wavelengths = s
                .wavelength
                .as_ref()
                .ok_or_else(|| cx.err("surface.wavelength", "is required for kind = \"sinusoid\""))?
                .to_vec();
            if amplitudes.len() != wavelengths.len() || amplitudes.is_empty() {
                return Err(cx.err(
                    "surface.amplitude",
                    format!(
                        "{} amplitude(s) but {} wavelength(s): give one of each per sinusoid",
                        amplitudes.len(),
                        wavelengths.len()
                    ),
                ));
            }
            let multi = amplitudes.len() > 1;
            let key = |name: &str, i: usize| {
                if multi {
                    format!("surface.{name}[{i}]")
                } else {
                    format!("surface.{name}")
                }
            };
            let mut terms = Vec::new();
            for (i, (&a, &l)) in amplitudes.iter().zip(&wavelengths).enumerate() {
                let a = cx.positive(&key("amplitude", i), a, "m")?;
                let l = cx.range(&key("wavelength", i), l, 1e-9, 10.0, "m")?;
                if a > l {
                    return Err(cx.err(
                        &key("amplitude", i),
                        format!(
                            "{a} m exceeds the wavelength {l} m (slope > 2 pi): not a road profile"
                        ),
                    ));
                }
                terms.push((a, l));
            }
            terms.sort_by(|x, y| y.1.total_cmp(&x.1));
            let window = terms[0].1;
            for (i, &(_, l)) in terms.iter().enumerate().skip(1) {
                let ratio = window / l;
                if (ratio - ratio.round()).abs() > 1e-6 * ratio || ratio.round() < 2.0 {
                    return Err(cx.err(
                        "surface.wavelength",
                        format!(
                            "wavelength {l} m (term {i}) does not divide the longest one {window} m a whole \
                             number of times (at least 2): the window must be periodic"
                        ),
                    ));
                }
            }
            // The window is sampled with SINUSOID_POINTS per shortest wavelength: bound the
            // ratio so that the profile stays within the self-affine generator's 2^22 points
            // (1e-9 m beside 10 m would otherwise ask for 1e13 samples).
            let shortest = terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
            let ratio = (window / shortest).round();
            if ratio > MAX_SINUSOID_RATIO as f64 {
                return Err(cx.err(
                    "surface.wavelength",
                    format!(
                        "the longest wavelength {window} m is {ratio} times the shortest \
                         {shortest} m; at most {MAX_SINUSOID_RATIO} (the window is sampled with \
                         {SINUSOID_POINTS} points per shortest wavelength): split the scales with \
                         [scales] cutoffs, or use a file or self_affine surface"
                    ),
                ));
            }
            Ok(SurfaceSpec::Sinusoid { terms })
        }
        SurfaceKind::File => {
            let k = "file";
            for (key, present) in [
                ("surface.amplitude", s.amplitude.is_some()),
                ("surface.wavelength", s.wavelength.is_some()),
                ("surface.hurst", s.hurst.is_some()),
                ("surface.rms", s.rms.is_some()),
                ("surface.length", s.length.is_some()),
                ("surface.points", s.points.is_some()),
                ("surface.roll_off", s.roll_off.is_some()),
                ("surface.seed", s.seed.is_some()),
            ] {
                cx.absent(key, &present.then_some(()), k)?;
            }
            let path = s
                .path
                .as_ref()
                .ok_or_else(|| cx.err("surface.path", "is required for kind = \"file\""))?;
            if path.trim().is_empty() {
                return Err(cx.err("surface.path", "is empty"));
            }
            let path = relative_to(cx.origin, path);
            let window = match &s.window {
                None => None,
                Some(w) if w.len() == 2 => {
                    let start = cx.non_negative("surface.window[0]", w[0], "m")?;
                    let len = cx.positive("surface.window[1]", w[1], "m")?;
                    Some([start, len])
                }
                Some(w) => {
                    return Err(cx.err(
                        "surface.window",
                        format!("must be [x_start, length] in m, got {} values", w.len()),
                    ));
                }
            };
            if let Some(g) = s.max_gap
                && !(g.is_finite() && g >= 0.0)
            {
                return Err(cx.err(
                    "surface.max_gap",
                    format!("must be a finite length >= 0 in m, got {g}"),
                ));
            }
            Ok(SurfaceSpec::File {
                path,
                window,
                units: s.units,
                invert: s.invert.unwrap_or(false),
                detrend: s.detrend,
                periodic: s.periodic.unwrap_or_default(),
                max_gap: s.max_gap,
            })
        }
        SurfaceKind::SelfAffine => {
            let k = "self_affine";
            for (key, present) in [
                ("surface.amplitude", s.amplitude.is_some()),
                ("surface.wavelength", s.wavelength.is_some()),
                ("surface.path", s.path.is_some()),
                ("surface.window", s.window.is_some()),
                ("surface.units", s.units.is_some()),
                ("surface.invert", s.invert.is_some()),
                ("surface.detrend", s.detrend.is_some()),
                ("surface.periodic", s.periodic.is_some()),
                ("surface.max_gap", s.max_gap.is_some()),
            ] {
                cx.absent(key, &present.then_some(()), k)?;
            }
            let hurst = cx.range(
                "surface.hurst",
                cx.required("surface.hurst", s.hurst, k)?,
                0.0,
                1.0,
                "",
            )?;
            let rms = cx.positive("surface.rms", cx.required("surface.rms", s.rms, k)?, "m")?;
            let length = cx.range(
                "surface.length",
                cx.required("surface.length", s.length, k)?,
                1e-9,
                10.0,
                "m",
            )?;
            let points = s.points.unwrap_or(4096);
            if !(16..=1 << 22).contains(&points) {
                return Err(cx.err(
                    "surface.points",
                    format!("must lie in [16, 4194304], got {points}"),
                ));
            }
            let roll_off = match s.roll_off {
                Some(r) => {
                    Some(cx.range("surface.roll_off", r, length / points as f64, length, "m")?)
                }
                None => None,
            };
            Ok(SurfaceSpec::SelfAffine {
                hurst,
                rms,
                length,
                points,
                roll_off,
                seed: s.seed.unwrap_or(1),
            })
        }
    }
}

/// `path` as written in the scene file `origin`: relative paths are relative to its folder.
pub fn relative_to(origin: &Path, path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_relative() {
        origin.parent().unwrap_or(Path::new(".")).join(p)
    } else {
        p
    }
}

fn validate_material(cx: &Ctx, raw: &SceneFile) -> Result<Material, SceneError> {
    let m = &raw.material;
    let inline = m.shear_modulus.is_some() || m.bulk_modulus.is_some() || m.branches.is_some();
    let material = match (&m.preset, inline) {
        (Some(_), true) => {
            return Err(cx.err(
                "material",
                "give either `preset` or the inline form (shear_modulus, bulk_modulus, branches), not both",
            ));
        }
        (Some(name), false) => {
            let mut mat = material::preset(name).ok_or_else(|| {
                cx.err(
                    "material.preset",
                    format!(
                        "unknown preset \"{name}\": choose one of {}",
                        material::PRESET_NAMES.join(", ")
                    ),
                )
            })?;
            if let Some(w) = m.wlf {
                mat.wlf = w;
            }
            mat
        }
        (None, true) => Material {
            name: "custom".into(),
            shear_modulus: m.shear_modulus.ok_or_else(|| {
                cx.err(
                    "material.shear_modulus",
                    "is required for an inline material",
                )
            })?,
            bulk_modulus: m.bulk_modulus.ok_or_else(|| {
                cx.err(
                    "material.bulk_modulus",
                    "is required for an inline material",
                )
            })?,
            branches: m.branches.clone().unwrap_or_default(),
            wlf: m.wlf.unwrap_or_default(),
            adhesion: None,
        },
        (None, false) => {
            return Err(cx.err(
                "material",
                format!(
                    "needs `preset` (one of {}) or `shear_modulus` and `bulk_modulus`",
                    material::PRESET_NAMES.join(", ")
                ),
            ));
        }
    };
    cx.positive("material.shear_modulus", material.shear_modulus, "Pa")?;
    cx.positive("material.bulk_modulus", material.bulk_modulus, "Pa")?;
    if material.bulk_modulus < material.shear_modulus {
        return Err(cx.err(
            "material.bulk_modulus",
            format!(
                "{} Pa is below the shear modulus {} Pa: rubber is nearly incompressible (K >> G)",
                material.bulk_modulus, material.shear_modulus
            ),
        ));
    }
    for (i, b) in material.branches.iter().enumerate() {
        cx.non_negative(
            &format!("material.branches[{i}].shear_modulus"),
            b.shear_modulus,
            "Pa",
        )?;
        cx.range(
            &format!("material.branches[{i}].relaxation_time"),
            b.relaxation_time,
            1e-15,
            1e12,
            "s",
        )?;
    }
    validate_wlf(cx, &material.wlf)?;
    Ok(material)
}

fn validate_wlf(cx: &Ctx, w: &Wlf) -> Result<(), SceneError> {
    cx.non_negative("material.wlf.c1", w.c1, "")?;
    cx.positive("material.wlf.c2", w.c2, "K")?;
    cx.range(
        "material.wlf.reference_temperature",
        w.reference_temperature,
        -150.0,
        300.0,
        "C",
    )?;
    Ok(())
}

fn validate_conditions(
    cx: &Ctx,
    raw: &SceneFile,
    material: &Material,
) -> Result<Conditions, SceneError> {
    let c = &raw.conditions;
    let pressure = cx.range("conditions.pressure", c.pressure, 1e-3, 1e9, "Pa")?;
    if c.velocities.is_empty() {
        return Err(cx.err(
            "conditions.velocities",
            "is empty: give at least one velocity (m/s)",
        ));
    }
    if c.velocities.len() > 1000 {
        return Err(cx.err(
            "conditions.velocities",
            format!("has {} entries: at most 1000", c.velocities.len()),
        ));
    }
    for (i, &v) in c.velocities.iter().enumerate() {
        cx.range(&format!("conditions.velocities[{i}]"), v, 1e-12, 1e3, "m/s")?;
    }
    let temperature = cx.range("conditions.temperature", c.temperature, -100.0, 300.0, "C")?;
    let w = &material.wlf;
    let dt = temperature - w.reference_temperature;
    if w.c2 + dt <= 0.0 {
        return Err(cx.err(
            "conditions.temperature",
            format!(
                "{temperature} C is at or below the WLF singularity T_ref - C2 = {} C",
                w.reference_temperature - w.c2
            ),
        ));
    }
    let a_t = material.shift_factor(temperature);
    if !(a_t.is_finite() && a_t > 0.0) {
        return Err(cx.err(
            "conditions.temperature",
            format!("WLF shift factor at {temperature} C is not finite"),
        ));
    }
    Ok(Conditions {
        pressure,
        velocities: c.velocities.clone(),
        temperature,
        wet: c.wet,
    })
}

fn validate_adhesion(
    cx: &Ctx,
    raw: &SceneFile,
    material: &Material,
    wet: bool,
) -> Result<Option<AdhesionLaw>, SceneError> {
    let base = material.adhesion;
    let law = match (&raw.adhesion, base) {
        (None, b) => b,
        (Some(a), b) => {
            let pick = |key: &str, v: Option<f64>, from: Option<f64>| {
                v.or(from).ok_or_else(|| {
                    cx.err(
                        &format!("adhesion.{key}"),
                        "is required: the material has no adhesion law to take it from",
                    )
                })
            };
            Some(AdhesionLaw {
                tau0: pick("tau0", a.tau0, b.map(|l| l.tau0))?,
                v0: pick("v0", a.v0, b.map(|l| l.v0))?,
                c: pick("c", a.c, b.map(|l| l.c))?,
            })
        }
    };
    if let Some(l) = &law {
        cx.non_negative("adhesion.tau0", l.tau0, "Pa")?;
        cx.positive("adhesion.v0", l.v0, "m/s")?;
        cx.non_negative("adhesion.c", l.c, "")?;
    }
    if wet {
        return Ok(None);
    }
    match law {
        Some(l) => Ok(Some(l)),
        None => Err(cx.err(
            "adhesion",
            "the scene is dry but the material has no adhesion law: add an [adhesion] table \
             (tau0, v0, c) or set conditions.wet = true",
        )),
    }
}

fn build_profile(cx: &Ctx, s: &SurfaceSpec) -> Result<Profile, SceneError> {
    match s {
        SurfaceSpec::Sinusoid { terms } => Ok(sinusoid_profile(terms)),
        SurfaceSpec::File {
            path,
            window,
            units,
            invert,
            detrend,
            periodic,
            max_gap,
        } => {
            let opts = crate::surface::LoadOptions {
                units: *units,
                invert: *invert,
                window: *window,
                detrend: *detrend,
                periodic: *periodic,
                max_gap: *max_gap,
                ..Default::default()
            };
            crate::surface::load_profile(path, &opts)
                .map_err(|e| cx.err("surface.path", e.to_string()))
        }
        SurfaceSpec::SelfAffine {
            hurst,
            rms,
            length,
            points,
            roll_off,
            seed,
        } => crate::surface::self_affine(&crate::surface::SelfAffine {
            hurst: *hurst,
            rms_height: *rms,
            length: *length,
            points: *points,
            long_cutoff: *length,
            rolloff: roll_off.unwrap_or(*length),
            short_cutoff: 2.0 * length / *points as f64,
            seed: *seed,
        })
        .map_err(|e| cx.err("surface", e.to_string())),
    }
}

/// The sampled sum of sinusoids over the longest wavelength, [`SINUSOID_POINTS`] samples per
/// shortest wavelength.
pub fn sinusoid_profile(terms: &[(f64, f64)]) -> Profile {
    let window = terms[0].1;
    let shortest = terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let n = ((window / shortest).round() as usize).max(1) * SINUSOID_POINTS;
    let mut p = Profile::sinusoid(terms[0].0, window, n);
    for &(a, l) in &terms[1..] {
        let periods = (window / l).round();
        for (i, z) in p.z.iter_mut().enumerate() {
            *z += a * (2.0 * std::f64::consts::PI * periods * i as f64 / n as f64).cos();
        }
    }
    if terms.len() > 1 {
        p.source = format!("{} sinusoids over {window} m", terms.len());
    }
    p
}

fn validate_scales(cx: &Ctx, raw: &SceneFile, profile: &Profile) -> Result<Scales, SceneError> {
    let s = &raw.scales;
    let lmin = match s.shortest_wavelength {
        Some(l) => {
            let l = cx.positive("scales.shortest_wavelength", l, "m")?;
            if l < 2.0 * profile.dx * (1.0 - 1e-9) {
                return Err(cx.err(
                    "scales.shortest_wavelength",
                    format!(
                        "{l} m is below the Nyquist wavelength 2 dx = {} m of the profile",
                        2.0 * profile.dx
                    ),
                ));
            }
            Some(l)
        }
        None => None,
    };
    let floor = lmin.unwrap_or(2.0 * profile.dx);
    let mut prev = f64::INFINITY;
    for (i, &c) in s.cutoffs.iter().enumerate() {
        let key = format!("scales.cutoffs[{i}]");
        cx.positive(&key, c, "m")?;
        if c >= prev {
            return Err(cx.err(
                &key,
                format!("{c} m: cut-offs must be strictly decreasing (largest first)"),
            ));
        }
        if c <= floor {
            return Err(cx.err(
                &key,
                format!("{c} m is not above the shortest wavelength {floor} m"),
            ));
        }
        if c >= profile.len() {
            return Err(cx.err(
                &key,
                format!("{c} m is not below the profile length {} m", profile.len()),
            ));
        }
        prev = c;
    }
    let coupling = s.coupling.unwrap_or_default();
    if coupling == super::Coupling::WholeBand && !crate::solver::steady::solves(&raw.numerics) {
        return Err(cx.err(
            "scales.coupling",
            "\"whole_band\" is solved by the small-strain steady solver: set numerics.model = \
             \"small_strain\" (and leave numerics.small_strain_solver at \"condensed\")"
                .to_string(),
        ));
    }
    Ok(Scales {
        cutoffs: s.cutoffs.clone(),
        shortest_wavelength: lmin,
        coupling,
        extension: None,
    })
}

/// `[scales] extend_*`: the range, the seed and realisations, and the fit of the measured PSD.
/// A scene window cut from a longer file takes `H` and the fit range from the whole record
/// (loaded with the same options, no window) and the level from its own PSD
/// ([`crate::surface::continuation::refit_level`]): `H` needs the record's many modes, and the
/// continuation must join the spectrum of the measured bands above it, which varies along a
/// road (CAPTIF station 0: rms slope of the band 1 mm .. 0.225 mm 1.38 over the 1.8 m record,
/// 0.46 to 2.35 in its 2 cm windows). Other surfaces are fitted on the scene's profile.
fn validate_extension(
    cx: &Ctx,
    raw: &SceneFile,
    surface: &SurfaceSpec,
    profile: &Profile,
    scales: &Scales,
) -> Result<Option<Extension>, SceneError> {
    let s = &raw.scales;
    let Some(to) = s.extend_to else {
        for (key, present) in [
            ("scales.extend_hurst", s.extend_hurst.is_some()),
            ("scales.extend_seed", s.extend_seed.is_some()),
            (
                "scales.extend_realisations",
                s.extend_realisations.is_some(),
            ),
        ] {
            if present {
                return Err(cx.err(key, "is used only with scales.extend_to"));
            }
        }
        return Ok(None);
    };
    if let SurfaceSpec::Sinusoid { .. } = surface {
        return Err(cx.err(
            "scales.extend_to",
            "a sinusoid has no rough spectrum to continue: use a file or self_affine surface",
        ));
    }
    let from = scales
        .shortest_wavelength
        .unwrap_or_else(|| crate::surface::default_shortest_wavelength(profile.dx));
    let to = cx.range("scales.extend_to", to, 1e-9, 1.0, "m")?;
    if to >= from * (1.0 - 1e-9) {
        return Err(cx.err(
            "scales.extend_to",
            format!(
                "{to} m is not below the shortest measured wavelength {from} m (scales.shortest_wavelength): nothing to continue"
            ),
        ));
    }
    let hurst = match s.extend_hurst {
        Some(h) if h.is_finite() && h > 0.0 && h <= 1.0 => Some(h),
        Some(h) => {
            return Err(cx.err(
                "scales.extend_hurst",
                format!("must lie in (0, 1], got {h}"),
            ));
        }
        None => None,
    };
    let realisations = s.extend_realisations.unwrap_or(1);
    if !(1..=MAX_REALISATIONS).contains(&realisations) {
        return Err(cx.err(
            "scales.extend_realisations",
            format!("must lie in [1, {MAX_REALISATIONS}], got {realisations}"),
        ));
    }
    use crate::surface::continuation::{default_fit_long, fit_profiles};
    let fail = |e: crate::surface::SurfaceError| {
        cx.err("scales.extend_to", format!("cannot continue the PSD: {e}"))
    };
    let long = default_fit_long(profile.len(), &scales.cutoffs);
    let fit = match surface {
        SurfaceSpec::File {
            path,
            window: Some(_),
            units,
            invert,
            detrend,
            periodic,
            max_gap,
        } => {
            let opts = crate::surface::LoadOptions {
                units: *units,
                invert: *invert,
                detrend: *detrend,
                periodic: *periodic,
                max_gap: *max_gap,
                ..Default::default()
            };
            let record = crate::surface::load_profile(path, &opts)
                .map_err(|e| cx.err("surface.path", e.to_string()))?;
            fit_profiles(&record, Some(profile), long, hurst).map_err(fail)?
        }
        _ => fit_profiles(profile, None, long, hurst).map_err(fail)?,
    };
    Ok(Some(Extension {
        from,
        to,
        bands: crate::surface::continuation::continued_bands(from, to),
        fit,
        seed: s.extend_seed.unwrap_or(1),
        realisations,
    }))
}
