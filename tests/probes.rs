//! Probes on scenes with known answers, and the frame exports.

mod common;
use common::{disc_mass, material, rel, world};
use sand::scene::probes::probes;
use sand::sim::probes::Recorder;
use serde_json::json;

const R: f64 = 0.005;
const RHO: f64 = 2500.0;

/// A block of discs moving rigidly at v (touching, so no contact force acts): the velocity
/// profile across its depth is flat at v, and the depth along the bed is the block's height.
#[test]
fn rigid_block_gives_flat_profile_and_its_height() {
    let (n, m, v) = (10, 6, 0.7);
    let height = 2.0 * R * m as f64;
    let v_scene = json!({
        "version": 1, "gravity": [0.0, 0.0],
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, RHO)},
        "generators": [{"kind": "regular", "n": n, "m": m, "origin": [R, R], "radius": [R, R],
                        "material": "m", "vel": [v, 0.0]}],
        "probes": [
            {"kind": "velocity", "at": 0.05, "half_width": 0.02, "bottom": 0.0, "top": height, "bins": 6},
            {"kind": "depth", "from": [0.0, 0.0], "to": [0.1, 0.0], "bins": 5}
        ]
    });
    let scene = common::scene(v_scene.clone());
    let mut w = world(v_scene);
    let mut rec = Recorder::new(probes(&scene, w.discs().len()).unwrap());
    for _ in 0..100 {
        w.step().unwrap();
        rec.after_step(&w);
    }
    rec.sample(&w);
    let profile = &rec.samples[0][0];
    println!("velocity profile {profile:?}");
    assert!(profile.iter().all(|u| (u - v).abs() < 1e-12), "{profile:?}");
    // The block has moved by v t; bins it covers entirely show its height.
    let depth = &rec.samples[1][0];
    println!("depth {depth:?}");
    let shift = v * w.time();
    for (k, d) in depth.iter().enumerate() {
        let (lo, hi) = (0.02 * k as f64, 0.02 * (k + 1) as f64);
        if lo >= shift && hi <= shift + 2.0 * R * n as f64 - 2.0 * R {
            assert!((d - height).abs() < 1e-12, "bin {k}: {d} vs {height}");
        }
    }
}

/// A disc at rest against a barrier (gravity towards it) loads it with its weight.
#[test]
fn disc_at_rest_on_a_barrier_loads_it_with_its_weight() {
    let g = 9.81;
    let v = json!({
        "version": 1, "gravity": [-g, 0.0],
        "settings": {"damping": {"kind": "local", "alpha": 0.7}},
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, RHO)},
        "discs": [{"pos": [R, 0.05], "radius": R, "material": "m"}],
        "walls": [{"type": "segment", "a": [0.0, 0.0], "b": [0.0, 0.1], "material": "m", "name": "barrier"}],
        "probes": [{"kind": "wall_force", "wall": 0}]
    });
    let scene = common::scene(v.clone());
    let mut w = world(v);
    let mut rec = Recorder::new(probes(&scene, 1).unwrap());
    while w.time() < 0.5 {
        w.step().unwrap();
        rec.after_step(&w);
    }
    rec.sample(&w);
    let row = &rec.samples[0][0];
    let weight = disc_mass(R, RHO) * g;
    println!("barrier load {row:?}, weight {weight}");
    assert!(rel(-row[0], weight) < 1e-6);
    assert!(row[1].abs() < 1e-9 * weight);
}

/// The impulse on a wall from one bounce is the disc's change of momentum, m (1 + e) v: the
/// recorder sums the force of every step over the step, which is exactly the momentum the
/// integrator hands over (to rounding); and e is the requested one within the impact tests'
/// 2e-2.
#[test]
fn impulse_of_one_bounce() {
    let (v, e) = (1.5, 0.6);
    let js = json!({
        "version": 1, "gravity": [0.0, 0.0],
        "materials": {"m": material(1e6, 5e5, 0.5, e, RHO)},
        "discs": [{"pos": [R + 1e-4, 0.05], "radius": R, "material": "m", "vel": [-v, 0.0]}],
        "walls": [{"type": "segment", "a": [0.0, 0.0], "b": [0.0, 0.1], "material": "m"}],
        "probes": [{"kind": "wall_force", "wall": 0}]
    });
    let scene = common::scene(js.clone());
    let mut w = world(js);
    let mut rec = Recorder::new(probes(&scene, 1).unwrap());
    while !(w.discs().vel[0].x > 0.0 && w.contact_count() == 0) {
        w.step().unwrap();
        rec.after_step(&w);
    }
    rec.sample(&w);
    let m = disc_mass(R, RHO);
    let v_out = w.discs().vel[0].x;
    let impulse = -rec.samples[0][0][2];
    println!(
        "impulse {impulse} vs m (v + v') = {}, e = {}",
        m * (v + v_out),
        v_out / v
    );
    assert!(rel(impulse, m * (v + v_out)) < 1e-9);
    assert!(rel(impulse, m * (1.0 + e) * v) < 2e-2);
}

/// The other probes give what they say: a tracked disc's state, the energy parts, the
/// coordination of a settled column, the front.
#[test]
fn track_energy_coordination_front() {
    let v = json!({
        "version": 1, "gravity": [0.0, 0.0],
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, RHO)},
        "discs": [{"pos": [0.0, 0.0], "radius": R, "material": "m", "vel": [1.0, 2.0], "omega": 3.0},
                  {"pos": [0.1, 0.0], "radius": R, "material": "m"}],
        "probes": [{"kind": "track", "disc": 0}, {"kind": "energy"}, {"kind": "coordination"},
                   {"kind": "front", "direction": [1.0, 0.0]}]
    });
    let scene = common::scene(v.clone());
    let w = world(v);
    let mut rec = Recorder::new(probes(&scene, 2).unwrap());
    rec.sample(&w);
    assert_eq!(rec.samples[0][0], vec![0.0, 0.0, 1.0, 2.0, 3.0]);
    let m = disc_mass(R, RHO);
    let (tr, rot) = (0.5 * m * 5.0, 0.5 * 0.5 * m * R * R * 9.0);
    let e = &rec.samples[1][0];
    assert!(rel(e[1], tr) < 1e-12 && rel(e[2], rot) < 1e-12 && rel(e[0], tr + rot) < 1e-12);
    assert_eq!(rec.samples[2][0], vec![0.0]);
    assert!(rel(rec.samples[3][0][0], 0.1 + R) < 1e-12);
}

/// `sand run --format vtk|lammps` writes what ParaView and OVITO read: here checked for
/// structure (points per frame, every frame in the .pvd, atoms per dump block); the files are
/// also read by meshio in tests/vtk_meshio.sh.
#[test]
fn vtk_and_lammps_frames() {
    let scratch = common::Scratch::new("frames");
    let dir = scratch.dir();
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/settling_box.json");
    for format in ["vtk", "lammps"] {
        let out = dir.join(format);
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_sand"))
            .args([
                "run",
                scene.to_str().unwrap(),
                "--steps",
                "400",
                "--every",
                "200",
                "--quiet",
                "--contacts",
            ])
            .args(["--format", format, "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        if format == "vtk" {
            let pvd = std::fs::read_to_string(out.join("frames.pvd")).unwrap();
            for k in 0..3 {
                for part in ["discs", "walls"] {
                    assert!(pvd.contains(&format!("{part}_{k:06}.vtu")), "{pvd}");
                }
            }
            // No contact in the first frame (the lattice is loose); then there are.
            assert!(
                !pvd.contains("contacts_000000.vtu") && pvd.contains("contacts_000002.vtu"),
                "{pvd}"
            );
            let vtu = std::fs::read_to_string(out.join("discs_000002.vtu")).unwrap();
            assert!(vtu.contains("NumberOfPoints=\"600\""), "600 discs");
            for name in ["radius", "velocity", "spin", "material", "layer"] {
                assert!(vtu.contains(&format!("Name=\"{name}\"")), "{name}");
            }
        } else {
            let dump = std::fs::read_to_string(out.join("dump.lammpstrj")).unwrap();
            assert_eq!(dump.matches("ITEM: NUMBER OF ATOMS\n600\n").count(), 3);
            assert_eq!(
                dump.lines()
                    .filter(|l| l.split(' ').count() == 10 && !l.starts_with("ITEM"))
                    .count(),
                1800
            );
        }
    }
}
