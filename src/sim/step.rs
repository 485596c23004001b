//! The DEM step, in the order of SAND's cycle: velocity Verlet with rotation around the
//! contact detection and the contact laws.
//!
//! 1. **Integrate** (first half): `v += a dt/2`, `x += v dt` (and the same for spin), with the
//!    velocities predicted to the new time, `v + a dt/2`, written for the pair loop
//!    ([`crate::sim::integrate`]);
//! 2. **Walls** placed at the new time ([`crate::sim::walls`]);
//! 3. **Detect**: the Verlet list rebuilt if it may miss a pair ([`crate::sim::detect`]);
//! 4. **Laws**: the forces of every disc-disc pair of the list and every disc-wall contact,
//!    with the predicted velocities, so that the dashpot and the tangential spring see the
//!    velocity of the instant, then damping ([`crate::sim::laws`], `forces`);
//! 5. **Integrate** (second half): `v += a dt/2` with the new forces.
//!
//! [`World::advance`] runs many steps with each step's second half kick and the next one's
//! drift in one pass over the discs (the same operations, so the same bits).
//!
//! The loops over discs and over pairs run on rayon's threads. Each pair's force is computed
//! on its own and the forces are summed into the discs in one fixed order (pairs sorted by
//! `(i, j)`), so the result is the same to the bit whatever the number of threads.

use crate::sim::error::{Divergence, SimError};
use crate::sim::integrate::{self, Bounds, Fault};
use crate::sim::world::World;
use glam::DVec2;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Fewest discs for which [`World::advance`] keeps the pool's threads hot: below it the loops
/// stay on one thread (the pair loop's `PARALLEL_MIN` links, the drift's chunk).
const HOT_MIN: usize = 2048;

/// How long a spinner of [`hot`] waits with nothing to do before it leaves its thread to
/// rayon's sleep: above the serial work of a step, the list's rebuild included (done on one
/// thread: some 5 ms at 1e4 discs; where it takes longer, steps are long enough that a wake-up
/// costs little), and the bound on the stall when two runs share the pool and a spinner of one
/// sits on the stack above a job the other waits for (a spinner that never gave up would wait
/// for ever there).
const HOT_IDLE_MAX: std::time::Duration = std::time::Duration::from_millis(20);

/// Runs `f` on a worker of rayon's pool with every other worker kept awake until it returns.
///
/// A step has a few parallel phases (the drift, the pair loop) with short serial work between
/// them (the walls, the settling of the cut, the list's checks). An idle rayon worker yields
/// some 33 times and then sleeps on a futex; at 1e4 discs a phase lasts some 100 us, and
/// waking a sleeping worker (a futex, an IPI to a halted vCPU) takes a good part of that, so
/// the first thread had done the second one's half before it came: two threads ran at 1.03x
/// one (counted: 6 futex calls and 15 `sched_yield` per step). Here each other worker runs a
/// member of a [`Team`]: it claims its own part of each phase (the drift's chunk, the pair
/// loop's part of the list: the same discs in every phase and step, so they stay in its
/// core's cache, where rayon's stealing let the owner take the second half whenever the thief
/// was late), and between phases takes any pending job of the pool (`rayon::yield_now`, for
/// the loops left to rayon) and polls again, as an MPI rank does. The parts are the ones
/// rayon's loops had, so are the bits. Called off the pool (`sand run`'s main thread, the
/// GUI's runner), the whole of `f` moves onto a worker once, instead of each phase being
/// injected and waited for.
///
/// A waiter (a member between phases, the owner on a member's part) polls in place for
/// [`SPIN_MAX`], then yields its core at each poll (`sched_yield`) rather than spinning on: on
/// a loaded machine a pure spin took the time slices the other thread needed, and two threads
/// ran at half the speed of one (measured with five other builds running: pure spin 3.5e6 to
/// 5.9e6 particle-steps/s, yielding 8.8e6 to 1.4e7, rayon's own sleep 9.2e6 to 1.1e7).
fn hot<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let done = AtomicBool::new(false);
    let done = &done;
    let team = Team::new(rayon::current_num_threads());
    let team = &team;
    rayon::scope(|s| {
        let owner = rayon::current_thread_index();
        for member in 1..team.members {
            s.spawn(move |_| {
                // The owner pops a spinner left in its queue while it waits on a join: it
                // must not spin on its own flag.
                if rayon::current_thread_index() == owner {
                    return;
                }
                let mut idle_since = None;
                let mut seen = 0;
                while !done.load(Ordering::Acquire) {
                    if team.serve(member, &mut seen)
                        || rayon::yield_now() == Some(rayon::Yield::Executed)
                    {
                        idle_since = None;
                        continue;
                    }
                    // Long idle: nothing of this stretch is coming (or it waits on a job
                    // below this spinner on the stack: two runs sharing the pool). The owner
                    // takes a part nobody claimed itself: leaving never stalls it.
                    let idle = idle_since.get_or_insert_with(Instant::now).elapsed();
                    if idle > HOT_IDLE_MAX {
                        return;
                    }
                    pause(idle);
                }
            });
        }
        // Set on the way out, a panic's too: the spinners must end for the scope to.
        struct Done<'a>(&'a AtomicBool);
        impl Drop for Done<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        let _done = Done(done);
        let _on = TEAM.with(|t| OnTeam(t.replace(team as *const Team)));
        f()
    })
}

/// How long a waiter of the team polls in place (`spin_loop`) before it yields its core at
/// each poll: above the serial work between two phases of a step at 1e4 discs (some 10 us),
/// so that on a machine with a little other work a member does not hand its core to that work
/// between two phases of a step (a yield there can cost a time slice, milliseconds), and short
/// enough that on a loaded machine a waiter gives its core back soon (see [`hot`]).
const SPIN_MAX: std::time::Duration = std::time::Duration::from_micros(50);

/// One poll's wait of an idle member or of the owner waiting on a part, `idle` into the wait.
fn pause(idle: std::time::Duration) {
    if idle < SPIN_MAX {
        for _ in 0..32 {
            std::hint::spin_loop();
        }
    } else {
        std::thread::yield_now();
    }
}

std::thread_local! {
    /// The team of the stretch this thread owns, if any (see [`parts`]).
    static TEAM: std::cell::Cell<*const Team> = const { std::cell::Cell::new(std::ptr::null()) };
}

/// Puts back the thread's team of before on the way out of [`hot`]'s stretch.
struct OnTeam(*const Team);

impl Drop for OnTeam {
    fn drop(&mut self) {
        TEAM.with(|t| t.set(self.0));
    }
}

/// The parts of a phase, one per thread of a hot stretch: the owner publishes a job, member
/// `k` claims part `k` (so that a thread takes the same discs in every phase and step, and
/// they stay in its core's cache), the owner runs part 0, takes any part still unclaimed, and
/// waits, polling in place, for the claimed ones. No job is pushed, stolen, or slept on.
struct Team {
    /// The threads: the owner and its members.
    members: usize,
    /// The job's number, raised by the owner to publish it.
    epoch: std::sync::atomic::AtomicU64,
    /// The job: a pointer to a `&(dyn Fn(usize) + Sync)` on the owner's stack, valid while
    /// any part of its epoch is claimed and not done.
    job: std::sync::atomic::AtomicPtr<()>,
    /// The parts of the job.
    parts: std::sync::atomic::AtomicUsize,
    /// Per part: `2 epoch` while unclaimed, `2 epoch + 1` once claimed.
    claims: Vec<std::sync::atomic::AtomicU64>,
    /// Parts done by members in this epoch.
    done: std::sync::atomic::AtomicUsize,
    /// A member's part panicked in this epoch.
    panicked: AtomicBool,
}

/// A phase's job as the members see it.
type Job<'a> = &'a (dyn Fn(usize) + Sync);

impl Team {
    fn new(members: usize) -> Self {
        use std::sync::atomic::{AtomicU64, AtomicUsize};
        Self {
            members,
            epoch: AtomicU64::new(0),
            job: std::sync::atomic::AtomicPtr::new(std::ptr::null_mut()),
            parts: AtomicUsize::new(0),
            claims: (0..members).map(|_| AtomicU64::new(0)).collect(),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
        }
    }

    /// Claims part `t` of epoch `e`.
    fn claim(&self, t: usize, e: u64) -> bool {
        self.claims[t]
            .compare_exchange(2 * e, 2 * e + 1, Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
    }

    /// Member `k`: runs its part of a job published since `seen`; true if it ran one.
    fn serve(&self, k: usize, seen: &mut u64) -> bool {
        let e = self.epoch.load(Ordering::Acquire);
        if e == *seen {
            return false;
        }
        *seen = e;
        if k >= self.parts.load(Ordering::Acquire) || !self.claim(k, e) {
            return false;
        }
        // SAFETY: part `k` of epoch `e` is claimed and not done: the owner does not return
        // from `run` (where the job lives) before it is.
        let job: Job = unsafe { *(self.job.load(Ordering::Acquire) as *const Job) };
        if std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(k))).is_err() {
            self.panicked.store(true, Ordering::Release);
        }
        self.done.fetch_add(1, Ordering::AcqRel);
        true
    }

    /// The owner: runs `job`'s `parts` (see [`Team`]).
    fn run(&self, parts: usize, job: Job) {
        let e = self.epoch.load(Ordering::Relaxed) + 1;
        for c in &self.claims {
            c.store(2 * e, Ordering::Relaxed);
        }
        self.done.store(0, Ordering::Relaxed);
        self.panicked.store(false, Ordering::Relaxed);
        self.parts.store(parts, Ordering::Relaxed);
        self.job
            .store(&job as *const Job as *mut (), Ordering::Relaxed);
        self.epoch.store(e, Ordering::Release);
        let mut mine = Ok(());
        let mut others = 0;
        for t in 0..parts {
            // Part 0 first, then any its member has not claimed (beyond the members: all).
            if t == 0 || t >= self.members || self.claim(t, e) {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(t)));
                mine = mine.and(r);
            } else {
                others += 1;
            }
        }
        let start = Instant::now();
        while self.done.load(Ordering::Acquire) < others {
            pause(start.elapsed());
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        assert!(
            !self.panicked.load(Ordering::Acquire),
            "a part of the step panicked on another thread"
        );
    }
}

/// Runs `f(t, item)` for each of `items` (a phase's parts) and returns the results in order:
/// on the team of the hot stretch this thread owns, else on rayon's pool. Where the parts are
/// as many as the threads, thread `t` takes part `t` (see [`Team`]).
pub(crate) fn parts<T: Send, R: Send>(items: Vec<T>, f: impl Fn(usize, T) -> R + Sync) -> Vec<R> {
    use rayon::prelude::*;
    let team = TEAM.with(|t| t.get());
    if team.is_null() || items.len() < 2 {
        return items
            .into_par_iter()
            .enumerate()
            .map(|(t, x)| f(t, x))
            .collect();
    }
    // SAFETY: set by `hot` for the span of its stretch on this thread, which this call is in.
    let team = unsafe { &*team };
    let n = items.len();
    let items: Vec<std::sync::Mutex<Option<T>>> = items
        .into_iter()
        .map(|x| std::sync::Mutex::new(Some(x)))
        .collect();
    let out: Vec<std::sync::Mutex<Option<R>>> =
        (0..n).map(|_| std::sync::Mutex::new(None)).collect();
    let job = |t: usize| {
        let x = items[t]
            .lock()
            .expect("a part's item")
            .take()
            .expect("taken once");
        let r = f(t, x);
        *out[t].lock().expect("a part's result") = Some(r);
    };
    team.run(n, &job);
    out.into_iter()
        .map(|r| {
            r.into_inner()
                .expect("a part's result")
                .expect("every part ran")
        })
        .collect()
}

impl World {
    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.advance(1)
    }

    /// Advances `steps` time steps: the same run, to the bit, as as many calls of
    /// [`Self::step`]. A divergence gives the error that `step` gives; the discs not at fault
    /// may then have been drifted into the next step.
    pub fn advance(&mut self, steps: u64) -> Result<(), SimError> {
        if steps == 0 {
            return Ok(());
        }
        if rayon::current_num_threads() > 1 && self.discs.len() >= HOT_MIN {
            return hot(|| self.advance_steps(steps));
        }
        self.advance_steps(steps)
    }

    /// [`Self::advance`]'s steps, on the thread it is called on.
    fn advance_steps(&mut self, steps: u64) -> Result<(), SimError> {
        let bounds = self.bounds();
        let mut kick = None;
        for _ in 0..steps {
            self.drift(kick)?;
            self.evaluate()?;
            self.add_wall_impulse();
            kick = Some(&bounds);
        }
        self.kick(&bounds)
    }

    /// Forces at the current time: the walls placed, the Verlet list brought up to date, then
    /// every contact's law and the damping.
    pub(in crate::sim) fn evaluate(&mut self) -> Result<(), SimError> {
        self.place_walls_now();
        let margin = self.margin();
        let clock = self.timing.is_some().then(Instant::now);
        self.detect(margin);
        let detected = clock.map(|c| c.elapsed());
        let result = self.forces(margin);
        if let (Some(t), Some(c), Some(d)) = (&mut self.timing, clock, detected) {
            t.detection += d;
            t.forces += c.elapsed() - d;
        }
        result
    }

    /// The walls' impulses grow by this step's loads over the step, `F dt` (a bounce lasts a
    /// few steps: a probe sampling every K steps must still see each of them).
    fn add_wall_impulse(&mut self) {
        let dt = self.settings.dt;
        let sum = &mut self.scratch.wall_impulse;
        sum.resize(self.wall_force.len(), DVec2::ZERO);
        for (j, f) in sum.iter_mut().zip(&self.wall_force) {
            *j += *f * dt;
        }
    }

    /// Integrate, first half: the second half kick of the step before (with `kick`, checked
    /// against its bounds), then the half kick and the drift of this one; the clock moves on.
    fn drift(&mut self, kick: Option<&Bounds>) -> Result<(), SimError> {
        let clock = self.timing.is_some().then(Instant::now);
        let s = &self.settings;
        let drifted = integrate::drift(
            &mut self.discs,
            &mut self.scratch.bodies,
            integrate::Drift {
                gravity: s.gravity,
                dt: s.dt,
                spin: self.spin,
                kick,
                avx2: self.avx2,
            },
        );
        if let Some(i) = drifted.fault {
            return Err(self.motion_error(i));
        }
        // The drift moved each disc by its half-step velocity times dt. Where the largest
        // move passes `max_step_motion` of the largest radius, some disc broke the bound of
        // its own: stop here, before the detection lists every pair within that reach (a
        // pile under a gravity of 1e10 would list them all, gigabytes, in its first step).
        if drifted.drift2.sqrt() * s.dt > s.max_step_motion * self.scratch.max_radius {
            let bounds = self.bounds();
            if let Some(i) =
                (0..self.discs.len()).find(|&i| integrate::fault(&self.discs, i, &bounds).is_some())
            {
                return Err(self.motion_error(i));
            }
        }
        self.scratch.vmax_pred = drifted.pred2.sqrt();
        self.neighbours.moved(drifted.drift2.sqrt() * s.dt);
        if !self.polygons.is_empty() {
            self.drift_polygons(kick, drifted.drift2.sqrt() * self.settings.dt)?;
        }
        let s = &self.settings;
        self.time += s.dt;
        self.steps += 1;
        self.time_integration(clock);
        Ok(())
    }

    /// Integrate, second half: `v += a dt/2`, each disc then checked against `bounds`.
    fn kick(&mut self, bounds: &Bounds) -> Result<(), SimError> {
        let clock = self.timing.is_some().then(Instant::now);
        let bad = integrate::kick(&mut self.discs, self.settings.dt, bounds, self.spin);
        let polygons = if self.polygons.is_empty() {
            Ok(())
        } else {
            self.kick_polygons(bounds)
        };
        self.time_integration(clock);
        if bad {
            let first = (0..self.discs.len())
                .find(|&i| integrate::fault(&self.discs, i, bounds).is_some())
                .expect("a disc at fault");
            return Err(self.motion_error(first));
        }
        polygons
    }

    /// Walls: placed at the current time. The Verlet list's bound on wall travel grows by
    /// what the fastest wall point may have moved since the last evaluation.
    fn place_walls_now(&mut self) {
        let speed = self.place_walls();
        let dt = self.settings.dt;
        let travel = 1.1 * speed.max(self.scratch.wall_speed) * dt;
        self.neighbours.wall_travel += travel;
        self.scratch.wall_speed = speed;
        if !self.neighbours.valid {
            self.scratch.max_radius = self.discs.max_radius();
        }
        if !self.polygons.is_empty() {
            self.detect_polygons(travel);
        }
    }

    /// Places the walls at the current time and returns the fastest wall point speed bound.
    /// A wall that appears or goes marks the Verlet list out of date.
    pub(in crate::sim) fn place_walls(&mut self) -> f64 {
        let placed = self.walls.place(self.time);
        if placed.changed {
            self.neighbours.valid = false;
            self.poly.list.valid = false;
        }
        placed.fastest
    }

    /// Detect: the Verlet list rebuilt for this step's `margin` when it may miss a pair (or
    /// at every step without a skin).
    fn detect(&mut self, margin: f64) {
        if self.settings.skin == 0.0 || self.neighbours.stale(margin) {
            self.rebuild_neighbours(margin);
        }
        self.contact_cache = std::sync::OnceLock::new();
    }

    /// The bounds of a disc's motion after a kick, from the settings.
    fn bounds(&self) -> Bounds {
        let s = &self.settings;
        Bounds::new(s.max_speed, s.max_step_motion, s.dt)
    }

    /// Adds the time since `clock` to the integration's.
    fn time_integration(&mut self, clock: Option<Instant>) {
        if let (Some(t), Some(c)) = (&mut self.timing, clock) {
            t.integration += c.elapsed();
        }
    }

    /// The divergence of disc `i` for `reason`, at this step.
    pub(in crate::sim) fn divergence(&self, disc: usize, reason: String) -> SimError {
        SimError::Diverged(Divergence {
            step: self.steps,
            time: self.time,
            disc,
            polygon: None,
            reason,
        })
    }

    /// The divergence of disc `i`, at fault after a kick.
    fn motion_error(&self, i: usize) -> SimError {
        let (d, s) = (&self.discs, &self.settings);
        let speed = d.vel[i].length();
        let reason = match integrate::fault(d, i, &self.bounds()) {
            Some(Fault::NotANumber) | None => "position or velocity is not a number".into(),
            Some(Fault::TooFast) => format!(
                "speed {speed:.4e} m/s above the bound {:.4e} m/s",
                s.max_speed
            ),
            Some(Fault::TooFar) => format!(
                "moves {:.3} of its radius in one step (bound {}): \
                 speed {speed:.4e} m/s, step {:.4e} s",
                speed * s.dt / d.radius[i],
                s.max_step_motion,
                s.dt
            ),
        };
        self.divergence(i, reason)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool")
    }

    /// On a hot stretch's team, every part runs once, with its own item, and the results come
    /// back in the parts' order: as many parts as threads, fewer, and more; many phases in a
    /// row (the members claim each epoch's parts anew).
    #[test]
    fn a_teams_parts_run_once_each_in_order() {
        for threads in [2, 3] {
            let out = pool(threads).install(|| {
                hot(|| {
                    let mut all = Vec::new();
                    for phase in 0..200usize {
                        let n = 1 + phase % 5;
                        let items: Vec<usize> = (0..n).map(|t| 10 * t + phase).collect();
                        all.push(parts(items, |t, x| (t, x, rayon::current_thread_index())));
                    }
                    all
                })
            });
            for (phase, r) in out.iter().enumerate() {
                let want: Vec<(usize, usize)> =
                    (0..1 + phase % 5).map(|t| (t, 10 * t + phase)).collect();
                let got: Vec<(usize, usize)> = r.iter().map(|&(t, x, _)| (t, x)).collect();
                assert_eq!(got, want, "{threads} threads, phase {phase}");
            }
        }
    }

    /// A part that panics on a member's thread or the owner's stops the stretch with a panic
    /// once every part has finished (none is left running on borrowed items).
    #[test]
    fn a_panicking_part_panics_the_stretch() {
        for bad in [0, 1] {
            let caught = pool(2).install(|| {
                std::panic::catch_unwind(|| {
                    hot(|| {
                        for _ in 0..50 {
                            parts(vec![0usize, 1], |t, _| assert!(t != bad, "part {t}"));
                        }
                    })
                })
            });
            assert!(caught.is_err(), "part {bad} panicked, the stretch did not");
        }
    }
}
