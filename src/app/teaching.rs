//! The default scene and the teaching scenes.
//!
//! A lesson is a short list of scenes run one after the other; the results panel keeps each
//! finished run as a labelled curve, so the lesson ends with the comparison on one plot.

use std::path::PathBuf;

use crate::scene::{
    ConditionsFile, MaterialFile, Numbers, ScalesFile, SceneFile, SurfaceFile, SurfaceKind,
};
use crate::solver::{Numerics, Quality};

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

/// An empty `[surface]` of the given kind.
pub fn surface_of(kind: SurfaceKind) -> SurfaceFile {
    SurfaceFile {
        kind,
        amplitude: None,
        wavelength: None,
        path: None,
        window: None,
        units: None,
        invert: None,
        hurst: None,
        rms: None,
        length: None,
        points: None,
        roll_off: None,
        seed: None,
    }
}

fn sinusoid(amplitude: f64, wavelength: f64) -> SurfaceFile {
    SurfaceFile {
        amplitude: Some(Numbers::One(amplitude)),
        wavelength: Some(Numbers::One(wavelength)),
        ..surface_of(SurfaceKind::Sinusoid)
    }
}

/// The rough road of the lessons: a self-affine profile (H = 0.8, Rq = 20 um, 4 mm window,
/// roll-off at 1 mm), from the library's generator with a fixed seed.
fn rough_road() -> SurfaceFile {
    SurfaceFile {
        hurst: Some(0.8),
        rms: Some(20e-6),
        length: Some(4e-3),
        points: Some(512),
        roll_off: Some(1e-3),
        seed: Some(7),
        ..surface_of(SurfaceKind::SelfAffine)
    }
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
        numerics: Numerics {
            quality: Quality::Draft,
            ..Default::default()
        },
    }
}

/// Folder that anchors relative paths of built-in scenes: the working directory.
fn here() -> PathBuf {
    PathBuf::from("built-in.toml")
}

/// The scene the explorer opens with: the rough road, `filled_sbr`, dry, a sweep over four
/// decades of velocity at draft resolution so that the first curve appears within seconds.
pub fn default_scene() -> (SceneFile, PathBuf) {
    (
        scene(
            rough_road(),
            "filled_sbr",
            log_velocities(1e-4, 1e-1, 7),
            false,
        ),
        here(),
    )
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
                "A single sinusoid (lambda = 1 mm) swept over seven decades of velocity on a wet \
                 road: the excitation frequency is w = 2 pi v / lambda, and mu_hys follows \
                 Im E*(w): small when the rubber is relaxed (slow) or glassy (fast), largest where \
                 tan delta peaks. Switch on the theory overlay for the exact full-contact result."
            }
            Lesson::WetDry => {
                "The same road and compound, dry then wet: the hysteresis is the same, the wet run \
                 has no adhesion (the water film carries no interfacial shear)."
            }
            Lesson::Compounds => {
                "soft_tread, filled_sbr and high_tg_tread on the same road, wet: the compound \
                 whose loss peak lies at the road's excitation frequencies grips best."
            }
            Lesson::Cutoff => {
                "The same road with the shortest wavelength kept (lambda_min) at 250, 125 and \
                 62.5 um: finer roughness adds hysteresis and shrinks the real contact area, so \
                 lambda_min must be a deliberate choice, not the sensor's noise floor."
            }
        }
    }

    /// The scenes of the lesson, each with the label its curve gets, run in this order.
    pub fn scenes(self) -> Vec<(String, SceneFile)> {
        match self {
            Lesson::HysteresisPeak => {
                let mut s = scene(
                    sinusoid(10e-6, 1e-3),
                    "filled_sbr",
                    log_velocities(1e-7, 1.0, 8),
                    true,
                );
                s.conditions.pressure = 5.0e5;
                vec![("sinusoid, filled_sbr, wet".into(), s)]
            }
            Lesson::WetDry => {
                let v = log_velocities(1e-4, 1e-1, 5);
                vec![
                    (
                        "dry".into(),
                        scene(rough_road(), "filled_sbr", v.clone(), false),
                    ),
                    ("wet".into(), scene(rough_road(), "filled_sbr", v, true)),
                ]
            }
            Lesson::Compounds => {
                let v = log_velocities(1e-4, 1e-1, 5);
                ["soft_tread", "filled_sbr", "high_tg_tread"]
                    .iter()
                    .map(|m| (m.to_string(), scene(rough_road(), m, v.clone(), true)))
                    .collect()
            }
            Lesson::Cutoff => {
                let v = log_velocities(1e-4, 1e-1, 5);
                [250e-6, 125e-6, 62.5e-6]
                    .iter()
                    .map(|&l| {
                        let mut s = scene(rough_road(), "filled_sbr", v.clone(), true);
                        s.scales.shortest_wavelength = Some(l);
                        (format!("lambda_min = {:.1} um", l * 1e6), s)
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
    fn log_velocities_span_the_range() {
        let v = log_velocities(1e-4, 1e-1, 4);
        assert_eq!(v.len(), 4);
        assert!((v[0] - 1e-4).abs() < 1e-12);
        assert!((v[1] - 1e-3).abs() < 1e-12);
        assert!((v[3] - 1e-1).abs() < 1e-12);
    }
}
