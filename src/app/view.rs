//! The canvas view: world coordinates (m, y up) to screen points (px, y down), pan and zoom.

use crate::sim::DVec2;
use egui::{Pos2, Rect, Vec2};

/// Where the canvas looks and how close.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World point at the centre of the canvas.
    pub center: DVec2,
    /// Pixels per metre.
    pub scale: f64,
}

impl Default for View {
    fn default() -> Self {
        Self {
            center: DVec2::new(0.1, 0.1),
            scale: 2000.0,
        }
    }
}

impl View {
    /// Screen point of a world point, on the canvas `rect`.
    #[inline]
    pub fn to_screen(&self, rect: Rect, p: DVec2) -> Pos2 {
        let c = rect.center();
        Pos2::new(
            c.x + ((p.x - self.center.x) * self.scale) as f32,
            c.y - ((p.y - self.center.y) * self.scale) as f32,
        )
    }

    /// World point of a screen point.
    pub fn to_world(&self, rect: Rect, p: Pos2) -> DVec2 {
        let c = rect.center();
        DVec2::new(
            self.center.x + (p.x - c.x) as f64 / self.scale,
            self.center.y - (p.y - c.y) as f64 / self.scale,
        )
    }

    /// Moves the view by a screen drag.
    pub fn pan(&mut self, delta: Vec2) {
        self.center -= DVec2::new(delta.x as f64, -delta.y as f64) / self.scale;
    }

    /// Zooms by `factor` keeping the world point under `cursor` in place.
    pub fn zoom_about(&mut self, rect: Rect, cursor: Pos2, factor: f64) {
        let before = self.to_world(rect, cursor);
        self.scale = (self.scale * factor).clamp(1e-3, 1e9);
        let after = self.to_world(rect, cursor);
        self.center += before - after;
    }

    /// Fits the world box `[lo, hi]` into `rect` with a margin.
    pub fn fit(&mut self, rect: Rect, lo: DVec2, hi: DVec2) {
        let size = (hi - lo).max(DVec2::splat(1e-6));
        self.center = 0.5 * (lo + hi);
        self.scale = 0.9 * (rect.width() as f64 / size.x).min(rect.height() as f64 / size.y);
    }

    /// The world box seen through `rect`.
    pub fn visible(&self, rect: Rect) -> (DVec2, DVec2) {
        let a = self.to_world(rect, rect.left_bottom());
        let b = self.to_world(rect, rect.right_top());
        (a.min(b), a.max(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_zoom_about_cursor() {
        let rect = Rect::from_min_size(Pos2::new(10.0, 20.0), Vec2::new(800.0, 600.0));
        let mut v = View::default();
        let p = DVec2::new(0.3, -0.2);
        let s = v.to_screen(rect, p);
        assert!((v.to_world(rect, s) - p).length() < 1e-6);
        let cursor = Pos2::new(100.0, 500.0);
        let under = v.to_world(rect, cursor);
        v.zoom_about(rect, cursor, 3.0);
        assert!((v.to_world(rect, cursor) - under).length() < 1e-6);
        // y goes up in the world and down on the screen.
        assert!(v.to_screen(rect, DVec2::new(0.0, 1.0)).y < v.to_screen(rect, DVec2::ZERO).y);
    }
}
