//! Speed and accuracy of one micro-scale point (release): `cargo run --release
//! --no-default-features --example bench_micro`. Prints a table and the peak memory (VmHWM).

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;

fn vm_hwm() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .map(|l| l.split_whitespace().skip(1).collect::<Vec<_>>().join(" "))
        })
        .unwrap_or_else(|| "n/a".into())
}

fn main() {
    let sls = Material {
        name: "sls".into(),
        shear_modulus: 0.8e6,
        bulk_modulus: 2.0e9,
        branches: vec![Branch {
            shear_modulus: 7.2e6,
            relaxation_time: 2.0e-3,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    };
    let mut elastic = sls.clone();
    elastic.branches.clear();
    let (h0, lambda) = (1.0e-6, 1.0e-3);
    let k = 2.0 * PI / lambda;
    println!(
        "| scene | model | quantity | FE | exact | rel. error | steps | Newton its | LU | dofs | wall (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for model in [Model::SmallStrain, Model::FiniteStrain] {
        // viscoelastic full contact at the loss peak, k v tau = 1
        let v = 1.0 / (k * 2.0e-3);
        let es = sls.plane_strain_modulus(k * v, 20.0);
        let p0 = 1.5 * (k * h0 / 2.0) * es.norm();
        let exact = k * k * h0 * h0 * es.im / (4.0 * p0);
        let p = MicroProblem {
            profile: Profile::sinusoid(h0, lambda, 256),
            material: sls.clone(),
            temperature: 20.0,
            pressure: p0,
            velocity: v,
            shortest_wavelength: lambda,
            numerics: Numerics {
                model,
                ..Numerics::default()
            },
            local_law: None,
        };
        match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
            Ok(r) => println!(
                "| sinusoid full contact, k v tau = 1 | {model:?} | mu_hys | {:.5e} | {exact:.5e} | {:+.2e} | {} | {} | {} | {} | {:.2} |",
                r.mu_hys,
                r.mu_hys / exact - 1.0,
                r.stats.steps,
                r.stats.newton_iterations,
                r.stats.factorisations,
                r.stats.dofs,
                r.stats.wall_seconds
            ),
            Err(e) => println!("| sinusoid full contact | {model:?} | failed: {e} |"),
        }
        // elastic Westergaard, p0 = 0.4 p*
        let estar = elastic.plane_strain_modulus(0.0, 20.0).re;
        let pstar = PI * estar * h0 / lambda;
        let exact = 2.0 / PI * 0.4f64.sqrt().asin();
        let p = MicroProblem {
            profile: Profile::sinusoid(h0, lambda, 256),
            material: elastic.clone(),
            temperature: 20.0,
            pressure: 0.4 * pstar,
            velocity: 1e-3,
            shortest_wavelength: lambda,
            numerics: Numerics {
                model,
                ..Numerics::default()
            },
            local_law: None,
        };
        match solve(&p, &mut |_| {}, &AtomicBool::new(false)) {
            Ok(r) => println!(
                "| Westergaard p0 = 0.4 p* | {model:?} | A/A0 | {:.5} | {exact:.5} | {:+.2e} | {} | {} | {} | {} | {:.2} |",
                r.contact_area_ratio,
                r.contact_area_ratio / exact - 1.0,
                r.stats.steps,
                r.stats.newton_iterations,
                r.stats.factorisations,
                r.stats.dofs,
                r.stats.wall_seconds
            ),
            Err(e) => println!("| Westergaard | {model:?} | failed: {e} |"),
        }
    }
    println!("\npeak memory (VmHWM): {}", vm_hwm());
}
