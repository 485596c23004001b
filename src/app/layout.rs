//! The window's layout: toolbar, status bar, canvas (with its grid and scale bar) and
//! dialogs, and the document's preview when no run is loaded.

use super::canvas::{self, ColourMode, DisplacementMode};
use super::runner::{Command, Snapshot};
use super::snapshot::Particle;
use super::tools::{Selection, Tool};
use super::{Preview, SandApp};
use crate::scene::{Scene, build};
use crate::sim::DVec2;
use std::sync::Arc;

impl SandApp {
    /// The toolbar. Long by nature (a reason, as issue 17 asks): egui lays widgets out in
    /// call order, so the function reads as the bar reads, left to right.
    pub(super) fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let playing = self.playing();
            if ui
                .add_enabled(!playing, egui::Button::new("Play"))
                .clicked()
            {
                self.play();
            }
            if ui
                .add_enabled(playing, egui::Button::new("Pause"))
                .clicked()
            {
                self.pause();
            }
            if ui
                .add_enabled(!playing, egui::Button::new("Step"))
                .clicked()
            {
                self.step(1);
            }
            if ui
                .add_enabled(
                    !playing,
                    egui::Button::new(format!("Step {}", self.run.step_n)),
                )
                .clicked()
            {
                self.step(self.run.step_n);
            }
            ui.add(egui::DragValue::new(&mut self.run.step_n).range(1..=1_000_000));
            if ui
                .add_enabled(!playing, egui::Button::new("Run until ratio <"))
                .on_hover_text(
                    "run until the unbalanced-force ratio (mean net force over mean contact \
                     force) is below this, then pause: the usual way to settle a sample",
                )
                .clicked()
            {
                self.run_until_ratio(self.run.until_ratio);
            }
            ui.add(
                egui::DragValue::new(&mut self.run.until_ratio)
                    .range(1e-9..=1.0)
                    .speed(1e-4)
                    .custom_formatter(|v, _| format!("{v:.0e}")),
            );
            let (label, hint) = self.reset_target();
            if ui.button(label).on_hover_text(hint).clicked() {
                self.reset();
            }
            ui.separator();
            ui.label("snapshot every");
            if ui
                .add(
                    egui::DragValue::new(&mut self.run.interval)
                        .range(10..=500)
                        .suffix(" steps"),
                )
                .changed()
            {
                self.run
                    .runner
                    .send(Command::SetInterval(self.run.interval));
            }
            ui.separator();
            for t in Tool::ALL {
                let editing = !playing;
                if ui
                    .add_enabled(
                        editing || t == Tool::Select,
                        egui::Button::selectable(self.tools.tool == t, t.label()),
                    )
                    .on_hover_text(t.hint())
                    .clicked()
                {
                    self.tools.set_tool(t);
                }
            }
            ui.separator();
            if ui
                .button("Fit")
                .on_hover_text("fit the scene in the view")
                .clicked()
            {
                self.view.refit();
            }
        });
        ui.horizontal_wrapped(|ui| {
            ui.label("overlays:");
            ui.checkbox(&mut self.view.overlays.links, "links");
            ui.checkbox(&mut self.view.overlays.forces, "force chains");
            ui.checkbox(&mut self.view.overlays.velocities, "velocities");
            ui.checkbox(&mut self.view.overlays.displacements, "displacements");
            if self.view.overlays.displacements {
                let m = &mut self.view.overlays.displacement_mode;
                ui.radio_value(m, DisplacementMode::Arrows, "as arrows");
                ui.radio_value(m, DisplacementMode::Colour, "as colour");
            }
            ui.checkbox(&mut self.view.overlays.wall_forces, "wall forces");
            if ui
                .button("Set reference")
                .on_hover_text("displacements from now")
                .clicked()
            {
                self.set_reference();
            }
            ui.separator();
            ui.label("colour:");
            egui::ComboBox::from_id_salt("colour")
                .selected_text(format!("{:?}", self.view.colour).to_lowercase())
                .show_ui(ui, |ui| {
                    for c in [
                        ColourMode::Material,
                        ColourMode::Speed,
                        ColourMode::Radius,
                        ColourMode::Layer,
                    ] {
                        ui.selectable_value(
                            &mut self.view.colour,
                            c,
                            format!("{c:?}").to_lowercase(),
                        );
                    }
                });
            ui.label("bands");
            ui.add(
                egui::DragValue::new(&mut self.view.layer_band)
                    .range(1e-4..=10.0)
                    .speed(0.001)
                    .suffix(" m"),
            );
            if ui
                .button("Set layers")
                .on_hover_text("colour the discs by horizontal band, now")
                .clicked()
            {
                self.set_layers();
            }
            ui.checkbox(&mut self.tools.snap, "snap")
                .on_hover_text("snap to points, walls and the grid; hold Alt to place freely");
            ui.checkbox(&mut self.view.show_plots, "plots");
            ui.checkbox(&mut self.console.open, "console");
        });
    }

    pub(super) fn status_bar(&mut self, ui: &mut egui::Ui) {
        let s = self.shown();
        ui.horizontal_wrapped(|ui| {
            ui.label(format!("t = {:.5} s", s.time));
            ui.separator();
            // The rate of the last batch means nothing once paused.
            if self.playing() {
                ui.label(format!("{:.0} steps/s", s.steps_per_second));
            } else {
                ui.label("– steps/s");
            }
            ui.separator();
            ui.label(format!("{:.0} fps", self.view.fps()));
            ui.separator();
            if s.polygons.is_empty() {
                ui.label(format!("{} discs", s.pos.len()));
            } else {
                ui.label(format!("{} discs, {} polygons", s.pos.len(), s.polygons.len()));
            }
            ui.separator();
            // A polygon's contacts count by their points (a face on a face is two).
            let contacts = s.links.len() + s.wall_links.len() + s.polygon_links.len();
            ui.label(format!("{contacts} contacts"));
            ui.separator();
            ui.label(match s.unbalanced {
                Some(r) => format!("unbalanced {r:.2e}"),
                None => "unbalanced: – (no contact)".to_string(),
            })
            .on_hover_text("unbalanced-force ratio: mean net force on the free discs over the mean contact force");
            if let Some(x) = s.until_ratio {
                ui.label(format!("(running until < {x:.0e})"));
            }
            ui.separator();
            if s.dt > 0.0 {
                ui.label(format!("dt = {:.3e} s", s.dt));
            } else {
                ui.label("dt: – (the scene does not build)");
            }
            ui.separator();
            if self.waiting_for_state() {
                ui.label("taking the run's state…");
            }
            ui.label(if self.playing() {
                "running"
            } else if self.run.loaded {
                "paused"
            } else {
                "editing"
            });
            if let Some(p) = self.doc.path() {
                ui.separator();
                ui.label(format!(
                    "{}{}{}",
                    p.display(),
                    if self.doc.dirty() { " *" } else { "" },
                    if super::files::is_shipped(p) {
                        " (a shipped example: Save writes a new file)"
                    } else {
                        ""
                    }
                ));
            }
            if let Some(p) = self.tools.hover() {
                ui.separator();
                ui.label(format!("x = {:.5} m, y = {:.5} m", p.x, p.y));
                let how = self.tools.snapped.label();
                if !how.is_empty() {
                    ui.label(how);
                }
            }
            if let Some(n) = &self.notice {
                ui.separator();
                ui.colored_label(egui::Color32::LIGHT_GREEN, n);
            }
            if let Some(why) = &self.tools.refusal {
                ui.separator();
                ui.colored_label(egui::Color32::LIGHT_RED, why);
            }
        });
    }

    pub(super) fn canvas(&mut self, ui: &mut egui::Ui) {
        let (response, painter) =
            ui.allocate_painter(ui.available_size(), egui::Sense::click_and_drag());
        let rect = response.rect;
        painter.rect_filled(rect, 0.0, egui::Color32::from_gray(30));
        let snap = self.shown();
        self.view.frame(rect, &snap);
        self.canvas_input(ui, &response, rect);
        self.draw_grid(&painter, rect);
        let selected_prims: Vec<usize> = match self.tools.selection {
            Selection::Wall(w) => {
                let n = self.preview().prim_wall.len();
                (0..n)
                    .filter(|&k| self.preview().prim_wall[k] == w)
                    .collect()
            }
            _ => Vec::new(),
        };
        let selected = canvas::Selected {
            // The listed discs and polygons come first in the world: the same index; a
            // generated particle's selection holds its world index.
            disc: match self.tools.selection {
                Selection::Disc(i) | Selection::Generated(Particle::Disc(i)) => Some(i),
                _ => None,
            },
            polygon: match self.tools.selection {
                Selection::Polygon(i) | Selection::Generated(Particle::Polygon(i)) => Some(i),
                _ => None,
            },
            prims: &selected_prims,
        };
        let materials: Vec<String> = self.doc.scene().materials.keys().cloned().collect();
        self.view.paint(&painter, rect, &snap, selected, &materials);
        self.draw_tool_preview(&painter, rect);
        self.draw_scale_bar(&painter, rect);
        if let Some((shown, total)) = self.view.drawn.chains_subset {
            painter.text(
                rect.left_top() + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                format!("force chains: the strongest {shown} of {total} drawn"),
                egui::FontId::proportional(13.0),
                egui::Color32::LIGHT_YELLOW,
            );
        }
        if !self.run.loaded
            && let Some(p) = self.document_problem()
        {
            painter.text(
                rect.left_bottom() + egui::vec2(8.0, -8.0),
                egui::Align2::LEFT_BOTTOM,
                format!("the scene does not build yet: {p}"),
                egui::FontId::proportional(13.0),
                egui::Color32::LIGHT_RED,
            );
        }
    }

    /// What Reset goes back to, and its tooltip: the document, which is the scene at t = 0
    /// or, after an edit while paused, the edited state at the time it was paused.
    pub fn reset_target(&self) -> (String, String) {
        match self.doc.scene().state.as_ref().filter(|s| s.time > 0.0) {
            Some(st) => (
                format!("Reset to t = {:.4} s", st.time),
                format!(
                    "back to the edited state at t = {:.6} s (the run was edited while paused); \
                     open the scene again for its start",
                    st.time
                ),
            ),
            None => (
                "Reset to t = 0".to_string(),
                "back to the scene as edited, at t = 0".to_string(),
            ),
        }
    }

    fn draw_grid(&self, painter: &egui::Painter, rect: egui::Rect) {
        let (lo, hi) = self.view.camera.visible(rect);
        let step = nice_step((hi.x - lo.x) / 10.0);
        let stroke = egui::Stroke::new(1.0, egui::Color32::from_gray(45));
        let mut x = (lo.x / step).floor() * step;
        while x <= hi.x {
            let a = self.view.camera.to_screen(rect, DVec2::new(x, lo.y));
            let b = self.view.camera.to_screen(rect, DVec2::new(x, hi.y));
            painter.line_segment([a, b], stroke);
            x += step;
        }
        let mut y = (lo.y / step).floor() * step;
        while y <= hi.y {
            let a = self.view.camera.to_screen(rect, DVec2::new(lo.x, y));
            let b = self.view.camera.to_screen(rect, DVec2::new(hi.x, y));
            painter.line_segment([a, b], stroke);
            y += step;
        }
    }

    fn draw_scale_bar(&self, painter: &egui::Painter, rect: egui::Rect) {
        let len = nice_step(120.0 / self.view.camera.scale);
        let px = (len * self.view.camera.scale) as f32;
        let a = rect.right_bottom() + egui::vec2(-20.0 - px, -20.0);
        let b = a + egui::vec2(px, 0.0);
        let stroke = egui::Stroke::new(2.0, egui::Color32::WHITE);
        painter.line_segment([a, b], stroke);
        painter.line_segment([a, a - egui::vec2(0.0, 5.0)], stroke);
        painter.line_segment([b, b - egui::vec2(0.0, 5.0)], stroke);
        painter.text(
            a + egui::vec2(px / 2.0, -8.0),
            egui::Align2::CENTER_BOTTOM,
            format_length(len),
            egui::FontId::proportional(12.0),
            egui::Color32::WHITE,
        );
    }

    /// The problems, in a panel under the toolbar: it covers neither the menu nor the canvas,
    /// and its lines wrap to the window's width, whatever panels are open.
    pub(super) fn problems(&mut self, ui: &mut egui::Ui) {
        let mut close = false;
        ui.horizontal(|ui| {
            ui.colored_label(egui::Color32::LIGHT_RED, "Problems");
            close = ui.button("Dismiss").clicked();
        });
        egui::ScrollArea::vertical()
            .max_height(160.0)
            .auto_shrink([false, true])
            .show(ui, |ui| {
                for m in &self.messages {
                    ui.add(egui::Label::new(m).wrap());
                }
            });
        if close {
            self.messages.clear();
        }
    }

    pub(super) fn dialogs(&mut self, ui: &mut egui::Ui) {
        self.unsaved_prompt(ui);
    }
}

/// 1, 2 or 5 times a power of ten, near `x`.
pub(super) fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.max(1e-12).log10().floor());
    let m = x / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn format_length(m: f64) -> String {
    if m >= 1.0 {
        format!("{m} m")
    } else if m >= 1e-2 {
        format!("{} cm", (m * 1e2 * 1e6).round() / 1e6)
    } else {
        format!("{} mm", (m * 1e3 * 1e6).round() / 1e6)
    }
}

pub(super) fn make_preview(doc: &Scene, revision: u64) -> Preview {
    match build(doc) {
        Ok(world) => Preview {
            revision,
            prim_wall: world.prims().iter().map(|p| p.wall as usize).collect(),
            snapshot: Arc::new(Snapshot::of(&world)),
            problem: None,
            world: Some(world),
        },
        Err(e) => {
            let problem = super::diagnose::explain(doc, &e);
            // Draw what can be drawn: the discs as written, and each wall that compiles.
            let names: Vec<&String> = doc.materials.keys().collect();
            let mut snap = Snapshot::default();
            for d in &doc.discs {
                snap.pos.push(d.pos);
                snap.vel.push(d.vel);
                snap.radius.push(d.radius.abs());
                snap.material
                    .push(names.iter().position(|n| **n == d.material).unwrap_or(0) as u16);
            }
            let mut prim_wall = Vec::new();
            for (k, w) in doc.walls.iter().enumerate() {
                if let Ok(wall) = crate::scene::build::wall(&format!("walls[{k}]"), w, 0) {
                    let (prims, _) = crate::sim::walls::compile(&[wall]);
                    for p in prims {
                        snap.prims.push((p.shape, true));
                        prim_wall.push(k);
                    }
                }
            }
            Preview {
                revision,
                snapshot: Arc::new(snap),
                prim_wall,
                problem: Some(problem),
                world: None,
            }
        }
    }
}
