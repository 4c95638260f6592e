//! The `glint` command line: flags → settings, the library's pipeline, diagnostics → exit code.
//! Exit codes: 0 success, 1 scene or I/O error, 2 usage error, 130 interrupted (`compare`: 0
//! within the grader's bar, 1 not, 2 trouble).

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

/// Large blocks on huge pages: fewer page faults while a scene loads (`huge_pages.rs`).
#[global_allocator]
static ALLOCATOR: glint::huge_pages::HugePages = glint::huge_pages::HugePages;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::with_default_command(std::env::args_os().collect());
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // Help and version go to standard output with status 0; usage errors to standard
            // error with status 2. Either way through the console, which never panics.
            let text = e.render().to_string();
            if e.use_stderr() {
                cli::console::err(&text);
                return ExitCode::from(2);
            }
            cli::console::out(&text);
            return ExitCode::SUCCESS;
        }
    };
    match &cli.command {
        Command::Render(args) if args.check => cli::render::check(&args.scene),
        Command::Render(args) => cli::render::render_command(args),
        Command::Check(args) => cli::render::check(args),
        Command::Compare(args) => cli::compare::run(args),
        Command::Merge(args) => cli::render::merge(args),
        Command::Site(args) => cli::site::site(args),
        Command::View(args) => cli::view::view(args),
    }
}
