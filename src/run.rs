//! The run loop shared by `sand run`, the scripts, the GUI's runner and the tests: steps a
//! world to a goal in long stretches, calling back only where frames and samples fall, and
//! reports what it did.

use crate::sim::probes::Recorder;
use crate::sim::{SimError, World};
use std::time::Instant;

/// How far to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Goal {
    /// Until the simulated time reaches this (s).
    Time(f64),
    /// This many steps.
    Steps(u64),
}

impl Goal {
    /// Steps needed from `world`'s present time.
    pub fn steps_from(&self, world: &World) -> u64 {
        match *self {
            Goal::Steps(n) => n,
            Goal::Time(t) => ((t - world.time()) / world.settings().dt).ceil().max(0.0) as u64,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Steps done.
    pub steps: u64,
    /// Simulated time at the end (s).
    pub time: f64,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Processor seconds of the whole process over the same span, every thread's (`None`
    /// where the system does not tell, see [`process_cpu_seconds`]): on a loaded machine the
    /// wall clock counts the time other processes held the cores, this does not.
    pub cpu_s: Option<f64>,
    /// Discs.
    pub discs: usize,
    /// Polygons.
    pub polygons: usize,
    /// Contacts at the end.
    pub contacts: usize,
    /// Kinetic energy at the end (J), translational and rotational, of the discs and the
    /// polygons.
    pub kinetic_energy: f64,
}

impl Summary {
    /// Particle-steps (discs and polygons) per second of wall-clock time.
    pub fn throughput(&self) -> f64 {
        (self.discs + self.polygons) as f64 * self.steps as f64 / self.wall_s.max(1e-12)
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "steps            {}", self.steps)?;
        writeln!(f, "simulated time   {:.6} s", self.time)?;
        writeln!(f, "wall time        {:.3} s", self.wall_s)?;
        writeln!(f, "particle-steps/s {:.3e}", self.throughput())?;
        if let Some(cpu) = self.cpu_s {
            writeln!(f, "cpu time         {cpu:.3} s")?;
        }
        writeln!(f, "discs            {}", self.discs)?;
        writeln!(f, "polygons         {}", self.polygons)?;
        writeln!(f, "contacts         {}", self.contacts)?;
        write!(f, "kinetic energy   {:.6e} J", self.kinetic_energy)
    }
}

/// Processor seconds used so far by every thread of this process, from Linux's
/// `/proc/self/task/*/schedstat` (the first field: nanoseconds on a processor); `None`
/// elsewhere. A thread that ended before the call is not counted, so a span measured with it
/// must keep its threads (a run's pool does).
pub fn process_cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let path = task.ok()?.path().join("schedstat");
        // A thread may end between the listing and the read: it is left out.
        if let Ok(text) = std::fs::read_to_string(path) {
            ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
        }
    }
    Some(ns as f64 * 1e-9)
}

/// Steps between two calls of the progress callback.
pub const PROGRESS_EVERY: u64 = 256;

/// Where a run's stretches of [`World::advance`] end: at the multiples of each period (0:
/// none) counted from `origin` steps. A period is what the caller does between stretches
/// (frames, probe samples, a look at a stop flag); the progress calls cut them too.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cuts<'a> {
    /// The periods, in steps.
    pub periods: &'a [u64],
    /// The step count the periods are counted from: 0 counts them from the run's start,
    /// [`World::steps`] from the world's first step.
    pub origin: u64,
}

impl Cuts<'_> {
    /// The first cut after `at` (origin-relative), or `u64::MAX`.
    fn next(&self, at: u64) -> u64 {
        self.periods
            .iter()
            .filter(|&&p| p > 0)
            .map(|&p| (at / p + 1) * p)
            .min()
            .unwrap_or(u64::MAX)
    }

    /// True when origin-relative `at` ends one of the periods.
    fn cuts_at(&self, at: u64) -> bool {
        self.periods.iter().any(|&p| p > 0 && at.is_multiple_of(p))
    }
}

/// Runs `world` for `steps` steps. After each multiple of `every` steps (if `every > 0`) it
/// calls `on_frame(world, step)`, which may stop the run by returning an error; every
/// [`PROGRESS_EVERY`] steps and at the end it calls `on_progress(step)`.
pub fn run<E: From<SimError>>(
    world: &mut World,
    steps: u64,
    every: u64,
    on_frame: impl FnMut(&World, u64) -> Result<(), E>,
    on_progress: impl FnMut(u64),
) -> Result<Summary, E> {
    run_until(world, steps, every, |_| false, on_frame, on_progress)
}

/// [`run`], ending early once `settled(world)` holds, looked at every [`PROGRESS_EVERY`]
/// steps (e.g. the unbalanced-force ratio below a bound); the summary counts the steps done.
pub fn run_until<E: From<SimError>>(
    world: &mut World,
    steps: u64,
    every: u64,
    settled: impl FnMut(&World) -> bool,
    on_frame: impl FnMut(&World, u64) -> Result<(), E>,
    on_progress: impl FnMut(u64),
) -> Result<Summary, E> {
    let cuts = Cuts {
        periods: &[every],
        origin: 0,
    };
    run_cut(world, steps, cuts, settled, on_frame, on_progress)
}

/// The stepping loop of every run (`sand run`, `sand script --run`, Lua's `sand.run`, the
/// GUI's runner): `steps` steps in stretches of [`World::advance`], cut only where `cuts`
/// falls (then `on_cut(world, step)` is called, `step` counted from the run's start; it may
/// stop the run by returning an error) and every [`PROGRESS_EVERY`] steps (`on_progress(step)`,
/// then `settled(world)`, which ends the run early when it holds). What must see every step
/// (a wall's impulse, [`World::wall_impulse`]) is summed inside the core's pass. The stretches
/// give the bits of one step at a time.
pub fn run_cut<E: From<SimError>>(
    world: &mut World,
    steps: u64,
    cuts: Cuts<'_>,
    mut settled: impl FnMut(&World) -> bool,
    mut on_cut: impl FnMut(&World, u64) -> Result<(), E>,
    mut on_progress: impl FnMut(u64),
) -> Result<Summary, E> {
    let start = Instant::now();
    let cpu = process_cpu_seconds();
    let mut k = 0;
    while k < steps {
        // To the next cut or progress call, in one stretch.
        let cut = cuts.next(cuts.origin + k).saturating_sub(cuts.origin);
        let progress = (k / PROGRESS_EVERY + 1) * PROGRESS_EVERY;
        let to = progress.min(cut).min(steps);
        world.advance(to - k)?;
        k = to;
        if cuts.cuts_at(cuts.origin + k) {
            on_cut(world, k)?;
        }
        if k % PROGRESS_EVERY == 0 {
            on_progress(k);
            if settled(world) {
                break;
            }
        }
    }
    on_progress(k);
    Ok(Summary {
        steps: k,
        time: world.time(),
        wall_s: start.elapsed().as_secs_f64(),
        cpu_s: cpu.zip(process_cpu_seconds()).map(|(a, b)| b - a),
        discs: world.discs().len(),
        polygons: world.polygons().len(),
        contacts: world.contact_count(),
        kinetic_energy: world.discs().kinetic_energy() + world.polygons().kinetic_energy(),
    })
}

/// A run's probes: sampled every `every` steps (counted as the run's [`Cuts`] count them).
#[derive(Debug)]
pub struct Probing<'a> {
    /// Where the samples go.
    pub recorder: &'a mut Recorder,
    /// Steps between two samples (at least 1).
    pub every: u64,
}

impl Probing<'_> {
    /// At the end of a stretch that reached `at` steps (origin-relative): a sample when `at` is
    /// one of `every`'s multiples, the walls' impulses taken from the World's own sums.
    pub fn at(&mut self, world: &World, at: u64) {
        if at.is_multiple_of(self.every.max(1)) {
            self.recorder.sample_stretch(world);
        }
    }
}
