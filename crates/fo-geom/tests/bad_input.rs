//! Every refusal of a part file: one clear line naming the file, the field and the problem.

use std::path::PathBuf;

use fo_geom::{Part, PartErrorKind};

const GOOD_HEAD: &str = "name = \"p\"\nmass_kg = 0.2\nfriction = 0.37\n";
const SQUARE: &str = "outline = [[0, 0], [20, 0], [20, 20], [0, 20]]\n";

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fo-geom-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

/// Loads `text` as file `name` and returns the one-line message, checking it names the file.
fn refusal(name: &str, text: &str) -> (String, PartErrorKind) {
    let path = write(name, text);
    let err = Part::from_path(&path).expect_err("must be refused");
    let msg = err.to_string();
    assert!(
        msg.starts_with(&path.display().to_string()),
        "names the file: {msg}"
    );
    assert!(!msg.contains('\n'), "one line: {msg}");
    (msg, err.kind().clone())
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} should mention {p:?}");
    }
}

#[test]
fn unreadable_file() {
    let err = Part::from_path("/nonexistent/part.toml").expect_err("refused");
    assert!(matches!(err.kind(), PartErrorKind::Unreadable(_)));
    assert_mentions(&err.to_string(), &["/nonexistent/part.toml", "cannot read"]);
}

#[test]
fn unparseable_toml_names_the_line() {
    let (msg, kind) = refusal("syntax.toml", "name = \"p\"\nmass_kg = = 2\n");
    assert!(
        matches!(kind, PartErrorKind::Parse { line: Some(2), .. }),
        "{kind:?}"
    );
    assert_mentions(&msg, &["syntax.toml:2"]);
}

#[test]
fn unparseable_json_names_the_line() {
    let (msg, kind) = refusal("syntax.json", "{\n \"name\": \"p\",\n \"mass_kg\": ,\n}");
    assert!(
        matches!(kind, PartErrorKind::Parse { line: Some(3), .. }),
        "{kind:?}"
    );
    assert_mentions(&msg, &["syntax.json:3"]);
}

#[test]
fn missing_field() {
    let (msg, _) = refusal(
        "missing.toml",
        &format!("name = \"p\"\nfriction = 0.3\n{SQUARE}"),
    );
    assert_mentions(&msg, &["missing field", "mass_kg"]);
}

#[test]
fn unknown_field() {
    let (msg, _) = refusal(
        "unknown.toml",
        &format!("{GOOD_HEAD}{SQUARE}colour = \"red\"\n"),
    );
    assert_mentions(&msg, &["unknown field", "colour"]);
}

#[test]
fn unknown_units() {
    let (msg, kind) = refusal(
        "units.toml",
        &format!("{GOOD_HEAD}units = \"inch\"\n{SQUARE}"),
    );
    assert!(matches!(kind, PartErrorKind::UnknownUnits(_)));
    assert_mentions(&msg, &["field \"units\"", "inch"]);
}

#[test]
fn unknown_extension() {
    let (msg, kind) = refusal("part.yaml", &format!("{GOOD_HEAD}{SQUARE}"));
    assert!(matches!(kind, PartErrorKind::UnknownFormat(_)));
    assert_mentions(&msg, &["yaml", ".toml or .json"]);
}

#[test]
fn fewer_than_three_vertices() {
    let (msg, kind) = refusal(
        "two.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, 0]]\n"),
    );
    assert_eq!(kind, PartErrorKind::TooFewVertices(2));
    assert_mentions(&msg, &["field \"outline\"", "at least 3"]);
}

#[test]
fn non_finite_coordinate() {
    let (msg, kind) = refusal(
        "nan.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, nan], [0, 10]]\n"),
    );
    assert_eq!(kind, PartErrorKind::NonFinite);
    assert_mentions(&msg, &["outline[1]", "not a finite"]);
}

#[test]
fn absurd_coordinate() {
    let (msg, kind) = refusal(
        "huge.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [1e6, 0], [0, 10]]\n"),
    );
    assert!(matches!(kind, PartErrorKind::Absurd(_)));
    assert_mentions(&msg, &["outline[1]", "10 m"]);
}

#[test]
fn absurdly_small_part() {
    let (msg, kind) = refusal(
        "tiny.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [0.00001, 0], [0, 0.00001]]\n"),
    );
    assert!(matches!(kind, PartErrorKind::Absurd(_)));
    assert_mentions(&msg, &["field \"outline\"", "across"]);
}

#[test]
fn zero_area() {
    let (msg, kind) = refusal(
        "flat.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, 0], [20, 0]]\n"),
    );
    assert_eq!(kind, PartErrorKind::ZeroArea);
    assert_mentions(&msg, &["zero area"]);
}

#[test]
fn self_intersecting_outline() {
    let (msg, kind) = refusal(
        "bowtie.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, 10], [10, 0], [0, 10]]\n"),
    );
    assert!(matches!(kind, PartErrorKind::SelfIntersecting { .. }));
    assert_mentions(&msg, &["intersect", "simple polygon"]);
}

#[test]
fn repeated_consecutive_vertex() {
    let (msg, kind) = refusal(
        "repeat.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, 0], [10, 0], [0, 10]]\n"),
    );
    assert_eq!(kind, PartErrorKind::RepeatedVertex { index: 2, next: 1 });
    assert_mentions(&msg, &["outline[2]", "repeats"]);
}

#[test]
fn closing_vertex_repeated() {
    let (msg, kind) = refusal(
        "closed.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [10, 0], [0, 10], [0, 0]]\n"),
    );
    assert!(matches!(kind, PartErrorKind::RepeatedVertex { .. }));
    assert_mentions(&msg, &["repeating the first vertex"]);
}

#[test]
fn centre_of_mass_outside_the_hull() {
    let (msg, kind) = refusal(
        "com.toml",
        &format!("{GOOD_HEAD}{SQUARE}center_of_mass = [25, 5]\n"),
    );
    assert_eq!(kind, PartErrorKind::CenterOfMassOutsideHull);
    assert_mentions(&msg, &["field \"center_of_mass\"", "outside"]);
}

#[test]
fn centre_of_mass_on_the_hull_boundary() {
    let (_, kind) = refusal(
        "com-edge.toml",
        &format!("{GOOD_HEAD}{SQUARE}center_of_mass = [20, 5]\n"),
    );
    assert_eq!(kind, PartErrorKind::CenterOfMassOutsideHull);
}

#[test]
fn non_positive_mass() {
    for mass in ["0", "-1.5"] {
        let text = format!("name = \"p\"\nmass_kg = {mass}\nfriction = 0.3\n{SQUARE}");
        let (msg, kind) = refusal("mass.toml", &text);
        assert!(matches!(kind, PartErrorKind::NonPositiveMass(_)));
        assert_mentions(&msg, &["field \"mass_kg\"", "positive"]);
    }
}

#[test]
fn friction_outside_range() {
    // 1e-300 would make every force of the model print as 0 and overflow a sensor's counts.
    for (mu, shown) in [
        ("0", "0 is"),
        ("2.5", "2.5 is"),
        ("-0.1", "-0.1 is"),
        ("inf", "inf is"),
        ("1e-300", "1e-300 is"),
        ("0.009", "0.009 is"),
    ] {
        let text = format!("name = \"p\"\nmass_kg = 0.2\nfriction = {mu}\n{SQUARE}");
        let (msg, kind) = refusal("mu.toml", &text);
        assert!(matches!(kind, PartErrorKind::FrictionOutOfRange(_)), "{mu}");
        assert_mentions(&msg, &["field \"friction\"", shown, "[0.01, 2]"]);
    }
    // The ends themselves are allowed.
    for mu in ["2.0", "0.01"] {
        let ok = write(
            "mu-ok.toml",
            &format!("name = \"p\"\nmass_kg = 0.2\nfriction = {mu}\n{SQUARE}"),
        );
        assert!(Part::from_path(ok).is_ok(), "{mu}");
    }
}

#[test]
fn a_sliver_blames_the_outline_not_a_centre_of_mass_it_was_not_given() {
    let (msg, _) = refusal(
        "sliver.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [100, 0], [100, 0.000001], [0, 0.000001]]\n"),
    );
    assert_mentions(&msg, &["field \"outline\"", "1e-6 mm thin", "0.1 mm"]);
}

#[test]
fn names_are_one_line_of_text() {
    for (name, want) in [
        ("a\\nb", "control character '\\n'"),
        ("tab\\there", "control character '\\t'"),
        // A right-to-left override would print what follows it backwards.
        ("safe\\u202Eevil", "control character '\\u{202e}'"),
    ] {
        let text = format!("name = \"{name}\"\nmass_kg = 0.2\nfriction = 0.3\n{SQUARE}");
        let (msg, kind) = refusal("name.toml", &text);
        assert!(
            matches!(kind, PartErrorKind::ControlCharacterInName { .. }),
            "{kind:?}"
        );
        assert_mentions(&msg, &["field \"name\"", want]);
        assert!(!msg.contains('\n') && !msg.contains('\t'), "{msg:?}");
    }
    let long = "x".repeat(201);
    let (msg, kind) = refusal(
        "long.toml",
        &format!("name = \"{long}\"\nmass_kg = 0.2\nfriction = 0.3\n{SQUARE}"),
    );
    assert_eq!(
        kind,
        PartErrorKind::NameTooLong {
            chars: 201,
            max: 200
        }
    );
    assert_mentions(&msg, &["201 characters"]);
    // A `|` is text: the outputs escape it.
    let ok = write(
        "pipe.toml",
        &format!("name = \"a|b\"\nmass_kg = 0.2\nfriction = 0.3\n{SQUARE}"),
    );
    assert_eq!(
        Part::from_path(ok).map(|p| p.name().to_owned()),
        Ok("a|b".to_owned())
    );
}

#[test]
fn a_file_past_the_cap_is_refused_without_being_read_whole() {
    let big = format!(
        "{GOOD_HEAD}{SQUARE}# {}\n",
        "x".repeat(fo_geom::part::MAX_PART_FILE_BYTES as usize)
    );
    let (msg, kind) = refusal("big.toml", &big);
    assert!(matches!(kind, PartErrorKind::TooLarge { .. }), "{kind:?}");
    assert_mentions(&msg, &["larger than 8 MiB"]);
    // A file that never ends.
    let err = Part::from_path("/dev/zero").expect_err("refused");
    assert!(
        matches!(err.kind(), PartErrorKind::TooLarge { .. }),
        "{err}"
    );
    // Bytes that are not text.
    let (msg, _) = refusal("binary.toml", "name = \"\u{0}\"");
    assert!(!msg.is_empty());
    let path = write("latin1.toml", "");
    std::fs::write(&path, b"name = \"\xe9\"\n").expect("write");
    let err = Part::from_path(&path).expect_err("refused");
    assert_mentions(&err.to_string(), &["not UTF-8"]);
}

#[test]
fn more_than_64_stable_states() {
    let pts: Vec<String> = (0..70)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 70.0;
            format!("[{}, {}]", 30.0 * a.cos(), 30.0 * a.sin())
        })
        .collect();
    let (msg, kind) = refusal(
        "many.toml",
        &format!("{GOOD_HEAD}outline = [{}]\n", pts.join(", ")),
    );
    assert_eq!(kind, PartErrorKind::TooManyStableStates(70));
    assert_mentions(&msg, &["70 stable states", "at most 64"]);
}

#[test]
fn empty_name() {
    let (msg, kind) = refusal(
        "noname.toml",
        &format!("name = \"\"\nmass_kg = 0.2\nfriction = 0.3\n{SQUARE}"),
    );
    assert_eq!(kind, PartErrorKind::EmptyName);
    assert_mentions(&msg, &["field \"name\""]);
}

#[test]
fn either_orientation_is_accepted() {
    let ccw = write("ccw.toml", &format!("{GOOD_HEAD}{SQUARE}"));
    let cw = write(
        "cw.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0], [0, 20], [20, 20], [20, 0]]\n"),
    );
    let (a, b) = (Part::from_path(ccw).unwrap(), Part::from_path(cw).unwrap());
    assert_eq!(a.hull().len(), 4);
    assert!((a.area_m2() - b.area_m2()).abs() < 1e-15);
    assert!((a.area_m2() - 400e-6).abs() < 1e-15, "mm by default");
}

#[test]
fn a_point_with_three_numbers() {
    let (msg, kind) = refusal(
        "xyz.toml",
        &format!("{GOOD_HEAD}outline = [[0, 0, 9], [10, 0], [0, 10]]\n"),
    );
    assert_eq!(kind, PartErrorKind::NotAPoint(3));
    assert_mentions(&msg, &["outline[0]", "[x, y]"]);
    let json = "{\"name\":\"p\",\"mass_kg\":1,\"friction\":0.3,\"outline\":[[0,0],[10,0],[0,10]],\"center_of_mass\":[1,1,1]}";
    let (msg, kind) = refusal("xyz.json", json);
    assert_eq!(kind, PartErrorKind::NotAPoint(3));
    assert_mentions(&msg, &["center_of_mass"]);
}

#[test]
fn absurd_mass() {
    for mass in ["1e308", "1e-300", "20000"] {
        let text = format!("name = \"p\"\nmass_kg = {mass}\nfriction = 0.3\n{SQUARE}");
        let (msg, kind) = refusal("heavy.toml", &text);
        assert!(matches!(kind, PartErrorKind::Absurd(_)), "{mass}: {kind:?}");
        assert_mentions(&msg, &["field \"mass_kg\"", "kg"]);
    }
}

/// The file's kind is its extension in any case: `.TOML` and `.Json` load as `.toml` and `.json`.
#[test]
fn extensions_are_read_in_any_case() {
    let toml = format!("name = \"sq\"\nmass_kg = 0.2\nfriction = 0.3\n{SQUARE}");
    let upper = write("square.TOML", &toml);
    assert_eq!(Part::from_path(&upper).expect("loads").name(), "sq");
    let (msg, _) = refusal("square.tml", &toml);
    assert_mentions(&msg, &["tml"]);
}
