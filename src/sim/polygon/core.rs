//! A convex core placed in the world: its vertices, the outward normals of its edges and its
//! bounding circle, rebuilt once per step so that the narrow phase reads them without
//! trigonometry or square roots.

use super::uses::segment_foot;
use glam::DVec2;

/// A convex counter-clockwise polygon with its edges' outward unit normals (normal `k` is that
/// of the edge from vertex `k` to vertex `k + 1`) and its bounding circle about the vertex
/// mean.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Core {
    vertices: Vec<DVec2>,
    normals: Vec<DVec2>,
    centre: DVec2,
    radius: f64,
}

impl Core {
    /// The core of these vertices (convex, counter-clockwise, as a validated polygon's).
    pub fn new(vertices: Vec<DVec2>) -> Self {
        let m = vertices.len();
        let normals = (0..m)
            .map(|k| {
                let e = vertices[(k + 1) % m] - vertices[k];
                DVec2::new(e.y, -e.x) / e.length()
            })
            .collect();
        let mut core = Self {
            vertices,
            normals,
            centre: DVec2::ZERO,
            radius: 0.0,
        };
        core.bound();
        core
    }

    fn bound(&mut self) {
        self.centre = self.vertices.iter().copied().sum::<DVec2>() / self.vertices.len() as f64;
        self.radius = self
            .vertices
            .iter()
            .map(|v| v.distance(self.centre))
            .fold(0.0, f64::max);
    }

    /// `body` (a core in its body frame) placed with its origin at `position` and turned by
    /// `angle`, into `self` (its buffers reused): the normals are turned, not recomputed.
    pub fn place_from(&mut self, body: &Core, position: DVec2, angle: f64) {
        let rot = DVec2::from_angle(angle);
        self.vertices.clear();
        self.vertices
            .extend(body.vertices.iter().map(|&v| position + rot.rotate(v)));
        self.normals.clear();
        self.normals
            .extend(body.normals.iter().map(|&n| rot.rotate(n)));
        self.centre = position + rot.rotate(body.centre);
        self.radius = body.radius;
    }

    /// The vertices.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Centre of the bounding circle (the vertex mean).
    pub fn centre(&self) -> DVec2 {
        self.centre
    }

    /// Radius of the bounding circle about [`Core::centre`].
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Whether `p` is farther than `reach` from every point of the core, by the bounding
    /// circle alone (false means: look closer).
    #[inline]
    pub fn beyond(&self, p: DVec2, reach: f64) -> bool {
        let r = self.radius + reach;
        p.distance_squared(self.centre) > r * r
    }

    /// Closest point of the core to `p`: the point, the unit normal from it towards `p` (the
    /// outward normal of the nearest edge when `p` is inside or on the boundary) and the signed
    /// distance, negative inside.
    pub fn foot(&self, p: DVec2) -> (DVec2, DVec2, f64) {
        let m = self.vertices.len();
        let (mut best_s, mut best_n) = (f64::NEG_INFINITY, DVec2::ZERO);
        // Outside, the closest point lies on an edge that faces `p`: those edges' closest
        // points are taken in the same pass.
        let (mut point, mut dist, mut normal) = (p, f64::INFINITY, DVec2::ZERO);
        for k in 0..m {
            let (a, n) = (self.vertices[k], self.normals[k]);
            let s = n.dot(p - a);
            if s > best_s {
                (best_s, best_n) = (s, n);
            }
            if s > 0.0 {
                let f = segment_foot(a, self.vertices[(k + 1) % m], p);
                if f.distance < dist {
                    (point, dist) = (f.point, f.distance);
                    // On the edge itself (by rounding) the segment's fallback normal is its
                    // left, the inside of a counter-clockwise core: the outward normal is the
                    // one wanted.
                    normal = if f.distance > 0.0 { f.normal } else { n };
                }
            }
        }
        if best_s <= 0.0 {
            return (p - best_n * best_s, best_n, best_s);
        }
        (point, normal, dist)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn square() -> Core {
        Core::new(vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)])
    }

    #[test]
    fn foot_inside_outside_and_corner() {
        let k = square();
        let (q, n, d) = k.foot(v(0.2, 0.9));
        assert!((d + 0.1).abs() < 1e-15 && (n - DVec2::Y).length() < 1e-15);
        assert!((q - v(0.2, 1.0)).length() < 1e-15);
        let (q, n, d) = k.foot(v(0.2, 1.5));
        assert!((d - 0.5).abs() < 1e-15 && (n - DVec2::Y).length() < 1e-15);
        assert!((q - v(0.2, 1.0)).length() < 1e-15);
        let (q, n, d) = k.foot(v(4.0, 5.0));
        assert!((d - 5.0).abs() < 1e-15 && (n - v(0.6, 0.8)).length() < 1e-15);
        assert_eq!(q, v(1.0, 1.0));
        // On the boundary: the outward normal, not the segment's left.
        let (_, n, d) = k.foot(v(0.3, -1.0));
        assert_eq!(d, 0.0);
        assert!((n + DVec2::Y).length() < 1e-15);
    }

    #[test]
    fn placed_core_is_the_core_of_the_placed_vertices() {
        let body = Core::new(vec![v(0.0, -0.5), v(1.0, 0.2), v(0.1, 0.9), v(-0.6, 0.1)]);
        let mut placed = Core::default();
        placed.place_from(&body, v(3.0, -2.0), 0.7);
        let fresh = Core::new(placed.vertices().to_vec());
        for (a, b) in placed.normals.iter().zip(&fresh.normals) {
            assert!((*a - *b).length() < 1e-15);
        }
        assert!((placed.centre() - fresh.centre()).length() < 1e-15);
        assert!((placed.radius() - fresh.radius()).abs() < 1e-15);
        assert!(placed.beyond(v(3.0, -2.0) + v(10.0, 0.0), 1.0));
        assert!(!placed.beyond(v(3.0, -2.0), 0.0));
    }
}
