//! The `osid` command-line tool (`osid --help`; `osid <command> --help` for each command).
mod cli;

fn main() {
    let code = match cli::run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("osid: error: {e}");
            2
        }
    };
    std::process::exit(code);
}
