//! The contact model against closed forms and invariants, and small velocity-Verlet runs of
//! rigid polygons (a loop of this file's own, not the world's step).

use super::core::Core;
use super::law::{critical_step, dashpot, inverse_mass_at, normal_force};
use super::narrow::{PointContact, PointFeature, polygon_disc, polygon_plane, polygon_polygon};
use super::rounded::Rounded;
use super::shape::{Polygon, cross};
use crate::sim::geometry::segment_foot;
use crate::sim::material::{NormalModel, restitution_clamped, zeta_clamped, zeta_tension};
use glam::DVec2;
use std::f64::consts::PI;

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// A rigid polygon in motion.
#[derive(Clone)]
struct Body {
    x: DVec2,
    vel: DVec2,
    angle: f64,
    spin: f64,
    mass: f64,
    inertia: f64,
    shape: Rounded,
    radius: f64,
}

impl Body {
    fn new(polygon: &Polygon, rounding: f64, density: f64, x: DVec2, angle: f64) -> Self {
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

    fn core(&self) -> Core {
        let mut out = Core::default();
        self.shape.place(self.x, self.angle, &mut out);
        out
    }

    fn velocity_at(&self, p: DVec2) -> DVec2 {
        self.vel + self.spin * (p - self.x).perp()
    }

    fn kinetic(&self) -> f64 {
        0.5 * self.mass * self.vel.length_squared() + 0.5 * self.inertia * self.spin * self.spin
    }
}

/// The law's parameters for the runs.
#[derive(Clone, Copy)]
struct Law {
    kn: f64,
    zeta: f64,
    model: NormalModel,
}

/// Force and torque on `a`, torque on `b`, the elastic energy and the number of contacts.
fn pair_forces(a: &Body, b: &Body, law: Law) -> (DVec2, f64, f64, f64, usize) {
    let mut cs = Vec::new();
    polygon_polygon(
        &a.core(),
        a.shape.rounding(),
        &b.core(),
        b.shape.rounding(),
        &mut cs,
    );
    let m_eff = a.mass * b.mass / (a.mass + b.mass);
    let damp = dashpot(law.zeta, law.kn, m_eff, cs.len());
    let (mut f, mut ta, mut tb, mut pe) = (DVec2::ZERO, 0.0, 0.0, 0.0);
    for c in &cs {
        let rate = -(a.velocity_at(c.point) - b.velocity_at(c.point)).dot(c.normal);
        let fc = c.normal * normal_force(law.kn, damp, c.overlap, rate, law.model);
        f += fc;
        ta += cross(c.point - a.x, fc);
        tb -= cross(c.point - b.x, fc);
        pe += 0.5 * law.kn * c.overlap * c.overlap;
    }
    (f, ta, tb, pe, cs.len())
}

/// Velocity Verlet (kick, drift, kick) for two free bodies; the dashpot sees the velocities of
/// the half step, as in a leapfrog. Returns the largest number of contacts seen.
fn run_pair(a: &mut Body, b: &mut Body, law: Law, dt: f64, steps: usize) -> usize {
    let (mut f, mut ta, mut tb, _, _) = pair_forces(a, b, law);
    let mut most = 0;
    for _ in 0..steps {
        for (body, force, torque) in [(&mut *a, f, ta), (&mut *b, -f, tb)] {
            body.vel += force / body.mass * (0.5 * dt);
            body.spin += torque / body.inertia * (0.5 * dt);
            body.x += body.vel * dt;
            body.angle += body.spin * dt;
        }
        let n;
        (f, ta, tb, _, n) = pair_forces(a, b, law);
        most = most.max(n);
        for (body, force, torque) in [(&mut *a, f, ta), (&mut *b, -f, tb)] {
            body.vel += force / body.mass * (0.5 * dt);
            body.spin += torque / body.inertia * (0.5 * dt);
        }
    }
    most
}

fn square(side: f64) -> Polygon {
    let h = side / 2.0;
    Polygon::from_world(&[v(-h, -h), v(h, -h), v(h, h), v(-h, h)])
        .unwrap()
        .0
}

fn resultant(cs: &[PointContact], kn: f64, centre: DVec2) -> (DVec2, f64) {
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
        polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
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
        polygon_plane(&body.core(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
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
    polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
    let (f, t) = resultant(&cs, kn, a.x);
    assert!(f.y > 0.0 && f.x.abs() < 1e-14 && t.abs() < 1e-14, "{f} {t}");
    // Swapping the roles reverses every normal: equal and opposite resultants, and the same
    // contact points.
    let b2 = Body::new(&hex, rs, 1.0, a.x + DVec2::from_angle(0.9) * 1.8, 0.4);
    let mut ab = Vec::new();
    let mut ba = Vec::new();
    polygon_polygon(&a.core(), rs, &b2.core(), rs, &mut ab);
    polygon_polygon(&b2.core(), rs, &a.core(), rs, &mut ba);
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
        polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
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
        polygon_polygon(&ca, ra, &cb, rb, &mut cs);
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
            let pc = polygon_disc(&core, rs, c, r).unwrap();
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
    let deep = polygon_disc(&core, rs, x, r).unwrap();
    assert!(deep.overlap > r + rs);
    assert_eq!(deep.feature, PointFeature::Single);
    let (_, _, d) = core.foot(x);
    assert!(d < 0.0);
}

/// Two squares meet face to face head on (four contacts through the collision) and part.
/// Returns the restitution and the ratio of kinetic energies after and before, and `w dt`.
fn head_on(law: Law, dt_w: f64, phase: f64) -> (f64, f64, f64) {
    let (side, rs, rho, speed) = (0.01, 5e-4, 2500.0, 0.5);
    let sq = square(side);
    let mut a = Body::new(&sq, rs, rho, v(0.0, 0.0), 0.0);
    let gap = 2e-4 * (1.0 + phase);
    let mut b = Body::new(&sq, rs, rho, v(side + gap, 0.0), 0.0);
    a.vel = v(speed, 0.0);
    b.vel = v(-speed, 0.0);
    let m_eff = a.mass * b.mass / (a.mass + b.mass);
    let w = (4.0 * law.kn / m_eff).sqrt();
    let dt = dt_w / w;
    let e0 = a.kinetic() + b.kinetic();
    // Long enough to meet, touch for pi / w and part.
    let steps = ((gap / (2.0 * speed) + 3.0 * PI / w) / dt) as usize;
    let most = run_pair(&mut a, &mut b, law, dt, steps);
    assert_eq!(most, 4, "flush faces: two contacts at each corner");
    let (_, _, _, pe, n) = pair_forces(&a, &b, law);
    assert!(n == 0 && pe == 0.0, "apart at the end");
    // No torque in a symmetric collision: the squares do not turn.
    assert!(a.spin.abs() < 1e-9 && b.spin.abs() < 1e-9);
    let e = (b.vel.x - a.vel.x) / (2.0 * speed);
    (e, (a.kinetic() + b.kinetic()) / e0, dt_w)
}

/// Elastic: the energy comes back within the leapfrog's error. Velocity Verlet on a linear
/// spring conserves a shadow energy that differs from the energy by a relative `(w dt)^2 / 4`
/// inside the contact; what is left after it comes from where the kink of the force at zero
/// overlap falls within a step, and is `O((w dt)^2)` too. Asserted: below `(w dt)^2 / 2` over
/// eight phases of the onset (measured 2.1e-3 at `w dt = 0.1`), and at least 2.5 times smaller
/// at half the step (second order gives 4).
#[test]
fn elastic_head_on_squares_keep_their_energy() {
    let law = Law {
        kn: 1e6,
        zeta: 0.0,
        model: NormalModel::Clamped,
    };
    let worst = |dt_w: f64| {
        (0..8)
            .map(|k| {
                let (e, ratio, _) = head_on(law, dt_w, k as f64 / 8.0);
                assert!(
                    (e * e - ratio).abs() < 1e-12,
                    "restitution and energy agree"
                );
                (ratio - 1.0).abs()
            })
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (worst(0.1), worst(0.05));
    println!("elastic: |dE/E| {coarse:.3e} at w dt 0.1, {fine:.3e} at 0.05");
    assert!(coarse < 0.1 * 0.1 / 2.0, "{coarse}");
    assert!(fine < coarse / 2.5, "second order: {coarse} then {fine}");
}

/// With a dashpot set from restitution e (split over the four contacts), the squares part at
/// e. With tension allowed, e = exp(-pi zeta / sqrt(1 - zeta^2)) of the one oscillator of
/// stiffness 4 kn; clamped, the exact clamped relation (Schwager and Poeschel 2007). The naive
/// leapfrog samples the dashpot's jump `c v0` at onset for a whole step instead of the part
/// of it in contact: a first-order error of at most about `zeta w dt` at onset and as much at
/// the end, so below `2 zeta w dt`, and halving with the step.
#[test]
fn head_on_squares_part_at_the_restitution() {
    for &e in &[0.9, 0.5, 0.2] {
        for model in [NormalModel::Tension, NormalModel::Clamped] {
            let zeta = match model {
                NormalModel::Tension => zeta_tension(e),
                NormalModel::Clamped => zeta_clamped(e).unwrap(),
            };
            if model == NormalModel::Clamped {
                assert!((restitution_clamped(zeta) - e).abs() < 1e-12);
            }
            let law = Law {
                kn: 1e6,
                zeta,
                model,
            };
            let worst = |dt_w: f64| {
                let e_max = (0..12)
                    .map(|k| (head_on(law, dt_w, k as f64 / 12.0).0 - e).abs())
                    .fold(0.0, f64::max);
                assert!(e_max < 2.0 * zeta * dt_w, "{e_max} at w dt {dt_w}");
                e_max
            };
            // The worst phase of twelve is not the worst of all, so the error is compared
            // over a factor 8 of the step, where first order means 8 times smaller.
            let (coarse, fine) = (worst(0.08), worst(0.01));
            println!("e {e} {model:?}: |de| {coarse:.2e} at w dt 0.08, {fine:.2e} at 0.01");
            assert!(fine < coarse / 3.0, "first order: {coarse} then {fine}");
        }
    }
}

/// A square resting on a floor on two corner springs under gravity, set rocking: stable at the
/// step of [`critical_step`], stable just under the exact limit `2 / w_max` of its stiffest
/// mode (rocking, `w^2 = 2 kn l^2 / I`, `l` the corner springs' lever), and unstable just over
/// it, which shows the estimate is safe and by how much (the doc's `sqrt(8/3)` for a square).
#[test]
fn critical_step_of_a_square_on_a_floor() {
    let (side, rs, rho, kn, g) = (0.01, 5e-4, 2500.0, 1e6, 9.81);
    let sq = square(side);
    let start = |dt: f64| {
        let mut body = Body::new(&sq, rs, rho, DVec2::ZERO, 2e-6);
        let sag = body.mass * g / (2.0 * kn);
        body.x = v(0.0, side / 2.0 - sag);
        let law_e = |b: &Body| {
            let mut cs = Vec::new();
            polygon_plane(&b.core(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
            let (f, t) = resultant(&cs, kn, b.x);
            let pe: f64 = cs.iter().map(|c| 0.5 * kn * c.overlap * c.overlap).sum();
            (f - v(0.0, b.mass * g), t, pe + b.mass * g * b.x.y)
        };
        let (mut f, mut t, e0) = law_e(&body);
        let mut most = 0.0f64;
        for _ in 0..4000 {
            body.vel += f / body.mass * (0.5 * dt);
            body.spin += t / body.inertia * (0.5 * dt);
            body.x += body.vel * dt;
            body.angle += body.spin * dt;
            let pe;
            (f, t, pe) = law_e(&body);
            body.vel += f / body.mass * (0.5 * dt);
            body.spin += t / body.inertia * (0.5 * dt);
            most = most.max((body.kinetic() + pe - e0).abs());
        }
        most
    };
    let body = Body::new(&sq, rs, rho, DVec2::ZERO, 0.0);
    let l = side / 2.0 - rs;
    let w_rock = (2.0 * kn * l * l / body.inertia).sqrt();
    let w_up = (2.0 * kn / body.mass).sqrt();
    let exact = 2.0 / w_rock.max(w_up);
    let safe = critical_step(
        kn,
        0.0,
        inverse_mass_at(body.mass, body.inertia, body.radius),
        2,
    );
    println!("critical step: estimate {safe:.3e} s, exact {exact:.3e} s");
    assert!(safe < exact && safe > exact / 2.0);
    let (calm, under, over) = (start(safe), start(0.97 * exact), start(1.03 * exact));
    // The rocking energy at the start, for scale.
    let e_rock = 0.5 * 2.0 * kn * (l * 2e-6).powi(2);
    println!("energy drift: {calm:.2e} {under:.2e} {over:.2e} J (rocking {e_rock:.2e} J)");
    assert!(
        calm < e_rock && under < 50.0 * e_rock,
        "stable: {calm} {under}"
    );
    assert!(over > 1e6 * e_rock, "unstable: {over}");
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
    polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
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
            &body.core(),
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
        if cs
            .first()
            .is_some_and(|c| c.on != crate::sim::geometry::Feature::Interior)
        {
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

/// An oblique elastic collision of a hexagon and an irregular pentagon, off centre and both
/// spinning, so that contacts come and go (vertex against face, vertex against vertex) and the
/// normal forces torque both bodies. The energy at the end is the energy at the start to the
/// leapfrog's `O((w dt)^2)`, with `w` the stiffest mode's bound of [`critical_step`]: below
/// `(w dt)^2` (measured 1.1e-4 at `w dt = 0.1`), and more than 20 times smaller at an eighth of
/// the step (measured: 1.1e-4 at 0.1 down to 8e-8 at 0.0026, the square of the step). A contact force
/// that were not the gradient of a potential (a torque from a wrong contact point, a normal
/// that jumps) would leave an error that does not shrink with the step.
#[test]
fn oblique_spinning_collision_keeps_its_energy() {
    let hex = Polygon::regular(6, 0.006).unwrap();
    let (pent, _) = Polygon::from_world(&[
        v(0.0, 0.0),
        v(0.007, -0.001),
        v(0.009, 0.004),
        v(0.004, 0.008),
        v(-0.002, 0.005),
    ])
    .unwrap();
    let (rs, rho, kn) = (3e-4, 2500.0, 1e6);
    let law = Law {
        kn,
        zeta: 0.0,
        model: NormalModel::Clamped,
    };
    let make = || {
        let mut a = Body::new(&hex, rs, rho, v(0.0, 0.0), 0.2);
        let mut b = Body::new(&pent, rs, rho, v(0.0125, 0.003), -0.4);
        (a.vel, a.spin) = (v(0.4, 0.05), 30.0);
        (b.vel, b.spin) = (v(-0.3, 0.0), -20.0);
        (a, b)
    };
    let (a, b) = make();
    let inv =
        inverse_mass_at(a.mass, a.inertia, a.radius) + inverse_mass_at(b.mass, b.inertia, b.radius);
    let w = (2.0 * kn * inv).sqrt();
    let energy = |a: &Body, b: &Body| a.kinetic() + b.kinetic() + pair_forces(a, b, law).3;
    let e0 = energy(&a, &b);
    let run = |dt_w: f64| {
        let (mut a, mut b) = make();
        let dt = dt_w / w;
        let most = run_pair(&mut a, &mut b, law, dt, (6e-3 / dt) as usize);
        assert!(most >= 1, "they met");
        assert_eq!(pair_forces(&a, &b, law).4, 0, "and parted");
        assert!(
            (a.spin - 30.0).abs() > 1.0,
            "the contact torqued the hexagon: {}",
            a.spin
        );
        ((energy(&a, &b) - e0) / e0).abs()
    };
    // Where a contact's onset falls within a step makes the error vary by a factor of a few
    // from one step to the next: the worst of three neighbouring steps is compared, over a
    // factor 8 of the step, where second order means 64 times smaller and first order 8.
    let worst = |dt_w: f64| {
        [1.0, 0.9, 0.8]
            .map(|f| run(f * dt_w))
            .into_iter()
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (worst(0.1), worst(0.0125));
    println!("oblique: |dE/E| {coarse:.2e} at w dt 0.1, {fine:.2e} at 0.0125");
    assert!(coarse < 0.1 * 0.1, "{coarse}");
    assert!(fine < coarse / 20.0, "second order: {coarse} then {fine}");
}

/// A square dropped tilted onto a floor (restitution 0.5, no friction) comes to rest flat on
/// its face, held at both corners with the static overlap `m g / (2 kn)` each: a face carries
/// its load at two points, so the square does not rock from corner to corner.
#[test]
fn tilted_square_dropped_on_a_floor_settles_flat() {
    let (side, rs, rho, kn, g) = (0.01, 5e-4, 2500.0, 1e6, 9.81);
    let zeta = zeta_clamped(0.5).unwrap();
    let sq = square(side);
    let mut body = Body::new(&sq, rs, rho, v(0.0, side / 2.0 + 1e-3), 0.05);
    let inv = inverse_mass_at(body.mass, body.inertia, body.radius);
    let dt = 0.1 * critical_step(kn, zeta, inv, 2);
    let forces = |b: &Body| {
        let mut cs = Vec::new();
        polygon_plane(&b.core(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
        let damp = dashpot(zeta, kn, b.mass, cs.len());
        let (mut f, mut t) = (v(0.0, -b.mass * g), 0.0);
        for c in &cs {
            let rate = -b.velocity_at(c.point).dot(c.normal);
            let fc = c.normal * normal_force(kn, damp, c.overlap, rate, NormalModel::Clamped);
            f += fc;
            t += cross(c.point - b.x, fc);
        }
        (f, t, cs)
    };
    let (mut f, mut t, _) = forces(&body);
    let steps = (0.3 / dt) as usize;
    for _ in 0..steps {
        body.vel += f / body.mass * (0.5 * dt);
        body.spin += t / body.inertia * (0.5 * dt);
        body.x += body.vel * dt;
        body.angle += body.spin * dt;
        (f, t, _) = forces(&body);
        body.vel += f / body.mass * (0.5 * dt);
        body.spin += t / body.inertia * (0.5 * dt);
    }
    let (_, _, cs) = forces(&body);
    let sag = body.mass * g / (2.0 * kn);
    // The nearest multiple of a quarter turn: the square may land on another face.
    let flat = body.angle - (body.angle / (PI / 2.0)).round() * PI / 2.0;
    println!(
        "settled: angle {flat:.2e} rad, {} contacts, overlaps {:?}",
        cs.len(),
        cs.iter().map(|c| c.overlap).collect::<Vec<_>>()
    );
    assert_eq!(cs.len(), 2, "on both corners of a face");
    assert!(flat.abs() < 1e-6, "flat: {flat}");
    for c in &cs {
        assert!(
            (c.overlap - sag).abs() < 1e-3 * sag,
            "{} against {sag}",
            c.overlap
        );
    }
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
        polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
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
        polygon_polygon(&a.core(), rs, &b.core(), rs, &mut cs);
        let springs = resultant(&cs, kn, a.x).0.length() / (kn * delta);
        if let Some(p) = prev {
            assert!((springs - p).abs() <= 4.0 * (1.0 + delta / d) * dx / delta * 1.001);
        }
        prev = Some(springs);
    }
}
