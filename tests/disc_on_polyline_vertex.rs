//! Regression: a disc resting exactly on a joint of a polyline feels one contact, not two.
//! A line of 50 collinear segments, a disc on vertex 25: one contact, reaction equal to the
//! weight (1e-6, the residual of the damped settling), static overlap `m g / kn` (a doubled
//! contact would halve it).

mod common;
use common::{disc_mass, material, rel, world};
use serde_json::json;

#[test]
fn disc_on_vertex_of_collinear_polyline() {
    let (r, rho, kn, g) = (0.01, 2500.0, 1e6, 9.81);
    let points: Vec<[f64; 2]> = (0..=50).map(|k| [0.01 * k as f64, 0.0]).collect();
    let x = points[25][0];
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, -g],
        "materials": {"m": material(kn, 0.5 * kn, 0.5, 0.5, rho)},
        "discs": [{"pos": [x, r], "radius": r, "material": "m"}],
        "walls": [{"type": "polyline", "points": points, "material": "m"}]
    }));
    while w.time() < 1.0 {
        w.step().unwrap();
        assert_eq!(
            w.wall_contacts().len(),
            1,
            "one contact at t = {}",
            w.time()
        );
    }
    let weight = disc_mass(r, rho) * g;
    assert!(rel(-w.wall_force()[0].y, weight) < 1e-6);
    let overlap = r - w.discs().pos[0].y;
    assert!(rel(overlap, weight / kn) < 1e-6);
    assert!(
        (w.discs().pos[0].x - x).abs() < 1e-12,
        "no sideways push at the joint"
    );
}
