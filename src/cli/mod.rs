//! One module per subcommand, each with one function that does the subcommand's work;
//! `main.rs` parses the arguments (the clap types are the library's `proxemic::args`, so that
//! the tests parse with the same parser) and dispatches.

pub use proxemic::args::*;

/// `println!` that ends the process quietly when stdout is a closed pipe ([`out`]).
macro_rules! outln {
    () => {
        $crate::cli::out::stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::out::stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` that ends the process quietly when stdout is a closed pipe ([`out`]).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::out::stdout(format_args!($($arg)*))
    };
}

/// `eprintln!` that ends the process quietly when stderr is a closed pipe ([`out`]).
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::cli::out::stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub mod bench;
pub mod check;
pub mod compare;
pub mod crowd_validation;
pub mod lesson;
pub mod out;
pub mod render;
pub mod run;
pub mod shared;
pub mod suite;
pub mod sweep;
pub mod view;
