//! GUI tests: the real app ([`SandApp::show`]) driven headless by egui_kittest, with real
//! clicks, drags and key presses, checked on the app's state and on what the canvas painted.
//!
//! The tests run one at a time (a shared lock): the runner threads of a test would otherwise
//! take the CPU from another test's frames, and one test measures how long frames take.

use egui::{Event, Key, Modifiers, PointerButton, Pos2, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use sand::app::SandApp;
use sand::app::canvas::Drawn;
use sand::app::runner::Command;
use sand::app::tools::{Selection, Tool, fill_discs};
use sand::scene::{Scene, WallKind};
use sand::sim::DVec2;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

/// Holds the lock that makes the tests run one at a time (a failed test does not block the
/// others: the poisoned lock is taken all the same).
fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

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

/// The app on `scene` in a 1280x800 window.
fn harness(scene: Scene) -> Harness<'static, SandApp> {
    // The app has unlabelled number fields (DragValue): the accessibility check would refuse
    // it. And egui's default fonts have no glyph for the toolbar's "▶", "⏸" and "⟲" (drawn as
    // boxes): allow them, so the buttons are still found by their labels.
    let mut h = Harness::builder()
        .with_size(vec2(1280.0, 800.0))
        .with_accessibility_check(false)
        .allow_missing_glyphs()
        .build_ui_state(|ui, app: &mut SandApp| app.show(ui), SandApp::new(scene));
    h.run_steps(3);
    assert!(
        h.state().canvas_rect.width() > 300.0 && h.state().canvas_rect.height() > 200.0,
        "the canvas is laid out: {:?}",
        h.state().canvas_rect
    );
    h
}

/// Runs frames (with short sleeps, for the runner thread) until `done` holds; false on timeout.
fn wait_until(
    h: &mut Harness<'_, SandApp>,
    timeout: Duration,
    done: impl Fn(&SandApp) -> bool,
) -> bool {
    let start = Instant::now();
    loop {
        h.step();
        if done(h.state()) {
            return true;
        }
        if start.elapsed() > timeout {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn time(app: &SandApp) -> f64 {
    app.snapshot.as_ref().map_or(0.0, |s| s.time)
}

fn steps(app: &SandApp) -> u64 {
    app.snapshot.as_ref().map_or(0, |s| s.steps)
}

/// Clicks the widget labelled `label` (one frame per event).
fn click(h: &mut Harness<'_, SandApp>, label: &str) {
    h.get_by_label(label).click();
    h.step();
}

fn button(h: &mut Harness<'_, SandApp>, p: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos: p,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
    h.step();
}

/// A click on the canvas at `p`: move there, press, release.
fn click_at(h: &mut Harness<'_, SandApp>, p: Pos2) {
    h.hover_at(p);
    button(h, p, true);
    button(h, p, false);
}

/// A drag on the canvas: press at `a`, move to `b` in one move, release at `b`.
fn drag(h: &mut Harness<'_, SandApp>, a: Pos2, b: Pos2) {
    h.hover_at(a);
    button(h, a, true);
    h.hover_at(b);
    h.step();
    button(h, b, false);
}

/// Ctrl+Z.
fn undo_key(h: &mut Harness<'_, SandApp>) {
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
}

/// Ctrl+Shift+Z.
fn redo_key(h: &mut Harness<'_, SandApp>) {
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
}

/// The world point under screen point `p`, with the app's view and canvas.
fn world(h: &Harness<'_, SandApp>, p: Pos2) -> DVec2 {
    h.state().view.to_world(h.state().canvas_rect, p)
}

/// A world distance well below a pixel.
fn tiny(h: &Harness<'_, SandApp>) -> f64 {
    0.01 / h.state().view.scale
}

fn assert_near(got: DVec2, want: DVec2, tol: f64, what: &str) {
    assert!(
        got.distance(want) <= tol,
        "{what}: got {got:?}, want {want:?} (off by {:e} m, tolerance {tol:e} m)",
        got.distance(want)
    );
}

/// Plays until the simulated time passes `t`, then pauses and waits for the pause.
fn run_until(h: &mut Harness<'_, SandApp>, t: f64) {
    click(h, "Play");
    assert!(
        wait_until(h, Duration::from_secs(20), |a| time(a) > t),
        "the run reaches t = {t} s (at {} s)",
        time(h.state())
    );
    click(h, "Pause");
    assert!(
        wait_until(h, Duration::from_secs(5), |a| !a.playing()),
        "the run pauses"
    );
}

#[test]
fn play_advances_time_and_pause_stops_it() {
    let _serial = serial();
    let mut h = harness(small_scene());
    assert!(!h.state().loaded && h.state().snapshot.is_none());
    click(&mut h, "Play");
    assert!(h.state().loaded, "Play loads the document into the runner");
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| time(a) > 0.0),
        "simulated time advances after Play"
    );
    assert!(h.state().playing());
    // The time keeps advancing, frame after frame.
    let t1 = time(h.state());
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| time(a) > t1),
        "simulated time keeps advancing"
    );
    click(&mut h, "Pause");
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| !a.playing()),
        "Pause stops the run"
    );
    let (t, n) = (time(h.state()), steps(h.state()));
    assert!(t > 0.0 && n > 0);
    for _ in 0..20 {
        std::thread::sleep(Duration::from_millis(10));
        h.step();
    }
    assert_eq!(time(h.state()), t, "the time stays put while paused");
    assert_eq!(steps(h.state()), n, "no step is run while paused");
    assert!(h.state().loaded, "the paused run is still loaded");
}

#[test]
fn segment_by_drag_then_undo_and_redo() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Segment");
    assert_eq!(h.state().tool, Tool::Segment);
    let rect = h.state().canvas_rect;
    let (a, b) = (
        rect.center() + vec2(-120.0, 20.0),
        rect.center() + vec2(130.0, -40.0),
    );
    let before = h.state().doc.clone();
    drag(&mut h, a, b);
    assert_eq!(h.state().canvas_rect, rect, "the canvas did not move");
    let (wa, wb) = (world(&h, a), world(&h, b));
    let tol = tiny(&h);
    let walls = &h.state().doc.walls;
    assert_eq!(walls.len(), before.walls.len() + 1, "the drag adds a wall");
    let added = walls.last().expect("a wall").clone();
    assert_eq!(added.kind, WallKind::Segment);
    assert_near(
        added.a.expect("end a"),
        wa,
        tol,
        "the segment starts at the press",
    );
    assert_near(
        added.b.expect("end b"),
        wb,
        tol,
        "the segment ends at the release",
    );
    assert!(h.state().dirty);

    undo_key(&mut h);
    assert_eq!(h.state().doc, before, "Ctrl+Z removes the segment");
    redo_key(&mut h);
    assert_eq!(
        h.state().doc.walls.len(),
        before.walls.len() + 1,
        "Ctrl+Shift+Z brings the segment back"
    );
    assert_eq!(h.state().doc.walls.last(), Some(&added));
    // And the same through the Edit menu.
    click(&mut h, "Edit");
    h.step(); // a menu shows from its second frame
    click(&mut h, "Undo add segment");
    assert_eq!(h.state().doc, before, "Edit > Undo removes the segment");
    click(&mut h, "Edit");
    h.step();
    click(&mut h, "Redo add segment");
    assert_eq!(h.state().doc.walls.last(), Some(&added), "Edit > Redo");
}

#[test]
fn spline_by_clicks_and_enter_then_drag_a_control_point() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Spline");
    assert_eq!(h.state().tool, Tool::Spline);
    let rect = h.state().canvas_rect;
    let c = rect.center();
    let screen = [
        c + vec2(-150.0, -60.0),
        c + vec2(-50.0, -90.0),
        c + vec2(50.0, -70.0),
        c + vec2(150.0, -100.0),
    ];
    let before = h.state().doc.clone();
    for p in screen {
        click_at(&mut h, p);
    }
    assert_eq!(
        h.state().tools.points().len(),
        4,
        "four control points clicked"
    );
    assert_eq!(h.state().doc, before, "no wall before Enter");
    h.key_press(Key::Enter);
    h.step();
    assert_eq!(h.state().canvas_rect, rect, "the canvas did not move");
    let tol = tiny(&h);
    let expected: Vec<DVec2> = screen.iter().map(|p| world(&h, *p)).collect();
    let walls = &h.state().doc.walls;
    assert_eq!(walls.len(), before.walls.len() + 1, "Enter adds the spline");
    let spline = walls.last().expect("a wall").clone();
    let index = walls.len() - 1;
    assert_eq!(spline.kind, WallKind::Spline);
    let pts = spline.points.clone().expect("control points");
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
    assert_eq!(h.state().doc, before, "Ctrl+Z removes the spline");
    redo_key(&mut h);
    assert_eq!(
        h.state().doc.walls.get(index),
        Some(&spline),
        "Ctrl+Shift+Z brings the spline back"
    );

    // Select the spline by clicking on it (at a control point, which it passes through), then
    // drag that control point elsewhere.
    click(&mut h, "Select");
    assert_eq!(h.state().tool, Tool::Select);
    click_at(&mut h, screen[1]);
    assert_eq!(
        h.state().selection,
        Selection::Wall(index),
        "a click on the spline selects it"
    );
    let to = c + vec2(-80.0, -30.0);
    drag(&mut h, screen[1], to);
    let moved = h.state().doc.walls[index]
        .points
        .clone()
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
        h.state().doc.walls[index].points.as_ref(),
        Some(&pts),
        "Ctrl+Z puts the control point back"
    );
}

#[test]
fn fill_adds_the_lattice_of_the_rectangle() {
    let _serial = serial();
    let mut h = harness(small_scene());
    click(&mut h, "Fill");
    assert_eq!(h.state().tool, Tool::Fill);
    let rect = h.state().canvas_rect;
    // Dragged from the lower right to the upper left: the corners are ordered by the tool.
    let (a, b) = (
        rect.center() + vec2(60.0, -20.0),
        rect.center() + vec2(-100.0, -100.0),
    );
    let before = h.state().doc.discs.len();
    drag(&mut h, a, b);
    assert_eq!(h.state().canvas_rect, rect, "the canvas did not move");
    let (wa, wb) = (world(&h, a), world(&h, b));
    let (lo, hi) = (wa.min(wb), wa.max(wb));
    let expected = fill_discs(&h.state().tools, lo, hi);
    assert!(!expected.is_empty(), "the rectangle holds a lattice");
    let discs = &h.state().doc.discs;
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
    assert_eq!(h.state().drawn.discs, 31 + expected.len());
    undo_key(&mut h);
    assert_eq!(h.state().doc.discs.len(), before, "Ctrl+Z removes the fill");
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
    assert!(nothing(&h.state().drawn), "no overlay by default");
    // Let the lattice fall onto the floor: contacts with the floor and between discs.
    run_until(&mut h, 0.05);
    h.step();
    let s = h.state().snapshot.clone().expect("a snapshot");
    assert!(!s.links.is_empty() && !s.wall_links.is_empty(), "contacts");
    assert_eq!(h.state().drawn.discs, 31, "every disc is drawn");
    assert!(nothing(&h.state().drawn), "still no overlay");

    for label in ["links", "force chains", "velocities", "wall forces"] {
        click(&mut h, label);
        h.step();
        let n = overlay_count(&h.state().drawn, label);
        assert!(n > 0, "{label} drawn once toggled on");
        let others: usize = ["links", "force chains", "velocities", "wall forces"]
            .iter()
            .filter(|l| **l != label)
            .map(|l| overlay_count(&h.state().drawn, l))
            .sum();
        assert_eq!(others, 0, "only {label} is drawn");
        click(&mut h, label);
        h.step();
        assert_eq!(
            overlay_count(&h.state().drawn, label),
            0,
            "{label} gone once toggled off"
        );
    }
    assert!(nothing(&h.state().drawn));

    // Displacements: none right after "Set reference", some after running on.
    click(&mut h, "Set reference");
    h.step();
    assert!(h.state().overlays.displacements, "Set reference shows them");
    assert_eq!(h.state().drawn.displacements, 0, "no displacement yet");
    let t = time(h.state());
    run_until(&mut h, t + 0.02);
    h.step();
    assert!(
        h.state().drawn.displacements > 0,
        "displacements drawn after running on"
    );
    click(&mut h, "displacements");
    h.step();
    assert_eq!(h.state().drawn.displacements, 0, "toggled off");
    click(&mut h, "displacements");
    h.step();
    assert!(h.state().drawn.displacements > 0, "toggled on again");
}

fn temp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sand-gui-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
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
    let dir = temp_dir();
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
    let before = h.state().doc.clone();
    open_typed(&mut h, &bad_json.display().to_string());
    let messages = h.state().messages.clone();
    assert_eq!(messages.len(), 1, "one message: {messages:?}");
    assert!(
        messages[0].contains("bad_syntax.json") && messages[0].contains("line"),
        "the message names the file and the line: {}",
        messages[0]
    );
    assert_eq!(h.state().doc, before, "the document is intact");
    assert_eq!(h.state().path, None);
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
    let p = h.state().canvas_rect.center() + vec2(0.0, -60.0);
    click_at(&mut h, p);
    assert_eq!(h.state().doc.discs.len(), before.discs.len() + 1);
    assert!(h.state().dirty);
    let edited = h.state().doc.clone();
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
    assert_eq!(h.state().doc, edited, "the edited document is intact");
    assert!(h.state().dirty, "and still unsaved");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn frames_never_wait_on_a_slow_runner() {
    let _serial = serial();
    let mut h = harness(small_scene());
    // 50 ms a step and a snapshot every 10 steps: a batch takes 0.5 s.
    h.state_mut().interval = 10;
    assert!(
        h.state()
            .runner
            .send(Command::SlowDown(Duration::from_millis(50)))
    );
    click(&mut h, "Play");
    assert!(h.state().loaded);
    let start = Instant::now();
    for _ in 0..20 {
        h.step();
    }
    let took = start.elapsed();
    eprintln!("20 frames while the runner is mid-batch: {took:?}");
    assert!(
        took < Duration::from_millis(400),
        "20 frames took {took:?}, under one batch (0.5 s)"
    );
    assert_eq!(
        time(h.state()),
        0.0,
        "those frames ran while the first batch was still running"
    );
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| time(a) > 0.0),
        "the slow run still advances"
    );
    assert_eq!(steps(h.state()) % 10, 0, "snapshots every 10 steps");
    h.state_mut().runner.send(Command::SlowDown(Duration::ZERO));
}

#[test]
fn a_runner_panic_is_reported_and_play_works_again() {
    let _serial = serial();
    let mut h = harness(small_scene());
    let before = h.state().doc.clone();
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| time(a) > 0.0),
        "the run starts"
    );
    assert!(h.state().runner.send(Command::Panic));
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| a
            .messages
            .iter()
            .any(|m| m.contains("panicked"))),
        "the panic is reported: {:?}",
        h.state().messages
    );
    assert!(
        !h.state().loaded && !h.state().playing(),
        "the run is dropped"
    );
    assert_eq!(h.state().doc, before, "the document is intact");
    h.step();
    click(&mut h, "Dismiss");
    assert!(h.state().messages.is_empty());
    click(&mut h, "Play");
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |a| time(a) > 0.0),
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
    match h.state().doc.probes.as_slice() {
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
    assert_eq!(h.state().doc.probes.len(), 2);
    h.state_mut().doc.settings.probe_every = 10;
    h.state_mut().revision += 1;
    run_until(&mut h, 0.02);
    let rec = h.state().runner.probes().lock().unwrap().clone();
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
        let s = h.state().snapshot.clone().unwrap();
        (s.time, s.pos.clone())
    };
    let path = temp_dir().join("running.json");
    h.state_mut().save_to(path.clone());
    assert!(
        wait_until(&mut h, Duration::from_secs(5), |_| path.exists()),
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
        wait_until(&mut h, Duration::from_secs(10), |a| a
            .messages
            .iter()
            .any(|m| m.contains("diverged"))),
        "divergence reported: {:?}",
        h.state().messages
    );
    assert!(!h.state().playing());
    assert_eq!(h.state().doc.discs.len(), small_scene().discs.len());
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
    let before = h.state().doc.discs.len();
    console_line(
        &mut h,
        "sand.lattice{kind=\"regular\", n=4, m=2, x0=0.02, y0=0.05, rmin=0.002, rmax=0.002, material=\"sand\"}",
    );
    assert!(
        wait_until(&mut h, Duration::from_secs(10), |a| a.doc.discs.len()
            == before + 8),
        "8 discs added: {} (console: {:?})",
        h.state().doc.discs.len(),
        h.state().console.lines
    );
    // The console's input has the keyboard (Ctrl+Z would undo its text): undo from the menu.
    click(&mut h, "Edit");
    h.step();
    click(&mut h, "Undo script");
    assert_eq!(
        h.state().doc.discs.len(),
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
        wait_until(&mut h, Duration::from_secs(10), |a| a.doc.discs.len()
            == before + 3),
        "3 discs from the loop: {:?}",
        h.state().console.lines
    );
    console_line(
        &mut h,
        "sand.disc{x = 0.0, y = 0.0, radius = -1, material = \"sand\"}",
    );
    assert!(
        wait_until(&mut h, Duration::from_secs(10), |a| a
            .console
            .lines
            .iter()
            .any(
                |(k, l)| *k == sand::app::console::LineKind::Error && l.contains("radius")
            )),
        "the error is shown: {:?}",
        h.state().console.lines
    );
    assert_eq!(
        h.state().doc.discs.len(),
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
        wait_until(&mut h, Duration::from_secs(30), |a| !a.console.running),
        "the script ends"
    );
    let code = std::fs::read_to_string(&file).unwrap();
    let mut host =
        sand::script::ScriptHost::new(sand::script::empty_scene(), sand::script::Limits::default())
            .unwrap();
    host.set_scene(small_scene());
    host.run_chunk("lattice.lua", &code).unwrap();
    assert_eq!(
        h.state().doc,
        host.scene(),
        "console: {:?}",
        h.state().console.lines
    );
}
