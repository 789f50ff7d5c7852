//! The default scene and the teaching scenes.
//!
//! A lesson is a short list of scenes run one after the other; the results panel keeps each
//! finished run as a labelled curve, so the lesson ends with the comparison on one plot.

use std::path::PathBuf;

use crate::scene::{
    ConditionsFile, MaterialFile, Numbers, ScalesFile, SceneFile, SurfaceFile, SurfaceKind,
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

impl Lesson {
    pub fn title(self) -> &'static str {
        match self {
            Lesson::HysteresisPeak => "Why hysteresis peaks",
            Lesson::WetDry => "Wet vs dry",
            Lesson::Compounds => "Three compounds on one road",
            Lesson::Cutoff => "The effect of the cut-off",
        }
    }

    pub fn explanation(self) -> &'static str {
        match self {
            Lesson::HysteresisPeak => {
                "A single sinusoid (lambda = 1 mm) swept over six decades of velocity on a wet \
                 road: the excitation frequency is w = 2 pi v / lambda, and mu_hys follows \
                 Im E*(w): small when the rubber is relaxed (slow) or glassy (fast), largest \
                 between. high_tg_tread at -10 °C puts the loss peak (WLF shift) near 0.04 m/s. \
                 The theory overlay shows the exact full-contact result where it applies."
            }
            Lesson::WetDry => {
                "The same two-octave road and compound, dry then wet: the hysteresis is the same, \
                 the wet run has no adhesion (the water film carries no interfacial shear)."
            }
            Lesson::Compounds => {
                "soft_tread, filled_sbr and high_tg_tread on the same road, wet: the compound \
                 whose loss peak lies at the road's excitation frequencies grips best."
            }
            Lesson::Cutoff => {
                "The same road cut at lambda_min = 1 mm, 250 um and 62.5 um (one, two, three \
                 octaves kept): finer roughness adds hysteresis and shrinks the real contact \
                 area, so lambda_min must be a deliberate choice, not the sensor's noise floor."
            }
        }
    }

    /// The scenes of the lesson, each with the label its curve gets, run in this order.
    pub fn scenes(self) -> Vec<(String, SceneFile)> {
        match self {
            Lesson::HysteresisPeak => {
                let mut s = scene(
                    sinusoid(5e-6, 1e-3),
                    "high_tg_tread",
                    log_velocities(1e-5, 10.0, 7),
                    true,
                );
                s.conditions.pressure = 5.0e5;
                s.conditions.temperature = -10.0;
                vec![("sinusoid, high_tg_tread, -10 °C, wet".into(), s)]
            }
            Lesson::WetDry => {
                let v = log_velocities(1e-4, 1e-1, 4);
                vec![
                    (
                        "dry".into(),
                        scene(lesson_road(), "filled_sbr", v.clone(), false),
                    ),
                    ("wet".into(), scene(lesson_road(), "filled_sbr", v, true)),
                ]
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
                        (format!("lambda_min = {} um", ROAD[n - 1].1 * 1e6), s)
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
    fn log_velocities_span_the_range() {
        let v = log_velocities(1e-4, 1e-1, 4);
        assert_eq!(v.len(), 4);
        assert!((v[0] - 1e-4).abs() < 1e-12);
        assert!((v[1] - 1e-3).abs() < 1e-12);
        assert!((v[3] - 1e-1).abs() < 1e-12);
    }
}
