//! What stsc shows only to a person at a terminal.
//!
//! stsc's own output carries no colour: its reports, tables and messages are
//! plain text wherever they go. The two things that depend on the terminal:
//!
//! * clap's help pages are styled only when standard output is a terminal
//!   that supports colour and `NO_COLOR` is unset or empty (clap's
//!   `anstream` follows <https://no-color.org> and `CLICOLOR`); errors are
//!   one plain line (`super::usage_error`);
//! * progress bars ([`progress_bar`]) are drawn only on an interactive
//!   standard error: a terminal whose `TERM` is not `dumb`. Into a pipe or a
//!   file nothing is drawn. The bar's template has no colour, so it is the
//!   same with `NO_COLOR` set.

use std::io::IsTerminal;

/// `true` if standard error is a terminal that can redraw a line.
pub(crate) fn interactive_stderr() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("TERM").is_none_or(|t| t != "dumb")
}

/// A progress bar counting `len` `units` on standard error, or a hidden one
/// when `quiet` or when standard error is not interactive.
pub(crate) fn progress_bar(len: u64, prefix: &str, units: &str, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !interactive_stderr() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!("{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {units} ({{eta}})"))
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar
}
