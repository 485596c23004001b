//! The sandboxed Lua state: only the safe standard libraries, binary chunks refused, the C-level
//! functions that could run unboundedly without executing a Lua instruction guarded, and a guard
//! (instruction-count hook, deadline, instruction limit, stop flag, memory limit) that stops a
//! runaway script and keeps it stopped whatever `pcall` does.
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
    /// The instruction limit was reached.
    Instructions,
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

/// The clock the time limit reads.
#[derive(Clone, Debug, Default)]
pub enum Clock {
    /// The system's monotonic clock.
    #[default]
    System,
    /// A clock that starts at `origin` and advances by `tick` at each reading: the time a
    /// stretch of a script takes on it is the number of readings within it (the guard's
    /// checks, one every [`HOOK_EVERY`] instructions; `sand.run`'s, one per batch of steps),
    /// the same on every machine and under any load. What tests of the time limit run on.
    Ticking {
        /// The first reading.
        origin: Instant,
        /// The advance at each reading.
        tick: Duration,
        /// Readings so far.
        readings: Rc<Cell<u32>>,
    },
}

impl Clock {
    /// A [`Clock::Ticking`] of `tick` from now.
    pub fn ticking(tick: Duration) -> Self {
        Self::Ticking {
            origin: Instant::now(),
            tick,
            readings: Rc::new(Cell::new(0)),
        }
    }

    /// The time now on this clock.
    pub fn now(&self) -> Instant {
        match self {
            Self::System => Instant::now(),
            Self::Ticking {
                origin,
                tick,
                readings,
            } => {
                readings.set(readings.get() + 1);
                *origin + *tick * readings.get()
            }
        }
    }
}

/// The state of the limits of the chunk that runs.
pub struct Guard {
    /// Set from any thread to stop the running chunk.
    pub stop: Arc<AtomicBool>,
    /// When the running chunk must have finished.
    deadline: Cell<Option<Instant>>,
    /// Lua instructions the running chunk has executed, as the hook counts them.
    executed: Cell<u64>,
    /// Set once a limit is hit; cleared by [`Guard::reset`].
    tripped: RefCell<Option<Trip>>,
    limits: Limits,
    /// What the time limit is read on.
    clock: RefCell<Clock>,
}

impl Guard {
    fn new(limits: Limits) -> Self {
        Self {
            stop: Arc::new(AtomicBool::new(false)),
            deadline: Cell::new(None),
            executed: Cell::new(0),
            tripped: RefCell::new(None),
            limits,
            clock: RefCell::new(Clock::System),
        }
    }

    /// Reads the time limit on `clock` from the next chunk on.
    pub fn set_clock(&self, clock: Clock) {
        self.clock.replace(clock);
    }

    /// The time now on the guard's clock.
    pub fn now(&self) -> Instant {
        self.clock.borrow().now()
    }

    /// Starts the clock of a new chunk and forgets a previous trip and stop request.
    pub fn reset(&self) {
        self.stop.store(false, Ordering::SeqCst);
        self.tripped.replace(None);
        self.executed.set(0);
        // A limit too far for an Instant (1e19 s) is no limit: it would never pass.
        self.deadline
            .set(self.limits.time.and_then(|t| self.now().checked_add(t)));
    }

    /// Moves the deadline later by `d`: the time spent in the simulation is not the script's.
    pub fn extend(&self, d: Duration) {
        if let Some(t) = self.deadline.get() {
            self.deadline.set(t.checked_add(d));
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
            StopReason::Instructions => format!(
                "script stopped: instruction limit of {} exceeded",
                self.limits.instructions.unwrap_or(0)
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
        } else if self.deadline.get().is_some_and(|d| self.now() >= d) {
            self.set_trip(StopReason::Time, chunk, line)
        } else if self.out_of_instructions() {
            self.set_trip(StopReason::Instructions, chunk, line)
        } else {
            return None;
        };
        Some(t.message)
    }

    /// Has the chunk executed its instruction limit?
    fn out_of_instructions(&self) -> bool {
        self.limits
            .instructions
            .is_some_and(|n| self.executed.get() >= n)
    }

    /// Is a limit passed (or the guard tripped, or a stop asked) now? What the hook and the
    /// wrappers look at before they find the place and raise.
    fn passed(&self) -> bool {
        self.trip().is_some()
            || self.stop_requested()
            || self.deadline.get().is_some_and(|d| self.now() >= d)
            || self.out_of_instructions()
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
local tripped, place, pattern_limit, move_limit, move_chunk, sort_hooked, CLOSE_ATTRIBUTE,
  CLOSE_REFUSED = ...
local type, select, error, tostring, rawget, rawequal =
  type, select, error, tostring, rawget, rawequal
local math_type, math_min, math_tointeger = math.type, math.min, math.tointeger
local raw_pcall, raw_xpcall, raw_load, raw_setmetatable = pcall, xpcall, load, setmetatable
local co_resume, co_close = coroutine.resume, coroutine.close
local s_find, s_match, s_gmatch, s_gsub, s_rep = string.find, string.match, string.gmatch,
  string.gsub, string.rep
local t_move, t_sort, t_pack, t_unpack, t_concat = table.move, table.sort, table.pack,
  table.unpack, table.concat

-- A standard function, called so that its error names the script's line (the caller of the
-- wrapper), not this file's, and a tripped guard stays tripped.
local function guarded(f)
  return function(...)
    local r = t_pack(raw_pcall(f, ...))
    if r[1] then return t_unpack(r, 2, r.n) end
    local e = r[2]
    local m = tripped(e)
    if m then error(m, 0) end
    if type(e) == "string" then
      e = s_gsub(e, "^sandbox:%d+: ", "")
      -- Already located in the script (an error of a comparator, say): kept.
      if not s_find(e, "^[^\n]-:%d+: ") then e = place() .. e end
    end
    error(e, 0)
  end
end

local function check(ok, ...)
  if not ok then
    local m = tripped((...))
    if m then error(m, 0) end
  end
  return ok, ...
end
pcall = function(f, ...) return check(raw_pcall(f, ...)) end
-- The handler of an error raised by the guard's hook runs inside the hook, where hooks are
-- off: a loop there would never be stopped. Once the guard has tripped, the handler is not
-- called; the error goes on as it is.
xpcall = function(f, h, ...)
  local function handler(m)
    if tripped(m) then return m end
    return h(m)
  end
  return check(raw_xpcall(f, handler, ...))
end
coroutine.resume = function(co, ...) return check(co_resume(co, ...)) end
coroutine.close = function(co) return check(co_close(co)) end

-- To-be-closed variables: a closing method run on the way out of the error the guard raises
-- runs with hooks off, where no limit can stop it. Refused in loaded text, as in scripts.
load = function(chunk, name, mode, ...)
  if type(chunk) == "function" then
    local parts = {}
    while true do
      local piece = chunk()
      if piece == nil or piece == "" then break end
      if type(piece) ~= "string" then return nil, "reader function must return a string" end
      parts[#parts + 1] = piece
    end
    chunk = t_concat(parts)
  end
  if type(chunk) == "string" and s_find(chunk, CLOSE_ATTRIBUTE) then
    return nil, CLOSE_REFUSED
  end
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
    -- Each optional item doubles the ways a match can be tried: ('a?'):rep(40) .. ('a'):rep(40)
    -- backtracks 2^40 times.
    for _ in s_gmatch(p, "%?") do
      cost = cost * 2
      if cost > pattern_limit then break end
    end
    for _ in s_gmatch(p, "%%b") do cost = cost * n end
  end
  if cost > pattern_limit then
    error(fname .. ": pattern too costly for a subject of " .. #s
      .. " bytes (a limit of scripts)", 3)
  end
end
local g_find, g_match, g_gmatch, g_gsub, g_rep =
  guarded(s_find), guarded(s_match), guarded(s_gmatch), guarded(s_gsub), guarded(s_rep)
local g_move, g_sort = guarded(t_move), guarded(t_sort)
string.find = function(s, p, init, plain)
  pattern_cost("string.find", s, p, plain)
  return g_find(s, p, init, plain)
end
string.match = function(s, p, init)
  pattern_cost("string.match", s, p)
  return g_match(s, p, init)
end
string.gmatch = function(s, p, init)
  pattern_cost("string.gmatch", s, p)
  return g_gmatch(s, p, init)
end
string.gsub = function(s, p, r, n)
  pattern_cost("string.gsub", s, p)
  return g_gsub(s, p, r, n)
end
-- string.rep("", 1e15) loops 1e15 times in C.
string.rep = function(s, n, sep)
  if (type(s) == "string" and #s == 0) and (sep == nil or sep == "")
      and type(n) == "number" and n > 0 and math_type(n) ~= nil then
    return ""
  end
  return g_rep(s, n, sep)
end
-- table.move({}, 1, 1e15, 1) loops in C, out of the hook's reach: refused above move_limit,
-- and moved in chunks of move_chunk with a look at the guard between them.
table.move = function(a1, f, e, t, a2)
  f, e, t = math_tointeger(f) or f, math_tointeger(e) or e, math_tointeger(t) or t
  if math_type(f) == "integer" and math_type(e) == "integer" and math_type(t) == "integer"
      and e >= f then
    if (e + 0.0) - f > move_limit then
      error("table.move: more than " .. move_limit .. " elements (a limit of scripts)", 2)
    end
    local dest = a2
    if dest == nil then dest = a1 end
    -- Overlapping moves forward within one table go from the end, as table.move does.
    local backward = t > f and t <= e and rawequal(a1, dest)
    local n = e - f + 1
    local done = 0
    while done < n do
      local len = math_min(move_chunk, n - done)
      local from = backward and (e - done - len + 1) or (f + done)
      g_move(a1, from, from + len - 1, t + (from - f), dest)
      done = done + len
      local m = tripped(nil)
      if m then error(m, 0) end
    end
    return dest
  end
  return g_move(a1, f, e, t, a2)
end
-- table.sort compares in C with `<`: a large array gets a Lua comparator, so that the hook
-- (which counts Lua instructions) sees the sort and the time limit holds.
local function less(a, b) return a < b end
table.sort = function(t, comp)
  if comp == nil and type(t) == "table" and #t > sort_hooked then comp = less end
  return g_sort(t, comp)
end
string.dump = nil
dofile, loadfile, require, module, package = nil, nil, nil, nil, nil
-- Reproducible by default: a script that wants other numbers seeds them itself.
math.randomseed(0)

-- The `sand` functions, wrapped so that their errors are plain strings that name the caller's
-- line (Rust errors of arguments) or keep their own (errors of rules, already located).
local pack, unpack, pairs = table.pack, table.unpack, pairs
return function(raw, message, account)
  local sand = {}
  for name, f in pairs(raw) do
    sand[name] = function(...)
      local r = pack(raw_pcall(f, ...))
      if r[1] then
        -- What the call added to the scene counts against the memory limit.
        local m = account()
        if m then error(m, 0) end
        return unpack(r, 2, r.n)
      end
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

/// The Lua pattern of a to-be-closed variable's attribute, `<close>`.
const CLOSE_ATTRIBUTE: &str = "<%s*close%s*>";
/// Why a chunk with one is refused.
pub const CLOSE_REFUSED: &str = "to-be-closed variables (`<close>`) are not allowed in scripts: \
     their closing method would run out of the time limit's reach";

/// True when `code` declares a to-be-closed variable (or mentions `<close>` in a string or a
/// comment, which is refused too: the check does not parse).
pub fn has_close_attribute(code: &str) -> bool {
    let mut rest = code;
    while let Some(k) = rest.find('<') {
        let after = rest[k + 1..].trim_start();
        if let Some(tail) = after.strip_prefix("close")
            && tail.trim_start().starts_with('>')
        {
            return true;
        }
        rest = &rest[k + 1..];
    }
    false
}

/// Largest estimated number of steps of a pattern match.
const PATTERN_LIMIT: f64 = 2e9;
/// Largest `table.move`.
const MOVE_LIMIT: f64 = 1e8;
/// Elements a `table.move` moves between two looks at the guard (a few milliseconds).
const MOVE_CHUNK: i64 = 100_000;
/// Length above which `table.sort` without a comparator is given a Lua one (for the hook).
const SORT_HOOKED: i64 = 10_000;

/// The chunk and line of the innermost Lua function on the stack that is the script's, not this
/// file's wrappers (a limit tripped inside `table.sort`'s comparator or `table.move`'s loop is
/// reported at the script's call of it).
fn user_place(lua: &Lua) -> (Option<String>, Option<usize>) {
    for level in 0..200 {
        let Some(place) = lua.inspect_stack(level, |d| {
            let src = d.source();
            (
                src.short_src.as_ref().map(|s| s.to_string()),
                d.current_line(),
            )
        }) else {
            break;
        };
        match place {
            (Some(chunk), Some(line)) if chunk != "sandbox" => return (Some(chunk), Some(line)),
            _ => {}
        }
    }
    (None, None)
}

/// A fresh sandboxed state with its guard installed, and the function that wraps the raw `sand`
/// functions (`wrap(raw, message) -> sand`). The memory limit is set by the caller, last.
pub fn new_state(limits: Limits) -> mlua::Result<(Lua, Rc<Guard>, mlua::Function)> {
    let libs = StdLib::COROUTINE | StdLib::TABLE | StdLib::STRING | StdLib::UTF8 | StdLib::MATH;
    // Rust panics must not be caught by a script's pcall: they reach the host, which reports them.
    let lua = Lua::new_with(libs, LuaOptions::new().catch_rust_panics(false))?;
    let guard = Rc::new(Guard::new(limits));
    let g = guard.clone();
    let tripped = lua.create_function(move |lua, err: Value| {
        if let Some(t) = g.trip() {
            return Ok(Some(t.message));
        }
        if is_memory_error(&err) {
            return Ok(Some(g.memory_error()));
        }
        if !g.passed() {
            return Ok(None);
        }
        let (chunk, line) = user_place(lua);
        Ok(g.check(chunk, line))
    })?;
    // `chunk:line: ` of the script's innermost function on the stack ("" if none).
    let place = lua.create_function(|lua, ()| {
        Ok(match user_place(lua) {
            (Some(chunk), Some(line)) => format!("{chunk}:{line}: "),
            _ => String::new(),
        })
    })?;
    let wrap: mlua::Function = lua.load(PRELUDE).set_name("=sandbox").call((
        tripped,
        place,
        PATTERN_LIMIT,
        MOVE_LIMIT,
        MOVE_CHUNK,
        SORT_HOOKED,
        CLOSE_ATTRIBUTE,
        CLOSE_REFUSED,
    ))?;
    let g = guard.clone();
    // A global hook: coroutines created by the script inherit it (a per-thread hook would be
    // dropped in them).
    lua.set_global_hook(
        HookTriggers::new().every_nth_instruction(HOOK_EVERY),
        move |lua, debug| {
            g.executed
                .set(g.executed.get().saturating_add(HOOK_EVERY.into()));
            if !g.passed() {
                return Ok(VmState::Continue);
            }
            let src = debug.source();
            let (chunk, line) = match src.short_src.as_deref() {
                Some("sandbox") | None => user_place(lua),
                Some(c) => (Some(c.to_string()), debug.current_line()),
            };
            let message = g.check(chunk.clone(), line).unwrap_or_default();
            Err(mlua::Error::runtime(match (chunk, line) {
                (Some(c), Some(l)) => format!("{c}:{l}: {message}"),
                _ => message,
            }))
        },
    )?;
    Ok((lua, guard, wrap))
}
