//! `sand bench`: speed against error, scaling, size ratio, the cost of each term, and the race
//! with LAMMPS. Tables are printed as Markdown and written as CSV and Markdown.

mod accuracy;
pub mod pile;
pub mod polygons;
pub mod race;
pub mod report;
mod scaling;
mod sizes;
pub mod users;

use crate::sim::Kernel;
use report::Table;

/// What to run.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// A short version (under two minutes on this machine).
    pub quick: bool,
    /// Largest N of the scaling table (the full bench: 1e6; quick: 1e4).
    pub max_n: usize,
    /// Run LAMMPS too, if installed (`lmp`, and `mpirun` for two ranks).
    pub lammps: bool,
    /// The hot loops' kernels of every world the bench builds (the CLI's `SAND_LANES`).
    pub kernel: Kernel,
}

/// The kernel of [`Options::kernel`], set by [`run`] for the worlds its tables build (a
/// setting of the whole bench, as the thread count of its pools is).
static KERNEL: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The kernel the bench's worlds take.
fn kernel() -> Kernel {
    if KERNEL.load(std::sync::atomic::Ordering::Relaxed) {
        Kernel::Portable
    } else {
        Kernel::Auto
    }
}

/// What `sand bench --issue19` runs (the figures of issue 19, in one command).
#[derive(Clone, Copy, Debug)]
pub struct Issue19 {
    /// Run LAMMPS beside sand (`lmp`, `mpirun`).
    pub lammps: bool,
    /// Steps of the flowing case (the issue's: 100,000).
    pub flow_steps: u64,
    /// Steps of the settled pile.
    pub pile_steps: u64,
    /// Interleaved runs of the pile per code (the flow runs once: it is not a steady state).
    pub repeats: usize,
    /// Largest N of the scaling table.
    pub max_n: usize,
}

impl Default for Issue19 {
    fn default() -> Self {
        Self {
            lammps: true,
            flow_steps: 100_000,
            pile_steps: 10_000,
            repeats: 3,
            max_n: 1_000_000,
        }
    }
}

/// The tables of issue 19: the users' path against LAMMPS (pile and flow, 1 and 2 cores),
/// `sand run` against the bench, the skins, the threads, the scaling from 1e3 to 1e6.
pub fn issue19(o: Issue19, mut progress: impl FnMut(&str) + Send) -> Vec<Table> {
    let pile = pile::reference();
    // The skins' runs from 0.04 s of flow, 5,000 steps each with the defaults; the threads'
    // and scaling's budget of particle-steps that of the pile's run (1e8 by default: the 1e6
    // row over 100 steps).
    let (skin_warm, skin_steps) = (o.flow_steps * 2 / 5, (o.flow_steps / 20).max(100));
    let budget = o.pile_steps as f64 * 1e4;
    let mut tables = Vec::new();
    progress("users' path against LAMMPS");
    tables.push(users::race(
        &pile,
        &[
            (users::Case::Pile, o.pile_steps, o.repeats),
            (users::Case::Flow, o.flow_steps, 1),
        ],
        o.lammps,
    ));
    progress("sand run against the bench");
    tables.push(users::run_vs_bench(&pile, o.pile_steps, o.repeats));
    progress("skins");
    tables.push(race::with_threads(1, || {
        users::skins(
            &pile,
            &[0.05, 0.1, 0.2, 0.4, 0.7, 1.0],
            skin_warm,
            skin_steps,
        )
    }));
    progress("threads");
    tables.push(race::threads(&pile, &[10_000, 100_000], budget));
    progress("scaling");
    let sizes: Vec<usize> = [1_000, 10_000, 100_000, 1_000_000]
        .into_iter()
        .filter(|&n| n <= o.max_n)
        .collect();
    tables.push(race::with_threads(1, || {
        scaling::scaling(&pile, &sizes, budget)
    }));
    tables
}

/// Runs the bench, calling `progress` with the title of each table as it starts. Every table
/// but the threads' and the race's runs on one thread.
pub fn run(opts: Options, mut progress: impl FnMut(&str) + Send) -> Vec<Table> {
    KERNEL.store(
        opts.kernel == Kernel::Portable,
        std::sync::atomic::Ordering::Relaxed,
    );
    let pile = pile::reference();
    let sizes: Vec<usize> = [1_000, 10_000, 100_000, 1_000_000]
        .into_iter()
        .filter(|&n| n <= opts.max_n)
        .collect();
    let budget = if opts.quick { 2e6 } else { 3e7 };
    let mut tables = race::with_threads(1, || {
        let mut tables = Vec::new();
        progress("speed against error");
        tables.extend(accuracy::tables(opts.quick));
        progress("scaling");
        tables.push(scaling::scaling(&pile, &sizes, budget));
        progress("detection");
        let small: Vec<usize> = sizes.iter().copied().filter(|&n| n <= 100_000).collect();
        tables.push(scaling::detection(&pile, &small));
        progress("size ratio");
        let (n, steps) = if opts.quick {
            (10_000, 50)
        } else {
            (100_000, 100)
        };
        tables.push(sizes::size_ratio(opts.max_n.min(n), steps));
        progress("terms");
        tables.push(scaling::terms(&pile, opts.max_n.min(10_000), budget));
        tables
    });
    progress("threads");
    let big: Vec<usize> = sizes.iter().copied().filter(|&n| n >= 10_000).collect();
    tables.push(race::threads(
        &pile,
        if big.is_empty() { &sizes } else { &big },
        budget,
    ));
    progress("memory");
    tables.push(race::memory(&[*sizes.last().unwrap_or(&1_000)]));
    progress("LAMMPS");
    let steps = if opts.quick { 500 } else { 10_000 };
    tables.push(race::lammps(&pile, steps, opts.lammps));
    tables
}

/// What `sand bench --polygons` runs (issue 18's rows): the settled pile of polygons against
/// discs of the same N (1e3 and 1e4), and the polygons' scaling from 1e3 to `max_n` (at most
/// 1e5), and the race with LAMMPS's rounded polygons (run when `lammps`), all on one thread;
/// `quick` takes a tenth of the steps.
pub fn polygon_tables(
    max_n: usize,
    quick: bool,
    lammps: bool,
    progress: impl FnMut(&str) + Send,
) -> Vec<Table> {
    let sizes: Vec<usize> = [1_000, 10_000, 100_000]
        .into_iter()
        .filter(|&n| n <= max_n.max(1_000))
        .collect();
    let pairs: Vec<usize> = sizes.iter().copied().filter(|&n| n <= 10_000).collect();
    let budget = if quick { 1e6 } else { 1e7 };
    race::with_threads(1, || {
        polygons::tables(&pairs, &sizes, budget, lammps, progress)
    })
}
