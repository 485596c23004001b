//! A seeded fuzzer of the two ways input comes in: scene files (the example scenes of
//! `assets/scenes`, mutated: numbers pushed to extremes, values of the wrong type, fields
//! removed, added and renamed, elements duplicated, text cut and bytes flipped) and Lua
//! scripts (random calls of the `sand` API with random arguments, mixed with hostile
//! snippets). Each case must end in an answer: a scene is refused with the element named
//! (`walls[2].radius`, or a line and column), or it builds and steps; a script ends or is
//! stopped by a limit. Nothing may panic, and no message may leak a Rust type name.
//!
//! Most cases run in this process, through the library, for speed; a smaller number go through
//! the binary (`sand run`) under `ulimit -v`, for the exit codes. The normal suite runs a few
//! hundred cases; the `#[ignore]`d variants run `SAND_FUZZ_CASES` (default 100,000) from seed
//! `SAND_FUZZ_SEED` (default 1) and print what they saw (docs/fuzzing.md has the figures).

mod lua;
mod mutate;

use lua::fuzz_lua;
use mutate::{example_scenes, mutated_scene};
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use sand::scene::{Scene, SceneError, build, validate::disc_total, validate::validate};
use serde_json::Value;
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The message of a caught panic (a `String` or a `&str`; empty for another payload).
pub(crate) fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}
use std::time::{Duration, Instant};

/// Largest scene (in discs) a case builds and steps; a larger one is only validated (a valid
/// scene of 2e7 discs is gigabytes, which the fuzzer must not spend on every case).
const BUILD_AT_MOST: usize = 20_000;
/// Steps a built scene runs.
const STEPS: u64 = 3;
/// Peak resident memory of this test process allowed over a whole fuzzing run (bytes).
const PEAK_RSS_BOUND: u64 = 1 << 30;

pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub(crate) fn below(r: &mut ChaCha8Rng, n: usize) -> usize {
    (r.next_u64() % n.max(1) as u64) as usize
}

pub(crate) fn chance(r: &mut ChaCha8Rng, p: f64) -> bool {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64 <= p
}

pub(crate) fn pick<'a, T>(r: &mut ChaCha8Rng, xs: &'a [T]) -> &'a T {
    &xs[below(r, xs.len())]
}

/// Words that must not reach the user: Rust's names of types.
const LEAKS: [&str; 9] = [
    "struct ",
    "u32",
    "u64",
    "usize",
    "f64",
    "WallSpec",
    "WallFields",
    "DiscSpec",
    "GeneratorSpec",
];

/// Checks what the user would read.
pub(crate) fn check_message(what: &str, m: &str) {
    for leak in LEAKS {
        assert!(!m.contains(leak), "{what}: `{leak}` leaks into: {m}");
    }
    assert!(
        m.len() < 4000,
        "{what}: a message of {} bytes: {m}",
        m.len()
    );
}

/// What became of the scene cases.
#[derive(Debug, Default)]
pub(crate) struct Tally {
    pub(crate) outcomes: BTreeMap<String, usize>,
    pub(crate) slowest: Duration,
    pub(crate) slowest_case: u64,
    /// The longest time a chunk stopped by the time limit took past the limit (reported, not
    /// asserted: it is the machine's load as much as the sandbox's).
    pub(crate) overrun: Duration,
}

impl Tally {
    pub(crate) fn add(&mut self, what: &str) {
        *self.outcomes.entry(what.to_string()).or_default() += 1;
    }
}

/// One scene case, in this process: parse, validate, build, a few steps.
fn scene_case(r: &mut ChaCha8Rng, scenes: &[(String, Value)], tally: &mut Tally) {
    let (base, text) = mutated_scene(r, scenes);
    let what = format!("mutation of {base}");
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let Ok(text) = String::from_utf8(text) else {
            return "not UTF-8 (refused by the reader)".to_string();
        };
        let scene = match Scene::from_json(&text) {
            Ok(s) => s,
            Err(e) => {
                let m = e.to_string();
                check_message(&what, &m);
                assert!(
                    matches!(e, SceneError::Parse { .. } | SceneError::Invalid { .. }),
                    "{what}: {e:?}"
                );
                return "refused: parse".to_string();
            }
        };
        if let Err(e) = validate(&scene) {
            let m = e.to_string();
            check_message(&what, &m);
            let SceneError::Invalid { at, .. } = &e else {
                panic!("{what}: validation gave {e:?}");
            };
            assert!(!at.is_empty(), "{what}: no element named: {m}");
            return "refused: validate".to_string();
        }
        if disc_total(&scene) > BUILD_AT_MOST {
            return "valid, too large to build here".to_string();
        }
        let mut world = match build(&scene) {
            Ok(w) => w,
            Err(e) => {
                let m = e.to_string();
                check_message(&what, &m);
                if let SceneError::Invalid { at, .. } = &e {
                    assert!(!at.is_empty(), "{what}: no element named: {m}");
                }
                return "refused: build".to_string();
            }
        };
        match world.advance(STEPS) {
            Ok(()) => "ran".to_string(),
            Err(e) => {
                check_message(&what, &e.to_string());
                "diverged".to_string()
            }
        }
    }));
    match outcome {
        Ok(o) => tally.add(&o),
        Err(p) => {
            panic!("{what}: panicked: {}", panic_message(&*p));
        }
    }
}

/// Peak resident memory of this process (bytes), from the kernel.
fn peak_rss() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kib| kib * 1024)
}

/// The first case of a long run (`SAND_FUZZ_FIRST`, default 0), to replay one case alone.
pub(crate) fn first_case() -> u64 {
    env_or("SAND_FUZZ_FIRST", 0)
}

fn fuzz_scenes(seed: u64, cases: u64) -> Tally {
    let scenes = example_scenes();
    let mut tally = Tally::default();
    for case in first_case()..first_case() + cases {
        let mut r = rng(seed.wrapping_mul(1_000_003).wrapping_add(case));
        let start = Instant::now();
        scene_case(&mut r, &scenes, &mut tally);
        let took = start.elapsed();
        if took > tally.slowest {
            tally.slowest = took;
            tally.slowest_case = case;
        }
    }
    tally
}

// ---------------------------------------------------------------- the binary

/// Virtual memory of each child `sand` (KiB).
const CHILD_KIB: u64 = 1_536 * 1024;

/// Where a refusal names its element: after the file name, a path or a position.
fn names_an_element(stderr: &str) -> bool {
    [
        "line ",
        "discs",
        "walls",
        "generators",
        "materials",
        "settings",
        "pairs",
        "probes",
        "state",
        "version",
        "gravity",
        "not a regular file",
        "not UTF-8",
    ]
    .iter()
    .any(|w| stderr.contains(w))
}

/// Peak resident memory of the largest child waited for (bytes).
fn children_peak_rss() -> u64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_CHILDREN, &mut u);
        u.ru_maxrss as u64 * 1024
    }
}

fn fuzz_cli(seed: u64, cases: u64) -> BTreeMap<String, usize> {
    let scenes = example_scenes();
    let dir = std::env::temp_dir().join(format!("sand-fuzz-cli-{}-{seed}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("case.json");
    let mut codes = BTreeMap::new();
    for case in first_case()..first_case() + cases {
        let mut r = rng(seed.wrapping_mul(3_000_017).wrapping_add(case));
        let (base, text) = mutated_scene(&mut r, &scenes);
        std::fs::write(&file, &text).unwrap();
        let o = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v {CHILD_KIB}; exec \"$0\" --threads 1 run \"$1\" --steps 20 --quiet"
            ))
            .arg(env!("CARGO_BIN_EXE_sand"))
            .arg(&file)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        let code = o.status.code();
        let what = format!("case {case} (a mutation of {base}): exit {code:?}\n{stderr}");
        assert!(matches!(code, Some(0 | 2 | 3)), "{what}");
        assert!(!stderr.contains("panicked"), "{what}");
        if code == Some(2) {
            assert!(stderr.starts_with("error: "), "{what}");
            assert!(names_an_element(&stderr), "no element named: {what}");
            check_message(&what, &stderr);
        }
        *codes.entry(format!("exit {}", code.unwrap())).or_default() += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    codes
}

pub(crate) fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn report(what: &str, seed: u64, cases: u64, tally: &Tally) {
    println!(
        "{what}: seed {seed}, {cases} cases: {:?}; slowest case {} took {:.3} s; longest past \
         a time limit {:.3} s; peak RSS of this process {} MiB",
        tally.outcomes,
        tally.slowest_case,
        tally.slowest.as_secs_f64(),
        tally.overrun.as_secs_f64(),
        peak_rss() >> 20
    );
    assert!(
        peak_rss() < PEAK_RSS_BOUND,
        "peak RSS {} MiB",
        peak_rss() >> 20
    );
}

#[test]
fn fuzz_scenes_quick() {
    let t = fuzz_scenes(1, 400);
    report("scenes", 1, 400, &t);
    // The mutations reach every stage, or the fuzzer tests less than it says.
    for stage in ["refused: parse", "refused: validate", "ran"] {
        assert!(
            t.outcomes.get(stage).copied().unwrap_or(0) > 0,
            "{:?}",
            t.outcomes
        );
    }
}

#[test]
fn fuzz_lua_quick() {
    let t = fuzz_lua(1, 300);
    report("lua", 1, 300, &t);
    assert!(
        t.outcomes.get("ran").copied().unwrap_or(0) > 0,
        "{:?}",
        t.outcomes
    );
    assert!(
        t.outcomes.get("Runtime").copied().unwrap_or(0) > 0,
        "{:?}",
        t.outcomes
    );
}

#[test]
fn fuzz_cli_quick() {
    let codes = fuzz_cli(1, 24);
    println!(
        "cli: 24 cases: {codes:?}; largest child's peak RSS {} MiB",
        children_peak_rss() >> 20
    );
    assert!(codes.contains_key("exit 2"), "{codes:?}");
}

#[test]
#[ignore = "100,000 cases: minutes"]
fn fuzz_scenes_long() {
    let (seed, cases) = (
        env_or("SAND_FUZZ_SEED", 1),
        env_or("SAND_FUZZ_CASES", 100_000),
    );
    let t = fuzz_scenes(seed, cases);
    report("scenes", seed, cases, &t);
}

#[test]
#[ignore = "100,000 cases: minutes"]
fn fuzz_lua_long() {
    let (seed, cases) = (
        env_or("SAND_FUZZ_SEED", 1),
        env_or("SAND_FUZZ_CASES", 100_000),
    );
    let t = fuzz_lua(seed, cases);
    report("lua", seed, cases, &t);
}

#[test]
#[ignore = "thousands of runs of the binary: minutes"]
fn fuzz_cli_long() {
    let (seed, cases) = (
        env_or("SAND_FUZZ_SEED", 1),
        env_or("SAND_FUZZ_CASES", 2_000),
    );
    let codes = fuzz_cli(seed, cases);
    let peak = children_peak_rss();
    println!(
        "cli: seed {seed}, {cases} cases: {codes:?}; largest child's peak RSS {} MiB",
        peak >> 20
    );
    assert!(peak < CHILD_KIB * 1024);
}
