//! One contact per touching place on a polyline, however many segments the place spans.
//!
//! Each segment of a polyline reports the point of it closest to the disc centre. Along the
//! chain, the distance from the centre is a continuous function; a contact belongs at each of
//! its local minima, and nowhere else:
//!
//! - a closest point at a joint vertex is a minimum only if the segment across the joint also
//!   has it as its closest point (a convex corner). The vertex then belongs to the segment it
//!   ends (end `b`), so it is counted once;
//! - a closest point inside a segment is a minimum of that segment. Across a gentle joint
//!   (a bend below [`GENTLE_BEND`]) two neighbouring interior minima are the same surface
//!   seen twice (a linearised curve), and only the nearer is kept; across a sharp concave
//!   corner both are real contacts, as in the corner of a box.
//!
//! The rule is what makes a disc resting exactly on the joint of 50 collinear segments feel its
//! weight once, and a disc rolling along a linearised spline feel a force that never doubles.

use super::Primitive;
use super::geometry::{Feature, Foot};

/// Bends below this (rad, 20 degrees) are the facets of a smooth curve, not corners.
pub const GENTLE_BEND: f64 = 0.35;

/// A wall candidate of one disc: the primitive and its closest point.
#[derive(Clone, Copy, Debug)]
pub struct WallHit {
    /// Primitive index.
    pub prim: u32,
    /// Closest point of the primitive to the disc centre.
    pub foot: Foot,
}

fn find(hits: &[WallHit], prim: u32) -> Option<&WallHit> {
    hits.iter().find(|h| h.prim == prim)
}

/// Whether `hit`, one of the wall candidates `hits` of a single disc, is a contact by the rule
/// above. `hits` holds every candidate of that disc within reach.
pub fn keeps(prims: &[Primitive], hits: &[WallHit], hit: &WallHit) -> bool {
    let p = &prims[hit.prim as usize];
    match hit.foot.feature {
        // The vertex at `a` belongs to the previous segment, which decides for it.
        Feature::EndA => p.prev.is_none(),
        Feature::EndB => match p.next {
            None => true,
            Some(q) => find(hits, q).is_none_or(|h| h.foot.feature == Feature::EndA),
        },
        Feature::Interior => {
            let beaten_by = |q: u32| {
                find(hits, q).is_some_and(|h| {
                    h.foot.feature == Feature::Interior
                        && (h.foot.distance < hit.foot.distance
                            || (h.foot.distance == hit.foot.distance && q < hit.prim))
                })
            };
            let next_gentle = p.next.filter(|_| p.bend_next < GENTLE_BEND);
            let prev_gentle = p
                .prev
                .filter(|&q| prims[q as usize].bend_next < GENTLE_BEND);
            !(next_gentle.is_some_and(beaten_by) || prev_gentle.is_some_and(beaten_by))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::walls::{Shape, Wall, compile};
    use glam::DVec2;

    fn kept(points: Vec<DVec2>, c: DVec2, reach: f64) -> Vec<(u32, Feature)> {
        let (prims, _) = compile(&[Wall::fixed(
            Shape::Polyline {
                points,
                closed: false,
            },
            0,
        )]);
        let hits: Vec<WallHit> = prims
            .iter()
            .enumerate()
            .map(|(k, p)| WallHit {
                prim: k as u32,
                foot: p.shape.foot(c),
            })
            .filter(|h| h.foot.distance < reach)
            .collect();
        hits.iter()
            .filter(|h| keeps(&prims, &hits, h))
            .map(|h| (h.prim, h.foot.feature))
            .collect()
    }

    #[test]
    fn collinear_joint_counts_once() {
        let pts: Vec<DVec2> = (0..=4).map(|k| DVec2::new(k as f64, 0.0)).collect();
        // Exactly above vertex 2: segment 1 owns it.
        assert_eq!(
            kept(pts.clone(), DVec2::new(2.0, 0.4), 0.5),
            vec![(1, Feature::EndB)]
        );
        // Just beside it: the segment under the centre.
        assert_eq!(
            kept(pts, DVec2::new(2.1, 0.4), 0.5),
            vec![(2, Feature::Interior)]
        );
    }

    #[test]
    fn convex_corner_counts_once() {
        let pts = vec![DVec2::new(-1.0, 0.0), DVec2::ZERO, DVec2::new(1.0, -1.0)];
        assert_eq!(
            kept(pts, DVec2::new(0.1, 0.3), 0.5),
            vec![(0, Feature::EndB)]
        );
    }

    #[test]
    fn sharp_concave_corner_counts_twice() {
        // A right-angled corner, the disc touching both legs.
        let pts = vec![DVec2::new(0.0, 1.0), DVec2::ZERO, DVec2::new(1.0, 0.0)];
        assert_eq!(
            kept(pts, DVec2::new(0.3, 0.3), 0.35),
            vec![(0, Feature::Interior), (1, Feature::Interior)]
        );
    }

    #[test]
    fn gentle_concave_bend_counts_once() {
        // A bend of 5 degrees: a centre between the two normals at the joint sees both
        // interiors (segment 1 is the nearer), and keeps only the nearer.
        let b = 5f64.to_radians();
        let pts = vec![
            DVec2::new(-1.0, 0.0),
            DVec2::ZERO,
            DVec2::new(b.cos(), b.sin()),
        ];
        assert_eq!(
            kept(pts, DVec2::new(-0.01, 0.3), 0.31),
            vec![(1, Feature::Interior)]
        );
    }
}
