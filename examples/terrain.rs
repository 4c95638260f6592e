//! Writes a generated terrain scene: `cargo run --release --example terrain -- 10000000 > big.test`.

use std::io::Write;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1_000_000);
    let text = glint::generate::terrain(n);
    if let Err(e) = std::io::stdout().lock().write_all(text.as_bytes()) {
        eprintln!("terrain: {e}");
        std::process::exit(1);
    }
}
