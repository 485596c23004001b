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
    let exact_duration = if s.tension {
        duration_tension(w0, zeta)
    } else {
        let x = approach / w0 * overlap_clamped_end(zeta);
        duration_clamped(w0, zeta) + x / (s.e * approach)
    };
    Measured {
        e: speed / approach,
        duration: end - start,
        exact_duration,
        steps_per_contact: exact_duration / w.settings.dt,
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
        // At least 100 steps per contact. The remaining error is second order, led by the
        // dashpot seeing the velocity predicted with the last step's force; its constant grows
        // as (zeta w0 dt)^2, and at e = 0.1 (zeta = 0.59 with tension, 1.3 clamped) 100 steps
        // leave about 2e-3: there the bound is asked at 200 steps per contact.
        let per_contact = if e < 0.2 { 200.0 } else { 100.0 };
        let fine = impact(Setup {
            dt: Some(m.exact_duration / per_contact),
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

/// The naive scheme (force sampled at the step, contact onset ignored) errs at first order
/// at e = 0.5 and a tenth of the critical step; the onset treatment must beat it clearly.
#[test]
fn onset_treatment_beats_naive_verlet() {
    let mut worst = (0.0f64, 0.0f64);
    // The onset error depends on where in the step the contact begins: sample gaps.
    for k in 0..8 {
        let s = Setup {
            e: 0.5,
            tension: true,
            discs: false,
            dt_safety: 0.1 * (1.0 + 0.0173 * k as f64),
            dt: None,
            onset: false,
        };
        let naive = impact(s);
        let exact = impact(Setup { onset: true, ..s });
        worst.0 = worst.0.max(rel(naive.e, 0.5));
        worst.1 = worst.1.max(rel(exact.e, 0.5));
    }
    println!(
        "worst restitution error: naive {:.2e}, onset {:.2e}",
        worst.0, worst.1
    );
    assert!(worst.1 < worst.0 / 10.0);
}
