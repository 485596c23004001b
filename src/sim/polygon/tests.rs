//! The contact model against closed forms and invariants; the rigid body the Verlet runs of
//! `verlet_tests` move.

use super::core::Core;
use super::narrow::{PointContact, PointFeature, polygon_disc, polygon_plane, polygon_polygon};
use super::rounded::Rounded;
use super::shape::{Polygon, cross};
use super::uses::{Feature, segment_foot};
use glam::DVec2;
use std::f64::consts::PI;

pub(super) fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// A rigid polygon in motion.
#[derive(Clone)]
pub(super) struct Body {
    pub(super) x: DVec2,
    pub(super) vel: DVec2,
    pub(super) angle: f64,
    pub(super) spin: f64,
    pub(super) mass: f64,
    pub(super) inertia: f64,
    pub(super) shape: Rounded,
    pub(super) radius: f64,
}

impl Body {
    pub(super) fn new(
        polygon: &Polygon,
        rounding: f64,
        density: f64,
        x: DVec2,
        angle: f64,
    ) -> Self {
        Self {
            x,
            vel: DVec2::ZERO,
            angle,
            spin: 0.0,
            mass: polygon.mass(density),
            inertia: polygon.inertia(density),
            shape: Rounded::new(polygon, rounding).unwrap(),
            radius: polygon.radius(),
        }
    }

    pub(super) fn core(&self) -> Core {
        let mut out = Core::default();
        self.shape.place(self.x, self.angle, &mut out);
        out
    }

    pub(super) fn velocity_at(&self, p: DVec2) -> DVec2 {
        self.vel + self.spin * (p - self.x).perp()
    }

    pub(super) fn kinetic(&self) -> f64 {
        0.5 * self.mass * self.vel.length_squared() + 0.5 * self.inertia * self.spin * self.spin
    }
}

pub(super) fn square(side: f64) -> Polygon {
    let h = side / 2.0;
    Polygon::from_world(&[v(-h, -h), v(h, -h), v(h, h), v(-h, h)])
        .unwrap()
        .0
}

pub(super) fn resultant(cs: &[PointContact], kn: f64, centre: DVec2) -> (DVec2, f64) {
    let mut f = DVec2::ZERO;
    let mut t = 0.0;
    for c in cs {
        f += c.normal * kn * c.overlap;
        t += cross(c.point - centre, c.normal * kn * c.overlap);
    }
    (f, t)
}

/// Two squares pressed face to face: flush (four contacts, two per corner) and offset (two
/// contacts, at the ends of the shared part). No torque when flush; offset, the resultant acts
/// at the middle of the shared part, so the torque about each centroid is the resultant times
/// its distance to that middle, and nothing more.
#[test]
fn parallel_faces_carry_no_spurious_torque() {
    let (side, rs, kn) = (0.01, 5e-4, 1e6);
    let sq = square(side);
    let b = Body::new(&sq, rs, 2500.0, v(0.0, 0.0), 0.0);
    for &shift in &[0.0, 0.0031, -0.0047] {
        let a = Body::new(&sq, rs, 2500.0, v(shift, side - 1e-4), 0.0);
        let mut cs = Vec::new();
        polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
        let (f, ta) = resultant(&cs, kn, a.x);
        let (_, tb) = resultant(&cs, kn, b.x);
        assert!(f.x.abs() < 1e-12 * f.y, "no sideways force: {f}");
        assert!((f.y - cs.len() as f64 * kn * 1e-4).abs() < 1e-9 * f.y);
        // The middle of the shared part of the faces, on the line between the faces.
        let mid = 0.5 * shift;
        let scale = f.y * side * 1e-12;
        assert!((ta - cross(v(mid - a.x.x, 0.0), f)).abs() < scale, "{ta}");
        assert!((tb - cross(v(mid, 0.0), f)).abs() < scale, "{tb}");
        if shift == 0.0 {
            assert_eq!(cs.len(), 4);
            assert!(ta.abs() < scale && tb.abs() < scale);
        } else {
            assert_eq!(cs.len(), 2);
        }
    }
}

/// A square tilted on a floor: the deeper corner carries more, the resultant moves towards it
/// and the torque turns the square back flat (the face carries a distributed load; a single
/// contact point would have it rock between its corners).
#[test]
fn tilted_face_on_a_floor_is_turned_back() {
    let (side, rs, kn) = (0.01, 5e-4, 1e6);
    let sq = square(side);
    for &tilt in &[1e-3, -2e-3] {
        let body = Body::new(&sq, rs, 2500.0, v(0.0, side / 2.0 - 2e-5), tilt);
        let mut cs = Vec::new();
        polygon_plane(body.core().view(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
        assert_eq!(cs.len(), 2);
        let (_, t) = resultant(&cs, kn, body.x);
        // Rocking stiffness of two springs at +-l from the middle: 2 kn l^2 (small angles).
        let l = side / 2.0 - rs;
        let expect = -2.0 * kn * l * l * tilt;
        assert!(
            (t - expect).abs() < 0.05 * expect.abs(),
            "torque {t}, two springs give {expect}"
        );
    }
}

/// Mirror-symmetric configurations give mirror-symmetric forces: a hexagon centred above a
/// hexagon, and Newton's third law for the pair in any configuration.
#[test]
fn symmetric_pairs() {
    let (rs, kn) = (0.02, 1.0);
    let hex = Polygon::regular(6, 1.0).unwrap();
    // Flat faces at the top and bottom: the pair is symmetric about the y axis.
    let b = Body::new(&hex, rs, 1.0, v(0.0, 0.0), 0.0);
    let a = Body::new(&hex, rs, 1.0, v(0.0, 3f64.sqrt() - 0.01), 0.0);
    let mut cs = Vec::new();
    polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
    let (f, t) = resultant(&cs, kn, a.x);
    assert!(f.y > 0.0 && f.x.abs() < 1e-14 && t.abs() < 1e-14, "{f} {t}");
    // Swapping the roles reverses every normal: equal and opposite resultants, and the same
    // contact points.
    let b2 = Body::new(&hex, rs, 1.0, a.x + DVec2::from_angle(0.9) * 1.8, 0.4);
    let mut ab = Vec::new();
    let mut ba = Vec::new();
    polygon_polygon(a.core().view(), rs, b2.core().view(), rs, &mut ab);
    polygon_polygon(b2.core().view(), rs, a.core().view(), rs, &mut ba);
    assert!(!ab.is_empty() && ab.len() == ba.len());
    let (fab, _) = resultant(&ab, kn, a.x);
    let (fba, _) = resultant(&ba, kn, a.x);
    assert!((fab + fba).length() < 1e-14 * fab.length());
}

/// A vertex of one square slid along a face of another and round its corner, at a fixed
/// height: the resultant's size and direction change no faster than translation allows
/// (each overlap is a 1-Lipschitz function of the translation, each normal turns by at most
/// `dx / d` with `d` the core distance), through vertex-face, vertex-vertex and vertex-face
/// again; and the normal turns from the face's to the other face's.
#[test]
fn vertex_vertex_normal_is_continuous() {
    let (h, rs, kn) = (1.0, 0.1, 1.0);
    let sq = square(2.0 * (h + rs));
    let b = Body::new(&sq, rs, 1.0, v(0.0, 0.0), 0.0);
    let gap = 0.15; // core distance above the top face: overlap 0.05
    let dx = 1e-4;
    let mut prev: Option<DVec2> = None;
    let mut first_normal = None;
    let mut last_normal = DVec2::ZERO;
    let mut most = 0;
    let steps = 30_000;
    for k in 0..=steps {
        let x = 0.2 + k as f64 * dx;
        // A diamond whose bottom core vertex is at (x, h + gap).
        let diamond = Polygon::regular(4, h + rs * 2f64.sqrt()).unwrap();
        let a = Body::new(&diamond, rs, 1.0, v(x, h + gap + h), PI / 2.0);
        let mut cs = Vec::new();
        polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
        most = most.max(cs.len());
        let (f, _) = resultant(&cs, kn, a.x);
        if f.length() > 0.0 {
            first_normal.get_or_insert(f.normalize());
            last_normal = f.normalize();
        }
        if let Some(p) = prev {
            // Each contact changes by at most kn (1 + overlap / d) dx, d >= gap.
            let bound = cs.len().max(1) as f64 * kn * (1.0 + 2.0 * rs / gap) * dx * 1.001;
            assert!(
                (f - p).length() <= bound,
                "jump {} at x = {x}",
                (f - p).length()
            );
        }
        prev = Some(f);
    }
    assert!((first_normal.unwrap() - DVec2::Y).length() < 1e-12);
    // Past the corner, at x = 0.2 + 3 = 3.2 > h, the contact is gone round the corner.
    assert!(last_normal.x > 0.0 && most <= 2);
}

/// A rigid motion of both shapes moves the contacts with them: same overlaps, normals turned,
/// points moved.
#[test]
fn rotation_and_translation_invariance() {
    let pent = Polygon::regular(5, 1.0).unwrap();
    let tri = Polygon::from_world(&[v(0.0, 0.0), v(2.0, 0.3), v(0.4, 1.5)])
        .unwrap()
        .0;
    let (ra, rb) = (0.05, 0.08);
    let (pa, pb) = (
        Rounded::new(&pent, ra).unwrap(),
        Rounded::new(&tri, rb).unwrap(),
    );
    let (xa, xb, aa, ab) = (v(0.1, 1.7), v(0.2, 0.75), 0.3, 1.1);
    let place = |shift: DVec2, turn: f64| {
        let rot = DVec2::from_angle(turn);
        let (mut ca, mut cb) = (Core::default(), Core::default());
        pa.place(shift + rot.rotate(xa), aa + turn, &mut ca);
        pb.place(shift + rot.rotate(xb), ab + turn, &mut cb);
        let mut cs = Vec::new();
        polygon_polygon(ca.view(), ra, cb.view(), rb, &mut cs);
        cs
    };
    let base = place(DVec2::ZERO, 0.0);
    assert!(base.len() >= 2, "{base:?}");
    for &(shift, turn) in &[
        (v(3.0, -7.0), 0.0),
        (DVec2::ZERO, 2.1),
        (v(-1e3, 40.0), -0.7),
    ] {
        let moved = place(shift, turn);
        assert_eq!(base.len(), moved.len());
        let rot = DVec2::from_angle(turn);
        for (c0, c1) in base.iter().zip(&moved) {
            assert_eq!(c0.feature, c1.feature);
            assert!((c0.overlap - c1.overlap).abs() < 1e-11);
            assert!((rot.rotate(c0.normal) - c1.normal).length() < 1e-11);
            assert!((shift + rot.rotate(c0.point) - c1.point).length() < 1e-11);
        }
    }
}

/// A disc against a polygon's face feels what it feels against the segment that is that face
/// (the core edge moved out by the rounding radius), for the same kn: same overlap, same
/// normal, to rounding, wherever the disc's closest point is on the flat part.
#[test]
fn disc_on_a_face_is_a_disc_on_a_segment() {
    let pent = Polygon::from_world(&[
        v(0.0, 0.0),
        v(1.0, -0.2),
        v(1.6, 0.7),
        v(0.9, 1.5),
        v(-0.3, 0.9),
    ])
    .unwrap()
    .0;
    let rs = 0.04;
    let shape = Rounded::new(&pent, rs).unwrap();
    let (x, angle) = (v(5.0, -2.0), 0.8);
    let mut core = Core::default();
    shape.place(x, angle, &mut core);
    let r = 0.1;
    let mut checked = 0;
    let vs = core.vertices();
    for k in 0..vs.len() {
        let (p, q) = (vs[k], vs[(k + 1) % vs.len()]);
        let e = (q - p).normalize();
        let n = DVec2::new(e.y, -e.x);
        let (fa, fb) = (p + n * rs, q + n * rs);
        for s in 1..20 {
            let t = s as f64 / 20.0;
            let c = fa + (fb - fa) * t + n * (r - 0.013);
            let pc = polygon_disc(core.view(), rs, c, r).unwrap();
            let wall = segment_foot(fa, fb, c);
            // The wall's normal points to the disc, the polygon contact's to the polygon.
            assert!(
                (pc.overlap - (r - wall.distance)).abs() < 1e-14,
                "{}",
                pc.overlap
            );
            assert!((pc.normal + wall.normal).length() < 1e-14);
            checked += 1;
        }
    }
    assert_eq!(checked, 5 * 19);
    // Inside the core (a deep overlap) the overlap keeps growing past r + rs.
    let deep = polygon_disc(core.view(), rs, x, r).unwrap();
    assert!(deep.overlap > r + rs);
    assert_eq!(deep.feature, PointFeature::Single);
    let (_, _, d) = core.foot(x);
    assert!(d < 0.0);
}

/// Two squares turned to point a corner at each other along a line at an angle: every contact
/// has its normal along that line, and the overlap is the rounded corners' (two discs).
#[test]
fn vertex_against_vertex_normal_is_along_the_vertices() {
    let (rs, dir) = (0.1, DVec2::from_angle(0.3));
    let sq = square(2.0);
    // Turned by the line's angle plus 45 degrees, a core vertex points along +dir (square a)
    // and, turned by 180 more, along -dir (square b).
    let half_diag = (1.0 - rs) * 2f64.sqrt();
    let b = Body::new(&sq, rs, 1.0, DVec2::ZERO, 0.3 + PI / 4.0);
    let gap = 0.15;
    let a = Body::new(
        &sq,
        rs,
        1.0,
        dir * (2.0 * half_diag + gap),
        0.3 + PI / 4.0 + PI,
    );
    let mut cs = Vec::new();
    polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
    assert_eq!(
        cs.len(),
        2,
        "each corner sees the other: the place counts twice"
    );
    for c in &cs {
        assert!((c.normal - dir).length() < 1e-12, "{}", c.normal);
        assert!((c.overlap - (2.0 * rs - gap)).abs() < 1e-12);
        assert!((c.point - dir * (half_diag + 0.5 * gap)).length() < 1e-12);
    }
}

/// A square moved over the convex side of an arc and past its end: one contact, whose
/// overlap changes no faster than the motion (1-Lipschitz), through the hand-over from the
/// arc's interior to its end.
#[test]
fn convex_arc_end_is_continuous() {
    use super::narrow::polygon_arc;
    let (rs, dx) = (0.05, 1e-4);
    let sq = square(0.5);
    let (center, radius) = (DVec2::ZERO, 1.0);
    let mut prev: Option<f64> = None;
    let mut ends_seen = 0;
    for k in 0..20_000 {
        // Along a line above the arc's top (the arc runs from 30 to 90 degrees), left to right.
        let x = -0.5 + k as f64 * dx;
        let body = Body::new(&sq, rs, 1.0, v(x, 1.0 + 0.25 - 0.02), 0.0);
        let mut cs = Vec::new();
        polygon_arc(
            body.core().view(),
            rs,
            center,
            radius,
            PI / 6.0,
            PI / 3.0,
            [true, true],
            &mut cs,
        );
        assert!(cs.len() <= 1);
        let overlap = cs.first().map_or(0.0, |c| c.overlap);
        if cs.first().is_some_and(|c| c.on != Feature::Interior) {
            ends_seen += 1;
        }
        if let Some(p) = prev {
            assert!((overlap - p).abs() <= dx * 1.001, "jump at x = {x}");
        }
        prev = Some(overlap);
    }
    assert!(
        ends_seen > 0,
        "the path crossed the hand-over to the arc's end"
    );
}

/// Sliding one square along another at a fixed gap: the total normal force is that of two
/// springs where one square's corner is over the other's face, and rises to four where the
/// corners meet (flush faces): the cost of counting each corner's point feature. It never
/// leaves `[2, 4] kn delta` and changes continuously.
#[test]
fn sliding_faces_stiffness_between_two_and_four_springs() {
    let (side, rs, kn) = (0.01, 5e-4, 1e6);
    let sq = square(side);
    let b = Body::new(&sq, rs, 2500.0, DVec2::ZERO, 0.0);
    let delta = 1e-4;
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for k in 0..=400 {
        let shift = -0.004 + 2e-5 * k as f64;
        let a = Body::new(&sq, rs, 2500.0, v(shift, side - delta), 0.0);
        let mut cs = Vec::new();
        polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
        let (f, _) = resultant(&cs, kn, a.x);
        let springs = f.y / (kn * delta);
        (lo, hi) = (lo.min(springs), hi.max(springs));
    }
    println!("sliding faces: between {lo:.4} and {hi:.4} springs");
    assert!((lo - 2.0).abs() < 1e-9 && (hi - 4.0).abs() < 1e-9);
    // Where a corner's contact comes in (the corners' rounded discs touch at the shift
    // sqrt((2 rs)^2 - d^2), d the cores' gap), finely: each overlap is 1-Lipschitz in the shift and each
    // normal turns by at most dx / d (d >= 2 rs - delta), so the force in springs moves by at
    // most 4 (1 + delta / d) dx / delta per step; a contact appearing with its overlap would
    // jump by a whole spring.
    let dx = 1e-8;
    let d = 2.0 * rs - delta;
    let onset = ((2.0 * rs).powi(2) - d * d).sqrt();
    let mut prev: Option<f64> = None;
    for k in -2000..=2000 {
        let a = Body::new(&sq, rs, 2500.0, v(onset + k as f64 * dx, side - delta), 0.0);
        let mut cs = Vec::new();
        polygon_polygon(a.core().view(), rs, b.core().view(), rs, &mut cs);
        let springs = resultant(&cs, kn, a.x).0.length() / (kn * delta);
        if let Some(p) = prev {
            assert!((springs - p).abs() <= 4.0 * (1.0 + delta / d) * dx / delta * 1.001);
        }
        prev = Some(springs);
    }
}
