//! The `osid` command-line tool.
//!
//! ```text
//! osid info <model.urdf> [--fixed-base] [--package-dir DIR]...   model summary + dynamics self-check
//! ```
mod cli;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = match cli::run(&args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("osid: error: {e}");
            2
        }
    };
    std::process::exit(code);
}
