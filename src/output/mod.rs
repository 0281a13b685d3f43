//! Files and formats, knowing nothing of the domain: where a command's results go (one
//! folder, swapped into place whole), CSV and JSON, HTML pages and SVG charts, checkpoints,
//! digests, progress bars and the console summary.

pub mod checkpoint;
pub mod console;
pub mod digest;
pub mod folder;
pub mod format;
pub mod html;
pub mod progress;
pub mod svg;
