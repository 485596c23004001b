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

fn add_disc(mesh: &mut Mesh, c: Pos2, r: f32, colour: Color32) {
    let base = mesh.vertices.len() as u32;
    // Few sides for small discs: the count of vertices follows what the eye can tell.
    let sides = (r * 0.8).clamp(4.0, 32.0) as u32;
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

/// Paints `snap` on `painter` within `rect`.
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
    // Discs.
    let (rmin, rmax) = snap
        .radius
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let vmax = snap.vel.iter().map(|v| v.length()).fold(1e-12, f64::max);
    let mut mesh = Mesh::default();
    for i in 0..n {
        if !on_screen(i) {
            continue;
        }
        let colour = match input.colour {
            ColourMode::Material => PALETTE[snap.material[i] as usize % PALETTE.len()],
            ColourMode::Speed => ramp(snap.vel.get(i).map_or(0.0, |v| v.length()) / vmax),
            ColourMode::Radius => ramp((snap.radius[i] - rmin) / (rmax - rmin).max(1e-12)),
            ColourMode::Layer => LAYERS[*input.layers.get(i).unwrap_or(&0) as usize % LAYERS.len()],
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
            .fold(1e-12, f64::max);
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
            let t = l.fn_ / fmax;
            add_line(
                &mut over,
                view.to_screen(rect, snap.pos[l.i as usize]),
                view.to_screen(rect, snap.pos[l.j as usize]),
                (0.5 + 5.0 * t as f32).min(snap.radius[l.i as usize] as f32 * scale),
                ramp(t),
            );
            drawn.chains += 1;
        }
    }
    if input.overlays.velocities {
        // The fastest disc's arrow is two of the largest radii long.
        let unit = 2.0 * rmax / vmax;
        for i in (0..n).filter(|&i| on_screen(i)) {
            let v = snap.vel[i];
            if v.length() * unit * view.scale < 1.0 {
                continue;
            }
            add_arrow(
                &mut over,
                view.to_screen(rect, snap.pos[i]),
                view.to_screen(rect, snap.pos[i] + v * unit),
                1.0,
                Color32::from_rgb(20, 60, 160),
            );
            drawn.arrows += 1;
        }
    }
    if input.overlays.displacements {
        for i in (0..n.min(input.reference.len())).filter(|&i| on_screen(i)) {
            let (a, b) = (input.reference[i], snap.pos[i]);
            if (b - a).length() * view.scale < 1.0 {
                continue;
            }
            add_arrow(
                &mut over,
                view.to_screen(rect, a),
                view.to_screen(rect, b),
                1.0,
                Color32::from_rgb(150, 30, 150),
            );
            drawn.displacements += 1;
        }
    }
    if input.overlays.wall_forces {
        let fmax = snap.wall_links.iter().map(|l| l.fn_).fold(1e-12, f64::max);
        for l in &snap.wall_links {
            if l.fn_ <= 0.0 {
                continue;
            }
            // Drawn as the push on the wall, up to three of the largest radii long.
            let len = 3.0 * rmax * l.fn_ / fmax;
            add_arrow(
                &mut over,
                view.to_screen(rect, l.point + l.normal * len),
                view.to_screen(rect, l.point),
                1.5,
                Color32::from_rgb(200, 30, 30),
            );
            drawn.wall_forces += 1;
        }
    }
    painter.add(Shape::mesh(over));
    drawn
}
