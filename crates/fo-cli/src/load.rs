//! Loading inputs named on the command line, with errors that name the file.

use std::path::Path;

use anyhow::Result;
use fo_geom::Part;

/// Loads and validates a part file (TOML, or JSON by extension).
pub fn part(path: &Path) -> Result<Part> {
    Ok(Part::from_path(path)?)
}
