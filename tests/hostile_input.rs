//! The bad input that hung, panicked or ate the machine (issue 15), through the real binary and
//! the library: each case is refused (exit 2, the element named) or runs, in bounded time and
//! memory. The memory of a child `sand` is bounded by `ulimit -v` (a hard limit of the kernel,
//! the same on a loaded machine): past it an allocation fails and the process aborts, which
//! the exit code shows.

use glam::DVec2;
use sand::scene::{Scene, build};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Virtual memory allowed to a child `sand` (KiB): 1.5 GiB, room for the threads' reserved
/// arenas and a scene of 10,000 discs, far below the gigabytes of the cases when they failed.
const CHILD_KIB: u64 = 1_536 * 1024;

struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new(name: &str) -> Self {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "sand-hostile-{}-{}-{name}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        Self { dir }
    }

    fn path(&self, file: &str) -> PathBuf {
        self.dir.join(file)
    }

    fn write(&self, file: &str, v: &Value) -> PathBuf {
        let p = self.path(file);
        std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
        p
    }

    fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// `sand ARGS` under the memory bound.
fn sand(args: &[&str]) -> Output {
    let mut script = format!("ulimit -v {CHILD_KIB}; exec \"$0\"");
    for k in 1..=args.len() {
        script.push_str(&format!(" \"${k}\""));
    }
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_sand"))
        .args(args)
        .output()
        .expect("running sand")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Checks exit 2 and every needle in stderr; returns stderr.
fn refused(o: &Output, needles: &[&str]) -> String {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "expected exit 2: {e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    e
}

fn materials() -> Value {
    json!({"m": {"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.5, "restitution": 0.5}})
}

fn one_disc() -> Value {
    json!({
        "version": 1,
        "materials": materials(),
        "discs": [{"pos": [0.0, 0.1], "radius": 0.01, "material": "m"}],
        "walls": [{"type": "segment", "a": [-1.0, 0.0], "b": [1.0, 0.0], "material": "m"}]
    })
}

fn run_scene(s: &Scratch, v: &Value, steps: &str) -> Output {
    let p = s.write("scene.json", v);
    sand(&[
        "--threads",
        "1",
        "run",
        p.to_str().unwrap(),
        "--steps",
        steps,
        "--quiet",
    ])
}

// ---------------------------------------------------------------- hangs and runaway memory

/// Its linearisation into cells was as long as the arc: 4.2 s for a radius of 1e6 m, never
/// ending for 1e308. Now an arc longer than the grid is checked against each disc.
#[test]
fn an_arc_of_huge_radius_builds_and_runs() {
    let s = Scratch::new("arc");
    for radius in [1e6, 1e308] {
        let mut v = one_disc();
        v["walls"] = json!([{"type": "arc", "center": [0, 0], "radius": radius, "start": 0,
                             "sweep": 1, "material": "m"}]);
        let o = run_scene(&s, &v, "20");
        assert_eq!(o.status.code(), Some(0), "radius {radius}: {}", stderr(&o));
    }
}

/// ... and it is still a wall: a disc resting on the top of an arc of radius 1e6 m is held.
#[test]
fn a_disc_on_an_arc_of_huge_radius_is_held() {
    let r = 1e6;
    let mut v = one_disc();
    v["walls"] = json!([{"type": "arc", "center": [0, -r], "radius": r,
                         "start": std::f64::consts::FRAC_PI_2 - 0.5, "sweep": 1, "material": "m"}]);
    v["discs"][0]["pos"] = json!([0.0, 0.0099]);
    let scene = Scene::from_json(&v.to_string()).unwrap();
    let mut w = build(&scene).unwrap();
    for _ in 0..2000 {
        w.step().unwrap();
    }
    // Static overlap m g / kn = 8.2e-6 m: the disc settles at 0.01 - 8.2e-6 above the arc's
    // top (the arc's sagitta over the disc's width, 5e-11 m, is far below it).
    let y = w.discs().pos[0].y;
    assert!(y > 0.0099 && y < 0.01, "y = {y}");
    assert_eq!(w.wall_contacts().len(), 1);
}

/// 20,000 discs on one point were 2e8 pairs listed one by one (3.4 GB, then an abort). They
/// are refused with the first pairs and a count, in linear memory.
#[test]
fn coincident_discs_are_refused_with_the_first_pairs_and_a_count() {
    let s = Scratch::new("coincident");
    let mut v = one_disc();
    v["generators"] = json!([{"kind": "regular", "n": 20000, "m": 1, "origin": [-1e308, 0],
                              "radius": [0.005, 0.005], "material": "m"}]);
    let e = refused(
        &run_scene(&s, &v, "20"),
        &["discs 1 and 2", "and at least", "more pairs"],
    );
    assert!(e.len() < 1500, "{} characters: {e}", e.len());
    // 2,000 equal discs behind a plane: at once.
    let mut v = one_disc();
    v["discs"] = json!(vec![
        json!({"pos": [0.0, 0.1], "radius": 0.01, "material": "m"});
        2000
    ]);
    v["walls"] = json!([{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "m"}]);
    refused(
        &run_scene(&s, &v, "20"),
        &["discs 0 and 1", "1999000 pairs"],
    );
}

/// The 20 M disc limit was per generator: ten of them in a 1.2 KB file aborted on allocation.
#[test]
fn the_disc_limit_holds_for_the_whole_scene() {
    let s = Scratch::new("total");
    let mut v = one_disc();
    let g = json!({"kind": "regular", "n": 4000, "m": 4000, "origin": [0, 1],
                   "radius": [0.001, 0.001], "material": "m"});
    v["generators"] = json!(vec![g; 10]);
    refused(
        &run_scene(&s, &v, "0"),
        &["generators", "160000001 discs", "limit of 20000000"],
    );
}

/// Gravity 1e10 on a 100 x 100 lattice on a floor listed every pair within a step's reach (5.3
/// GB, exit 3 after 11 s). The first step's drift breaks `max_step_motion`: the run stops
/// there, before the detection.
#[test]
fn a_diverging_run_stops_at_its_first_step_in_bounded_memory() {
    let s = Scratch::new("diverging");
    let mut v = one_disc();
    v["gravity"] = json!([0, 1e10]);
    v["discs"] = json!([]);
    v["generators"] = json!([{"kind": "dense", "n": 100, "m": 100, "origin": [0.005, 0.005],
                              "radius": [0.005, 0.005], "material": "m"}]);
    let o = run_scene(&s, &v, "1000");
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(e.contains("diverged at step 0 "), "{e}");
}

// ---------------------------------------------------------------- wrong answers

/// A normal of [0, 1e308] has an infinite length: the disc fell through the plane.
#[test]
fn a_plane_normal_of_any_finite_length_is_normalised() {
    for n in [1e308, 1e-200, 1.0] {
        let mut v = one_disc();
        v["walls"] = json!([{"type": "plane", "point": [0, 0], "normal": [0, n], "material": "m"}]);
        let mut w = build(&Scene::from_json(&v.to_string()).unwrap()).unwrap();
        for _ in 0..3000 {
            w.step().unwrap();
        }
        let y = w.discs().pos[0].y;
        assert!(y > 0.0099 && y < 0.01, "normal [0, {n}]: y = {y}");
    }
}

// ---------------------------------------------------------------- files

#[test]
fn a_scene_that_is_not_a_regular_file_is_refused() {
    refused(
        &sand(&["run", "/dev/zero", "--steps", "1"]),
        &["/dev/zero", "not a regular file"],
    );
    let s = Scratch::new("fifo");
    refused(
        &sand(&["run", s.dir.to_str().unwrap(), "--steps", "1"]),
        &["not a regular file"],
    );
    let fifo = s.path("fifo.json");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|st| st.success())
    {
        refused(
            &sand(&["run", fifo.to_str().unwrap(), "--steps", "1"]),
            &["not a regular file"],
        );
    }
}

#[test]
fn input_files_are_read_with_a_size_bound() {
    let s = Scratch::new("size");
    let p = s.path("big.json");
    std::fs::write(&p, vec![b' '; 1000]).unwrap();
    let e = sand::files::read_text(&p, 999).unwrap_err();
    assert!(e.to_string().contains("more than the limit of 999"), "{e}");
    assert_eq!(sand::files::read_text(&p, 1000).unwrap().len(), 1000);
}

fn final_args<'a>(scene: &'a Path, target: &'a str, steps: &'a str) -> Vec<&'a str> {
    vec![
        "run",
        scene.to_str().unwrap(),
        "--steps",
        steps,
        "--quiet",
        "--final",
        target,
    ]
}

/// `--final` onto a directory left `NAME.tmp` (the whole state) behind, after the whole run.
/// Now it is refused before the first step (a run of 1e12 steps would not end), and nothing is
/// left.
#[test]
fn final_onto_a_directory_is_refused_before_the_run() {
    let s = Scratch::new("final-dir");
    let scene = s.write("scene.json", &one_disc());
    std::fs::create_dir(s.path("out")).unwrap();
    let out = s.path("out");
    refused(
        &sand(&final_args(&scene, out.to_str().unwrap(), "1000000000000")),
        &["--final", "a directory"],
    );
    assert_eq!(s.files(), vec!["out", "scene.json"]);
}

/// A symbolic link, a FIFO or a device would have been replaced by a regular file.
#[test]
fn final_onto_what_is_not_a_regular_file_is_refused() {
    let s = Scratch::new("final-special");
    let scene = s.write("scene.json", &one_disc());
    let target = s.path("target.json");
    std::fs::write(&target, "keep").unwrap();
    let link = s.path("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    refused(
        &sand(&final_args(&scene, link.to_str().unwrap(), "1000000000000")),
        &["symbolic link"],
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    refused(
        &sand(&final_args(&scene, "/dev/null", "1000000000000")),
        &["character device"],
    );
    let missing = s.path("no-such-folder/x.json");
    refused(
        &sand(&final_args(
            &scene,
            missing.to_str().unwrap(),
            "1000000000000",
        )),
        &["--final"],
    );
    assert_eq!(s.files(), vec!["link.json", "scene.json", "target.json"]);
    // A regular file is replaced, and nothing else is left.
    let o = sand(&final_args(&scene, target.to_str().unwrap(), "5"));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(Scene::load(&target).is_ok());
    assert_eq!(s.files(), vec!["link.json", "scene.json", "target.json"]);
}

#[test]
fn out_is_checked_before_the_run() {
    let s = Scratch::new("out");
    let scene = s.write("scene.json", &one_disc());
    let file = s.path("a-file");
    std::fs::write(&file, "x").unwrap();
    let o = sand(&[
        "run",
        scene.to_str().unwrap(),
        "--steps",
        "1000000000000",
        "--quiet",
        "--every",
        "10",
        "--out",
        file.to_str().unwrap(),
    ]);
    refused(&o, &["--out"]);
}

// ---------------------------------------------------------------- the command line

#[test]
fn run_times_that_never_end_or_never_start_are_refused() {
    let s = Scratch::new("time");
    let scene = s.write("scene.json", &one_disc());
    let p = scene.to_str().unwrap();
    for t in ["inf", "NaN", "-1", "-inf"] {
        refused(
            &sand(&["run", p, &format!("--time={t}"), "--quiet"]),
            &["--time"],
        );
    }
    refused(
        &sand(&[
            "run",
            p,
            "--steps",
            "10",
            "--every",
            "0",
            "--out",
            s.path("o").to_str().unwrap(),
        ]),
        &["--every"],
    );
}

#[test]
fn script_limits_out_of_range_are_refused_not_panics() {
    let s = Scratch::new("script-limits");
    let script = s.path("x.lua");
    std::fs::write(&script, "print(1 + 1)").unwrap();
    let p = script.to_str().unwrap();
    for limit in ["1e19", "2e19", "inf", "0", "-1", "NaN"] {
        refused(
            &sand(&["script", p, &format!("--time-limit={limit}")]),
            &["--time-limit"],
        );
    }
    refused(
        &sand(&["script", p, "--memory-limit", "0"]),
        &["--memory-limit"],
    );
    refused(&sand(&["script", p, "--run", "--time=inf"]), &["--time"]);
    let o = sand(&["script", p, "--time-limit", "1e9"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

// ---------------------------------------------------------------- messages

fn parse_error(text: &str) -> String {
    Scene::from_json(text).unwrap_err().to_string()
}

#[test]
fn a_point_with_three_numbers_names_the_element() {
    let mut v = one_disc();
    v["discs"][0]["pos"] = json!([0, 0, 0]);
    let e = parse_error(&serde_json::to_string_pretty(&v).unwrap());
    assert!(e.contains("discs[0].pos"), "{e}");
    assert!(!e.contains("trailing characters"), "{e}");
}

#[test]
fn an_error_in_a_one_line_file_names_the_element() {
    let mut v = one_disc();
    let d = v["discs"][0].clone();
    v["discs"] = json!(vec![d; 5000]);
    v["discs"][4321]["radius"] = json!("big");
    let e = parse_error(&v.to_string());
    assert!(e.contains("discs[4321].radius"), "{e}");
    assert!(!e.contains("f64"), "{e}");
}

#[test]
fn rust_type_names_do_not_leak() {
    let mut v = one_disc();
    v["discs"][0]["layer"] = json!("top");
    let e = parse_error(&v.to_string());
    assert!(
        !e.contains("u32") && e.contains("non-negative integer"),
        "{e}"
    );
    let mut v = one_disc();
    v["walls"] = json!([3]);
    let e = parse_error(&v.to_string());
    assert!(!e.contains("WallSpec") && !e.contains("struct"), "{e}");
    assert!(e.contains("walls[0]"), "{e}");
}

fn invalid(v: &Value) -> String {
    match build(&Scene::from_json(&v.to_string()).unwrap()) {
        Ok(_) => panic!("the scene should be refused"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn extreme_numbers_are_printed_short() {
    let mut v = one_disc();
    v["discs"][0]["radius"] = json!(-1e300);
    let e = invalid(&v);
    assert!(e.contains("-1.0e300"), "{e}");
    assert!(e.len() < 200, "{e}");
}

#[test]
fn step_advice_is_never_a_step_of_no_use() {
    let mut v = one_disc();
    v["discs"][0]["vel"] = json!([1e300, 0]);
    let e = invalid(&v);
    assert!(e.contains("discs[0].vel"), "{e}");
    assert!(e.contains("lower the speed"), "{e}");
    assert!(!e.contains("0.0000e0") && !e.contains("e-3"), "{e}");
}

#[test]
fn a_generated_disc_is_named_by_its_generator() {
    let mut v = one_disc();
    v["generators"] = json!([
        {"kind": "regular", "n": 2, "m": 1, "origin": [0, 1], "radius": [0.01, 0.01], "material": "m"},
        {"kind": "regular", "n": 3, "m": 1, "origin": [0, 2], "radius": [0.01, 0.01],
         "material": "m", "vel": [1e4, 0]}
    ]);
    let e = invalid(&v);
    assert!(
        e.contains("generators[1].vel (its disc 0, disc 3 of the scene)"),
        "{e}"
    );
}

#[test]
fn a_divergence_overlap_above_a_radius_is_refused() {
    let mut v = one_disc();
    v["settings"] = json!({"max_overlap": 2.5});
    assert!(invalid(&v).contains("settings.max_overlap"));
}

/// The geometry of the normalisation itself: the unit normal of any finite non-zero vector.
#[test]
fn unit_normals_of_extreme_vectors() {
    use sand::scene::validate::unit_normal;
    for (n, u) in [
        (DVec2::new(0.0, 1e308), DVec2::Y),
        (DVec2::new(-1e-200, 0.0), DVec2::NEG_X),
        (DVec2::new(1e308, 1e308), DVec2::splat(0.5f64.sqrt())),
    ] {
        let got = unit_normal(n).unwrap();
        // Two roundings (the scaling and the division by the length): a few ulps.
        assert!((got - u).length() < 1e-15, "{n}: {got}");
    }
    assert_eq!(unit_normal(DVec2::ZERO), None);
}
