//! The Cundall-Strack contact law, the same for disc-disc and disc-wall contacts.
//!
//! Normal: linear spring `kn` and dashpot `c = 2 zeta sqrt(kn m*)`. Tangential: an incremental
//! spring `kt` whose force is kept per contact while the contact lasts, capped by Coulomb's
//! `|Ft| <= mu Fn`. Optional rolling resistance: an incremental moment of stiffness
//! `kt r*^2`, capped by `mu_r r* Fn` (Ai et al. 2011, model C without dashpot).
//!
//! # The normal force in the time step
//!
//! The world advances by velocity Verlet, i.e. leapfrog: the rate of the overlap over the half
//! step before the instant `t` is `base`, the contact's force `f` (with every other force)
//! kicks it by `dt f / m*` at `t`, and the overlap moves in straight lines between steps, at
//! `base` before `t` and at `base - dt f / m*` after it. The force is the mean of the law over
//! the interval `[t - dt/2, t + dt/2]` that its kick stands for.
//!
//! - **Lasting contact** (the common case). When the overlap stays positive along both lines
//!   over the whole interval (and, clamped, the force too), the mean is the law of the
//!   instant, `f = kn delta + c rate` with the rate of the instant `rate = base - dt/2 f / m*`
//!   (the mean of the half-step rates): the dashpot is implicit, solved in closed form,
//!   `f = (kn delta + c base) / (1 + c dt/2 / m*)`, checked in a few flops. This is the
//!   time-symmetric velocity Verlet with an implicit-midpoint dashpot, second order; a lasting
//!   static contact keeps its exact overlap `m g / kn`.
//! - **Onset and separation.** The law acts only where the overlap is positive and, clamped,
//!   where spring plus dashpot is (the force reaches zero before the overlap does), with the law
//!   along the interval taken linear, `f0 + slope tau` (see [`normal_force`]). Where the overlap
//!   crosses zero is found on the scheme's own straight lines: at `base` before `t`, at
//!   `base - dt f / m*` after it when in contact at `t`; out of contact at `t`, on the line of
//!   the side in free flight (`base` for a gap closing ahead, the rate after the kick for a
//!   contact that ended behind). The step before and the step after then agree on which of
//!   them holds the crossing, so no part of the contact is counted twice or lost whatever the
//!   phase of the step (extrapolated with the rate of the instant, as this code once did, they
//!   disagreed near the edges of the interval: an error of 0.3 to 0.6 `(w0 dt)^2` in the
//!   restitution at e = 0.1, depending on the phase). The rule is the same run backwards (onset
//!   and separation swap): an elastic bounce retraces its steps when its velocity is reversed,
//!   so it neither gains nor loses energy on average (a grazing bounce stays bounded,
//!   docs/hard-cases.md). The mean depends on `f` through the rate after the kick: the fixed
//!   point is found by secants, exact after two evaluations where the mean is linear in `f`, a
//!   few more otherwise (eight at most).
//!
//! Naive velocity Verlet samples the law at `t`: the dashpot's jump `c v` at onset then acts
//! for a wrong fraction of a step, a first-order error (5.6% in the restitution at e = 0.5 and
//! a tenth of the critical step, the worst over the onset phases: docs/PHYSICS.md). With the
//! mean above the scheme is second order at onset and separation too, and what is left is the
//! leapfrog's own error inside the contact, in `w0 dt` with `w0 = sqrt(kn / m*)`: the
//! oscillation runs fast by `(w0 dt)^2 / 24` (the contact is that much shorter), and the damped
//! decay per contact errs by a similar amount, `(w0 dt)^2` times a function of `zeta`
//! (tests/physics_impact.rs prints the table). Removing these would need a stiffness or dashpot
//! pre-warped for the step (the first changes static overlaps) or a higher-order integrator;
//! `onset: false` gives the naive law, for measurement.

pub mod damping;

use crate::sim::particles::material::{ContactParams, NormalModel};
use crate::sim::simd::{Mask, Wide};

/// What the law needs of one contact at one step.
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a> {
    /// Pair parameters.
    pub params: &'a ContactParams,
    /// Normal model.
    pub model: NormalModel,
    /// Overlap now (may be slightly negative: a gap closing within the step).
    pub overlap: f64,
    /// Velocity of `i`'s contact point minus `j`'s, along the unit normal `n` from `j` to `i`
    /// (negative while they approach).
    pub vn: f64,
    /// The same along `n.perp()`.
    pub vt: f64,
    /// Angular velocity of `i` minus that of `j` (rolling resistance only).
    pub omega_rel: f64,
    /// Effective radius `ri rj / (ri + rj)` (a wall: `ri`), for rolling resistance.
    pub r_eff: f64,
    /// Dashpot coefficient.
    pub damp: f64,
    /// Time step.
    pub dt: f64,
    /// Tangential force carried from the last step.
    pub ft: f64,
    /// Rolling moment carried from the last step.
    pub mr: f64,
    /// When false, the naive law sampled at the step (for measurement only).
    pub onset: bool,
    /// `1 / m*` of the pair (a wall: `1 / m`).
    pub inv_mass: f64,
    /// Normal force of this contact at the last step (0 for a new contact).
    pub normal_force_old: f64,
    /// Rayleigh's stiffness-proportional coefficient `b` (s): extra dashpots `b kn` and `b kt`.
    pub beta: f64,
}

/// What the law gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput {
    /// Normal force (mean over the step), along the normal.
    pub normal_force: f64,
    /// Tangential spring force along `normal.perp()` (the history carried on).
    pub ft: f64,
    /// Total tangential force applied: the spring plus Rayleigh's tangential dashpot, capped.
    pub ft_total: f64,
    /// Rolling moment on `i` (and `-mr` on `j`).
    pub mr: f64,
    /// Fraction of the step during which the surfaces overlap; 0 means no contact.
    pub frac: f64,
}

/// Intersection of `[lo, hi]` with `{tau : a + b tau > 0}`.
#[inline]
fn positive_part(lo: f64, hi: f64, a: f64, b: f64) -> (f64, f64) {
    if b > 0.0 {
        (lo.max(-a / b), hi)
    } else if b < 0.0 {
        (lo, hi.min(-a / b))
    } else if a > 0.0 {
        (lo, hi)
    } else {
        (lo, lo)
    }
}

/// Mean normal force over the step `[-dt/2, dt/2]` and the fraction of it in contact, for an
/// overlap `overlap` now that moves at `back` before now and at `front` after it (straight
/// lines). The law along the step is `f0 + slope tau`, `f0 = kn overlap + damp rate` (the law of
/// the instant) and `slope = kn rate - damp inv_mass f0`: the force's own rate of change
/// includes the dashpot's response to the deceleration that the force itself causes,
/// `rate' = -f inv_mass`, which dominates near the end of a strongly damped contact. It counts
/// where the overlap is positive and, when clamped, where the force is.
#[inline]
#[allow(clippy::too_many_arguments)]
fn mean_force(
    overlap: f64,
    back: f64,
    front: f64,
    rate: f64,
    kn: f64,
    damp: f64,
    inv_mass: f64,
    dt: f64,
    model: NormalModel,
) -> (f64, f64) {
    let h = 0.5 * dt;
    let f0 = kn * overlap + damp * rate;
    let pushing = match model {
        NormalModel::Clamped => f0.max(0.0),
        NormalModel::Tension => f0,
    };
    let slope = kn * rate - damp * inv_mass * pushing;
    let (mut impulse, mut time) = (0.0, 0.0);
    for (lo, hi, s) in [(-h, 0.0, back), (0.0, h, front)] {
        let (lo, hi) = positive_part(lo, hi, overlap, s);
        if hi <= lo {
            continue;
        }
        time += hi - lo;
        let (lo, hi) = match model {
            NormalModel::Clamped => positive_part(lo, hi, f0, slope),
            NormalModel::Tension => (lo, hi),
        };
        if hi > lo {
            impulse += (f0 + slope * 0.5 * (lo + hi)) * (hi - lo);
        }
    }
    (impulse / dt, time / dt)
}

/// Mean normal force over the step and the fraction of it spent in contact, for an overlap
/// that moves at `rate` throughout the step (the same line before and after now). The law
/// along the step is `f0 + slope tau`, `f0 = kn overlap + damp rate`, `slope = kn rate -
/// damp inv_mass f0` (`inv_mass` is `1 / m*`: the dashpot's response to the deceleration the
/// force causes), counted where the overlap is positive and, when clamped, where the force is.
/// With `onset` false, the naive law sampled at the instant.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn normal_force(
    overlap: f64,
    rate: f64,
    kn: f64,
    damp: f64,
    inv_mass: f64,
    dt: f64,
    model: NormalModel,
    onset: bool,
) -> (f64, f64) {
    if !onset {
        if overlap <= 0.0 {
            return (0.0, 0.0);
        }
        let f = kn * overlap + damp * rate;
        return match model {
            NormalModel::Clamped => (f.max(0.0), 1.0),
            NormalModel::Tension => (f, 1.0),
        };
    }
    mean_force(overlap, rate, rate, rate, kn, damp, inv_mass, dt, model)
}

/// Evaluations of the mean force allowed to solve for it at onset and separation.
const MAX_EVALUATIONS: usize = 8;

/// The rate of the overlap over the half step before now: the predicted velocities less this
/// contact's last half kick, `base = -vn + f_old dt/2 / m*` (`h = dt/2`, `im = 1 / m*`,
/// `f_old` the last step's normal force).
#[inline(always)]
pub fn base_rate<W: Wide>(vn: W, h: W, im: W, normal_force_old: W) -> W {
    -vn + h * im * normal_force_old
}

/// The dashpot with Rayleigh's stiffness-proportional part.
#[inline(always)]
fn dashpot(c: &LawInput) -> f64 {
    c.damp + c.beta * c.params.kn
}

/// What the normal force of a lasting contact reads, lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct Normal<W> {
    /// Normal stiffness (N/m).
    pub kn: W,
    /// Dashpot coefficient, with Rayleigh's part (N s/m).
    pub damp: W,
    /// `1 / m*` (1/kg).
    pub im: W,
    /// Overlap now (m).
    pub overlap: W,
    /// The rate of the overlap before now ([`base_rate`]) (m/s).
    pub base: W,
    /// The time step (s).
    pub dt: W,
    /// Half of it (s).
    pub h: W,
}

/// The normal force of a lasting contact, solved in closed form: the law is linear in the rate,
/// `f = kn delta + damp (base - hm f)` with `hm = dt/2 / m*`. Returns it with the lanes where
/// the overlap (and, clamped, the force) stays positive over the whole step, so that it is the
/// mean over the step (the module doc); elsewhere it is only the first guess of
/// `onset_or_separation`. Written once for the scalar law (`W = f64`) and the pair loop's lanes.
#[inline(always)]
pub fn lasting_normal_force<W: Wide>(
    t: W::Token,
    model: NormalModel,
    c: Normal<W>,
) -> (W, W::Mask) {
    let Normal {
        kn,
        damp,
        im,
        overlap,
        base,
        dt,
        h,
    } = c;
    let zero = W::splat(t, 0.0);
    let hm = h * im;
    let f = (kn * overlap + damp * base) / (W::splat(t, 1.0) + damp * hm);
    let front = base - dt * im * f;
    let mut lasting = overlap.gt(h * base) & (overlap + h * front).gt(zero) & overlap.gt(zero);
    if model == NormalModel::Clamped {
        // Positive over the whole step too (then the clamp is not reached).
        lasting &= f.gt(h * (kn * (base - hm * f) - damp * im * f).abs());
    }
    (f, lasting)
}

/// `x` within `[-cap, cap]` (`cap >= 0`), lane by lane; a NaN stays one, for the run's checks
/// to see.
#[inline(always)]
pub fn capped<W: Wide>(x: W, cap: W) -> W {
    x.gt(cap).select(cap, x.lt(-cap).select(-cap, x))
}

/// What the tangential spring reads, lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct Tangential<W> {
    /// The normal force's pushing part, which caps it (N).
    pub pushing: W,
    /// The spring force carried from the last step (N).
    pub ft_old: W,
    /// The tangential velocity of the contact (m/s).
    pub vt: W,
    /// The time step (s).
    pub dt: W,
    /// The fraction of the step in contact; `None` for the whole step (a lasting contact).
    pub frac: Option<W>,
}

/// The tangential spring `ft` (the history carried on) and the force applied, `ft` with
/// Rayleigh's tangential dashpot `beta kt` (both capped by Coulomb, `|Ft| <= mu Fn`). Written
/// once for the scalar law and the pair loop's lanes; `p` and `beta` are the same in every
/// lane.
#[inline(always)]
pub fn tangential_force<W: Wide>(
    t: W::Token,
    p: &ContactParams,
    beta: f64,
    c: Tangential<W>,
) -> (W, W) {
    if p.mu > 0.0 {
        // No closure here: the lanes' code runs compiled for AVX2, a closure would not be.
        let cap = W::splat(t, p.mu) * c.pushing;
        let kt = W::splat(t, p.kt);
        let ft = capped(c.ft_old - scaled(kt * c.vt * c.dt, c.frac), cap);
        let total = if beta > 0.0 {
            capped(ft - scaled(W::splat(t, beta) * kt * c.vt, c.frac), cap)
        } else {
            ft
        };
        (ft, total)
    } else {
        let zero = W::splat(t, 0.0);
        (zero, zero)
    }
}

/// `x` times the fraction of the step in contact; `x` itself for the whole step.
#[inline(always)]
fn scaled<W: Wide>(x: W, frac: Option<W>) -> W {
    match frac {
        Some(f) => x * f,
        None => x,
    }
}

/// The pushing part of the normal force, which caps the tangential force and the rolling
/// moment (a select, as the pair loop's lanes do).
#[inline(always)]
pub fn pushing<W: Wide>(t: W::Token, normal_force: W) -> W {
    let zero = W::splat(t, 0.0);
    normal_force.gt(zero).select(normal_force, zero)
}

/// [`lasting_normal_force`]'s cases that are not a lasting contact: onset and separation, and
/// out of contact. `f` is the lasting contact's force, `base` the rate before now, `damp` the
/// dashpot with Rayleigh's part. `c` is taken by value: the lasting contact's path then keeps
/// its input in registers, and only this cold path builds it in memory.
#[cold]
#[inline(never)]
fn onset_or_separation(c: LawInput, f: f64, base: f64, damp: f64) -> (f64, f64) {
    let p = c.params;
    let (kn, im, dt, delta) = (p.kn, c.inv_mass, c.dt, c.overlap);
    let h = 0.5 * dt;
    let hm = h * im;
    // Out of contact now and not touching during the step.
    if delta <= 0.0 {
        let apart = if base > 0.0 {
            delta + h * base <= 0.0
        } else {
            c.normal_force_old == 0.0 && delta - h * base <= 0.0
        };
        if apart {
            return (0.0, 0.0);
        }
    }
    // Onset or separation within the step. Before now the overlap moves at `base`, after now
    // at `base - dt fn / m*`; out of contact now, the side in free flight sets the line.
    let mean = |f: f64| {
        let front = base - dt * im * f;
        let (back, front) = if delta > 0.0 {
            (base, front)
        } else if base > 0.0 {
            (base, base)
        } else {
            (front, front)
        };
        mean_force(delta, back, front, base - hm * f, kn, damp, im, dt, c.model)
    };
    // The fixed point f = mean(f), by secants: exact in two steps where the mean is linear in
    // f (everything but the moving end of a separation and the clamp), a few more otherwise.
    let scale = kn * delta.abs() + damp * base.abs();
    let mut x0 = match c.model {
        NormalModel::Clamped => f.max(0.0),
        NormalModel::Tension => f,
    };
    let mut out = mean(x0);
    let mut r0 = out.0 - x0;
    let mut x1 = out.0;
    for _ in 1..MAX_EVALUATIONS {
        out = mean(x1);
        let r1 = out.0 - x1;
        if r1.abs() <= 1e-12 * (scale + out.0.abs()) {
            break;
        }
        let d = r1 - r0;
        let x2 = if d != 0.0 {
            x1 - r1 * (x1 - x0) / d
        } else {
            out.0
        };
        (x0, r0) = (x1, r1);
        x1 = if x2.is_finite() { x2 } else { out.0 };
    }
    out
}

/// The tangential spring and the rolling moment, given the normal force and the fraction
/// `frac` of the step in contact (`None`: all of it).
#[inline(always)]
fn with_tangential(c: &LawInput, normal_force: f64, frac: Option<f64>) -> LawOutput {
    let p = c.params;
    let pushing = pushing((), normal_force);
    let (ft, ft_total) = tangential_force(
        (),
        p,
        c.beta,
        Tangential {
            pushing,
            ft_old: c.ft,
            vt: c.vt,
            dt: c.dt,
            frac,
        },
    );
    let mut mr = 0.0;
    if p.mu_roll > 0.0 {
        let r_eff = c.r_eff;
        let kr = p.kt * r_eff * r_eff;
        let cap = p.mu_roll * r_eff * pushing;
        let turn = kr * c.omega_rel * c.dt;
        mr = capped(c.mr - frac.map_or(turn, |f| turn * f), cap);
    }
    LawOutput {
        normal_force,
        ft,
        ft_total,
        mr,
        frac: frac.unwrap_or(1.0),
    }
}

/// The contact law for one contact over one step.
#[inline(always)]
pub fn law(c: &LawInput) -> LawOutput {
    let damp = dashpot(c);
    let (normal_force, frac) = if c.onset {
        let h = 0.5 * c.dt;
        let base = base_rate(c.vn, h, c.inv_mass, c.normal_force_old);
        let normal = Normal {
            kn: c.params.kn,
            damp,
            im: c.inv_mass,
            overlap: c.overlap,
            base,
            dt: c.dt,
            h,
        };
        let (f, lasting) = lasting_normal_force((), c.model, normal);
        if lasting {
            // The common case, on a path of its own where the whole step is in contact.
            return with_tangential(c, f, None);
        }
        onset_or_separation(*c, f, base, damp)
    } else {
        let rate = -c.vn;
        let p = c.params;
        normal_force(
            c.overlap, rate, p.kn, damp, c.inv_mass, c.dt, c.model, false,
        )
    };
    if frac == 0.0 {
        return LawOutput {
            normal_force: 0.0,
            ft: 0.0,
            ft_total: 0.0,
            mr: 0.0,
            frac,
        };
    }
    with_tangential(c, normal_force, Some(frac))
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 1e6;

    #[test]
    fn mean_force_inside_a_contact_is_the_sampled_force() {
        let (f, frac) = normal_force(1e-4, 0.5, K, 10.0, 1.0, 1e-5, NormalModel::Clamped, true);
        assert_eq!(frac, 1.0);
        assert!((f - (K * 1e-4 + 10.0 * 0.5)).abs() < 1e-9);
    }

    #[test]
    fn onset_mean_is_the_exact_integral() {
        // Overlap 0 at the middle of the step, closing at 1 m/s, no dashpot: over [-h, h] the
        // spring acts on [0, h] with mean kn * (h/2) over that half, i.e. kn h / 4 overall.
        let dt = 1e-5;
        let (f, frac) = normal_force(0.0, 1.0, K, 0.0, 1.0, dt, NormalModel::Tension, true);
        assert!((frac - 0.5).abs() < 1e-12);
        assert!((f - K * 0.5 * dt / 4.0).abs() < 1e-9);
        // A dashpot alone acts for the fraction of the step in contact.
        let (f, _) = normal_force(0.0, 1.0, 0.0, 7.0, 0.0, dt, NormalModel::Tension, true);
        assert!((f - 3.5).abs() < 1e-12);
    }

    #[test]
    fn clamped_mean_drops_the_pull() {
        // Separating fast with little overlap: spring plus dashpot is negative all step.
        let (f, frac) = normal_force(1e-7, -1.0, K, 100.0, 1.0, 1e-5, NormalModel::Clamped, true);
        assert_eq!(f, 0.0);
        assert!(frac > 0.0);
        let (f, _) = normal_force(1e-7, -1.0, K, 100.0, 1.0, 1e-5, NormalModel::Tension, true);
        assert!(f < 0.0);
    }

    /// The law for a disc of unit mass on a wall with normal +y, gap `-overlap`, moving at
    /// `vy` (predicted velocity).
    fn wall_law(
        params: &ContactParams,
        model: NormalModel,
        overlap: f64,
        vy: f64,
        normal_force_old: f64,
        dt: f64,
    ) -> LawOutput {
        law(&LawInput {
            params,
            model,
            overlap,
            vn: vy,
            vt: 0.0,
            omega_rel: 0.0,
            r_eff: 0.01,
            damp: 2.0 * params.zeta * params.kn.sqrt(),
            dt,
            ft: 0.0,
            mr: 0.0,
            onset: true,
            inv_mass: 1.0,
            normal_force_old,
            beta: 0.0,
        })
    }

    fn params(zeta: f64) -> ContactParams {
        ContactParams {
            kn: 1.0,
            kt: 0.0,
            mu: 0.0,
            zeta,
            mu_roll: 0.0,
            restitution: 1.0,
        }
    }

    #[test]
    fn lasting_contact_is_the_law_of_the_instant() {
        let (dt, c) = (0.02, 0.6);
        for model in [NormalModel::Clamped, NormalModel::Tension] {
            // Predicted velocity -0.3 after a last force 0.5: the half-step rate is 0.3 + 0.005.
            let out = wall_law(&params(0.3), model, 0.1, -0.3, 0.5, dt);
            let base = 0.3 + 0.5 * dt / 2.0;
            let rate = base - out.normal_force * dt / 2.0;
            assert_eq!(out.frac, 1.0);
            assert!(
                (out.normal_force - (0.1 + c * rate)).abs() < 1e-15,
                "{}",
                out.normal_force
            );
        }
    }

    #[test]
    fn onset_ahead_uses_the_approach_rate() {
        // A new contact closing at 1, the gap closing a quarter step after now, no dashpot:
        // the spring acts over [dt/4, dt/2] with the overlap moving at the approach rate, and
        // the law along the step is kn (delta + rate tau) with the rate of the instant
        // rate = 1 - f dt/2 (linear in f, solved exactly).
        let dt = 0.1;
        let (h, ts) = (0.5 * dt, 0.25 * dt);
        let out = wall_law(&params(0.0), NormalModel::Tension, -ts, -1.0, 0.0, dt);
        let f = (-ts * (h - ts) + (h * h - ts * ts) / 2.0)
            / dt
            / (1.0 + h * (h * h - ts * ts) / (2.0 * dt));
        assert!((out.frac - 0.25).abs() < 1e-15);
        assert!(
            (out.normal_force - f).abs() < 1e-15,
            "{} {f}",
            out.normal_force
        );
    }

    /// Velocity Verlet of a disc of unit mass dropping onto a wall, as the world does it.
    fn bounce(
        model: NormalModel,
        zeta: f64,
        y0: f64,
        v0: f64,
        dt: f64,
        steps: usize,
    ) -> (f64, f64, f64) {
        let p = params(zeta);
        let (mut y, mut v, mut f) = (y0, v0, 0.0);
        let h = 0.5 * dt;
        for _ in 0..steps {
            v += f * h;
            y += v * dt;
            let out = wall_law(&p, model, -y, v + f * h, f, dt);
            f = out.normal_force;
            v += f * h;
        }
        (y, v, f)
    }

    #[test]
    fn elastic_bounce_is_reversible() {
        // Run through a bounce, turn the velocity round, run back: the elastic scheme retraces
        // its steps to rounding, whatever the phase at which the contact begins and ends.
        let dt = 0.2;
        for model in [NormalModel::Clamped, NormalModel::Tension] {
            for phase in [0.1, 0.37, 0.6, 0.85] {
                let y0 = (3.0 + phase) * dt;
                let (y, v, f) = bounce(model, 0.0, y0, -1.0, dt, 40);
                assert!(y > 0.0 && f == 0.0, "out of contact again");
                let (y1, v1, _) = bounce(model, 0.0, y, -v, dt, 40);
                assert!(
                    (y1 - y0).abs() < 1e-14 && (v1 - 1.0).abs() < 1e-14,
                    "{y1} {v1}"
                );
            }
        }
    }

    #[test]
    fn damped_bounce_restitution_is_second_order() {
        // e = 0.5 with tension: the error at 16 and 32 steps per contact falls by about 4.
        let zeta = crate::sim::particles::material::zeta_tension(0.5);
        let err = |dt: f64| {
            let (_, v, _) = bounce(
                NormalModel::Tension,
                zeta,
                3.37 * dt,
                -1.0,
                dt,
                (8.0 / dt) as usize,
            );
            (v - 0.5).abs() / 0.5
        };
        let (coarse, fine) = (err(0.2), err(0.1));
        assert!(
            coarse < 2e-3 && (3.5..4.5).contains(&(coarse / fine)),
            "{coarse} {fine}"
        );
    }

    #[test]
    fn coulomb_caps_the_tangential_force() {
        let params = ContactParams {
            kn: K,
            kt: K,
            mu: 0.5,
            zeta: 0.0,
            mu_roll: 0.0,
            restitution: 1.0,
        };
        let out = law(&LawInput {
            params: &params,
            model: NormalModel::Clamped,
            overlap: 1e-4,
            // Sliding at 100 m/s along -x: +100 along the normal's perp (-x) for the normal +y.
            vn: 0.0,
            vt: 100.0,
            omega_rel: 0.0,
            r_eff: 0.01,
            damp: 0.0,
            dt: 1e-5,
            ft: 0.0,
            mr: 0.0,
            onset: true,
            inv_mass: 1.0,
            normal_force_old: 0.0,
            beta: 0.0,
        });
        assert!((out.normal_force - 100.0).abs() < 1e-9);
        // Sliding towards -x: the friction force points to +x, that is along -perp(n).
        assert!((out.ft - -50.0).abs() < 1e-9, "{}", out.ft);
    }
}
