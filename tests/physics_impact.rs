//! Normal impact, disc on a wall and disc on disc, against the linear spring-dashpot closed
//! forms (docs/PHYSICS.md; Chung and Ooi 2011 tests 1 to 3 in 2D):
//! restitution `e`, contact duration `t_c = pi / (w0 sqrt(1 - zeta^2))` with tension allowed;
//! with the force clamped at zero (Schwager and Poeschel 2007) the contact ends when
//! `k x + c x' = 0`, at `t*` from `sand::sim::particles::material::duration_clamped`, and the overlap then
//! closes in free flight, so the overlap returns to zero at `t* + x(t*) / (e v0)`.
//!
//! What the scheme guarantees (src/sim/laws/mod.rs): second order in `W = Omega dt`, where
//! `Omega` is the fastest rate of the contact's oscillator (`w0 = sqrt(kn / m*)`, or the fast
//! root `w0 (zeta + sqrt(zeta^2 - 1))` when over-damped), with a leading term that does not
//! depend on where in a step the contact begins. Its known part is velocity Verlet's own: an
//! undamped contact is short by `W^2 / 24`; the damped decay and the clamp add terms of the same
//! order. The assertions:
//!
//! - at the default step (`DEFAULT_DT_SAFETY`, 0.07 of critical) every error is below 1e-3, and
//!   below `W^2 / 8`, three times the
//!   undamped phase error (the lasting contact's own map, solved exactly, errs in duration by
//!   `0.09 W^2` at zeta = 0.6), and the undamped duration is short by `W^2 / 24` within 10%;
//! - over the onset phases the errors vary by less than `W^2 / 10`: second order, like the
//!   error itself (measured: up to 0.07 `W^2`, in the duration of the strongly damped contact
//!   with tension, e = 0.1; the spread falls faster than `W^2` on finer steps). Crossings that
//!   the step before and the step after do not place alike swing the restitution by 0.3 to 0.6
//!   `W^2` at e = 0.1, and the naive scheme by `c dt / m* = 2 zeta W`, first order;
//! - halving the step divides the worst error by at least 3 (4 is exact second order), twice;
//! - with at least 100 steps while the force acts every error is below 1e-3.
//!
//! `cargo test --release --test physics_impact -- --nocapture` prints the table.

mod common;
use common::{disc_mass, material, rel, world};
use sand::scene::DEFAULT_DT_SAFETY;
use sand::sim::World;
use sand::sim::particles::material::{duration_clamped, duration_tension, overlap_clamped_end};
use serde_json::json;

const R: f64 = 0.01;
const RHO: f64 = 2500.0;
const KN: f64 = 1e6;
/// Steps of free flight before the contact. `WorldBuilder::build` evaluates the first force as the mean
/// over the step around the start, of which only the half after the start is applied; a contact
/// beginning within that half step would lose half of its first impulse (a start-up effect of
/// velocity Verlet, first order, about 1% at e = 0.5), so the discs start further apart.
const LEAD: f64 = 3.0;
/// Onset phases tried (the contact begins at `k / PHASES` of a step, plus a little).
const PHASES: usize = 8;

#[derive(Clone, Copy)]
struct Setup {
    e: f64,
    tension: bool,
    discs: bool,
    dt_safety: f64,
    dt: Option<f64>,
    onset: bool,
    /// Where in a step the contact begins, as a fraction of the step.
    phase: f64,
}

struct Measured {
    e: f64,
    duration: f64,
    exact_duration: f64,
    /// Closed-form time during which the force acts (shorter than `exact_duration` when
    /// clamped: the discs part with an overlap still to close).
    force_duration: f64,
    steps_per_contact: f64,
    /// `Omega dt`.
    w_dt: f64,
}

impl Measured {
    fn e_err(&self, e: f64) -> f64 {
        (self.e - e) / e
    }
    fn t_err(&self) -> f64 {
        (self.duration - self.exact_duration) / self.exact_duration
    }
}

fn scene(s: Setup, gap: f64) -> serde_json::Value {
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
                {"pos": [-(R + gap / 2.0), 0.0], "radius": R, "material": "m", "vel": [1.0, 0.0]},
                {"pos": [R + gap / 2.0, 0.0], "radius": R, "material": "m", "vel": [-1.0, 0.0]}
            ]),
            json!([]),
        )
    } else {
        (
            json!([{"pos": [0.0, R + gap], "radius": R, "material": "m", "vel": [0.0, -1.0]}]),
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
    let d = w.discs();
    if discs {
        let dist = d.pos[1].x - d.pos[0].x;
        (dist - 2.0 * R, d.vel[1].x - d.vel[0].x)
    } else {
        (d.pos[0].y - R, d.vel[0].y)
    }
}

fn impact(s: Setup) -> Measured {
    let approach = if s.discs { 2.0 } else { 1.0 };
    // The step the scene gets, then the gap that makes the contact begin at `phase` of a step.
    let dt = world(scene(s, 1.0)).settings().dt;
    let gap = (LEAD + s.phase) * approach * dt;
    let mut w = world(scene(s, gap));
    assert_eq!(w.settings().dt, dt);
    let m_eff = if s.discs { 0.5 } else { 1.0 } * disc_mass(R, RHO);
    let w0 = (KN / m_eff).sqrt();
    let zeta = w.pairs().get(0, 0).zeta;
    let start = gap / approach;
    loop {
        w.step().expect("impact runs");
        let (g, speed) = gap_and_speed(&w, s.discs);
        if g > gap && speed > 0.0 && w.contact_count() == 0 {
            break;
        }
        assert!(w.time() < 1.0, "no rebound");
    }
    let (g, speed) = gap_and_speed(&w, s.discs);
    // Free flight is exact in velocity Verlet: extrapolate back to where the gap closed.
    let end = w.time() - g / speed;
    let (exact_duration, force_duration) = if s.tension {
        (duration_tension(w0, zeta), duration_tension(w0, zeta))
    } else {
        let x = approach / w0 * overlap_clamped_end(zeta);
        let t = duration_clamped(w0, zeta);
        (t + x / (s.e * approach), t)
    };
    let omega = w0
        * if zeta > 1.0 {
            zeta + (zeta * zeta - 1.0).sqrt()
        } else {
            1.0
        };
    Measured {
        e: speed / approach,
        duration: end - start,
        exact_duration,
        force_duration,
        steps_per_contact: force_duration / dt,
        w_dt: omega * dt,
    }
}

/// The impact at `PHASES` onset phases.
fn phases(base: Setup) -> Vec<Measured> {
    (0..PHASES)
        .map(|k| {
            impact(Setup {
                phase: (k as f64 + 0.13) / PHASES as f64,
                ..base
            })
        })
        .collect()
}

/// Worst relative error (restitution, duration) and its spread (max - min) over the phases.
fn worst(ms: &[Measured], e: f64) -> ([f64; 2], [f64; 2]) {
    let errs = |f: &dyn Fn(&Measured) -> f64| {
        let v: Vec<f64> = ms.iter().map(f).collect();
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        (hi.abs().max(lo.abs()), hi - lo)
    };
    let (we, se) = errs(&|m| m.e_err(e));
    let (wt, st) = errs(&|m| m.t_err());
    ([we, wt], [se, st])
}

const RESTITUTIONS: [f64; 4] = [0.1, 0.5, 0.9, 1.0];

fn sweep(discs: bool, tension: bool) {
    for e in RESTITUTIONS {
        let base = Setup {
            e,
            tension,
            discs,
            dt_safety: DEFAULT_DT_SAFETY,
            dt: None,
            onset: true,
            phase: 0.0,
        };
        let mut rows = Vec::new();
        for div in [1.0, 2.0, 4.0] {
            let ms = phases(Setup {
                dt_safety: DEFAULT_DT_SAFETY / div,
                ..base
            });
            rows.push((worst(&ms, e), ms[0].w_dt, ms[0].steps_per_contact));
        }
        let ([e1, t1], [se, st]) = rows[0].0;
        let w2 = rows[0].1 * rows[0].1;
        println!(
            "discs={discs} tension={tension} e={e} (W = Omega dt = {:.3} at the default step, \
             {:.1} steps/contact): worst e err {:.2e} {:.2e} {:.2e}, duration err {:.2e} {:.2e} \
             {:.2e} (default, half, quarter step); spread over phases {se:.1e} {st:.1e}",
            rows[0].1,
            rows[0].2,
            rows[0].0.0[0],
            rows[1].0.0[0],
            rows[2].0.0[0],
            rows[0].0.0[1],
            rows[1].0.0[1],
            rows[2].0.0[1],
        );
        assert!(
            e1 < w2 / 8.0 && t1 < w2 / 8.0,
            "default step: {e1:.3e} {t1:.3e} against W^2/8 = {:.3e}",
            w2 / 8.0
        );
        // The default step is chosen for this: the undamped contact short by W^2/24 = 8.2e-4,
        // the damped ones less.
        assert!(
            e1 < 1e-3 && t1 < 1e-3,
            "default step: restitution {e1:.3e}, duration {t1:.3e}, against 1e-3"
        );
        assert!(
            se < w2 / 10.0 && st < w2 / 10.0,
            "the error depends on the onset phase: spread {se:.3e} {st:.3e}, W^2/10 = {:.3e}",
            w2 / 10.0
        );
        for k in 0..2 {
            for q in 0..2 {
                let (coarse, fine) = (rows[k].0.0[q], rows[k + 1].0.0[q]);
                // An error already at the rounding level (e = 1: 3e-5 and below) need not
                // fall at the rate.
                assert!(
                    fine < coarse / 3.0 || coarse < 1e-4 * w2,
                    "not second order: {fine:.3e} after {coarse:.3e}"
                );
            }
        }
        if e == 1.0 {
            // Velocity Verlet's phase error: sin(theta / 2) = W / 2, the contact short by W^2/24.
            let t = impact(base).t_err();
            assert!(
                rel(-t, w2 / 24.0) < 0.1,
                "undamped duration error {t:.4e}, W^2/24 = {:.4e}",
                w2 / 24.0
            );
        }
        // At least 100 steps while the force acts: the error is second order, led by
        // (w0 dt)^2 = 1e-3 there.
        let per_contact = 100.0;
        let fine = impact(Setup {
            dt: Some(impact(base).force_duration / per_contact),
            ..base
        });
        let (fe, ft) = (fine.e_err(e).abs(), fine.t_err().abs());
        println!("  {per_contact} steps/contact: e err {fe:.2e}, duration err {ft:.2e}");
        assert!(fe < 1e-3 && ft < 1e-3, "fine step: {fe:.3e} {ft:.3e}");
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
/// the dashpot's jump `c v` at onset is applied for a wrong fraction of a step: 5.6% in the
/// restitution at e = 0.5 and a tenth of the critical step, the worst over the onset phases
/// (docs/PHYSICS.md; `src/sim/laws/mod.rs` gives the same figure). With the onset treatment the error is second
/// order. Measured as the worst over onset phases at two steps: halving the step must about
/// halve the naive error (ratio 1.5 to 2.7) and about quarter the treated one (above 3).
#[test]
fn onset_treatment_is_second_order_where_naive_verlet_is_first() {
    let worst = |safety: f64, onset: bool| {
        phases(Setup {
            e: 0.5,
            tension: true,
            discs: false,
            dt_safety: safety,
            dt: None,
            onset,
            phase: 0.0,
        })
        .iter()
        .map(|m| m.e_err(0.5).abs())
        .fold(0.0, f64::max)
    };
    let (naive, naive_half) = (worst(0.1, false), worst(0.05, false));
    let (onset, onset_half) = (worst(0.1, true), worst(0.05, true));
    println!(
        "restitution error at e = 0.5, 0.1 and 0.05 of the critical step: naive {naive:.2e} {naive_half:.2e}, onset {onset:.2e} {onset_half:.2e}"
    );
    assert!(naive > 2e-2, "the naive error is the known first-order one");
    let r = naive / naive_half;
    assert!((1.5..2.7).contains(&r), "naive ratio {r}");
    assert!(
        onset / onset_half > 3.0,
        "onset ratio {}",
        onset / onset_half
    );
    assert!(onset < naive / 20.0);
}
