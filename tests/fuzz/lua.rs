//! Random chunks of the `sand` API with random arguments, and hostile snippets.

use super::mutate::{EXTREMES, FIELDS, WORDS};
use super::{Tally, below, chance, check_message, first_case, pick, rng};
use rand_chacha::ChaCha8Rng;
use sand::scene::Scene;
use sand::script::{ErrorKind, Limits, ScriptHost};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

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
        let mut h = ScriptHost::new(Scene::empty(), lua_limits()).expect("a host");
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
            panic!("panicked: {}\n{code}", super::panic_message(&*p));
        }
    }
}

pub(crate) fn fuzz_lua(seed: u64, cases: u64) -> Tally {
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
