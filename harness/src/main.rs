//! The `harness` command line: parses arguments, calls [`commands`], prints warnings on
//! stderr as they arise, ends a failure's stderr with a block that begins with `error:`, and
//! maps errors to exit codes ([`commands::exit`]; 128 + the signal's number after SIGINT or
//! SIGTERM, see [`interrupt`]).

#![deny(unsafe_code)]

mod args;
mod commands;
#[allow(unsafe_code)]
mod interrupt;

use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Context as _;
use clap::Parser;
use commands::Warn;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    let cancel = Arc::new(AtomicBool::new(false));
    if let Err(e) = interrupt::install(cancel.clone())
        .context("cannot install the handlers of SIGINT and SIGTERM")
    {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    let warn = Warn::to(|w| eprintln!("warning: {w}"));
    let result = cli.command.execute(&cancel, warn);
    match result {
        Ok(report) => {
            if let Some(report) = report {
                for n in &report.notes {
                    eprintln!("{n}");
                }
                for w in &report.warnings {
                    eprintln!("warning: {w}");
                }
                if let Some(time) = report.cancelled_at {
                    let (number, name) = interrupt::received().unwrap_or((2, "SIGINT"));
                    eprintln!(
                        "interrupted by {name} at t = {}: wrote {}: {} complete rows up to t = {}",
                        cosim::recorder::Num(time),
                        report.output.display(),
                        report.rows,
                        cosim::recorder::Num(report.end_time)
                    );
                    return ExitCode::from(128 + number as u8);
                }
                eprintln!(
                    "wrote {}: {} rows up to t = {}",
                    report.output.display(),
                    report.rows,
                    cosim::recorder::Num(report.end_time)
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            for line in e.details() {
                eprintln!("  {line}");
            }
            ExitCode::from(e.exit_code())
        }
    }
}
