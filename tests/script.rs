//! The Lua API (`sand.*`) and its sandbox: each function builds what `docs/lua-api.md` says
//! (a lattice gives the very discs of the same generator in a scene file), the example scripts
//! build valid scenes, runaway scripts are stopped (and stay stopped through `pcall`) while the
//! state stays usable, and `sand script` exits as documented.

mod common;
use glam::DVec2;
use sand::scene::{Scene, SplineEndSpec, WallKind, WallShape, build, validate::validate};
use sand::script::{Clock, ErrorKind, Limits, ScriptError, ScriptHost, StopReason};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::Ordering;
use std::time::Duration;

const MATERIALS: &str = r#"
sand.material{name="sand", density=2650, kn=1e5, kt=5e4, friction=0.5, restitution=0.5}
sand.material{name="steel", density=7800, kn=2e5, kt=1e5, friction=0.3, restitution=0.8}
"#;

/// The tests' limits: a runaway script is stopped by its instruction count, never by the
/// clock, so that no verdict depends on the machine's speed or load (a chunk that must finish
/// cannot be stopped by a slow frame; an endless loop is stopped at the same instruction
/// everywhere). 5e7 instructions: a fraction of a second of Lua, and far above what any chunk
/// here that must finish executes.
fn limits() -> Limits {
    Limits {
        memory_bytes: 32 << 20,
        time: None,
        instructions: Some(50_000_000),
        ..Limits::default()
    }
}

fn host() -> ScriptHost {
    let mut h = ScriptHost::new(Scene::empty(), limits()).expect("a host");
    h.run_chunk("materials", MATERIALS).expect("materials");
    h
}

fn run(h: &mut ScriptHost, code: &str) -> Vec<String> {
    match h.run_chunk("test", code) {
        Ok(lines) => lines,
        Err(e) => panic!("chunk failed: {e}\n{code}"),
    }
}

fn fails(h: &mut ScriptHost, code: &str) -> ScriptError {
    match h.run_chunk("test", code) {
        Ok(lines) => panic!("chunk should fail, printed {lines:?}\n{code}"),
        Err(e) => e,
    }
}

/// The same state runs a small chunk afterwards.
fn still_usable(h: &mut ScriptHost) {
    let out = run(
        h,
        "local t = {} for i = 1, 1000 do t[i] = i end print(#t, 1 + 1)",
    );
    assert_eq!(out, vec!["1000\t2"]);
}

// ---------------------------------------------------------------- the API

/// `sand.lattice` without rules gives exactly the discs of a scene `generators` entry with the
/// same parameters, as `sand::scene::build` makes them.
#[test]
fn lattice_equals_the_scene_generator() {
    for (kind, density) in [
        ("dense", Some([2500.0, 2700.0])),
        ("regular", None),
        ("dense", None),
    ] {
        let mut h = host();
        let dens = density.map_or(String::new(), |[a, b]| {
            format!("density_min={a}, density_max={b},")
        });
        let out = run(
            &mut h,
            &format!(
                "print(sand.lattice{{kind=\"{kind}\", n=7, m=5, x0=0.01, y0=0.02, rmin=0.004, \
                 rmax=0.006, {dens} material=\"sand\", seed=11, vx=0.5, layer=3}})"
            ),
        );
        assert_eq!(out, vec!["35"]);
        let scripted = h.scene();
        let mut file = Scene::empty();
        file.materials = scripted.materials.clone();
        let json = serde_json::json!({
            "kind": kind, "n": 7, "m": 5, "origin": [0.01, 0.02], "radius": [0.004, 0.006],
            "density": density, "material": "sand", "seed": 11, "vel": [0.5, 0.0], "layer": 3
        });
        let mut json = json;
        if density.is_none() {
            json.as_object_mut().unwrap().remove("density");
        }
        file.generators.push(serde_json::from_value(json).unwrap());
        let (a, b) = (build(&scripted).unwrap(), build(&file).unwrap());
        assert_eq!(a.discs().len(), 35);
        assert_eq!(a.discs().pos, b.discs().pos, "{kind}");
        assert_eq!(a.discs().radius, b.discs().radius, "{kind}");
        assert_eq!(a.discs().density, b.discs().density, "{kind}");
        assert_eq!(a.discs().material, b.discs().material);
        assert_eq!(a.discs().vel, b.discs().vel);
        assert_eq!(a.discs().layer, b.discs().layer);
        assert_eq!(a.settings().dt, b.settings().dt);
    }
}

/// Rules: radius by column, density by depth, material by row, layer by row, sites skipped.
#[test]
fn lattice_rules_apply() {
    let mut h = host();
    let out = run(
        &mut h,
        r#"
        local n = sand.lattice{kind="regular", n=4, m=3, x0=0, y0=0, rmax=0.01,
          radius = function(i, j, x, y, r) return 0.005 + 0.001 * i end,
          density = function(i, j, x, y, rho) return 2000 + 1000 * (0.04 - y) end,
          material = function(i, j) if j == 1 then return "steel" end return "sand" end,
          layer = function(i, j) return j end,
          keep = function(i, j, x, y) return not (i == 3 and j == 2) end}
        print(n)
        "#,
    );
    assert_eq!(out, vec!["11"]);
    let s = h.scene();
    assert_eq!(s.discs.len(), 11);
    for d in &s.discs {
        // Regular sites: x = 2 i rmax, y = 2 j rmax.
        let (i, j) = ((d.pos.x / 0.02).round(), (d.pos.y / 0.02).round());
        assert!((d.radius - (0.005 + 0.001 * i)).abs() < 1e-15);
        assert!((d.density.unwrap() - (2000.0 + 1000.0 * (0.04 - d.pos.y))).abs() < 1e-9);
        assert_eq!(d.material, if j == 1.0 { "steel" } else { "sand" });
        assert_eq!(d.layer, j as u32);
        assert!(!(i == 3.0 && j == 2.0));
    }
    // A radius rule beyond rmax would overlap the neighbours: refused, naming the site.
    let e = fails(
        &mut h,
        "sand.lattice{n=2, m=2, x0=0, y0=1, rmax=0.01, material='sand',\
         radius=function() return 0.02 end}",
    );
    assert!(
        e.message.contains("radius rule gave 0.02 at i = 0, j = 0"),
        "{e}"
    );
    // A rule's own error keeps its own line.
    let e = fails(
        &mut h,
        "sand.lattice{n=2, m=2, x0=0, y0=1, rmax=0.01, material='sand',\n radius=function() error('no radius') end}",
    );
    assert_eq!((e.line, e.message.as_str()), (Some(2), "no radius"), "{e}");
}

#[test]
fn discs_materials_and_settings() {
    let mut h = host();
    let out = run(
        &mut h,
        r#"
        print(sand.disc{x=0.1, y=0.2, radius=0.005, material="sand"})
        print(sand.disc{x=0.3, y=0.2, radius=0.01, material="steel", density=5000, vx=1, vy=-2,
                        omega=3, angle=0.5, fixed=true, layer=2})
        sand.pair{materials={"sand", "steel"}, friction=0.4}
        local s = sand.settings{dt_safety=0.2, gravity={0, -1.62}, normal_model="tension",
                                max_speed=50, damping={kind="local", alpha=0.7}}
        print(s.dt_safety, s.gravity[2], s.normal_model, s.max_speed, s.damping.kind)
        print(sand.materials().steel.restitution, sand.count("materials"))
        "#,
    );
    assert_eq!(
        out,
        vec!["1", "2", "0.2\t-1.62\ttension\t50\tlocal", "0.8\t2"]
    );
    let s = h.scene();
    assert_eq!(s.discs[0].pos, DVec2::new(0.1, 0.2));
    assert_eq!(s.discs[0].density, None);
    let d = &s.discs[1];
    assert_eq!(
        (d.vel, d.omega, d.angle, d.fixed, d.layer, d.density),
        (DVec2::new(1.0, -2.0), 3.0, 0.5, true, 2, Some(5000.0))
    );
    assert_eq!(s.gravity, DVec2::new(0.0, -1.62));
    assert_eq!(s.settings.dt_safety, 0.2);
    assert_eq!(s.settings.max_speed, Some(50.0));
    assert!(s.settings.damping.is_some());
    assert_eq!(s.pairs[0].friction, Some(0.4));
    assert_eq!(s.materials["steel"].kn, 2e5);
    validate(&s).unwrap();
}

#[test]
fn every_wall_kind() {
    let mut h = host();
    let out = run(
        &mut h,
        r#"
        print(sand.segment{a={0, 0}, b={1, 0}, material="steel", name="floor"})
        sand.polyline{points={{0, 1}, {0, 0}, {1, 0}}, closed=true, material="steel"}
        sand.arc{center={0.5, 0.5}, radius=0.2, start=math.pi, sweep=math.pi, material="steel"}
        sand.plane{point={0, -1}, normal={0, 2}, material="steel", from=0.1}
        sand.spline{points={{-1, 1}, {0, 0.5}, {1, 0}}, start_tangent={1, 0}, tolerance=1e-3,
                    material="steel", name="bed"}
        print(sand.segment{a={x=2, y=0}, b={x=2, y=1}, material="steel", to=0.4,
                           motion={velocity={-0.2, 0}, omega=0.5, pivot={2, 0}, from=0.1, to=0.6}})
        print(sand.count("walls"))
        "#,
    );
    assert_eq!(out, vec!["1", "6", "6"]);
    let w = h.scene().walls;
    assert_eq!(
        w[0].shape,
        WallShape::Segment {
            a: DVec2::ZERO,
            b: DVec2::X
        }
    );
    assert_eq!(w[0].name.as_deref(), Some("floor"));
    assert_eq!(w[1].kind(), WallKind::Polyline);
    assert!(w[1].shape.closed());
    assert_eq!(w[1].shape.points().unwrap().len(), 3);
    assert!(matches!(
        w[2].shape,
        WallShape::Arc { radius: 0.2, sweep, .. } if sweep == std::f64::consts::PI
    ));
    assert_eq!(w[3].from, Some(0.1));
    assert!(matches!(
        w[3].shape,
        WallShape::Plane { normal, .. } if normal == DVec2::new(0.0, 2.0)
    ));
    let WallShape::Spline(spline) = &w[4].shape else {
        panic!("walls[4] is a spline: {:?}", w[4]);
    };
    assert_eq!(spline.start_condition, Some(SplineEndSpec::Clamped));
    assert_eq!(spline.end_condition, None);
    assert_eq!(spline.tolerance, Some(1e-3));
    assert_eq!(w[5].until, Some(0.4));
    let m = w[5].motion.as_ref().unwrap();
    assert_eq!(
        (m.velocity, m.omega, m.from, m.until),
        (DVec2::new(-0.2, 0.0), 0.5, 0.1, Some(0.6))
    );
    build(&h.scene()).unwrap();
    // The core's checks, named by function and field.
    let e = fails(
        &mut h,
        "sand.arc{center={0, 0}, radius=0.1, sweep=7, material='steel'}",
    );
    assert!(e.message.starts_with("sand.arc: `sweep`"), "{e}");
    let e = fails(&mut h, "sand.spline{points={{0, 0}}, material='steel'}");
    assert!(e.message.starts_with("sand.spline: `points`"), "{e}");
    let e = fails(
        &mut h,
        "sand.plane{point={0, 0}, normal={0, 0}, material='rock'}",
    );
    assert!(e.message.contains("unknown material `rock`"), "{e}");
}

#[test]
fn queries_and_clear() {
    let mut h = host();
    let out = run(
        &mut h,
        r#"
        print(sand.bounds())
        sand.disc{x=0, y=0, radius=0.1, material="sand"}
        sand.disc{x=1, y=2, radius=0.2, material="steel"}
        sand.segment{a={-1, 0}, b={0, 3}, material="steel"}
        local b = sand.bounds("discs")
        print(b.xmin, b.ymin, b.xmax, b.ymax)
        b = sand.bounds()
        print(b.xmin, b.ymax)
        for i, d in sand.discs() do print(i, d.x, d.y, d.radius, d.material, d.density) end
        print(sand.count(), sand.count("walls"))
        sand.clear("discs")
        print(sand.count(), sand.count("walls"))
        sand.clear()
        print(sand.count(), sand.count("walls"), sand.count("materials"))
        "#,
    );
    assert_eq!(
        out,
        vec![
            "nil",
            "-0.1\t-0.1\t1.2\t2.2",
            "-1\t3",
            "1\t0\t0\t0.1\tsand\t2650",
            "2\t1\t2\t0.2\tsteel\t7800",
            "2\t1",
            "0\t1",
            "0\t0\t0",
        ]
    );
}

/// `sand.run` runs the scene, reports the core's summary and keeps the end state, from which a
/// second run continues.
#[test]
fn run_and_continue() {
    let mut h = host();
    let out = run(
        &mut h,
        r#"
        sand.plane{point={0, 0}, normal={0, 1}, material="steel"}
        sand.disc{x=0, y=0.1, radius=0.01, material="sand"}
        local r = sand.run{steps=100}
        print(r.steps, r.discs, r.time > 0, r.kinetic_energy > 0)
        local y = nil
        for _, d in sand.discs() do y = d.y end
        print(y < 0.1)
        local r2 = sand.run{time=0.01}
        print(r2.time >= r.time + 0.01 - 1e-12, r2.steps > 0)
        local r3 = sand.run{to=0.5}
        print(math.abs(r3.time - 0.5) <= r3.dt)
        "#,
    );
    assert_eq!(
        out,
        vec!["100\t1\ttrue\ttrue", "true", "true\ttrue", "true"]
    );
    let s = h.scene();
    let state = s.state.as_ref().expect("a run's end state");
    assert!(state.time >= 0.5);
    // A disc dropped from 0.1 m has landed and stays above the floor.
    assert!(s.discs[0].pos.y < 0.02 && s.discs[0].pos.y > 0.0);
    // A bad request names the function.
    let e = fails(&mut h, "sand.run{}");
    assert!(e.message.starts_with("sand.run: give one of"), "{e}");
}

#[test]
fn save_and_load() {
    let scratch = common::Scratch::new("script");
    let dir = scratch.dir();
    let path = dir.join("saved.json");
    let lua_path = path.display().to_string().replace('\\', "\\\\");
    let mut h = host();
    run(
        &mut h,
        &format!(
            "sand.lattice{{n=3, m=3, x0=0, y0=0, rmin=0.01, rmax=0.02, material='sand', seed=2}}\n\
             sand.save('{lua_path}')\n sand.clear()\n print(sand.load('{lua_path}'))"
        ),
    );
    let saved = Scene::load(&path).unwrap();
    assert_eq!(saved, h.scene());
    assert_eq!(saved.discs.len(), 9);
    let e = fails(&mut h, "sand.load('/nonexistent/x.json')");
    assert!(
        e.message.starts_with("sand.load: /nonexistent/x.json"),
        "{e}"
    );
    // Without file access, both are refused.
    let mut closed = ScriptHost::new(
        Scene::empty(),
        Limits {
            files: false,
            ..limits()
        },
    )
    .unwrap();
    let e = fails(&mut closed, &format!("sand.save('{lua_path}')"));
    assert!(e.message.contains("files are not available"), "{e}");
}

/// Errors name the script and the line, and the function and field.
#[test]
fn errors_name_script_line_function_and_field() {
    let mut h = host();
    let e = h
        .run_chunk("gen.lua", "local a = 1\n\nsand.disc{x=0, y=0, radus=1}")
        .unwrap_err();
    assert_eq!(
        (e.kind, e.chunk.as_str(), e.line),
        (ErrorKind::Runtime, "gen.lua", Some(3))
    );
    assert!(
        e.message.starts_with("sand.disc: unknown field `radus`"),
        "{e}"
    );
    assert!(e.to_string().starts_with("gen.lua:3: sand.disc:"), "{e}");
    let e = h
        .run_chunk("gen.lua", "sand.disc{x=0, y='a', radius=1}")
        .unwrap_err();
    assert_eq!(e.message, "sand.disc: `y` must be a number, got string");
    let e = h.run_chunk("gen.lua", "sand.disc(1)").unwrap_err();
    assert!(e.message.contains("expects a table of named fields"), "{e}");
    let e = h.run_chunk("gen.lua", "x = = 1").unwrap_err();
    assert_eq!((e.kind, e.line), (ErrorKind::Syntax, Some(1)));
    let e = h.run_chunk("gen.lua", "\nerror('boom')").unwrap_err();
    assert_eq!((e.line, e.message.as_str()), (Some(2), "boom"));
    // Caught by pcall, an API error is a plain string.
    let out = run(
        &mut h,
        "local ok, e = pcall(sand.disc, {}) print(ok, type(e))",
    );
    assert_eq!(out, vec!["false\tstring"]);
}

#[test]
fn console_helpers() {
    assert!(sand::script::is_complete_chunk(
        "sand.disc{x=0, y=0, radius=1}"
    ));
    assert!(!sand::script::is_complete_chunk("for i = 1, 10 do"));
    assert!(!sand::script::is_complete_chunk("sand.disc{x=0,"));
    let mut h = host();
    assert_eq!(
        h.eval("console", "sand.count('materials')").unwrap(),
        vec!["2"]
    );
    assert_eq!(h.eval("console", "x = 5").unwrap(), Vec::<String>::new());
    assert_eq!(h.eval("console", "x * 2, 'a'").unwrap(), vec!["10\ta"]);
    // print goes to a sink when one is set.
    let lines = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let l = lines.clone();
    h.set_print_sink(Some(Box::new(move |s| l.borrow_mut().push(s.to_string()))));
    assert!(run(&mut h, "print('live')").is_empty());
    assert_eq!(*lines.borrow(), vec!["live"]);
}

// ---------------------------------------------------------------- the examples

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scripts")
        .join(name)
}

#[test]
fn example_scripts_build_valid_scenes() {
    for (name, at_least) in [
        ("lattice.lua", 1000),
        ("stratified.lua", 300),
        ("debris_flow.lua", 500),
    ] {
        let code = std::fs::read_to_string(example(name)).unwrap();
        let mut h = ScriptHost::new(Scene::empty(), Limits::default()).unwrap();
        if let Err(e) = h.run_chunk(name, &code) {
            panic!("{name}: {e}");
        }
        let scene = h.scene();
        validate(&scene).unwrap();
        let world = build(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            world.discs().len() >= at_least,
            "{name}: {}",
            world.discs().len()
        );
    }
}

// ---------------------------------------------------------------- the sandbox

/// A chunk that must be stopped by a limit, soon, leaving the state usable.
fn stopped(code: &str, reason: StopReason) {
    // A memory bomb meets no other limit: which limit comes first must not depend on how fast
    // the machine allocates (it did, on a loaded machine: Stopped(Time) instead of Memory).
    let limits = match reason {
        StopReason::Memory => Limits {
            instructions: None,
            ..limits()
        },
        _ => limits(),
    };
    let mut h = ScriptHost::new(Scene::empty(), limits).expect("a host");
    h.run_chunk("materials", MATERIALS).expect("materials");
    let e = fails(&mut h, code);
    assert_eq!(e.kind, ErrorKind::Stopped(reason), "{e}\n{code}");
    assert!(e.message.starts_with("script stopped"), "{e}");
    still_usable(&mut h);
}

#[test]
fn unsafe_libraries_are_absent() {
    let mut h = host();
    let out = run(
        &mut h,
        "print(io, os, debug, package, require, dofile, loadfile, string.dump, collectgarbage ~= nil)",
    );
    assert_eq!(out, vec!["nil\tnil\tnil\tnil\tnil\tnil\tnil\tnil\ttrue"]);
    for code in [
        "os.execute('echo hi')",
        "io.open('/etc/passwd')",
        "require('socket.core')",
        "package.loadlib('libc.so.6', 'system')",
        "string.dump(function() end)",
        "dofile('/etc/passwd')",
    ] {
        let e = fails(&mut h, code);
        assert!(e.message.contains("attempt to"), "{code}: {e}");
        still_usable(&mut h);
    }
}

#[test]
fn binary_chunks_are_refused() {
    let mut h = host();
    // The header of a Lua 5.4 binary chunk: whatever follows, `load` refuses it, mode or not.
    let out = run(
        &mut h,
        r#"
        local bin = "\27Lua\84\0\25\147\13\10\26\10\4\8\8\120\86\0\0\0\0\0\0\0\0\0\0\0\40\119\64"
        local f, e = load(bin)
        print(f, e)
        print(load(bin, "x", "b"))
        print(load(bin, "x", "bt", {}))
        print(load("return 1 + 1")())
        "#,
    );
    for line in &out[..3] {
        assert!(
            line.starts_with("nil\t") && line.contains("binary chunk"),
            "{line}"
        );
    }
    assert_eq!(out[3], "2");
}

#[test]
fn infinite_loop_is_stopped() {
    stopped("while true do end", StopReason::Instructions);
}

#[test]
fn infinite_loop_in_pcall_is_stopped() {
    stopped(
        "while true do pcall(function() while true do end end) end",
        StopReason::Instructions,
    );
    stopped(
        "local n = 0 while true do local ok, e = pcall(function() n = n + 1 end) end",
        StopReason::Instructions,
    );
    stopped(
        "while true do xpcall(function() while true do end end, function(m) return m end) end",
        StopReason::Instructions,
    );
    stopped(
        "while true do load(function() while true do end end) end",
        StopReason::Instructions,
    );
}

#[test]
fn infinite_loop_in_a_coroutine_is_stopped() {
    stopped(
        "while true do coroutine.resume(coroutine.create(function() while true do end end)) end",
        StopReason::Instructions,
    );
    stopped(
        "local f = coroutine.wrap(function() while true do end end) while true do pcall(f) end",
        StopReason::Instructions,
    );
}

#[test]
fn infinite_loop_in_a_rule_is_stopped() {
    stopped(
        "while true do pcall(sand.lattice, {n=2, m=2, x0=0, y0=0, rmax=0.01, \
         material='sand', radius=function() while true do end end}) end",
        StopReason::Instructions,
    );
}

#[test]
fn memory_bomb_is_stopped() {
    stopped(
        "local t = {} local i = 0 while true do i = i + 1 t[i] = {i, i, i} end",
        StopReason::Memory,
    );
    stopped(
        "local s = 'x' while true do s = s .. s end",
        StopReason::Memory,
    );
    stopped(
        "while true do pcall(function() local t = {} for i = 1, 1e9 do t[i] = i end end) end",
        StopReason::Memory,
    );
}

#[test]
fn c_functions_that_would_not_return_are_refused() {
    let mut h = host();
    for code in [
        "local s = string.rep('a', 20000) string.find(s, '.-.-.-.-b')",
        "string.rep('a', 100000):find('a*a*a*b')",
        "table.move({}, 1, math.maxinteger - 1, 1)",
        "setmetatable({}, {__gc = function() while true do end end})",
    ] {
        let e = fails(&mut h, code);
        assert_eq!(e.kind, ErrorKind::Runtime, "{code}: {e}");
        still_usable(&mut h);
    }
    // Harmless uses still work.
    let out = run(
        &mut h,
        "print(string.rep('', 1e15), ('a,b'):find(','), ('x=12'):match('(%w+)=(%d+)'), \
         #table.move({1, 2, 3}, 1, 3, 2))",
    );
    assert_eq!(out, vec!["\t2\tx\t4"]);
}

#[test]
fn stop_handle_stops_a_script_and_a_run() {
    // No other limit: only the stop handle can end these endless chunks.
    let mut h = ScriptHost::new(
        Scene::empty(),
        Limits {
            instructions: None,
            ..limits()
        },
    )
    .unwrap();
    let stop = h.stop_handle();
    let t = std::thread::spawn({
        let stop = stop.clone();
        move || {
            std::thread::sleep(Duration::from_millis(200));
            stop.store(true, Ordering::SeqCst);
        }
    });
    let e = h
        .run_chunk(
            "loop",
            "while true do pcall(function() while true do end end) end",
        )
        .unwrap_err();
    t.join().unwrap();
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Stopped), "{e}");
    // A long simulation in sand.run stops too.
    run(&mut h, MATERIALS);
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(200));
        stop.store(true, Ordering::SeqCst);
    });
    let e = h
        .run_chunk(
            "long",
            "sand.lattice{n=20, m=20, x0=0, y0=0, rmin=0.004, rmax=0.005, material='sand'}\n\
             sand.plane{point={0, -0.01}, normal={0, 1}, material='steel'}\n\
             sand.run{steps=1e12}",
        )
        .unwrap_err();
    t.join().unwrap();
    assert!(e.message.contains("stopped"), "{e}");
    still_usable(&mut h);
}

/// Time spent in `sand.run` does not count against the script's time limit. The limit is read
/// on a ticking clock (`Clock::ticking`: 1 ms at each reading), so that every figure here is a
/// count of readings, the same on any machine and load: the guard reads it once per check
/// (every 1,000 Lua instructions), `sand.run` once per batch of 64 steps. Four runs of 3,200
/// steps take 4 x 52 readings, twice the 100 ms limit, and the loop after them about 40
/// checks: a limit that counted the runs would stop the chunk in that loop. The control: on
/// the same clock, a loop of 400,000 instructions alone is stopped by the limit (the clock
/// does move the deadline past).
#[test]
fn simulation_time_is_not_script_time() {
    let limit = Duration::from_millis(100);
    let mut h = ScriptHost::new(
        Scene::empty(),
        Limits {
            time: Some(limit),
            instructions: None,
            ..limits()
        },
    )
    .unwrap();
    h.run_chunk("materials", MATERIALS).expect("materials");
    let clock = Clock::ticking(Duration::from_millis(1));
    let Clock::Ticking { readings, .. } = &clock else {
        unreachable!()
    };
    let readings = readings.clone();
    h.set_clock(clock);
    let printed = std::rc::Rc::new(std::cell::RefCell::new(Vec::<String>::new()));
    let sink = printed.clone();
    h.set_print_sink(Some(Box::new(move |line: &str| {
        sink.borrow_mut().push(line.to_string())
    })));
    h.run_chunk(
        "runs",
        "sand.lattice{n=5, m=5, x0=0, y0=0, rmin=0.004, rmax=0.005, material='sand'}\n\
         sand.plane{point={0, -0.01}, normal={0, 1}, material='steel'}\n\
         for k = 1, 4 do sand.run{steps=3200} end\n\
         local x = 0 for i = 1, 20000 do x = x + i end\n\
         print(x)",
    )
    .expect("the runs' time is not the script's");
    assert_eq!(
        printed.borrow().last().map(String::as_str),
        Some("200010000")
    );
    // The chunk's whole time on the clock passed the limit twice: the runs were not counted.
    let total = Duration::from_millis(1) * readings.get();
    assert!(total > 2 * limit, "{total:?} on the clock");

    let e = h
        .run_chunk("alone", "local x = 0 for i = 1, 200000 do x = x + i end")
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Time), "{e}");
}

// ---------------------------------------------------------------- the command

#[test]
fn sand_script_command() {
    let scratch = common::Scratch::new("script_cli");
    let dir = scratch.dir();
    let out_json = dir.join("debris.json");
    let o = Command::new(env!("CARGO_BIN_EXE_sand"))
        .arg("script")
        .arg(example("debris_flow.lua"))
        .args([
            "--out",
            out_json.to_str().unwrap(),
            "--run",
            "--steps",
            "50",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("reservoir: 576 discs"), "{stdout}");
    assert!(stdout.contains("steps            50"), "{stdout}");
    let scene = Scene::load(&out_json).unwrap();
    build(&scene).unwrap();

    // A script error: exit code 2, with the script's name and line.
    let bad = dir.join("bad.lua");
    std::fs::write(&bad, "sand.material{name='a'}\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sand"))
        .arg("script")
        .arg(&bad)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.lua:1: sand.material: `density` is required"),
        "{stderr}"
    );

    // A runaway script is stopped: exit code 2 too.
    std::fs::write(&bad, "while true do end\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sand"))
        .arg("script")
        .arg(&bad)
        .args(["--time-limit", "0.3"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("time limit"), "{stderr}");
}

/// Every example of `docs/lua-api.md` runs (but those that touch files), each on a fresh host
/// with the materials it names and one disc already there.
#[test]
fn documentation_examples_run() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/lua-api.md"))
            .unwrap();
    let mut blocks = 0;
    for (k, block) in doc.split("```lua\n").skip(1).enumerate() {
        let code = block.split("```").next().unwrap();
        if code.contains("sand.save(") || code.contains("sand.load(") {
            continue;
        }
        let mut h = host();
        run(
            &mut h,
            "sand.material{name='clay', density=2000, kn=5e4, kt=2.5e4, friction=0.7, restitution=0.2}\n\
             sand.disc{x=10, y=10, radius=0.01, material='sand'}",
        );
        if let Err(e) = h.run_chunk(&format!("lua-api.md block {k}"), code) {
            panic!("{e}\n{code}");
        }
        blocks += 1;
    }
    assert!(blocks >= 19, "{blocks}");
}

/// Recursion through the API (a rule that calls `sand.lattice` again) ends in Lua's C-stack
/// limit, an error, within a test thread's small stack; so does recursion through `pcall`.
#[test]
fn deep_recursion_is_an_error() {
    let mut h = host();
    let out = run(
        &mut h,
        "local function f() sand.lattice{n=1, m=1, x0=0, y0=0, rmax=0.01, material='sand', \
         radius=function() f() return 0.01 end} end\n\
         print(pcall(f))\n\
         local function g() return pcall(g) end\n\
         print(select('#', g()))",
    );
    assert!(
        out[0].starts_with("false\t") && out[0].contains("stack overflow"),
        "{out:?}"
    );
    still_usable(&mut h);
}

// ---------------------------------------------------------------- polygon generators

/// `sand.polygon_lattice` without rules gives the polygons of the scene file's
/// `polygon_generators` entry of the same fields, to the bit; a `keep` rule leaves the sites it
/// refuses empty and the others unchanged; `material` and `layer` rules are applied per site.
#[test]
fn polygon_lattice_is_the_file_generator_with_rules() {
    let mats = "sand.material{name='rock', density=2650, kn=1e6, kt=5e5, friction=0.5, restitution=0.5}\n\
                sand.material{name='weak', density=2300, kn=1e6, kt=5e5, friction=0.4, restitution=0.3}\n";
    let call = "kind='dense', n=6, m=4, x0=0.005, y0=0.005, size_min=0.006, size_max=0.008, \
                sides_min=4, sides_max=7, elongation_min=1, elongation_max=1.5, material='rock', seed=9";
    let mut h = ScriptHost::new(Scene::empty(), Limits::default()).unwrap();
    let lines = h
        .run_chunk(
            "gen",
            &format!("{mats}print(sand.polygon_lattice{{{call}}})"),
        )
        .unwrap();
    assert_eq!(lines, ["24"]);
    let listed = build(&h.scene()).unwrap();
    // The same generator in the file.
    let mut file = h.scene();
    file.polygons.clear();
    file.polygon_generators = serde_json::from_value(serde_json::json!([{
        "kind": "dense", "n": 6, "m": 4, "origin": [0.005, 0.005], "size": [0.006, 0.008],
        "sides": [4, 7], "elongation": [1.0, 1.5], "material": "rock", "seed": 9}]))
    .unwrap();
    let generated = build(&file).unwrap();
    let (a, b) = (listed.polygons(), generated.polygons());
    assert_eq!(a.len(), b.len());
    for i in 0..a.len() {
        assert_eq!(a.pos[i], b.pos[i], "polygon {i}");
        assert_eq!(a.shape[i].vertices(), b.shape[i].vertices(), "polygon {i}");
        assert_eq!(
            (a.mass[i], a.rounding(i)),
            (b.mass[i], b.rounding(i)),
            "polygon {i}"
        );
    }
    // Rules: every other column kept, the upper rows weak and on layer 1.
    let mut h = ScriptHost::new(Scene::empty(), Limits::default()).unwrap();
    let lines = h
        .run_chunk(
            "gen",
            &format!(
                "{mats}print(sand.polygon_lattice{{{call}, keep=function(i, j, x, y) return i % 2 == 0 end, \
                 material=function(i, j, x, y) if j >= 2 then return 'weak' end return 'rock' end, \
                 layer=function(i, j) return j end}})"
            ),
        )
        .unwrap();
    assert_eq!(lines, ["12"]);
    let s = h.scene();
    let kept = build(&s).unwrap();
    let p = kept.polygons();
    for (k, spec) in s.polygons.iter().enumerate() {
        // The kept ones are the generator's polygons at the same sites.
        let i = (0..b.len())
            .find(|&i| b.pos[i] == p.pos[k])
            .expect("a site of the lattice");
        assert_eq!(p.shape[k].vertices(), b.shape[i].vertices());
        assert_eq!(spec.material == "weak", spec.layer >= 2, "{spec:?}");
    }
    // A rule's bad answer names the site.
    let e = h
        .run_chunk(
            "bad",
            &format!("sand.polygon_lattice{{{call}, material=function() return 'mud' end}}"),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the material rule gave `mud` at site i = 0, j = 0"),
        "{e}"
    );
}

/// `sand.voronoi` gives the file's `voronoi_fills` fragments; its rules see each fragment's
/// index, centroid and area.
#[test]
fn voronoi_fill_from_lua_with_rules() {
    let mats =
        "sand.material{name='rock', density=2650, kn=1e6, kt=5e5, friction=0.5, restitution=0.5}\n";
    let call = "x0=0, y0=0, x1=0.1, y1=0.05, cells=40, gap=5e-4, relax=1, seed=2";
    let mut h = ScriptHost::new(Scene::empty(), Limits::default()).unwrap();
    let lines = h
        .run_chunk(
            "fill",
            &format!(
                "{mats}local total = 0\n\
                 local n = sand.voronoi{{{call}, keep=function(k, x, y, area) total = total + area; return x < 0.05 end}}\n\
                 print(n, total)"
            ),
        )
        .unwrap();
    let mut file = h.scene();
    file.polygons.clear();
    file.voronoi_fills = serde_json::from_value(serde_json::json!([{
        "rect": [[0.0, 0.0], [0.1, 0.05]], "cells": 40, "gap": 5e-4, "relax": 1, "seed": 2,
        "material": "rock"}]))
    .unwrap();
    let whole = build(&file).unwrap();
    let w = whole.polygons();
    let area: f64 = (0..w.len()).map(|i| w.shape[i].area()).sum();
    let left = (0..w.len()).filter(|&i| w.pos[i].x < 0.05).count();
    let got: Vec<&str> = lines[0].split('\t').collect();
    assert_eq!(got[0], left.to_string(), "{lines:?}");
    let total: f64 = got[1].parse().unwrap();
    assert!((total - area).abs() < 1e-12 * area, "{total} vs {area}");
    let kept = build(&h.scene()).unwrap();
    assert!(kept.polygons().pos.iter().all(|p| p.x < 0.05));
}

/// The example script of angular debris builds a valid scene of polygons, and runs.
#[test]
fn angular_debris_example_builds_and_runs() {
    let name = "angular_debris.lua";
    let code = std::fs::read_to_string(example(name)).unwrap();
    let mut h = ScriptHost::new(Scene::empty(), Limits::default()).unwrap();
    let lines = h
        .run_chunk(name, &code)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    println!("{lines:?}");
    let scene = h.scene();
    validate(&scene).unwrap();
    let mut world = build(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
    let p = world.polygons();
    assert!(p.len() >= 200, "{}", p.len());
    assert!(
        (0..p.len()).any(|i| p.layer[i] == 1),
        "weak fragments near the gate"
    );
    world.advance(200).unwrap();
    assert!(world.polygons().kinetic_energy() > 0.0);
}
