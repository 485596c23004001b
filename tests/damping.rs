//! Damping schemes against their closed forms, and settling a pile with each.

mod common;
use common::{material, rel, world};
use sand::sim::World;
use serde_json::{Value, json};

const R: f64 = 0.005;
const RHO: f64 = 2500.0;
const G: f64 = 9.81;

fn free_disc(damping: Value, gravity: f64, vel: [f64; 2]) -> World {
    world(json!({
        "version": 1, "gravity": [0.0, -gravity],
        "settings": {"damping": damping},
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, RHO)},
        "discs": [{"pos": [0.0, 0.0], "radius": R, "material": "m", "vel": vel}]
    }))
}

/// Local damping on a free-falling disc: the force mg is opposed by alpha mg, so the disc
/// falls at (1 - alpha) g. Exact but for the first half step (the disc starts at rest, where
/// local damping does nothing): 1e-3 over 0.2 s.
#[test]
fn local_damping_scales_free_fall() {
    for alpha in [0.2, 0.7] {
        let mut w = free_disc(json!({"kind": "local", "alpha": alpha}), G, [0.0, 0.0]);
        while w.time() < 0.2 {
            w.step().unwrap();
        }
        let a = -w.discs().vel[0].y / w.time();
        println!("alpha {alpha}: a = {a:.6} vs {:.6}", (1.0 - alpha) * G);
        assert!(rel(a, (1.0 - alpha) * G) < 1e-3);
    }
}

/// Mass-proportional damping: a free disc's speed decays as exp(-c t), within 1e-3.
#[test]
fn viscous_damping_decays_exponentially() {
    let c = 5.0;
    let mut w = free_disc(json!({"kind": "viscous", "c": c}), 0.0, [1.0, 0.5]);
    let v0 = w.discs().vel[0].length();
    while w.time() < 0.5 {
        w.step().unwrap();
    }
    let v = w.discs().vel[0].length();
    let exact = v0 * (-c * w.time()).exp();
    println!("speed {v:.6e} vs {exact:.6e}");
    assert!(rel(v, exact) < 1e-3);
}

/// A pile of 60 polydisperse discs in a box, dropped from a loose lattice.
fn pile(damping: Value) -> World {
    let (n, m) = (12, 5);
    let rmax = 0.003;
    let width = 2.0 * rmax * n as f64 + 2.0 * rmax;
    world(json!({
        "version": 1, "gravity": [0.0, -G],
        "settings": {"damping": damping},
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, RHO)},
        "walls": [{"type": "polyline", "points": [[0.0, 0.3], [0.0, 0.0], [width, 0.0], [width, 0.3]],
                   "material": "m"}],
        "generators": [{"kind": "regular", "n": n, "m": m, "origin": [rmax * 1.5, 0.03],
                        "radius": [0.002, rmax], "material": "m", "seed": 5}]
    }))
}

/// Steps until the kinetic energy falls below `calm` times the pile's energy scale (weight
/// times one largest radius) and stays there for the next 2000 steps; `None` past `limit`.
fn settle_to(w: &mut World, calm: f64, limit: u64) -> Option<u64> {
    let weight: f64 = w.discs().mass.iter().sum::<f64>() * G;
    let threshold = calm * weight * 0.003;
    let (mut steps, mut calm_since) = (0u64, None);
    loop {
        w.step().unwrap();
        steps += 1;
        if w.discs().kinetic_energy() < threshold {
            let since = *calm_since.get_or_insert(steps);
            if steps - since >= 2000 {
                return Some(since);
            }
        } else {
            calm_since = None;
        }
        if steps > limit {
            return None;
        }
    }
}

fn floor_reaction_matches_weight(w: &World) -> f64 {
    let weight: f64 = w.discs().mass.iter().sum::<f64>() * G;
    let reaction: f64 = w.wall_force().iter().map(|f| -f.y).sum();
    rel(reaction, weight)
}

/// Settled: a kinetic energy of 1e-8 of the weight times a radius.
fn settle(w: &mut World, limit: u64) -> Option<u64> {
    settle_to(w, 1e-8, limit)
}

/// Every scheme settles the pile to the same static state: the walls carry the weight.
/// The residual dynamic load goes as the square root of the kinetic energy left (a mode of
/// amplitude `A` holds `M w^2 A^2 / 2` and loads the walls by `M w^2 A`); settled to 1e-10 of
/// the weight times a radius, it is below 1e-4 of the weight.
#[test]
fn every_scheme_settles_the_pile_to_its_weight() {
    for damping in [
        json!({"kind": "local", "alpha": 0.7}),
        json!({"kind": "viscous", "c": 20.0}),
        json!({"kind": "rayleigh", "mass": 20.0, "stiffness": 1e-5}),
        json!({"kind": "auto_global"}),
        json!({"kind": "auto_local"}),
    ] {
        let mut w = pile(damping.clone());
        let steps = settle_to(&mut w, 1e-10, 2_000_000).expect("settles");
        let err = floor_reaction_matches_weight(&w);
        println!("{damping}: settled in {steps} steps, reaction error {err:.2e}");
        assert!(err < 1e-4, "{damping}: {err}");
    }
}

/// Adaptive damping, with nothing tuned, settles the pile within 1.5 times the steps of the
/// best fixed local damping of a sweep of alpha.
#[test]
fn auto_damping_is_near_the_best_fixed_local_damping() {
    let mut best = (u64::MAX, 0.0);
    for alpha in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
        let mut w = pile(json!({"kind": "local", "alpha": alpha}));
        if let Some(steps) = settle(&mut w, 2_000_000) {
            println!("local alpha {alpha}: {steps} steps");
            if steps < best.0 {
                best = (steps, alpha);
            }
        }
    }
    for auto in ["auto_global", "auto_local"] {
        let mut w = pile(json!({"kind": auto}));
        let steps = settle(&mut w, 2_000_000).expect("auto settles");
        println!(
            "{auto}: {steps} steps vs best local (alpha {}) {}",
            best.1, best.0
        );
        assert!(
            (steps as f64) < 1.5 * best.0 as f64,
            "{auto}: {steps} vs {}",
            best.0
        );
    }
}

/// Rayleigh's stiffness part is a dashpot `b kn` in each contact: with tension allowed and no
/// other dashpot (e = 1), a normal impact on a wall then restitutes
/// `exp(-pi zeta / sqrt(1 - zeta^2))` with `zeta = b w0 / 2` (the modal ratio of the contact).
/// Within 2e-2, the impact tests' bound at the default step.
#[test]
fn rayleigh_stiffness_part_damps_the_contact() {
    let (kn, b) = (1e6, 2e-4);
    let m = common::disc_mass(R, RHO);
    let w0 = (kn / m).sqrt();
    let zeta = b * w0 / 2.0;
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, 0.0],
        "settings": {"damping": {"kind": "rayleigh", "mass": 0.0, "stiffness": b}, "normal_model": "tension"},
        "materials": {"m": material(kn, 5e5, 0.0, 1.0, RHO)},
        "discs": [{"pos": [0.0, R + 1e-4], "radius": R, "material": "m", "vel": [0.0, -1.0]}],
        "walls": [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]
    }));
    while !(w.discs().vel[0].y > 0.0 && w.contact_count() == 0) {
        w.step().unwrap();
    }
    let e = w.discs().vel[0].y;
    let exact = sand::sim::particles::material::restitution_tension(zeta);
    println!("Rayleigh b = {b}: e = {e:.5} vs {exact:.5} (zeta {zeta:.3})");
    assert!(rel(e, exact) < 2e-2);
}
