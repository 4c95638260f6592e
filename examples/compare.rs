//! Compares two images the way the course grader does:
//! `cargo run --release --example compare -- a.png b.png [diff.png]`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: compare A.png B.png [DIFF.png]");
        std::process::exit(2);
    }
    let load = |p: &str| match image::open(p) {
        Ok(i) => i.to_rgb8(),
        Err(e) => {
            eprintln!("cannot read {p}: {e}");
            std::process::exit(1);
        }
    };
    let (a, b) = (load(&args[1]), load(&args[2]));
    match glint::compare::compare(&a, &b) {
        Ok(c) => {
            println!(
                ">0: {:.3}%  >1: {:.3}%  >2: {:.3}%  >8: {:.3}%  >16: {:.3}%  >32: {:.3}%  max {}",
                c.percent_over(0),
                c.percent_over(1),
                c.percent_over(2),
                c.percent_over(8),
                c.percent_over(16),
                c.percent_over(32),
                c.max_difference()
            );
            if let Some(d) = args.get(3) {
                if let Err(e) = glint::compare::difference_image(&a, &b, 8).save(d) {
                    eprintln!("cannot write {d}: {e}");
                }
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
