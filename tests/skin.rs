//! The adaptive skin changes the Verlet list, never a force: a collapse run with the skin
//! adapted to the motion, with the setting's skin fixed, and with detection at every step
//! gives the same bits, on one thread and on two; and the adapted skin did grow.

mod common;
use common::example;
use sand::scene::build;
use sand::sim::World;
use serde_json::json;

/// Positions, velocities and spins as bits.
fn bits(w: &World) -> Vec<u64> {
    let d = w.discs();
    (0..d.len())
        .flat_map(|i| [d.pos[i].x, d.pos[i].y, d.vel[i].x, d.vel[i].y, d.omega[i]])
        .map(f64::to_bits)
        .collect()
}

/// The column collapse, skin `skin` (of the mean diameter), `fixed` or adapted, 3000 steps on
/// `threads` threads: the final bits, the builds and the last build's skin (m).
fn collapse(skin: f64, fixed: bool, threads: usize) -> (Vec<u64>, u64, f64, f64) {
    let scene = example("column_collapse", |v| {
        v["settings"] = json!({"neighbour_skin": skin});
    });
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let mut w = build(&scene).expect("the collapse builds");
            w.set_fixed_skin(fixed);
            w.advance(3000).expect("the collapse runs");
            let base = w.settings().skin;
            (bits(&w), w.neighbours().builds(), w.list_skin(), base)
        })
}

#[test]
fn the_adapted_skin_gives_the_bits_of_a_fixed_one_and_of_no_list() {
    let (every_step, builds0, _, _) = collapse(0.0, true, 1);
    assert!(builds0 > 3000, "skin 0 detects at every step");
    let (fixed, builds_fixed, skin_fixed, base) = collapse(0.1, true, 1);
    assert_eq!(skin_fixed, base, "a fixed skin stays the setting's");
    let (adapted, builds_adapted, skin_adapted, _) = collapse(0.1, false, 1);
    println!(
        "builds: fixed {builds_fixed}, adapted {builds_adapted}; skin {base:e} -> {skin_adapted:e} m"
    );
    assert!(
        skin_adapted > base,
        "the collapse moves fast enough to widen the skin"
    );
    assert!(builds_adapted < builds_fixed, "a wider skin lasts longer");
    assert!(
        fixed == every_step,
        "the fixed skin gives per-step detection's bits"
    );
    assert!(
        adapted == every_step,
        "the adapted skin gives per-step detection's bits"
    );
    let (two, _, _, _) = collapse(0.1, false, 2);
    assert!(two == adapted, "two threads give one thread's bits");
}
