//! The steady sliding solver against an independent solution of the same steady problem
//! written here: a viscoelastic half-plane sliding over a rough periodic line, solved on an
//! FFT grid with the half-plane's own compliance `2 / (|q| E*(omega))`, `omega = -q v`
//! (plane strain, `E* = 4 G (3 K + G) / (3 K + 4 G)` with the complex `G*`), by a projection
//! iteration of its own (the symmetric part's contact by an unpreconditioned Polonsky-Keer
//! conjugate gradient, the skew part by a fixed point), friction from the road slope at the
//! contact nodes. Nothing of rfx's solver is used for it. rfx's FE block (small strain, block
//! 2 windows deep, a surface element per grid point) sees more than 6000 contact nodes; the
//! friction agrees within 1 % (measured +0.04 %), the area within 3 % (rfx places the patch
//! edges between nodes, the reference counts nodes).

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;

use num_complex::Complex64 as C64;
use realfft::RealFftPlanner;
use rfx::material::{Branch, Material, Wlf};
use rfx::solver::{MicroProblem, Model, Numerics, solve};
use rfx::surface::Profile;

const L: f64 = 0.01;
const N: usize = 8192;

fn rubber() -> Material {
    Material {
        name: "sls".into(),
        shear_modulus: 1.0e6,
        bulk_modulus: 2.0e9,
        branches: vec![Branch {
            shear_modulus: 4.0e6,
            relaxation_time: 1.0e-3,
        }],
        wlf: Wlf::default(),
        adhesion: None,
    }
}

/// A periodic random line of its own: `sum_k a_k cos(q_k x + phi_k)` for wavelengths `L / k`,
/// `k = 1 ..= N / 32`, self-affine amplitudes (Hurst 0.8), phases from a fixed linear
/// congruential sequence, rms slope 0.1.
fn line() -> Vec<f64> {
    let kmax = N / 32;
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let terms: Vec<(f64, f64, f64)> = (1..=kmax)
        .map(|k| {
            let q = 2.0 * PI * k as f64 / L;
            (q, (k as f64).powf(-1.3), 2.0 * PI * next())
        })
        .collect();
    let slope2: f64 = terms.iter().map(|(q, a, _)| 0.5 * (q * a).powi(2)).sum();
    let scale = 0.1 / slope2.sqrt();
    (0..N)
        .map(|i| {
            let x = i as f64 * L / N as f64;
            terms
                .iter()
                .map(|(q, a, p)| scale * a * (q * x + p).cos())
                .sum()
        })
        .collect()
}

/// Circulant product with the mode symbol `sym(k)` (`k = 0 ..= N/2`; the Nyquist term real).
struct Fft {
    r2c: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    c2r: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
}

impl Fft {
    fn new() -> Fft {
        let mut p = RealFftPlanner::<f64>::new();
        Fft {
            r2c: p.plan_fft_forward(N),
            c2r: p.plan_fft_inverse(N),
        }
    }

    fn apply(&self, f: &[f64], sym: &[C64]) -> Vec<f64> {
        let mut input = f.to_vec();
        let mut spec = self.r2c.make_output_vec();
        self.r2c.process(&mut input, &mut spec).unwrap();
        for (s, c) in spec.iter_mut().zip(sym) {
            *s *= c;
        }
        spec[0].im = 0.0;
        let last = spec.len() - 1;
        spec[last].im = 0.0;
        let mut out = self.c2r.make_output_vec();
        self.c2r.process(&mut spec, &mut out).unwrap();
        out.iter().map(|v| v / N as f64).collect()
    }
}

/// Classic Polonsky-Keer for `min 1/2 F.S F - F.h`, `F >= 0`, `sum F = load`.
fn pk(fft: &Fft, sym: &[C64], h: &[f64], load: f64, start: &[f64], tol: f64) -> Vec<f64> {
    let mut f = start.to_vec();
    let mut t = vec![0.0; N];
    let (mut g_old, mut delta) = (1.0, 0.0);
    let range =
        h.iter().copied().fold(f64::MIN, f64::max) - h.iter().copied().fold(f64::MAX, f64::min);
    for _ in 0..200_000 {
        let u = fft.apply(&f, sym);
        let support: Vec<bool> = f.iter().map(|v| *v > 0.0).collect();
        let ns = support.iter().filter(|s| **s).count().max(1) as f64;
        let mut g: Vec<f64> = (0..N).map(|i| u[i] - h[i]).collect();
        let mean = (0..N).filter(|i| support[*i]).map(|i| g[i]).sum::<f64>() / ns;
        g.iter_mut().for_each(|v| *v -= mean);
        let gg: f64 = (0..N).filter(|i| support[*i]).map(|i| g[i] * g[i]).sum();
        let pen = (0..N).any(|i| !support[i] && g[i] < -tol * range);
        if (gg / ns).sqrt() <= tol * range && !pen {
            return f;
        }
        for i in 0..N {
            t[i] = if support[i] {
                g[i] + delta * gg / g_old * t[i]
            } else {
                0.0
            };
        }
        g_old = gg;
        let mut r = fft.apply(&t, sym);
        let rm = (0..N).filter(|i| support[*i]).map(|i| r[i]).sum::<f64>() / ns;
        r.iter_mut().for_each(|v| *v -= rm);
        let num: f64 = (0..N).filter(|i| support[*i]).map(|i| g[i] * t[i]).sum();
        let den: f64 = (0..N).filter(|i| support[*i]).map(|i| r[i] * t[i]).sum();
        let tau = num / den;
        for i in 0..N {
            if support[i] {
                f[i] = (f[i] - tau * t[i]).max(0.0);
            }
        }
        let mut entered = false;
        for i in 0..N {
            if !support[i] && g[i] < 0.0 {
                f[i] -= tau * g[i];
                entered = true;
            }
        }
        delta = if entered { 0.0 } else { 1.0 };
        let s: f64 = f.iter().sum();
        f.iter_mut().for_each(|v| *v *= load / s);
    }
    panic!("the reference contact iteration did not converge");
}

/// The half-plane's steady contact: `(mu_hys, A/A0)`.
fn half_plane(z: &[f64], p0: f64, v: f64) -> (f64, f64) {
    let m = rubber();
    let k_bulk = m.bulk_modulus;
    let fft = Fft::new();
    let h = L / N as f64;
    // displacement per unit nodal force: 2 / (|q| E*) / h; k = 0 is the rigid approach
    let sym: Vec<C64> = (0..=N / 2)
        .map(|k| {
            if k == 0 {
                return C64::new(0.0, 0.0);
            }
            let q = 2.0 * PI * k as f64 / L;
            let g = m.complex_shear_modulus(-q * v, 20.0);
            let e = 4.0 * g * (3.0 * k_bulk + g) / (3.0 * k_bulk + 4.0 * g);
            2.0 / (q * e) / h
        })
        .collect();
    let sym_s: Vec<C64> = sym.iter().map(|c| C64::new(c.re, 0.0)).collect();
    let t = sym[1..N / 2]
        .iter()
        .map(|c| (c.im / c.re).abs())
        .fold(0.0, f64::max);
    let gamma = 1.0 / (1.0 + t * t);
    let zmax = z.iter().copied().fold(f64::MIN, f64::max);
    let heights: Vec<f64> = z.iter().map(|z| z - zmax).collect();
    let load = p0 * L;
    let mut f = pk(
        &fft,
        &sym_s,
        &heights,
        load,
        &vec![load / N as f64; N],
        1e-10,
    );
    for _ in 0..2000 {
        let u = fft.apply(&f, &sym);
        let us = fft.apply(&f, &sym_s);
        let hp: Vec<f64> = (0..N)
            .map(|i| us[i] - gamma * (u[i] - heights[i]))
            .collect();
        let next = pk(&fft, &sym_s, &hp, load, &f, 1e-11);
        let change: f64 = next.iter().zip(&f).map(|(a, b)| (a - b).abs()).sum::<f64>() / load;
        f = next;
        if change < 1e-10 {
            break;
        }
    }
    // friction from the road slope at the nodes (spectral), the contact area by node count
    let slope = {
        let mut input = z.to_vec();
        let mut spec = fft.r2c.make_output_vec();
        fft.r2c.process(&mut input, &mut spec).unwrap();
        let d: Vec<C64> = (0..=N / 2)
            .map(|k| {
                if k == N / 2 {
                    C64::new(0.0, 0.0)
                } else {
                    C64::new(0.0, 2.0 * PI * k as f64 / L)
                }
            })
            .collect();
        for (s, c) in spec.iter_mut().zip(&d) {
            *s *= c;
        }
        spec[0].im = 0.0;
        let last = spec.len() - 1;
        spec[last].im = 0.0;
        let mut out = fft.c2r.make_output_vec();
        fft.c2r.process(&mut spec, &mut out).unwrap();
        out.iter().map(|v| v / N as f64).collect::<Vec<f64>>()
    };
    let mu = -f.iter().zip(&slope).map(|(f, s)| f * s).sum::<f64>() / load;
    let area = f.iter().filter(|v| **v > 0.0).count() as f64 / N as f64;
    (mu, area)
}

#[test]
fn steady_block_matches_an_fft_half_plane() {
    let z = line();
    let material = rubber();
    // near the loss peak of the shorter wavelengths: q v tau = 1 at L / 64
    let v = L / 64.0 / (2.0 * PI * 1.0e-3);
    let p0 = 0.8e6;
    let (mu_ref, a_ref) = half_plane(&z, p0, v);
    let problem = MicroProblem {
        profile: Profile {
            dx: L / N as f64,
            z: z.clone(),
            x0: 0.0,
            dropouts: 0,
            source: "test line".into(),
        },
        material: material.clone(),
        temperature: 20.0,
        pressure: p0,
        velocity: v,
        shortest_wavelength: L,
        numerics: Numerics {
            model: Model::SmallStrain,
            elements_per_wavelength: Some(N.min(1024)),
            depth_factor: Some(2.0),
            ..Numerics::default()
        },
        local_law: None,
    };
    let mut problem = problem;
    // one surface element per grid point: N across the window
    problem.shortest_wavelength = L * 1024.0 / N as f64;
    let r = solve(&problem, &mut |_| {}, &AtomicBool::new(false)).expect("steady solve");
    let contact = r.pressure.iter().filter(|(_, p)| *p > 0.0).count();
    println!(
        "p0 = {p0:.1e} Pa: mu_hys {:.5e} against the half-plane's {mu_ref:.5e} ({:+.3} %), \
         A/A0 {:.4} against {a_ref:.4}; {contact} contact nodes, residual {:?}, {:.2} s",
        r.mu_hys,
        100.0 * (r.mu_hys / mu_ref - 1.0),
        r.contact_area_ratio,
        r.diagnostics.contact_residual,
        r.stats.wall_seconds
    );
    assert_eq!(r.pressure.len(), N);
    assert!(contact > 6000, "{contact} contact nodes");
    assert!((r.mu_hys / mu_ref - 1.0).abs() < 0.01);
    assert!((r.contact_area_ratio / a_ref - 1.0).abs() < 0.03);
}
