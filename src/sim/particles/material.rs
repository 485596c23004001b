//! Materials and the contact parameters of a pair of materials.
//!
//! The normal dashpot is set from a coefficient of restitution. Two normal models are offered:
//! with the force clamped at zero (no attraction, the default) the dashpot that gives a wanted
//! restitution is found by inverting the exact clamped relation (Schwager and Poeschel 2007);
//! with tension allowed the classic `zeta = -ln e / sqrt(pi^2 + ln^2 e)` holds.

use std::f64::consts::PI;

/// A material: what a disc or a wall is made of.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name as written in the scene.
    pub name: String,
    /// Density (kg/m^3; discs are cylinders of unit thickness).
    pub density: f64,
    /// Normal contact stiffness (N/m).
    pub kn: f64,
    /// Tangential contact stiffness (N/m).
    pub kt: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Normal coefficient of restitution, in (0, 1].
    pub restitution: f64,
    /// Rolling resistance coefficient (dimensionless, times the effective radius); 0 turns the
    /// rolling term off at no cost.
    pub rolling_friction: f64,
}

/// How the normal force behaves when the dashpot would pull the discs together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalModel {
    /// The total normal force is clamped at zero: contacts never attract.
    #[default]
    Clamped,
    /// The dashpot may pull (tension allowed), as in the textbook linear oscillator.
    Tension,
}

/// The law's parameters for one pair of materials.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactParams {
    /// Normal stiffness (N/m).
    pub kn: f64,
    /// Tangential stiffness (N/m).
    pub kt: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Damping ratio of the normal dashpot; the coefficient is `2 zeta sqrt(kn m*)`.
    pub zeta: f64,
    /// Rolling resistance coefficient.
    pub mu_roll: f64,
    /// Restitution the pair was set from.
    pub restitution: f64,
}

impl ContactParams {
    /// The normal dashpot's coefficient `2 zeta sqrt(kn m*)` (N s/m) for the effective mass
    /// `m_eff` (a disc's own mass against a wall).
    #[inline]
    pub fn dashpot(&self, m_eff: f64) -> f64 {
        2.0 * self.zeta * (self.kn * m_eff).sqrt()
    }
}

/// Damping ratio giving restitution `e` for the linear spring-dashpot with tension allowed.
pub fn zeta_tension(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let l = e.ln();
    -l / (PI * PI + l * l).sqrt()
}

/// Restitution of the linear spring-dashpot with tension allowed: `exp(-pi zeta / sqrt(1 - zeta^2))`.
pub fn restitution_tension(zeta: f64) -> f64 {
    (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Contact duration of the linear spring-dashpot with tension allowed, for `w0 = sqrt(k/m*)`.
pub fn duration_tension(w0: f64, zeta: f64) -> f64 {
    PI / (w0 * (1.0 - zeta * zeta).sqrt())
}

/// Duration of a contact with the normal force clamped at zero, for `w0 = sqrt(k/m*)`: the
/// force `k x + c x'` returns to zero before the overlap does (Schwager and Poeschel 2007).
/// Valid for every damping ratio, under- or over-damped.
pub fn duration_clamped(w0: f64, zeta: f64) -> f64 {
    clamped_end(zeta).0 / w0
}

/// Restitution with the normal force clamped at zero: the separation speed when the force
/// first vanishes, over the approach speed.
pub fn restitution_clamped(zeta: f64) -> f64 {
    clamped_end(zeta).1
}

/// Overlap (in units of `v0 / w0`) left when the clamped force vanishes: the discs then part
/// in free flight with that overlap still to close.
pub fn overlap_clamped_end(zeta: f64) -> f64 {
    let t = clamped_end(zeta).0;
    if zeta <= 0.0 {
        0.0
    } else if zeta < 1.0 - 1e-9 {
        let wd = (1.0 - zeta * zeta).sqrt();
        (-zeta * t).exp() * (wd * t).sin() / wd
    } else if zeta <= 1.0 + 1e-9 {
        t * (-t).exp()
    } else {
        let r = (zeta * zeta - 1.0).sqrt();
        let (s1, s2) = (-zeta + r, -zeta - r);
        ((s1 * t).exp() - (s2 * t).exp()) / (s1 - s2)
    }
}

/// Time (in units of `1/w0`) at which `x + 2 zeta x'` vanishes for `x'' + 2 zeta x' + x = 0`,
/// `x(0) = 0`, `x'(0) = 1`, and `-x'` then.
fn clamped_end(zeta: f64) -> (f64, f64) {
    if zeta <= 0.0 {
        return (PI, 1.0);
    }
    if zeta < 1.0 - 1e-9 {
        let wd = (1.0 - zeta * zeta).sqrt();
        // x = e^{-zeta t} sin(wd t) / wd: (1 - 2 zeta^2) sin + 2 zeta wd cos = 0.
        let t = (PI - (2.0 * zeta * wd).atan2(1.0 - 2.0 * zeta * zeta)) / wd;
        let v = (-zeta * t).exp() * ((wd * t).cos() - zeta / wd * (wd * t).sin());
        (t, -v)
    } else if zeta <= 1.0 + 1e-9 {
        // Critical damping: x = t e^{-t}, the force vanishes at t = 2.
        (2.0, (-2.0f64).exp())
    } else {
        // Over-damped: x = (e^{s1 t} - e^{s2 t}) / (s1 - s2), with s1 s2 = 1, so that
        // 1 + 2 zeta s = -s^2 and the force vanishes where e^{(s1 - s2) t} = (s2 / s1)^2.
        let r = (zeta * zeta - 1.0).sqrt();
        let (s1, s2) = (-zeta + r, -zeta - r);
        let t = 2.0 * (s2 / s1).ln() / (s1 - s2);
        let v = (s1 * (s1 * t).exp() - s2 * (s2 * t).exp()) / (s1 - s2);
        (t, -v)
    }
}

/// Damping ratio giving restitution `e` with the force clamped at zero, by bisection on the
/// exact relation (monotone in zeta). `None` when `e` is not in (0, 1].
pub fn zeta_clamped(e: f64) -> Option<f64> {
    if e >= 1.0 {
        return Some(0.0);
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while restitution_clamped(hi) > e {
        hi *= 2.0;
        if hi > 1e6 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if restitution_clamped(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Harmonic mean: the stiffness rule for a pair (two equal materials keep their own value,
/// and a soft one dominates, as springs in series).
fn harmonic(a: f64, b: f64) -> f64 {
    if a + b > 0.0 {
        2.0 * a * b / (a + b)
    } else {
        0.0
    }
}

/// Contact parameters of every pair of materials, indexed by material index.
#[derive(Clone, Debug, Default)]
pub struct PairTable {
    n: usize,
    params: Vec<ContactParams>,
}

impl PairTable {
    /// The mixing rule for a pair without explicit values: harmonic mean of the stiffnesses,
    /// geometric mean of friction, restitution and rolling friction. Fails with the lowest
    /// restitution that the model cannot reach.
    pub fn new(materials: &[Material], model: NormalModel) -> Result<Self, f64> {
        let n = materials.len();
        let mut params = Vec::with_capacity(n * n);
        for a in materials {
            for b in materials {
                let e = (a.restitution * b.restitution).sqrt();
                params.push(Self::params(
                    harmonic(a.kn, b.kn),
                    harmonic(a.kt, b.kt),
                    (a.friction * b.friction).sqrt(),
                    e,
                    (a.rolling_friction * b.rolling_friction).sqrt(),
                    model,
                )?);
            }
        }
        Ok(Self { n, params })
    }

    /// Parameters from explicit values; fails (with `e`) when the restitution is out of reach.
    pub fn params(
        kn: f64,
        kt: f64,
        mu: f64,
        e: f64,
        mu_roll: f64,
        model: NormalModel,
    ) -> Result<ContactParams, f64> {
        let zeta = match model {
            NormalModel::Tension => zeta_tension(e),
            NormalModel::Clamped => zeta_clamped(e).ok_or(e)?,
        };
        Ok(ContactParams {
            kn,
            kt,
            mu,
            zeta,
            mu_roll,
            restitution: e,
        })
    }

    /// Overrides the parameters of the pair `(a, b)` (both orders).
    pub fn set(&mut self, a: usize, b: usize, p: ContactParams) {
        self.params[a * self.n + b] = p;
        self.params[b * self.n + a] = p;
    }

    /// Parameters of the pair `(a, b)`.
    #[inline]
    pub fn get(&self, a: usize, b: usize) -> &ContactParams {
        &self.params[a * self.n + b]
    }

    /// True when no pair has friction or rolling resistance: no contact can make a torque.
    pub fn torque_free(&self) -> bool {
        self.params.iter().all(|p| p.mu == 0.0 && p.mu_roll == 0.0)
    }

    /// The parameters of the first material with itself (inert ones when there is none).
    pub fn first(&self) -> ContactParams {
        self.params.first().copied().unwrap_or_default()
    }

    /// True when some pair has rolling resistance.
    pub fn rolling(&self) -> bool {
        self.params.iter().any(|p| p.mu_roll > 0.0)
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there is no material.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tension_relation_round_trips() {
        for e in [0.1, 0.3, 0.5, 0.9, 0.99] {
            assert!((restitution_tension(zeta_tension(e)) - e).abs() < 1e-12);
        }
    }

    #[test]
    fn clamped_limits_and_inverse() {
        // Without damping the contact is a half period and perfectly elastic.
        assert!((duration_clamped(1.0, 0.0) - PI).abs() < 1e-12);
        assert_eq!(restitution_clamped(0.0), 1.0);
        // Clamping removes the attractive tail, so the same dashpot restitutes more.
        for z in [0.05, 0.2, 0.4] {
            assert!(restitution_clamped(z) > restitution_tension(z));
            assert!(duration_clamped(1.0, z) < duration_tension(1.0, z));
        }
        // Continuous through critical damping.
        assert!((restitution_clamped(1.0 - 2e-9) - restitution_clamped(1.0 + 2e-9)).abs() < 1e-7);
        for e in [0.01, 0.1, 0.5, 0.9] {
            let z = zeta_clamped(e).unwrap();
            assert!((restitution_clamped(z) - e).abs() < 1e-10);
        }
    }

    #[test]
    fn clamped_restitution_matches_direct_integration() {
        for zeta in [0.3, 1.7] {
            clamped_against_rk4(zeta);
        }
    }

    /// Independent check of the closed form: RK4 on x'' = -x - 2 zeta x' until x + 2 zeta x' = 0.
    fn clamped_against_rk4(zeta: f64) {
        let (mut x, mut v, dt) = (0.0f64, 1.0f64, 1e-5);
        let f = |x: f64, v: f64| -x - 2.0 * zeta * v;
        loop {
            let (k1x, k1v) = (v, f(x, v));
            let (k2x, k2v) = (
                v + 0.5 * dt * k1v,
                f(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
            );
            let (k3x, k3v) = (
                v + 0.5 * dt * k2v,
                f(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
            );
            let (k4x, k4v) = (v + dt * k3v, f(x + dt * k3x, v + dt * k3v));
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            if x + 2.0 * zeta * v <= 0.0 {
                break;
            }
        }
        // The loop stops within one step of the zero: the error is O(dt).
        assert!((-v - restitution_clamped(zeta)).abs() < 1e-4);
    }

    #[test]
    fn pair_rule_keeps_equal_materials() {
        let m = Material {
            name: "a".into(),
            density: 2500.0,
            kn: 1e6,
            kt: 5e5,
            friction: 0.5,
            restitution: 0.5,
            rolling_friction: 0.0,
        };
        let mut soft = m.clone();
        soft.kn = 1e5;
        let t = PairTable::new(&[m, soft], NormalModel::Tension).unwrap();
        assert_eq!(t.get(0, 0).kn, 1e6);
        assert!((t.get(0, 1).kn - 2.0 * 1e11 / 1.1e6).abs() < 1e-6);
        assert_eq!(t.get(0, 1), t.get(1, 0));
    }
}
