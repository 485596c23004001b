//! Convex cores placed in the world: their vertices, the outward normals of their edges and
//! their bounding circles, rebuilt once per step so that the narrow phase reads them without
//! trigonometry or square roots.
//!
//! A world's placed cores live in one flat store ([`Placed`]): every polygon's vertices in one
//! array, their normals in another, in the polygons' order, with the body-frame cores they are
//! placed from beside them. The drift writes them in one sweep and the narrow phase reads a
//! core as two short runs of contiguous memory ([`CoreView`]), not two heap vectors per polygon
//! scattered among the other allocations of the scene (at 1e5 polygons those left the cache).

use glam::DVec2;

/// A convex counter-clockwise polygon with its edges' outward unit normals (normal `k` is that
/// of the edge from vertex `k` to vertex `k + 1`) and its bounding circle about the vertex
/// mean: a polygon's core in its body frame, or one placed on its own (tests, checks).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Core {
    vertices: Vec<DVec2>,
    normals: Vec<DVec2>,
    centre: DVec2,
    radius: f64,
}

/// A core as the narrow phase reads it: borrowed vertices and normals, with the bounding
/// circle. [`Core::view`] gives one of an owned core, [`Placed::get`] one of the flat store.
#[derive(Clone, Copy, Debug)]
pub struct CoreView<'a> {
    vertices: &'a [DVec2],
    normals: &'a [DVec2],
    centre: DVec2,
    radius: f64,
}

/// The rotation `(cos, sin)` of `angle`: the `libm` crate's sine and cosine (fdlibm's: within
/// 1 ulp in plain f64 arithmetic, so the same bits on every machine; glibc's `sincos` cost a
/// fifth of a settled polygon's step).
#[inline]
fn rotation(angle: f64) -> DVec2 {
    let (sin, cos) = libm::sincos(angle);
    DVec2::new(cos, sin)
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
    /// `angle`, into `self` (its buffers reused): the normals are turned, not recomputed, with
    /// the arithmetic of [`Placed::place`] (the same bits).
    pub fn place_from(&mut self, body: &Core, position: DVec2, angle: f64) {
        let rot = rotation(angle);
        self.vertices.clone_from(&body.vertices);
        self.normals.clone_from(&body.normals);
        turn(
            &body.vertices,
            &body.normals,
            &mut self.vertices,
            &mut self.normals,
            position,
            rot,
        );
        self.centre = position + rot.rotate(body.centre);
        self.radius = body.radius;
    }

    /// The core as the narrow phase reads it.
    #[inline]
    pub fn view(&self) -> CoreView<'_> {
        CoreView {
            vertices: &self.vertices,
            normals: &self.normals,
            centre: self.centre,
            radius: self.radius,
        }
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

    /// [`CoreView::beyond`] of this core.
    pub fn beyond(&self, p: DVec2, reach: f64) -> bool {
        self.view().beyond(p, reach)
    }

    /// [`CoreView::foot`] of this core.
    pub fn foot(&self, p: DVec2) -> (DVec2, DVec2, f64) {
        self.view().foot(p)
    }

    /// [`CoreView::foot_within`] of this core.
    pub fn foot_within(&self, p: DVec2, reach: f64) -> Option<(DVec2, DVec2, f64)> {
        self.view().foot_within(p, reach)
    }
}

/// The body vertices `bv` and normals `bn` turned by `rot` (`(cos, sin)`), the vertices moved
/// by `position`, into `ov` and `on` (all of one length).
#[inline(always)]
fn turn(
    bv: &[DVec2],
    bn: &[DVec2],
    ov: &mut [DVec2],
    on: &mut [DVec2],
    position: DVec2,
    rot: DVec2,
) {
    let m = bv.len();
    let (bn, ov, on) = (&bn[..m], &mut ov[..m], &mut on[..m]);
    for k in 0..m {
        ov[k] = position + rot.rotate(bv[k]);
        on[k] = rot.rotate(bn[k]);
    }
}

impl<'a> CoreView<'a> {
    /// The vertices.
    #[inline]
    pub fn vertices(&self) -> &'a [DVec2] {
        self.vertices
    }

    /// Centre of the bounding circle (the vertex mean).
    #[inline]
    pub fn centre(&self) -> DVec2 {
        self.centre
    }

    /// Radius of the bounding circle about [`CoreView::centre`].
    #[inline]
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

    /// Whether the whole core is farther than `reach` from every point of `other`, by the two
    /// bounding circles alone, with a relative slack of 1e-9 so that rounding never drops a
    /// pair that [`CoreView::beyond`] vertex by vertex would keep (false means: look closer).
    #[inline]
    pub fn clear_of(&self, other: &CoreView, reach: f64) -> bool {
        let r = (self.radius + other.radius + reach) * (1.0 + 1e-9);
        self.centre.distance_squared(other.centre) > r * r
    }

    /// Closest point of the core to `p`: the point, the unit normal from it towards `p` (the
    /// outward normal of the nearest edge when `p` is inside or on the boundary) and the signed
    /// distance, negative inside.
    #[inline]
    pub fn foot(&self, p: DVec2) -> (DVec2, DVec2, f64) {
        match self.foot_within(p, f64::INFINITY) {
            Some(f) => f,
            None => (p, DVec2::ZERO, f64::INFINITY),
        }
    }

    /// [`CoreView::foot`] when `p` may lie within `reach` of the core, `None` when it is surely
    /// farther: the signed distance to the line of any edge is a lower bound of the distance to
    /// a convex core (the separating axis of that edge), so as soon as one is beyond `reach`
    /// (by a slack above rounding) the search stops.
    ///
    /// Outside the core the closest point is that of the edge `k` of largest signed distance
    /// `s_k`, as a segment (its interior, or one of its two ends): if `p` lies in the strip of
    /// an edge's interior (its Voronoi region) that edge's line is at the distance and every
    /// other line is nearer, so it is `k`; if the closest point is a vertex, `p - v` lies in
    /// the cone of its two edges' normals, and every other edge's normal is at a larger angle
    /// to `p - v` than one of those two, so `k` is one of them. The segment's foot of edge `k`
    /// is then the same point, normal and distance, to the bit, as the nearest of the foot
    /// points of every edge facing `p` (as first written: `foot_is_the_segments_foot_to_the_bit`),
    /// but where two edges' foot points are at distances equal to rounding.
    // Always inlined: the narrow phase calls it for every vertex near the other core, and the
    // call (its saved registers, the 40-byte answer through memory) was a tenth of its cost.
    #[inline(always)]
    pub fn foot_within(&self, p: DVec2, reach: f64) -> Option<(DVec2, DVec2, f64)> {
        let m = self.vertices.len();
        let (vertices, normals) = (&self.vertices[..m], &self.normals[..m]);
        // An edge whose line is farther than `cut` (the reach with the slack, and not below
        // zero, so that a point inside is never dropped) ends the search at once: the largest
        // signed distance is then beyond it too.
        let slack = 1e-9 * (reach + self.radius) + 1e-14 * (p.x.abs() + p.y.abs());
        let cut = (reach + slack).max(0.0);
        // The edge of largest signed distance, the first of equals.
        let (mut best_s, mut best) = (f64::NEG_INFINITY, 0);
        for k in 0..m {
            let s = normals[k].dot(p - vertices[k]);
            if s > cut {
                return None;
            }
            if s > best_s {
                (best_s, best) = (s, k);
            }
        }
        let &n = normals.get(best)?;
        if best_s <= 0.0 {
            return Some((p - n * best_s, n, best_s));
        }
        // The edges have length (a validated core), so the segment's foot needs no fallback.
        let a = vertices[best];
        let b = vertices[if best + 1 == m { 0 } else { best + 1 }];
        let ab = b - a;
        let t = (p - a).dot(ab) / ab.length_squared();
        let point = if t <= 0.0 {
            a
        } else if t >= 1.0 {
            b
        } else {
            a + ab * t
        };
        let d = p - point;
        let dist = d.length();
        // On the edge itself (by rounding) the outward normal of that edge.
        Some(if dist > 0.0 {
            (point, d / dist, dist)
        } else {
            (point, n, dist)
        })
    }
}

/// Every polygon's core in the world, flat: polygon `i`'s vertices then its normals are one
/// run of `placed` (`2 m` values for `m` vertices, so a core is one block of memory), its
/// body-frame core's the same run of `body` (copied from the rounded form when the store is
/// built, so that the drift reads nothing else).
#[derive(Clone, Debug, Default)]
pub struct Placed {
    spans: Vec<Span>,
    placed: Vec<DVec2>,
    body: Vec<DVec2>,
    body_centre: Vec<DVec2>,
}

/// Where one core lies in [`Placed`], its bounding circle, and the two radii of its polygon
/// that the drift and the contact pass read at every step (kept here, beside the core, so
/// that they do not read a line of the polygon's shape and one of its rounded form for them).
#[derive(Clone, Copy, Debug)]
struct Span {
    /// First of its `2 m` values.
    start: u32,
    /// Vertices `m`.
    m: u32,
    centre: DVec2,
    radius: f64,
    /// The polygon's rounding radius (m).
    rounding: f64,
    /// The polygon's bounding radius about its centroid (m).
    outer: f64,
}

impl Placed {
    /// Number of cores.
    #[inline]
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// Core `i` as the narrow phase reads it.
    #[inline(always)]
    pub fn get(&self, i: usize) -> CoreView<'_> {
        let sp = self.spans[i];
        let (s, m) = (sp.start as usize, sp.m as usize);
        let (vertices, normals) = self.placed[s..s + 2 * m].split_at(m);
        CoreView {
            vertices,
            normals,
            centre: sp.centre,
            radius: sp.radius,
        }
    }

    /// Rounding radius of polygon `i` (m), as [`crate::sim::Polygons::rounding`].
    #[inline(always)]
    pub fn rounding(&self, i: usize) -> f64 {
        self.spans[i].rounding
    }

    /// Bounding radius of polygon `i` about its centroid (m), as
    /// [`crate::sim::Polygons::radius`].
    #[inline(always)]
    pub fn outer_radius(&self, i: usize) -> f64 {
        self.spans[i].outer
    }

    /// Empties the store.
    pub fn clear(&mut self) {
        self.spans.clear();
        self.placed.clear();
        self.body.clear();
        self.body_centre.clear();
    }

    /// Appends the core `body` (body frame) of a polygon of rounding radius `rounding` and
    /// bounding radius `outer` about its centroid, placed at `position`, turned by `angle`.
    pub fn push(&mut self, body: &Core, rounding: f64, outer: f64, position: DVec2, angle: f64) {
        let start = self.placed.len();
        for data in [&mut self.placed, &mut self.body] {
            data.extend_from_slice(&body.vertices);
            data.extend_from_slice(&body.normals);
        }
        self.spans.push(Span {
            start: start as u32,
            m: body.vertices.len() as u32,
            centre: DVec2::ZERO,
            radius: body.radius,
            rounding,
            outer,
        });
        self.body_centre.push(body.centre);
        self.place_at(self.len() - 1, position, angle);
    }

    /// Core `i` placed anew for its body's origin at `position` and its angle `angle`: the
    /// body's vertices turned and moved, its normals turned, in place.
    #[inline]
    pub fn place_at(&mut self, i: usize, position: DVec2, angle: f64) {
        let sp = &mut self.spans[i];
        let (s, m) = (sp.start as usize, sp.m as usize);
        let rot = rotation(angle);
        let (bv, bn) = self.body[s..s + 2 * m].split_at(m);
        let (ov, on) = self.placed[s..s + 2 * m].split_at_mut(m);
        turn(bv, bn, ov, on, position, rot);
        sp.centre = position + rot.rotate(self.body_centre[i]);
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

    /// The closest point as it was first written: every edge facing `p` through the walls'
    /// segment foot. `foot` must give its bits, and `foot_within` must drop only points
    /// farther than the reach.
    fn foot_by_segments(k: &Core, p: DVec2) -> (DVec2, DVec2, f64) {
        use crate::sim::walls::geometry::segment_foot;
        let m = k.vertices.len();
        let (mut best_s, mut best_n) = (f64::NEG_INFINITY, DVec2::ZERO);
        let (mut point, mut dist, mut normal) = (p, f64::INFINITY, DVec2::ZERO);
        for i in 0..m {
            let (a, n) = (k.vertices[i], k.normals[i]);
            let s = n.dot(p - a);
            if s > best_s {
                (best_s, best_n) = (s, n);
            }
            if s > 0.0 {
                let f = segment_foot(a, k.vertices[(i + 1) % m], p);
                if f.distance < dist {
                    (point, dist) = (f.point, f.distance);
                    normal = if f.distance > 0.0 { f.normal } else { n };
                }
            }
        }
        if best_s <= 0.0 {
            return (p - best_n * best_s, best_n, best_s);
        }
        (point, normal, dist)
    }

    #[test]
    fn foot_is_the_segments_foot_to_the_bit() {
        let mut placed = Core::default();
        let body = Core::new(vec![
            v(0.0, -0.5),
            v(1.0, 0.2),
            v(0.9, 0.6),
            v(0.1, 0.9),
            v(-0.6, 0.1),
        ]);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut kept, mut dropped) = (0, 0);
        for _ in 0..20_000 {
            placed.place_from(&body, v(3.0 * next(), -2.0), 7.0 * next());
            let p = v(3.0 * next() - 1.5, 3.0 * next() - 3.5);
            let reference = foot_by_segments(&placed, p);
            assert_eq!(placed.foot(p), reference);
            let reach = 0.3 * next();
            match placed.foot_within(p, reach) {
                Some(f) => {
                    assert_eq!(f, reference);
                    kept += 1;
                }
                None => {
                    assert!(reference.2 >= reach, "{reference:?} within {reach}");
                    dropped += 1;
                }
            }
        }
        assert!(kept > 1000 && dropped > 1000, "{kept} {dropped}");
    }

    /// The one-edge search (the foot of the edge of largest signed distance) against the
    /// search over every facing edge, to the bit, on cores the random pentagon above does not
    /// reach: thin ellipses (corners of a few degrees, where a far point's nearest feature is
    /// many edges from the edge facing it most), acute triangles, many-sided cores, points near
    /// and far.
    #[test]
    fn one_edge_search_on_thin_and_many_sided_cores() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut outside = 0;
        for shape in 0..400 {
            // Vertices on an ellipse of axis ratio up to 200 at sorted random angles: convex
            // and counter-clockwise, 3 to 24 of them.
            let m = 3 + shape % 22;
            let (a, b) = (1.0, 10f64.powf(-2.3 * next()));
            let mut t: Vec<f64> = (0..m).map(|_| std::f64::consts::TAU * next()).collect();
            t.sort_by(f64::total_cmp);
            t.dedup_by(|x, y| (*x - *y).abs() < 1e-3);
            if t.len() < 3 {
                continue;
            }
            let turn = DVec2::from_angle(7.0 * next());
            let body = Core::new(
                t.iter()
                    .map(|&t| turn.rotate(v(a * t.cos(), b * t.sin())))
                    .collect(),
            );
            for _ in 0..200 {
                let r = 3.0 * next().powi(3);
                let p = DVec2::from_angle(7.0 * next()) * r;
                let reference = foot_by_segments(&body, p);
                assert_eq!(body.foot(p), reference, "{:?} at {p}", body.vertices());
                outside += usize::from(reference.2 > 0.0);
            }
        }
        assert!(outside > 40_000, "{outside}");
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
