//! The `shadelab` command: argument parsing and reporting over the library.

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
