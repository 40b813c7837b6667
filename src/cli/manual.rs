//! `stsc completions` and `stsc man`: shell completion scripts and the
//! manual page, both generated from the clap definitions of [`super::Cli`],
//! so they list exactly the commands and options the binary takes.

use clap::{Args, CommandFactory};

use super::Cli;
use crate::error::Error;
use crate::io::{Destination, write_output};

pub const COMPLETIONS_EXAMPLES: &str = "\
Examples:
  stsc completions bash > ~/.local/share/bash-completion/completions/stsc
  stsc completions zsh > ~/.zfunc/_stsc             with fpath+=~/.zfunc in ~/.zshrc
  stsc completions fish > ~/.config/fish/completions/stsc.fish";

pub const MAN_EXAMPLES: &str = "\
Examples:
  stsc man | man -l -                                read it now
  stsc man -o ~/.local/share/man/man1/stsc.1         install it for `man stsc`";

#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell to complete in.
    #[arg(value_enum, value_name = "SHELL")]
    shell: clap_complete::Shell,
}

#[derive(Debug, Args)]
pub struct ManArgs {
    /// Output file, or `-` for standard output.
    #[arg(short, long, value_name = "PATH", default_value = "-")]
    output: String,
}

/// Runs `stsc completions`: the script goes to standard output.
pub fn completions(args: &CompletionsArgs) -> Result<(), Error> {
    let mut command = Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "stsc", &mut script);
    write_output(&Destination::Stdout, &script)
}

/// Runs `stsc man`.
pub fn man(args: &ManArgs) -> Result<(), Error> {
    write_output(&Destination::parse(&args.output), &man_page())
}

/// The manual page stsc(1), in roff: name, synopsis, description, then a
/// section per command with its synopsis, description, every option and
/// its examples, then the environment and the exit statuses.
pub fn man_page() -> Vec<u8> {
    let mut command = Cli::command().disable_help_subcommand(true);
    command.build();
    let top = clap_mangen::Man::new(command.clone()).title("STSC").manual("stsc manual");
    let mut page = Vec::new();
    let render = |page: &mut Vec<u8>, f: &dyn Fn(&mut Vec<u8>) -> std::io::Result<()>| {
        f(page).expect("rendering to memory cannot fail");
    };
    render(&mut page, &|w| top.render_title(w));
    render(&mut page, &|w| top.render_name_section(w));
    render(&mut page, &|w| top.render_synopsis_section(w));
    render(&mut page, &|w| top.render_description_section(w));
    render(&mut page, &|w| top.render_options_section(w));
    page.extend_from_slice(b".SH COMMANDS\n");
    for sub in command.get_subcommands().filter(|s| !s.is_hide_set()) {
        let man = clap_mangen::Man::new(sub.clone());
        let name = sub.get_bin_name().unwrap_or(sub.get_name());
        page.extend_from_slice(format!(".SS \"{name}\"\n").as_bytes());
        let mut body = Vec::new();
        render(&mut body, &|w| man.render_synopsis_section(w));
        render(&mut body, &|w| man.render_description_section(w));
        render(&mut body, &|w| man.render_options_section(w));
        if sub.get_after_help().is_some() {
            render(&mut body, &|w| man.render_extra_section(w));
        }
        page.extend(nest_sections(&String::from_utf8_lossy(&body)).into_bytes());
    }
    page.extend_from_slice(ENVIRONMENT.as_bytes());
    page.extend_from_slice(EXIT_STATUS.as_bytes());
    render(&mut page, &|w| top.render_version_section(w));
    once_preamble(&String::from_utf8_lossy(&page)).into_bytes()
}

/// The page with clap_mangen's two-line preamble (the `Aq` string it
/// starts every rendered section with) kept at the top only.
fn once_preamble(roff: &str) -> String {
    let preamble = [".ie \\n(.g .ds Aq \\(aq", ".el .ds Aq '"];
    let mut seen = [false; 2];
    let mut out = String::new();
    for line in roff.lines() {
        if let Some(i) = preamble.iter().position(|p| *p == line) {
            if std::mem::replace(&mut seen[i], true) {
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// A command's sections as paragraphs inside its `.SS` section: the
/// synopsis and description as they are, the options under a bold heading,
/// the examples (clap's after-help) laid out line by line (clap_mangen
/// renders whole pages, with `.SH`).
fn nest_sections(roff: &str) -> String {
    let mut out = String::new();
    let mut examples = false;
    for line in roff.lines() {
        match line {
            ".SH SYNOPSIS" | ".SH DESCRIPTION" => out.push_str(".PP\n"),
            ".SH EXTRA" => {
                examples = true;
                out.push_str(".PP\n.nf\n");
            }
            _ => match line.strip_prefix(".SH ") {
                Some(heading) => {
                    let heading = heading.trim_matches('"');
                    let title = heading[..1].to_string() + &heading[1..].to_lowercase();
                    out.push_str(&format!(".PP\n.B {title}\n"));
                }
                None => {
                    out.push_str(line);
                    out.push('\n');
                }
            },
        }
    }
    if examples {
        out.push_str(".fi\n");
    }
    out
}

const ENVIRONMENT: &str = r#".SH ENVIRONMENT
.TP
\fBNO_COLOR\fR
Any non-empty value turns colour off in help pages (https://no-color.org).
stsc's own output has no colour; progress bars are drawn only when standard
error is a terminal (and \fBTERM\fR is not \fBdumb\fR), never into a pipe or
a file.
"#;

const EXIT_STATUS: &str = r#".SH "EXIT STATUS"
.TP
\fB0\fR
success (warnings, if any, went to standard error)
.TP
\fB1\fR
an internal error (a bug in stsc)
.TP
\fB2\fR
bad input: command line, unreadable or invalid files, unreachable chair
.TP
\fB3\fR
the motion failed a check the command line required (\fB\-\-require\fR)
.TP
\fB4\fR
the output could not be written
.PP
Every error is one line on standard error; a command that fails writes
nothing else.
"#;
