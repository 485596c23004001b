//! A disc rolling down a spline shaped as a circular arc against the same disc on the exact
//! arc wall: the same speed at the bottom (1%), and no jump in speed from one segment to the
//! next (no step larger than gravity alone gives over one step, g dt, within 1%).

mod common;
use common::{material, rel, world};
use serde_json::{Value, json};
use std::f64::consts::PI;

const RC: f64 = 0.5;
const R: f64 = 0.01;
const G: f64 = 9.81;

/// Runs the disc from 30 degrees up the bowl to its bottom; returns the speed there and the
/// largest change of speed in one step over g dt.
fn roll(wall: Value) -> (f64, f64) {
    // Start at rest with the static overlap, so that no transient hides a jump.
    let start = -PI / 2.0 - 30f64.to_radians();
    let m = 2500.0 * PI * R * R;
    let d = RC - R + m * G * 30f64.to_radians().cos() / 1e7;
    let c = [d * start.cos(), RC + d * start.sin()];
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, -G],
        "materials": {"m": material(1e7, 5e6, 0.5, 0.5, 2500.0)},
        "discs": [{"pos": c, "radius": R, "material": "m"}],
        "walls": [wall]
    }));
    let dt = w.settings().dt;
    let mut worst_jump: f64 = 0.0;
    let speed = loop {
        let (x0, v0) = (w.discs().pos[0].x, w.discs().vel[0].length());
        w.step().unwrap();
        let (x1, v1) = (w.discs().pos[0].x, w.discs().vel[0].length());
        worst_jump = worst_jump.max((v1 - v0).abs() / (G * dt));
        if x0 < 0.0 && x1 >= 0.0 {
            break v0 + (v1 - v0) * (-x0 / (x1 - x0));
        }
        assert!(w.time() < 2.0, "never reached the bottom");
    };
    (speed, worst_jump)
}

#[test]
fn rolling_on_a_spline_matches_the_exact_arc() {
    let a0 = -3.0 * PI / 4.0;
    let a1 = -PI / 4.0;
    let arc = json!({"type": "arc", "center": [0.0, RC], "radius": RC, "start": a0,
                     "sweep": a1 - a0, "material": "m"});
    let n = 19;
    let points: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = a0 + (a1 - a0) * k as f64 / (n - 1) as f64;
            [RC * a.cos(), RC + RC * a.sin()]
        })
        .collect();
    // Clamped with the circle's own tangents; a gap of 1e-6 m is far below the disc's static
    // overlap (m g / kn = 8e-7 m ... 1e-6 m), so the facets do not show.
    let spline = json!({"type": "spline", "points": points, "material": "m",
        "start_condition": "clamped", "start_tangent": [-a0.sin(), a0.cos()],
        "end_condition": "clamped", "end_tangent": [-a1.sin(), a1.cos()],
        "tolerance": 1e-6});
    let spec: sand::scene::WallSpec = serde_json::from_value(spline.clone()).unwrap();
    let sand::scene::WallShape::Spline(curve) = &spec.shape else {
        panic!("a spline wall reads as a spline");
    };
    let segments = sand::scene::spline::segment_count("spline", curve).unwrap();
    println!("the spline became {segments} segments");
    assert!(segments > 50, "a fine linearisation: {segments}");
    let (v_arc, jump_arc) = roll(arc);
    let (v_spline, jump_spline) = roll(spline);
    // Rolling without slip: v = sqrt(4/3 g h), h the drop of the centre.
    let h = (RC - R) * (1.0 - 30f64.to_radians().cos());
    let v_exact = (4.0 / 3.0 * G * h).sqrt();
    println!(
        "bottom speed: arc {v_arc:.6}, spline {v_spline:.6}, rolling closed form {v_exact:.6}; \
         largest step in speed / (g dt): arc {jump_arc:.4}, spline {jump_spline:.4}"
    );
    assert!(rel(v_spline, v_arc) < 1e-2);
    assert!(rel(v_arc, v_exact) < 1e-2);
    assert!(
        jump_spline < 1.01,
        "speed jumped by {jump_spline} g dt in one step"
    );
}
