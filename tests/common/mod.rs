//! Helpers shared by the physics tests: scenes from JSON, and closed forms.
#![allow(dead_code)]

use sand::scene::{Scene, build};
use sand::sim::World;
use serde_json::{Value, json};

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

/// Mass of a disc of unit thickness.
pub fn disc_mass(radius: f64, density: f64) -> f64 {
    density * std::f64::consts::PI * radius * radius
}

/// Relative error.
pub fn rel(measured: f64, exact: f64) -> f64 {
    ((measured - exact) / exact).abs()
}
