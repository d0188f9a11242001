//! The `sarmoco` binary: a thin shell over the library (see `cli`).

mod cli;

use clap::Parser;

fn main() {
    let parsed = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are successes; every other parse error is bad usage (2).
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    if let Err(f) = cli::execute(parsed) {
        let line = f.message.replace('\n', " ");
        eprintln!("error: {line}");
        std::process::exit(f.code);
    }
}
