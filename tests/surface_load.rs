//! Loading profile files: formats, options, cleaning, and error messages for malformed input.

use std::io::Write;
use std::path::{Path, PathBuf};

use rfx::surface::{
    FileFormat, LengthUnit, LoadOptions, Periodic, PlateMode, Units, load_profile,
    load_profile_with_report, psd, read_profile, surface_report, write_psd_csv,
};

fn write(dir: &Path, name: &str, content: &[u8]) -> PathBuf {
    let p = dir.join(name);
    let mut f = std::fs::File::create(&p).unwrap();
    f.write_all(content).unwrap();
    p
}

/// The heights as read: taken as periodic (no end matching), no mean removed.
fn raw() -> LoadOptions {
    LoadOptions {
        detrend: Some(false),
        periodic: Periodic::Yes,
        ..LoadOptions::default()
    }
}

fn err_of(dir: &Path, name: &str, content: &[u8], opts: &LoadOptions) -> String {
    let p = write(dir, name, content);
    let e = load_profile(&p, opts).unwrap_err().to_string();
    assert!(e.contains(name), "message must name the file: {e}");
    e
}

#[test]
fn plain_csv_in_metres_loads_without_options() {
    let d = tempfile::tempdir().unwrap();
    let mut s = String::from("x,z\n");
    for i in 0..100 {
        s += &format!("{},{}\n", i as f64 * 1e-4, 1e-6 * (i as f64 * 0.3).sin());
    }
    let p = write(d.path(), "plain.csv", s.as_bytes());
    let (prof, rep) = load_profile_with_report(&p, &raw()).unwrap();
    assert_eq!(rep.format, FileFormat::Columns);
    assert_eq!(prof.points(), 100);
    assert!((prof.dx - 1e-4).abs() < 1e-15);
    assert!((prof.z[7] - 1e-6 * (7.0f64 * 0.3).sin()).abs() < 1e-18);
    assert_eq!(prof.dropouts, 0);
    assert!(
        rep.plates.is_none(),
        "no plate cut on plain files by default"
    );
    // Default options: 100 samples of sin(0.3 i) end 29.7 rad into the sine, far from joining
    // (end mismatch many steps): end-matched (the line through the ends removed) and the mean
    // removed.
    let (q, rep) = load_profile_with_report(&p, &LoadOptions::default()).unwrap();
    assert!(!rep.periodic && rep.end_mismatch > 3.0, "{rep:?}");
    let n = q.points();
    let mean = q.z.iter().sum::<f64>() / n as f64;
    assert!(mean.abs() < 1e-20, "mean {mean}");
    assert!((q.z[0] - q.z[n - 1]).abs() < 1e-20, "ends level");
    let raw_z = |i: usize| 1e-6 * (i as f64 * 0.3).sin();
    let b = (raw_z(n - 1) - raw_z(0)) / (n - 1) as f64;
    assert!((rep.removed_trend[1] - b / 1e-4).abs() < 1e-12 * b.abs().max(1e-9));
    for i in [0, 7, 50, 99] {
        let want = raw_z(i) - b * (i as f64 - 49.5) - rep.removed_trend[0];
        assert!(
            (q.z[i] - want).abs() < 1e-18,
            "z[{i}] {} want {want}",
            q.z[i]
        );
    }
}

#[test]
fn separators_units_and_header_forms() {
    let d = tempfile::tempdir().unwrap();
    let cases: [(&str, &str); 6] = [
        (
            "tab.txt",
            "x\tz\nmm\tum\n0\t1\n0.5\t2\n1.0\t3\n1.5\t4\n2.0\t5\n",
        ),
        ("semi.csv", "x;z\nmm;um\n0;1\n0,5;2\n1,0;3\n1,5;4\n2,0;5\n"),
        (
            "space.txt",
            "# comment\nx  z\n\n  0   1\n0.5 2\n1.0  3\r\n1.5 4\n2.0 5\n",
        ),
        (
            "names.csv",
            "x (mm),z (um)\n0,1\n0.5,2\n1.0,3\n1.5,4\n2.0,5\n",
        ),
        (
            "bom.csv",
            "\u{feff}x [mm],height [um]\r\n0,1\r\n0.5,2\r\n1.0,3\r\n1.5,4\r\n2.0,5\r\n",
        ),
        (
            "pct.csv",
            "% exported\nx,z\n0,1\n0.5,2\n1.0,3\n1.5,4\n2.0,5\n",
        ),
    ];
    for (name, text) in cases {
        let p = write(d.path(), name, text.as_bytes());
        let opts = if name == "space.txt" || name == "pct.csv" {
            LoadOptions {
                units: Some(Units {
                    x: LengthUnit::Mm,
                    z: LengthUnit::Um,
                }),
                ..raw()
            }
        } else {
            raw()
        };
        let (prof, rep) = load_profile_with_report(&p, &opts).unwrap();
        assert_eq!(prof.points(), 5, "{name}");
        assert!((prof.dx - 0.5e-3).abs() < 1e-15, "{name}: dx {}", prof.dx);
        assert!((prof.z[4] - 5e-6).abs() < 1e-18, "{name}: z {}", prof.z[4]);
        assert_eq!(rep.units.x, LengthUnit::Mm, "{name}");
    }
}

#[test]
fn depth_columns_and_invert_flip_the_sign() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "depth.csv",
        b"distance (mm),depth (mm)\n0,1\n1,2\n2,3\n3,4\n",
    );
    let (prof, rep) = load_profile_with_report(&p, &raw()).unwrap();
    assert!(rep.depth_column);
    assert_eq!(prof.z, vec![-1e-3, -2e-3, -3e-3, -4e-3]);
    let inv = LoadOptions {
        invert: true,
        ..raw()
    };
    assert_eq!(
        load_profile(&p, &inv).unwrap().z,
        vec![1e-3, 2e-3, 3e-3, 4e-3]
    );
}

#[test]
fn named_columns_or_columns_option_select_x_and_z() {
    let d = tempfile::tempdir().unwrap();
    let text = b"index,position,height\n1,0,5\n2,1,6\n3,2,7\n4,3,8\n";
    let p = write(d.path(), "three.csv", text);
    let prof = load_profile(&p, &raw()).unwrap();
    assert_eq!(prof.z, vec![5.0, 6.0, 7.0, 8.0]);
    assert_eq!(prof.dx, 1.0);
    let unnamed = b"1,0,5\n2,1,6\n3,2,7\n4,3,8\n";
    let e = err_of(d.path(), "unnamed.csv", unnamed, &raw());
    assert!(
        e.contains("line 1") && e.contains("wrong column count"),
        "{e}"
    );
    let p = write(d.path(), "unnamed2.csv", unnamed);
    let opts = LoadOptions {
        columns: Some([1, 2]),
        ..raw()
    };
    assert_eq!(load_profile(&p, &opts).unwrap().z, vec![5.0, 6.0, 7.0, 8.0]);
}

#[test]
fn dropouts_are_interpolated_and_counted() {
    let d = tempfile::tempdir().unwrap();
    let mut s = String::from("x,z\n");
    for i in 0..50 {
        let z = if (10..13).contains(&i) || i == 30 {
            "NaN".to_string()
        } else if i == 31 {
            String::new()
        } else {
            format!("{}", 2.0 * i as f64)
        };
        s += &format!("{},{z}\n", i as f64 * 1e-3);
    }
    // Leading and trailing missing values are trimmed, not counted.
    s = s.replacen("x,z\n0,0\n", "x,z\n0,nan\n", 1);
    let p = write(d.path(), "gaps.csv", s.as_bytes());
    // The record is 48 mm, so the default max gap is 2.4 mm; allow the 4 mm gap.
    let opts = LoadOptions {
        max_gap: Some(5e-3),
        ..raw()
    };
    let (prof, rep) = load_profile_with_report(&p, &opts).unwrap();
    assert_eq!(prof.dropouts, 5);
    assert_eq!(rep.trimmed_missing, 1);
    assert_eq!(prof.points(), 49);
    // Linear data: the interpolated values are exact.
    for (j, v) in prof.z.iter().enumerate() {
        assert!((v - 2.0 * (j + 1) as f64).abs() < 1e-12);
    }
    assert!((rep.longest_gap - 4e-3).abs() < 1e-12);
}

#[test]
fn long_gaps_and_mostly_missing_windows_are_refused() {
    let d = tempfile::tempdir().unwrap();
    // 1000 points of 0.1 mm: record 99.9 mm, default max gap min(10 mm, 5 mm) = 5 mm.
    let mut s = String::from("x,z\n");
    for i in 0..1000 {
        let z = if (400..470).contains(&i) {
            "NaN".into()
        } else {
            format!("{}", (i as f64 * 0.1).sin())
        };
        s += &format!("{},{z}\n", i as f64 * 1e-4);
    }
    let e = err_of(d.path(), "longgap.csv", s.as_bytes(), &raw());
    assert!(
        e.contains("line 402") && e.contains("max_gap") && e.contains("70 missing"),
        "{e}"
    );
    // Raising max_gap accepts it.
    let p = write(d.path(), "longgap2.csv", s.as_bytes());
    let opts = LoadOptions {
        max_gap: Some(0.01),
        ..raw()
    };
    assert_eq!(load_profile(&p, &opts).unwrap().dropouts, 70);
    // Mostly missing: every other point of 60 % of the record.
    let mut s = String::from("x,z\n");
    for i in 0..1000 {
        let z = if i % 5 < 3 && i > 0 && i < 999 {
            "NaN".into()
        } else {
            format!("{i}")
        };
        s += &format!("{},{z}\n", i as f64 * 1e-4);
    }
    let e = err_of(d.path(), "mostly.csv", s.as_bytes(), &raw());
    assert!(
        e.contains("line 2") && e.contains("missing") && e.contains("max_missing_fraction"),
        "{e}"
    );
}

#[test]
fn non_uniform_and_unsorted_data_are_resampled() {
    let d = tempfile::tempdir().unwrap();
    // x = i dx with every 7th point jittered by 0.3 dx, shuffled order; z linear in x.
    let dx = 1e-4;
    let mut rows: Vec<(f64, f64)> = (0..200)
        .map(|i| {
            let x = i as f64 * dx + if i % 7 == 3 { 0.3 * dx } else { 0.0 };
            (x, 3.0 * x)
        })
        .collect();
    rows.reverse();
    rows.swap(5, 100);
    let mut s = String::from("x,z\n");
    for (x, z) in &rows {
        s += &format!("{x},{z}\n");
    }
    let p = write(d.path(), "jitter.csv", s.as_bytes());
    let (prof, rep) = load_profile_with_report(&p, &raw()).unwrap();
    assert!(rep.sorted && rep.resampled);
    assert!((prof.dx - dx).abs() < 1e-12, "median step {}", prof.dx);
    for (j, v) in prof.z.iter().enumerate() {
        let x = prof.x0 + j as f64 * prof.dx;
        assert!(
            (v - 3.0 * x).abs() < 1e-12,
            "linear data survive resampling"
        );
    }
    // Duplicates in unsorted data are found after sorting, with both lines.
    let e = err_of(
        d.path(),
        "dupsort.csv",
        b"x,z\n3,1\n1,2\n2,3\n1,4\n5,5\n",
        &raw(),
    );
    assert!(
        e.contains("duplicate") && e.contains("line 5") && e.contains("line 3"),
        "{e}"
    );
}

#[test]
fn window_option_selects_the_stretch() {
    let d = tempfile::tempdir().unwrap();
    let mut s = String::new();
    for i in 0..1000 {
        s += &format!("{}\t{}\n", i as f64 * 1e-3, i as f64);
    }
    let p = write(d.path(), "win.txt", s.as_bytes());
    let opts = LoadOptions {
        window: Some([0.1, 0.25]),
        ..raw()
    };
    let (prof, rep) = load_profile_with_report(&p, &opts).unwrap();
    assert_eq!(prof.points(), 250);
    assert!((rep.x_range[0] - 0.1).abs() < 1e-12 && (prof.z[0] - 100.0).abs() < 1e-9);
    let bad = LoadOptions {
        window: Some([5.0, 0.1]),
        ..raw()
    };
    let e = load_profile(&p, &bad).unwrap_err().to_string();
    assert!(
        e.contains("win.txt") && e.contains("line") && e.contains("window"),
        "{e}"
    );
}

#[test]
fn malformed_inputs_name_file_and_line() {
    let d = tempfile::tempdir().unwrap();
    let o = raw();
    let e = err_of(d.path(), "empty.csv", b"", &o);
    assert!(e.contains("line 1") && e.contains("empty"), "{e}");
    let e = err_of(d.path(), "headeronly.csv", b"x,z\nmm,mm\n", &o);
    assert!(e.contains("line 2") && e.contains("no data"), "{e}");
    let e = err_of(d.path(), "one.csv", b"x,z\n0.1,0.2\n", &o);
    assert!(e.contains("line 2") && e.contains("one data point"), "{e}");
    let e = err_of(d.path(), "text.csv", b"x,z\n0,1\n1,2\n2,abc\n3,4\n", &o);
    assert!(
        e.contains("line 4") && e.contains("'abc'") && e.contains("column 2"),
        "{e}"
    );
    let e = err_of(d.path(), "textx.csv", b"x,z\n0,1\n1,2\nfoo,3\n3,4\n", &o);
    assert!(e.contains("line 4") && e.contains("'foo'"), "{e}");
    let e = err_of(
        d.path(),
        "junk.dat",
        b"x,z\n0,1\n\x00\x01\x02\xff\xfe binary\n",
        &o,
    );
    assert!(e.contains("line 3") && e.contains("binary"), "{e}");
    let e = err_of(
        d.path(),
        "png.csv",
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",
        &o,
    );
    assert!(e.contains("binary"), "{e}");
    let e = err_of(
        d.path(),
        "nan.csv",
        b"x,z\n0,NaN\n1,nan\n2,NA\n3,\n4,NaN\n",
        &o,
    );
    assert!(e.contains("line 2") && e.contains("all 5 heights"), "{e}");
    let e = err_of(d.path(), "cols.csv", b"x,z\n0,1\n1,2\n2,3,4\n3,4\n", &o);
    assert!(
        e.contains("line 4") && e.contains("wrong column count"),
        "{e}"
    );
    let e = err_of(d.path(), "onecol.csv", b"1\n2\n3\n4\n", &o);
    assert!(e.contains("line 1") && e.contains("column"), "{e}");
    let e = err_of(d.path(), "infx.csv", b"x,z\n0,1\n1,2\ninf,3\n3,4\n", &o);
    assert!(e.contains("line 4") && e.contains("non-finite x"), "{e}");
    let e = err_of(d.path(), "nanx.csv", b"x,z\n0,1\n1,2\nNaN,3\n3,4\n", &o);
    assert!(e.contains("line 4") && e.contains("x is missing"), "{e}");
    let e = err_of(d.path(), "infz.csv", b"x,z\n0,1\n1,2\n2,-inf\n3,4\n", &o);
    assert!(e.contains("line 4") && e.contains("infinite height"), "{e}");
    let e = err_of(d.path(), "dup.csv", b"x,z\n0,1\n1,2\n1,3\n3,4\n", &o);
    assert!(
        e.contains("line 4") && e.contains("duplicate") && e.contains("line 3"),
        "{e}"
    );
    // Missing file: the path and the OS reason.
    let missing = d.path().join("nowhere.csv");
    let e = load_profile(&missing, &o).unwrap_err().to_string();
    assert!(
        e.contains("nowhere.csv") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn captif_layout_is_detected_from_content() {
    // A CAPTIF-like file under a .txt name, small: no plates, so nothing is cut.
    let mut s = String::from(
        "Road Name\tTEST\t\r\nRef Station\t0\t\r\nStart Pos (m)\t0\t\r\n*****DATA*****\t\t\r\n\
         Data Point No:\tDistance (mm)\tDepth (mm)\r\n",
    );
    for i in 0..400 {
        let depth = if i == 200 {
            "NaN".to_string()
        } else {
            format!("{:.3}", (i as f64 * 0.2).sin())
        };
        s += &format!("{}.000\t{:.3}\t{depth}\r\n", i + 1, i as f64 * 0.0375);
    }
    let (p, rep) = read_profile(s.as_bytes(), "mem.txt", &raw()).unwrap();
    assert_eq!(rep.format, FileFormat::Captif);
    assert!(rep.depth_column && !rep.resampled);
    assert_eq!(p.dropouts, 1);
    assert!((p.dx - 37.5e-6).abs() < 1e-8, "x printed to 1 um: {}", p.dx);
    assert!(
        (p.z[10] + (10.0f64 * 0.2).sin() * 1e-3).abs() < 1e-6,
        "height = -depth in m"
    );
    let plates = rep.plates.unwrap();
    assert!(plates.start.is_none() && plates.end.is_none());
}

#[test]
fn load_options_deserialize_from_toml() {
    let o: LoadOptions = toml::from_str(
        "units = \"mm\"\ninvert = true\nwindow = [0.1, 0.2]\nplates = \"keep\"\nmax_gap = 0.004",
    )
    .unwrap();
    assert_eq!(o.units, Some(Units::both(LengthUnit::Mm)));
    assert!(o.invert && o.plates == PlateMode::Keep && o.detrend.is_none());
    assert_eq!(o.periodic, Periodic::Auto);
    let q: LoadOptions = toml::from_str("periodic = true\ndetrend = false").unwrap();
    assert_eq!((q.periodic, q.detrend), (Periodic::Yes, Some(false)));
    let q: LoadOptions = toml::from_str("periodic = \"auto\"").unwrap();
    assert_eq!(q.periodic, Periodic::Auto);
    let q: LoadOptions = toml::from_str("periodic = false").unwrap();
    assert_eq!(q.periodic, Periodic::No);
    let e = toml::from_str::<LoadOptions>("periodic = \"sometimes\"").unwrap_err();
    assert!(e.to_string().contains("auto"), "{e}");
    assert_eq!(o.window, Some([0.1, 0.2]));
    let o: LoadOptions = toml::from_str("units = [\"mm\", \"um\"]").unwrap();
    assert_eq!(o.units.unwrap().z, LengthUnit::Um);
    let o: LoadOptions = toml::from_str("units = { x = \"m\", z = \"nm\" }").unwrap();
    assert_eq!(o.units.unwrap().z, LengthUnit::Nm);
    assert!(toml::from_str::<LoadOptions>("units = \"furlong\"").is_err());
    let e = toml::from_str::<LoadOptions>("invret = true")
        .unwrap_err()
        .to_string();
    assert!(e.contains("invret"), "{e}");
}

#[test]
fn psd_csv_is_written_atomically_and_report_has_contract_keys() {
    let d = tempfile::tempdir().unwrap();
    let prof = rfx::surface::Profile::sinusoid(1e-6, 1e-3, 64);
    let s = psd(&prof);
    let path = d.path().join("psd.csv");
    write_psd_csv(&s, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("q_rad_per_m,wavelength_m,c1_m3"));
    assert_eq!(lines.count(), s.q.len());
    // Only the target file is left in the folder.
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    // A folder that does not exist: an error, no panic.
    assert!(write_psd_csv(&s, &d.path().join("no/such/dir/psd.csv")).is_err());
    let r = serde_json::to_value(surface_report(&prof, &[0.5e-3], None).unwrap()).unwrap();
    for k in [
        "points",
        "spacing",
        "length",
        "rq",
        "ra",
        "rz",
        "rms_slope",
        "rms_curvature",
        "dropouts",
        "shortest_wavelength",
        "scales",
    ] {
        assert!(r.get(k).is_some(), "missing key {k} in {r}");
    }
    assert_eq!(r["scales"].as_array().unwrap().len(), 2);
    assert!(r["scales"][0]["rq"].as_f64().unwrap() > 0.0);
}

#[test]
fn holes_in_the_abscissa_and_wild_spacing_are_refused() {
    let d = tempfile::tempdir().unwrap();
    // 0.1 mm steps with the rows between 30 mm and 42 mm absent.
    let mut s = String::from("x,z\n");
    for i in (0..1000).filter(|i| !(300..420).contains(i)) {
        s += &format!("{},{}\n", i as f64 * 1e-4, (i as f64 * 0.05).sin());
    }
    let e = err_of(d.path(), "hole.csv", s.as_bytes(), &raw());
    assert!(
        e.contains("line 301") && e.contains("no data between") && e.contains("max_gap"),
        "{e}"
    );
    // A cluster of tiny steps and one long one: resampling would explode the point count.
    let e = err_of(
        d.path(),
        "wild.csv",
        b"x,z\n0,1\n1e-12,2\n2e-12,3\n3e-12,4\n4e-12,5\n1e-8,6\n",
        &LoadOptions {
            max_gap: Some(1.0),
            ..raw()
        },
    );
    assert!(e.contains("too irregular"), "{e}");
}

#[test]
fn plate_detector_cuts_plates_and_ignores_spikes() {
    use rfx::surface::clean::{PLATE_BUFFER, detect_plates};
    // 2000 samples of 0.5 mm; texture +-1 mm; plates of 20 mm at +45 mm with drop-outs at both
    // ends; one tall spike at 10 % of the record.
    let n = 2000;
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.5e-3).collect();
    let texture = |i: usize| 1e-3 * ((i as f64 * 0.37).sin() + 0.5 * (i as f64 * 1.91).cos());
    let mut z: Vec<f64> = (0..n).map(texture).collect();
    for i in (10..50).chain(1940..1980) {
        z[i] = if i % 3 == 0 {
            f64::NAN
        } else {
            45e-3 + 1e-5 * i as f64
        };
    }
    z[200] = 60e-3;
    let cut = detect_plates(&x, &z);
    println!("synthetic plates cut at {cut:?}");
    assert!((cut.start.unwrap() - (x[49] + PLATE_BUFFER)).abs() < 1e-12);
    assert!((cut.end.unwrap() - (x[1940] - PLATE_BUFFER)).abs() < 1e-12);
    // No plates: nothing cut, even with the spike and a long run of drop-outs.
    let mut z: Vec<f64> = (0..n).map(texture).collect();
    z[200] = 60e-3;
    for v in &mut z[100..180] {
        *v = f64::NAN;
    }
    let cut = detect_plates(&x, &z);
    assert!(cut.start.is_none() && cut.end.is_none(), "{cut:?}");
    // Through the loader with plates = "cut" on a plain CSV.
    let mut text = String::from("x,z\n");
    let mut zz: Vec<f64> = (0..n).map(texture).collect();
    for i in (10..50).chain(1940..1980) {
        zz[i] = 45e-3;
    }
    for (xi, zi) in x.iter().zip(&zz) {
        text += &format!("{xi},{zi}\n");
    }
    let opts = LoadOptions {
        plates: PlateMode::Cut,
        ..raw()
    };
    let (p, rep) = read_profile(text.as_bytes(), "plates.csv", &opts).unwrap();
    assert!(rep.plates.unwrap().start.is_some());
    assert!(p.z.iter().all(|v| v.abs() < 2e-3), "no plate sample left");
}

#[test]
fn spike_filter_replaces_isolated_spikes_only() {
    use rfx::surface::clean::remove_spikes;
    let dx = 1e-4;
    let smooth: Vec<f64> = (0..500).map(|i| 1e-4 * (i as f64 * 0.05).sin()).collect();
    let mut z = smooth.clone();
    assert_eq!(
        remove_spikes(&mut z, dx, 3.0),
        0,
        "slopes of 0.05 are no spikes"
    );
    z[100] += 5e-3;
    z[300] -= 5e-3;
    assert_eq!(remove_spikes(&mut z, dx, 3.0), 2);
    let worst = z
        .iter()
        .zip(&smooth)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Replaced by the neighbours' mean: off the sinusoid by at most a (k dx)^2 / 2 = 1.25e-7.
    assert!(worst <= 1.25e-7 * (1.0 + 1e-9), "{worst}");
    // Through the loader.
    let mut text = String::from("x,z\n");
    for (i, v) in z.iter().enumerate() {
        let v = if i == 250 { v + 1e-2 } else { *v };
        text += &format!("{},{v}\n", i as f64 * dx);
    }
    let opts = LoadOptions {
        spike_slope: Some(3.0),
        ..raw()
    };
    let (_, rep) = read_profile(text.as_bytes(), "spiky.csv", &opts).unwrap();
    assert_eq!(rep.spikes, 1);
}
