//! Speed against error: the analytic cases of the core tests, run at time steps from 0.01 to
//! 0.5 of the critical step, with and without the onset treatment; the error against the
//! closed form and the wall time per simulated second.

use super::report::{Table, num};
use crate::scene::{DEFAULT_DT_SAFETY, Scene, build_with};
use crate::sim::World;
use crate::sim::particles::material::{duration_tension, restitution_tension};
use serde_json::{Value, json};
use std::time::Instant;

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const G: f64 = 9.81;

fn mass() -> f64 {
    RHO * std::f64::consts::PI * R * R
}

fn world(v: Value) -> World {
    let scene: Scene = serde_json::from_value(v).expect("bench scene parses");
    build_with(&scene, super::kernel()).expect("bench scene builds")
}

fn material(kn: f64, mu: f64, e: f64) -> Value {
    json!({"density": RHO, "kn": kn, "kt": 0.5 * kn, "friction": mu, "restitution": e})
}

/// One measured setting: error, and wall seconds per simulated second.
struct Point {
    error: f64,
    cost: f64,
}

/// Normal impact on a floor, e = 0.5, tension allowed: restitution and duration against
/// `exp(-pi zeta / sqrt(1 - zeta^2))` and `pi / (w0 sqrt(1 - zeta^2))`, the worst of three
/// onset phases. The disc starts a few steps away, so that the contact begins inside the run
/// and not inside the half step that the first evaluation stands for.
fn impact(safety: f64, onset: bool) -> Point {
    let (e, kn) = (0.5, 1e6);
    let (mut error, mut wall, mut sim) = (0.0f64, 0.0, 0.0);
    let scene = |gap: f64| {
        world(json!({
            "version": 1, "gravity": [0.0, 0.0],
            "settings": {"dt_safety": safety, "normal_model": "tension", "onset": onset},
            "materials": {"m": material(kn, 0.0, e)},
            "discs": [{"pos": [0.0, R + gap], "radius": R, "material": "m", "vel": [0.0, -1.0]}],
            "walls": [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]
        }))
    };
    let dt = scene(1.0).settings().dt;
    for phase in [0.13, 0.47, 0.81] {
        let gap = (3.0 + phase) * dt;
        let mut w = scene(gap);
        let start = Instant::now();
        while !(w.discs().vel[0].y > 0.0 && w.contact_count() == 0) {
            w.step().expect("impact runs");
        }
        wall += start.elapsed().as_secs_f64();
        sim += w.time();
        let v = w.discs().vel[0].y;
        let end = w.time() - (w.discs().pos[0].y - R) / v;
        let zeta = w.pairs().get(0, 0).zeta;
        let w0 = (kn / mass()).sqrt();
        let e_exact = restitution_tension(zeta);
        error = error
            .max(((v - e_exact) / e_exact).abs())
            .max(((end - gap) / duration_tension(w0, zeta) - 1.0).abs());
    }
    Point {
        error,
        cost: wall / sim,
    }
}

/// Slip to roll on a floor: the rolling speed `2 v0 / 3`.
fn slip_to_roll(safety: f64, onset: bool) -> Point {
    let (kn, mu, v0) = (1e7, 0.4, 1.0);
    let y = R - mass() * G / kn;
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, -G],
        "settings": {"dt_safety": safety, "onset": onset},
        "materials": {"m": material(kn, mu, 0.5)},
        "discs": [{"pos": [0.0, y], "radius": R, "material": "m", "vel": [v0, 0.0]}],
        "walls": [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]
    }));
    let t_end = 2.0 * v0 / (3.0 * mu * G);
    let start = Instant::now();
    while w.time() < t_end {
        w.step().expect("slip to roll runs");
    }
    let exact = 2.0 * v0 / 3.0;
    Point {
        error: ((w.discs().vel[0].x - exact) / exact).abs(),
        cost: start.elapsed().as_secs_f64() / w.time(),
    }
}

/// A frictionless elastic gas of 200 discs in a box for 1 s: the largest relative drift of
/// the total energy (kinetic plus the springs').
fn gas(safety: f64, onset: bool, duration: f64) -> Point {
    let mut discs = Vec::new();
    let mut seed = 12345u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for j in 0..10 {
        for i in 0..20 {
            discs.push(
                json!({"pos": [0.03 * i as f64 + 0.015, 0.03 * j as f64 + 0.015],
                              "radius": R, "material": "m", "vel": [next(), next()]}),
            );
        }
    }
    let wall = |p: [f64; 2], n: [f64; 2]| json!({"type": "plane", "point": p, "normal": n, "material": "m"});
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, 0.0], "settings": {"dt_safety": safety, "onset": onset},
        "materials": {"m": material(1e6, 0.0, 1.0)}, "discs": discs,
        "walls": [wall([0.0, 0.0], [0.0, 1.0]), wall([0.0, 0.3], [0.0, -1.0]),
                  wall([0.0, 0.0], [1.0, 0.0]), wall([0.6, 0.0], [-1.0, 0.0])]
    }));
    let energy = |w: &World| w.discs().kinetic_energy() + w.elastic_energy();
    let e0 = energy(&w);
    let mut worst: f64 = 0.0;
    let start = Instant::now();
    while w.time() < duration {
        w.step().expect("gas runs");
        if w.steps().is_multiple_of(50) {
            worst = worst.max(((energy(&w) - e0) / e0).abs());
        }
    }
    Point {
        error: worst,
        cost: start.elapsed().as_secs_f64() / w.time(),
    }
}

/// The speed-against-error tables and their summary.
pub fn tables(quick: bool) -> Vec<Table> {
    let steps: &[f64] = if quick {
        &[0.02, 0.05, DEFAULT_DT_SAFETY, 0.1, 0.2, 0.5]
    } else {
        &[0.01, 0.02, 0.05, DEFAULT_DT_SAFETY, 0.1, 0.2, 0.5]
    };
    let gas_time = if quick { 0.2 } else { 1.0 };
    type Case<'a> = (&'a str, Box<dyn Fn(f64, bool) -> Point + 'a>);
    let cases: Vec<Case> = vec![
        (
            "normal impact e = 0.5 (restitution and duration)",
            Box::new(impact),
        ),
        ("slip to roll (rolling speed)", Box::new(slip_to_roll)),
        (
            "elastic gas of 200 discs (energy drift)",
            Box::new(move |s, o| gas(s, o, gas_time)),
        ),
    ];
    let mut out = Vec::new();
    let mut summary = Table::new(
        "Speed against error: the cheapest setting per error level",
        "For each case and error level, the setting (step as a fraction of the critical one, \
         onset treatment on or off) that reaches it at the least wall time per simulated second.",
        &["case", "error <= 1e-2", "error <= 1e-3", "error <= 1e-4"],
    );
    for (name, run) in &cases {
        let mut t = Table::new(
            &format!("Speed against error: {name}"),
            "error against the closed form; cost in wall seconds per simulated second",
            &[
                "dt / critical",
                "error (onset)",
                "cost (onset)",
                "error (naive)",
                "cost (naive)",
            ],
        );
        let mut points = Vec::new();
        for &s in steps {
            let a = run(s, true);
            let b = run(s, false);
            t.row(vec![
                if s == DEFAULT_DT_SAFETY {
                    format!("{s} (default)")
                } else {
                    format!("{s}")
                },
                num(a.error),
                num(a.cost),
                num(b.error),
                num(b.cost),
            ]);
            points.push((s, "onset", a));
            points.push((s, "naive", b));
        }
        let best = |level: f64| {
            points
                .iter()
                .filter(|(_, _, p)| p.error <= level)
                .min_by(|a, b| a.2.cost.total_cmp(&b.2.cost))
                .map_or("not reached".to_string(), |(s, k, p)| {
                    format!("{s} {k} ({} s/s)", num(p.cost))
                })
        };
        summary.row(vec![name.to_string(), best(1e-2), best(1e-3), best(1e-4)]);
        out.push(t);
    }
    out.push(summary);
    out
}
