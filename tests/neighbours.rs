//! The Verlet list against per-step detection, the hierarchical grid against NBS, the
//! four-lane kernel against the scalar law, AVX2 against the portable lanes, and one thread
//! against two and three: each pair of runs must agree to the bit. Each test also checks that
//! the runs it compares took the paths it names (a comparison of a kernel with itself proves
//! nothing).

mod common;
use common::example;
use sand::bench::pile;
use sand::scene::{Scene, build, build_with};
use sand::sim::{Kernel, World};
use serde_json::{Value, json};

/// The state that must agree: positions, velocities, spins, forces, the contacts.
fn fingerprint(w: &World) -> Vec<u64> {
    let d = w.discs();
    let mut out = Vec::new();
    for i in 0..d.len() {
        for x in [
            d.pos[i].x,
            d.pos[i].y,
            d.vel[i].x,
            d.vel[i].y,
            d.omega[i],
            d.force[i].x,
            d.force[i].y,
            d.torque[i],
        ] {
            out.push(x.to_bits());
        }
    }
    for c in w.disc_contacts().iter().chain(w.wall_contacts()) {
        out.extend([
            c.i as u64,
            c.j as u64,
            c.ft.to_bits(),
            c.normal_force.to_bits(),
        ]);
    }
    out
}

/// What a run did: its fingerprints every so many steps, the list builds, and the steps whose
/// pair loop took the four-lane kernel.
struct Run {
    prints: Vec<Vec<u64>>,
    builds: u64,
    lanes_steps: u64,
}

/// Runs `steps` steps with the `kernel` and returns the fingerprints every `every` steps.
fn run_with(scene: &Scene, kernel: Kernel, steps: u64, every: u64) -> Run {
    let mut w = build_with(scene, kernel).expect("the scene builds");
    let (mut prints, mut lanes_steps) = (Vec::new(), 0);
    for k in 1..=steps {
        w.step().expect("the run stays sound");
        lanes_steps += u64::from(w.lanes_ran());
        if k % every == 0 {
            prints.push(fingerprint(&w));
        }
    }
    Run {
        prints,
        builds: w.neighbours().builds(),
        lanes_steps,
    }
}

/// [`run_with`] with the default kernels; returns the fingerprints and the list builds.
fn run(scene: &Scene, steps: u64, every: u64) -> (Vec<Vec<u64>>, u64) {
    let r = run_with(scene, Kernel::Auto, steps, every);
    (r.prints, r.builds)
}

fn with_detection(name: &str, skin: f64, broad: &str) -> Scene {
    example(name, |v| {
        v["settings"] = json!({"neighbour_skin": skin, "broad_phase": broad});
    })
}

#[test]
fn the_list_gives_the_same_run_as_detection_at_every_step() {
    // A collapsing column (discs flow, contacts open and close) and a debris run on a spline
    // with a gate that opens (walls change): 3000 steps each.
    for name in ["column_collapse", "debris_spline"] {
        let steps = 3000;
        let (every_step, builds) = run(&with_detection(name, 0.0, "nbs"), steps, 500);
        assert!(builds > steps, "{name}: skin 0 rebuilds every step");
        for (skin, broad) in [(0.1, "nbs"), (0.4, "nbs"), (0.1, "hierarchical")] {
            let (listed, builds) = run(&with_detection(name, skin, broad), steps, 500);
            assert!(
                builds > 1 && builds < steps / 4,
                "{name}, skin {skin}, {broad}: {builds} builds in {steps} steps"
            );
            for (k, (a, b)) in every_step.iter().zip(&listed).enumerate() {
                assert!(
                    a == b,
                    "{name}, skin {skin}, {broad}: differs from per-step detection by step {}",
                    (k + 1) * 500
                );
            }
        }
    }
}

/// The column of 6,400 discs, enough for the parallel paths (pairs in chunks, discs in
/// pieces), collapsing: contacts open, close and slide.
fn widen(v: &mut Value) {
    v["generators"][0]["n"] = json!(80);
    v["generators"][0]["m"] = json!(80);
    v["walls"][2]["a"] = json!([0.5, 0.0]);
    v["walls"][2]["b"] = json!([0.5, 0.5]);
    v["walls"][2]["until"] = json!(0.001);
}

/// Asserts that `scene` runs to the same bits on one thread, on two and on three (the list
/// cut once and twice).
fn threads_agree(scene: &Scene) {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, _) = pool(1).install(|| run(scene, 400, 100));
    assert_eq!(one.len(), 4);
    for threads in [2, 3] {
        let (more, _) = pool(threads).install(|| run(scene, 400, 100));
        for (k, (a, b)) in one.iter().zip(&more).enumerate() {
            assert!(
                a == b,
                "1 and {threads} threads differ by step {}",
                (k + 1) * 100
            );
        }
    }
}

#[test]
fn one_two_and_three_threads_give_the_same_bits() {
    threads_agree(&example("column_collapse", widen));
}

/// The collapsing column with every disc and wall of one material, or (`twin`) with the walls
/// of a second material equal to the first: the same law, but two materials take the scalar
/// pair loop where one takes the four-lane kernel.
fn one_material(twin: bool, edit: impl FnOnce(&mut Value)) -> Scene {
    example("column_collapse", |v| {
        let sand = v["materials"]["sand"].clone();
        let walls = if twin { "twin" } else { "sand" };
        v["materials"] = if twin {
            json!({"sand": sand.clone(), "twin": sand})
        } else {
            json!({"sand": sand})
        };
        for w in v["walls"].as_array_mut().unwrap() {
            w["material"] = json!(walls);
        }
        edit(v);
    })
}

#[test]
fn the_four_lane_kernel_gives_the_bits_of_the_scalar_law() {
    // 3000 steps of the collapse: lasting contacts in the lanes, onsets and separations in
    // the scalar law, both in one block of links.
    let steps = 3000;
    let lanes = run_with(&one_material(false, |_| {}), Kernel::Auto, steps, 500);
    let scalar = run_with(&one_material(true, |_| {}), Kernel::Auto, steps, 500);
    assert_eq!(
        lanes.lanes_steps, steps,
        "one material: the lanes at every step"
    );
    assert_eq!(
        scalar.lanes_steps, 0,
        "two materials: the scalar law at every step"
    );
    for (k, (a, b)) in lanes.prints.iter().zip(&scalar.prints).enumerate() {
        assert!(a == b, "the kernels differ by step {}", (k + 1) * 500);
    }
}

#[test]
fn the_four_lane_kernel_gives_the_bits_of_the_sampled_law_without_the_onset_treatment() {
    // The same collapse with `settings.onset` off (the sampled law, what a step above 0.3 of
    // the critical one takes): the lanes must still run, and give the scalar law's bits.
    let off = |v: &mut Value| v["settings"]["onset"] = json!(false);
    let steps = 3000;
    let lanes = run_with(&one_material(false, off), Kernel::Auto, steps, 500);
    let scalar = run_with(&one_material(true, off), Kernel::Auto, steps, 500);
    let portable = run_with(&one_material(false, off), Kernel::Portable, steps, 500);
    assert_eq!(
        (lanes.lanes_steps, portable.lanes_steps, scalar.lanes_steps),
        (steps, steps, 0),
        "one material: the lanes at every step; two: the scalar law"
    );
    for (k, ((a, b), c)) in lanes
        .prints
        .iter()
        .zip(&scalar.prints)
        .zip(&portable.prints)
        .enumerate()
    {
        assert!(a == b, "the kernels differ by step {}", (k + 1) * 500);
        assert!(
            a == c,
            "AVX2 and portable lanes differ by step {}",
            (k + 1) * 500
        );
    }
}

#[test]
fn the_avx2_lanes_give_the_bits_of_the_portable_lanes() {
    // The same collapse with the lanes in AVX2 registers and in plain arithmetic (SSE2).
    let scene = one_material(false, |_| {});
    let mut probe = build(&scene).expect("the scene builds");
    if !probe.uses_avx2() {
        eprintln!("SKIPPED: no AVX2 on this processor, only the portable lanes can run");
        return;
    }
    probe.set_kernel(Kernel::Portable);
    assert!(!probe.uses_avx2(), "Kernel::Portable leaves AVX2 out");
    let steps = 3000;
    let avx2 = run_with(&scene, Kernel::Auto, steps, 500);
    let portable = run_with(&scene, Kernel::Portable, steps, 500);
    assert_eq!((avx2.lanes_steps, portable.lanes_steps), (steps, steps));
    for (k, (a, b)) in avx2.prints.iter().zip(&portable.prints).enumerate() {
        assert!(
            a == b,
            "AVX2 and the portable lanes differ by step {}",
            (k + 1) * 500
        );
    }
}

#[test]
fn one_two_and_three_threads_give_the_same_bits_in_the_four_lane_kernel() {
    threads_agree(&one_material(false, widen));
}

/// The bench's settled pile of 6,400 discs: every disc in contact, so that forces cross
/// between the threads' shares of the list everywhere along the cut. With `twin` the walls
/// are of a second, equal material (the scalar kernel).
fn pile(twin: bool) -> Scene {
    let (atoms, width) = pile::reference().sized(6400);
    pile::scene(&atoms, width, |v| {
        if twin {
            v["materials"]["twin"] = v["materials"]["grain"].clone();
            for w in v["walls"].as_array_mut().unwrap() {
                w["material"] = json!("twin");
            }
        }
    })
}

#[test]
fn one_two_and_three_threads_give_the_same_bits_on_a_settled_pile() {
    threads_agree(&pile(false));
    threads_agree(&pile(true));
}

/// The settled pile and its mirror image side by side (20,000 discs), the mirror's discs
/// listed after all of the pile's and pressed 0.1 um into the seam: the discs that touched
/// the right wall now press on their images. The cut for two threads falls at the seam, where
/// the first half's contacts reach discs spread over all the rows of the second (shared discs
/// that are not a band at the start of its part).
#[test]
fn one_two_and_three_threads_give_the_same_bits_across_a_seam() {
    let (pile_atoms, width) = pile::reference().sized(10_000);
    let mirror = pile_atoms.iter().map(|a| pile::Atom {
        x: 2.0 * width - a.x - 1e-7,
        ..*a
    });
    let atoms: Vec<pile::Atom> = pile_atoms.iter().copied().chain(mirror).collect();
    let scene = pile::scene(&atoms, 2.0 * width, |_| {});
    let w = build(&scene).expect("the scene builds");
    let far = w
        .disc_contacts()
        .iter()
        .filter(|c| c.i < 10_000 && c.j >= 10_200)
        .count();
    assert!(far > 20, "{far} contacts across the seam");
    threads_agree(&scene);
}

#[test]
fn advance_gives_the_bits_of_single_steps() {
    // `World::advance` does each kick and the next drift in one pass: the same operations on
    // each disc, so the same bits as one step at a time, for both kernels.
    for twin in [false, true] {
        let scene = one_material(twin, |_| {});
        let mut stepped = build(&scene).expect("the scene builds");
        let mut stretched = build(&scene).expect("the scene builds");
        for stretch in [1, 7, 300, 1000] {
            for _ in 0..stretch {
                stepped.step().expect("the run stays sound");
            }
            stretched.advance(stretch).expect("the run stays sound");
            assert!(
                fingerprint(&stepped) == fingerprint(&stretched),
                "advance differs after a stretch of {stretch} (twin: {twin})"
            );
        }
    }
}
