//! GUI tests: the real app ([`SandApp::show`]) driven headless by egui_kittest, with real
//! clicks, drags and key presses, checked on the app's state and on what the canvas painted.
//!
//! The tests run one at a time (a shared lock): the runner threads of a test would otherwise
//! take the CPU from another test's frames. No verdict depends on how long anything takes:
//! a test that needs the runner mid-batch holds it there with a channel.

mod common;

use common::Scratch;
#[path = "common/gui.rs"]
mod gui_common;

use egui::{Event, Key, Modifiers, Pos2, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gui_common::*;
use sand::app::SandApp;
use sand::app::canvas::Drawn;
use sand::app::runner::{Command, Particle};
use sand::app::tools::{Selection, Tool, fill_discs};
use sand::scene::{Scene, SplineWallSpec, WallKind, WallShape, WallSpec};

/// The ends of a segment wall; `None` for another type.
fn ends(w: &WallSpec) -> Option<(DVec2, DVec2)> {
    match w.shape {
        WallShape::Segment { a, b } => Some((a, b)),
        _ => None,
    }
}
use sand::sim::DVec2;

use std::time::{Duration, Instant};

/// A small box: 30 discs of a lattice resting just above the floor, and one disc high up that
/// falls into the box.
const SMALL: &str = r#"{
  "version": 1,
  "gravity": [0, -9.81],
  "materials": {
    "sand": {"density": 2650, "kn": 100000.0, "kt": 50000.0, "friction": 0.5, "restitution": 0.5}
  },
  "walls": [
    {"type": "polyline", "points": [[0, 0.1], [0, 0], [0.1, 0], [0.1, 0.1]],
     "material": "sand", "name": "box"}
  ],
  "discs": [
    {"pos": [0.05, 0.085], "radius": 0.004, "material": "sand"}
  ],
  "generators": [
    {"kind": "dense", "n": 10, "m": 3, "origin": [0.0035, 0.0035],
     "radius": [0.0025, 0.003], "material": "sand", "seed": 3}
  ]
}"#;

fn small_scene() -> Scene {
    Scene::from_json(SMALL).expect("the test scene parses")
}

/// Runs frames (with short sleeps, for the runner thread) until `done` holds; false on timeout.
/// How long a test waits for the runner or a worker before it calls the wait lost: a hang, not
/// a slow machine. Every wait is for something that must come; a bound of seconds failed a
/// test under a load average of 11, so the verdict must not depend on the machine's load.
const PATIENCE: Duration = Duration::from_secs(600);

fn wait_until(h: &mut Harness<'_, SandApp>, done: impl Fn(&SandApp) -> bool) -> bool {
    let start = Instant::now();
    loop {
        h.step();
        if done(h.state()) {
            return true;
        }
        if start.elapsed() > PATIENCE {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn time(app: &SandApp) -> f64 {
    app.run.snapshot().map_or(0.0, |s| s.time)
}

fn steps(app: &SandApp) -> u64 {
    app.run.snapshot().map_or(0, |s| s.steps)
}

/// Plays until the simulated time passes `t`, then pauses and waits for the pause.
fn run_until(h: &mut Harness<'_, SandApp>, t: f64) {
    click(h, "Play");
    assert!(
        wait_until(h, |a| time(a) > t),
        "the run reaches t = {t} s (at {} s)",
        time(h.state())
    );
    // Paused through the app, not a click: the Pause button is enabled by the snapshot of the
    // frame before, and a click queued in a frame that saw the run stopped for a moment was
    // lost, leaving the run playing (`play_advances_time_and_pause_stops_it` clicks it).
    h.state_mut().pause();
    assert!(wait_until(h, |a| !a.playing()), "the run pauses");
}

#[test]
fn play_advances_time_and_pause_stops_it() {
    let _serial = serial();
    let mut h = harness(small_scene());
    assert!(!h.state().run.loaded() && h.state().run.snapshot().is_none());
    click(&mut h, "Play");
    assert!(
        h.state().run.loaded(),
        "Play loads the document into the runner"
    );
    assert!(
        wait_until(&mut h, |a| time(a) > 0.0),
        "simulated time advances after Play"
    );
    assert!(h.state().playing());
    // The time keeps advancing, frame after frame.
    let t1 = time(h.state());
    assert!(
        wait_until(&mut h, |a| time(a) > t1),
        "simulated time keeps advancing"
    );
    click(&mut h, "Pause");
    assert!(wait_until(&mut h, |a| !a.playing()), "Pause stops the run");
    let (t, n) = (time(h.state()), steps(h.state()));
    assert!(t > 0.0 && n > 0);
    for _ in 0..20 {
        std::thread::sleep(Duration::from_millis(10));
        h.step();
    }
    assert_eq!(time(h.state()), t, "the time stays put while paused");
    assert_eq!(steps(h.state()), n, "no step is run while paused");
    assert!(h.state().run.loaded(), "the paused run is still loaded");
}

#[test]
fn segment_by_drag_then_undo_and_redo() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Segment");
    assert_eq!(h.state().tools.tool(), Tool::Segment);
    let rect = h.state().view.canvas_rect;
    let (a, b) = (
        rect.center() + vec2(-120.0, 20.0),
        rect.center() + vec2(130.0, -40.0),
    );
    let before = h.state().scene().clone();
    drag(&mut h, a, b);
    assert_eq!(h.state().view.canvas_rect, rect, "the canvas did not move");
    let (wa, wb) = (world(&h, a), world(&h, b));
    let tol = tiny(&h);
    let walls = &h.state().scene().walls;
    assert_eq!(walls.len(), before.walls.len() + 1, "the drag adds a wall");
    let added = walls.last().expect("a wall").clone();
    assert_eq!(added.kind(), WallKind::Segment);
    assert_near(
        ends(&added).expect("a segment").0,
        wa,
        tol,
        "the segment starts at the press",
    );
    assert_near(
        ends(&added).expect("a segment").1,
        wb,
        tol,
        "the segment ends at the release",
    );
    assert!(h.state().document().dirty());

    undo_key(&mut h);
    assert_eq!(*h.state().scene(), before, "Ctrl+Z removes the segment");
    redo_key(&mut h);
    assert_eq!(
        h.state().scene().walls.len(),
        before.walls.len() + 1,
        "Ctrl+Shift+Z brings the segment back"
    );
    assert_eq!(h.state().scene().walls.last(), Some(&added));
    // And the same through the Edit menu.
    click(&mut h, "Edit");
    h.step(); // a menu shows from its second frame
    click(&mut h, "Undo add segment");
    assert_eq!(
        *h.state().scene(),
        before,
        "Edit > Undo removes the segment"
    );
    click(&mut h, "Edit");
    h.step();
    click(&mut h, "Redo add segment");
    assert_eq!(h.state().scene().walls.last(), Some(&added), "Edit > Redo");
}

#[test]
fn spline_by_clicks_and_enter_then_drag_a_control_point() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Spline");
    assert_eq!(h.state().tools.tool(), Tool::Spline);
    let rect = h.state().view.canvas_rect;
    let c = rect.center();
    let screen = [
        c + vec2(-150.0, -60.0),
        c + vec2(-50.0, -90.0),
        c + vec2(50.0, -70.0),
        c + vec2(150.0, -100.0),
    ];
    let before = h.state().scene().clone();
    for p in screen {
        click_at(&mut h, p);
    }
    assert_eq!(
        h.state().tools.points().len(),
        4,
        "four control points clicked"
    );
    assert_eq!(*h.state().scene(), before, "no wall before Enter");
    h.key_press(Key::Enter);
    h.step();
    assert_eq!(h.state().view.canvas_rect, rect, "the canvas did not move");
    let tol = tiny(&h);
    let expected: Vec<DVec2> = screen.iter().map(|p| world(&h, *p)).collect();
    let walls = &h.state().scene().walls;
    assert_eq!(walls.len(), before.walls.len() + 1, "Enter adds the spline");
    let spline = walls.last().expect("a wall").clone();
    let index = walls.len() - 1;
    assert_eq!(spline.kind(), WallKind::Spline);
    let pts = spline.shape.points().cloned().expect("control points");
    assert_eq!(pts.len(), 4);
    for (k, (p, q)) in pts.iter().zip(&expected).enumerate() {
        assert_near(*p, *q, tol, &format!("control point {k}"));
    }
    assert!(h.state().tools.points().is_empty());
    assert!(
        h.state_mut().document_problem().is_none(),
        "the scene with the spline builds"
    );

    undo_key(&mut h);
    assert_eq!(*h.state().scene(), before, "Ctrl+Z removes the spline");
    redo_key(&mut h);
    assert_eq!(
        h.state().scene().walls.get(index),
        Some(&spline),
        "Ctrl+Shift+Z brings the spline back"
    );

    // Select the spline by clicking on it (at a control point, which it passes through), then
    // drag that control point elsewhere.
    click(&mut h, "Select");
    assert_eq!(h.state().tools.tool(), Tool::Select);
    click_at(&mut h, screen[1]);
    assert_eq!(
        h.state().tools.selection(),
        Selection::Wall(index),
        "a click on the spline selects it"
    );
    let to = c + vec2(-80.0, -30.0);
    drag(&mut h, screen[1], to);
    let moved = h.state().scene().walls[index]
        .shape
        .points()
        .cloned()
        .expect("control points");
    assert_eq!(moved.len(), 4);
    assert_near(
        moved[1],
        world(&h, to),
        tol,
        "the dragged control point follows the pointer",
    );
    for k in [0, 2, 3] {
        assert_eq!(moved[k], pts[k], "control point {k} stays put");
    }
    assert!(h.state_mut().document_problem().is_none());
    undo_key(&mut h);
    assert_eq!(
        h.state().scene().walls[index].shape.points(),
        Some(&pts),
        "Ctrl+Z puts the control point back"
    );
}

#[test]
fn fill_adds_the_lattice_of_the_rectangle() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Fill");
    assert_eq!(h.state().tools.tool(), Tool::Fill);
    let rect = h.state().view.canvas_rect;
    // Dragged from the lower right to the upper left: the corners are ordered by the tool.
    let (a, b) = (
        rect.center() + vec2(60.0, -20.0),
        rect.center() + vec2(-100.0, -100.0),
    );
    let before = h.state().scene().discs.len();
    drag(&mut h, a, b);
    assert_eq!(h.state().view.canvas_rect, rect, "the canvas did not move");
    let (wa, wb) = (world(&h, a), world(&h, b));
    let (lo, hi) = (wa.min(wb), wa.max(wb));
    let expected = fill_discs(&h.state().tools, lo, hi);
    assert!(!expected.is_empty(), "the rectangle holds a lattice");
    let discs = &h.state().scene().discs;
    assert_eq!(
        discs.len() - before,
        expected.len(),
        "the fill adds the lattice's discs"
    );
    let tol = tiny(&h);
    for (d, e) in discs[before..].iter().zip(&expected) {
        assert_near(d.pos, e.pos, tol, "a filled disc");
        assert_eq!(d.radius, e.radius);
        assert!(
            d.pos.x - d.radius >= lo.x - tol
                && d.pos.x + d.radius <= hi.x + tol
                && d.pos.y - d.radius >= lo.y - tol
                && d.pos.y + d.radius <= hi.y + tol,
            "a filled disc lies in the rectangle"
        );
    }
    // The new discs are drawn.
    h.step();
    assert_eq!(h.state().view.drawn.discs, 31 + expected.len());
    undo_key(&mut h);
    assert_eq!(
        h.state().scene().discs.len(),
        before,
        "Ctrl+Z removes the fill"
    );
}

/// Counts of one overlay in what was painted.
fn overlay_count(d: &Drawn, label: &str) -> usize {
    match label {
        "links" => d.links,
        "force chains" => d.chains,
        "velocities" => d.arrows,
        "displacements" => d.displacements,
        "wall forces" => d.wall_forces,
        _ => unreachable!("{label}"),
    }
}

#[test]
fn overlays_paint_when_toggled() {
    let _serial = serial();
    let mut h = harness(small_scene());
    let nothing = |d: &Drawn| d.links + d.chains + d.arrows + d.displacements + d.wall_forces == 0;
    assert!(nothing(&h.state().view.drawn), "no overlay by default");
    // Let the lattice fall onto the floor: contacts with the floor and between discs.
    run_until(&mut h, 0.05);
    h.step();
    let s = h.state().run.snapshot().cloned().expect("a snapshot");
    assert!(!s.links.is_empty() && !s.wall_links.is_empty(), "contacts");
    assert_eq!(h.state().view.drawn.discs, 31, "every disc is drawn");
    assert!(nothing(&h.state().view.drawn), "still no overlay");

    for label in ["links", "force chains", "velocities", "wall forces"] {
        click(&mut h, label);
        h.step();
        let n = overlay_count(&h.state().view.drawn, label);
        assert!(n > 0, "{label} drawn once toggled on");
        let others: usize = ["links", "force chains", "velocities", "wall forces"]
            .iter()
            .filter(|l| **l != label)
            .map(|l| overlay_count(&h.state().view.drawn, l))
            .sum();
        assert_eq!(others, 0, "only {label} is drawn");
        click(&mut h, label);
        h.step();
        assert_eq!(
            overlay_count(&h.state().view.drawn, label),
            0,
            "{label} gone once toggled off"
        );
    }
    assert!(nothing(&h.state().view.drawn));

    // Displacements: none right after "Set reference", some after running on.
    click(&mut h, "Set reference");
    h.step();
    assert!(
        h.state().view.overlays.displacements,
        "Set reference shows them"
    );
    assert_eq!(h.state().view.drawn.displacements, 0, "no displacement yet");
    let t = time(h.state());
    run_until(&mut h, t + 0.02);
    h.step();
    assert!(
        h.state().view.drawn.displacements > 0,
        "displacements drawn after running on"
    );
    click(&mut h, "displacements");
    h.step();
    assert_eq!(h.state().view.drawn.displacements, 0, "toggled off");
    click(&mut h, "displacements");
    h.step();
    assert!(h.state().view.drawn.displacements > 0, "toggled on again");
}

const PATH_HINT: &str = "type a path when no file dialog is available";

/// Types `path` into the file bar's path field and presses "Open path".
fn open_typed(h: &mut Harness<'_, SandApp>, path: &str) {
    h.get_by(|n| n.data().placeholder() == Some(PATH_HINT))
        .click();
    h.step();
    // Select what is there and type over it.
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.get_by(|n| n.data().placeholder() == Some(PATH_HINT))
        .type_text(path);
    h.step();
    assert_eq!(h.state().typed_path, path, "the path is typed");
    click(h, "Open path");
}

#[test]
fn opening_a_bad_file_reports_and_keeps_the_document() {
    let _serial = serial();
    let scratch = Scratch::new("bad_file");
    let dir = scratch.dir();
    let bad_json = dir.join("bad_syntax.json");
    std::fs::write(
        &bad_json,
        "{ \"version\": 1, \"materials\": {\n  \"sand\": [oops\n",
    )
    .unwrap();
    let bad_scene = dir.join("bad_material.json");
    let mut scene = small_scene();
    scene.discs[0].material = "unobtainium".into();
    std::fs::write(&bad_scene, scene.to_json()).unwrap();

    let mut h = harness(small_scene());
    let before = h.state().scene().clone();
    open_typed(&mut h, &bad_json.display().to_string());
    let messages = h.state().messages.clone();
    assert_eq!(messages.len(), 1, "one message: {messages:?}");
    assert!(
        messages[0].contains("bad_syntax.json") && messages[0].contains("line"),
        "the message names the file and the line: {}",
        messages[0]
    );
    assert_eq!(*h.state().scene(), before, "the document is intact");
    assert_eq!(h.state().document().path(), None);
    // A new window shows from its second frame.
    h.step();
    assert!(
        h.query_by_label(&messages[0]).is_some(),
        "the message is shown"
    );
    click(&mut h, "Dismiss");
    assert!(h.state().messages.is_empty(), "Dismiss clears the messages");

    // A file that parses but does not validate, over an edited document: the prompt about
    // the unsaved edit, Discard, and the edit is still there after the failure.
    click(&mut h, "Disc");
    let p = h.state().view.canvas_rect.center() + vec2(0.0, -60.0);
    click_at(&mut h, p);
    assert_eq!(h.state().scene().discs.len(), before.discs.len() + 1);
    assert!(h.state().document().dirty());
    let edited = h.state().scene().clone();
    open_typed(&mut h, &bad_scene.display().to_string());
    assert!(h.state().pending.is_some(), "the unsaved-changes prompt");
    h.step();
    click(&mut h, "Discard");
    h.step();
    let messages = h.state().messages.clone();
    assert_eq!(messages.len(), 1, "one message: {messages:?}");
    assert!(
        messages[0].contains("bad_material.json") && messages[0].contains("unobtainium"),
        "the message names the file and the problem: {}",
        messages[0]
    );
    assert_eq!(*h.state().scene(), edited, "the edited document is intact");
    assert!(h.state().document().dirty(), "and still unsaved");
}

/// The runner is held inside a command (on its thread) until the test lets it go: frames
/// still come, one after another, and show the state of before; once released, the run goes
/// on. A UI that waited on the runner would hang here instead of drawing.
#[test]
fn frames_never_wait_on_a_held_runner() {
    let _serial = serial();
    let mut h = harness(small_scene());
    h.state_mut().run.interval = 10;
    click(&mut h, "Play");
    assert!(h.state().run.loaded());
    let (release, held) = std::sync::mpsc::channel::<()>();
    let (entered_tx, entered) = std::sync::mpsc::channel::<f64>();
    assert!(h.state().run.runner().send(Command::Call(Box::new(
        move |w: Option<&mut sand::sim::World>| {
            let _ = entered_tx.send(w.map_or(f64::NAN, |w| w.time()));
            let _ = held.recv();
        }
    ))));
    // The runner takes the command between two batches; from then on it is held.
    let t_held = entered
        .recv_timeout(PATIENCE)
        .expect("the runner takes the command");
    for _ in 0..20 {
        h.step();
    }
    assert!(
        time(h.state()) <= t_held,
        "no step is done while the runner is held: {} > {t_held}",
        time(h.state())
    );
    assert!(h.state().playing() || h.state().run.snapshot().is_none() || time(h.state()) <= t_held);
    release.send(()).unwrap();
    assert!(
        wait_until(&mut h, |a| time(a) > t_held),
        "the run goes on once released"
    );
    assert_eq!(steps(h.state()) % 10, 0, "snapshots every 10 steps");
}

#[test]
fn a_runner_panic_is_reported_and_play_works_again() {
    let _serial = serial();
    let mut h = harness(small_scene());
    let before = h.state().scene().clone();
    click(&mut h, "Play");
    assert!(wait_until(&mut h, |a| time(a) > 0.0), "the run starts");
    assert!(h.state().run.runner().send(Command::Call(Box::new(
        |_: Option<&mut sand::sim::World>| { panic!("the runner was asked to panic (test)") }
    ))));
    assert!(
        wait_until(&mut h, |a| a
            .messages
            .iter()
            .any(|m| m.contains("panicked"))),
        "the panic is reported: {:?}",
        h.state().messages
    );
    assert!(
        !h.state().run.loaded() && !h.state().playing(),
        "the run is dropped"
    );
    assert_eq!(*h.state().scene(), before, "the document is intact");
    h.step();
    click(&mut h, "Dismiss");
    assert!(h.state().messages.is_empty());
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, |a| time(a) > 0.0),
        "Play runs the scene again on a new runner"
    );
    assert!(h.state().messages.is_empty(), "no new problem");
}

/// The Probe tool: a drag along the bed adds a depth probe at the dragged line; with an
/// energy probe too, the runner records samples once the run plays, which the plot panel
/// reads live.
#[test]
fn probes_placed_with_the_tool_record_during_the_run() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Probe");
    let (a, b) = (Pos2::new(500.0, 500.0), Pos2::new(800.0, 500.0));
    let (wa, wb) = (world(&h, a), world(&h, b));
    drag(&mut h, a, b);
    match h.state().scene().probes.as_slice() {
        [sand::scene::probes::ProbeSpec::Depth { from, to, .. }] => {
            assert_near(*from, wa, tiny(&h), "depth probe start");
            assert_near(*to, wb, tiny(&h), "depth probe end");
        }
        other => panic!("one depth probe expected, got {other:?}"),
    }
    // The inspector's "+ energy" is below its scrolled view here: add it as the button does.
    h.state_mut().edit("add probe", |s| {
        s.probes.push(sand::scene::probes::ProbeSpec::Energy)
    });
    assert_eq!(h.state().scene().probes.len(), 2);
    h.state_mut()
        .change_document_untracked(|d| d.settings.probe_every = 10);
    run_until(&mut h, 0.02);
    let rec = h.state().run.runner().probes().lock().unwrap().clone();
    assert_eq!(rec.probes.len(), 2);
    assert!(rec.times.len() > 3, "samples recorded: {}", rec.times.len());
    // Kinetic energy of a falling disc: positive once it moves.
    assert!(rec.samples[1].last().unwrap()[0] > 0.0);
    h.step();
    assert!(
        h.query_by_label("Export probes (CSV)").is_some(),
        "the plot panel shows the probes"
    );
}

/// Saving while a run is loaded writes the run's present state, which reopens as a scene
/// that continues (its time and the discs where they were).
#[test]
fn saving_during_a_run_writes_its_state() {
    let _serial = serial();
    let mut h = harness(small_scene());
    run_until(&mut h, 0.01);
    let (t, pos) = {
        let s = h.state().run.snapshot().cloned().unwrap();
        (s.time, s.pos.clone())
    };
    let scratch = Scratch::new("running");
    let path = scratch.path("running.json");
    h.state_mut().save_to(path.clone());
    assert!(
        wait_until(&mut h, |_| path.exists()),
        "the state is written"
    );
    let saved = Scene::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(saved.state.as_ref().unwrap().time, t);
    assert_eq!(saved.discs.len(), pos.len());
    assert!(saved.discs.iter().zip(&pos).all(|(d, p)| d.pos == *p));
    // It reopens and continues from there.
    let mut world = sand::scene::build(&saved).unwrap();
    world.step().unwrap();
    assert!(world.time() > t);
}

/// A run that diverges is reported in the window; the scene stays editable.
#[test]
fn a_diverged_run_is_reported() {
    let _serial = serial();
    let mut scene = small_scene();
    scene.settings.allow_unstable_dt = true;
    scene.settings.dt = Some(2e-3);
    let mut h = harness(scene);
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, |a| a
            .messages
            .iter()
            .any(|m| m.contains("diverged"))),
        "divergence reported: {:?}",
        h.state().messages
    );
    assert!(!h.state().playing());
    assert_eq!(h.state().scene().discs.len(), small_scene().discs.len());
}

/// Types `line` into the console's input and presses Enter.
fn console_line(h: &mut Harness<'_, SandApp>, line: &str) {
    h.get_by(|n| n.data().placeholder() == Some("Lua")).click();
    h.step();
    h.get_by(|n| n.data().placeholder() == Some("Lua"))
        .type_text(line);
    h.step();
    h.key_press(Key::Enter);
    h.step();
}

/// The console: a line that adds a lattice adds its discs to the scene (one undoable edit);
/// a chunk spread over lines runs once complete; an error line shows its message.
#[test]
fn console_lines_edit_the_scene() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "console");
    h.step();
    let before = h.state().scene().discs.len();
    console_line(
        &mut h,
        "sand.lattice{kind=\"regular\", n=4, m=2, x0=0.02, y0=0.05, rmin=0.002, rmax=0.002, material=\"sand\"}",
    );
    assert!(
        wait_until(&mut h, |a| a.scene().discs.len() == before + 8),
        "8 discs added: {} (console: {:?})",
        h.state().scene().discs.len(),
        h.state().console.lines
    );
    // The console's input has the keyboard (Ctrl+Z would undo its text): undo from the menu.
    click(&mut h, "Edit");
    h.step();
    click(&mut h, "Undo script");
    assert_eq!(
        h.state().scene().discs.len(),
        before,
        "undo removes the script's discs"
    );
    // Multi-line: the chunk waits for its end.
    console_line(&mut h, "for k = 1, 3 do");
    console_line(
        &mut h,
        "  sand.disc{x = 0.02 * k, y = 0.09, radius = 0.002, material = \"sand\"}",
    );
    assert_eq!(
        h.state().console.pending.lines().count(),
        2,
        "incomplete chunk kept"
    );
    console_line(&mut h, "end");
    assert!(
        wait_until(&mut h, |a| a.scene().discs.len() == before + 3),
        "3 discs from the loop: {:?}",
        h.state().console.lines
    );
    console_line(
        &mut h,
        "sand.disc{x = 0.0, y = 0.0, radius = -1, material = \"sand\"}",
    );
    assert!(
        wait_until(&mut h, |a| a.console.lines.iter().any(|(k, l)| *k
            == sand::app::console::LineKind::Error
            && l.contains("radius"))),
        "the error is shown: {:?}",
        h.state().console.lines
    );
    assert_eq!(
        h.state().scene().discs.len(),
        before + 3,
        "a failed chunk changes nothing"
    );
}

/// An example script runs from the console as it runs headless, and gives the same scene.
#[test]
fn example_script_runs_from_the_console() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "console");
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/lattice.lua");
    h.state_mut().console_run_file(&file);
    assert!(
        wait_until(&mut h, |a| !a.console.running),
        "the script ends"
    );
    let code = std::fs::read_to_string(&file).unwrap();
    let mut host =
        sand::script::ScriptHost::new(Scene::empty(), sand::script::Limits::default()).unwrap();
    host.set_scene(small_scene());
    host.run_chunk("lattice.lua", &code).unwrap();
    assert_eq!(
        *h.state().scene(),
        host.scene(),
        "console: {:?}",
        h.state().console.lines
    );
}

// ---- Issue 16: the GUI as a tool to work in all day. ----

use sand::app::canvas::ColourMode;
use sand::scene::probes::ProbeSpec;

/// Plays until `t`, then pauses (as [`run_until`]) and draws a frame of the paused state.
fn run_to(h: &mut Harness<'_, SandApp>, t: f64) {
    run_until(h, t);
    h.step();
    h.step();
    // The paused run's state comes from the runner a frame or two later: an edit made before
    // waits for it. Wait here, so that the tests' edits apply at once.
    assert!(
        wait_until(h, |a| a.state_at_hand()),
        "the paused run's state comes"
    );
}

/// The screen point of world point `p`.
/// Opens a menu and clicks one of its entries.
fn menu(h: &mut Harness<'_, SandApp>, name: &str, entry: &str) {
    click(h, name);
    h.step();
    click(h, entry);
    h.step();
}

/// Defect 1: File > New forgets everything tied to the old scene's discs.
#[test]
fn new_document_forgets_the_old_scenes_layers_tracking_and_reference() {
    let _serial = serial();
    let mut h = harness(small_scene());
    run_to(&mut h, 0.02);
    click(&mut h, "Set layers");
    click(&mut h, "Set reference");
    // Track disc 5 by clicking it (Select tool, run loaded).
    let p = h.state().run.snapshot().cloned().unwrap().pos[5];
    let at = screen(&h, p);
    click_at(&mut h, at);
    assert_eq!(
        h.state().view.tracked(),
        Some(Particle::Disc(5)),
        "a click on a disc of the run tracks it"
    );
    assert!(!h.state().view.layers().is_empty() && !h.state().view.reference().is_empty());
    h.step();
    assert!(
        h.state()
            .view
            .plotted
            .iter()
            .any(|p| p.title == "disc 5: speed")
    );
    menu(&mut h, "File", "New");
    let a = h.state();
    assert!(
        a.view.layers().is_empty(),
        "the layers go with the old scene"
    );
    assert_ne!(
        a.view.colour,
        ColourMode::Layer,
        "no colouring by layers that are gone"
    );
    assert!(
        a.view.reference().is_empty(),
        "the displacements' reference goes"
    );
    assert_eq!(
        a.view.tracked(),
        None,
        "no disc is tracked in the new scene"
    );
    assert!(a.view.track_path().is_empty() && a.run.series().time.is_empty());
    assert_eq!(a.tools.selection(), Selection::None);
    assert!(a.run.runner().probes().lock().unwrap().times.is_empty());
    h.step();
    assert!(
        !h.state()
            .view
            .plotted
            .iter()
            .any(|p| p.title.contains("disc 5"))
    );
    // Fill the new scene: its discs are drawn in their material, with no ring.
    click(&mut h, "Fill");
    let c = h.state().view.canvas_rect.center();
    drag(&mut h, c + vec2(-80.0, 40.0), c + vec2(80.0, -40.0));
    assert!(!h.state().scene().discs.is_empty());
    h.step();
    assert!(h.state().view.layers().is_empty() && h.state().view.tracked().is_none());
}

/// Defect 2: the displacement overlay says when there is no reference, draws arrows of a
/// readable length with a key, or colours the discs with a colour bar.
#[test]
fn displacements_say_when_there_is_no_reference_and_are_drawn_to_scale() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "displacements");
    h.step();
    let d = h.state().view.drawn.clone();
    assert_eq!(d.displacements, 0);
    assert!(
        d.notes.iter().any(|n| n.contains("no reference")),
        "the canvas says there is no reference: {:?}",
        d.notes
    );
    run_to(&mut h, 0.01);
    click(&mut h, "Set reference");
    run_to(&mut h, 0.12);
    let d = h.state().view.drawn.clone();
    assert!(d.displacements > 0, "displacements drawn");
    assert!(
        d.notes.is_empty(),
        "no note once a reference is set: {:?}",
        d.notes
    );
    // The falling disc moved ~6 cm, hundreds of pixels: its arrow is still short.
    assert!(
        d.longest_arrow_px >= 14.0 && d.longest_arrow_px <= 40.5,
        "arrows scaled to a readable length: {} px",
        d.longest_arrow_px
    );
    assert!(
        d.keys.iter().any(|k| k == "displacement arrows (m)"),
        "{:?}",
        d.keys
    );
    click(&mut h, "as colour");
    h.step();
    let d = h.state().view.drawn.clone();
    assert!(
        d.keys.iter().any(|k| k == "displacement (m)"),
        "{:?}",
        d.keys
    );
    assert!(
        d.displacements > 0 && d.longest_arrow_px == 0.0,
        "colour, not arrows"
    );
}

/// Defect 3: every colouring and every overlay has a key, with its unit.
#[test]
fn every_colouring_and_overlay_has_a_key_with_its_unit() {
    let _serial = serial();
    let mut h = harness(small_scene());
    run_to(&mut h, 0.05);
    let keys = |h: &Harness<'_, SandApp>| h.state().view.drawn.keys.clone();
    assert!(keys(&h).iter().any(|k| k == "material"), "{:?}", keys(&h));
    for (mode, key) in [
        (ColourMode::Speed, "speed (m/s)"),
        (ColourMode::Radius, "radius (m)"),
    ] {
        h.state_mut().view.colour = mode;
        h.step();
        assert!(keys(&h).iter().any(|k| k == key), "{key}: {:?}", keys(&h));
    }
    click(&mut h, "Set layers");
    h.step();
    assert!(
        keys(&h)
            .iter()
            .any(|k| k.starts_with("layer (bands of 2 cm)")),
        "{:?}",
        keys(&h)
    );
    for (overlay, key) in [
        ("force chains", "force chains: normal force (N)"),
        ("velocities", "velocity arrows (m/s)"),
        ("wall forces", "wall forces (N)"),
    ] {
        click(&mut h, overlay);
        h.step();
        assert!(keys(&h).iter().any(|k| k == key), "{key}: {:?}", keys(&h));
        if overlay == "velocities" {
            assert!(
                h.state().view.drawn.longest_arrow_px >= 14.0,
                "the fastest velocity arrow is readable: {} px",
                h.state().view.drawn.longest_arrow_px
            );
        }
        click(&mut h, overlay);
    }
}

/// Defect 4: an export with no path says what is missing; a success is said in the status
/// bar, not in a window of problems.
#[test]
fn probe_export_says_what_it_did_in_the_status_bar() {
    let _serial = serial();
    let mut scene = small_scene();
    scene.probes.push(ProbeSpec::Energy);
    scene.settings.probe_every = 10;
    let mut h = harness(scene);
    run_to(&mut h, 0.01);
    click(&mut h, "Export probes (CSV)");
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(notice.contains("no path given"), "{notice}");
    assert!(h.state().messages.is_empty());
    let scratch = Scratch::new("export");
    let dir = scratch.path("export");
    h.state_mut().typed_path = dir.display().to_string();
    click(&mut h, "Export probes (CSV)");
    let notice = h.state().notice.clone().unwrap_or_default();
    assert!(notice.starts_with("wrote 1 probe series"), "{notice}");
    assert!(h.state().messages.is_empty(), "{:?}", h.state().messages);
    h.step();
    assert!(
        h.query_by_label(&notice).is_some(),
        "the status bar shows it"
    );
    assert!(h.query_by_label("Problems").is_none());
    assert!(std::fs::read_dir(&dir).unwrap().count() >= 1);
}

/// Defect 5: a disc placed while paused keeps the contact history of the others, and Reset
/// says where it goes.
#[test]
fn an_edit_while_paused_keeps_the_contact_history_and_reset_says_its_target() {
    let _serial = serial();
    let mut h = harness(small_scene());
    run_to(&mut h, 0.08);
    let s = h.state().run.snapshot().cloned().unwrap();
    let (links, wall_links) = (s.links.len(), s.wall_links.len());
    assert!(
        links > 10 && wall_links > 5,
        "a settled lattice: {links}, {wall_links}"
    );
    assert!(h.query_by_label("Reset to t = 0").is_some());
    click(&mut h, "Disc");
    let at = screen(&h, DVec2::new(0.015, 0.09));
    click_at(&mut h, at);
    let doc = h.state().scene().clone();
    assert_eq!(
        doc.discs.len(),
        s.pos.len() + 1,
        "the disc is added to the run's state"
    );
    let st = doc.state.clone().expect("the run's state");
    assert_eq!(st.contacts.len(), links, "the disc-disc history is kept");
    assert_eq!(
        st.wall_contacts.len(),
        wall_links,
        "the disc-wall history is kept"
    );
    h.step();
    let label = format!("Reset to t = {:.4} s", st.time);
    assert!(
        h.query_by_label(&label).is_some(),
        "Reset names its target: {label}"
    );
    // The state saves with its contacts, and plays on.
    let scratch = Scratch::new("edited_paused");
    let path = scratch.path("edited_paused.json");
    h.state_mut().save_to(path.clone());
    let saved = Scene::load(&path).unwrap();
    assert_eq!(saved.state.unwrap().contacts.len(), links);
    let t = st.time;
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, |a| time(a) > t + 0.005),
        "the edited state plays on: {:?}",
        h.state().messages
    );
    assert!(h.state().messages.is_empty());
}

/// Defect 6: a disc placed deep in a spline is an initial overlap, named with the wall and
/// its segment; the message is whole with the console open; dt is not shown as zero.
#[test]
fn an_initial_overlap_names_the_wall_and_its_segment() {
    let _serial = serial();
    let mut scene = small_scene();
    let curve = SplineWallSpec::through(vec![
        DVec2::new(0.0, 0.06),
        DVec2::new(0.03, 0.05),
        DVec2::new(0.06, 0.055),
        DVec2::new(0.1, 0.05),
    ]);
    let mut spline = WallSpec::new(WallShape::Spline(curve), "sand");
    spline.name = Some("bed".into());
    scene.walls.push(spline);
    // A saved state (as after an edit while paused): the loader's start check does not apply.
    scene.state = Some(sand::scene::StateSpec {
        time: 0.5,
        ..Default::default()
    });
    scene.discs.push(sand::scene::DiscSpec::new(
        DVec2::new(0.045, 0.0535),
        0.003,
        "sand",
    ));
    let mut h = harness(scene);
    click(&mut h, "console");
    h.step();
    click(&mut h, "Play");
    h.step();
    let m = h.state().messages.clone();
    assert_eq!(m.len(), 1, "{m:?}");
    assert!(
        m[0].contains("initial overlap")
            && m[0].contains("wall 1 (spline \"bed\", segment")
            && !m[0].contains("diverged"),
        "{}",
        m[0]
    );
    h.step();
    let label = h.get_by_label(&m[0]);
    assert!(
        label.rect().right() <= 1280.0 && label.rect().left() >= 0.0,
        "the message lies within the window: {:?}",
        label.rect()
    );
    assert!(h.query_by_label("dt = 0.000e0 s").is_none());
    assert!(
        h.query_by_label("dt: – (the scene does not build)")
            .is_some()
    );
}

/// Defect 6: a plane shows its solid side.
#[test]
fn a_plane_is_hatched_on_its_solid_side() {
    let _serial = serial();
    let mut scene = small_scene();
    let plane = WallSpec::new(
        WallShape::Plane {
            point: DVec2::new(0.0, 0.0),
            normal: DVec2::Y,
        },
        "sand",
    );
    scene.walls.push(plane);
    let mut h = harness(scene);
    h.step();
    assert!(
        h.state().view.drawn.plane_hatches > 10,
        "{}",
        h.state().view.drawn.plane_hatches
    );
}

/// Defect 7: a shipped example is never overwritten by Save.
#[test]
fn a_shipped_example_is_never_overwritten() {
    let _serial = serial();
    let example =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/column_collapse.json");
    let bytes = std::fs::read(&example).unwrap();
    let mut h = harness(small_scene());
    open_typed(&mut h, &example.display().to_string());
    assert_eq!(h.state().document().path(), Some(example.as_path()));
    click(&mut h, "Disc");
    let at = h.state().view.canvas_rect.center() + vec2(0.0, -200.0);
    click_at(&mut h, at);
    assert!(h.state().document().dirty());
    // Ctrl+S, with the example's path still typed: refused.
    h.key_press_modifiers(Modifiers::COMMAND, Key::S);
    h.step();
    let after = std::fs::read(&example).unwrap();
    if after != bytes {
        std::fs::write(&example, &bytes).unwrap();
    }
    assert!(after == bytes, "Save overwrote the shipped example");
    assert!(
        h.state()
            .messages
            .iter()
            .any(|m| m.contains("shipped example")),
        "{:?}",
        h.state().messages
    );
    assert!(h.state().document().dirty());
    h.step();
    let status = format!(
        "{} * (a shipped example: Save writes a new file)",
        example.display()
    );
    assert!(
        h.query_by_label(&status).is_some(),
        "the status bar says it"
    );
}

/// Defect 8: plots name both axes with units, profiles stand height up, the tracked plots
/// wait for a tracked disc, and opening the probe plots keeps the canvas's framing.
#[test]
fn plots_name_their_axes_and_the_canvas_keeps_its_framing() {
    let _serial = serial();
    let mut scene = small_scene();
    scene.probes.push(ProbeSpec::Depth {
        from: DVec2::new(0.0, 0.0),
        to: DVec2::new(0.1, 0.0),
        bins: 10,
        moving: 0.001,
    });
    scene.probes.push(ProbeSpec::Velocity {
        at: 0.05,
        half_width: 0.02,
        bottom: 0.0,
        top: 0.1,
        bins: 10,
    });
    scene.probes.push(ProbeSpec::Energy);
    scene.settings.probe_every = 10;
    let mut h = harness(scene);
    h.run_steps(3);
    let rect = h.state().view.canvas_rect;
    let before = h.state().view.camera.visible(rect);
    run_to(&mut h, 0.03);
    let after = h.state().view.camera.visible(h.state().view.canvas_rect);
    let eps = 1e-9;
    assert!(
        after.0.x <= before.0.x + eps
            && after.0.y <= before.0.y + eps
            && after.1.x >= before.1.x - eps
            && after.1.y >= before.1.y - eps,
        "what was in view stays in view: {before:?} then {after:?}"
    );
    let plotted = h.state().view.plotted.clone();
    assert!(plotted.len() >= 4, "{plotted:?}");
    for p in &plotted {
        for label in [&p.x_label, &p.y_label] {
            assert!(
                label.contains(" (") && label.ends_with(')'),
                "{}: an axis without its unit: {label:?}",
                p.title
            );
        }
        assert!(p.points > 0, "{}: an empty plot", p.title);
    }
    let velocity = plotted
        .iter()
        .find(|p| p.title.contains("velocity profile"))
        .expect("the velocity profile");
    assert_eq!(
        (velocity.x_label.as_str(), velocity.y_label.as_str()),
        ("vx (m/s)", "height (m)")
    );
    let depth = plotted
        .iter()
        .find(|p| p.title.contains("flow depth profile"))
        .unwrap();
    assert_eq!(depth.y_label, "flow depth (m)");
    let energy = plotted
        .iter()
        .find(|p| p.title.ends_with(": energy"))
        .unwrap();
    assert_eq!(
        energy.curves.len(),
        4,
        "its legend row names the four curves"
    );
    assert!(
        !plotted.iter().any(|p| p.title.contains("disc")),
        "no tracked plot yet"
    );
    // Opening the console narrows the canvas: what was in view stays in view.
    let rect = h.state().view.canvas_rect;
    let before = h.state().view.camera.visible(rect);
    click(&mut h, "console");
    h.run_steps(3);
    assert!(h.state().view.canvas_rect.width() < rect.width() - 100.0);
    let after = h.state().view.camera.visible(h.state().view.canvas_rect);
    assert!(
        after.0.x <= before.0.x + eps
            && after.0.y <= before.0.y + eps
            && after.1.x >= before.1.x - eps
            && after.1.y >= before.1.y - eps,
        "with the console open, what was in view stays in view: {before:?} then {after:?}"
    );
}

/// Defect 9: the rate of steps is not shown while paused.
#[test]
fn steps_per_second_reads_nothing_while_paused() {
    let _serial = serial();
    let mut h = harness(small_scene());
    run_to(&mut h, 0.01);
    assert_eq!(h.state().run.snapshot().unwrap().steps_per_second, 0.0);
    assert!(h.query_by_label("– steps/s").is_some());
}

/// Defect 9: the console prints a table by its contents, bounded.
#[test]
fn the_console_prints_tables_by_their_contents() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "console");
    h.step();
    console_line(&mut h, "print({1, 2, x = 3, t = {y = 'a'}})");
    let want = "{1, 2, t = {y = \"a\"}, x = 3}";
    assert!(
        wait_until(&mut h, |a| a.console.lines.iter().any(|(_, l)| l == want)),
        "{:?}",
        h.state().console.lines
    );
    console_line(
        &mut h,
        "local t = {} for k = 1, 100000 do t[k] = k end print(t)",
    );
    assert!(
        wait_until(&mut h, |a| a
            .console
            .lines
            .iter()
            .any(|(_, l)| l.starts_with("{1, 2, 3") && l.ends_with("…}"))),
        "{:?}",
        h.state().console.lines.last()
    );
    let longest = h.state().console.lines.iter().map(|(_, l)| l.len()).max();
    assert!(longest.unwrap() < 2100, "bounded: {longest:?}");
}

/// Defect 9: discs are drawn round at every zoom: the polygon's gap to the circle stays under
/// a quarter of a pixel, from a sub-pixel disc to one filling the screen.
#[test]
fn discs_are_drawn_round_at_every_zoom() {
    for r in [0.75f32, 2.0, 5.0, 12.0, 50.0, 300.0, 2000.0, 10_000.0] {
        let n = sand::app::canvas::disc_sides(r);
        let gap = r * (1.0 - (std::f32::consts::PI / n as f32).cos());
        assert!(
            gap <= sand::app::canvas::ROUND_TOLERANCE_PX + 1e-4,
            "a disc of {r} px as {n} sides is {gap} px off its circle"
        );
    }
    // And a disc of 5 px is not a diamond.
    assert!(sand::app::canvas::disc_sides(5.0) >= 8);
}

/// Defect 9: a tool that makes discs shows its material, never a blank picker.
#[test]
fn a_tool_material_is_never_blank() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Disc");
    h.step();
    assert_eq!(h.state().tools.material, "sand");
}

/// Issue 12 in the GUI: "Run until ratio <" plays until the sample has settled, then pauses.
#[test]
fn run_until_ratio_settles_then_pauses() {
    let _serial = serial();
    let mut scene = small_scene();
    scene.discs.clear(); // only the lattice, which settles
    scene.settings.damping = Some(sand::scene::DampingSpec::Viscous { c: 30.0 });
    let mut h = harness(scene);
    h.state_mut().run.until_ratio = 1e-2;
    click(&mut h, "Run until ratio <");
    assert!(
        wait_until(&mut h, |a| a.run.loaded()
            && a.run.snapshot().is_some_and(|s| !s.playing && s.time > 0.0)),
        "the run pauses by itself"
    );
    let s = h.state().run.snapshot().cloned().unwrap();
    let r = s.unbalanced.expect("contacts");
    assert!(r < 1e-2, "settled: ratio {r}");
    h.step();
    assert!(h.query_by_label(&format!("unbalanced {r:.2e}")).is_some());
}

/// Issue 10: snapping to an existing point, held off by Alt; the cursor's coordinates show.
#[test]
fn snapping_catches_a_wall_corner_unless_alt_is_held() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "snap");
    assert!(h.state().tools.snap);
    click(&mut h, "Segment");
    let corner = screen(&h, DVec2::new(0.1, 0.0));
    let near = corner + vec2(3.0, -2.0);
    let far = h.state().view.canvas_rect.center() + vec2(-100.0, -150.0);
    drag(&mut h, near, far);
    let w = h.state().scene().walls.last().unwrap().clone();
    assert_eq!(
        ends(&w).map(|e| e.0),
        Some(DVec2::new(0.1, 0.0)),
        "the end snapped to the box's corner"
    );
    h.hover_at(far);
    h.step();
    assert!(
        h.query_by_label_contains("x = ").is_some(),
        "the cursor readout"
    );
    // With Alt held, the press lands where it is.
    h.event(Event::ModifiersChanged(Modifiers::ALT));
    drag(&mut h, near, far);
    h.event(Event::ModifiersChanged(Modifiers::NONE));
    h.step();
    let w = h.state().scene().walls.last().unwrap().clone();
    assert_near(
        ends(&w).unwrap().0,
        world(&h, near),
        tiny(&h),
        "Alt holds snapping off",
    );
}

/// Issue 11 in the GUI: the Measure tool places a measurement circle, drawn and recorded.
#[test]
fn the_measure_tool_places_a_measurement_circle() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Measure");
    let c = screen(&h, DVec2::new(0.05, 0.01));
    let edge = screen(&h, DVec2::new(0.07, 0.01));
    drag(&mut h, c, edge);
    match h.state().scene().probes.as_slice() {
        [ProbeSpec::Circle { center, radius }] => {
            assert_near(*center, world(&h, c), tiny(&h), "centre");
            assert!((radius - world(&h, c).distance(world(&h, edge))).abs() < tiny(&h));
        }
        other => panic!("one circle expected: {other:?}"),
    }
    h.state_mut()
        .change_document_untracked(|d| d.settings.probe_every = 10);
    run_to(&mut h, 0.05);
    let rec = h.state().run.runner().probes().lock().unwrap().clone();
    let last = rec.samples[0].last().unwrap();
    assert!(last[0] > 0.0 && last[0] < 1.0, "a porosity: {}", last[0]);
    assert!(
        h.state()
            .view
            .plotted
            .iter()
            .any(|p| p.title.contains("porosity"))
    );
}

/// Issue 10: the inspector edits a selected wall's coordinates exactly, undoably.
#[test]
fn the_inspector_edits_a_walls_coordinates_exactly_with_undo() {
    let _serial = serial();
    let mut scene = small_scene();
    let seg = WallSpec::new(
        WallShape::Segment {
            a: DVec2::new(0.0123, 0.07),
            b: DVec2::new(0.0877, 0.07),
        },
        "sand",
    );
    scene.walls.push(seg);
    let mut h = harness(scene);
    let mid = screen(&h, DVec2::new(0.05, 0.07));
    click_at(&mut h, mid);
    assert_eq!(h.state().tools.selection(), Selection::Wall(1));
    h.step();
    assert_eq!(
        h.get_all_by(|n| n.numeric_value() == Some(0.0123)).count(),
        1,
        "one field shows a.x"
    );
    h.get_by(|n| n.numeric_value() == Some(0.0123))
        .set_value_accesskit(0.0234);
    h.step();
    h.step();
    assert_eq!(
        ends(&h.state().scene().walls[1]).map(|e| e.0),
        Some(DVec2::new(0.0234, 0.07)),
        "a.x typed"
    );
    h.get_by(|n| n.numeric_value() == Some(0.0877))
        .set_value_accesskit(0.09);
    h.step();
    h.step();
    assert_eq!(
        ends(&h.state().scene().walls[1]).map(|e| e.1),
        Some(DVec2::new(0.09, 0.07)),
        "b.x typed"
    );
    undo_key(&mut h);
    assert_eq!(
        ends(&h.state().scene().walls[1]).map(|e| e.1),
        Some(DVec2::new(0.0877, 0.07)),
        "undone"
    );
    undo_key(&mut h);
    assert_eq!(
        ends(&h.state().scene().walls[1]).map(|e| e.0),
        Some(DVec2::new(0.0123, 0.07)),
        "undone"
    );
}

/// Issue 16: dragging a number of the inspector changes the document on every frame of the
/// drag, and the whole drag is one undo step (not one per frame).
#[test]
fn dragging_an_inspector_value_is_one_undo_step() {
    let _serial = serial();
    let mut h = harness(small_scene());
    let p = screen(&h, DVec2::new(0.05, 0.085));
    click_at(&mut h, p);
    let Selection::Disc(i) = h.state().tools.selection() else {
        panic!("the disc is selected: {:?}", h.state().tools.selection());
    };
    h.step();
    let x0 = h.state().scene().discs[i].pos.x;
    let field = h.get_by(|n| n.numeric_value() == Some(x0)).rect().center();
    let undo_before = next_undo(&h);
    let seen = drag_field(&mut h, field, 12.0, |app| app.scene().discs[i].pos.x);
    assert!(
        seen.len() >= 3 && seen.iter().all(|&x| x > x0),
        "the drag moved the disc on several frames: {x0} then {seen:?}"
    );
    assert_eq!(
        h.state().document().history().next_undo(),
        Some("edit disc")
    );
    // One undo takes the whole drag back; the step before it is what it was before.
    undo_key(&mut h);
    assert_eq!(
        h.state().scene().discs[i].pos.x,
        x0,
        "one undo undoes the drag"
    );
    assert_eq!(next_undo(&h), undo_before, "and only the drag");
    // A second drag is a step of its own (undo dropped the selection: select again).
    click_at(&mut h, p);
    h.step();
    let field = h.get_by(|n| n.numeric_value() == Some(x0)).rect().center();
    drag(&mut h, field, field + vec2(30.0, 0.0));
    h.step();
    let x1 = h.state().scene().discs[i].pos.x;
    assert!(x1 > x0, "the second drag moved it: {x1}");
    undo_key(&mut h);
    assert_eq!(h.state().scene().discs[i].pos.x, x0);
}

/// Issue 16: taking the run's state for an edit does not block the UI. With the runner held
/// (as if mid-batch on a large scene), an edit of the paused run waits for the state while
/// the frames go on; once the runner answers, the edit applies to the run's state.
#[test]
fn an_edit_waits_for_the_runs_state_without_blocking_the_ui() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Play");
    assert!(wait_until(&mut h, |a| time(a) > 0.01), "the run starts");
    let (release, held) = std::sync::mpsc::channel::<()>();
    let (entered_tx, entered) = std::sync::mpsc::channel::<()>();
    assert!(h.state().run.runner().send(Command::Call(Box::new(
        move |_: Option<&mut sand::sim::World>| {
            let _ = entered_tx.send(());
            let _ = held.recv();
        }
    ))));
    entered
        .recv_timeout(PATIENCE)
        .expect("the runner takes the command");
    let discs = h.state().run.snapshot().unwrap().pos.len();
    let before = h.state().scene().clone();
    // The toolbar's tools are off while the run plays (and the UI cannot know yet that the
    // held runner will pause): take the tool as its button would.
    h.state_mut().tools.set_tool(Tool::Disc);
    let at = screen(&h, DVec2::new(0.015, 0.09));
    click_at(&mut h, at);
    for _ in 0..10 {
        h.step();
    }
    assert!(
        h.state().waiting_for_state(),
        "the edit waits for the state"
    );
    assert_eq!(
        *h.state().scene(),
        before,
        "and is not made on the scene at t = 0"
    );
    assert!(h.state().messages.is_empty(), "{:?}", h.state().messages);
    assert!(h.query_by_label("taking the run's state…").is_some());
    release.send(()).unwrap();
    assert!(
        wait_until(&mut h, |a| !a.waiting_for_state()),
        "the state comes once the runner is free"
    );
    let doc = h.state().scene();
    let st = doc.state.as_ref().expect("the document is the run's state");
    assert!(st.time > 0.01, "at the time the run paused: {}", st.time);
    assert_eq!(doc.discs.len(), discs + 1, "with the disc added");
    assert!(
        !h.state().run.loaded() && !h.state().playing(),
        "the run is paused and dropped"
    );
    assert!(h.state().messages.is_empty(), "{:?}", h.state().messages);
    // Play runs the edited state; Reset goes back to it (its time, the disc added).
    let t_edit = st.time;
    h.step();
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, |a| time(a) > st_time(a)),
        "the edited state runs"
    );
    click(&mut h, "Pause");
    assert!(wait_until(&mut h, |a| a.state_at_hand()), "paused");
    let label = format!("Reset to t = {t_edit:.4} s");
    click(&mut h, &label);
    assert!(!h.state().run.loaded(), "Reset drops the run");
    let shown = h.state_mut().shown();
    assert_eq!(shown.time, t_edit, "back to the edited state's time");
    assert_eq!(shown.pos.len(), discs + 1, "with the disc added");
    assert!(h.state().messages.is_empty(), "{:?}", h.state().messages);
}

/// The time of the document's saved state (0 without one).
fn st_time(a: &SandApp) -> f64 {
    a.scene().state.as_ref().map_or(0.0, |s| s.time)
}

/// A small box of 30 random convex polygons (4 to 6 sides) on a dense lattice just above the
/// floor, and no disc: whatever an overlay draws here, it draws for polygons.
const POLYGONS: &str = r#"{
  "version": 1,
  "gravity": [0, -9.81],
  "materials": {
    "rock": {"density": 2650, "kn": 1000000.0, "kt": 500000.0, "friction": 0.5, "restitution": 0.5}
  },
  "walls": [
    {"type": "polyline", "points": [[0, 0.1], [0, 0], [0.1, 0], [0.1, 0.1]],
     "material": "rock", "name": "box"}
  ],
  "polygon_generators": [
    {"kind": "dense", "n": 10, "m": 3, "origin": [0.005, 0.0047], "size": [0.007, 0.009],
     "sides": [4, 6], "elongation": [1.0, 1.5], "rounding": 0.0003, "material": "rock",
     "seed": 3}
  ]
}"#;

fn polygon_scene() -> Scene {
    Scene::from_json(POLYGONS).expect("the polygon test scene parses")
}

/// Issue 18: the polygons of a scene are drawn (every one inside the view, none as a disc),
/// coloured by their size with the key saying what size a polygon has.
#[test]
fn polygons_are_drawn() {
    let _serial = serial();
    let mut h = harness(polygon_scene());
    let s = h.state_mut().shown();
    assert_eq!(
        (s.pos.len(), s.polygons.len()),
        (0, 30),
        "30 polygons, no disc"
    );
    assert_eq!(s.polygons.start.len(), 31);
    for i in 0..30 {
        let o = s.polygons.outline(i);
        assert!((4..=6).contains(&o.len()), "4 to 6 sides: {}", o.len());
        // The outline is the user's polygon placed: its vertices lie on the bounding circle
        // or inside it, the farthest on it.
        let far = o
            .iter()
            .map(|q| q.distance(s.polygons.pos[i]))
            .fold(0.0, f64::max);
        assert!(
            (far - s.polygons.radius[i]).abs() < 1e-12,
            "{far} vs {}",
            s.polygons.radius[i]
        );
    }
    h.step();
    let d = h.state().view.drawn.clone();
    assert_eq!((d.discs, d.polygons), (0, 30), "every polygon drawn: {d:?}");
    assert!(d.keys.iter().any(|k| k == "material"), "{:?}", d.keys);
    h.state_mut().view.colour = sand::app::canvas::ColourMode::Radius;
    h.step();
    let keys = h.state().view.drawn.keys.clone();
    assert!(
        keys.iter().any(|k| k.contains("bounding circle")),
        "{keys:?}"
    );
    assert_eq!(h.state().view.drawn.polygons, 30);
}

/// Issue 18: links, force chains and wall forces on a pile of polygons, one per contact point
/// (a face on a face carries two), through the contact points; velocity arrows from the
/// centroids.
#[test]
fn links_and_force_chains_on_a_polygon_pile() {
    let _serial = serial();
    let mut h = harness(polygon_scene());
    run_until(&mut h, 0.08);
    h.step();
    let s = h.state().run.snapshot().cloned().expect("a snapshot");
    let between = s
        .polygon_links
        .iter()
        .filter(|l| l.partner().is_some())
        .count();
    let pressed = |partner: bool| {
        s.polygon_links
            .iter()
            .filter(|l| l.partner().is_some() == partner && l.fn_ > 0.0)
            .count()
    };
    assert!(
        between > 10 && pressed(false) > 5,
        "a pile: {between} contacts"
    );
    for label in ["links", "force chains", "wall forces", "velocities"] {
        click(&mut h, label);
    }
    h.step();
    let d = h.state().view.drawn.clone();
    assert_eq!(
        d.links, between,
        "a link per contact point between polygons"
    );
    assert_eq!(d.chains, pressed(true), "a chain per pressed contact point");
    assert_eq!(
        d.wall_forces,
        pressed(false),
        "a push per pressed point on the walls"
    );
    assert!(d.arrows > 0, "velocity arrows on the polygons: {d:?}");
    assert!(
        d.keys.iter().any(|k| k.starts_with("force chains")),
        "{:?}",
        d.keys
    );
}

/// Issue 18: a polygon of the run is tracked by a click: its path follows its centroid, its
/// speed and height are plotted under its name.
#[test]
fn a_tracked_polygon_has_its_path_and_plots() {
    let _serial = serial();
    let mut h = harness(polygon_scene());
    run_to(&mut h, 0.01);
    let s = h.state().run.snapshot().cloned().unwrap();
    let k = 25;
    let at = screen(&h, s.polygons.pos[k]);
    click_at(&mut h, at);
    assert_eq!(h.state().view.tracked(), Some(Particle::Polygon(k)));
    run_until(&mut h, 0.03);
    h.step();
    let a = h.state();
    let path = a.view.track_path();
    assert!(path.len() >= 2, "a path: {} points", path.len());
    let now = a.run.snapshot().unwrap().polygons.pos[k];
    assert_eq!(*path.last().unwrap(), now, "the path ends at the centroid");
    let heights = &a.run.series().tracked_height;
    assert_eq!(
        *heights.last().unwrap(),
        now.y,
        "the height plotted is the centroid's"
    );
    assert!(
        a.view
            .plotted
            .iter()
            .any(|p| p.title == format!("polygon {k}: speed")),
        "{:?}",
        a.view.plotted.iter().map(|p| &p.title).collect::<Vec<_>>()
    );
}

/// Issue 18: "Set layers" bands the polygons by the height of their centroids, from the
/// lowest particle up, and colours by layer.
#[test]
fn layers_band_the_polygons_by_height() {
    let _serial = serial();
    let mut h = harness(polygon_scene());
    h.state_mut().view.layer_band = 0.005;
    click(&mut h, "Set layers");
    let s = h.state_mut().shown();
    let y0 = s
        .polygons
        .pos
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    let want: Vec<u32> = s
        .polygons
        .pos
        .iter()
        .map(|p| ((p.y - y0) / 0.005).floor() as u32)
        .collect();
    assert_eq!(h.state().view.polygon_layers(), &want[..]);
    assert!(
        want.iter().max() >= Some(&2),
        "three rows, three bands: {want:?}"
    );
    h.step();
    let d = h.state().view.drawn.clone();
    assert!(
        d.keys.iter().any(|k| k.starts_with("layer")),
        "{:?}",
        d.keys
    );
    assert_eq!(d.polygons, 30);
    // The polygons' layers and reference go with their scene (issue 16, defect 1).
    click(&mut h, "Set reference");
    assert_eq!(h.state().view.polygon_reference().len(), 30);
    menu(&mut h, "File", "New");
    let v = &h.state().view;
    assert!(v.polygon_layers().is_empty() && v.polygon_reference().is_empty());
}

/// Issue 18: displacements from the reference are drawn from the polygons' centroids, as
/// arrows with a key or as colours (one per polygon on screen).
#[test]
fn displacements_on_polygons() {
    let _serial = serial();
    let mut h = harness(polygon_scene());
    click(&mut h, "Set reference");
    h.step();
    assert_eq!(h.state().view.polygon_reference().len(), 30);
    assert!(
        h.state().view.drawn.notes.is_empty(),
        "the reference fits: {:?}",
        h.state().view.drawn.notes
    );
    run_until(&mut h, 0.03);
    h.step();
    let d = h.state().view.drawn.clone();
    assert!(d.displacements > 0 && d.longest_arrow_px >= 14.0, "{d:?}");
    assert!(d.keys.iter().any(|k| k.starts_with("displacement arrows")));
    click(&mut h, "as colour");
    h.step();
    let d = h.state().view.drawn.clone();
    assert_eq!(
        d.displacements, 30,
        "every polygon coloured by its displacement"
    );
    assert!(
        d.keys.iter().any(|k| k == "displacement (m)"),
        "{:?}",
        d.keys
    );
}
