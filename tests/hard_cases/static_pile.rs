//! Hard cases: static pile (docs/hard-cases.md).

use super::{load, potential_above_floor, world};
use sand::sim::Damping;
use serde_json::Value;
use serde_json::json;

/// Settles a pile with its local damping for `settle_s` seconds, then turns damping off and runs `steps` more.
/// Returns (largest displacement / radius, largest kinetic / potential energy).
fn creep(mut v: Value, n: usize, m: usize, settle_s: f64, steps: usize) -> (f64, f64) {
    v["generators"][0]["n"] = json!(n);
    v["generators"][0]["m"] = json!(m);
    let width = 2.0 * n as f64 * 0.005 + 0.005 + 0.001;
    v["walls"][2]["point"] = json!([width, 0.0]);
    let mut w = world(&v);
    while w.time() < settle_s {
        w.step().unwrap();
    }
    w.set_damping(Damping::None);
    let start = w.discs().pos.clone();
    let r_min = w
        .discs()
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let pe = potential_above_floor(&w);
    let (mut moved, mut ke): (f64, f64) = (0.0, 0.0);
    for k in 0..steps {
        w.step().unwrap();
        if k % 100 == 0 || k + 1 == steps {
            ke = ke.max(w.discs().kinetic_energy() / pe);
        }
    }
    for (a, b) in start.iter().zip(&w.discs().pos) {
        moved = moved.max(a.distance(*b) / r_min);
    }
    (moved, ke)
}

fn check_pile(name: &str, n: usize, m: usize, settle_s: f64, steps: usize) {
    let (moved, ke) = creep(load(name), n, m, settle_s, steps);
    eprintln!(
        "{name} {n}x{m}: largest displacement {moved:.3e} r, KE/PE {ke:.3e} over {steps} steps"
    );
    // The criteria of the issue: no displacement above 1e-6 of a radius, and kinetic energy
    // below 1e-12 of the potential energy (a pile creeping at 1e-6 r per 1e5 steps has
    // KE/PE ~ 1e-20: the bound only catches real motion, rattlers, or an instability).
    assert!(moved < 1e-6, "creep: {moved:e} radii");
    assert!(ke < 1e-12, "KE/PE {ke:e}");
}

// Scaled: 10 x 10 discs (ten layers, a tenth of the full depth and load), over the full
// 1e5 steps, since creep accumulates with time; the contact network and its law are the
// same as in the full pile, only shallower.
#[test]
fn static_pile_does_not_creep() {
    check_pile("static_pile", 10, 10, 2.0, 100_000);
}

#[test]
fn static_pile_with_rolling_friction_does_not_creep() {
    check_pile("static_pile_rolling", 10, 10, 2.0, 100_000);
}

#[test]
#[ignore = "10,000 discs over 1e5 steps: minutes on two cores"]
fn static_pile_full_size_does_not_creep() {
    check_pile("static_pile", 100, 100, 2.0, 100_000);
}

#[test]
#[ignore = "10,000 discs over 1e5 steps: minutes on two cores"]
fn static_pile_full_size_with_rolling_friction_does_not_creep() {
    check_pile("static_pile_rolling", 100, 100, 2.0, 100_000);
}
