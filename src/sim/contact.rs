//! The Cundall-Strack contact law, the same for disc-disc and disc-wall contacts.
//!
//! Normal: linear spring `kn` and dashpot `c = 2 zeta sqrt(kn m*)`. Tangential: an incremental
//! spring `kt` whose force is kept per contact while the contact lasts, capped by Coulomb's
//! `|Ft| <= mu Fn`. Optional rolling resistance: an incremental moment of stiffness
//! `kt r*^2`, capped by `mu_r r* Fn` (Ai et al. 2011, model C without dashpot).
//!
//! **Contact onset.** Velocity Verlet samples forces at whole steps, holding each over the step
//! around it. A contact that starts part-way through that interval gets its force (and the
//! dashpot's jump from zero) for too long or not at all: a first-order error, about 4% in the
//! restitution at e = 0.5 and a tenth of the critical step. Here the normal force applied is
//! instead the exact mean, over the interval `[t - dt/2, t + dt/2]`, of the law along the
//! overlap's linear motion through it, `delta(tau) = delta + rate tau`: the spring and dashpot
//! count only where the overlap is positive (and, when clamped, only where their sum is). In a
//! contact that lasts the whole interval the mean equals the sampled force, so nothing changes
//! there; at onset and separation the impulse is right to second order.

use super::material::{ContactParams, NormalModel};
use glam::DVec2;

/// A contact, kept from step to step for its tangential history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The disc.
    pub i: u32,
    /// The other disc (disc-disc) or the wall primitive (disc-wall).
    pub j: u32,
    /// Tangential spring force along `normal.perp()` (N).
    pub ft: f64,
    /// Rolling resistance moment on `i` (N m).
    pub mr: f64,
    /// Normal force of the last step (N), >= 0 unless tension is allowed.
    pub fn_: f64,
    /// Unit normal, from `j` towards `i`.
    pub normal: DVec2,
    /// Contact point (on the wall, or midway in the overlap).
    pub point: DVec2,
    /// Overlap (m).
    pub overlap: f64,
    /// Dashpot coefficient `2 zeta sqrt(kn m*)` (N s/m), fixed for the pair.
    pub damp: f64,
}

/// What the law needs of one contact at one step.
#[derive(Clone, Copy, Debug)]
pub struct LawInput<'a> {
    /// Pair parameters.
    pub params: &'a ContactParams,
    /// Normal model.
    pub model: NormalModel,
    /// Overlap now (may be slightly negative: a gap closing within the step).
    pub overlap: f64,
    /// Unit normal from `j` to `i`.
    pub normal: DVec2,
    /// Velocity of `i`'s contact point minus `j`'s.
    pub v_rel: DVec2,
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
    pub fn_old: f64,
    /// Rayleigh's stiffness-proportional coefficient `b` (s): extra dashpots `b kn` and `b kt`.
    pub beta: f64,
}

/// What the law gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput {
    /// Normal force (mean over the step), along the normal.
    pub fn_: f64,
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

/// Mean normal force over the step and the fraction of it spent in contact. `inv_mass` is
/// `1 / m*`: the force's own rate of change, `kn rate + damp rate'`, includes the dashpot's
/// response to the deceleration that the force itself causes, `rate' = -f inv_mass`, which
/// dominates near the end of a strongly damped contact.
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
    let h = 0.5 * dt;
    let (lo, hi) = positive_part(-h, h, overlap, rate);
    if hi <= lo {
        return (0.0, 0.0);
    }
    let frac = (hi - lo) / dt;
    // The law along the interval, linear in tau.
    let f0 = kn * overlap + damp * rate;
    let slope = kn * rate - damp * inv_mass * f0;
    let (lo, hi) = match model {
        NormalModel::Clamped => positive_part(lo, hi, f0, slope),
        NormalModel::Tension => (lo, hi),
    };
    if hi <= lo {
        return (0.0, frac);
    }
    let mean = f0 + slope * 0.5 * (lo + hi);
    (mean * (hi - lo) / dt, frac)
}

/// The normal force with the overlap rate of the instant, found together with the force.
///
/// The predicted velocities carry this contact's last force over the half step; the rate at the
/// instant carries its new force instead: `rate = rate_pred + (fn_old - fn) dt/2 / m*`. Solving
/// that with `fn` the mean force of the step (a fixed point, contracting by about
/// `zeta w0 dt`) makes the dashpot implicit and the onset treatment symmetric in time: the same
/// rate serves the approach and the separation, so collisions neither gain nor lose energy on
/// average.
fn implicit_normal_force(c: &LawInput) -> (f64, f64) {
    let p = c.params;
    let h = 0.5 * c.dt * c.inv_mass;
    let base = -c.v_rel.dot(c.normal) + h * c.fn_old;
    let damp = c.damp + c.beta * p.kn;
    let force =
        |rate: f64| normal_force(c.overlap, rate, p.kn, damp, c.inv_mass, c.dt, c.model, true);
    // Inside a lasting contact with tension allowed the law is linear: solve it directly.
    if c.model == NormalModel::Tension {
        let rate = (base - h * p.kn * c.overlap) / (1.0 + h * damp);
        let reach = 0.5 * c.dt * rate.abs();
        if c.overlap > reach {
            return force(rate);
        }
    }
    let mut rate = base - h * c.fn_old;
    let mut out = force(rate);
    for _ in 0..4 {
        rate = base - h * out.0;
        out = force(rate);
    }
    out
}

/// The contact law for one contact over one step.
#[inline]
pub fn law(c: &LawInput) -> LawOutput {
    let p = c.params;
    let (fn_, frac) = if c.onset {
        implicit_normal_force(c)
    } else {
        let rate = -c.v_rel.dot(c.normal);
        let damp = c.damp + c.beta * p.kn;
        normal_force(
            c.overlap, rate, p.kn, damp, c.inv_mass, c.dt, c.model, false,
        )
    };
    if frac == 0.0 {
        return LawOutput {
            fn_: 0.0,
            ft: 0.0,
            ft_total: 0.0,
            mr: 0.0,
            frac,
        };
    }
    let (mut ft, mut ft_total, mut mr) = (0.0, 0.0, 0.0);
    if p.mu > 0.0 {
        let vt = c.v_rel.dot(c.normal.perp());
        let cap = p.mu * fn_.max(0.0);
        ft = (c.ft - p.kt * vt * c.dt * frac).clamp(-cap, cap);
        ft_total = ft;
        if c.beta > 0.0 {
            ft_total = (ft - c.beta * p.kt * vt * frac).clamp(-cap, cap);
        }
    }
    if p.mu_roll > 0.0 {
        let kr = p.kt * c.r_eff * c.r_eff;
        let cap = p.mu_roll * c.r_eff * fn_.max(0.0);
        mr = (c.mr - kr * c.omega_rel * c.dt * frac).clamp(-cap, cap);
    }
    LawOutput {
        fn_,
        ft,
        ft_total,
        mr,
        frac,
    }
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
            normal: DVec2::Y,
            v_rel: DVec2::new(-100.0, 0.0),
            omega_rel: 0.0,
            r_eff: 0.01,
            damp: 0.0,
            dt: 1e-5,
            ft: 0.0,
            mr: 0.0,
            onset: true,
            inv_mass: 1.0,
            fn_old: 0.0,
            beta: 0.0,
        });
        assert!((out.fn_ - 100.0).abs() < 1e-9);
        // Sliding towards -x: the friction force points to +x, that is along -perp(n).
        assert!((out.ft - -50.0).abs() < 1e-9, "{}", out.ft);
    }
}
