//! rfx: rubber friction on rough roads, by the multiscale finite-element method of
//! Wagner, Wriggers et al. (Tribology International 111, 2017).
//!
//! Data flows one way:
//!
//! ```text
//! surface (profile: load, clean, PSD, split)  material (Prony, WLF, presets)
//!        \                                        /
//!         scene (TOML, validated once)
//!           -> solver (one scale: mesh, element, contact, Newton, time steps, homogenisation)
//!           -> multiscale (scale chain: tables handed to the next scale)
//!           -> sweep (velocity points, adhesion, result files)
//!           -> app (egui views) | cli (headless)
//! ```
//! `theory` holds the analytic references (exact sinusoid, Westergaard, Persson); `measured`
//! reads measured friction curves (drawn and exported beside the computed ones, and the data
//! of the adhesion fit in `sweep::fit`).

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod convergence;
pub mod material;
pub mod measured;
pub mod multiscale;
pub mod plot;
pub mod results;
pub mod scene;
pub mod solver;
pub mod surface;
pub mod sweep;
pub mod theory;
