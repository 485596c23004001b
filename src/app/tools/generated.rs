//! Particles made by generator entries (`generators`, `polygon_generators`, `voronoi_fills`)
//! made single: each written one by one in `discs` or `polygons`, so that the select tool can
//! pick, move, turn, edit and delete it like a particle placed by hand.
//!
//! The world's order is kept, and so is every index (a tracking probe's, a saved contact's):
//! a world lists the discs written first, then each disc generator's in order, and the polygons
//! written first, then each polygon generator's, then each Voronoi fill's. So all the
//! generators of a kind are made single at once, appended after the particles written in that
//! order. A disc is written with its density, a polygon by its body-frame outline, centroid,
//! rounding and density (as a saved state writes them), so the world built from the result
//! holds the same particles to the bit.

use crate::scene::build::{discs, material_indices};
use crate::scene::polygons::{PolygonSpec, spec_of};
use crate::scene::validate::validate;
use crate::scene::{DiscSpec, Scene, SceneError};

/// What a generator entry made: the count of discs and of polygons written one by one by
/// [`single`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Made {
    /// Discs of `generators`.
    pub discs: usize,
    /// Polygons of `polygon_generators` and `voronoi_fills`.
    pub polygons: usize,
}

/// True when `scene` has generator entries of discs (`discs`) or of polygons.
pub fn has_generators(scene: &Scene, discs: bool) -> bool {
    if discs {
        !scene.generators.is_empty()
    } else {
        !scene.polygon_generators.is_empty() || !scene.voronoi_fills.is_empty()
    }
}

/// `scene` with the generator entries of discs (`discs` true) or of polygons made single, and
/// how many particles they made; the scene's own refusal if it does not validate (a generator
/// that cannot make its particles is not expanded).
pub fn single(scene: &Scene, discs_too: bool) -> Result<(Scene, Made), SceneError> {
    validate(scene)?;
    let index = material_indices(scene);
    let names: Vec<&String> = scene.materials.keys().collect();
    let mut out = scene.clone();
    let mut made = Made::default();
    if discs_too {
        let d = discs(scene, &index);
        let listed = scene.discs.len();
        out.discs.extend((listed..d.len()).map(|i| DiscSpec {
            density: Some(d.density[i]),
            vel: d.vel[i],
            layer: d.layer[i],
            ..DiscSpec::new(d.pos[i], d.radius[i], names[d.material[i] as usize])
        }));
        out.generators.clear();
        made.discs = d.len() - listed;
    } else {
        let (p, _) = crate::scene::polygons::polygons(scene, &index)?;
        let listed = scene.polygons.len();
        // Before a run a polygon's force and torque are not the scene's to give.
        out.polygons.extend((listed..p.len()).map(|i| PolygonSpec {
            force: None,
            torque: None,
            ..spec_of(&p, i, &names)
        }));
        out.polygon_generators.clear();
        out.voronoi_fills.clear();
        made.polygons = p.len() - listed;
    }
    Ok((out, made))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"{
      "version": 1,
      "gravity": [0, -9.81],
      "materials": {"rock": {"density": 2650, "kn": 1e6, "kt": 5e5, "friction": 0.5,
                             "restitution": 0.5}},
      "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "rock"}],
      "discs": [{"pos": [0.5, 0.5], "radius": 0.01, "material": "rock"}],
      "generators": [{"kind": "dense", "n": 4, "m": 2, "origin": [0.3, 0.1],
                      "radius": [0.004, 0.005], "density": [2000, 3000], "material": "rock",
                      "seed": 2}],
      "polygons": [{"vertices": [[0, 0.2], [0.01, 0.2], [0.01, 0.21]], "material": "rock"}],
      "polygon_generators": [{"kind": "dense", "n": 5, "m": 2, "origin": [0.01, 0.01],
                              "size": [0.007, 0.009], "sides": [4, 7], "elongation": [1, 1.5],
                              "density": [2400, 2800], "material": "rock", "seed": 3,
                              "layer": 2}],
      "voronoi_fills": [{"rect": [[0.1, 0.0], [0.2, 0.05]], "cells": 12, "gap": 0.001,
                         "relax": 1, "seed": 5, "material": "rock"}]
    }"#;

    /// Made single, each kind gives a world with the same particles to the bit, in the same
    /// order, with no generator of that kind left.
    #[test]
    fn single_particles_build_the_same_world() {
        let scene = Scene::from_json(SCENE).unwrap();
        let before = crate::scene::build(&scene).unwrap();
        let (d, made_d) = single(&scene, true).unwrap();
        assert_eq!(made_d.discs, 8);
        assert!(d.generators.is_empty() && !d.polygon_generators.is_empty());
        let (both, made_p) = single(&d, false).unwrap();
        assert_eq!(made_p.polygons, before.polygons().len() - 1);
        assert!(both.polygon_generators.is_empty() && both.voronoi_fills.is_empty());
        assert_eq!(both.discs.len(), 9);
        assert_eq!(both.polygons.len(), before.polygons().len());
        let after = crate::scene::build(&both).unwrap();
        let (a, b) = (before.discs(), after.discs());
        assert_eq!((&a.pos, &a.radius, &a.mass), (&b.pos, &b.radius, &b.mass));
        let (a, b) = (before.polygons(), after.polygons());
        assert_eq!((&a.pos, &a.angle, &a.mass), (&b.pos, &b.angle, &b.mass));
        assert_eq!((&a.inertia, &a.layer), (&b.inertia, &b.layer));
        for i in 0..a.len() {
            assert_eq!(a.core(i).vertices(), b.core(i).vertices(), "polygon {i}");
            assert_eq!(a.rounding(i), b.rounding(i));
        }
    }

    /// A scene that does not validate is refused, not expanded.
    #[test]
    fn a_bad_generator_is_refused() {
        let mut scene = Scene::from_json(SCENE).unwrap();
        scene.polygon_generators[0].sides = [2, 4];
        assert!(single(&scene, false).is_err());
    }
}
