//! The canvas's keys (colour bars, swatches, arrow scales): described once when a frame's
//! meshes are built, drawn every frame from the description, stacked down the right edge.

use super::canvas::{add_arrow, ramp};
use egui::epaint::Mesh;
use egui::{Color32, Painter, Pos2, Rect, Shape, Vec2};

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

/// 1, 2 or 5 times a power of ten, at most `x`.
pub(super) fn nice_below(x: f64) -> f64 {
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

/// One key, as drawn.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Key {
    /// A colour bar of [`ramp`] from `lo` to `hi`, in `unit`.
    Ramp {
        title: String,
        lo: f64,
        hi: f64,
        unit: &'static str,
    },
    /// Colour swatches with their names.
    Swatches {
        title: String,
        entries: Vec<(Color32, String)>,
    },
    /// An arrow of `px` pixels and the value it stands for.
    Arrow {
        title: String,
        px: f32,
        value: String,
        colour: Color32,
    },
}

impl Key {
    /// The key's title, with its unit.
    pub(super) fn title(&self) -> &str {
        match self {
            Key::Ramp { title, .. } | Key::Swatches { title, .. } | Key::Arrow { title, .. } => {
                title
            }
        }
    }
}

const KEY_WIDTH: f32 = 210.0;
const KEY_TEXT: Color32 = Color32::from_gray(235);

/// Draws `keys` down the right edge of `rect`, on top of everything drawn before.
pub(super) fn draw(painter: &Painter, rect: Rect, keys: &[Key]) {
    let mut at = rect.right_top() + Vec2::new(-KEY_WIDTH - 8.0, 8.0);
    for key in keys {
        let height = match key {
            Key::Ramp { .. } => 30.0,
            Key::Swatches { entries, .. } => 16.0 * entries.len() as f32,
            Key::Arrow { .. } => 16.0,
        };
        let r = panel(painter, &mut at, key.title(), height);
        match key {
            Key::Ramp { lo, hi, unit, .. } => draw_ramp(painter, r, *lo, *hi, unit),
            Key::Swatches { entries, .. } => draw_swatches(painter, r, entries),
            Key::Arrow {
                px, value, colour, ..
            } => draw_arrow(painter, r, *px, value, *colour),
        }
    }
}

/// A dark panel with `title`, below `at` (which moves down past it); returns the room
/// under the title.
fn panel(painter: &Painter, at: &mut Pos2, title: &str, height: f32) -> Rect {
    let r = Rect::from_min_size(*at, Vec2::new(KEY_WIDTH, 18.0 + height));
    painter.rect_filled(r, 3.0, Color32::from_rgba_unmultiplied(10, 10, 10, 200));
    painter.text(
        r.left_top() + Vec2::new(6.0, 3.0),
        egui::Align2::LEFT_TOP,
        title,
        egui::FontId::proportional(12.0),
        KEY_TEXT,
    );
    at.y += r.height() + 6.0;
    r.shrink2(Vec2::new(6.0, 0.0))
        .translate(Vec2::new(0.0, 18.0))
}

fn draw_ramp(painter: &Painter, r: Rect, lo: f64, hi: f64, unit: &str) {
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
    painter.add(Shape::mesh(mesh));
    let font = egui::FontId::proportional(11.0);
    painter.text(
        bar.left_bottom() + Vec2::new(0.0, 2.0),
        egui::Align2::LEFT_TOP,
        quantity(lo, unit),
        font.clone(),
        KEY_TEXT,
    );
    painter.text(
        bar.right_bottom() + Vec2::new(0.0, 2.0),
        egui::Align2::RIGHT_TOP,
        quantity(hi, unit),
        font,
        KEY_TEXT,
    );
}

fn draw_swatches(painter: &Painter, r: Rect, entries: &[(Color32, String)]) {
    for (k, (c, name)) in entries.iter().enumerate() {
        let y = r.top() + 16.0 * k as f32;
        painter.rect_filled(
            Rect::from_min_size(Pos2::new(r.left(), y + 2.0), Vec2::splat(11.0)),
            2.0,
            *c,
        );
        painter.text(
            Pos2::new(r.left() + 18.0, y),
            egui::Align2::LEFT_TOP,
            name,
            egui::FontId::proportional(11.0),
            KEY_TEXT,
        );
    }
}

fn draw_arrow(painter: &Painter, r: Rect, px: f32, value: &str, colour: Color32) {
    let a = r.left_top() + Vec2::new(0.0, 7.0);
    let mut mesh = Mesh::default();
    add_arrow(&mut mesh, a, a + Vec2::new(px, 0.0), 2.0, colour);
    painter.add(Shape::mesh(mesh));
    painter.text(
        a + Vec2::new(px + 8.0, 0.0),
        egui::Align2::LEFT_CENTER,
        value,
        egui::FontId::proportional(11.0),
        KEY_TEXT,
    );
}
