//! Shared by the GUI tests: the harness, a small scene, stepping until a condition, and
//! synthetic results (a block of any size, velocity points with a chosen error budget) that the
//! tests feed to the explorer through the worker's own messages.
#![allow(dead_code)]

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use rfx::app::RfxApp;
use rfx::app::files::Picker;
use rfx::multiscale::ScaleResult;
use rfx::results::{Diagnostics, Status, WholeBand};
use rfx::scene::SceneFile;
use rfx::solver::{DeformedMesh, MicroResult, Sample, Stats};
use rfx::sweep::VelocityResult;

pub fn harness(app: RfxApp) -> Harness<'static, RfxApp> {
    Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut RfxApp| app.show(ui), app)
}

pub fn app() -> RfxApp {
    RfxApp::new(Picker::Scripted(VecDeque::new()))
}

/// A small deterministic scene: one sinusoid, filled_sbr, two velocities, draft resolution.
pub fn small_scene() -> SceneFile {
    let text = r#"
[surface]
kind = "sinusoid"
amplitude = 5.0e-6
wavelength = 1.0e-3

[material]
preset = "filled_sbr"

[conditions]
pressure = 5.0e5
velocities = [1.0e-3, 1.0e-2]
temperature = 20.0
wet = false

[numerics]
quality = "draft"
model = "small_strain"
"#;
    toml::from_str(text).expect("test scene parses")
}

/// Step frames (in real time) until `done` holds or `timeout` passes; returns whether it held.
pub fn step_until(
    h: &mut Harness<'_, RfxApp>,
    timeout: Duration,
    done: impl Fn(&RfxApp) -> bool,
) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        h.step();
        if done(h.state()) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

/// Press Run and step until the run has finished (at most 120 s), then two frames more.
pub fn run_to_end(h: &mut Harness<'_, RfxApp>) {
    use egui_kittest::kittest::Queryable;
    h.get_by_label("Run").click();
    assert!(
        step_until(h, Duration::from_secs(120), |a| !a.is_running()
            && a.run.is_some()),
        "run did not finish"
    );
    h.run_steps(2);
}

/// A finished block of `nx` element columns and `ny` rows over a window `length` long: the
/// structured mesh of the solvers (node `j (nx + 1) + i`, quad `j nx + i`), a sinusoidal road
/// and surface, a dissipation density falling with depth and peaking under the asperities, and
/// the contact pressure at every surface node.
pub fn synthetic_block(nx: usize, ny: usize, length: f64) -> MicroResult {
    let h = length / 4.0;
    let dx = length / nx as f64;
    let k = 2.0 * std::f64::consts::PI / (length / 8.0);
    let surface = |x: f64| 10e-6 * (k * x).cos();
    let mut reference = Vec::with_capacity((nx + 1) * (ny + 1));
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        // graded towards the contact face
        let t = (j as f64 / ny as f64).powi(2);
        for i in 0..=nx {
            let x = i as f64 * dx;
            let y = t * h;
            reference.push([x, y]);
            nodes.push([x, y + (1.0 - t) * surface(x)]);
        }
    }
    let mut quads = Vec::with_capacity(nx * ny);
    let mut dissipation = Vec::with_capacity(nx * ny);
    let mut now = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let n0 = j * (nx + 1) + i;
            quads.push([n0, n0 + 1, n0 + nx + 2, n0 + nx + 1]);
            let depth = (j as f64 + 0.5) / ny as f64;
            let x = (i as f64 + 0.5) * dx;
            dissipation.push(1e6 * (-6.0 * depth).exp());
            now.push(1e7 * (-8.0 * depth).exp() * (1.0 + (k * x).cos()).powi(4));
        }
    }
    let road: Vec<[f64; 2]> = (0..=nx)
        .map(|i| [i as f64 * dx, surface(i as f64 * dx)])
        .collect();
    let pressure: Vec<(f64, f64)> = (0..nx)
        .map(|i| {
            let x = i as f64 * dx;
            (x, (2e6 * (k * x).cos()).max(0.0))
        })
        .collect();
    let gap = vec![0.0; pressure.len()];
    MicroResult {
        sub_band_mu: None,
        pending_fields: None,
        mu_hys: 0.1,
        mu_energy: 0.1,
        mu_energy_friction: 0.0,
        contact_area_ratio: 0.4,
        fine_contact_area_ratio: None,
        local_pressure_quantiles: [0.0; 5],
        period_mu: vec![0.1],
        periodic_error: 0.0,
        hold_time: 0.0,
        block_height: h,
        timeseries: (0..5)
            .map(|s| Sample {
                time: s as f64,
                sliding_distance: s as f64 * dx / 4.0,
                fx: 0.1,
                fz: 1.0,
                mu: 0.1,
                area: 0.4,
            })
            .collect(),
        pressure,
        gap,
        mesh: DeformedMesh {
            nx,
            ny,
            nodes,
            reference,
            quads,
            dissipation,
            dissipation_now: now,
            road,
        },
        stats: Stats::default(),
        diagnostics: Diagnostics::default(),
    }
}

/// A velocity point with the given friction and error budget, one scale.
pub fn synthetic_point(
    index: usize,
    velocity: f64,
    mu_hys: f64,
    mu_adh: f64,
    diagnostics: Diagnostics,
) -> VelocityResult {
    VelocityResult {
        index,
        velocity,
        pressure: 2e5,
        mu_hys,
        mu_adh,
        mu_total: mu_hys + mu_adh,
        contact_area_ratio: 0.3,
        mu_energy: mu_hys,
        adhesion_shear_stress: 0.0,
        wall_seconds: 0.1,
        scales: vec![ScaleResult {
            scale: 1,
            longest_wavelength: 1e-3,
            shortest_wavelength: 1e-4,
            window_length: 1e-3,
            model: rfx::solver::Model::SmallStrain,
            pressure: 2e5,
            mu_hys,
            mu_energy: mu_hys,
            contact_area_ratio: 0.3,
            fine_contact_area_ratio: 0.3,
            table: Vec::new(),
            table_check_error: 0.0,
            visited_pressures: [0.0, 0.0],
            newton_iterations: 0,
            cutbacks: 0,
            runs: 1,
            fields: None,
            continued: false,
        }],
        diagnostics,
        realisations: None,
        timeseries: Vec::new(),
        pressure_field: Vec::new(),
    }
}

/// Diagnostics of each status, the warning one with a whole-band solve beside it.
pub fn budget(status: Status) -> Diagnostics {
    let mut d = Diagnostics {
        energy_gap: Some(0.004),
        table_error: Some(0.012),
        ..Default::default()
    };
    match status {
        Status::Ok => {}
        Status::Warning => {
            d.warn("the coupling error 13 % exceeds the 5 % threshold");
            d.coupling_error = Some(0.13);
            d.whole_band = Some(WholeBand {
                mu_hys: 0.05,
                contact_area_ratio: 0.25,
            });
        }
        Status::NotConverged => d.not_converged("contact residual 3e-2 above 1e-6"),
    }
    d
}

/// Seconds of a `Duration`.
pub fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// The point wait of [`step_until`] with a deadline in seconds.
pub fn wait(h: &mut Harness<'_, RfxApp>, s: u64, done: impl Fn(&RfxApp) -> bool) -> bool {
    step_until(h, Duration::from_secs(s), done)
}
