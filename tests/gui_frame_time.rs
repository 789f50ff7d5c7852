//! Frame time of the explorer at 1400x900 while the solver runs: the time of each `ui` pass
//! (layout, plots, the micro mesh, tessellation input) measured around `Harness::step`.
//!
//! Prints the figures; fails if the 95th percentile frame exceeds 16 ms (60 Hz budget) in the
//! release build (a debug build prints only). Run with
//! `cargo test --release --test gui_frame_time -- --nocapture --test-threads 1`.
#![cfg(feature = "gui")]

mod gui_common;

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use gui_common::{app, budget, synthetic_block, synthetic_point};
use rfx::app::RfxApp;
use rfx::app::worker::WorkerMsg;
use rfx::results::Status;

/// Frames of the explorer while its solver runs the default scene with the finite-strain model
/// (time-stepped: it runs for minutes), for up to 20 s or 300 frames, 60 Hz apart; calls
/// `setup` once the run has started. Returns the frame times (ms) while running.
fn frames_while_solving(setup: impl FnOnce(&mut RfxApp)) -> Vec<f64> {
    let mut a = app();
    let (mut doc, origin) = rfx::app::teaching::default_scene();
    doc.numerics.model = rfx::solver::Model::FiniteStrain;
    a.set_doc(doc, origin);
    a.autostart = true;
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut RfxApp| app.show(ui), a);
    h.step();
    setup(h.state_mut());
    // the first frames lay out and build the caches
    for _ in 0..5 {
        h.step();
    }
    let mut running = Vec::new();
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(20) && running.len() < 300 {
        let f = Instant::now();
        h.step();
        let dt = f.elapsed().as_secs_f64() * 1e3;
        let app = h.state();
        if app.is_running() {
            running.push(dt);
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
    running
}

/// (median, p95, max) of frame times.
fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    (v[n / 2], v[(n * 95 / 100).min(n - 1)], v[n - 1])
}

fn check(what: &str, frames: &mut [f64]) {
    let (med, p95, max) = stats(frames);
    println!(
        "frame time at 1400x900 while solving, {what} ({} frames): median {med:.2} ms, p95 {p95:.2} ms, max {max:.2} ms",
        frames.len()
    );
    if cfg!(debug_assertions) {
        println!("  (debug build: the 16 ms budget is checked in the release build)");
    } else {
        assert!(p95 < 16.0, "{what}: p95 frame {p95:.2} ms exceeds 16 ms");
    }
}

#[test]
fn frame_time_while_solving() {
    let mut f = frames_while_solving(|_| {});
    check("the default scene", &mut f);
}

/// A solution of 2^18 surface nodes on screen (its block, road and contact pressure), while the
/// solver runs: what is drawn is decimated to at most a few thousand columns.
#[test]
fn frame_time_with_a_solution_of_2_pow_18_surface_nodes_drawn() {
    let nx = 1 << 18;
    let block = synthetic_block(nx, 8, 0.02);
    assert_eq!(block.pressure.len(), nx);
    let mut counts = None;
    let mut f = frames_while_solving(|app| {
        let p = synthetic_point(99, 0.5, 0.2, 0.5, budget(Status::Warning));
        app.results.receive(WorkerMsg::PointDone {
            result: Box::new(p),
            fields: Some(Box::new(block)),
        });
        let view = app.results.fields.values().next().expect("the block view");
        counts = Some((view.group(), view.drawn_counts()));
    });
    let (group, (elements, road, pressure)) = counts.unwrap();
    println!(
        "2^18 surface nodes drawn as {elements} elements ({group} element columns each), {road} road and {pressure} pressure points"
    );
    assert!(elements <= 8 * rfx::app::micro_view::MAX_COLUMNS);
    assert!(road <= 2 * rfx::app::micro_view::MAX_COLUMNS);
    assert!(pressure <= 2 * rfx::app::micro_view::MAX_COLUMNS);
    check("a 2^18-node solution drawn", &mut f);
}
