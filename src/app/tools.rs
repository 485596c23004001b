//! The editing tools: what a click or a drag on the canvas does to the document.

pub mod generated;
pub mod polygons;

use super::SandApp;
use super::snap::Skip;
use super::snapshot::Particle;
use crate::scene::{DiscSpec, LatticeKindSpec, SplineEndSpec, SplineWallSpec, WallShape, WallSpec};
use crate::sim::DVec2;
use crate::sim::lattice::{Lattice, LatticeKind};
use egui::{Color32, Painter, Pos2, Rect, Response, Stroke};
pub use polygons::FillKind;

/// A tool of the toolbar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Select, move, delete; pick a disc to track while running; drag empty space to pan.
    Select,
    /// Place a disc: click, or drag for its radius.
    Disc,
    /// Place a polygon particle: click its vertices, Enter (or a click on the first) finishes;
    /// or, in regular mode, drag from the centre out to a corner.
    Polygon,
    /// Fill a rectangle with a lattice.
    Fill,
    /// Draw a segment: drag from end to end.
    Segment,
    /// Draw a polyline or polygon: click points, Enter to finish.
    Polyline,
    /// Draw an arc: click the centre, the start, then the end (counter-clockwise).
    Arc,
    /// Draw an infinite plane: drag from a point towards the free side.
    Plane,
    /// Draw a spline: click control points, Enter to finish.
    Spline,
    /// Place a probe: drag along the bed for a depth profile, or (velocity mode) drag up a
    /// station for a velocity profile.
    Probe,
    /// Place a measurement circle: drag from its centre out to its radius.
    Measure,
}

impl Tool {
    /// Every tool, in toolbar order.
    pub const ALL: [Tool; 11] = [
        Tool::Select,
        Tool::Disc,
        Tool::Polygon,
        Tool::Fill,
        Tool::Segment,
        Tool::Polyline,
        Tool::Arc,
        Tool::Plane,
        Tool::Spline,
        Tool::Probe,
        Tool::Measure,
    ];

    /// Toolbar label.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Select => "Select",
            Tool::Disc => "Disc",
            Tool::Polygon => "Polygon",
            Tool::Fill => "Fill",
            Tool::Segment => "Segment",
            Tool::Polyline => "Polyline",
            Tool::Arc => "Arc",
            Tool::Plane => "Plane",
            Tool::Spline => "Spline",
            Tool::Probe => "Probe",
            Tool::Measure => "Measure",
        }
    }

    /// What the tool does, for its tooltip.
    pub fn hint(self) -> &'static str {
        match self {
            Tool::Select => {
                "click to select (or, running, to track a disc); drag to move or pan; R + drag \
                 (or the handle) turns a polygon; Delete removes"
            }
            Tool::Disc => "click for a disc of the default radius, drag for its radius",
            Tool::Polygon => {
                "click the vertices of a convex polygon; Enter or a click on the first vertex \
                 finishes, Backspace drops the last; regular mode: drag from the centre to a corner"
            }
            Tool::Fill => {
                "drag a rectangle to fill with discs or random polygons on a lattice, or with a \
                 Voronoi fill"
            }
            Tool::Segment => "drag from one end to the other",
            Tool::Polyline => "click the points; Enter finishes (closed: a polygon)",
            Tool::Arc => {
                "click the centre, the start point, then the end point (counter-clockwise)"
            }
            Tool::Plane => "drag from a point of the plane towards its free side",
            Tool::Spline => "click control points; Enter finishes; drag them later with Select",
            Tool::Probe => {
                "drag along the bed: a flow-depth profile; with velocity mode, drag up a station: a velocity profile"
            }
            Tool::Measure => {
                "drag from the centre out to the radius: a measurement circle (porosity, coordination, stress, velocity)"
            }
        }
    }

    /// True for the tools that make discs or walls of the tool material.
    pub fn uses_material(self) -> bool {
        matches!(
            self,
            Tool::Disc
                | Tool::Polygon
                | Tool::Fill
                | Tool::Segment
                | Tool::Polyline
                | Tool::Arc
                | Tool::Plane
                | Tool::Spline
        )
    }
}

/// What is selected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Nothing.
    None,
    /// A disc of the document.
    Disc(usize),
    /// A wall of the document.
    Wall(usize),
    /// A polygon listed in the document's `polygons`.
    Polygon(usize),
    /// A particle made by a generator entry (its index in the world): shown, not editable
    /// until the generators are made single ([`SandApp::make_generated_single`]).
    Generated(super::snapshot::Particle),
}

/// What a drag in progress is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Pan,
    MoveDisc {
        index: usize,
        offset: DVec2,
    },
    MoveWall {
        index: usize,
        last: DVec2,
    },
    MovePoint {
        wall: usize,
        point: usize,
    },
    MovePolygon {
        index: usize,
        offset: DVec2,
    },
    /// Turning a polygon about its centroid `centre`; `last` the pointer's angle about it.
    RotatePolygon {
        index: usize,
        centre: DVec2,
        last: f64,
    },
    Shape {
        start: DVec2,
    },
}

/// The tools' state: the active tool, what is selected, the tools' parameters (edited in the
/// inspector) and the gesture in progress. Choosing a tool drops the shape in progress: the
/// tool is set through [`ToolState::set_tool`].
#[derive(Clone, Debug, PartialEq)]
pub struct ToolState {
    /// The active tool.
    pub(crate) tool: Tool,
    /// What is selected.
    pub(crate) selection: Selection,
    /// Material of new discs and walls.
    pub material: String,
    /// Radius of a clicked disc (m).
    pub disc_radius: f64,
    /// Lattice of the fill tool.
    pub dense: bool,
    /// Radius range of the fill tool (m).
    pub radius: [f64; 2],
    /// Density range of the fill tool (kg/m^3).
    pub density: [f64; 2],
    /// Seed of the fill tool.
    pub seed: u64,
    /// What the fill tool fills with.
    pub fill_kind: FillKind,
    /// Polygon fill: bounding diameters `[min, max]` (m).
    pub polygon_size: [f64; 2],
    /// Polygon fill: number of sides `[min, max]`.
    pub sides_range: [usize; 2],
    /// Polygon fill: axis ratio of the ellipse the vertices are drawn on, `[min, max]`.
    pub elongation: [f64; 2],
    /// Voronoi fill: number of cells.
    pub cells: usize,
    /// Voronoi fill: gap between fragments (m).
    pub gap: f64,
    /// Voronoi fill: Lloyd iterations.
    pub relax: usize,
    /// The polygon tool makes regular polygons (centre and corner) instead of clicked ones.
    pub polygon_regular: bool,
    /// Sides of a regular polygon.
    pub sides: usize,
    /// Circumradius of a regular polygon placed by a click (m).
    pub polygon_radius: f64,
    /// Density of new polygons (kg/m^3); `None`: the material's.
    pub polygon_density: Option<f64>,
    /// Rounding radius of new polygons and polygon fills (m); `None`: the scene's default
    /// (5% of the bounding radius).
    pub polygon_rounding: Option<f64>,
    /// Why the polygon tool refused the last outline (its points are kept to mend).
    pub refusal: Option<String>,
    /// New polylines and splines are closed.
    pub closed: bool,
    /// New splines: clamped ends (tangent from the first and last two points) instead of natural.
    pub clamped: bool,
    /// New splines: largest gap to their segments (m).
    pub spline_tolerance: f64,
    /// The probe tool places velocity stations instead of depth lines.
    pub velocity_probe: bool,
    /// Snap the drawing tools to points, walls and the grid (held off while Alt is down).
    pub snap: bool,
    /// What the last point placed or hovered was snapped to.
    pub snapped: super::snap::Snapped,
    /// Snapping applies to this frame's gesture (on, and Alt not held).
    snap_active: bool,
    /// R is held: a drag of a polygon turns it.
    rotate_held: bool,
    /// Spacing of the grid snapped to (m): a fifth of the drawn grid's.
    grid: f64,
    points: Vec<DVec2>,
    drag: Option<Drag>,
    hover: Option<DVec2>,
}

impl Default for ToolState {
    fn default() -> Self {
        Self {
            tool: Tool::Select,
            selection: Selection::None,
            material: String::new(),
            disc_radius: 0.003,
            dense: true,
            radius: [0.0022, 0.003],
            density: [2500.0, 2700.0],
            seed: 1,
            fill_kind: FillKind::Discs,
            polygon_size: [0.0045, 0.006],
            sides_range: [4, 8],
            elongation: [1.0, 1.5],
            cells: 40,
            gap: 5e-4,
            relax: 2,
            polygon_regular: false,
            sides: 6,
            polygon_radius: 0.004,
            polygon_density: None,
            polygon_rounding: None,
            refusal: None,
            closed: false,
            clamped: false,
            spline_tolerance: 2e-4,
            velocity_probe: false,
            snap: false,
            snapped: super::snap::Snapped::Free,
            snap_active: false,
            rotate_held: false,
            grid: 0.0,
            points: Vec::new(),
            drag: None,
            hover: None,
        }
    }
}

impl ToolState {
    /// The active tool.
    pub fn tool(&self) -> Tool {
        self.tool
    }

    /// Makes `tool` the active tool, dropping the shape in progress.
    pub fn set_tool(&mut self, tool: Tool) {
        self.cancel();
        self.tool = tool;
    }

    /// What is selected.
    pub fn selection(&self) -> Selection {
        self.selection
    }

    /// Drops a shape in progress.
    pub fn cancel(&mut self) {
        self.points.clear();
        self.drag = None;
        self.refusal = None;
    }

    /// Points clicked so far of the shape in progress.
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// The world point under the cursor (snapped, when snapping), if it is on the canvas.
    pub fn hover(&self) -> Option<DVec2> {
        self.hover
    }
}

/// The discs of a lattice filling the rectangle `[lo, hi]`, or none if it is too small.
pub fn fill_discs(s: &ToolState, lo: DVec2, hi: DVec2) -> Vec<DiscSpec> {
    let rmax = s.radius[1];
    let Some((kind, n, m)) = polygons::lattice_fit(s.dense, rmax, lo, hi) else {
        return Vec::new();
    };
    let lattice = Lattice {
        kind: match kind {
            LatticeKindSpec::Dense => LatticeKind::Dense,
            LatticeKindSpec::Regular => LatticeKind::Regular,
        },
        n,
        m,
        origin: lo + DVec2::splat(rmax),
        radius: s.radius,
        density: s.density,
        seed: s.seed,
    };
    lattice
        .discs()
        .into_iter()
        .map(|d| DiscSpec {
            density: Some(d.density),
            ..DiscSpec::new(d.pos, d.radius, &s.material)
        })
        .collect()
}

impl SandApp {
    /// The tools' material: the one chosen, or the document's first when it has no such
    /// material (a new document, a material removed).
    pub fn material_for_tools(&mut self) -> String {
        if !self
            .doc
            .scene()
            .materials
            .contains_key(&self.tools.material)
        {
            self.tools.material = self
                .doc
                .scene()
                .materials
                .keys()
                .next()
                .cloned()
                .unwrap_or_default();
        }
        self.tools.material.clone()
    }

    /// The disc of the shown state under `p`, if any.
    pub fn disc_at(&mut self, p: DVec2) -> Option<usize> {
        self.shown().disc_at(p)
    }

    /// The wall of the document within `reach` of `p`, if any.
    pub fn wall_at(&mut self, p: DVec2, reach: f64) -> Option<usize> {
        let s = self.shown();
        let best = s
            .prims
            .iter()
            .enumerate()
            .map(|(k, (prim, _))| (k, prim.foot(p).distance.abs()))
            .filter(|(_, d)| *d <= reach)
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        self.prim_wall(best.0)
    }

    /// Removes the selection.
    pub fn delete_selection(&mut self) {
        match self.tools.selection {
            Selection::Disc(i) if i < self.doc.scene().discs.len() => {
                self.edit("delete disc", move |s| {
                    s.discs.remove(i);
                });
            }
            Selection::Wall(w) if w < self.doc.scene().walls.len() => {
                self.edit("delete wall", move |s| {
                    s.walls.remove(w);
                });
            }
            Selection::Polygon(i) if i < self.doc.scene().polygons.len() => {
                self.edit("delete polygon", move |s| {
                    s.polygons.remove(i);
                });
            }
            _ => {}
        }
        self.tools.selection = Selection::None;
    }

    /// The polygon listed in the document under `p`, if any.
    pub fn polygon_at(&self, p: DVec2) -> Option<usize> {
        polygons::polygon_at(&self.doc.scene().polygons, p)
    }

    /// The polygon made by a generator entry under `p` (its index in the world), if any: the
    /// listed polygons come first in the world, the generated ones after them.
    pub fn generated_polygon_at(&mut self, p: DVec2) -> Option<usize> {
        let listed = self.doc.scene().polygons.len();
        self.shown().polygons.at(p, 0.0).filter(|&i| i >= listed)
    }

    /// The selection of disc `i` of the shown world: a listed disc, or a generator's.
    fn disc_selection(&self, i: usize) -> Selection {
        if i < self.doc.scene().discs.len() {
            Selection::Disc(i)
        } else {
            Selection::Generated(Particle::Disc(i))
        }
    }

    /// Makes the particles of the generator entries of the selected generated particle's kind
    /// single (`generated::single`: written one by one, the world's order and every index
    /// kept), as one edit, and selects that particle, now editable. Reports why not if the
    /// document does not build.
    pub fn make_generated_single(&mut self) {
        let Selection::Generated(which) = self.tools.selection else {
            return;
        };
        let discs = matches!(which, Particle::Disc(_));
        match generated::single(self.doc.scene(), discs) {
            Ok((scene, made)) => {
                let what = if discs {
                    format!("make {} generated discs single", made.discs)
                } else {
                    format!("make {} generated polygons single", made.polygons)
                };
                self.edit(&what, move |s| *s = scene);
                self.tools.selection = match which {
                    Particle::Disc(i) => Selection::Disc(i),
                    Particle::Polygon(i) => Selection::Polygon(i),
                };
            }
            Err(e) => self.report(format!("the generators cannot be made single: {e}")),
        }
    }

    /// Where the turning handle of polygon `i` is drawn: above its centroid along its body's
    /// y axis, out of its bounding circle by `gap` (m); with the centroid.
    fn rotate_handle(&self, i: usize, gap: f64) -> Option<(DVec2, DVec2)> {
        let spec = self.doc.scene().polygons.get(i)?;
        let (v, c) = polygons::outline(spec)?;
        let r = v.iter().map(|q| q.distance(c)).fold(0.0, f64::max);
        let up = DVec2::from_angle(spec.angle + std::f64::consts::FRAC_PI_2);
        Some((c + up * (r + gap), c))
    }

    /// Adds the polygon of the polygon tool with these world vertices, if the core takes it:
    /// a clockwise order is turned round; a refused outline is kept in progress, with the
    /// reason in [`ToolState::refusal`] (the status bar and the tool panel show it).
    fn add_polygon(&mut self, pts: Vec<DVec2>, material: &str) -> bool {
        match polygons::checked_outline(&pts) {
            Ok(v) => {
                let spec = polygons::new_polygon(&self.tools, v, material);
                self.tools.refusal = None;
                self.edit("add polygon", move |s| s.polygons.push(spec));
                true
            }
            Err(e) => {
                self.tools.refusal = Some(format!(
                    "polygon not added: {e} (a polygon particle is convex; Backspace drops the \
                     last vertex, Escape starts again)"
                ));
                false
            }
        }
    }

    /// Ends a polyline, spline or polygon in progress and adds it.
    pub fn finish_shape(&mut self) {
        let pts = std::mem::take(&mut self.tools.points);
        let material = self.material_for_tools();
        let tool = self.tools.tool;
        match tool {
            Tool::Polyline if pts.len() >= 2 => {
                let closed = Some(self.tools.closed && pts.len() >= 3);
                let w = WallSpec::new(
                    WallShape::Polyline {
                        points: pts,
                        closed,
                    },
                    &material,
                );
                self.edit("add polyline", move |s| s.walls.push(w));
            }
            Tool::Spline if pts.len() >= 2 => {
                let w = WallSpec::new(WallShape::Spline(self.spline_wall(pts)), &material);
                self.edit("add spline", move |s| s.walls.push(w));
            }
            // Refused, nothing is lost: the outline stays to be mended.
            Tool::Polygon if !pts.is_empty() && !self.add_polygon(pts.clone(), &material) => {
                self.tools.points = pts;
            }
            _ => {}
        }
    }

    fn spline_wall(&self, pts: Vec<DVec2>) -> SplineWallSpec {
        let closed = self.tools.closed && pts.len() >= 3;
        let mut w = SplineWallSpec::through(pts.clone());
        w.closed = Some(closed);
        w.tolerance = Some(self.tools.spline_tolerance);
        if self.tools.clamped && !closed {
            let n = pts.len();
            w.start_condition = Some(SplineEndSpec::Clamped);
            w.start_tangent = Some(pts[1] - pts[0]);
            w.end_condition = Some(SplineEndSpec::Clamped);
            w.end_tangent = Some(pts[n - 1] - pts[n - 2]);
        }
        w
    }

    /// Handles the pointer on the canvas: one match over the tools for each pointer event
    /// (press, drag, release), kept in one function so that each tool's three read side by
    /// side (long for that reason).
    pub(super) fn canvas_input(&mut self, ui: &egui::Ui, response: &Response, rect: Rect) {
        let pointer = response.hover_pos();
        // Zoom about the cursor, from the wheel.
        if let Some(p) = pointer {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.view
                    .camera
                    .zoom_about(rect, p, (scroll as f64 * 0.004).exp());
            }
        }
        // Secondary or middle drag always pans.
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            self.view.camera.pan(response.drag_delta());
            return;
        }
        let (lo, hi) = self.view.camera.visible(rect);
        self.tools.grid = super::layout::nice_step((hi.x - lo.x) / 10.0) / 5.0;
        self.tools.snap_active = self.tools.snap && !ui.input(|i| i.modifiers.alt);
        let typing = ui.ctx().egui_wants_keyboard_input();
        self.tools.rotate_held = !typing && ui.input(|i| i.key_down(egui::Key::R));
        if !typing
            && !self.tools.points.is_empty()
            && ui.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Backspace))
        {
            self.tools.points.pop();
            self.tools.refusal = None;
        }
        self.tools.snapped = super::snap::Snapped::Free;
        let hover = pointer.map(|p| self.view.camera.to_world(rect, p));
        self.tools.hover = match hover {
            Some(p) if self.tools.tool != Tool::Select => Some(self.snapped(p, Skip::Nothing)),
            h => h,
        };
        let view = self.view.camera;
        let world = |p: Pos2| view.to_world(rect, p);
        let reach = 6.0 / self.view.camera.scale;
        let running = self.playing();
        if response.drag_started_by(egui::PointerButton::Primary)
            && let Some(p0) = response.interact_pointer_pos()
        {
            let mut start = world(p0 - response.drag_delta());
            if self.tools.tool != Tool::Select {
                start = self.snapped(start, Skip::Nothing);
            }
            self.tools.drag = Some(match self.tools.tool {
                Tool::Select if running || self.run.loaded => Drag::Pan,
                Tool::Select => self.select_drag(start, reach),
                Tool::Disc
                | Tool::Fill
                | Tool::Segment
                | Tool::Plane
                | Tool::Probe
                | Tool::Measure => Drag::Shape { start },
                Tool::Polygon if self.tools.polygon_regular => Drag::Shape { start },
                _ => Drag::Pan,
            });
        }
        if response.dragged_by(egui::PointerButton::Primary)
            && let (Some(drag), Some(p)) = (self.tools.drag, pointer)
        {
            let here = world(p);
            match drag {
                Drag::Pan => self.view.camera.pan(response.drag_delta()),
                Drag::MoveDisc { index, offset } => {
                    let to = self.snapped(here + offset, Skip::Nothing);
                    if index < self.doc.scene().discs.len() {
                        self.doc.live().discs[index].pos = to;
                    }
                }
                Drag::MoveWall { index, last } => {
                    if index < self.doc.scene().walls.len() {
                        translate(&mut self.doc.live().walls[index], here - last);
                    }
                    self.tools.drag = Some(Drag::MoveWall { index, last: here });
                }
                Drag::MovePoint { wall, point } => {
                    let to = self.snapped(here, Skip::WallPoint(wall, point));
                    let exists = (self.doc.scene().walls.get(wall))
                        .and_then(|w| w.shape.points())
                        .is_some_and(|pts| point < pts.len());
                    if exists
                        && let Some(q) = self.doc.live().walls[wall]
                            .shape
                            .points_mut()
                            .and_then(|pts| pts.get_mut(point))
                    {
                        *q = to;
                    }
                }
                Drag::MovePolygon { index, offset } => {
                    let to = self.snapped(here + offset, Skip::Polygon(index));
                    if index < self.doc.scene().polygons.len() {
                        polygons::place(&mut self.doc.live().polygons[index], to);
                    }
                }
                Drag::RotatePolygon {
                    index,
                    centre,
                    last,
                } => {
                    let now = (here - centre).to_angle();
                    // The turn since the last frame, in (-pi, pi]: the angle adds up over
                    // whole turns without a jump where atan2 wraps.
                    let turn = std::f64::consts::PI
                        - (std::f64::consts::PI - (now - last)).rem_euclid(std::f64::consts::TAU);
                    if index < self.doc.scene().polygons.len() && here != centre {
                        self.doc.live().polygons[index].angle += turn;
                        self.tools.drag = Some(Drag::RotatePolygon {
                            index,
                            centre,
                            last: now,
                        });
                    }
                }
                Drag::Shape { .. } => {}
            }
        }
        if response.drag_stopped_by(egui::PointerButton::Primary) {
            let drag = self.tools.drag.take();
            match (drag, pointer) {
                (Some(Drag::Shape { start }), Some(p)) => {
                    let end = self.snapped(world(p), Skip::Nothing);
                    self.finish_drag(start, end)
                }
                (
                    Some(
                        Drag::MoveDisc { .. }
                        | Drag::MoveWall { .. }
                        | Drag::MovePoint { .. }
                        | Drag::MovePolygon { .. }
                        | Drag::RotatePolygon { .. },
                    ),
                    _,
                ) => self.end_live_edit(),
                _ => {}
            }
            return;
        }
        if response.clicked_by(egui::PointerButton::Primary)
            && let Some(p) = pointer
        {
            self.click(world(p), reach);
        }
        if response.double_clicked() {
            self.finish_shape();
        }
    }

    /// Starts a drag of the select tool: the turning handle of the selected polygon, a control
    /// point of the selected wall, a disc, a polygon (turned with R held), a wall, or else the
    /// view. The edit is recorded once, here; the drag then moves it live.
    fn select_drag(&mut self, start: DVec2, reach: f64) -> Drag {
        if let Selection::Polygon(i) = self.tools.selection
            && let Some((handle, centre)) = self.rotate_handle(i, 3.0 * reach)
            && handle.distance(start) <= 1.5 * reach
        {
            self.edit("turn polygon", move |_| {});
            return Drag::RotatePolygon {
                index: i,
                centre,
                last: (start - centre).to_angle(),
            };
        }
        if let Selection::Wall(w) = self.tools.selection
            && let Some(pts) = self.doc.scene().walls.get(w).and_then(|w| w.shape.points())
            && let Some(k) = (0..pts.len()).find(|&k| pts[k].distance(start) <= 2.0 * reach)
        {
            self.edit("move control point", move |_| {});
            return Drag::MovePoint { wall: w, point: k };
        }
        if let Some(i) = self.disc_at(start) {
            self.tools.selection = self.disc_selection(i);
            if i >= self.doc.scene().discs.len() {
                // A generator's disc does not move on its own: the view pans.
                return Drag::Pan;
            }
            let offset = self.doc.scene().discs[i].pos - start;
            self.edit("move disc", move |_| {});
            return Drag::MoveDisc { index: i, offset };
        }
        if let Some(i) = self.polygon_at(start) {
            self.tools.selection = Selection::Polygon(i);
            let centre =
                polygons::centroid(&self.doc.scene().polygons[i]).expect("an outline was hit");
            if self.tools.rotate_held {
                self.edit("turn polygon", move |_| {});
                return Drag::RotatePolygon {
                    index: i,
                    centre,
                    last: (start - centre).to_angle(),
                };
            }
            self.edit("move polygon", move |_| {});
            return Drag::MovePolygon {
                index: i,
                offset: centre - start,
            };
        }
        if let Some(w) = self.wall_at(start, reach) {
            self.tools.selection = Selection::Wall(w);
            self.edit("move wall", move |_| {});
            return Drag::MoveWall {
                index: w,
                last: start,
            };
        }
        Drag::Pan
    }

    /// `p` snapped to a point, a wall or the grid when snapping is on for this gesture (see
    /// [`super::snap`]); `skip` is what is being dragged (its own points are not caught).
    pub fn snapped(&mut self, p: DVec2, skip: Skip) -> DVec2 {
        if !self.tools.snap_active {
            return p;
        }
        let shown = self.shown();
        let (q, how) = super::snap::snap(
            p,
            self.doc.scene(),
            &shown.prims,
            self.tools.grid,
            self.view.camera.scale,
            skip,
        );
        self.tools.snapped = how;
        q
    }

    fn click(&mut self, p: DVec2, reach: f64) {
        let p = if self.tools.tool == Tool::Select {
            p
        } else {
            self.snapped(p, Skip::Nothing)
        };
        let material = self.material_for_tools();
        match self.tools.tool {
            Tool::Select => {
                if self.run.loaded {
                    // Pick a disc of the run to track.
                    let what = self.shown().particle_at(p);
                    self.track(what);
                } else if let Some(i) = self.disc_at(p) {
                    self.tools.selection = self.disc_selection(i);
                } else if let Some(i) = self.polygon_at(p) {
                    self.tools.selection = Selection::Polygon(i);
                } else if let Some(i) = self.generated_polygon_at(p) {
                    self.tools.selection = Selection::Generated(Particle::Polygon(i));
                } else if let Some(w) = self.wall_at(p, reach) {
                    self.tools.selection = Selection::Wall(w);
                } else {
                    self.tools.selection = Selection::None;
                }
            }
            Tool::Disc => self.add_disc(p, self.tools.disc_radius, material),
            Tool::Polygon if self.tools.polygon_regular => {
                let corner = p + DVec2::X * self.tools.polygon_radius;
                self.add_polygon(polygons::regular(p, corner, self.tools.sides), &material);
            }
            Tool::Polygon => {
                let pts = &self.tools.points;
                // A click on the first vertex closes the outline; a second click on the last
                // (a double click) adds no zero-length edge.
                if pts.len() >= 3 && pts[0].distance(p) <= 1.5 * reach {
                    self.finish_shape();
                } else if pts.last().is_none_or(|q| q.distance(p) > 0.5 * reach) {
                    self.tools.points.push(p);
                    self.tools.refusal = None;
                }
            }
            Tool::Polyline | Tool::Spline => self.tools.points.push(p),
            Tool::Arc => {
                self.tools.points.push(p);
                if self.tools.points.len() == 3 {
                    let pts = std::mem::take(&mut self.tools.points);
                    let (c, a, b) = (pts[0], pts[1], pts[2]);
                    let radius = c.distance(a);
                    if radius > 0.0 && b != c {
                        let start = (a - c).to_angle();
                        let mut sweep =
                            ((b - c).to_angle() - start).rem_euclid(std::f64::consts::TAU);
                        if sweep == 0.0 {
                            sweep = std::f64::consts::TAU;
                        }
                        let shape = WallShape::Arc {
                            center: c,
                            radius,
                            start,
                            sweep,
                        };
                        let w = WallSpec::new(shape, &material);
                        self.edit("add arc", move |s| s.walls.push(w));
                    }
                }
            }
            _ => {}
        }
    }

    fn add_disc(&mut self, p: DVec2, radius: f64, material: String) {
        let d = DiscSpec::new(p, radius, &material);
        self.edit("add disc", move |s| s.discs.push(d));
    }

    fn finish_drag(&mut self, start: DVec2, end: DVec2) {
        let material = self.material_for_tools();
        match self.tools.tool {
            Tool::Disc => {
                let r = start.distance(end);
                self.add_disc(
                    start,
                    if r > 0.0 { r } else { self.tools.disc_radius },
                    material,
                );
            }
            Tool::Polygon if start != end => {
                let pts = polygons::regular(start, end, self.tools.sides);
                self.add_polygon(pts, &material);
            }
            Tool::Fill => self.fill(start.min(end), start.max(end)),
            Tool::Segment if start != end => {
                let shape = WallShape::Segment { a: start, b: end };
                let w = WallSpec::new(shape, &material);
                self.edit("add segment", move |s| s.walls.push(w));
            }
            Tool::Probe if start != end => {
                use crate::scene::probes::ProbeSpec;
                let p = if self.tools.velocity_probe {
                    ProbeSpec::Velocity {
                        at: start.x,
                        half_width: (2.0 * self.tools.radius[1]).max(1e-4),
                        bottom: start.y.min(end.y),
                        top: start.y.max(end.y),
                        bins: 20,
                    }
                } else {
                    ProbeSpec::Depth {
                        from: start,
                        to: end,
                        bins: 20,
                        moving: 0.01,
                    }
                };
                self.edit("add probe", move |s| s.probes.push(p));
            }
            Tool::Measure if start != end => {
                use crate::scene::probes::ProbeSpec;
                let p = ProbeSpec::Circle {
                    center: start,
                    radius: start.distance(end),
                };
                self.edit("add measurement circle", move |s| s.probes.push(p));
            }
            Tool::Plane if start != end => {
                let shape = WallShape::Plane {
                    point: start,
                    normal: (end - start).normalize(),
                };
                let w = WallSpec::new(shape, &material);
                self.edit("add plane", move |s| s.walls.push(w));
            }
            _ => {}
        }
    }

    /// Fills `[lo, hi]` as the fill tool's kind says: discs one by one, or the scene file's
    /// polygon generator or Voronoi fill entry.
    fn fill(&mut self, lo: DVec2, hi: DVec2) {
        self.material_for_tools();
        match self.tools.fill_kind {
            FillKind::Discs => {
                let discs = fill_discs(&self.tools, lo, hi);
                if !discs.is_empty() {
                    self.edit(&format!("fill {} discs", discs.len()), move |s| {
                        s.discs.extend(discs)
                    });
                }
            }
            FillKind::Polygons => {
                if let Some(g) = polygons::fill_polygons(&self.tools, lo, hi) {
                    self.edit(&format!("fill {} polygons", g.n * g.m), move |s| {
                        s.polygon_generators.push(g)
                    });
                }
            }
            FillKind::Voronoi => {
                if let Some(v) = polygons::fill_voronoi(&self.tools, lo, hi) {
                    self.edit(&format!("Voronoi fill of {} cells", v.cells), move |s| {
                        s.voronoi_fills.push(v)
                    });
                }
            }
        }
    }

    /// Draws the shape in progress and, for splines, their linearisation with its count.
    /// One arm per tool, in the order of `canvas_input` (long for that reason).
    pub(super) fn draw_tool_preview(&mut self, painter: &Painter, rect: Rect) {
        let stroke = Stroke::new(1.5, Color32::LIGHT_GREEN);
        let mut pts = self.tools.points.clone();
        if let Some(h) = self.tools.hover
            && !pts.is_empty()
        {
            pts.push(h);
        }
        let screen: Vec<Pos2> = pts
            .iter()
            .map(|p| self.view.camera.to_screen(rect, *p))
            .collect();
        for q in &screen {
            painter.circle_stroke(*q, 4.0, stroke);
        }
        match self.tools.tool {
            Tool::Polyline if screen.len() >= 2 => {
                painter.add(egui::Shape::line(screen, stroke));
            }
            Tool::Polygon if screen.len() >= 2 => {
                // Closed as it would be made; red, with the reason, while the core refuses it.
                let refused = (pts.len() >= 3)
                    .then(|| polygons::checked_outline(&pts).err())
                    .flatten();
                let colour = if refused.is_some() {
                    Color32::LIGHT_RED
                } else {
                    Color32::LIGHT_GREEN
                };
                painter.add(egui::Shape::closed_line(
                    screen.clone(),
                    Stroke::new(1.5, colour),
                ));
                if let Some(e) = refused {
                    painter.text(
                        screen[screen.len() - 1] + egui::vec2(10.0, -10.0),
                        egui::Align2::LEFT_BOTTOM,
                        e.to_string(),
                        egui::FontId::proportional(12.0),
                        colour,
                    );
                }
                // The first vertex, where a click closes the outline.
                if self.tools.points.len() >= 3 {
                    painter.circle_stroke(screen[0], 7.0, Stroke::new(1.5, Color32::YELLOW));
                }
            }
            Tool::Spline if pts.len() >= 2 => {
                let w = self.spline_wall(pts);
                match crate::scene::spline::polyline("spline", &w) {
                    Ok(mut line) => {
                        if w.closed == Some(true) {
                            line.push(line[0]);
                        }
                        let n = line.len() - 1;
                        let s: Vec<Pos2> = line
                            .iter()
                            .map(|p| self.view.camera.to_screen(rect, *p))
                            .collect();
                        let end = s[s.len() - 1];
                        painter.add(egui::Shape::line(s, stroke));
                        painter.text(
                            end + egui::vec2(8.0, -8.0),
                            egui::Align2::LEFT_BOTTOM,
                            format!("{n} segments"),
                            egui::FontId::proportional(12.0),
                            Color32::LIGHT_GREEN,
                        );
                    }
                    Err(e) => {
                        painter.text(
                            screen[0],
                            egui::Align2::LEFT_BOTTOM,
                            e.to_string(),
                            egui::FontId::proportional(12.0),
                            Color32::LIGHT_RED,
                        );
                    }
                }
            }
            _ => {}
        }
        // Probes with a place: depth lines and velocity stations.
        for p in &self.doc.scene().probes {
            use crate::scene::probes::ProbeSpec;
            let (a, b, colour) = match *p {
                ProbeSpec::Depth { from, to, .. } => (from, to, Color32::from_rgb(80, 220, 230)),
                ProbeSpec::Velocity {
                    at, bottom, top, ..
                } => (
                    DVec2::new(at, bottom),
                    DVec2::new(at, top),
                    Color32::from_rgb(230, 90, 220),
                ),
                ProbeSpec::Circle { center, radius } => {
                    let c = self.view.camera.to_screen(rect, center);
                    let r = (radius * self.view.camera.scale) as f32;
                    let colour = Color32::from_rgb(255, 220, 80);
                    painter.circle_stroke(c, r, Stroke::new(2.0, colour));
                    painter.text(
                        c + egui::vec2(0.0, -r - 4.0),
                        egui::Align2::CENTER_BOTTOM,
                        format!(
                            "circle {}",
                            self.doc
                                .scene()
                                .probes
                                .iter()
                                .position(|q| q == p)
                                .unwrap_or(0)
                        ),
                        egui::FontId::proportional(12.0),
                        colour,
                    );
                    continue;
                }
                _ => continue,
            };
            painter.line_segment(
                [
                    self.view.camera.to_screen(rect, a),
                    self.view.camera.to_screen(rect, b),
                ],
                Stroke::new(1.5, colour),
            );
        }
        // A selected polygon: its outline and the handle that turns it.
        if let super::Selection::Polygon(i) = self.tools.selection
            && let Some((v, _)) = self.doc.scene().polygons.get(i).and_then(polygons::outline)
            && let Some((handle, c)) = self.rotate_handle(i, 18.0 / self.view.camera.scale)
        {
            let yellow = Stroke::new(2.0, Color32::YELLOW);
            let outline: Vec<Pos2> = v
                .iter()
                .map(|p| self.view.camera.to_screen(rect, *p))
                .collect();
            painter.add(egui::Shape::closed_line(outline, yellow));
            let (h, c) = (
                self.view.camera.to_screen(rect, handle),
                self.view.camera.to_screen(rect, c),
            );
            painter.line_segment([c, h], Stroke::new(1.0, Color32::YELLOW));
            painter.circle_filled(h, 5.0, Color32::YELLOW);
        }
        // Control points of a selected spline or polyline, to drag.
        if let super::Selection::Wall(w) = self.tools.selection
            && let Some(pts) = self.doc.scene().walls.get(w).and_then(|w| w.shape.points())
        {
            for p in pts {
                painter.circle_filled(self.view.camera.to_screen(rect, *p), 4.0, Color32::YELLOW);
            }
        }
        if let (Some(Drag::Shape { start }), Some(h)) = (self.tools.drag, self.tools.hover) {
            let (a, b) = (
                self.view.camera.to_screen(rect, start),
                self.view.camera.to_screen(rect, h),
            );
            match self.tools.tool {
                Tool::Fill => {
                    painter.rect_stroke(
                        Rect::from_two_pos(a, b),
                        0.0,
                        stroke,
                        egui::StrokeKind::Middle,
                    );
                }
                Tool::Disc | Tool::Measure => {
                    painter.circle_stroke(a, a.distance(b), stroke);
                }
                Tool::Polygon => {
                    let v = polygons::regular(start, h, self.tools.sides.max(3));
                    let s: Vec<Pos2> = v
                        .iter()
                        .map(|p| self.view.camera.to_screen(rect, *p))
                        .collect();
                    painter.add(egui::Shape::closed_line(s, stroke));
                }
                _ => {
                    painter.line_segment([a, b], stroke);
                }
            }
        }
    }
}

/// Moves a wall rigidly by `d`.
fn translate(w: &mut WallSpec, d: DVec2) {
    for p in w.shape.anchors_mut() {
        *p += d;
    }
}
