//! Robustness of the input parsers (issue 6): profile files, master curves and scene files.
//! Random bytes, random text in the parsers' own alphabet, and random edits of the real-format
//! fuzz seeds must give `Ok` or an error with a message, never a panic. The long runs are the cargo-fuzz targets in `fuzz/` (see its
//! README); this is the quick version that runs in CI in about a second.
//!
//! The seeds in `fuzz/corpus/<target>/seed_*` are also checked to load, so the fuzzer starts from
//! inputs that reach the deep code paths (cleaning, statistics, the Prony fit).

use std::io::Cursor;
use std::path::{Path, PathBuf};

use proptest::prelude::*;
use rfx::material::{MasterCurve, ModulusUnit, PronyFitOptions, fit_prony};
use rfx::scene::Scene;
use rfx::surface::{LoadOptions, PlateMode, read_profile, surface_report};

/// The seed files of one fuzz target, sorted.
fn seeds(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("dir entry").path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("seed_"))
        })
        .collect();
    files.sort();
    files
}

fn seed_bytes(target: &str) -> Vec<Vec<u8>> {
    seeds(target)
        .iter()
        .map(|p| std::fs::read(p).expect("read seed"))
        .collect()
}

/// What the `profile_parser` fuzz target does with one input.
fn exercise_profile(data: &[u8]) {
    let stress = LoadOptions {
        plates: PlateMode::Cut,
        spike_slope: Some(1.0),
        detrend: Some(false),
        periodic: rfx::surface::Periodic::No,
        invert: true,
        max_gap: Some(1e-3),
        ..LoadOptions::default()
    };
    for opts in [LoadOptions::default(), stress] {
        match read_profile(Cursor::new(data), "prop.csv", &opts) {
            Ok((profile, _)) => {
                assert!(profile.points() >= 4);
                assert!(profile.z.iter().all(|z| z.is_finite()));
                let half = profile.len() / 2.0;
                for cutoffs in [&[][..], &[half][..]] {
                    if let Err(e) = surface_report(&profile, cutoffs, None) {
                        assert!(!e.to_string().is_empty());
                    }
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
}

/// What the `master_curve_parser` fuzz target does with one input.
fn exercise_master_curve(text: &str) {
    for unit in [None, Some(ModulusUnit::MPa)] {
        match MasterCurve::parse(text, "prop.csv", unit) {
            Ok(curve) => {
                if let Err(e) = fit_prony(&curve, 2.0e9, &PronyFitOptions::default()) {
                    assert!(!e.to_string().is_empty());
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
}

/// What the `scene_parser` fuzz target does with one input (the origin folder does not exist,
/// so relative profile paths resolve to nothing).
fn exercise_scene(text: &str) {
    if let Err(e) = Scene::from_toml(text, Path::new("/nonexistent-rfx-fuzz/scene.toml")) {
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn scene_seeds_parse() {
    let files = seeds("scene_parser");
    assert!(files.len() >= 4, "seeds: {files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read seed");
        let result = Scene::from_toml(&text, Path::new("/nonexistent-rfx-fuzz/scene.toml"));
        if f.to_string_lossy().contains("file_surface") {
            // Everything valid but the profile file, which does not exist there.
            let msg = result.expect_err("no profile file").to_string();
            assert!(msg.contains("surface.path"), "{}: {msg}", f.display());
        } else {
            result.unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
    }
}

#[test]
fn profile_seeds_load() {
    let files = seeds("profile_parser");
    assert!(files.len() >= 5, "seeds: {files:?}");
    for f in files {
        let bytes = std::fs::read(&f).expect("read seed");
        let (p, report) = read_profile(
            Cursor::new(bytes),
            &f.display().to_string(),
            &Default::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(p.points() >= 20, "{}: {} points", f.display(), p.points());
        assert!(report.spacing > 0.0);
    }
}

#[test]
fn master_curve_seeds_parse_and_fit() {
    let files = seeds("master_curve_parser");
    assert!(files.len() >= 3, "seeds: {files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read seed");
        let curve = MasterCurve::parse(&text, &f.display().to_string(), None)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(curve.points.len() >= 10);
        let fit = fit_prony(&curve, 2.0e9, &PronyFitOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        // The seeds are sampled Havriliak-Negami curves: a Prony series reproduces them closely.
        assert!(
            fit.max_modulus_error < 0.05,
            "{}: {}",
            f.display(),
            fit.max_modulus_error
        );
    }
}

/// A random edit of a seed: overwrite, insert or delete bytes at random places.
fn mutate(seed: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut out = seed.to_vec();
    for &(pos, kind, byte) in edits {
        let at = if out.is_empty() {
            0
        } else {
            pos % (out.len() + 1)
        };
        match kind % 3 {
            0 if at < out.len() => out[at] = byte,
            1 => out.insert(at, byte),
            _ if at < out.len() => {
                out.remove(at);
            }
            _ => out.push(byte),
        }
    }
    out
}

/// Bytes that matter to the parsers: digits, signs, exponents, separators, NaN words, unit and
/// header characters, comment starts, the CAPTIF marker's star, TOML's brackets and `=`.
const ALPHABET: &[u8] = b"0123456789+-.eE,;\t \n\r#%*NaInfxzm()[]{}='\"uPaM:";

fn alphabet_text(max: usize) -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(proptest::sample::select(ALPHABET), 0..max)
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    proptest::collection::vec(
        (
            any::<usize>(),
            any::<u8>(),
            proptest::sample::select(ALPHABET),
        ),
        1..12,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn profile_reader_survives_random_bytes(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        exercise_profile(&data);
    }

    #[test]
    fn profile_reader_survives_csv_like_text(data in alphabet_text(800)) {
        exercise_profile(&data);
    }

    #[test]
    fn profile_reader_survives_edited_seeds(which in 0usize..64, edits in edits()) {
        let seeds = seed_bytes("profile_parser");
        let seed = &seeds[which % seeds.len()];
        exercise_profile(&mutate(seed, &edits));
    }

    #[test]
    fn master_curve_parser_survives_random_text(text in any::<String>()) {
        exercise_master_curve(&text);
    }

    #[test]
    fn master_curve_parser_survives_csv_like_text(data in alphabet_text(600)) {
        exercise_master_curve(&String::from_utf8_lossy(&data));
    }

    #[test]
    fn scene_reader_survives_random_text(text in any::<String>()) {
        exercise_scene(&text);
    }

    #[test]
    fn scene_reader_survives_edited_seeds(which in 0usize..64, edits in edits()) {
        let seeds = seed_bytes("scene_parser");
        let seed = &seeds[which % seeds.len()];
        if let Ok(text) = String::from_utf8(mutate(seed, &edits)) {
            exercise_scene(&text);
        }
    }

    #[test]
    fn master_curve_parser_survives_edited_seeds(which in 0usize..64, edits in edits()) {
        let seeds = seed_bytes("master_curve_parser");
        let seed = &seeds[which % seeds.len()];
        exercise_master_curve(&String::from_utf8_lossy(&mutate(seed, &edits)));
    }
}
