//! Frame time of the explorer at 1400x900 while the solver runs: the time of each `ui` pass
//! (layout, plots, the micro mesh, tessellation input) measured around `Harness::step`.
//!
//! Each frame is measured twice: its wall-clock time, and that time less what the UI thread
//! spent waiting in the run queue for a core that other processes held (Linux
//! `/proc/thread-self/schedstat`, second field: it is accounted each time the thread gets a
//! core back, so a frame read at its end holds all its waits; the first field, the time on the
//! CPU, is only brought up to date at scheduler ticks and cannot time a frame). On a machine shared with other work
//! (here: 2 cores, several builds at once) the wall clock mostly measures the others. The test
//! fails if the 95th percentile of the on-CPU time exceeds 16 ms (60 Hz budget), and the
//! wall-clock one too unless the UI thread waited for a CPU more than a tenth of the time (then
//! it says so), in the release build (a debug build prints only). Run with
//! `cargo test --release --test gui_frame_time -- --nocapture`.
#![cfg(feature = "gui")]

mod gui_common;

use std::sync::Mutex;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use gui_common::{app, budget, synthetic_block, synthetic_point};
use rfx::app::RfxApp;
use rfx::app::worker::WorkerMsg;
use rfx::results::Status;

/// The two tests measure one after the other, not against each other.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Nanoseconds this thread has waited in the run queue so far (`None` off Linux).
fn run_queue_wait() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().nth(1)?.parse().ok()
}

/// One frame: wall-clock milliseconds, and of them the milliseconds waited for a CPU.
#[derive(Debug, Clone, Copy)]
struct Frame {
    wall: f64,
    waited: Option<f64>,
}

/// Frames of the explorer while its solver runs the default scene with the finite-strain model
/// (time-stepped: it runs for minutes), for up to 20 s or 300 frames, 60 Hz apart; calls
/// `setup` once the run has started. Returns the frame times (ms) while running.
fn frames_while_solving(setup: impl FnOnce(&mut RfxApp)) -> Vec<Frame> {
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
        let (f, w0) = (Instant::now(), run_queue_wait());
        h.step();
        let wall = f.elapsed().as_secs_f64() * 1e3;
        let waited = match (w0, run_queue_wait()) {
            (Some(a), Some(b)) => Some(b.saturating_sub(a) as f64 * 1e-6),
            _ => None,
        };
        let app = h.state();
        if app.is_running() {
            running.push(Frame { wall, waited });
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

fn check(what: &str, frames: &[Frame]) {
    let mut wall: Vec<f64> = frames.iter().map(|f| f.wall).collect();
    let (med, p95, max) = stats(&mut wall);
    println!(
        "frame time at 1400x900 while solving, {what} ({} frames): wall clock median {med:.2} ms, p95 {p95:.2} ms, max {max:.2} ms",
        frames.len()
    );
    let cpu: Option<Vec<f64>> = frames
        .iter()
        .map(|f| f.waited.map(|w| (f.wall - w).max(0.0)))
        .collect();
    let waited: f64 = frames.iter().filter_map(|f| f.waited).sum();
    let share = waited / wall.iter().sum::<f64>();
    let cpu_p95 = cpu.map(|mut c| {
        let (m, p, x) = stats(&mut c);
        println!(
            "  less the waits for a CPU: median {m:.2} ms, p95 {p:.2} ms, max {x:.2} ms (the UI thread waited for a CPU {:.0} % of the wall time)",
            100.0 * share
        );
        p
    });
    if cfg!(debug_assertions) {
        println!("  (debug build: the 16 ms budget is checked in the release build)");
        return;
    }
    if let Some(p) = cpu_p95 {
        assert!(
            p < 16.0,
            "{what}: p95 frame less its waits for a CPU {p:.2} ms exceeds 16 ms"
        );
    }
    if cpu_p95.is_some() && share > 0.1 {
        println!(
            "  the machine is loaded (the UI thread waited for a CPU {:.0} % of the time): the wall-clock p95 is reported, not asserted",
            100.0 * share
        );
    } else {
        assert!(p95 < 16.0, "{what}: p95 frame {p95:.2} ms exceeds 16 ms");
    }
}

#[test]
fn frame_time_while_solving() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let f = frames_while_solving(|_| {});
    check("the default scene", &f);
}

/// A solution of 2^18 surface nodes on screen (its block, road and contact pressure), while the
/// solver runs: what is drawn is decimated to at most a few thousand columns.
#[test]
fn frame_time_with_a_solution_of_2_pow_18_surface_nodes_drawn() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let nx = 1 << 18;
    let block = synthetic_block(nx, 8, 0.02);
    assert_eq!(block.pressure.len(), nx);
    let mut counts = None;
    let f = frames_while_solving(|app| {
        let p = synthetic_point(99, 0.5, 0.2, 0.5, budget(Status::Warning));
        app.results.receive(WorkerMsg::PointDone {
            result: Box::new(p),
            fields: Some(Box::new(block)),
            whole_band: None,
        });
        let view = app
            .results
            .fields
            .values()
            .next()
            .expect("the block view")
            .get();
        counts = Some((view.group(), view.drawn_counts()));
    });
    let (group, (elements, road, pressure)) = counts.unwrap();
    println!(
        "2^18 surface nodes drawn as {elements} elements ({group} element columns each), {road} road and {pressure} pressure points"
    );
    assert!(elements <= 8 * rfx::app::micro_view::MAX_COLUMNS);
    assert!(road <= 2 * rfx::app::micro_view::MAX_COLUMNS);
    assert!(pressure <= 2 * rfx::app::micro_view::MAX_COLUMNS);
    check("a 2^18-node solution drawn", &f);
}
