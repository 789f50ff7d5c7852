//! Frame time of the explorer at 1400x900 while the solver runs: the time of each `ui` pass
//! (layout, plots, the micro mesh, tessellation input) measured around `Harness::step`.
//!
//! Prints the figures; fails if the median frame exceeds 16 ms (60 Hz budget). Run with
//! `--nocapture` to see them; `--release` gives the figure a user's build has.
#![cfg(feature = "gui")]

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use rfx::app::RfxApp;
use rfx::app::files::Picker;

#[test]
fn frame_time_while_solving() {
    let mut app = RfxApp::new(Picker::Scripted(VecDeque::new()));
    // the default scene with the finite-strain model: time-stepped, so that it runs for a while
    // (its small-strain steady state is done in about a second)
    let (mut doc, origin) = rfx::app::teaching::default_scene();
    doc.numerics.model = rfx::solver::Model::FiniteStrain;
    app.set_doc(doc, origin);
    app.autostart = true;
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut RfxApp| app.show(ui), app);
    let mut running = Vec::new();
    let mut with_results = Vec::new();
    let t0 = Instant::now();
    // Sample frames for up to 20 s of solver time, at most 300 frames, as a 60 Hz display would.
    while t0.elapsed() < Duration::from_secs(20) && running.len() < 300 {
        let f = Instant::now();
        h.step();
        let dt = f.elapsed().as_secs_f64() * 1e3;
        let app = h.state();
        if app.is_running() {
            running.push(dt);
            if !app.results.points.is_empty() {
                with_results.push(dt);
            }
        } else if app.run.is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(16));
    }
    assert!(
        h.state().last_error().is_none(),
        "{:?}",
        h.state().last_error()
    );
    assert!(
        running.len() >= 10,
        "too few frames while running: {}",
        running.len()
    );
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        (v[n / 2], v[(n * 95 / 100).min(n - 1)], v[n - 1])
    };
    let (med, p95, max) = stats(&mut running);
    println!(
        "frame time at 1400x900 while solving ({} frames): median {med:.2} ms, p95 {p95:.2} ms, max {max:.2} ms",
        running.len()
    );
    if !with_results.is_empty() {
        let (m2, p2, x2) = stats(&mut with_results);
        println!(
            "  of which with results on screen ({} frames): median {m2:.2} ms, p95 {p2:.2} ms, max {x2:.2} ms",
            with_results.len()
        );
    }
    assert!(med < 16.0, "median frame {med:.2} ms exceeds 16 ms");
}
