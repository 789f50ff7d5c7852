//! Scene files: valid scenes load, and every kind of bad scene is refused with the key named.

use std::path::Path;

use rfx::scene::{Scene, SceneError, SurfaceSpec};

const GOOD: &str = r#"
[surface]
kind = "sinusoid"
amplitude = 5.0e-6
wavelength = 1.0e-3

[material]
preset = "filled_sbr"

[conditions]
pressure = 2.0e5
velocities = [1.0e-4, 1.0e-3, 1.0e-2]
temperature = 20.0
"#;

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml(text, Path::new("test_scene.toml"))
}

fn error_of(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("scene should have been refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn contract_example_scene_loads() {
    let s = parse(GOOD).expect("valid scene");
    assert_eq!(s.conditions.velocities.len(), 3);
    assert!(matches!(&s.surface, SurfaceSpec::Sinusoid { terms } if terms.len() == 1));
    assert!(
        (s.profile.len() - 1.0e-3).abs() < 1e-15,
        "a sinusoid's window is one wavelength"
    );
    assert!(
        s.adhesion.is_some(),
        "dry scene takes the preset's adhesion law"
    );
    assert_eq!(s.material.name, "filled_sbr");
}

#[test]
fn wet_scene_has_no_adhesion() {
    let s = parse(&GOOD.replace("temperature = 20.0", "temperature = 20.0\nwet = true")).unwrap();
    assert!(s.adhesion.is_none());
}

#[test]
fn adhesion_table_overrides_key_by_key() {
    let s = parse(&format!("{GOOD}\n[adhesion]\ntau0 = 1.0e6\n")).unwrap();
    let law = s.adhesion.unwrap();
    assert_eq!(law.tau0, 1.0e6);
    let preset = rfx::material::preset("filled_sbr")
        .unwrap()
        .adhesion
        .unwrap();
    assert_eq!(law.v0, preset.v0);
}

#[test]
fn saved_scene_reads_back_the_same() {
    let s = parse(GOOD).unwrap();
    let again = parse(&s.file.to_toml()).unwrap();
    assert_eq!(s.file, again.file);
}

#[test]
fn bad_scenes_name_the_key() {
    let cases: Vec<(String, &str)> = vec![
        (GOOD.replace("amplitude", "amplitud"), "amplitud"),
        (GOOD.replace("pressure = 2.0e5", "pressure = -1.0"), "conditions.pressure"),
        (GOOD.replace("pressure = 2.0e5", "pressure = \"high\""), "pressure"),
        (GOOD.replace("[1.0e-4, 1.0e-3, 1.0e-2]", "[]"), "conditions.velocities"),
        (GOOD.replace("[1.0e-4, 1.0e-3, 1.0e-2]", "[1.0e-4, -1.0]"), "conditions.velocities[1]"),
        (GOOD.replace("temperature = 20.0", "temperature = -90.0"), "conditions.temperature"),
        (GOOD.replace("filled_sbr", "unobtainium"), "material.preset"),
        (GOOD.replace("wavelength = 1.0e-3", ""), "surface.wavelength"),
        (GOOD.replace("kind = \"sinusoid\"", "kind = \"sinusoid\"\npath = \"x.csv\""), "surface.path"),
        (GOOD.replace("kind = \"sinusoid\"", "kind = \"fractal\""), "kind"),
        (GOOD.replace("[conditions]", "[conditions]\nspeed = 3.0"), "speed"),
        (
            GOOD.replace("preset = \"filled_sbr\"", "shear_modulus = 1.0e6\nbulk_modulus = 2.0e9"),
            "adhesion",
        ),
        (
            GOOD.replace(
                "preset = \"filled_sbr\"",
                "shear_modulus = 1.0e6\nbulk_modulus = 2.0e9\nbranches = [{ shear_modulus = 1.0e6, relaxation_time = -1.0 }]",
            ),
            "material.branches[0].relaxation_time",
        ),
        (format!("{GOOD}\n[scales]\ncutoffs = [1.0e-4, 2.0e-4]\n"), "scales.cutoffs[1]"),
        (format!("{GOOD}\n[numerics]\nmodel = \"magic\"\n"), "model"),
        (GOOD.replace("[material]\npreset = \"filled_sbr\"\n", ""), "material"),
        (
            GOOD.replace("kind = \"sinusoid\"\namplitude = 5.0e-6\nwavelength = 1.0e-3", "kind = \"file\"\npath = \"no_such_profile.csv\""),
            "no_such_profile.csv",
        ),
    ];
    for (text, key) in cases {
        let msg = error_of(&text);
        assert!(
            msg.contains("test_scene.toml"),
            "message must name the file: {msg}"
        );
        assert!(msg.contains(key), "message must name `{key}`: {msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
    }
}

/// A run of missing heights longer than the loader bridges is refused with its lines, and the
/// remedy names the scene key; `surface.max_gap` then accepts it (and refuses a bad value).
#[test]
fn surface_max_gap_is_a_scene_key() {
    let dir = std::env::temp_dir().join(format!("rfx_scene_max_gap_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 200 samples 10 um apart (2 mm), heights missing at samples 100..=111: a gap of 0.13 mm
    // between valid neighbours, longer than the default (5 % of the 2 mm record, 0.1 mm)
    let mut csv = String::from("x,z\n");
    for i in 0..200 {
        let x = i as f64 * 1e-5;
        let z = if (100..=111).contains(&i) {
            "NaN".to_string()
        } else {
            format!(
                "{:.6e}",
                2e-5 * (2.0 * std::f64::consts::PI * x / 5e-4).sin()
            )
        };
        csv.push_str(&format!("{x:.6e},{z}\n"));
    }
    std::fs::write(dir.join("gap.csv"), csv).unwrap();
    let scene = |extra: &str| {
        GOOD.replace(
            "kind = \"sinusoid\"\namplitude = 5.0e-6\nwavelength = 1.0e-3",
            &format!("kind = \"file\"\npath = \"gap.csv\"\n{extra}"),
        )
    };
    let path = dir.join("scene.toml");
    let msg = Scene::from_toml(&scene(""), &path).unwrap_err().to_string();
    assert!(
        msg.contains("12 missing heights in a row") && msg.contains("surface.max_gap"),
        "the refusal names the gap and the scene key: {msg}"
    );
    let s = Scene::from_toml(&scene("max_gap = 2.0e-4"), &path).expect("bridged");
    assert!(s.profile.z.iter().all(|z| z.is_finite()));
    let msg = Scene::from_toml(&scene("max_gap = -1.0"), &path)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("surface.max_gap"), "{msg}");
    // a key of file profiles only
    let msg = error_of(&GOOD.replace(
        "wavelength = 1.0e-3",
        "wavelength = 1.0e-3\nmax_gap = 1.0e-3",
    ));
    assert!(msg.contains("surface.max_gap"), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}
