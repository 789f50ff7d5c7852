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

/// `rfx run SCENE --out OUT --quiet` with `extra` arguments after them.
fn rfx_run(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    rfx(&args)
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
        let o = rfx_run(&p, &out, &[]);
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

/// A reader that closes the pipe early (`rfx surface FILE | head -1`) ends rfx quietly: exit 0,
/// no panic.
#[test]
fn closed_stdout_ends_quietly() {
    let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_surfaces/fine_asphalt.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rfx"))
        .arg("surface")
        .arg(&profile)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start rfx");
    // close the read end before rfx writes its report
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("rfx ends");
    let err = stderr(&out);
    assert!(!err.contains("panicked"), "no panic: {err}");
    assert_eq!(out.status.code(), Some(0), "stderr: {err}");
}

/// A sliding report at `fraction` of its run's planned steps, whose earliest end is at
/// `least_fraction`.
fn sliding_report(fraction: f64, least_fraction: f64) -> rfx::solver::Progress {
    rfx::solver::Progress {
        phase: rfx::solver::Phase::Sliding,
        step: 3,
        fraction,
        least_fraction,
        time: 0.0,
        sliding_distance: 0.0,
        mu: 0.0,
        area: 0.0,
        run: 1,
        pressure: 1.0,
        finished: false,
        repeated_at: None,
    }
}

/// Progress lines name the scale as the chain numbers it (1 = finest, the scene's count at
/// most): a two-scale scene's coarsest scale is "scale 2" (it was printed as "scale 3").
#[test]
fn progress_names_the_scene_scale() {
    let p = sliding_report(0.25, 1.0);
    let line = rfx::sweep::progress_line(1.0, 1e-2, 2, &p, None);
    assert!(line.contains("scale 2: sliding 25 %"), "{line}");
    assert!(!line.contains("earliest end"), "{line}");
    // a repetition of the energy-gap refinement is named as one
    let repeated = rfx::solver::Progress {
        repeated_at: Some(32),
        ..p
    };
    let line = rfx::sweep::progress_line(1.0, 1e-2, 2, &repeated, None);
    assert!(
        line.contains("scale 2, repeated at 32 steps per wavelength (energy gap): sliding 25 %"),
        "{line}"
    );
}

/// A progress line says how far away a run's earliest end is at its recent pace (a crawling
/// run is seen as one): 5 % of the planned steps in 100 s, its earliest end at 65 %, so 1000 s
/// on; nothing for a run that ends within a minute, before any progress, or past its earliest
/// end.
#[test]
fn progress_projects_the_earliest_end() {
    let p = |fraction: f64| sliding_report(fraction, 0.65);
    let end = rfx::sweep::earliest_end(10.0, 0.1, 110.0, &p(0.15)).expect("a projection");
    assert!((end - 1000.0).abs() < 1e-9, "{end}");
    let line = rfx::sweep::progress_line(110.0, 1e-2, 2, &p(0.15), Some(end));
    assert!(
        line.ends_with("sliding 15 % (at this pace its earliest end is 17 min away)"),
        "{line}"
    );
    let line = rfx::sweep::progress_line(110.0, 1e-2, 2, &p(0.15), Some(4.0 * 3600.0));
    assert!(line.ends_with("earliest end is 4.0 h away)"), "{line}");
    // fast, no progress yet, past the earliest end
    assert_eq!(rfx::sweep::earliest_end(10.0, 0.1, 11.0, &p(0.6)), None);
    assert_eq!(rfx::sweep::earliest_end(10.0, 0.1, 110.0, &p(0.1)), None);
    assert_eq!(rfx::sweep::earliest_end(10.0, 0.1, 110.0, &p(0.7)), None);
}

/// A time-stepped run that does not converge (an SLS sinusoid at 4 elements and 4 steps per
/// wavelength, 2 sliding periods: `mu_hys` 1.5e-5 against `mu_energy` 6.9e-3) is written with its
/// diagnostics, and `rfx run` exits 1 after writing every result.
#[test]
fn not_converged_run_is_written_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "coarse.toml",
        b"[surface]\nkind = \"sinusoid\"\namplitude = 1.0e-5\nwavelength = 1.0e-3\n\
          [material]\nshear_modulus = 1.0e6\nbulk_modulus = 2.0e9\n\
          branches = [ { shear_modulus = 9.0e6, relaxation_time = 1.0e-3 } ]\n\
          [conditions]\npressure = 2.0e4\nvelocities = [0.16]\ntemperature = 20.0\nwet = true\n\
          [numerics]\nelements_per_wavelength = 4\nsteps_per_wavelength = 4\nsliding_periods = 2\n",
    );
    let out = dir.path().join("out");
    let o = rfx_run(&scene, &out, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(err.contains("not converged"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let d = &summary["results"][0]["diagnostics"];
    assert_eq!(d["status"], "not_converged", "{d}");
    assert!(d["energy_gap"].as_f64().unwrap() > 1.0, "{d}");
    assert!(d["periodic_error"].as_f64().is_some(), "{d}");
    assert!(
        d["table_error"].is_null() && d["whole_band"].is_null(),
        "{d}"
    );
    assert!(d["coupling_error"].is_null() && d["discretisation_error"].is_null());
    assert!(!d["warnings"].as_array().unwrap().is_empty());
    let csv = std::fs::read_to_string(out.join("mu_v.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in rfx::sweep::MU_V_COLUMNS
        .iter()
        .chain(rfx::sweep::DIAGNOSTICS_COLUMNS.iter())
    {
        assert!(header.contains(col), "mu_v.csv lacks {col}: {header:?}");
    }
    let row = lines.next().unwrap();
    assert!(row.contains(",not_converged,"), "{row}");
    // rfx merge keeps the diagnostics
    let merged = dir.path().join("merged");
    let m = rfx(&[
        "merge",
        out.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "merge: {}", stderr(&m));
    let merged_csv = std::fs::read_to_string(merged.join("mu_v.csv")).unwrap();
    // the same cells (numbers to the last digits of a JSON round trip)
    let cells = |text: &str| -> Vec<Vec<String>> {
        csv::Reader::from_reader(text.as_bytes())
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect()
    };
    let (a, b) = (cells(&csv), cells(&merged_csv));
    assert_eq!(a.len(), b.len());
    for (x, y) in a[0].iter().zip(&b[0]) {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(u), Ok(v)) => assert!((u - v).abs() <= 1e-14 * u.abs(), "{u} against {v}"),
            _ => assert_eq!(x, y),
        }
    }
    let ms: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("summary.json")).unwrap())
            .unwrap();
    let md = &ms["results"][0]["diagnostics"];
    assert_eq!(md["status"], d["status"]);
    assert_eq!(md["warnings"], d["warnings"]);
}

/// A velocity point whose solve fails does not take the others with it: on a steep sinusoid at
/// 20 MPa the finite-strain block cannot follow the road at 1e-8 m/s (soft, relaxed) and slides
/// at 1 m/s (glassy; a coarse run, whose diagnostics decide its shard's exit code). `rfx run` writes the converged point, lists the failed one under
/// `failures` with its message, and exits 1 naming it; `rfx merge` of its two shards keeps both.
#[test]
fn failed_point_keeps_the_others_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "steep.toml",
        b"[surface]\nkind = \"sinusoid\"\namplitude = 3.0e-5\nwavelength = 1.0e-4\n\
          [material]\npreset = \"filled_sbr\"\n\
          [conditions]\npressure = 2.0e7\nvelocities = [1.0e-8, 1.0]\ntemperature = 20.0\n\
          wet = true\n\
          [numerics]\nelements_per_wavelength = 16\nsteps_per_wavelength = 16\n",
    );
    let out = dir.path().join("out");
    let o = rfx_run(&scene, &out, &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(
        err.contains("1 of 2 velocity point(s) failed") && err.contains("cannot follow the road"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let results = summary["results"].as_array().unwrap();
    assert_eq!(results.len(), 1, "{summary}");
    assert_eq!(results[0]["index"], 1);
    assert!(results[0]["mu_hys"].as_f64().unwrap() > 0.0);
    let failures = summary["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{summary}");
    assert_eq!(failures[0]["index"], 0);
    assert_eq!(failures[0]["velocity"].as_f64(), Some(1.0e-8));
    assert!(
        failures[0]["reason"]
            .as_str()
            .unwrap()
            .contains("cannot follow the road"),
        "{summary}"
    );
    let csv = std::fs::read_to_string(out.join("mu_v.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        2,
        "header and the converged point: {csv}"
    );
    // the shards: the failed point is part of its shard, so the merge is complete
    let (s0, s1) = (dir.path().join("s0"), dir.path().join("s1"));
    let mut codes = [
        rfx_run(&scene, &s0, &["--shard", "1/2"]).status.code(),
        rfx_run(&scene, &s1, &["--shard", "2/2"]).status.code(),
    ];
    codes.sort();
    // the other shard exits as its point's status says (1 where it is not_converged: this
    // coarse glassy run's energy gap is large and its status depends on the solver's path)
    let other = if results[0]["diagnostics"]["status"] == "not_converged" {
        1
    } else {
        0
    };
    let mut expected = [Some(1), Some(other)];
    expected.sort();
    assert_eq!(
        codes, expected,
        "the shard of the failed point exits 1, the other as its status says"
    );
    let merged = dir.path().join("merged");
    let m = rfx(&[
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "merge: {}", stderr(&m));
    let merged: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(merged["results"].as_array().unwrap().len(), 1);
    assert_eq!(merged["failures"], summary["failures"]);
}
