//! Small velocity-Verlet runs of rigid polygons under the contact law (a loop of this file's
//! own, not the world's step): energy, restitution, the critical step, settling.

use super::law::{critical_step, dashpot, inverse_mass_at, normal_force};
use super::narrow::{polygon_plane, polygon_polygon};
use super::shape::{Polygon, cross};
use super::tests::{Body, resultant, square, v};
use super::uses::{NormalModel, restitution_clamped, zeta_clamped, zeta_tension};
use glam::DVec2;
use std::f64::consts::PI;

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
        a.core().view(),
        a.shape.rounding(),
        b.core().view(),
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
            polygon_plane(b.core().view(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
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
        polygon_plane(b.core().view(), rs, DVec2::ZERO, DVec2::Y, &mut cs);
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
