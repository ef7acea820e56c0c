//! The part loader fed random bytes and random mutations of valid part files: it always
//! answers, `Ok` or a typed error, and fast (the loader is what a careless or hostile file
//! reaches first).

use std::time::{Duration, Instant};

use fo_geom::{Part, PartError};
use proptest::prelude::*;

/// Valid part files to mutate: shipped parts in both formats, and a fine outline.
fn seeds() -> Vec<(&'static str, String)> {
    let fine: Vec<String> = (0..600)
        .map(|k| {
            let x = 60.0 - 0.1 * f64::from(k);
            format!("[{x}, {}]", if k % 2 == 0 { 20 } else { 19 })
        })
        .collect();
    vec![
        (
            "toml",
            include_str!("../../../parts/l-bracket.toml").to_owned(),
        ),
        (
            "toml",
            include_str!("../../../parts/hammer.toml").to_owned(),
        ),
        (
            "json",
            include_str!("../../../parts/bracket-offset.json").to_owned(),
        ),
        (
            "toml",
            format!(
                "name = \"fine\"\nmass_kg = 0.2\nfriction = 0.4\noutline = [[0, 0], [60, 0], {}]\n",
                fine.join(", ")
            ),
        ),
    ]
}

fn load(format: &str, text: &str) -> Result<Part, PartError> {
    match format {
        "json" => Part::from_json_str(text, "fuzz.json"),
        _ => Part::from_toml_str(text, "fuzz.toml"),
    }
}

/// One edit of a file's bytes.
#[derive(Debug, Clone)]
enum Edit {
    /// Overwrite the byte at this fraction of the file.
    Set(f64, u8),
    /// Delete this many bytes from this fraction on.
    Delete(f64, usize),
    /// Insert these bytes at this fraction.
    Insert(f64, Vec<u8>),
    /// Repeat the bytes from this fraction on, this many at a time, so many times.
    Repeat(f64, usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), any::<u8>()).prop_map(|(a, b)| Edit::Set(a, b)),
        (at.clone(), 1..40usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (
            at.clone(),
            prop::collection::vec(
                prop::sample::select(b"0123456789.-+e,[]{}\"=\n# nanif".to_vec()),
                1..12
            )
        )
            .prop_map(|(a, b)| Edit::Insert(a, b)),
        (at, 1..30usize, 1..20usize).prop_map(|(a, n, k)| Edit::Repeat(a, n, k)),
    ]
}

fn apply(bytes: &mut Vec<u8>, edit: &Edit) {
    let at = |f: f64, len: usize| ((f * len as f64) as usize).min(len);
    match edit {
        Edit::Set(f, b) => {
            if !bytes.is_empty() {
                let i = at(*f, bytes.len() - 1);
                bytes[i] = *b;
            }
        }
        Edit::Delete(f, n) => {
            let i = at(*f, bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Edit::Insert(f, b) => {
            let i = at(*f, bytes.len());
            bytes.splice(i..i, b.iter().copied());
        }
        Edit::Repeat(f, n, k) => {
            let i = at(*f, bytes.len());
            let end = (i + n).min(bytes.len());
            let chunk = bytes[i..end].to_vec();
            for _ in 0..*k {
                bytes.splice(end..end, chunk.iter().copied());
            }
        }
    }
}

/// Loads `bytes` and checks the answer came fast; an error is one line.
fn check(format: &str, bytes: &[u8]) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    let started = Instant::now();
    let answer = load(format, &text);
    let took = started.elapsed();
    prop_assert!(
        took < Duration::from_millis(100),
        "{took:?} for {} bytes",
        bytes.len()
    );
    if let Err(e) = answer {
        let line = e.to_string();
        prop_assert!(
            !line.contains('\n') && line.starts_with("fuzz."),
            "{line:?}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(fo_testkit::proptest_config(256, 0xf022_0001))]

    #[test]
    fn random_bytes_get_an_answer(bytes in prop::collection::vec(any::<u8>(), 0..2000), json: bool) {
        check(if json { "json" } else { "toml" }, &bytes)?;
    }

    #[test]
    fn mutated_part_files_get_an_answer(
        seed in 0..4usize,
        edits in prop::collection::vec(edit(), 1..8),
    ) {
        let (format, text) = seeds().swap_remove(seed);
        let mut bytes = text.into_bytes();
        for e in &edits {
            apply(&mut bytes, e);
        }
        check(format, &bytes)?;
    }
}

#[test]
fn the_seeds_themselves_load() {
    for (format, text) in seeds() {
        assert!(load(format, &text).is_ok(), "{text:.80}");
    }
}
