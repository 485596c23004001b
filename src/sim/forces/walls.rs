//! The disc-wall contacts of the Verlet list: each disc's hits on the wall primitives, the
//! polyline joint rule ([`crate::sim::walls::polyline`]), the history of each contact (handed
//! over along a polyline), and the law.

use crate::sim::detect::contact::{Contact, applied, wall_within_reach};
use crate::sim::detect::neighbours::merged;
use crate::sim::error::SimError;
use crate::sim::laws::{LawInput, law};
use crate::sim::walls::polyline::{WallHit, keeps};
use crate::sim::world::{Scratch, World};

/// The contact `(i, j)` of the last step, if it existed (`contacts` sorted by pair, pairs
/// asked for in increasing order).
fn history(contacts: &[Contact], cursor: &mut usize, i: u32, j: u32) -> Option<Contact> {
    merged(contacts, cursor, (i, j), |c| (c.i, c.j)).copied()
}

impl World {
    /// Tangential history for a new wall contact of disc `i` on primitive `p`: the contact it
    /// continues, if it just moved over from a neighbouring segment of the same polyline
    /// (rolling along a linearised curve must not lose its friction at each joint).
    fn handed_over(&self, i: u32, p: u32, hits: &[WallHit]) -> Option<Contact> {
        let prim = &self.walls.prims()[p as usize];
        let start = self.wall_contacts.partition_point(|c| c.i < i);
        self.wall_contacts[start..]
            .iter()
            .take_while(|c| c.i == i)
            .find(|c| {
                (prim.prev == Some(c.j) || prim.next == Some(c.j))
                    && !hits
                        .iter()
                        .any(|h| h.prim == c.j && keeps(self.walls.prims(), hits, h))
            })
            .copied()
    }

    /// Every disc-wall contact among the Verlet list's candidate pairs `listed` (sorted by
    /// disc), within the step's `margin`: each disc's hits, the polyline joint rule, then the
    /// law; each force added to its disc and, opposite, to its wall's load.
    pub(super) fn wall_forces(
        &mut self,
        s: &mut Scratch,
        listed: &[[u32; 2]],
        margin: f64,
    ) -> Result<(), SimError> {
        s.wall_contacts.clear();
        // The cursor into the last evaluation's contacts, which come in the same order.
        let mut old = 0usize;
        let mut k = 0usize;
        while k < listed.len() {
            let i = listed[k][0];
            k = self.hits(s, listed, k, margin);
            if self.discs.inv_mass[i as usize] == 0.0 {
                continue;
            }
            for h in 0..s.hits.len() {
                self.wall_contact(s, i, h, &mut old)?;
            }
        }
        Ok(())
    }

    /// The hits of the disc of `listed[k]` on the primitives listed with it that are within
    /// `margin`, into `s.hits`; returns the index past its candidates.
    fn hits(&self, s: &mut Scratch, listed: &[[u32; 2]], mut k: usize, margin: f64) -> usize {
        let i = listed[k][0];
        let (x, r) = (self.discs.pos[i as usize], self.discs.radius[i as usize]);
        s.hits.clear();
        while k < listed.len() && listed[k][0] == i {
            let p = listed[k][1];
            let foot = self.walls.prims()[p as usize].shape.foot(x);
            if wall_within_reach(foot.distance, r, margin) {
                s.hits.push(WallHit { prim: p, foot });
            }
            k += 1;
        }
        k
    }

    /// The contact of disc `i` with hit `h` of `s.hits`, if the joint rule keeps it and the
    /// law finds it touching: its force applied, its record pushed to `s.wall_contacts`.
    fn wall_contact(
        &mut self,
        s: &mut Scratch,
        i: u32,
        h: usize,
        old: &mut usize,
    ) -> Result<(), SimError> {
        // Read in place, field by field: the hit was written just before, and a copy of the
        // whole would load it across those narrower stores (a store-forwarding stall).
        let hit = &s.hits[h];
        if !keeps(self.walls.prims(), &s.hits, hit) {
            return Ok(());
        }
        let (iu, p) = (i as usize, hit.prim);
        let pu = p as usize;
        let r = self.discs.radius[iu];
        let overlap = r - hit.foot.distance;
        let n = hit.foot.normal;
        let t = n.perp();
        let v_wall = self.walls.velocity_at(pu, hit.foot.point, self.time);
        let b = s.bodies[iu];
        let dv = b.vel - v_wall;
        let prev =
            history(&self.wall_contacts, old, i, p).or_else(|| self.handed_over(i, p, &s.hits));
        let params = self.wall_params(iu, pu);
        // A constant of the pair, carried by its history (the builder sets it in a saved
        // state's).
        let damp = prev.map_or_else(|| params.dashpot(self.discs.mass[iu]), |c| c.damp);
        let out = law(&LawInput {
            params,
            model: self.settings.model,
            overlap,
            vn: dv.dot(n),
            vt: dv.dot(t) - b.omega * r,
            omega_rel: b.omega,
            r_eff: r,
            damp,
            dt: self.settings.dt,
            ft: prev.map_or(0.0, |c| c.ft),
            mr: prev.map_or(0.0, |c| c.mr),
            onset: self.settings.onset,
            inv_mass: self.discs.inv_mass[iu],
            normal_force_old: prev.map_or(0.0, |c| c.normal_force),
            beta: self.settings.damping.contact_stiffness(),
        });
        if out.frac == 0.0 {
            return Ok(());
        }
        if let Some(e) = self.too_deep(iu, overlap, r) {
            return Err(e);
        }
        let f = applied(n, out.normal_force, out.ft_total);
        self.discs.force[iu] += f;
        self.discs.torque[iu] += -r * out.ft_total + out.mr;
        self.wall_force[self.walls.prims()[pu].wall as usize] -= f;
        s.wall_contacts.push(Contact {
            i,
            j: p,
            ft: out.ft,
            ft_total: out.ft_total,
            mr: out.mr,
            normal_force: out.normal_force,
            normal: n,
            point: hit.foot.point,
            overlap,
            damp,
        });
        Ok(())
    }
}
