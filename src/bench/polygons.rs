//! The polygons' rows of `sand bench --polygons`: the cost per particle-step of a settled pile
//! of polygons of 4 to 8 sides against a settled pile of discs of the same N, law and step,
//! and the polygons' scaling from 1e3 to 1e5.
//!
//! Both piles go through the users' path: a scene document (a lattice generator, a box of
//! three planes) built by `scene::build_with` as `sand run` builds it, settled, stilled under
//! local damping, captured as a saved state (`scene::state::capture`, what `--final` writes), tiled
//! side by side for larger N, and built again from that document without the damping. The
//! polygons are the lattice's random convex polygons (4 to 8 sides, axis ratio 1 to 1.3,
//! bounding diameter 1.8 to 2.2 mm, rounding 0.15 mm); the discs are the same lattice's discs
//! (diameter 1.8 to 2.2 mm). One law for both: kn 1e6 N/m, kt 2/7 kn, restitution 0.5,
//! friction 0.5, density 2500, dt 1e-6 s.

use super::report::{Table, num};
use super::scaling::Rate;
use crate::scene::{Scene, build_with, state};
use crate::sim::World;
use serde_json::{Value, json};
use std::time::Instant;

/// Lattice columns and rows of the settled tile (950 particles: the dense lattice's odd rows
/// hold one fewer).
const COLUMNS: usize = 38;
/// Rows of the tile.
const ROWS: usize = 25;
/// Width of the tile's box (m): 38 sites of 2.2 mm and the odd rows' half shift.
const WIDTH: f64 = 0.092;
/// Simulated time the tile falls and settles for (s): about the fall of its top row and the
/// bounces after it.
const SETTLE_S: f64 = 0.1;
/// Simulated time it is then stilled for under local damping (s).
const CALM_S: f64 = 0.01;
/// Timed blocks per figure; the median is reported with the spread.
const BLOCKS: usize = 7;

/// Which particles a pile is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Random convex polygons of 4 to 8 sides.
    Polygons,
    /// Discs of the same lattice.
    Discs,
}

/// The lattice scene of a tile before it settles, with local damping when `settling`.
pub fn lattice_scene(kind: Kind, settling: bool) -> Scene {
    let lattice = json!({"kind": "dense", "n": COLUMNS, "m": ROWS, "origin": [0.0011, 0.0011],
                         "material": "grain", "seed": 7});
    let mut v = base_scene(WIDTH);
    match kind {
        Kind::Polygons => {
            let mut g = lattice;
            g["size"] = json!([0.0018, 0.0022]);
            g["sides"] = json!([4, 8]);
            g["elongation"] = json!([1.0, 1.3]);
            g["rounding"] = json!(1.5e-4);
            v["polygon_generators"] = json!([g]);
        }
        Kind::Discs => {
            let mut g = lattice;
            g["radius"] = json!([0.0009, 0.0011]);
            v["generators"] = json!([g]);
        }
    }
    if settling {
        v["settings"]["damping"] = json!({"kind": "local", "alpha": 0.7});
    }
    serde_json::from_value(v).expect("the polygon bench's lattice parses")
}

/// The law, the step and the box of `width`: floor and two side planes.
fn base_scene(width: f64) -> Value {
    json!({
        "version": 1, "gravity": [0.0, -9.81],
        "settings": {"dt": 1e-6, "max_initial_overlap": 1.0},
        "materials": {"grain": {"density": 2500.0, "kn": 1e6, "kt": 1e6 * 2.0 / 7.0,
                                "friction": 0.5, "restitution": 0.5}},
        "walls": [
            {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "grain"},
            {"type": "plane", "point": [0.0, 0.0], "normal": [1.0, 0.0], "material": "grain"},
            {"type": "plane", "point": [width, 0.0], "normal": [-1.0, 0.0], "material": "grain"}
        ]
    })
}

/// The settled tile of `kind`: the lattice run for [`SETTLE_S`] (the fall and the first
/// bounces), then for [`CALM_S`] under local damping (what rattles is stilled), captured as a
/// saved state each time, the damping taken off.
pub fn settled_tile(kind: Kind) -> Scene {
    let run = |scene: &Scene, time: f64| {
        let mut w = build_with(scene, super::kernel()).expect("the polygon bench's tile builds");
        let steps = (time / w.settings().dt).round() as u64;
        w.advance(steps).expect("the polygon bench's tile settles");
        state::capture(scene, &w)
    };
    let mut fallen = run(&lattice_scene(kind, false), SETTLE_S);
    fallen.settings = lattice_scene(kind, true).settings;
    let mut calm = run(&fallen, CALM_S);
    calm.settings = lattice_scene(kind, false).settings;
    calm
}

/// `tile` (a settled saved state) with `n` particles: copies side by side (the right wall
/// moved to the last copy's side), or its lowest `n`. The contact histories are dropped (a
/// copy's would need its indices moved): the warm-up rebuilds them.
pub fn tiled(tile: &Scene, n: usize) -> Scene {
    let mut v = serde_json::to_value(tile).expect("a scene serialises");
    let key = if tile.polygons.is_empty() {
        "discs"
    } else {
        "polygons"
    };
    let mut items: Vec<Value> = v[key].as_array().cloned().unwrap_or_default();
    let height = |p: &Value| p["pos"][1].as_f64().unwrap_or(0.0);
    items.sort_by(|a, b| height(a).total_cmp(&height(b)));
    let count = items.len().max(1);
    let copies = n.div_ceil(count).max(1);
    let mut out = Vec::with_capacity(n);
    'fill: for c in 0..copies {
        for p in &items {
            if out.len() == n {
                break 'fill;
            }
            let mut p = p.clone();
            if let Some(x) = p["pos"][0].as_f64() {
                p["pos"][0] = json!(x + c as f64 * WIDTH);
            }
            out.push(p);
        }
    }
    v[key] = Value::Array(out);
    v["walls"][2]["point"][0] = json!(copies as f64 * WIDTH);
    if let Some(o) = v.as_object_mut() {
        o.remove("state");
    }
    serde_json::from_value(v).expect("a tiled pile parses")
}

/// The world of a pile document, as `sand run` builds it.
fn world(scene: &Scene) -> World {
    build_with(scene, super::kernel()).expect("the polygon bench's pile builds")
}

/// Particles of a world: its polygons, or its discs without polygons.
fn particles(w: &World) -> usize {
    if w.polygons().is_empty() {
        w.discs().len()
    } else {
        w.polygons().len()
    }
}

/// One timed block of `steps` steps: particle-steps per second.
fn block(w: &mut World, steps: u64) -> f64 {
    let start = Instant::now();
    w.advance(steps).expect("the polygon bench's pile runs");
    particles(w) as f64 * steps as f64 / start.elapsed().as_secs_f64()
}

/// Warm-up (a tenth of the steps, at least 200: the tangential histories the tiling dropped
/// build up again, the list),
/// then [`BLOCKS`] timed blocks of each world in turn (interleaved, so that a change of the
/// machine's load falls on all alike): each world's median and spread.
fn interleaved(worlds: &mut [World], steps: u64) -> Vec<Rate> {
    let per_block = steps.div_ceil(BLOCKS as u64).max(1);
    for w in worlds.iter_mut() {
        w.advance((steps / 10).max(200))
            .expect("the polygon bench's pile runs");
    }
    let mut rates = vec![Vec::new(); worlds.len()];
    for _ in 0..BLOCKS {
        for (w, r) in worlds.iter_mut().zip(&mut rates) {
            r.push(block(w, per_block));
        }
    }
    rates.into_iter().map(Rate::of).collect()
}

/// Contact points per particle of a world (polygon contact points per polygon; disc-disc and
/// disc-wall contacts per disc).
fn contacts_per(w: &World) -> f64 {
    let n = particles(w).max(1) as f64;
    if w.polygons().is_empty() {
        w.contact_count() as f64 / n
    } else {
        w.polygon_contacts().len() as f64 / n
    }
}

/// Steps for about `budget` particle-steps, at least 30.
fn steps_for(n: usize, budget: f64) -> u64 {
    ((budget / n as f64) as u64).max(30)
}

/// The tables: polygons against discs at each N of `pair_sizes`, the polygons' scaling over
/// `sizes`, and the race with LAMMPS's rounded polygons at [`RACE_N`] (LAMMPS run when
/// `lammps`); `budget` particle-steps per figure.
pub fn tables(
    pair_sizes: &[usize],
    sizes: &[usize],
    budget: f64,
    lammps: bool,
    mut progress: impl FnMut(&str) + Send,
) -> Vec<Table> {
    let mut race_slot = Vec::new();
    progress("polygons: settling the tiles");
    let tiles = [
        (Kind::Polygons, settled_tile(Kind::Polygons)),
        (Kind::Discs, settled_tile(Kind::Discs)),
    ];
    progress("polygons against discs");
    let mut against = Table::new(
        "Polygons against discs: the settled pile (one thread)",
        &format!(
            "a pile of {} random convex polygons of 4 to 8 sides (axis ratio 1 to 1.3, \
             bounding diameter 1.8 to 2.2 mm, rounding 0.15 mm) and one of discs (diameter 1.8 \
             to 2.2 mm) from the same dense lattice, each settled for {SETTLE_S} s and stilled for \
             {CALM_S} s under local damping, saved as a state and tiled side by side, then run without damping \
             through the scene document (as `sand run`); kn 1e6 N/m, kt 2/7 kn, e 0.5, mu \
             0.5, dt 1e-6 s; a warm-up of a tenth of the steps, then seven timed blocks of \
             each pile in turn; the median [min - max] of particle-steps/s",
            tiles[0].1.polygons.len()
        ),
        &[
            "N",
            "steps",
            "polygon-steps/s median [min - max]",
            "disc-steps/s median [min - max]",
            "ns/polygon-step",
            "ns/disc-step",
            "polygon / disc",
            "contact points/polygon",
            "contacts/disc",
        ],
    );
    for &n in pair_sizes {
        let mut worlds: Vec<World> = tiles.iter().map(|(_, t)| world(&tiled(t, n))).collect();
        let steps = steps_for(n, budget);
        let rates = interleaved(&mut worlds, steps);
        let (p, d) = (rates[0], rates[1]);
        against.row(vec![
            n.to_string(),
            steps.to_string(),
            p.to_string(),
            d.to_string(),
            num(1e9 / p.median),
            num(1e9 / d.median),
            format!("{:.2}", d.median / p.median),
            format!("{:.2}", contacts_per(&worlds[0])),
            format!("{:.2}", contacts_per(&worlds[1])),
        ]);
    }
    progress("polygons: the race with LAMMPS's body/rounded/polygon");
    tables_out_race(&mut race_slot, &tiles[0].1, RACE_N, budget, lammps);
    progress("polygon scaling");
    let mut scaling = Table::new(
        "Polygon scaling: the settled pile of polygons at growing N (one thread)",
        "the pile of the table above tiled to N; the median [min - max] of seven timed blocks \
         after a warm-up of a tenth of the steps",
        &[
            "N",
            "steps",
            "polygon-steps/s median [min - max]",
            "ns/polygon-step",
            "relative to the smallest N",
            "contact points/polygon",
            "pairs/polygon",
            "list builds",
        ],
    );
    let mut base = None;
    for &n in sizes {
        let mut w = world(&tiled(&tiles[0].1, n));
        let steps = steps_for(n, budget);
        let rate = interleaved(std::slice::from_mut(&mut w), steps)[0];
        let ns = 1e9 / rate.median;
        let b = *base.get_or_insert(ns);
        let list = w.polygon_list();
        let [pairs, discs, walls] = list.counts();
        scaling.row(vec![
            n.to_string(),
            steps.to_string(),
            rate.to_string(),
            num(ns),
            format!("{:.2}", ns / b),
            format!("{:.2}", contacts_per(&w)),
            format!("{:.2}", (pairs + discs + walls) as f64 / n as f64),
            list.builds().to_string(),
        ]);
    }
    let mut out = vec![against, scaling];
    out.extend(race_slot);
    out
}

/// Polygons of the race with LAMMPS.
pub const RACE_N: usize = 1_000;

/// LAMMPS runs per figure (each a whole run; the median is reported with the spread).
const LAMMPS_RUNS: usize = 3;

/// The race's table into `slot`: the settled pile tiled to `n` polygons, for about `budget`
/// particle-steps ([`race`]).
fn tables_out_race(slot: &mut Vec<Table>, tile: &Scene, n: usize, budget: f64, lammps: bool) {
    slot.push(race(&tiled(tile, n), steps_for(n, budget), lammps));
}

/// The race with LAMMPS on the pile `scene`: sand (one thread, a warm-up, then seven timed
/// blocks) and LAMMPS's `body/rounded/polygon` (the pile exported by `sand export lammps`, one
/// rank, [`LAMMPS_RUNS`] runs) for `steps` steps each (rounded up to whole blocks, so that
/// sand times as many steps as LAMMPS runs). LAMMPS runs only when `lammps` is set and `lmp`
/// is found. Each row's N and steps are what that code ran: sand's from its world, LAMMPS's
/// from its own output (the atoms of its group `particles`, the steps of its loop); what
/// differs is the export's own list.
pub fn race(scene: &Scene, steps: u64, lammps: bool) -> Table {
    let steps = steps.div_ceil(BLOCKS as u64) * BLOCKS as u64;
    let mut w = world(scene);
    let n = particles(&w);
    // The export of the pile as built, before sand runs it.
    let export = crate::io::lammps_export::export(
        scene,
        &w,
        &crate::io::lammps_export::ExportOptions {
            duration_s: steps as f64 * w.settings().dt,
            dump_every: steps.max(1),
        },
    );
    let sand = interleaved(std::slice::from_mut(&mut w), steps)[0];
    let differs = match &export {
        Ok(e) => e.differences().join("; "),
        Err(e) => format!("the export failed: {e}"),
    };
    let lmp = match (&export, lammps) {
        (Ok(e), true) => lammps_run(e),
        _ => None,
    };
    let mut t = Table::new(
        "Side by side with LAMMPS: the settled pile of polygons (one core each)",
        &format!(
            "the pile of the tables above (random convex polygons of 4 to 8 sides), exported by \
             `sand export lammps` as LAMMPS BODY particles (atom_style body rounded/polygon, \
             pair_style body/rounded/polygon: the same cores, rounding, masses and inertias, kn \
             per contact; the floor and side walls chains of frozen rods) and run for the same \
             steps; sand's figure the median [min - max] of seven timed blocks after a warm-up, \
             LAMMPS's of {LAMMPS_RUNS} runs (particle-steps/s from its loop time, the rods not \
             counted); N and steps as each code reports them. What differs (the export's \
             DIFFERS lines, docs/polygons.md, LAMMPS): {differs}"
        ),
        &[
            "code",
            "N",
            "steps",
            "particle-steps/s median [min - max]",
            "sand / LAMMPS",
            "how",
        ],
    );
    let ratio = lmp.as_ref().map_or("-".into(), |l| {
        format!("{:.2}", sand.median / l.rate.median)
    });
    t.row(vec![
        "sand".into(),
        n.to_string(),
        steps.to_string(),
        sand.to_string(),
        ratio,
        "measured in this run, one thread".into(),
    ]);
    let cell = |f: &dyn Fn(&LammpsRun) -> String| lmp.as_ref().map_or("-".into(), f);
    t.row(vec![
        "LAMMPS body/rounded/polygon".into(),
        cell(&|l| l.particles.to_string()),
        cell(&|l| l.steps.to_string()),
        cell(&|l| l.rate.to_string()),
        "1".into(),
        match lmp {
            Some(_) => "measured in this run, one rank".into(),
            None if lammps => "lmp not found or failed".into(),
            None => "not run (sand bench --polygons --lammps runs it)".into(),
        },
    ]);
    t
}

/// What LAMMPS ran, from its screen output.
struct LammpsRun {
    /// Particle-steps/s over the runs.
    rate: Rate,
    /// Atoms of its group `particles` (the polygons and discs, not the rods).
    particles: usize,
    /// Steps of its loop.
    steps: u64,
}

/// [`LAMMPS_RUNS`] runs of `lmp` on one rank of `export` in a scratch folder; `None` when
/// `lmp` is absent or a run fails.
fn lammps_run(export: &crate::io::lammps_export::Export) -> Option<LammpsRun> {
    let dir = std::env::temp_dir().join(format!("sand-bench-polygons-{}", std::process::id()));
    export.write(&dir).ok()?;
    let mut rates = Vec::new();
    let mut ran = None;
    for _ in 0..LAMMPS_RUNS {
        let out = std::process::Command::new("lmp")
            .args(["-in", "in.sand", "-log", "none", "-nocite"])
            .current_dir(&dir)
            .output()
            .ok()?;
        let text = String::from_utf8_lossy(&out.stdout);
        let (secs, steps) = loop_line(&text)?;
        let particles = group_atoms(&text, "particles")?;
        rates.push(particles as f64 * steps as f64 / secs);
        ran = Some((particles, steps));
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (particles, steps) = ran?;
    Some(LammpsRun {
        rate: Rate::of(rates),
        particles,
        steps,
    })
}

/// The seconds and steps of LAMMPS's last "Loop time of T on P procs for S steps with A
/// atoms".
fn loop_line(text: &str) -> Option<(f64, u64)> {
    let line = text.lines().rev().find(|l| l.starts_with("Loop time of"))?;
    let w: Vec<&str> = line.split_whitespace().collect();
    Some((w.get(3)?.parse().ok()?, w.get(8)?.parse().ok()?))
}

/// The atoms LAMMPS counted in group `name` ("N atoms in group NAME").
fn group_atoms(text: &str, name: &str) -> Option<usize> {
    let tail = format!("atoms in group {name}");
    let line = text.lines().find(|l| l.trim().ends_with(&tail))?;
    line.split_whitespace().next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tiling keeps the particles, moves the copies by the tile's width and the right
    /// wall to the last copy, and cuts to the lowest when fewer are asked for.
    #[test]
    fn tiles_side_by_side_and_cuts_lowest() {
        let tile = lattice_scene(Kind::Polygons, false);
        let w = world(&tile);
        let saved = state::capture(&tile, &w);
        let n = saved.polygons.len();
        let two = tiled(&saved, 2 * n - 3);
        assert_eq!(two.polygons.len(), 2 * n - 3);
        assert!(two.state.is_none());
        let right = two
            .polygons
            .iter()
            .map(|p| p.pos.unwrap().x)
            .fold(f64::MIN, f64::max);
        assert!(right > WIDTH && right < 2.0 * WIDTH, "{right}");
        let built = world(&two);
        assert_eq!(built.polygons().len(), 2 * n - 3);
        let few = tiled(&saved, 10);
        let top = few
            .polygons
            .iter()
            .map(|p| p.pos.unwrap().y)
            .fold(f64::MIN, f64::max);
        let lowest = saved
            .polygons
            .iter()
            .map(|p| p.pos.unwrap().y)
            .fold(f64::MAX, f64::min);
        assert!(
            top < lowest + 0.003,
            "the lowest row: {top} against {lowest}"
        );
    }
}
