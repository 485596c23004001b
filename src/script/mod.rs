//! Lua scripting: a sandboxed Lua 5.4 state with a `sand` module over the [`Scene`] being built.
//!
//! A [`ScriptHost`] owns the state and the scene. [`ScriptHost::run_chunk`] runs a piece of Lua
//! (a file, or a line of the console) and returns what it printed; [`ScriptHost::scene`] gives
//! the scene it built. The API is documented, with an example of each function, in
//! `docs/lua-api.md`; the example scripts are in `scripts/`.
//!
//! Safety: the state has only the safe standard libraries (`string`, `table`, `math`, `utf8`,
//! `coroutine` and the base functions without `dofile`, `loadfile`, `require`); `load` accepts
//! text only; files are reached only through `sand.save` and `sand.load`. A memory limit, a
//! deadline and a stop flag ([`ScriptHost::stop_handle`]) stop a runaway script, and it stays
//! stopped whatever it catches (see `sandbox.rs`).
//!
//! The host is not `Send` (the Lua state is not): a GUI that runs scripts off its thread creates
//! the host on that worker thread and keeps the stop handle, which is.

mod api;
mod args;
mod footprint;
mod lattice;
mod polygon_fill;
mod polygons;
mod rules;
mod runner;
mod sandbox;
mod settings;
mod show;
mod walls;

pub use api::{all_discs, bounds_of};
pub use sandbox::{Clock, StopReason};

use crate::scene::Scene;
use args::ApiError;
use mlua::chunk::ChunkMode;
use mlua::{Lua, Value, Variadic};
use sandbox::Guard;
use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// What a script may use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Memory of the Lua state and of what the script added to the scene (bytes); also the
    /// largest file `sand.load` reads.
    pub memory_bytes: usize,
    /// Wall-clock time a chunk may take, not counting the simulation time of `sand.run`;
    /// `None`: no limit (the stop handle still works).
    pub time: Option<Duration>,
    /// Lua VM instructions a chunk may execute (counted by the guard's hook, so to within
    /// 1,000), rules and coroutines included, the C functions it calls not; `None`: no
    /// limit. A count, unlike a time, does not depend on the machine's speed or load: the
    /// limit of tests that must stop a runaway script the same way everywhere.
    pub instructions: Option<u64>,
    /// Largest number of discs in the scene.
    pub max_discs: usize,
    /// Largest number of wall points (control points and vertices, plus one per wall).
    pub max_points: usize,
    /// Whether `sand.save` and `sand.load` may touch files.
    pub files: bool,
    /// Largest number of lines a chunk may print (more are dropped, with a note).
    pub max_output_lines: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            memory_bytes: 256 << 20,
            time: Some(Duration::from_secs(60)),
            instructions: None,
            max_discs: 5_000_000,
            max_points: 1_000_000,
            files: true,
            max_output_lines: 100_000,
        }
    }
}

/// What kind of error stopped a chunk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The chunk does not parse.
    Syntax,
    /// A Lua error, or a `sand` function refused its arguments.
    Runtime,
    /// A limit stopped the script (time, memory, or the stop handle).
    Stopped(StopReason),
    /// `sand.run` diverged and the script did not catch it.
    Diverged,
    /// The host itself failed (setting up the state, or an internal error).
    Host,
}

/// An error of a script, with the chunk name and line when Lua gives them.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct ScriptError {
    /// What kind of error.
    pub kind: ErrorKind,
    /// The chunk (script name) where it happened.
    pub chunk: String,
    /// The line, when known.
    pub line: Option<usize>,
    /// The message, without the location.
    pub message: String,
}

impl ScriptError {
    fn render(&self) -> String {
        match self.line {
            Some(l) => format!("{}:{l}: {}", self.chunk, self.message),
            None => format!("{}: {}", self.chunk, self.message),
        }
    }

    fn host(message: impl std::fmt::Display) -> Self {
        Self {
            kind: ErrorKind::Host,
            chunk: "sand".to_string(),
            line: None,
            message: message.to_string(),
        }
    }
}

/// Splits Lua's `chunk:line: message` into its parts.
fn split_location(message: &str) -> Option<(String, usize, String)> {
    let bytes = message.as_bytes();
    for (k, _) in message.match_indices(':') {
        let digits = bytes[k + 1..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count();
        let end = k + 1 + digits;
        if digits > 0 && message[end..].starts_with(": ") {
            let line = message[k + 1..end].parse().ok()?;
            return Some((
                message[..k].to_string(),
                line,
                message[end + 2..].to_string(),
            ));
        }
    }
    None
}

/// The innermost message of an error, and whether it already names its place (Lua's messages
/// do; those of the `sand` functions' arguments do not).
fn describe(e: &mlua::Error) -> (String, bool) {
    match e {
        mlua::Error::CallbackError { cause, .. } => describe(cause),
        mlua::Error::WithContext { cause, .. } => describe(cause),
        mlua::Error::ExternalError(x) => match x.downcast_ref::<ApiError>() {
            Some(a) => (a.0.clone(), false),
            None => (x.to_string(), false),
        },
        mlua::Error::RuntimeError(s) => (s.clone(), true),
        mlua::Error::SyntaxError { message, .. } => (message.clone(), true),
        mlua::Error::MemoryError(s) => (s.clone(), true),
        e => (e.to_string(), false),
    }
}

/// Did an allocation fail (in Lua, or in a Rust callback)?
fn is_memory_error(e: &mlua::Error) -> bool {
    match e {
        mlua::Error::MemoryError(_) => true,
        mlua::Error::CallbackError { cause, .. } | mlua::Error::WithContext { cause, .. } => {
            is_memory_error(cause)
        }
        mlua::Error::RuntimeError(s) => strip_traceback(s) == "not enough memory",
        _ => false,
    }
}

/// Drops the traceback Lua appends.
fn strip_traceback(s: &str) -> &str {
    s.split("\nstack traceback:").next().unwrap_or(s).trim_end()
}

/// Refuses a chunk with a to-be-closed variable (see `sandbox.rs`), naming its line.
fn refuse_close(name: &str, code: &str) -> Result<(), ScriptError> {
    if !sandbox::has_close_attribute(code) {
        return Ok(());
    }
    let line = code
        .lines()
        .position(sandbox::has_close_attribute)
        .map(|k| k + 1);
    Err(ScriptError {
        kind: ErrorKind::Syntax,
        chunk: name.to_string(),
        line,
        message: sandbox::CLOSE_REFUSED.to_string(),
    })
}

/// A receiver of printed lines, as they are printed.
pub type PrintSink = Box<dyn FnMut(&str)>;

/// Where a script's printed lines go.
struct Output {
    lines: Vec<String>,
    sink: Option<PrintSink>,
    dropped: usize,
}

/// What the `sand` functions share: the scene, the guard, the limits, the output.
pub(crate) struct Ctx {
    /// The scene being built.
    scene: RefCell<Scene>,
    guard: Rc<Guard>,
    limits: Limits,
    output: RefCell<Output>,
    /// The message of a divergence in `sand.run` during this chunk, to tell it apart.
    diverged: RefCell<Option<String>>,
    /// The scene's bytes, counted against the memory limit with the Lua state's.
    footprint: RefCell<footprint::Footprint>,
}

impl Ctx {
    /// Counts the scene's bytes after a `sand` call and gives the Lua state what is left of
    /// the memory limit; the message of the tripped guard when nothing is.
    fn account(&self, lua: &Lua) -> Option<String> {
        let mut f = self.footprint.borrow_mut();
        f.update(&self.scene.borrow());
        self.give_lua(lua, f.charged())
    }

    /// Counts the whole scene (it may have been replaced) and sets the Lua state's limit.
    fn recount(&self, lua: &Lua) -> Option<String> {
        let mut f = self.footprint.borrow_mut();
        f.recount(&self.scene.borrow());
        self.give_lua(lua, f.charged())
    }

    fn give_lua(&self, lua: &Lua, scene_bytes: usize) -> Option<String> {
        let limit = self.limits.memory_bytes;
        let left = limit.saturating_sub(scene_bytes);
        if left < lua.used_memory() || left == 0 {
            return Some(self.guard.memory_error());
        }
        lua.set_memory_limit(left).ok()?;
        None
    }

    fn print(&self, line: String) {
        let mut out = self.output.borrow_mut();
        if let Some(sink) = &mut out.sink {
            sink(&line);
        } else if out.lines.len() < self.limits.max_output_lines {
            out.lines.push(line);
        } else {
            out.dropped += 1;
        }
    }
}

/// A sandboxed Lua state with the `sand` module, and the scene it edits.
pub struct ScriptHost {
    lua: Lua,
    ctx: Rc<Ctx>,
}

impl ScriptHost {
    /// A host editing `scene`, with the given limits.
    pub fn new(scene: Scene, limits: Limits) -> Result<Self, ScriptError> {
        let (lua, guard, wrap) = sandbox::new_state(limits).map_err(ScriptError::host)?;
        let ctx = Rc::new(Ctx {
            scene: RefCell::new(scene),
            guard,
            limits,
            output: RefCell::new(Output {
                lines: Vec::new(),
                sink: None,
                dropped: 0,
            }),
            diverged: RefCell::new(None),
            footprint: RefCell::new(footprint::Footprint::default()),
        });
        Self::register(&lua, &ctx, wrap).map_err(ScriptError::host)?;
        lua.set_memory_limit(limits.memory_bytes)
            .map_err(ScriptError::host)?;
        ctx.footprint.borrow_mut().given(&ctx.scene.borrow());
        Ok(Self { lua, ctx })
    }

    fn register(lua: &Lua, ctx: &Rc<Ctx>, wrap: mlua::Function) -> mlua::Result<()> {
        let raw = lua.create_table()?;
        api::register(lua, &raw, ctx)?;
        let c = ctx.clone();
        raw.set(
            "lattice",
            lua.create_function(move |_, v: mlua::MultiValue| {
                lattice::lattice(&c, api::one_arg("sand.lattice", v)?)
            })?,
        )?;
        runner::register(lua, &raw, ctx)?;
        let message = lua.create_function(|_, e: Value| {
            Ok(match &e {
                Value::Error(e) => {
                    let (m, located) = describe(e);
                    (strip_traceback(&m).to_string(), located)
                }
                Value::String(s) => (s.to_string_lossy(), true),
                v => (v.to_string().unwrap_or_default(), true),
            })
        })?;
        let c = ctx.clone();
        let account = lua.create_function(move |lua, ()| Ok(c.account(lua)))?;
        let sand: mlua::Table = wrap.call((raw, message, account))?;
        lua.globals().set("sand", sand)?;
        let c = ctx.clone();
        lua.globals().set(
            "print",
            lua.create_function(move |_, args: Variadic<Value>| {
                let parts = args
                    .iter()
                    .map(show::show)
                    .collect::<mlua::Result<Vec<String>>>()?;
                c.print(parts.join("\t"));
                Ok(())
            })?,
        )?;
        let c = ctx.clone();
        let pending = RefCell::new(String::new());
        lua.set_warning_function(move |_, msg, more| {
            let mut p = pending.borrow_mut();
            p.push_str(msg);
            if !more {
                c.print(format!("warning: {}", std::mem::take(&mut *p)));
            }
            Ok(())
        });
        Ok(())
    }

    /// Runs `code` as a chunk named `name` (errors read `name:line: message`); returns the lines
    /// it printed. After an error, the lines printed before it are in [`Self::take_output`].
    pub fn run_chunk(&mut self, name: &str, code: &str) -> Result<Vec<String>, ScriptError> {
        refuse_close(name, code)?;
        self.start();
        let lua = &self.lua;
        let result = catch_unwind(AssertUnwindSafe(|| {
            lua.load(code)
                .set_name(format!("={name}"))
                .set_mode(ChunkMode::Text)
                .exec()
        }));
        self.finish(name, result.map(|r| r.map(|()| Vec::new())))
    }

    /// Like [`Self::run_chunk`], for a console line: an expression is evaluated and its values
    /// printed (`sand.count()` prints the count), as Lua's own interpreter does.
    pub fn eval(&mut self, name: &str, code: &str) -> Result<Vec<String>, ScriptError> {
        refuse_close(name, code)?;
        let expr = format!("return {code}");
        if self.lua.load(&expr).into_function().is_err() {
            return self.run_chunk(name, code);
        }
        self.start();
        let lua = &self.lua;
        let result = catch_unwind(AssertUnwindSafe(|| -> mlua::Result<Vec<String>> {
            let values: Variadic<Value> = lua
                .load(&expr)
                .set_name(format!("={name}"))
                .set_mode(ChunkMode::Text)
                .eval()?;
            values.iter().map(|v| v.to_string()).collect()
        }));
        let result = result.map(|r| r.map(|v| vec![v.join("\t")]));
        self.finish(name, result)
    }

    fn start(&mut self) {
        self.ctx.guard.reset();
        self.ctx.diverged.replace(None);
        // What a stopped memory bomb left behind is garbage now: free it before the next chunk.
        if self.lua.used_memory() > self.ctx.limits.memory_bytes / 4 {
            let _ = self.lua.gc_collect();
        }
        // The scene may have been replaced (`set_scene`); a scene already over the limit trips
        // the guard at the first `sand` call.
        let _ = self.ctx.recount(&self.lua);
        if self.ctx.guard.trip().is_some() {
            self.ctx.guard.reset();
        }
    }

    fn finish(
        &mut self,
        name: &str,
        result: std::thread::Result<mlua::Result<Vec<String>>>,
    ) -> Result<Vec<String>, ScriptError> {
        match result {
            Ok(Ok(values)) => {
                let mut lines = self.take_output();
                lines.extend(values.into_iter().filter(|v| !v.is_empty()));
                Ok(lines)
            }
            Ok(Err(e)) => Err(self.error(name, &e)),
            Err(panic) => {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                Err(ScriptError {
                    chunk: name.to_string(),
                    ..ScriptError::host(format!("internal error (please report): {what}"))
                })
            }
        }
    }

    /// The script error of a Lua error that ended the chunk `name`.
    fn error(&self, name: &str, e: &mlua::Error) -> ScriptError {
        if let Some(t) = self.ctx.guard.trip() {
            return ScriptError {
                kind: ErrorKind::Stopped(t.reason),
                chunk: t.chunk.unwrap_or_else(|| name.to_string()),
                line: t.line,
                message: t.message,
            };
        }
        if is_memory_error(e) {
            let message = self.ctx.guard.memory_error();
            return ScriptError {
                kind: ErrorKind::Stopped(StopReason::Memory),
                chunk: name.to_string(),
                line: None,
                message,
            };
        }
        let (message, _) = describe(e);
        let message = strip_traceback(&message).to_string();
        let kind = if matches!(e, mlua::Error::SyntaxError { .. }) {
            ErrorKind::Syntax
        } else if self
            .ctx
            .diverged
            .borrow()
            .as_ref()
            .is_some_and(|d| message.ends_with(d.as_str()))
        {
            ErrorKind::Diverged
        } else {
            ErrorKind::Runtime
        };
        match split_location(&message) {
            Some((chunk, line, message)) => ScriptError {
                kind,
                chunk,
                line: Some(line),
                message,
            },
            None => ScriptError {
                kind,
                chunk: name.to_string(),
                line: None,
                message,
            },
        }
    }

    /// The lines printed since the last chunk returned (after an error: those printed before
    /// it), with a note if some were dropped.
    pub fn take_output(&mut self) -> Vec<String> {
        let mut out = self.ctx.output.borrow_mut();
        let mut lines = std::mem::take(&mut out.lines);
        if out.dropped > 0 {
            lines.push(format!(
                "... {} more lines not shown (limit {})",
                out.dropped, self.ctx.limits.max_output_lines
            ));
            out.dropped = 0;
        }
        lines
    }

    /// Sends printed lines to `sink` as they are printed instead of collecting them (`None`:
    /// collect again).
    pub fn set_print_sink(&mut self, sink: Option<PrintSink>) {
        self.ctx.output.borrow_mut().sink = sink;
    }

    /// A copy of the scene as the script left it.
    pub fn scene(&self) -> Scene {
        self.ctx.scene.borrow().clone()
    }

    /// Replaces the scene the script edits (the console after the user edited the canvas).
    pub fn set_scene(&mut self, scene: Scene) {
        *self.ctx.scene.borrow_mut() = scene;
        self.ctx
            .footprint
            .borrow_mut()
            .given(&self.ctx.scene.borrow());
    }

    /// Set it (from any thread) to stop the running chunk, or a `sand.run` in it, at the next
    /// check; each chunk starts with it cleared.
    pub fn stop_handle(&self) -> Arc<AtomicBool> {
        self.ctx.guard.stop.clone()
    }

    /// Reads the time limit on `clock` (the system's by default; a ticking one for tests that
    /// must not depend on the machine's speed).
    pub fn set_clock(&mut self, clock: Clock) {
        self.ctx.guard.set_clock(clock);
    }

    /// The limits the host was made with.
    pub fn limits(&self) -> Limits {
        self.ctx.limits
    }

    /// Memory used by the Lua state (bytes).
    pub fn used_memory(&self) -> usize {
        self.lua.used_memory()
    }
}

/// `false` if `code` is an incomplete chunk (Lua's parser stops at `<eof>`: an open `do`,
/// `function`, string or bracket), so that a console asks for another line; `true` otherwise,
/// including for a chunk with another syntax error (running it reports the error).
pub fn is_complete_chunk(code: &str) -> bool {
    let Ok(lua) = Lua::new_with(mlua::StdLib::NONE, mlua::LuaOptions::default()) else {
        return true;
    };
    match lua.load(code).set_mode(ChunkMode::Text).into_function() {
        Err(mlua::Error::SyntaxError {
            incomplete_input, ..
        }) => !incomplete_input,
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_split() {
        assert_eq!(
            split_location("gen.lua:12: sand.disc: `radius` is required"),
            Some((
                "gen.lua".to_string(),
                12,
                "sand.disc: `radius` is required".to_string()
            ))
        );
        assert_eq!(
            split_location("C:\\x\\a.lua:3: boom"),
            Some(("C:\\x\\a.lua".to_string(), 3, "boom".to_string()))
        );
        assert_eq!(split_location("no place here"), None);
    }

    #[test]
    fn completeness() {
        assert!(is_complete_chunk("x = 1"));
        assert!(!is_complete_chunk("for i = 1, 3 do"));
        assert!(!is_complete_chunk("s = [[abc"));
        assert!(!is_complete_chunk("f(1,"));
        assert!(is_complete_chunk("x = = 1"));
    }
}
