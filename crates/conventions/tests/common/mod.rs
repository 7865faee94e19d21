//! What both rule tests need: where the workspace is.

use std::path::{Path, PathBuf};

/// The workspace root: two folders above this crate's manifest.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}
