//! Files: New, Open, Save, Save As (rfd dialogs, with a typed path for machines without a
//! dialog service), the unsaved-changes prompt, and saving a run's state.

use super::{Pending, SandApp};
use crate::scene::{MaterialSpec, Scene};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// An empty document with one material.
pub fn empty_scene() -> Scene {
    let mut scene = Scene::empty();
    scene
        .materials
        .insert("sand".to_string(), MaterialSpec::sand());
    scene
}

/// The folders of scenes shipped with the program: the source tree's `assets/` (where a
/// built binary runs from) and an `assets/` beside the executable.
fn shipped_dirs() -> Vec<PathBuf> {
    let mut dirs = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")];
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        dirs.push(dir.join("assets"));
    }
    dirs.into_iter()
        .filter_map(|d| d.canonicalize().ok())
        .collect()
}

/// True when `path` is one of the program's own example scenes, which Save must not
/// overwrite.
pub fn is_shipped(path: &Path) -> bool {
    let Some(p) = path
        .canonicalize()
        .ok()
        .or_else(|| Some(std::env::current_dir().ok()?.join(path)))
    else {
        return false;
    };
    shipped_dirs().iter().any(|d| p.starts_with(d))
}

impl SandApp {
    /// Opens `path`; on failure the message is shown and the present document kept.
    pub fn open(&mut self, path: &Path) {
        match Scene::load(path).and_then(|s| crate::scene::validate::validate(&s).map(|_| s)) {
            Ok(scene) => self.replace_document(scene, Some(path.to_path_buf())),
            Err(e) => self.report(format!("{}: {e}", path.display())),
        }
    }

    /// Asks before `action` discards unsaved edits; does it at once otherwise.
    pub fn request(&mut self, action: Pending) {
        if self.doc.dirty() {
            self.pending = Some(action);
        } else {
            self.perform(action);
        }
    }

    fn perform(&mut self, action: Pending) {
        match action {
            Pending::New => self.replace_document(empty_scene(), None),
            Pending::Open(p) => self.open(&p),
            Pending::Default => {
                let scene =
                    Scene::from_json(super::DEFAULT_SCENE).expect("the default scene parses");
                self.replace_document(scene, None);
            }
        }
    }

    /// Saves to the document's path (or asks for one): the document, or while a run is
    /// loaded, the run's present state, which reopens and continues.
    /// A shipped example is never overwritten: Save asks for a new file, as Save As does.
    pub fn save(&mut self, save_as: bool) {
        let path = match (self.doc.path(), save_as) {
            (Some(p), false) if !is_shipped(p) => Some(p.to_path_buf()),
            _ => self.ask_save_path(),
        };
        if let Some(p) = path {
            self.save_to(p);
        }
    }

    /// Saves to `path` (see [`SandApp::save`]).
    pub fn save_to(&mut self, path: PathBuf) {
        if is_shipped(&path) {
            self.report(format!(
                "{} is one of sand's shipped examples: it is not overwritten; save under \
                 another name (type a new path, or Save As)",
                path.display()
            ));
            return;
        }
        if self.run.loaded {
            let (tx, rx) = std::sync::mpsc::channel();
            self.run.runner.send(super::runner::Command::Capture(tx));
            self.run.saving = Some((rx, path));
            return;
        }
        match self.doc.scene().save(&path) {
            Ok(()) => {
                self.notice = Some(format!("saved {}", path.display()));
                self.doc.saved_as(path);
            }
            Err(e) => self.report(format!("saving failed: {e}")),
        }
    }

    /// Writes a captured run state once the runner has sent it.
    pub(super) fn poll_saving(&mut self) {
        let Some((rx, path)) = &self.run.saving else {
            return;
        };
        match rx.recv_timeout(Duration::ZERO) {
            Ok(state) => {
                let path = path.clone();
                self.run.saving = None;
                match state.save(&path) {
                    Ok(()) => {
                        self.notice = Some(format!(
                            "saved the run's state at t = {:.6} s to {}",
                            state.state.as_ref().map_or(0.0, |s| s.time),
                            path.display()
                        ))
                    }
                    Err(e) => self.report(format!("saving the run failed: {e}")),
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(_) => {
                self.run.saving = None;
                self.report("saving the run failed: the runner did not answer");
            }
        }
    }

    fn ask_save_path(&mut self) -> Option<PathBuf> {
        self.ask_path("saving", |d| {
            d.add_filter("sand scene", &["json"])
                .set_file_name("scene.json")
                .save_file()
        })
    }

    fn ask_open_path(&mut self) -> Option<PathBuf> {
        self.ask_path("opening", |d| {
            d.add_filter("sand scene", &["json"]).pick_file()
        })
    }

    /// The typed path, or else the one the user picks in `dialog`; with neither, says what
    /// is missing (for `what`, e.g. "exporting the probes").
    pub(super) fn ask_path(
        &mut self,
        what: &str,
        dialog: impl FnOnce(rfd::FileDialog) -> Option<PathBuf>,
    ) -> Option<PathBuf> {
        if !self.typed_path.trim().is_empty() {
            return Some(PathBuf::from(self.typed_path.trim()));
        }
        let picked = if self.native_dialogs {
            dialog(rfd::FileDialog::new())
        } else {
            None
        };
        if picked.is_none() {
            self.notice = Some(format!(
                "{what}: no path given (type one in the path field, or pick one in the dialog)"
            ));
        }
        picked
    }

    pub(super) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("New").clicked() {
                    self.request(Pending::New);
                }
                if ui.button("Open…").clicked()
                    && let Some(p) = self.ask_open_path()
                {
                    self.request(Pending::Open(p));
                }
                if ui.button("Open the default scene").clicked() {
                    self.request(Pending::Default);
                }
                if ui.button("Save").clicked() {
                    self.save(false);
                }
                if ui.button("Save As…").clicked() {
                    self.save(true);
                }
            });
            ui.menu_button("Edit", |ui| {
                let undo = self.doc.history().next_undo().map(|w| format!("Undo {w}"));
                if ui
                    .add_enabled(
                        undo.is_some(),
                        egui::Button::new(undo.unwrap_or("Undo".into())),
                    )
                    .clicked()
                {
                    self.undo();
                }
                let redo = self.doc.history().next_redo().map(|w| format!("Redo {w}"));
                if ui
                    .add_enabled(
                        redo.is_some(),
                        egui::Button::new(redo.unwrap_or("Redo".into())),
                    )
                    .clicked()
                {
                    self.redo();
                }
            });
            ui.separator();
            ui.label("path:");
            ui.add(
                egui::TextEdit::singleline(&mut self.typed_path)
                    .hint_text("type a path when no file dialog is available")
                    .desired_width(260.0),
            );
            if ui.button("Open path").clicked() && !self.typed_path.trim().is_empty() {
                let p = PathBuf::from(self.typed_path.trim());
                self.request(Pending::Open(p));
            }
            if ui.button("Save to path").clicked() && !self.typed_path.trim().is_empty() {
                let p = PathBuf::from(self.typed_path.trim());
                self.save_to(p);
            }
        });
    }

    pub(super) fn unsaved_prompt(&mut self, ui: &mut egui::Ui) {
        let Some(action) = self.pending.clone() else {
            return;
        };
        let mut answer = None;
        egui::Window::new("Unsaved changes")
            .collapsible(false)
            .resizable(false)
            .show(ui.ctx(), |ui| {
                ui.label("The scene has edits that are not saved.");
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        answer = Some(0);
                    }
                    if ui.button("Discard").clicked() {
                        answer = Some(1);
                    }
                    if ui.button("Cancel").clicked() {
                        answer = Some(2);
                    }
                });
            });
        match answer {
            Some(0) => {
                self.save(false);
                self.pending = None;
                if !self.doc.dirty() {
                    self.perform(action);
                }
            }
            Some(1) => {
                self.pending = None;
                self.perform(action);
            }
            Some(2) => self.pending = None,
            _ => {}
        }
    }
}
