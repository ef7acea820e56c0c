//! Loading inputs named on the command line, with errors that name the file; refusing an
//! output that would overwrite an input or another output.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use fo_geom::Part;

/// Loads and validates a part file (TOML, or JSON by extension).
pub fn part(path: &Path) -> Result<Part> {
    Ok(Part::from_path(path)?)
}

/// The path `path` names once written: canonical where it exists, else its canonical folder
/// with its file name (so that `./a.json` and `a.json` are one file).
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (parent.canonicalize(), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => path.to_owned(),
    }
}

/// Refuses outputs that are one file with an input or with each other: `outputs` are the
/// flags as written with their paths, `inputs` likewise.
pub fn distinct_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (k, (flag, out)) in outputs.iter().enumerate() {
        let target = resolved(out);
        for (what, input) in inputs {
            if resolved(input) == target {
                bail!(
                    "{flag} {}: that is the {what} file; refusing to overwrite it",
                    out.display()
                );
            }
        }
        for (other, earlier) in &outputs[..k] {
            if resolved(earlier) == target {
                bail!(
                    "{flag} {}: {other} writes that file too; give them different files",
                    out.display()
                );
            }
        }
    }
    Ok(())
}
