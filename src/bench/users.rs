//! The race through the users' path: the pile of `pile_10k.data` and its collapse written as
//! scene files and run by `sand run` (a fresh `sand` process, timed by its own summary),
//! side by side with LAMMPS on the same discs, masses matched, in the same run.

use super::pile::{self, Pile};
use super::report::{Table, num};
use super::scaling::Rate;
use crate::scene::{Scene, build};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Which case of the race.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// The settled pile of the data file, floor and two side walls.
    Pile,
    /// The same pile with its right wall gone: a collapse along the floor.
    Flow,
}

impl Case {
    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Case::Pile => "settled pile",
            Case::Flow => "flow (right wall gone)",
        }
    }

    /// The sand scene of the case, from the pile's first `pile.atoms.len().min(10_000)` discs.
    pub fn scene(self, pile: &Pile) -> Scene {
        let (atoms, width) = pile.sized(pile.atoms.len().min(10_000));
        match self {
            Case::Pile => pile::scene(&atoms, width, |_| {}),
            Case::Flow => pile::flow_scene(&atoms, width),
        }
    }
}

/// What one run of a case gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Particle-steps per second (the run's own summary, or LAMMPS's loop time).
    pub rate: f64,
    /// The run-out at the end: the farthest point of a disc along x (m).
    pub front: f64,
    /// Translational kinetic energy at the end (J).
    pub kinetic: f64,
    /// Particle-steps per processor second of the whole process (`sand run`'s summary's `cpu
    /// time`), where the system tells it; none for LAMMPS.
    pub cpu_rate: Option<f64>,
}

/// A scratch folder for the scene files and LAMMPS's inputs of one bench run.
pub(super) fn scratch() -> Option<PathBuf> {
    let dir = std::env::temp_dir().join(format!("sand-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    Some(dir)
}

/// The `sand` executable running this bench, if it is one (a test binary is not).
fn sand_exe() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    (exe.file_stem()? == "sand").then_some(exe)
}

/// Runs `sand --threads T run SCENE --steps N --quiet --final END` in a fresh process and
/// reads its summary's particle-steps/s, and the front and kinetic energy of its end state.
pub fn sand_run(scene: &Path, steps: u64, threads: usize) -> Option<Outcome> {
    let end = scene.with_extension(format!("end{threads}.json"));
    sand_run_to(scene, steps, threads, &end).map(|(o, _)| o)
}

/// [`sand_run`] with the end state written to `end` (removed after), also giving the end
/// state's positions, velocities and spins as bits.
pub fn sand_run_to(
    scene: &Path,
    steps: u64,
    threads: usize,
    end: &Path,
) -> Option<(Outcome, Vec<u64>)> {
    let exe = sand_exe()?;
    let out = Command::new(exe)
        .args(["--threads", &threads.to_string(), "run"])
        .arg(scene)
        .args(["--steps", &steps.to_string(), "--quiet", "--final"])
        .arg(end)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |label: &str| -> Option<f64> {
        let rest = text.lines().find_map(|l| l.strip_prefix(label))?;
        rest.split_whitespace().next()?.parse().ok()
    };
    let rate = field("particle-steps/s")?;
    let cpu_rate = field("cpu time")
        .zip(field("discs").zip(field("steps")))
        .map(|(cpu, (discs, done))| discs * done / cpu);
    let w = build(&Scene::load(end).ok()?).ok()?;
    let _ = std::fs::remove_file(end);
    let outcome = Outcome {
        rate,
        front: pile::front(&w),
        kinetic: pile::translational_energy(&w),
        cpu_rate,
    };
    Some((outcome, super::race::bits(&w)))
}

/// LAMMPS's input for a case: `in.bench_10k` reading the data file in place of the restart,
/// with the front (`max(x + radius)`, through `property/atom`: this LAMMPS's atom variables
/// know no `radius`) and `ke` printed at the end; the flow opens the box to
/// 1 m (and its top to 0.5 m, where no disc goes), drops the upper x wall and balances the
/// ranks' share of the discs once at the start.
fn lammps_input(src: &Path, case: Case) -> Option<String> {
    let deck = std::fs::read_to_string(src.join("in.bench_10k")).ok()?;
    let deck = deck
        .replace(
            "read_restart    pile_10k.rst",
            "dimension 2\nunits si\natom_style sphere\nboundary f f p\nread_data pile_10k.data",
        )
        .replace(
            "thermo_style    custom step atoms ke cpu",
            "compute         rad all property/atom radius\nvariable        xr atom x+c_rad\n\
             compute         front all reduce max v_xr\n\
             thermo_style    custom step atoms ke c_front cpu",
        );
    Some(match case {
        Case::Pile => deck,
        // The box split in x at the pile's median (`balance`), not at 0.5 m: two ranks
        // would otherwise leave the second empty.
        Case::Flow => deck.replace("xplane 0.0 ${Lx}", "xplane 0.0 NULL").replace(
            "read_data pile_10k.data",
            "read_data pile_10k.data\nbalance 1.0 shift x 20 1.0",
        ),
    })
}

/// Runs LAMMPS on `ranks` ranks over `steps` steps of a case; `None` without `lmp` (or
/// `mpirun` for two ranks) or the shared inputs.
pub fn lammps_run(case: Case, steps: u64, ranks: usize) -> Option<Outcome> {
    let src = pile::shared_dir()?;
    let dir = scratch()?.join(format!("lammps-{}-{ranks}", case.name().len()));
    std::fs::create_dir_all(&dir).ok()?;
    let mut data = std::fs::read_to_string(src.join("pile_10k.data")).ok()?;
    if case == Case::Flow {
        let line = data.lines().find(|l| l.contains("xlo xhi"))?.to_string();
        data = data.replacen(&line, "0 1 xlo xhi", 1);
        let line = data.lines().find(|l| l.contains("ylo yhi"))?.to_string();
        data = data.replacen(&line, "0 0.5 ylo yhi", 1);
    }
    std::fs::write(dir.join("pile_10k.data"), data).ok()?;
    std::fs::write(dir.join("in.side"), lammps_input(&src, case)?).ok()?;
    let mut cmd = if ranks == 1 {
        Command::new("lmp")
    } else {
        let mut c = Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "--oversubscribe",
            "-np",
            &ranks.to_string(),
            "lmp",
        ]);
        c
    };
    let out = cmd
        .args(["-in", "in.side", "-log", "none", "-var", "nbench"])
        .arg(steps.to_string())
        .current_dir(&dir)
        .output()
        .ok()?;
    let _ = std::fs::remove_dir_all(&dir);
    parse_lammps(&String::from_utf8_lossy(&out.stdout))
}

/// Reads LAMMPS's last thermo row (`step atoms ke c_front cpu`) and its "Loop time of T on P
/// procs for S steps with A atoms".
fn parse_lammps(text: &str) -> Option<Outcome> {
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().rposition(|l| l.starts_with("Loop time of"))?;
    let f: Vec<&str> = lines[at].split_whitespace().collect();
    let secs: f64 = f.get(3)?.parse().ok()?;
    let done: f64 = f.get(8)?.parse().ok()?;
    let atoms: f64 = f.get(11)?.parse().ok()?;
    let row: Vec<f64> = lines[..at]
        .iter()
        .rev()
        .find_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .ok()?;
            (v.len() == 5).then_some(v)
        })?
        .clone();
    Some(Outcome {
        rate: atoms * done / secs,
        front: row[3],
        kinetic: row[2],
        cpu_rate: None,
    })
}

/// The median and spread of runs' rates, with the last run's front and energy.
fn summarise(runs: &[Outcome]) -> Option<(Rate, Outcome)> {
    let last = *runs.last()?;
    Some((Rate::of(runs.iter().map(|o| o.rate).collect()), last))
}

/// The race through the users' path: each case (steps) on sand 1 and 2 threads and LAMMPS 1
/// and 2 ranks, `repeats` times interleaved (sand 1, sand 2, LAMMPS 1, LAMMPS 2, again).
pub fn race(pile: &Pile, cases: &[(Case, u64, usize)], run_lammps: bool) -> Table {
    let mut t = Table::new(
        "Users' path: sand run against LAMMPS, masses matched",
        &format!(
            "the discs of {} as a scene file run by `sand --threads T run FILE --steps N` in a \
             fresh process (figure: its summary's particle-steps/s), each disc of LAMMPS's \
             sphere's mass (density 2500 * 4/3 r); LAMMPS: in.bench_10k reading the same data \
             file (the flow: box opened to 1 m, the upper x wall dropped, the ranks' cut in x \
             balanced on the discs at the start); runs interleaved, median [min - max] \
             over the repeats; front = max(x + r) and translational kinetic energy at the end",
            pile.source
        ),
        &[
            "case",
            "code",
            "cores",
            "steps",
            "runs",
            "particle-steps/s median [min - max]",
            "sand / LAMMPS on as many cores",
            "front (m)",
            "kinetic energy (J)",
        ],
    );
    let dir = scratch();
    for &(case, steps, repeats) in cases {
        let path = dir.as_ref().map(|d| d.join(format!("{case:?}.json")));
        let written = path
            .as_ref()
            .is_some_and(|p| case.scene(pile).save(p).is_ok());
        let mut sand: [Vec<Outcome>; 2] = Default::default();
        let mut lmp: [Vec<Outcome>; 2] = Default::default();
        for _ in 0..repeats.max(1) {
            for (k, runs) in sand.iter_mut().enumerate() {
                if let Some(o) = path
                    .as_ref()
                    .filter(|_| written)
                    .and_then(|p| sand_run(p, steps, k + 1))
                {
                    runs.push(o);
                }
            }
            for (k, runs) in lmp.iter_mut().enumerate() {
                if let Some(o) = run_lammps.then(|| lammps_run(case, steps, k + 1)).flatten() {
                    runs.push(o);
                }
            }
        }
        let lmp_sum: Vec<Option<(Rate, Outcome)>> = lmp.iter().map(|r| summarise(r)).collect();
        for (k, runs) in sand.iter().enumerate() {
            let s = summarise(runs);
            let ratio = match (&s, &lmp_sum[k]) {
                (Some((a, _)), Some((b, _))) => format!("{:.2}", a.median / b.median),
                _ => "-".into(),
            };
            t.row(row(case, "sand", k + 1, steps, runs.len(), s, ratio));
        }
        for (k, s) in lmp_sum.into_iter().enumerate() {
            t.row(row(
                case,
                "LAMMPS",
                k + 1,
                steps,
                lmp[k].len(),
                s,
                "1".into(),
            ));
        }
    }
    if let Some(d) = dir {
        let _ = std::fs::remove_dir_all(d);
    }
    t
}

fn row(
    case: Case,
    code: &str,
    cores: usize,
    steps: u64,
    runs: usize,
    s: Option<(Rate, Outcome)>,
    ratio: String,
) -> Vec<String> {
    let (rate, front, ke) = match s {
        Some((r, o)) => (r.to_string(), format!("{:.5}", o.front), num(o.kinetic)),
        None => ("not run".into(), "-".into(), "-".into()),
    };
    vec![
        case.name().into(),
        code.into(),
        cores.to_string(),
        steps.to_string(),
        runs.to_string(),
        rate,
        ratio,
        front,
        ke,
    ]
}

/// `sand run` against the bench's own timing of the same scene: the scene file run by a fresh
/// `sand run`, and the same file loaded and built in this process and run by the same driver
/// ([`crate::run::run_cut`], the stretches `sand run` takes, from the built state, timed by its
/// summary), interleaved. Both figures come with their processor-time rates, which a loaded
/// machine does not change as it does the wall clock.
pub fn run_vs_bench(pile: &Pile, steps: u64, repeats: usize) -> Table {
    let mut t = Table::new(
        "sand run against the bench, the same scene",
        "the settled pile's scene file (masses matched), one thread: `sand --threads 1 run FILE \
         --steps N` in a fresh process and the same file loaded and built in this process, run \
         by the same driver (run::run_cut, from the built state), interleaved; each timed by \
         its summary: particle-steps per wall-clock second and per processor second of the \
         process; median [min - max]",
        &[
            "how",
            "steps",
            "runs",
            "particle-steps/s median [min - max]",
            "relative to the bench",
            "particle-steps per cpu second",
            "relative to the bench (cpu)",
        ],
    );
    let Some(dir) = scratch() else {
        return t;
    };
    let path = dir.join("pile_run.json");
    let scene = Case::Pile.scene(pile);
    if scene.save(&path).is_err() {
        return t;
    }
    let (mut run, mut bench) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        if let Some(o) = sand_run(&path, steps, 1) {
            run.push((o.rate, o.cpu_rate));
        }
        if let Some(s) = in_process(&path, steps) {
            let cpu = s.cpu_s.map(|c| (s.discs * s.steps as usize) as f64 / c);
            bench.push((s.throughput(), cpu));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let spread = |v: &[(f64, Option<f64>)]| {
        (
            Rate::of(v.iter().map(|r| r.0).collect()),
            Rate::of(v.iter().filter_map(|r| r.1).collect()),
        )
    };
    let (b, bc) = spread(&bench);
    let (r, rc) = spread(&run);
    let ratio = |a: &Rate, b: &Rate| {
        if a.count > 0 && b.count > 0 {
            format!("{:.3}", a.median / b.median)
        } else {
            "-".into()
        }
    };
    t.row(vec![
        "bench (in process)".into(),
        steps.to_string(),
        b.count.to_string(),
        b.to_string(),
        "1".into(),
        bc.to_string(),
        "1".into(),
    ]);
    t.row(vec![
        "sand run (fresh process)".into(),
        steps.to_string(),
        r.count.to_string(),
        r.to_string(),
        ratio(&r, &b),
        rc.to_string(),
        ratio(&rc, &bc),
    ]);
    t
}

/// The scene file at `path` loaded and built in this process and run `steps` steps on a pool
/// of one thread by `sand run`'s driver, with `sand run`'s stretches (no frames, no probes):
/// its summary.
fn in_process(path: &Path, steps: u64) -> Option<crate::run::Summary> {
    let mut w = build(&Scene::load(path).ok()?).ok()?;
    super::race::with_threads(1, || {
        let cuts = crate::run::Cuts {
            periods: &[0, 0],
            origin: 0,
        };
        crate::run::run_cut(
            &mut w,
            steps,
            cuts,
            |_| false,
            |_, _| Ok::<(), crate::sim::SimError>(()),
            |_| {},
        )
        .ok()
    })
}

/// Timed blocks of each skin's run in [`skins`].
const SKIN_BLOCKS: u64 = 5;

/// A silo discharging through a slit: the pile's discs over a floor cut at its middle by a
/// slit of 6 mean diameters, a catch floor 0.3 m below.
pub fn silo_scene(pile: &Pile) -> Scene {
    let (atoms, width) = pile.sized(pile.atoms.len().min(10_000));
    let mean = atoms.iter().map(|a| a.r).sum::<f64>() / atoms.len().max(1) as f64;
    let half = 6.0 * mean;
    let c = 0.5 * width;
    pile::scene(&atoms, width, |v| {
        v["walls"] = serde_json::json!([
            {"type": "segment", "a": [0.0, 0.0], "b": [c - half, 0.0], "material": "grain"},
            {"type": "segment", "a": [c + half, 0.0], "b": [width, 0.0], "material": "grain"},
            {"type": "plane", "point": [0.0, -0.3], "normal": [0.0, 1.0], "material": "grain"},
            {"type": "plane", "point": [0.0, 0.0], "normal": [1.0, 0.0], "material": "grain"},
            {"type": "plane", "point": [width, 0.0], "normal": [-1.0, 0.0], "material": "grain"}
        ]);
    })
}

/// The cost of each fixed skin, and of the adapted one, on the pile, the collapse and the
/// silo's discharge (one thread, in this process). The collapse and the discharge are first
/// run `warm` steps (to where they flow); each skin then runs `steps` from a copy of that
/// state. The skin changes the list, not the forces: each case's end state must be the same to
/// the bit whatever the skin.
pub fn skins(pile: &Pile, skins: &[f64], warm: u64, steps: u64) -> Table {
    let mut t = Table::new(
        "Neighbour skin: fixed skins against the adapted one",
        &format!(
            "one thread; the collapse and the silo first run {warm} steps from rest (untimed), \
             then each skin runs {steps} steps from a copy of that state (the pile from its \
             start); the skin as a fraction of the mean diameter (scene: neighbour_skin, \
             default 0.1); 'adapted' starts from 0.1 and grows where the discs would cross it \
             in under 200 steps (up to a largest diameter); one run each in {SKIN_BLOCKS} timed \
             blocks (the figure: the whole run's cost; the spread: its blocks'); the end \
             states compared to the bit across skins"
        ),
        &[
            "case",
            "skin / mean diameter",
            "ns/particle-step [fastest - slowest block]",
            "relative to the best fixed skin",
            "list builds",
            "last skin / mean diameter",
            "same bits as the first",
        ],
    );
    let cases = [
        ("settled pile", Case::Pile.scene(pile), 0),
        ("collapse", Case::Flow.scene(pile), warm),
        ("silo discharge", silo_scene(pile), warm),
    ];
    for (name, scene, warm) in cases {
        let Ok(mut start) = build(&scene) else {
            continue;
        };
        if start.advance(warm).is_err() {
            continue;
        }
        let d = start.discs();
        let mean = 2.0 * d.radius.iter().sum::<f64>() / d.len().max(1) as f64;
        // (label, skin, fixed)
        let mut configs: Vec<(String, f64, bool)> =
            skins.iter().map(|&s| (format!("{s}"), s, true)).collect();
        configs.push(("adapted (from 0.1)".into(), 0.1, false));
        let mut rows = Vec::new();
        let mut first: Option<Vec<u64>> = None;
        for (label, skin, fixed) in configs {
            let mut w = start.clone();
            w.set_skin(skin * mean);
            w.set_fixed_skin(fixed);
            let builds = w.neighbours().builds();
            // The steps in blocks, each timed: the figure is the whole run's cost (a flow is
            // not a steady state, the blocks differ by what the discs do), the spread the
            // blocks'.
            let per_block = steps.div_ceil(SKIN_BLOCKS).max(1);
            let discs = w.discs().len() as f64;
            let mut blocks = Vec::new();
            let mut ok = true;
            for _ in 0..SKIN_BLOCKS {
                let clock = std::time::Instant::now();
                ok &= w.advance(per_block).is_ok();
                blocks.push(clock.elapsed().as_secs_f64() * 1e9 / (discs * per_block as f64));
            }
            let ns = if ok {
                blocks.iter().sum::<f64>() / blocks.len() as f64
            } else {
                f64::NAN
            };
            let spread = Rate::of(blocks);
            let ns_text = format!("{} [{} - {}]", num(ns), num(spread.min), num(spread.max));
            let bits = super::race::bits(&w);
            let same = first.get_or_insert_with(|| bits.clone()) == &bits;
            rows.push((
                label,
                fixed,
                ns,
                ns_text,
                w.neighbours().builds() - builds,
                w.list_skin() / mean,
                same,
            ));
        }
        let best = rows
            .iter()
            .filter(|r| r.1)
            .map(|r| r.2)
            .fold(f64::INFINITY, f64::min);
        for (label, _, ns, ns_text, builds, last, same) in rows {
            t.row(vec![
                name.to_string(),
                label,
                ns_text,
                format!("{:.2}", ns / best),
                builds.to_string(),
                format!("{last:.3}"),
                same.to_string(),
            ]);
        }
    }
    t
}
