//! Painting the scene: discs, walls and the overlays, batched into meshes and culled to the
//! view, so that tens of thousands of discs and their force chains hold the frame rate.

use super::runner::Snapshot;
use super::view::View;
use crate::sim::DVec2;
use crate::sim::walls::PrimShape;
use egui::epaint::{Mesh, Vertex, WHITE_UV};
use egui::{Color32, Painter, Pos2, Rect, Shape, Stroke, Vec2};

/// How discs are coloured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColourMode {
    /// One colour per material.
    #[default]
    Material,
    /// By speed, blue (slow) to red (fast).
    Speed,
    /// By radius, small to large.
    Radius,
    /// By layer band (stratigraphy), set by the user at a moment of the run.
    Layer,
}

/// How the displacements since the reference are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DisplacementMode {
    /// Arrows from each disc's centre, scaled so the largest is a few disc sizes long, with a
    /// scale key (a full-length line from the reference hides the flow behind a wedge).
    #[default]
    Arrows,
    /// The discs coloured by the magnitude of their displacement, with a colour bar.
    Colour,
}

/// The overlays, each a toggle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overlays {
    /// Lines between discs in contact.
    pub links: bool,
    /// Contact normal forces as force chains.
    pub forces: bool,
    /// Velocity arrows.
    pub velocities: bool,
    /// Displacement since the reference the user set.
    pub displacements: bool,
    /// Forces on the walls.
    pub wall_forces: bool,
    /// How displacements are drawn.
    pub displacement_mode: DisplacementMode,
}

/// Most force-chain lines drawn in one frame; above it only the strongest are drawn.
pub const MAX_CHAINS: usize = 60_000;

/// What one frame drew, for the status bar, the on-screen notes and the tests.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drawn {
    /// Discs drawn (inside the view).
    pub discs: usize,
    /// Contact links drawn.
    pub links: usize,
    /// Force-chain lines drawn.
    pub chains: usize,
    /// Velocity arrows drawn.
    pub arrows: usize,
    /// Displacement vectors drawn.
    pub displacements: usize,
    /// Wall force arrows drawn.
    pub wall_forces: usize,
    /// Wall primitives drawn.
    pub walls: usize,
    /// Set when only the strongest chains were drawn.
    pub chains_subset: Option<(usize, usize)>,
    /// Titles of the keys (colour bars, swatches, arrow scales) drawn, each with its unit.
    pub keys: Vec<String>,
    /// Notes written on the canvas (e.g. an overlay that has nothing to show, and why).
    pub notes: Vec<String>,
    /// Length of the longest arrow drawn (velocity or displacement), in pixels.
    pub longest_arrow_px: f32,
    /// Hatch marks drawn on the solid side of planes.
    pub plane_hatches: usize,
}

/// Everything the painter needs besides the snapshot.
pub struct PaintInput<'a> {
    /// Colour mode.
    pub colour: ColourMode,
    /// Overlays.
    pub overlays: Overlays,
    /// Layer of each disc (for [`ColourMode::Layer`]); missing discs are layer 0.
    pub layers: &'a [u32],
    /// Reference positions for displacements.
    pub reference: &'a [DVec2],
    /// Selected disc, outlined.
    pub selected_disc: Option<usize>,
    /// Selected wall primitives, highlighted.
    pub selected_prims: &'a [usize],
    /// Height of a layer band (m), for the layer key.
    pub layer_band: f64,
    /// Material names, by index, for the material key.
    pub materials: &'a [String],
}

const PALETTE: [Color32; 8] = [
    Color32::from_rgb(214, 178, 110),
    Color32::from_rgb(120, 160, 200),
    Color32::from_rgb(190, 110, 100),
    Color32::from_rgb(130, 180, 120),
    Color32::from_rgb(170, 130, 190),
    Color32::from_rgb(220, 200, 90),
    Color32::from_rgb(100, 190, 190),
    Color32::from_rgb(200, 150, 170),
];

/// Layer colours: alternating bands that stay distinct when they mix.
const LAYERS: [Color32; 4] = [
    Color32::from_rgb(200, 80, 60),
    Color32::from_rgb(240, 220, 200),
    Color32::from_rgb(60, 110, 180),
    Color32::from_rgb(90, 90, 90),
];

/// A blue-to-red ramp for `t` in [0, 1].
pub fn ramp(t: f64) -> Color32 {
    let t = t.clamp(0.0, 1.0) as f32;
    let (r, g, b) = if t < 0.5 {
        let u = t * 2.0;
        (40.0 + 60.0 * u, 80.0 + 150.0 * u, 200.0 - 60.0 * u)
    } else {
        let u = (t - 0.5) * 2.0;
        (100.0 + 150.0 * u, 230.0 - 170.0 * u, 140.0 - 110.0 * u)
    };
    Color32::from_rgb(r as u8, g as u8, b as u8)
}

/// Largest gap (px) between a drawn disc's polygon and its circle.
pub const ROUND_TOLERANCE_PX: f32 = 0.25;

/// Sides of the polygon drawn for a disc of `r` pixels: the fewest whose gap to the circle
/// (the sagitta `r (1 - cos(pi / n))`) stays under [`ROUND_TOLERANCE_PX`], so a disc looks
/// round at every zoom and a small one costs few vertices (ten at 5 px).
pub fn disc_sides(r: f32) -> u32 {
    if r <= ROUND_TOLERANCE_PX * 2.0 {
        return 6;
    }
    let n = std::f32::consts::PI / (1.0 - ROUND_TOLERANCE_PX / r).acos();
    (n.ceil() as u32).clamp(6, 512)
}

fn add_disc(mesh: &mut Mesh, c: Pos2, r: f32, colour: Color32) {
    let base = mesh.vertices.len() as u32;
    let sides = disc_sides(r);
    mesh.vertices.push(Vertex {
        pos: c,
        uv: WHITE_UV,
        color: colour,
    });
    for k in 0..sides {
        let a = k as f32 / sides as f32 * std::f32::consts::TAU;
        mesh.vertices.push(Vertex {
            pos: c + Vec2::new(a.cos(), a.sin()) * r,
            uv: WHITE_UV,
            color: colour,
        });
    }
    for k in 0..sides {
        mesh.indices
            .extend_from_slice(&[base, base + 1 + k, base + 1 + (k + 1) % sides]);
    }
}

fn add_line(mesh: &mut Mesh, a: Pos2, b: Pos2, width: f32, colour: Color32) {
    let d = b - a;
    let len = d.length();
    if len < 1e-3 {
        return;
    }
    let n = Vec2::new(-d.y, d.x) / len * (0.5 * width);
    let base = mesh.vertices.len() as u32;
    for p in [a + n, a - n, b - n, b + n] {
        mesh.vertices.push(Vertex {
            pos: p,
            uv: WHITE_UV,
            color: colour,
        });
    }
    mesh.indices
        .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
}

fn add_arrow(mesh: &mut Mesh, a: Pos2, b: Pos2, width: f32, colour: Color32) {
    add_line(mesh, a, b, width, colour);
    let d = b - a;
    let len = d.length();
    if len < 4.0 {
        return;
    }
    let u = d / len;
    let n = Vec2::new(-u.y, u.x);
    let head = (len * 0.3).min(8.0);
    add_line(mesh, b, b - u * head + n * head * 0.5, width, colour);
    add_line(mesh, b, b - u * head - n * head * 0.5, width, colour);
}

/// Points along a primitive, for drawing: a plane reaches across the visible box.
pub fn prim_points(p: &PrimShape, visible: (DVec2, DVec2)) -> Vec<DVec2> {
    let reach = match *p {
        PrimShape::Plane { point, .. } => {
            (visible.1 - visible.0).length() + (point - visible.0).length()
        }
        _ => 0.0,
    };
    p.points(reach)
}

/// A quantity with its unit, readable: lengths in mm, cm or m; other units with three
/// significant digits, in exponent form when very small or large.
pub fn quantity(v: f64, unit: &str) -> String {
    // Three decimals, without the trailing zeros.
    let short = |x: f64| {
        let s = format!("{x:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    let a = v.abs();
    if unit == "m" && a > 0.0 && a < 1.0 {
        if a >= 1e-2 {
            return format!("{} cm", short(v * 1e2));
        }
        return format!("{} mm", short(v * 1e3));
    }
    if a == 0.0 || (1e-2..1e4).contains(&a) {
        format!("{} {unit}", short(v))
    } else {
        format!("{v:.2e} {unit}")
    }
}

/// Thins a field of arrows to one per square of `cell` pixels (the first disc, by index, to
/// fall in it), so that arrows a few discs long do not cover one another and the flow.
struct Thinning {
    cell: f32,
    taken: std::collections::HashSet<(i32, i32)>,
}

impl Thinning {
    fn new(cell: f32) -> Self {
        Self {
            cell: cell.max(1.0),
            taken: std::collections::HashSet::new(),
        }
    }

    /// True for the first arrow from the square of `p`.
    fn take(&mut self, p: Pos2) -> bool {
        let key = (
            (p.x / self.cell).floor() as i32,
            (p.y / self.cell).floor() as i32,
        );
        self.taken.insert(key)
    }
}

/// 1, 2 or 5 times a power of ten, at most `x`.
fn nice_below(x: f64) -> f64 {
    let p = 10f64.powf(x.max(1e-300).log10().floor());
    let m = x / p;
    p * if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    }
}

/// Pixels per unit of a vector field drawn as arrows: the largest value `max` is drawn
/// `2.5` of the largest radii long, but never shorter than 14 px (unreadable) nor longer than
/// 40 px (arrows of a dense flow would cover one another).
fn arrow_scale(max: f64, rmax_px: f64) -> f64 {
    (2.5 * rmax_px).clamp(14.0, 40.0) / max.max(1e-300)
}

/// The keys of one frame, stacked down the canvas's right edge.
struct Keys<'p> {
    painter: &'p Painter,
    at: Pos2,
    titles: Vec<String>,
}

const KEY_WIDTH: f32 = 210.0;
const KEY_TEXT: Color32 = Color32::from_gray(235);

impl Keys<'_> {
    fn panel(&mut self, title: &str, height: f32) -> Rect {
        let r = Rect::from_min_size(self.at, Vec2::new(KEY_WIDTH, 18.0 + height));
        self.painter
            .rect_filled(r, 3.0, Color32::from_rgba_unmultiplied(10, 10, 10, 200));
        self.painter.text(
            r.left_top() + Vec2::new(6.0, 3.0),
            egui::Align2::LEFT_TOP,
            title,
            egui::FontId::proportional(12.0),
            KEY_TEXT,
        );
        self.at.y += r.height() + 6.0;
        self.titles.push(title.to_string());
        r.shrink2(Vec2::new(6.0, 0.0))
            .translate(Vec2::new(0.0, 18.0))
    }

    /// A colour bar of [`ramp`] from `lo` to `hi`.
    fn ramp(&mut self, title: &str, lo: f64, hi: f64, unit: &str) {
        let r = self.panel(title, 30.0);
        let bar = Rect::from_min_size(r.left_top(), Vec2::new(r.width(), 10.0));
        let mut mesh = Mesh::default();
        let n = 16;
        for k in 0..n {
            let (t0, t1) = (k as f32 / n as f32, (k + 1) as f32 / n as f32);
            let c = ramp(((t0 + t1) * 0.5) as f64);
            let q = Rect::from_min_max(
                Pos2::new(bar.left() + t0 * bar.width(), bar.top()),
                Pos2::new(bar.left() + t1 * bar.width(), bar.bottom()),
            );
            mesh.add_colored_rect(q, c);
        }
        self.painter.add(Shape::mesh(mesh));
        let font = egui::FontId::proportional(11.0);
        self.painter.text(
            bar.left_bottom() + Vec2::new(0.0, 2.0),
            egui::Align2::LEFT_TOP,
            quantity(lo, unit),
            font.clone(),
            KEY_TEXT,
        );
        self.painter.text(
            bar.right_bottom() + Vec2::new(0.0, 2.0),
            egui::Align2::RIGHT_TOP,
            quantity(hi, unit),
            font,
            KEY_TEXT,
        );
    }

    /// Colour swatches with their names.
    fn swatches(&mut self, title: &str, entries: &[(Color32, String)]) {
        let r = self.panel(title, 16.0 * entries.len() as f32);
        for (k, (c, name)) in entries.iter().enumerate() {
            let y = r.top() + 16.0 * k as f32;
            self.painter.rect_filled(
                Rect::from_min_size(Pos2::new(r.left(), y + 2.0), Vec2::splat(11.0)),
                2.0,
                *c,
            );
            self.painter.text(
                Pos2::new(r.left() + 18.0, y),
                egui::Align2::LEFT_TOP,
                name,
                egui::FontId::proportional(11.0),
                KEY_TEXT,
            );
        }
    }

    /// An arrow of `px` pixels and the value it stands for.
    fn arrow(&mut self, title: &str, px: f32, value: String, colour: Color32) {
        let r = self.panel(title, 16.0);
        let a = r.left_top() + Vec2::new(0.0, 7.0);
        let mut mesh = Mesh::default();
        add_arrow(&mut mesh, a, a + Vec2::new(px, 0.0), 2.0, colour);
        self.painter.add(Shape::mesh(mesh));
        self.painter.text(
            a + Vec2::new(px + 8.0, 0.0),
            egui::Align2::LEFT_CENTER,
            value,
            egui::FontId::proportional(11.0),
            KEY_TEXT,
        );
    }
}

/// Colour of velocity arrows: light, to read on the dark canvas and over the discs.
const VELOCITY: Color32 = Color32::from_rgb(120, 230, 255);
/// Colour of displacement arrows.
const DISPLACEMENT: Color32 = Color32::from_rgb(255, 140, 255);

/// Draws a tracked disc's path (world points, in order) as a yellow line.
pub fn paint_track<'a>(
    painter: &Painter,
    rect: Rect,
    view: &View,
    path: impl IntoIterator<Item = &'a DVec2>,
) {
    let pts: Vec<Pos2> = path.into_iter().map(|p| view.to_screen(rect, *p)).collect();
    if pts.len() > 1 {
        painter.add(Shape::line(pts, Stroke::new(1.5, Color32::YELLOW)));
    }
}

/// Paints `snap` on `painter` within `rect`, with a key for every colouring and overlay.
pub fn paint(
    painter: &Painter,
    rect: Rect,
    view: &View,
    snap: &Snapshot,
    input: &PaintInput,
) -> Drawn {
    let mut drawn = Drawn::default();
    let visible = view.visible(rect);
    let scale = view.scale as f32;
    let n = snap.pos.len();
    let on_screen = |i: usize| {
        let (p, r) = (snap.pos[i], snap.radius[i]);
        p.x + r >= visible.0.x
            && p.x - r <= visible.1.x
            && p.y + r >= visible.0.y
            && p.y - r <= visible.1.y
    };
    let mut keys = Keys {
        painter,
        at: rect.right_top() + Vec2::new(-KEY_WIDTH - 8.0, 8.0),
        titles: Vec::new(),
    };
    // Displacements exist only against a reference of this scene's discs.
    let reference = (input.overlays.displacements && input.reference.len() == n && n > 0)
        .then_some(input.reference);
    if input.overlays.displacements && reference.is_none() {
        drawn.notes.push(if input.reference.is_empty() {
            "displacements: no reference set (press Set reference)".to_string()
        } else {
            "displacements: the reference was taken with another number of discs (press Set reference)"
                .to_string()
        });
    }
    let displacement = |i: usize| reference.map_or(DVec2::ZERO, |r| snap.pos[i] - r[i]);
    let dmax = reference.map_or(0.0, |_| {
        (0..n).map(|i| displacement(i).length()).fold(0.0, f64::max)
    });
    let by_displacement =
        reference.is_some() && input.overlays.displacement_mode == DisplacementMode::Colour;
    // Discs.
    let (rmin, rmax) = snap
        .radius
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let vmax = snap.vel.iter().map(|v| v.length()).fold(0.0, f64::max);
    let mut mesh = Mesh::default();
    for i in 0..n {
        if !on_screen(i) {
            continue;
        }
        let colour = if by_displacement {
            ramp(displacement(i).length() / dmax.max(1e-300))
        } else {
            match input.colour {
                ColourMode::Material => PALETTE[snap.material[i] as usize % PALETTE.len()],
                ColourMode::Speed => {
                    ramp(snap.vel.get(i).map_or(0.0, |v| v.length()) / vmax.max(1e-300))
                }
                ColourMode::Radius => ramp((snap.radius[i] - rmin) / (rmax - rmin).max(1e-300)),
                ColourMode::Layer => {
                    LAYERS[*input.layers.get(i).unwrap_or(&0) as usize % LAYERS.len()]
                }
            }
        };
        add_disc(
            &mut mesh,
            view.to_screen(rect, snap.pos[i]),
            (snap.radius[i] as f32 * scale).max(0.75),
            colour,
        );
        drawn.discs += 1;
    }
    painter.add(Shape::mesh(mesh));
    if n > 0 {
        if by_displacement {
            keys.ramp("displacement (m)", 0.0, dmax, "m");
        } else {
            match input.colour {
                ColourMode::Material => {
                    // The materials present, in one pass (not a sort of every disc's).
                    let mut seen = vec![false; input.materials.len().max(1)];
                    for &m in &snap.material {
                        if let Some(s) = seen.get_mut(m as usize) {
                            *s = true;
                        }
                    }
                    let used: Vec<u16> = (0..seen.len() as u16)
                        .filter(|&m| seen[m as usize])
                        .collect();
                    let entries: Vec<(Color32, String)> = used
                        .iter()
                        .take(8)
                        .map(|&m| {
                            (
                                PALETTE[m as usize % PALETTE.len()],
                                input
                                    .materials
                                    .get(m as usize)
                                    .cloned()
                                    .unwrap_or_else(|| format!("material {m}")),
                            )
                        })
                        .collect();
                    keys.swatches("material", &entries);
                }
                ColourMode::Speed => keys.ramp("speed (m/s)", 0.0, vmax, "m/s"),
                ColourMode::Radius => keys.ramp("radius (m)", rmin, rmax, "m"),
                ColourMode::Layer => {
                    let band = input.layer_band;
                    let repeats = |k: usize| {
                        if k + 1 == LAYERS.len() {
                            ", repeats"
                        } else {
                            ""
                        }
                    };
                    let entries: Vec<(Color32, String)> = (0..LAYERS.len())
                        .map(|k| {
                            let name = if band > 0.0 {
                                format!(
                                    "band {k}, {} to {} up",
                                    quantity(k as f64 * band, "m"),
                                    quantity((k + 1) as f64 * band, "m")
                                )
                            } else {
                                format!("layer {k}")
                            };
                            (LAYERS[k], format!("{name}{}", repeats(k)))
                        })
                        .collect();
                    let title = if band > 0.0 {
                        format!("layer (bands of {})", quantity(band, "m"))
                    } else {
                        "layer (as numbered in the file)".to_string()
                    };
                    keys.swatches(&title, &entries);
                }
            }
        }
    }
    if let Some(i) = input.selected_disc.filter(|&i| i < n) {
        painter.circle_stroke(
            view.to_screen(rect, snap.pos[i]),
            snap.radius[i] as f32 * scale + 2.0,
            Stroke::new(2.0, Color32::YELLOW),
        );
    }
    // Walls.
    for (k, (p, active)) in snap.prims.iter().enumerate() {
        let selected = input.selected_prims.contains(&k);
        let colour = match (active, selected) {
            (_, true) => Color32::YELLOW,
            (true, false) => Color32::from_gray(220),
            (false, false) => Color32::from_gray(90),
        };
        let pts: Vec<Pos2> = prim_points(p, visible)
            .into_iter()
            .map(|q| view.to_screen(rect, q))
            .collect();
        let stroke = if *active {
            Stroke::new(2.0, colour)
        } else {
            Stroke::new(1.0, colour)
        };
        if let PrimShape::Plane { normal, .. } = *p
            && let [a, b] = pts[..]
        {
            drawn.plane_hatches += hatch(painter, rect, a, b, normal, colour);
        }
        painter.add(Shape::line(pts, stroke));
        drawn.walls += 1;
    }
    let mut over = Mesh::default();
    let link_visible = |i: usize, j: usize| on_screen(i) || on_screen(j);
    if input.overlays.links {
        for l in &snap.links {
            let (i, j) = (l.i as usize, l.j as usize);
            if link_visible(i, j) {
                add_line(
                    &mut over,
                    view.to_screen(rect, snap.pos[i]),
                    view.to_screen(rect, snap.pos[j]),
                    1.0,
                    Color32::from_rgb(40, 40, 40),
                );
                drawn.links += 1;
            }
        }
    }
    if input.overlays.forces {
        let fmax = snap
            .links
            .iter()
            .map(|l| l.fn_)
            .chain(snap.wall_links.iter().map(|l| l.fn_))
            .fold(0.0, f64::max);
        let mut shown: Vec<usize> = (0..snap.links.len())
            .filter(|&k| {
                let l = &snap.links[k];
                l.fn_ > 0.0 && link_visible(l.i as usize, l.j as usize)
            })
            .collect();
        if shown.len() > MAX_CHAINS {
            let total = shown.len();
            shown.select_nth_unstable_by(MAX_CHAINS, |&a, &b| {
                snap.links[b].fn_.total_cmp(&snap.links[a].fn_)
            });
            shown.truncate(MAX_CHAINS);
            drawn.chains_subset = Some((MAX_CHAINS, total));
        }
        for k in shown {
            let l = &snap.links[k];
            let t = l.fn_ / fmax.max(1e-300);
            add_line(
                &mut over,
                view.to_screen(rect, snap.pos[l.i as usize]),
                view.to_screen(rect, snap.pos[l.j as usize]),
                (0.5 + 5.0 * t as f32).min(snap.radius[l.i as usize] as f32 * scale),
                ramp(t),
            );
            drawn.chains += 1;
        }
        keys.ramp("force chains: normal force (N)", 0.0, fmax, "N");
    }
    let rmax_px = rmax.max(0.0) * view.scale;
    if input.overlays.velocities && n > 0 {
        let px_per = arrow_scale(vmax, rmax_px);
        let mut thin = Thinning::new((vmax * px_per) as f32);
        for i in (0..n).filter(|&i| on_screen(i)) {
            let v = snap.vel[i];
            let len = (v.length() * px_per) as f32;
            let a = view.to_screen(rect, snap.pos[i]);
            if len < 1.0 || !thin.take(a) {
                continue;
            }
            let b = a + Vec2::new(v.x as f32, -v.y as f32) / v.length() as f32 * len;
            add_arrow(&mut over, a, b, 1.5, VELOCITY);
            drawn.longest_arrow_px = drawn.longest_arrow_px.max(len);
            drawn.arrows += 1;
        }
        let key = nice_below(vmax.max(1e-300));
        keys.arrow(
            "velocity arrows (m/s)",
            (key * px_per) as f32,
            quantity(key, "m/s"),
            VELOCITY,
        );
    }
    if let Some(r) = reference
        && input.overlays.displacement_mode == DisplacementMode::Arrows
    {
        let px_per = arrow_scale(dmax, rmax_px);
        let mut thin = Thinning::new((dmax * px_per) as f32);
        for i in (0..n).filter(|&i| on_screen(i)) {
            let d = snap.pos[i] - r[i];
            let len = (d.length() * px_per) as f32;
            let a = view.to_screen(rect, snap.pos[i]);
            if len < 1.0 || !thin.take(a) {
                continue;
            }
            let b = a + Vec2::new(d.x as f32, -d.y as f32) / d.length() as f32 * len;
            add_arrow(&mut over, a, b, 1.5, DISPLACEMENT);
            drawn.longest_arrow_px = drawn.longest_arrow_px.max(len);
            drawn.displacements += 1;
        }
        if dmax > 0.0 {
            let key = nice_below(dmax);
            keys.arrow(
                "displacement arrows (m)",
                (key * px_per) as f32,
                quantity(key, "m"),
                DISPLACEMENT,
            );
        } else {
            keys.arrow(
                "displacement arrows (m)",
                0.0,
                "none yet".into(),
                DISPLACEMENT,
            );
        }
    } else if by_displacement {
        drawn.displacements = (0..n).filter(|&i| on_screen(i)).count();
    }
    if input.overlays.wall_forces {
        let fmax = snap.wall_links.iter().map(|l| l.fn_).fold(0.0, f64::max);
        // Drawn as the push on the wall, the strongest three of the largest radii long.
        let len_per = 3.0 * rmax / fmax.max(1e-300);
        for l in &snap.wall_links {
            if l.fn_ <= 0.0 {
                continue;
            }
            add_arrow(
                &mut over,
                view.to_screen(rect, l.point + l.normal * len_per * l.fn_),
                view.to_screen(rect, l.point),
                1.5,
                Color32::from_rgb(255, 70, 70),
            );
            drawn.wall_forces += 1;
        }
        let key = nice_below(fmax.max(1e-300));
        keys.arrow(
            "wall forces (N)",
            (key * len_per * view.scale) as f32,
            quantity(key, "N"),
            Color32::from_rgb(255, 70, 70),
        );
    }
    painter.add(Shape::mesh(over));
    let mut y = rect.top() + 8.0;
    for note in &drawn.notes {
        painter.text(
            Pos2::new(rect.left() + 8.0, y + 18.0),
            egui::Align2::LEFT_TOP,
            note,
            egui::FontId::proportional(13.0),
            Color32::LIGHT_YELLOW,
        );
        y += 18.0;
    }
    drawn.keys = keys.titles;
    drawn
}

/// Hatches the solid side of a plane drawn from `a` to `b` (screen points), whose `normal`
/// (world, y up) points into the free side: short slanted strokes every 14 px, as on an
/// engineering drawing. Returns how many were drawn.
fn hatch(painter: &Painter, rect: Rect, a: Pos2, b: Pos2, normal: DVec2, colour: Color32) -> usize {
    let d = b - a;
    let len = d.length();
    if len < 1.0 {
        return 0;
    }
    let u = d / len;
    // Into the solid side, on the screen (y down).
    let solid = -Vec2::new(normal.x as f32, -normal.y as f32);
    let tick = (solid * 0.7 + u * 0.7) * 10.0;
    let stroke = Stroke::new(1.0, colour.gamma_multiply(0.7));
    let clip = rect.expand(20.0);
    // Only the stretch that crosses the canvas: a plane reaches far beyond it.
    let along = |q: Pos2| (q - a).dot(u);
    let corners = [
        clip.left_top(),
        clip.right_top(),
        clip.left_bottom(),
        clip.right_bottom(),
    ];
    let lo = corners
        .iter()
        .map(|&q| along(q))
        .fold(f32::INFINITY, f32::min)
        .max(0.0);
    let hi = corners
        .iter()
        .map(|&q| along(q))
        .fold(f32::NEG_INFINITY, f32::max)
        .min(len);
    let mut count = 0;
    let mut s = (lo / 14.0).ceil() * 14.0;
    while s <= hi && count < 4000 {
        let p = a + u * s;
        if clip.contains(p) {
            painter.line_segment([p, p + tick], stroke);
            count += 1;
        }
        s += 14.0;
    }
    count
}
