//! Loader and statistics throughput on a 10-million-point profile file.
//!
//!     cargo run --no-default-features --release --example bench_surface [POINTS]
//!
//! Writes a two-column CSV `x,z` (metres, header line, one drop-out every 997 points) into a
//! temporary folder by streaming (no profile held in memory while writing), then times
//! `load_profile` (parse + clean + detrend), `surface_stats` and `psd`, and prints the peak
//! resident memory (`VmHWM` of /proc/self/status). Targets: load + stats < 5 s, < 1 GB.

use std::io::Write;
use std::time::Instant;

use rfx::surface::{LoadOptions, load_profile_with_report, psd, surface_stats};

fn vm_hwm_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => 10_000_000,
    };
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("big_profile.csv");
    let dx = 10e-6;
    let t = Instant::now();
    {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&path)?);
        writeln!(w, "x,z")?;
        let modes = [
            (1e-3, 0.05, 0.3),
            (2e-4, 7e-3, 1.1),
            (3e-5, 0.9e-3, 2.0),
            (4e-6, 0.11e-3, 0.5),
        ];
        let mut lcg: u64 = 12345;
        for i in 0..n {
            let x = i as f64 * dx;
            if i % 997 == 500 {
                writeln!(w, "{x:.6e},NaN")?;
                continue;
            }
            lcg = lcg
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((lcg >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e-6;
            let z: f64 = modes
                .iter()
                .map(|&(a, l, ph)| a * (2.0 * std::f64::consts::PI * x / l + ph).sin())
                .sum::<f64>()
                + noise;
            writeln!(w, "{x:.6e},{z:.6e}")?;
        }
        w.flush()?;
    }
    let size = std::fs::metadata(&path)?.len() as f64 / 1e6;
    let t_write = t.elapsed().as_secs_f64();
    let hwm_before = vm_hwm_mb().unwrap_or(f64::NAN);

    let t = Instant::now();
    let (p, rep) = load_profile_with_report(&path, &LoadOptions::default())?;
    let t_load = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let s = surface_stats(&p);
    let t_stats = t.elapsed().as_secs_f64();
    let hwm_stats = vm_hwm_mb().unwrap_or(f64::NAN);
    let t = Instant::now();
    let spectrum = psd(&p);
    let t_psd = t.elapsed().as_secs_f64();
    let hwm_psd = vm_hwm_mb().unwrap_or(f64::NAN);

    println!(
        "profile: {n} points, {size:.0} MB file, {} drop-outs filled",
        rep.dropouts
    );
    println!(
        "stats: Rq {:.4} mm, Ra {:.4} mm, Rz {:.3} mm, rms slope {:.4}; PSD {} wavenumbers, \
         Parseval rms {:.4} mm",
        s.rq * 1e3,
        s.ra * 1e3,
        s.rz * 1e3,
        s.rms_slope,
        spectrum.q.len(),
        spectrum.rms_height() * 1e3
    );
    println!();
    println!("| step | time (s) | peak RSS after (MB) |");
    println!("|---|---|---|");
    println!("| write file (not timed against the target) | {t_write:.2} | {hwm_before:.0} |");
    println!("| load_profile (parse + clean + detrend) | {t_load:.2} | |");
    println!("| surface_stats | {t_stats:.2} | {hwm_stats:.0} |");
    println!(
        "| **load + stats** | **{:.2}** | **{hwm_stats:.0}** |",
        t_load + t_stats
    );
    println!("| psd (realfft) | {t_psd:.2} | {hwm_psd:.0} |");
    println!(
        "| load + stats + psd | {:.2} | {hwm_psd:.0} |",
        t_load + t_stats + t_psd
    );
    Ok(())
}
