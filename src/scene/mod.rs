//! The scene: the user's document.
