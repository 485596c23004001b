//! GUI tests of the polygon particles (issue 18): the Polygon tool (clicked vertices, a refused
//! outline, regular polygons), the polygon and Voronoi fills, selecting, moving, turning and
//! deleting a polygon, the inspector's polygon fields, snapping to a polygon's vertex, each
//! with undo and redo. The real app driven headless by egui_kittest, as in tests/gui.rs.

#[path = "common/gui.rs"]
mod gui_common;

use egui::{Key, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gui_common::*;
use sand::app::SandApp;
use sand::app::snapshot::Particle;
use sand::app::tools::{Selection, Tool, polygons};
use sand::scene::polygons::PolygonSpec;
use sand::scene::{LatticeKindSpec, Scene, WallShape, build};
use sand::sim::DVec2;

/// A box 0.1 m wide with a square polygon of side 1 cm whose centroid is at (0.05, 0.05).
const BOX: &str = r#"{
  "version": 1,
  "gravity": [0, -9.81],
  "materials": {
    "sand": {"density": 2650, "kn": 100000.0, "kt": 50000.0, "friction": 0.5, "restitution": 0.5},
    "rock": {"density": 2400, "kn": 100000.0, "kt": 50000.0, "friction": 0.6, "restitution": 0.3}
  },
  "walls": [
    {"type": "polyline", "points": [[0, 0.1], [0, 0], [0.1, 0], [0.1, 0.1]],
     "material": "sand", "name": "box"}
  ],
  "polygons": [
    {"vertices": [[0.045, 0.045], [0.055, 0.045], [0.055, 0.055], [0.045, 0.055]],
     "material": "sand"}
  ]
}"#;

fn box_scene() -> Scene {
    Scene::from_json(BOX).expect("the test scene parses")
}

fn centroid(h: &Harness<'_, SandApp>, i: usize) -> DVec2 {
    polygons::centroid(&h.state().scene().polygons[i]).expect("a polygon")
}

fn assert_near(got: DVec2, want: DVec2, tol: f64, what: &str) {
    assert!(
        got.distance(want) <= tol,
        "{what}: got {got:?}, want {want:?} (off by {:e} m, tolerance {tol:e} m)",
        got.distance(want)
    );
}

/// Clicks the outline's vertices on the canvas (world points).
fn click_vertices(h: &mut Harness<'_, SandApp>, pts: &[DVec2]) -> Vec<DVec2> {
    let mut clicked = Vec::new();
    for p in pts {
        let s = screen(h, *p);
        click_at(h, s);
        clicked.push(world(h, s));
    }
    clicked
}

/// Clicked clockwise, closed by a click on the first vertex: one polygon, its vertices the
/// clicks turned counter-clockwise; undo takes it away, redo brings it back.
#[test]
fn the_polygon_tool_makes_a_polygon_from_clicks() {
    let _serial = serial();
    let mut scene = box_scene();
    scene.polygons.clear();
    let mut h = harness(scene);
    click(&mut h, "Polygon");
    assert_eq!(h.state().tools.tool(), Tool::Polygon);
    let cw = [
        DVec2::new(0.03, 0.06),
        DVec2::new(0.06, 0.065),
        DVec2::new(0.07, 0.03),
        DVec2::new(0.035, 0.025),
    ];
    let clicked = click_vertices(&mut h, &cw);
    assert_eq!(h.state().tools.points().len(), 4);
    assert!(h.state().scene().polygons.is_empty(), "not finished yet");
    let first = screen(&h, cw[0]) + vec2(2.0, 1.0);
    click_at(&mut h, first);
    let polys = &h.state().scene().polygons;
    assert_eq!(polys.len(), 1, "the click on the first vertex finishes");
    let mut ccw = clicked.clone();
    ccw.reverse();
    assert_eq!(polys[0].vertices, ccw, "the clockwise clicks turned round");
    assert_eq!(polys[0].material, "rock", "the scene's first material");
    assert!(h.state().tools.points().is_empty());
    assert!(h.state().tools.refusal.is_none());
    assert!(build(h.state().scene()).is_ok(), "the scene builds");
    undo_key(&mut h);
    assert!(h.state().scene().polygons.is_empty(), "undone");
    redo_key(&mut h);
    assert_eq!(h.state().scene().polygons.len(), 1, "redone");
    // Enter finishes too, with the tool's material.
    h.state_mut().tools.material = "sand".into();
    click_vertices(
        &mut h,
        &[
            DVec2::new(0.02, 0.08),
            DVec2::new(0.03, 0.08),
            DVec2::new(0.025, 0.09),
        ],
    );
    press(&mut h, Key::Enter);
    let polys = &h.state().scene().polygons;
    assert_eq!(polys.len(), 2, "Enter finishes");
    assert_eq!(polys[1].material, "sand");
}

/// A dented outline is refused with the reason, naming the vertex; the scene is unchanged and
/// the clicks are kept; Backspace drops the dent and Enter then makes the polygon.
#[test]
fn a_non_convex_outline_is_refused_with_its_reason_and_kept() {
    let _serial = serial();
    let mut h = harness(box_scene());
    click(&mut h, "Polygon");
    let before = h.state().scene().clone();
    let revision = h.state().document().revision();
    click_vertices(
        &mut h,
        &[
            DVec2::new(0.02, 0.02),
            DVec2::new(0.04, 0.02),
            DVec2::new(0.04, 0.04),
            DVec2::new(0.02, 0.04),
            DVec2::new(0.03, 0.03),
        ],
    );
    press(&mut h, Key::Enter);
    assert_eq!(*h.state().scene(), before, "nothing added");
    assert_eq!(h.state().document().revision(), revision, "nothing edited");
    let why = h.state().tools.refusal.clone().expect("a reason");
    assert!(
        why.contains("not convex at vertex 4"),
        "the reason names the vertex: {why}"
    );
    assert_eq!(
        h.query_all_by_label_contains("polygon not added").count(),
        2,
        "the status bar and the tool panel say why"
    );
    assert_eq!(h.state().tools.points().len(), 5, "the clicks are kept");
    press(&mut h, Key::Backspace);
    assert_eq!(h.state().tools.points().len(), 4);
    press(&mut h, Key::Enter);
    assert_eq!(h.state().scene().polygons.len(), 2, "the mended outline");
    assert!(h.state().tools.refusal.is_none());
    // Three points on a line: degenerate, refused.
    click_vertices(
        &mut h,
        &[
            DVec2::new(0.02, 0.07),
            DVec2::new(0.03, 0.07),
            DVec2::new(0.04, 0.07),
        ],
    );
    press(&mut h, Key::Enter);
    assert_eq!(h.state().scene().polygons.len(), 2);
    let why = h.state().tools.refusal.clone().expect("a reason");
    assert!(
        why.contains("collinear") || why.contains("degenerate"),
        "{why}"
    );
}

/// Regular mode: a drag from the centre to a corner makes a regular polygon of the sides
/// asked; a click makes one of the set radius.
#[test]
fn regular_polygons_by_centre_and_corner() {
    let _serial = serial();
    let mut scene = box_scene();
    scene.polygons.clear();
    let mut h = harness(scene);
    click(&mut h, "Polygon");
    click(&mut h, "regular");
    assert!(h.state().tools.polygon_regular);
    h.state_mut().tools.sides = 5;
    let c = screen(&h, DVec2::new(0.05, 0.05));
    let corner = c + vec2(30.0, -10.0);
    drag(&mut h, c, corner);
    let polys = &h.state().scene().polygons;
    assert_eq!(polys.len(), 1);
    let (wc, wk) = (world(&h, c), world(&h, corner));
    let v = polys[0].vertices.clone();
    assert_eq!(v.len(), 5);
    assert_near(v[0], wk, tiny(&h), "the first vertex at the drag's end");
    let cen = centroid(&h, 0);
    assert_near(cen, wc, tiny(&h), "centred at the press");
    let r = v[0].distance(cen);
    assert!((r - wc.distance(wk)).abs() < tiny(&h), "the drag's length");
    for (k, p) in v.iter().enumerate() {
        // Rounding of the rotations and of the centroid's sums: 1e-15 of the size.
        assert!(
            (p.distance(cen) - r).abs() < 1e-12,
            "vertex {k} on the circle"
        );
        let side = p.distance(v[(k + 1) % 5]);
        assert!((side - 2.0 * r * (std::f64::consts::PI / 5.0).sin()).abs() < 1e-12);
    }
    undo_key(&mut h);
    assert!(h.state().scene().polygons.is_empty());
    // A click: the set radius.
    h.state_mut().tools.polygon_radius = 0.006;
    let at = screen(&h, DVec2::new(0.03, 0.07));
    click_at(&mut h, at);
    let v = &h.state().scene().polygons[0].vertices;
    assert_eq!(v.len(), 5);
    assert!((v[0].distance(world(&h, at)) - 0.006).abs() < 1e-12);
}

/// Fill with random polygons writes a `polygon_generators` entry of the tool's parameters,
/// which builds that many polygons; Voronoi writes a `voronoi_fills` entry of the rectangle.
#[test]
fn fill_with_polygons_writes_a_generator_and_builds_polygons() {
    let _serial = serial();
    let mut scene = box_scene();
    scene.polygons.clear();
    let mut h = harness(scene);
    click(&mut h, "Fill");
    click(&mut h, "polygons");
    {
        let t = &mut h.state_mut().tools;
        t.sides_range = [4, 7];
        t.elongation = [1.0, 1.6];
        t.polygon_size = [0.005, 0.007];
        t.density = [2400.0, 2600.0];
        t.seed = 9;
    }
    let (a, b) = (
        screen(&h, DVec2::new(0.01, 0.06)),
        screen(&h, DVec2::new(0.09, 0.02)),
    );
    drag(&mut h, a, b);
    let doc = h.state().scene().clone();
    assert_eq!(doc.polygon_generators.len(), 1, "one generator entry");
    let g = &doc.polygon_generators[0];
    assert_eq!(g.kind, LatticeKindSpec::Dense);
    assert_eq!(g.sides, [4, 7]);
    assert_eq!(g.elongation, [1.0, 1.6]);
    assert_eq!(g.size, [0.005, 0.007]);
    assert_eq!(g.density, Some([2400.0, 2600.0]));
    assert_eq!(g.seed, 9);
    assert_eq!(g.material, "rock");
    let lo = world(&h, a).min(world(&h, b));
    assert_near(g.origin, lo + DVec2::splat(0.0035), tiny(&h), "origin");
    assert!(
        g.n >= 5 && g.m >= 3,
        "a lattice of the rectangle: {} x {}",
        g.n,
        g.m
    );
    // As the file format has it: the entry reads back the same.
    let json = serde_json::to_string(&doc).unwrap();
    assert_eq!(Scene::from_json(&json).unwrap(), doc);
    let world_built = build(&doc).expect("the fill builds");
    assert_eq!(world_built.polygons().len(), g.n * g.m);
    undo_key(&mut h);
    assert!(h.state().scene().polygon_generators.is_empty());
    redo_key(&mut h);
    assert_eq!(h.state().scene().polygon_generators.len(), 1);
    undo_key(&mut h);
    // Voronoi.
    click(&mut h, "Voronoi");
    {
        let t = &mut h.state_mut().tools;
        t.cells = 30;
        t.gap = 1e-3;
    }
    drag(&mut h, a, b);
    let doc = h.state().scene().clone();
    assert!(doc.polygon_generators.is_empty());
    assert_eq!(doc.voronoi_fills.len(), 1);
    let v = &doc.voronoi_fills[0];
    let (lo, hi) = (
        world(&h, a).min(world(&h, b)),
        world(&h, a).max(world(&h, b)),
    );
    let [rlo, rhi] = v.rect.expect("a rectangle");
    assert_near(rlo, lo, tiny(&h), "lower left");
    assert_near(rhi, hi, tiny(&h), "upper right");
    assert_eq!((v.cells, v.gap, v.seed), (30, 1e-3, 9));
    let n = build(&doc)
        .expect("the Voronoi fill builds")
        .polygons()
        .len();
    assert!(n > 20 && n <= 30, "{n} fragments of 30 cells");
    undo_key(&mut h);
    assert!(h.state().scene().voronoi_fills.is_empty());
}

/// Select a polygon, drag it (its centroid follows the pointer), turn it with R held; each
/// one undo step, redone.
#[test]
fn move_and_rotate_a_selected_polygon_with_undo() {
    let _serial = serial();
    let mut h = harness(box_scene());
    let c0 = centroid(&h, 0);
    let at = screen(&h, c0 + DVec2::new(0.002, 0.001));
    click_at(&mut h, at);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(0));
    let to = at + vec2(40.0, -25.0);
    drag(&mut h, at, to);
    let moved = world(&h, to) - world(&h, at);
    assert_near(
        centroid(&h, 0),
        c0 + moved,
        tiny(&h),
        "moved with the pointer",
    );
    assert_eq!(
        h.state().document().history().next_undo(),
        Some("move polygon")
    );
    undo_key(&mut h);
    assert_eq!(centroid(&h, 0), c0, "undone");
    redo_key(&mut h);
    assert_near(centroid(&h, 0), c0 + moved, tiny(&h), "redone");
    undo_key(&mut h);
    // R + drag turns it about its centroid: a quarter turn from its right to its top.
    key(&mut h, Key::R, true);
    let (a, b) = (
        screen(&h, c0 + DVec2::new(0.004, 0.0)),
        screen(&h, c0 + DVec2::new(0.0, 0.004)),
    );
    drag(&mut h, a, b);
    key(&mut h, Key::R, false);
    let turned = h.state().scene().polygons[0].clone();
    let want = (world(&h, b) - c0).to_angle() - (world(&h, a) - c0).to_angle();
    assert!(
        (turned.angle - want).abs() < 1e-9 && (want - std::f64::consts::FRAC_PI_2).abs() < 1e-3,
        "a quarter turn: {} (want {want})",
        turned.angle
    );
    assert_near(centroid(&h, 0), c0, 1e-15, "about its centroid");
    let (v, _) = polygons::outline(&turned).unwrap();
    // The first vertex (lower left) is now at the lower right.
    assert_near(v[0], c0 + DVec2::new(0.005, -0.005), 1e-6, "turned");
    assert_eq!(
        h.state().document().history().next_undo(),
        Some("turn polygon")
    );
    undo_key(&mut h);
    assert_eq!(h.state().scene().polygons[0].angle, 0.0, "undone");
    redo_key(&mut h);
    assert_eq!(h.state().scene().polygons[0].angle, turned.angle, "redone");
}

/// The turning handle of a selected polygon turns it too.
#[test]
fn the_handle_of_a_selected_polygon_turns_it() {
    let _serial = serial();
    let mut h = harness(box_scene());
    let c0 = centroid(&h, 0);
    let at = screen(&h, c0);
    click_at(&mut h, at);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(0));
    // Above the bounding circle (radius 5 sqrt 2 mm) by 18 px.
    let r = 0.005 * 2f64.sqrt();
    let handle = screen(&h, c0 + DVec2::new(0.0, r)) + vec2(0.0, -18.0);
    let left = screen(&h, c0 + DVec2::new(-0.01, 0.0));
    drag(&mut h, handle, left);
    let angle = h.state().scene().polygons[0].angle;
    assert!(
        (angle - std::f64::consts::FRAC_PI_2).abs() < 1e-3,
        "a quarter turn: {angle}"
    );
    assert_eq!(centroid(&h, 0), c0, "not moved");
}

/// Delete removes the selected polygon; undo brings it back, redo deletes it again.
#[test]
fn delete_a_polygon_with_undo_and_redo() {
    let _serial = serial();
    let mut h = harness(box_scene());
    let before = h.state().scene().polygons.clone();
    assert!(
        h.query_by_label("0 discs, 1 polygons").is_some(),
        "the status bar counts the polygons"
    );
    let at = screen(&h, centroid(&h, 0));
    click_at(&mut h, at);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(0));
    press(&mut h, Key::Delete);
    assert!(h.state().scene().polygons.is_empty(), "deleted");
    assert_eq!(h.state().tools.selection(), Selection::None);
    undo_key(&mut h);
    assert_eq!(h.state().scene().polygons, before, "undone");
    redo_key(&mut h);
    assert!(h.state().scene().polygons.is_empty(), "redone");
}

/// The inspector shows a selected polygon's fields; dragging its angle changes it on every
/// frame and is one undo step; typing its centroid places it exactly.
#[test]
fn the_inspector_edits_a_polygons_angle_in_one_undo_step() {
    let _serial = serial();
    let mut scene = box_scene();
    // In the body form, placed at (0.05, 0.045): the centroid's fields read those numbers.
    scene.polygons[0] = PolygonSpec {
        vertices: vec![
            DVec2::new(-0.005, -0.005),
            DVec2::new(0.005, -0.005),
            DVec2::new(0.005, 0.005),
            DVec2::new(-0.005, 0.005),
        ],
        pos: Some(DVec2::new(0.05, 0.045)),
        angle: 0.2345,
        layer: 3,
        ..scene.polygons[0].clone()
    };
    let mut h = harness(scene);
    let at = screen(&h, centroid(&h, 0));
    click_at(&mut h, at);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(0));
    h.step();
    assert!(h.query_by_label("polygon 0: 4 vertices").is_some());
    let field = h
        .get_by(|n| n.numeric_value() == Some(0.2345))
        .rect()
        .center();
    let undo_before = next_undo(&h);
    let seen = drag_field(&mut h, field, 10.0, |app| app.scene().polygons[0].angle);
    assert!(
        seen.len() >= 3 && seen.iter().all(|&a| a > 0.2345),
        "the drag turned the polygon on several frames: {seen:?}"
    );
    assert_eq!(
        h.state().document().history().next_undo(),
        Some("edit polygon")
    );
    assert_eq!(h.state().scene().polygons[0].layer, 3, "the rest kept");
    undo_key(&mut h);
    assert_eq!(h.state().scene().polygons[0].angle, 0.2345, "one undo");
    assert_eq!(next_undo(&h), undo_before, "and only the drag");
    // Typed centroid: exact.
    click_at(&mut h, at);
    h.step();
    h.get_by(|n| n.numeric_value() == Some(0.05))
        .set_value_accesskit(0.0612);
    h.step();
    h.step();
    assert_eq!(
        h.state().scene().polygons[0].pos,
        Some(DVec2::new(0.0612, 0.045)),
        "centroid x typed, exactly"
    );
    undo_key(&mut h);
    assert_eq!(
        h.state().scene().polygons[0].pos,
        Some(DVec2::new(0.05, 0.045)),
        "undone"
    );
}

/// Snapping catches a polygon's vertex as it catches a wall's end.
#[test]
fn snapping_catches_a_polygon_vertex() {
    let _serial = serial();
    let mut h = harness(box_scene());
    click(&mut h, "snap");
    click(&mut h, "Segment");
    let corner = DVec2::new(0.055, 0.055);
    let near = screen(&h, corner) + vec2(3.0, -2.0);
    let far = near + vec2(-120.0, -90.0);
    drag(&mut h, near, far);
    match h.state().scene().walls.last().unwrap().shape {
        WallShape::Segment { a, .. } => assert_eq!(a, corner, "snapped to the vertex"),
        ref other => panic!("a segment: {other:?}"),
    }
}

/// A polygon spec in the body form (as a saved state writes it) is selected and moved the same.
#[test]
fn a_body_form_polygon_is_selected_and_moved() {
    let _serial = serial();
    let mut scene = box_scene();
    scene.polygons[0] = PolygonSpec {
        vertices: vec![
            DVec2::new(-0.008, -0.003),
            DVec2::new(0.008, -0.003),
            DVec2::new(0.008, 0.003),
            DVec2::new(-0.008, 0.003),
        ],
        pos: Some(DVec2::new(0.05, 0.05)),
        angle: std::f64::consts::FRAC_PI_2,
        ..scene.polygons[0].clone()
    };
    let mut h = harness(scene);
    // Turned a quarter, the bar is tall: 7 mm above the centroid is inside, 7 mm aside is not.
    let inside = screen(&h, DVec2::new(0.05, 0.057));
    click_at(&mut h, inside);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(0));
    let aside = screen(&h, DVec2::new(0.057, 0.05));
    click_at(&mut h, aside);
    assert_eq!(h.state().tools.selection(), Selection::None);
    let at = screen(&h, DVec2::new(0.05, 0.055));
    let to = at + vec2(-30.0, 0.0);
    drag(&mut h, at, to);
    let moved = world(&h, to) - world(&h, at);
    assert_near(
        h.state().scene().polygons[0].pos.unwrap(),
        DVec2::new(0.05, 0.05) + moved,
        tiny(&h),
        "moved",
    );
}

/// A box with one listed square, a lattice of 12 random polygons and a Voronoi fill of 6
/// cells (generator entries), and a lattice of 8 discs beside them.
const GENERATED: &str = r#"{
  "version": 1,
  "gravity": [0, -9.81],
  "materials": {
    "sand": {"density": 2650, "kn": 1000000.0, "kt": 500000.0, "friction": 0.5, "restitution": 0.5}
  },
  "walls": [
    {"type": "polyline", "points": [[0, 0.1], [0, 0], [0.1, 0], [0.1, 0.1]],
     "material": "sand", "name": "box"}
  ],
  "polygons": [
    {"vertices": [[0.045, 0.075], [0.055, 0.075], [0.055, 0.085], [0.045, 0.085]],
     "material": "sand"}
  ],
  "polygon_generators": [
    {"kind": "dense", "n": 6, "m": 2, "origin": [0.006, 0.006], "size": [0.008, 0.01],
     "sides": [4, 7], "material": "sand", "seed": 4}
  ],
  "voronoi_fills": [
    {"rect": [[0.06, 0.03], [0.09, 0.05]], "cells": 6, "gap": 0.001, "seed": 2,
     "material": "sand"}
  ],
  "generators": [
    {"kind": "regular", "n": 4, "m": 2, "origin": [0.01, 0.04], "radius": [0.004, 0.004],
     "material": "sand", "seed": 1}
  ]
}"#;

/// Issue 18: a polygon made by a generator entry is selected by a click (its world index), and
/// the inspector's "Make generated particles single" writes the generators' polygons one by
/// one (one undo step; the same polygons in the same order), after which it is selected,
/// moved and deleted like a polygon placed by hand. A generator's disc the same, and a drag on
/// it before pans the view instead of moving (or indexing) a disc the document does not list.
#[test]
fn polygons_and_discs_of_generators_are_made_single_and_edited() {
    let _serial = serial();
    let mut h = harness(Scene::from_json(GENERATED).unwrap());
    let before = h.state_mut().shown();
    let n = before.polygons.len();
    assert!(
        n > 13,
        "the square, 12 lattice polygons and the fragments: {n}"
    );
    // Polygon 5 is the lattice's fifth; polygon n - 1 the last Voronoi fragment.
    for k in [5, n - 1] {
        let at = screen(&h, before.polygons.pos[k]);
        click_at(&mut h, at);
        assert_eq!(
            h.state().tools.selection(),
            Selection::Generated(Particle::Polygon(k)),
            "a click on generated polygon {k} selects it"
        );
    }
    click(&mut h, "Make generated particles single");
    assert_eq!(
        h.state().tools.selection(),
        Selection::Polygon(n - 1),
        "the fragment, now listed"
    );
    let s = h.state().scene().clone();
    assert_eq!(s.polygons.len(), n);
    assert!(s.polygon_generators.is_empty() && s.voronoi_fills.is_empty());
    assert_eq!(s.generators.len(), 1, "the discs' generator is left alone");
    assert_eq!(
        h.state().document().history().next_undo(),
        Some(format!("make {} generated polygons single", n - 1).as_str())
    );
    let after = h.state_mut().shown();
    assert_eq!(
        after.polygons.pos, before.polygons.pos,
        "the same polygons, in order"
    );
    for i in 0..n {
        assert_eq!(
            after.polygons.outline(i),
            before.polygons.outline(i),
            "polygon {i}"
        );
    }
    // Now a polygon of the document: moved by a drag, then deleted.
    h.run_steps(3);
    let c0 = centroid(&h, 5);
    let at = screen(&h, c0);
    let to = at + vec2(30.0, 20.0);
    drag(&mut h, at, to);
    assert_eq!(h.state().tools.selection(), Selection::Polygon(5));
    assert_near(
        centroid(&h, 5),
        c0 + (world(&h, to) - world(&h, at)),
        tiny(&h),
        "moved with the pointer",
    );
    press(&mut h, Key::Delete);
    assert_eq!(h.state().scene().polygons.len(), n - 1, "deleted");
    // Undo: the deletion, the move, then the generators are back.
    for _ in 0..3 {
        undo_key(&mut h);
    }
    let s = h.state().scene().clone();
    assert_eq!((s.polygons.len(), s.polygon_generators.len()), (1, 1));
    assert_eq!(s.voronoi_fills.len(), 1);

    // A generator's disc (after the one listed disc: none here, so disc 3 is the lattice's
    // fourth): a drag on it pans, a click selects it as generated.
    let disc = h.state_mut().shown().pos[3];
    let at = screen(&h, disc);
    let centre = h.state().view.camera.center;
    drag(&mut h, at, at + vec2(25.0, 0.0));
    assert_eq!(
        h.state().scene().discs.len(),
        0,
        "no disc written by a drag"
    );
    assert!(h.state().view.camera.center != centre, "the view panned");
    let at = screen(&h, disc);
    click_at(&mut h, at);
    assert_eq!(
        h.state().tools.selection(),
        Selection::Generated(Particle::Disc(3))
    );
    click(&mut h, "Make generated particles single");
    assert_eq!(h.state().tools.selection(), Selection::Disc(3));
    let s = h.state().scene().clone();
    assert_eq!((s.discs.len(), s.generators.len()), (8, 0));
    assert_eq!(s.discs[3].pos, disc, "the same disc");
    assert_eq!(
        s.polygon_generators.len(),
        1,
        "the polygons' generators left alone"
    );
}
