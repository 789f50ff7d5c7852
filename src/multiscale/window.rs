//! The windows of the scale chain: each scale's periodic FE window, its band and its numerics
//! (see the module doc of [`super`], "Windows" and "Numerics of rough windows").
//!
//! # Continued scales
//!
//! A scene with `[scales] extend_to` continues its measured PSD below the shortest measured
//! wavelength ([`crate::surface::continuation`]): after the measured windows come the continued
//! bands (a decade each at most), each a window of [`WAVELENGTHS_PER_FINE_WINDOW`] of its
//! longest wavelengths holding a random-phase realisation of the fitted law
//! ([`crate::surface::continuation::band_profile`]; seed `extend_seed + realisation`, one
//! stream per continued scale), sampled like the measured windows (16 samples per shortest
//! wavelength). They run with the small-strain model solved for its steady state whatever the
//! scene's model (the finite-strain time-stepped solver would need hours on micrometre windows
//! at road speeds; the sweep warns when the scene asked for finite strain).

use crate::scene::{Coupling, Scene, SurfaceSpec};
use crate::solver::Numerics;
use crate::solver::problem::MAX_FACE_NODES;
use crate::surface::{self, Profile, split};

use super::Chain;

/// Longest wavelengths per finer-scale window.
pub const WAVELENGTHS_PER_FINE_WINDOW: f64 = 4.0;

/// Most shortest wavelengths a time-stepped FE window may hold before rfx asks for cut-offs or
/// a window (the face solvers hold up to `MAX_FACE_NODES` surface nodes instead).
pub const MAX_WAVELENGTHS_PER_WINDOW: f64 = 256.0;

/// Surface elements per shortest wavelength on rough windows, unless the scene sets
/// `numerics.elements_per_wavelength`. A band-limited rough profile carries little amplitude at
/// its shortest wavelength (the PSD falls like `q^-(1+2H)`), so its contact needs fewer
/// elements there than a pure sinusoid; see `examples/bench_multiscale.rs` for the check
/// against a finer resolution.
pub const ROUGH_ELEMENTS_PER_WAVELENGTH: usize = 16;

/// Sliding time steps per shortest wavelength on rough windows, unless set in the scene: one
/// node column per step at [`ROUGH_ELEMENTS_PER_WAVELENGTH`], so that the factorisation of the
/// last step serves the shifted state. On the fine window of the default scene (0.2 MPa,
/// 1 cm/s, finite strain) `mu_hys` is 0.0324 at 8 steps, 0.0421 at 16, 0.0425 at 32 and 0.0440
/// at 64 (README, "Time step of rough windows"): 8 steps were 27 % low, 16 are within 5 % of
/// 64, at 1.6 times the cost of 8 through the whole two-scale chain.
pub const ROUGH_STEPS_PER_WAVELENGTH: usize = 16;

/// Newton tolerance on rough windows (relative to the largest nodal force of the step, see
/// `Solver::newton`), unless set in the scene. The default `1e-9` is chosen for the closed-form
/// sinusoid references; on the default scene's windows `1e-5` changes `mu_hys`, `mu_energy`
/// and `A/A0` of a table run by less than `1e-7` relatively (fine window at 1 MPa and 0.1 mm/s,
/// and at 0.2 MPa and 1 cm/s: `examples/ms_diag.rs ... ntol=1e-5`) and the two-scale point at
/// 0.1 mm/s not at all in its printed 5 digits, with a third fewer Newton iterations (the last,
/// quadratic iteration of most steps is saved).
pub const ROUGH_NEWTON_TOLERANCE: f64 = 1e-5;

/// One scale's FE window.
#[derive(Debug, Clone)]
pub struct ScaleWindow {
    pub profile: Profile,
    pub longest_wavelength: f64,
    pub shortest_wavelength: f64,
    /// Numerics of this window (the scene's, with the rough-window defaults filled in).
    pub numerics: Numerics,
    /// A continued band (random phases of the fitted PSD), not measured.
    pub continued: bool,
}

impl ScaleWindow {
    /// This window with the small-strain model solved for its steady state: the scene's
    /// numerics with the model (and solver) replaced, the window's sampling cap kept. The
    /// fallback of a time-stepped table over its time budget (`Chain::build_table`).
    pub(super) fn small_strain(&self, scene: &Scene) -> ScaleWindow {
        let mut n = steady_numerics(&scene.numerics);
        n.sample_spacing = self.numerics.sample_spacing;
        ScaleWindow {
            numerics: n,
            ..self.clone()
        }
    }
}

/// Samples per shortest wavelength of a window cut from a profile (trigonometric
/// interpolation of the band: exact), at least 64 samples.
fn window_points(waves: f64) -> usize {
    (waves * 16.0).ceil().max(64.0) as usize
}

/// The numerics of a continued window: the scene's with the small-strain model solved for its
/// steady state (see the module doc, "Continued scales"), and, unless the scene sets
/// `elements_per_wavelength`, half the quality preset's surface elements per shortest
/// wavelength (standard: 32). A continued window holds 40 shortest wavelengths where a measured
/// one usually holds a few, so the preset's 64 would make it the most expensive run of the
/// chain (1 to 4 s, against 0.2 s at 16); on the continued windows of the default scene
/// continued to 10 um (1 MPa and 10 MPa, 1 cm/s) 16 elements instead of 64 move `mu_hys` by
/// -0.3 % to -0.5 % and `A/A0` by +0.2 % to +6.5 %, and on a CAPTIF continued window 32
/// elements move `A/A0` by +0.6 % to +2.7 % and `mu_hys` by 0.1 %: well inside the spread
/// between phase realisations (`extend_realisations`).
fn continued_numerics(n: &Numerics) -> Numerics {
    let mut n = steady_numerics(n);
    if n.elements_per_wavelength.is_none() {
        n.elements_per_wavelength = Some((n.elements_per_wavelength() / 2).max(16));
    }
    n
}

/// `n` with the small-strain model solved for its steady state (`solver::steady`): no time
/// step, so none of [`rough_numerics`]' step and mesh defaults apply.
fn steady_numerics(n: &Numerics) -> Numerics {
    let mut n = n.clone();
    n.model = crate::solver::Model::SmallStrain;
    n.small_strain_solver = None;
    debug_assert!(crate::solver::steady::solves(&n));
    n
}

/// The scene's numerics for a rough window: unset mesh and step keys take the rough defaults
/// (a default step is refined where the run's energy gap asks for it: `Numerics::refine_steps`).
pub fn rough_numerics(n: &Numerics) -> Numerics {
    let mut n = n.clone();
    if crate::solver::steady::solves(&n) {
        // the steady solver has no time step: its mesh follows numerics.tolerance
        // (`solver::resolution`)
        return n;
    }
    n.elements_per_wavelength = n
        .elements_per_wavelength
        .or(Some(ROUGH_ELEMENTS_PER_WAVELENGTH));
    n.refine_steps = n.steps_per_wavelength.is_none();
    n.steps_per_wavelength = n.steps_per_wavelength.or(Some(ROUGH_STEPS_PER_WAVELENGTH));
    n.newton_tolerance = n.newton_tolerance.or(Some(ROUGH_NEWTON_TOLERANCE));
    n
}

/// A sum of cosines `sum a_i cos(2 pi x / lambda_i)` over `window`, sampled with
/// [`crate::scene::SINUSOID_POINTS`]-like density (1024 samples per shortest term).
fn sinusoid_sum(terms: &[(f64, f64)], window: f64) -> Profile {
    let shortest = terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let n = ((window / shortest).round() as usize).max(1) * 1024;
    let dx = window / n as f64;
    let z = (0..n)
        .map(|i| {
            let x = i as f64 * dx;
            terms
                .iter()
                .map(|(a, l)| a * (2.0 * std::f64::consts::PI * x / l).cos())
                .sum()
        })
        .collect();
    Profile {
        dx,
        z,
        x0: 0.0,
        dropouts: 0,
        source: format!("{} sinusoid(s) over {window} m", terms.len()),
    }
}

impl<'a> Chain<'a> {
    /// The chain of `scene`: its measured windows and, with `extend_to`, the continued ones of
    /// the first phase realisation (seed `extend_seed`).
    pub fn new(scene: &'a Scene) -> Result<Chain<'a>, String> {
        Chain::realisation(scene, 0)
    }

    /// The chain of `scene` with the continued windows of phase realisation `r` (seed
    /// `extend_seed + r`); the same as [`Chain::new`] for a scene without continuation.
    pub fn realisation(scene: &'a Scene, r: usize) -> Result<Chain<'a>, String> {
        let cut = &scene.scales.cutoffs;
        let windows = match &scene.surface {
            SurfaceSpec::Sinusoid { terms } if cut.is_empty() => vec![ScaleWindow {
                profile: scene.profile.clone(),
                longest_wavelength: terms[0].1,
                shortest_wavelength: terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min),
                numerics: scene.numerics.clone(),
                continued: false,
            }],
            SurfaceSpec::Sinusoid { terms } => {
                let shortest = scene
                    .scales
                    .shortest_wavelength
                    .unwrap_or_else(|| terms.iter().map(|t| t.1).fold(f64::INFINITY, f64::min));
                let bands = split::bands(cut, shortest);
                let mut out = Vec::new();
                for (k, (short, long)) in bands.iter().enumerate() {
                    let inside: Vec<(f64, f64)> = terms
                        .iter()
                        .copied()
                        .filter(|t| split::in_band(t.1, *short, *long))
                        .collect();
                    if inside.is_empty() {
                        return Err(format!(
                            "scale {} (wavelengths {short} m to {}) holds no sinusoid term: move \
                             scales.cutoffs between the terms' wavelengths",
                            bands.len() - k,
                            long.map_or("inf".into(), |l| format!("{l} m"))
                        ));
                    }
                    let window = inside.iter().map(|t| t.1).fold(0.0, f64::max);
                    if let Some(t) = inside.iter().find(|t| {
                        let r = window / t.1;
                        (r - r.round()).abs() > 1e-6 * r
                    }) {
                        return Err(format!(
                            "scale {}: the wavelength {} m does not divide the band's longest {window} m \
                             a whole number of times: its window would not be periodic",
                            bands.len() - k,
                            t.1
                        ));
                    }
                    let short_term = inside.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
                    out.push(ScaleWindow {
                        profile: sinusoid_sum(&inside, window),
                        longest_wavelength: window,
                        shortest_wavelength: short_term,
                        numerics: scene.numerics.clone(),
                        continued: false,
                    });
                }
                out
            }
            _ => {
                let p = &scene.profile;
                let short = scene
                    .scales
                    .shortest_wavelength
                    .unwrap_or_else(|| surface::default_shortest_wavelength(p.dx));
                let bands = split::bands(cut, short);
                let mut out = Vec::new();
                for (k, (short, long)) in bands.iter().enumerate() {
                    let number = bands.len() - k;
                    let length = match long {
                        None => p.len(),
                        Some(l) => (WAVELENGTHS_PER_FINE_WINDOW * l).min(p.len()),
                    };
                    if long.is_none() && *short >= p.len() {
                        return Err(format!(
                            "the cut-off {short} m is not shorter than the window {} m: the coarsest \
                             scale would be flat; lower scales.cutoffs[0] or lengthen surface.window",
                            p.len()
                        ));
                    }
                    let numerics = rough_numerics(&scene.numerics);
                    check_size(&format!("scale {number}"), length, *short, &numerics)?;
                    out.push(ScaleWindow {
                        profile: band(p, length, *long, *short)
                            .map_err(|e| format!("scale {number}: {e}"))?,
                        longest_wavelength: long.unwrap_or(length),
                        shortest_wavelength: *short,
                        numerics: sampled(numerics, p),
                        continued: false,
                    });
                }
                out
            }
        };
        let mut windows = windows;
        if let Some(ext) = &scene.scales.extension {
            let total = windows.len() + ext.bands.len();
            let seed = ext.seed.wrapping_add(r as u64);
            for (j, &(short, long)) in ext.bands.iter().enumerate() {
                let number = total - windows.len();
                let length = WAVELENGTHS_PER_FINE_WINDOW * long;
                let points = window_points(length / short);
                let profile = surface::continuation::band_profile(
                    &ext.fit, length, points, short, long, seed, j as u64,
                )
                .map_err(|e| format!("scale {number} (continued): {e}"))?;
                windows.push(ScaleWindow {
                    profile,
                    longest_wavelength: long,
                    shortest_wavelength: short,
                    numerics: continued_numerics(&scene.numerics),
                    continued: true,
                });
            }
        }
        let (whole_band, whole_band_note) = if windows.len() < 2 {
            (None, None)
        } else {
            match whole_band_window(scene, &windows, r) {
                Ok(w) => (Some(w), None),
                Err(why) => (None, Some(why)),
            }
        };
        if scene.scales.coupling == Coupling::WholeBand
            && let Some(why) = &whole_band_note
        {
            return Err(format!("scales.coupling = \"whole_band\": {why}"));
        }
        Ok(Chain {
            scene,
            windows,
            whole_band,
            whole_band_note,
        })
    }
}

/// The band `[short, long)` of the scene profile `p` on a periodic window of `length` from its
/// start.
fn band(p: &Profile, length: f64, long: Option<f64>, short: f64) -> Result<Profile, String> {
    surface::band_window(p, p.x0, length, long, short, window_points(length / short))
        .map_err(|e| e.to_string())
}

/// A window's numerics with the resolution cap of the sampled source `p`: the resolution study
/// meshes no finer than its samples.
fn sampled(mut n: Numerics, p: &Profile) -> Numerics {
    n.sample_spacing = Some(p.dx);
    n
}

/// Refuses a window too wide for its solver: past [`MAX_FACE_NODES`] surface nodes at two
/// elements per shortest wavelength (the face solvers), past
/// [`MAX_WAVELENGTHS_PER_WINDOW`] shortest wavelengths (the time-stepped solver).
fn check_size(what: &str, length: f64, short: f64, n: &Numerics) -> Result<(), String> {
    let waves = length / short;
    let remedy = "add or move scales.cutoffs, shorten surface.window or lengthen \
                  scales.shortest_wavelength";
    if crate::solver::steady::solves(n) {
        if 2.0 * waves > MAX_FACE_NODES as f64 {
            return Err(format!(
                "{what}: the window ({length:.3e} m) holds {waves:.0} shortest wavelengths \
                 ({short:.3e} m): more than the face solvers' {MAX_FACE_NODES} surface nodes hold \
                 at two elements each; {remedy}"
            ));
        }
    } else if waves > MAX_WAVELENGTHS_PER_WINDOW {
        return Err(format!(
            "{what}: the window ({length:.3e} m) holds {waves:.0} shortest wavelengths \
             ({short:.3e} m): more than {MAX_WAVELENGTHS_PER_WINDOW} for one time-stepped FE \
             scale; {remedy}, or use the small-strain model (numerics.model = \"small_strain\")"
        ));
    }
    Ok(())
}

/// The whole band of a multi-scale scene on the coarsest window, for one steady solve
/// (PHYSICS.md section 5: the chain's coupling error); `Err` with the reason it is not solved.
fn whole_band_window(
    scene: &Scene,
    windows: &[ScaleWindow],
    realisation: usize,
) -> Result<ScaleWindow, String> {
    if !crate::solver::steady::solves(&scene.numerics) {
        return Err(
            "the whole band is solved only by the small-strain steady solver (numerics.model = \
             \"small_strain\"): coupling_error not computed"
                .into(),
        );
    }
    let coarse = &windows[0];
    let short = windows
        .iter()
        .map(|w| w.shortest_wavelength)
        .fold(f64::INFINITY, f64::min);
    let length = coarse.profile.len();
    check_size("the whole band", length, short, &scene.numerics)?;
    let (profile, numerics) = match &scene.surface {
        SurfaceSpec::Sinusoid { terms } => {
            let inside: Vec<(f64, f64)> = terms
                .iter()
                .copied()
                .filter(|t| t.1 >= short * (1.0 - 1e-9))
                .collect();
            (sinusoid_sum(&inside, length), scene.numerics.clone())
        }
        _ => match &scene.scales.extension {
            None => (
                band(&scene.profile, length, None, short)?,
                sampled(rough_numerics(&scene.numerics), &scene.profile),
            ),
            Some(ext) => {
                // the measured band and the continued bands on the coarsest window, one grid
                // (the continued part its own realisation of the same spectrum and seed)
                let points = window_points(length / short);
                let p = &scene.profile;
                let mut profile = surface::band_window(p, p.x0, length, None, ext.from, points)
                    .map_err(|e| e.to_string())?;
                let seed = ext.seed.wrapping_add(realisation as u64);
                for (j, &(s, l)) in ext.bands.iter().enumerate() {
                    let c = surface::continuation::band_profile(
                        &ext.fit, length, points, s, l, seed, j as u64,
                    )
                    .map_err(|e| format!("the whole band's continued part: {e}"))?;
                    for (z, dz) in profile.z.iter_mut().zip(&c.z) {
                        *z += dz;
                    }
                }
                (profile, continued_numerics(&scene.numerics))
            }
        },
    };
    Ok(ScaleWindow {
        profile,
        longest_wavelength: coarse.longest_wavelength,
        shortest_wavelength: short,
        numerics,
        continued: scene.scales.extension.is_some(),
    })
}
