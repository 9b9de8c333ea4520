//! The `survfuse` command line. `main` is the only place that maps outcomes to exit codes:
//! 0 ok, 1 error, 3 ran to the end but lost data (skipped corrupt input).

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // a usage error is an error like any other: exit 1 (clap's own exit would be 2)
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS // --help, --version
            };
        }
    };
    cli::init_logging(args.verbose, args.quiet);
    match cli::run(args) {
        Ok(cli::Outcome::Ok) => ExitCode::SUCCESS,
        Ok(cli::Outcome::LostData) => ExitCode::from(3),
        Err(e) => {
            eprintln!("error: {}", survfuse::ros::error::said_once(&e));
            ExitCode::from(1)
        }
    }
}
