//! The pair loop's common case, four pairs at a time: one material, no stiffness-proportional
//! damping, no rolling resistance (`PairInput::lanes_kernel`); the onset treatment on or off.
//!
//! It evaluates the links of the near list ([`crate::sim::detect::Near`]): copies of the list's
//! links near contact, sifted from the list four at a time (no branch on the outcome, which no
//! predictor guesses) when a disc may have closed the near cutoff. The near links are evaluated
//! in groups of four, a block's groups at once, and their results added to the discs in the
//! links' order. The law of a lasting contact is straight-line arithmetic: the functions of the
//! scalar law's lasting path ([`lasting_normal_force`], [`tangential_force`], the pair geometry
//! and the reach test), instantiated on four lanes, so a lane gives the bits that the scalar
//! law gives. Four independent chains of a square root and two divisions run at once, which the
//! scalar loop, bound by that chain's latency, cannot do. A pair out of reach, or apart all
//! step, is released in the lanes too; any other that is not a lasting contact (onset,
//! separation, coincident centres) takes the scalar law, in its place in the order of the
//! links: the results, and the order in which they are added to the discs, are those of the
//! scalar loop over the whole list. A block's results are applied by walking a list of the
//! lanes that do something, made as the groups are stored ([`Block::put`]), so that no branch
//! depends on a lane's class (lasting and apart alternate at random in a flow).
//!
//! The lanes are plain per-lane arithmetic ([`F4`]) that the compiler vectorises for any x86-64
//! (SSE2), or AVX registers where the run holds an AVX2 token: their loads and the prefetch of
//! the second discs' bodies are in `lanes_avx2.rs`.

use super::pairs::{PairForce, PairInput, View};
use crate::sim::detect::contact::{PairGeometry, within_reach};
use crate::sim::detect::neighbours::{Link, NearPart};
use crate::sim::laws::{
    Normal, Tangential, base_rate, lasting_normal_force, pushing, tangential_force,
};
use crate::sim::particles::Body;
use crate::sim::particles::material::NormalModel;
use crate::sim::simd::{F4, Four, Mask, Wide};
use glam::DVec2;

/// Near links evaluated at a time (their groups' results live on the stack).
const BLOCK: usize = 256;

/// Four pairs' results, and which of them are lasting contacts.
#[derive(Clone, Copy, Default)]
pub(super) struct Lanes {
    fx: [f64; 4],
    fy: [f64; 4],
    ti: [f64; 4],
    tj: [f64; 4],
    ft: [f64; 4],
    normal_force: [f64; 4],
    /// Bit `s`: lane `s` is a lasting contact (its results hold).
    lasting: u32,
    /// Bit `s`: lane `s` overlaps more than the run allows.
    deep: u32,
    /// Bit `s`: lane `s` is out of reach, or apart now and all step long (the first case of
    /// `laws::onset_or_separation`).
    apart: u32,
}

/// A block's results: lane `k` for the block's link `k` (its group `k / 4`, lane `k % 4`),
/// and the entries of the lanes to apply, in order (see [`PairInput::apply`]).
pub(super) struct Block {
    fx: [f64; BLOCK],
    fy: [f64; BLOCK],
    ti: [f64; BLOCK],
    tj: [f64; BLOCK],
    ft: [f64; BLOCK],
    normal_force: [f64; BLOCK],
    /// Per group, bit `s`: lane `s` is apart (see [`Lanes::apart`]).
    apart: [u8; BLOCK / 4],
    /// The entries of the lanes that do something, in the links' order: a lane's index in
    /// the block, with [`NOT_LASTING`] where it is not a lasting contact. Room for a group's
    /// four past the last: each group writes four and keeps those of its lanes kept.
    order: [u16; BLOCK + 4],
    /// The entries so far.
    n: usize,
    /// Some lasting contact of the block overlaps more than the run allows.
    deep: u8,
}

impl Block {
    fn new() -> Self {
        Self {
            fx: [0.0; BLOCK],
            fy: [0.0; BLOCK],
            ti: [0.0; BLOCK],
            tj: [0.0; BLOCK],
            ft: [0.0; BLOCK],
            normal_force: [0.0; BLOCK],
            apart: [0; BLOCK / 4],
            order: [0; BLOCK + 4],
            n: 0,
            deep: 0,
        }
    }

    /// Makes ready for a new block.
    #[inline(always)]
    pub(super) fn start(&mut self) {
        self.n = 0;
        self.deep = 0;
    }

    /// Stores group `g`'s results `r` for its links `l`, of which the lanes of `valid` exist
    /// (the last group of a block may be short: its padding repeats the last link), and
    /// lists the lanes that do something: not apart, or apart but touching at the last step
    /// (to be released). By a table and a count, with no branch on the bits (a lasting
    /// contact and a pair apart alternate at random in a flow).
    #[inline(always)]
    pub(super) fn put(&mut self, g: usize, r: Lanes, l: [&Link; 4], valid: u8) {
        self.fx.as_chunks_mut::<4>().0[g] = r.fx;
        self.fy.as_chunks_mut::<4>().0[g] = r.fy;
        self.ti.as_chunks_mut::<4>().0[g] = r.ti;
        self.tj.as_chunks_mut::<4>().0[g] = r.tj;
        self.ft.as_chunks_mut::<4>().0[g] = r.ft;
        self.normal_force.as_chunks_mut::<4>().0[g] = r.normal_force;
        // Four lanes: the bits fit a byte.
        let (lasting, apart) = (r.lasting as u8, r.apart as u8);
        self.apart[g] = apart;
        self.deep |= r.deep as u8 & lasting;
        let touching = (0..4).fold(0, |t, s| t | u8::from(l[s].touching) << s);
        let keep = (!apart | touching) & valid;
        let entries = ENTRIES[usize::from(keep | lasting << 4)] + 0x0004_0004_0004_0004 * g as u64;
        let n = self.n;
        for (s, e) in self.order[n..n + 4].iter_mut().enumerate() {
            *e = (entries >> (16 * s)) as u16;
        }
        self.n = n + usize::from(KEPT[usize::from(keep)]);
    }
}

/// An entry of a block's order with this bit is not a lasting contact: the lanes' result
/// does not hold for it.
const NOT_LASTING: u16 = 1 << 8;

/// The order entries of one group, indexed by `keep | lasting << 4` (bits by lane): the lanes
/// kept, lowest first, each `s` (its lane) with [`NOT_LASTING`] where its `lasting` bit is
/// clear, packed four `u16` in a `u64` (lane 0 in the low bits); the entries past the kept
/// lanes are zero, and overwritten by the next group's.
const ENTRIES: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut m = 0;
    while m < 256 {
        let (keep, lasting) = (m & 15, m >> 4);
        let (mut word, mut n, mut s) = (0u64, 0, 0);
        while s < 4 {
            if keep >> s & 1 != 0 {
                let flag = if lasting >> s & 1 != 0 {
                    0
                } else {
                    NOT_LASTING
                };
                word |= ((s as u64) | flag as u64) << (16 * n);
                n += 1;
            }
            s += 1;
        }
        t[m] = word;
        m += 1;
    }
    t
};

/// How many lanes of the 4-bit mask `m` are set (a table: the portable build has no
/// `popcnt`).
const KEPT: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

impl PairInput<'_> {
    /// Evaluates the links of `links` listed in `near`, calling `emit(k, link, force)` for
    /// each pair `k` in contact, in the order of the links; returns whether some pair overlaps
    /// too deeply. With `sift`, `near` is first made anew: the links within that cutoff (see
    /// [`crate::sim::detect::Near`]), the others released. Compiled twice: for any x86-64
    /// (SSE2) and for AVX2, taken where the run holds an AVX2 token; the operations, and so
    /// the bits, are the same.
    #[inline(always)]
    pub(super) fn run_lanes(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = self.avx2 {
            // SAFETY: the token proves the processor has AVX2.
            return unsafe { self.run_lanes_avx2(avx2, links, near, sift, emit) };
        }
        self.run_lanes_any(None, links, near, sift, emit)
    }

    /// [`Self::run_lanes`] for whatever instructions the caller is compiled for; with the
    /// `avx2` token (in `run_lanes_avx2` only) the groups are evaluated in AVX registers.
    #[inline(always)]
    pub(super) fn run_lanes_any(
        &self,
        avx2: Option<crate::sim::simd::Avx2>,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        mut emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let v = self.view();
        if let Some(cutoff) = sift {
            self.sift(&v, links, near, cutoff);
        }
        let mut deep = false;
        let mut results = Block::new();
        let NearPart {
            links: near, from, ..
        } = near;
        // The law of every group of four of a block, then the results in the links' order.
        for (block, from) in near.chunks_mut(BLOCK).zip(from.chunks(BLOCK)) {
            results.start();
            #[cfg(target_arch = "x86_64")]
            if let Some(t) = avx2 {
                // SAFETY: the token proves the processor has AVX2.
                unsafe { self.groups_avx2(t, &v, block, &mut results) };
            } else {
                self.groups(&v, block, &mut results);
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                let _ = avx2;
                self.groups(&v, block, &mut results);
            }
            deep |= self.apply(&v, &results, block, from, &mut emit);
        }
        deep
    }

    /// The results `r` of a block of links, applied in the links' order: a lasting contact's
    /// state kept and its force emitted, a pair apart released, any other the scalar law's;
    /// returns whether some pair is too deep.
    ///
    /// It walks the entries that [`Block::put`] listed, so that no branch depends on the class
    /// of a lane (a lasting contact and a pair apart alternate at random in a flow, and a
    /// branch between them was mispredicted once in every two or three lanes): nearly every
    /// entry is a lasting contact, and the branch is foreseen. A pair apart and not touching
    /// emits nothing and changes nothing: leaving it out keeps the order of every addition,
    /// and so the bits.
    #[inline(always)]
    fn apply(
        &self,
        v: &View,
        r: &Block,
        block: &mut [Link],
        from: &[u32],
        emit: &mut impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let mut too_deep = r.deep != 0;
        // The near links and their indices are chunked alike: one length, one bounds check.
        let from = &from[..block.len()];
        for &e in &r.order[..r.n] {
            let k = usize::from(e & 0xFF);
            let (l, at) = (&mut block[k], from[k] as usize);
            if e & NOT_LASTING == 0 {
                l.touching = true;
                l.ft = r.ft[k];
                l.normal_force = r.normal_force[k];
                let f = PairForce {
                    f: DVec2::new(r.fx[k], r.fy[k]),
                    ti: r.ti[k],
                    tj: r.tj[k],
                };
                emit(at, l, &f);
            } else if r.apart[k / 4] & (1 << (k % 4)) != 0 {
                l.release();
            } else if let Some((f, deeper)) = self.neither(v, l) {
                emit(at, l, &f);
                too_deep |= deeper;
            }
        }
        too_deep
    }

    /// A near link that is neither a lasting contact nor apart: the scalar law, out of the
    /// loop (it is rare, and inlined it would take the registers of the common case).
    #[inline(never)]
    fn neither(&self, v: &View, l: &mut Link) -> Option<(PairForce, bool)> {
        self.pair::<false, true>(v, l)
    }

    /// Makes `near` copies of the links within `cutoff` ([`within_reach`] with `cutoff` for
    /// the margin), in order, and releases the others: they are out of reach until the next
    /// sift. Four links at a time, with no branch on the outcome, which no predictor guesses.
    #[inline(always)]
    fn sift(&self, v: &View, links: &mut [Link], near: &mut NearPart, cutoff: f64) {
        let n = links.len();
        near.links.clear();
        near.links.reserve_exact(n);
        near.from.clear();
        near.from.reserve_exact(n);
        // Every link is written at `count`, which then grows only for a link inside: room for
        // all of them, not filled first.
        let (to, from) = (
            &mut near.links.spare_capacity_mut()[..n],
            &mut near.from.spare_capacity_mut()[..n],
        );
        let mut count = 0;
        for (q, four) in links.chunks_mut(4).enumerate() {
            let within = self.within(v, four, cutoff);
            for (s, l) in four.iter_mut().enumerate() {
                let inside = (within >> s) & 1;
                to[count].write(*l);
                from[count].write((4 * q + s) as u32);
                count += inside as usize;
                // One branch, on a case that is rare (a contact that ended): out of reach and
                // touching at the last step.
                if u32::from(l.touching) > inside {
                    l.release();
                }
            }
        }
        // SAFETY: the first `count` of each were written (a link is written at `count` before
        // `count` passes it).
        unsafe {
            near.links.set_len(count);
            near.from.set_len(count);
        }
        near.keep_room(n);
    }

    /// The groups of four of `links` (a last group of fewer repeats its last link) evaluated
    /// into `out`.
    #[inline(always)]
    fn groups(&self, v: &View, links: &[Link], out: &mut Block) {
        let (whole, rest) = links.as_chunks::<4>();
        for (g, l) in whole.iter().enumerate() {
            let l = l.each_ref();
            out.put(g, self.lanes(v, l), l, 15);
        }
        if let Some(l) = padded(rest) {
            out.put(whole.len(), self.lanes(v, l), l, (1 << rest.len()) - 1);
        }
    }

    /// The reach test of [`PairInput::pair`] for up to four links with the margin `cutoff`:
    /// bit `s` set when the pair `four[s]` is within reach (lanes past the end repeat the last
    /// link).
    #[inline(always)]
    fn within(&self, v: &View, four: &[Link], cutoff: f64) -> u32 {
        let Some(l) = padded(four) else {
            return 0;
        };
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let dx = lane(&|s| bi[s].pos.x - bj[s].pos.x);
        let dy = lane(&|s| bi[s].pos.y - bj[s].pos.y);
        let radii = lane(&|s| bi[s].radius + bj[s].radius);
        within_reach(dx * dx + dy * dy, radii, F4::splat((), cutoff)).bits()
    }

    /// The lasting-contact law for the four links `l`, their inputs gathered lane by lane.
    #[inline(always)]
    fn lanes(&self, v: &View, l: [&Link; 4]) -> Lanes {
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        self.law4(
            (),
            Inputs {
                ri: lane(&|s| bi[s].radius),
                rj: lane(&|s| bj[s].radius),
                dx: lane(&|s| bi[s].pos.x - bj[s].pos.x),
                dy: lane(&|s| bi[s].pos.y - bj[s].pos.y),
                dvx: lane(&|s| bi[s].vel.x - bj[s].vel.x),
                dvy: lane(&|s| bi[s].vel.y - bj[s].vel.y),
                omega_i: lane(&|s| bi[s].omega),
                omega_j: lane(&|s| bj[s].omega),
                im: lane(&|s| bi[s].inv_mass + bj[s].inv_mass),
                damp: lane(&|s| l[s].damp),
                ft_old: lane(&|s| l[s].ft),
                normal_force_old: lane(&|s| l[s].normal_force),
            },
        )
    }

    /// The lasting-contact law of four pairs, lane by lane: the pair geometry, the rates, the
    /// normal and tangential forces of the scalar law's lasting path, and which lanes it holds
    /// for (see the module doc).
    #[inline(always)]
    pub(super) fn law4<W: Four>(&self, t: W::Token, x: Inputs<W>) -> Lanes {
        let Inputs {
            ri,
            rj,
            dx,
            dy,
            dvx,
            dvy,
            omega_i,
            omega_j,
            im,
            damp,
            ft_old,
            normal_force_old,
        } = x;
        let p = &self.first;
        let (zero, one) = (W::splat(t, 0.0), W::splat(t, 1.0));
        let (dt, h) = (W::splat(t, self.dt), W::splat(t, 0.5 * self.dt));
        let radii = ri + rj;
        let dist2 = dx * dx + dy * dy;
        let g = PairGeometry::new(t, dx, dy, dist2, radii);
        let (nx, ny, overlap) = (g.nx, g.ny, g.overlap);
        // vn = dv.n, vt = dv.t - (omega_i ri + omega_j rj), with t = n.perp() = (-ny, nx).
        let vn = dvx * nx + dvy * ny;
        let vt = (dvx * -ny + dvy * nx) - (omega_i * ri + omega_j * rj);
        let base = base_rate(vn, h, im, normal_force_old);
        let kn = W::splat(t, p.kn);
        let (f, lasting) = if self.onset {
            let normal = Normal {
                kn,
                damp,
                im,
                overlap,
                base,
                dt,
                h,
            };
            lasting_normal_force(t, self.model, normal)
        } else {
            // The sampled law (`laws::normal_force` without the onset treatment): a contact
            // is one while it overlaps now.
            let f = kn * overlap + damp * -vn;
            let f = match self.model {
                NormalModel::Clamped => f.gt(zero).select(f, zero),
                NormalModel::Tension => f,
            };
            (f, overlap.gt(zero))
        };
        // The reach test of `PairInput::pair`: the near list may hold pairs out of reach.
        let inside = within_reach(dist2, radii, W::splat(t, self.margin));
        let lasting = lasting & inside & g.dist.gt(zero);
        let tangential = Tangential {
            pushing: pushing(t, f),
            ft_old,
            vt,
            dt,
            frac: None,
        };
        let (ft, _) = tangential_force(t, p, 0.0, tangential);
        // laws::onset_or_separation's first case: apart now, and all step long; without the
        // onset treatment, apart now.
        let apart = if self.onset {
            !inside
                | overlap.le(zero)
                    & base
                        .gt(zero)
                        .select(
                            overlap + h * base,
                            normal_force_old.eq(zero).select(overlap - h * base, one),
                        )
                        .le(zero)
        } else {
            !inside | overlap.le(zero)
        };
        let smaller = ri.lt(rj).select(ri, rj);
        let deep = overlap.gt(W::splat(t, self.max_overlap) * smaller);
        Lanes {
            fx: (nx * f + -ny * ft).lanes(),
            fy: (ny * f + nx * ft).lanes(),
            ti: (-ri * ft).lanes(),
            tj: (-rj * ft).lanes(),
            ft: ft.lanes(),
            normal_force: f.lanes(),
            lasting: lasting.bits(),
            deep: deep.bits(),
            apart: apart.bits(),
        }
    }
}

/// Up to four links as four, the last repeated (a block's last group, short of four, or the
/// sift's); `None` where there is none.
#[inline(always)]
pub(super) fn padded(rest: &[Link]) -> Option<[&Link; 4]> {
    let last = rest.len().checked_sub(1)?;
    Some([
        &rest[0],
        &rest[1.min(last)],
        &rest[2.min(last)],
        &rest[3.min(last)],
    ])
}

/// The first and the second discs' bodies of four links. Written out: an array's `map` is
/// left a call here, outside the AVX2 code.
#[inline(always)]
fn bodies<'a>(v: &View<'a>, l: [&Link; 4]) -> [[&'a Body; 4]; 2] {
    let body = |k: u32| &v.bodies[k as usize];
    [
        [body(l[0].i), body(l[1].i), body(l[2].i), body(l[3].i)],
        [body(l[0].j), body(l[1].j), body(l[2].j), body(l[3].j)],
    ]
}

/// The inputs of four pairs' law, lane `s` for pair `s`: the radii, the relative position
/// and velocity `i - j`, the spins, the sum of the inverse masses and the link's state.
pub(super) struct Inputs<W> {
    pub(super) ri: W,
    pub(super) rj: W,
    pub(super) dx: W,
    pub(super) dy: W,
    pub(super) dvx: W,
    pub(super) dvy: W,
    pub(super) omega_i: W,
    pub(super) omega_j: W,
    pub(super) im: W,
    pub(super) damp: W,
    pub(super) ft_old: W,
    pub(super) normal_force_old: W,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every group's entries, read as `Block::put` writes them: the kept lanes, lowest first,
    /// each flagged where it is not lasting, and as many as the count says.
    #[test]
    fn the_entries_list_the_kept_lanes_in_order_with_their_class() {
        for keep in 0..16u8 {
            for lasting in 0..16u8 {
                let word = ENTRIES[usize::from(keep | lasting << 4)];
                let entries: Vec<u16> = (0..4).map(|s| (word >> (16 * s)) as u16).collect();
                let kept: Vec<u16> = (0..4u16)
                    .filter(|s| keep >> s & 1 != 0)
                    .map(|s| {
                        s | if lasting >> s & 1 != 0 {
                            0
                        } else {
                            NOT_LASTING
                        }
                    })
                    .collect();
                assert_eq!(usize::from(KEPT[usize::from(keep)]), kept.len());
                assert_eq!(
                    &entries[..kept.len()],
                    &kept[..],
                    "keep {keep:04b} lasting {lasting:04b}"
                );
            }
        }
    }
}
