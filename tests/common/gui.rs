//! What the GUI tests (tests/gui.rs, tests/gui_polygons.rs) share: the lock that runs them one
//! at a time, the app in a harness, and the input they drive it with (clicks on widgets and on
//! the canvas, drags, keys, undo and redo), with the view's conversions between the screen and
//! the world.
#![allow(dead_code)]

use egui::{Event, Key, Modifiers, PointerButton, Pos2, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use sand::app::SandApp;
use sand::scene::Scene;
use sand::sim::DVec2;
use std::sync::{Mutex, MutexGuard};

/// The lock of [`serial`].
static SERIAL: Mutex<()> = Mutex::new(());

/// Holds the lock that makes the tests run one at a time (a failed test does not block the
/// others: the poisoned lock is taken all the same).
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// The app on `scene` in a 1280x800 window.
pub fn harness(scene: Scene) -> Harness<'static, SandApp> {
    // The app has unlabelled number fields (DragValue): the accessibility check would refuse
    // it. And egui's default fonts have no glyph for the toolbar's "▶", "⏸" and "⟲" (drawn as
    // boxes): allow them, so the buttons are still found by their labels.
    let mut h = Harness::builder()
        .with_size(vec2(1280.0, 800.0))
        .with_accessibility_check(false)
        .allow_missing_glyphs()
        .build_ui_state(|ui, app: &mut SandApp| app.show(ui), {
            let mut app = SandApp::new(scene);
            // No system dialog in a test: a missing path is reported instead.
            app.native_dialogs = false;
            app
        });
    h.run_steps(3);
    assert!(
        h.state().view.canvas_rect.width() > 300.0 && h.state().view.canvas_rect.height() > 200.0,
        "the canvas is laid out: {:?}",
        h.state().view.canvas_rect
    );
    h
}

/// Clicks the widget labelled `label` (one frame per event).
pub fn click(h: &mut Harness<'_, SandApp>, label: &str) {
    h.get_by_label(label).click();
    h.step();
}

/// The primary button pressed (`true`) or released at `p`.
pub fn button(h: &mut Harness<'_, SandApp>, p: Pos2, pressed: bool) {
    h.event(Event::PointerButton {
        pos: p,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
    h.step();
}

/// A click on the canvas at `p`: move there, press, release.
pub fn click_at(h: &mut Harness<'_, SandApp>, p: Pos2) {
    h.hover_at(p);
    button(h, p, true);
    button(h, p, false);
}

/// A drag on the canvas: press at `a`, move to `b` in one move, release at `b`.
pub fn drag(h: &mut Harness<'_, SandApp>, a: Pos2, b: Pos2) {
    h.hover_at(a);
    button(h, a, true);
    h.hover_at(b);
    h.step();
    button(h, b, false);
}

/// Ctrl+Z.
pub fn undo_key(h: &mut Harness<'_, SandApp>) {
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
}

/// Ctrl+Shift+Z.
pub fn redo_key(h: &mut Harness<'_, SandApp>) {
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
}

/// The world point under screen point `p`, with the app's view and canvas.
pub fn world(h: &Harness<'_, SandApp>, p: Pos2) -> DVec2 {
    h.state()
        .view
        .camera
        .to_world(h.state().view.canvas_rect, p)
}

/// A world distance well below a pixel.
pub fn tiny(h: &Harness<'_, SandApp>) -> f64 {
    0.01 / h.state().view.camera.scale
}

/// Asserts that `got` is within `tol` (m) of `want`.
pub fn assert_near(got: DVec2, want: DVec2, tol: f64, what: &str) {
    assert!(
        got.distance(want) <= tol,
        "{what}: got {got:?}, want {want:?} (off by {:e} m, tolerance {tol:e} m)",
        got.distance(want)
    );
}

/// A key pressed (`true`) or released, with no modifier.
pub fn key(h: &mut Harness<'_, SandApp>, k: Key, pressed: bool) {
    h.event(Event::Key {
        key: k,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers: Modifiers::NONE,
    });
    h.step();
}

/// A key pressed and released.
pub fn press(h: &mut Harness<'_, SandApp>, k: Key) {
    h.key_press(k);
    h.step();
}

/// The screen point of world point `p`, with the app's view and canvas.
pub fn screen(h: &Harness<'_, SandApp>, p: DVec2) -> Pos2 {
    h.state()
        .view
        .camera
        .to_screen(h.state().view.canvas_rect, p)
}

/// The label of the step that Undo would take back, if any.
pub fn next_undo(h: &Harness<'_, SandApp>) -> Option<String> {
    h.state()
        .document()
        .history()
        .next_undo()
        .map(str::to_string)
}

/// Drags the numeric field at `field` to the right by `dx` points a frame for six frames, then
/// lets go; returns what `read` saw after each frame, repeats dropped (a drag-value field
/// changes the document while it is dragged, not only on release).
pub fn drag_field(
    h: &mut Harness<'_, SandApp>,
    field: Pos2,
    dx: f32,
    read: impl Fn(&SandApp) -> f64,
) -> Vec<f64> {
    h.hover_at(field);
    button(h, field, true);
    let mut seen = Vec::new();
    for k in 1..=6 {
        h.hover_at(field + vec2(dx * k as f32, 0.0));
        h.step();
        seen.push(read(h.state()));
    }
    button(h, field + vec2(6.0 * dx, 0.0), false);
    h.step();
    seen.dedup();
    seen
}
