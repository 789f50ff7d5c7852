//! File dialogs without blocking a frame, a path field where no dialog can open, and atomic
//! writes.
//!
//! A dialog runs `rfd::FileDialog` on its own thread (the xdg portal answers over D-Bus, zenity
//! where there is no portal) and sends the chosen path back over a channel; the UI polls it each
//! frame. The dialog starts in the home folder. Where no dialog can open (no session bus and no
//! zenity, or the dialog returned at once without asking: rfd then has no portal to talk to),
//! the request becomes a path field in a small window, with a message saying why, through the
//! same channel. Tests (and headless use) put paths into a script instead:
//! [`Picker::Scripted`] answers the next request with the next path.

use eframe::egui;
use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};

/// What a chosen path is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileTarget {
    /// A road profile to load.
    Profile,
    /// A DMA master curve (CSV of f, E', E'') to fit.
    MasterCurve,
    /// A measured friction curve (CSV: velocity, mu, optional temperature and condition),
    /// drawn over the computed friction.
    Measured,
    /// A scene TOML to open.
    OpenScene,
    /// Where to save the scene TOML.
    SaveScene,
    /// A folder to export all data into.
    ExportFolder,
    /// A CSV file for one plot's data; the string names the plot.
    ExportPlot(&'static str),
}

impl FileTarget {
    pub fn title(&self) -> &'static str {
        match self {
            FileTarget::Profile => "Load road profile",
            FileTarget::MasterCurve => "Import master curve (CSV: f [Hz], E' [Pa], E'' [Pa])",
            FileTarget::Measured => "Load measured friction (CSV: velocity [m/s], mu)",
            FileTarget::OpenScene => "Open scene",
            FileTarget::SaveScene => "Save scene",
            FileTarget::ExportFolder => "Export all data into folder",
            FileTarget::ExportPlot(_) => "Export plot data as CSV",
        }
    }

    /// The path the field starts with: the home folder, and the file's usual name where one is
    /// written.
    fn default_path(&self) -> PathBuf {
        let home = home_dir();
        match self {
            FileTarget::SaveScene => home.join("scene.toml"),
            FileTarget::ExportFolder => home.join("rfx-export"),
            FileTarget::ExportPlot(name) => home.join(format!("{name}.csv")),
            _ => home,
        }
    }
}

/// The user's home folder (`$HOME`), else the working directory.
pub fn home_dir() -> PathBuf {
    std::env::var_os("HOME")
        .filter(|h| !h.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Where paths come from.
#[derive(Debug)]
pub enum Picker {
    /// Native dialogs on a helper thread (the path field where none can open).
    Dialog,
    /// Always the path field (what a machine without a file dialog gets).
    PathField,
    /// Pre-set answers, one per request (tests, scripted use). An empty script answers "cancelled".
    Scripted(VecDeque<PathBuf>),
}

/// A dialog's answer.
#[derive(Debug, Clone, PartialEq)]
enum Answer {
    Chosen(PathBuf),
    Cancelled,
    /// The dialog did not open.
    NoDialog(String),
}

/// The path field shown where no dialog can open.
#[derive(Debug, Clone)]
pub struct PathPrompt {
    pub target: FileTarget,
    pub text: String,
    /// Why the field is shown.
    pub note: String,
}

/// A dialog that answers faster than this did not ask anybody.
const NO_DIALOG_BELOW: Duration = Duration::from_millis(350);

/// Whether a file dialog can open at all: rfd asks the desktop portal over the session bus, or
/// zenity.
fn dialog_possible() -> bool {
    let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some_and(|b| !b.is_empty());
    let zenity = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("zenity").is_file()));
    bus || zenity
}

/// Pending and answered file requests.
pub struct Files {
    pub picker: Picker,
    tx: Sender<(FileTarget, Answer)>,
    rx: Receiver<(FileTarget, Answer)>,
    /// A dialog is open (its thread has not answered yet).
    pub pending: Option<FileTarget>,
    /// The path field, while it is shown.
    pub prompt: Option<PathPrompt>,
    /// Messages for the log (why the path field is shown).
    notices: Vec<String>,
}

impl Files {
    pub fn new(picker: Picker) -> Self {
        let (tx, rx) = crossbeam_channel::unbounded();
        Files {
            picker,
            tx,
            rx,
            pending: None,
            prompt: None,
            notices: Vec::new(),
        }
    }

    /// Ask for a path. With a dialog this returns at once; the answer arrives via [`Files::poll`].
    pub fn request(&mut self, target: FileTarget, ctx: &egui::Context) {
        if self.pending.is_some() || self.prompt.is_some() {
            return; // one dialog at a time
        }
        match &mut self.picker {
            Picker::Scripted(queue) => {
                let a = match queue.pop_front() {
                    Some(p) => Answer::Chosen(p),
                    None => Answer::Cancelled,
                };
                let _ = self.tx.send((target, a));
            }
            Picker::PathField => self.open_prompt(target, "type the path".into()),
            Picker::Dialog if !dialog_possible() => self.open_prompt(
                target,
                "no file dialog can open here (no desktop portal on the session bus, no \
                 zenity): type the path"
                    .into(),
            ),
            Picker::Dialog => {
                self.pending = Some(target);
                let tx = self.tx.clone();
                let ctx = ctx.clone();
                let spawned = std::thread::Builder::new()
                    .name("rfx-file-dialog".into())
                    .spawn(move || {
                        let t0 = Instant::now();
                        let d = rfd::FileDialog::new()
                            .set_title(target.title())
                            .set_directory(home_dir());
                        let path = match target {
                            FileTarget::Profile => d
                                .add_filter("profiles", &["csv", "dat", "txt"])
                                .add_filter("all files", &["*"])
                                .pick_file(),
                            FileTarget::MasterCurve | FileTarget::Measured => d
                                .add_filter("CSV", &["csv", "txt"])
                                .add_filter("all files", &["*"])
                                .pick_file(),
                            FileTarget::OpenScene => d.add_filter("scene", &["toml"]).pick_file(),
                            FileTarget::SaveScene => d
                                .add_filter("scene", &["toml"])
                                .set_file_name("scene.toml")
                                .save_file(),
                            FileTarget::ExportFolder => d.pick_folder(),
                            FileTarget::ExportPlot(name) => d
                                .add_filter("CSV", &["csv"])
                                .set_file_name(format!("{name}.csv"))
                                .save_file(),
                        };
                        let a = match path {
                            Some(p) => Answer::Chosen(p),
                            None if t0.elapsed() < NO_DIALOG_BELOW => Answer::NoDialog(
                                "the file dialog did not open (no desktop portal?): type the \
                                 path"
                                    .into(),
                            ),
                            None => Answer::Cancelled,
                        };
                        let _ = tx.send((target, a));
                        ctx.request_repaint();
                    });
                if spawned.is_err() {
                    self.pending = None;
                    self.open_prompt(target, "cannot start the file dialog: type the path".into());
                }
            }
        }
    }

    fn open_prompt(&mut self, target: FileTarget, note: String) {
        self.notices.push(format!("{}: {note}", target.title()));
        self.prompt = Some(PathPrompt {
            target,
            text: target.default_path().to_string_lossy().into_owned(),
            note,
        });
    }

    /// Answers that arrived (a `None` path means the user cancelled).
    pub fn poll(&mut self) -> Vec<(FileTarget, Option<PathBuf>)> {
        let answers: Vec<_> = self.rx.try_iter().collect();
        if !answers.is_empty() {
            self.pending = None;
        }
        let mut out = Vec::new();
        for (t, a) in answers {
            match a {
                Answer::Chosen(p) => out.push((t, Some(p))),
                Answer::Cancelled => out.push((t, None)),
                Answer::NoDialog(note) => self.open_prompt(t, note),
            }
        }
        out
    }

    /// Messages for the log since the last call.
    pub fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    /// Draw the path field while it is shown; OK answers the request with the typed path.
    pub fn ui(&mut self, ctx: &egui::Context) {
        let Some(prompt) = &mut self.prompt else {
            return;
        };
        let mut answer = None;
        egui::Window::new(prompt.target.title())
            .id(egui::Id::unique("rfx_path_prompt"))
            .collapsible(false)
            .resizable(false)
            .default_width(520.0)
            .anchor(egui::Align2::CENTER_TOP, [0.0, 120.0])
            .show(ctx, |ui| {
                ui.label(egui::RichText::new(&prompt.note).color(super::widgets::WARN_COLOR));
                ui.horizontal(|ui| {
                    let l = ui.label("Path");
                    let r =
                        ui.add(egui::TextEdit::singleline(&mut prompt.text).desired_width(400.0));
                    let r = r.labelled_by(l.id);
                    let enter = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    if enter {
                        answer = Some(Some(PathBuf::from(prompt.text.trim())));
                    }
                });
                ui.horizontal(|ui| {
                    if ui.button("OK").clicked() {
                        answer = Some(Some(PathBuf::from(prompt.text.trim())));
                    }
                    if ui.button("Cancel").clicked() {
                        answer = Some(None);
                    }
                });
            });
        if let Some(a) = answer {
            let target = prompt.target;
            self.prompt = None;
            let a = match a {
                Some(p) if !p.as_os_str().is_empty() => Answer::Chosen(p),
                _ => Answer::Cancelled,
            };
            let _ = self.tx.send((target, a));
        }
    }
}

/// Why a write failed.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{path}: cannot write: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder, flushed, then renamed
/// over the target, so a reader never sees a half-written file and a failed write leaves the old
/// file untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let io = |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut b = tempfile::Builder::new();
    // a temporary file is created 0600; the export is a normal file anybody may read
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = b.tempfile_in(&dir).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"x\n1\n").unwrap();
        write_atomic(&p, b"x\n2\n").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "x\n2\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o644, "exported files are readable by all: {mode:o}");
        }
        let bad = dir.path().join("missing").join("a.csv");
        let e = write_atomic(&bad, b"x").unwrap_err().to_string();
        assert!(e.contains("missing"), "{e}");
    }

    #[test]
    fn scripted_picker_answers_in_order() {
        let ctx = egui::Context::default();
        let mut f = Files::new(Picker::Scripted(VecDeque::from([PathBuf::from("a")])));
        f.request(FileTarget::Profile, &ctx);
        f.request(FileTarget::OpenScene, &ctx);
        let got = f.poll();
        assert_eq!(got[0], (FileTarget::Profile, Some(PathBuf::from("a"))));
        assert_eq!(got[1], (FileTarget::OpenScene, None));
    }

    #[test]
    fn without_a_dialog_the_request_becomes_a_path_field_in_the_home_folder() {
        let ctx = egui::Context::default();
        let mut f = Files::new(Picker::PathField);
        f.request(FileTarget::ExportPlot("mu_v"), &ctx);
        let p = f.prompt.as_ref().expect("path field shown");
        assert_eq!(PathBuf::from(&p.text), home_dir().join("mu_v.csv"));
        assert_eq!(f.take_notices().len(), 1);
        assert!(f.poll().is_empty());
    }
}
