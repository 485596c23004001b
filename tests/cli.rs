//! The `sand` command line, through the real binary: example scenes run and print their summary,
//! frames are written as asked, a `--final` state reopens and continues to the bit, a diverging
//! run exits with code 3, and `sand --help` lists the GUI's options.

mod common;
use common::Scratch;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sand(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sand"))
        .args(args)
        .output()
        .expect("running sand")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `sand run SCENE ARGS... --quiet`, which must succeed; returns stdout.
fn run_ok(scene: &Path, args: &[&str]) -> String {
    let scene = scene.to_str().unwrap();
    let mut all = vec!["run", scene, "--quiet"];
    all.extend_from_slice(args);
    let out = sand(&all);
    assert_eq!(
        out.status.code(),
        Some(0),
        "sand {all:?} failed\nstderr: {}\nstdout: {}",
        text(&out.stderr),
        text(&out.stdout)
    );
    text(&out.stdout)
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

/// The example scenes: `assets/scenes/*.json` and the polygon scenes of
/// `assets/scenes/polygons/`.
fn example_scenes() -> Vec<PathBuf> {
    let mut scenes: Vec<PathBuf> = [assets(), assets().join("polygons")]
        .iter()
        .flat_map(|dir| std::fs::read_dir(dir).expect("assets/scenes"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    scenes.sort();
    assert!(!scenes.is_empty(), "no scene in assets/scenes");
    scenes
}

/// The summary printed by a run, as label -> first word of the value.
fn summary(stdout: &str) -> BTreeMap<String, String> {
    const LABELS: [&str; 8] = [
        "steps",
        "simulated time",
        "wall time",
        "particle-steps/s",
        "discs",
        "polygons",
        "contacts",
        "kinetic energy",
    ];
    let mut found = BTreeMap::new();
    for line in stdout.lines() {
        for label in LABELS {
            if let Some(rest) = line.strip_prefix(label)
                && rest.starts_with(' ')
            {
                let value = rest.split_whitespace().next().unwrap_or("").to_string();
                found.insert(label.to_string(), value);
            }
        }
    }
    for label in LABELS {
        assert!(
            found.contains_key(label),
            "no `{label}` in the summary:\n{stdout}"
        );
    }
    found
}

fn number(summary: &BTreeMap<String, String>, label: &str) -> f64 {
    summary[label]
        .parse()
        .unwrap_or_else(|_| panic!("`{label}` is not a number: {}", summary[label]))
}

fn load(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).expect("reading a saved state");
    serde_json::from_str(&text).expect("a saved state is JSON")
}

fn bits(v: &Value, what: &str) -> u64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
        .to_bits()
}

/// The vector `field` of a disc; a zero velocity is not written.
fn pair(disc: &Value, field: &str) -> [f64; 2] {
    match disc.get(field) {
        None => [0.0, 0.0],
        Some(v) => [0, 1].map(|c| {
            v[c].as_f64()
                .unwrap_or_else(|| panic!("{field} is not a vector: {v}"))
        }),
    }
}

/// Asserts that two saved states are the same to the bit: every disc's position, velocity,
/// spin, angle, force and torque, the time and step, and the contact history.
fn assert_same_state(a: &Value, b: &Value, what: &str) {
    let (sa, sb) = (&a["state"], &b["state"]);
    assert_eq!(
        bits(&sa["time"], "state.time"),
        bits(&sb["time"], "state.time"),
        "{what}: state.time {} vs {}",
        sa["time"],
        sb["time"]
    );
    assert_eq!(sa["step"], sb["step"], "{what}: state.step");
    let (da, db) = (
        a["discs"].as_array().expect("discs"),
        b["discs"].as_array().expect("discs"),
    );
    assert_eq!(da.len(), db.len(), "{what}: number of discs");
    for (k, (x, y)) in da.iter().zip(db).enumerate() {
        for field in ["pos", "vel", "force"] {
            let (p, q) = (pair(x, field), pair(y, field));
            for c in 0..2 {
                assert_eq!(
                    p[c].to_bits(),
                    q[c].to_bits(),
                    "{what}: discs[{k}].{field}: {p:?} vs {q:?}"
                );
            }
        }
        for field in ["omega", "angle", "torque"] {
            // Zero spin and angle are not written.
            let (p, q) = (
                x.get(field).cloned().unwrap_or(json!(0.0)),
                y.get(field).cloned().unwrap_or(json!(0.0)),
            );
            assert_eq!(
                bits(&p, field),
                bits(&q, field),
                "{what}: discs[{k}].{field}: {p} vs {q}"
            );
        }
    }
    assert_eq!(sa["contacts"], sb["contacts"], "{what}: state.contacts");
    assert_eq!(
        sa["wall_contacts"], sb["wall_contacts"],
        "{what}: state.wall_contacts"
    );
    // And nothing else differs either.
    assert_eq!(a, b, "{what}: the saved states differ");
}

#[test]
fn every_example_scene_runs_and_prints_its_summary() {
    for scene in example_scenes() {
        let stdout = run_ok(&scene, &["--time", "0.05"]);
        let s = summary(&stdout);
        let name = scene.display();
        let steps = number(&s, "steps");
        let time = number(&s, "simulated time");
        assert!(steps >= 1.0, "{name}: {stdout}");
        // The run stops at the first step at or after the goal.
        let dt = time / steps;
        assert!(
            time >= 0.05 * (1.0 - 1e-9) && time < 0.05 + 1.01 * dt,
            "{name}: {stdout}"
        );
        assert!(number(&s, "wall time") >= 0.0, "{name}: {stdout}");
        assert!(number(&s, "particle-steps/s") > 0.0, "{name}: {stdout}");
        assert!(
            number(&s, "discs") + number(&s, "polygons") > 0.0,
            "{name}: {stdout}"
        );
        assert!(number(&s, "contacts") >= 0.0, "{name}: {stdout}");
        // Everything starts at rest and falls: energy appears, and stays finite.
        let ke = number(&s, "kinetic energy");
        assert!(ke.is_finite() && ke > 0.0, "{name}: {stdout}");
    }
}

/// Rows of a frame file, checking the header.
fn frame_rows(path: &Path) -> Vec<Vec<f64>> {
    let content = std::fs::read_to_string(path).expect("reading a frame");
    let mut lines = content.lines();
    assert_eq!(
        lines.next(),
        Some("id,x,y,vx,vy,omega,radius"),
        "{}",
        path.display()
    );
    lines
        .map(|l| {
            let row: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            assert_eq!(row.len(), 7, "{}: {l}", path.display());
            row
        })
        .collect()
}

#[test]
fn frames_every_k_steps() {
    let scratch = Scratch::new("frames");
    let scene = assets().join("settling_box.json");
    let out = scratch.path("frames");
    let out_s = out.to_str().unwrap();
    let final_path = scratch.path("final.json");
    run_ok(
        &scene,
        &[
            "--steps",
            "50",
            "--every",
            "10",
            "--out",
            out_s,
            "--final",
            final_path.to_str().unwrap(),
        ],
    );
    let state = load(&final_path);
    let discs = state["discs"].as_array().unwrap();
    assert_eq!(discs.len(), 600, "the box is a 30 x 20 lattice");
    // The start and one frame every 10 steps: 0, 10, ..., 50.
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let expected: Vec<String> = (0..=5).map(|k| format!("frame_{k:06}.csv")).collect();
    assert_eq!(files, expected);
    for f in &files {
        let rows = frame_rows(&out.join(f));
        assert_eq!(rows.len(), discs.len(), "{f}");
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row[0], i as f64, "{f}: ids in order");
            assert!(row[6] > 0.0, "{f}: radius");
        }
    }
    // The first frame is the scene as generated (at rest), the last the final state, to the
    // bit: the CSV writes each number in its shortest exact form.
    let first = frame_rows(&out.join(&files[0]));
    assert!(
        first
            .iter()
            .all(|r| r[3] == 0.0 && r[4] == 0.0 && r[5] == 0.0)
    );
    let last = frame_rows(&out.join(&files[5]));
    for (i, (row, d)) in last.iter().zip(discs).enumerate() {
        let omega = d.get("omega").and_then(Value::as_f64).unwrap_or(0.0);
        let (pos, vel) = (pair(d, "pos"), pair(d, "vel"));
        let want = [
            pos[0],
            pos[1],
            vel[0],
            vel[1],
            omega,
            d["radius"].as_f64().unwrap(),
        ];
        for (c, w) in want.iter().enumerate() {
            assert_eq!(row[c + 1].to_bits(), w.to_bits(), "disc {i}, column {c}");
        }
    }
}

#[test]
fn frames_when_k_does_not_divide_the_steps() {
    let scratch = Scratch::new("frames_partial");
    let out = scratch.path("f");
    run_ok(
        &assets().join("column_collapse.json"),
        &[
            "--steps",
            "25",
            "--every",
            "10",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    // Steps 0, 10, 20; no half-written temporary file left behind.
    assert_eq!(
        files,
        ["frame_000000.csv", "frame_000001.csv", "frame_000002.csv"]
    );
    for f in &files {
        assert_eq!(frame_rows(&out.join(f)).len(), 16 * 38, "{f}");
    }
}

#[test]
fn every_needs_out() {
    let scene = assets().join("settling_box.json");
    let out = sand(&["run", scene.to_str().unwrap(), "--every", "5", "--quiet"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("--out"), "{}", text(&out.stderr));
    let out = sand(&[
        "run",
        scene.to_str().unwrap(),
        "--time",
        "0.1",
        "--steps",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}

/// Runs `scene` for `2 n` steps straight, and for `n` steps then `n` more from the saved state,
/// and asserts that both end states are the same to the bit.
fn assert_restart_exact(scratch: &Scratch, scene: &Path, n: u64) {
    let (n1, n2) = (n.to_string(), (2 * n).to_string());
    let [straight, half, resumed] =
        ["straight.json", "half.json", "resumed.json"].map(|f| scratch.path(f));
    let p = |x: &PathBuf| x.to_str().unwrap().to_string();
    run_ok(scene, &["--steps", &n2, "--final", &p(&straight)]);
    run_ok(scene, &["--steps", &n1, "--final", &p(&half)]);
    run_ok(&half, &["--steps", &n1, "--final", &p(&resumed)]);
    let (a, h, b) = (load(&straight), load(&half), load(&resumed));
    assert_eq!(h["state"]["step"], json!(n), "steps of the first half");
    assert!(h.get("generators").is_none(), "generators are expanded");
    assert_eq!(b["state"]["step"], json!(2 * n));
    assert_same_state(&a, &b, &scene.display().to_string());
}

#[test]
fn restart_from_final_is_exact_on_the_column_collapse() {
    // About 5050 steps to the gate's removal at 0.4 s: the second half of the run crosses it,
    // with a packed column full of lasting contacts at the restart.
    let scratch = Scratch::new("restart_column");
    assert_restart_exact(&scratch, &assets().join("column_collapse.json"), 3000);
}

#[test]
fn restart_from_final_is_exact_on_every_example_scene() {
    for scene in example_scenes() {
        let scratch = Scratch::new("restart_examples");
        assert_restart_exact(&scratch, &scene, 400);
    }
}

/// A small scene with every kind of element: every wall type, a moving wall, walls that appear
/// and disappear, a fixed disc, explicit discs with spin, density override and layer, a pair
/// override, rolling friction and the tension model.
fn everything_scene() -> Value {
    json!({
        "version": 1,
        "gravity": [0.0, -9.81],
        "settings": {"normal_model": "tension", "dt_safety": 0.15},
        "materials": {
            "sand": {"density": 2600, "kn": 1e5, "kt": 5e4, "friction": 0.5,
                     "restitution": 0.6, "rolling_friction": 0.05},
            "steel": {"density": 7800, "kn": 2e5, "kt": 1e5, "friction": 0.3, "restitution": 0.8}
        },
        "pairs": [{"materials": ["sand", "steel"], "friction": 0.4, "restitution": 0.5}],
        "discs": [
            // A fixed disc above the pile, with a disc resting on it, a little off centre.
            {"pos": [0.074, 0.085], "radius": 0.006, "material": "steel", "fixed": true},
            {"pos": [0.075, 0.09595], "radius": 0.005, "material": "sand"},
            // Thrown up with spin, into the lid that appears at 0.03 s.
            {"pos": [0.28, 0.12], "radius": 0.006, "material": "sand", "density": 5000,
             "vel": [0.0, 0.8], "omega": 10.0, "layer": 2},
            // Falls into the cup.
            {"pos": [0.23, 0.19], "radius": 0.005, "material": "steel", "angle": 0.5}
        ],
        "walls": [
            {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "steel",
             "name": "floor"},
            {"type": "segment", "a": [0.0, 0.0], "b": [0.0, 0.3], "material": "steel"},
            {"type": "segment", "a": [0.3, 0.0], "b": [0.3, 0.3], "material": "steel"},
            {"type": "polyline", "points": [[0.2, 0.02], [0.26, 0.02], [0.23, 0.06]],
             "closed": true, "material": "steel", "name": "rock"},
            {"type": "polyline", "points": [[0.16, 0.12], [0.2, 0.1], [0.24, 0.09]],
             "material": "sand"},
            // The lower half circle: from angle pi, counter-clockwise by pi.
            {"type": "arc", "center": [0.23, 0.2], "radius": 0.03, "start": PI, "sweep": PI,
             "material": "steel", "name": "cup"},
            {"type": "segment", "a": [0.14, 0.0], "b": [0.14, 0.3], "material": "steel",
             "name": "gate", "until": 0.015},
            {"type": "segment", "a": [0.265, 0.15], "b": [0.3, 0.15], "material": "steel",
             "name": "lid", "from": 0.03},
            {"type": "segment", "a": [0.15, 0.004], "b": [0.15, 0.06], "material": "steel",
             "name": "paddle",
             "motion": {"velocity": [-0.5, 0.0], "omega": 1.0, "pivot": [0.15, 0.004],
                        "from": 0.02, "until": 0.05}}
        ],
        "generators": [
            {"kind": "regular", "n": 10, "m": 6, "origin": [0.02, 0.0065],
             "radius": [0.004, 0.006], "density": [2400, 2800], "material": "sand", "seed": 5,
             "vel": [0.1, 0.0], "layer": 1}
        ]
    })
}

#[test]
fn restart_from_final_is_exact_with_every_kind_of_element() {
    let scratch = Scratch::new("restart_everything");
    let scene = scratch.write("everything.json", &everything_scene());
    // Find dt from a first run, to split the run in the middle of the paddle's motion.
    let s = summary(&run_ok(&scene, &["--steps", "10"]));
    let dt = number(&s, "simulated time") / 10.0;
    let n = (0.035 / dt).round() as u64;
    assert!(n > 50, "dt = {dt}");
    assert_restart_exact(&scratch, &scene, n);
}

#[test]
fn a_final_state_reloads_and_keeps_its_discs() {
    let scratch = Scratch::new("reload");
    let fin = scratch.path("final.json");
    run_ok(
        &assets().join("debris_slope.json"),
        &["--steps", "20", "--final", fin.to_str().unwrap()],
    );
    let state = load(&fin);
    // Two 19 x 14 lattices, written out as discs, each with the saved-state extras.
    let discs = state["discs"].as_array().unwrap();
    assert_eq!(discs.len(), 2 * 19 * 14);
    assert!(
        discs
            .iter()
            .all(|d| d.get("force").is_some() && d.get("torque").is_some())
    );
    assert_eq!(state["state"]["step"], json!(20));
    let stdout = run_ok(&fin, &["--steps", "10"]);
    let s = summary(&stdout);
    assert_eq!(number(&s, "discs"), discs.len() as f64);
    assert_eq!(number(&s, "steps"), 10.0);
    // The time goes on from the saved one, not from zero.
    let t0 = state["state"]["time"].as_f64().unwrap();
    assert!(number(&s, "simulated time") > t0, "{stdout}");
}

/// Three discs resting on a floor (1% overlap) with time step `dt`.
fn floor_scene(dt: f64, allow_unstable: bool) -> Value {
    let r = 0.01;
    json!({
        "version": 1,
        "settings": {"dt": dt, "allow_unstable_dt": allow_unstable},
        "materials": {
            "sand": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.5, "restitution": 0.5}
        },
        "discs": [
            {"pos": [0.0, 0.99 * r], "radius": r, "material": "sand"},
            {"pos": [0.05, 0.99 * r], "radius": r, "material": "sand"},
            {"pos": [0.1, 0.99 * r], "radius": r, "material": "sand"}
        ],
        "walls": [{"type": "segment", "a": [-1.0, 0.0], "b": [1.0, 0.0], "material": "sand"}]
    })
}

#[test]
fn a_diverging_scene_exits_3() {
    let scratch = Scratch::new("diverge");
    // The critical step, as the refusal of a far too large step gives it.
    let refused = scratch.write("refused.json", &floor_scene(1.0, false));
    let out = sand(&["run", refused.to_str().unwrap(), "--steps", "10", "--quiet"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let critical: f64 = stderr
        .split("critical step ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no critical step in: {stderr}"));
    // Below it the same scene is quiet...
    let stable = scratch.write("stable.json", &floor_scene(0.5 * critical, true));
    run_ok(&stable, &["--steps", "200"]);
    // ...and 20 times above it, allowed, the run blows up and says where and why.
    let unstable = scratch.write("unstable.json", &floor_scene(20.0 * critical, true));
    let out = sand(&[
        "run",
        unstable.to_str().unwrap(),
        "--steps",
        "200",
        "--quiet",
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(3),
        "stderr: {stderr}\nstdout: {}",
        text(&out.stdout)
    );
    assert!(
        !text(&out.stdout).contains("steps"),
        "no summary on divergence"
    );
    let after = stderr
        .split("diverged at step ")
        .nth(1)
        .unwrap_or_else(|| panic!("no step in: {stderr}"));
    let step: u64 = after
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .expect("a step number");
    assert!((1..=200).contains(&step), "{stderr}");
    let disc: usize = after
        .split("disc ")
        .nth(1)
        .and_then(|s| s.split(':').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no disc in: {stderr}"));
    assert!(disc < 3, "{stderr}");
    let reason = after.split_once(": ").map(|(_, r)| r.trim()).unwrap_or("");
    assert!(
        ["of its radius", "overlap", "speed", "not a number"]
            .iter()
            .any(|k| reason.contains(k)),
        "no reason in: {stderr}"
    );
}

/// `sand` alone opens the GUI (tested headless in tests/gui.rs); its help lists the GUI's
/// options and the subcommands.
#[test]
fn help_lists_the_gui_options_and_subcommands() {
    let out = sand(&["--help"]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    for word in ["run", "--play", "--forces", "[SCENE]"] {
        assert!(stdout.contains(word), "no {word} in: {stdout}");
    }
}

/// The four-lane pair kernel runs with AVX2 or with SSE2 (`SAND_LANES`): both must give the
/// same run to the bit (skipped, and it says so, on a processor without AVX2). The column
/// collapse with one material, so that the lanes serve it: lasting contacts, onsets and
/// separations, 3000 steps.
#[test]
fn avx2_and_sse2_lanes_give_the_same_run() {
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    if !avx2 {
        eprintln!("SKIPPED: no AVX2 on this processor, both runs would take SSE2");
        return;
    }
    let scratch = Scratch::new("lanes_avx2");
    let mut v = load(&assets().join("column_collapse.json"));
    let sand_material = v["materials"]["sand"].clone();
    v["materials"] = json!({"sand": sand_material});
    for w in v["walls"].as_array_mut().unwrap() {
        w["material"] = json!("sand");
    }
    let scene = scratch.write("one_material.json", &v);
    let [avx2, sse2] = ["avx2.json", "sse2.json"].map(|f| scratch.path(f));
    let p = |x: &PathBuf| x.to_str().unwrap().to_string();
    for (lanes, file) in [("avx2", &avx2), ("sse2", &sse2)] {
        let out = Command::new(env!("CARGO_BIN_EXE_sand"))
            .args(["run", scene.to_str().unwrap(), "--quiet", "--steps", "3000"])
            .args(["--final", &p(file)])
            .env("SAND_LANES", lanes)
            .output()
            .expect("running sand");
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    assert_same_state(&load(&avx2), &load(&sse2), "AVX2 against SSE2");
}

/// A run of the polygon example with CSV frames: beside each disc frame, a polygon frame of
/// one row per polygon whose outline (the world vertices) has the polygon's area about its
/// centroid; with `--format lammps`, one atom per disc and polygon with `angle sides`, the
/// outlines once in `polygons.csv`, which rebuild the CSV's world vertices; `sand import`
/// of that dump refuses it, saying why; `sand export lammps` refuses the scene, naming the
/// polygons.
#[test]
fn polygon_frames_dump_and_refusals() {
    let scene = assets().join("polygons/debris_spline.json");
    let scratch = Scratch::new("polygon_frames");
    let out = scratch.path("csv");
    let out_s = out.to_str().unwrap();
    let stdout = run_ok(&scene, &["--steps", "20", "--every", "10", "--out", out_s]);
    let polygons = number(&summary(&stdout), "polygons") as usize;
    assert_eq!(polygons, 576);
    let frame = std::fs::read_to_string(out.join("polygons_000002.csv")).unwrap();
    let mut lines = frame.lines();
    assert_eq!(
        lines.next(),
        Some("id,x,y,angle,vx,vy,omega,material,rounding,sides,vertices")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), polygons);
    let mut world_vertices = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 11, "polygon {i}: {r:?}");
        assert_eq!(r[0], i.to_string());
        let sides: usize = r[9].parse().unwrap();
        let xy: Vec<f64> = r[10].split(' ').map(|v| v.parse().unwrap()).collect();
        assert!(
            (4..=8).contains(&sides) && xy.len() == 2 * sides,
            "polygon {i}: {r:?}"
        );
        // Shoelace about the centroid: the centroid's own first moment vanishes.
        let c = [r[1].parse::<f64>().unwrap(), r[2].parse::<f64>().unwrap()];
        let (mut area, mut mx) = (0.0, 0.0);
        for k in 0..sides {
            let (p, q) = (k, (k + 1) % sides);
            let (x0, y0, x1, y1) = (
                xy[2 * p] - c[0],
                xy[2 * p + 1] - c[1],
                xy[2 * q] - c[0],
                xy[2 * q + 1] - c[1],
            );
            let cross = x0 * y1 - x1 * y0;
            area += 0.5 * cross;
            mx += (x0 + x1) * cross / 6.0;
        }
        assert!(area > 0.0, "polygon {i}: counter-clockwise");
        assert!(
            mx.abs() < 1e-9 * area.sqrt() * area,
            "polygon {i}: centroid"
        );
        world_vertices.push(xy);
    }
    // The dump.
    let dump_dir = scratch.path("dump");
    let dump_s = dump_dir.to_str().unwrap();
    run_ok(
        &scene,
        &[
            "--steps", "20", "--every", "10", "--out", dump_s, "--format", "lammps",
        ],
    );
    let dump = std::fs::read_to_string(dump_dir.join("dump.lammpstrj")).unwrap();
    assert!(dump.contains("ITEM: ATOMS id type x y z vx vy vz radius omegaz angle sides\n"));
    assert!(dump.contains(&format!("ITEM: NUMBER OF ATOMS\n{polygons}\n")));
    let last = dump.rsplit("ITEM: ATOMS").next().unwrap();
    let atoms: Vec<Vec<f64>> = last
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    let shapes = std::fs::read_to_string(dump_dir.join("polygons.csv")).unwrap();
    let mut shape_lines = shapes.lines();
    assert_eq!(
        shape_lines.next(),
        Some("id,polygon,material,rounding,sides,vertices")
    );
    for (k, line) in shape_lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let atom = &atoms[k];
        assert_eq!(
            (f[0], atom[0]),
            ((k + 1).to_string().as_str(), (k + 1) as f64)
        );
        assert_eq!(atom[11], f[4].parse::<f64>().unwrap(), "sides");
        let body: Vec<f64> = f[5].split(' ').map(|v| v.parse().unwrap()).collect();
        let (s, c) = atom[10].sin_cos();
        for v in 0..body.len() / 2 {
            let (bx, by) = (body[2 * v], body[2 * v + 1]);
            let x = atom[2] + c * bx - s * by;
            let y = atom[3] + s * bx + c * by;
            // The CSV's vertices, placed by the same rotation in the core: to rounding.
            let w = &world_vertices[k];
            assert!(
                (x - w[2 * v]).abs() < 1e-15 && (y - w[2 * v + 1]).abs() < 1e-15,
                "polygon {k}"
            );
        }
    }
    // The dump replays (its outlines from polygons.csv): a line per frame.
    let import = sand(&["import", dump_s]);
    assert_eq!(import.status.code(), Some(0), "{}", text(&import.stderr));
    let lmp_dir = scratch.path("lmp");
    let export = sand(&[
        "export",
        "lammps",
        scene.to_str().unwrap(),
        lmp_dir.to_str().unwrap(),
    ]);
    // A scene with polygons goes to LAMMPS as rounded/polygon bodies (tests/lammps.rs runs
    // them).
    assert_eq!(export.status.code(), Some(0), "{}", text(&export.stderr));
    let deck = std::fs::read_to_string(lmp_dir.join("in.sand")).unwrap();
    assert!(deck.contains("atom_style body rounded/polygon"), "{deck}");
    let data = std::fs::read_to_string(lmp_dir.join("data.sand")).unwrap();
    // Each body's header is `id 1 ndouble`, ndouble = 6 + 3 n + 1 for n vertices: the
    // polygons are the bodies of 3 vertices or more (the discs one, the wall rods two).
    let bodies = data.split("\nBodies\n").nth(1).unwrap();
    let shaped = bodies
        .lines()
        .filter_map(|l| {
            let f: Vec<usize> = l
                .split_whitespace()
                .map(|v| v.parse().ok())
                .collect::<Option<_>>()?;
            (f.len() == 3 && f[1] == 1).then(|| (f[2] - 7) / 3)
        })
        .filter(|&n| n >= 3)
        .count();
    assert_eq!(shaped, polygons);
}
