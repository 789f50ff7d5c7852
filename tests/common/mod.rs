//! Helpers shared by integration tests (and, by `#[path]`, by examples).

pub mod steady_space;
pub mod tamaas;

/// A test whose input is missing (shared road data, an external reference package): with the
/// environment variable `CI` set (`.ci/run` sets it) this fails the test, since CI must have
/// every input; otherwise it prints that the test skips. The caller returns after it.
#[allow(dead_code)]
pub fn input_missing(what: &str) {
    if std::env::var_os("CI").is_some() {
        panic!("{what} (CI is set: every test input must be there)");
    }
    println!("skipping: {what}");
}

/// Standard linear solid of the solver tests' own parameters: `G_eq` 1 MPa, one Maxwell branch
/// of 9 MPa and 1 ms (loss peak near `omega tau = 3`), `K` 2 GPa.
#[allow(dead_code)]
pub fn sls() -> rfx::material::Material {
    rfx::material::Material {
        name: "sls".into(),
        shear_modulus: 1.0e6,
        bulk_modulus: 2.0e9,
        branches: vec![rfx::material::Branch {
            shear_modulus: 9.0e6,
            relaxation_time: 1.0e-3,
        }],
        wlf: rfx::material::Wlf::default(),
        adhesion: None,
    }
}

/// The CAPTIF station file `name` from the shared data folder next to the crate
/// (`../shared/surfaces`), or `None` after [`input_missing`] when it is not there.
#[allow(dead_code)]
pub fn captif_station(name: &str) -> Option<std::path::PathBuf> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/surfaces")
        .join(name);
    if p.exists() {
        Some(p)
    } else {
        input_missing(&format!(
            "{} not found (CAPTIF data lives outside the repo)",
            p.display()
        ));
        None
    }
}

/// Prints one line per scale of a chain point: window, `mu`, `A/A0`, runs, the local pressures
/// visited and the table `(p, mu)` of a finer scale.
#[allow(dead_code)]
pub fn print_scales(r: &rfx::multiscale::PointResult) {
    for s in &r.scales {
        println!(
            "  scale {}: window {:.3e} m, mu {:.5e}, A/A0 {:.5}, {} run(s), visited p {:.3e}..{:.3e} Pa, table {:?}",
            s.scale,
            s.window_length,
            s.mu_hys,
            s.contact_area_ratio,
            s.runs,
            s.visited_pressures[0],
            s.visited_pressures[1],
            s.table
                .iter()
                .map(|p| (p.pressure, p.mu_hys))
                .collect::<Vec<_>>()
        );
    }
}

/// SplitMix64 and Box-Muller: the tests' own normal deviates (a fixed sequence per seed, for
/// the synthetic measured data of the adhesion fits).
#[allow(dead_code)]
pub struct Normal(pub u64);

#[allow(dead_code)]
impl Normal {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}
