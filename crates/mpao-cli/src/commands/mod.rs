//! One module per `mpao` subcommand.

pub mod demo;
pub mod robot;
pub mod seqik;
