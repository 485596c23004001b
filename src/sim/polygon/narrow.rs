//! The narrow phase of a rounded polygon against another rounded polygon, a disc and the wall
//! primitives (segment, plane, arc; a polyline, polygon wall or spline is its segments).
//!
//! # The contact set (Alonso-Marroquin 2008, EPL 83, 14001)
//!
//! A rounded polygon is its core `K` grown by a disc of radius `r_s`. Two of them overlap by
//! `r_a + r_b - dist(K_a, K_b)`, but one contact at the closest points cannot carry a face:
//! a square on a floor would rock between its corners. So each point feature gives its own
//! contact:
//!
//! - each core vertex `v` of the polygon against the other shape: overlap
//!   `r_a + r_b - d(v, K_b)` (against a wall, `r_a - d(v, wall)`), with `d` the signed
//!   distance of the point to the convex core (negative inside it);
//! - each point feature `w` of the other shape (a core vertex of the other polygon, an end of
//!   a wall segment or arc) against this core: `r_a + r_b - d(w, K_a)`.
//!
//! The normal is the direction from the closest point to the feature: along the edge's normal
//! for a vertex against a face, along the line of the two vertices for a vertex against a
//! vertex. As the feature moves round a corner of the other core the closest point moves
//! round the corner's arc, so the normal turns continuously; every overlap is a continuous
//! function of the configuration, and the normal force `kn delta` of each is the gradient of
//! `kn delta^2 / 2`: the elastic model is conservative, with no switch between cases. A face
//! against a face gives two contacts, at the two ends of the part where the faces overlap,
//! with equal overlaps when the faces are parallel, so the resultant acts at the middle of that
//! part and two parallel faces pressed together feel no torque about it.
//!
//! What the model costs: where two corners face each other (the two ends of two flush faces of
//! equal length, or vertex against vertex) both corners' features see the same overlap, and
//! the place is counted twice. Stiffness then varies between `kn` and `2 kn` per place as
//! faces slide; the dashpot rule of [`super::law::dashpot`] divides by the number of contacts
//! of the pair so that the restitution holds whatever that number.
//!
//! # A disc against a polygon and a disc against a segment
//!
//! A disc is a point (its centre) with rounding `r`: one contact, overlap `r + r_s - d(c, K)`.
//! Where the closest point is inside a core edge this is `r - d(c, face)`, with the face the
//! core edge moved out by `r_s` (the flat part of the user's face), which is exactly the
//! overlap of the disc against that segment as a wall: the same spring force for the same
//! `kn`. (Near a corner the polygon is rounded and the segment's end is sharp, so they differ.)
//!
//! # Convex and concave arcs
//!
//! On the convex side of an arc (the polygon's core centre outside its circle) a convex
//! polygon touches the arc at one place: one contact, the closest points of the arc and the
//! core. On the concave side (inside a drum) a convex polygon touches only at its vertices:
//! each core vertex against the arc, as a disc of radius `r_s`, and each end of the arc against
//! the core. The side is taken from where the core's vertex mean lies, which changes only when
//! a polygon straddles the arc's circle, beyond an end of the arc or in a deep overlap. Beyond
//! an end both sides give the same contact of that end against the core; they differ (the
//! force jumps) only if a core vertex is then within `r_s` of the end.

use super::core::CoreView;
use super::uses::{Feature, Foot, arc_foot, plane_foot, segment_foot};
use glam::DVec2;
use std::f64::consts::TAU;

/// Which feature of the pair a contact belongs to: what keeps its tangential history from step
/// to step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PointFeature {
    /// A core vertex of the first polygon (the one the normal points towards).
    Vertex(u16),
    /// A core vertex of the second polygon, or an end of the wall (0 the first, 1 the second).
    Point(u16),
    /// The single contact of a disc or of the convex side of an arc.
    Single,
}

/// One contact point of a polygon with another shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointContact {
    /// Contact point: midway in the overlap between two bodies, on the wall against a wall.
    pub point: DVec2,
    /// Unit normal, from the other shape towards the (first) polygon: the force on the
    /// polygon is `+f normal`.
    pub normal: DVec2,
    /// Overlap (m), positive.
    pub overlap: f64,
    /// The feature the contact belongs to.
    pub feature: PointFeature,
    /// Where on a wall primitive (segment or arc) the closest point lies, for the polyline
    /// joint rule; `Interior` for every other contact.
    pub on: Feature,
}

/// Contacts of the rounded polygon `a` (its core in the world, rounding `ra`) with the
/// rounded polygon `b`, appended to `out`. The normal points from `b` to `a`. A vertex beyond
/// the other core's bounding circle plus the reach is skipped before its closest point.
// Always inlined into the contact pass: the two views then stay in registers, not copied
// through memory for a call.
#[inline(always)]
pub fn polygon_polygon(
    a: CoreView<'_>,
    ra: f64,
    b: CoreView<'_>,
    rb: f64,
    out: &mut Vec<PointContact>,
) {
    let reach = ra + rb;
    if a.clear_of(&b, reach) {
        return;
    }
    let va = a.vertices();
    for_each_near(va, &b, reach, |i| {
        let v = va[i];
        let Some((q, n, d)) = b.foot_within(v, reach) else {
            return;
        };
        if reach - d > 0.0 {
            out.push(PointContact {
                point: 0.5 * ((v - n * ra) + (q + n * rb)),
                normal: n,
                overlap: reach - d,
                feature: PointFeature::Vertex(i as u16),
                on: Feature::Interior,
            });
        }
    });
    let vb = b.vertices();
    for_each_near(vb, &a, reach, |j| {
        let w = vb[j];
        let Some((q, n, d)) = a.foot_within(w, reach) else {
            return;
        };
        if reach - d > 0.0 {
            // `n` points from a's core towards w, i.e. from a to b.
            out.push(PointContact {
                point: 0.5 * ((w - n * rb) + (q + n * ra)),
                normal: -n,
                overlap: reach - d,
                feature: PointFeature::Point(j as u16),
                on: Feature::Interior,
            });
        }
    });
}

/// `f(i)` for each vertex `i` of `vertices` (in order) within `reach` of `core`'s bounding
/// circle. The test of each vertex is taken first, without a branch, into a bit mask (by 64
/// vertices): a branch per vertex on it was taken or not at random (a quarter of them
/// mispredicted on the settled pile), where a walk of the mask's bits ends once.
#[inline(always)]
fn for_each_near(vertices: &[DVec2], core: &CoreView<'_>, reach: f64, mut f: impl FnMut(usize)) {
    let mut start = 0;
    while start < vertices.len() {
        let chunk = &vertices[start..vertices.len().min(start + 64)];
        // From the last vertex down, each bit shifted in below the others: vertex `i` at bit
        // `i`, in a chain of scalar operations (a variable shift per lane is no SSE2 lane).
        let mut near = 0u64;
        for &v in chunk.iter().rev() {
            near = (near << 1) | u64::from(!core.beyond(v, reach));
        }
        while near != 0 {
            let i = near.trailing_zeros() as usize;
            near &= near - 1;
            f(start + i);
        }
        start += 64;
    }
}

/// The contact of the rounded polygon (core `core` in the world, rounding `ra`) with the disc
/// of centre `c` and radius `r`, if they overlap. The normal points from the disc to the
/// polygon.
pub fn polygon_disc(core: CoreView<'_>, ra: f64, c: DVec2, r: f64) -> Option<PointContact> {
    let (q, n, d) = core.foot_within(c, ra + r)?;
    let overlap = ra + r - d;
    (overlap > 0.0).then(|| PointContact {
        point: 0.5 * ((q + n * ra) + (c - n * r)),
        normal: -n,
        overlap,
        feature: PointFeature::Single,
        on: Feature::Interior,
    })
}

/// A wall's point feature `e` (an end of a segment or arc, a joint of a polyline) against the
/// core: the contact on the wall, normal from the wall to the polygon.
pub(crate) fn end_contact(
    core: CoreView<'_>,
    ra: f64,
    e: DVec2,
    index: u16,
    on: Feature,
) -> Option<PointContact> {
    let (_, n, d) = core.foot_within(e, ra)?;
    (ra - d > 0.0).then_some(PointContact {
        point: e,
        normal: -n,
        overlap: ra - d,
        feature: PointFeature::Point(index),
        on,
    })
}

/// Each rounded core vertex as a disc of radius `ra` against a wall primitive whose closest
/// point to a point is `foot`: the disc's own wall contact, on the wall.
fn vertices_as_discs(
    core: CoreView<'_>,
    ra: f64,
    foot: impl Fn(DVec2) -> Foot,
    out: &mut Vec<PointContact>,
) {
    for (i, &v) in core.vertices().iter().enumerate() {
        let f = foot(v);
        if ra - f.distance > 0.0 {
            out.push(PointContact {
                point: f.point,
                normal: f.normal,
                overlap: ra - f.distance,
                feature: PointFeature::Vertex(i as u16),
                on: f.feature,
            });
        }
    }
}

/// The wall's two ends `e`, those that `ends` keeps, as point features against the core.
fn wall_ends(
    core: CoreView<'_>,
    ra: f64,
    e: [DVec2; 2],
    ends: [bool; 2],
    out: &mut Vec<PointContact>,
) {
    for (k, on) in [Feature::EndA, Feature::EndB].into_iter().enumerate() {
        if ends[k] {
            out.extend(end_contact(core, ra, e[k], k as u16, on));
        }
    }
}

/// Contacts of the rounded polygon with the segment `a`-`b` (a thin wall, two-sided),
/// appended to `out`. `ends` says which ends count as point features: both for a lone
/// segment; along a polyline each joint once (on one of its two segments), so that a joint is
/// not seen twice. The polygon's rounded vertices are discs of radius `ra` against the segment,
/// which is what lets the disc's polyline joint rule apply to them unchanged (the `on` field).
pub fn polygon_segment(
    core: CoreView<'_>,
    ra: f64,
    a: DVec2,
    b: DVec2,
    ends: [bool; 2],
    out: &mut Vec<PointContact>,
) {
    vertices_as_discs(core, ra, |v| segment_foot(a, b, v), out);
    wall_ends(core, ra, [a, b], ends, out);
}

/// Contacts of the rounded polygon with the plane (half-space) through `point` with unit
/// outward `normal`, appended to `out`: each rounded core vertex as a disc against it.
pub fn polygon_plane(
    core: CoreView<'_>,
    ra: f64,
    point: DVec2,
    normal: DVec2,
    out: &mut Vec<PointContact>,
) {
    vertices_as_discs(core, ra, |v| plane_foot(point, normal, v), out);
}

/// Contacts of the rounded polygon with the arc of `center`, `radius`, from angle `start`
/// sweeping counter-clockwise by `sweep` (as [`arc_foot`]), appended to `out`. `ends` as for
/// [`polygon_segment`].
#[allow(clippy::too_many_arguments)]
pub fn polygon_arc(
    core: CoreView<'_>,
    ra: f64,
    center: DVec2,
    radius: f64,
    start: f64,
    sweep: f64,
    ends: [bool; 2],
    out: &mut Vec<PointContact>,
) {
    let ea = center + DVec2::from_angle(start) * radius;
    let eb = center + DVec2::from_angle(start + sweep) * radius;
    if core.centre().distance_squared(center) >= radius * radius {
        // Convex side: the closest points of the circle and the core, if on the arc; else the
        // nearer end, which is then the arc's closest point (both agree where the closest
        // direction crosses an end, so the overlap is continuous there).
        let (_, n, d) = core.foot(center);
        let u = -n;
        let offset = (u.y.atan2(u.x) - start).rem_euclid(TAU);
        let contact = if offset <= sweep {
            let overlap = ra - (d - radius);
            (overlap > 0.0).then_some(PointContact {
                point: center + u * radius,
                normal: u,
                overlap,
                feature: PointFeature::Single,
                on: Feature::Interior,
            })
        } else {
            let (_, na, da) = core.foot(ea);
            let (_, nb, db) = core.foot(eb);
            let (e, ne, de, on) = if da <= db {
                (ea, na, da, Feature::EndA)
            } else {
                (eb, nb, db, Feature::EndB)
            };
            (ra - de > 0.0).then_some(PointContact {
                point: e,
                normal: -ne,
                overlap: ra - de,
                feature: PointFeature::Single,
                on,
            })
        };
        out.extend(contact);
        return;
    }
    // Concave side: the rounded vertices as discs against the arc, and the arc's ends.
    vertices_as_discs(core, ra, |v| arc_foot(center, radius, start, sweep, v), out);
    wall_ends(core, ra, [ea, eb], ends, out);
}

#[cfg(test)]
mod tests {
    use super::super::core::Core;
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn square(c: DVec2, h: f64) -> Core {
        Core::new(vec![c + v(-h, -h), c + v(h, -h), c + v(h, h), c + v(-h, h)])
    }

    #[test]
    fn plane_and_segment_see_both_bottom_corners() {
        let k = square(v(0.0, 0.95), 0.9); // rounding 0.1: bottom face at y = -0.05 + 0.1...
        let mut out = Vec::new();
        polygon_plane(k.view(), 0.1, DVec2::ZERO, DVec2::Y, &mut out);
        assert_eq!(out.len(), 2);
        for c in &out {
            assert!((c.overlap - 0.05).abs() < 1e-15 && c.normal == DVec2::Y);
        }
        out.clear();
        polygon_segment(
            k.view(),
            0.1,
            v(-5.0, 0.0),
            v(5.0, 0.0),
            [true, true],
            &mut out,
        );
        assert_eq!(out.len(), 2, "the far ends are out of reach");
        out.clear();
        // A short segment under the face: its two ends press the face.
        polygon_segment(
            k.view(),
            0.1,
            v(-0.2, 0.0),
            v(0.3, 0.0),
            [true, true],
            &mut out,
        );
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|c| (c.overlap - 0.05).abs() < 1e-15));
        assert!(out.iter().all(|c| (c.normal - DVec2::Y).length() < 1e-14));
    }

    #[test]
    fn arc_convex_and_concave() {
        let k = square(v(0.0, 2.0), 0.5);
        let mut out = Vec::new();
        // A unit circle's upper half under the square: one contact at the top of the arc.
        polygon_arc(
            k.view(),
            0.1,
            v(0.0, 0.5),
            0.95,
            0.0,
            std::f64::consts::PI,
            [true, true],
            &mut out,
        );
        assert_eq!(out.len(), 1);
        assert!((out[0].overlap - 0.05).abs() < 1e-14);
        assert!((out[0].normal - DVec2::Y).length() < 1e-15);
        out.clear();
        // A drum of radius 2 about the square's centre's left: the corners touch.
        let k = square(v(1.0, 0.0), 0.5);
        let r = (1.5f64).hypot(0.5) + 0.1 - 0.01;
        polygon_arc(
            k.view(),
            0.1,
            DVec2::ZERO,
            r,
            -1.0,
            2.0,
            [true, true],
            &mut out,
        );
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|c| (c.overlap - 0.01).abs() < 1e-14));
    }
}
