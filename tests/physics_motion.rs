//! Motion with gravity and friction against closed forms (docs/PHYSICS.md): bounce heights,
//! oblique impact in the sliding regime, slip to roll, rolling and sliding on an incline,
//! a disc oscillating on a floor (order of convergence), a column at rest, and the
//! frictionless elastic gas.

mod common;
use common::{disc_mass, material, rel, world};
use glam::DVec2;
use sand::sim::World;
use serde_json::{Value, json};

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const G: f64 = 9.81;

fn floor() -> Value {
    json!({"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"})
}

fn one_disc(m: Value, disc: Value, walls: Value, gravity: [f64; 2], settings: Value) -> World {
    world(json!({
        "version": 1, "gravity": gravity, "settings": settings,
        "materials": {"m": m}, "discs": [disc], "walls": walls
    }))
}

/// Bounce heights `h_k = r + e^(2k) (h0 - r)`. Each bounce multiplies the height by e^2, so a
/// restitution error eps gives 2 k eps after k bounces; at a quarter of the default step eps is
/// below 5e-4 (physics_impact). Gravity acts during the contact too, which the closed form
/// ignores: an error of order g / (w0 v), below 2e-4 with kn = 1e10. Bound: 2 k 1.5e-3 of the
/// height above the floor.
#[test]
fn bounce_heights() {
    for e in [0.5, 0.9] {
        let h0 = 0.1 + R;
        let mut w = one_disc(
            material(1e10, 5e9, 0.0, e, RHO),
            json!({"pos": [0.0, h0], "radius": R, "material": "m"}),
            json!([floor()]),
            [0.0, -G],
            json!({"dt_safety": 0.025}),
        );
        let mut apex = Vec::new();
        let mut top = f64::NEG_INFINITY;
        let mut rising = false;
        while apex.len() < 3 {
            w.step().unwrap();
            let (y, vy) = (w.discs().pos[0].y, w.discs().vel[0].y);
            if vy > 0.0 {
                rising = true;
            }
            if rising {
                top = top.max(y);
                if vy < 0.0 {
                    apex.push(top);
                    top = f64::NEG_INFINITY;
                    rising = false;
                }
            }
        }
        for (k, h) in apex.iter().enumerate() {
            let exact = R + e.powi(2 * (k as i32 + 1)) * (h0 - R);
            let err = (h - exact).abs() / (exact - R);
            println!("e {e} bounce {}: {h:.6} vs {exact:.6} ({err:.1e})", k + 1);
            assert!(
                err < 2.0 * (k + 1) as f64 * 1.5e-3,
                "bounce {k}: {h} vs {exact}"
            );
        }
    }
}

/// Oblique impact on a wall in the sliding regime (`vt > 3 mu (1 + e) vn`):
/// `vt' = vt - mu (1 + e) vn` and `w' = 2 mu (1 + e) vn / r` (clockwise for a disc moving +x). The closed form
/// is the rigid-body limit: with a finite tangential spring the friction lags the cap for the
/// time the spring takes to follow the dashpot's jump at onset, `mu c vn / (kt vt)`, a fraction
/// below 1e-3 of the contact for the parameters here (e = 0.9, kt = kn). Then only the
/// restitution's own error enters (below 1e-3 at this step, see physics_impact): 3e-3.
#[test]
fn oblique_impact_sliding() {
    let (mu, e, vn) = (0.3, 0.9, 1.0);
    for vt in [10.0 * mu * (1.0 + e) * vn, 4.0 * mu * (1.0 + e) * vn] {
        let mut w = one_disc(
            material(1e6, 1e6, mu, e, RHO),
            json!({"pos": [0.0, R + 1e-4], "radius": R, "material": "m", "vel": [vt, -vn]}),
            json!([floor()]),
            [0.0, 0.0],
            json!({"dt_safety": 0.02}),
        );
        while !(w.discs().vel[0].y > 0.0 && w.contact_count() == 0) {
            w.step().unwrap();
        }
        let e_meas = w.discs().vel[0].y / vn;
        let vt_exact = vt - mu * (1.0 + e_meas) * vn;
        let w_exact = -2.0 * mu * (1.0 + e_meas) * vn / R;
        println!(
            "vt {vt}: vt' {} vs {vt_exact}, w' {} vs {w_exact}",
            w.discs().vel[0].x,
            w.discs().omega[0]
        );
        assert!(rel(e_meas, e) < 3e-3);
        assert!(rel(w.discs().vel[0].x, vt_exact) < 3e-3);
        assert!(rel(w.discs().omega[0], w_exact) < 3e-3);
    }
}

/// A disc resting on a floor (at its static overlap mg/kn) launched at v0 without spin:
/// rolling starts at `t = v0 / (3 mu g)` with `v = 2 v0 / 3`. The tangential spring leaves a
/// small elastic oscillation once it sticks (amplitude ~ mu g / w_t, 1e-4 of v0 here): 1e-3.
#[test]
fn slip_to_roll() {
    let (mu, v0, kn) = (0.4, 1.0, 1e7);
    let m = disc_mass(R, RHO);
    let y = R - m * G / kn;
    let mut w = one_disc(
        material(kn, 0.5 * kn, mu, 0.5, RHO),
        json!({"pos": [0.0, y], "radius": R, "material": "m", "vel": [v0, 0.0]}),
        json!([floor()]),
        [0.0, -G],
        json!({}),
    );
    let t_roll = v0 / (3.0 * mu * G);
    let mut t_stick = None;
    while w.time() < 2.0 * t_roll {
        w.step().unwrap();
        let slip = w.discs().vel[0].x + w.discs().omega[0] * R;
        if t_stick.is_none() && slip < 1e-3 * v0 {
            t_stick = Some(w.time());
        }
    }
    let t_stick = t_stick.expect("rolling starts");
    println!(
        "roll at {t_stick:.5} s vs {t_roll:.5} s, v {}",
        w.discs().vel[0].x
    );
    assert!(
        rel(t_stick, t_roll) < 1e-2,
        "onset of rolling {t_stick} vs {t_roll}"
    );
    assert!(rel(w.discs().vel[0].x, 2.0 * v0 / 3.0) < 1e-3);
    assert!(rel(-w.discs().omega[0] * R, 2.0 * v0 / 3.0) < 1e-3);
}

/// On an incline of angle theta a disc rolls without slip iff `mu >= tan(theta) / 3`, with `a =
/// (2/3) g sin(theta)`; otherwise it slides with `a = g (sin - mu cos)` and angular
/// acceleration `2 mu g cos / r`. Acceleration measured over 0.2 s, within 1%.
#[test]
fn incline_rolling_and_sliding() {
    let theta = 25f64.to_radians();
    let (s, c) = theta.sin_cos();
    let normal = DVec2::new(-s, c);
    let down = DVec2::new(c, s) * -1.0;
    let kn = 1e7;
    let m = disc_mass(R, RHO);
    for mu in [0.5, 0.1] {
        let start = normal * (R - m * G * c / kn);
        let mut w = one_disc(
            material(kn, 0.5 * kn, mu, 0.5, RHO),
            json!({"pos": [start.x, start.y], "radius": R, "material": "m"}),
            json!([{"type": "plane", "point": [0.0, 0.0], "normal": [normal.x, normal.y], "material": "m"}]),
            [0.0, -G],
            json!({}),
        );
        while w.time() < 0.05 {
            w.step().unwrap();
        }
        let (t1, v1, w1) = (w.time(), w.discs().vel[0].dot(down), w.discs().omega[0]);
        while w.time() < 0.25 {
            w.step().unwrap();
        }
        let a = (w.discs().vel[0].dot(down) - v1) / (w.time() - t1);
        let alpha = (w.discs().omega[0] - w1) / (w.time() - t1);
        let rolls = mu >= theta.tan() / 3.0;
        let (a_exact, alpha_exact) = if rolls {
            (2.0 / 3.0 * G * s, 2.0 / 3.0 * G * s / R)
        } else {
            (G * (s - mu * c), 2.0 * mu * G * c / R)
        };
        println!("mu {mu}: a {a:.5} vs {a_exact:.5}, alpha {alpha:.3} vs {alpha_exact:.3}");
        assert!(rel(a, a_exact) < 1e-2);
        // Rolling down towards -x turns the disc counter-clockwise.
        assert!(rel(alpha, alpha_exact) < 1e-2);
    }
}

/// A disc resting on a floor, pushed down gently so that it oscillates without leaving it:
/// `y(t) = y_eq - (v0 / w) sin(w t)`. Velocity Verlet is second order: halving the step divides
/// the error by about 4 (accepted: 3.5 to 4.5).
#[test]
fn second_order_convergence() {
    let kn = 1e6;
    let m = disc_mass(R, RHO);
    let y_eq = R - m * G / kn;
    let w0 = (kn / m).sqrt();
    let v0 = 0.2 * (m * G / kn) * w0;
    let error = |safety: f64| {
        let mut w = one_disc(
            material(kn, 0.5 * kn, 0.0, 1.0, RHO),
            json!({"pos": [0.0, y_eq], "radius": R, "material": "m", "vel": [0.0, -v0]}),
            json!([floor()]),
            [0.0, -G],
            json!({"dt_safety": safety}),
        );
        let mut worst: f64 = 0.0;
        while w.time() < 20.0 / w0 {
            w.step().unwrap();
            let exact = y_eq - v0 / w0 * (w0 * w.time()).sin();
            worst = worst.max((w.discs().pos[0].y - exact).abs());
        }
        worst / (v0 / w0)
    };
    let errs: Vec<f64> = [0.1, 0.05, 0.025].iter().map(|&s| error(s)).collect();
    println!("errors {errs:?}");
    for k in 0..2 {
        let ratio = errs[k] / errs[k + 1];
        assert!((3.5..4.5).contains(&ratio), "ratio {ratio}");
    }
}

/// A vertical column of ten discs on a floor comes to rest; the floor then carries the total
/// weight. The contacts' dashpots damp every mode, the slowest ~ exp(-8 t): after 3 s the
/// residual is far below 1e-6 of the weight.
#[test]
fn column_at_rest_weighs_its_weight() {
    let n = 10;
    let kn = 1e6;
    let m = disc_mass(R, RHO);
    let discs: Vec<Value> = (0..n)
        .map(|k| json!({"pos": [0.0, R + 2.0 * R * k as f64], "radius": R, "material": "m"}))
        .collect();
    let mut w = world(json!({
        "version": 1, "gravity": [0.0, -G],
        "materials": {"m": material(kn, 0.5 * kn, 0.5, 0.5, RHO)},
        "discs": discs, "walls": [floor()]
    }));
    while w.time() < 3.0 {
        w.step().unwrap();
    }
    let weight = n as f64 * m * G;
    let reaction = -w.wall_force()[0].y;
    println!("reaction {reaction} vs weight {weight}");
    assert!(rel(reaction, weight) < 1e-6);
    assert!(w.wall_force()[0].x.abs() < 1e-9 * weight);
}

/// A frictionless, perfectly elastic gas of 200 discs in a box: the total energy (kinetic plus
/// the contact springs') is conserved up to the integrator's error, second order in the step.
fn gas_energy_drift(safety: f64, steps: u64) -> f64 {
    {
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
                discs.push(json!({
                    "pos": [0.03 * i as f64 + 0.015, 0.03 * j as f64 + 0.015],
                    "radius": R, "material": "m", "vel": [next(), next()]
                }));
            }
        }
        let (wx, wy) = (0.6, 0.3);
        let wall = |p: [f64; 2], n: [f64; 2]| json!({"type": "plane", "point": p, "normal": n, "material": "m"});
        let mut w = world(json!({
            "version": 1, "gravity": [0.0, 0.0], "settings": {"dt_safety": safety},
            "materials": {"m": material(1e6, 5e5, 0.0, 1.0, RHO)},
            "discs": discs,
            "walls": [wall([0.0, 0.0], [0.0, 1.0]), wall([0.0, wy], [0.0, -1.0]),
                      wall([0.0, 0.0], [1.0, 0.0]), wall([wx, 0.0], [-1.0, 0.0])]
        }));
        let energy = |w: &World| w.discs().kinetic_energy() + w.elastic_energy();
        let e0 = energy(&w);
        let mut worst: f64 = 0.0;
        let mut collisions = 0usize;
        for k in 0..steps {
            w.step().unwrap();
            if k % 100 == 0 {
                worst = worst.max(((energy(&w) - e0) / e0).abs());
                collisions += w.contact_count();
            }
        }
        assert!(collisions > 100, "the gas must collide");
        worst
    }
}

/// Below 1e-2 over 1e5 steps at the default step, and falling with the step (over the same
/// simulated time at half the step).
#[test]
fn elastic_gas_conserves_energy() {
    let coarse = gas_energy_drift(0.1, 100_000);
    let half = gas_energy_drift(0.05, 200_000);
    println!("energy error: default step {coarse:.2e}, half step {half:.2e}");
    assert!(coarse < 1e-2);
    assert!(half < coarse);
}

/// Rolling resistance: a disc rolling on a floor against a rolling moment `mu_r r N`
/// decelerates at `a = (2/3) mu_r g` (from `m a = -f` and `I a / r = f r - mu_r r m g` with
/// `I = m r^2 / 2`) until it stops; without the term it keeps its speed. Rate within 1%.
#[test]
fn rolling_resistance_decelerates_at_two_thirds_mu_r_g() {
    let (kn, mu_r, v0) = (1e7, 0.05, 0.5);
    let m = disc_mass(R, RHO);
    let y = R - m * G / kn;
    let run = |mu_r: f64| {
        let mut mat = material(kn, 0.5 * kn, 0.5, 0.5, RHO);
        mat["rolling_friction"] = json!(mu_r);
        let mut w = one_disc(
            mat,
            json!({"pos": [0.0, y], "radius": R, "material": "m", "vel": [v0, 0.0], "omega": -v0 / R}),
            json!([floor()]),
            [0.0, -G],
            json!({}),
        );
        while w.time() < 0.05 {
            w.step().unwrap();
        }
        let (t1, v1) = (w.time(), w.discs().vel[0].x);
        while w.time() < 0.25 {
            w.step().unwrap();
        }
        (v1 - w.discs().vel[0].x) / (w.time() - t1)
    };
    let a = run(mu_r);
    println!(
        "rolling resistance deceleration {a:.5} vs {:.5}",
        2.0 / 3.0 * mu_r * G
    );
    assert!(rel(a, 2.0 / 3.0 * mu_r * G) < 1e-2);
    assert!(run(0.0).abs() < 1e-6);
}
