//! Tests of the Python reader.

use super::lexer::{Spelling, classify};
use super::*;

const BEZIER_2X: &str = "# Choregraphe bezier export in Python.\n\
    names = list()\ntimes = list()\nkeys = list()\n\n\
    names.append(\"HeadPitch\")\ntimes.append([1.52, 2.36])\n\
    keys.append([[-0.17185, [3, -0.52, 0], [3, 0.28, 0]], [-0.150374, [3, -0.28, 0], [3, 0, 0]]])\n\n\
    names.append(\"LHand\")\ntimes.append([0.92, 1.52])\n\
    keys.append([[0.25, [3, -0.32, 0], [3, 0.2, 0]], [0.3, [3, -0.2, 0], [3, 0, 0]]])\n";

fn read_ok(text: &str) -> ReadMotion {
    match read(text, "x.py") {
        Ok(m) => m,
        Err(e) => panic!("unexpected error: {e}\n--- input ---\n{text}"),
    }
}

fn read_err(text: &str) -> String {
    match read(text, "x.py") {
        Ok(m) => panic!("expected an error, got {m:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn reads_a_2x_bezier_export() {
    let m = read_ok(BEZIER_2X);
    assert_eq!(m.format, InputFormat::PythonBezier);
    assert_eq!(m.generation.as_deref(), Some("Choregraphe 2.x (%g)"));
    assert_eq!(m.items.len(), 1);
    let t = &m.items[0].timeline;
    assert_eq!((t.fps, t.start_frame), (25, 1), "dt -0.52 for t 1.52 means start frame 1");
    assert_eq!(t.curves.len(), 2);
    let head = &t.curves[0];
    assert_eq!(head.joint, "HeadPitch");
    assert_eq!(head.unit, CurveUnit::Radian);
    assert_eq!(head.keys[1].time_s, 2.36);
    assert_eq!(head.keys[1].value, -0.150374);
    assert_eq!(head.keys[0].left, Handle { interpolation: Interpolation::BezierAuto, dt_s: -0.52, dv: 0.0 });
    assert_eq!(head.keys[0].right.dt_s, 0.28);
    assert_eq!(t.curves[1].unit, CurveUnit::Ratio);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn reads_the_1x_spaced_style_with_its_footer() {
    let text = "# Choregraphe bezier export in Python.\r\nfrom naoqi import ALProxy\r\nnames = list()\r\n\
        times = list()\r\nkeys = list()\r\n\r\nnames.append(\"HeadYaw\")\r\ntimes.append([ 2.00000])\r\n\
        keys.append([ [ -0.00464, [ 2, -0.66667, 0.00000], [ 2, 0.00000, 0.00000]]])\r\n\r\n\
        try:\r\n  # motion = ALProxy(\"ALMotion\", IP, 9559)\r\n  motion = ALProxy(\"ALMotion\")\r\n\
          motion.angleInterpolationBezier(names, times, keys);\r\nexcept BaseException, err:\r\n  print err\r\n";
    let m = read_ok(text);
    assert_eq!(m.generation.as_deref(), Some("Choregraphe 1.x (%.5f, spaced)"));
    let k = m.items[0].timeline.curves[0].keys[0];
    assert_eq!(k.left.interpolation, Interpolation::Bezier);
    assert_eq!(k.left.dt_s, -0.66667);
    assert_eq!(k.value, -0.00464);
    assert_eq!(m.items[0].timeline.start_frame, 0);
}

#[test]
fn reads_exports_inside_a_function_with_bare_cr_and_semicolons() {
    let text = "\r\rdef standUp():\r    # Choregraphe bezier export in Python.\r    names = list(); times = list(); keys = list()\r\
        \r    names.append(\"HeadYaw\");\r    times.append([1.00000, 2.00000]);\r\
            keys.append([[-0.00000, [3, -0.33333, -0.00000], [3, 0.33333, 0.00000]], [0.5, [3, -0.33333, 0], [3, 0, 0]]]);\r\
        \r    return names, times, keys\r";
    let m = read_ok(text);
    assert_eq!(m.items[0].name.as_deref(), Some("standUp"));
    let keys = &m.items[0].timeline.curves[0].keys;
    assert_eq!(keys.len(), 2);
    assert_eq!(keys[0].value, 0.0);
    assert_eq!(m.generation.as_deref(), Some("unknown (mixed number styles)"), "0.5 is not %.5f");
}

#[test]
fn reads_a_simplified_export_and_rebuilds_its_handles() {
    let text = "# Choregraphe simplified export in Python.\nnames = []\ntimes = []\nkeys = []\n\n\
        names.append('HeadYaw')\ntimes.append([1, 2, 3])\nkeys.append([0.0, 1.0, 0.5])\n";
    let m = read_ok(text);
    assert_eq!(m.format, InputFormat::PythonSimplified);
    let c = &m.items[0].timeline.curves[0];
    let mut want = c.clone();
    want.rebuild_auto_handles(25, 0, true);
    assert_eq!(c, &want);
    assert!((c.keys[0].left.dt_s + 1.0 / 3.0).abs() < 1e-12, "virtual frame 0");
    assert!(m.warnings.iter().any(|w| w.contains("rebuilt with Choregraphe's automatic tangents")));
}

#[test]
fn several_exports_in_one_file_are_separate_items() {
    let one = "names = list()\ntimes = list()\nkeys = list()\nnames.append(\"HeadYaw\")\ntimes.append([1])\n\
        keys.append([[0.1, [3, -0.333333, 0], [3, 0, 0]]])\n";
    let text = format!("{one}\nprint('between')\n{}", one.replace("HeadYaw", "HeadPitch"));
    let m = read_ok(&text);
    assert_eq!(m.items.len(), 2);
    assert_eq!(m.items[0].timeline.curves[0].joint, "HeadYaw");
    assert_eq!(m.items[1].timeline.curves[0].joint, "HeadPitch");
}

#[test]
fn other_statements_are_ignored_and_never_interpreted() {
    let text = "import os\nos.system('rm -rf /')  # names.append(\"X\")\n\
        s = \"\"\"\nnames.append(\"Fake\")\n\"\"\"\n\
        call(\n    names.append(\"AlsoFake\"))\n\
        names, times, keys = other()\nprint(names)\n\
        names = list()\ntimes = list()\nkeys = list()\n\
        names.append(\"HeadYaw\")\ntimes.append([\n  1.0,  # first\n  2.0,\n])\nkeys.append([0.1, 0.2,])\n\
        motion.angleInterpolation(names,\n    keys, times, True)\n";
    let m = read_ok(text);
    let curves = &m.items[0].timeline.curves;
    assert_eq!(curves.len(), 1);
    assert_eq!(curves[0].joint, "HeadYaw");
    assert_eq!(curves[0].keys.len(), 2);
    assert!(m.warnings.iter().any(|w| w.contains("no Choregraphe header")), "{:?}", m.warnings);
}

/// `x.py:LINE:COL` where COL is where `needle` last occurs in that line.
fn at(text: &str, line: usize, needle: &str) -> String {
    let l = text.lines().nth(line - 1).expect("line exists");
    let col = l.rfind(needle).expect("needle in line") + 1;
    format!("x.py:{line}:{col}")
}

#[test]
fn errors_name_line_column_and_what_was_expected() {
    let base = "names = list()\ntimes = list()\nkeys = list()\nnames.append(\"HeadYaw\")\ntimes.append([1, 2])\n";
    // (input, line, where in the line, message)
    let cases: Vec<(String, usize, &str, &str)> = vec![
        (format!("{base}keys.append([0.1, 0.2)\n"), 6, ")", "expected `,` or `]` in a key list, found `)`"),
        (
            format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], [0.2, [4, -0.3, 0], [3, 0, 0]]])\n"),
            6,
            "4, -0.3",
            "expected an interpolation type 0, 1, 2 or 3, found `4`",
        ),
        (
            format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], [0.2, [3.0, -0.3, 0], [3, 0, 0]]])\n"),
            6,
            "3.0",
            "expected an interpolation type 0, 1, 2 or 3, found `3.0`",
        ),
        (
            format!("{base}keys.append([[0.1, [3, -0.3, 0], [3, 0.3, 0]], 0.2])\n"),
            6,
            "0.2",
            "expected a key `[value, [type, dt, dv], [type, dt, dv]]` like the list's first key, found `0.2`",
        ),
        (
            format!("{base}keys.append([[0.1, [3, -0.3, 0]], [0.2, [3, -0.3, 0], [3, 0, 0]]])\n"),
            6,
            "], [0.2",
            "expected `,` after the left handle, found `]`",
        ),
        (
            format!("{base}keys.append([0.1, [0.2, [3, 0, 0], [3, 0, 0]]])\n"),
            6,
            "[0.2",
            "expected a number like the list's first key, found `[`",
        ),
        (format!("{base}keys.append([0.1, 0.2]) x\n"), 6, "x", "expected `;` or the end of the line, found `x`"),
        (format!("{base}keys.extend([0.1, 0.2])\n"), 6, "extend", "expected `append` after `keys.`, found `extend`"),
        (format!("{base}keys = [0.1]\n"), 6, "0.1", "expected `]`: stsc reads only empty lists, `[]`, found `0.1`"),
        (format!("{base}keys = dict()\n"), 6, "dict", "expected `list()` or `[]` after `keys =`, found `dict`"),
        (format!("{base}keys[0] = 1\n"), 6, "[0]", "expected `.append(...)` or `= list()` after `keys`, found `[`"),
        (format!("{base}keys += [1]\n"), 6, "+=", "expected `.append(...)` or `= list()` after `keys`, found `+`"),
        (format!("{base}keys.append([0.1, 1.2.3])\n"), 6, "1.2.3", "malformed number `1.2.3`; expected a key value"),
        (format!("{base}keys.append([0.1, 1e999])\n"), 6, "1e999", "the number `1e999` is too large"),
        (format!("{base}keys.append([0.1, 0x10])\n"), 6, "0x10", "malformed number `0x10`"),
        (format!("{base}keys.append([0.1, 1e])\n"), 6, "1e", "malformed number `1e`"),
        ("names.append(\"Head Yaw\")\n".into(), 1, "Head Yaw", "joint name \"Head Yaw\" is not a NAOqi joint name"),
        ("names.append(\"HeadYaw)\n".into(), 1, "\"", "this joint name's quotes are never closed"),
        ("names.append(\"Head\\x\")\n".into(), 1, "\\", "escapes in joint names are not supported"),
        (
            "names.append(HeadYaw)\n".into(),
            1,
            "HeadYaw",
            "expected a joint name in quotes, such as \"HeadYaw\", found `HeadYaw`",
        ),
        (
            "times.append([1, 0.5])\n".into(),
            1,
            "0.5",
            "joint number 1, times[1] = 0.5 s is not after times[0] = 1 s; expected strictly increasing times",
        ),
        (
            "names.append(\"A\")\ntimes.append([-1])\n".into(),
            2,
            "-1",
            "joint `A`, times[0] is -1 s; expected times from 0 s on",
        ),
        (
            "names.append(\"A\")\ntimes.append([1])\nkeys.append([[0.1, [3, 0.1, 0], [3, 0, 0]]])\n".into(),
            3,
            "0.1",
            "the left handle's dt is 0.1 s; expected 0 or less",
        ),
        (
            "names.append(\"A\")\ntimes.append([1])\nkeys.append([[0.1, [3, -0.1, 0], [3, -0.2, 0]]])\n".into(),
            3,
            "-0.2",
            "the right handle's dt is -0.2 s; expected 0 or more",
        ),
        ("x = (\nnames.append(\"A\")\n".into(), 1, "(", "this bracket is never closed"),
        ("s = '''\nnames.append(\"A\")\n".into(), 1, "'''", "this triple-quoted string is never closed"),
    ];
    for (text, line, needle, message) in cases {
        let want = format!("{}: {message}", at(&text, line, needle));
        let err = read_err(&text);
        assert!(err.starts_with(&want), "expected {want:?}\n     got {err:?}");
        assert!(!err.contains('\n'), "one line: {err:?}");
    }
    // Errors at the end of the file and about the whole file.
    let err = read_err(&format!("{base}keys.append([0.1, 0.2]\n"));
    assert!(err.starts_with("x.py:7:1: expected `)` to close `keys.append(`, found the end of the file"), "{err}");
    let err = read_err("print('hello')\n");
    assert!(err.starts_with("x.py: no Choregraphe export found; expected `names.append"), "{err}");
    let err = read_err("// Choregraphe bezier export in c++.\n");
    assert!(err.contains("(this looks like Choregraphe's C++ export"), "{err}");
}

#[test]
fn checks_after_parsing_name_the_joint() {
    let head = "names = list()\ntimes = list()\nkeys = list()\n";
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{head}names.append(\"A\")\ntimes.append([1])\n"),
            "x.py:4:1: joint number 1 is incomplete: this export has 1 `names.append`, 1 `times.append` and 0 `keys.append`",
        ),
        (
            format!("{head}names.append(\"A\")\ntimes.append([1, 2])\nkeys.append([0.1])\n"),
            "x.py:6:1: joint `A` has 2 times but 1 keys; expected one key per time",
        ),
        (format!("{head}names.append(\"A\")\ntimes.append([])\nkeys.append([])\n"), "x.py:5:1: joint `A` has no keys"),
        (
            format!(
                "{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\nnames.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\n"
            ),
            "x.py:7:1: joint `A` appears a second time in this export (first at line 4)",
        ),
        (
            format!(
                "{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\nnames.append(\"B\")\ntimes.append([1])\nkeys.append([[0.1, [3, -0.3, 0], [3, 0, 0]]])\n"
            ),
            "x.py:9:1: the keys of `B` are Bezier keys `[value, [type, dt, dv], [type, dt, dv]]` but earlier keys in this file are plain numbers",
        ),
        (
            format!(
                "# Choregraphe bezier export in Python.\n{head}names.append(\"A\")\ntimes.append([1])\nkeys.append([0.1])\n"
            ),
            "x.py:7:1: the header at line 1 says `bezier export` but the keys of `A` are plain numbers (a simplified export); expected Bezier keys",
        ),
    ];
    for (text, want) in cases {
        let err = read_err(&text);
        assert!(err.starts_with(want), "expected {want:?}\n     got {err:?}");
    }
}

#[test]
fn warns_about_what_almotion_may_play_badly() {
    let text = "names = list()\ntimes = list()\nkeys = list()\n\
        names.append(\"RHand\")\ntimes.append([0, 1])\n\
        keys.append([[1.5, [3, 0, 0], [3, 0.9, 0]], [0.2, [3, -0.5, 0], [3, 0, 0]]])\n";
    let m = read_ok(text);
    let all = m.warnings.join("\n");
    assert!(all.contains("x.py:5:1: joint `RHand` has a key at 0 s"), "{all}");
    assert!(all.contains("x.py:6:1: joint `RHand`, keys[0]: hand opening 1.5 is outside 0..1"), "{all}");
    assert!(all.contains("keys[0] to keys[1]: the handles reach 1.4 s into a 1 s segment"), "{all}");
}

#[test]
fn infers_other_frame_rates() {
    let simple = |times: &str| {
        let values = vec!["0"; times.split(',').count()].join(", ");
        format!("names.append(\"A\")\ntimes.append([{times}])\nkeys.append([{values}])\n")
    };
    assert_eq!(read_ok(&simple("0.04, 1.52")).items[0].timeline.fps, 25);
    assert_eq!(read_ok(&simple("0.1, 0.3")).items[0].timeline.fps, 10);
    assert_eq!(read_ok(&simple("0.0666667, 0.2")).items[0].timeline.fps, 15);
    assert_eq!(read_ok(&simple("0.06667, 0.13333")).items[0].timeline.fps, 15);
    assert_eq!(read_ok(&simple("0.0333333, 1")).items[0].timeline.fps, 30);
    let odd = read_ok(&simple("0.0123, 1"));
    assert_eq!(odd.items[0].timeline.fps, 25);
    assert!(odd.warnings.iter().any(|w| w.contains("assumed 25 fps")));
}

#[test]
fn start_frame_votes_and_warns_on_disagreement() {
    let block = |name: &str, t: &str, dt: &str| {
        format!("names.append(\"{name}\")\ntimes.append([{t}])\nkeys.append([[0, [3, {dt}, 0], [3, 0, 0]]])\n")
    };
    let text =
        format!("{}{}{}", block("A", "1", "-0.333333"), block("B", "1", "-0.346667"), block("C", "1", "-0.346667"));
    let m = read_ok(&text);
    assert_eq!(m.items[0].timeline.start_frame, 1);
    assert!(m.warnings.iter().any(|w| w.contains("assumed start frame 1")), "{:?}", m.warnings);
    let none = block("A", "1", "0");
    assert_eq!(read_ok(&none).items[0].timeline.start_frame, 0);
}

#[test]
fn number_spellings_are_classified() {
    let cases = [
        ("0", false, true),
        ("-0.0133333", false, true),
        ("4.19617e-05", false, true),
        ("1e+06", false, true),
        ("0.00000", true, false),
        ("-0.66667", true, true),
        ("2.00000", true, false),
        ("0.0001", false, true),
        ("0.00001", true, false),
        ("0.5", false, true),
        ("0.50", false, false),
        ("1234567", false, false),
        ("123456", false, true),
        ("1.", false, false),
        ("+1", false, false),
        ("1e5", false, false),
        ("1.5e+02", false, false),
    ];
    for (token, fixed5, g6) in cases {
        assert_eq!(classify(token), Spelling { fixed5, g6 }, "{token}");
    }
}

#[test]
fn hostile_input_is_refused_quickly_and_without_recursion() {
    // Deep nesting stops at the fourth `[`.
    let deep = format!("keys.append({})", "[".repeat(1_000_000));
    assert!(read_err(&deep).starts_with("x.py:1:15: expected the key's value, found `[`"));
    // A very long line of numbers hits the entry cap, not the stack.
    let mut long = String::from("times.append([");
    for i in 0..(MAX_ENTRIES + 10) {
        long.push_str(&format!("{}, ", i + 1));
    }
    long.push_str("])\n");
    assert!(read_err(&long).contains(&format!("more than {MAX_ENTRIES} list items")));
    // A huge ignored line is skipped in one pass.
    let junk =
        format!("x = ({})\nnames.append(\"A\")\ntimes.append([1])\nkeys.append([0])\n", "1+".repeat(5_000_000) + "1");
    assert_eq!(read_ok(&junk).items[0].timeline.curves.len(), 1);
    // Non-ASCII text in odd places never panics.
    for text in ["names.append(\"Hé\")", "keys.append([é])", "é = 1\nnames.append(\"A\")", "names.append(\"A\") é"]
    {
        let _ = read(text, "x.py");
    }
}

#[test]
fn locations_agree_with_line_column_in_any_order() {
    let text = "a\nbc\r\nd\re\n\né x\r\r\n";
    let parser = Parser::new(text, "x.py");
    let offsets: Vec<usize> = (0..=text.len()).filter(|&i| text.is_char_boundary(i)).collect();
    for &offset in offsets.iter().chain(offsets.iter().rev()).chain([3, 9, 1, 12].iter()) {
        let (line, column) = crate::error::line_column(text, offset);
        assert_eq!(parser.location(offset), Location::at("x.py", line, column), "offset {offset}");
    }
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let text = format!("\u{feff}{BEZIER_2X}");
    assert_eq!(read_ok(&text).items[0].timeline.curves.len(), 2);
}
