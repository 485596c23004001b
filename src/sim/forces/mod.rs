//! Forces at one instant (the laws applied): every disc-disc pair of the Verlet list, every
//! disc-wall contact, then damping. The body forces were set by the drift.
//!
//! Disc-disc pairs are evaluated on their own, by the kernel the scene needs: four pairs at a
//! time in the common case ([`lanes`], its AVX2 loads and prefetch apart in `lanes_avx2.rs`),
//! the scalar law otherwise ([`pairs`]). On one thread each pair's force is added to its discs
//! as soon as it is known, in the list's order. On more, the list is cut at disc boundaries and
//! each thread adds its part's forces ([`split`]): the same additions in the same order for
//! every disc, so the result to the bit does not depend on the number of threads. The
//! disc-wall contacts are in [`walls`].

mod lanes;
#[cfg(target_arch = "x86_64")]
mod lanes_avx2;
mod pairs;
mod polygons;
pub(crate) mod split;
mod walls;

use crate::sim::detect::contact::PairGeometry;
use crate::sim::detect::neighbours::NearPart;
use crate::sim::error::SimError;
use crate::sim::laws::damping;
use crate::sim::world::World;
use glam::DVec2;
use pairs::PairInput;

pub(crate) use pairs::PairForce;
pub(crate) use polygons::PolygonPart;

/// Below this many pairs the loop stays on one thread.
const PARALLEL_MIN: usize = 1024;

impl World {
    /// Every contact's force at the current positions, with the predicted velocities of the
    /// bodies, for the Verlet list's `margin`; then damping.
    pub(in crate::sim) fn forces(&mut self, margin: f64) -> Result<(), SimError> {
        for f in &mut self.wall_force {
            *f = DVec2::ZERO;
        }
        self.disc_forces(margin)?;
        let mut s = std::mem::take(&mut self.scratch);
        let listed = std::mem::take(&mut self.neighbours.walls);
        let walls = self.wall_forces(&mut s, &listed, margin);
        self.neighbours.walls = listed;
        let walls = match walls {
            Ok(()) if !self.polygons.is_empty() => self.polygon_forces(&s.bodies),
            other => other,
        };
        if walls.is_ok() {
            damping::apply(
                &self.settings.damping,
                &mut s.auto,
                &mut self.discs,
                &s.bodies,
                &mut self.polygons,
                self.settings.dt,
            );
            std::mem::swap(&mut self.wall_contacts, &mut s.wall_contacts);
        }
        self.scratch = s;
        walls
    }

    /// The divergence of disc `i` when its `overlap` is above the run's bound for radius `r`.
    fn too_deep(&self, i: usize, overlap: f64, r: f64) -> Option<SimError> {
        (overlap > self.settings.max_overlap * r).then(|| {
            self.divergence(
                i,
                format!(
                    "overlap {overlap:.4e} m is {:.3} of the radius (bound {})",
                    overlap / r,
                    self.settings.max_overlap
                ),
            )
        })
    }

    /// How many parts the pair loop's list is cut into: one per thread, unless it is short.
    fn parts(&self) -> usize {
        let threads = rayon::current_num_threads();
        if threads == 1 || self.neighbours.links.len() < PARALLEL_MIN {
            1
        } else {
            threads
        }
    }

    /// Every disc-disc pair of the list, their forces added to the discs in the list's order:
    /// on one thread as each is known, on more as [`split`] shares the list.
    fn disc_forces(&mut self, margin: f64) -> Result<(), SimError> {
        let parts = self.parts();
        let mut links = std::mem::take(&mut self.neighbours.links);
        // The sums, taken out while the discs are read.
        let mut force = std::mem::take(&mut self.discs.force);
        let mut torque = std::mem::take(&mut self.discs.torque);
        let mut split = std::mem::take(&mut self.split);
        let mut near = std::mem::take(&mut self.neighbours.near);
        let input = PairInput::new(self, margin);
        let builds = self.neighbours.builds;
        if parts > 1 {
            split.prepare(&links, force.len(), parts, builds);
        }
        let lanes = input.lanes_kernel();
        let sift = (lanes && near.stale(margin, builds, parts))
            .then(|| near.next_cutoff(margin, self.settings.skin, self.neighbours.skin));
        if let Some(cutoff) = sift {
            near.sift(&mut links, cutoff, builds, split.bases(parts));
        }
        near.lists.resize_with(parts, NearPart::default);
        let deep = if parts == 1 {
            // One length for both, so that one bounds check of a disc covers both.
            let n = force.len();
            let (force, torque) = (&mut force[..], &mut torque[..n]);
            input.run(&mut links, &mut near.lists[0], sift, |_, l, o| {
                let (iu, ju) = (l.i as usize, l.j as usize);
                force[iu] += o.f;
                force[ju] -= o.f;
                torque[iu] += o.ti;
                torque[ju] += o.tj;
            })
        } else {
            let lists = &mut near.lists;
            split.run(&input, &mut links, lists, sift, &mut force, &mut torque)
        };
        self.lanes_ran = lanes;
        self.split = split;
        self.discs.force = force;
        self.discs.torque = torque;
        self.neighbours.links = links;
        self.neighbours.near = near;
        match deep.then(|| self.first_too_deep()).flatten() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The divergence of the first pair of the list that overlaps too deeply, if any.
    fn first_too_deep(&self) -> Option<SimError> {
        let d = &self.discs;
        self.neighbours.touching().find_map(|l| {
            let (i, j) = (l.i as usize, l.j as usize);
            let g = PairGeometry::discs(d.pos[i], d.radius[i], d.pos[j], d.radius[j]);
            self.too_deep(i, g.overlap, d.radius[i].min(d.radius[j]))
        })
    }
}
