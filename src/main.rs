//! The `sand` command: with no subcommand the GUI, on a scene file or the built-in default
//! scene; `sand run` and the other subcommands work headless.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sand::app::SandApp;
use sand::io::{FrameFormat, Frames, series};
use sand::run::{Cuts, Goal, Probing, run_cut};
use sand::scene::{Scene, SceneError, WallShape, build, build_with, probes, spline, state};
use sand::sim::probes::Recorder;
use sand::sim::{Kernel, SimError};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sand",
    version,
    about = "2D DEM editor and viewer for granular flows"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Scene to open in the GUI (default: the built-in debris-flow slope).
    scene: Option<PathBuf>,
    /// GUI: start playing at once.
    #[arg(long)]
    play: bool,
    /// GUI: show the force chains.
    #[arg(long)]
    forces: bool,
    /// GUI: pause the run when its time reaches this (s).
    #[arg(long, value_name = "T")]
    pause_at: Option<f64>,
    /// GUI: show the displacements from the scene's start (arrows to scale).
    #[arg(long)]
    displacements: bool,
    /// GUI: replay a LAMMPS dump series (an export folder or dump files) instead of a run.
    #[arg(long, value_name = "DUMPS")]
    replay: Vec<PathBuf>,
    /// Threads for the simulation (default: one per core). Results are the same to the bit
    /// whatever the number.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene headless.
    Run(RunArgs),
    /// Build a scene with a Lua script (see docs/lua-api.md), write it, optionally run it.
    Script(ScriptArgs),
    /// Speed against error, scaling, size ratio, the cost of each term, the race with LAMMPS.
    Bench(BenchArgs),
    /// Export a scene for another engine (LAMMPS: data file and input deck).
    Export(ExportArgs),
    /// Read back a LAMMPS dump series (from `sand export lammps`, or any `dump custom`):
    /// frame summaries, probes, CSV/VTK frames.
    Import(ImportArgs),
}

#[derive(clap::Args)]
struct ExportArgs {
    #[command(subcommand)]
    to: ExportTo,
}

#[derive(Subcommand)]
enum ExportTo {
    /// A LAMMPS run of the scene: DIR/data.sand, DIR/in.sand (`lmp -in in.sand`, or
    /// `mpirun -np N lmp -in in.sand`), DIR/scene.json and DIR/sand_export.json.
    Lammps(LammpsExportArgs),
}

#[derive(clap::Args)]
struct LammpsExportArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    /// Folder for the data file and the deck.
    dir: PathBuf,
    /// Simulated time the deck runs (s).
    #[arg(long, default_value_t = 1.0)]
    time: f64,
    /// A dump frame every K steps.
    #[arg(long, value_name = "K", default_value_t = 1000)]
    every: u64,
}

#[derive(clap::Args)]
struct ImportArgs {
    /// Dump files, or an export folder (its dump.sand, manifest and scene).
    #[arg(required = true)]
    dumps: Vec<PathBuf>,
    /// The scene the run came from (walls, materials, probes), if not in the export folder.
    #[arg(long, value_name = "SCENE.json")]
    scene: Option<PathBuf>,
    /// Write every frame (and the probes) into this folder.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Format of the frames written.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// VTK frames: add the contact forces as lines.
    #[arg(long)]
    contacts: bool,
}

/// Writes the LAMMPS export of a scene and lists what was not exported.
fn export_lammps(args: &LammpsExportArgs) -> Result<(), Failure> {
    let name = args.scene.display().to_string();
    let scene = load(&args.scene)?;
    if !(args.time.is_finite() && args.time > 0.0) {
        return Err(Failure::BadInput(anyhow::anyhow!(
            "--time must be a positive number of seconds"
        )));
    }
    let world = build(&scene).map_err(|e| Failure::BadInput(anyhow::anyhow!("{name}: {e}")))?;
    let opts = sand::io::lammps_export::ExportOptions {
        duration_s: args.time,
        dump_every: args.every,
    };
    let export = sand::io::lammps_export::export(&scene, &world, &opts)
        .map_err(|e| Failure::BadInput(anyhow::anyhow!("{name}: {e}")))?;
    export
        .write(&args.dir)
        .with_context(|| format!("writing {}", args.dir.display()))
        .map_err(Failure::Other)?;
    let m = &export.manifest;
    println!(
        "{}: {} discs, {} wall atoms, {} atom types, {} steps of {:e} s, a frame every {} steps",
        args.dir.display(),
        m.discs,
        m.wall_atoms,
        m.types.len(),
        m.steps,
        m.dt,
        m.dump_every
    );
    for n in export.not_exported() {
        println!("not exported: {n}");
    }
    for n in export.differences() {
        println!("differs: {n}");
    }
    println!(
        "run: cd {} && lmp -in in.sand   (or mpirun -np N lmp -in in.sand); then sand import {}",
        args.dir.display(),
        args.dir.display()
    );
    Ok(())
}

/// Reads a dump series back: a line per frame, and the frames and probes with --out.
fn import(args: &ImportArgs) -> Result<(), Failure> {
    use sand::replay::Replay;
    let mut replay = Replay::open(&args.dumps).map_err(|e| Failure::BadInput(e.into()))?;
    if let Some(p) = &args.scene {
        let scene = load(p)?;
        replay
            .set_scene(scene)
            .map_err(|e| Failure::BadInput(anyhow::anyhow!("{}: {e}", p.display())))?;
    }
    println!("{} frames", replay.len());
    println!("time_s,discs,kinetic_J,rotational_J,front_m");
    for k in 0..replay.len() {
        let f = replay.frame(k).map_err(|e| Failure::BadInput(e.into()))?;
        let s = replay.summary(k, &f);
        println!(
            "{},{},{},{},{}",
            s.time, s.discs, s.kinetic, s.rotational, s.front
        );
    }
    if let Some(dir) = &args.out {
        let n = replay
            .export(dir, args.format.into(), args.contacts)
            .map_err(|e| Failure::BadInput(e.into()))?;
        println!("{n} frames written to {}", dir.display());
    }
    Ok(())
}

#[derive(clap::Args)]
struct BenchArgs {
    /// The short version (smaller N, fewer steps): under two minutes.
    #[arg(long)]
    quick: bool,
    /// Largest N of the scaling tables (default: 1e6, or 1e4 with --quick).
    #[arg(long)]
    max_n: Option<usize>,
    /// Folder for the CSV tables and report.md.
    #[arg(long, default_value = "target/bench")]
    out: PathBuf,
    /// Also run LAMMPS (`lmp`, and `mpirun` for two ranks), if installed, on the same pile.
    #[arg(long)]
    lammps: bool,
    /// Only the tables of issue 19 (users' path against LAMMPS on the pile and the flow,
    /// `sand run` against the bench, skins, threads, scaling); LAMMPS runs when installed.
    #[arg(long, conflicts_with = "quick")]
    issue19: bool,
    /// With --issue19: steps of the flowing case (default 100,000).
    #[arg(long, requires = "issue19")]
    flow_steps: Option<u64>,
    /// With --issue19: steps of the settled pile's runs (default 10,000).
    #[arg(long, requires = "issue19")]
    pile_steps: Option<u64>,
    /// Only the polygon rows of issue 18 (a settled pile of polygons against discs of the
    /// same N, polygon scaling from 1e3 to 1e5, or to --max-n); with --quick, fewer steps.
    #[arg(long, conflicts_with = "issue19")]
    polygons: bool,
    /// Internal: build and run the pile of N discs in this process and print its memory
    /// figures (used by the bench's memory table).
    #[arg(long, hide = true, value_name = "N")]
    memory_probe: Option<usize>,
}

/// Runs the bench and writes its tables.
fn bench(args: &BenchArgs) -> Result<(), Failure> {
    if let Some(n) = args.memory_probe {
        let m = sand::bench::race::memory_probe(n, 20)
            .ok_or_else(|| Failure::Other(anyhow::anyhow!("the memory probe failed")))?;
        println!("{} {} {}", m.before, m.build_peak, m.run_peak);
        return Ok(());
    }
    let opts = sand::bench::Options {
        quick: args.quick,
        max_n: args
            .max_n
            .unwrap_or(if args.quick { 10_000 } else { 1_000_000 }),
        lammps: args.lammps,
        kernel: kernel_from_env(),
    };
    let start = std::time::Instant::now();
    let tables = if args.polygons {
        let max_n = args.max_n.unwrap_or(100_000);
        sand::bench::polygon_tables(max_n, args.quick, args.lammps, |what| {
            eprintln!("bench: {what}…")
        })
    } else if args.issue19 {
        let mut o = sand::bench::Issue19::default();
        if let Some(n) = args.flow_steps {
            o.flow_steps = n;
        }
        if let Some(n) = args.max_n {
            o.max_n = n;
        }
        if let Some(n) = args.pile_steps {
            o.pile_steps = n;
        }
        sand::bench::issue19(o, |what| eprintln!("bench: {what}…"))
    } else {
        sand::bench::run(opts, |what| eprintln!("bench: {what}…"))
    };
    let flags = if args.polygons {
        if args.quick {
            " --polygons --quick"
        } else {
            " --polygons"
        }
    } else if args.quick {
        " --quick"
    } else if args.issue19 {
        " --issue19"
    } else {
        ""
    };
    let header = format!(
        "# sand bench{flags}

Command: `sand bench{flags}` ({:.0} s on {} cores).
",
        start.elapsed().as_secs_f64(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    for t in &tables {
        println!("{}", t.markdown());
    }
    sand::bench::report::write(&tables, &header, &args.out)
        .map_err(|e| Failure::Other(anyhow::anyhow!("writing {}: {e}", args.out.display())))?;
    println!("tables written to {}", args.out.display());
    Ok(())
}

#[derive(clap::Args)]
struct ScriptArgs {
    /// The Lua script.
    script: PathBuf,
    /// Write the scene the script built.
    #[arg(long, value_name = "SCENE.json")]
    out: Option<PathBuf>,
    /// Run the scene the script built, as `sand run` does, and print the summary.
    #[arg(long)]
    run: bool,
    /// With --run: run until this simulated time (s); default one second more.
    #[arg(long, requires = "run", conflicts_with = "steps")]
    time: Option<f64>,
    /// With --run: run this many steps.
    #[arg(long, requires = "run")]
    steps: Option<u64>,
    /// With --run: write the end state as a scene.
    #[arg(long = "final", value_name = "OUT.json", requires = "run")]
    final_state: Option<PathBuf>,
    /// Seconds of script time allowed (not counting the simulation in `sand.run`).
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    time_limit: f64,
    /// Memory allowed to the script (MiB).
    #[arg(long, value_name = "MIB", default_value_t = 256)]
    memory_limit: usize,
    /// No progress bar, whatever the terminal.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scene file (JSON).
    scene: PathBuf,
    /// Run until this simulated time (s).
    #[arg(long, conflicts_with = "steps")]
    time: Option<f64>,
    /// Run this many steps.
    #[arg(long)]
    steps: Option<u64>,
    /// Build the neighbour list with the scene's neighbour_skin alone (by default the skin
    /// grows from it where the discs move fast; the bits are the same, only the cost changes).
    #[arg(long)]
    fixed_skin: bool,
    /// Stop early once the unbalanced-force ratio (mean net force over mean contact force)
    /// is below this (looked at every 256 steps); --time or --steps bound the run.
    #[arg(long, value_name = "X")]
    until_ratio: Option<f64>,
    /// Write the end state as a scene, which reopens and continues.
    #[arg(long = "final", value_name = "OUT.json")]
    final_state: Option<PathBuf>,
    /// Write a frame every K steps (needs --out).
    #[arg(long, value_name = "K", requires = "out")]
    every: Option<u64>,
    /// Folder for frames.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Format of the frames.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// VTK frames: add the contact forces as lines.
    #[arg(long)]
    contacts: bool,
    /// No progress bar, whatever the terminal.
    #[arg(long)]
    quiet: bool,
}

/// Frame formats on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    /// One CSV file per frame: id,x,y,vx,vy,omega,radius.
    Csv,
    /// VTK XML for ParaView: a .vtu per frame and frames.pvd.
    Vtk,
    /// A LAMMPS text dump for OVITO: dump.lammpstrj.
    Lammps,
}

impl From<Format> for FrameFormat {
    fn from(f: Format) -> Self {
        match f {
            Format::Csv => FrameFormat::Csv,
            Format::Vtk => FrameFormat::Vtk,
            Format::Lammps => FrameFormat::Lammps,
        }
    }
}

/// How a run ended, for the exit code.
enum Failure {
    BadInput(anyhow::Error),
    Diverged(anyhow::Error),
    Other(anyhow::Error),
}

impl From<SimError> for Failure {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Diverged(_) => Failure::Diverged(e.into()),
            SimError::StepAboveCritical { .. } => Failure::BadInput(e.into()),
        }
    }
}

fn load(path: &Path) -> Result<Scene, Failure> {
    let scene = Scene::load(path).map_err(|e| match e {
        SceneError::Io { .. } => Failure::BadInput(anyhow::Error::new(e)),
        _ => Failure::BadInput(anyhow::anyhow!("{}: {e}", path.display())),
    })?;
    Ok(scene)
}

/// Refuses, before anything runs, the values of `--time`, `--every` and outputs that cannot be
/// written (`--final` onto what is not a regular file, into a missing or read-only folder;
/// `--out` that cannot be made a folder): a run of 20,000 steps must not end in "cannot write".
fn check_run_args(args: &RunArgs) -> Result<(), Failure> {
    let bad = |m: String| Err(Failure::BadInput(anyhow::anyhow!(m)));
    if let Some(t) = args.time
        && !(t.is_finite() && t >= 0.0)
    {
        return bad(format!(
            "--time must be a finite simulated time of at least 0 s, got {t}"
        ));
    }
    if args.every == Some(0) {
        return bad("--every must be at least 1 (a frame every K steps)".to_string());
    }
    if let Some(out) = &args.final_state {
        sand::files::check_writable(out)
            .or_else(|e| bad(format!("--final {}: {e}", out.display())))?;
    }
    if let Some(dir) = &args.out {
        sand::files::check_folder(dir).or_else(|e| bad(format!("--out {}: {e}", dir.display())))?;
    }
    Ok(())
}

/// The kernels the hot loops take: `SAND_LANES=sse2` asks for the portable lanes (SSE2 on
/// x86-64) whatever the processor has; otherwise AVX2 where it has it. The bits are the same.
fn kernel_from_env() -> Kernel {
    match std::env::var("SAND_LANES").as_deref() {
        Ok("sse2") => Kernel::Portable,
        _ => Kernel::Auto,
    }
}

fn run_scene(scene: &Scene, name: &str, args: &RunArgs) -> Result<(), Failure> {
    check_run_args(args)?;
    let mut world = build_with(scene, kernel_from_env()).map_err(|e| match e {
        SceneError::Sim(SimError::Diverged(d)) => Failure::Diverged(anyhow::anyhow!("{name}: {d}")),
        e => Failure::BadInput(anyhow::anyhow!("{name}: {e}")),
    })?;
    world.set_fixed_skin(args.fixed_skin);
    for (k, w) in scene.walls.iter().enumerate() {
        if let WallShape::Spline(curve) = &w.shape {
            let at = format!("walls[{k}]");
            if let Ok(n) = spline::segment_count(&at, curve) {
                let points = curve.points.len();
                println!("{at}: spline of {points} control points, {n} segments");
            }
        }
    }
    let goal = match (args.time, args.steps) {
        (Some(t), _) => Goal::Time(t),
        (_, Some(n)) => Goal::Steps(n),
        (None, None) => Goal::Time(world.time() + 1.0),
    };
    let steps = goal.steps_from(&world);
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating {}", dir.display()))
            .map_err(Failure::Other)?;
    }
    let show = !args.quiet && std::io::stderr().is_terminal();
    let bar = ProgressBar::with_draw_target(
        Some(steps),
        if show {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {per_sec}  eta {eta}")
            .expect("a valid template"),
    );
    let every = args.every.unwrap_or(0);
    let mut frames = match &args.out {
        Some(dir) => Some(
            Frames::new(dir, args.format.into(), args.contacts)
                .with_context(|| format!("creating {}", dir.display()))
                .map_err(Failure::Other)?,
        ),
        None => None,
    };
    let writing = |e: std::io::Error| Failure::Other(anyhow::anyhow!("writing a frame: {e}"));
    if every > 0
        && let Some(f) = &mut frames
    {
        f.write(&world).map_err(writing)?;
    }
    let total = world.discs().len();
    let probe_list = probes::probes_of(scene, total, Some(world.polygons().len()))
        .map_err(|e| Failure::BadInput(e.into()))?;
    let mut recorder = (!probe_list.is_empty()).then(|| Recorder::new(probe_list));
    if let Some(r) = &mut recorder {
        r.sample(&world);
    }
    let probe_every = scene.settings.probe_every;
    if let Some(x) = args.until_ratio
        && !(x.is_finite() && x > 0.0)
    {
        return Err(Failure::BadInput(anyhow::anyhow!(
            "--until-ratio must be a positive number, got {x}"
        )));
    }
    let settled = |w: &sand::sim::World| {
        args.until_ratio
            .is_some_and(|x| sand::sim::probes::unbalanced_ratio(w).is_some_and(|r| r < x))
    };
    // Stretches cut only at the samples and frames (the impulses are summed in the step).
    world.reset_wall_impulse();
    let periods = [if recorder.is_some() { probe_every } else { 0 }, every];
    let cuts = Cuts {
        periods: &periods,
        origin: 0,
    };
    let mut probing = recorder.as_mut().map(|recorder| Probing {
        recorder,
        every: probe_every,
    });
    let result: Result<_, Failure> = run_cut(
        &mut world,
        steps,
        cuts,
        settled,
        |w, k| {
            if let Some(p) = &mut probing {
                p.at(w, k);
            }
            if every > 0
                && k % every == 0
                && let Some(f) = &mut frames
            {
                f.write(w).map_err(writing)?;
            }
            Ok(())
        },
        |k| bar.set_position(k),
    );
    bar.finish_and_clear();
    let summary = result?;
    if let Some(x) = args.until_ratio {
        let ratio = sand::sim::probes::unbalanced_ratio(&world)
            .map_or("none (no contact)".to_string(), |r| format!("{r:.3e}"));
        if settled(&world) {
            println!(
                "settled: unbalanced-force ratio {ratio} < {x:e} at t = {:.6} s",
                world.time()
            );
        } else {
            println!(
                "not settled: unbalanced-force ratio {ratio}, not below {x:e}, at the end of the run \
                 (t = {:.6} s)",
                world.time()
            );
        }
    }
    if let Some(out) = &args.final_state {
        state::capture(scene, &world)
            .save(out)
            .map_err(|e| Failure::Other(e.into()))?;
    }
    if let Some(r) = &recorder {
        match &args.out {
            Some(dir) => {
                let names: Vec<String> =
                    scene.probes.iter().map(|p| p.name().to_string()).collect();
                let paths = series::write_all(r, &names, dir)
                    .map_err(|e| Failure::Other(anyhow::anyhow!("writing the probes: {e}")))?;
                println!("probes: {} series in {}", paths.len(), dir.display());
            }
            None => println!("probes: {} (give --out DIR to write them)", r.probes.len()),
        }
    }
    println!("{summary}");
    Ok(())
}

/// Largest `--time-limit` (s): a thousand years, far below what a deadline can hold.
const MAX_TIME_LIMIT_S: f64 = 3.2e10;

/// Smallest `--memory-limit` (MiB).
const MIN_MEMORY_LIMIT_MIB: usize = 2;

/// Runs a script, writes and runs the scene it built.
fn script(args: &ScriptArgs) -> Result<(), Failure> {
    use sand::script::{ErrorKind, Limits, ScriptHost};
    let name = args.script.display().to_string();
    let bad = |m: String| Failure::BadInput(anyhow::anyhow!(m));
    // A time a Duration cannot hold (above 1.8e19 s) is refused, not a panic.
    let time = std::time::Duration::try_from_secs_f64(args.time_limit)
        .ok()
        .filter(|t| !t.is_zero())
        .ok_or_else(|| {
            bad(format!(
                "--time-limit must be a positive number of seconds (at most {:e}), got {}",
                MAX_TIME_LIMIT_S, args.time_limit
            ))
        })?;
    if args.time_limit > MAX_TIME_LIMIT_S {
        return Err(bad(format!(
            "--time-limit must be at most {MAX_TIME_LIMIT_S:e} s (a thousand years), got {:e}",
            args.time_limit
        )));
    }
    if args.memory_limit < MIN_MEMORY_LIMIT_MIB {
        return Err(bad(format!(
            "--memory-limit must be at least {MIN_MEMORY_LIMIT_MIB} MiB (the Lua state and the \
             sand module need about 1 MiB), got {}",
            args.memory_limit
        )));
    }
    let run_args = RunArgs {
        scene: args.out.clone().unwrap_or_else(|| args.script.clone()),
        time: args.time,
        steps: args.steps,
        until_ratio: None,
        fixed_skin: false,
        final_state: args.final_state.clone(),
        every: None,
        out: None,
        format: Format::Csv,
        contacts: false,
        quiet: args.quiet,
    };
    check_run_args(&run_args)?;
    if let Some(out) = &args.out {
        sand::files::check_writable(out)
            .map_err(|e| bad(format!("--out {}: {e}", out.display())))?;
    }
    let code = sand::files::read_text(&args.script, sand::files::MAX_INPUT_BYTES)
        .map_err(|e| bad(format!("{name}: {e}")))?;
    let limits = Limits {
        memory_bytes: args.memory_limit.saturating_mul(1 << 20),
        time: Some(time),
        ..Limits::default()
    };
    let mut host = ScriptHost::new(Scene::empty(), limits)
        .map_err(|e| Failure::Other(anyhow::anyhow!("{e}")))?;
    host.set_print_sink(Some(Box::new(|line: &str| println!("{line}"))));
    if let Err(e) = host.run_chunk(&name, &code) {
        return Err(match e.kind {
            ErrorKind::Diverged => Failure::Diverged(anyhow::anyhow!("{e}")),
            ErrorKind::Host => Failure::Other(anyhow::anyhow!("{e}")),
            _ => Failure::BadInput(anyhow::anyhow!("{e}")),
        });
    }
    let scene = host.scene();
    let discs = sand::script::all_discs(&scene).len();
    println!(
        "{name}: {discs} discs, {} walls, {} materials",
        scene.walls.len(),
        scene.materials.len()
    );
    if args.out.is_some() || args.run {
        // The same checks as a run: a scene that would not run is not written either.
        build(&scene).map_err(|e| match e {
            SceneError::Sim(SimError::Diverged(d)) => {
                Failure::Diverged(anyhow::anyhow!("{name}: the scene: {d}"))
            }
            e => Failure::BadInput(anyhow::anyhow!("{name}: the scene: {e}")),
        })?;
    }
    if let Some(out) = &args.out {
        scene.save(out).map_err(|e| Failure::Other(e.into()))?;
        println!("wrote {}", out.display());
    }
    if args.run {
        run_scene(&scene, &name, &run_args)?;
    }
    Ok(())
}

/// Opens the GUI; a scene that fails to load is reported in the window, over the default.
fn gui(
    scene: Option<&Path>,
    play: bool,
    forces: bool,
    pause_at: Option<f64>,
    displacements: bool,
    replay: &[PathBuf],
) -> Result<(), Failure> {
    let mut app = SandApp::with_default_scene();
    if !replay.is_empty() {
        let panel = sand::app::replay::ReplayPanel::open(replay)
            .map_err(|e| Failure::BadInput(anyhow::anyhow!("{e}")))?;
        app.replay = Some(panel);
    }
    if let Some(p) = scene {
        app.open(p);
    }
    if displacements {
        app.set_reference();
    }
    app.view.overlays.forces = forces;
    app.pause_at = pause_at;
    if play {
        app.play();
    }
    sand::app::run(app).map_err(|e| Failure::Other(anyhow::anyhow!("the window failed: {e}")))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: setting up {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    let outcome = match cli.command {
        None => gui(
            cli.scene.as_deref(),
            cli.play,
            cli.forces,
            cli.pause_at,
            cli.displacements,
            &cli.replay,
        ),
        Some(Command::Bench(args)) => bench(&args),
        Some(Command::Run(args)) => {
            load(&args.scene).and_then(|s| run_scene(&s, &args.scene.display().to_string(), &args))
        }
        Some(Command::Script(args)) => script(&args),
        Some(Command::Export(args)) => match &args.to {
            ExportTo::Lammps(a) => export_lammps(a),
        },
        Some(Command::Import(args)) => import(&args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::BadInput(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Diverged(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(3)
        }
        Err(Failure::Other(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
