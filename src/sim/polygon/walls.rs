//! A rounded polygon against the world's wall primitives (segments of polylines, polygon walls
//! and splines, arcs, planes), with the disc's polyline joint rule.
//!
//! The polygon's rounded vertices are discs of radius `r_s`, so each goes through
//! [`polyline::keeps`] exactly as a disc does: a vertex resting on the joint of collinear
//! segments is one contact, a vertex on a linearised curve never doubles. A wall's point
//! features (its ends, and its sharp convex joints) press the polygon's faces:
//!
//! - a free end of a polyline (or a lone segment's ends) always;
//! - a joint only where the chain bends by at least [`GENTLE_BEND`] and away from the polygon
//!   (a ridge it can rest on). A flat or gentle joint is part of a surface that the polygon's
//!   own vertices already meet; counting it would add a spring under a face at every joint of
//!   a linearised spline. The price: a face balanced on a gentle convex joint sinks until a
//!   vertex touches, by at most `l/2` times the bend for a face of length `l` (0.09 mm for a
//!   1 cm face on a 1-degree bend). A concave joint is never a point feature (the polygon can
//!   only reach it through the segments' interiors).

use super::core::CoreView;
use super::narrow::{PointContact, PointFeature, end_contact, polygon_arc, polygon_plane};
use super::shape::cross;
use super::uses::{Feature, GENTLE_BEND, PrimShape, Primitive, WallHit, polyline};

/// Contacts of the rounded polygon (core `core` in the world, rounding `ra`) with the wall
/// primitives `candidates` (indices into `prims`, the polygon's wall candidates from the broad
/// phase), appended to `out` with the primitive of each. `hits` is scratch.
pub fn polygon_walls(
    core: CoreView<'_>,
    ra: f64,
    prims: &[Primitive],
    candidates: &[u32],
    hits: &mut Vec<WallHit>,
    out: &mut Vec<(u32, PointContact)>,
) {
    let centre = core.centre();
    let mut scratch = Vec::new();
    // Arcs and planes stand alone: no joints.
    for &k in candidates {
        scratch.clear();
        match prims[k as usize].shape {
            PrimShape::Arc {
                center,
                radius,
                start,
                sweep,
            } => polygon_arc(
                core,
                ra,
                center,
                radius,
                start,
                sweep,
                [true, true],
                &mut scratch,
            ),
            PrimShape::Plane { point, normal } => {
                polygon_plane(core, ra, point, normal, &mut scratch)
            }
            PrimShape::Segment { .. } => {}
        }
        out.extend(scratch.iter().map(|&c| (k, c)));
    }
    // Each rounded vertex as a disc against the segments, through the joint rule.
    for (i, &v) in core.vertices().iter().enumerate() {
        hits.clear();
        for &k in candidates {
            let p = &prims[k as usize];
            if let PrimShape::Segment { .. } = p.shape {
                let foot = p.shape.foot(v);
                if foot.distance < ra {
                    hits.push(WallHit { prim: k, foot });
                }
            }
        }
        for h in hits.iter() {
            if polyline::keeps(prims, hits, h) {
                let f = h.foot;
                out.push((
                    h.prim,
                    PointContact {
                        point: f.point,
                        normal: f.normal,
                        overlap: ra - f.distance,
                        feature: PointFeature::Vertex(i as u16),
                        on: f.feature,
                    },
                ));
            }
        }
    }
    // The segments' ends and sharp convex joints against the core.
    for &k in candidates {
        let p = &prims[k as usize];
        let PrimShape::Segment { a, b } = p.shape else {
            continue;
        };
        if p.prev.is_none() {
            out.extend(end_contact(core, ra, a, 0, Feature::EndA).map(|c| (k, c)));
        }
        let ridge = match p.next {
            None => true,
            Some(q) => match prims[q as usize].shape {
                PrimShape::Segment { b: n, .. } => {
                    // Turning left (positive) the outside of the bend is on the right.
                    let turn = cross(b - a, n - b);
                    let side = cross(n - a, centre - a);
                    p.bend_next >= GENTLE_BEND && turn * side < 0.0
                }
                _ => false,
            },
        };
        if ridge {
            out.extend(end_contact(core, ra, b, 1, Feature::EndB).map(|c| (k, c)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::core::Core;
    use super::super::uses::{Shape, Wall, compile};
    use super::*;
    use glam::DVec2;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn contacts(points: Vec<DVec2>, core: &Core, ra: f64) -> Vec<(u32, PointContact)> {
        let (prims, _) = compile(&[Wall::fixed(
            Shape::Polyline {
                points,
                closed: false,
            },
            0,
        )]);
        let all: Vec<u32> = (0..prims.len() as u32).collect();
        let mut out = Vec::new();
        polygon_walls(core.view(), ra, &prims, &all, &mut Vec::new(), &mut out);
        out
    }

    fn square(c: DVec2, h: f64) -> Core {
        Core::new(vec![c + v(-h, -h), c + v(h, -h), c + v(h, h), c + v(-h, h)])
    }

    /// A square resting on 50 collinear segments, a vertex exactly above a joint: two
    /// contacts (its two bottom vertices), each once, whatever joints lie under its face.
    #[test]
    fn flat_polyline_carries_a_face_on_two_contacts() {
        let pts: Vec<DVec2> = (0..=50).map(|k| v(-1.0 + 0.04 * k as f64, 0.0)).collect();
        let (ra, h) = (0.01, 0.1);
        // Bottom core vertices at x = -0.12 (a joint: -1 + 0.04 * 22) and 0.08, 0.002 above
        // the line's reach.
        let core = square(v(-0.02, h + ra - 0.002), h);
        let out = contacts(pts, &core, ra);
        assert_eq!(out.len(), 2, "{out:?}");
        for (_, c) in &out {
            assert!((c.overlap - 0.002).abs() < 1e-12 && (c.normal - DVec2::Y).length() < 1e-12);
        }
    }

    /// A square on the ridge of a roof (a sharp convex joint under its face): the ridge
    /// presses the face; in a valley (concave) it does not, the legs meet the vertices.
    #[test]
    fn ridge_presses_the_face_valley_does_not() {
        let (ra, h) = (0.01, 0.1);
        let roof = vec![v(-1.0, -1.0), v(0.0, 0.0), v(1.0, -1.0)];
        let core = square(v(0.03, h + ra - 0.003), h);
        let out = contacts(roof, &core, ra);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].1.feature, PointFeature::Point(1));
        assert!((out[0].1.overlap - 0.003).abs() < 1e-12);
        // A valley of two legs at 30 degrees: the square's bottom vertices meet the legs, the
        // joint below the face's middle presses nothing.
        let t = 30f64.to_radians();
        let valley = vec![v(-1.0, t.tan()), v(0.0, 0.0), v(1.0, t.tan())];
        let y = h * t.tan() + (ra - 0.003) / t.cos();
        let out = contacts(valley, &square(v(0.0, y + h), h), ra);
        assert_eq!(out.len(), 2, "{out:?}");
        for (_, c) in &out {
            assert!(matches!(c.feature, PointFeature::Vertex(_)));
            assert!((c.overlap - 0.003).abs() < 1e-12);
        }
    }
}
