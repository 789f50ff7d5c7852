//! The command line's outside contract: exit status 2 and a one-line message naming the file
//! (and line or key) for every kind of bad input; never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rfx(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rfx"))
        .args(args)
        .output()
        .expect("run rfx")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn assert_bad_input(o: &Output, must_contain: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "exit status 2 expected, stderr: {err}"
    );
    assert!(!err.contains("panicked"), "no panic: {err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    for s in must_contain {
        assert!(err.contains(s), "stderr should contain `{s}`: {err}");
    }
}

#[test]
fn malformed_profiles_exit_2_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        ("empty.csv", b"".to_vec(), vec!["empty.csv"]),
        ("one.csv", b"x,z\n0.0,1e-6\n".to_vec(), vec!["one.csv"]),
        (
            "text.csv",
            b"x,z\n0.0,1e-6\n1e-5,abc\n2e-5,3e-6\n".to_vec(),
            vec!["text.csv", "line 3"],
        ),
        (
            "junk.csv",
            (0u8..=255).cycle().take(4000).collect(),
            vec!["junk.csv"],
        ),
        (
            "nan.csv",
            b"x,z\n0,NaN\n1e-5,NaN\n2e-5,NaN\n3e-5,NaN\n".to_vec(),
            vec!["nan.csv"],
        ),
        (
            "cols.csv",
            b"x,z\n0,1e-6\n1e-5,2e-6,3\n2e-5,3e-6\n".to_vec(),
            vec!["cols.csv", "line 3"],
        ),
    ];
    for (name, bytes, needles) in cases {
        let p = write(dir.path(), name, &bytes);
        let o = rfx(&["surface", p.to_str().unwrap()]);
        assert_bad_input(&o, &needles);
    }
    let o = rfx(&["surface", dir.path().join("missing.csv").to_str().unwrap()]);
    assert_bad_input(&o, &["missing.csv"]);
}

#[test]
fn surface_json_of_a_sinusoid() {
    let dir = tempfile::tempdir().unwrap();
    let n = 1000;
    let a = 2e-6;
    let lambda = 1e-4;
    let dx = 1e-6;
    let mut text = String::from("x,z\n");
    for i in 0..n {
        let x = i as f64 * dx;
        text += &format!(
            "{x:e},{:e}\n",
            a * (2.0 * std::f64::consts::PI * x / lambda).cos()
        );
    }
    let p = write(dir.path(), "sine.csv", text.as_bytes());
    let psd = dir.path().join("psd.csv");
    let o = rfx(&[
        "surface",
        p.to_str().unwrap(),
        "--cutoff",
        "5e-5",
        "--psd",
        psd.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(v["points"].as_u64(), Some(n as u64));
    assert!((v["spacing"].as_f64().unwrap() - dx).abs() < 1e-12);
    let rq = v["rq"].as_f64().unwrap();
    assert!(
        (rq - a / 2f64.sqrt()).abs() < 1e-3 * a,
        "Rq = a/sqrt(2): {rq}"
    );
    for key in ["ra", "rz", "rms_slope", "dropouts", "length"] {
        assert!(v.get(key).is_some(), "key {key} in {v}");
    }
    assert!(psd.exists());
}

#[test]
fn malformed_scenes_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let good = "[surface]\nkind = \"sinusoid\"\namplitude = 1e-6\nwavelength = 1e-3\n\n[material]\npreset = \"filled_sbr\"\n\n[conditions]\npressure = 1e5\nvelocities = [1e-3]\ntemperature = 20.0\nwet = true\n";
    let cases = [
        (good.replace("amplitude", "amplitde"), "amplitde"),
        (
            good.replace("pressure = 1e5", "pressure = 0.0"),
            "conditions.pressure",
        ),
        (good.replace("[conditions]", "[conditons]"), "conditons"),
        ("this is not toml = = =".to_string(), "line 1"),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("scene{i}.toml"), text.as_bytes());
        let out = dir.path().join(format!("out{i}"));
        let o = rfx(&[
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_bad_input(&o, &[&format!("scene{i}.toml"), key]);
        assert!(!out.join("summary.json").exists());
    }
    let o = rfx(&[
        "run",
        "/no/such/scene.toml",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_bad_input(&o, &["/no/such/scene.toml"]);
}
