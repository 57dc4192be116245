//! `mpao demo`: the main job on the embedded default (`mpao_demo::run_demo`). It decodes the
//! built-in drawer pull and door swing with SeqIK+θ0 and shows how much θ0 matters by decoding
//! random θ0 for each; then it generates the `small` ArtObjSim world, chooses Θ, runs the
//! full-information search on its test split, labels, trains and evaluates MPAO there, and runs
//! the shipped model at paper scale, writing every report under `--out`.

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use anyhow::Result;
use clap::Args;
use mpao_demo::settings::{MAX_EPOCHS, MAX_PER_TYPE, MAX_RANDOM_THETA0, MAX_TRAIN_VIEWS};
use mpao_demo::{run_demo, DemoEvent, DemoSettings};

/// Arguments of `mpao demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Random θ0 to decode per problem, to show how often a random strategy works.
    #[arg(long, default_value_t = 1000, value_parser = super::count_in(0, MAX_RANDOM_THETA0))]
    random_theta0: usize,
    /// Seed of the random θ0.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON instead of a report.
    #[arg(long)]
    json: bool,
    /// Where the world and the report go.
    #[arg(long, default_value = "mpao-demo")]
    out: std::path::PathBuf,
    /// Seed of the generated world.
    #[arg(long, default_value_t = 0)]
    world_seed: u64,
    /// Only the built-in problems (no world, no search).
    #[arg(long)]
    builtin_only: bool,
    /// Epochs of the short training of the ranking network.
    #[arg(long, default_value_t = 8, value_parser = super::count_in(1, MAX_EPOCHS))]
    epochs: usize,
    /// Training views per object.
    #[arg(long, default_value_t = 6, value_parser = super::count_in(1, MAX_TRAIN_VIEWS))]
    train_views: usize,
    /// Only the built-in problems and the `small` world (no paper-scale part).
    #[arg(long)]
    quick: bool,
    /// Test objects per articulation type in the paper-scale part.
    #[arg(long, default_value_t = 20, value_parser = super::count_in(1, MAX_PER_TYPE))]
    per_type: usize,
}

impl DemoArgs {
    /// The library's settings of these flags.
    fn settings(&self) -> DemoSettings {
        DemoSettings {
            random_theta0: self.random_theta0,
            seed: self.seed,
            out: self.out.clone(),
            world_seed: self.world_seed,
            builtin_only: self.builtin_only,
            epochs: self.epochs,
            train_views: self.train_views,
            quick: self.quick,
            per_type: self.per_type,
        }
    }
}

/// Runs `mpao demo`.
pub fn run(args: DemoArgs) -> Result<()> {
    let settings = args.settings();
    let label_bar = Mutex::new(None::<indicatif::ProgressBar>);
    let train_bar = Mutex::new(None);
    let eval_bar = super::eval::eval_progress();
    let events = |event: DemoEvent<'_>| match event {
        DemoEvent::Note(line) => eprintln!("{line}"),
        DemoEvent::Label(mpao_search::job::LabelEvent::Start { todo, .. }) => {
            *super::lock(&label_bar) = Some(super::progress::bar(todo as u64, "label"));
        }
        DemoEvent::Label(_) => super::lock(&label_bar).iter().for_each(|b| b.inc(1)),
        DemoEvent::Train(e) => {
            super::lock(&label_bar)
                .take()
                .iter()
                .for_each(|b| b.finish_and_clear());
            super::train::show_train_event(&mut super::lock(&train_bar), e);
        }
        DemoEvent::Eval(e) => eval_bar.show(e),
        DemoEvent::ViewWritten {
            dir,
            summary,
            millis,
        } => super::view::say_written(dir, summary, millis),
    };
    let report = run_demo(&settings, &events, &Arc::new(AtomicBool::new(false)));
    eval_bar.finish();
    let report = report?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::to_value(&report)?)?
        );
        return Ok(());
    }
    print!("{}", report.text(&settings));
    if !report.builtin_passed() {
        anyhow::bail!("a built-in problem did not decode into a passing plan");
    }
    Ok(())
}
