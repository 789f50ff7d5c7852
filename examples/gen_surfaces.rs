//! Writes the synthetic road profiles of `sample_surfaces/` (two-column CSV `x,z` in metres).
//!
//!     cargo run --no-default-features --release --example gen_surfaces
//!
//! Each profile is a self-affine random-phase profile (`rfx::surface::self_affine`); the
//! parameters are `rfx::surface::generate::sample_surfaces()`, listed in
//! `sample_surfaces/README.md`. The files are read back with
//! the loader and their statistics printed, as a round-trip check.

use std::io::Write;
use std::path::Path;

use rfx::surface::generate::sample_surfaces;
use rfx::surface::{LoadOptions, load_profile, self_affine, surface_stats};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sample_surfaces");
    std::fs::create_dir_all(&dir)?;
    let surfaces = sample_surfaces();
    println!(
        "| file | points | dx (um) | Rq (mm) | Ra (mm) | Rz (mm) | rms slope | rms curvature (1/m) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, params) in &surfaces {
        let p = self_affine(params)?;
        let path = dir.join(name);
        let mut tmp = tempfile::NamedTempFile::new_in(&dir)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            tmp.as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644))?;
        }
        {
            let mut w = std::io::BufWriter::new(tmp.as_file_mut());
            writeln!(w, "x,z")?;
            for (i, z) in p.z.iter().enumerate() {
                writeln!(w, "{:.7e},{:.6e}", i as f64 * p.dx, z)?;
            }
            w.flush()?;
        }
        tmp.persist(&path)?;
        let back = load_profile(&path, &LoadOptions::default())?;
        let s = surface_stats(&back);
        println!(
            "| {name} | {} | {:.2} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0} |",
            s.points,
            s.spacing * 1e6,
            s.rq * 1e3,
            s.ra * 1e3,
            s.rz * 1e3,
            s.rms_slope,
            s.rms_curvature
        );
    }
    Ok(())
}
