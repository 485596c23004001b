//! Helpers shared by the integration tests: scenes from JSON and from the examples, a scratch
//! folder, and closed forms.
#![allow(dead_code)]

use sand::scene::{Scene, build};
use sand::sim::World;
use serde_json::{Value, json};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A material as JSON.
pub fn material(kn: f64, kt: f64, friction: f64, restitution: f64, density: f64) -> Value {
    json!({"density": density, "kn": kn, "kt": kt, "friction": friction, "restitution": restitution})
}

/// Parses a JSON value as a scene.
pub fn scene(v: Value) -> Scene {
    serde_json::from_value(v).expect("test scene parses")
}

/// Builds the world of a JSON scene.
pub fn world(v: Value) -> World {
    build(&scene(v)).expect("test scene builds")
}

/// The folder of the scenes shipped with the program.
pub fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

/// A scene file under `assets/scenes` (`name` without `.json`, with its subfolder if any) as
/// JSON, for a test to vary.
pub fn scene_json(name: &str) -> Value {
    let path = scenes_dir().join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"))
}

/// A scene of `assets/scenes` with `edit` applied to its JSON.
pub fn example(name: &str, edit: impl FnOnce(&mut Value)) -> Scene {
    let mut v = scene_json(name);
    edit(&mut v);
    scene(v)
}

/// Mass of a disc of unit thickness.
pub fn disc_mass(radius: f64, density: f64) -> f64 {
    density * std::f64::consts::PI * radius * radius
}

/// Relative error.
pub fn rel(measured: f64, exact: f64) -> f64 {
    ((measured - exact) / exact).abs()
}

/// A fresh folder under the system's temporary directory, removed when the test passes (kept
/// when it fails, to look at).
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// A new, empty folder named after the test binary's process, a counter and `name`.
    pub fn new(name: &str) -> Self {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "sand-test-{}-{}-{name}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("creating a scratch folder");
        Self { dir }
    }

    /// The folder.
    pub fn dir(&self) -> &std::path::Path {
        &self.dir
    }

    /// A file of the folder.
    pub fn path(&self, file: &str) -> PathBuf {
        self.dir.join(file)
    }

    /// Writes `scene` as pretty JSON into `file` of the folder.
    pub fn write(&self, file: &str, scene: &Value) -> PathBuf {
        self.write_text(file, &serde_json::to_string_pretty(scene).unwrap())
    }

    /// Writes `text` into `file` of the folder.
    pub fn write_text(&self, file: &str, text: &str) -> PathBuf {
        let path = self.path(file);
        std::fs::write(&path, text).expect("writing a scratch file");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}
