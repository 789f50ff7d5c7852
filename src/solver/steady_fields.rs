//! Fields of the steady state ([`super::steady`]): the bulk dissipation, twice and
//! independently, and the fields drawn.
//!
//! **Modal dissipation.** Per Fourier mode `k` of the node rows every Maxwell branch answers
//! the deviatoric strain `e` of a Gauss point with the overstress
//! `q_i = 2 G_i (i omega tau_i / (1 + i omega tau_i)) e`, `omega = -q_k v`; its period mean
//! (Parseval) is `d(omega) |e|^2` with `d = sum_i |q_i / e|^2 / (2 G_i tau_i)` and
//! `|e|^2 = e_xx^2 + e_yy^2 + e_zz^2 + 2 e_xy^2`. Summed over the Gauss points and modes it is
//! the same quadratic form in the face forces as the road's work (the discrete energy balance of
//! the modal equations), so it checks the condensation and the recovery of the fields, not the
//! resolution. The Nyquist term of an even face is excluded on both sides: it cannot travel (its
//! nodal values do not move with the road), the contact carries it with the real part of its
//! compliance, and the road does no work on it.
//!
//! **Time-domain dissipation** ([`time_domain_dissipation`]), the energy check reported as
//! `mu_energy`. The steady state is a wave travelling with the road, so the strain history of a
//! Gauss point is its row read backwards: at time `(m + o / R) h / v` the state is road offset
//! `o` (of `R` per node spacing) shifted by `m` columns. That history, from the real-space
//! strain at the Gauss points (inverse transforms of the modal fields), is run through the
//! Maxwell branches as the time-stepped solver does it (exponential integrator for a strain
//! linear within each step, `R` steps per node passage, the periodic solution of the
//! recursion), and the dissipation of each step is integrated exactly. This is a different
//! discretisation of time (the transient solver's, at `R` steps per element) evaluated on the
//! fields at the Gauss points, not the modal quadratic form: its gap to the road's work,
//! `mu_energy / mu_hys - 1`, is zero only when the branches' response to the steady state is
//! resolved along the row (it falls like the square of the element size, see
//! `tests/solver_steady.rs`) and the modal solution really is a travelling wave of the
//! time-domain Maxwell law (a wrong direction of travel or a wrong complex modulus shows as a
//! gap of order one).

use num_complex::Complex64 as C64;

use super::element::Geo;
use super::face_compliance::{ELEMENT_NODES, FaceCompliance, real_fft, with_scratch};
use super::mesh::BlockMesh;

/// Displacement gradients `H[i][j]` at the four Gauss points of an element.
type GaussGrads = [[[f64; 2]; 2]; 4];

/// Real and imaginary parts of the Gauss-point displacement gradients of the element in column
/// 0 between the modal node rows `lower` and `upper` of mode `k` (element `i` is this times
/// `exp(i theta_k i)`).
fn modal_grads(
    geo: &Geo,
    lower: &[C64; 2],
    upper: &[C64; 2],
    nx: usize,
    k: usize,
) -> (GaussGrads, GaussGrads) {
    let theta = 2.0 * std::f64::consts::PI * k as f64 / nx as f64;
    let phase = [C64::new(1.0, 0.0), C64::from_polar(1.0, theta)];
    let mut re = [0.0; 8];
    let mut im = [0.0; 8];
    for (a, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
        let u = if *ra == 0 { lower } else { upper };
        for c in 0..2 {
            let v = u[c] * phase[*ca];
            re[2 * a + c] = v.re;
            im[2 * a + c] = v.im;
        }
    }
    (geo.grads(&re), geo.grads(&im))
}

/// The deviatoric strain `[xx, yy, zz, xy]` of a displacement gradient (plane strain).
fn deviator(h: [[C64; 2]; 2]) -> [C64; 4] {
    let tr = h[0][0] + h[1][1];
    [
        h[0][0] - tr / 3.0,
        h[1][1] - tr / 3.0,
        -tr / 3.0,
        (h[0][1] + h[1][0]) * 0.5,
    ]
}

/// Modal deviatoric strain `[xx, yy, zz, xy]` at the four Gauss points of the element between
/// node rows `lower` and `upper` of mode `k`.
#[cfg(test)]
fn modal_strain(
    geo: &Geo,
    lower: &[C64; 2],
    upper: &[C64; 2],
    nx: usize,
    k: usize,
) -> [[C64; 4]; 4] {
    let (hr, hi) = modal_grads(geo, lower, upper, nx, k);
    std::array::from_fn(|g| {
        deviator(std::array::from_fn(|a| {
            std::array::from_fn(|b| C64::new(hr[g][a][b], hi[g][a][b]))
        }))
    })
}

/// `|e|^2 = e_xx^2 + e_yy^2 + e_zz^2 + 2 e_xy^2` of a modal deviator (the row form's
/// reference, [`RowForm`]).
#[cfg(test)]
fn norm2(e: &[C64; 4]) -> f64 {
    e[0].norm_sqr() + e[1].norm_sqr() + e[2].norm_sqr() + 2.0 * e[3].norm_sqr()
}

/// The Gauss-weighted deviatoric strain norm of an element row as a Hermitian form in one
/// mode's node-row displacements `z = [lower_x, lower_y, upper_x, upper_y]`: `sum_g w_g |e_g|^2
/// = z^H (P0 + e^(i theta) P1 + e^(-i theta) P1^T) z` with `theta` the mode's phase step per
/// column (the element's right nodes carry `e^(i theta)` times its left ones). The same sum as
/// [`modal_strain`] and [`norm2`] at the four Gauss points, in one form per row (a fifth of the
/// operations per mode).
#[derive(Debug, Clone)]
pub(crate) struct RowForm {
    p0: [[f64; 4]; 4],
    p1: [[f64; 4]; 4],
}

impl RowForm {
    pub(crate) fn new(geo: &Geo) -> RowForm {
        // |e|^2 = 2/3 (|a|^2 - Re(a conj d) + |d|^2) + |b + c|^2 / 2 for the gradient
        // h = [H00, H01, H10, H11] = [a, b, c, d] (plane strain, e_zz = -tr / 3)
        let third = 1.0 / 3.0;
        let m = [
            [2.0 * third, 0.0, 0.0, -third],
            [0.0, 0.5, 0.5, 0.0],
            [0.0, 0.5, 0.5, 0.0],
            [-third, 0.0, 0.0, 2.0 * third],
        ];
        let mut p0 = [[0.0; 4]; 4];
        let mut p1 = [[0.0; 4]; 4];
        for g in 0..4 {
            // h = (A + e^(i theta) B) z: H_ij = sum over the nodes of z[row, i] dN_a/dX_j
            let mut a = [[0.0; 4]; 4];
            let mut b = [[0.0; 4]; 4];
            for (node, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
                for i in 0..2 {
                    for j in 0..2 {
                        let target = if *ca == 0 { &mut a } else { &mut b };
                        target[2 * i + j][2 * ra + i] += geo.dn[g][node][j];
                    }
                }
            }
            let ma = mul4(&m, &a);
            let mb = mul4(&m, &b);
            for r in 0..4 {
                for c in 0..4 {
                    let (mut s0, mut s1) = (0.0, 0.0);
                    for q in 0..4 {
                        s0 += a[q][r] * ma[q][c] + b[q][r] * mb[q][c];
                        s1 += a[q][r] * mb[q][c];
                    }
                    p0[r][c] += geo.w[g] * s0;
                    p1[r][c] += geo.w[g] * s1;
                }
            }
        }
        RowForm { p0, p1 }
    }

    /// `sum_g w_g |e_g|^2` of the mode whose phase step per column is `phase = e^(i theta)`,
    /// with node rows `lower`, `upper`.
    #[inline]
    pub(crate) fn value(&self, lower: &[C64; 2], upper: &[C64; 2], phase: C64) -> f64 {
        let z = [lower[0], lower[1], upper[0], upper[1]];
        // z^H P z from the products conj(z_r) z_c of r <= c (P0 symmetric)
        let mut q0 = 0.0;
        let mut q1 = C64::new(0.0, 0.0);
        for r in 0..4 {
            let d = z[r].norm_sqr();
            q0 += self.p0[r][r] * d;
            q1 += self.p1[r][r] * d;
            for c in r + 1..4 {
                let w = z[r].conj() * z[c];
                q0 += 2.0 * self.p0[r][c] * w.re;
                q1 += w * self.p1[r][c] + w.conj() * self.p1[c][r];
            }
        }
        q0 + 2.0 * (phase * q1).re
    }
}

fn mul4(x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..4).map(|q| x[r][q] * y[q][c]).sum()))
}

/// The element geometry of every row (`None` for a degenerate row).
pub(crate) fn row_geometry(mesh: &BlockMesh) -> Vec<Option<Geo>> {
    (0..mesh.ny)
        .map(|j| Geo::new(&mesh.row_corners(j)))
        .collect()
}

/// Period-mean dissipation factor of each mode, `d(omega_k) = sum_i |beta_i|^2 / (2 G_i
/// tau_i)` with `beta_i = 2 G_i i omega tau_i / (1 + i omega tau_i)` (W/m^3 per unit `|e|^2`).
pub(crate) fn mode_factors(
    modes: usize,
    branches: &[(f64, f64)],
    omega: &dyn Fn(usize) -> f64,
) -> Vec<f64> {
    (0..modes)
        .map(|k| {
            let om = omega(k);
            branches
                .iter()
                .map(|(g, tau)| {
                    let iwt = C64::new(0.0, om * tau);
                    (iwt / (1.0 + iwt) * (2.0 * g)).norm_sqr() / (2.0 * g * tau)
                })
                .sum()
        })
        .collect()
}

/// Period-mean modal dissipation density (W/m^3) of each element row, the mean over the loads
/// `(fs, fxs)` (vertical and horizontal force spectra, one per road offset): Parseval over the
/// modes (`k = 0` has no frequency, the Nyquist term is excluded, see the module doc),
/// streaming one mode at a time for all the loads. Also the strain measure of each mode over
/// the block, `sum_rows sum_Gauss |e|^2 w` with the Parseval weight (m^2; times `d(omega_k)`
/// it is the mode's dissipation per unit thickness), from which each branch's share follows
/// ([`branch_powers`]), and the modal node rows `[j][k]` of the first load's first `keep`
/// modes (the drawn fields; empty for `keep = 0`).
pub(crate) fn modal_row_dissipation(
    comp: &FaceCompliance,
    geos: &[Option<Geo>],
    loads: &[(&[C64], Option<&[C64]>)],
    factors: &[f64],
    keep: usize,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<[C64; 2]>>) {
    let nx = comp.nodes();
    let modes = loads.first().map_or(0, |l| l.0.len());
    let nyquist = nx.is_multiple_of(2).then_some(modes.saturating_sub(1));
    // the Parseval weight, and the mean over the loads
    let norm = 2.0 / (nx as f64 * nx as f64) / loads.len().max(1) as f64;
    let mut power = vec![0.0; geos.len()];
    let mut strain = vec![0.0; modes];
    let zero = C64::new(0.0, 0.0);
    let keep = keep.min(modes);
    let mut kept = if keep > 0 {
        vec![vec![[zero; 2]; keep]; comp.rows() + 1]
    } else {
        Vec::new()
    };
    let forms: Vec<Option<RowForm>> = geos.iter().map(|g| g.as_ref().map(RowForm::new)).collect();
    comp.for_each_mode_of(loads, |k, o, rows| {
        if o == 0 && k < keep {
            for (j, u) in rows.iter().enumerate() {
                kept[j][k] = *u;
            }
        }
        if k == 0 || Some(k) == nyquist {
            return;
        }
        let phase = C64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / nx as f64);
        for (j, form) in forms.iter().enumerate().take(rows.len() - 1) {
            let Some(form) = form else { continue };
            let s = form.value(&rows[j], &rows[j + 1], phase) * norm * nx as f64;
            strain[k] += s;
            power[j] += factors[k] * s / nx as f64;
        }
    });
    let density = power
        .iter()
        .zip(geos)
        .map(|(p, g)| g.as_ref().map_or(0.0, |g| p / g.vol))
        .collect();
    (density, strain, kept)
}

/// The modal dissipation (W/m) of each branch `(G, tau)` from the strain measure of each mode
/// ([`modal_row_dissipation`]).
pub(crate) fn branch_powers(
    strain: &[f64],
    branches: &[(f64, f64)],
    omega: &dyn Fn(usize) -> f64,
) -> Vec<f64> {
    branches
        .iter()
        .map(|(g, tau)| {
            strain
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let iwt = C64::new(0.0, omega(k) * tau);
                    s * (iwt / (1.0 + iwt) * (2.0 * g)).norm_sqr() / (2.0 * g * tau)
                })
                .sum()
        })
        .collect()
}

/// `x - 2 (1 - e^-x) + (1 - e^-2x) / 2` without cancellation (`tau` times it is
/// `int_0^dt (1 - e^-s/tau)^2 ds`, `x = dt / tau`).
fn f3(x: f64) -> f64 {
    if x < 1e-3 {
        x * x * x * (1.0 / 3.0 + x * (-0.25 + x * (7.0 / 60.0 - x / 24.0)))
    } else {
        x + 2.0 * (-x).exp_m1() - 0.5 * (-2.0 * x).exp_m1()
    }
}

/// `(1 - e^-x) - (1 - e^-2x) / 2` without cancellation (`tau` times it is
/// `int_0^dt e^-s/tau (1 - e^-s/tau) ds`).
fn f2(x: f64) -> f64 {
    if x < 1e-3 {
        x * x * (0.5 + x * (-0.5 + x * (7.0 / 24.0 - x / 8.0)))
    } else {
        -(-x).exp_m1() + 0.5 * (-2.0 * x).exp_m1()
    }
}

/// Lanes of the time-domain check: the deviator components `xx`, `yy`, `xy` at the four Gauss
/// points (`zz = -(xx + yy)` follows by linearity).
const LANES: usize = 12;

/// Relaxation times after which a branch's start is forgotten in the time-domain check
/// (`exp(-40)` = 4e-18).
const MEMORY: f64 = 40.0;

/// The strain increments `de[m][lane]` (deviator `xx`, `yy`, `xy` at the four Gauss points)
/// mapped to lanes whose plain sum of squares is the deviator's weighted square norm: with
/// `s = xx + yy` and `d = xx - yy`, `xx^2 + yy^2 + zz^2 + 2 xy^2` (`zz = -(xx + yy)`) is
/// `1.5 s^2 + 0.5 d^2 + 2 xy^2`, and each Gauss point's lanes carry the root of its weight
/// `w[gp]`. The map is linear, so a branch's overstress history in these lanes is the same
/// map of its overstress history, and the dissipation is the plain sum over lanes. Returns the
/// mapped increments and their square sum over steps and lanes (the `dd` of
/// [`branch_dissipation`], the same for every branch).
fn norm_lanes(de: &[[f64; LANES]], w: &[f64; 4]) -> (Vec<Normed>, f64) {
    let (cs, cd, cx) = (1.5f64.sqrt(), 0.5f64.sqrt(), 2.0f64.sqrt());
    let lanes: Vec<Normed> = de
        .iter()
        .map(|d| {
            let mut e = [[0.0; 4]; 3];
            for gp in 0..4 {
                let r = w[gp].sqrt();
                let (xx, yy, xy) = (d[3 * gp], d[3 * gp + 1], d[3 * gp + 2]);
                e[0][gp] = r * cs * (xx + yy);
                e[1][gp] = r * cd * (xx - yy);
                e[2][gp] = r * cx * xy;
            }
            e
        })
        .collect();
    let dd = lanes.iter().flatten().flatten().map(|d| d * d).sum();
    (lanes, dd)
}

/// The lanes of [`norm_lanes`]: `[s, d, xy][gauss point]`, four to a vector register.
type Normed = [[f64; 4]; 3];

/// Mean dissipation rate of one Maxwell branch `(G, tau)` driven by the periodic strain
/// histories whose increments over each step are `de[m][lane]` in the lanes of
/// [`norm_lanes`] (step `dt`, the strain linear within each step), with `dd` the sum of
/// `de[m][lane]^2` over steps and lanes: the periodic solution of `dq/dt + q/tau = 2 G de/dt`
/// by the exponential recursion, `int q:q dt / (2 G tau)` integrated exactly over each step
/// (W/m^3 times the weights' m^2).
#[inline(always)]
fn branch_dissipation(de: &[Normed], dd: f64, g: f64, tau: f64, dt: f64) -> f64 {
    let n = de.len();
    let x = dt / tau;
    let a = (-x).exp();
    // q(end) = a q0 + 2 G de (1 - a) / x
    let gain = 2.0 * g * (-(-x).exp_m1()) / x;
    let mut q = [[0.0; 4]; 3];
    // the periodic start: a branch forgets its state within a few tens of relaxation times,
    // so a fast one needs only the period's last `MEMORY` relaxation times (a^k below 1e-17)
    let k = if x * n as f64 > MEMORY {
        ((MEMORY / x).ceil() as usize).min(n)
    } else {
        n
    };
    for d in &de[n - k..] {
        for grp in 0..3 {
            for l in 0..4 {
                q[grp][l] = a * q[grp][l] + gain * d[grp][l];
            }
        }
    }
    if k == n {
        // periodic: q0 = a^n q0 + Y  ->  q0 = Y / (1 - a^n)
        let one_minus = -(-(n as f64) * x).exp_m1();
        for v in q.iter_mut().flatten() {
            *v = if one_minus > 0.0 { *v / one_minus } else { 0.0 };
        }
    }
    let i2 = 0.5 * (-(-2.0 * x).exp_m1());
    let (c2, c3) = (f2(x), f3(x));
    // the forced part's amplitude per unit de: B = 2 G tau de / dt = 2 G de / x; per step
    // q0^2 k1 + q0 de k2 + de^2 k3, summed over steps as two lane sums and `dd`
    let bf = 2.0 * g / x;
    let (k1, k2, k3) = (i2, 2.0 * bf * c2, bf * bf * c3);
    // the twelve lanes as three groups of four, each group one vector register on a wide
    // unit: three independent recursions in flight, and no spill of the sums
    let mut qq = [[0.0; 4]; 3];
    let mut qd = [[0.0; 4]; 3];
    for d in de {
        for grp in 0..3 {
            for l in 0..4 {
                qq[grp][l] += q[grp][l] * q[grp][l];
                qd[grp][l] += q[grp][l] * d[grp][l];
                q[grp][l] = a * q[grp][l] + gain * d[grp][l];
            }
        }
    }
    let (sqq, sqd) = (
        qq.iter().flatten().sum::<f64>(),
        qd.iter().flatten().sum::<f64>(),
    );
    let total = k1 * sqq + k2 * sqd + k3 * dd;
    total / (2.0 * g) / (n as f64 * dt)
}

/// The summed [`branch_dissipation`] of `branches`, as a [`pulp::WithSimd`] operation: its
/// body is compiled for each vector unit and run on the widest the processor has.
struct BranchSum<'a> {
    de: &'a [Normed],
    dd: f64,
    branches: &'a [(f64, f64)],
    dt: f64,
}

impl pulp::WithSimd for BranchSum<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        self.branches
            .iter()
            .map(|(g, tau)| branch_dissipation(self.de, self.dd, *g, *tau, self.dt))
            .sum()
    }
}

/// Time-domain dissipation density (W/m^3) of each element row flagged in `rows_checked` (0
/// for the others; see the module doc) from the modal node rows of every road offset,
/// `offsets[o][j][k]` (all modes of `comp`'s face, transformed back by
/// [`FaceCompliance::inverse`]), with `offsets.len()` road offsets per node spacing `h`, the
/// branches `(G_i, tau_i)` and the sliding velocity `v`.
pub(crate) fn time_domain_dissipation(
    comp: &FaceCompliance,
    geos: &[Option<Geo>],
    offsets: &[&[Vec<[C64; 2]>]],
    h: f64,
    v: f64,
    branches: &[(f64, f64)],
    rows_checked: &[bool],
) -> Vec<f64> {
    let nx = comp.nodes();
    let r = offsets.len();
    let dt = h / (r as f64 * v);
    // the real displacements of node row `j` of road offset `o`, `[x, y]` per column: two
    // inverse transforms per node row (the strains follow in real space, element by element,
    // from the same linear map as the modal strains: the same values, six times fewer
    // transforms than one per strain component and Gauss point)
    let real_row = |o: usize, j: usize| -> Vec<[f64; 2]> {
        let [x, y] = [0, 1].map(|c| comp.inverse(offsets[o][j].iter().map(|m| m[c]).collect()));
        x.into_iter().zip(y).map(|(x, y)| [x, y]).collect()
    };
    // the last node row transformed, per offset (the upper row of one element row is the
    // lower one of the next)
    let mut last: Vec<Option<(usize, Vec<[f64; 2]>)>> = vec![None; r];
    let arch = pulp::Arch::new();
    let mut series = vec![[0.0; LANES]; r * nx];
    let mut density = Vec::with_capacity(geos.len());
    for (j, geo) in geos.iter().enumerate() {
        let Some(geo) = geo.as_ref().filter(|_| rows_checked[j]) else {
            density.push(0.0);
            continue;
        };
        for (o, kept) in last.iter_mut().enumerate() {
            let lower = match kept.take() {
                Some((k, u)) if k == j => u,
                _ => real_row(o, j),
            };
            let upper = real_row(o, j + 1);
            for i in 0..nx {
                let mut u = [0.0; 8];
                for (a, (ra, ca)) in ELEMENT_NODES.iter().enumerate() {
                    let row = if *ra == 0 { &lower } else { &upper };
                    let node = row[(i + ca) % nx];
                    u[2 * a] = node[0];
                    u[2 * a + 1] = node[1];
                }
                let grads = geo.grads(&u);
                // the history of the Gauss point in column 0: offset o of column -m
                let m = (nx - i) % nx;
                let lanes = &mut series[m * r + o];
                for (g, hg) in grads.iter().enumerate() {
                    let tr = (hg[0][0] + hg[1][1]) / 3.0;
                    lanes[3 * g] = hg[0][0] - tr;
                    lanes[3 * g + 1] = hg[1][1] - tr;
                    lanes[3 * g + 2] = 0.5 * (hg[0][1] + hg[1][0]);
                }
            }
            *kept = Some((j + 1, upper));
        }
        let n = series.len();
        let de: Vec<[f64; LANES]> = (0..n)
            .map(|m| std::array::from_fn(|l| series[(m + 1) % n][l] - series[m][l]))
            .collect();
        let (de, dd) = norm_lanes(&de, &geo.w);
        // compiled for the widest vector unit the processor has (the lanes' recursions are
        // independent, so the sums are the same in every order of evaluation)
        let power: f64 = arch.dispatch(BranchSum {
            de: &de,
            dd,
            branches,
            dt,
        });
        density.push(power / geo.vol);
    }
    density
}

/// Most node columns of the drawn block: a wider face is drawn from the first
/// `DRAW_COLUMNS / 2` modes of its solution on `DRAW_COLUMNS` columns (its low-pass, the most a
/// view of that many columns can show without aliasing).
pub const DRAW_COLUMNS: usize = 4096;

/// The drawn fields of one state from its modal node rows `rows[j][k]` (the first `modes` of
/// the face's modes, all node rows): the node displacements of `cols` columns (index
/// `j cols + i`, the clamped top row zero) and the instantaneous bulk dissipation density
/// (W/m^3) of each drawn element (index `j cols + i`), from the strain at the element centre:
/// per branch the Maxwell overstress of every mode, back to the columns by an inverse
/// transform.
pub(crate) fn drawn_fields(
    geos: &[Option<Geo>],
    rows: &[Vec<[C64; 2]>],
    nx: usize,
    cols: usize,
    branches: &[(f64, f64)],
    omega: &dyn Fn(usize) -> f64,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let ny = geos.len();
    let (_, c2r) = real_fft(cols);
    let keep = cols / 2 + 1;
    let inverse = |values: &dyn Fn(usize) -> C64| -> Vec<f64> {
        let mut spec = c2r.make_input_vec();
        for (k, s) in spec.iter_mut().enumerate() {
            *s = if k < rows[0].len() {
                values(k)
            } else {
                C64::new(0.0, 0.0)
            };
        }
        spec[0].im = 0.0;
        if cols.is_multiple_of(2) {
            spec[keep - 1].im = 0.0;
        }
        let mut out = c2r.make_output_vec();
        with_scratch(c2r.get_scratch_len(), |scratch| {
            let _ = c2r.process_with_scratch(&mut spec, &mut out, scratch);
        });
        out.iter().map(|v| v / nx as f64).collect()
    };
    let mut field = vec![[0.0; 2]; cols * (ny + 1)];
    for (j, row) in rows.iter().enumerate().take(ny) {
        for c in 0..2 {
            let v = inverse(&|k| row[k][c]);
            for (i, x) in v.iter().enumerate() {
                field[j * cols + i][c] = *x;
            }
        }
    }
    let mut now = vec![0.0; cols * ny];
    if branches.is_empty() {
        return (field, now);
    }
    let modes = rows[0].len().min(keep);
    for (j, geo) in geos.iter().enumerate() {
        let Some(geo) = geo else { continue };
        // centre strain deviator (xx, yy, xy) of each mode
        let e: Vec<[C64; 3]> = (0..modes)
            .map(|k| {
                let (hr, hi) = modal_grads(geo, &rows[j][k], &rows[j + 1][k], nx, k);
                let h = |a: usize, b: usize| {
                    C64::new(
                        hr.iter().map(|g| g[a][b]).sum::<f64>() / 4.0,
                        hi.iter().map(|g| g[a][b]).sum::<f64>() / 4.0,
                    )
                };
                let d = deviator([[h(0, 0), h(0, 1)], [h(1, 0), h(1, 1)]]);
                [d[0], d[1], d[3]]
            })
            .collect();
        let row = &mut now[j * cols..(j + 1) * cols];
        for (gi, tau) in branches {
            let q: Vec<Vec<f64>> = (0..3)
                .map(|c| {
                    inverse(&|k| {
                        if k >= modes {
                            return C64::new(0.0, 0.0);
                        }
                        let iwt = C64::new(0.0, omega(k) * tau);
                        iwt / (1.0 + iwt) * (2.0 * gi) * e[k][c]
                    })
                })
                .collect();
            for (i, d) in row.iter_mut().enumerate() {
                let (xx, yy, xy) = (q[0][i], q[1][i], q[2][i]);
                let zz = -(xx + yy);
                *d += (xx * xx + yy * yy + zz * zz + 2.0 * xy * xy) / (2.0 * gi * tau);
            }
        }
    }
    (field, now)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform deviates in [-0.5, 0.5) from a fixed seed (a linear congruential generator).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The row form against the Gauss-point strains it stands for, on a graded (non-square)
    /// element and random complex node rows of several modes.
    #[test]
    fn row_form_is_the_gauss_point_sum() {
        let geo = Geo::new(&[[0.0, 0.0], [0.3, 0.0], [0.3, 0.55], [0.0, 0.55]]).unwrap();
        let form = RowForm::new(&geo);
        let mut next = uniform(7);
        let nx = 37;
        for k in [1usize, 5, 18] {
            let lower = [C64::new(next(), next()), C64::new(next(), next())];
            let upper = [C64::new(next(), next()), C64::new(next(), next())];
            let e = modal_strain(&geo, &lower, &upper, nx, k);
            let direct: f64 = (0..4).map(|g| norm2(&e[g]) * geo.w[g]).sum();
            let theta = 2.0 * std::f64::consts::PI * k as f64 / nx as f64;
            let formed = form.value(&lower, &upper, C64::from_polar(1.0, theta));
            assert!(
                (formed / direct - 1.0).abs() < 1e-12,
                "mode {k}: {formed} against {direct}"
            );
        }
    }

    /// The lanes' plain square sum against the weighted deviator norm it stands for
    /// (`xx^2 + yy^2 + zz^2 + 2 xy^2` per Gauss point, `zz = -(xx + yy)`), on random lanes.
    #[test]
    fn norm_lanes_carry_the_deviator_norm() {
        let mut next = uniform(11);
        let w = [0.3, 0.05, 1.7, 0.9];
        let de: Vec<[f64; LANES]> = (0..5).map(|_| std::array::from_fn(|_| next())).collect();
        for (d, e) in de.iter().zip(norm_lanes(&de, &w).0) {
            let direct: f64 = (0..4)
                .map(|g| {
                    let (xx, yy, xy) = (d[3 * g], d[3 * g + 1], d[3 * g + 2]);
                    w[g] * (xx * xx + yy * yy + (xx + yy) * (xx + yy) + 2.0 * xy * xy)
                })
                .sum();
            let mapped: f64 = e.iter().flatten().map(|v| v * v).sum();
            assert!(
                (mapped / direct - 1.0).abs() < 1e-13,
                "{mapped} vs {direct}"
            );
        }
    }

    /// The exact step integrals against fine quadrature, across the cancellation threshold.
    #[test]
    fn step_integrals_match_quadrature() {
        for x in [1e-6, 5e-4, 1e-3, 2e-3, 0.1, 1.0, 7.0] {
            let n = 200_000;
            let (mut i2, mut i3) = (0.0, 0.0);
            for m in 0..n {
                let s = (m as f64 + 0.5) / n as f64 * x;
                let a = (-s).exp();
                i2 += a * (1.0 - a) * x / n as f64;
                i3 += (1.0 - a) * (1.0 - a) * x / n as f64;
            }
            assert!((f2(x) / i2 - 1.0).abs() < 1e-6, "f2({x}) {} vs {i2}", f2(x));
            assert!((f3(x) / i3 - 1.0).abs() < 1e-6, "f3({x}) {} vs {i3}", f3(x));
        }
    }

    /// A sinusoidal strain history (`xx` at one Gauss point of unit weight) through one
    /// branch: the mean dissipation tends to the frequency-domain value as the step falls, with
    /// second order (the `zz = -xx` lane counts too: twice the single component).
    #[test]
    fn branch_dissipation_converges_to_the_loss_modulus() {
        let (g, tau) = (3.0e6, 1.0e-3);
        let omega = 2.0 * std::f64::consts::PI * 300.0;
        let exact = {
            let iwt = C64::new(0.0, omega * tau);
            // |q|^2 / (2 G tau) with the amplitude 1, mean of a sinusoid: half; xx and zz
            2.0 * 0.5 * (iwt / (1.0 + iwt) * (2.0 * g)).norm_sqr() / (2.0 * g * tau)
        };
        let mut errs = Vec::new();
        for n in [16usize, 32, 64] {
            let dt = 2.0 * std::f64::consts::PI / omega / n as f64;
            let s: Vec<[f64; LANES]> = (0..n)
                .map(|m| {
                    let mut l = [0.0; LANES];
                    l[0] = (omega * m as f64 * dt).cos();
                    l
                })
                .collect();
            let w = [1.0, 0.0, 0.0, 0.0];
            let de: Vec<[f64; LANES]> = (0..n)
                .map(|m| std::array::from_fn(|l| s[(m + 1) % n][l] - s[m][l]))
                .collect();
            let (de, dd) = norm_lanes(&de, &w);
            errs.push((branch_dissipation(&de, dd, g, tau, dt) / exact - 1.0).abs());
        }
        assert!(errs[2] < 2e-3, "{errs:?}");
        let order = (errs[1] / errs[2]).log2();
        assert!(order > 1.8, "order {order}: {errs:?}");
    }
}
