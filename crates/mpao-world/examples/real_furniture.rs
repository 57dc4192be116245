//! Writes the real-furniture world (`mpao_world::furniture`) into a directory, to read, edit or
//! plan: `cargo run --release -p mpao-world --example real_furniture -- DIR`.

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: real_furniture DIR");
        std::process::exit(2);
    };
    let world = mpao_world::furniture::real_furniture();
    if let Err(e) = mpao_world::io::save_world(&world, std::path::Path::new(&dir)) {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
    eprintln!("wrote {} scenes into {dir}", world.scenes.len());
}
