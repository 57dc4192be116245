//! `mpao`: predict motion plans for a mobile manipulator to articulate everyday objects.

use std::process::ExitCode;

fn main() -> ExitCode {
    ExitCode::from(mpao_cli::run_with_args(std::env::args_os()))
}
