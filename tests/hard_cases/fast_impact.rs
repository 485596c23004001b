//! Hard cases: fast impact on a thin wall (docs/hard-cases.md).

use super::{diverged, load, try_world, world};
use crate::common::rel;
use serde_json::json;

#[test]
fn fast_impact_on_a_thin_wall_never_tunnels() {
    let v = load("fast_impact");
    let mut w = world(&v);
    let (r, speed, e) = (0.01, 100.0, 0.8);
    let m = w.discs().mass[0];
    let mut in_contact = 0;
    let mut deepest: f64 = 0.0;
    for _ in 0..2000 {
        w.step().unwrap();
        let x = w.discs().pos[0].x;
        assert!(x < 0.0, "the centre reached the wall at step {}", w.steps());
        deepest = deepest.max(x + r);
        in_contact += usize::from(!w.wall_contacts().is_empty());
    }
    let rebound = -w.discs().vel[0].x / speed;
    let bound = speed * (m / 1e10).sqrt();
    eprintln!(
        "fast_impact: dt {:.3e} s ({:.4} r per step), {in_contact} steps in contact, deepest \
         overlap {:.4} r, restitution {rebound:.5}",
        w.settings().dt,
        speed * w.settings().dt / r,
        deepest / r
    );
    // The undamped overlap `v sqrt(m / kn)` bounds the damped one.
    assert!(deepest < bound, "overlap {deepest} beyond {bound}");
    // The contact lasts ~t_c / dt = pi sqrt(m / kn) / dt steps: about 15 at a tenth of the
    // critical step; it must be seen at each of them, not skipped.
    assert!(in_contact >= 10, "contact seen in {in_contact} steps only");
    // The clamped law's exact restitution is the material's; the onset treatment leaves
    // ~5e-4 (README); 2e-3 allows for the coarse sampling of a 15-step contact.
    assert!(rel(rebound, e) < 2e-3, "restitution {rebound}");
}

#[test]
fn fast_moving_wall_pushes_and_never_passes_a_disc() {
    let mut v = load("fast_impact");
    v["discs"][0]["vel"] = json!([0.0, 0.0]);
    v["walls"][0]["a"] = json!([0.02, -0.05]);
    v["walls"][0]["b"] = json!([0.02, 0.05]);
    v["walls"][0]["motion"] = json!({"velocity": [-100.0, 0.0]});
    let mut w = world(&v);
    for _ in 0..2000 {
        w.step().unwrap();
        let wall_x = 0.02 - 100.0 * w.time();
        assert!(
            w.discs().pos[0].x < wall_x,
            "wall passed the disc at step {}",
            w.steps()
        );
    }
    let out = -w.discs().vel[0].x;
    eprintln!("fast_impact (moving wall): disc leaves at {out:.3} m/s");
    // A moving wall of infinite mass: the disc leaves at (1 + e) v_wall; the same 2e-3 as above.
    assert!(rel(out, 180.0) < 2e-3, "{out}");
}

#[test]
fn fast_impact_on_a_soft_wall_stops_before_the_centre_crosses() {
    // kn 1e6: the overlap needed to stop the disc, v sqrt(m/kn) = 9 radii, cannot exist. On the
    // automatic step (a tenth of critical) the disc would move 1.4 radii per step: refused
    // before the run. On a step short enough to follow it, the run must stop (max_overlap)
    // while the contact is held, before the centre crosses the wall.
    let mut v = load("fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    let message = try_world(&v).expect_err("refused").to_string();
    assert!(message.starts_with("discs[0].vel"), "{message}");
    v["settings"]["dt"] = json!(2e-5);
    let mut w = world(&v);
    let d = diverged((0..10_000).try_for_each(|_| w.step()));
    eprintln!("fast_impact (soft): {message}; on dt = 2e-5 s: {d}");
    assert_eq!(d.disc, 0);
    assert!(d.reason.contains("overlap"), "{}", d.reason);
    assert!(
        w.discs().pos[0].x < 0.0,
        "the centre crossed before the stop"
    );
    assert_eq!(
        w.wall_contacts().len(),
        1,
        "the contact is held at the stop"
    );
}

#[test]
fn fast_impact_with_too_long_a_step_is_refused_before_the_run() {
    let mut v = load("fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    // Below the critical step (1.4e-3 s) but 100 m/s moves the disc 10 radii per step.
    v["settings"]["dt"] = json!(1e-3);
    let message = try_world(&v).expect_err("refused").to_string();
    eprintln!("fast_impact (long step): {message}");
    assert!(message.starts_with("discs[0].vel"), "{message}");
    assert!(message.contains("of its radius in one step"), "{message}");
    // The same for a wall moving that fast.
    v["discs"][0]["vel"] = json!([0.0, 0.0]);
    v["walls"][0]["motion"] = json!({"velocity": [-100.0, 0.0]});
    let message = try_world(&v).expect_err("refused").to_string();
    assert!(message.starts_with("walls[0].motion"), "{message}");
}
