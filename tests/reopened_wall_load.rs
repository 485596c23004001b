//! A reopened state reports the wall loads of the run it came from, to the bit, with
//! Rayleigh damping: a wall contact's load is its spring plus Rayleigh's tangential dashpot,
//! as the evaluation applies it (the state saves the applied tangential force). Rebuilt from
//! the spring alone, as it once was, the load of a sliding disc differs by the dashpot's
//! `b kt vt`.

mod common;
use common::{material, world};
use sand::scene::{Scene, build, state};
use serde_json::json;

#[test]
fn a_reopened_wall_contact_carries_its_rayleigh_load() {
    // A disc let go on a floor under gravity with a sideways part: it starts to roll, its
    // tangential spring loading up below the Coulomb cap, so that Rayleigh's tangential
    // dashpot (stiffness part 1e-5 s) adds to it.
    let v = json!({
        "version": 1, "gravity": [1.0, -9.81],
        "settings": {"damping": {"kind": "rayleigh", "mass": 0.0, "stiffness": 1e-5}},
        "materials": {"m": material(1e6, 5e5, 0.5, 0.5, 2500.0)},
        "discs": [{"pos": [0.0, 0.009992], "radius": 0.01, "material": "m"}],
        "walls": [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]
    });
    let original: Scene = serde_json::from_value(v.clone()).unwrap();
    let mut w = world(v);
    w.advance(50).expect("the run stays sound");
    let c = w.wall_contacts()[0];
    assert!(
        (c.ft_total - c.ft).abs() > 1e-6 * c.ft.abs().max(1e-9),
        "the dashpot acts: spring {} applied {}",
        c.ft,
        c.ft_total
    );
    // Saved to a file's text and read back.
    let saved = state::capture(&original, &w).to_json();
    let reopened =
        build(&Scene::from_json(&saved).expect("the state reads back")).expect("the state builds");
    let bits = |f: &[sand::sim::DVec2]| {
        f.iter()
            .map(|f| [f.x.to_bits(), f.y.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(
        bits(reopened.wall_force()),
        bits(w.wall_force()),
        "reopened {:?}, run {:?}",
        reopened.wall_force(),
        w.wall_force()
    );
    assert_eq!(
        reopened.wall_contacts()[0].ft_total.to_bits(),
        c.ft_total.to_bits()
    );
}
