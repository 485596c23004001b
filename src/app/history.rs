//! Undo and redo: each edit keeps the whole scene as it was before. Scenes are plain data, so
//! this is simple and exact; a hundred levels of a 20,000-disc scene cost a few hundred MB at
//! most, and the oldest are dropped past [`DEPTH`].

use crate::scene::Scene;

/// Levels of undo kept.
pub const DEPTH: usize = 100;

/// The undo and redo stacks.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<(String, Scene)>,
    redo: Vec<(String, Scene)>,
}

impl History {
    /// Records `before`, the scene as it was before the edit named `what`.
    pub fn record(&mut self, what: &str, before: Scene) {
        self.undo.push((what.to_string(), before));
        if self.undo.len() > DEPTH {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Undoes the last edit of `current`: returns the scene to go back to.
    pub fn undo(&mut self, current: &Scene) -> Option<Scene> {
        let (what, before) = self.undo.pop()?;
        self.redo.push((what, current.clone()));
        Some(before)
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self, current: &Scene) -> Option<Scene> {
        let (what, after) = self.redo.pop()?;
        self.undo.push((what, current.clone()));
        Some(after)
    }

    /// Name of the edit that undo would revert.
    pub fn next_undo(&self) -> Option<&str> {
        self.undo.last().map(|(w, _)| w.as_str())
    }

    /// Name of the edit that redo would apply.
    pub fn next_redo(&self) -> Option<&str> {
        self.redo.last().map(|(w, _)| w.as_str())
    }

    /// Forgets everything (a new document).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
    }
}
