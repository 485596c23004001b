//! A run's state as a scene: what `--final` and the GUI's save write, and what reopens and
//! continues exactly.

use super::{ContactSpec, DiscSpec, Scene, StateSpec, WallContactSpec};

/// The scene `original` with the discs, time and contact history of `world` (which was built
/// from it). Generators are expanded into discs, so the state reopens without them.
pub fn capture(original: &Scene, world: &crate::sim::World) -> Scene {
    let d = world.discs();
    let names: Vec<&String> = original.materials.keys().collect();
    let discs = (0..d.len())
        .map(|i| DiscSpec {
            pos: d.pos[i],
            radius: d.radius[i],
            material: names[d.material[i] as usize].clone(),
            density: Some(d.density[i]),
            vel: d.vel[i],
            omega: d.omega[i],
            angle: d.angle[i],
            fixed: d.is_fixed(i),
            layer: d.layer[i],
            force: Some(d.force[i]),
            torque: Some(d.torque[i]),
        })
        .collect();
    let contacts = world
        .disc_contacts()
        .iter()
        .map(|c| ContactSpec {
            i: c.i as usize,
            j: c.j as usize,
            ft: c.ft,
            mr: c.mr,
            damp: c.damp,
            normal_force: c.normal_force,
        })
        .collect();
    let wall_contacts = world
        .wall_contacts()
        .iter()
        .map(|c| {
            let wall = world.prims()[c.j as usize].wall as usize;
            WallContactSpec {
                disc: c.i as usize,
                wall,
                segment: c.j as usize - world.wall_prims()[wall].start,
                ft: c.ft,
                ft_total: (c.ft_total != c.ft).then_some(c.ft_total),
                mr: c.mr,
                damp: c.damp,
                normal_force: c.normal_force,
            }
        })
        .collect();
    let (polygons, polygon_contacts) = super::polygons::capture(original, world);
    Scene {
        discs,
        generators: Vec::new(),
        polygons,
        polygon_generators: Vec::new(),
        voronoi_fills: Vec::new(),
        state: Some(StateSpec {
            time: world.time(),
            step: world.steps(),
            contacts,
            wall_contacts,
            polygon_contacts,
        }),
        ..original.clone()
    }
}
