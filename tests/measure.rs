//! Measurement circles and the unbalanced-force ratio against closed forms: the lens area of
//! two circles, a regular lattice's porosity and coordination number, the Love-Weber stress
//! of a pile at rest against its weight; the "run until ratio" goal headless, from the CLI
//! and from Lua.

mod common;

use sand::scene::{DampingSpec, DiscSpec, Scene, WallShape, WallSpec, build};
use sand::sim::DVec2;
use sand::sim::probes::{lens_area, measure_circle, unbalanced_ratio};
use std::f64::consts::PI;

const MATERIALS: &str = r#"{
  "version": 1,
  "gravity": [0, 0],
  "materials": {
    "sand": {"density": 2650, "kn": 100000.0, "kt": 50000.0, "friction": 0.5, "restitution": 0.5}
  }
}"#;

fn scene() -> Scene {
    Scene::from_json(MATERIALS).unwrap()
}

/// The lens of two circles: inside, outside, and two equal circles a radius apart, whose
/// lens is `r^2 (2 pi / 3 - sqrt(3) / 2)`.
#[test]
fn lens_area_closed_forms() {
    let r = 0.3;
    assert_eq!(lens_area(0.0, r, 1.0), PI * r * r);
    assert_eq!(lens_area(0.5, r, 1.0), PI * r * r, "inside");
    assert_eq!(lens_area(1.3, r, 1.0), 0.0, "tangent outside");
    let want = r * r * (2.0 * PI / 3.0 - 3f64.sqrt() / 2.0);
    // Rounding of a few operations on numbers of order r^2.
    assert!(
        (lens_area(r, r, r) - want).abs() < 1e-15,
        "{}",
        lens_area(r, r, r)
    );
    // Half of a small disc whose centre lies on a huge circle: about half its area.
    let half = lens_area(1000.0, 1e-3, 1000.0);
    assert!((half / (0.5 * PI * 1e-6) - 1.0).abs() < 1e-5, "{half}");
}

/// A regular (square) lattice of `n x n` equal discs of radius `r`, `s` apart, centred on
/// the origin.
fn lattice(n: usize, r: f64, s: f64) -> Scene {
    let mut sc = scene();
    let half = (n as f64 - 1.0) * s / 2.0;
    for i in 0..n {
        for j in 0..n {
            let p = DVec2::new(i as f64 * s - half, j as f64 * s - half);
            sc.discs.push(DiscSpec::new(p, r, "sand"));
        }
    }
    sc
}

/// Porosity of a square lattice: `1 - pi r^2 / s^2`. A single circle's reading depends on how
/// its edge cuts the lattice; averaged over the circle's centre across one cell of the
/// lattice, it is exactly the lattice's (each disc's area counts `area(C) / s^2` times). The
/// average is taken by the midpoint rule on a k x k grid of centres: the integrand is periodic
/// and smooth but for the tangencies, so the rule converges fast; 1e-4 is well above its
/// error here (8 x 8 against 16 x 16 differ by less than 1e-5) and 40 times below a single
/// circle's deviation at this size.
#[test]
fn a_regular_lattice_has_the_porosity_and_coordination_of_its_closed_form() {
    let (r, s, n) = (0.001, 0.002 * (1.0 - 1e-4), 41);
    let world = build(&lattice(n, r, s)).unwrap();
    let want = 1.0 - PI * r * r / (s * s);
    let radius = 12.0 * s;
    let k = 8;
    let mut mean = 0.0;
    let mut worst_single: f64 = 0.0;
    for a in 0..k {
        for b in 0..k {
            let c = DVec2::new(
                (a as f64 + 0.5) / k as f64 * s,
                (b as f64 + 0.5) / k as f64 * s,
            );
            let m = measure_circle(&world, c, radius);
            mean += m.porosity / (k * k) as f64;
            worst_single = worst_single.max((m.porosity - want).abs());
        }
    }
    assert!(
        (mean - want).abs() < 2e-5,
        "mean porosity {mean}, closed form {want}"
    );
    assert!(
        worst_single > 5e-4,
        "a single circle deviates (so the average is what is tested): {worst_single}"
    );
    // Overlapping by 1e-4 of the spacing, each disc touches its four neighbours and no
    // diagonal one (sqrt(2) s away): every disc inside the circle (far from the lattice's
    // edge) has exactly four contacts.
    let m = measure_circle(&world, DVec2::ZERO, radius);
    assert!(m.discs > 400, "{}", m.discs);
    assert_eq!(m.coordination, 4.0);
    // At rest, with no gravity, nothing is unbalanced and the mean velocity is zero.
    assert_eq!(m.velocity, DVec2::ZERO);
}

/// A pile settled on a floor at y = 0, with gravity g. Summing the Love-Weber moments of
/// every disc, the disc-disc contacts cancel by pairs and the floor's contacts act at y = 0,
/// so `A sigma_yy = -sum_p y_p (sum_c f_c)_y = -g sum_p m_p y_p - sum_p y_p u_p` where `u_p`
/// is disc p's unbalanced force: the weight's moment, to within the unbalanced forces' (a
/// bound computed from the engine's own net forces, not from the probe's).
#[test]
fn the_stress_of_a_pile_at_rest_balances_its_weight() {
    let mut sc = scene();
    sc.gravity = DVec2::new(0.0, -9.81);
    let floor = WallSpec::new(
        WallShape::Segment {
            a: DVec2::new(-0.2, 0.0),
            b: DVec2::new(0.2, 0.0),
        },
        "sand",
    );
    sc.walls.push(floor);
    let (r, s) = (0.003, 0.0062);
    for j in 0..4 {
        for i in 0..8 - j {
            let x = (i as f64 - (7 - j) as f64 / 2.0) * s;
            let y = r + j as f64 * s * 0.87;
            let rr = r * (1.0 - 0.04 * ((i + j) % 3) as f64);
            sc.discs.push(DiscSpec::new(DVec2::new(x, y), rr, "sand"));
        }
    }
    sc.settings.damping = Some(DampingSpec::Viscous { c: 40.0 });
    let mut world = build(&sc).unwrap();
    let summary = sand::run::run_until::<sand::sim::SimError>(
        &mut world,
        400_000,
        0,
        |w| unbalanced_ratio(w).is_some_and(|x| x < 1e-5),
        |_, _| Ok(()),
        |_| {},
    )
    .unwrap();
    let ratio = unbalanced_ratio(&world).unwrap();
    assert!(
        ratio < 1e-5,
        "settled within {} steps: {ratio}",
        summary.steps
    );
    // Without damping, the discs' net forces are exactly contacts and weight.
    world.set_damping(sand::sim::Damping::None);
    world.step().unwrap();
    let d = world.discs();
    let radius = 0.2;
    let m = measure_circle(&world, DVec2::ZERO, radius);
    assert_eq!(m.discs, d.len());
    let area = PI * radius * radius;
    let weight_moment: f64 = (0..d.len()).map(|p| 9.81 * d.mass[p] * d.pos[p].y).sum();
    let bound: f64 = (0..d.len())
        .map(|p| d.pos[p].y.abs() * d.force[p].y.abs())
        .sum();
    let got = m.stress[1] * area;
    eprintln!(
        "pile: {} steps, ratio {ratio:.2e}; A sigma_yy {got:.6e}, -sum m g y {:.6e}, bound {bound:.2e}",
        summary.steps, -weight_moment
    );
    // Rounding: sums of ~100 terms of order the weight's moment.
    let rounding = 1e-12 * weight_moment;
    assert!(
        (got + weight_moment).abs() <= bound + rounding,
        "A sigma_yy = {got:e}, -sum m g y = {:e}, unbalanced bound {bound:e}",
        -weight_moment
    );
    assert!(
        bound < 1e-3 * weight_moment,
        "the bound is tight: {bound:e}"
    );
    // Compression: the pressure is positive.
    assert!(m.row()[5] > 0.0);
}

/// `sand run --until-ratio` stops once the ratio is below the bound, and says so.
#[test]
fn sand_run_until_ratio_stops_when_settled() {
    let mut sc = scene();
    sc.gravity = DVec2::new(0.0, -9.81);
    let floor = WallSpec::new(
        WallShape::Segment {
            a: DVec2::new(-0.1, 0.0),
            b: DVec2::new(0.1, 0.0),
        },
        "sand",
    );
    sc.walls.push(floor);
    for i in 0..6 {
        sc.discs.push(DiscSpec::new(
            DVec2::new(i as f64 * 0.0061 - 0.015, 0.0031),
            0.003,
            "sand",
        ));
    }
    sc.settings.damping = Some(DampingSpec::Viscous { c: 40.0 });
    let stdout = run_until_settled(&sc, "20");
    // It stopped well before the 20 s bound.
    let time: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("simulated time"))
        .and_then(|t| t.trim().trim_end_matches(" s").parse().ok())
        .unwrap();
    assert!(time < 20.0, "{time}");
    // Lua: the same goal, and the circle placed and measured.
    let mut host =
        sand::script::ScriptHost::new(Scene::empty(), sand::script::Limits::default()).unwrap();
    host.set_scene(sc);
    let lines = host
        .run_chunk(
            "settle",
            "local r = sand.run{until_ratio = 1e-4, time = 20}\n\
             print(r.settled, r.unbalanced_ratio < 1e-4, r.time < 20)\n\
             print(sand.circle{x = 0, y = 0.003, radius = 0.05})\n\
             local m = sand.measure{x = 0, y = 0.003, radius = 0.05}\n\
             print(m.discs, m.coordination > 0, m.porosity > 0.9)",
        )
        .unwrap();
    assert_eq!(
        lines,
        ["true\ttrue\ttrue", "1", "6\ttrue\ttrue"],
        "{lines:?}"
    );
}

/// Runs `sc` through `sand run --until-ratio 1e-4 --time <bound>` and returns what it
/// printed, after asserting that it succeeded and said it settled.
fn run_until_settled(sc: &Scene, bound: &str) -> String {
    let scratch = common::Scratch::new("until_ratio");
    let path = scratch.path("settle.json");
    sc.save(&path).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sand"))
        .args(["run", "--quiet", "--until-ratio", "1e-4", "--time", bound])
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("settled: unbalanced-force ratio"),
        "{stdout}"
    );
    stdout
}

/// A Voronoi fill of a square with a gap `g` between its fragments. A circle holding it all
/// reads `1 - sum A_i / A` (the fragments' own areas) to rounding. A circle inside the square
/// cuts fragments: its solid area is the exact intersections, and its voids are the gaps only,
/// each fragment being its cell shrunk by `h = g / 2`, less than `P_i h` of it (`P_i` the
/// cell's perimeter, `A_frag = A_cell - P h + h^2 sum cot(t_k / 2)`): so
/// `0 < porosity <= sum P_i h / A` over the fragments that reach the circle, where a wrong
/// clipping would be off by a whole fragment's share.
#[test]
fn porosity_of_a_voronoi_tiling() {
    let (side, gap) = (0.1, 1e-5);
    let mut sc: Scene = serde_json::from_value(serde_json::json!({
        "version": 1, "gravity": [0.0, 0.0],
        "materials": {"rock": {"density": 2650, "kn": 1e6, "kt": 5e5, "friction": 0.5,
                               "restitution": 0.5}},
        "voronoi_fills": [{"rect": [[0.0, 0.0], [side, side]], "cells": 80, "gap": gap,
                           "relax": 2, "seed": 4, "material": "rock"}]
    }))
    .unwrap();
    sc.settings.dt = Some(1e-5);
    let w = build(&sc).unwrap();
    let p = w.polygons();
    assert!(p.len() >= 75, "{}", p.len());
    let solid: f64 = (0..p.len()).map(|i| p.shape[i].area()).sum();
    let centre = DVec2::splat(0.5 * side);
    let big = side;
    let m = measure_circle(&w, centre, big);
    let want = 1.0 - solid / (PI * big * big);
    println!("whole fill: porosity {} vs {want}", m.porosity);
    assert!((m.porosity - want).abs() < 1e-14);
    assert_eq!(m.polygons, p.len());
    for (c, r) in [(centre, 0.03), (DVec2::new(0.04, 0.06), 0.025)] {
        let m = measure_circle(&w, c, r);
        let h = 0.5 * gap;
        let reach: f64 = (0..p.len())
            .filter(|&i| p.pos[i].distance(c) < r + p.radius(i) + gap)
            .map(|i| cell_perimeter(p.shape[i].vertices(), h) * h)
            .sum();
        let bound = reach / (PI * r * r);
        println!(
            "circle {c} r {r}: porosity {:e}, bound {bound:e}",
            m.porosity
        );
        assert!(
            m.porosity > 0.0 && m.porosity <= bound,
            "{} vs {bound}",
            m.porosity
        );
    }
}

/// The perimeter of the cell whose inner parallel polygon at `h` is `v`: the inner parallel
/// keeps the angles `t_k` and shortens the perimeter by `2 h sum cot(t_k / 2)`.
fn cell_perimeter(v: &[DVec2], h: f64) -> f64 {
    let n = v.len();
    let mut p = 0.0;
    for k in 0..n {
        let (a, b, c) = (v[(k + n - 1) % n], v[k], v[(k + 1) % n]);
        p += b.distance(c);
        let t = (a - b).angle_to(c - b).abs();
        p += 2.0 * h / (0.5 * t).tan();
    }
    p
}

/// `--until-ratio` sees polygons: three squares dropped on a floor settle, and the run says
/// so (without polygons in the ratio it had no free particle and never settled).
#[test]
fn sand_run_until_ratio_sees_polygons() {
    let squares: Vec<serde_json::Value> = (0..3)
        .map(|k| {
            let x = 0.02 * k as f64;
            serde_json::json!({"vertices": [[x, 0.001], [x + 0.01, 0.001], [x + 0.01, 0.011],
                                            [x, 0.011]], "material": "rock"})
        })
        .collect();
    let sc: Scene = serde_json::from_value(serde_json::json!({
        "version": 1,
        "settings": {"damping": {"kind": "local", "alpha": 0.7}},
        "materials": {"rock": {"density": 2650, "kn": 1e6, "kt": 5e5, "friction": 0.5,
                               "restitution": 0.5}},
        "polygons": squares,
        "walls": [{"type": "segment", "a": [-0.1, 0.0], "b": [0.1, 0.0], "material": "rock"}]
    }))
    .unwrap();
    let stdout = run_until_settled(&sc, "5");
    assert!(stdout.contains("polygons         3"), "{stdout}");
}
