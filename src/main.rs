//! The `stsc` command; everything it does lives in the library.

fn main() -> std::process::ExitCode {
    stsc::cli::main()
}
