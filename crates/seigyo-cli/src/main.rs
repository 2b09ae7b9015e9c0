//! `seigyo`: the command-line front end. It parses arguments ([`args`]), runs a command ([`cmd`]), and
//! prints its result as text or one JSON object (`--json`) ([`output`]). No control theory is computed here.
//!
//! Exit codes (conventions): 0 success, 2 bad input, 1 a computation that could not be done; they are
//! decided in [`output`] from the kind of failure.

use std::process::ExitCode;

use clap::Parser;

mod args;
mod cmd;
mod output;

use args::{Cli, Cmd};
use output::{Failure, Kind};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let json_requested = args.iter().any(|a| a == "--json");
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                // help asked for is success; help instead of a missing subcommand is a usage error
                if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    return ExitCode::from(Kind::Usage.exit_code());
                }
                return ExitCode::SUCCESS;
            }
            let msg = e.to_string();
            let first = msg
                .lines()
                .next()
                .unwrap_or("usage error")
                .trim_start_matches("error: ")
                .to_string();
            return output::report(Failure::new(Kind::Usage, first), json_requested, Some(msg));
        }
    };
    let json = cli.json;
    if let Cmd::Studio { port, db, no_open } = cli.cmd {
        return match cmd::studio::run(port, db, no_open, json) {
            Ok(()) => ExitCode::SUCCESS,
            Err(f) => output::report(f, json, None),
        };
    }
    let limit = match cli.time_limit {
        None => seigyo::cancel::Cancel::never(),
        Some(s) if s.is_finite() && s > 0.0 && s <= 1e9 => {
            seigyo::cancel::Cancel::after(std::time::Duration::from_secs_f64(s))
        }
        Some(s) => {
            return output::report(
                Failure::new(
                    Kind::Usage,
                    format!("--time-limit must be a positive number of seconds, not {s}"),
                ),
                json,
                None,
            );
        }
    };
    // the core's long loops check the limit; a command stopped by it fails as cancelled whatever its own
    // error became on the way (a design file's, a report's)
    let done = limit.scope(|| cmd::run(cli.cmd));
    if let Some(reason) = limit.reason() {
        let seconds = cli.time_limit.unwrap_or_default();
        return output::report(
            Failure::new(
                Kind::Core {
                    name: "cancelled",
                    input: false,
                },
                format!("{reason} (--time-limit {seconds} s)"),
            ),
            json,
            None,
        );
    }
    match done {
        Ok(o) => output::print(o, json),
        Err(f) => output::report(f, json, None),
    }
}
