//! The sandboxed Lua state: only the safe standard libraries, binary chunks refused, the C-level
//! functions that could run unboundedly without executing a Lua instruction guarded, and a guard
//! (instruction-count hook, deadline, stop flag, memory limit) that stops a runaway script and
//! keeps it stopped whatever `pcall` does.
//!
//! Why a count hook alone is not enough: once the hook raises, `pcall` catches the error, and a
//! loop `while true do pcall(f) end` can land every later hook call inside `f` again. So the
//! guard "trips": from then on the hook raises at every check, and the wrappers of every place
//! where the standard library catches an error (`pcall`, `xpcall`, `load`, `coroutine.resume`,
//! `coroutine.close`) raise again on the way out. Nothing can catch a tripped guard; the next
//! chunk starts afresh.

use super::Limits;
use mlua::{HookTriggers, Lua, LuaOptions, StdLib, Value, VmState};
use std::cell::{Cell, RefCell};
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// VM instructions between two checks of the guard: about a few microseconds of Lua.
const HOOK_EVERY: u32 = 1000;

/// Why a script was stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The time limit passed.
    Time,
    /// The memory limit was reached.
    Memory,
    /// The host asked (the console's Stop button).
    Stopped,
}

/// A tripped guard: why, and where the script was.
#[derive(Clone, Debug, PartialEq)]
pub struct Trip {
    /// Why.
    pub reason: StopReason,
    /// What to tell the user (without the location).
    pub message: String,
    /// Chunk name where it was noticed, if in Lua code.
    pub chunk: Option<String>,
    /// Line where it was noticed.
    pub line: Option<usize>,
}

/// The state of the limits of the chunk that runs.
pub struct Guard {
    /// Set from any thread to stop the running chunk.
    pub stop: Arc<AtomicBool>,
    /// When the running chunk must have finished.
    deadline: Cell<Option<Instant>>,
    /// Set once a limit is hit; cleared by [`Guard::reset`].
    tripped: RefCell<Option<Trip>>,
    limits: Limits,
}

impl Guard {
    fn new(limits: Limits) -> Self {
        Self {
            stop: Arc::new(AtomicBool::new(false)),
            deadline: Cell::new(None),
            tripped: RefCell::new(None),
            limits,
        }
    }

    /// Starts the clock of a new chunk and forgets a previous trip and stop request.
    pub fn reset(&self) {
        self.stop.store(false, Ordering::SeqCst);
        self.tripped.replace(None);
        self.deadline
            .set(self.limits.time.map(|t| Instant::now() + t));
    }

    /// Moves the deadline later by `d`: the time spent in the simulation is not the script's.
    pub fn extend(&self, d: Duration) {
        if let Some(t) = self.deadline.get() {
            self.deadline.set(Some(t + d));
        }
    }

    /// The trip, if any.
    pub fn trip(&self) -> Option<Trip> {
        self.tripped.borrow().clone()
    }

    /// Has the host asked to stop?
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn set_trip(&self, reason: StopReason, chunk: Option<String>, line: Option<usize>) -> Trip {
        if let Some(t) = self.trip() {
            return t;
        }
        let message = match reason {
            StopReason::Time => format!(
                "script stopped: time limit of {} s exceeded",
                self.limits.time.map_or(0.0, |t| t.as_secs_f64())
            ),
            StopReason::Memory => format!(
                "script stopped: memory limit of {} MiB exceeded",
                self.limits.memory_bytes as f64 / (1024.0 * 1024.0)
            ),
            StopReason::Stopped => "script stopped by the user".to_string(),
        };
        let t = Trip {
            reason,
            message,
            chunk,
            line,
        };
        self.tripped.replace(Some(t.clone()));
        t
    }

    /// The message to raise when a limit is passed now, tripping the guard if needed.
    fn check(&self, chunk: Option<String>, line: Option<usize>) -> Option<String> {
        let t = if let Some(t) = self.trip() {
            t
        } else if self.stop_requested() {
            self.set_trip(StopReason::Stopped, chunk, line)
        } else if self.deadline.get().is_some_and(|d| Instant::now() >= d) {
            self.set_trip(StopReason::Time, chunk, line)
        } else {
            return None;
        };
        Some(t.message)
    }

    /// Trips on a memory error seen by a `pcall` wrapper.
    pub fn memory_error(&self) -> String {
        self.set_trip(StopReason::Memory, None, None).message
    }
}

/// Is `v` the error of a failed allocation (Lua's own or one inside a Rust callback)?
fn is_memory_error(v: &Value) -> bool {
    match v {
        Value::String(s) => s.as_bytes().as_ref() == b"not enough memory",
        Value::Error(e) => {
            let mut e: &mlua::Error = e;
            loop {
                match e {
                    mlua::Error::MemoryError(_) => return true,
                    mlua::Error::CallbackError { cause, .. } => e = cause,
                    mlua::Error::WithContext { cause, .. } => e = cause,
                    _ => return false,
                }
            }
        }
        _ => false,
    }
}

/// Lua run once at creation, given the host's `tripped` function: replaces what must not be
/// there and wraps the functions that could dodge the guard. Every function it uses is kept in a
/// local first, so a script that reassigns globals cannot disarm it.
const PRELUDE: &str = r#"
local tripped, pattern_limit, move_limit = ...
local type, select, error, tostring, rawget = type, select, error, tostring, rawget
local math_type = math.type
local raw_pcall, raw_xpcall, raw_load, raw_setmetatable = pcall, xpcall, load, setmetatable
local co_resume, co_close = coroutine.resume, coroutine.close
local s_find, s_match, s_gmatch, s_gsub, s_rep = string.find, string.match, string.gmatch,
  string.gsub, string.rep
local t_move = table.move

local function check(ok, ...)
  if not ok then
    local m = tripped((...))
    if m then error(m, 0) end
  end
  return ok, ...
end
pcall = function(f, ...) return check(raw_pcall(f, ...)) end
xpcall = function(f, h, ...) return check(raw_xpcall(f, h, ...)) end
coroutine.resume = function(co, ...) return check(co_resume(co, ...)) end
coroutine.close = function(co) return check(co_close(co)) end

load = function(chunk, name, mode, ...)
  local f, e
  if select('#', ...) > 0 then
    f, e = raw_load(chunk, name, "t", (...))
  else
    f, e = raw_load(chunk, name, "t")
  end
  if f == nil then
    local m = tripped(e)
    if m then error(m, 0) end
  end
  return f, e
end

-- Finalizers run with hooks off: a __gc loop would escape the guard.
setmetatable = function(t, mt)
  if type(mt) == "table" and rawget(mt, "__gc") ~= nil then
    error("setmetatable: __gc metamethods are not allowed in scripts", 2)
  end
  return raw_setmetatable(t, mt)
end

-- Pattern matching runs in C, out of the hook's reach; its backtracking can take
-- n^(k+1) steps for k repetitions. Refuse what could take more than `pattern_limit` steps.
local function pattern_cost(fname, s, p, plain)
  if type(s) == "number" then s = tostring(s) end
  if type(p) == "number" then p = tostring(p) end
  if type(s) ~= "string" or type(p) ~= "string" then return end
  local n = #s + 1
  local cost
  if plain or not s_find(p, "[%^%$%*%+%?%.%(%)%[%]%%%-]") then
    cost = n * (#p + 1)
  else
    cost = n
    local k = 0
    for _ in s_gmatch(p, "[%*%+%-]") do
      k = k + 1
      cost = cost * (n + k) / k
      if cost > pattern_limit then break end
    end
    for _ in s_gmatch(p, "%%b") do cost = cost * n end
  end
  if cost > pattern_limit then
    error(fname .. ": pattern too costly for a subject of " .. #s
      .. " bytes (a limit of scripts)", 3)
  end
end
string.find = function(s, p, init, plain)
  pattern_cost("string.find", s, p, plain)
  return s_find(s, p, init, plain)
end
string.match = function(s, p, init)
  pattern_cost("string.match", s, p)
  return s_match(s, p, init)
end
string.gmatch = function(s, p, init)
  pattern_cost("string.gmatch", s, p)
  return s_gmatch(s, p, init)
end
string.gsub = function(s, p, r, n)
  pattern_cost("string.gsub", s, p)
  return s_gsub(s, p, r, n)
end
-- string.rep("", 1e15) loops 1e15 times in C.
string.rep = function(s, n, sep)
  if (type(s) == "string" and #s == 0) and (sep == nil or sep == "")
      and type(n) == "number" and n > 0 and math_type(n) ~= nil then
    return ""
  end
  return s_rep(s, n, sep)
end
-- table.move({}, 1, 1e15, 1) loops in C.
table.move = function(a1, f, e, t, a2)
  if type(f) == "number" and type(e) == "number" and (e + 0.0) - f > move_limit then
    error("table.move: more than " .. move_limit .. " elements (a limit of scripts)", 2)
  end
  return t_move(a1, f, e, t, a2)
end
string.dump = nil
dofile, loadfile, require, module, package = nil, nil, nil, nil, nil
-- Reproducible by default: a script that wants other numbers seeds them itself.
math.randomseed(0)

-- The `sand` functions, wrapped so that their errors are plain strings that name the caller's
-- line (Rust errors of arguments) or keep their own (errors of rules, already located).
local pack, unpack, pairs = table.pack, table.unpack, pairs
return function(raw, message)
  local sand = {}
  for name, f in pairs(raw) do
    sand[name] = function(...)
      local r = pack(raw_pcall(f, ...))
      if r[1] then return unpack(r, 2, r.n) end
      local e = r[2]
      local m = tripped(e)
      if m then error(m, 0) end
      local msg, located = message(e)
      if located then error(msg, 0) end
      error(msg, 2)
    end
  end
  return sand
end
"#;

/// Largest estimated number of steps of a pattern match.
const PATTERN_LIMIT: f64 = 2e9;
/// Largest `table.move`.
const MOVE_LIMIT: f64 = 1e8;

/// A fresh sandboxed state with its guard installed, and the function that wraps the raw `sand`
/// functions (`wrap(raw, message) -> sand`). The memory limit is set by the caller, last.
pub fn new_state(limits: Limits) -> mlua::Result<(Lua, Rc<Guard>, mlua::Function)> {
    let libs = StdLib::COROUTINE | StdLib::TABLE | StdLib::STRING | StdLib::UTF8 | StdLib::MATH;
    // Rust panics must not be caught by a script's pcall: they reach the host, which reports them.
    let lua = Lua::new_with(libs, LuaOptions::new().catch_rust_panics(false))?;
    let guard = Rc::new(Guard::new(limits));
    let g = guard.clone();
    let tripped = lua.create_function(move |_, err: Value| {
        if let Some(t) = g.trip() {
            return Ok(Some(t.message));
        }
        if is_memory_error(&err) {
            return Ok(Some(g.memory_error()));
        }
        Ok(g.check(None, None))
    })?;
    let wrap: mlua::Function =
        lua.load(PRELUDE)
            .set_name("=sandbox")
            .call((tripped, PATTERN_LIMIT, MOVE_LIMIT))?;
    let g = guard.clone();
    // A global hook: coroutines created by the script inherit it (a per-thread hook would be
    // dropped in them).
    lua.set_global_hook(
        HookTriggers::new().every_nth_instruction(HOOK_EVERY),
        move |_, debug| {
            if g.trip().is_none() && !g.stop_requested() {
                match g.deadline.get() {
                    Some(d) if Instant::now() >= d => {}
                    _ => return Ok(VmState::Continue),
                }
            }
            let src = debug.source();
            let chunk = src.short_src.as_ref().map(|s| s.to_string());
            let line = debug.current_line();
            let message = g.check(chunk.clone(), line).unwrap_or_default();
            Err(mlua::Error::runtime(match (chunk, line) {
                (Some(c), Some(l)) => format!("{c}:{l}: {message}"),
                _ => message,
            }))
        },
    )?;
    Ok((lua, guard, wrap))
}
