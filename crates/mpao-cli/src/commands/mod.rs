//! One module per `mpao` subcommand.

pub mod check;
pub mod demo;
pub mod robot;
pub mod seqik;
pub mod world;
