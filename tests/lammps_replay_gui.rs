//! The replay panel (src/app/replay.rs) driven headless by egui_kittest: a dump series opens,
//! the slider and the step button move through its frames, and the overlays draw.
//!
//! The series is sand's own LAMMPS dump (`--format lammps`), so that the test needs no `lmp`;
//! tests/lammps.rs replays dumps LAMMPS wrote.

use egui::vec2;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use sand::app::replay::ReplayPanel;
use sand::io::{FrameFormat, Frames};
use sand::replay::Replay;
use sand::scene::{Scene, build};

const SCENE: &str = r#"{
  "version": 1,
  "materials": {
    "sand": {"density": 2650, "kn": 100000.0, "kt": 50000.0, "friction": 0.5, "restitution": 0.5}
  },
  "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "sand"}],
  "generators": [
    {"kind": "dense", "n": 10, "m": 3, "origin": [0.0035, 0.0035],
     "radius": [0.0025, 0.003], "material": "sand", "seed": 3, "vel": [0.2, 0.0]}
  ]
}"#;

/// `frames` frames of `scene`'s run, 200 steps apart, dumped by sand (`--format lammps`) into
/// `dir`, opened as a replay.
fn dumped(scene: &Scene, dir: &std::path::Path, frames: usize) -> Replay {
    let mut w = build(scene).unwrap();
    let mut dump = Frames::new(dir, FrameFormat::Lammps, false).unwrap();
    for _ in 0..frames {
        dump.write(&w).unwrap();
        w.advance(200).unwrap();
    }
    drop(dump);
    Replay::open(std::slice::from_ref(&dir.to_path_buf())).unwrap()
}

/// The replay panel on `replay`, in a harness.
fn panel(replay: Replay) -> Harness<'static, ReplayPanel> {
    Harness::builder()
        .with_size(vec2(1000.0, 700.0))
        .with_accessibility_check(false)
        .build_ui_state(|ui, p: &mut ReplayPanel| p.ui(ui), ReplayPanel::new(replay))
}

#[test]
fn a_dump_series_opens_the_slider_moves_and_overlays_draw() {
    let dir = std::env::temp_dir().join(format!("sand-replay-gui-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::from_json(SCENE).unwrap();
    let mut replay = dumped(&scene, &dir, 4);
    assert_eq!(replay.len(), 4);
    replay.set_scene(scene).unwrap();
    let mut h = panel(replay);
    h.run_steps(2);
    assert_eq!(h.state().frame, 0);
    assert_eq!(h.state().drawn.discs, 30, "the first frame's discs drawn");
    assert!(h.state().error.is_none(), "{:?}", h.state().error);

    // The step button, then the slider (as a screen reader moves it).
    h.get_by_label("Next frame").click();
    h.run_steps(2);
    assert_eq!(h.state().frame, 1);
    h.get_by(|n| n.role() == egui::accesskit::Role::Slider)
        .increment_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().frame, 2, "the slider moved one frame");
    // The discs drawn are those of the frame shown: they moved at 0.2 m/s along x.
    let x0 = h.state_mut().snapshot().unwrap().pos[0].x;
    h.get_by_label("Previous frame").click();
    h.run_steps(2);
    let x1 = h.state_mut().snapshot().unwrap().pos[0].x;
    assert!(x0 > x1, "frame 2 ({x0}) is ahead of frame 1 ({x1})");

    // Overlays: velocity arrows and displacements from the first frame.
    h.get_by_label("Velocities").click();
    h.get_by_label("Displacements").click();
    h.run_steps(2);
    assert!(h.state().drawn.arrows > 0, "{:?}", h.state().drawn);
    assert!(h.state().drawn.displacements > 0, "{:?}", h.state().drawn);

    // A tracked disc leaves a path through the frames shown.
    h.get_by_label("Track disc").click();
    h.run_steps(2);
    assert_eq!(h.state().tracked, Some(0));

    // Play runs to the last frame and stops there.
    h.get_by_label("Play").click();
    for _ in 0..100 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
        if !h.state().playing {
            break;
        }
    }
    assert_eq!(h.state().frame, 3);
    // Frames 1 (where tracking started), 2 and 3 were shown.
    assert_eq!(h.state().track.len(), 3, "{:?}", h.state().track);
    let _ = std::fs::remove_dir_all(&dir);
}

/// sand's dump of a scene with polygons, replayed in the panel with its scene: the polygons
/// are drawn (outlines from polygons.csv and the scene), frame after frame.
#[test]
fn a_polygon_dump_replays_with_its_polygons_drawn() {
    let dir = std::env::temp_dir().join(format!("sand-replay-gui-poly-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = Scene::from_json(
        r#"{"version": 1,
            "materials": {"sand": {"density": 2650, "kn": 100000.0, "kt": 50000.0,
                                   "friction": 0.5, "restitution": 0.5}},
            "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "sand"}],
            "discs": [{"pos": [-0.01, 0.002], "radius": 0.002, "material": "sand"}],
            "polygons": [
              {"vertices": [[0.0, 0.001], [0.004, 0.001], [0.004, 0.005], [0.0, 0.005]],
               "material": "sand", "omega": 5.0},
              {"vertices": [[0.006, 0.001], [0.010, 0.001], [0.008, 0.005]],
               "material": "sand"}
            ]}"#,
    )
    .unwrap();
    let mut replay = dumped(&scene, &dir, 3);
    assert_eq!(replay.outlines.len(), 2);
    replay.set_scene(scene).unwrap();
    let mut h = panel(replay);
    h.run_steps(2);
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    assert_eq!(h.state().drawn.polygons, 2, "{:?}", h.state().drawn);
    assert_eq!(h.state().drawn.discs, 1, "{:?}", h.state().drawn);
    let a0 = h.state_mut().snapshot().unwrap().polygons.vertices[0];
    h.get_by_label("Next frame").click();
    h.run_steps(2);
    assert_eq!(h.state().frame, 1);
    assert_eq!(h.state().drawn.polygons, 2);
    // The spinning square's first vertex moved between the frames.
    let a1 = h.state_mut().snapshot().unwrap().polygons.vertices[0];
    assert!(a0 != a1, "{a0:?} then {a1:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
