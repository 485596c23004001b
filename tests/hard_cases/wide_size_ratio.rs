//! Hard cases: wide size ratio (docs/hard-cases.md).

use super::{load, weight, world};
use crate::common::rel;
use sand::sim::World;
use sand::sim::detect::{Candidates, Nbs, brute_force};

fn detect(w: &World, margin: f64, nbs: bool) -> Candidates {
    let input = w.detect_input(margin);
    let mut out = Candidates::default();
    if nbs {
        Nbs::new().detect(&input, &mut out);
    } else {
        brute_force(&input, &mut out);
    }
    out.sort();
    out
}

#[test]
fn wide_size_ratio_contacts_match_brute_force_and_floor_carries_the_weight() {
    let mut w = world(&load("wide_ratio"));
    let d = w.discs();
    let ratio = d.max_radius() / d.radius.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(rel(ratio, 20.0) < 1e-12, "Rmax/Rmin = {ratio}");
    let mut checks = 0;
    while w.time() < 1.5 {
        w.step().unwrap();
        if w.steps().is_multiple_of(1000) {
            checks += 1;
            for margin in [0.0, 1e-4] {
                assert_eq!(
                    detect(&w, margin, true),
                    detect(&w, margin, false),
                    "step {}",
                    w.steps()
                );
            }
            // Every touching pair is a contact of the world, and nothing else is (a contact
            // may start within the step: its gap is below the detection margin).
            let touching = detect(&w, 0.0, false);
            let mut kept: Vec<[u32; 2]> = w.disc_contacts().iter().map(|c| [c.i, c.j]).collect();
            kept.sort();
            for pair in &touching.discs {
                assert!(kept.binary_search(pair).is_ok(), "contact {pair:?} lost");
            }
            // A contact with a gap is one that closes within the half step around now: its
            // gap is below the pair's approach over that time (twice that, for the change of
            // velocity between the prediction and the end of the step).
            let v = &w.discs().vel;
            for c in w.disc_contacts() {
                let approach =
                    (v[c.i as usize].length() + v[c.j as usize].length()) * w.settings().dt;
                assert!(-c.overlap <= approach, "far contact {c:?}");
            }
        }
    }
    let (reaction, wt) = (-w.wall_force()[0].y, weight(&w));
    eprintln!(
        "wide_ratio: {} discs, {checks} checks, floor reaction / weight - 1 = {:.3e}, KE {:.3e} J",
        w.discs().len(),
        reaction / wt - 1.0,
        w.discs().kinetic_energy()
    );
    // Side walls are frictionless, so only the floor can hold the pile up; the tolerance is the
    // remaining unbalanced force of a pile settled by local damping for 1.5 s (its kinetic
    // energy is then ~1e-23 J): 1e-9 leaves room for rounding and none for a lost contact.
    assert!(
        rel(reaction, wt) < 1e-9,
        "reaction {reaction} vs weight {wt}"
    );
}
