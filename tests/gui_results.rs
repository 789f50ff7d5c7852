//! The explorer's results as a user reads them, driven through the real UI: status marks and
//! error budgets per point, the whole-band curve, the stale mark and the run status, exports
//! that hold what is on the screen (labels, scale, velocity, pressure, the dissipation field,
//! mode 0644), the path field where no dialog opens, and the input panels' messages.
#![cfg(feature = "gui")]

mod gui_common;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Duration;

use eframe::egui;
use egui_kittest::kittest::Queryable;
use gui_common::{
    app, budget, harness, run_to_end, small_scene, step_until, synthetic_block, synthetic_point,
};
use rfx::app::files::{FileTarget, Picker};
use rfx::app::worker::WorkerMsg;
use rfx::app::{RfxApp, RunStatus, Tab};
use rfx::results::Status;

/// Replace the text of the field labelled `label` by `text`, as a user does (select all, type).
fn set_text(h: &mut egui_kittest::Harness<'_, RfxApp>, label: &str, text: &str) {
    h.get_by_label(label).click();
    h.run_steps(1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.get_by_label(label).type_text(text);
    h.run_steps(3);
}

/// Three points with the three statuses, fed as the worker sends them.
fn with_three_statuses(app: &mut RfxApp) {
    let (doc, origin) = rfx::app::teaching::sinusoid_scene();
    app.set_doc(doc, origin);
    let scene = app.scene.clone().expect("valid");
    app.results
        .begin(&scene, Some("synthetic".into()), app.doc.to_toml());
    for (i, (v, s)) in [
        (1e-3, Status::Ok),
        (1e-2, Status::Warning),
        (1e-1, Status::NotConverged),
    ]
    .into_iter()
    .enumerate()
    {
        let p = synthetic_point(i, v, 0.02 * (i + 1) as f64, 0.0, budget(s));
        let fields = (i == 0).then(|| Box::new(synthetic_block(64, 8, 1e-3)));
        app.results.receive(WorkerMsg::PointDone {
            result: Box::new(p),
            fields,
            whole_band: None,
        });
    }
    app.results.finish(true);
}

#[test]
fn every_point_carries_its_status_and_error_budget_and_the_whole_band_is_drawn() {
    let mut a = app();
    with_three_statuses(&mut a);
    let mut h = harness(a);
    h.run_steps(3);
    let app = h.state();
    let curves = app.results.friction_curves();
    let hys = curves
        .iter()
        .find(|c| c.label == "μ_hys")
        .expect("μ_hys curve");
    let statuses: Vec<Option<Status>> = hys.points.iter().map(|p| p.status).collect();
    assert_eq!(
        statuses,
        [
            Some(Status::Ok),
            Some(Status::Warning),
            Some(Status::NotConverged)
        ]
    );
    // the hover text of each point is its error budget and warnings
    let hover = |k: usize| hys.points[k].hover.clone().unwrap();
    assert!(hover(0).contains("status: ok") && hover(0).contains("energy gap 0.4 %"));
    assert!(
        hover(1).contains("coupling error 13 % exceeds"),
        "{}",
        hover(1)
    );
    assert!(hover(2).contains("NOT CONVERGED") && hover(2).contains("contact residual 3e-2"));
    // the whole band of the warning point, labelled
    let whole = curves
        .iter()
        .find(|c| c.label == "whole band μ_hys (one solve)")
        .expect("whole-band curve");
    assert_eq!(whole.points.len(), 1);
    assert_eq!(whole.points[0].y, 0.05);
    // the summary is on screen
    h.get_by_label_contains("Error budget: 1 ok, 1 warning, 1 not converged");
    // and in the export of the plot and of the results
    let tables = h.state().tables();
    let plot = tables.iter().find(|t| t.name == "mu_v_plot").unwrap();
    let csv = plot.to_csv();
    assert!(csv.contains("whole band μ_hys (one solve)"), "{csv}");
    assert!(csv.contains("not_converged"));
    let mu = tables.iter().find(|t| t.name == "mu_v").unwrap().to_csv();
    assert!(mu.contains("coupling error 13 % exceeds"), "{mu}");
}

#[test]
fn an_edit_marks_the_plots_stale_until_the_next_run_and_the_status_is_the_current_run() {
    let mut a = app();
    a.set_doc(small_scene(), PathBuf::from("test.toml"));
    let mut h = harness(a);
    h.run_steps(2);
    h.get_by_label("not run yet");
    run_to_end(&mut h);
    assert!(matches!(
        h.state().status,
        RunStatus::Finished { points: 2, .. }
    ));
    assert!(
        h.query_all_by_label_contains("finished: 2 point(s)")
            .count()
            >= 1
    );
    assert!(!h.state().results.stale);
    // an edit: the results are of the previous scene
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    set_text(&mut h, "Nominal pressure p0", "5000");
    assert_eq!(h.state().doc.conditions.pressure, 5e6);
    assert!(h.state().results.stale, "edited after the run");
    h.get_by_label("stale: scene edited, Run to update");
    // typed back to what was run: no longer stale
    set_text(&mut h, "Nominal pressure p0", "500");
    assert!(!h.state().results.stale);
    set_text(&mut h, "Nominal pressure p0", "400");
    assert!(h.state().results.stale);
    // a new run: the status says it runs (not the last "finished"), then finishes fresh
    h.get_by_label("Run").click();
    h.run_steps(1);
    {
        let app = h.state();
        assert!(!app.results.stale);
        assert!(app.is_running() || matches!(app.status, RunStatus::Finished { .. }));
        assert!(
            app.notices
                .iter()
                .any(|n| n.text.starts_with("run started"))
        );
    }
    assert!(step_until(&mut h, Duration::from_secs(120), |a| !a.is_running()));
}

#[test]
fn the_status_line_names_the_running_steady_solve_by_its_offsets() {
    // the default scene: two scales, five velocities, a few seconds
    let mut h = harness(app());
    h.run_steps(1);
    h.get_by_label("Run").click();
    h.step();
    assert!(h.state().is_running());
    let mut seen = None;
    let t0 = std::time::Instant::now();
    while h.state().is_running() && t0.elapsed() < Duration::from_secs(60) {
        h.step();
        if let Some(a) = h.state().results.activity() {
            seen = Some(a);
        }
    }
    let seen = seen.expect("an activity while running");
    assert!(seen.contains("steady state, offset"), "{seen}");
    assert!(!seen.contains("sliding"), "{seen}");
}

#[test]
fn a_bundled_sample_keeps_the_window_or_says_why_not() {
    let mut h = harness(app());
    h.run_steps(2);
    assert_eq!(h.state().doc.surface.window, Some(vec![0.0, 0.02]));
    h.get_by_label("Sample").click();
    h.run_steps(2);
    h.get_by_label("coarse_chip_seal.csv").click();
    h.run_steps(3);
    let app = h.state();
    assert!(
        app.doc
            .surface
            .path
            .as_deref()
            .unwrap()
            .ends_with("coarse_chip_seal.csv")
    );
    assert_eq!(
        app.doc.surface.window,
        Some(vec![0.0, 0.02]),
        "the window is kept"
    );
    assert!(app.surface.use_window);
    assert!(
        app.notices
            .iter()
            .any(|n| n.text.contains("kept the window 0–20 mm")),
        "{:?}",
        app.notices
    );
    let scene = app.scene.as_ref().expect("valid");
    assert!((scene.profile.len() - 0.02).abs() < 1e-4);
}

#[test]
fn without_a_file_dialog_the_path_field_opens_in_the_home_folder_and_writes_0644() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = RfxApp::new(Picker::PathField);
    a.set_doc(small_scene(), PathBuf::from("test.toml"));
    let mut h = harness(a);
    h.run_steps(1);
    run_to_end(&mut h);
    h.get_by_label("CSV mu_v").click();
    h.run_steps(2);
    {
        let app = h.state();
        let p = app.files.prompt.as_ref().expect("the path field is shown");
        assert_eq!(p.target, FileTarget::ExportPlot("mu_v"));
        assert_eq!(
            PathBuf::from(&p.text),
            rfx::app::files::home_dir().join("mu_v.csv")
        );
        assert!(app.last_error().unwrap().contains("type the path"));
    }
    h.get_by_label_contains("type the path");
    let out = dir.path().join("mine.csv");
    h.state_mut().files.prompt.as_mut().unwrap().text = out.to_string_lossy().into_owned();
    h.run_steps(1);
    h.get_by_label("OK").click();
    h.run_steps(3);
    let text = std::fs::read_to_string(&out).expect("written through the path field");
    assert!(text.starts_with("velocity_m_per_s,pressure_pa,mu_hys"));
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o644);
    }
}

#[test]
fn exports_hold_every_curve_with_its_label_and_the_fields_say_what_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all");
    let mut a = RfxApp::new(Picker::Scripted(VecDeque::from([all.clone()])));
    // two runs: the first becomes a labelled comparison
    let mut doc = small_scene();
    a.set_doc(doc.clone(), PathBuf::from("test.toml"));
    let mut h = harness(a);
    h.run_steps(1);
    run_to_end(&mut h);
    doc.conditions.wet = true;
    h.state_mut().set_doc(doc, PathBuf::from("test.toml"));
    h.state_mut().run_label = Some("wet run".into());
    h.run_steps(1);
    run_to_end(&mut h);
    h.get_by_label("File").click();
    h.run_steps(2);
    h.get_by_label("Export all…").click();
    h.run_steps(3);
    let read =
        |f: &str| std::fs::read_to_string(all.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    // the friction plot: every curve with its label, the earlier run's too, and the theory
    let plot = read("mu_v_plot.csv");
    for label in [
        "sinusoid · filled_sbr · dry: μ_hys",
        "sinusoid · filled_sbr · dry: μ_total",
        "wet run: μ_hys",
        "wet run: Persson 1D μ_hys",
        "sinusoid · filled_sbr · dry: exact μ_hys (full contact)",
    ] {
        assert!(plot.contains(label), "{label} missing from\n{plot}");
    }
    // the comparison keeps its label and is not the current run again
    let cmp = read("comparison.csv");
    assert!(cmp.starts_with("run,velocity_m_per_s"));
    assert!(cmp.contains("sinusoid · filled_sbr · dry"));
    assert!(
        !cmp.contains("wet run"),
        "the current run is in mu_v.csv only"
    );
    // pressure and dissipation say which point and scale they are
    let p = read("pressure.csv");
    assert!(p.starts_with("velocity_m_per_s,scale,nominal_pressure_pa,x_m,pressure_pa"));
    let second: Vec<&str> = p.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(second[0], "0.01");
    assert_eq!(second[1], "1");
    assert_eq!(second[2], "500000");
    let d = read("dissipation.csv");
    assert!(d.starts_with("velocity_m_per_s,scale,nominal_pressure_pa,column,row,x_m,y_m"));
    assert!(d.lines().count() > 100);
    // every file readable by all, no staging folder left behind
    for e in std::fs::read_dir(&all).unwrap() {
        let e = e.unwrap();
        assert!(
            !e.file_name().to_string_lossy().starts_with('.'),
            "{:?}",
            e.file_name()
        );
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = e.metadata().unwrap().permissions().mode() & 0o777;
            assert_eq!(mode & 0o044, 0o044, "{:?} mode {mode:o}", e.file_name());
        }
    }
}

#[test]
fn a_custom_compound_keeps_a_dry_scene_valid_and_shows_whole_exponents() {
    let mut h = harness(app());
    h.state_mut().tab = Tab::Material;
    h.run_steps(2);
    h.get_by_label("Compound").click();
    h.run_steps(2);
    h.get_by_label("custom (Prony table)").click();
    h.run_steps(3);
    let app = h.state();
    assert!(app.doc.material.preset.is_none());
    assert!(!app.doc.conditions.wet);
    assert!(app.scene.is_ok(), "{:?}", app.scene.as_ref().err());
    assert!(
        app.doc.adhesion.is_some(),
        "the compound's law kept as an override"
    );
    assert!(app.material.override_adhesion);
    // the relaxation times carry their exponent, and the field is wide enough for it
    let tau = &app.material.rows[0].tau;
    assert!(tau.text.contains('e'), "{}", tau.text);
    assert!(tau.width >= 140.0);
}

#[test]
fn an_invalid_scene_names_the_widgets_not_the_toml_keys() {
    let mut h = harness(app());
    h.state_mut().tab = Tab::Material;
    h.run_steps(2);
    h.get_by_label("Compound").click();
    h.run_steps(2);
    h.get_by_label("custom (Prony table)").click();
    h.run_steps(2);
    assert!(h.state().material.override_adhesion);
    h.get_by_label("Override the compound's adhesion law")
        .scroll_to_me();
    h.run_steps(3);
    h.get_by_label("Override the compound's adhesion law")
        .click();
    h.run_steps(3);
    let app = h.state();
    assert!(!app.material.override_adhesion);
    assert!(app.doc.adhesion.is_none());
    assert!(app.scene.is_err(), "{:?}", app.doc.to_toml());
    let hint = rfx::app::widget_hint(app.scene.as_ref().unwrap_err()).expect("a hint");
    assert!(hint.contains("Wet road (no adhesion)"), "{hint}");
    h.get_by_label_contains("scene invalid: this dry scene needs an adhesion law");
    h.get_by_label_contains("a custom compound has no adhesion law");
}

#[test]
fn a_velocity_range_upside_down_says_so_and_keeps_the_velocities() {
    let mut h = harness(app());
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    let before = h.state().doc.conditions.velocities.clone();
    // a lowest velocity of 10 m/s, above the highest (1 m/s)
    set_text(&mut h, "Lowest velocity", "10");
    let app = h.state();
    assert_eq!(app.doc.conditions.velocities, before);
    let e = app.first_field_error().expect("an error");
    assert!(e.contains("must be below the highest"), "{e}");
    h.get_by_label_contains("must be below the highest");
    assert!(
        h.query_by_label_contains("velocities (m/s): 1, 1")
            .is_none(),
        "no preview of a collapsed range"
    );
}

#[test]
fn the_explorer_takes_the_pressures_the_scene_file_takes() {
    let a = app();
    let field = &a.conditions.pressure;
    // conditions.pressure: 1e-3 .. 1e9 Pa in scene::validate
    assert_eq!((field.min, field.max), (1e-3, 1e9));
    let mut h = harness(a);
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    set_text(&mut h, "Nominal pressure p0", "1e6");
    assert_eq!(h.state().doc.conditions.pressure, 1e9);
    assert!(
        h.state().scene.is_ok(),
        "{:?}",
        h.state().scene.as_ref().err()
    );
    set_text(&mut h, "Nominal pressure p0", "2e6");
    h.get_by_label_contains("must be between 1e-6 and 1e6 kPa");
}

#[test]
fn the_mouse_wheel_over_a_plot_does_not_pan_it() {
    let mut a = app();
    let (doc, origin) = rfx::app::teaching::sinusoid_scene();
    a.set_doc(doc, origin);
    let mut h = harness(a);
    h.run_steps(2);
    h.get_by_label("Add cut-off").click();
    h.run_steps(3);
    let line = |h: &egui_kittest::Harness<'_, RfxApp>| {
        h.state()
            .surface
            .line_screen
            .iter()
            .find(|(i, _)| *i == 0)
            .map(|(_, p)| *p)
            .expect("cut-off line drawn")
    };
    let before = line(&h);
    // a sideways wheel over the PSD plot (its cut-off line's x moves if the plot pans)
    h.event(egui::Event::PointerMoved(before + egui::vec2(5.0, 0.0)));
    h.step();
    for _ in 0..5 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(120.0, 0.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: Default::default(),
        });
        h.step();
    }
    h.run_steps(3);
    let after = line(&h);
    assert!((after.x - before.x).abs() < 0.5, "{before:?} -> {after:?}");
}

#[test]
fn the_convergence_window_names_its_point_and_the_steady_solve_has_no_steps() {
    let mut a = app();
    let mut doc = small_scene();
    doc.conditions.velocities = vec![1e-2, 1e-1];
    a.set_doc(doc, PathBuf::from("test.toml"));
    let mut h = harness(a);
    h.run_steps(2);
    h.get_by_label("Convergence").click();
    assert!(step_until(&mut h, Duration::from_secs(120), |a| a
        .convergence
        .study
        .is_some()
        && !a.convergence.is_running()));
    h.run_steps(3);
    h.get_by_label_contains("study at v = 0.01 m/s (the scene's first velocity), p0 = 500 kPa");
    h.get_by_label("elements per λ");
    assert!(h.query_by_label_contains("steps per λ").is_none());
    assert!(h.query_all_by_label("μ_hys estimated error").count() >= 1);
    let t = h
        .state()
        .tables()
        .into_iter()
        .find(|t| t.name == "convergence")
        .expect("the study's table");
    assert_eq!(t.rows.len(), rfx::convergence::LEVEL_FACTORS.len());
    assert!(
        t.header
            .starts_with(&["level".to_string(), "velocity_m_per_s".into()])
    );
    h.get_by_label("CSV convergence");
}

#[test]
fn scene_titles_speak_in_units() {
    let (doc, _) = rfx::app::teaching::sinusoid_scene();
    assert_eq!(rfx::app::scene_title(&doc), "sinusoid h0 = 10 µm, λ = 1 mm");
    let a = app();
    assert_eq!(
        rfx::app::scene_title(&a.doc),
        "fine_asphalt.csv, window 0–20 mm"
    );
    let mut s = small_scene();
    s.surface.amplitude = Some(rfx::scene::Numbers::One(5e-6));
    assert_eq!(rfx::app::scene_title(&s), "sinusoid h0 = 5 µm, λ = 1 mm");
}

#[test]
fn time_estimates_and_durations_read_as_words() {
    assert_eq!(rfx::app::time_left(10.0, 0.25), ", about 30 s left");
    assert_eq!(rfx::app::time_left(60.0, 0.1), ", about 9 min left");
    assert_eq!(rfx::app::time_left(10.0, 0.01), "", "no estimate from 1 %");
    assert_eq!(rfx::app::fmt_seconds(0.0463), "0.046 s");
    assert_eq!(rfx::app::fmt_seconds(3.21), "3.2 s");
    assert_eq!(rfx::app::fmt_seconds(74.4), "74 s");
}

/// At 1400x900 the PSD and its draggable lines are in view as the explorer opens (no scrolling).
#[test]
fn the_psd_with_its_cut_off_lines_is_on_the_first_screen() {
    let mut h = harness(app());
    h.run_steps(3);
    let app = h.state();
    assert!(!app.surface.line_screen.is_empty());
    for (_, p) in &app.surface.line_screen {
        assert!(
            p.y > 60.0 && p.y < 760.0,
            "a PSD line at {p:?} is out of view"
        );
    }
}

/// The resolution control is the accuracy target: a typed target is the scene's
/// `numerics.tolerance`, a bad one is named and keeps the scene, and a preset drops a typed
/// target for its own (standard: 1 %).
#[test]
fn accuracy_target_is_the_resolution_control() {
    let mut h = harness(app());
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    assert_eq!(h.state().doc.numerics.tolerance, None);
    set_text(&mut h, "Accuracy target", "0.5");
    assert_eq!(h.state().doc.numerics.tolerance, Some(0.005));
    assert!(h.state().scene.is_ok());
    set_text(&mut h, "Accuracy target", "80");
    h.get_by_label_contains("Accuracy target: must be between");
    assert_eq!(
        h.state().doc.numerics.tolerance,
        Some(0.005),
        "kept the last valid target"
    );
    h.get_by_label("draft").click();
    h.run_steps(3);
    let doc = &h.state().doc;
    assert_eq!(doc.numerics.tolerance, None);
    assert_eq!(doc.numerics.tolerance(), 0.05);
    h.get_by_label("standard").click();
    h.run_steps(3);
    assert_eq!(h.state().doc.numerics.tolerance(), 0.01);
}

/// Measured friction from the explorer: the Conditions panel's button loads a CSV (through the
/// file dialog, scripted here), the scene gets its `[measured]` table, and the friction plot
/// (and so its export) carries the dry and the wet points as two labelled series, a point
/// measured at another temperature shifted by the material's WLF factor. A bad file names its
/// line and leaves the scene as it was.
#[test]
fn measured_friction_is_drawn_dry_and_wet_apart() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("road_mu.csv");
    std::fs::write(
        &good,
        "velocity,mu,condition,temperature\n1e-3,0.9,dry,\n1e-2,1.1,dry,40\n1e-2,0.5,wet,\n",
    )
    .unwrap();
    let bad = dir.path().join("bad_mu.csv");
    std::fs::write(&bad, "velocity,mu\n1e-3,0.9\n1e-2,lots\n").unwrap();
    let a = RfxApp::new(Picker::Scripted(VecDeque::from([
        bad.clone(),
        good.clone(),
    ])));
    let mut h = harness(a);
    h.state_mut().tab = Tab::Conditions;
    h.run_steps(2);
    let before = h.state().doc.measured.clone();
    h.get_by_label("Measured friction…").click();
    h.run_steps(4);
    {
        let app = h.state();
        let e = app.last_error().expect("the bad file is refused");
        assert!(e.contains("bad_mu.csv") && e.contains("line 3"), "{e}");
        assert_eq!(app.doc.measured, before);
        assert!(app.results.measured.is_empty());
    }
    h.get_by_label("Measured friction…").click();
    h.run_steps(4);
    let app = h.state();
    assert!(app.scene.is_ok(), "{:?}", app.scene.as_ref().err());
    let curves = app.results.friction_curves();
    let dry = curves
        .iter()
        .find(|c| c.label == "measured μ, dry (road_mu.csv)")
        .expect("the dry series");
    let wet = curves
        .iter()
        .find(|c| c.label == "measured μ, wet (road_mu.csv)")
        .expect("the wet series");
    assert_eq!(dry.points.len(), 2);
    assert_eq!(wet.points.len(), 1);
    assert_eq!(dry.width, 0.0, "points, not a line");
    // at the scene temperature: as measured; at 40 C: shifted by a_T(40) / a_T(T_scene)
    let scene = app.scene.as_ref().unwrap();
    let m = &scene.material;
    let t = scene.conditions.temperature;
    assert!((dry.points[0].x / 1e-3 - 1.0).abs() < 1e-12);
    let shifted = 1e-2 * m.shift_factor(40.0) / m.shift_factor(t);
    assert!((dry.points[1].x / shifted - 1.0).abs() < 1e-12);
    assert!((shifted / 1e-2 - 1.0).abs() > 0.1, "the shift is visible");
    assert_eq!(dry.points[1].y, 1.1);
    assert_eq!(wet.points[0].y, 0.5);
}
