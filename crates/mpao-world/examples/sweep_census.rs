//! Which parts of a world sweep into its static scene (`mpao_world::sweep`), per category and
//! obstacle kind, and at larger tolerances: `cargo run --release -p mpao-world --example
//! sweep_census -- paper|small|furniture [SEED] [--list]`.

use std::collections::BTreeMap;

use mpao_world::generate::{generate_world, Preset};
use mpao_world::sweep::{first_clash, first_clash_deeper_than};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("paper");
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let list = args.iter().any(|a| a == "--list");
    let world = match which {
        "furniture" => mpao_world::furniture::real_furniture(),
        "small" => generate_world(Preset::Small, seed),
        _ => generate_world(Preset::Paper, seed),
    };
    let start = std::time::Instant::now();
    let mut rows: BTreeMap<String, [usize; 4]> = BTreeMap::new();
    let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
    let (mut objects, mut clashes) = (0, 0);
    for scene in &world.scenes {
        for (i, o) in scene.objects.iter().enumerate() {
            objects += 1;
            let row = rows.entry(o.category.as_str().to_string()).or_default();
            row[0] += 1;
            let Some(c) = first_clash(scene, i) else {
                continue;
            };
            clashes += 1;
            let when = if c.value == 0.0 {
                1
            } else if c.value < 0.9 * o.range {
                2
            } else {
                3
            };
            row[when] += 1;
            let kind = scene
                .static_elements
                .iter()
                .find(|e| e.name == c.obstacle)
                .map_or("?".to_string(), |e| format!("{:?}", e.kind).to_lowercase());
            *kinds.entry(kind).or_default() += 1;
            if list {
                println!(
                    "{} {}: {} at {:.3} of {:.3}, {:.1} mm deep",
                    o.id,
                    o.category.as_str(),
                    c.obstacle,
                    c.value,
                    o.range,
                    c.depth * 1e3
                );
            }
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    println!("| category | objects | closed part in the scene | meets it opening | in the last 10 % of the range |");
    println!("|---|---|---|---|---|");
    for (category, r) in &rows {
        println!("| {category} | {} | {} | {} | {} |", r[0], r[1], r[2], r[3]);
    }
    println!("obstacles: {kinds:?}");
    for t_mm in [2.0, 5.0, 20.0] {
        let n: usize = world
            .scenes
            .iter()
            .map(|s| {
                s.objects
                    .iter()
                    .filter(|o| {
                        first_clash_deeper_than(o, &s.static_elements, t_mm / 1e3).is_some()
                    })
                    .count()
            })
            .sum();
        println!("at {t_mm} mm of allowed overlap: {n} objects");
    }
    println!("{objects} objects, {clashes} meet the static scene ({seconds:.2} s, one thread)");
}
