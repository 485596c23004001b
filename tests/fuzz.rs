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

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use sand::scene::{Scene, SceneError, build, validate::disc_total, validate::validate};
use sand::script::{ErrorKind, Limits, ScriptHost, empty_scene};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Largest scene (in discs) a case builds and steps; a larger one is only validated (a valid
/// scene of 2e7 discs is gigabytes, which the fuzzer must not spend on every case).
const BUILD_AT_MOST: usize = 20_000;
/// Steps a built scene runs.
const STEPS: u64 = 3;
/// Peak resident memory of this test process allowed over a whole fuzzing run (bytes).
const PEAK_RSS_BOUND: u64 = 1 << 30;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn below(r: &mut ChaCha8Rng, n: usize) -> usize {
    (r.next_u64() % n.max(1) as u64) as usize
}

fn chance(r: &mut ChaCha8Rng, p: f64) -> bool {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64 <= p
}

fn pick<'a, T>(r: &mut ChaCha8Rng, xs: &'a [T]) -> &'a T {
    &xs[below(r, xs.len())]
}

/// Numbers that break naive code: zeros, signs, the ends of the float range, huge integers.
const EXTREMES: [f64; 18] = [
    0.0,
    -0.0,
    -1.0,
    1.0,
    0.5,
    2.0,
    1e-300,
    5e-324,
    -1e-300,
    1e308,
    -1e308,
    1.7976931348623157e308,
    1e16,
    1e19,
    4e9,
    1e6,
    1e-12,
    3.0,
];

/// Strings a scene knows, so that renames land on real names as often as not.
const WORDS: [&str; 24] = [
    "segment",
    "polyline",
    "arc",
    "plane",
    "spline",
    "regular",
    "dense",
    "local",
    "viscous",
    "rayleigh",
    "auto_global",
    "clamped",
    "tension",
    "natural",
    "chord",
    "function_of_x",
    "nbs",
    "hierarchical",
    "sand",
    "steel",
    "m",
    "",
    "x",
    "velocity",
];

/// Field names of the format, for fields added where they may not belong.
const FIELDS: [&str; 20] = [
    "pos", "radius", "material", "a", "b", "points", "closed", "center", "start", "sweep", "point",
    "normal", "kind", "n", "m", "origin", "seed", "motion", "from", "until",
];

fn random_number(r: &mut ChaCha8Rng, x: Option<f64>) -> Value {
    let v = match (below(r, 4), x) {
        (0, Some(x)) => x * pick(r, &[-1.0, 10.0, 1e3, 1e-3, 1e100, 1e-100, 0.0]),
        (1, Some(x)) => x + pick(r, &[1.0, -1.0, 0.5]),
        _ => *pick(r, &EXTREMES),
    };
    // JSON has no NaN or infinity: serde_json writes them as null, a case of its own.
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

fn random_value(r: &mut ChaCha8Rng) -> Value {
    match below(r, 10) {
        0 => json!("x"),
        1 => json!(true),
        2 => Value::Null,
        3 => json!([]),
        4 => json!({}),
        5 => json!([0, 0, 0]),
        6 => json!([1, 2]),
        7 => json!(u64::MAX),
        8 => json!(-9_223_372_036_854_775_807i64),
        _ => random_number(r, None),
    }
}

/// A random node of `v` (the root included), as a path of keys and indices.
fn random_path(r: &mut ChaCha8Rng, v: &Value) -> Vec<Value> {
    let mut path = Vec::new();
    let mut at = v;
    loop {
        let next = match at {
            Value::Object(m) if !m.is_empty() && !chance(r, 0.15) => {
                let k = m.keys().nth(below(r, m.len())).unwrap().clone();
                let child = &m[&k];
                path.push(Value::String(k));
                child
            }
            Value::Array(a) if !a.is_empty() && !chance(r, 0.15) => {
                let k = below(r, a.len());
                path.push(json!(k));
                &a[k]
            }
            _ => return path,
        };
        at = next;
    }
}

fn node<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    let mut at = v;
    for k in path {
        at = match k {
            Value::String(s) => &mut at[s.as_str()],
            k => &mut at[k.as_u64().unwrap() as usize],
        };
    }
    at
}

/// One mutation of the document `v`.
fn mutate(r: &mut ChaCha8Rng, v: &mut Value) {
    let path = random_path(r, v);
    let op = below(r, 12).min(11);
    // Unknown fields and renamed keys are refused at the parse: rarer, so that most cases
    // reach validation and the build.
    let op = match op {
        9 | 10 => 1,
        11 => 3,
        op => op,
    };
    // Operations on the parent need the node's key.
    if op == 0 && !path.is_empty() {
        let (last, parent) = path.split_last().unwrap();
        match (node(v, parent), last) {
            (Value::Object(m), Value::String(k)) => {
                m.remove(k);
            }
            (Value::Array(a), k) => {
                a.remove(k.as_u64().unwrap() as usize);
            }
            _ => {}
        }
        return;
    }
    let n = node(v, &path);
    match op {
        1 | 2 => {
            // Numbers stay numbers here (a wrong type is op 3): most cases then pass the
            // parse and reach validation, the build and the run.
            if let Some(x) = n.as_f64() {
                *n = random_number(r, Some(x));
            }
        }
        3 => *n = random_value(r),
        4 => {
            if let Value::Array(a) = n
                && !a.is_empty()
            {
                let e = a[below(r, a.len())].clone();
                let times = *pick(r, &[1, 2, 10, 100]);
                a.extend(std::iter::repeat_n(e, times));
            }
        }
        5 => {
            if let Value::Object(m) = n {
                m.insert(pick(r, &FIELDS).to_string(), random_value(r));
            }
        }
        6 => {
            if n.is_string() {
                *n = json!(pick(r, &WORDS));
            } else if let Value::Object(m) = n
                && let Some(k) = m.keys().nth(below(r, m.len().max(1))).cloned()
            {
                let val = m.remove(&k).unwrap();
                m.insert(pick(r, &WORDS).to_string(), val);
            }
        }
        7 => {
            if let Value::Array(a) = n
                && a.len() >= 2
            {
                let (i, j) = (below(r, a.len()), below(r, a.len()));
                a.swap(i, j);
            }
        }
        _ => {
            // Integers scaled up: generators of millions of discs, seeds at the type's end.
            if let Some(x) = n.as_u64() {
                *n = json!(x.saturating_mul(*pick(r, &[10, 1000, 1 << 20, u64::MAX])));
            }
        }
    }
}

/// Text-level damage: the file cut short, a byte changed, a byte inserted.
fn damage(r: &mut ChaCha8Rng, text: &mut Vec<u8>) {
    if text.is_empty() {
        return;
    }
    let k = below(r, text.len());
    match below(r, 3) {
        0 => text.truncate(k),
        1 => text[k] = *pick(r, b"{}[],:\"0-e.9 \\\x00\xff"),
        _ => text.insert(k, *pick(r, b"{}[],:\"0-e.9")),
    }
}

fn example_scenes() -> Vec<(String, Value)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("hard")] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        paths.sort();
        for p in paths {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            out.push((p.file_name().unwrap().to_string_lossy().into_owned(), v));
        }
    }
    out
}

/// A mutated scene's text.
fn mutated_scene(r: &mut ChaCha8Rng, scenes: &[(String, Value)]) -> (String, Vec<u8>) {
    let (name, base) = pick(r, scenes);
    let mut v = base.clone();
    for _ in 0..1 + below(r, 4) {
        mutate(r, &mut v);
    }
    let mut text = if chance(r, 0.5) {
        serde_json::to_vec_pretty(&v).unwrap()
    } else {
        serde_json::to_vec(&v).unwrap()
    };
    if chance(r, 0.1) {
        damage(r, &mut text);
    }
    (name.clone(), text)
}

/// Words that must not reach the user: Rust's names of types.
const LEAKS: [&str; 8] = [
    "struct ",
    "u32",
    "u64",
    "usize",
    "f64",
    "WallSpec",
    "DiscSpec",
    "GeneratorSpec",
];

/// Checks what the user would read.
fn check_message(what: &str, m: &str) {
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
struct Tally {
    outcomes: BTreeMap<String, usize>,
    slowest: Duration,
    slowest_case: u64,
    /// The longest time a chunk stopped by the time limit took past the limit (reported, not
    /// asserted: it is the machine's load as much as the sandbox's).
    overrun: Duration,
}

impl Tally {
    fn add(&mut self, what: &str) {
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
            let m = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{what}: panicked: {m}");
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
fn first_case() -> u64 {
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

// ---------------------------------------------------------------- Lua

fn lua_number(r: &mut ChaCha8Rng) -> String {
    match below(r, 8) {
        0 => "0/0".into(),
        1 => pick(
            r,
            &[
                "math.huge",
                "-math.huge",
                "math.maxinteger",
                "math.mininteger",
            ],
        )
        .to_string(),
        2 => format!("{:e}", pick(r, &EXTREMES)),
        _ => format!(
            "{}",
            *pick(
                r,
                &[0.0, 0.01, 0.005, 1.0, -1.0, 0.1, 2650.0, 1e5, 3.0, 20.0]
            )
        ),
    }
}

fn lua_value(r: &mut ChaCha8Rng, depth: usize) -> String {
    match below(r, 12) {
        0..=4 => lua_number(r),
        5 => format!("'{}'", pick(r, &WORDS)),
        6 => pick(r, &["nil", "true", "false", "{}"]).to_string(),
        7 => format!("{{{}, {}}}", lua_number(r), lua_number(r)),
        8 => format!(
            "{{{}, {}, {}}}",
            lua_number(r),
            lua_number(r),
            lua_number(r)
        ),
        9 if depth < 2 => {
            let n = below(r, 4);
            let pts: Vec<String> = (0..n + 1)
                .map(|_| format!("{{{}, {}}}", lua_number(r), lua_number(r)))
                .collect();
            format!("{{{}}}", pts.join(", "))
        }
        10 => format!("function() return {} end", lua_number(r)),
        _ => "string.rep('n', 1000)".into(),
    }
}

/// The fields each function takes (a few wrong ones are mixed in).
const CALLS: [(&str, &[&str]); 16] = [
    (
        "material",
        &[
            "name",
            "density",
            "kn",
            "kt",
            "friction",
            "restitution",
            "rolling_friction",
        ],
    ),
    ("pair", &["materials", "kn", "friction", "restitution"]),
    (
        "disc",
        &[
            "x", "y", "radius", "material", "vx", "vy", "omega", "fixed", "layer", "density",
        ],
    ),
    (
        "segment",
        &["a", "b", "material", "name", "from", "to", "motion"],
    ),
    ("polyline", &["points", "closed", "material"]),
    ("arc", &["center", "radius", "start", "sweep", "material"]),
    ("plane", &["point", "normal", "material"]),
    (
        "spline",
        &[
            "points",
            "closed",
            "tolerance",
            "curvature",
            "start_tangent",
            "parametrisation",
        ],
    ),
    (
        "lattice",
        &[
            "kind", "n", "m", "x0", "y0", "rmin", "rmax", "radius", "material", "keep", "seed",
            "density",
        ],
    ),
    (
        "settings",
        &[
            "dt",
            "dt_safety",
            "gravity",
            "damping",
            "max_overlap",
            "onset",
            "neighbour_skin",
        ],
    ),
    ("run", &["steps", "time", "to"]),
    ("count", &[]),
    ("bounds", &[]),
    ("clear", &[]),
    ("validate", &[]),
    ("discs", &[]),
];

fn lua_call(r: &mut ChaCha8Rng, dir: &Path) -> String {
    let (f, fields) = pick(r, &CALLS);
    if fields.is_empty() {
        let arg = if chance(r, 0.7) {
            String::new()
        } else {
            lua_value(r, 0)
        };
        return match *f {
            "discs" => format!("for i, d in sand.discs({arg}) do if i > 3 then break end end"),
            f => format!("sand.{f}({arg})"),
        };
    }
    let mut parts = Vec::new();
    for field in fields.iter() {
        if chance(r, 0.6) {
            let v = match *field {
                "n" | "m" if chance(r, 0.7) => format!("{}", below(r, 30)),
                // The simulation in `sand.run` is not bounded by the script's time limit (only
                // by the stop handle): its length stays small here.
                "steps" => format!("{}", below(r, 20)),
                "time" | "to" => format!("{:e}", 1e-5 * below(r, 100) as f64),
                "material" | "name" if chance(r, 0.6) => "'sand'".into(),
                _ => lua_value(r, 0),
            };
            parts.push(format!("{field}={v}"));
        }
    }
    if chance(r, 0.05) {
        parts.push(format!("{}={}", pick(r, &FIELDS), lua_value(r, 0)));
    }
    let _ = dir;
    format!("sand.{f}{{{}}}", parts.join(", "))
}

/// Hostile snippets, each stopped by a limit or refused.
const HOSTILE: [&str; 10] = [
    "while true do end",
    "local t = {} while true do t[#t + 1] = {1, 2, 3} end",
    "xpcall(function() while true do end end, function() while true do end end)",
    "do local x <close> = setmetatable({}, {__close = function() while true do end end}) while true do end end",
    "local s = string.rep('a', 40) print(s:match(string.rep('a?', 40) .. string.rep('a', 40)))",
    "table.move({1}, 1, 1e8, 1, {})",
    "local s = 'x' while true do s = s .. s end",
    "while true do pcall(function() while true do end end) end",
    "local f = coroutine.wrap(function() while true do end end) while true do pcall(f) end",
    "string.rep('x', 2^40)",
];

const LUA_PRELUDE: &str = "sand.material{name='sand', density=2650, kn=1e5, kt=5e4, friction=0.5, \
                           restitution=0.5}\n";

fn lua_limits() -> Limits {
    Limits {
        memory_bytes: 32 << 20,
        time: Some(Duration::from_millis(50)),
        max_discs: 50_000,
        ..Limits::default()
    }
}

fn lua_case(r: &mut ChaCha8Rng, dir: &Path, tally: &mut Tally) {
    let mut code = String::from(LUA_PRELUDE);
    for _ in 0..1 + below(r, 6) {
        let call = if chance(r, 0.01) {
            pick(r, &HOSTILE).to_string()
        } else {
            let c = lua_call(r, dir);
            if chance(r, 0.5) {
                format!("pcall(function() {c} end)")
            } else {
                c
            }
        };
        code.push_str(&call);
        code.push('\n');
    }
    if chance(r, 0.2) {
        let p = dir.join(format!("s{}.json", below(r, 4)));
        code.push_str(&format!("pcall(sand.save, '{}')\n", p.display()));
        code.push_str(&format!("pcall(sand.load, '{}')\n", p.display()));
    }
    if std::env::var_os("SAND_FUZZ_TRACE").is_some() {
        eprintln!("---- lua case\n{code}");
    }
    let mut overrun = Duration::ZERO;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let mut h = ScriptHost::new(empty_scene(), lua_limits()).expect("a host");
        let start = Instant::now();
        let result = h.run_chunk("fuzz", &code);
        let took = start.elapsed();
        match result {
            Ok(_) => "ran".to_string(),
            Err(e) => {
                if e.kind == ErrorKind::Stopped(sand::script::StopReason::Time) {
                    let limit = lua_limits().time.unwrap_or_default();
                    overrun = overrun.max(took.saturating_sub(limit));
                }
                let m = e.to_string();
                assert_ne!(e.kind, ErrorKind::Host, "host error: {m}\n{code}");
                assert!(
                    !m.contains("sandbox:"),
                    "located in the sandbox: {m}\n{code}"
                );
                check_message(&code, &m);
                // The state stays usable after any error.
                h.run_chunk("after", "local x = 1 + 1")
                    .unwrap_or_else(|e| panic!("unusable after {m}: {e}\n{code}"));
                format!("{:?}", e.kind)
            }
        }
    }));
    tally.overrun = tally.overrun.max(overrun);
    match outcome {
        Ok(o) => tally.add(&o),
        Err(p) => {
            let m = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("panicked: {m}\n{code}");
        }
    }
}

fn fuzz_lua(seed: u64, cases: u64) -> Tally {
    let dir = std::env::temp_dir().join(format!("sand-fuzz-lua-{}-{seed}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut tally = Tally::default();
    for case in first_case()..first_case() + cases {
        let mut r = rng(seed.wrapping_mul(2_000_003).wrapping_add(case));
        let start = Instant::now();
        lua_case(&mut r, &dir, &mut tally);
        let took = start.elapsed();
        if took > tally.slowest {
            tally.slowest = took;
            tally.slowest_case = case;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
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

fn env_or(name: &str, default: u64) -> u64 {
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
