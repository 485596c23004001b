//! NBS against brute force on many random scenes.

use super::*;
use crate::sim::walls::{Shape, Wall, compile};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn point(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> DVec2 {
    DVec2::new(uniform(rng, lo, hi), uniform(rng, lo, hi))
}

/// A random scene: polydisperse discs (size ratio up to 10), some exactly on cell edges, one
/// far outside the cloud, and walls in each of SAND's four cases plus arcs, planes and
/// polylines. Long for its list of walls, one case after another (data, not logic).
fn scene(seed: u64) -> (Vec<DVec2>, Vec<f64>, Vec<Wall>, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 50 + (rng.next_u64() % 400) as usize;
    let rmin = 0.01;
    let ratio = uniform(&mut rng, 1.0, 10.0);
    let rmax = rmin * ratio;
    let margin = uniform(&mut rng, 0.0, 0.2) * rmin;
    let side = (n as f64).sqrt() * 2.5 * rmax;
    let mut pos = Vec::with_capacity(n);
    let mut radius = Vec::with_capacity(n);
    for k in 0..n {
        radius.push(if k == 0 {
            rmax
        } else {
            uniform(&mut rng, rmin, rmax)
        });
        pos.push(point(&mut rng, 0.0, side));
    }
    // The cloud's lower-left corner is the grid origin: discs on exact multiples of the cell
    // size from it sit on cell edges.
    pos[1] = DVec2::ZERO;
    let cell = 2.0 * rmax + margin;
    for p in pos.iter_mut().take(n.min(30)).skip(2) {
        let (i, j) = (rng.next_u64() % 4, rng.next_u64() % 4);
        *p = DVec2::new(i as f64 * cell, j as f64 * cell);
    }
    // Two discs touching across a cell edge, exactly at reach.
    pos[30] = DVec2::new(cell, 2.0 * cell - 0.5 * rmin);
    pos[31] = DVec2::new(cell, 2.0 * cell + 0.5 * rmin);
    let mut walls = vec![
        // Both ends inside the cloud.
        Wall::fixed(
            Shape::Segment {
                a: point(&mut rng, 0.2 * side, 0.8 * side),
                b: point(&mut rng, 0.2 * side, 0.8 * side),
            },
            0,
        ),
        // One end inside.
        Wall::fixed(
            Shape::Segment {
                a: point(&mut rng, 0.3 * side, 0.7 * side),
                b: point(&mut rng, 2.0 * side, 3.0 * side),
            },
            0,
        ),
        // Both outside, crossing.
        Wall::fixed(
            Shape::Segment {
                a: DVec2::new(-side, uniform(&mut rng, 0.0, side)),
                b: DVec2::new(2.0 * side, uniform(&mut rng, 0.0, side)),
            },
            0,
        ),
        // Both outside, missing.
        Wall::fixed(
            Shape::Segment {
                a: DVec2::new(-side, 3.0 * side),
                b: DVec2::new(3.0 * side, 3.5 * side),
            },
            0,
        ),
        Wall::fixed(
            Shape::Arc {
                center: point(&mut rng, 0.0, side),
                radius: uniform(&mut rng, 0.1, 0.8) * side,
                start: uniform(&mut rng, -3.0, 3.0),
                sweep: uniform(&mut rng, 0.5, 6.2),
            },
            0,
        ),
        Wall::fixed(
            Shape::Plane {
                point: DVec2::new(0.0, uniform(&mut rng, 0.0, 0.3) * side),
                normal: DVec2::new(uniform(&mut rng, -0.3, 0.3), 1.0).normalize(),
            },
            0,
        ),
        Wall::fixed(
            Shape::Polyline {
                points: (0..8)
                    .map(|_| point(&mut rng, -0.2 * side, 1.2 * side))
                    .collect(),
                closed: seed.is_multiple_of(2),
            },
            0,
        ),
    ];
    // A wall along a cell edge, exactly.
    walls.push(Wall::fixed(
        Shape::Segment {
            a: DVec2::new(-side, 3.0 * cell),
            b: DVec2::new(2.0 * side, 3.0 * cell),
        },
        0,
    ));
    // One disc thrown far outside the cloud stretches the window.
    if seed.is_multiple_of(3) {
        pos[n - 1] = DVec2::new(1e3 * side, -1e3 * side);
    }
    (pos, radius, walls, margin)
}

#[test]
fn nbs_equals_brute_force_on_random_scenes() {
    let mut nbs = Nbs::new();
    let (mut a, mut b) = (Candidates::default(), Candidates::default());
    let mut total = (0, 0);
    for seed in 0..300 {
        let (pos, radius, walls, margin) = scene(seed);
        let (prims, _) = compile(&walls);
        let active = vec![true; prims.len()];
        let input = DetectInput {
            pos: &pos,
            radius: &radius,
            prims: &prims,
            active: &active,
            margin,
        };
        nbs.detect(&input, &mut a);
        brute_force(&input, &mut b);
        a.sort();
        b.sort();
        assert_eq!(a.discs, b.discs, "disc pairs differ, seed {seed}");
        assert_eq!(a.walls, b.walls, "wall pairs differ, seed {seed}");
        total.0 += a.discs.len();
        total.1 += a.walls.len();
    }
    // The scenes must actually produce contacts, or the comparison proves nothing.
    assert!(total.0 > 3000 && total.1 > 1000, "too few pairs: {total:?}");
}

#[test]
fn inactive_walls_are_ignored() {
    let (pos, radius, walls, margin) = scene(1);
    let (prims, _) = compile(&walls);
    let active = vec![false; prims.len()];
    let input = DetectInput {
        pos: &pos,
        radius: &radius,
        prims: &prims,
        active: &active,
        margin,
    };
    let mut out = Candidates::default();
    Nbs::new().detect(&input, &mut out);
    assert!(out.walls.is_empty());
}
