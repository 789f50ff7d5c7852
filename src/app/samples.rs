//! The bundled sample profiles (`sample_surfaces/`), listed for the surface panel's picker and
//! for the default scene and the lessons ([`super::teaching`]).

use std::path::PathBuf;

/// Bundled sample profiles: `sample_surfaces/*` beside the crate (or the working directory).
pub fn bundled_samples() -> Vec<PathBuf> {
    let mut dirs = vec![PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sample_surfaces"
    ))];
    dirs.push(PathBuf::from("sample_surfaces"));
    for d in dirs {
        if let Ok(rd) = std::fs::read_dir(&d) {
            let mut v: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| matches!(e, "csv" | "dat" | "txt"))
                })
                .collect();
            v.sort();
            if !v.is_empty() {
                return v;
            }
        }
    }
    Vec::new()
}
