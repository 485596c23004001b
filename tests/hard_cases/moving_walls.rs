//! Hard cases: moving walls (docs/hard-cases.md).

use super::{load, weight, world};
use sand::sim::World;

/// Asserts every disc centre lies in `[x0, x1] x [0, top(t)]`.
fn inside(w: &World, x0: f64, x1: f64, top: f64) {
    for (i, p) in w.discs().pos.iter().enumerate() {
        assert!(
            p.x > x0 && p.x < x1 && p.y > 0.0 && p.y < top,
            "disc {i} outside the container at step {}: {p}",
            w.steps()
        );
    }
}

#[test]
fn gate_lifted_at_speed_keeps_every_disc_in_the_box() {
    let mut w = world(&load("gate_lift"));
    while w.time() < 1.0 {
        w.step().unwrap();
        inside(&w, 0.0, 0.5, 0.3);
    }
    let out = w.discs().pos.iter().filter(|p| p.x > 0.1).count();
    eprintln!(
        "gate_lift: {out} of {} discs passed the gate",
        w.discs().len()
    );
    assert!(
        out > w.discs().len() / 4,
        "the gate opened: {out} discs out"
    );
}

/// The lid's height at `t` (m): down from 0.1 m at 0.2 m/s from 0.1 s to `until`, then held.
pub(super) fn piston_at(t: f64, until: f64) -> f64 {
    0.1 - 0.2 * (t.min(until) - 0.1).max(0.0)
}

/// Runs a piston scene (wall 0 the floor, wall 3 the lid stopping at `until`) to 0.8 s,
/// calling `inside(w, lid height)` after every step; returns the means over the last 0.1 s of
/// the lid's load and of floor - lid - weight `wt` (N), step by step: the latter's mean is the
/// change of the pile's vertical momentum over that time, small once the pile is at rest.
pub(super) fn press_and_hold(
    w: &mut World,
    until: f64,
    wt: f64,
    inside: impl Fn(&World, f64),
) -> (f64, f64) {
    let (mut balance, mut samples, mut lid_sum) = (0.0, 0.0, 0.0);
    while w.time() < 0.8 {
        w.step().unwrap();
        inside(w, piston_at(w.time(), until));
        if w.time() > 0.7 {
            let (floor, lid) = (-w.wall_force()[0].y, w.wall_force()[3].y);
            balance += floor - lid - wt;
            lid_sum += lid;
            samples += 1.0;
        }
    }
    (lid_sum / samples, balance / samples)
}

#[test]
fn piston_compressing_a_pile_keeps_every_disc_in_the_box() {
    let mut w = world(&load("piston"));
    let wt = weight(&w);
    let (lid, balance) = press_and_hold(&mut w, 0.31, wt, |w, top| inside(w, 0.0, 0.106, top));
    let top = (0..w.discs().len())
        .map(|i| w.discs().pos[i].y + w.discs().radius[i])
        .fold(0.0, f64::max);
    eprintln!(
        "piston: top of the pile {top:.5} m, piston at {:.5} m",
        piston_at(w.time(), 0.31)
    );
    eprintln!(
        "piston: piston load {lid:.3} N ({:.1} weights), mean (floor - piston - weight) / weight \
         over the last 0.1 s = {:.2e}",
        lid / wt,
        balance / wt
    );
    assert!(lid > wt, "the piston compresses the pile");
    // Frictionless side walls: the floor carries the weight and the piston's load. 1e-4 of the
    // weight over 0.1 s is a change of vertical speed of 1e-5 m/s of the whole pile, 0.4 s after
    // the piston stopped (one instant may be further off: the pile still rings).
    assert!((balance / wt).abs() < 1e-4, "{:.3e}", balance / wt);
}
