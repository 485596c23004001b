//! The Lua limits that did not hold (issue 15), each pinned: handlers and closers that loop,
//! C functions that ran past the time limit, memory held on the Rust side, files that block or
//! never end, arguments that were silently dropped, and errors that pointed into the sandbox.
//!
//! No verdict here depends on the machine's speed: a script stopped by the time limit is told
//! apart from one that finished first by *where* it was stopped (the line of the call that
//! would have run on), not by how long it took.

use sand::scene::Scene;
use sand::script::{ErrorKind, Limits, ScriptError, ScriptHost, StopReason};
use std::time::Duration;

const MATERIALS: &str = r#"
sand.material{name="sand", density=2650, kn=1e5, kt=5e4, friction=0.5, restitution=0.5}
"#;

fn host_with(limits: Limits) -> ScriptHost {
    let mut h = ScriptHost::new(Scene::empty(), limits).expect("a host");
    h.run_chunk("materials", MATERIALS).expect("materials");
    h
}

fn limits() -> Limits {
    Limits {
        memory_bytes: 32 << 20,
        time: Some(Duration::from_millis(300)),
        ..Limits::default()
    }
}

fn fails(h: &mut ScriptHost, code: &str) -> ScriptError {
    match h.run_chunk("test", code) {
        Ok(lines) => panic!("chunk should fail, printed {lines:?}\n{code}"),
        Err(e) => e,
    }
}

fn still_usable(h: &mut ScriptHost) {
    let out = h
        .run_chunk(
            "after",
            "local t = {} for i = 1, 100 do t[i] = i end print(#t)",
        )
        .expect("the state is usable");
    assert_eq!(out, vec!["100"]);
}

fn time_stopped(code: &str) -> ScriptError {
    let mut h = host_with(limits());
    let e = fails(&mut h, code);
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Time), "{e}\n{code}");
    still_usable(&mut h);
    e
}

#[test]
fn xpcall_with_a_looping_handler_is_stopped() {
    time_stopped("xpcall(function() while true do end end, function() while true do end end)");
    time_stopped(
        "while true do xpcall(function() error('x') end, function() while true do end end) end",
    );
}

/// A closing method run on the way out of the guard's own error runs with hooks off: a loop in
/// it never ended (in `pcall` too). To-be-closed variables are refused, in scripts and in
/// `load`.
#[test]
fn to_be_closed_variables_are_refused() {
    let close = "do local x <close> = setmetatable({}, {__close = function() while true do end \
                 end}) while true do end end";
    let mut h = host_with(limits());
    for code in [
        close.to_string(),
        format!("local y = 1\npcall(function() {close} end)"),
    ] {
        let e = fails(&mut h, &code);
        assert_eq!(e.kind, ErrorKind::Syntax, "{e}");
        assert!(e.message.contains("<close>"), "{e}");
        assert_eq!(e.line, Some(code.lines().count()), "{e}");
    }
    let out = h
        .run_chunk(
            "load",
            "print(load('local x < ' .. 'close > = nil'))\n\
             local parts = {'local x <clo', 'se> = nil'}\n\
             print(load(function() return table.remove(parts, 1) end))",
        )
        .unwrap();
    assert!(
        out.iter()
            .all(|l| l.starts_with("nil\t") && l.contains("<close>")),
        "{out:?}"
    );
    still_usable(&mut h);
}

#[test]
fn optional_items_count_in_the_pattern_bound() {
    let mut h = host_with(limits());
    let e = fails(
        &mut h,
        "local n = 40 local s = string.rep('a', n) print(s:match(string.rep('a?', n) .. \
         string.rep('a', n)))",
    );
    assert_eq!(e.kind, ErrorKind::Runtime, "{e}");
    assert!(e.message.contains("pattern too costly"), "{e}");
    assert_eq!((e.chunk.as_str(), e.line), ("test", Some(1)), "{e}");
    // A few optional items are fine.
    let out = h
        .run_chunk("ok", "print(('-12.5'):match('^(%-?%d+%.?%d*)$'))")
        .unwrap();
    assert_eq!(out, vec!["-12.5"]);
}

/// A sort of 3.6e6 numbers takes seconds (8 s of CPU here); the limit (2 s) stops it inside
/// the sort, at its line (1), where an unhooked sort would have been stopped only after it, on
/// line 2. The table is made in C (`string.byte`, `table.move`: 0.09 s of CPU) in a chunk of
/// its own, which has its own deadline, so that a loaded machine cannot move the stop.
#[test]
fn a_large_table_sort_is_stopped_inside_the_sort() {
    // Stopped by a count of Lua instructions, not by 2 s of wall clock: the sort of 3.6e6
    // values through the sandbox's Lua comparator takes some 7.6e7 comparisons, each several
    // VM instructions, far past 5e7 on any machine, where a fast one could finish it in 2 s
    // and stop on line 2 instead.
    let mut h = host_with(Limits {
        memory_bytes: 1 << 30,
        time: None,
        instructions: Some(50_000_000),
        ..Limits::default()
    });
    h.run_chunk(
        "fill",
        "T = {string.rep('a', 900000):byte(1, -1)} table.move(T, 1, #T, #T + 1) \
         table.move(T, 1, #T, #T + 1)",
    )
    .expect("the table");
    let e = fails(&mut h, "table.sort(T)\nwhile true do end");
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Instructions), "{e}");
    assert_eq!(e.line, Some(1), "{e}");
    // Sorting still sorts, with and without a comparator.
    let out = h
        .run_chunk(
            "sort",
            "local t = {} for i = 1, 20000 do t[i] = (i * 7919) % 20011 end table.sort(t) \
             local ok = true for i = 2, #t do ok = ok and t[i - 1] <= t[i] end \
             local u = {3, 1, 2} table.sort(u, function(a, b) return a > b end) \
             print(ok, table.concat(u, ','))",
        )
        .unwrap();
    assert_eq!(out, vec!["true\t3,2,1"]);
}

#[test]
fn a_large_table_move_is_stopped_inside_the_move() {
    let e = time_stopped("local t = {} table.move({1}, 1, 1e8, 1, t)\nwhile true do end");
    assert_eq!(e.line, Some(1), "{e}");
    // Moves still move, overlapping ones too.
    let mut h = host_with(limits());
    let out = h
        .run_chunk(
            "move",
            "local a = {} for i = 1, 250000 do a[i] = i end \
             table.move(a, 1, 200000, 3) \
             local b = table.move({1, 2, 3}, 1, 3, 1, {}) \
             print(a[1], a[3], a[200002], a[200003], #b)",
        )
        .unwrap();
    assert_eq!(out, vec!["1\t1\t200000\t200003\t3"]);
}

/// Forty walls sharing one 30 MiB name are 1.2 GB outside Lua: the host counts them against
/// the limit (64 MiB) and stops the script at the second wall.
#[test]
fn memory_held_by_the_scene_counts_against_the_limit() {
    let mut h = host_with(Limits {
        memory_bytes: 64 << 20,
        time: None,
        ..Limits::default()
    });
    let e = fails(
        &mut h,
        "local n = string.rep('x', 30 * 2^20)\n\
         for i = 1, 40 do sand.segment{a={0, 0}, b={1, 0}, name=n} end",
    );
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Memory), "{e}");
    assert!(h.scene().walls.len() <= 2, "{}", h.scene().walls.len());
    // The same limit counts discs that each copy a long material name.
    let e = fails(
        &mut h,
        "sand.clear() local name = string.rep('m', 2^20)\n\
         sand.material{name=name, density=2650, kn=1e5, kt=5e4, friction=0.5, restitution=0.5}\n\
         for i = 1, 1000 do sand.disc{x=i, y=0, radius=0.1, material=name} end",
    );
    assert_eq!(e.kind, ErrorKind::Stopped(StopReason::Memory), "{e}");
    assert!(h.scene().discs.len() < 70, "{}", h.scene().discs.len());
}

#[test]
fn sand_load_refuses_what_is_not_a_regular_file() {
    let mut h = host_with(limits());
    let e = fails(&mut h, "sand.load('/dev/zero')");
    assert_eq!(e.kind, ErrorKind::Runtime, "{e}");
    assert!(e.message.contains("not a regular file"), "{e}");
    let dir = std::env::temp_dir().join(format!("sand-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("fifo.json");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        // A FIFO would block the open until a writer came.
        let e = fails(&mut h, &format!("sand.load('{}')", fifo.display()));
        assert!(e.message.contains("not a regular file"), "{e}");
    }
    // A file larger than the memory limit is not read.
    let big = dir.join("big.json");
    std::fs::write(&big, vec![b' '; (33 << 20) as usize]).unwrap();
    let e = fails(&mut h, &format!("sand.load('{}')", big.display()));
    assert!(e.message.contains("more than the limit"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sand_save_leaves_no_temporary_file_when_it_fails() {
    let dir = std::env::temp_dir().join(format!("sand-save-tmp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let mut h = host_with(limits());
    for target in ["", dir.to_str().unwrap(), dir.join("sub").to_str().unwrap()] {
        let e = fails(&mut h, &format!("sand.save('{target}')"));
        assert_eq!(e.kind, ErrorKind::Runtime, "{e}");
    }
    let missing = dir.join("no-such-folder").join("x.json");
    fails(&mut h, &format!("sand.save('{}')", missing.display()));
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("sub")], "{left:?}");
    assert!(std::fs::read_dir(dir.join("sub")).unwrap().next().is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_point_with_more_than_two_numbers_is_refused() {
    let mut h = host_with(limits());
    for code in [
        "sand.segment{a={0, 0, 0}, b={1, 0}}",
        "local p = {} for i = 1, 1e5 do p[i] = i end sand.segment{a=p, b={1, 0}}",
        "sand.polyline{points={{0, 0}, {1, 0, 5}}}",
        "sand.segment{a={x=0, y=0, z=1}, b={1, 0}}",
    ] {
        let e = fails(&mut h, code);
        assert_eq!(e.kind, ErrorKind::Runtime, "{e}");
        assert!(e.message.contains("two numbers"), "{code}: {e}");
        assert_eq!(e.line, Some(1), "{e}");
    }
    assert!(h.scene().walls.is_empty());
}

#[test]
fn keep_must_be_a_function() {
    let mut h = host_with(limits());
    let e = fails(
        &mut h,
        "sand.lattice{n=2, m=2, x0=0, y0=0, radius=0.01, material='sand', keep=5}",
    );
    assert!(e.message.contains("`keep` must be a function"), "{e}");
    assert!(h.scene().discs.is_empty());
}

#[test]
fn functions_without_arguments_refuse_them() {
    let mut h = host_with(limits());
    for f in ["discs", "materials", "validate"] {
        let e = fails(&mut h, &format!("sand.{f}(1)"));
        assert!(e.message.contains("takes no arguments"), "{f}: {e}");
        assert_eq!(e.line, Some(1), "{e}");
    }
    let e = fails(&mut h, "sand.disc({x=0, y=0, radius=0.01}, 5)");
    assert!(e.message.contains("takes one argument"), "{e}");
    // Called right, they work.
    let out = h
        .run_chunk(
            "ok",
            "print(sand.validate(), #sand.materials().sand ~= nil)",
        )
        .unwrap();
    assert!(out[0].starts_with("true"), "{out:?}");
}

#[test]
fn errors_of_standard_functions_point_at_the_scripts_line() {
    let mut h = host_with(Limits {
        memory_bytes: 256 << 20,
        ..limits()
    });
    for code in [
        "local x = 1\nlocal s = string.rep('x', 2^40)",
        "local x = 1\nlocal s = ('x'):rep(1e10, ',')",
        "local x = 1\nstring.find('a', '[')",
        "local x = 1\ntable.move({}, 1, 2, math.maxinteger)",
        "local x = 1\ntable.sort({3, 'a', 1})",
    ] {
        let e = fails(&mut h, code);
        assert!(!e.to_string().contains("sandbox"), "{code}: {e}");
        assert_eq!((e.chunk.as_str(), e.line), ("test", Some(2)), "{code}: {e}");
    }
}

#[test]
fn a_time_limit_too_far_for_a_clock_is_no_limit_not_a_panic() {
    let mut h = host_with(Limits {
        time: Some(Duration::MAX),
        ..limits()
    });
    let out = h
        .run_chunk(
            "far",
            "sand.disc{x=0, y=0.1, radius=0.01} sand.plane{point={0, 0}, normal={0, 1}} \
             print(sand.run{steps=10}.steps)",
        )
        .unwrap();
    assert_eq!(out, vec!["10"]);
}

/// `sand.validate()` builds the scene: an arc of radius 1e308 hung it, as it hung `sand run`.
#[test]
fn an_arc_of_huge_radius_validates_in_lua() {
    let mut h = host_with(limits());
    let out = h
        .run_chunk(
            "arc",
            "sand.disc{x=0, y=0.1, radius=0.01}\n\
             sand.arc{center={0, 0}, radius=1e308, start=0, sweep=1}\n\
             local ok, facts = sand.validate() print(ok, facts.discs)",
        )
        .unwrap();
    assert_eq!(out, vec!["true\t1"]);
}
