//! Pair forces on several threads, to the bits of one thread.
//!
//! One thread adds each pair's force to its two discs in the order of the list (sorted by
//! `(i, j)`), so a disc `d` receives first the pairs where it is the second disc, from lower
//! discs `i < d`, then those where it is the first. The list is cut into parts at disc
//! boundaries, with about as many links each; part `t` owns the discs `[disc[t], disc[t+1])`
//! and the links whose first disc it owns. A disc of part `t` gets forces from other parts only
//! through links of lower parts (`i` below `disc[t]`), which come before all of its own in the
//! list: the part's shared discs (a row of discs or so in a packing sorted in space; the
//! discs along a seam where blocks of discs were laid side by side).
//!
//! Each part evaluates its links on its own thread and adds every force to its own discs
//! that are not shared at once, in the list's order; the forces for its shared discs and for
//! the discs of higher parts are held. Then, on one thread, each part's shared discs take the
//! held forces from lower parts and then its own, both in the list's order. Every disc thus
//! sums the one-thread loop's terms in its order: the bits do not depend on the number of
//! threads.

use super::{PairForce, PairInput};
use crate::sim::detect::neighbours::{Link, NearPart};
use glam::DVec2;

/// What a cut of the list is of: the list build, over that many discs, into that many parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct CutKey {
    builds: u64,
    discs: usize,
    parts: usize,
}

/// How the list is cut for the threads, and the forces held for the shared discs.
#[derive(Clone, Debug, Default)]
pub(crate) struct Split {
    /// Part `t` owns the discs `disc[t]..disc[t + 1]`.
    disc: Vec<usize>,
    /// and the links `link[t]..link[t + 1]`.
    link: Vec<usize>,
    /// Per disc: true where a lower part's link reaches it (its forces are held).
    shared: Vec<bool>,
    /// What the cut is of.
    of: Option<CutKey>,
    /// Per part, the forces held: the link (index in the list) and its force.
    held: Vec<Vec<(usize, PairForce)>>,
}

impl Split {
    /// Cuts the list `links` (of list build `builds`, over `n` discs) into `parts`, unless it
    /// is already.
    pub(super) fn prepare(&mut self, links: &[Link], n: usize, parts: usize, builds: u64) {
        let key = CutKey {
            builds,
            discs: n,
            parts,
        };
        if self.of == Some(key) {
            return;
        }
        let total = links.len();
        self.disc = vec![0; parts + 1];
        self.link = vec![0; parts + 1];
        for t in 1..parts {
            // The first link of the disc at the t-th share of the links.
            let at = (t * total / parts).max(self.link[t - 1]);
            let d = links.get(at).map_or(n, |l| l.i as usize);
            self.disc[t] = d.max(self.disc[t - 1]);
            self.link[t] = links.partition_point(|l| (l.i as usize) < self.disc[t]);
        }
        self.disc[parts] = n;
        self.link[parts] = total;
        self.shared = vec![false; n];
        for t in 0..parts {
            for l in &links[self.link[t]..self.link[t + 1]] {
                let j = l.j as usize;
                if j >= self.disc[t + 1] {
                    self.shared[j] = true;
                }
            }
        }
        self.held = vec![Vec::new(); parts];
        self.of = Some(key);
    }

    /// The index in the list of each part's first link, for `parts` parts (one: the list
    /// whole; more: as [`Self::prepare`] cut it).
    pub(super) fn bases(&self, parts: usize) -> &[usize] {
        if parts > 1 { &self.link[..parts] } else { &[0] }
    }

    /// Evaluates the pairs of `links` and adds their forces to `force` and `torque` (see the
    /// module doc); returns whether some pair overlaps too deeply. `near` and `sift` are
    /// [`PairInput::run`]'s, one near list per part.
    pub(super) fn run(
        &mut self,
        input: &PairInput,
        links: &mut [Link],
        near: &mut [NearPart],
        sift: Option<f64>,
        force: &mut [DVec2],
        torque: &mut [f64],
    ) -> bool {
        let parts = self.disc.len() - 1;
        // Each part's links, discs and held forces, taken apart for its thread.
        let mut work = Vec::with_capacity(parts);
        let (mut links_rest, mut force_rest, mut torque_rest) =
            (&mut *links, &mut *force, &mut *torque);
        for ((t, held), near) in self.held.iter_mut().enumerate().zip(near) {
            let (l, rest) = links_rest.split_at_mut(self.link[t + 1] - self.link[t]);
            links_rest = rest;
            let width = self.disc[t + 1] - self.disc[t];
            let (f, rest) = force_rest.split_at_mut(width);
            force_rest = rest;
            let (q, rest) = torque_rest.split_at_mut(width);
            torque_rest = rest;
            held.clear();
            work.push((t, l, near, f, q, held));
        }
        let (disc, link, shared) = (&self.disc, &self.link, &self.shared);
        // Part `t` on thread `t` of a hot stretch, as the drift's chunk `t`.
        let deep = crate::sim::step::parts(work, |_, (t, links, near, force, torque, held)| {
            let (d0, d1, k0) = (disc[t], disc[t + 1], link[t]);
            // The closure inlined into the pair loop (compiled for AVX2 where it is),
            // which would not take one this size of its own accord.
            input.run(
                links,
                near,
                sift,
                #[inline(always)]
                |k, l, o| {
                    let (iu, ju) = (l.i as usize, l.j as usize);
                    let mut hold = shared[iu];
                    if !hold {
                        force[iu - d0] += o.f;
                        torque[iu - d0] += o.ti;
                    }
                    if ju >= d1 || shared[ju] {
                        hold = true;
                    } else {
                        force[ju - d0] -= o.f;
                        torque[ju - d0] += o.tj;
                    }
                    if hold {
                        held.push((k0 + k, *o));
                    }
                },
            )
        })
        .into_iter()
        .any(|deep| deep);
        self.settle(links, force, torque);
        deep
    }

    /// The held forces into the shared discs: for each part, those of lower parts' links,
    /// then its own, in the list's order.
    fn settle(&self, links: &[Link], force: &mut [DVec2], torque: &mut [f64]) {
        let parts = self.disc.len() - 1;
        for t in 0..parts {
            let (d0, d1) = (self.disc[t], self.disc[t + 1]);
            // Own discs that lower parts reach.
            let mine = |d: usize| d < d1 && self.shared[d];
            for held in &self.held[..t] {
                for (k, o) in held {
                    let ju = links[*k].j as usize;
                    if (d0..d1).contains(&ju) {
                        force[ju] -= o.f;
                        torque[ju] += o.tj;
                    }
                }
            }
            for (k, o) in &self.held[t] {
                let (iu, ju) = (links[*k].i as usize, links[*k].j as usize);
                if mine(iu) {
                    force[iu] += o.f;
                    torque[iu] += o.ti;
                }
                if mine(ju) {
                    force[ju] -= o.f;
                    torque[ju] += o.tj;
                }
            }
        }
    }
}
