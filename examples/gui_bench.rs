//! The live view's cost, measured (not a test): 2e4 discs settling in a box, played in the
//! real app (kittest, no GPU) with force chains drawn. Prints the UI's CPU time per frame,
//! the runner's steps per second while the UI draws, and the same scene's headless steps per
//! second. Run: `cargo run --release --example gui_bench [DISCS]`.

use egui_kittest::Harness;
use sand::app::SandApp;
use sand::scene::Scene;
use std::time::{Duration, Instant};

fn scene(n: usize) -> Scene {
    // A dense lattice of about `n` discs in a box, 1.5 times as wide as high.
    let cols = ((n as f64 * 1.5).sqrt()).round() as usize;
    let rows = n.div_ceil(cols);
    let r = 0.003;
    let w = cols as f64 * 2.0 * r + 4.0 * r;
    let h = rows as f64 * 1.8 * r + 40.0 * r;
    Scene::from_json(&format!(
        r#"{{
  "version": 1, "gravity": [0, -9.81],
  "materials": {{"sand": {{"density": 2650, "kn": 1e5, "kt": 5e4, "friction": 0.5, "restitution": 0.3}}}},
  "walls": [{{"type": "polyline", "points": [[0, {h}], [0, 0], [{w}, 0], [{w}, {h}]], "material": "sand"}}],
  "generators": [{{"kind": "dense", "n": {cols}, "m": {rows}, "origin": [{o}, {o}],
                   "radius": [0.0025, 0.003], "material": "sand", "seed": 1}}]
}}"#,
        o = 1.2 * r
    ))
    .expect("the bench scene parses")
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(20_000);
    let sc = scene(n);
    // Headless: the same scene, the same number of steps per batch as the GUI's default.
    let mut world = sand::scene::build(&sc).expect("the bench scene builds");
    let discs = world.discs().len();
    world.advance(200).unwrap();
    let start = Instant::now();
    let steps = 1000;
    world.advance(steps).unwrap();
    let headless = steps as f64 / start.elapsed().as_secs_f64();

    let mut app = SandApp::new(sc);
    app.native_dialogs = false;
    app.overlays.forces = true;
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_accessibility_check(false)
        .allow_missing_glyphs()
        .build_ui_state(|ui, app: &mut SandApp| app.show(ui), app);
    h.run_steps(3);
    h.state_mut().play();
    // Warm up, then measure frames for a few seconds of wall-clock time.
    let warm = Instant::now();
    while warm.elapsed() < Duration::from_secs(2) {
        h.step();
    }
    let s0 = h.state().snapshot.as_ref().map_or(0, |s| s.steps);
    let start = Instant::now();
    let mut frames = 0;
    let mut frame_time = Duration::ZERO;
    let mut worst = Duration::ZERO;
    while start.elapsed() < Duration::from_secs(10) {
        let t = Instant::now();
        h.step();
        let dt = t.elapsed();
        frame_time += dt;
        worst = worst.max(dt);
        frames += 1;
        // About 60 frames a second, as a window would ask.
        std::thread::sleep(Duration::from_millis(16).saturating_sub(dt));
    }
    let s1 = h.state().snapshot.as_ref().map_or(0, |s| s.steps);
    let gui = (s1 - s0) as f64 / start.elapsed().as_secs_f64();
    let d = h.state().drawn.clone();
    println!("discs {discs}, chains drawn {}", d.chains);
    println!("headless steps/s {headless:.0}");
    println!(
        "GUI steps/s {gui:.0} ({:.2} of headless)",
        gui / headless.max(1e-9)
    );
    println!(
        "UI frame CPU time: mean {:.2} ms, worst {:.2} ms over {frames} frames",
        frame_time.as_secs_f64() * 1e3 / frames as f64,
        worst.as_secs_f64() * 1e3
    );
}
