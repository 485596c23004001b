//! The bench's flowing case (the pile of LAMMPS's `pile_10k.data`, masses matched, its right
//! wall gone), run by the loop of `sand run`: its front and kinetic energy stay where they are
//! now (where they agree with LAMMPS's), so that speed work cannot change the physics unseen.

use sand::bench::pile;
use sand::bench::users::Case;
use sand::run::run_until;
use sand::scene::build;
use sand::sim::SimError;

/// Steps of the test's run: 0.03 s of the collapse at dt = 1e-6 s (the bench runs 0.1 s).
const STEPS: u64 = 30_000;

/// Front (m) and translational kinetic energy (J) after [`STEPS`], the discs' positions
/// scaled by `1 + eps` first (eps = 0: the case itself).
fn flow(eps: f64) -> (f64, f64) {
    let p = pile::shared_dir()
        .expect("the test needs shared/bench/lammps/pile_10k.data beside the project or above it");
    let pile = pile::read_data(&p.join("pile_10k.data")).expect("pile_10k.data reads");
    let mut scene = Case::Flow.scene(&pile);
    for d in &mut scene.discs {
        d.pos *= 1.0 + eps;
    }
    let mut w = build(&scene).expect("the flow builds");
    let s = run_until::<SimError>(&mut w, STEPS, 0, |_| false, |_, _| Ok(()), |_| {}).unwrap();
    assert_eq!(s.steps, STEPS);
    (pile::front(&w), pile::translational_energy(&w))
}

/// Front (m) and translational kinetic energy (J) after [`STEPS`], as this code gives them
/// now (commit of issue 19's bench; after 0.1 s sand and LAMMPS agree on both within 1%).
const FRONT: f64 = 0.246_595_322;
/// See [`FRONT`].
const KINETIC: f64 = 8.027_567e-4;

/// The collapse is chaotic: a change of the discs' positions at the level of rounding (what
/// any reordering of a sum does) moved the front by up to 2.0e-4 m and the energy by up to
/// 1.7% in [`sensitivity_to_rounding`] (scales 1 +- 1e-15, 1 + 3e-15, two sets of runs). The
/// bounds are about three times those: what speed work may move without a change of physics.
const FRONT_TOLERANCE_M: f64 = 6e-4;
/// See [`FRONT_TOLERANCE_M`].
const KINETIC_TOLERANCE: f64 = 0.05;

#[test]
fn flow_front_and_energy_stay_as_they_are() {
    let (front, kinetic) = flow(0.0);
    println!("front {front:.9} m (was {FRONT}), kinetic {kinetic:.9e} J (was {KINETIC:e})");
    // The discs did run out: 5.6 mm past the removed wall at x = 0.2412 m.
    assert!(front > 0.2412 + 10.0 * FRONT_TOLERANCE_M / 2.0);
    assert!((front - FRONT).abs() < FRONT_TOLERANCE_M, "front {front}");
    assert!(
        (kinetic / KINETIC - 1.0).abs() < KINETIC_TOLERANCE,
        "kinetic energy {kinetic}"
    );
}

#[test]
#[ignore = "measures how far rounding-level changes move the figures (a few minutes)"]
fn sensitivity_to_rounding() {
    let (f0, k0) = flow(0.0);
    println!("front {f0:.9} m, kinetic {k0:.9e} J");
    for eps in [1e-15, -1e-15, 3e-15] {
        let (f, k) = flow(eps);
        println!(
            "eps {eps:e}: front {f:.9} ({:+.2e}), kinetic {k:.9e} ({:+.2e})",
            f / f0 - 1.0,
            k / k0 - 1.0
        );
    }
}
