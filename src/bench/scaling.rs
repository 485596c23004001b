//! Throughput: scaling with N and its split by phase, detection by NBS against brute force,
//! the cost of a wide size ratio, the cost of each term on and off, and the race with LAMMPS.

use super::pile::{self, Pile};
use super::report::{Table, num};
use crate::sim::PhaseTimes;
use crate::sim::World;
use crate::sim::detect::Broad;
use crate::sim::detect::{Candidates, DetectInput, Nbs, brute_force};
use std::time::Instant;

/// Timed blocks per throughput figure; the median block is reported, with the spread.
const BLOCKS: u64 = 7;

/// A throughput measured several times: the median and the spread (particle-steps/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rate {
    /// The median.
    pub median: f64,
    /// The slowest.
    pub min: f64,
    /// The fastest.
    pub max: f64,
    /// How many figures.
    pub count: usize,
}

impl Rate {
    /// The median and spread of `rates` (NaN when empty).
    pub fn of(mut rates: Vec<f64>) -> Self {
        rates.sort_by(f64::total_cmp);
        let n = rates.len();
        if n == 0 {
            return Self {
                median: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
                count: 0,
            };
        }
        let median = if n % 2 == 1 {
            rates[n / 2]
        } else {
            0.5 * (rates[n / 2 - 1] + rates[n / 2])
        };
        Self {
            median,
            min: rates[0],
            max: rates[n - 1],
            count: n,
        }
    }
}

impl std::fmt::Display for Rate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.count == 0 {
            return write!(f, "-");
        }
        write!(
            f,
            "{} [{} - {}]",
            num(self.median),
            num(self.min),
            num(self.max)
        )
    }
}

/// Runs `steps` steps in [`BLOCKS`] timed blocks after a warm-up of a tenth of them (at least
/// 2 steps: caches, the thread pool, the first list sift), and returns the blocks' median and
/// spread of particle-steps per second.
pub(super) fn rate(w: &mut World, steps: u64) -> Rate {
    let per_block = warm_up(w, steps);
    Rate::of((0..BLOCKS).map(|_| block(w, per_block)).collect())
}

/// The warm-up of [`rate`] for a run of `steps` steps; returns the steps of each timed block.
fn warm_up(w: &mut World, steps: u64) -> u64 {
    w.advance((steps / 10).max(2)).expect("the pile runs");
    steps.div_ceil(BLOCKS).max(1)
}

/// One timed block of `steps` steps: particle-steps per second.
fn block(w: &mut World, steps: u64) -> f64 {
    let start = Instant::now();
    w.advance(steps).expect("the pile runs");
    w.discs().len() as f64 * steps as f64 / start.elapsed().as_secs_f64()
}

/// [`rate`]'s median.
pub(super) fn throughput(w: &mut World, steps: u64) -> f64 {
    rate(w, steps).median
}

/// Steps for about `budget` particle-steps, at least 10.
pub(super) fn steps_for(n: usize, budget: f64) -> u64 {
    ((budget / n as f64) as u64).max(10)
}

/// Scaling with N, split by phase. The sizes' timed blocks are interleaved (block 1 of every
/// N, then block 2...), so that a change of the machine's load in the course of the table
/// falls on every row alike, and each row's cost relative to the smallest N is the median
/// [min - max] of the ratios of blocks timed side by side.
pub fn scaling(pile: &Pile, sizes: &[usize], budget: f64) -> Table {
    let mut t = Table::new(
        "Scaling: the settled pile at growing N (one thread)",
        &format!(
            "pile from {}; LAMMPS's law, dt = 1e-6 s; a warm-up of a tenth of the steps, then seven timed blocks, \
             the sizes' blocks interleaved; particle-steps/s is the median [min - max] of the blocks, the cost relative \
             to the smallest N the median [min - max] of the ratios of blocks timed side by side; ns per \
             particle-step split by phase (detection is the neighbour list's rebuilds); \
             pairs/disc is the length of the neighbour list (skin 0.1 of the mean diameter), near/disc that of the \
             near lists the kernel evaluates at the last sift",
            pile.source
        ),
        &[
            "N",
            "steps",
            "particle-steps/s median [min - max]",
            "ns/particle-step",
            "relative to the smallest N",
            "detection ns",
            "forces ns",
            "integration ns",
            "contacts/disc",
            "pairs/disc",
            "near/disc",
            "list builds",
        ],
    );
    // Every world is built and warmed up first: the 1e6 world beside the others adds a tenth
    // to the memory, and the blocks can then alternate.
    let mut runs: Vec<(usize, u64, u64, World)> = sizes
        .iter()
        .map(|&n| {
            let (atoms, width) = pile.sized(n);
            let mut w = pile::world_direct(&atoms, width, Broad::Nbs);
            // At least 100 steps: the 1e6 row timed over 30 was not a figure that repeats.
            let steps = steps_for(n, budget).max(100);
            w.timing = Some(PhaseTimes::default());
            let per_block = warm_up(&mut w, steps);
            (n, steps, per_block, w)
        })
        .collect();
    let mut rates = vec![Vec::new(); runs.len()];
    for _ in 0..BLOCKS {
        for ((_, _, per_block, w), rates) in runs.iter_mut().zip(&mut rates) {
            rates.push(block(w, *per_block));
        }
    }
    let base = rates.first().cloned().unwrap_or_default();
    for ((n, steps, _, w), row) in runs.iter().zip(&rates) {
        let n = *n;
        let spread = Rate::of(row.clone());
        let relative = Rate::of(row.iter().zip(&base).map(|(r, b)| b / r).collect());
        let p = w.timing.unwrap_or_default();
        let per = |d: std::time::Duration| d.as_secs_f64() * 1e9 / (n as f64 * w.steps() as f64);
        t.row(vec![
            n.to_string(),
            steps.to_string(),
            spread.to_string(),
            num(1e9 / spread.median),
            format!(
                "{:.2} [{:.2} - {:.2}]",
                relative.median, relative.min, relative.max
            ),
            num(per(p.detection)),
            num(per(p.forces)),
            num(per(p.integration)),
            format!("{:.2}", w.contact_count() as f64 / n as f64),
            format!("{:.2}", w.neighbours().links().len() as f64 / n as f64),
            format!("{:.2}", w.neighbours().near_links() as f64 / n as f64),
            w.neighbours().builds().to_string(),
        ]);
    }
    t
}

fn detect_time(input: &DetectInput, brute: bool, repeats: usize) -> (f64, Candidates) {
    let mut nbs = Nbs::new();
    let mut out = Candidates::default();
    let start = Instant::now();
    for _ in 0..repeats {
        if brute {
            brute_force(input, &mut out);
        } else {
            nbs.detect(input, &mut out);
        }
    }
    (start.elapsed().as_secs_f64() / repeats as f64, out)
}

/// Detection alone: NBS against brute force on the pile, with the same candidate set.
pub fn detection(pile: &Pile, sizes: &[usize]) -> Table {
    let mut t = Table::new(
        "Detection: NBS against brute force",
        "time of one detection of the settled pile (discs and walls); the two sets are checked equal",
        &[
            "N",
            "NBS ns/disc",
            "brute force ns/disc",
            "brute / NBS",
            "same set",
        ],
    );
    for &n in sizes {
        let (atoms, width) = pile.sized(n);
        let w = pile::world(&pile::scene(&atoms, width, |_| {}));
        let input = w.detect_input(1e-6);
        let (a, mut ca) = detect_time(&input, false, 20);
        let (b, mut cb) = if n <= 10_000 {
            detect_time(&input, true, 1)
        } else {
            (f64::NAN, ca.clone())
        };
        ca.sort();
        cb.sort();
        t.row(vec![
            n.to_string(),
            num(a * 1e9 / n as f64),
            num(b * 1e9 / n as f64),
            num(b / a),
            if n <= 10_000 {
                (ca == cb).to_string()
            } else {
                "(brute force skipped)".into()
            },
        ]);
    }
    t
}

/// The cost of each term on and off, on the pile.
pub fn terms(pile: &Pile, n: usize, budget: f64) -> Table {
    use serde_json::json;
    let mut t = Table::new(
        "Model only what a scene needs: each term on and off",
        &format!("the settled pile of {n} discs; ns per particle-step"),
        &["scene", "ns/particle-step", "relative to the base"],
    );
    let (atoms, width) = pile.sized(n);
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let variants: Vec<(&str, Edit)> = vec![
        ("base (friction, walls, no damping)", Box::new(|_| {})),
        (
            "frictionless",
            Box::new(|v| v["materials"]["grain"]["friction"] = json!(0.0)),
        ),
        ("no walls", Box::new(|v| v["walls"] = json!([]))),
        (
            "local damping",
            Box::new(|v| v["settings"]["damping"] = json!({"kind": "local", "alpha": 0.7})),
        ),
        (
            "rolling resistance",
            Box::new(|v| v["materials"]["grain"]["rolling_friction"] = json!(0.1)),
        ),
    ];
    let mut base = None;
    let steps = steps_for(n, budget);
    for (name, edit) in &variants {
        let mut w = pile::world(&pile::scene(&atoms, width, |v| edit(v)));
        let ns = 1e9 / throughput(&mut w, steps);
        let b = *base.get_or_insert(ns);
        t.row(vec![name.to_string(), num(ns), format!("{:.2}", ns / b)]);
    }
    t
}
