//! The critical time step of a world and the choice of the step.
//!
//! Central difference / velocity Verlet on `m x'' = -k x - c x'` is stable for
//! `dt < (2 / w0) (sqrt(1 + zeta^2) - zeta)`, `w0 = sqrt(k / m)`. The critical step of a world
//! is the smallest over the kinds of contact it can have, each with the lightest discs that can
//! take part: a disc against a wall or a fixed disc moves with its own mass `m`; two discs with
//! `m* = m1 m2 / (m1 + m2)`. When friction is on, the tangential spring also oscillates,
//! with effective mass `1 / (1/m + r^2/I)` per disc (a third of `m` for a disc, as `I = m r^2 / 2`).

use crate::sim::particles::discs::Discs;
use crate::sim::particles::material::{ContactParams, PairTable};

/// Stable step of one contact kind with normal mass `m_n` and tangential mass `m_t`.
fn contact_limit(p: &ContactParams, m_n: f64, m_t: f64) -> f64 {
    let w_n = (p.kn / m_n).sqrt();
    let z = p.zeta;
    let mut dt = 2.0 / w_n * ((1.0 + z * z).sqrt() - z);
    if p.mu > 0.0 && p.kt > 0.0 {
        dt = dt.min(2.0 / (p.kt / m_t).sqrt());
    }
    dt
}

/// The critical step of the discs against each other and against walls of `wall_materials`.
/// Without any possible contact the discs are taken against a wall of their own material, so
/// the step stays finite and meaningful.
pub fn critical_step(discs: &Discs, pairs: &PairTable, wall_materials: &[u16]) -> f64 {
    let n_mat = pairs.len();
    // Lightest moving disc per material, how many moving discs, and which materials fixed discs use.
    let mut lightest = vec![f64::INFINITY; n_mat];
    let mut moving = vec![0usize; n_mat];
    let mut rigid = vec![false; n_mat];
    for &w in wall_materials {
        rigid[w as usize] = true;
    }
    for i in 0..discs.len() {
        let m = discs.material[i] as usize;
        if discs.is_fixed(i) {
            rigid[m] = true;
        } else {
            lightest[m] = lightest[m].min(discs.mass[i]);
            moving[m] += 1;
        }
    }
    let mut dt = f64::INFINITY;
    for a in 0..n_mat {
        if moving[a] == 0 {
            continue;
        }
        let ma = lightest[a];
        for b in 0..n_mat {
            if rigid[b] {
                dt = dt.min(contact_limit(pairs.get(a, b), ma, ma / 3.0));
            }
            if moving[b] > usize::from(a == b) && b >= a {
                let mb = lightest[b];
                let m_n = ma * mb / (ma + mb);
                let m_t = 1.0 / (3.0 / ma + 3.0 / mb);
                dt = dt.min(contact_limit(pairs.get(a, b), m_n, m_t));
            }
        }
    }
    if dt.is_infinite() {
        for a in 0..n_mat {
            if moving[a] > 0 {
                let ma = lightest[a];
                dt = dt.min(contact_limit(pairs.get(a, a), ma, ma / 3.0));
            }
        }
    }
    dt
}
