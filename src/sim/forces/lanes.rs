//! The pair loop's common case, four pairs at a time: one material, the onset treatment on,
//! no stiffness-proportional damping, no rolling resistance (`PairInput::plain`).
//!
//! A block of links is first sifted for the pairs within reach (no branch on the outcome, which
//! no predictor guesses); the pairs found are then evaluated in lanes of four. The law of a
//! lasting contact is straight-line arithmetic, the same operations in the same order as
//! [`crate::sim::contact::law`]'s lasting path, so a lane gives the bits that the scalar law
//! gives. Four independent chains of a square root and two divisions run at once, which the
//! scalar loop, bound by that chain's latency, cannot do. A pair that is not a lasting contact
//! (onset, separation, coincident centres) takes the scalar law, in its place in the order of
//! the links: the results, and the order in which they are added to the discs, are those of the
//! scalar loop. The lanes are plain arithmetic ([`super::lane`]) that the compiler vectorises:
//! with SSE2 on any x86-64, with AVX2 where the processor has it ([`use_avx2`]).

use super::lane::F4;
use super::{PairForce, PairInput, View};
use crate::sim::material::NormalModel;
use crate::sim::neighbours::Link;
use glam::DVec2;

/// Whether the lanes take AVX2 on a pool of `threads`: where the processor has it, on one
/// thread. On this kind of machine (2 vCPUs of a Zen 2 EPYC) AVX2 is 10% faster than SSE2 on
/// one thread and 6 to 12% slower on two, whose vCPUs likely share a core's FP units on the
/// host. `SAND_LANES=avx2` or `sse2` overrides the choice (the bits are the same either way).
pub(super) fn use_avx2(threads: usize) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static CHOICE: std::sync::OnceLock<(bool, Option<bool>)> = std::sync::OnceLock::new();
        let (has, forced) = *CHOICE.get_or_init(|| {
            let forced = match std::env::var("SAND_LANES").as_deref() {
                Ok("avx2") => Some(true),
                Ok("sse2") => Some(false),
                _ => None,
            };
            (std::arch::is_x86_feature_detected!("avx2"), forced)
        });
        has && forced.unwrap_or(threads == 1)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = threads;
        false
    }
}

/// Links sifted at a time (the candidates' indices live on the stack).
const BLOCK: usize = 256;

/// Four pairs' results, and which of them are lasting contacts.
struct Lanes {
    fx: [f64; 4],
    fy: [f64; 4],
    ti: [f64; 4],
    tj: [f64; 4],
    ft: [f64; 4],
    fn_: [f64; 4],
    /// Bit `s`: lane `s` is a lasting contact (its results hold).
    lasting: u32,
    /// Bit `s`: lane `s` overlaps more than the run allows.
    deep: u32,
}

impl PairInput<'_> {
    /// Evaluates `links`, calling `emit(k, force)` for each pair `k` in contact, in the order
    /// of the links; returns whether some pair overlaps too deeply. Compiled twice: for any
    /// x86-64 (SSE2, two lanes per instruction) and for AVX2 (four), taken as [`use_avx2`]
    /// chose; the operations, and so the bits, are the same.
    #[inline(always)]
    pub(super) fn run_lanes(
        &self,
        links: &mut [Link],
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `use_avx2` chose AVX2 only where the processor has it.
            return unsafe { self.run_lanes_avx2(links, emit) };
        }
        self.run_lanes_any(links, emit)
    }

    /// [`Self::run_lanes`] with AVX2 instructions.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_lanes_avx2(
        &self,
        links: &mut [Link],
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        self.run_lanes_any(links, emit)
    }

    /// [`Self::run_lanes`] for whatever instructions the caller is compiled for.
    #[inline(always)]
    fn run_lanes_any(
        &self,
        links: &mut [Link],
        mut emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let v = self.view();
        let mut deep = false;
        let mut found = [0u16; BLOCK];
        for (b, block) in links.chunks_mut(BLOCK).enumerate() {
            let base = b * BLOCK;
            let mut count = 0;
            for (q, four) in block.chunks_mut(4).enumerate() {
                let within = self.within(&v, four);
                for (s, l) in four.iter_mut().enumerate() {
                    let inside = (within >> s) & 1;
                    found[count] = (4 * q + s) as u16;
                    count += inside as usize;
                    // One branch, on a case that is rare (a contact that ended): out of reach
                    // and touching at the last step.
                    if u32::from(l.touching) > inside {
                        l.release();
                    }
                }
            }
            for group in found[..count].chunks(4) {
                let idx: [usize; 4] =
                    std::array::from_fn(|s| group[s.min(group.len() - 1)] as usize);
                let r = self.lanes(&v, block, idx);
                for (s, &k) in idx.iter().enumerate().take(group.len()) {
                    let l = &mut block[k];
                    if r.lasting & (1 << s) != 0 {
                        l.touching = true;
                        l.ft = r.ft[s];
                        l.fn_ = r.fn_[s];
                        let f = PairForce {
                            f: DVec2::new(r.fx[s], r.fy[s]),
                            ti: r.ti[s],
                            tj: r.tj[s],
                        };
                        emit(base + k, l, &f);
                        deep |= r.deep & (1 << s) != 0;
                    } else if let Some((f, too_deep)) = self.pair::<false, true>(&v, l) {
                        emit(base + k, l, &f);
                        deep |= too_deep;
                    }
                }
            }
        }
        deep
    }

    /// The test of [`PairInput::pair`] for up to four links: bit `s` set when the pair
    /// `four[s]` is within reach (lanes past the end repeat the last link).
    #[inline(always)]
    fn within(&self, v: &View, four: &[Link]) -> u32 {
        let idx: [usize; 4] = std::array::from_fn(|s| s.min(four.len() - 1));
        let (i, j) = (
            idx.map(|s| four[s].i as usize),
            idx.map(|s| four[s].j as usize),
        );
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let dx = lane(&|s| v.bodies[i[s]].pos.x - v.bodies[j[s]].pos.x);
        let dy = lane(&|s| v.bodies[i[s]].pos.y - v.bodies[j[s]].pos.y);
        let reach = lane(&|s| v.radius[i[s]] + v.radius[j[s]]) + F4::splat(self.margin);
        (dx * dx + dy * dy).lt(reach * reach).bits()
    }

    /// The lasting-contact law for the four links `idx` of `block` (see the module doc; the
    /// operations are those of `PairInput::touch` and `contact::law`, lane by lane).
    #[inline(always)]
    fn lanes(&self, v: &View, block: &[Link], idx: [usize; 4]) -> Lanes {
        let l = idx.map(|k| &block[k]);
        let (i, j) = (l.map(|l| l.i as usize), l.map(|l| l.j as usize));
        let (bi, bj) = (i.map(|i| &v.bodies[i]), j.map(|j| &v.bodies[j]));
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let ri = lane(&|s| v.radius[i[s]]);
        let rj = lane(&|s| v.radius[j[s]]);
        let dx = lane(&|s| bi[s].pos.x - bj[s].pos.x);
        let dy = lane(&|s| bi[s].pos.y - bj[s].pos.y);
        let dvx = lane(&|s| bi[s].vel.x - bj[s].vel.x);
        let dvy = lane(&|s| bi[s].vel.y - bj[s].vel.y);
        let wi = lane(&|s| bi[s].omega);
        let wj = lane(&|s| bj[s].omega);
        let im = lane(&|s| v.inv_mass[i[s]] + v.inv_mass[j[s]]);
        let damp = lane(&|s| l[s].damp);
        let ft_old = lane(&|s| l[s].ft);
        let fn_old = lane(&|s| l[s].fn_);

        let p = &self.first;
        let zero = F4::splat(0.0);
        let (kn, dt) = (F4::splat(p.kn), F4::splat(self.dt));
        let h = F4::splat(0.5 * self.dt);

        let dist = (dx * dx + dy * dy).sqrt();
        let inv = F4::splat(1.0) / dist;
        let (nx, ny) = (dx * inv, dy * inv);
        let overlap = ri + rj - dist;
        // vn = dv.n, vt = dv.t - (wi ri + wj rj), with t = n.perp() = (-ny, nx).
        let vn = dvx * nx + dvy * ny;
        let vt = (dvx * -ny + dvy * nx) - (wi * ri + wj * rj);
        // contact::base_rate and contact::lasting_normal_force.
        let base = -vn + h * im * fn_old;
        let hm = h * im;
        let f = (kn * overlap + damp * base) / (F4::splat(1.0) + damp * hm);
        let front = base - dt * im * f;
        let mut lasting = overlap.gt(h * base)
            & (overlap + h * front).gt(zero)
            & overlap.gt(zero)
            & dist.gt(zero);
        if self.model == NormalModel::Clamped {
            lasting &= f.gt(h * (kn * (base - hm * f) - damp * im * f).abs());
        }
        // contact::with_tangential with the whole step in contact.
        let ft = if p.mu > 0.0 {
            let cap = F4::splat(p.mu) * f.gt(zero).select(f, zero);
            let x = ft_old - F4::splat(p.kt) * vt * dt;
            x.gt(cap).select(cap, x.lt(-cap).select(-cap, x))
        } else {
            zero
        };
        let smaller = ri.lt(rj).select(ri, rj);
        let deep = overlap.gt(F4::splat(self.max_overlap) * smaller);
        Lanes {
            fx: (nx * f + -ny * ft).0,
            fy: (ny * f + nx * ft).0,
            ti: (-ri * ft).0,
            tj: (-rj * ft).0,
            ft: ft.0,
            fn_: f.0,
            lasting: lasting.bits(),
            deep: deep.bits(),
        }
    }
}
