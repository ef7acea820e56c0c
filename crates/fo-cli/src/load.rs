//! Loading inputs named on the command line, with errors that name the file; refusing an
//! output that would overwrite an input or another output.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use fo_geom::Part;

/// Largest text input read whole (plans, readings, uncertainty models, reports): 64 MiB.
pub const MAX_TEXT_BYTES: u64 = 64 << 20;

/// The bytes of an input read whole, at most [`MAX_TEXT_BYTES`] of them (a file that never
/// ends, `/dev/zero` say, is refused rather than read until memory runs out). `name` is how
/// the user named it, for the error.
pub fn bytes(path: &Path, name: &str) -> Result<Vec<u8>> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    let mut out = Vec::new();
    file.take(MAX_TEXT_BYTES + 1)
        .read_to_end(&mut out)
        .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    if out.len() as u64 > MAX_TEXT_BYTES {
        bail!(
            "{name}: more than {} MiB: not a file fo reads whole",
            MAX_TEXT_BYTES >> 20
        );
    }
    Ok(out)
}

/// [`bytes`] as UTF-8 text.
pub fn text(path: &Path, name: &str) -> Result<String> {
    String::from_utf8(bytes(path, name)?).map_err(|_| anyhow::anyhow!("{name}: not UTF-8 text"))
}

/// Parses the TOML `text` of the file the user named `name`; an error is one line with the line
/// number of the value at fault.
pub fn toml<T: serde::de::DeserializeOwned>(text: &str, name: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let line = e.span().map_or_else(String::new, |s| {
            let before = text.get(..s.start).unwrap_or(text);
            format!("line {}: ", before.matches('\n').count() + 1)
        });
        anyhow::anyhow!("{name}: {line}{}", e.message().trim().replace('\n', " "))
    })
}

/// Removes the output `path` left half-written by a failed write, so that no partial log is
/// mistaken for a whole one; a pipe or a device named as the output is left alone.
pub fn discard_partial(path: &Path) {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file()) {
        // ok: the write error is what the user hears about; a file that cannot be removed
        // either is not worth a second message.
        let _ = std::fs::remove_file(path);
    }
}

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

/// Whether `a` and `b` name one file: the same resolved path, or (where both exist) the same
/// file under two names, as hard links are.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if resolved(a) == resolved(b) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses outputs that are one file with an input or with each other, and an output named
/// `-`: `outputs` are the flags as written with their paths, `inputs` likewise.
pub fn distinct_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (k, (flag, out)) in outputs.iter().enumerate() {
        // `-` reads as standard output in most tools; here it would be a file named `-`.
        if out.as_os_str() == "-" {
            bail!(
                "{flag} -: this names a file, not standard output (the report goes there); give a file name"
            );
        }
        for (what, input) in inputs {
            if same_file(input, out) {
                bail!(
                    "{flag} {}: that is the {what} file; refusing to overwrite it",
                    out.display()
                );
            }
        }
        for (other, earlier) in &outputs[..k] {
            if same_file(earlier, out) {
                bail!(
                    "{flag} {}: {other} writes that file too; give them different files",
                    out.display()
                );
            }
        }
    }
    Ok(())
}

/// Loads the part files of a plan for several parts (one file: just [`part`]), refusing with
/// one line naming the files: a file given twice, two files whose parts have one name, and more
/// than 64 stable states over all parts (each file's count given).
pub fn parts(paths: &[PathBuf]) -> Result<Vec<Part>> {
    for (j, b) in paths.iter().enumerate() {
        if let Some(a) = paths[..j].iter().find(|a| same_file(a, b)) {
            if a == b {
                bail!("{}: given twice", b.display());
            }
            bail!("{} and {}: one file given twice", a.display(), b.display());
        }
    }
    let parts = paths.iter().map(|p| part(p)).collect::<Result<Vec<_>>>()?;
    for (j, b) in parts.iter().enumerate() {
        if let Some(i) = parts[..j].iter().position(|a| a.name() == b.name()) {
            bail!(
                "{} and {}: both parts are named \"{}\"; a plan for several parts names the part that arrived, so give them different names",
                paths[i].display(),
                paths[j].display(),
                b.name()
            );
        }
    }
    Ok(parts)
}

/// Refuses several parts with more than 64 stable states in all (`counts` each part's, in the
/// order of `paths`), naming each file's count.
pub fn at_most_64_states(paths: &[PathBuf], counts: &[usize]) -> Result<()> {
    let total: usize = counts.iter().sum();
    if paths.len() > 1 && total > 64 {
        let each: Vec<String> = paths
            .iter()
            .zip(counts)
            .map(|(p, n)| format!("{} {n}", p.display()))
            .collect();
        bail!(
            "{total} stable states over all parts, more than 64 ({})",
            each.join(", ")
        );
    }
    Ok(())
}
