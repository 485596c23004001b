//! Closest points between a disc centre and the primitive shapes that walls are made of.
//!
//! Every query returns the closest point of the shape, the unit normal pointing from the shape
//! towards the centre, the distance along it, and which feature of the shape the closest point
//! lies on (its interior or an end), which the polyline joint rule needs.

use glam::DVec2;

/// Which part of a primitive the closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// Strictly inside the segment or arc (or anywhere on a plane).
    Interior,
    /// The start point `a` (segment) or the first end (arc).
    EndA,
    /// The end point `b` (segment) or the second end (arc).
    EndB,
}

/// The closest point of a primitive to a point `c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foot {
    /// Closest point on the shape.
    pub point: DVec2,
    /// Unit normal from the shape towards `c`.
    pub normal: DVec2,
    /// Distance from the shape to `c` along `normal`; for a plane, signed (negative behind it).
    pub distance: f64,
    /// Where on the shape the closest point lies.
    pub feature: Feature,
}

/// Direction from `from` to `to`, with a fallback normal when the two coincide (a centre exactly
/// on a line: the fallback is the shape's own normal, so the force stays defined).
fn direction(from: DVec2, to: DVec2, fallback: DVec2) -> (DVec2, f64) {
    let d = to - from;
    let len = d.length();
    if len > 0.0 {
        (d / len, len)
    } else {
        (fallback, 0.0)
    }
}

/// Closest point of the segment `a`-`b` to `c`.
pub fn segment_foot(a: DVec2, b: DVec2, c: DVec2) -> Foot {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        (c - a).dot(ab) / len2
    } else {
        0.0
    };
    // The left normal of a->b is the fallback when c lies on the segment itself.
    let left = if len2 > 0.0 {
        ab.perp() / len2.sqrt()
    } else {
        DVec2::Y
    };
    let (point, feature) = if t <= 0.0 {
        (a, Feature::EndA)
    } else if t >= 1.0 {
        (b, Feature::EndB)
    } else {
        (a + ab * t, Feature::Interior)
    };
    let (normal, distance) = direction(point, c, left);
    Foot {
        point,
        normal,
        distance,
        feature,
    }
}

/// Closest point of the circular arc of `center`, `radius`, from angle `start` sweeping
/// counter-clockwise by `sweep` (0 < sweep <= 2 pi), to `c`.
pub fn arc_foot(center: DVec2, radius: f64, start: f64, sweep: f64, c: DVec2) -> Foot {
    let rel = c - center;
    let ang = rel.y.atan2(rel.x);
    let offset = (ang - start).rem_euclid(std::f64::consts::TAU);
    if offset <= sweep && rel.length_squared() > 0.0 {
        let u = rel.normalize();
        let point = center + u * radius;
        let (normal, distance) = direction(point, c, u);
        return Foot {
            point,
            normal,
            distance,
            feature: Feature::Interior,
        };
    }
    let pa = center + DVec2::from_angle(start) * radius;
    let pb = center + DVec2::from_angle(start + sweep) * radius;
    let (point, feature, end_angle) = if c.distance_squared(pa) <= c.distance_squared(pb) {
        (pa, Feature::EndA, start)
    } else {
        (pb, Feature::EndB, start + sweep)
    };
    let (normal, distance) = direction(point, c, DVec2::from_angle(end_angle));
    Foot {
        point,
        normal,
        distance,
        feature,
    }
}

/// Signed distance of `c` from the plane (line) through `point` with unit `normal`; the plane
/// is a half-space: everything behind it is solid.
pub fn plane_foot(point: DVec2, normal: DVec2, c: DVec2) -> Foot {
    let distance = (c - point).dot(normal);
    Foot {
        point: c - normal * distance,
        normal,
        distance,
        feature: Feature::Interior,
    }
}

/// Clips the segment `a`-`b` to the axis-aligned box `[lo, hi]` (Liang-Barsky). Returns the
/// parameters `(t0, t1)` of the part inside, or `None` when the segment misses the box. This
/// covers SAND's four cases: both ends inside, one inside, both outside but crossing, both
/// outside and missing.
pub fn clip_segment(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> Option<(f64, f64)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - lo.x),
        (d.x, hi.x - a.x),
        (-d.y, a.y - lo.y),
        (d.y, hi.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const EPS: f64 = 1e-14;

    #[test]
    fn segment_interior_and_ends() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0));
        let f = segment_foot(a, b, DVec2::new(0.5, 0.3));
        assert_eq!(f.feature, Feature::Interior);
        assert!((f.point - DVec2::new(0.5, 0.0)).length() < EPS);
        assert!((f.normal - DVec2::Y).length() < EPS);
        assert!((f.distance - 0.3).abs() < EPS);
        // Below the segment the normal flips: a segment is a two-sided thin wall.
        let f = segment_foot(a, b, DVec2::new(1.0, -0.2));
        assert!((f.normal + DVec2::Y).length() < EPS);
        let f = segment_foot(a, b, DVec2::new(-3.0, 4.0));
        assert_eq!(f.feature, Feature::EndA);
        assert!((f.distance - 5.0).abs() < EPS);
        assert!((f.normal - DVec2::new(-0.6, 0.8)).length() < EPS);
        let f = segment_foot(a, b, DVec2::new(5.0, 4.0));
        assert_eq!(f.feature, Feature::EndB);
        assert!((f.distance - 5.0).abs() < EPS);
    }

    #[test]
    fn centre_on_segment_uses_left_normal() {
        let f = segment_foot(DVec2::ZERO, DVec2::X, DVec2::new(0.5, 0.0));
        assert_eq!(f.distance, 0.0);
        assert!((f.normal - DVec2::Y).length() < EPS);
    }

    #[test]
    fn arc_inside_outside_and_ends() {
        // Upper half circle of radius 1 about the origin.
        let f = arc_foot(DVec2::ZERO, 1.0, 0.0, PI, DVec2::new(0.0, 0.5));
        assert_eq!(f.feature, Feature::Interior);
        assert!((f.distance - 0.5).abs() < EPS);
        assert!(
            (f.normal + DVec2::Y).length() < EPS,
            "inside: normal points inward"
        );
        let f = arc_foot(DVec2::ZERO, 1.0, 0.0, PI, DVec2::new(0.0, 3.0));
        assert!((f.distance - 2.0).abs() < EPS);
        assert!((f.normal - DVec2::Y).length() < EPS);
        // Below the chord the closest point is an end.
        let f = arc_foot(DVec2::ZERO, 1.0, 0.0, PI, DVec2::new(1.0, -1.0));
        assert_eq!(f.feature, Feature::EndA);
        assert!((f.distance - 1.0).abs() < EPS);
        let f = arc_foot(DVec2::ZERO, 1.0, 0.0, PI, DVec2::new(-1.0, -2.0));
        assert_eq!(f.feature, Feature::EndB);
        assert!((f.distance - 2.0).abs() < 1e-12);
    }

    #[test]
    fn arc_sweep_wraps_past_two_pi() {
        // From 270 degrees sweeping 180: the right half circle, crossing angle zero.
        let f = arc_foot(DVec2::ZERO, 2.0, 1.5 * PI, PI, DVec2::new(3.0, 0.1));
        assert_eq!(f.feature, Feature::Interior);
        assert!((f.distance - (3.0f64.hypot(0.1) - 2.0)).abs() < 1e-12);
    }

    #[test]
    fn plane_is_signed() {
        let n = DVec2::new(0.0, 1.0);
        let f = plane_foot(DVec2::new(0.0, 1.0), n, DVec2::new(7.0, 0.25));
        assert!((f.distance + 0.75).abs() < EPS);
        assert!((f.point - DVec2::new(7.0, 1.0)).length() < EPS);
    }

    #[test]
    fn clipping_four_cases() {
        let (lo, hi) = (DVec2::ZERO, DVec2::ONE);
        // Both ends inside.
        assert_eq!(
            clip_segment(DVec2::splat(0.2), DVec2::splat(0.8), lo, hi),
            Some((0.0, 1.0))
        );
        // One end inside.
        let (t0, t1) = clip_segment(DVec2::splat(0.5), DVec2::splat(1.5), lo, hi).unwrap();
        assert_eq!(t0, 0.0);
        assert!((t1 - 0.5).abs() < EPS);
        // Both outside, crossing.
        let (t0, t1) = clip_segment(DVec2::new(-1.0, 0.5), DVec2::new(2.0, 0.5), lo, hi).unwrap();
        assert!((t0 - 1.0 / 3.0).abs() < EPS && (t1 - 2.0 / 3.0).abs() < EPS);
        // Both outside, missing.
        assert_eq!(
            clip_segment(DVec2::new(-1.0, 2.0), DVec2::new(2.0, 1.5), lo, hi),
            None
        );
    }
}
