//! The headless run loop shared by `sand run` and tests: steps a world to a goal, calling back
//! every K steps, and reports what it did.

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
    /// Discs.
    pub discs: usize,
    /// Contacts at the end.
    pub contacts: usize,
    /// Kinetic energy at the end (J).
    pub kinetic_energy: f64,
}

impl Summary {
    /// Particle-steps per second of wall-clock time.
    pub fn throughput(&self) -> f64 {
        self.discs as f64 * self.steps as f64 / self.wall_s.max(1e-12)
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "steps            {}", self.steps)?;
        writeln!(f, "simulated time   {:.6} s", self.time)?;
        writeln!(f, "wall time        {:.3} s", self.wall_s)?;
        writeln!(f, "particle-steps/s {:.3e}", self.throughput())?;
        writeln!(f, "discs            {}", self.discs)?;
        writeln!(f, "contacts         {}", self.contacts)?;
        write!(f, "kinetic energy   {:.6e} J", self.kinetic_energy)
    }
}

/// Steps between two calls of the progress callback.
pub const PROGRESS_EVERY: u64 = 256;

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
    mut settled: impl FnMut(&World) -> bool,
    mut on_frame: impl FnMut(&World, u64) -> Result<(), E>,
    mut on_progress: impl FnMut(u64),
) -> Result<Summary, E> {
    let start = Instant::now();
    let mut k = 0;
    while k < steps {
        // To the next frame or progress call, in one stretch ([`World::advance`]).
        let next = |every: u64| (k / every + 1) * every;
        let frame = if every > 0 { next(every) } else { u64::MAX };
        let to = next(PROGRESS_EVERY).min(frame).min(steps);
        world.advance(to - k)?;
        k = to;
        if every > 0 && k % every == 0 {
            on_frame(world, k)?;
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
        discs: world.discs().len(),
        contacts: world.contact_count(),
        kinetic_energy: world.discs().kinetic_energy(),
    })
}
