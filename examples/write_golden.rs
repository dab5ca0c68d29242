//! Writes the golden frame of `tests/render.rs` to the path given (run by
//! `cargo xtask golden`; the test itself never writes it).

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tests/golden/frame.png".into());
    let pixels = greyhound_sim::render::golden_frame().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2);
    });
    let (w, h) = greyhound_sim::render::GOLDEN_SIZE;
    image::save_buffer(&path, &pixels, w, h, image::ExtendedColorType::Rgba8).unwrap_or_else(|e| {
        eprintln!("error: {path}: {e}");
        std::process::exit(1);
    });
    println!("golden frame -> {path}");
}
