//! The hierarchical grid against brute force, and its cost against NBS.

use super::super::{Nbs, brute_force};
use super::*;
use crate::sim::walls::{Primitive, Shape, Wall, compile};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use std::time::Instant;

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn point(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> DVec2 {
    DVec2::new(uniform(rng, lo, hi), uniform(rng, lo, hi))
}

/// Walls of every kind around a cloud `[0, side]^2`: segments in SAND's four cases, one along
/// `y = edge`, one far longer than the cloud, arcs large, huge and small (whose pieces' chords
/// stray far from them), a plane and a polyline.
fn walls(rng: &mut ChaCha8Rng, side: f64, edge: f64, closed: bool) -> Vec<Wall> {
    let seg = |a, b| Wall::fixed(Shape::Segment { a, b }, 0);
    let small = |rng: &mut ChaCha8Rng| {
        Wall::fixed(
            Shape::Arc {
                center: point(rng, 0.0, side),
                radius: uniform(rng, 0.003, 0.05) * side,
                start: uniform(rng, -3.0, 3.0),
                sweep: uniform(rng, 1.0, 6.2),
            },
            0,
        )
    };
    let small = [small(rng), small(rng), small(rng), small(rng)];
    small
        .into_iter()
        .chain([
            seg(
                point(rng, 0.2 * side, 0.8 * side),
                point(rng, 0.2 * side, 0.8 * side),
            ),
            seg(
                point(rng, 0.3 * side, 0.7 * side),
                point(rng, 2.0 * side, 3.0 * side),
            ),
            seg(
                DVec2::new(-side, uniform(rng, 0.0, side)),
                DVec2::new(2.0 * side, uniform(rng, 0.0, side)),
            ),
            seg(
                DVec2::new(-side, 3.0 * side),
                DVec2::new(3.0 * side, 3.5 * side),
            ),
            seg(DVec2::new(-side, edge), DVec2::new(2.0 * side, edge)),
            seg(
                DVec2::new(uniform(rng, 0.0, side), -1e3 * side),
                DVec2::new(uniform(rng, 0.0, side), 1e3 * side),
            ),
            Wall::fixed(
                Shape::Arc {
                    center: point(rng, 0.0, side),
                    radius: uniform(rng, 0.1, 0.8) * side,
                    start: uniform(rng, -3.0, 3.0),
                    sweep: uniform(rng, 0.5, 6.2),
                },
                0,
            ),
            Wall::fixed(
                Shape::Arc {
                    center: DVec2::new(0.5 * side, -1e2 * side),
                    radius: 1e2 * side + uniform(rng, 0.2, 0.8) * side,
                    start: 0.5,
                    sweep: 2.0,
                },
                0,
            ),
            Wall::fixed(
                Shape::Plane {
                    point: DVec2::new(0.0, uniform(rng, 0.0, 0.3) * side),
                    normal: DVec2::new(uniform(rng, -0.3, 0.3), 1.0).normalize(),
                },
                0,
            ),
            Wall::fixed(
                Shape::Polyline {
                    points: (0..8)
                        .map(|_| point(rng, -0.2 * side, 1.2 * side))
                        .collect(),
                    closed,
                },
                0,
            ),
        ])
        .collect()
}

/// A random cloud: `n` discs of radius ratio `ratio` (uniform or log-uniform radii), a few
/// exactly on multiples of the coarsest cell, two exactly at reach, and optionally one thrown
/// far away.
fn cloud(rng: &mut ChaCha8Rng, n: usize, ratio: f64, margin: f64, far: bool) -> Scene {
    let (rmin, rmax) = (0.01, 0.01 * ratio);
    let log = rng.next_u64().is_multiple_of(2);
    let side = (n as f64).sqrt() * uniform(rng, 1.5, 3.0) * rmax;
    let mut pos: Vec<DVec2> = (0..n).map(|_| point(rng, 0.0, side)).collect();
    let mut radius: Vec<f64> = (0..n)
        .map(|_| {
            if log {
                rmin * ratio.powf(uniform(rng, 0.0, 1.0))
            } else {
                uniform(rng, rmin, rmax)
            }
        })
        .collect();
    radius[0] = rmax;
    radius[n - 1] = rmin;
    pos[1] = DVec2::ZERO;
    let cell = 2.0 * rmax + margin;
    for p in pos.iter_mut().take(30).skip(2) {
        let (i, j) = (rng.next_u64() % 4, rng.next_u64() % 4);
        *p = DVec2::new(i as f64 * cell, j as f64 * cell);
    }
    let reach = radius[30] + radius[31] + margin;
    pos[30] = DVec2::new(cell, 2.0 * cell - 0.5 * reach);
    pos[31] = DVec2::new(cell, 2.0 * cell + 0.5 * reach);
    if far {
        pos[n - 2] = DVec2::new(1e3 * side, -1e3 * side);
    }
    let walls = walls(rng, side, 3.0 * cell, n.is_multiple_of(2));
    Scene::new(pos, radius, &walls, margin)
}

struct Scene {
    pos: Vec<DVec2>,
    radius: Vec<f64>,
    prims: Vec<Primitive>,
    active: Vec<bool>,
    margin: f64,
}

impl Scene {
    fn new(pos: Vec<DVec2>, radius: Vec<f64>, walls: &[Wall], margin: f64) -> Self {
        let (prims, _) = compile(walls);
        let active = vec![true; prims.len()];
        Self {
            pos,
            radius,
            prims,
            active,
            margin,
        }
    }

    fn input(&self) -> DetectInput<'_> {
        DetectInput {
            pos: &self.pos,
            radius: &self.radius,
            prims: &self.prims,
            active: &self.active,
            margin: self.margin,
        }
    }
}

/// Asserts that `grid` finds exactly brute force's candidates, sorted and without duplicates
/// (brute force lists them in ascending order), and returns how many there are.
fn check(grid: &mut HGrid, scene: &Scene, what: &str) -> (usize, usize) {
    let (mut a, mut b) = (Candidates::default(), Candidates::default());
    grid.detect(&scene.input(), &mut a);
    brute_force(&scene.input(), &mut b);
    for (x, y, kind) in [(&a.discs, &b.discs, "disc"), (&a.walls, &b.walls, "wall")] {
        if x != y {
            let missing: Vec<_> = y.iter().filter(|p| !x.contains(p)).take(10).collect();
            let extra: Vec<_> = x.iter().filter(|p| !y.contains(p)).take(10).collect();
            let sorted = x.windows(2).all(|w| w[0] < w[1]);
            panic!(
                "{kind} pairs differ, {what}: missing {missing:?}, extra {extra:?}, sorted {sorted}"
            );
        }
    }
    (a.discs.len(), a.walls.len())
}

#[test]
fn hgrid_equals_brute_force_on_random_scenes() {
    let mut grid = HGrid::new();
    for ratio in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0] {
        let (mut total, mut most, mut hashed) = ((0, 0), 0, 0);
        for seed in 0..40u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed * 1000 + ratio as u64);
            let n = 40 + (rng.next_u64() % 500) as usize;
            let margin = if seed % 2 == 0 {
                0.0
            } else {
                uniform(&mut rng, 0.0, 0.3) * 0.01
            };
            let mut scene = cloud(&mut rng, n, ratio, margin, seed % 3 == 0);
            if seed % 4 == 1 {
                for a in &mut scene.active {
                    *a = rng.next_u64().is_multiple_of(2);
                }
            }
            // The plan's own choice, one level per bin, or a single level.
            grid.cross_cost = [None, Some(0.0), Some(f64::INFINITY)][seed as usize % 3];
            let found = check(&mut grid, &scene, &format!("ratio {ratio}, seed {seed}"));
            total = (total.0 + found.0, total.1 + found.1);
            most = most.max(grid.levels.len());
            hashed += grid.levels.iter().filter(|l| !l.dense()).count();
        }
        // The scenes must produce contacts, or the comparison proves nothing; and wide ones
        // must be split in levels, some of them hashed.
        eprintln!("ratio {ratio}: pairs {total:?}, up to {most} levels, {hashed} hashed");
        assert!(total.0 > 4000 && total.1 > 1000, "ratio {ratio}: {total:?}");
        assert!(
            ratio < 2.0 || most >= 4,
            "ratio {ratio}: up to {most} levels"
        );
        assert!(hashed > 0, "ratio {ratio}: no hashed level");
    }
}

/// Discs snapped exactly onto the cell edges of every level, fine discs onto coarse edges too,
/// and pairs straddling those edges exactly at reach; sparse (hashed) and dense levels.
#[test]
fn discs_on_cell_edges() {
    let mut grid = HGrid::new();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (n, side, margin, cost) in [
        (3000, 2.0, 0.0, None),
        (3000, 2.0, 0.004, Some(0.0)),
        (300, 6.0, 0.002, None),
        (300, 6.0, 0.0, Some(0.0)),
    ] {
        grid.cross_cost = cost;
        let (big, classes) = (0.05, 5);
        let class_radius = |c: i32, f: f64| big * f / 2f64.powi(c);
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        // Every class has discs at both corners, so that every level's window is the square.
        for c in 0..classes {
            for p in [DVec2::ZERO, DVec2::splat(side)] {
                pos.push(p);
                radius.push(if c == 0 { big } else { class_radius(c, 0.9) });
            }
        }
        while pos.len() < n {
            pos.push(point(&mut rng, 0.0, side));
            // Finer classes more numerous (half the discs in the finest), as in a packing.
            let c = classes - 1 - (rng.next_u64().trailing_zeros() as i32).min(classes - 1);
            radius.push(class_radius(c, 0.9));
        }
        let walls = walls(&mut rng, side, 0.0, true);
        let mut scene = Scene::new(pos, radius, &walls, margin);
        grid.detect(&scene.input(), &mut Candidates::default());
        let levels = grid.levels.clone();
        for i in 2 * classes as usize + 1..n {
            // A level as coarse as the disc's or coarser, and an edge of its grid.
            let own = levels
                .iter()
                .rposition(|l| l.first <= grid.key[i] as usize)
                .unwrap();
            let lv = &levels[(rng.next_u64() % (own as u64 + 1)) as usize];
            let edges = (side / lv.cell).floor() as u64 + 1;
            let k = DVec2::new(
                (rng.next_u64() % edges) as f64,
                (rng.next_u64() % edges) as f64,
            );
            let edge = lv.lo + k * lv.cell;
            scene.pos[i] = match rng.next_u64() % 4 {
                0 => edge,
                1 => DVec2::new(edge.x, scene.pos[i].y),
                2 => DVec2::new(scene.pos[i].x, edge.y),
                // Straddling the edge with the previous disc, at reach.
                _ => {
                    let reach = scene.radius[i] + scene.radius[i - 1] + margin;
                    let half = DVec2::new(0.5 * reach * [1.0, 1.0 - 1e-12][i % 2], 0.0);
                    scene.pos[i - 1] = edge - half;
                    edge + half
                }
            };
            scene.pos[i] = scene.pos[i].clamp(DVec2::ZERO, DVec2::splat(side));
            scene.pos[i - 1] = scene.pos[i - 1].clamp(DVec2::ZERO, DVec2::splat(side));
        }
        let found = check(&mut grid, &scene, &format!("edges, n {n}"));
        assert!(found.0 > n / 5 && found.1 > 20, "n {n}: {found:?}");
        // The snapping kept every level's grid where it was.
        for (a, b) in grid.levels.iter().zip(&levels) {
            assert_eq!((a.lo, a.cell, a.nx), (b.lo, b.cell, b.nx));
        }
        let dense = levels.iter().filter(|l| l.dense()).count();
        eprintln!(
            "n {n}: {} levels, {dense} dense, found {found:?}",
            levels.len()
        );
        assert!(levels.len() >= 2, "one level only");
        // Dense packings give dense levels, sparse ones hashed levels.
        assert!(if n > 1000 {
            dense > 0
        } else {
            dense < levels.len()
        });
    }
}

/// A cluster with one disc thrown far away: the grid stays linear in memory (hashed levels),
/// and still exact.
#[test]
fn a_disc_thrown_far_away() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut scene = cloud(&mut rng, 4000, 5.0, 0.001, true);
    scene.pos[0] = DVec2::new(-1e12, 1e15);
    let mut grid = HGrid::new();
    check(&mut grid, &scene, "far");
    let levels = grid.levels.len();
    assert!(grid.levels.iter().any(|l| !l.dense()));
    assert!(grid.start.len() <= 4 * 4000 + 64 * levels + 1);
}

/// Few discs strung along two long polylines of short sides: a hashed level far more rows
/// high than it has buckets, whose cells a bucket apart share it, so that only the check of
/// each disc's cell keeps a wall from finding a disc twice.
#[test]
fn sparse_discs_along_walls() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut grid = HGrid::new();
    let height = 3000.0;
    let line = |x: f64| {
        Wall::fixed(
            Shape::Polyline {
                points: (0..=150).map(|k| DVec2::new(x, k as f64 * 20.0)).collect(),
                closed: false,
            },
            0,
        )
    };
    for n in [20, 50, 200] {
        let pos = (0..n)
            .map(|_| DVec2::new(uniform(&mut rng, -1.5, 1.5), uniform(&mut rng, 0.0, height)))
            .collect();
        let radius = (0..n).map(|_| uniform(&mut rng, 0.5, 1.0)).collect();
        let scene = Scene::new(pos, radius, &[line(0.0), line(1.0)], 0.1);
        let found = check(&mut grid, &scene, &format!("column of {n}"));
        assert!(grid.levels.iter().all(|l| !l.dense()));
        assert!(found.1 > n / 2, "{found:?}");
    }
}

/// Small arcs, nearly full circles, each one piece whose chord is a point: only their grown
/// sagitta reaches the far side.
#[test]
fn small_arcs() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut grid = HGrid::new();
    let side = 60.0;
    let pos = (0..2000).map(|_| point(&mut rng, 0.0, side)).collect();
    let radius = vec![1.0; 2000];
    let walls: Vec<Wall> = (0..100)
        .map(|_| {
            let shape = Shape::Arc {
                center: point(&mut rng, 0.0, side),
                radius: uniform(&mut rng, 0.2, 0.35),
                start: uniform(&mut rng, -3.0, 3.0),
                sweep: uniform(&mut rng, 5.0, 6.2),
            };
            Wall::fixed(shape, 0)
        })
        .collect();
    let scene = Scene::new(pos, radius, &walls, 0.1);
    let found = check(&mut grid, &scene, "small arcs");
    assert!(found.1 > 200, "{found:?}");
}

/// Dense polydisperse packings, where the grid's levels are all populated, with walls.
#[test]
fn hgrid_equals_brute_force_on_packings() {
    let mut grid = HGrid::new();
    for (k, ratio) in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0].into_iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(k as u64);
        let (pos, radius) = packing(&mut rng, 3000, ratio, k % 2 == 1);
        let side = pos.iter().fold(0.0f64, |m, p| m.max(p.max_element()));
        let walls = walls(&mut rng, side, 0.5 * side, true);
        let scene = Scene::new(pos, radius, &walls, 0.3e-3);
        for cost in [None, Some(0.0)] {
            grid.cross_cost = cost;
            let found = check(&mut grid, &scene, &format!("packing, ratio {ratio}"));
            assert!(found.0 > scene.pos.len() / 4, "ratio {ratio}: {found:?}");
        }
    }
}

#[test]
fn zero_and_one_disc() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let walls = walls(&mut rng, 1.0, 0.5, false);
    let mut grid = HGrid::new();
    let mut out = Candidates {
        discs: vec![[0, 1]],
        walls: vec![[0, 1]],
    };
    let empty = Scene::new(vec![], vec![], &walls, 0.01);
    grid.detect(&empty.input(), &mut out);
    assert_eq!(out, Candidates::default());
    for (p, margin) in [(DVec2::new(0.5, 0.5), 0.0), (DVec2::new(0.5, 0.1), 0.05)] {
        let one = Scene::new(vec![p], vec![0.2], &walls, margin);
        let found = check(&mut grid, &one, "one disc");
        assert!(found.1 > 0);
    }
}

/// A dense polydisperse packing without a simulation: a square of cells of side `2 rmax`, each
/// either holding one disc or split in four, recursively, down to the cells of the smallest
/// discs. A disc fills 88 to 100 % of its cell's width (the smallest ones, in cells 1 to 2 of
/// their diameters wide, from 100 % down to half), jittered inside it, so discs never overlap,
/// small ones sit among large ones and the area fraction is about 0.7. Continuous
/// (`bidisperse` false): each cell is split with probability 1/2, so each halving of the size
/// has half the area and twice the discs. Bidisperse: a top cell holds one large disc or is
/// split all the way down. Radii from `1e-3` to `ratio * 1e-3`, order shuffled.
fn packing(rng: &mut ChaCha8Rng, n: usize, ratio: f64, bidisperse: bool) -> (Vec<DVec2>, Vec<f64>) {
    let (rmin, rmax) = (1e-3, 1e-3 * ratio);
    let depth = ratio.log2().floor() as u32;
    // Expected discs per top cell.
    let per_cell = if bidisperse {
        0.5 + 0.5 * 4f64.powi(depth as i32)
    } else {
        (0..depth).fold(1.0, |e, _| 0.5 + 2.0 * e)
    };
    let m = ((n as f64 / per_cell).sqrt().ceil() as usize).max(1);
    let top = 2.0 * rmax;
    let (mut pos, mut radius) = (Vec::new(), Vec::new());
    let mut stack: Vec<(DVec2, u32)> = Vec::new();
    let (mut biggest, mut smallest) = (false, false);
    for i in 0..m * m {
        stack.push((DVec2::new((i % m) as f64, (i / m) as f64) * top, 0));
        while let Some((corner, d)) = stack.pop() {
            let s = top / 2f64.powi(d as i32);
            if d < depth && ((bidisperse && d > 0) || rng.next_u64().is_multiple_of(2)) {
                for q in [DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ONE] {
                    stack.push((corner + q * 0.5 * s, d + 1));
                }
                continue;
            }
            let mut r = if d < depth {
                uniform(rng, 0.88, 1.0) * 0.5 * s
            } else {
                // The finest cells are 1 to 2 smallest diameters wide.
                uniform(rng, rmin, 0.5 * s)
            };
            if d == 0 && !biggest {
                (r, biggest) = (rmax, true);
            } else if d == depth && !smallest {
                (r, smallest) = (rmin, true);
            }
            let room = 0.5 * s - r;
            pos.push(corner + DVec2::splat(0.5 * s) + point(rng, -room, room));
            radius.push(r);
        }
    }
    for i in (1..pos.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        pos.swap(i, j);
        radius.swap(i, j);
    }
    (pos, radius)
}

/// Cost per disc of the hierarchical grid (sorted output) and of NBS (unsorted, then sorted)
/// on dense packings of 1e5 discs (`HGRID_BENCH_N` to change), in random order, with margins
/// of 0.1 and 0.5 smallest radius. Run with
/// `cargo test --release --lib hgrid_cost -- --ignored --nocapture`.
#[test]
#[ignore]
fn hgrid_cost_per_disc() {
    let time = |f: &mut dyn FnMut()| {
        f();
        (0..5)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let n = std::env::var("HGRID_BENCH_N").map_or(100_000, |v| v.parse().unwrap());
    for (bidisperse, skin) in [(false, 0.1), (true, 0.1), (false, 0.5), (true, 0.5)] {
        let kind = if bidisperse {
            "bidisperse"
        } else {
            "continuous"
        };
        println!("{kind}, margin {skin} rmin");
        println!("ratio       N   phi  pairs/disc  levels  hgrid ns/disc  nbs ns/disc  nbs+sort");
        for (k, ratio) in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0].into_iter().enumerate() {
            let mut rng = ChaCha8Rng::seed_from_u64(k as u64);
            let (pos, radius) = packing(&mut rng, n, ratio, bidisperse);
            let side = pos.iter().fold(0.0f64, |m, p| m.max(p.max_element()));
            let area: f64 = radius.iter().map(|r| std::f64::consts::PI * r * r).sum();
            let spread = radius.iter().fold(0.0f64, |m, &r| m.max(r))
                / radius.iter().fold(f64::INFINITY, |m, &r| m.min(r));
            let scene = Scene::new(pos, radius, &[], skin * 1e-3);
            let input = scene.input();
            let (mut grid, mut nbs) = (HGrid::new(), Nbs::new());
            let (mut a, mut b) = (Candidates::default(), Candidates::default());
            let th = time(&mut || grid.detect(&input, &mut a));
            let tn = time(&mut || nbs.detect(&input, &mut b));
            let ts = time(&mut || {
                nbs.detect(&input, &mut b);
                b.sort();
            });
            assert_eq!(a, b, "ratio {ratio}");
            let m = scene.pos.len();
            let ns = |t: f64| t * 1e9 / m as f64;
            println!(
                "{spread:5.1} {m:7} {:5.2} {:11.2} {:7} {:14.0} {:12.0} {:9.0}",
                area / (side * side),
                a.discs.len() as f64 / m as f64,
                grid.levels.len(),
                ns(th),
                ns(tn),
                ns(ts)
            );
        }
    }
}
