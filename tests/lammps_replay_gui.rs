//! The replay panel (src/app/replay.rs) driven headless by egui_kittest: a dump series opens,
//! the slider and the step button move through its frames, and the overlays draw.
//!
//! The series is sand's own LAMMPS dump (`--format lammps`), so that the tests need no `lmp`,
//! but for the last one, which replays a LAMMPS body run (where `lmp` is installed); the
//! other dumps LAMMPS wrote are replayed in tests/lammps.rs.

#[path = "common/lammps.rs"]
mod lammps_common;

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

/// A LAMMPS body run of an exported scene with polygons, opened in the panel from its export
/// folder without the scene (tests/common/lammps.rs): the five polygons are drawn as polygons
/// (outlines from the data file, placed from the frame's quaternions), the disc as a disc,
/// and the outlines drawn are the replay's, frame after frame (tests/lammps.rs checks those
/// against LAMMPS's own vertices).
#[test]
fn a_lammps_body_run_replays_with_its_polygons_drawn_without_the_scene() {
    if !lammps_common::have_lmp(
        "a_lammps_body_run_replays_with_its_polygons_drawn_without_the_scene",
    ) {
        return;
    }
    let dir = std::env::temp_dir().join(format!("sand-replay-gui-body-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    lammps_common::polygon_run(&dir);
    let replay = Replay::open(std::slice::from_ref(&dir)).unwrap();
    assert!(replay.scene.is_none());
    let mut h = panel(replay);
    h.run_steps(2);
    let mut first = Vec::new();
    for k in 0..h.state().replay.len() {
        assert_eq!(h.state().frame, k);
        assert!(h.state().error.is_none(), "{:?}", h.state().error);
        assert_eq!(
            h.state().drawn.polygons,
            5,
            "frame {k}: {:?}",
            h.state().drawn
        );
        assert_eq!(h.state().drawn.discs, 1, "frame {k}: {:?}", h.state().drawn);
        let snap = h.state_mut().snapshot().unwrap();
        let r = &h.state().replay;
        let f = r.frame(k).unwrap();
        let placed: Vec<Vec<_>> = (0..f.len()).filter_map(|i| r.outline_at(&f, i)).collect();
        assert_eq!(placed.len(), snap.polygons.len());
        for (j, want) in placed.iter().enumerate() {
            assert_eq!(
                snap.polygons.outline(j),
                &want[..],
                "frame {k}, polygon {j}"
            );
        }
        if k == 0 {
            first = snap.polygons.vertices.clone();
        } else {
            assert!(
                snap.polygons.vertices != first,
                "frame {k}: the polygons moved"
            );
        }
        h.get_by_label("Next frame").click();
        h.run_steps(2);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
