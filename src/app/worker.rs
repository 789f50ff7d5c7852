//! The background solver thread.
//!
//! The UI never blocks on physics: a run is a job on its own thread that reports what happens as
//! [`WorkerMsg`] values over a crossbeam channel and calls `ctx.request_repaint()` after each send,
//! so the UI wakes up, drains the channel with `try_recv` once per frame and repaints. Cancellation
//! is an `Arc<AtomicBool>` that the job (and the solver it calls) checks between steps; the flag is
//! also checked by [`Reporter::send`], so a job that only reports still stops at its next message.

use eframe::egui;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Instant;

use crossbeam_channel::{Receiver, Sender, TryRecvError};
use rayon::prelude::*;

use crate::multiscale::{Chain, ChainError};
use crate::scene::Scene;

use crate::solver::{MicroResult, Progress};
use crate::sweep::fit::{AdhesionFit, FitError};
use crate::sweep::{SweepEvent, VelocityResult};
use crate::theory::TheoryPoint;

/// Everything a run can tell the UI.
#[derive(Debug, Clone)]
pub enum WorkerMsg {
    /// The run started with this many velocity points.
    Started { points: usize },
    /// The analytic reference curves of the scene (Persson, exact sinusoid), one per velocity.
    Theory(Vec<TheoryPoint>),
    /// Solver progress of one point (`index` into the scene's velocities) on one scale.
    Progress {
        index: usize,
        velocity: f64,
        scale: usize,
        progress: Progress,
    },
    /// A velocity point finished, with the coarsest scale's fields (mesh, dissipation) when the
    /// chain kept them, and the whole band's (one steady solve on the coarsest window) where it
    /// was solved beside the chain.
    PointDone {
        result: Box<VelocityResult>,
        fields: Option<Box<MicroResult>>,
        whole_band: Option<Box<MicroResult>>,
    },
    /// Something to tell the user that does not stop the run.
    Notice(String),
    /// A convergence study finished one resolution level (its estimates come with `Done`).
    ConvergenceLevel(Box<crate::convergence::Level>),
    /// A convergence study finished: every level with its Richardson estimates.
    ConvergenceDone(Box<crate::convergence::Study>),
    /// The adhesion law fitted to the measured friction ([`start_fit`]).
    FitDone(Box<AdhesionFit>),
    /// All points finished.
    Finished { wall_seconds: f64 },
    /// The run stopped on an error (the message names what failed).
    Failed(String),
    /// The run stopped because the user cancelled it.
    Cancelled,
}

impl WorkerMsg {
    /// Whether this message ends the run.
    pub fn is_final(&self) -> bool {
        matches!(
            self,
            WorkerMsg::Finished { .. } | WorkerMsg::Failed(_) | WorkerMsg::Cancelled
        )
    }
}

/// What a job uses to talk to the UI.
pub struct Reporter {
    tx: Sender<WorkerMsg>,
    cancel: Arc<AtomicBool>,
    wake: Box<dyn Fn() + Send + Sync>,
}

impl Reporter {
    /// Send a message and wake the UI. Returns `false` once the run is cancelled or the UI is
    /// gone, which tells the job to stop.
    pub fn send(&self, msg: WorkerMsg) -> bool {
        let delivered = self.tx.send(msg).is_ok();
        (self.wake)();
        delivered && !self.cancelled()
    }

    /// Whether the user asked to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The shared cancel flag (handed on to the solver so it stops between time steps).
    pub fn cancel_flag(&self) -> &Arc<AtomicBool> {
        &self.cancel
    }
}

/// Why a job ended early.
#[derive(Debug, Clone, PartialEq)]
pub enum JobStop {
    Cancelled,
    Failed(String),
}

/// A running job: the receiving end of its channel and its cancel flag.
pub struct RunHandle {
    rx: Receiver<WorkerMsg>,
    cancel: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    started: Instant,
    cancel_requested: Option<Instant>,
    finished: bool,
}

impl RunHandle {
    /// Start `job` on a new thread. `wake` is called after every message (the app passes
    /// `ctx.request_repaint()`). The job's return value becomes the final message: `Ok` gives
    /// `Finished`, `Err(JobStop::Cancelled)` gives `Cancelled`, `Err(JobStop::Failed)` gives
    /// `Failed`. A panic inside the job is caught and reported as `Failed`.
    pub fn spawn<F>(wake: impl Fn() + Send + Sync + 'static, job: F) -> RunHandle
    where
        F: FnOnce(&Reporter) -> Result<(), JobStop> + Send + 'static,
    {
        let (tx, rx) = crossbeam_channel::unbounded();
        let cancel = Arc::new(AtomicBool::new(false));
        let reporter = Reporter {
            tx,
            cancel: Arc::clone(&cancel),
            wake: Box::new(wake),
        };
        let started = Instant::now();
        let thread = std::thread::Builder::new()
            .name("rfx-solver".into())
            .spawn(move || {
                let outcome =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(&reporter)));
                let last = match outcome {
                    Ok(Ok(())) => WorkerMsg::Finished {
                        wall_seconds: started.elapsed().as_secs_f64(),
                    },
                    Ok(Err(JobStop::Cancelled)) => WorkerMsg::Cancelled,
                    Ok(Err(JobStop::Failed(m))) => WorkerMsg::Failed(m),
                    Err(p) => WorkerMsg::Failed(format!(
                        "internal error in the solver thread: {}",
                        panic_text(&p)
                    )),
                };
                // A cancelled run always ends as Cancelled, whatever the job returned.
                let last = if reporter.cancelled() && !matches!(last, WorkerMsg::Failed(_)) {
                    WorkerMsg::Cancelled
                } else {
                    last
                };
                let _ = reporter.tx.send(last);
                (reporter.wake)();
            });
        match thread {
            Ok(t) => RunHandle {
                rx,
                cancel,
                thread: Some(t),
                started,
                cancel_requested: None,
                finished: false,
            },
            Err(e) => {
                // No thread: report the failure through a channel of our own.
                let (tx, rx) = crossbeam_channel::unbounded();
                let _ = tx.send(WorkerMsg::Failed(format!(
                    "cannot start solver thread: {e}"
                )));
                RunHandle {
                    rx,
                    cancel,
                    thread: None,
                    started,
                    cancel_requested: None,
                    finished: false,
                }
            }
        }
    }

    /// All messages that arrived since the last call; never blocks.
    pub fn drain(&mut self) -> Vec<WorkerMsg> {
        let mut out = Vec::new();
        loop {
            match self.rx.try_recv() {
                Ok(m) => {
                    if m.is_final() {
                        self.finished = true;
                    }
                    out.push(m);
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    if !self.finished {
                        self.finished = true;
                        out.push(WorkerMsg::Failed(
                            "the solver thread ended without a result".into(),
                        ));
                    }
                    break;
                }
            }
        }
        if self.finished
            && let Some(t) = self.thread.take()
        {
            let _ = t.join();
        }
        out
    }

    /// Ask the job to stop; it ends with `Cancelled` at its next check.
    pub fn cancel(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        self.cancel_requested.get_or_insert_with(Instant::now);
    }

    pub fn is_cancel_requested(&self) -> bool {
        self.cancel_requested.is_some()
    }

    /// Whether the final message has been drained.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Seconds since the run started.
    pub fn elapsed(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }
}

impl Drop for RunHandle {
    fn drop(&mut self) {
        // A run that is dropped (app closed, new run started) must not keep computing.
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// Start a run of `scene` on the solver thread: the analytic reference curves first
/// ([`crate::sweep::theory_points`]), then the velocity points, each through the library's
/// scale chain ([`crate::multiscale::Chain::solve_velocity_sync`]) with the adhesion of
/// [`crate::sweep::adhesive_friction`] on top — the same calls, in the same way, as
/// [`crate::sweep::run_scene`]: the first point alone (it arrives as soon as it can), the
/// others side by side on the thread pool, each sent when it is done, keeping each point's
/// fields for the views.
pub fn start_run(scene: Scene, ctx: egui::Context) -> RunHandle {
    RunHandle::spawn(
        move || ctx.request_repaint(),
        move |rep| {
            match crate::sweep::theory_points(&scene) {
                Ok(t) => rep.send(WorkerMsg::Theory(t)),
                Err(e) => rep.send(WorkerMsg::Notice(format!("no theory overlay: {e}"))),
            };
            let chain = Chain::new(&scene).map_err(JobStop::Failed)?;
            let velocities = scene.conditions.velocities.clone();
            rep.send(WorkerMsg::Started {
                points: velocities.len(),
            });
            let one = |index: usize| -> Result<(), JobStop> {
                let velocity = velocities[index];
                if rep.cancelled() {
                    return Err(JobStop::Cancelled);
                }
                let start = Instant::now();
                let on_progress = |scale: usize, p: &Progress| {
                    rep.send(WorkerMsg::Progress {
                        index,
                        velocity,
                        scale,
                        progress: p.clone(),
                    });
                };
                let mut point = chain
                    .solve_velocity_sync(velocity, &on_progress, rep.cancel_flag())
                    .map_err(|e| match e {
                        ChainError::Cancelled => JobStop::Cancelled,
                        ChainError::Solver(reason) => {
                            JobStop::Failed(format!("velocity {velocity} m/s: {reason}"))
                        }
                    })?;
                // the steady runs' fields come undrawn: the view that shows one draws it
                let fields = point.fields.take();
                let whole_band = point.whole_band_fields.take();
                let result = VelocityResult::new(
                    &scene,
                    index,
                    velocity,
                    point,
                    start.elapsed().as_secs_f64(),
                );
                rep.send(WorkerMsg::PointDone {
                    result: Box::new(result),
                    fields,
                    whole_band,
                });
                Ok(())
            };
            if velocities.is_empty() {
                return Ok(());
            }
            one(0)?;
            (1..velocities.len())
                .into_par_iter()
                .map(one)
                .collect::<Result<Vec<()>, JobStop>>()?;
            Ok(())
        },
    )
}

/// Start the convergence study of `scene` ([`crate::convergence::study`], what `rfx convergence`
/// runs) on the solver thread: one [`WorkerMsg::ConvergenceLevel`] per finished level, then
/// [`WorkerMsg::ConvergenceDone`]. Cancelling stops the running level between time steps.
pub fn start_convergence(scene: Scene, ctx: egui::Context) -> RunHandle {
    RunHandle::spawn(
        move || ctx.request_repaint(),
        move |rep| {
            let mut on_level = |l: &crate::convergence::Level| {
                rep.send(WorkerMsg::ConvergenceLevel(Box::new(l.clone())));
            };
            let st = crate::convergence::study(&scene, &mut on_level, rep.cancel_flag()).map_err(
                |e| match e {
                    crate::convergence::ConvergenceError::Cancelled => JobStop::Cancelled,
                    e => JobStop::Failed(e.to_string()),
                },
            )?;
            rep.send(WorkerMsg::ConvergenceDone(Box::new(st)));
            Ok(())
        },
    )
}

/// Start the fit of the adhesion law to the scene's measured friction on the solver thread:
/// [`crate::sweep::fit::run_fit`], what `rfx fit-adhesion` runs (the scene computed at the dry
/// points' shifted velocities, then the weighted least squares). The sweep's events arrive as
/// `Started`, `Progress` and `PointDone` (without fields), the fit as [`WorkerMsg::FitDone`]; a
/// refused fit (too few points, no peak, ...) or a solver error ends as `Failed` with the
/// message, cancelling stops the sweep between solver steps.
pub fn start_fit(scene: Scene, ctx: egui::Context) -> RunHandle {
    RunHandle::spawn(
        move || ctx.request_repaint(),
        move |rep| {
            let Some(measured) = scene.measured.clone() else {
                return Err(JobStop::Failed(
                    "the scene has no measured friction to fit the adhesion law to".into(),
                ));
            };
            let observer = |e: &SweepEvent| {
                rep.send(match e {
                    SweepEvent::Started { points } => WorkerMsg::Started { points: *points },
                    SweepEvent::Progress {
                        index,
                        velocity,
                        scale,
                        progress,
                    } => WorkerMsg::Progress {
                        index: *index,
                        velocity: *velocity,
                        scale: *scale,
                        progress: progress.clone(),
                    },
                    SweepEvent::PointDone(r) => WorkerMsg::PointDone {
                        result: r.clone(),
                        fields: None,
                        whole_band: None,
                    },
                });
            };
            let fit = crate::sweep::fit::run_fit(&scene, &measured, &observer, rep.cancel_flag())
                .map_err(|e| match e {
                FitError::Cancelled => JobStop::Cancelled,
                FitError::Input(m) | FitError::Data(m) => JobStop::Failed(m),
                FitError::Solver(m) => JobStop::Failed(format!(
                    "the computation at the measured velocities failed: {m}"
                )),
            })?;
            rep.send(WorkerMsg::FitDone(Box::new(fit)));
            Ok(())
        },
    )
}

fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}
