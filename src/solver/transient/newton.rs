//! The Newton step of the time-stepped solver: assembly of the residual and tangent (elements,
//! contact, plate), semi-smooth Newton with backtracking and the step limit, reuse of the
//! factorisation (also across a whole-column shift), the sliding predictor, and the adaptive
//! cut-back of a failed step ([`Solver::advance`]).

use super::*;

impl Solver<'_> {
    pub(super) fn elem_u(&self, x: &[f64], e: usize) -> [f64; 8] {
        let mut u = [0.0; 8];
        for (k, d) in self.edofs[e].iter().enumerate() {
            if let Some(d) = d {
                u[k] = x[*d];
            }
        }
        u
    }

    /// Current position of bottom node `i`.
    pub(super) fn node_pos(&self, x: &[f64], i: usize) -> (f64, f64) {
        (i as f64 * self.mesh.h() + x[2 * i], self.y0 + x[2 * i + 1])
    }

    /// The contact terms of bottom node `i` at `x`, road shift `s`, and the abscissa the gap is
    /// measured at: the current position (normal gap to the road), or with
    /// [`Solver::linear_contact`] the reference position (vertical gap, [`node_terms_linear`]).
    pub(super) fn contact_terms(&self, x: &[f64], i: usize, s: f64) -> (f64, NodeTerms) {
        let (px, py) = self.node_pos(x, i);
        let mu = x[self.mesh.first_multiplier() + i];
        if self.linear_contact {
            let xr = i as f64 * self.mesh.h();
            (xr, node_terms_linear(&self.road, xr, py, mu, s, self.e_ref))
        } else {
            (px, node_terms(&self.road, px, py, mu, s, self.e_ref))
        }
    }

    /// Residual (into `self.r`) and, with `tangent`, matrix values (into `self.vals`) at `x` for
    /// the step with factors `m`, road shift `s`, plate force `load` (N/m). Returns the active
    /// set.
    pub(super) fn assemble(
        &mut self,
        x: &[f64],
        m: &MatStep,
        s: f64,
        load: f64,
        tangent: bool,
    ) -> Vec<bool> {
        let mut r = std::mem::take(&mut self.r);
        let mut vals = std::mem::take(&mut self.vals);
        r.iter_mut().for_each(|v| *v = 0.0);
        vals.clear();
        let mut fint = 0.0f64;
        let hn = 4 * m.nstate();
        let nx = self.mesh.nx;
        for e in 0..self.edofs.len() {
            let u = self.elem_u(x, e);
            let geo = &self.geo[e / nx];
            let hist = &self.hist[e * hn..(e + 1) * hn];
            let d = &self.edofs[e];
            if tangent {
                let (f, k) = match &self.p_el {
                    Some(p) => residual_tangent_mixed(geo, m, &u, hist, p[e]),
                    None => residual_tangent(geo, m, &u, hist),
                };
                fint = f.iter().fold(fint, |a, b| a.max(b.abs()));
                for a in 0..8 {
                    if let Some(da) = d[a] {
                        r[da] += f[a];
                        for b in 0..8 {
                            if d[b].is_some() {
                                vals.push(k[a][b]);
                            }
                        }
                    }
                }
            } else {
                let f = residual(geo, m, &u, hist, None);
                fint = f.iter().fold(fint, |a, b| a.max(b.abs()));
                for a in 0..8 {
                    if let Some(da) = d[a] {
                        r[da] += f[a];
                    }
                }
            }
        }
        r[self.mesh.plate_dof()] += load;
        let c0 = self.mesh.first_multiplier();
        let mut active = vec![false; nx];
        for (i, act) in active.iter_mut().enumerate() {
            let (px, py) = self.node_pos(x, i);
            let (_, mut t) = self.contact_terms(x, i, s);
            if let Some(fr) = &self.fric {
                let f = fr.at_node(i, &t, [px, py], self.mesh.h(), self.y0, self.e_ref);
                for a in 0..2 {
                    t.r[a] += f.r[a];
                    t.k_um[a] += f.k_um[a];
                    for b in 0..2 {
                        t.k_uu[a][b] += f.k_uu[a][b];
                    }
                }
            }
            if self.fric.is_none() {
                // Symmetric form of the frictionless contact rows: the complementarity row
                // negated (then `d C / d x = d r / d mu`), and an inactive node's multiplier
                // row `-E_ref mu` decoupled: its Newton update is `mu -> 0` whatever `x` does,
                // so its force `-lambda n` (linear in `mu`) and that column are dropped from
                // the force rows, which gives the same Newton step.
                t.rc = -t.rc;
                t.k_mu = [-t.k_mu[0], -t.k_mu[1]];
                t.k_mm = -t.k_mm;
                if !t.active {
                    t.r = [0.0, 0.0];
                    t.k_um = [0.0, 0.0];
                }
            }
            r[2 * i] += t.r[0];
            r[2 * i + 1] += t.r[1];
            r[c0 + i] += t.rc;
            *act = t.active;
            if tangent {
                vals.extend_from_slice(&[
                    t.k_uu[0][0],
                    t.k_uu[0][1],
                    t.k_uu[1][0],
                    t.k_uu[1][1],
                    t.k_um[0],
                    t.k_um[1],
                    t.k_mu[0],
                    t.k_mu[1],
                    t.k_mm,
                ]);
            }
        }
        self.r = r;
        self.vals = vals;
        self.fint_max = fint;
        active
    }

    /// Newton for one (sub)step; on success `self.x` holds the solution. Returns the relative
    /// residual sequence (`|R|_inf / (p0 h)`).
    ///
    /// Convergence, with the active set unchanged over the last iteration, when
    /// * `|R|_inf <= max(tol * max(p0 h, f_int), R_floor)`: `f_int` is the largest internal
    ///   nodal force of an element (the force scale of the step: local pressures on a rough road
    ///   reach many times `p0`), `R_floor = 8 eps (K + E_ref) (h + L s_max)` the round-off level
    ///   of the residual (an `eps` relative error of a node position moves the contact row by
    ///   `E_ref eps L s_max`, the volumetric stress of an element by `K eps`), so that a tolerance
    ///   below what double precision resolves (low `p0`, stiff `K`) cannot stall the run; or
    /// * the residual stagnates at round-off: `|R|_inf <= 1000` times that tolerance while the
    ///   last update was below `1e-10` of the displacements.
    ///
    /// With Jacobian reuse the last factorisation is kept (across iterations and steps) while it
    /// contracts the residual by at least 10x per iteration and the active set is the one it was
    /// factorised with; otherwise (and always without reuse) the exact tangent is refactorised,
    /// which makes the iteration quadratic.
    ///
    /// Divergence: see [`DIVERGENCE_ITERATIONS`].
    ///
    /// Semi-smooth steps: an iteration that changes the contact active set is accepted as it is
    /// (no backtracking: the residual of the complementarity function is not smooth across the
    /// change, and the full step is the one that predicts the new active set). The iteration
    /// budget `max_newton_iterations` counts the iterations since the last active-set change, so
    /// that a contact zone that grows node by node over a load step is not cut back while each
    /// active set converges quadratically; at most `2 max_newton_iterations` in all.
    pub(super) fn newton(
        &mut self,
        m: &MatStep,
        s: f64,
        load: f64,
    ) -> Result<Vec<f64>, NewtonFail> {
        let mut x = self.x.clone();
        let mut trace = Vec::new();
        // the active set of the last converged state: a start that is already converged with
        // the same contact set is accepted after one assembly
        let mut prev_active: Option<Vec<bool>> = self.committed_active.clone();
        let mut prev: Option<(Vec<f64>, Vec<f64>, f64, bool)> = None; // (x, dx, |r|_2, fresh)
        // mixed Newton (finite strain): (pressures used at the last point, displacement
        // pressures there, their linear change along dx)
        let mut p_prev: Option<(Vec<f64>, Vec<f64>, Vec<f64>)> = None;
        let mut backtracks = 0;
        let mut last = f64::NAN;
        // smallest relative residual of the iteration so far (divergence test)
        let mut best = f64::INFINITY;
        let mut stale = 0usize;
        let mut last_dx = f64::INFINITY;
        let mut force_fresh = !self.reuse;
        let mut settled = 0usize;
        let mut total = 0usize;
        // how often each node's contact status changed (the message of a contact set that
        // never settles names the node that changed most)
        let mut flips = vec![0u32; self.mesh.nx];
        // the committed state as the other start of a sliding (sub)step (see `advance`)
        let mut plain_start = self.plain_start.take();
        loop {
            if settled >= self.max_it || total >= 2 * self.max_it {
                break;
            }
            total += 1;
            if self.cancel.load(Ordering::Relaxed) {
                return Err(NewtonFail::Cancelled);
            }
            let ta = Instant::now();
            let mut fresh = force_fresh || self.lu_active.is_none() || stale >= 6;
            let mut active = self.assemble(&x, m, s, load, fresh);
            if !fresh && !self.lu_matches(&active) {
                fresh = true;
                active = self.assemble(&x, m, s, load, true);
            }
            self.stats.assembly_seconds += ta.elapsed().as_secs_f64();
            // (an inverted element counts as an infinite residual, so that the backtracking
            // below pulls the iterate back towards `J > 0` instead of factorising a NaN tangent)
            let ninf = max_residual(&self.r);
            // (taken at the first assembly, the guess's, and only there)
            if let Some((xs, shift, p)) = plain_start.take()
                && ninf > SUSPECT_START * self.fref
            {
                // a suspect travelling-wave guess: the committed state starts instead where its
                // residual is far smaller (either way the next pass assembles the chosen start)
                let plain = self.start_residual(&xs, m, s, load);
                if PLAIN_START_GAIN * plain < ninf {
                    x = xs;
                    self.lu_shift = shift;
                    self.p_el = p;
                    self.stats.plain_starts += 1;
                }
                continue;
            }
            let n2 = self.r.iter().map(|v| v * v).sum::<f64>().sqrt();
            let same = prev_active.as_ref() == Some(&active);
            if let Some(pa) = prev_active.as_ref().filter(|pa| pa.len() == active.len()) {
                for (c, (a, b)) in flips.iter_mut().zip(pa.iter().zip(&active)) {
                    *c += u32::from(a != b);
                }
            }
            let grew = !ninf.is_finite() || prev.as_ref().is_some_and(|p| n2 > p.2);
            if grew && let Some((xp, dx, _, was_fresh)) = &prev {
                if !*was_fresh {
                    // a stale Jacobian overshot: redo the step from the last point, fresh
                    x = xp.clone();
                    if let (Some(p), Some((p0, _, _))) = (&mut self.p_el, &p_prev) {
                        p.copy_from_slice(p0);
                    }
                    prev = None;
                    force_fresh = true;
                    continue;
                }
                // a grown residual: up to 4 halvings; an inverted element: up to 8 (the
                // iterate is pulled back until every element has `J > 0` again)
                if (same && backtracks < 4) || (!ninf.is_finite() && backtracks < 8) {
                    backtracks += 1;
                    let a = 0.5f64.powi(backtracks);
                    x = xp.iter().zip(dx).map(|(p, d)| p + a * d).collect();
                    if let (Some(p), Some((_, b, sl))) = (&mut self.p_el, &p_prev) {
                        for ((p, b), sl) in p.iter_mut().zip(b).zip(sl) {
                            *p = b + a * sl;
                        }
                    }
                    continue;
                }
            }
            if !ninf.is_finite() {
                return Err(NewtonFail::Failed(
                    "non-finite residual (an inverted element, J <= 0)".into(),
                ));
            }
            let ratio = ninf / self.fref / last;
            last = ninf / self.fref;
            best = best.min(last);
            if total >= DIVERGENCE_ITERATIONS && last > DIVERGENCE_FACTOR * best {
                self.lu_active = None;
                return Err(NewtonFail::Failed(format!(
                    "diverging: relative residual {last:.3e} after {total} iterations, {:.0} times \
                     the smallest one seen ({best:.3e})",
                    last / best
                )));
            }
            trace.push(last);
            self.stats.newton_iterations += 1;
            settled = if same { settled + 1 } else { 0 };
            let tol_abs = (self.tol * self.fref.max(self.fint_max)).max(self.floor);
            let stagnated = ninf <= 1e3 * tol_abs && last_dx <= 1e-10;
            if (ninf <= tol_abs || stagnated) && same {
                self.x = x;
                self.committed_active = Some(active);
                return Ok(trace);
            }
            if !fresh && ratio > 0.1 && self.reuse {
                // slow contraction: refactorise here
                active = self.assemble(&x, m, s, load, true);
                fresh = true;
            }
            backtracks = 0;
            let mut dx: Vec<f64> = self.r.iter().map(|v| -v).collect();
            let tl = Instant::now();
            let solved = if fresh {
                let vals = std::mem::take(&mut self.vals);
                let tf = Instant::now();
                let f = self.lu.factor(&vals);
                self.stats.factor_seconds += tf.elapsed().as_secs_f64();
                self.vals = vals;
                self.lu_active = f.is_ok().then(|| active.clone());
                self.lu_shift = 0;
                f.and_then(|_| self.lu.solve(&mut dx))
            } else {
                self.stale_solve(&mut dx)
            };
            self.stats.linear_seconds += tl.elapsed().as_secs_f64();
            solved.map_err(NewtonFail::Failed)?;
            if fresh {
                self.stats.factorisations += 1;
                stale = 0;
            } else {
                stale += 1;
            }
            if dx.iter().any(|v| !v.is_finite()) {
                self.lu_active = None;
                return Err(NewtonFail::Failed(
                    "singular tangent (non-finite update)".into(),
                ));
            }
            let nu = self.mesh.first_multiplier();
            let umax = x[..nu].iter().fold(0.0f64, |a, b| a.max(b.abs()));
            let dmax = dx[..nu].iter().fold(0.0f64, |a, b| a.max(b.abs()));
            last_dx = dmax / umax.max(1e-300);
            // step limit (see [`MAX_UPDATE`])
            let lim = MAX_UPDATE * self.mesh.h();
            if dmax > lim {
                let sc = lim / dmax;
                for d in dx.iter_mut() {
                    *d *= sc;
                }
            }
            let xn: Vec<f64> = x.iter().zip(&dx).map(|(a, b)| a + b).collect();
            if let Some(used) = self.p_el.take() {
                // the condensed pressure update p <- K (theta_bar - 1) + K D theta_bar dx
                let (b, sl) = self.element_pressures(&x, Some(&dx));
                self.p_el = Some(b.iter().zip(&sl).map(|(b, s)| b + s).collect());
                p_prev = Some((used, b, sl));
            }
            prev = Some((x, dx, n2, fresh));
            x = xn;
            prev_active = Some(active);
            force_fresh = !self.reuse;
        }
        self.lu_active = None;
        Err(NewtonFail::Failed(format!(
            "{total} iterations ({settled} with a settled contact set), relative residual \
             {last:.3e}{}",
            self.unsettled_context(&x, s, &flips)
        )))
    }

    /// Where a contact set that never settled kept changing: the node whose contact status
    /// changed most often in the failed iteration (at least [`UNSETTLED_FLIPS`] times), its
    /// position in the profile's abscissa and the road slope there, and how many nodes kept
    /// changing. Empty when no node changed that often.
    fn unsettled_context(&self, x: &[f64], s: f64, flips: &[u32]) -> String {
        let Some((i, &n)) = flips.iter().enumerate().max_by_key(|(_, c)| **c) else {
            return String::new();
        };
        if n < UNSETTLED_FLIPS {
            return String::new();
        }
        let l = self.mesh.length;
        let (px, _) = self.contact_terms(x, i, s);
        let xr = (px - s).rem_euclid(l);
        let slope = self.road.eval(xr).1;
        let others = flips.iter().filter(|c| **c >= UNSETTLED_FLIPS).count() - 1;
        format!(
            "; the contact set never settled: the node at x = {:.6} m (road slope {slope:+.2}) \
             changed its contact status {n} times{}",
            self.x0 + xr,
            if others > 0 {
                format!(", {others} more nodes {UNSETTLED_FLIPS} times or more")
            } else {
                String::new()
            }
        )
    }

    /// The dof a value of dof `d` moves to when the state is shifted by `k` node columns along
    /// `x` (periodic): displacements and multipliers of column `i` go to column `i + k`, the
    /// plate dof stays.
    pub(super) fn shifted_dof(&self, d: usize, k: usize) -> usize {
        let nx = self.mesh.nx;
        let c0 = self.mesh.first_multiplier();
        if d < self.mesh.plate_dof() {
            let (node, c) = (d / 2, d % 2);
            let (j, i) = (node / nx, node % nx);
            2 * (j * nx + (i + k) % nx) + c
        } else if d >= c0 {
            c0 + (d - c0 + k) % nx
        } else {
            d
        }
    }

    /// Whether the current factorisation was made with the contact active set `active` (in the
    /// current, possibly shifted, numbering).
    pub(super) fn lu_matches(&self, active: &[bool]) -> bool {
        let nx = self.mesh.nx;
        self.lu_active.as_ref().is_some_and(|a| {
            a.len() == active.len() && (0..nx).all(|i| a[i] == active[(i + self.lu_shift) % nx])
        })
    }

    /// Solves with the current (stale) factorisation. In steady sliding every field is a wave
    /// travelling with the road, so after the predictor has shifted the state by `k` whole node
    /// columns the tangent is the factorised one `A` with its unknowns renumbered by the shift
    /// `sigma`: `B[sigma a][sigma b] = A[a][b]`. `B y = r` is then `A z = q` with
    /// `q_a = r_(sigma a)` and `y_(sigma b) = z_b`, so the factorisation serves the shifted
    /// state as well as the state it was made at (the mesh is uniform and periodic along `x`,
    /// so the renumbering maps the sparsity pattern onto itself).
    pub(super) fn stale_solve(&mut self, rhs: &mut [f64]) -> Result<(), String> {
        let k = self.lu_shift;
        if k == 0 {
            return self.lu.solve(rhs);
        }
        let n = rhs.len();
        let map: Vec<usize> = (0..n).map(|d| self.shifted_dof(d, k)).collect();
        let mut q: Vec<f64> = map.iter().map(|&m| rhs[m]).collect();
        self.lu.solve(&mut q)?;
        for (z, &m) in q.iter().zip(&map) {
            rhs[m] = *z;
        }
        Ok(())
    }

    /// Element pressures `K (theta_bar - 1)` at `x` (finite strain), and with `dx` the linear
    /// change `K D theta_bar dx` of each (the mixed Newton's pressure update).
    pub(super) fn element_pressures(&self, x: &[f64], dx: Option<&[f64]>) -> (Vec<f64>, Vec<f64>) {
        let k = self.base.k;
        let nx = self.mesh.nx;
        let mut base = Vec::with_capacity(self.edofs.len());
        let mut slope = Vec::with_capacity(if dx.is_some() { self.edofs.len() } else { 0 });
        for e in 0..self.edofs.len() {
            let geo = &self.geo[e / nx];
            let u = self.elem_u(x, e);
            let (t, _) = mean_dilatation(geo, &u, None);
            base.push(k * (t - 1.0));
            if let Some(dx) = dx {
                let du = self.elem_u(dx, e);
                let un: [f64; 8] = std::array::from_fn(|i| u[i] + du[i]);
                let (tn, quad) = mean_dilatation(geo, &un, Some(&du));
                slope.push(k * ((tn - t) - quad));
            }
        }
        (base, slope)
    }

    /// The largest residual entry at `x` for the step `m` to road shift `s` and plate force
    /// `load` (infinite where an element is inverted).
    fn start_residual(&mut self, x: &[f64], m: &MatStep, s: f64, load: f64) -> f64 {
        self.assemble(x, m, s, load, false);
        max_residual(&self.r)
    }

    /// Sliding predictor: the steady sliding state is a wave travelling with the road, so the
    /// nodal displacements and multipliers are shifted by `ds` along `x` (periodic, linear
    /// interpolation between node columns) as the Newton start of the next step. Only the
    /// initial guess changes; the history stays at the material points.
    pub(super) fn shift_guess(&mut self, ds: f64) {
        let nx = self.mesh.nx;
        let d = ds / self.mesh.h();
        let k = d.floor();
        let f = d - k;
        // a shift by whole columns maps the factorised tangent onto the shifted state
        // (`Solver::stale_solve`); after a fractional one the factorisation is used as it is
        // (an approximate tangent: the contraction test of `newton` decides)
        if f.abs() < 1e-9 || (1.0 - f).abs() < 1e-9 {
            let whole = d.round() as isize;
            self.lu_shift = (self.lu_shift as isize + whole).rem_euclid(nx as isize) as usize;
        }
        let k = k as isize;
        let src = |i: usize, m: isize| (i as isize - m).rem_euclid(nx as isize) as usize;
        let shift = |v: &[f64]| -> Vec<f64> {
            (0..nx)
                .map(|i| (1.0 - f) * v[src(i, k)] + f * v[src(i, k + 1)])
                .collect()
        };
        for j in 0..self.mesh.ny {
            for c in 0..2 {
                let col: Vec<f64> = (0..nx).map(|i| self.x[2 * (j * nx + i) + c]).collect();
                for (i, v) in shift(&col).into_iter().enumerate() {
                    self.x[2 * (j * nx + i) + c] = v;
                }
            }
        }
        let c0 = self.mesh.first_multiplier();
        let mu = shift(&self.x[c0..c0 + nx]);
        self.x[c0..c0 + nx].copy_from_slice(&mu);
        // the element pressures of the mixed Newton (finite strain) travel with the wave like
        // the displacements (left at the committed state they would belong to the elements
        // beside them; the converged states are the same to the Newton tolerance, the CAPTIF
        // station 1 fine window at 1 MPa takes 1338 instead of 1342 iterations)
        if let Some(p) = &mut self.p_el {
            for row in p.chunks_mut(nx) {
                let shifted = shift(row);
                row.copy_from_slice(&shifted);
            }
        }
    }

    /// Advances from the current state by `dt` to road shift `s1` and plate force `load1`
    /// (linear in time within the step), cutting back on failure. Commits the history.
    ///
    /// Adaptive sub-stepping: a failed (sub)step is halved (at most `max_cutbacks` halvings
    /// below the full step, the first load step at most `max_cutbacks` below 1/64); after two
    /// successive converged sub-steps the sub-step doubles again,
    /// so one hard stretch (the first contact of the ramp) does not make the rest of the step
    /// crawl. Compression steps start from the secant predictor: the last converged load
    /// increment of the solution, scaled to the new load increment (the contact zone and the
    /// displacements grow smoothly with the load).
    pub(super) fn advance(
        &mut self,
        phase: Phase,
        step: usize,
        dt: f64,
        s1: f64,
        load0: f64,
        load1: f64,
    ) -> Result<Vec<f64>, SolverError> {
        let (t0, s0) = (self.time, self.s);
        let traced = std::env::var_os("RFX_TRACE").map(|_| {
            (
                std::time::Instant::now(),
                self.stats.newton_iterations,
                self.stats.cutbacks,
            )
        });
        let mut done = 0.0f64;
        // the first load step starts from a block touching the road at one node: it is taken
        // in sub-steps that start at 1/64 and double after each success (the contact zone grows
        // by about sqrt(2) per sub-step), instead of failing at the full step first
        let first = phase == Phase::Compression && self.committed_active.is_none();
        let mut frac = if first { 1.0 / 64.0 } else { 1.0f64 };
        let mut level = if first { 6 } else { 0 };
        let mut successes = 0;
        let mut trace = Vec::new();
        if let Some(fr) = &mut self.fric {
            fr.step_work = 0.0;
        }
        while done < 1.0 - 1e-12 {
            let f = frac.min(1.0 - done);
            let b = (done + f).min(1.0);
            let m = self.base.with_dt(dt * f);
            let sb = s0 + (s1 - s0) * b;
            let la = load0 + (load1 - load0) * done;
            let lb = load0 + (load1 - load0) * b;
            let s_start = self.s;
            if let Some(fr) = &mut self.fric {
                fr.ds = sb - s_start;
                fr.eps = fr.eps_rate * dt * f;
                fr.scale = fr.onset(phase, sb);
            }
            let x_start = self.x.clone();
            if self.base.model == crate::solver::numerics::Model::FiniteStrain {
                self.p_el = Some(self.element_pressures(&x_start, None).0);
            }
            if phase == Phase::Sliding {
                // travelling-wave predictor for this (sub)step's own road advance, from the
                // committed state (a cut-back restarts from the committed state, not from a
                // guess shifted by the whole step)
                let plain = (x_start.clone(), self.lu_shift, self.p_el.clone());
                self.shift_guess(sb - self.s);
                // where the wave is not smooth on the mesh (a node column on a steep flank
                // beside one that left the road) the interpolated guess can nearly invert an
                // element: a residual of 1e6 times the load scale, which the step limit walks
                // down over twenty iterations, or a non-finite one, which fails the step at
                // once. Then the committed state itself, with the road moved under it, can be
                // the better start: `newton` compares the two where the guess's residual
                // exceeds `SUSPECT_START` times the load scale `p0 h`.
                self.plain_start = Some(plain);
            }
            if phase == Phase::Compression
                && let Some((dxl, dl)) = &self.load_increment
                && *dl != 0.0
            {
                let c = (lb - la) / dl;
                for (x, d) in self.x.iter_mut().zip(dxl) {
                    *x += c * d;
                }
            }
            match self.newton(&m, sb, lb) {
                Ok(tr) => {
                    // commit the history at the converged state
                    let hn = 4 * m.nstate();
                    let mut new = vec![0.0; self.hist.len()];
                    let nx = self.mesh.nx;
                    for e in 0..self.edofs.len() {
                        let u = self.elem_u(&self.x, e);
                        residual(
                            &self.geo[e / nx],
                            &m,
                            &u,
                            &self.hist[e * hn..(e + 1) * hn],
                            Some(&mut new[e * hn..(e + 1) * hn]),
                        );
                    }
                    self.hist = new;
                    self.commit_friction(sb);
                    if phase == Phase::Compression {
                        let dxl = self.x.iter().zip(&x_start).map(|(a, b)| a - b).collect();
                        self.load_increment = Some((dxl, lb - la));
                    }
                    self.time = t0 + dt * b;
                    self.s = sb;
                    done = b;
                    trace = tr;
                    successes += 1;
                    if level > 0 && (first || successes >= 2) {
                        frac *= 2.0;
                        level -= 1;
                        successes = 0;
                    }
                }
                Err(NewtonFail::Cancelled) => return Err(SolverError::Cancelled),
                Err(NewtonFail::Failed(reason)) => {
                    if traced.is_some() {
                        eprintln!("transient: {phase:?} step {step} at {f:.3e}: {reason}");
                    }
                    self.x = x_start;
                    // the factorisation may belong to the abandoned (shifted) iterate
                    self.lu_active = None;
                    level += 1;
                    successes = 0;
                    self.stats.cutbacks += 1;
                    if level > self.max_cut + if first { 6 } else { 0 } {
                        let context = self.failure_context(s_start);
                        return Err(SolverError::NotConverged {
                            phase,
                            step,
                            time: t0 + dt * b,
                            distance: sb,
                            cutbacks: self.stats.cutbacks,
                            reason: format!("{reason}{context}"),
                        });
                    }
                    frac = f / 2.0;
                }
            }
        }
        self.stats.steps += 1;
        if let Some((t, it, cut)) = traced {
            eprintln!(
                "transient: {phase:?} step {step}: {:.3} s, {} iterations, {} cut-backs",
                t.elapsed().as_secs_f64(),
                self.stats.newton_iterations - it,
                self.stats.cutbacks - cut
            );
        }
        Ok(trace)
    }

    /// At a converged (sub)step with road shift `s`: the tangential forces, the frictional work
    /// `sum_i T_i w_i` of the (sub)step, and the committed node positions.
    pub(super) fn commit_friction(&mut self, s: f64) {
        let Some(mut fr) = self.fric.take() else {
            return;
        };
        let h = self.mesh.h();
        for i in 0..self.mesh.nx {
            let (px, py) = self.node_pos(&self.x, i);
            let (_, t) = self.contact_terms(&self.x, i, s);
            let f = fr.at_node(i, &t, [px, py], h, self.y0, self.e_ref);
            fr.force[i] = f.force;
            fr.step_work += f.force * f.slip;
        }
        fr.committed.copy_from_slice(&self.x[..2 * self.mesh.nx]);
        self.fric = Some(fr);
    }
}

/// Changes of a node's contact status within one Newton iteration beyond which a failed step
/// names the node (a contact set that never settles there).
const UNSETTLED_FLIPS: u32 = 3;

/// The largest entry `|R|_inf` of a residual, infinite where an entry is NaN: `f64::max` drops
/// a NaN, and an inverted element (`J <= 0`, a NaN stress in finite strain) must count as an
/// infinite residual.
fn max_residual(r: &[f64]) -> f64 {
    r.iter().fold(0.0f64, |a, b| {
        if b.is_nan() {
            f64::INFINITY
        } else {
            a.max(b.abs())
        }
    })
}
