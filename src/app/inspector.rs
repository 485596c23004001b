//! The inspector panel: the selection's properties, the tool parameters, the materials and the
//! run settings.

use super::SandApp;
use super::snapshot::Particle;
use super::tools::{FillKind, Selection, Tool, polygons};
use crate::scene::{MaterialSpec, SplineWallSpec, WallShape, WallSpec};
use crate::sim::DVec2;
use egui::{DragValue, Ui};

/// A number field that edits `value` in place and reports a change.
fn number(ui: &mut Ui, label: &str, value: &mut f64, speed: f64) -> bool {
    ui.horizontal(|ui| {
        ui.label(label);
        ui.add(DragValue::new(value).speed(speed).max_decimals(6))
            .changed()
    })
    .inner
}

/// Two number fields, x and y, for a point (m).
fn point(ui: &mut Ui, label: &str, p: &mut DVec2) -> bool {
    ui.horizontal(|ui| {
        ui.label(label);
        let a = ui
            .add(
                DragValue::new(&mut p.x)
                    .speed(1e-4)
                    .max_decimals(6)
                    .prefix("x "),
            )
            .changed();
        let b = ui
            .add(
                DragValue::new(&mut p.y)
                    .speed(1e-4)
                    .max_decimals(6)
                    .prefix("y "),
            )
            .changed();
        a || b
    })
    .inner
}

/// The fields of a wall's geometry, by kind; true when one changed.
fn geometry(ui: &mut Ui, w: &mut WallSpec) -> bool {
    let mut changed = false;
    match &mut w.shape {
        WallShape::Segment { a, b } => {
            changed |= point(ui, "a (m)", a);
            changed |= point(ui, "b (m)", b);
        }
        WallShape::Polyline { points: pts, .. }
        | WallShape::Spline(SplineWallSpec { points: pts, .. }) => {
            let n = pts.len();
            egui::CollapsingHeader::new(format!("{n} points (m)"))
                .default_open(n <= 12)
                .show(ui, |ui| {
                    for (k, p) in pts.iter_mut().enumerate().take(500) {
                        changed |= point(ui, &format!("{k}"), p);
                    }
                });
        }
        WallShape::Arc {
            center,
            radius,
            start,
            sweep,
        } => {
            changed |= point(ui, "centre (m)", center);
            changed |= number(ui, "radius (m)", radius, 1e-4);
            *radius = radius.max(1e-9);
            changed |= number(ui, "start angle (rad)", start, 1e-3);
            changed |= number(ui, "sweep (rad)", sweep, 1e-3);
        }
        WallShape::Plane {
            point: p,
            normal: n,
        } => {
            changed |= point(ui, "point (m)", p);
            // Kept a unit vector: the field is a direction.
            let mut angle = n.to_angle();
            if number(ui, "normal angle (rad)", &mut angle, 1e-3) {
                *n = DVec2::from_angle(angle);
                changed = true;
            }
            ui.label(format!(
                "normal ({:.4}, {:.4}), towards the free side",
                n.x, n.y
            ));
        }
    }
    changed
}

/// A field for an optional value: a checkbox for "the default" (`default`) and, unticked, a
/// number field starting at `start`; true when either changed.
fn optional(
    ui: &mut Ui,
    label: &str,
    default: &str,
    value: &mut Option<f64>,
    start: f64,
    speed: f64,
) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let mut use_default = value.is_none();
        if ui.checkbox(&mut use_default, default).changed() {
            *value = (!use_default).then_some(start);
            changed = true;
        }
        if let Some(v) = value {
            ui.label(label);
            changed |= ui
                .add(DragValue::new(v).speed(speed).max_decimals(6))
                .changed();
        }
    });
    changed
}

/// Where the tools' rounding field starts when its default is unticked (m).
const TOOL_ROUNDING_START: f64 = 2e-4;

/// The rounding radius of the polygons the tools make: one value the Polygon tool and Fill
/// (with polygons or Voronoi cells) share, the default (5% of each polygon's size) or a
/// number; true when it changed.
fn tool_rounding(ui: &mut Ui, rounding: &mut Option<f64>) -> bool {
    optional(
        ui,
        "rounding (m)",
        TOOL_ROUNDING_DEFAULT,
        rounding,
        TOOL_ROUNDING_START,
        1e-5,
    )
}

/// The label of [`tool_rounding`]'s default.
const TOOL_ROUNDING_DEFAULT: &str = "default rounding (5% of the size)";

/// A `[min, max]` pair of number fields, kept ordered and at least `least`.
fn range(ui: &mut Ui, label: &str, r: &mut [f64; 2], least: f64, speed: f64) {
    ui.horizontal(|ui| {
        ui.label(label);
        ui.add(DragValue::new(&mut r[0]).speed(speed).max_decimals(6));
        ui.label("to");
        ui.add(DragValue::new(&mut r[1]).speed(speed).max_decimals(6));
    });
    r[0] = r[0].max(least);
    r[1] = r[1].max(r[0]);
}

/// The inspector's widget whose drag (or typing) goes on: its edits, one each frame, make one
/// undo step.
fn continuing(ui: &Ui) -> Option<egui::Id> {
    ui.ctx().dragged_id().or_else(|| ui.memory(|m| m.focused()))
}

impl SandApp {
    /// An edit from a field of the inspector: while the same field is dragged or typed into,
    /// the edits of the frames after the first join the first's undo step (a drag is one
    /// edit, not one per frame).
    fn inspector_edit(
        &mut self,
        ui: &Ui,
        what: &str,
        f: impl FnOnce(&mut crate::scene::Scene) + 'static,
    ) {
        let id = continuing(ui);
        let goes_on = id.is_some()
            && self
                .field_edit
                .as_ref()
                .is_some_and(|(i, w)| Some(*i) == id && w == what);
        if goes_on {
            self.edit_again(f);
        } else {
            self.edit(what, f);
            self.field_edit = id.map(|i| (i, what.to_string()));
        }
    }

    pub(super) fn inspector(&mut self, ui: &mut Ui) {
        // A press starts a new gesture; nothing dragged or focused ends the last.
        if continuing(ui).is_none() || ui.input(|i| i.pointer.any_pressed()) {
            self.field_edit = None;
        }
        ui.heading("Selection");
        self.selection_panel(ui);
        ui.separator();
        ui.heading("Tool");
        self.tool_panel(ui);
        ui.separator();
        ui.heading("Materials");
        self.materials_panel(ui);
        ui.separator();
        ui.heading("Probes");
        self.probes_panel(ui);
        ui.separator();
        ui.heading("Run settings");
        self.settings_panel(ui);
        if let Some(p) = self.view.tracked() {
            ui.separator();
            ui.label(format!("tracking {}", super::plots::particle_name(p)));
            if ui.button("Stop tracking").clicked() {
                self.track(None);
            }
        }
    }

    fn selection_panel(&mut self, ui: &mut Ui) {
        let editing = !self.run.loaded;
        match self.tools.selection {
            Selection::Disc(i) if i < self.doc.scene().discs.len() => {
                let mut d = self.doc.scene().discs[i].clone();
                ui.label(format!("disc {i}"));
                let mut changed = false;
                changed |= number(ui, "x (m)", &mut d.pos.x, 1e-4);
                changed |= number(ui, "y (m)", &mut d.pos.y, 1e-4);
                changed |= number(ui, "radius (m)", &mut d.radius, 1e-5);
                changed |= number(ui, "vx (m/s)", &mut d.vel.x, 1e-2);
                changed |= number(ui, "vy (m/s)", &mut d.vel.y, 1e-2);
                changed |= ui.checkbox(&mut d.fixed, "fixed").changed();
                changed |= self.material_combo(ui, "disc material", &mut d.material);
                if changed && editing {
                    self.inspector_edit(ui, "edit disc", move |s| s.discs[i] = d);
                }
                if ui.button("Delete").clicked() {
                    self.delete_selection();
                }
            }
            Selection::Polygon(i) if i < self.doc.scene().polygons.len() => {
                self.polygon_panel(ui, i, editing);
            }
            Selection::Generated(which) => {
                let (name, entries) = match which {
                    Particle::Disc(i) => (format!("disc {i}"), "generators"),
                    Particle::Polygon(i) => (
                        format!("polygon {i}"),
                        "polygon generators and Voronoi fills",
                    ),
                };
                ui.label(format!("{name}, made by a generator"));
                ui.label(format!(
                    "To edit it on its own, write the particles of the {entries} one by one                      (the same particles, in the same order)."
                ));
                if ui
                    .add_enabled(
                        editing,
                        egui::Button::new("Make generated particles single"),
                    )
                    .clicked()
                {
                    self.make_generated_single();
                }
            }
            Selection::Wall(w) if w < self.doc.scene().walls.len() => {
                let mut spec = self.doc.scene().walls[w].clone();
                ui.label(format!(
                    "wall {w}: {}",
                    format!("{:?}", spec.kind()).to_lowercase()
                ));
                let mut changed = false;
                let mut name = spec.name.clone().unwrap_or_default();
                ui.horizontal(|ui| {
                    ui.label("name");
                    changed |= ui.text_edit_singleline(&mut name).changed();
                });
                spec.name = (!name.is_empty()).then_some(name);
                changed |= geometry(ui, &mut spec);
                changed |= self.material_combo(ui, "wall material", &mut spec.material);
                let mut gate = spec.until.is_some();
                if ui.checkbox(&mut gate, "removed at a time (gate)").changed() {
                    spec.until = gate.then_some(0.2);
                    changed = true;
                }
                if let Some(t) = &mut spec.until {
                    changed |= number(ui, "until (s)", t, 1e-3);
                }
                if let Some(flag) = spec.shape.closed_mut() {
                    let mut closed = flag.unwrap_or(false);
                    if ui.checkbox(&mut closed, "closed").changed() {
                        *flag = Some(closed);
                        changed = true;
                    }
                }
                if let WallShape::Spline(spline) = &mut spec.shape {
                    let mut tol = spline.tolerance.unwrap_or(1e-3);
                    if number(ui, "largest gap (m)", &mut tol, 1e-5) {
                        spline.tolerance = Some(tol.max(1e-9));
                        changed = true;
                    }
                    match crate::scene::spline::segment_count("spline", spline) {
                        Ok(n) => ui.label(format!("{n} segments")),
                        Err(e) => ui.colored_label(egui::Color32::LIGHT_RED, e.to_string()),
                    };
                }
                if changed && editing {
                    self.inspector_edit(ui, "edit wall", move |s| s.walls[w] = spec);
                }
                if ui.button("Delete").clicked() {
                    self.delete_selection();
                }
            }
            _ => {
                ui.label("nothing selected");
            }
        }
    }

    /// The selected polygon's properties: centroid, angle, velocity, spin, material, density,
    /// rounding, fixed, layer. Every change is an undo step (a drag of a field, one).
    fn polygon_panel(&mut self, ui: &mut Ui, i: usize, editing: bool) {
        let mut p = self.doc.scene().polygons[i].clone();
        ui.label(format!("polygon {i}: {} vertices", p.vertices.len()));
        let mut changed = false;
        if let Some(c) = polygons::centroid(&p) {
            let mut to = c;
            changed |= number(ui, "centroid x (m)", &mut to.x, 1e-4);
            changed |= number(ui, "centroid y (m)", &mut to.y, 1e-4);
            if to != c {
                polygons::place(&mut p, to);
            }
        } else {
            ui.colored_label(
                egui::Color32::LIGHT_RED,
                "its outline is not a convex polygon",
            );
        }
        changed |= number(ui, "angle (rad)", &mut p.angle, 1e-3);
        changed |= number(ui, "vx (m/s)", &mut p.vel.x, 1e-2);
        changed |= number(ui, "vy (m/s)", &mut p.vel.y, 1e-2);
        changed |= number(ui, "spin (rad/s)", &mut p.omega, 1e-2);
        changed |= self.material_combo(ui, "polygon material", &mut p.material);
        let rho = self
            .doc
            .scene()
            .materials
            .get(&p.material)
            .map_or(2500.0, |m| m.density);
        changed |= optional(
            ui,
            "density",
            "material's density",
            &mut p.density,
            rho,
            10.0,
        );
        let r0 = polygons::outline(&p)
            .map(|(v, c)| 0.05 * v.iter().map(|q| q.distance(c)).fold(0.0, f64::max))
            .unwrap_or(1e-4);
        changed |= optional(
            ui,
            "rounding (m)",
            "default rounding",
            &mut p.rounding,
            r0,
            1e-5,
        );
        changed |= ui.checkbox(&mut p.fixed, "fixed").changed();
        ui.horizontal(|ui| {
            ui.label("layer");
            changed |= ui.add(DragValue::new(&mut p.layer)).changed();
        });
        if changed && editing {
            self.inspector_edit(ui, "edit polygon", move |s| s.polygons[i] = p);
        }
        if ui.button("Delete").clicked() {
            self.delete_selection();
        }
    }

    fn material_combo(&self, ui: &mut Ui, id: &str, material: &mut String) -> bool {
        let mut changed = false;
        egui::ComboBox::from_id_salt(id)
            .selected_text(material.as_str())
            .show_ui(ui, |ui| {
                for name in self.doc.scene().materials.keys() {
                    changed |= ui
                        .selectable_value(material, name.clone(), name.as_str())
                        .changed();
                }
            });
        changed
    }

    fn tool_panel(&mut self, ui: &mut Ui) {
        ui.label(self.tools.tool.hint());
        // Only the tools that make discs or walls have a material; it is never blank.
        if self.tools.tool.uses_material() {
            let mut material = self.material_for_tools();
            ui.horizontal(|ui| {
                ui.label("material");
                if self.material_combo(ui, "tool material", &mut material) {
                    self.tools.material = material;
                }
            });
        }
        let t = &mut self.tools;
        match t.tool {
            Tool::Disc => {
                number(ui, "radius (m)", &mut t.disc_radius, 1e-5);
            }
            Tool::Polygon => {
                ui.horizontal(|ui| {
                    ui.radio_value(&mut t.polygon_regular, false, "by vertices");
                    ui.radio_value(&mut t.polygon_regular, true, "regular");
                });
                if t.polygon_regular {
                    ui.horizontal(|ui| {
                        ui.label("sides");
                        ui.add(DragValue::new(&mut t.sides).range(3..=64));
                    });
                    number(ui, "radius of a click (m)", &mut t.polygon_radius, 1e-5);
                    t.polygon_radius = t.polygon_radius.max(1e-6);
                } else {
                    ui.label(format!(
                        "{} vertices; Enter or a click on the first finishes",
                        t.points().len()
                    ));
                }
                optional(
                    ui,
                    "density",
                    "material's density",
                    &mut t.polygon_density,
                    2500.0,
                    10.0,
                );
                tool_rounding(ui, &mut t.polygon_rounding);
                if let Some(why) = &t.refusal {
                    ui.add(egui::Label::new(
                        egui::RichText::new(why).color(egui::Color32::LIGHT_RED),
                    ));
                }
            }
            Tool::Fill => {
                ui.horizontal(|ui| {
                    ui.radio_value(&mut t.fill_kind, FillKind::Discs, "discs");
                    ui.radio_value(&mut t.fill_kind, FillKind::Polygons, "polygons");
                    ui.radio_value(&mut t.fill_kind, FillKind::Voronoi, "Voronoi");
                });
                if t.fill_kind != FillKind::Voronoi {
                    ui.horizontal(|ui| {
                        ui.radio_value(&mut t.dense, false, "regular");
                        ui.radio_value(&mut t.dense, true, "dense");
                    });
                }
                match t.fill_kind {
                    FillKind::Discs => {
                        number(ui, "Rmin (m)", &mut t.radius[0], 1e-5);
                        number(ui, "Rmax (m)", &mut t.radius[1], 1e-5);
                        t.radius[1] = t.radius[1].max(t.radius[0]).max(1e-6);
                        t.radius[0] = t.radius[0].clamp(1e-6, t.radius[1]);
                    }
                    FillKind::Polygons => {
                        ui.horizontal(|ui| {
                            ui.label("sides");
                            ui.add(DragValue::new(&mut t.sides_range[0]).range(3..=64));
                            ui.label("to");
                            ui.add(DragValue::new(&mut t.sides_range[1]).range(3..=64));
                        });
                        t.sides_range[1] = t.sides_range[1].max(t.sides_range[0]);
                        range(ui, "elongation", &mut t.elongation, 1.0, 0.01);
                        range(ui, "size (m)", &mut t.polygon_size, 1e-6, 1e-5);
                    }
                    FillKind::Voronoi => {
                        ui.horizontal(|ui| {
                            ui.label("cells");
                            ui.add(DragValue::new(&mut t.cells).range(1..=100_000));
                        });
                        number(ui, "gap (m)", &mut t.gap, 1e-5);
                        t.gap = t.gap.max(0.0);
                        ui.horizontal(|ui| {
                            ui.label("Lloyd iterations");
                            ui.add(DragValue::new(&mut t.relax).range(0..=100));
                        });
                    }
                }
                number(ui, "density min", &mut t.density[0], 10.0);
                number(ui, "density max", &mut t.density[1], 10.0);
                t.density[0] = t.density[0].max(1e-6);
                t.density[1] = t.density[1].max(t.density[0]);
                if t.fill_kind != FillKind::Discs {
                    tool_rounding(ui, &mut t.polygon_rounding);
                }
                ui.horizontal(|ui| {
                    ui.label("seed");
                    ui.add(DragValue::new(&mut t.seed));
                });
            }
            Tool::Polyline => {
                ui.checkbox(&mut t.closed, "closed (polygon)");
                ui.label(format!(
                    "{} points; Enter or double-click finishes",
                    t.points().len()
                ));
            }
            Tool::Probe => {
                ui.horizontal(|ui| {
                    ui.radio_value(&mut t.velocity_probe, false, "depth line");
                    ui.radio_value(&mut t.velocity_probe, true, "velocity station");
                });
            }
            Tool::Spline => {
                ui.checkbox(&mut t.closed, "closed");
                ui.checkbox(&mut t.clamped, "clamped ends (else natural)");
                number(ui, "largest gap (m)", &mut t.spline_tolerance, 1e-5);
                t.spline_tolerance = t.spline_tolerance.max(1e-9);
                ui.label(format!(
                    "{} points; Enter or double-click finishes",
                    t.points().len()
                ));
            }
            _ => {}
        }
    }

    fn materials_panel(&mut self, ui: &mut Ui) {
        let names: Vec<String> = self.doc.scene().materials.keys().cloned().collect();
        for name in names {
            let mut m = self.doc.scene().materials[&name].clone();
            let mut changed = false;
            egui::CollapsingHeader::new(&name).show(ui, |ui| {
                changed |= number(ui, "density", &mut m.density, 10.0);
                changed |= number(ui, "kn (N/m)", &mut m.kn, 1e3);
                changed |= number(ui, "kt (N/m)", &mut m.kt, 1e3);
                changed |= number(ui, "friction", &mut m.friction, 0.01);
                changed |= number(ui, "restitution", &mut m.restitution, 0.01);
                changed |= number(ui, "rolling friction", &mut m.rolling_friction, 0.001);
            });
            if changed && !self.run.loaded {
                self.inspector_edit(ui, "edit material", move |s| {
                    s.materials.insert(name, m);
                });
            }
        }
        if !self.run.loaded && ui.button("Add material").clicked() {
            let name = (1..)
                .map(|k| format!("material{k}"))
                .find(|n| !self.doc.scene().materials.contains_key(n))
                .expect("a free name");
            self.edit("add material", move |s| {
                s.materials.insert(name, MaterialSpec::sand());
            });
        }
    }

    /// The probes' panel. Long by nature: egui lays widgets out in call order, so the
    /// function reads as the panel does, top to bottom.
    fn probes_panel(&mut self, ui: &mut Ui) {
        use crate::scene::probes::ProbeSpec;
        let mut remove = None;
        let mut edited = None;
        for (k, p) in self.doc.scene().probes.iter().enumerate() {
            ui.horizontal(|ui| {
                ui.label(format!("{k}: {}", p.name()));
                if !self.run.loaded && ui.small_button("x").clicked() {
                    remove = Some(k);
                }
            });
            // A measurement circle's place, exactly.
            if let ProbeSpec::Circle { center, radius } = *p {
                let (mut c, mut r) = (center, radius);
                let mut changed = false;
                changed |= number(ui, "  centre x (m)", &mut c.x, 1e-4);
                changed |= number(ui, "  centre y (m)", &mut c.y, 1e-4);
                changed |= number(ui, "  radius (m)", &mut r, 1e-4);
                if changed && !self.run.loaded && r > 0.0 {
                    edited = Some((
                        k,
                        ProbeSpec::Circle {
                            center: c,
                            radius: r,
                        },
                    ));
                }
            }
        }
        if let Some((k, p)) = edited {
            self.inspector_edit(ui, "edit measurement circle", move |s| s.probes[k] = p);
        }
        if let Some(k) = remove {
            self.edit("remove probe", move |s| {
                s.probes.remove(k);
            });
        }
        if self.run.loaded {
            return;
        }
        ui.label("the Probe tool draws depth lines and velocity stations");
        let mut add = None;
        ui.horizontal_wrapped(|ui| {
            if ui.button("+ energy").clicked() {
                add = Some(ProbeSpec::Energy);
            }
            if ui.button("+ coordination").clicked() {
                add = Some(ProbeSpec::Coordination);
            }
            if ui
                .button("+ unbalanced force")
                .on_hover_text("the unbalanced-force ratio over time: how near equilibrium")
                .clicked()
            {
                add = Some(ProbeSpec::Unbalanced);
            }
            if ui.button("+ front").clicked() {
                add = Some(ProbeSpec::Front {
                    direction: crate::sim::DVec2::X,
                });
            }
            if let Selection::Wall(w) = self.tools.selection
                && ui.button("+ force on selected wall").clicked()
            {
                add = Some(ProbeSpec::WallForce { wall: w });
            }
            if let Selection::Disc(i) = self.tools.selection
                && ui.button("+ track selected disc").clicked()
            {
                add = Some(ProbeSpec::Track { disc: i });
            }
        });
        if let Some(p) = add {
            self.edit("add probe", move |s| s.probes.push(p));
        }
        let mut every = self.doc.scene().settings.probe_every;
        ui.horizontal(|ui| {
            ui.label("sample every");
            if ui
                .add(
                    DragValue::new(&mut every)
                        .range(1..=100_000)
                        .suffix(" steps"),
                )
                .changed()
            {
                self.inspector_edit(ui, "probe interval", move |s| {
                    s.settings.probe_every = every
                });
            }
        });
    }

    fn settings_panel(&mut self, ui: &mut Ui) {
        let mut s = self.doc.scene().settings.clone();
        let mut g = self.doc.scene().gravity;
        let mut changed = false;
        changed |= number(ui, "dt safety (of critical)", &mut s.dt_safety, 0.005);
        s.dt_safety = s.dt_safety.clamp(1e-4, 1.0);
        changed |= number(ui, "gravity x", &mut g.x, 0.01);
        changed |= number(ui, "gravity y", &mut g.y, 0.01);
        if changed && !self.run.loaded {
            self.inspector_edit(ui, "edit settings", move |d| {
                d.settings = s;
                d.gravity = g;
            });
        }
        if self.run.loaded {
            ui.label("(pause and edit: edits apply to the run's state on Play)");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;

    /// The tools' rounding field: one value under the Polygon tool and under Fill with
    /// polygons or Voronoi cells (unticked under one, it shows unticked with its number under
    /// the other), and no field under Fill with discs.
    #[test]
    fn the_polygon_tools_share_one_rounding_field() {
        let scene = crate::scene::Scene::from_json(
            r#"{"version": 1, "materials": {"rock": {"density": 2500, "kn": 1e6, "kt": 5e5,
                 "friction": 0.5, "restitution": 0.5}}}"#,
        )
        .unwrap();
        let mut h = Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .with_accessibility_check(false)
            .allow_missing_glyphs()
            .build_ui_state(|ui, app: &mut SandApp| app.show(ui), {
                let mut app = SandApp::new(scene);
                app.native_dialogs = false;
                app.tools.tool = Tool::Polygon;
                app
            });
        h.run_steps(2);
        assert_eq!(h.state().tools.polygon_rounding, None);
        assert!(
            h.query_by_label("rounding (m)").is_none(),
            "the default: no number"
        );
        h.get_by_label(TOOL_ROUNDING_DEFAULT).click();
        h.run_steps(2);
        assert_eq!(h.state().tools.polygon_rounding, Some(TOOL_ROUNDING_START));
        assert!(h.query_by_label("rounding (m)").is_some());
        for (kind, shown) in [
            (FillKind::Polygons, true),
            (FillKind::Voronoi, true),
            (FillKind::Discs, false),
        ] {
            h.state_mut().tools.tool = Tool::Fill;
            h.state_mut().tools.fill_kind = kind;
            h.run_steps(2);
            assert_eq!(
                h.query_by_label("rounding (m)").is_some(),
                shown,
                "{kind:?}: the value set under the Polygon tool"
            );
            assert_eq!(h.query_by_label(TOOL_ROUNDING_DEFAULT).is_some(), shown);
        }
        // Ticked again under Fill: the Polygon tool has its default back.
        h.state_mut().tools.fill_kind = FillKind::Polygons;
        h.run_steps(2);
        h.get_by_label(TOOL_ROUNDING_DEFAULT).click();
        h.run_steps(2);
        h.state_mut().tools.tool = Tool::Polygon;
        h.run_steps(2);
        assert_eq!(h.state().tools.polygon_rounding, None);
        assert!(h.query_by_label("rounding (m)").is_none());
    }
}
