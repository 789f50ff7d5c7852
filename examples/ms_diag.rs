//! One window of a scene's scale chain solved alone: `ms_diag SCENE INDEX P V [key=value ...]`
//! (`INDEX` 0 the coarsest window; `P` Pa, `V` m/s). Keys: `epw`, `spw`, `periods`, `ptol`,
//! `reuse`, `hold`, `grading`, `ntol` (the `[numerics]` keys), `small`, `finite` (the model),
//! `full` (small strain time-stepped), `law=MU` (a constant local friction law, `a = 1`) or
//! `lawcsv=FILE` (the law from rows `p,mu,a`, a finer scale's table), `reg=X` (its slip
//! regularisation). Prints the window's
//! slopes, the run's statistics and its `mu_hys`, `mu_energy`, `A/A0`.
use rfx::multiscale::Chain;
use rfx::scene::Scene;
use rfx::solver::{MicroProblem, solve};
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let scene = Scene::load(Path::new(&a[0])).unwrap();
    let index: usize = a[1].parse().unwrap();
    let p: f64 = a[2].parse().unwrap();
    let v: f64 = a[3].parse().unwrap();
    if let Some(e) = &scene.scales.extension {
        eprintln!("continuation: {:?}", e.fit);
    }
    let chain = Chain::new(&scene).unwrap();
    let w = &chain.windows[index];
    let mut numerics = w.numerics.clone();
    {
        let z = &w.profile.z;
        let n = z.len();
        let dx = w.profile.dx;
        let sl: Vec<f64> = (0..n).map(|i| (z[(i + 1) % n] - z[i]) / dx).collect();
        let rms = (sl.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let mx = sl.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let imx = (0..n)
            .max_by(|&a, &b| sl[a].abs().total_cmp(&sl[b].abs()))
            .unwrap_or(0);
        eprintln!(
            "max slope at x = {:.4e} m (sample {imx} of {n}); z[0] {:.3e}, z[n-1] {:.3e}; scene profile ends {:.3e} {:.3e}",
            imx as f64 * dx,
            z[0],
            z[n - 1],
            scene.profile.z[0],
            scene.profile.z[scene.profile.z.len() - 1]
        );
        let rq = (z.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        eprintln!(
            "window {} m, {} pts, rq {:.3e} m, rms slope {:.3}, max slope {:.3}",
            w.profile.len(),
            n,
            rq,
            rms,
            mx
        );
    }
    for kv in &a[4..] {
        if let Some((k, x)) = kv.split_once('=') {
            match k {
                "epw" => numerics.elements_per_wavelength = x.parse().ok(),
                "spw" => numerics.steps_per_wavelength = x.parse().ok(),
                "periods" => numerics.sliding_periods = x.parse().ok(),
                "ptol" => numerics.periodic_tolerance = x.parse().ok(),
                "reuse" => numerics.jacobian_reuse = x.parse().ok(),
                "small" => numerics.model = rfx::solver::Model::SmallStrain,
                "finite" => numerics.model = rfx::solver::Model::FiniteStrain,
                "full" => numerics.small_strain_solver = Some(rfx::solver::ElasticSolver::Full),
                "hold" => numerics.hold_time = x.parse().ok(),
                "grading" => numerics.grading = x.parse().ok(),
                "ntol" => numerics.newton_tolerance = x.parse().ok(),
                _ => {}
            }
        }
    }
    // a time-stepped run of a window the chain solves for its steady state: the rough-window
    // defaults of the time-stepped solver for the keys left unset
    if a[4..]
        .iter()
        .any(|k| k.starts_with("finite") || k.starts_with("full"))
    {
        numerics = rfx::multiscale::rough_numerics(&numerics);
    }
    // a local friction law, so that a frictional scale's run can be probed alone: `law=MU`, a
    // constant `mu(p) = MU`, `a(p) = 1`; or `lawcsv=FILE`, rows `p,mu,a` (a finer scale's table,
    // as `summary.json` holds it)
    let constant = a[4..]
        .iter()
        .find_map(|k| k.strip_prefix("law="))
        .and_then(|x| x.parse::<f64>().ok())
        .map(|mu| (vec![1.0e3, 1.0e9], vec![mu, mu], vec![1.0, 1.0]));
    let table = || {
        a[4..]
            .iter()
            .find_map(|k| k.strip_prefix("lawcsv="))
            .map(|f| {
                let rows: Vec<Vec<f64>> = std::fs::read_to_string(f)
                    .unwrap()
                    .lines()
                    .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
                    .collect();
                let column = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f64>>();
                (column(0), column(1), column(2))
            })
    };
    // `reg=X`: the law's slip regularisation (`eps = X v dt`)
    let reg = a[4..]
        .iter()
        .find_map(|k| k.strip_prefix("reg="))
        .and_then(|x| x.parse::<f64>().ok());
    let local_law = constant.or_else(table).map(|(p, mu, area)| {
        let mut law = rfx::solver::LocalLaw::new(p, mu, area).unwrap();
        if let Some(r) = reg {
            law.slip_regularisation = r;
        }
        std::sync::Arc::new(law)
    });
    let prob = MicroProblem {
        profile: w.profile.clone(),
        material: scene.material.clone(),
        temperature: 20.0,
        pressure: p,
        velocity: v,
        shortest_wavelength: w.shortest_wavelength,
        numerics,
        local_law,
    };
    // progress on stderr at most every 10 s: phase, step, time, sliding distance, mu
    let t0 = std::time::Instant::now();
    let mut next = 10.0;
    let mut progress = |q: &rfx::solver::Progress| {
        let t = t0.elapsed().as_secs_f64();
        if t >= next {
            next = t + 10.0;
            eprintln!(
                "[{t:7.1} s] {:?} step {} ({:.0} %), s = {:.4e} m, mu {:.4e}, A/A0 {:.3}",
                q.phase,
                q.step,
                100.0 * q.fraction,
                q.sliding_distance,
                q.mu,
                q.area
            );
        }
    };
    let r = solve(&prob, &mut progress, &AtomicBool::new(false));
    match r {
        Ok(r) => {
            let s = &r.stats;
            println!(
                "window {} m dofs {} el {} steps {} newton {} cut {} plain starts {} lu {} wall {:.2} asm {:.2} lin {:.2} fact {:.2}",
                w.profile.len(),
                s.dofs,
                s.elements,
                s.steps,
                s.newton_iterations,
                s.cutbacks,
                s.plain_starts,
                s.factorisations,
                s.wall_seconds,
                s.assembly_seconds,
                s.linear_seconds,
                s.factor_seconds
            );
            println!(
                "mu {:.5} mu_e {:.5} A {:.4} periods {:?} q {:?}",
                r.mu_hys,
                r.mu_energy,
                r.contact_area_ratio,
                r.period_mu,
                r.local_pressure_quantiles
            );
        }
        Err(e) => println!("failed: {e}"),
    }
}
