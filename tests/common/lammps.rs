//! LAMMPS for the tests that run it (tests/lammps.rs, tests/lammps_replay_gui.rs): whether
//! `lmp` is here, a run of a deck, and a small scene with polygons exported as bodies and run
//! with LAMMPS's own vertices dumped beside its frames, for the replay to be checked against.
#![allow(dead_code)]

use glam::DVec2;
use sand::io::lammps_export::{ExportOptions, SCENE_FILE, export};
use sand::scene::{Scene, build};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// True when `lmp` runs here; prints that the test skipped otherwise.
pub fn have_lmp(test: &str) -> bool {
    let ok = Command::new("lmp")
        .arg("-h")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("{test}: skipped, `lmp` is not installed (apt-get install -y lammps)");
    }
    ok
}

/// Runs `lmp -in deck` in `dir`; returns the screen output, or panics with it.
pub fn lmp(dir: &Path, deck: &str) -> String {
    let out = Command::new("lmp")
        .args(["-in", deck, "-log", "log.lammps", "-nocite"])
        .current_dir(dir)
        .output()
        .expect("lmp runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !text.contains("ERROR"),
        "lmp -in {deck} in {} failed:\n{}",
        dir.display(),
        text.lines()
            .rev()
            .take(30)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n")
    );
    text
}

/// LAMMPS's own vertices of the polygon run, beside its frames ([`polygon_run`]).
pub const VERTS_FILE: &str = "verts.sand";

/// Steps between the frames of [`polygon_run`].
pub const POLYGON_RUN_EVERY: u64 = 2_000;

/// Five polygons (a triangle, a square, a pentagon, an irregular quadrilateral and a hexagon,
/// two of them rounded more than the default) and a disc thrown down and spinning onto a
/// floor: within the 6,000 steps of [`polygon_run`] they land, knock and turn.
pub fn polygon_scene() -> Scene {
    let poly = |vertices: serde_json::Value, x: f64, omega: f64| {
        json!({"vertices": vertices, "pos": [x, 0.0025], "vel": [0.05, -0.4],
               "omega": omega, "material": "grain"})
    };
    let mut square = poly(
        json!([
            [-0.001, -0.001],
            [0.001, -0.001],
            [0.001, 0.001],
            [-0.001, 0.001]
        ]),
        0.0025,
        -40.0,
    );
    square["rounding"] = json!(0.0002);
    let mut quad = poly(
        json!([
            [-0.0012, -0.0008],
            [0.001, -0.001],
            [0.0013, 0.0009],
            [-0.0009, 0.0011]
        ]),
        0.0075,
        30.0,
    );
    quad["rounding"] = json!(0.0003);
    let s = json!({
        "version": 1, "gravity": [0, -9.81], "settings": {"dt": 1e-6},
        "materials": {"grain": {"density": 2500, "kn": 1e6, "kt": 285714.0, "friction": 0.5,
                                "restitution": 0.5}},
        "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "grain"}],
        "discs": [{"pos": [0.0125, 0.0025], "radius": 0.001, "vel": [-0.05, -0.4],
                   "material": "grain"}],
        "polygons": [
            poly(json!([[-0.0012, -0.0009], [0.0012, -0.0009], [0.0, 0.0013]]), 0.0, 50.0),
            square,
            poly(json!([[0.001, 0.0], [0.000309, 0.000951], [-0.000809, 0.000588],
                        [-0.000809, -0.000588], [0.000309, -0.000951]]), 0.005, -20.0),
            quad,
            poly(json!([[0.001, 0.0], [0.0005, 0.000866], [-0.0005, 0.000866], [-0.001, 0.0],
                        [-0.0005, -0.000866], [0.0005, -0.000866]]), 0.01, 25.0)
        ]
    });
    serde_json::from_value(s).expect("the polygon scene parses")
}

/// [`polygon_scene`] exported into `dir` for 6,000 steps (a frame every
/// [`POLYGON_RUN_EVERY`]) and run by `lmp`, with one thing added to the deck that is not the
/// export's: LAMMPS's own vertices of the bodies (`compute body/local`, `dump local`), at the
/// frames' steps and digits, into [`VERTS_FILE`]. The scene file is then removed: what is left
/// is what a user has who kept LAMMPS's files (data file, deck, dump and manifest). Returns the
/// scene.
pub fn polygon_run(dir: &Path) -> Scene {
    let s = polygon_scene();
    let w = build(&s).unwrap();
    let e = export(
        &s,
        &w,
        &ExportOptions {
            duration_s: 6_000.0 * w.settings().dt,
            dump_every: POLYGON_RUN_EVERY,
        },
    )
    .unwrap();
    assert_eq!(e.manifest.polygons, 5);
    e.write(dir).unwrap();
    let deck = std::fs::read_to_string(dir.join("in.sand")).unwrap();
    let at = deck.rfind("\nrun ").expect("the deck ends with its run");
    let verts = format!(
        "\ncompute verts particles body/local id 1 2 3\n\
         dump verts particles local {POLYGON_RUN_EVERY} {VERTS_FILE} index c_verts[1] \
         c_verts[2] c_verts[3] c_verts[4]\n\
         dump_modify verts format float %.10g"
    );
    let deck = format!("{}{verts}{}", &deck[..at], &deck[at..]);
    std::fs::write(dir.join("in.sand"), deck).unwrap();
    lmp(dir, "in.sand");
    std::fs::remove_file(dir.join(SCENE_FILE)).unwrap();
    s
}

/// The frames of a `dump local` of `compute body/local id 1 2 3` (in the length unit
/// `unit`, m): by frame, its step and each body's vertices in order, in metres.
pub fn lammps_vertices(path: &Path, unit: f64) -> Vec<(u64, BTreeMap<u64, Vec<DVec2>>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut out = Vec::new();
    while let Some(l) = lines.next() {
        assert_eq!(l, "ITEM: TIMESTEP", "{}", path.display());
        let step = lines.next().unwrap().trim().parse().unwrap();
        assert_eq!(lines.next(), Some("ITEM: NUMBER OF ENTRIES"));
        let n: usize = lines.next().unwrap().trim().parse().unwrap();
        assert!(lines.next().unwrap().starts_with("ITEM: BOX BOUNDS"));
        lines.by_ref().take(3).for_each(drop);
        assert!(lines.next().unwrap().starts_with("ITEM: ENTRIES"));
        let mut bodies: BTreeMap<u64, Vec<DVec2>> = BTreeMap::new();
        for l in lines.by_ref().take(n) {
            let w: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
            bodies
                .entry(w[1] as u64)
                .or_default()
                .push(DVec2::new(w[2], w[3]) * unit);
        }
        out.push((step, bodies));
    }
    out
}
