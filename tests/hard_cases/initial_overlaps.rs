//! Hard cases: initial overlaps (docs/hard-cases.md).

use super::{energy, load, try_world, world};
use serde_json::json;

#[test]
fn initial_overlaps_are_refused_with_the_pairs() {
    let message = try_world(&load("initial_overlaps"))
        .expect_err("refused")
        .to_string();
    eprintln!("initial_overlaps: {message}");
    for pair in [
        "discs 0 and 1 by 30.0%",
        "discs 1 and 2 by 38.8%",
        "disc 2 and wall 0 by 10.0%",
    ] {
        assert!(message.contains(pair), "{pair} not in: {message}");
    }
    assert!(!message.contains("disc 3"), "{message}");
}

#[test]
fn accepted_initial_overlaps_release_no_more_than_their_stored_energy() {
    let mut v = load("initial_overlaps");
    v["settings"]["max_initial_overlap"] = json!(0.4);
    let mut w = world(&v);
    let e0 = energy(&w);
    let stored = w.elastic_energy();
    let mut fastest: f64 = 0.0;
    let mut gain: f64 = 0.0;
    while w.time() < 0.5 {
        w.step().expect("no explosion");
        gain = gain.max(energy(&w) - e0);
        fastest = fastest.max(w.discs().vel.iter().map(|v| v.length()).fold(0.0, f64::max));
    }
    // All the stored spring energy given to the lightest disc alone, plus its fall: the
    // largest speed energy conservation allows.
    let m = w.discs().mass[0];
    let bound = (2.0 * (stored + gain.max(0.0)) / m + 2.0 * 9.81 * 0.002).sqrt();
    eprintln!(
        "initial_overlaps: stored {stored:.4e} J, largest speed {fastest:.4} m/s (energy bound \
         {bound:.4}), energy gain {:.3e} of the stored",
        gain / stored
    );
    // The onset treatment keeps collisions energy-neutral on average; a release may gain a
    // little in one step, bounded here by 1e-3 of the stored energy.
    assert!(gain < 1e-3 * stored, "energy gained {gain:e} J");
    assert!(fastest < bound);
}
