//! Normal impact, disc on a wall and disc on disc, against the linear spring-dashpot closed
//! forms (PHYSICS.md; Chung and Ooi 2011 tests 1 to 3 in 2D):
//! restitution `e`, contact duration `t_c = pi / (w0 sqrt(1 - zeta^2))` with tension allowed;
//! with the force clamped at zero (Schwager and Poeschel 2007) the contact ends when
//! `k x + c x' = 0`, at `t*` from `sand::sim::material::duration_clamped`, and the overlap then
//! closes in free flight, so the overlap returns to zero at `t* + x(t*) / (e v0)`.

mod common;
use common::{disc_mass, material, rel, world};
use sand::sim::World;
use sand::sim::material::{duration_clamped, duration_tension, overlap_clamped_end};
use serde_json::json;

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const KN: f64 = 1e6;
/// Initial gap: not a multiple of any step used, so contacts begin part-way through a step.
const GAP: f64 = 0.37e-4;

#[derive(Clone, Copy)]
struct Setup {
    e: f64,
    tension: bool,
    discs: bool,
    dt_safety: f64,
    dt: Option<f64>,
    onset: bool,
}

struct Measured {
    e: f64,
    duration: f64,
    exact_duration: f64,
    /// Closed-form time during which the force acts (shorter than `exact_duration` when
    /// clamped: the discs part with an overlap still to close).
    force_duration: f64,
    steps_per_contact: f64,
}

fn scene(s: Setup) -> serde_json::Value {
    let mut settings = json!({
        "dt_safety": s.dt_safety,
        "normal_model": if s.tension { "tension" } else { "clamped" },
        "onset": s.onset,
    });
    if let Some(dt) = s.dt {
        settings["dt"] = json!(dt);
    }
    let (discs, walls) = if s.discs {
        (
            json!([
                {"pos": [-(R + GAP / 2.0), 0.0], "radius": R, "material": "m", "vel": [1.0, 0.0]},
                {"pos": [R + GAP / 2.0, 0.0], "radius": R, "material": "m", "vel": [-1.0, 0.0]}
            ]),
            json!([]),
        )
    } else {
        (
            json!([{"pos": [0.0, R + GAP], "radius": R, "material": "m", "vel": [0.0, -1.0]}]),
            json!([{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]),
        )
    };
    json!({
        "version": 1, "gravity": [0.0, 0.0], "settings": settings,
        "materials": {"m": material(KN, 0.5 * KN, 0.0, s.e, RHO)},
        "discs": discs, "walls": walls
    })
}

/// Gap between the surfaces and the separation speed.
fn gap_and_speed(w: &World, discs: bool) -> (f64, f64) {
    let d = &w.discs;
    if discs {
        let dist = d.pos[1].x - d.pos[0].x;
        (dist - 2.0 * R, d.vel[1].x - d.vel[0].x)
    } else {
        (d.pos[0].y - R, d.vel[0].y)
    }
}

fn impact(s: Setup) -> Measured {
    let mut w = world(scene(s));
    let approach = if s.discs { 2.0 } else { 1.0 };
    let m_eff = if s.discs { 0.5 } else { 1.0 } * disc_mass(R, RHO);
    let w0 = (KN / m_eff).sqrt();
    let zeta = w.pairs.get(0, 0).zeta;
    let start = GAP / approach;
    loop {
        w.step().expect("impact runs");
        let (gap, speed) = gap_and_speed(&w, s.discs);
        if gap > GAP && speed > 0.0 && w.contact_count() == 0 {
            break;
        }
        assert!(w.time < 1.0, "no rebound");
    }
    let (gap, speed) = gap_and_speed(&w, s.discs);
    // Free flight is exact in velocity Verlet: extrapolate back to where the gap closed.
    let end = w.time - gap / speed;
    let (exact_duration, force_duration) = if s.tension {
        (duration_tension(w0, zeta), duration_tension(w0, zeta))
    } else {
        let x = approach / w0 * overlap_clamped_end(zeta);
        let t = duration_clamped(w0, zeta);
        (t + x / (s.e * approach), t)
    };
    Measured {
        e: speed / approach,
        duration: end - start,
        exact_duration,
        force_duration,
        steps_per_contact: force_duration / w.settings.dt,
    }
}

const RESTITUTIONS: [f64; 4] = [0.1, 0.5, 0.9, 1.0];

fn sweep(discs: bool, tension: bool) {
    for e in RESTITUTIONS {
        let base = Setup {
            e,
            tension,
            discs,
            dt_safety: 0.1,
            dt: None,
            onset: true,
        };
        let m = impact(base);
        let (err_e, err_t) = (rel(m.e, e), rel(m.duration, m.exact_duration));
        println!(
            "discs={discs} tension={tension} e={e}: default step ({:.1} steps/contact) \
             e err {err_e:.2e}, duration err {err_t:.2e}",
            m.steps_per_contact
        );
        assert!(
            err_e < 2e-2 && err_t < 2e-2,
            "default step: {err_e:.3e} {err_t:.3e}"
        );
        // At least 100 steps while the force acts: the error is second order, led by
        // (w0 dt)^2 = 1e-3 there.
        let per_contact = 100.0;
        let fine = impact(Setup {
            dt: Some(m.force_duration / per_contact),
            ..base
        });
        let (fe, ft) = (rel(fine.e, e), rel(fine.duration, fine.exact_duration));
        println!("  {per_contact} steps/contact: e err {fe:.2e}, duration err {ft:.2e}");
        assert!(fe < 1e-3 && ft < 1e-3, "fine step: {fe:.3e} {ft:.3e}");
        // Falling as the step shrinks. The error depends on where in a step the contact
        // begins, so compare the worst over several onset phases.
        let worst = |safety: f64| {
            (0..6)
                .map(|k| {
                    let m = impact(Setup {
                        dt_safety: safety * (1.0 - 0.017 * k as f64),
                        ..base
                    });
                    rel(m.e, e).max(rel(m.duration, m.exact_duration))
                })
                .fold(0.0, f64::max)
        };
        let (coarse, quarter) = (worst(0.1), worst(0.025));
        println!("  worst over phases: default {coarse:.2e}, quarter step {quarter:.2e}");
        assert!(coarse < 2e-2, "default step, worst phase: {coarse:.3e}");
        assert!(
            quarter < coarse,
            "no convergence: {quarter:.3e} vs {coarse:.3e}"
        );
    }
}

#[test]
fn disc_on_wall_clamped() {
    sweep(false, false);
}

#[test]
fn disc_on_wall_tension() {
    sweep(false, true);
}

#[test]
fn disc_on_disc_clamped() {
    sweep(true, false);
}

#[test]
fn disc_on_disc_tension() {
    sweep(true, true);
}

/// The naive scheme (force sampled at the step, contact onset ignored) errs at first order:
/// the dashpot's jump `c v` at onset is applied for a wrong fraction of a step, about 4% at
/// e = 0.5 and a tenth of the critical step. With the onset treatment the error is second
/// order. Measured as the worst over onset phases at two steps: halving the step must about
/// halve the naive error (ratio 1.5 to 2.7) and about quarter the treated one (above 3).
#[test]
fn onset_treatment_is_second_order_where_naive_verlet_is_first() {
    let worst = |safety: f64, onset: bool| {
        (0..12)
            .map(|k| {
                let m = impact(Setup {
                    e: 0.5,
                    tension: true,
                    discs: false,
                    dt_safety: safety * (1.0 + 0.0173 * k as f64),
                    dt: None,
                    onset,
                });
                rel(m.e, 0.5)
            })
            .fold(0.0, f64::max)
    };
    let (naive, naive_half) = (worst(0.1, false), worst(0.05, false));
    let (onset, onset_half) = (worst(0.1, true), worst(0.05, true));
    println!(
        "restitution error at e = 0.5, default step and half: naive {naive:.2e} {naive_half:.2e}, onset {onset:.2e} {onset_half:.2e}"
    );
    assert!(naive > 2e-2, "the naive error is the known first-order one");
    let r = naive / naive_half;
    assert!((1.5..2.7).contains(&r), "naive ratio {r}");
    assert!(
        onset / onset_half > 3.0,
        "onset ratio {}",
        onset / onset_half
    );
    assert!(onset < naive / 3.0);
}
