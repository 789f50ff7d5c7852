//! rfx: rubber friction on rough roads, by the multiscale finite-element method of
//! Wagner, Wriggers et al. (Tribology International 111, 2017).
//!
//! Data flows one way: `surface` -> `scene` -> `solver` -> `multiscale` -> `results` -> `app` | `cli`.

pub mod material;
pub mod solver;
pub mod surface;
pub mod theory;

pub mod cli {
    pub fn main() -> i32 {
        0
    }
}
