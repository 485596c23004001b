//! Hard cases with polygons (issue 18; docs/hard-cases.md, "Polygons"): stiff and light, a fast
//! impact on a thin wall, corners (a V-groove, a polyline vertex, a spline joint), a settled
//! pile, a wide size ratio and moving walls (a gate, a piston). The polygons are rounded polygons (docs/polygons.md): `kn delta` per contact point,
//! the dashpot of a pair's `N` points `2 zeta sqrt(kn m* / N)`.

use super::moving_walls::{piston_at, press_and_hold};
use super::{diverged, load, refused_above_critical, try_world, world};
use crate::common::rel;
use sand::scene::SceneError;
use sand::sim::detect::polygons::{PolygonKey, PolygonPair};
use sand::sim::detect::{Candidates, DetectInput, HGrid, Nbs, brute_force};
use sand::sim::polygon::narrow::polygon_polygon;
use sand::sim::polygon::walls::polygon_walls;
use sand::sim::{DVec2, Damping, World};
use serde_json::json;

/// Weight of the moving polygons (N).
fn weight(w: &World) -> f64 {
    let p = w.polygons();
    (0..p.len())
        .filter(|&i| !p.is_fixed(i))
        .map(|i| p.mass[i])
        .sum::<f64>()
        * w.settings().gravity.length()
}

/// Kinetic plus contact-spring plus gravitational energy (J), the last from `y = 0`.
fn energy(w: &World) -> f64 {
    let p = w.polygons();
    let potential: f64 = (0..p.len())
        .filter(|&i| !p.is_fixed(i))
        .map(|i| -p.mass[i] * w.settings().gravity.dot(p.pos[i]))
        .sum();
    p.kinetic_energy() + w.elastic_energy() + potential
}

/// Runs `w` for `steps` steps, returns the largest energy gain over the start (J), calling
/// `each` after every step.
fn run_watching(w: &mut World, steps: u64, mut each: impl FnMut(&World)) -> f64 {
    let e0 = energy(w);
    let mut gain: f64 = 0.0;
    for _ in 0..steps {
        w.step().unwrap();
        gain = gain.max(energy(w) - e0);
        each(w);
    }
    gain
}

/// The polygon's contacts with walls.
fn wall_contacts(w: &World) -> impl Iterator<Item = &sand::sim::detect::polygons::PolygonContact> {
    w.polygon_contacts()
        .iter()
        .filter(|c| c.pair == PolygonPair::Wall)
}

/// Steps of `seconds` on `w`'s step.
fn steps_of(w: &World, seconds: f64) -> u64 {
    (seconds / w.settings().dt).ceil() as u64
}

// A gain of 1e-9 m g s (s the polygon's size) is rounding: a spurious corner force doing work
// would give the order of the contact's elastic energy, (m g)^2 / kn ~ 1e-5 m g s here.
const SPURIOUS: f64 = 1e-9;

#[test]
fn polygons_stiff_and_light_run_stable_on_the_automatic_step() {
    let v = load("polygons_stiff_light");
    let mut w = world(&v);
    let wt = weight(&w);
    let p = w.polygons();
    let light = (0..p.len())
        .map(|i| p.mass[i])
        .fold(f64::INFINITY, f64::min);
    let size = 2.0 * p.max_radius();
    // The lightest polygon's face on the floor (two springs): its period.
    let period = std::f64::consts::TAU * (light / (2.0 * 1e9)).sqrt();
    let steps = (600.0 * period / w.settings().dt) as u64;
    let gain = run_watching(&mut w, steps, |_| {});
    let reaction = -w.wall_force()[0].y;
    eprintln!(
        "polygons_stiff_light: {} polygons, dt {:.3e} s, {steps} steps (600 periods), energy \
         gain {:.3e} of W s, floor reaction / weight - 1 = {:.3e}",
        w.polygons().len(),
        w.settings().dt,
        gain / (wt * size),
        reaction / wt - 1.0
    );
    // The dashpots only remove energy: any gain is the integrator's. 1e-6 of W s is far above
    // rounding and far below an instability (which doubles the energy within a few steps).
    assert!(gain < 1e-6 * wt * size, "energy gained: {gain:e} J");
    // A pyramid of squares (26 bricks of 0.2 mm, offset by half a side) placed touching: at
    // rest the floor carries the weight (the only wall); 1e-6 is the residual of a pile damped
    // over hundreds of periods.
    assert!(
        rel(reaction, wt) < 1e-6,
        "reaction {reaction} vs weight {wt}"
    );
}

#[test]
fn polygons_stiff_and_light_step_above_critical_is_refused() {
    let (mut w, critical) = refused_above_critical(&load("polygons_stiff_light"));
    // And it runs: the estimate is an upper bound of the pile's highest frequency
    // (docs/polygons.md, `critical_step`), so 0.99 of it is stable.
    w.advance(20_000)
        .expect("stable at 0.99 of the critical step");
    eprintln!("polygons_stiff_light: critical step {critical:.4e} s; 0.99 of it ran 20,000 steps");
}

/// Largest x of the polygon's core vertices (m): the core reaching the wall is a tunnel.
fn core_front(w: &World) -> f64 {
    let mut vs = Vec::new();
    w.polygons().world_vertices(0, &mut vs);
    let rs = w.polygons().rounding(0);
    vs.iter().map(|v| v.x).fold(f64::NEG_INFINITY, f64::max) - rs
}

#[test]
fn polygon_fast_impact_on_a_thin_wall_never_tunnels() {
    let v = load("polygons_fast_impact");
    let mut w = world(&v);
    let (speed, e, kn) = (100.0, 0.8, 1e10);
    let m = w.polygons().mass[0];
    let rs = w.polygons().rounding(0);
    let (mut in_contact, mut deepest, mut most) = (0, 0.0f64, 0);
    for _ in 0..4000 {
        w.step().unwrap();
        // The face's surface is `rs` beyond the core: the core never reaches the wall.
        assert!(
            core_front(&w) < 0.0,
            "the core reached the wall at step {}",
            w.steps()
        );
        let n = wall_contacts(&w).count();
        most = most.max(n);
        in_contact += usize::from(n > 0);
        for c in wall_contacts(&w) {
            deepest = deepest.max(c.overlap);
        }
    }
    let rebound = -w.polygons().vel[0].x / speed;
    // Face on: two springs in parallel, the undamped overlap `v sqrt(m / (2 kn))` bounds it.
    let bound = speed * (m / (2.0 * kn)).sqrt();
    eprintln!(
        "polygons_fast_impact: dt {:.3e} s ({:.4} of the rounding per step), {in_contact} steps \
         in contact, {most} contact points, deepest overlap {:.4} of the rounding (bound {:.4}), \
         restitution {rebound:.5}, spin {:.2e} rad/s",
        w.settings().dt,
        speed * w.settings().dt / rs,
        deepest / rs,
        bound / rs,
        w.polygons().omega[0]
    );
    assert_eq!(most, 2, "a face meets the wall at its two ends");
    assert!(deepest < bound, "overlap {deepest} beyond {bound}");
    // The contact lasts pi sqrt(m / (2 kn)) / dt steps; it must be seen at each of them.
    assert!(in_contact >= 10, "contact seen in {in_contact} steps only");
    // Face on, both points start and end together (N = 2 throughout), so the dashpot rule gives
    // the material's restitution; the onset-aware law leaves ~5e-4 on discs (README), 2e-3 as
    // for the disc's case.
    assert!(rel(rebound, e) < 2e-3, "restitution {rebound}");
    // Head on and symmetric: no torque.
    assert!(w.polygons().omega[0].abs() < 1e-9, "spun by a face impact");
}

#[test]
fn polygon_fast_impact_on_a_soft_wall_stops_naming_the_polygon() {
    // kn 1e6: stopping would need an overlap of v sqrt(m / (2 kn)) = 0.07 m, 35 roundings. The
    // run must stop on `max_overlap` (half the rounding) naming the polygon, with the core still
    // short of the wall.
    let mut v = load("polygons_fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    v["settings"]["dt"] = json!(2e-6);
    let mut w = world(&v);
    let d = diverged((0..10_000).try_for_each(|_| w.step()));
    eprintln!("polygons_fast_impact (soft): {d}");
    assert_eq!(d.polygon, Some(0), "{d}");
    assert!(d.to_string().contains("polygon 0:"), "{d}");
    assert!(d.reason.contains("overlap"), "{}", d.reason);
    assert!(core_front(&w) < 0.0, "the core crossed before the stop");
    assert!(w.polygons().pos[0].x < 0.0, "the centroid crossed");
}

#[test]
fn polygon_fast_impact_with_too_long_a_step_is_refused_before_the_run() {
    // dt 3e-4 s (below the critical step with kn 1e6, 3.3e-4 s): 100 m/s moves the polygon
    // 0.03 m per step, 15 roundings, 30 times the bound of half a rounding. The run-time check
    // would see it only after the step's drift had taken the polygon a whole step on (its
    // centroid onto the wall's line); the scene is refused before the run instead, as discs are
    // (`check_step_motion`), naming the polygon's velocity and the step to use.
    let mut v = load("polygons_fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    v["settings"]["dt"] = json!(3e-4);
    let Err(SceneError::Invalid { at, message }) = try_world(&v) else {
        panic!("a polygon 15 roundings a step is refused before the run");
    };
    eprintln!("polygons_fast_impact (long step): {at}: {message}");
    assert_eq!(at, "polygons[0].vel");
    // The bound: 0.5 of the 2 mm rounding in a step at 100 m/s.
    assert!(message.contains("at most 1.0000e-5 s"), "{message}");
}

#[test]
fn frictionless_square_in_a_90_degree_v_groove() {
    let mut w = world(&load("polygons_v_groove"));
    let (s, wt) = (0.02, weight(&w));
    let settle = steps_of(&w, 0.5);
    let steps = steps_of(&w, 1.0);
    let gain = run_watching(&mut w, steps, |w| {
        if w.steps() > settle {
            assert_eq!(wall_contacts(w).count(), 4, "t = {}", w.time());
        }
    });
    // Per flank (the polyline's two segments): the face's two points.
    let flank = |k: u32| -> f64 {
        wall_contacts(&w)
            .filter(|c| c.b == k)
            .map(|c| c.normal_force)
            .sum()
    };
    let (left, right) = (flank(0), flank(1));
    let exact = wt / (2.0 * 45f64.to_radians().sin());
    let p = w.polygons();
    let net: DVec2 =
        wall_contacts(&w).map(|c| c.force()).sum::<DVec2>() + w.settings().gravity * p.mass[0];
    // The body frame is the outline as given (turned 45 degrees in the world): angle 0.
    let turned = p.angle[0];
    eprintln!(
        "polygons_v_groove: flank forces {left:.6} {right:.6} N (closed form {exact:.6}), net \
         {:.2e} N, x {:.1e} m, turned {turned:.1e} rad, gain {:.1e} m g s",
        net.length(),
        p.pos[0].x,
        gain / (wt * s)
    );
    // Frictionless, the faces flush on the flanks (half-angle 45 deg): each flank carries
    // m g / (2 sin 45 deg), whatever the split between its two points; 1e-6 is the settling
    // residual of the dashpots over 0.5 s.
    assert!(rel(left, exact) < 1e-6 && rel(right, exact) < 1e-6);
    assert!(net.length() < 1e-6 * wt);
    // Symmetric geometry: nothing pushes sideways or turns it, to rounding.
    assert!(p.pos[0].x.abs() < 1e-12, "pushed sideways");
    assert!(turned.abs() < 1e-12, "turned");
    assert!(gain < SPURIOUS * wt * s, "energy created: {gain:e}");
}

#[test]
fn square_face_down_on_a_convex_polyline_vertex() {
    let mut w = world(&load("polygons_polyline_vertex"));
    let (s, wt) = (0.02, weight(&w));
    let steps = steps_of(&w, 1.0);
    // Placed touching (zero overlap): the contact is there from the first step on which the
    // square presses.
    let gain = run_watching(&mut w, steps, |w| {
        let n = wall_contacts(w).count();
        assert!(
            n == 1 || (w.steps() < 5 && n == 0),
            "{n} contacts at t = {}",
            w.time()
        )
    });
    let reaction = -w.wall_force()[0];
    let p = w.polygons();
    eprintln!(
        "polygons_polyline_vertex: reaction / weight - 1 = {:.2e}, sideways {:.1e} m g, x \
         {:.1e}, angle {:.1e}, gain {:.1e} m g s",
        reaction.y / wt - 1.0,
        reaction.x / wt,
        p.pos[0].x,
        p.angle[0],
        gain / (wt * s)
    );
    // The apex of a roof (slopes 30 deg, a ridge) presses the middle of the face: one
    // contact, its normal the face's, vertical; an unstable balance that holds exactly
    // because nothing breaks the symmetry. The square's corners are l/2 tan 30 deg above the
    // slopes: never touching. Reaction = weight to 1e-6 (settling residual).
    assert!(rel(reaction.y, wt) < 1e-6 && reaction.x.abs() < 1e-12 * wt);
    assert!(p.pos[0].x.abs() < 1e-12 && p.angle[0].abs() < 1e-12);
    assert!(gain < SPURIOUS * wt * s, "energy created: {gain:e}");
}

#[test]
fn square_face_down_in_a_spline_valley_of_1000_segments() {
    let v = load("polygons_spline_joint");
    let mut w = world(&v);
    let segments = w.wall_prims()[0].len();
    // The linearisation bisects adaptively, so the count comes in steps: about 1,000.
    assert!((1000..=1300).contains(&segments), "{segments} segments");
    let (s, wt) = (0.02, weight(&w));
    let settle = steps_of(&w, 0.2);
    let steps = steps_of(&w, 2.0);
    let gain = run_watching(&mut w, steps, |w| {
        // The corners rest on the concave curve (y = 0.2 x^2: 2e-5 m above its bottom at
        // x = +-l/2, so the face's middle is clear of it): two contacts, one per corner,
        // never two across a joint, and the gentle concave joints under the face press
        // nothing.
        if w.steps() > settle {
            assert_eq!(wall_contacts(w).count(), 2, "t = {}", w.time());
        }
    });
    let reaction = -w.wall_force()[0];
    let p = w.polygons();
    eprintln!(
        "polygons_spline_joint: {segments} segments, reaction / weight - 1 = {:.2e}, x {:.1e} \
         m, angle {:.1e} rad, gain {:.1e} m g s",
        reaction.length() / wt - 1.0,
        p.pos[0].x,
        p.angle[0],
        gain / (wt * s)
    );
    assert!(rel(reaction.length(), wt) < 1e-6);
    assert!(gain < SPURIOUS * wt * s, "energy created: {gain:e}");
}

#[test]
fn settled_pile_of_polygons_does_not_creep() {
    let mut w = world(&load("polygons_static_pile"));
    // Settled 2 s with local damping (alpha 0.7), then 1e5 steps without it.
    let settle = steps_of(&w, 2.0);
    w.advance(settle).unwrap();
    w.set_damping(Damping::None);
    let p = w.polygons();
    let (start, angles) = (p.pos.clone(), p.angle.clone());
    let r_min = (0..p.len())
        .map(|i| p.radius(i))
        .fold(f64::INFINITY, f64::min);
    let g = w.settings().gravity.length();
    let pe: f64 = (0..p.len()).map(|i| p.mass[i] * g * p.pos[i].y).sum();
    let mut ke: f64 = 0.0;
    let steps = 100_000;
    for k in 0..steps {
        w.step().unwrap();
        if k % 100 == 0 || k + 1 == steps {
            ke = ke.max(w.polygons().kinetic_energy() / pe);
        }
    }
    let p = w.polygons();
    // A point of a polygon moves by at most |dx| + R |d angle|.
    let moved = (0..p.len())
        .map(|i| {
            (start[i].distance(p.pos[i]) + p.radius(i) * (p.angle[i] - angles[i]).abs()) / r_min
        })
        .fold(0.0, f64::max);
    let reaction = -w.wall_force()[0].y;
    eprintln!(
        "polygons_static_pile: {} polygons, dt {:.3e} s, largest displacement {moved:.3e} R, \
         KE/PE {ke:.3e} over {steps} steps, floor reaction / weight - 1 = {:.2e}",
        p.len(),
        w.settings().dt,
        reaction / weight(&w) - 1.0
    );
    // The discs' criteria (docs/hard-cases.md): no point moves by 1e-6 of the smallest
    // bounding radius, kinetic energy below 1e-12 of the potential (creep at 1e-6 R per 1e5
    // steps gives KE/PE ~ 1e-20: the bound catches real motion, rattlers or an instability).
    assert!(moved < 1e-6, "creep: {moved:e} R");
    assert!(ke < 1e-12, "KE/PE {ke:e}");
}

/// The polygons' bounding circles as the broad phase sees them (no discs in these scenes).
fn bounding_circles(w: &World) -> (Vec<DVec2>, Vec<f64>) {
    let p = w.polygons();
    let radius = (0..p.len()).map(|i| p.radius(i)).collect();
    (p.pos.clone(), radius)
}

/// The candidate pairs of the bounding circles within `margin`: NBS, the hierarchy of grids
/// or brute force.
fn circle_candidates(w: &World, margin: f64, which: u8) -> Candidates {
    let (pos, radius) = bounding_circles(w);
    let input = DetectInput {
        pos: &pos,
        radius: &radius,
        prims: w.prims(),
        active: w.active(),
        margin,
    };
    let mut out = Candidates::default();
    match which {
        0 => Nbs::new().detect(&input, &mut out),
        1 => HGrid::new().detect(&input, &mut out),
        _ => brute_force(&input, &mut out),
    }
    out.sort();
    out
}

/// Every contact point in overlap (beyond `floor` m) of every pair of polygons and of every
/// polygon with every active wall primitive, by the narrow phase alone (no broad phase, no
/// list): the keys of the world's contacts.
fn brute_force_contacts(w: &World, floor: f64) -> Vec<PolygonKey> {
    let p = w.polygons();
    let mut keys = Vec::new();
    let mut points = Vec::new();
    for a in 0..p.len() {
        for b in a + 1..p.len() {
            points.clear();
            polygon_polygon(
                p.core(a),
                p.rounding(a),
                p.core(b),
                p.rounding(b),
                &mut points,
            );
            keys.extend(
                points
                    .iter()
                    .filter(|c| c.overlap > floor)
                    .map(|c| (PolygonPair::Polygon, a as u32, b as u32, c.feature)),
            );
        }
    }
    let all: Vec<u32> = (0..w.prims().len() as u32)
        .filter(|&k| w.active()[k as usize])
        .collect();
    let (mut hits, mut out) = (Vec::new(), Vec::new());
    for a in 0..p.len() {
        out.clear();
        polygon_walls(
            p.core(a),
            p.rounding(a),
            w.prims(),
            &all,
            &mut hits,
            &mut out,
        );
        keys.extend(
            out.iter()
                .filter(|(_, c)| c.overlap > floor)
                .map(|(k, c)| (PolygonPair::Wall, a as u32, *k, c.feature)),
        );
    }
    keys.sort();
    keys
}

#[test]
fn polygons_of_a_wide_size_ratio_keep_every_contact_and_the_floor_carries_the_weight() {
    let mut w = world(&load("polygons_wide_ratio"));
    let p = w.polygons();
    let r_min = (0..p.len())
        .map(|i| p.radius(i))
        .fold(f64::INFINITY, f64::min);
    let ratio = p.max_radius() / r_min;
    // Five squares of bounding radius 25 mm on the floor, 240 random polygons of bounding
    // diameters 2 to 3 mm poured on them: the ratio of the bounding radii is at least 20, where
    // the polygons' list leaves NBS (whose cells are of the largest diameter) for the hierarchy.
    assert!(ratio >= 20.0, "Rmax/Rmin = {ratio}");
    let (mut checks, mut compared) = (0, 0usize);
    // Contacts whose overlap is within rounding of zero may fall on either side of it between
    // the world's evaluation (the rounding grown by the step's margin, then the margin taken
    // off) and this one: 1e-15 m is a few ulps of the coordinates.
    let floor = 1e-15;
    while w.time() < 1.5 {
        w.step().unwrap();
        if !w.steps().is_multiple_of(1000) {
            continue;
        }
        checks += 1;
        // The broad phase on the bounding circles: NBS and the hierarchy both find exactly the
        // pairs of brute force, at zero margin and at a margin of 1e-4 m.
        for margin in [0.0, 1e-4] {
            let exact = circle_candidates(&w, margin, 2);
            assert_eq!(
                circle_candidates(&w, margin, 0),
                exact,
                "NBS, step {}",
                w.steps()
            );
            assert_eq!(
                circle_candidates(&w, margin, 1),
                exact,
                "hierarchy, step {}",
                w.steps()
            );
        }
        // The world's contacts (through its Verlet list and skin) are those of the narrow
        // phase run on every pair: none lost, none made up.
        let exact = brute_force_contacts(&w, floor);
        let mut kept: Vec<PolygonKey> = w
            .polygon_contacts()
            .iter()
            .filter(|c| c.overlap > floor)
            .map(|c| c.key())
            .collect();
        kept.sort();
        for key in &exact {
            assert!(
                kept.binary_search(key).is_ok(),
                "contact {key:?} lost at step {}",
                w.steps()
            );
        }
        assert_eq!(kept.len(), exact.len(), "step {}", w.steps());
        compared += exact.len();
        // A contact kept with a gap is within the step's margin: the fastest point's motion in
        // a step (1.1 of it, and twice that for the change of velocity between the prediction
        // and the end of the step), plus 1e-9 of the largest size.
        let p = w.polygons();
        let fastest = (0..p.len())
            .map(|i| p.vel[i].length() + p.radius(i) * p.omega[i].abs())
            .fold(0.0, f64::max);
        let margin = 2.2 * fastest * w.settings().dt + 1e-9 * p.max_radius();
        for c in w.polygon_contacts() {
            assert!(-c.overlap <= margin, "far contact {c:?}, margin {margin:e}");
        }
    }
    let (reaction, wt) = (-w.wall_force()[0].y, weight(&w));
    eprintln!(
        "polygons_wide_ratio: {} polygons, Rmax/Rmin = {ratio:.2}, {checks} checks ({compared} \
         contact points compared), floor reaction / weight - 1 = {:.3e}, KE {:.3e} J",
        w.polygons().len(),
        reaction / wt - 1.0,
        w.polygons().kinetic_energy()
    );
    // Side walls frictionless: only the floor holds the pile up. The discs' tolerance (a pile
    // settled 1.5 s by local damping, whose remaining unbalanced force is of the order of its
    // kinetic energy over its size): 1e-9 leaves room for rounding, none for a lost contact.
    assert!(
        rel(reaction, wt) < 1e-9,
        "reaction {reaction} vs weight {wt}"
    );
}

/// Asserts that every core vertex of every polygon lies in `[x0, x1] x [0, top]`: a core
/// reaching a wall has crossed the whole rounded skin (the run would stop on `max_overlap`,
/// half of it, first).
fn polygons_inside(w: &World, x0: f64, x1: f64, top: f64) {
    let p = w.polygons();
    for i in 0..p.len() {
        for v in p.core(i).vertices() {
            assert!(
                v.x > x0 && v.x < x1 && v.y > 0.0 && v.y < top,
                "polygon {i} outside the container at step {}: core vertex {v}",
                w.steps()
            );
        }
    }
}

#[test]
fn gate_lifted_at_speed_keeps_every_polygon_in_the_box() {
    // The discs' gate (`gate_lift.json`) with random polygons of 5 to 8 sides in the discs'
    // place (bounding diameters 8 to 10 mm), 10 rows instead of 20, rounding 1 mm, kn 2e6 N/m:
    // the gate rises at 2 m/s from 0.05 s to 0.3 s. The overlap bound is half the rounding, not
    // half a radius: a polygon stops within it from v < 0.5 r_s sqrt(kn / m), 2 m/s here; from
    // the discs' 20 rows the grains fall onto the floor at about 1.7 m/s, which kn 1e6 with a
    // rounding of 0.5 mm did not hold (the run stopped on `max_overlap` at 0.17 s).
    let mut w = world(&load("polygons_gate_lift"));
    while w.time() < 1.0 {
        w.step().unwrap();
        polygons_inside(&w, 0.0, 0.5, 0.3);
    }
    let p = w.polygons();
    let out = p.pos.iter().filter(|q| q.x > 0.1).count();
    eprintln!(
        "polygons_gate_lift: dt {:.3e} s, {out} of {} polygons passed the gate",
        w.settings().dt,
        p.len()
    );
    // Angular grains interlock and run out less than discs (the discs' gate lets 113 of 180
    // through by 1 s, these 22 of 90): what is asked is that the gate opened and a flow went
    // under it, a tenth of the polygons.
    assert!(out > p.len() / 10, "the gate opened: {out} polygons out");
}

#[test]
fn piston_compressing_a_pile_of_polygons_keeps_every_polygon_in_the_box() {
    // The discs' piston (`piston.json`) on 80 random polygons of 4 to 8 sides (rounding 0.5 mm,
    // kn 1e6 N/m): the lid comes down at 0.2 m/s from 0.1 s to 0.355 s (to y = 0.049 m, 1 mm
    // below the top of the settled pile), then holds.
    let mut w = world(&load("polygons_piston"));
    let wt = weight(&w);
    let until = 0.355;
    let (lid, balance) = press_and_hold(&mut w, until, wt, |w, top| {
        polygons_inside(w, 0.0, 0.106, top)
    });
    let p = w.polygons();
    let top = (0..p.len())
        .flat_map(|i| {
            p.core(i)
                .vertices()
                .iter()
                .map(move |v| v.y + p.rounding(i))
        })
        .fold(0.0, f64::max);
    eprintln!(
        "polygons_piston: top of the pile {top:.5} m, piston at {:.5} m",
        piston_at(w.time(), until)
    );
    eprintln!(
        "polygons_piston: dt {:.3e} s, piston load {lid:.3} N ({:.1} weights), mean (floor - \
         piston - weight) / weight over the last 0.1 s = {:.2e}",
        w.settings().dt,
        lid / wt,
        balance / wt
    );
    // The polygons rearrange under the lid: 0.35 s after it stopped it still carries a fifth
    // of the weight (the discs' pile 2.4 weights). Driven on towards 0.046 m, the pile jams as
    // the lid passes 0.049 m and the run stops on `max_overlap` (t = 0.355 s). A tenth of the
    // weight is a load that the balance below (to 1e-4) sees.
    assert!(lid > 0.1 * wt, "the piston presses the pile");
    // As for the discs: frictionless side walls, so the floor carries the weight and the
    // piston's load; the mean over 0.1 s is the change of the pile's vertical momentum over it,
    // 1e-4 of the weight a change of vertical speed of 1e-5 m/s, 0.4 s after the lid stopped.
    assert!((balance / wt).abs() < 1e-4, "{:.3e}", balance / wt);
}
