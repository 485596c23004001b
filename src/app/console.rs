//! The Lua console: an input line with history, multi-line chunks continued while
//! incomplete, the output of `print` and of errors, and a Stop button.
//!
//! Scripts run on a worker thread that owns the Lua state (which cannot leave its thread), so
//! a long or runaway script never freezes the window; Stop, the time limit and the memory
//! limit end it. A chunk that changes the scene is one undoable edit.

use super::SandApp;
use crate::scene::Scene;
use crate::script::{Limits, ScriptHost, is_complete_chunk};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::time::Duration;

/// What a console line is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineKind {
    /// What the user typed.
    Input,
    /// What the script printed.
    Output,
    /// An error.
    Error,
}

struct Job {
    code: String,
    scene: Scene,
}

struct Reply {
    output: Vec<String>,
    result: Result<Scene, String>,
}

struct Worker {
    jobs: Sender<Job>,
    replies: Receiver<Reply>,
    stop: Arc<AtomicBool>,
}

impl Worker {
    fn start() -> Option<Self> {
        let (jobs, job_rx) = channel::<Job>();
        let (reply_tx, replies) = channel();
        let (stop_tx, stop_rx) = channel();
        std::thread::Builder::new()
            .name("sand-lua".into())
            .spawn(move || {
                let limits = Limits {
                    time: Some(Duration::from_secs(60)),
                    ..Limits::default()
                };
                let Ok(mut host) = ScriptHost::new(crate::scene::Scene::empty(), limits) else {
                    return;
                };
                let _ = stop_tx.send(host.stop_handle());
                while let Ok(job) = job_rx.recv() {
                    host.set_scene(job.scene);
                    let reply = match host.eval("console", &job.code) {
                        Ok(output) => Reply {
                            output,
                            result: Ok(host.scene()),
                        },
                        Err(e) => Reply {
                            output: host.take_output(),
                            result: Err(e.to_string()),
                        },
                    };
                    if reply_tx.send(reply).is_err() {
                        return;
                    }
                }
            })
            .ok()?;
        let stop = stop_rx.recv_timeout(Duration::from_secs(5)).ok()?;
        Some(Self {
            jobs,
            replies,
            stop,
        })
    }
}

/// The console's state.
#[derive(Default)]
pub struct Console {
    /// Shown.
    pub open: bool,
    /// Everything shown so far.
    pub lines: Vec<(LineKind, String)>,
    /// The input line.
    pub input: String,
    /// Lines of a chunk still incomplete.
    pub pending: String,
    /// Chunks run, oldest first.
    pub history: Vec<String>,
    history_pos: Option<usize>,
    /// A chunk is running.
    pub running: bool,
    worker: Option<Worker>,
}

impl Console {
    fn push(&mut self, kind: LineKind, text: &str) {
        for line in text.lines() {
            self.lines.push((kind, line.to_string()));
        }
        // Keep the scroll area bounded.
        let excess = self.lines.len().saturating_sub(5000);
        self.lines.drain(..excess);
    }
}

impl SandApp {
    /// Submits a line to the console, as Enter does: it runs once the chunk is complete.
    pub fn console_submit(&mut self, line: &str) {
        let c = &mut self.console;
        c.push(
            LineKind::Input,
            &format!("{} {line}", if c.pending.is_empty() { ">" } else { ">>" }),
        );
        c.pending.push_str(line);
        c.pending.push('\n');
        if !is_complete_chunk(&c.pending) {
            return;
        }
        let code = std::mem::take(&mut c.pending);
        if code.trim().is_empty() {
            return;
        }
        c.history.push(code.trim_end().to_string());
        c.history_pos = None;
        self.console_run(code);
    }

    /// Sends a complete chunk to the worker, with the present scene.
    fn console_run(&mut self, code: String) {
        if self.playing() {
            self.console.push(
                LineKind::Error,
                "pause the run first: a script edits the scene",
            );
            return;
        }
        if self.console.running {
            self.console
                .push(LineKind::Error, "a chunk is still running (Stop ends it)");
            return;
        }
        if !self.detach_run() {
            // The chunk runs on the run's state, once the runner has sent it.
            self.when_detached(move |app| app.console_run(code));
            return;
        }
        if self.console.worker.is_none() {
            self.console.worker = Worker::start();
        }
        let Some(w) = &self.console.worker else {
            self.console
                .push(LineKind::Error, "the Lua state could not be started");
            return;
        };
        if w.jobs
            .send(Job {
                code,
                scene: self.doc.scene().clone(),
            })
            .is_ok()
        {
            self.console.running = true;
        } else {
            self.console.worker = None;
            self.console
                .push(LineKind::Error, "the Lua worker has stopped; try again");
        }
    }

    /// Runs a Lua file as one chunk (the host reads it; the script itself gets no file access).
    pub fn console_run_file(&mut self, path: &std::path::Path) {
        match std::fs::read_to_string(path) {
            Ok(code) => {
                self.console.pending.clear();
                self.console
                    .push(LineKind::Input, &format!("> -- {}", path.display()));
                self.console_run(code);
            }
            Err(e) => self
                .console
                .push(LineKind::Error, &format!("{}: {e}", path.display())),
        }
    }

    /// Stops the running chunk.
    pub fn console_stop(&mut self) {
        if let Some(w) = &self.console.worker {
            w.stop.store(true, Ordering::SeqCst);
        }
    }

    /// Takes the worker's reply, if any: prints it, and applies the new scene as one edit.
    pub(super) fn poll_console(&mut self) {
        let Some(w) = &self.console.worker else {
            return;
        };
        let reply = match w.replies.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return,
            Err(TryRecvError::Disconnected) => {
                self.console.worker = None;
                self.console.running = false;
                self.console.push(LineKind::Error, "the Lua worker stopped");
                return;
            }
        };
        self.console.running = false;
        for line in &reply.output {
            self.console.push(LineKind::Output, line);
        }
        match reply.result {
            Ok(scene) => {
                if scene != *self.doc.scene() {
                    self.edit("script", move |s| *s = scene);
                }
            }
            Err(e) => self.console.push(LineKind::Error, &e),
        }
    }

    /// The Lua console's panel. Long by nature: egui lays widgets out in call order, so the
    /// function reads as the panel does, top to bottom.
    pub(super) fn console_panel(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.heading("Lua console");
            if ui
                .add_enabled(self.console.running, egui::Button::new("Stop"))
                .clicked()
            {
                self.console_stop();
            }
            if ui.button("Clear").clicked() {
                self.console.lines.clear();
            }
            if ui
                .button("Run file…")
                .on_hover_text(
                    "run a Lua file (the typed path, or pick one), e.g. scripts/lattice.lua",
                )
                .clicked()
            {
                let path = if self.typed_path.trim().is_empty() {
                    rfd::FileDialog::new()
                        .add_filter("Lua", &["lua"])
                        .pick_file()
                } else {
                    Some(std::path::PathBuf::from(self.typed_path.trim()))
                };
                if let Some(p) = path {
                    self.console_run_file(&p);
                }
            }
        });
        ui.label("the sand API (docs/lua-api.md), e.g. sand.lattice{kind=\"dense\", n=10, m=5, x0=0.01, y0=0.01, rmin=0.002, rmax=0.003, material=\"sand\"}");
        let height = (ui.available_height() - 40.0).max(60.0);
        egui::ScrollArea::vertical()
            .max_height(height)
            .stick_to_bottom(true)
            .auto_shrink([false, false])
            .show(ui, |ui| {
                for (kind, text) in &self.console.lines {
                    let colour = match kind {
                        LineKind::Input => egui::Color32::LIGHT_BLUE,
                        LineKind::Output => egui::Color32::LIGHT_GRAY,
                        LineKind::Error => egui::Color32::LIGHT_RED,
                    };
                    ui.colored_label(colour, egui::RichText::new(text).monospace());
                }
                if self.console.running {
                    ui.label("running…");
                }
            });
        ui.horizontal(|ui| {
            ui.label(if self.console.pending.is_empty() {
                ">"
            } else {
                ">>"
            });
            let edit = ui.add(
                egui::TextEdit::singleline(&mut self.console.input)
                    .hint_text("Lua")
                    .code_editor()
                    .desired_width(f32::INFINITY),
            );
            if edit.has_focus() {
                let (up, down) = ui.input(|i| {
                    (
                        i.key_pressed(egui::Key::ArrowUp),
                        i.key_pressed(egui::Key::ArrowDown),
                    )
                });
                let c = &mut self.console;
                if up && !c.history.is_empty() {
                    let k = c
                        .history_pos
                        .map_or(c.history.len() - 1, |k| k.saturating_sub(1));
                    c.history_pos = Some(k);
                    c.input = c.history[k].clone();
                }
                if down && let Some(k) = c.history_pos {
                    if k + 1 < c.history.len() {
                        c.history_pos = Some(k + 1);
                        c.input = c.history[k + 1].clone();
                    } else {
                        c.history_pos = None;
                        c.input.clear();
                    }
                }
            }
            if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                let line = std::mem::take(&mut self.console.input);
                self.console_submit(&line);
                edit.request_focus();
            }
        });
    }
}
