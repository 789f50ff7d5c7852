//! The default scene and the teaching scenes.
//!
//! A lesson is a short list of scenes run one after the other; the results panel keeps each
//! finished run as a labelled curve, so the lesson ends with the comparison on one plot.

use std::path::PathBuf;

use crate::scene::{
    AdhesionFile, ConditionsFile, MaterialFile, Numbers, ScalesFile, SceneFile, SurfaceFile,
    SurfaceKind,
};
use crate::solver::{Model, Numerics};

/// `n` log-spaced velocities from `lo` to `hi` (m/s), both included.
pub fn log_velocities(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| {
            let v = 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64);
            // Round to 4 significant digits so the TOML stays readable.
            let e = v.log10().floor();
            let m = (v / 10f64.powf(e) * 1000.0).round() / 1000.0;
            m * 10f64.powf(e)
        })
        .collect()
}

fn sinusoid(amplitude: f64, wavelength: f64) -> SurfaceFile {
    SurfaceFile {
        amplitude: Some(Numbers::One(amplitude)),
        wavelength: Some(Numbers::One(wavelength)),
        ..SurfaceFile::of_kind(SurfaceKind::Sinusoid)
    }
}

/// A sum of sinusoids `z = sum a_i cos(2 pi x / lambda_i)`, longest wavelength first: the
/// lessons' "road", with the octaves of a rough profile but cheap to solve, and with an exact
/// full-contact reference.
fn sum_of_sinusoids(terms: &[(f64, f64)]) -> SurfaceFile {
    if terms.len() == 1 {
        return sinusoid(terms[0].0, terms[0].1);
    }
    SurfaceFile {
        amplitude: Some(Numbers::Many(terms.iter().map(|t| t.0).collect())),
        wavelength: Some(Numbers::Many(terms.iter().map(|t| t.1).collect())),
        ..SurfaceFile::of_kind(SurfaceKind::Sinusoid)
    }
}

/// The lessons' road: three octave-spaced terms (amplitude, wavelength) in m, Rq ~ 7.4 um.
const ROAD: [(f64, f64); 3] = [(10e-6, 1e-3), (3e-6, 0.25e-3), (1e-6, 62.5e-6)];

fn lesson_road() -> SurfaceFile {
    sum_of_sinusoids(&ROAD[..2])
}

fn preset(name: &str) -> MaterialFile {
    MaterialFile {
        preset: Some(name.to_string()),
        ..Default::default()
    }
}

fn scene(surface: SurfaceFile, material: &str, velocities: Vec<f64>, wet: bool) -> SceneFile {
    SceneFile {
        surface,
        scales: ScalesFile::default(),
        material: preset(material),
        conditions: ConditionsFile {
            pressure: 2.0e5,
            velocities,
            temperature: 20.0,
            wet,
        },
        adhesion: None,
        // small strain, solved for its steady state: every lesson scene in well under a
        // second at the standard resolution (the roads' slopes are at most 0.1, where the
        // finite-strain model differs by well under 1 %)
        numerics: Numerics {
            model: Model::SmallStrain,
            ..Default::default()
        },
        measured: None,
    }
}

/// Folder that anchors relative paths of built-in scenes: the working directory.
fn here() -> PathBuf {
    PathBuf::from("built-in.toml")
}

/// The bundled road of the default scene.
pub const DEFAULT_SAMPLE: &str = "fine_asphalt.csv";

/// The scene the explorer opens with (the same as `assets/scenes/default.toml`): `filled_sbr`
/// sliding dry at 0.2 MPa over a 2 cm window of the bundled synthetic fine asphalt, measured
/// in two scales (macro: 20 mm down to the 5 mm cut-off; then 5 mm down to 2.5 mm, tabulated
/// as `mu(p)`, `A/A0(p)`) and continued self-affinely below 2.5 mm down to 10 um (three more
/// scales, `[scales] extend_to`, `H` fitted on the road's PSD), so that the contact area that
/// adhesion uses is the one of the roughness down to 10 um; five velocities from 0.1 mm/s to
/// 1 m/s, the small-strain model solved for its steady state at 16 surface elements per
/// shortest wavelength (see `assets/scenes/default.toml` for the accuracy of that choice).
/// Where the bundled samples are not found (a binary run away from its source tree), the
/// fallback is [`sinusoid_scene`].
pub fn default_scene() -> (SceneFile, PathBuf) {
    let sample = super::samples::bundled_samples()
        .into_iter()
        .find(|p| p.file_name().is_some_and(|n| n == DEFAULT_SAMPLE));
    let Some(path) = sample else {
        return sinusoid_scene();
    };
    let surface = SurfaceFile {
        path: Some(path.to_string_lossy().into_owned()),
        window: Some(vec![0.0, 0.02]),
        ..SurfaceFile::of_kind(SurfaceKind::File)
    };
    let mut s = scene(surface, "filled_sbr", log_velocities(1e-4, 1.0, 5), false);
    s.scales = ScalesFile {
        cutoffs: vec![5.0e-3],
        shortest_wavelength: Some(2.5e-3),
        extend_to: Some(1.0e-5),
        ..ScalesFile::default()
    };
    // the small-strain model's steady state at 16 elements per shortest wavelength (see
    // `assets/scenes/default.toml`)
    s.numerics = Numerics {
        model: Model::SmallStrain,
        elements_per_wavelength: Some(16),
        ..Numerics::default()
    };
    (s, here())
}

/// A sinusoid (lambda = 1 mm, h0 = 10 um) under 0.3 MPa, `filled_sbr`, wet, a sweep over five
/// decades of velocity (small strain, steady state): the sweep in a fraction of a second, the hysteresis peak
/// in view.
pub fn sinusoid_scene() -> (SceneFile, PathBuf) {
    let mut s = scene(
        sinusoid(10e-6, 1e-3),
        "filled_sbr",
        log_velocities(1e-5, 1.0, 6),
        true,
    );
    s.conditions.pressure = 3.0e5;
    (s, here())
}

/// The lessons of the Teaching menu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lesson {
    HysteresisPeak,
    WetDry,
    Compounds,
    Cutoff,
}

pub const ALL: [Lesson; 4] = [
    Lesson::HysteresisPeak,
    Lesson::WetDry,
    Lesson::Compounds,
    Lesson::Cutoff,
];

/// The hysteresis lesson's sinusoid: wavelength and amplitude (m), and the nominal pressure
/// (Pa) that keeps it in full contact at every velocity of the sweep, where the exact result
/// holds: `p0 >= (k h0 / 2) |E*(k v)|` with `|E*| <= 4 (G_eq + G_1) = 40 MPa` gives 1.26 MPa.
pub const PEAK_WAVELENGTH: f64 = 1.0e-3;
pub const PEAK_AMPLITUDE: f64 = 10.0e-6;
pub const PEAK_PRESSURE: f64 = 1.5e6;
/// The standard linear solid of the hysteresis lesson: `G_eq`, one Maxwell branch `(G_1,
/// tau_1)` at 20 °C, the usual WLF constants.
pub const SLS_G_EQ: f64 = 1.0e6;
pub const SLS_G1: f64 = 9.0e6;
pub const SLS_TAU: f64 = 1.0e-3;
/// The temperatures of the hysteresis lesson's two runs (°C).
pub const PEAK_TEMPERATURES: [f64; 2] = [20.0, 0.0];

/// The adhesion law's `tau0` of the wet/dry lesson (Pa), and the compound's own.
pub const LESSON_TAU0: f64 = 0.25e6;
pub const FILLED_SBR_TAU0: f64 = 4.0e6;

/// The rubber of the hysteresis lesson.
fn standard_linear_solid() -> MaterialFile {
    MaterialFile {
        preset: None,
        shear_modulus: Some(SLS_G_EQ),
        bulk_modulus: Some(2.0e9),
        branches: Some(vec![crate::material::Branch {
            shear_modulus: SLS_G1,
            relaxation_time: SLS_TAU,
        }]),
        wlf: Some(crate::material::Wlf {
            c1: 8.86,
            c2: 101.6,
            reference_temperature: 20.0,
        }),
    }
}

/// The velocity where the hysteresis lesson's `mu_hys` peaks at temperature `t` (°C): the
/// loss modulus of a standard linear solid peaks at `omega tau(T) = 1`, and the road excites
/// `omega = k v`, so `v = lambda / (2 pi tau a_T)` (the finite bulk modulus shifts it by far
/// less than 1 %).
pub fn peak_velocity(t: f64) -> f64 {
    let a = crate::material::Wlf {
        c1: 8.86,
        c2: 101.6,
        reference_temperature: 20.0,
    }
    .shift_factor(t);
    PEAK_WAVELENGTH / (2.0 * std::f64::consts::PI * SLS_TAU * a)
}

/// `v` in m/s with two significant digits.
fn speed(v: f64) -> String {
    super::widgets::short(super::widgets::sig(v, 2).parse::<f64>().unwrap_or(v))
}

impl Lesson {
    pub fn title(self) -> &'static str {
        match self {
            Lesson::HysteresisPeak => "Why hysteresis peaks",
            Lesson::WetDry => "Wet vs dry",
            Lesson::Compounds => "Three compounds on one road",
            Lesson::Cutoff => "The effect of the cut-off",
        }
    }

    /// What the lesson runs and why (shown in the lesson panel beside the plots).
    pub fn explanation(self) -> String {
        match self {
            Lesson::HysteresisPeak => format!(
                "A gentle sinusoid (λ = {}, h0 = {}) pressed at {} stays in full contact at \
                 every velocity, where the exact result holds: μ_hys = k² h0² Im E*(kv) / (4 p0), \
                 k = 2π/λ. The rubber is a standard linear solid: G_eq = 1 MPa and one Maxwell \
                 branch G1 = 9 MPa, τ = 1 ms at 20 °C. The road excites it at ω = kv; its loss \
                 modulus peaks at ωτ = 1, so μ_hys peaks at v = λ/(2πτ) ≈ {} m/s: small when the \
                 rubber relaxes between asperities (slow), small when it cannot follow (fast, \
                 glassy). At 0 °C the WLF shift a_T ≈ {:.0} slows the rubber down, and the peak \
                 moves to ≈ {} m/s.",
                super::widgets::fmt_len(PEAK_WAVELENGTH),
                super::widgets::fmt_len(PEAK_AMPLITUDE),
                super::widgets::fmt_pressure(PEAK_PRESSURE),
                speed(peak_velocity(20.0)),
                crate::material::Wlf {
                    c1: 8.86,
                    c2: 101.6,
                    reference_temperature: 20.0
                }
                .shift_factor(0.0),
                speed(peak_velocity(0.0)),
            ),
            Lesson::WetDry => format!(
                "The same two-octave road (λ = 1 mm and 250 µm) and filled_sbr, dry then wet. \
                 Hysteresis is the rubber's bulk losses, so μ_hys is the same wet or dry; on \
                 the wet road a water film carries no interfacial shear: μ_adh = 0. Dry, \
                 μ_adh = τ(v) A/A0 / p0. This smooth road leaves a quarter to two thirds of \
                 the surface in contact (A/A0, right); a real road's micrometre texture leaves \
                 a few percent, and the compound's τ0 = {} MPa belongs to that area. The lesson \
                 therefore sets τ0 = {} MPa (Material tab, adhesion override): with {} MPa, \
                 μ_adh would be {:.0} times larger, about 10.",
                FILLED_SBR_TAU0 * 1e-6,
                LESSON_TAU0 * 1e-6,
                FILLED_SBR_TAU0 * 1e-6,
                FILLED_SBR_TAU0 / LESSON_TAU0,
            ),
            Lesson::Compounds => "soft_tread, filled_sbr and high_tg_tread on the same road, \
                 wet (hysteresis only). The road excites the rubber at f = v/λ, from 0.1 Hz \
                 (0.1 mm/s over 1 mm) to 400 Hz (0.1 m/s over 250 µm). There high_tg_tread has \
                 by far the largest tan δ (its glass transition is nearest: see the Material \
                 tab) and grips best at low speed; its μ_hys peaks inside the sweep, near \
                 1 mm/s, because the stiffening rubber touches less and less of the road (its \
                 A/A0 falls from about a quarter to a few percent, right plot). filled_sbr and \
                 soft_tread, whose loss peaks lie at higher frequencies, still rise at 0.1 m/s, \
                 where filled_sbr overtakes high_tg_tread; soft_tread has the lowest μ_hys at \
                 every velocity."
                .into(),
            Lesson::Cutoff => "The same road cut at λmin = 1 mm, 250 µm and 62.5 µm (one, two, \
                 three octaves kept), filled_sbr, wet. Each finer octave adds hysteresis at \
                 every velocity and shrinks the real contact area (right plot): λmin must be a \
                 deliberate choice, not the sensor's noise floor."
                .into(),
        }
    }

    /// What to look at on the plots.
    pub fn look_at(self) -> &'static str {
        match self {
            Lesson::HysteresisPeak => {
                "Look at: the two μ_hys curves (markers: the finite-element result) on their \
                 exact curves (the wide pale bands), each with one peak; hover a point for its \
                 value."
            }
            Lesson::WetDry => {
                "Look at: the wet μ_hys curve lies on the dry one (drawn wider beneath it); \
                 the dry μ_total (solid) is μ_hys + μ_adh (dotted). The μ axis turns \
                 logarithmic so that both show."
            }
            Lesson::Compounds => {
                "Look at: one colour per compound; the peak of high_tg_tread near 1 mm/s and \
                 its falling A/A0 on the right."
            }
            Lesson::Cutoff => {
                "Look at: μ_hys rises and A/A0 (right) falls as λmin shrinks, at every \
                 velocity."
            }
        }
    }

    /// The scenes of the lesson, each with the label its curve gets, run in this order.
    pub fn scenes(self) -> Vec<(String, SceneFile)> {
        match self {
            Lesson::HysteresisPeak => PEAK_TEMPERATURES
                .iter()
                .map(|&t| {
                    let mut s = scene(
                        sinusoid(PEAK_AMPLITUDE, PEAK_WAVELENGTH),
                        "filled_sbr",
                        log_velocities(1e-5, 10.0, 13),
                        true,
                    );
                    s.material = standard_linear_solid();
                    s.conditions.pressure = PEAK_PRESSURE;
                    s.conditions.temperature = t;
                    (format!("{t} °C"), s)
                })
                .collect(),
            Lesson::WetDry => {
                let v = log_velocities(1e-4, 1e-1, 4);
                let mut dry = scene(lesson_road(), "filled_sbr", v.clone(), false);
                dry.adhesion = Some(AdhesionFile {
                    tau0: Some(LESSON_TAU0),
                    v0: None,
                    c: None,
                });
                let mut wet = scene(lesson_road(), "filled_sbr", v, true);
                wet.adhesion = dry.adhesion.clone();
                vec![("dry".into(), dry), ("wet".into(), wet)]
            }
            Lesson::Compounds => {
                let v = log_velocities(1e-4, 1e-1, 4);
                ["soft_tread", "filled_sbr", "high_tg_tread"]
                    .iter()
                    .map(|m| (m.to_string(), scene(lesson_road(), m, v.clone(), true)))
                    .collect()
            }
            Lesson::Cutoff => {
                let v = log_velocities(1e-4, 1e-1, 4);
                (1..=ROAD.len())
                    .map(|n| {
                        let s = scene(sum_of_sinusoids(&ROAD[..n]), "filled_sbr", v.clone(), true);
                        (
                            format!("λmin = {}", super::widgets::fmt_len(ROAD[n - 1].1)),
                            s,
                        )
                    })
                    .collect()
            }
        }
    }

    /// Where relative paths of the lesson's scenes resolve.
    pub fn origin(self) -> PathBuf {
        here()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_lesson_scene_validates() {
        let origin = std::path::Path::new("lesson.toml");
        let (d, _) = default_scene();
        crate::scene::Scene::from_toml(&d.to_toml(), origin).expect("default scene");
        for l in ALL {
            for (label, s) in l.scenes() {
                crate::scene::Scene::from_toml(&s.to_toml(), origin)
                    .unwrap_or_else(|e| panic!("{}: {label}: {e}", l.title()));
            }
        }
    }

    #[test]
    fn the_peak_the_lesson_names_is_where_the_exact_curve_peaks() {
        let origin = std::path::Path::new("lesson.toml");
        for (k, (_, s)) in Lesson::HysteresisPeak.scenes().into_iter().enumerate() {
            let sc = crate::scene::Scene::from_toml(&s.to_toml(), origin).unwrap();
            // the exact full-contact curve on a fine grid, every point in full contact
            let (mut best, mut at) = (0.0, 0.0);
            for i in 0..=600 {
                let v = 10f64.powf(-5.0 + 6.0 * i as f64 / 600.0);
                let mu = crate::theory::exact_sinusoid_mu(
                    &sc.material,
                    PEAK_AMPLITUDE,
                    PEAK_WAVELENGTH,
                    PEAK_PRESSURE,
                    v,
                    sc.conditions.temperature,
                )
                .expect("full contact at every velocity");
                if mu > best {
                    (best, at) = (mu, v);
                }
            }
            let named = peak_velocity(PEAK_TEMPERATURES[k]);
            assert!(
                (at / named - 1.0).abs() < 0.03,
                "peak at {at}, named {named}"
            );
        }
    }

    #[test]
    fn log_velocities_span_the_range() {
        let v = log_velocities(1e-4, 1e-1, 4);
        assert_eq!(v.len(), 4);
        assert!((v[0] - 1e-4).abs() < 1e-12);
        assert!((v[1] - 1e-3).abs() < 1e-12);
        assert!((v[3] - 1e-1).abs() < 1e-12);
    }
}
