//! Command-line conventions: `--format` aliases, shell completions and the
//! manual page generated from the clap definitions, and no colour or
//! progress bar where there is no terminal to show them (`NO_COLOR`, pipes).

use std::collections::BTreeSet;
use std::process::Stdio;

use assert_cmd::Command;
use clap::{CommandFactory, ValueEnum};
use stsc::emit::OutputFormat;

fn stsc() -> Command {
    Command::cargo_bin("stsc").expect("the stsc binary is built")
}

fn stdout(args: &[&str]) -> String {
    let out = stsc().args(args).assert().success();
    String::from_utf8(out.get_output().stdout.clone()).unwrap()
}

/// The commands of `stsc`, with their clap definitions (no `help`).
fn commands() -> Vec<clap::Command> {
    let mut cli = stsc::cli::Cli::command();
    cli.build();
    cli.get_subcommands().filter(|c| !c.is_hide_set() && c.get_name() != "help").cloned().collect()
}

#[test]
fn output_formats_take_their_obvious_aliases() {
    let cases = [
        ("py", OutputFormat::Python),
        ("python", OutputFormat::Python),
        ("py-simplified", OutputFormat::PySimplified),
        ("simplified", OutputFormat::PySimplified),
        ("python-simplified", OutputFormat::PySimplified),
        ("json", OutputFormat::Json),
        ("xar", OutputFormat::Xar),
        ("project", OutputFormat::Project),
        ("pml", OutputFormat::Project),
        ("cbl", OutputFormat::Cbl),
        ("motion", OutputFormat::WebotsMotion),
        ("webots", OutputFormat::WebotsMotion),
    ];
    for (text, format) in cases {
        assert_eq!(OutputFormat::from_str(text, false), Ok(format), "`--format {text}`");
    }
    assert!(OutputFormat::from_str("docx", false).is_err());
    // Through the binary: an alias writes the same bytes as the name.
    let compile = |format: &str| stdout(&["compile", "--chair", "11", "-q", "--format", format]);
    assert_eq!(compile("py"), compile("python"));
    assert_eq!(compile("simplified"), compile("py-simplified"));
    assert_ne!(compile("py"), compile("simplified"));
    assert_eq!(compile("webots"), compile("motion"));
    let sweep = |format: &str| stdout(&["sweep", "--chair", "11..11", "--format", format]);
    assert_eq!(sweep("markdown"), sweep("md"));
}

#[test]
fn completion_scripts_know_every_command() {
    let bash = stdout(&["completions", "bash"]);
    for command in commands() {
        let name = command.get_name();
        assert!(bash.contains(&format!("stsc,{name})")), "the bash script completes the command `{name}`");
        // The words it offers after `stsc NAME`: every option.
        let block = bash
            .split(&format!("stsc__subcmd__{name})"))
            .nth(1)
            .unwrap_or_else(|| panic!("the bash script has a case for `{name}`"));
        let offered = block.split("opts=\"").nth(1).and_then(|o| o.split('"').next()).unwrap();
        let offered: BTreeSet<&str> = offered.split_whitespace().collect();
        for arg in command.get_arguments().filter(|a| !a.is_hide_set()) {
            if let Some(long) = arg.get_long() {
                assert!(offered.contains(format!("--{long}").as_str()), "bash completes `stsc {name} --{long}`");
            }
        }
    }
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let script = stdout(&["completions", shell]);
        assert!(script.contains("compile") && script.contains("--drop-unknown-joints"), "{shell}");
    }
}

/// Roff's escapes for what the page's text holds.
fn unroff(text: &str) -> String {
    text.replace("\\-", "-").replace("\\fB", "").replace("\\fI", "").replace("\\fR", "").replace("\\(aq", "'")
}

#[test]
fn the_man_page_carries_every_command_and_option() {
    let page = stdout(&["man"]);
    assert!(page.starts_with(".ie") || page.starts_with(".TH"), "{}", &page[..80]);
    assert!(page.lines().filter(|l| l.starts_with(".TH ")).count() == 1, "one page");
    // The page split at its command sections (`.SS "stsc NAME"`).
    let mut sections: Vec<(String, String)> = Vec::new();
    for line in page.lines() {
        if let Some(name) = line.strip_prefix(".SS \"stsc ").and_then(|l| l.strip_suffix('"')) {
            sections.push((name.to_string(), String::new()));
        } else if line.starts_with(".SH ") {
            sections.push((String::new(), String::new()));
        } else if let Some((_, body)) = sections.last_mut() {
            body.push_str(&unroff(line));
            body.push('\n');
        }
    }
    let documented: BTreeSet<&str> = sections.iter().map(|(n, _)| n.as_str()).filter(|n| !n.is_empty()).collect();
    let expected: Vec<clap::Command> = commands();
    assert_eq!(documented, expected.iter().map(|c| c.get_name()).collect(), "one section per command");
    for command in &expected {
        let name = command.get_name();
        let body = &sections.iter().find(|(n, _)| n == name).unwrap().1;
        for arg in command.get_arguments().filter(|a| !a.is_hide_set()) {
            let shown = match (arg.get_long(), arg.get_value_names()) {
                (Some(long), _) => vec![format!("--{long}")],
                // A positional shows as `<NAME>`, or `[NAME]` when optional.
                (None, Some(values)) => vec![format!("<{}>", values[0]), format!("[{}]", values[0])],
                (None, None) => continue,
            };
            assert!(
                shown.iter().any(|s| body.contains(s)),
                "the man page's `stsc {name}` section lists `{}`",
                shown[0]
            );
        }
        if command.get_after_help().is_some() {
            assert!(body.contains(&format!("stsc {name} ")), "`stsc {name}` shows its examples");
        }
    }
    for heading in [".SH ENVIRONMENT", ".SH \"EXIT STATUS\"", ".SH COMMANDS"] {
        assert!(page.contains(heading), "{heading}");
    }
}

/// `true` if `bytes` hold an SGR (colour or style) escape sequence:
/// `ESC [`, digits and semicolons, `m`.
fn has_sgr(bytes: &[u8]) -> bool {
    (0..bytes.len().saturating_sub(1)).any(|i| {
        bytes[i..].starts_with(b"\x1b[") && {
            let params = bytes[i + 2..].iter().take_while(|b| b.is_ascii_digit() || **b == b';').count();
            bytes.get(i + 2 + params) == Some(&b'm')
        }
    })
}

#[test]
fn pipes_get_no_escape_codes_and_no_progress() {
    for no_color in [None, Some("1")] {
        let mut cmd = stsc();
        cmd.args(["sweep", "--chair", "10..11", "--step", "0.5", "--format", "csv"]).env("TERM", "xterm");
        match no_color {
            Some(v) => cmd.env("NO_COLOR", v),
            None => cmd.env_remove("NO_COLOR"),
        };
        let out = cmd.assert().success();
        let (o, e) = (&out.get_output().stdout, &out.get_output().stderr);
        assert!(!o.contains(&0x1b) && !e.contains(&0x1b), "no escape byte into a pipe (NO_COLOR={no_color:?})");
        assert!(e.is_empty(), "no progress into a pipe: {}", String::from_utf8_lossy(e));
        let help = stsc().arg("--help").env("TERM", "xterm").env_remove("NO_COLOR").assert().success();
        assert!(!help.get_output().stdout.contains(&0x1b), "help into a pipe is plain");
    }
}

/// Runs `stsc args` on a pseudo-terminal (util-linux `script`) with
/// `TERM=xterm` and `NO_COLOR` as given.
fn on_a_terminal(args: &str, no_color: Option<&str>) -> Vec<u8> {
    let binary = assert_cmd::cargo::cargo_bin("stsc");
    let mut cmd = std::process::Command::new("script");
    cmd.args(["-qec", &format!("'{}' {args}", binary.display()), "/dev/null"])
        .env("TERM", "xterm")
        .stdin(Stdio::null());
    match no_color {
        Some(v) => cmd.env("NO_COLOR", v),
        None => cmd.env_remove("NO_COLOR"),
    };
    match cmd.output() {
        Ok(out) if out.status.success() => out.stdout,
        Ok(out) => panic!("`script` failed: {}", String::from_utf8_lossy(&out.stderr)),
        Err(e) => panic!("this test needs util-linux's `script`: {e}"),
    }
}

#[test]
#[cfg_attr(not(stsc_script), ignore = "needs util-linux's `script`")]
fn terminals_get_progress_and_colour_unless_no_color() {
    let help = on_a_terminal("--help", None);
    assert!(has_sgr(&help), "help on a terminal is styled");
    let plain = on_a_terminal("--help", Some("1"));
    assert!(!has_sgr(&plain), "NO_COLOR=1: no colour in help");
    assert!(has_sgr(&on_a_terminal("--help", Some(""))), "an empty NO_COLOR is unset");
    for no_color in [None, Some("1")] {
        let sweep = on_a_terminal("sweep --chair 10..11 --step 0.5 --format csv", no_color);
        let text = String::from_utf8_lossy(&sweep);
        assert!(text.contains("sweep ["), "a progress bar on a terminal: {text}");
        assert!(!has_sgr(&sweep), "the bar has no colour (NO_COLOR={no_color:?}): {text:?}");
    }
}
