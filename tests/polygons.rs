//! Polygon particles in the world's step, against closed forms (docs/polygons.md): sliding
//! and resting on an incline, toppling, the head-on restitution, an elastic gas, a disc on a
//! face against a disc on a segment, a stack of squares, and determinism of a mixed scene.
//!
//! The scenes are built in code. An incline is a floor with gravity turned by the incline's
//! angle `t`: `g (sin t, -cos t)`, exactly the incline in the frame of its surface.

use glam::DVec2;
use sand::sim::integrate::polygons::critical_step;
use sand::sim::integrate::timestep::critical_step as disc_critical_step;
use sand::sim::polygon::Polygon;
use sand::sim::{
    DiscInit, Discs, Material, NormalModel, PairTable, PolygonInit, Polygons, Settings, Shape,
    Wall, World, WorldBuilder,
};

const G: f64 = 9.81;
const KN: f64 = 1e6;
const RHO: f64 = 2500.0;
/// Side of the squares (m) and their rounding radius (m).
const SIDE: f64 = 0.01;
const RS: f64 = 2.5e-4;

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn material(friction: f64, restitution: f64) -> Material {
    Material {
        name: "m".into(),
        density: RHO,
        kn: KN,
        kt: 0.5 * KN,
        friction,
        restitution,
        rolling_friction: 0.0,
    }
}

/// A `b` x `h` rectangle about its centroid.
fn rectangle(b: f64, h: f64) -> Polygon {
    let (x, y) = (0.5 * b, 0.5 * h);
    Polygon::from_world(&[v(-x, -y), v(x, -y), v(x, y), v(-x, y)])
        .unwrap()
        .0
}

fn polygon(shape: Polygon, pos: DVec2) -> PolygonInit {
    PolygonInit {
        shape,
        rounding: RS,
        pos,
        angle: 0.0,
        vel: DVec2::ZERO,
        omega: 0.0,
        density: RHO,
        material: 0,
        fixed: false,
        layer: 0,
    }
}

/// A world of one material, with gravity `gravity`, the step `fraction` of the critical one.
fn world(
    mat: Material,
    polys: Vec<PolygonInit>,
    discs: Discs,
    walls: Vec<Wall>,
    gravity: DVec2,
    fraction: f64,
) -> World {
    let mats = vec![mat];
    let pairs = PairTable::new(&mats, NormalModel::Clamped).unwrap();
    let mut polygons = Polygons::default();
    for p in polys {
        polygons.push(p).unwrap();
    }
    let walls_m: Vec<u16> = walls.iter().map(|w| w.material).collect();
    let crit = critical_step(&polygons, &discs, &pairs, &walls_m)
        .min(disc_critical_step(&discs, &pairs, &walls_m));
    let settings = Settings {
        gravity,
        dt: fraction * crit,
        skin: 1e-4,
        ..Settings::default()
    };
    WorldBuilder::new(discs, mats, pairs, settings)
        .polygons(polygons)
        .walls(walls)
        .build()
        .unwrap()
}

fn floor() -> Wall {
    Wall::fixed(
        Shape::Segment {
            a: v(-1.0, 0.0),
            b: v(1.0, 0.0),
        },
        0,
    )
}

/// The gravity of an incline of angle `t` in its own frame.
fn incline(t: f64) -> DVec2 {
    v(G * t.sin(), -G * t.cos())
}

/// A square resting on the floor with its static overlap under the normal part of gravity
/// `g_n` (two contacts, `m g_n / (2 kn)` each).
fn resting_square(g_n: f64) -> PolygonInit {
    let m = RHO * SIDE * SIDE;
    polygon(
        rectangle(SIDE, SIDE),
        v(0.0, 0.5 * SIDE - m * g_n / (2.0 * KN)),
    )
}

/// Sliding down an incline: `a = g (sin t - mu cos t)`. Once sliding, both contacts sit on
/// Coulomb's cap `mu Fn` and the normal forces sum to `m g cos t`: the acceleration is exact
/// but for the decaying transients of the start (rocking and normal modes, damped at
/// `zeta w` ~ 500/s with e = 0.5: below 1e-6 of their start after 0.03 s). Velocity Verlet
/// integrates a constant force exactly. Tolerance 1e-6 relative. The friction at the floor
/// tilts the square forward until the two contacts' springs balance its moment: `F h / 2 =
/// 2 kn l^2 theta` with `F = mu m g cos t` and `l = SIDE / 2 - r_s` the contacts' half
/// spacing (small angles: to 1% here).
#[test]
fn square_slides_down_an_incline() {
    let (t, mu) = (30f64.to_radians(), 0.3);
    let mut w = world(
        material(mu, 0.5),
        vec![resting_square(G * t.cos())],
        Discs::default(),
        vec![floor()],
        incline(t),
        0.05,
    );
    let dt = w.settings().dt;
    let steps = |s: f64| (s / dt).round() as u64;
    w.advance(steps(0.03)).unwrap();
    let (t1, v1) = (w.time(), w.polygons().vel[0].x);
    w.advance(steps(0.03)).unwrap();
    let (t2, v2) = (w.time(), w.polygons().vel[0].x);
    let a = (v2 - v1) / (t2 - t1);
    let exact = G * (t.sin() - mu * t.cos());
    eprintln!("sliding: a = {a:.9} m/s^2, g (sin t - mu cos t) = {exact:.9}");
    assert!(((a - exact) / exact).abs() < 1e-6, "{a} vs {exact}");
    let m = RHO * SIDE * SIDE;
    let l = 0.5 * SIDE - RS;
    let tilt = -mu * m * G * t.cos() * 0.5 * SIDE / (2.0 * KN * l * l);
    let angle = w.polygons().angle[0];
    eprintln!("sliding: tilt {angle:.6e} rad, 2 kn l^2 theta = F h / 2 gives {tilt:.6e}");
    assert!(
        ((angle - tilt) / tilt).abs() < 1e-2,
        "slides flat but for the tilt"
    );
    assert_eq!(w.polygon_contacts().len(), 2, "on its two bottom corners");
}

/// At rest on an incline with `tan t < mu`: the tangential springs take `m g sin t` and the
/// square stays. Released with no tangential force, it moves by its springs' stretch
/// `s = m g sin t / (2 kt)` (two springs) with an overshoot to `2 s` (the tangential spring
/// has no dashpot of its own: its oscillation dies through the rocking and normal modes'),
/// and its forward tilt `theta` moves the centroid by `theta h / 2` (as in the sliding test,
/// with `F = m g sin t`); `mu = 0.8` is above `2 tan t`, so the overshoot does not slip. Bound
/// over the first 5e4 steps (while the dashpots take the start's oscillations): `2 s + theta h
/// / 2`; over the next 1e5 steps (the drift): 1e-6 of `s`, what rounding of the forces
/// (~1e-16 of them per step) and the oscillation left can add up to.
#[test]
fn square_rests_on_an_incline_below_friction() {
    let (t, mu) = (20f64.to_radians(), 0.8);
    let mut w = world(
        material(mu, 0.5),
        vec![resting_square(G * t.cos())],
        Discs::default(),
        vec![floor()],
        incline(t),
        0.05,
    );
    let m = RHO * SIDE * SIDE;
    let stretch = m * G * t.sin() / (2.0 * 0.5 * KN);
    let l = 0.5 * SIDE - RS;
    let tilt = m * G * t.sin() * 0.5 * SIDE / (2.0 * KN * l * l);
    let x0 = w.polygons().pos[0].x;
    w.advance(50_000).unwrap();
    let x1 = w.polygons().pos[0].x;
    w.advance(100_000).unwrap();
    let x2 = w.polygons().pos[0].x;
    eprintln!(
        "rest: settled by {:.3e} m (spring stretch {stretch:.3e}, tilt {:.3e} m), then {:.3e} m \
         over 1e5 steps",
        x1 - x0,
        tilt * 0.5 * SIDE,
        x2 - x1
    );
    let settle = 2.0 * stretch + tilt * 0.5 * SIDE;
    assert!((x1 - x0).abs() < settle, "settles by its springs' stretch");
    assert!((x2 - x1).abs() < 1e-6 * stretch, "then stays");
}

/// The block `b` x `h` (h = 2 b) on the floor, gravity turned by `tan t = ratio (b - 2 r_s) /
/// h` (see below).
fn block_gravity(ratio: f64) -> DVec2 {
    let (b, h) = (SIDE, 2.0 * SIDE);
    incline((ratio * (b - 2.0 * RS) / h).atan())
}

/// Runs `w` for `seconds` with the incline's ratio going linearly from `from` to `to`; the
/// largest angle of the block on the way.
fn tilt(w: &mut World, from: f64, to: f64, seconds: f64) -> f64 {
    let chunks = ((seconds / w.settings().dt) / 100.0).ceil() as usize;
    let mut most: f64 = 0.0;
    for k in 0..chunks {
        let ratio = from + (to - from) * (k as f64 + 1.0) / chunks as f64;
        w.set_gravity(block_gravity(ratio));
        w.advance(100).unwrap();
        most = most.max(w.polygons().angle[0].abs());
        // Stopped once past 45 degrees: falling on its side is another impact, deeper than
        // the rounding of this test's stiffness takes.
        if most > std::f64::consts::FRAC_PI_4 {
            break;
        }
    }
    most
}

/// A block of width `b` and height `h` on a rough incline (mu = 1, no sliding) topples at
/// `tan t = b / h`, not before. The rounded corners move the pivot in by `r_s`: the block
/// rests on the arc of its downhill corner, whose contact point lies under the core vertex,
/// so the centroid passes over it at `tan t = (b - 2 r_s) / h` (for `r_s / b` = 2.5%, 0.95
/// of `b / h`). The springs' compliance shifts the support by the overlap, `m g / kn` ~ 5e-6
/// of `b`. The incline is tilted slowly (quasi-statically: a step released at once rocks the
/// block, and near the criterion the barrier is small): settled at 0.9 of the criterion,
/// tilted to 0.97 and held, the block's angle stays below 1e-2 rad (it leans on its springs,
/// ~1e-4 rad); tilted on to 1.03, it tips past 45 degrees within a second.
#[test]
fn block_topples_at_the_width_over_height() {
    let (b, h) = (SIDE, 2.0 * SIDE);
    let m = RHO * b * h;
    let g0 = block_gravity(0.9);
    let block = polygon(rectangle(b, h), v(0.0, 0.5 * h + g0.y * m / (2.0 * KN)));
    let mut w = world(
        material(1.0, 0.5),
        vec![block],
        Discs::default(),
        vec![floor()],
        g0,
        0.1,
    );
    tilt(&mut w, 0.9, 0.9, 0.2);
    let ramp = tilt(&mut w, 0.9, 0.97, 0.3);
    let below = tilt(&mut w, 0.97, 0.97, 0.3).max(ramp);
    tilt(&mut w, 0.97, 1.03, 0.2);
    let above = tilt(&mut w, 1.03, 1.03, 1.0);
    eprintln!("toppling: largest angle {below:.3e} rad up to 0.97, {above:.3e} rad at 1.03");
    assert!(below < 1e-2, "stands below the criterion: {below}");
    assert!(
        above > std::f64::consts::FRAC_PI_4,
        "topples above it: {above}"
    );
}

/// Two squares meeting face to face head on (four contacts through the collision: flush
/// corners count twice) part at the material's restitution: the pair's `N` dashpots of
/// `2 zeta sqrt(kn m* / N)` make one oscillator of damping ratio `zeta`. The law's onset
/// treatment is second order: the error is the leapfrog's `O((w dt)^2)` inside the contact,
/// `w = sqrt(4 kn / m*)`; at `w dt` below 0.06 (a twentieth of the critical step, itself
/// below the pair's own limit) it is below 2e-3 (tests/physics_impact.rs's table for discs).
#[test]
fn head_on_squares_part_at_the_restitution() {
    for e in [0.9, 0.5, 0.2] {
        let speed = 0.1;
        let mut a = polygon(rectangle(SIDE, SIDE), v(0.0, 0.0));
        a.vel = v(speed, 0.0);
        let mut b = polygon(rectangle(SIDE, SIDE), v(SIDE + 1e-4, 0.0));
        b.vel = v(-speed, 0.0);
        let mut w = world(
            material(0.0, e),
            vec![a, b],
            Discs::default(),
            vec![],
            DVec2::ZERO,
            0.05,
        );
        let m = RHO * SIDE * SIDE;
        let wdt = (4.0 * KN / (0.5 * m)).sqrt() * w.settings().dt;
        let mut most = 0;
        let mut touched = false;
        while !(touched && w.polygon_contacts().is_empty()) {
            w.step().unwrap();
            most = most.max(w.polygon_contacts().len());
            touched |= !w.polygon_contacts().is_empty();
        }
        let p = w.polygons();
        let measured = (p.vel[1].x - p.vel[0].x) / (2.0 * speed);
        eprintln!("head on: e = {e}, measured {measured:.6} at w dt {wdt:.3}, {most} contacts");
        assert_eq!(most, 4);
        assert!((measured - e).abs() < 2e-3, "{measured} vs {e}");
        assert!(
            p.omega[0].abs() < 1e-9 && p.omega[1].abs() < 1e-9,
            "no spin"
        );
    }
}

/// A disc against a fixed polygon's face feels what it feels against a segment along that
/// face: the rounded face is the core edge moved out by `r_s`, the disc's overlap
/// `r + r_s - d(c, K)` is `r - d(c, face)`, and with the polygon fixed the dashpot's mass is
/// the disc's, as against a wall. A disc thrown obliquely at the face, with spin and
/// friction, bounces off both the same way: positions agree to the rounding of the two
/// distances (1e-16 of the size over the overlap, ~1e-11 of the path) over the run.
#[test]
fn disc_on_a_face_is_a_disc_on_a_segment() {
    let r = 2e-3;
    let mut discs = Discs::default();
    discs.push(DiscInit {
        pos: v(0.0, 0.5 * SIDE + r + 1e-5),
        vel: v(0.05, -0.1),
        omega: 20.0,
        angle: 0.0,
        radius: r,
        density: RHO,
        material: 0,
        fixed: false,
        layer: 0,
    });
    let big = 10.0 * SIDE;
    let mut block = polygon(rectangle(big, SIDE), DVec2::ZERO);
    block.fixed = true;
    let face = Wall::fixed(
        Shape::Segment {
            a: v(-0.5 * big, 0.5 * SIDE),
            b: v(0.5 * big, 0.5 * SIDE),
        },
        0,
    );
    let mat = material(0.4, 0.6);
    let mut on_polygon = world(
        mat.clone(),
        vec![block],
        discs.clone(),
        vec![],
        v(0.0, -G),
        0.05,
    );
    let mut on_segment = world(mat, vec![], discs, vec![face], v(0.0, -G), 0.05);
    assert_eq!(
        on_polygon.settings().dt.to_bits(),
        on_segment.settings().dt.to_bits()
    );
    let (mut touched, mut worst) = (0, 0.0f64);
    for _ in 0..2000 {
        on_polygon.step().unwrap();
        on_segment.step().unwrap();
        let (a, b) = (on_polygon.discs(), on_segment.discs());
        worst = worst
            .max((a.pos[0] - b.pos[0]).length() / r)
            .max((a.omega[0] - b.omega[0]).abs() / 20.0);
        touched += usize::from(!on_polygon.polygon_contacts().is_empty());
        let (fa, fb) = (a.force[0], b.force[0]);
        assert!(
            (fa - fb).length() <= 1e-9 * fb.length().max(1e-3),
            "{fa} vs {fb}"
        );
    }
    eprintln!("disc on a face: {touched} steps in contact, worst relative difference {worst:.2e}");
    assert!(touched > 10, "the disc hit the face");
    assert!(worst < 1e-9, "{worst}");
}

/// An elastic frictionless gas of polygons (hexagons and pentagons of 1 cm in a box of four
/// segments, no gravity) keeps its energy: kinetic plus the springs', read when no contact is
/// active (where the leapfrog's sampled energy and its modified energy agree), as the disc gas
/// of tests/hard_cases/elastic_gas.rs. Each collision leaves an error `O((w dt)^2)` of either
/// sign (the polygon unit tests measure 1.6e-4 per oblique spinning collision at `w dt` 0.1);
/// over some 200 collisions at `w dt` <= 0.05 a random walk stays well below the disc gas's
/// bound, 1e-3.
#[test]
fn elastic_gas_of_polygons_keeps_its_energy() {
    let mut polys = Vec::new();
    let mut k = 0u64;
    for i in 0..6 {
        for j in 0..6 {
            let sides = 5 + (i + j) % 2;
            let shape = Polygon::regular(sides, 0.005).unwrap();
            let mut p = polygon(shape, v(0.02 * i as f64 + 0.01, 0.02 * j as f64 + 0.01));
            // A deterministic spread of velocities and spins.
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = |s: u32| ((k >> s) & 0xffff) as f64 / 65535.0 - 0.5;
            p.vel = v(0.4 * u(0), 0.4 * u(16));
            p.omega = 40.0 * u(32);
            p.angle = u(48);
            polys.push(p);
        }
    }
    let l = 0.12;
    let box_ = Wall::fixed(
        Shape::Polyline {
            points: vec![v(0.0, 0.0), v(l, 0.0), v(l, l), v(0.0, l)],
            closed: true,
        },
        0,
    );
    let mut w = world(
        material(0.0, 1.0),
        polys,
        Discs::default(),
        vec![box_],
        DVec2::ZERO,
        0.05,
    );
    let energy = |w: &World| w.polygons().kinetic_energy() + w.elastic_energy();
    let e0 = energy(&w);
    let (mut worst, mut quiet, mut collisions, mut last) = (0.0f64, 0, 0, 0);
    let steps = 40_000;
    for s in 0..steps {
        let before = w.polygon_contacts().len();
        w.step().unwrap();
        let now = w.polygon_contacts().len();
        collisions += usize::from(before == 0 && now > 0);
        if now == 0 {
            worst = worst.max(((energy(&w) - e0) / e0).abs());
            quiet += 1;
            last = s;
        }
    }
    eprintln!(
        "polygon gas: worst energy error {worst:.3e} over {quiet} quiet steps (last {last}), \
         {collisions} times contacts began"
    );
    assert!(
        quiet > 100 && last > steps * 9 / 10,
        "quiet steps through the run"
    );
    assert!(collisions > 50, "the gas collides");
    assert!(worst < 1e-3, "{worst}");
}

/// A stack of five squares on a floor stands still: settled from small gaps under gravity,
/// it stays put. Symmetric about the vertical, nothing drives it sideways but rounding, so
/// after 2e4 steps each square is within 1e-9 m of its column and turned by below 1e-9 rad;
/// the dashpots take the settling's energy, and the kinetic energy left is below 1e-9 of the
/// stack's potential energy scale `m g SIDE`. Heights: the static overlaps, `5 m g / (2 kn)`
/// on the floor (two contacts) and `k m g / (4 kn)` under the `k` squares of each interface
/// above (flush faces: four contacts, each corner counted twice), to 1e-3 of them (the
/// settling's residual oscillation).
#[test]
fn stack_of_squares_stands_still() {
    let polys: Vec<PolygonInit> = (0..5)
        .map(|k| {
            polygon(
                rectangle(SIDE, SIDE),
                v(0.0, (k as f64 + 0.5) * (SIDE + 1e-6)),
            )
        })
        .collect();
    let mut w = world(
        material(0.5, 0.3),
        polys,
        Discs::default(),
        vec![floor()],
        v(0.0, -G),
        0.1,
    );
    w.advance(20_000).unwrap();
    let p = w.polygons();
    let m = RHO * SIDE * SIDE;
    for i in 0..5 {
        assert!(p.pos[i].x.abs() < 1e-9, "square {i} at x {}", p.pos[i].x);
        assert!(p.angle[i].abs() < 1e-9, "square {i} turned {}", p.angle[i]);
        let floor = 5.0 * m * G / (2.0 * KN);
        let above: f64 = (1..=i).map(|j| (5 - j) as f64 * m * G / (4.0 * KN)).sum();
        let y = (i as f64 + 0.5) * SIDE - floor - above;
        let sink = floor + above;
        assert!(
            (p.pos[i].y - y).abs() < 1e-3 * sink,
            "square {i} at y {}, static overlaps give {y}",
            p.pos[i].y
        );
    }
    let ke = p.kinetic_energy();
    eprintln!("stack: kinetic energy {ke:.3e} J after 2e4 steps");
    assert!(ke < 1e-9 * m * G * SIDE, "{ke}");
}

/// A mixed scene (discs and polygons falling into a box) gives the same bits on one thread,
/// on two and on three: the discs' pair loop is split, and so is the polygons' contact pass
/// (its lists cut into one part per thread from 512 pairs listed), whose forces are added in
/// the lists' order whatever the cut.
#[test]
fn mixed_scene_is_deterministic_across_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut discs = Discs::default();
            let mut polys = Vec::new();
            for i in 0..50 {
                for j in 0..50 {
                    let at = v(0.0053 * i as f64 + 0.003, 0.0053 * j as f64 + 0.003);
                    if (i + j) % 5 == 0 {
                        let shape = Polygon::regular(4 + (i % 3), 0.0026).unwrap();
                        let mut p = polygon(shape, at);
                        p.angle = 0.1 * j as f64;
                        polys.push(p);
                    } else {
                        discs.push(DiscInit {
                            pos: at,
                            vel: v(0.05 * (j % 5) as f64 - 0.1, 0.0),
                            omega: 0.0,
                            angle: 0.0,
                            radius: 0.0025 + 1e-5 * (i % 4) as f64,
                            density: RHO,
                            material: 0,
                            fixed: false,
                            layer: 0,
                        });
                    }
                }
            }
            let box_ = Wall::fixed(
                Shape::Polyline {
                    points: vec![v(0.0, 0.3), v(0.0, 0.0), v(0.27, 0.0), v(0.27, 0.3)],
                    closed: false,
                },
                0,
            );
            let mut w = world(
                material(0.5, 0.5),
                polys,
                discs,
                vec![box_],
                v(0.0, -G),
                0.1,
            );
            w.advance(8000).unwrap();
            let mut bits: Vec<u64> = Vec::new();
            for x in &w.discs().pos {
                bits.extend([x.x.to_bits(), x.y.to_bits()]);
            }
            let p = w.polygons();
            for i in 0..p.len() {
                bits.extend([
                    p.pos[i].x.to_bits(),
                    p.pos[i].y.to_bits(),
                    p.angle[i].to_bits(),
                ]);
            }
            for c in w.polygon_contacts() {
                bits.extend([c.normal_force.to_bits(), c.ft.to_bits()]);
            }
            for f in &p.force {
                bits.extend([f.x.to_bits(), f.y.to_bits()]);
            }
            let listed: usize = w.polygon_list().counts().iter().sum();
            (
                bits,
                w.polygon_contacts().len(),
                w.neighbours().links().len(),
                listed,
            )
        })
    };
    let (one, contacts, links, listed) = run(1);
    eprintln!("mixed: {contacts} polygon contacts, {links} disc links, {listed} polygon pairs");
    assert!(contacts > 50, "polygons in contact");
    assert!(
        links > 1024,
        "enough disc pairs for the pair loop to split on two threads"
    );
    assert!(
        listed >= 512,
        "enough polygon pairs for the polygons' pass to split"
    );
    for threads in [2, 3] {
        let (more, ..) = run(threads);
        assert!(one == more, "same bits on one and {threads} threads");
    }
}

mod scene_file {
    use sand::scene::{Scene, SceneError, build, state};
    use serde_json::{Value, json};

    fn base(extra: Value) -> Value {
        let mut v = json!({
            "version": 1,
            "materials": {"rock": {"density": 2500.0, "kn": 1e6, "kt": 5e5, "friction": 0.5,
                                    "restitution": 0.5}},
            "walls": [{"type": "polyline", "material": "rock",
                       "points": [[-0.1, 0.2], [-0.1, 0.0], [0.1, 0.0], [0.1, 0.2]]}]
        });
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        v
    }

    fn scene(v: Value) -> Scene {
        serde_json::from_value(v).unwrap()
    }

    fn refusal(polygons: Value) -> String {
        match build(&scene(base(json!({"polygons": polygons})))) {
            Err(SceneError::Invalid { at, message }) => format!("{at}: {message}"),
            Err(e) => panic!("another error: {e}"),
            Ok(_) => panic!("built"),
        }
    }

    fn one(vertices: Value) -> Value {
        json!([{"vertices": [[0.0, 0.01], [0.01, 0.01], [0.01, 0.02], [0.0, 0.02]],
                "material": "rock"},
               {"vertices": vertices, "material": "rock"}])
    }

    /// Each bad polygon gets an error naming the element and the reason.
    #[test]
    fn bad_polygons_are_refused_naming_the_element() {
        let cases = [
            (json!([[0.0, 0.05], [0.01, 0.05]]), "at least 3 vertices"),
            (
                json!([[0.0, 0.05], [0.0, 0.06], [0.01, 0.06], [0.01, 0.05]]),
                "clockwise",
            ),
            (
                json!([
                    [0.0, 0.05],
                    [0.01, 0.05],
                    [0.005, 0.052],
                    [0.01, 0.06],
                    [0.0, 0.06]
                ]),
                "convex",
            ),
            (
                json!([[0.0, 0.05], [0.01, 0.05], [0.02, 0.05]]),
                "degenerate",
            ),
            (
                json!([[0.0, 0.05], [0.01, 0.06], [0.01, 0.05], [0.0, 0.06]]),
                "intersects itself",
            ),
        ];
        for (vertices, reason) in cases {
            let m = refusal(one(vertices));
            eprintln!("{m}");
            assert!(m.starts_with("polygons[1].vertices"), "{m}");
            assert!(m.contains(reason), "{m}: expected {reason}");
        }
        // Two polygons overlapping at the start: both named.
        let m = refusal(one(json!([
            [0.005, 0.015],
            [0.015, 0.015],
            [0.015, 0.025],
            [0.005, 0.025]
        ])));
        eprintln!("{m}");
        assert!(
            m.starts_with("polygons[0]") && m.contains("polygons[1]"),
            "{m}"
        );
        assert!(m.contains("overlaps"), "{m}");
        // An unknown material, a rounding too large.
        let m = refusal(
            json!([{"vertices": [[0.0, 0.01], [0.01, 0.01], [0.0, 0.02]],
                               "material": "mud"}]),
        );
        assert!(m.starts_with("polygons[0].material"), "{m}");
        let m = refusal(
            json!([{"vertices": [[0.0, 0.01], [0.01, 0.01], [0.0, 0.02]],
                               "material": "rock", "rounding": 0.01}]),
        );
        assert!(m.starts_with("polygons[0].rounding"), "{m}");
    }

    /// A mixed scene: random polygons on a dense lattice over a Voronoi fill, discs beside.
    fn mixed() -> Scene {
        scene(base(json!({
            "discs": [{"pos": [-0.02, 0.0523], "radius": 0.004, "material": "rock"},
                      {"pos": [0.0, 0.0523], "radius": 0.004, "material": "rock"}],
            "polygon_generators": [{"kind": "dense", "n": 8, "m": 4, "origin": [-0.08, 0.07],
                                    "size": [0.008, 0.012], "sides": [4, 7],
                                    "elongation": [1.0, 1.6], "density": [2000.0, 3000.0],
                                    "material": "rock", "seed": 3}],
            "voronoi_fills": [{"rect": [[-0.09, 0.0005], [0.03, 0.0485]], "cells": 30,
                               "gap": 0.001, "relax": 2, "seed": 5, "material": "rock"}]
        })))
    }

    /// The generators make what they say: 32 polygons on the lattice with sides and sizes in
    /// range, 30 Voronoi fragments (none dropped at this gap).
    #[test]
    fn generators_make_polygons_in_range() {
        let w = build(&mixed()).unwrap();
        let p = w.polygons();
        assert_eq!(p.len(), 32 + 30);
        for i in 0..32 {
            let n = p.shape[i].vertices().len();
            assert!((4..=7).contains(&n), "{n} sides");
            // Bounding diameter in the size range: the lattice disc's diameter.
            let d = 2.0 * p.radius(i);
            assert!((0.008 - 1e-12..=0.012 + 1e-12).contains(&d), "{d}");
            assert!((2000.0..3000.0).contains(&p.density[i]));
        }
        let fill: f64 = (32..62).map(|i| p.shape[i].area()).sum();
        let rect = 0.12 * 0.048;
        eprintln!(
            "voronoi: fragments cover {:.3} of the rectangle",
            fill / rect
        );
        assert!(fill < rect && fill > 0.8 * rect, "{fill} of {rect}");
    }

    /// A saved state with polygon contacts (polygon-polygon, polygon-disc, polygon-wall)
    /// reopens and continues to the bit.
    #[test]
    fn saved_state_with_polygon_contacts_reopens_to_the_bit() {
        let original = mixed();
        let mut w = build(&original).unwrap();
        use sand::sim::detect::polygons::PolygonPair as K;
        let all = |w: &sand::sim::World| {
            [K::Polygon, K::Disc, K::Wall]
                .iter()
                .all(|k| w.polygon_contacts().iter().any(|c| c.pair == *k))
        };
        // Saved at the first moment with contacts of all three kinds.
        let mut steps = 0;
        while !all(&w) && steps < 40_000 {
            w.advance(100).unwrap();
            steps += 100;
        }
        assert!(
            all(&w),
            "polygon-polygon, polygon-disc and polygon-wall contacts"
        );
        eprintln!(
            "saved after {steps} steps: {} polygon contacts",
            w.polygon_contacts().len()
        );
        let saved = state::capture(&original, &w);
        let text = saved.to_json();
        let mut reopened = build(&Scene::from_json(&text).unwrap()).unwrap();
        w.advance(2000).unwrap();
        reopened.advance(2000).unwrap();
        let bits = |w: &sand::sim::World| {
            let p = w.polygons();
            let mut b = Vec::new();
            for i in 0..p.len() {
                b.extend([p.pos[i].x, p.pos[i].y, p.angle[i], p.vel[i].x, p.omega[i]]);
            }
            for x in &w.discs().pos {
                b.extend([x.x, x.y]);
            }
            b.extend(w.wall_force().iter().flat_map(|f| [f.x, f.y]));
            b.into_iter().map(f64::to_bits).collect::<Vec<_>>()
        };
        assert!(bits(&w) == bits(&reopened), "same bits after reopening");
        assert_eq!(w.polygon_contacts(), reopened.polygon_contacts());
    }
}

/// The VTK frame of the polygons: one polygon cell (type 7) per polygon, its outline's
/// vertices in order, with the cell data.
#[test]
fn polygons_export_as_vtk_polygon_cells() {
    let tri = Polygon::from_world(&[v(0.0, 0.0), v(0.01, 0.0), v(0.0, 0.01)])
        .unwrap()
        .0;
    let w = world(
        material(0.5, 0.5),
        vec![
            polygon(rectangle(SIDE, SIDE), v(0.0, 0.1)),
            polygon(tri, v(0.05, 0.1)),
        ],
        Discs::default(),
        vec![floor()],
        v(0.0, -G),
        0.1,
    );
    let text = sand::io::vtk::polygons_vtu(&w);
    assert!(
        text.contains("NumberOfPoints=\"7\" NumberOfCells=\"2\""),
        "{text}"
    );
    let between = |name: &str| {
        let start = text.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &text[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(between("offsets"), ["4", "7"]);
    assert_eq!(between("types"), ["7", "7"]);
    assert_eq!(between("rounding").len(), 2);
    // The square's first vertex, as given (lower left) about its centroid at (0, 0.1).
    let pts = between("Points");
    let (x, y): (f64, f64) = (pts[0].parse().unwrap(), pts[1].parse().unwrap());
    assert!(
        (x + 0.005).abs() < 1e-15 && (y - 0.095).abs() < 1e-15,
        "{x} {y}"
    );
}

/// `sand.polygon{...}` adds a polygon to the script's scene, refused with the scene's own
/// reason under the Lua name; the scene then builds a world with it.
#[test]
fn lua_polygon_adds_a_polygon() {
    use sand::script::{Limits, ScriptHost};
    let mut h = ScriptHost::new(sand::scene::Scene::empty(), Limits::default()).unwrap();
    h.run_chunk(
        "materials",
        r#"sand.material{name="rock", density=2500, kn=1e6, kt=5e5, friction=0.5, restitution=0.5}"#,
    )
    .unwrap();
    h.run_chunk(
        "ok",
        r#"assert(sand.polygon{vertices={{0, 0.01}, {0.01, 0.01}, {0.005, 0.02}}, material="rock", omega=3} == 1)"#,
    )
    .unwrap();
    let e = h
        .run_chunk(
            "bad",
            r#"sand.polygon{vertices={{0, 0.05}, {0, 0.06}, {0.01, 0.06}}, material="rock"}"#,
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("sand.polygon") && e.contains("clockwise"), "{e}");
    let scene = h.scene();
    assert_eq!(scene.polygons.len(), 1);
    let w = sand::scene::build(&scene).unwrap();
    assert_eq!(w.polygons().len(), 1);
    assert_eq!(w.polygons().omega[0], 3.0);
}

/// The example of angular debris on the spline bed (`assets/scenes/polygons/debris_spline.json`:
/// the discs' debris scene with random polygons of 4 to 8 sides instead) builds and runs.
#[test]
fn example_of_angular_debris_runs() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenes/polygons/debris_spline.json");
    let mut w = sand::scene::build(&sand::scene::Scene::load(&path).unwrap()).unwrap();
    assert_eq!(w.polygons().len(), 576);
    assert!(w.discs().is_empty());
    w.advance(3000).unwrap();
    assert!(w.polygons().kinetic_energy() > 0.0);
}
