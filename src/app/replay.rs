//! The replay of a run read back from dumps ([`crate::replay::Replay`]): a time slider over
//! the frames, play and step, and the overlays the frames' fields allow (velocities,
//! displacements from the first frame, colours by material, speed, radius or layer, a tracked
//! disc and its path; contact links and force chains when the scene is known, a frame then
//! being made into a world).
//!
//! One frame is loaded at a time, when the slider reaches it: a series of a million discs a
//! frame costs one frame.

use super::canvas::{self, ColourMode, Drawn, Overlays, PaintInput};
use super::runner::Snapshot;
use super::view::View;
use crate::io::lammps_dump::Frame;
use crate::replay::Replay;
use crate::sim::DVec2;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Frames shown per second while playing.
const PLAY_FPS: f64 = 10.0;

/// The replay panel.
pub struct ReplayPanel {
    /// The series.
    pub replay: Replay,
    /// The frame shown.
    pub frame: usize,
    /// Advancing by itself.
    pub playing: bool,
    /// Overlays.
    pub overlays: Overlays,
    /// Colour mode.
    pub colour: ColourMode,
    /// What the last paint drew.
    pub drawn: Drawn,
    /// Why the frame shown could not be loaded, if it could not.
    pub error: Option<String>,
    /// A tracked disc (its index in the frames), with its path over the frames visited.
    pub tracked: Option<usize>,
    /// Positions of the tracked disc, by frame, as the frames are shown.
    pub track: std::collections::BTreeMap<usize, DVec2>,
    view: View,
    fitted: bool,
    loaded: Option<(usize, Arc<Snapshot>, Vec<u32>)>,
    /// Positions of the first frame, by atom: the displacements' reference.
    reference: Vec<DVec2>,
    last_advance: Option<Instant>,
    paint_cache: canvas::PaintCache,
}

impl ReplayPanel {
    /// A panel on the dumps (or export folder) `paths`.
    pub fn open(paths: &[PathBuf]) -> Result<Self, crate::replay::ReplayError> {
        Ok(Self::new(Replay::open(paths)?))
    }

    /// A panel on `replay`, at its first frame.
    pub fn new(replay: Replay) -> Self {
        Self {
            replay,
            frame: 0,
            playing: false,
            overlays: Overlays::default(),
            colour: ColourMode::Material,
            drawn: Drawn::default(),
            error: None,
            tracked: None,
            track: std::collections::BTreeMap::new(),
            view: View::default(),
            fitted: false,
            loaded: None,
            reference: Vec::new(),
            last_advance: None,
            paint_cache: canvas::PaintCache::default(),
        }
    }

    /// Shows frame `k` (clamped to the series).
    pub fn set_frame(&mut self, k: usize) {
        self.frame = k.min(self.replay.len().saturating_sub(1));
    }

    /// Moves `delta` frames, forwards or back.
    pub fn step(&mut self, delta: isize) {
        let k = self.frame as isize + delta;
        self.set_frame(k.max(0) as usize);
    }

    /// The snapshot of the frame shown, loading it if needed: a world of the scene (walls and
    /// contacts) when the scene is known, else the discs alone.
    pub fn snapshot(&mut self) -> Option<Arc<Snapshot>> {
        if let Some((k, s, _)) = &self.loaded
            && *k == self.frame
        {
            return Some(s.clone());
        }
        let k = self.frame;
        let frame = match self.replay.frame(k) {
            Ok(f) => f,
            Err(e) => {
                self.error = Some(e.to_string());
                return None;
            }
        };
        let (snap, layers) = if self.replay.scene.is_some() {
            match self.replay.world(k) {
                Ok(w) => (Snapshot::of(&w), w.discs().layer.clone()),
                Err(e) => {
                    self.error = Some(e.to_string());
                    return None;
                }
            }
        } else {
            frame_snapshot(&self.replay, k, &frame)
        };
        if self.reference.is_empty() || self.reference.len() != snap.pos.len() {
            // The discs of the first frame (its polygons are not discs of the snapshot).
            let discs = |f0: Frame| -> Vec<DVec2> {
                (0..f0.len())
                    .filter(|&i| self.replay.polygon_of(f0.id[i]).is_none())
                    .map(|i| f0.pos[i])
                    .collect()
            };
            self.reference = match self.replay.frame(0).map(discs) {
                Ok(p0) if p0.len() == snap.pos.len() => p0,
                _ => snap.pos.clone(),
            };
        }
        self.error = None;
        let snap = Arc::new(snap);
        self.loaded = Some((k, snap.clone(), layers));
        Some(snap)
    }

    /// Draws the panel: the controls, then the frame.
    // Long by nature: egui lays widgets out in call order, so this reads as the panel does.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        if self.playing {
            let now = Instant::now();
            let due = self
                .last_advance
                .is_none_or(|t| now.duration_since(t) >= Duration::from_secs_f64(1.0 / PLAY_FPS));
            if due {
                if self.frame + 1 < self.replay.len() {
                    self.frame += 1;
                } else {
                    self.playing = false;
                }
                self.last_advance = Some(now);
            }
            ui.ctx().request_repaint();
        }
        let last = self.replay.len().saturating_sub(1);
        ui.horizontal(|ui| {
            if ui
                .button(if self.playing { "Pause" } else { "Play" })
                .clicked()
            {
                self.playing = !self.playing;
                if self.playing && self.frame == last {
                    self.frame = 0;
                }
            }
            if ui.button("Previous frame").clicked() {
                self.step(-1);
            }
            if ui.button("Next frame").clicked() {
                self.step(1);
            }
            ui.add(egui::Slider::new(&mut self.frame, 0..=last).text("frame"));
            ui.label(format!(
                "t = {:.6} s, {} of {}",
                self.replay.time(self.frame),
                self.frame + 1,
                self.replay.len()
            ));
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.overlays.velocities, "Velocities");
            ui.checkbox(&mut self.overlays.displacements, "Displacements");
            let scene = self.replay.scene.is_some();
            ui.add_enabled(
                scene,
                egui::Checkbox::new(&mut self.overlays.links, "Contacts"),
            );
            ui.add_enabled(
                scene,
                egui::Checkbox::new(&mut self.overlays.forces, "Force chains"),
            );
            let mut tracking = self.tracked.is_some();
            if ui.checkbox(&mut tracking, "Track disc").changed() {
                self.tracked = tracking.then_some(0);
                self.track.clear();
            }
            if let Some(i) = &mut self.tracked
                && ui.add(egui::DragValue::new(i)).changed()
            {
                self.track.clear();
            }
            egui::ComboBox::from_id_salt("replay colour")
                .selected_text(format!("{:?}", self.colour))
                .show_ui(ui, |ui| {
                    for c in [
                        ColourMode::Material,
                        ColourMode::Speed,
                        ColourMode::Radius,
                        ColourMode::Layer,
                    ] {
                        ui.selectable_value(&mut self.colour, c, format!("{c:?}"));
                    }
                });
        });
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::RED, e);
        }
        let Some(snap) = self.snapshot() else {
            return;
        };
        let (rect, response) = ui.allocate_exact_size(ui.available_size(), egui::Sense::drag());
        let nothing = snap.pos.is_empty() && snap.polygons.is_empty();
        if !self.fitted && !nothing {
            let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
            // The discs and the polygons (their bounding circles) are in view.
            let polygons = snap.polygons.pos.iter().zip(&snap.polygons.radius);
            for (p, r) in snap.pos.iter().zip(&snap.radius).chain(polygons) {
                lo = lo.min(*p - *r);
                hi = hi.max(*p + *r);
            }
            self.view.fit(rect, lo, hi);
            self.fitted = true;
        }
        if response.dragged() {
            self.view.pan(response.drag_delta());
        }
        if let Some(cursor) = response.hover_pos() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.view
                    .zoom_about(rect, cursor, (scroll as f64 * 0.002).exp());
            }
        }
        let layers = self
            .loaded
            .as_ref()
            .map(|l| l.2.clone())
            .unwrap_or_default();
        let input = PaintInput {
            colour: self.colour,
            overlays: self.overlays,
            layers: &layers,
            polygon_layers: &[],
            reference: &self.reference,
            polygon_reference: &[],
            selected_disc: None,
            selected_polygon: None,
            selected_prims: &[],
            // The dump's layers are its own numbers, not bands of a height.
            layer_band: 0.0,
            materials: &[],
        };
        let painter = ui.painter_at(rect);
        self.drawn = canvas::paint(
            &painter,
            rect,
            &self.view,
            &snap,
            &input,
            &mut self.paint_cache,
        );
        if let Some(i) = self.tracked.filter(|&i| i < snap.pos.len()) {
            self.track.insert(self.frame, snap.pos[i]);
            canvas::paint_track(&painter, rect, &self.view, self.track.values());
            painter.circle_stroke(
                self.view.to_screen(rect, snap.pos[i]),
                snap.radius[i] as f32 * self.view.scale as f32 + 2.0,
                egui::Stroke::new(2.0, egui::Color32::YELLOW),
            );
        }
    }
}

/// Frame `k` (`frame`) of `replay` drawn from the frame alone (no scene: no walls, no
/// contacts): its polygons placed from their outlines (sand's polygons.csv, or a body
/// export's data file), its other atoms as discs of their dumped radius; with the discs'
/// layers from the export's atom types.
fn frame_snapshot(replay: &Replay, k: usize, frame: &Frame) -> (Snapshot, Vec<u32>) {
    let layer_of = |kind: u32| {
        replay
            .manifest
            .as_ref()
            .and_then(|m| m.types.iter().find(|t| t.id == kind))
            .map_or(0, |t| t.layer)
    };
    let mut snap = Snapshot {
        time: replay.time(k),
        steps: frame.step,
        ..Snapshot::default()
    };
    let mut layers = Vec::with_capacity(frame.len());
    let shown = &mut snap.polygons;
    for i in 0..frame.len() {
        let material = frame.kind[i].saturating_sub(1) as u16;
        if let Some(outline) = replay.outline_at(frame, i) {
            let c = frame.pos[i];
            shown.pos.push(c);
            shown.vel.push(frame.vel[i]);
            shown.spin.push(frame.omega[i]);
            shown
                .radius
                .push(outline.iter().map(|v| v.distance(c)).fold(0.0, f64::max));
            shown.material.push(material);
            shown.layer.push(layer_of(frame.kind[i]));
            shown.start.push(shown.vertices.len() as u32);
            shown.vertices.extend(outline);
            continue;
        }
        snap.pos.push(frame.pos[i]);
        snap.vel.push(frame.vel[i]);
        snap.radius
            .push(frame.radius.as_ref().map_or(1e-3, |r| r[i]));
        snap.material.push(material);
        layers.push(layer_of(frame.kind[i]));
    }
    if !shown.pos.is_empty() {
        shown.start.push(shown.vertices.len() as u32);
    }
    (snap, layers)
}
