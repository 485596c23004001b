//! sand and LAMMPS on the same scenes: sand's dump read by LAMMPS's own `read_dump`, the
//! export of every example scene run by LAMMPS, dumps that LAMMPS wrote replayed in sand, and
//! one flow run by both codes. Each test runs where `lmp` is installed (`.ci/run` installs
//! Debian's `lammps`) and says that it skipped otherwise.

use sand::io::lammps_export::{ExportOptions, export};
use sand::io::{FrameFormat, Frames};
use sand::replay::Replay;
use sand::scene::{Scene, build};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/lammps.rs"]
mod lammps_common;
use lammps_common::{have_lmp, lmp};

/// A scratch folder removed at the end.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("sand-lammps-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scene(v: serde_json::Value) -> Scene {
    serde_json::from_value(v).expect("test scene parses")
}

/// A box of discs falling onto a floor, with a segment and a spline.
fn small_scene() -> Scene {
    scene(json!({
        "version": 1,
        "materials": {
            "sand": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.5, "restitution": 0.5},
            "steel": {"density": 7800, "kn": 1e5, "kt": 5e4, "friction": 0.3, "restitution": 0.6,
                      "rolling_friction": 0.05}
        },
        "walls": [
            {"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "steel"},
            {"type": "segment", "a": [0, 0], "b": [0, 0.2], "material": "steel"},
            {"type": "segment", "a": [0.1, 0.0], "b": [0.1, 0.2], "material": "steel",
             "until": 0.02},
            {"type": "spline", "points": [[0.12, 0.0], [0.2, 0.015], [0.3, 0.0]],
             "material": "steel"}
        ],
        "generators": [
            {"kind": "dense", "n": 9, "m": 12, "origin": [0.0055, 0.0055],
             "radius": [0.004, 0.005], "material": "sand", "seed": 3}
        ]
    }))
}

#[test]
fn sands_dump_is_read_by_lammps_read_dump() {
    if !have_lmp("sands_dump_is_read_by_lammps_read_dump") {
        return;
    }
    let dir = Scratch::new("read-dump");
    let s = small_scene();
    let mut w = build(&s).unwrap();
    // The system LAMMPS reads the dump into: the export of the same scene.
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 0.0,
            dump_every: 1,
        },
    )
    .unwrap();
    e.write(&dir.0).unwrap();
    let mut frames = Frames::new(&dir.0, FrameFormat::Lammps, false).unwrap();
    frames.write(&w).unwrap();
    w.advance(300).unwrap();
    frames.write(&w).unwrap();
    drop(frames);
    let deck = "dimension 2\nunits si\natom_style sphere\nboundary m m p\nread_data data.sand\n\
                read_dump dump.lammpstrj 300 x y vx vy box no\n\
                write_dump all custom back.dump id x y vx vy modify format float %.17g\n";
    std::fs::write(dir.0.join("in.read"), deck).unwrap();
    let text = lmp(&dir.0, "in.read");
    assert!(
        text.contains(&format!("{} atoms replaced", w.discs().len())),
        "{text}"
    );
    // LAMMPS's view of the frame: the discs where sand left them.
    let back = Replay::open(&[dir.0.join("back.dump")]).unwrap();
    let f = back.frame(0).unwrap();
    let d = &w.discs();
    for (k, id) in
        f.id.iter()
            .enumerate()
            .filter(|(_, id)| **id as usize <= d.len())
    {
        let i = *id as usize - 1;
        // sand writes shortest round-trip decimals and LAMMPS reads them with strtod: exact.
        assert_eq!(f.pos[k], d.pos[i], "disc {i}");
        assert_eq!(f.vel[k], d.vel[i], "disc {i}");
    }
}

/// The example scenes of `assets/scenes/` and `assets/scenes/polygons/` (the latter export as
/// LAMMPS BODY particles) each run 100 steps in LAMMPS, and the replay of the export folder
/// has every particle in every frame: the discs, and the polygons with their outlines.
#[test]
fn every_example_scene_runs_100_steps_in_lammps() {
    if !have_lmp("every_example_scene_runs_100_steps_in_lammps") {
        return;
    }
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut scenes: Vec<PathBuf> = [assets.clone(), assets.join("polygons")]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    scenes.sort();
    let with_polygons = scenes
        .iter()
        .filter(|p| p.parent().is_some_and(|d| d.ends_with("polygons")))
        .count();
    assert!(with_polygons > 0, "the polygon examples are in: {scenes:?}");
    for path in scenes {
        let name = path
            .strip_prefix(&assets)
            .unwrap()
            .with_extension("")
            .to_string_lossy()
            .replace('/', "-");
        let dir = Scratch::new(&format!("example-{name}"));
        let s = Scene::load(&path).unwrap();
        let w = build(&s).unwrap();
        let e = export(
            &s,
            &w,
            &ExportOptions {
                duration_s: 100.0 * w.settings().dt,
                dump_every: 50,
            },
        )
        .unwrap();
        assert_eq!(e.manifest.steps, 100, "{name}");
        let polygons = w.polygons().len();
        assert_eq!(e.manifest.polygons, polygons, "{name}");
        assert_eq!(
            e.deck.contains("atom_style body rounded/polygon"),
            polygons > 0,
            "{name}: bodies exactly when there are polygons"
        );
        e.write(&dir.0).unwrap();
        let text = lmp(&dir.0, "in.sand");
        assert!(text.contains("Loop time of"), "{name}: {text}");
        let r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
        assert_eq!(r.len(), 3, "{name}: frames at steps 0, 50 and 100");
        assert_eq!(r.outlines.len(), polygons, "{name}");
        let last = r.frame(2).unwrap();
        assert_eq!(
            last.len(),
            w.discs().len() + polygons,
            "{name}: no particle lost"
        );
        let placed = (0..last.len())
            .filter(|&i| r.outline_at(&last, i).is_some())
            .count();
        assert_eq!(placed, polygons, "{name}: every polygon placed");
    }
}

#[test]
fn dumps_lammps_wrote_replay_with_probes_and_exports() {
    if !have_lmp("dumps_lammps_wrote_replay_with_probes_and_exports") {
        return;
    }
    let dir = Scratch::new("replay");
    let mut s = small_scene();
    s.probes = serde_json::from_value(json!([{"kind": "energy"}, {"kind": "front"},
                                             {"kind": "wall_force", "wall": 0}]))
    .unwrap();
    let w = build(&s).unwrap();
    let steps = 80;
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: steps as f64 * w.settings().dt,
            dump_every: 20,
        },
    )
    .unwrap();
    e.write(&dir.0).unwrap();
    lmp(&dir.0, "in.sand");
    let r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    assert_eq!(r.len(), 5);
    for k in 0..r.len() {
        // LAMMPS's time is its step times dt, to its printing precision.
        let t = k as f64 * 20.0 * w.settings().dt;
        assert!(
            (r.time(k) - t).abs() < 1e-9 * (1.0 + t),
            "frame {k}: {}",
            r.time(k)
        );
    }
    // The first frame is the scene itself: the same discs, masses matched.
    let f0 = r.frame(0).unwrap();
    let world0 = r.world(0).unwrap();
    assert_eq!(world0.discs().len(), w.discs().len());
    for i in 0..w.discs().len() {
        let rel = (world0.discs().mass[i] - w.discs().mass[i]).abs() / w.discs().mass[i];
        // The dump prints 10 significant digits.
        assert!(
            rel < 1e-9,
            "disc {i}: mass {} against {}",
            world0.discs().mass[i],
            w.discs().mass[i]
        );
        assert!(world0.discs().pos[i].distance(w.discs().pos[i]) < 1e-9);
    }
    let s0 = r.summary(0, &f0);
    assert_eq!(s0.kinetic, 0.0);
    let last = r.frame(4).unwrap();
    let s4 = r.summary(4, &last);
    // Falling from rest for t: every disc is still in the air at 80 steps (7 ms, 0.25 mm of
    // fall against gaps of 0.5 mm at least), so
    // the kinetic energy is sum m g^2 t^2 / 2, exact under velocity Verlet (to the dump's 10 digits).
    let t = r.time(4);
    let free: f64 = w
        .discs()
        .mass
        .iter()
        .map(|m| 0.5 * m * (9.81 * t).powi(2))
        .sum();
    assert!(
        (s4.kinetic - free).abs() < 1e-6 * free,
        "{} against {free}",
        s4.kinetic
    );
    let out = dir.0.join("out");
    let n = r.export(&out, FrameFormat::Vtk, true).unwrap();
    assert_eq!(n, 5);
    assert!(out.join("frames.pvd").is_file());
    for k in 0..3 {
        let p = out.join(sand::io::series::file_name(
            k,
            ["energy", "front", "wall_force"][k],
        ));
        let rows = std::fs::read_to_string(&p).unwrap();
        assert_eq!(
            rows.lines().filter(|l| !l.starts_with('#')).count(),
            6,
            "{}",
            p.display()
        );
    }
}

/// The cross-check's scene: a column of discs behind a gate on a floor, a back wall, and a
/// spline hump on the floor in front of the gate.
fn flow_scene() -> Scene {
    scene(json!({
        "version": 1,
        "materials": {
            "sand": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.5, "restitution": 0.5},
            "steel": {"density": 7800, "kn": 1e5, "kt": 5e4, "friction": 0.3, "restitution": 0.5}
        },
        "walls": [
            {"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "steel",
             "name": "floor"},
            {"type": "segment", "a": [0, 0], "b": [0, 0.3], "material": "steel", "name": "back"},
            {"type": "segment", "a": [0.1, 0.0], "b": [0.1, 0.3], "material": "steel",
             "name": "gate", "until": 0.05},
            {"type": "spline", "points": [[0.12, -0.005], [0.2, 0.012], [0.3, -0.005]],
             "material": "steel", "name": "bed"}
        ],
        "generators": [
            {"kind": "dense", "n": 9, "m": 20, "origin": [0.0055, 0.0055],
             "radius": [0.004, 0.005], "material": "sand", "seed": 3}
        ]
    }))
}

/// Translational kinetic energy of the moving discs and the front (farthest surface along x).
fn ke_front(w: &sand::sim::World) -> (f64, f64) {
    let d = &w.discs();
    let mut ke = 0.0;
    let mut front = f64::NEG_INFINITY;
    for i in 0..d.len() {
        if !d.is_fixed(i) {
            ke += 0.5 * d.mass[i] * d.vel[i].length_squared();
        }
        front = front.max(d.pos[i].x + d.radius[i]);
    }
    (ke, front)
}

#[test]
fn a_flow_run_by_sand_and_by_lammps_agrees() {
    if !have_lmp("a_flow_run_by_sand_and_by_lammps_agrees") {
        return;
    }
    let dir = Scratch::new("cross-check");
    let s = flow_scene();
    let mut w = build(&s).unwrap();
    let every = (0.05 / w.settings().dt).round() as u64;
    let duration = 8.0 * every as f64 * w.settings().dt;
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: duration,
            dump_every: every,
        },
    )
    .unwrap();
    e.write(&dir.0).unwrap();
    let steps = e.manifest.steps;
    let mut sand_rows = vec![ke_front(&w)];
    let mut done = 0;
    while done < steps {
        let n = every.min(steps - done);
        w.advance(n).unwrap();
        done += n;
        sand_rows.push(ke_front(&w));
    }
    lmp(&dir.0, "in.sand");
    let r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    assert_eq!(r.len(), sand_rows.len());
    let d_mean = 0.009;
    let mut report = String::from("time_s sand_KE_J lammps_KE_J sand_front_m lammps_front_m\n");
    let mut rows = Vec::new();
    for (k, (ke, front)) in sand_rows.iter().enumerate() {
        let f = r.frame(k).unwrap();
        let l = r.summary(k, &f);
        report += &format!(
            "{:.3} {:.5e} {:.5e} {:.4} {:.4}\n",
            l.time, ke, l.kinetic, front, l.front
        );
        rows.push((l.time, *ke, l.kinetic, *front, l.front));
    }
    eprintln!("{report}");
    let peak = rows.iter().map(|r| r.1).fold(0.0, f64::max);
    let front0 = rows[0].3;
    for (t, ke_s, ke_l, fr_s, fr_l) in rows {
        // The budget of the documented differences (docs/scale-out.md, "A flow"): a
        // rolling disc accelerates 7% more in LAMMPS (sphere inertia, 5/7 against 2/3 of
        // g sin), the sampled law at onset errs by 1 to 2% in restitution at this step (0.07
        // of the critical one; measured in docs/scale-out.md), and the bed of frozen atoms
        // stands 1 mm higher, with bumps: 15% of the peak kinetic energy; the front's travel
        // within 10%, and one mean diameter for the front being one disc (the leading grain
        // of a chaotic flow).
        assert!(
            (ke_s - ke_l).abs() <= 0.15 * peak,
            "t {t}: KE {ke_s} against {ke_l}\n{report}"
        );
        let travel = fr_s - front0;
        assert!(
            (fr_s - fr_l).abs() <= 0.10 * travel + d_mean,
            "t {t}: front {fr_s} against {fr_l}\n{report}"
        );
    }
}

/// The bump of a wall made of frozen atoms, measured: a frictionless disc slid slowly along a
/// straight polyline (which LAMMPS gets as a chain of atoms) rises and sinks as it passes over
/// the atoms and the gaps between them.
#[test]
fn a_chain_of_wall_atoms_bumps_as_documented() {
    if !have_lmp("a_chain_of_wall_atoms_bumps_as_documented") {
        return;
    }
    use sand::io::lammps_export::{WALL_ATOM_FRACTION, WALL_ATOM_SPACING, bump};
    let dir = Scratch::new("bump");
    let (r, rho, kn) = (0.004, 2650.0, 1e5);
    let rw = WALL_ATOM_FRACTION * r;
    let s = scene(json!({
        "version": 1,
        "materials": {
            "sand": {"density": rho, "kn": kn, "kt": 5e4, "friction": 0.0, "restitution": 0.5}
        },
        "walls": [{"type": "polyline", "points": [[-0.01, 0.0], [0.05, 0.0]], "material": "sand"}],
        // On top of an atom (the chain starts at x = -0.01, an atom every rw), 0.01 m/s along.
        "discs": [{"pos": [0.0, r + rw], "radius": r, "material": "sand", "vel": [0.01, 0.0]}]
    }));
    let w = build(&s).unwrap();
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 0.6,
            dump_every: 5,
        },
    )
    .unwrap();
    e.write(&dir.0).unwrap();
    lmp(&dir.0, "in.sand");
    let rep = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    // The first 0.1 s let the start's vertical oscillation die out (restitution 0.5).
    let ys: Vec<f64> = (0..rep.len())
        .filter(|&k| rep.time(k) > 0.1)
        .map(|k| rep.frame(k).unwrap().pos[0].y)
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
            (a.min(y), b.max(y))
        });
    let b = bump(r, rw, WALL_ATOM_SPACING * rw);
    // Quasi-static: over an atom one contact carries the weight (overlap m g / kn), over a gap
    // two share it at a small angle (about half that each): the centre's travel is the
    // geometric bump less half the static overlap.
    let static_overlap = rho * std::f64::consts::PI * r * r * 9.81 / kn;
    let expected = b - 0.5 * static_overlap;
    eprintln!(
        "bump: measured {:.3e} m peak to peak over {} frames; geometric {b:.3e} m, less half \
         the static overlap {expected:.3e} m; surface {rw:.1e} m off the line",
        hi - lo,
        ys.len()
    );
    // A fifth either way: the disc's own small oscillation at the bumps' passing (10 Hz
    // against the contact's 140 Hz) and the dump's sampling of the crests.
    assert!(
        (hi - lo - expected).abs() < 0.2 * expected,
        "{} against {expected}",
        hi - lo
    );
    // And the surface stands rw off the line: over an atom the disc rides at r + rw less the
    // static overlap.
    assert!(
        (hi - (r + rw - static_overlap)).abs() < 0.2 * static_overlap,
        "{hi} against {}",
        r + rw - static_overlap
    );
}

/// Moving walls: a segment (a moving region in LAMMPS), a polyline (wall atoms moved by `fix
/// move`) and a turning segment push three discs along a frictionless floor, in sand and in
/// LAMMPS from the export.
#[test]
fn moving_walls_push_alike_in_sand_and_lammps() {
    if !have_lmp("moving_walls_push_alike_in_sand_and_lammps") {
        return;
    }
    let dir = Scratch::new("moving");
    let r = 0.005;
    let s = scene(json!({
        "version": 1,
        "materials": {
            "m": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.0, "restitution": 0.5}
        },
        "walls": [
            {"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "m"},
            {"type": "segment", "a": [0.01, 0.001], "b": [0.01, 0.02], "material": "m",
             "motion": {"velocity": [0.1, 0.0], "until": 0.2}},
            {"type": "polyline", "points": [[0.29, 0.001], [0.29, 0.02], [0.28, 0.02]],
             "material": "m", "motion": {"velocity": [0.1, 0.0], "from": 0.05, "until": 0.2}},
            {"type": "segment", "a": [0.5, 0.001], "b": [0.5, 0.03], "material": "m",
             "motion": {"omega": -4.0, "pivot": [0.5, 0.0], "until": 0.3}}
        ],
        "discs": [
            {"pos": [0.02, r], "radius": r, "material": "m"},
            {"pos": [0.30, r], "radius": r, "material": "m"},
            {"pos": [0.51, r], "radius": r, "material": "m"}
        ]
    }));
    let mut w = build(&s).unwrap();
    let duration = 0.3;
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: duration,
            dump_every: 1_000_000,
        },
    )
    .unwrap();
    let steps = e.manifest.steps;
    e.write(&dir.0).unwrap();
    // The last frame too.
    let deck = std::fs::read_to_string(dir.0.join("in.sand")).unwrap();
    std::fs::write(
        dir.0.join("in.sand"),
        deck + "write_dump discs custom end.dump id x y vx vy modify format float %.17g\n",
    )
    .unwrap();
    lmp(&dir.0, "in.sand");
    w.advance(steps).unwrap();
    let end = Replay::open(&[dir.0.join("end.dump")]).unwrap();
    let f = end.frame(0).unwrap();
    let mut report = String::new();
    // The wall of atoms stands rw off its line (1.25 mm here, inside the tolerance below): the
    // disc meets it earlier, and leaves it at a slightly different speed.

    for (i, what) in [
        (0, "moving segment (region)"),
        (1, "moving polyline (wall atoms)"),
        (2, "turning segment (rotated region)"),
    ] {
        let (xs, xl) = (w.discs().pos[i].x, f.pos[i].x);
        let travel = xs - [0.02, 0.30, 0.51][i];
        report += &format!("{what}: sand {xs:.5} m, LAMMPS {xl:.5} m, travel {travel:.4} m\n");
        // The push is a few bounces off the paddle at restitution 0.5; the sampled law at
        // onset (1 to 2% in the restitution at this step) changes the bounces' speeds by a
        // few percent of the paddle's: 5% of the travel.
        assert!(travel > 0.01, "{what} was pushed\n{report}");
        assert!(
            (xl - xs).abs() < 0.05 * travel,
            "{what}: {xl} against {xs}\n{report}"
        );
    }
    eprintln!("{report}");
}

/// The dashpot LAMMPS gets (`damping tsuji` with the coefficient solved for sand's damping
/// ratio) gives sand's restitution for unequal discs and against a wall, where plain
/// `gran/hooke/history` with one `gamma_n` would give each pair of masses its own.
#[test]
fn lammps_bounces_with_sands_restitution() {
    if !have_lmp("lammps_bounces_with_sands_restitution") {
        return;
    }
    let dir = Scratch::new("restitution");
    let e = 0.5;
    let s = scene(json!({
        "version": 1,
        "gravity": [0, 0],
        // A small step: LAMMPS samples the law at onset, first order in dt (sand averages it).
        "settings": {"dt_safety": 0.005},
        "materials": {
            "m": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.0, "restitution": e}
        },
        "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "m"}],
        "discs": [
            {"pos": [0.0, 0.1], "radius": 0.004, "material": "m", "vel": [0.5, 0.0]},
            {"pos": [0.03, 0.1], "radius": 0.008, "material": "m", "vel": [-0.5, 0.0]},
            {"pos": [0.2, 0.02], "radius": 0.005, "material": "m", "vel": [0.0, -0.5]}
        ]
    }));
    let w = build(&s).unwrap();
    let out = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 0.05,
            dump_every: 1_000_000,
        },
    )
    .unwrap();
    out.write(&dir.0).unwrap();
    let deck = std::fs::read_to_string(dir.0.join("in.sand")).unwrap();
    std::fs::write(
        dir.0.join("in.sand"),
        deck + "write_dump discs custom end.dump id x y vx vy modify format float %.17g\n",
    )
    .unwrap();
    lmp(&dir.0, "in.sand");
    let f = Replay::open(&[dir.0.join("end.dump")])
        .unwrap()
        .frame(0)
        .unwrap();
    // Both contacts are over within 0.05 s (about 3 ms each).
    let pair = (f.vel[1].x - f.vel[0].x) / 1.0;
    let wall = f.vel[2].y / 0.5;
    eprintln!("LAMMPS restitution: pair {pair:.4}, wall {wall:.4} (sand's {e})");
    // The step is 0.005 of the critical one: the sampled onset errs by well under 1%.
    assert!((pair - e).abs() < 0.01 * e, "pair {pair}");
    assert!((wall - e).abs() < 0.01 * e, "wall {wall}");
}

/// The commands: `sand export lammps` lists on the terminal what it did not export, and `sand
/// import` prints a line per frame of a dump series (sand's own here: no `lmp` needed).
#[test]
fn export_and_import_commands() {
    let dir = Scratch::new("cli");
    let sand = env!("CARGO_BIN_EXE_sand");
    let mut s = small_scene();
    s.settings.damping = Some(sand::scene::DampingSpec::Local { alpha: 0.3 });
    let scene_path = dir.0.join("scene.json");
    s.save(&scene_path).unwrap();
    let out = Command::new(sand)
        .args(["export", "lammps"])
        .arg(&scene_path)
        .arg(dir.0.join("run"))
        .args(["--time", "0.01", "--every", "10"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("not exported: settings.damping"), "{text}");
    let deck = std::fs::read_to_string(dir.0.join("run/in.sand")).unwrap();
    assert!(deck.contains("# NOT EXPORTED: settings.damping"), "{deck}");
    for f in ["data.sand", "scene.json", "sand_export.json"] {
        assert!(dir.0.join("run").join(f).is_file(), "{f}");
    }
    // A dump series of sand's, read back with its scene.
    let frames_dir = dir.0.join("frames");
    let run = Command::new(sand)
        .arg("run")
        .arg(&scene_path)
        .args([
            "--steps", "20", "--every", "10", "--format", "lammps", "--quiet", "--out",
        ])
        .arg(&frames_dir)
        .output()
        .unwrap();
    assert!(run.status.success());
    let out = Command::new(sand)
        .arg("import")
        .arg(&frames_dir)
        .arg("--scene")
        .arg(&scene_path)
        .arg("--out")
        .arg(dir.0.join("csv"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.starts_with("3 frames\ntime_s,discs,"), "{text}");
    assert!(text.contains("3 frames written"), "{text}");
    assert!(dir.0.join("csv/frame_000002.csv").is_file());
}

/// A square and a disc resting on a floor, exported as LAMMPS bodies (`atom_style body
/// rounded/polygon`) and run by `lmp`: each settles where the law written in the deck puts
/// it. The floor is a chain of frozen rods whose surface is the plane, with joints at whole
/// rod lengths (`WALL_ROD_LENGTH` times the largest size, here 2 x 2 sqrt(2) mm) from the
/// plane's point, so that both rest in the middle of a rod. The square's face carries two
/// vertex-edge contacts, each `kn (1 + mu)` in LAMMPS 2021 (its `mu` adds `mu` times the
/// elastic force along the normal, as the deck's DIFFERS says): the centroid sinks by
/// `m g / (2 kn (1 + mu))` below its touching height (the rounding and the core half-side, 1
/// mm); the disc, one vertex on the rod's edge, by `m g / (kn (1 + mu))`. After 0.02 s the
/// dashpots (damping ratio 0.215 at e = 0.5, `zeta w` about 3.7e3 /s) have left e^-70 of
/// the start: the tolerance is the dump's 10 significant digits on a micrometre position.
#[test]
fn polygons_export_as_lammps_bodies_and_settle_on_a_floor() {
    if !have_lmp("polygons_export_as_lammps_bodies_and_settle_on_a_floor") {
        return;
    }
    let x = 2.0 * 2f64.sqrt() * 1e-3; // half a rod: mid-rod
    let s = scene(json!({
        "version": 1, "gravity": [0, -9.81], "settings": {"dt": 1e-6},
        "materials": {"grain": {"density": 2500, "kn": 1e6, "kt": 285714.0, "friction": 0.5,
                                "restitution": 0.5}},
        "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "grain"}],
        "discs": [{"pos": [-x, 0.001], "radius": 0.001, "material": "grain"}],
        "polygons": [{"vertices": [[-0.001, -0.001], [0.001, -0.001], [0.001, 0.001],
                                   [-0.001, 0.001]],
                      "pos": [x, 0.001], "material": "grain", "rounding": 0.0002}]
    }));
    let w = build(&s).unwrap();
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 0.02,
            dump_every: 20_000,
        },
    )
    .unwrap();
    assert!(e.deck.contains("atom_style body rounded/polygon 1 4"));
    assert!(e.deck.contains("pair_style body/rounded/polygon"));
    assert_eq!(e.manifest.polygons, 1);
    assert_eq!(e.manifest.discs, 1);
    assert!(e.manifest.wall_atoms > 0, "the floor's rods");
    assert!(
        e.differences()
            .iter()
            .any(|d| d.contains("no Coulomb limit")),
        "{:?}",
        e.differences()
    );
    let dir = Scratch::new("bodies");
    e.write(&dir.0).unwrap();
    let text = lmp(&dir.0, "in.sand");
    assert!(text.contains("Loop time of"), "{text}");
    let dump = std::fs::read_to_string(dir.0.join("dump.sand")).unwrap();
    let last = dump.rsplit("ITEM: ATOMS").next().unwrap();
    let mut rows: Vec<Vec<f64>> = last
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(rows.len(), 2, "the two particles, not the rods");
    let (g, kn, mu) = (9.81, 1e6, 0.5);
    let (m_disc, m_square) = (2500.0 * std::f64::consts::PI * 1e-6, 2500.0 * 4e-6);
    let um = 1e-6;
    let disc_y = rows[0][3] * um;
    let square_y = rows[1][3] * um;
    let disc_sink = m_disc * g / (kn * (1.0 + mu));
    let square_sink = m_square * g / (2.0 * kn * (1.0 + mu));
    assert!(
        ((0.001 - disc_y) - disc_sink).abs() < 1e-3 * disc_sink,
        "disc at {disc_y}: sank {} against {disc_sink}",
        0.001 - disc_y
    );
    assert!(
        ((0.001 - square_y) - square_sink).abs() < 1e-3 * square_sink,
        "square at {square_y}: sank {} against {square_sink}",
        0.001 - square_y
    );
    // The masses are sand's.
    assert!((rows[0][10] - m_disc).abs() < 1e-9 * m_disc);
    assert!((rows[1][10] - m_square).abs() < 1e-9 * m_square);
}

/// A run LAMMPS did of an exported scene with polygons, replayed in sand: a square spinning
/// and gliding in free flight (no gravity, nothing to touch) beside a disc at rest. The
/// replay's world has the polygon where LAMMPS put it, in metres (the deck's micrometres
/// converted), at the angle `angle0 + omega t` and with the spin `omega` read from the
/// quaternions and angular momenta. Free rotation about a principal axis is integrated by
/// LAMMPS's nve/body to the dump's 10 digits over these 10,000 steps (`omega dt` = 5e-5):
/// the tolerances are those digits.
#[test]
fn lammps_body_dumps_replay_with_their_polygons() {
    if !have_lmp("lammps_body_dumps_replay_with_their_polygons") {
        return;
    }
    let s = scene(json!({
        "version": 1, "gravity": [0, 0], "settings": {"dt": 1e-6},
        "materials": {"grain": {"density": 2500, "kn": 1e6, "kt": 285714.0, "friction": 0.5,
                                "restitution": 0.5}},
        "discs": [{"pos": [-0.01, 0.0], "radius": 0.001, "material": "grain"}],
        "polygons": [{"vertices": [[-0.001, -0.001], [0.001, -0.001], [0.001, 0.001],
                                   [-0.001, 0.001]],
                      "pos": [0.0, 0.0], "angle": 0.3, "vel": [0.1, 0.0], "omega": 50.0,
                      "material": "grain", "rounding": 0.0002}]
    }));
    let w = build(&s).unwrap();
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 0.01,
            dump_every: 5_000,
        },
    )
    .unwrap();
    let dir = Scratch::new("body-replay");
    e.write(&dir.0).unwrap();
    lmp(&dir.0, "in.sand");
    let r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    assert_eq!(r.len(), 3, "frames at steps 0, 5000 and 10000");
    assert_eq!(r.outlines.len(), 1);
    for k in 0..3 {
        let t = r.time(k);
        let world = r.world(k).unwrap();
        let p = world.polygons();
        assert_eq!((p.len(), world.discs().len()), (1, 1), "frame {k}");
        let (x, angle) = (0.1 * t, 0.3 + 50.0 * t);
        assert!(
            (p.pos[0].x - x).abs() < 1e-12,
            "frame {k}: x {}",
            p.pos[0].x
        );
        assert!(p.pos[0].y.abs() < 1e-12, "frame {k}: y {}", p.pos[0].y);
        assert!(
            (p.angle[0] - angle).abs() < 1e-8,
            "frame {k}: angle {} against {angle}",
            p.angle[0]
        );
        assert!(
            (p.omega[0] - 50.0).abs() < 1e-6,
            "frame {k}: {}",
            p.omega[0]
        );
        assert!((world.discs().pos[0].x + 0.01).abs() < 1e-12);
    }
}

/// sand's own LAMMPS dump of a world with polygons (an atom per polygon with `angle sides`,
/// the outlines in polygons.csv) replays: every frame's world has the polygons where the run
/// had them, to the dump's digits (Rust's shortest round-trip form: exact).
#[test]
fn sands_polygon_dump_replays() {
    let s = scene(json!({
        "version": 1, "gravity": [0, -9.81], "settings": {"dt": 1e-6},
        "materials": {"grain": {"density": 2500, "kn": 1e6, "kt": 285714.0, "friction": 0.5,
                                "restitution": 0.5}},
        "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "grain"}],
        "discs": [{"pos": [-0.004, 0.0015], "radius": 0.001, "material": "grain"}],
        "polygons": [{"vertices": [[-0.001, -0.001], [0.001, -0.001], [0.0012, 0.001],
                                   [-0.001, 0.0013]],
                      "pos": [0.0, 0.0015], "omega": 20.0, "material": "grain",
                      "rounding": 0.0002}]
    }));
    let dir = Scratch::new("sand-polygon-dump");
    let mut w = build(&s).unwrap();
    let mut frames = Frames::new(&dir.0, FrameFormat::Lammps, false).unwrap();
    let mut truth = Vec::new();
    for _ in 0..3 {
        frames.write(&w).unwrap();
        let p = w.polygons();
        truth.push((p.pos[0], p.angle[0], p.omega[0]));
        w.advance(2_000).unwrap();
    }
    drop(frames);
    let mut r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    assert_eq!(r.outlines.len(), 1, "the outline from polygons.csv");
    r.set_scene(s).unwrap();
    for (k, (pos, angle, omega)) in truth.into_iter().enumerate() {
        let world = r.world(k).unwrap();
        let p = world.polygons();
        assert_eq!(p.len(), 1);
        assert_eq!(
            (p.pos[0], p.angle[0], p.omega[0]),
            (pos, angle, omega),
            "frame {k}"
        );
        assert_eq!(world.discs().len(), 1);
    }
}

/// A LAMMPS run of an exported scene with polygons, replayed from the export folder without
/// the scene (scene.json removed: the data file, deck, dump and manifest only). The outlines
/// come from the data file's bodies: in the first frame each is the scene's polygon where the
/// scene put it; in every frame each outline moved in by its rounding is the core LAMMPS
/// itself placed (`compute body/local`), vertex for vertex. Tolerance: the dumps print 10
/// significant digits (`%.10g`), so each printed number is within 5e-10 of itself relative;
/// LAMMPS's vertex and the replay's centroid each carry that (`5e-10 (|x_L| + |x|)`), and the
/// replay's angle comes from two quaternions whose components (at most 1) are each within
/// 5e-10: the angle `2 atan2(z, w)` of `q q0^-1` within 8e-9 rad, times the vertex's distance
/// `R` from the centroid. The data file's shortest round-trip decimals add nothing.
#[test]
fn lammps_body_dumps_replay_their_polygons_without_the_scene() {
    if !have_lmp("lammps_body_dumps_replay_their_polygons_without_the_scene") {
        return;
    }
    let dir = Scratch::new("body-no-scene");
    let s = lammps_common::polygon_run(&dir.0);
    let r = Replay::open(std::slice::from_ref(&dir.0)).unwrap();
    assert!(r.scene.is_none(), "the scene file was removed");
    let w = build(&s).unwrap();
    let p = w.polygons();
    assert_eq!(r.outlines.len(), p.len(), "the outlines from data.sand");
    assert_eq!(r.len(), 4, "frames at steps 0, 2000, 4000 and 6000");
    let unit = r.manifest.as_ref().unwrap().length_unit.unwrap();
    let theirs = lammps_common::lammps_vertices(&dir.0.join(lammps_common::VERTS_FILE), unit);
    assert_eq!(theirs.len(), r.len());

    // The first frame: the scene's polygons, with the vertices the user gave.
    let f0 = r.frame(0).unwrap();
    let mut polygons = 0;
    for i in 0..f0.len() {
        let Some(outline) = r.outline_at(&f0, i) else {
            continue;
        };
        let k = f0.id[i] as usize - w.discs().len() - 1;
        let rot = sand::sim::DVec2::from_angle(p.angle[k]);
        let want: Vec<_> = p.shape[k]
            .vertices()
            .iter()
            .map(|v| p.pos[k] + rot.rotate(*v))
            .collect();
        assert_eq!(outline.len(), want.len(), "polygon {k}");
        for (a, b) in outline.iter().zip(&want) {
            // The dump's centroid, 10 digits; the angle is the export's exactly at frame 0.
            assert!(
                a.distance(*b) <= 5e-10 * p.pos[k].length() + 1e-15,
                "polygon {k}: {a} against {b}"
            );
        }
        polygons += 1;
    }
    assert_eq!(polygons, 5);

    let mut turned = 0.0f64;
    for (k, (step, lammps)) in theirs.iter().enumerate() {
        let f = r.frame(k).unwrap();
        assert_eq!(*step, f.step, "frame {k}");
        let mut seen = 0;
        for i in 0..f.len() {
            let Some(outline) = r.outline_at(&f, i) else {
                continue;
            };
            let o = &r.outlines[r.polygon_of(f.id[i]).unwrap()];
            let size = o.vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
            let core = sand::sim::polygon::clip::offset_inward(&outline, o.rounding, 1e-12 * size);
            let want = &lammps[&f.id[i]];
            assert_eq!(core.len(), want.len(), "frame {k}, atom {}", f.id[i]);
            for v in want {
                // offset_inward may start the cycle at another vertex: the nearest one.
                let near = core
                    .iter()
                    .map(|c| c.distance(*v))
                    .fold(f64::INFINITY, f64::min);
                let tol = 5e-10 * (v.length() + f.pos[i].length()) + 8e-9 * size;
                assert!(
                    near <= tol,
                    "frame {k}, atom {}: LAMMPS's vertex {v} is {near} m from the replay's \
                     (tolerance {tol})",
                    f.id[i]
                );
            }
            turned =
                turned.max((f.angle.as_ref().unwrap()[i] - f0.angle.as_ref().unwrap()[i]).abs());
            seen += 1;
        }
        assert_eq!(seen, 5, "frame {k}: every polygon");
    }
    // The check covers the rotations: the polygons turned by far more than the tolerance.
    assert!(turned > 0.1, "the largest turn {turned} rad");
}
