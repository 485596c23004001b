//! The GUI: an editor of scenes and a live viewer of runs (eframe/egui).
//!
//! [`SandApp`] holds the document (a [`Scene`]), its undo history, the view and the tools. A
//! [`runner::Runner`] thread owns the running World; the UI sends it commands and draws the
//! latest snapshot it published, never waiting for it. Editing happens on the document; when a
//! run is paused, an edit first takes the run's current state as the document, so it applies
//! to what is on screen and takes effect on Play.

pub mod canvas;
pub mod console;
mod diagnose;
pub mod document;
mod files;
pub mod history;
mod inspector;
mod keys;
mod layout;
pub mod plots;
pub mod replay;
pub mod runner;
pub mod snap;
pub mod snapshot;
pub mod tools;
pub mod view;
pub mod view_state;

use crate::scene::{Scene, build};
use document::Document;
use runner::{Command, Particle, Runner, Snapshot};
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tools::{Selection, ToolState};
use view_state::ViewState;

/// The built-in default scene: the debris-flow slope on a spline bed.
pub const DEFAULT_SCENE: &str = include_str!("../../assets/scenes/debris_spline.json");

/// The document drawn when no run is loaded, rebuilt when the document changes.
struct Preview {
    revision: u64,
    snapshot: Arc<Snapshot>,
    /// Wall index of each primitive.
    prim_wall: Vec<usize>,
    /// Why the document does not build, if it does not.
    problem: Option<String>,
    /// The world built, which Play loads (not built a second time).
    world: Option<crate::sim::World>,
}

impl Preview {
    /// Nothing to draw yet: a large document's first preview is on its way.
    fn waiting() -> Self {
        Self {
            revision: WAITING,
            snapshot: Arc::default(),
            prim_wall: Vec::new(),
            problem: None,
            world: None,
        }
    }
}

/// The revision of [`Preview::waiting`]: none.
const WAITING: u64 = u64::MAX;

/// Documents of fewer particles (the discs and polygons written and those their generators
/// make) have their preview built at once on the UI thread (a few milliseconds), so that what
/// is drawn follows every edit in the same frame; larger ones on the [`PreviewWorker`].
const PREVIEW_AT_ONCE: usize = 5_000;

/// The particles of `doc`: its discs and those of its generators, its polygons and those of
/// its polygon generators and Voronoi fills (a fill's `cells`, an upper bound: a cell too small
/// for the gap is dropped). Saturating: a generator's `n * m` may overflow, and the document is
/// then large whatever the sum.
fn particle_estimate(doc: &Scene) -> usize {
    let discs = doc.generators.iter().fold(doc.discs.len(), |t, g| {
        t.saturating_add(g.n.saturating_mul(g.m))
    });
    let polygons = doc
        .polygon_generators
        .iter()
        .map(|g| g.n.saturating_mul(g.m))
        .chain(doc.voronoi_fills.iter().map(|v| v.cells))
        .fold(doc.polygons.len(), usize::saturating_add);
    discs.saturating_add(polygons)
}

/// Builds the previews of large documents on a thread of its own: an edit of a large scene
/// does not hold the frame, which shows the last preview until the new one comes. It builds
/// only the newest revision asked.
struct PreviewWorker {
    jobs: std::sync::mpsc::Sender<(Scene, u64)>,
    done: Receiver<Preview>,
    asked: Option<u64>,
}

impl PreviewWorker {
    fn start(repaint: Arc<Mutex<Option<egui::Context>>>) -> Option<Self> {
        let (jobs, rx) = std::sync::mpsc::channel::<(Scene, u64)>();
        let (tx, done) = std::sync::mpsc::channel();
        std::thread::Builder::new()
            .name("sand-preview".into())
            .spawn(move || {
                while let Ok(mut job) = rx.recv() {
                    while let Ok(newer) = rx.try_recv() {
                        job = newer;
                    }
                    if tx.send(layout::make_preview(&job.0, job.1)).is_err() {
                        return;
                    }
                    if let Some(ctx) = repaint.lock().ok().and_then(|c| c.clone()) {
                        ctx.request_repaint();
                    }
                }
            })
            .ok()?;
        Some(Self {
            jobs,
            done,
            asked: None,
        })
    }
}

/// Something done to the app later (an edit waiting for the run's state).
type Deferred = Box<dyn FnOnce(&mut SandApp)>;

/// The run's state, asked of the runner and received through a channel, never waited for: it
/// is asked as soon as a run is paused, so that an edit finds it at hand.
#[derive(Default)]
struct StateCapture {
    /// The request sent and not yet answered.
    asked: Option<Receiver<Scene>>,
    /// The state received (its step says which snapshot it belongs to).
    at_hand: Option<Scene>,
    /// What waits for the state (edits made before it came), in order.
    waiting: Vec<Deferred>,
}

impl StateCapture {
    /// Asks the runner for the state (once; pausing it first if it plays, so that the state
    /// is the one the run stops at).
    fn ask(&mut self, runner: &Runner, playing: bool) {
        if self.asked.is_some() {
            return;
        }
        if playing {
            runner.send(Command::Pause);
        }
        let (tx, rx) = std::sync::mpsc::channel();
        if runner.send(Command::Capture(tx)) {
            self.asked = Some(rx);
        }
    }
}

/// Time series recorded from the snapshots of a run.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Simulated times (s).
    pub time: Vec<f64>,
    /// Kinetic energy (J).
    pub kinetic: Vec<f64>,
    /// Speed of the tracked particle (m/s).
    pub tracked_speed: Vec<f64>,
    /// Height of the tracked particle's centre (m).
    pub tracked_height: Vec<f64>,
}

/// The run of the document: the runner thread, whether a run is loaded in it, the snapshots
/// taken from it and what is recorded from them. Its fields change together (loading,
/// unloading and a failed runner set `loaded`, `snapshot` and the records at once: see
/// [`SandApp::unload`], [`SandApp::ensure_loaded`]), so only the app changes them; the run's
/// controls (`interval`, `step_n`, `until_ratio`) are free settings.
pub struct RunState {
    /// The runner thread.
    pub(crate) runner: Runner,
    /// A run of the document is loaded in the runner.
    pub(crate) loaded: bool,
    /// The last snapshot taken from the runner.
    pub(crate) snapshot: Option<Arc<Snapshot>>,
    /// The run's state, on its way from the runner.
    capture: StateCapture,
    /// Recorded series.
    pub(crate) series: Series,
    /// The step of the last snapshot recorded in `series`.
    last_series_step: Option<u64>,
    /// The probes' record as last read from the runner.
    pub(crate) probe_copy: Option<crate::sim::probes::Recorder>,
    /// A run state asked of the runner to be saved, and the file it goes to.
    pub(crate) saving: Option<(Receiver<Scene>, PathBuf)>,
    /// Publish a snapshot every this many steps.
    pub interval: u64,
    /// Steps of "Step N".
    pub step_n: u64,
    /// The bound of "Run until ratio <".
    pub until_ratio: f64,
}

impl RunState {
    /// The runner thread.
    pub fn runner(&self) -> &Runner {
        &self.runner
    }

    /// True when a run of the document is loaded in the runner.
    pub fn loaded(&self) -> bool {
        self.loaded
    }

    /// The last snapshot taken from the runner.
    pub fn snapshot(&self) -> Option<&Arc<Snapshot>> {
        self.snapshot.as_ref()
    }

    /// The series recorded from the run's snapshots.
    pub fn series(&self) -> &Series {
        &self.series
    }
}

/// Something that would discard edits, waiting for the user's answer.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    /// Start a new, empty document.
    New,
    /// Open this file.
    Open(PathBuf),
    /// Open the built-in default scene.
    Default,
}

/// The application.
pub struct SandApp {
    /// The document: its scene, file, undo history and revision.
    pub(crate) doc: Document,
    preview: Option<Preview>,
    preview_worker: Option<PreviewWorker>,
    repaint: Arc<Mutex<Option<egui::Context>>>,
    /// The run: the runner, its snapshots and what is recorded from them.
    pub run: RunState,
    /// The view: camera, colouring, overlays, layers, reference, tracking, what was drawn.
    pub view: ViewState,
    /// The tools: the active one, its parameters, the selection, the gesture in progress.
    pub tools: ToolState,
    /// Messages for the user (errors), shown until dismissed.
    pub messages: Vec<String>,
    /// The last thing done that the user should know of (a file written), in the status bar.
    pub notice: Option<String>,
    /// Ask for paths with the system's file dialogs; when false (no dialog service, the
    /// tests), a missing path is reported instead.
    pub native_dialogs: bool,
    /// Typed path of the file bar.
    pub typed_path: String,
    /// The inspector's field being dragged or typed into, and the undo step its edits join.
    field_edit: Option<(egui::Id, String)>,
    /// An action waiting on the unsaved-changes prompt.
    pub pending: Option<Pending>,
    /// Pause the run once its time reaches this (s), and say so on standard output (used by
    /// the screenshot script to catch a run at a known moment).
    pub pause_at: Option<f64>,
    /// The Lua console.
    pub console: console::Console,
    /// A replay of dumps, shown in place of the canvas while open.
    pub replay: Option<replay::ReplayPanel>,
}

impl SandApp {
    /// An app on `scene`.
    pub fn new(scene: Scene) -> Self {
        let repaint: Arc<Mutex<Option<egui::Context>>> = Arc::default();
        let r = repaint.clone();
        let runner = Runner::start(move || {
            if let Some(ctx) = r.lock().ok().and_then(|c| c.clone()) {
                ctx.request_repaint();
            }
        });
        Self {
            doc: Document::new(scene),
            preview: None,
            preview_worker: None,
            run: RunState {
                runner,
                loaded: false,
                snapshot: None,
                capture: StateCapture::default(),
                series: Series::default(),
                last_series_step: None,
                probe_copy: None,
                saving: None,
                interval: 50,
                step_n: 100,
                until_ratio: 1e-3,
            },
            repaint,
            view: ViewState::default(),
            tools: ToolState::default(),
            messages: Vec::new(),
            notice: None,
            native_dialogs: true,
            typed_path: String::new(),
            field_edit: None,
            pending: None,
            pause_at: None,
            console: console::Console::default(),
            replay: None,
        }
    }

    /// An app on the built-in default scene.
    pub fn with_default_scene() -> Self {
        Self::new(Scene::from_json(DEFAULT_SCENE).expect("the default scene parses"))
    }

    /// The document's scene.
    pub fn scene(&self) -> &Scene {
        self.doc.scene()
    }

    /// The document: its scene, file, undo history and revision.
    pub fn document(&self) -> &Document {
        &self.doc
    }

    /// Changes the document's scene outside the undo history (see
    /// [`Document::change_untracked`]): for the tests, which set up a scene's state directly.
    pub fn change_document_untracked(&mut self, f: impl FnOnce(&mut Scene)) {
        self.doc.change_untracked(f);
    }

    /// Reports a problem to the user.
    pub fn report(&mut self, message: impl Into<String>) {
        self.messages.push(message.into());
    }

    /// Replaces the document (new or opened), forgetting the run and the history.
    /// Everything tied to the old document's particles goes with it (see
    /// [`ViewState::forget_scene`]): the layers, the tracked particle,
    /// the displacements' reference, the recorded series and probes, the selection.
    pub fn replace_document(&mut self, scene: Scene, path: Option<PathBuf>) {
        self.doc.replace(scene, path);
        self.unload();
        self.tools.selection = Selection::None;
        self.tools.cancel();
        self.view.forget_scene();
        if let Ok(mut rec) = self.run.runner.probes().lock() {
            *rec = crate::sim::probes::Recorder::default();
        }
    }

    /// Drops the loaded run: the canvas shows the document again.
    pub fn unload(&mut self) {
        if self.run.loaded {
            self.run.runner.send(Command::Pause);
        }
        self.run.loaded = false;
        self.run.snapshot = None;
        self.run.series = Series::default();
        self.run.last_series_step = None;
        self.view.forget_run();
    }

    /// Applies an edit to the document, undoably. While a run is loaded (and paused), the
    /// run's present state becomes the document first, so the edit applies to what is shown;
    /// the contact history of the discs and walls the edit left alone is kept
    /// ([`history::keep_history`]), that of the others dropped. When that state has not come
    /// from the runner yet, the edit waits for it (a frame or two: see [`SandApp::detach_run`]).
    pub fn edit(&mut self, what: &str, f: impl FnOnce(&mut Scene) + 'static) {
        if !self.detach_run() {
            let what = what.to_string();
            self.when_detached(move |app| app.edit(&what, f));
            return;
        }
        self.doc.edit(what, f);
    }

    /// Changes the document again within the undo step of the last edit (a drag that goes
    /// on): the step's scene before stays the one before the first change.
    pub fn edit_again(&mut self, f: impl FnOnce(&mut Scene) + 'static) {
        if self.run.loaded {
            return self.edit("edit", f);
        }
        if let Err(f) = self.doc.edit_again(f) {
            self.edit("edit", f);
        }
    }

    /// After a drag that changed the document live (a moved disc, wall or control point),
    /// drops the contact history of what it moved (see [`SandApp::edit`]).
    pub fn end_live_edit(&mut self) {
        self.doc.end_live_edit();
    }

    /// If a run is loaded, makes its present state the document, undoably, and drops the run;
    /// true when that is done (or no run was loaded). The state is asked of the runner as soon
    /// as a run is paused and comes back through a channel; the UI never
    /// waits for it: until it is at hand this returns false, and what needs it waits
    /// ([`SandApp::when_detached`]).
    pub fn detach_run(&mut self) -> bool {
        if !self.run.loaded {
            return true;
        }
        let current = self
            .run
            .snapshot
            .as_ref()
            .filter(|s| !s.playing)
            .map(|s| s.steps);
        let Some(mut state) = self
            .run
            .capture
            .at_hand
            .take_if(|sc| sc.state.as_ref().map(|st| st.step) == current)
        else {
            self.run.capture.ask(&self.run.runner, self.playing());
            return false;
        };
        // The forces are evaluated anew on Play (with the history kept): an edit may change
        // any disc's or polygon's.
        for d in &mut state.discs {
            d.force = None;
            d.torque = None;
        }
        for p in &mut state.polygons {
            p.force = None;
            p.torque = None;
        }
        self.doc.take_run_state(state);
        self.run.loaded = false;
        self.run.snapshot = None;
        // What waits for the state is done by the caller ([`SandApp::poll_capture`]).
        self.run.capture.asked = None;
        true
    }

    /// Does `f` once the run's state is the document: now if it is, else when the runner has
    /// sent it (in the order asked).
    pub fn when_detached(&mut self, f: impl FnOnce(&mut SandApp) + 'static) {
        if self.detach_run() {
            f(self);
        } else {
            self.run.capture.waiting.push(Box::new(f));
        }
    }

    /// True when no run is loaded, or the paused run's state has come from the runner: an
    /// edit now applies at once.
    pub fn state_at_hand(&self) -> bool {
        let current = self
            .run
            .snapshot
            .as_ref()
            .filter(|s| !s.playing)
            .map(|s| s.steps);
        !self.run.loaded
            || (current.is_some()
                && self
                    .run
                    .capture
                    .at_hand
                    .as_ref()
                    .and_then(|sc| sc.state.as_ref())
                    .map(|st| st.step)
                    == current)
    }

    /// True while something waits for the run's state.
    pub fn waiting_for_state(&self) -> bool {
        !self.run.capture.waiting.is_empty()
    }

    /// Takes the runner's answer to a state request; asks for the state of a paused run
    /// before it is needed; and does what waited for it once it is at hand.
    fn poll_capture(&mut self) {
        if !self.run.loaded {
            self.run.capture = StateCapture::default();
            return;
        }
        if let Some(rx) = &self.run.capture.asked {
            match rx.try_recv() {
                Ok(scene) => {
                    self.run.capture.asked = None;
                    self.run.capture.at_hand = Some(scene);
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => {}
                Err(std::sync::mpsc::TryRecvError::Disconnected) => self.run.capture.asked = None,
            }
        }
        let paused_at = self
            .run
            .snapshot
            .as_ref()
            .filter(|s| !s.playing)
            .map(|s| s.steps);
        let stale = self
            .run
            .capture
            .at_hand
            .as_ref()
            .map(|sc| sc.state.as_ref().map(|st| st.step))
            != Some(paused_at);
        if paused_at.is_some() && stale && self.run.capture.asked.is_none() {
            self.run.capture.ask(&self.run.runner, false);
        }
        if !self.run.capture.waiting.is_empty() && self.detach_run() {
            for f in std::mem::take(&mut self.run.capture.waiting) {
                f(self);
            }
        }
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        if self.doc.undo() {
            self.unload();
            self.tools.selection = Selection::None;
        }
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        if self.doc.redo() {
            self.unload();
            self.tools.selection = Selection::None;
        }
    }

    /// Loads the document into the runner, if not yet; false (with a message) when it does
    /// not build.
    pub fn ensure_loaded(&mut self) -> bool {
        if self.run.loaded {
            return true;
        }
        // The preview's world when it is of this revision (no second build), else built now.
        let built = self
            .preview
            .as_ref()
            .filter(|p| p.revision == self.doc.revision())
            .and_then(|p| p.world.clone())
            .map_or_else(|| build(self.doc.scene()), Ok);
        match built {
            Ok(world) => {
                self.run
                    .runner
                    .send(Command::SetInterval(self.run.interval));
                self.run.runner.send(Command::Load(
                    Box::new(world),
                    Box::new(self.doc.scene().clone()),
                ));
                self.run.loaded = true;
                self.run.series = Series::default();
                self.run.last_series_step = None;
                self.view.forget_run();
                true
            }
            Err(e) => {
                let why = diagnose::explain(self.doc.scene(), &e);
                self.report(format!("the scene cannot run: {why}"));
                false
            }
        }
    }

    /// Play.
    pub fn play(&mut self) {
        if self.ensure_loaded() {
            self.run.runner.send(Command::Play);
        }
    }

    /// Pause.
    pub fn pause(&mut self) {
        self.run.runner.send(Command::Pause);
    }

    /// Plays until the unbalanced-force ratio is below `x`, then pauses.
    pub fn run_until_ratio(&mut self, x: f64) {
        if self.ensure_loaded() {
            self.run.runner.send(Command::PlayUntilRatio(x));
        }
    }

    /// Runs `n` steps then pauses.
    pub fn step(&mut self, n: u64) {
        if self.ensure_loaded() {
            self.run.runner.send(Command::Step(n));
        }
    }

    /// Back to the edited scene.
    pub fn reset(&mut self) {
        self.unload();
    }

    /// True while the runner plays.
    pub fn playing(&self) -> bool {
        self.run.loaded && self.run.snapshot.as_ref().is_some_and(|s| s.playing)
    }

    /// The snapshot drawn now: the run's, or the document's preview.
    pub fn shown(&mut self) -> Arc<Snapshot> {
        if self.run.loaded
            && let Some(s) = &self.run.snapshot
        {
            return s.clone();
        }
        self.preview().snapshot.clone()
    }

    fn preview(&mut self) -> &Preview {
        let current = |p: &Option<Preview>, r: u64| p.as_ref().is_some_and(|p| p.revision == r);
        if !current(&self.preview, self.doc.revision())
            && let Some(w) = &self.preview_worker
        {
            for p in w.done.try_iter() {
                let shown = self.preview.as_ref().map_or(WAITING, |p| p.revision);
                if shown == WAITING || p.revision > shown {
                    self.preview = Some(p);
                }
            }
        }
        if !current(&self.preview, self.doc.revision()) {
            if self.preview_worker.is_none()
                && particle_estimate(self.doc.scene()) >= PREVIEW_AT_ONCE
            {
                self.preview_worker = PreviewWorker::start(self.repaint.clone());
            }
            match &mut self.preview_worker {
                Some(w) if particle_estimate(self.doc.scene()) >= PREVIEW_AT_ONCE => {
                    if w.asked != Some(self.doc.revision())
                        && w.jobs
                            .send((self.doc.scene().clone(), self.doc.revision()))
                            .is_ok()
                    {
                        w.asked = Some(self.doc.revision());
                    }
                    self.preview.get_or_insert_with(Preview::waiting);
                }
                _ => {
                    self.preview = Some(layout::make_preview(self.doc.scene(), self.doc.revision()))
                }
            }
        }
        self.preview.as_ref().expect("just made")
    }

    /// Wall index of primitive `k` of the preview.
    pub fn prim_wall(&mut self, k: usize) -> Option<usize> {
        self.preview().prim_wall.get(k).copied()
    }

    /// Why the document does not build, if it does not.
    pub fn document_problem(&mut self) -> Option<String> {
        self.preview().problem.clone()
    }

    /// Takes the runner's latest snapshot and records the series.
    fn poll_runner(&mut self) {
        if let Some(why) = self.run.runner.failure() {
            self.report(format!(
                "{why}. The scene is kept; press Play to run it again."
            ));
            let repaint = self.repaint.clone();
            self.run.runner = Runner::start(move || {
                if let Some(ctx) = repaint.lock().ok().and_then(|c| c.clone()) {
                    ctx.request_repaint();
                }
            });
            self.run.loaded = false;
            self.run.snapshot = None;
        }
        if !self.run.loaded {
            return;
        }
        let Some(s) = self.run.runner.latest() else {
            return;
        };
        if self
            .run
            .snapshot
            .as_ref()
            .is_some_and(|old| Arc::ptr_eq(old, &s))
        {
            return;
        }
        if let Some(e) = &s.error
            && self
                .run
                .snapshot
                .as_ref()
                .is_none_or(|old| old.error.is_none())
        {
            self.report(format!("the run stopped: {e}"));
        }
        if self.run.last_series_step != Some(s.steps) {
            self.run.last_series_step = Some(s.steps);
            self.run.series.time.push(s.time);
            self.run.series.kinetic.push(s.kinetic_energy);
            let (speed, height) = self.view.record_track(&s).unwrap_or((f64::NAN, f64::NAN));
            self.run.series.tracked_speed.push(speed);
            self.run.series.tracked_height.push(height);
        }
        if let Some(t) = self.pause_at
            && s.time >= t
            && s.playing
        {
            self.pause_at = None;
            self.pause();
            println!("paused at t = {:.6} s", s.time);
        }
        self.run.snapshot = Some(s);
    }

    /// How many of the frames painted so far built the canvas's meshes anew, and how many
    /// frames were painted (the rest drew the meshes kept from the frame before).
    pub fn canvas_rebuilds(&self) -> (u64, u64) {
        self.view.canvas_rebuilds()
    }

    /// Colours every disc and polygon by the horizontal band of height `layer_band` it is in
    /// now.
    pub fn set_layers(&mut self) {
        let s = self.shown();
        self.view.set_layers(&s);
    }

    /// Takes the present positions as the reference of the displacement overlay.
    pub fn set_reference(&mut self) {
        let s = self.shown();
        self.view.set_reference(&s);
    }

    /// Tracks `what` (or nothing): its path and plots start afresh (the speed and height
    /// recorded so far belong to no tracked particle).
    pub fn track(&mut self, what: Option<Particle>) {
        self.view.track(what);
        for v in [
            &mut self.run.series.tracked_speed,
            &mut self.run.series.tracked_height,
        ] {
            v.iter_mut().for_each(|v| *v = f64::NAN);
        }
    }

    /// Draws the whole window into `ui`: what eframe calls every frame, and what the tests
    /// drive headless.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        {
            let mut r = self.repaint.lock().expect("repaint slot");
            if r.is_none() {
                *r = Some(ui.ctx().clone());
            }
        }
        self.view.tick(Instant::now());
        self.poll_runner();
        self.poll_capture();
        self.poll_saving();
        self.poll_console();
        self.shortcuts(ui);
        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        if !self.messages.is_empty() {
            egui::Panel::top("problems").show(ui, |ui| self.problems(ui));
        }
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("inspector")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.inspector(ui));
            });
        if self.console.open {
            egui::Panel::right("console")
                .resizable(true)
                .default_size(360.0)
                .show(ui, |ui| self.console_panel(ui));
        }
        if self.view.show_plots {
            egui::Panel::bottom("plots")
                .resizable(true)
                .default_size(200.0)
                .show(ui, |ui| self.plots(ui));
        }
        match &mut self.replay {
            Some(r) => egui::CentralPanel::default().show(ui, |ui| r.ui(ui)),
            None => egui::CentralPanel::default().show(ui, |ui| self.canvas(ui)),
        };
        // No repaint asked while playing: the runner asks for one with each snapshot it
        // publishes, so a frame is drawn when there is something new to draw (a window that
        // repainted without stopping would tessellate the same meshes over and over, taking
        // the CPU from the run).
        self.dialogs(ui);
    }

    fn shortcuts(&mut self, ui: &mut egui::Ui) {
        use egui::{Key, Modifiers};
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let (redo, undo, save, space, delete, enter, escape) = ui.input_mut(|i| {
            (
                // Redo first: consume_key ignores an extra Shift, so Cmd+Z would take
                // Cmd+Shift+Z.
                i.consume_key(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z)
                    || i.consume_key(Modifiers::COMMAND, Key::Y),
                i.consume_key(Modifiers::COMMAND, Key::Z),
                i.consume_key(Modifiers::COMMAND, Key::S),
                i.consume_key(Modifiers::NONE, Key::Space),
                i.consume_key(Modifiers::NONE, Key::Delete),
                i.consume_key(Modifiers::NONE, Key::Enter),
                i.consume_key(Modifiers::NONE, Key::Escape),
            )
        });
        if redo {
            self.redo();
        } else if undo {
            self.undo();
        }
        if save {
            self.save(false);
        }
        if space {
            if self.playing() {
                self.pause();
            } else {
                self.play();
            }
        }
        if delete {
            self.delete_selection();
        }
        if enter {
            self.finish_shape();
        }
        if escape {
            self.tools.cancel();
        }
    }
}

impl eframe::App for SandApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

/// Opens the GUI window on `app` (blocks until the window closes).
pub fn run(app: SandApp) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title("sand"),
        ..Default::default()
    };
    eframe::run_native("sand", options, Box::new(|_cc| Ok(Box::new(app))))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate counts every particle the document makes: a document of generated
    /// polygons alone (it read 0 when only discs counted) is built off the UI thread when large.
    #[test]
    fn particle_estimate_counts_polygons() {
        let scene = Scene::from_json(
            r#"{"version": 1, "materials": {"rock": {"density": 2650, "kn": 1e6, "kt": 5e5,
                 "friction": 0.5, "restitution": 0.5}},
               "discs": [{"pos": [0, 0], "radius": 0.01, "material": "rock"}],
               "generators": [{"kind": "dense", "n": 10, "m": 10, "origin": [0, 0.1],
                               "radius": [0.004, 0.005], "material": "rock"}],
               "polygons": [{"vertices": [[0, 0.5], [0.01, 0.5], [0, 0.51]],
                             "material": "rock"}],
               "polygon_generators": [{"kind": "dense", "n": 60, "m": 50,
                                       "origin": [1, 0], "size": [0.004, 0.005],
                                       "sides": [4, 6], "material": "rock"}],
               "voronoi_fills": [{"rect": [[2, 0], [3, 1]], "cells": 2500, "gap": 0.001,
                                  "material": "rock"}]}"#,
        )
        .unwrap();
        assert_eq!(particle_estimate(&scene), 1 + 100 + 1 + 3000 + 2500);
        assert!(particle_estimate(&scene) >= PREVIEW_AT_ONCE);
    }
}
