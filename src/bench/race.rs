//! Threads, memory, and the race with LAMMPS on its own pile.

use super::pile::{self, Pile};
use super::report::{Table, num};
use super::scaling::{Rate, steps_for, throughput};
use crate::sim::World;
use crate::sim::detect::Broad;
use std::process::Command;

/// Runs `f` on a rayon pool of `threads` threads.
pub fn with_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(f)
}

/// Every position, velocity and spin of a world, as bits.
pub(crate) fn bits(w: &World) -> Vec<u64> {
    let d = w.discs();
    (0..d.len())
        .flat_map(|i| [d.pos[i].x, d.pos[i].y, d.vel[i].x, d.vel[i].y, d.omega[i]])
        .map(f64::to_bits)
        .collect()
}

/// Throughput of the pile of `n` discs on `threads` threads, and its final state.
fn pile_run(pile: &Pile, n: usize, steps: u64, threads: usize) -> (f64, Vec<u64>) {
    let (atoms, width) = pile.sized(n);
    with_threads(threads, || {
        let mut w = pile::world_direct(&atoms, width, Broad::Nbs);
        let rate = throughput(&mut w, steps);
        (rate, bits(&w))
    })
}

/// One thread against two through the users' path, with the states compared to the bit, and
/// against what the machine gives two independent one-thread runs at once: the pile of `n`
/// discs written as a scene file and run by `sand --threads 1 run`, by `sand --threads 2 run`,
/// and by two `sand --threads 1 run` started together (the ceiling: their rates summed), each
/// a fresh process timed by its own summary, the three interleaved `REPEATS` times (so that a
/// change of the machine's load hits all alike).
///
/// The pair is the ceiling of two threads on this machine: it shares nothing but the memory
/// system and the cores, so where it falls short of twice one thread, the cores are not two
/// independent ones (two hyperthreads of one core, or a host that runs other work on them).
/// Measured here (two vCPUs of a KVM guest): the pair gave 1.3x to 1.8x one run, from one
/// hour to the next, with the same binary. Through the users' path, not an in-process pool:
/// in one process with four pools (one, two, and the pair's two), the pool of two gave 0.98x
/// to 1.03x one thread where `sand run` gave 1.2x to 1.4x, in the same hour.
pub fn threads(pile: &Pile, sizes: &[usize], budget: f64) -> Table {
    let mut t = Table::new(
        "Threads: one against two, and the machine's ceiling",
        "the settled pile of N discs as a scene file; `sand --threads 1 run`, `sand --threads 2 \
         run`, and two `sand --threads 1 run` at once (the ceiling: their rates summed), fresh \
         processes timed by their summaries, interleaved (median [min - max]); each thread adds \
         the pair forces of its part of the list to its own discs, and the discs at the cut get \
         theirs afterwards, each in the list's order, so the end states' positions, velocities \
         and spins must be identical to the bit",
        &[
            "N",
            "steps",
            "runs",
            "1 thread particle-steps/s",
            "2 threads particle-steps/s",
            "speed-up (medians)",
            "two 1-thread runs at once, summed",
            "ceiling (medians)",
            "speed-up / ceiling",
            "identical to the bit",
        ],
    );
    const REPEATS: usize = 5;
    let dir = super::users::scratch();
    for &n in sizes {
        let steps = steps_for(n, budget / REPEATS as f64).max(100);
        let (atoms, width) = pile.sized(n);
        let path = dir.as_ref().map(|d| d.join(format!("threads_{n}.json")));
        let written = path
            .as_ref()
            .is_some_and(|p| pile::scene(&atoms, width, |_| {}).save(p).is_ok());
        let end = |k: &str| {
            path.as_ref()
                .map(|p| p.with_extension(format!("end_{k}.json")))
        };
        let run = |threads: usize, k: &str| {
            let (p, e) = (path.as_ref().filter(|_| written)?, end(k)?);
            super::users::sand_run_to(p, steps, threads, &e)
        };
        let mut rates: [Vec<f64>; 3] = Default::default();
        let mut same = true;
        for _ in 0..REPEATS {
            let one = run(1, "one");
            let two = run(2, "two");
            // The pair: both started together, each timed by its own summary.
            let (a, b) = std::thread::scope(|s| {
                let other = s.spawn(|| run(1, "b"));
                (run(1, "a"), other.join().ok().flatten())
            });
            if let (Some((one, bits1)), Some((two, bits2))) = (&one, &two) {
                rates[0].push(one.rate);
                rates[1].push(two.rate);
                same &= bits1 == bits2;
            }
            if let (Some((a, _)), Some((b, _))) = (a, b) {
                rates[2].push(a.rate + b.rate);
            }
        }
        if rates.iter().any(Vec::is_empty) {
            t.row(
                vec![n.to_string(), steps.to_string(), "0".into()]
                    .into_iter()
                    .chain(std::iter::repeat_n("not run".to_string(), 7))
                    .collect(),
            );
            continue;
        }
        let runs = rates[0].len();
        let [one, two, pair] = rates.map(Rate::of);
        let (speed_up, ceiling) = (two.median / one.median, pair.median / one.median);
        t.row(vec![
            n.to_string(),
            steps.to_string(),
            runs.to_string(),
            one.to_string(),
            two.to_string(),
            format!("{speed_up:.2}"),
            pair.to_string(),
            format!("{ceiling:.2}"),
            format!("{:.2}", speed_up / ceiling),
            same.to_string(),
        ]);
    }
    // The scene files (some 30 MB at 1e5 discs) go with the run.
    if let Some(d) = dir {
        let _ = std::fs::remove_dir_all(d);
    }
    t
}

/// sand and LAMMPS on LAMMPS's pile, one core and two.
pub fn lammps(pile: &Pile, steps: u64, run_lammps: bool) -> Table {
    let mut t = Table::new(
        "Side by side with LAMMPS: the 10,000-disc settled pile",
        "the discs of pile_10k.data, LAMMPS's law (kn, kt = 2/7 kn, restitution 0.5, friction \
         0.5), dt = 1e-6 s, floor and side walls, the same number of steps; sand's figure is \
         the median of five blocks, LAMMPS's its loop time; LAMMPS reads the same data file \
         (in.bench_10k with read_data in place of read_restart), two ranks by mpirun",
        &[
            "code",
            "cores",
            "steps",
            "particle-steps/s",
            "sand / LAMMPS on as many cores",
            "how",
        ],
    );
    let n = pile.atoms.len().min(10_000);
    let sand: Vec<f64> = [1, 2].map(|k| pile_run(pile, n, steps, k).0).to_vec();
    let lmp: Vec<Option<f64>> = [1, 2]
        .map(|k| {
            run_lammps
                .then(|| super::users::lammps_run(super::users::Case::Pile, steps, k))
                .flatten()
                .map(|o| o.rate)
        })
        .to_vec();
    for (k, rate) in sand.iter().enumerate() {
        let ratio = lmp[k].map_or_else(
            || {
                if k == 0 {
                    format!("{} (against the recorded 7.4e6)", num(rate / 7.4e6))
                } else {
                    format!("{} (against the recorded 1.46e7)", num(rate / 1.46e7))
                }
            },
            |l| num(rate / l),
        );
        t.row(vec![
            "sand".into(),
            (k + 1).to_string(),
            steps.to_string(),
            num(*rate),
            ratio,
            "measured in this run".into(),
        ]);
    }
    for (k, rate) in lmp.iter().enumerate() {
        t.row(vec![
            "LAMMPS".into(),
            (k + 1).to_string(),
            steps.to_string(),
            rate.map_or("-".into(), num),
            "1".into(),
            match rate {
                Some(_) => "measured in this run".into(),
                None if run_lammps => "lmp (or mpirun) not found or failed".into(),
                None => "not run (sand bench --lammps runs it)".into(),
            },
        ]);
    }
    t
}

/// A field of /proc/self/status in bytes (`VmRSS`, `VmHWM`).
fn status_bytes(field: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    Some(line.split_whitespace().nth(1)?.parse::<f64>().ok()? * 1024.0)
}

/// What [`memory_probe`] measured, in bytes.
#[derive(Clone, Copy, Debug)]
pub struct Memory {
    /// Resident set before the world was built.
    pub before: f64,
    /// Peak resident set while the world was built.
    pub build_peak: f64,
    /// Peak resident set over the steps and a rebuild of the neighbour list, the build's
    /// peak forgotten (`/proc/self/clear_refs`).
    pub run_peak: f64,
}

/// Builds the pile of `n` discs in this process and runs it (on the current thread pool),
/// reading the peaks of the resident set. Run in a fresh process (`sand bench
/// --memory-probe N`), so that nothing else is counted.
pub fn memory_probe(n: usize, steps: u64) -> Option<Memory> {
    let pile = pile::reference();
    let (atoms, width) = pile.sized(n);
    let before = status_bytes("VmRSS:")?;
    let mut w = pile::world_direct(&atoms, width, Broad::Nbs);
    drop(atoms);
    let build_peak = status_bytes("VmHWM:")?;
    std::fs::write("/proc/self/clear_refs", "5").ok()?;
    for k in 0..steps {
        if k == steps / 2 {
            w.invalidate_neighbours();
        }
        w.step().ok()?;
    }
    Some(Memory {
        before,
        build_peak,
        run_peak: status_bytes("VmHWM:")?,
    })
}

/// Peak memory per disc, each N measured in a fresh `sand` process.
pub fn memory(sizes: &[usize]) -> Table {
    let mut t = Table::new(
        "Memory: peak resident set per disc",
        "the settled pile built straight into the core (no scene document) in a fresh process \
         (`sand bench --memory-probe N`), then 20 steps with one rebuild of the neighbour \
         list; per disc: (peak - resident set before the build) / N; the run's peak is read \
         after clearing the build's (/proc/self/clear_refs)",
        &[
            "N",
            "threads",
            "build peak bytes/disc",
            "run peak bytes/disc",
            "process before the build (MB)",
        ],
    );
    let exe = std::env::current_exe().ok();
    let is_sand = exe
        .as_ref()
        .and_then(|e| e.file_stem())
        .is_some_and(|s| s == "sand");
    for &n in sizes {
        for threads in [1, 2] {
            let probe = exe.as_ref().filter(|_| is_sand).and_then(|exe| {
                let out = Command::new(exe)
                    .args(["bench", "--memory-probe", &n.to_string()])
                    .env("RAYON_NUM_THREADS", threads.to_string())
                    .output()
                    .ok()?;
                let text = String::from_utf8_lossy(&out.stdout);
                let v: Vec<f64> = text
                    .split_whitespace()
                    .filter_map(|x| x.parse().ok())
                    .collect();
                (v.len() == 3).then(|| Memory {
                    before: v[0],
                    build_peak: v[1],
                    run_peak: v[2],
                })
            });
            let per = |x: f64, m: &Memory| num((x - m.before) / n as f64);
            t.row(match probe {
                Some(m) => vec![
                    n.to_string(),
                    threads.to_string(),
                    per(m.build_peak, &m),
                    per(m.run_peak, &m),
                    format!("{:.1}", m.before / 1e6),
                ],
                None => vec![
                    n.to_string(),
                    threads.to_string(),
                    "-".into(),
                    "-".into(),
                    "not measured (not run from the sand binary, or no /proc)".into(),
                ],
            });
        }
    }
    t
}
