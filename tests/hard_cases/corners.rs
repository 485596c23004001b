//! Hard cases: corners and vertices (docs/hard-cases.md).

use super::{energy, load, weight, world};
use crate::common::rel;
use sand::sim::DVec2;
use sand::sim::World;

/// Runs `w` to `t_end`, returns the largest energy gain over the start (J), calling `each`.
fn run_watching(w: &mut World, t_end: f64, mut each: impl FnMut(&World)) -> f64 {
    let e0 = energy(w);
    let mut gain: f64 = 0.0;
    while w.time() < t_end {
        w.step().unwrap();
        gain = gain.max(energy(w) - e0);
        each(w);
    }
    gain
}

/// Net force on disc `i` from its contacts plus gravity, as the contact lists give it (N).
fn net_force(w: &World, i: usize) -> DVec2 {
    let mut f = w.settings().gravity * w.discs().mass[i];
    for c in w.wall_contacts().iter().filter(|c| c.i as usize == i) {
        f += c.normal * c.normal_force + c.normal.perp() * c.ft;
    }
    for c in w.disc_contacts() {
        let s = if c.i as usize == i {
            1.0
        } else if c.j as usize == i {
            -1.0
        } else {
            0.0
        };
        f += (c.normal * c.normal_force + c.normal.perp() * c.ft) * s;
    }
    f
}

// A gain of 1e-9 m g r is rounding: a spurious corner force doing work would give the order of
// the elastic energy of the contact, (m g)^2 / kn ~ 1e-5 m g r here.
const SPURIOUS: f64 = 1e-9;

#[test]
fn disc_in_a_30_degree_v_groove() {
    let mut w = world(&load("v_groove"));
    let (r, wt) = (0.01, weight(&w));
    let gain = run_watching(&mut w, 1.0, |w| assert_eq!(w.wall_contacts().len(), 2));
    let exact = wt / (2.0 * 15f64.to_radians().sin());
    let fns: Vec<f64> = w.wall_contacts().iter().map(|c| c.normal_force).collect();
    let net = net_force(&w, 0);
    eprintln!(
        "v_groove: normal forces {:.6} {:.6} N (closed form {exact:.6}), net {:.2e} N, x {:.1e}, \
         gain {:.1e} m g r",
        fns[0],
        fns[1],
        net.length(),
        w.discs().pos[0].x,
        gain / (wt * r)
    );
    // Frictionless wedge: N = m g / (2 sin 15 deg), each flank. The overlap tilts nothing (the
    // geometry is symmetric), so only the settling residual remains: 1e-6.
    for f in fns {
        assert!(rel(f, exact) < 1e-6, "{f} vs {exact}");
    }
    assert!(net.length() < 1e-6 * wt);
    assert!(w.discs().pos[0].x.abs() < 1e-12, "pushed sideways");
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_on_a_convex_polyline_vertex() {
    let mut w = world(&load("polyline_vertex"));
    let (r, wt) = (0.01, weight(&w));
    let gain = run_watching(&mut w, 1.0, |w| assert_eq!(w.wall_contacts().len(), 1));
    let reaction = -w.wall_force()[0];
    eprintln!(
        "polyline_vertex: reaction / weight - 1 = {:.2e}, x {:.1e}, gain {:.1e} m g r",
        reaction.y / wt - 1.0,
        w.discs().pos[0].x,
        gain / (wt * r)
    );
    // On the apex of a roof (slopes 30 deg): one contact (the vertex counted once), normal
    // vertical, so no sideways push at all: an unstable balance that holds exactly.
    assert!(rel(reaction.y, wt) < 1e-6 && reaction.x.abs() < 1e-12 * wt);
    assert!(w.discs().pos[0].x.abs() < 1e-12);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_on_a_joint_of_a_spline_of_1000_segments() {
    let v = load("spline_joint");
    let mut w = world(&v);
    let segments = w.wall_prims()[0].len();
    // The linearisation bisects adaptively, so the count comes in steps: about 1,000.
    assert!((1000..=1300).contains(&segments), "{segments} segments");
    // The joint nearest the valley floor, and the disc placed on it along the bisector.
    let ends: Vec<(DVec2, DVec2)> = w
        .prims()
        .iter()
        .map(|p| match p.shape {
            sand::sim::walls::PrimShape::Segment { a, b } => (a, b),
            _ => unreachable!("a spline is segments"),
        })
        .collect();
    let k = (0..ends.len() - 1)
        .min_by(|&a, &b| ends[a].1.x.abs().total_cmp(&ends[b].1.x.abs()))
        .unwrap();
    let joint = ends[k].1;
    let normal = |(a, b): (DVec2, DVec2)| (b - a).normalize().perp();
    let bisector = (normal(ends[k]) + normal(ends[k + 1])).normalize();
    let r = 0.01;
    // Moved by hand: `edit_discs` marks the Verlet list out of date.
    w.edit_discs(|d| d.pos[0] = joint + bisector * r);
    let wt = weight(&w);
    let gain = run_watching(&mut w, 2.0, |w| {
        assert_eq!(
            w.wall_contacts().len(),
            1,
            "one contact at t = {}",
            w.time()
        )
    });
    let reaction = -w.wall_force()[0];
    eprintln!(
        "spline_joint: {segments} segments, joint at x = {:.2e}, reaction / weight - 1 = {:.2e}, \
         drift {:.2e} r, gain {:.1e} m g r",
        joint.x,
        reaction.y / wt - 1.0,
        w.discs().pos[0].distance(joint + bisector * r) / r,
        gain / (wt * r)
    );
    // One contact at each step (never two across the joint), and at rest the reaction is the
    // weight (1e-6: settling residual).
    assert!(rel(reaction.length(), wt) < 1e-6);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_squeezed_between_a_wall_and_a_fixed_disc() {
    let mut w = world(&load("squeeze"));
    let (r, wt) = (0.01, weight(&w));
    // Placed touching both: after the first steps it keeps both contacts.
    let gain = run_watching(&mut w, 1.0, |w| {
        if w.time() > 0.01 {
            assert_eq!(w.wall_contacts().len() + w.disc_contacts().len(), 2)
        }
    });
    let wall = w.wall_contacts()[0].normal_force;
    let n = w.disc_contacts()[0].normal
        * if w.disc_contacts()[0].i == 1 {
            1.0
        } else {
            -1.0
        };
    let measured_closed = wt * n.x.abs() / n.y;
    // Rigid geometry: centres 0.03 apart, 0.015 apart in x, so the normal is at 60 degrees.
    let rigid = wt / 60f64.to_radians().tan();
    let net = net_force(&w, 1);
    eprintln!(
        "squeeze: wall force {wall:.6} N, m g cot(phi) {measured_closed:.6} (rigid {rigid:.6}), \
         net {:.1e} N, gain {:.1e} m g r",
        net.length(),
        gain / (wt * r)
    );
    // Frictionless balance: N_wall = m g cot(phi) with the measured normal (1e-6: settling
    // residual); against the rigid angle, the overlaps (~m g / kn ~ 1e-3 r) shift phi by
    // ~1e-3 r / 0.03, hence 1e-3.
    assert!(rel(wall, measured_closed) < 1e-6);
    assert!(rel(wall, rigid) < 1e-3);
    assert!(net.length() < 1e-6 * wt);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}
