//! The limit of the steady solver on the full-contact viscoelastic sinusoid of
//! `examples/work_precision.rs` (standard linear solid `G_eq` = 0.8 MPa, one branch 7.2 MPa /
//! 2 ms, `h0` = 1 um, `lambda` = 1 mm, `k v tau = 1`, `p0 = 1.5 (k h0 / 2) |E*(k v)|`): `mu_hys`
//! against the exact `k^2 h0^2 Im E*(k v) / (4 p0)` as the surface mesh, the grading of the
//! element heights and the block depth change: `cargo run --release --no-default-features
//! --example steady_limit`.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;

fn main() {
    let (h0, lambda, tau) = (1.0e-6, 1.0e-3, 2.0e-3);
    let m = Material {
        name: "sls".into(),
        shear_modulus: 0.8e6,
        bulk_modulus: 2.0e9,
        branches: vec![Branch {
            shear_modulus: 7.2e6,
            relaxation_time: tau,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    };
    let k = 2.0 * PI / lambda;
    let v = 1.0 / (k * tau);
    let e = m.plane_strain_modulus(k * v, 20.0);
    let p0 = 1.5 * 0.5 * k * h0 * e.norm();
    let exact = rfx::theory::exact_sinusoid_mu(&m, h0, lambda, p0, v, 20.0).expect("full contact");
    println!("exact mu_hys {exact:.7e}\n");
    println!("| depth H/L | grading | elements per wavelength | rows | mu_hys | error |");
    println!("|---|---|---|---|---|---|");
    for depth in [2.0, 4.0] {
        for grading in [1.15, 1.05, 1.02, 1.0] {
            for epw in [64, 128, 256, 512] {
                if grading == 1.0 && epw > 256 {
                    continue;
                }
                let p = MicroProblem {
                    profile: Profile::sinusoid(h0, lambda, 1024),
                    material: m.clone(),
                    temperature: 20.0,
                    pressure: p0,
                    velocity: v,
                    shortest_wavelength: lambda,
                    local_law: None,
                    numerics: Numerics {
                        model: Model::SmallStrain,
                        elements_per_wavelength: Some(epw),
                        depth_factor: Some(depth),
                        grading: Some(grading),
                        ..Numerics::default()
                    },
                };
                match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
                    Ok(r) => println!(
                        "| {depth} | {grading} | {epw} | {} | {:.7e} | {:+.4} % |",
                        r.mesh.ny,
                        r.mu_hys,
                        100.0 * (r.mu_hys / exact - 1.0)
                    ),
                    Err(err) => println!("| {depth} | {grading} | {epw} | | failed: {err} | |"),
                }
            }
        }
    }
}
