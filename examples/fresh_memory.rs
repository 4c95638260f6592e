//! What writing fresh memory costs on this machine, and what the `glint` command's allocator
//! (`src/huge_pages.rs`) saves of it. A block of N MiB is written twice, in several rounds,
//! each round's block given back before the next is taken:
//!
//! - from the system allocator: 4 KiB pages, each one a page fault at its first write, in every
//!   round (the block is unmapped when given back);
//! - from Glint's allocator: huge pages, so a fault per 2 MiB, in the first round; in the next
//!   rounds the block given back before is taken again, its pages already there.
//!
//! The first write's time over the second's is what the faults (and the kernel zeroing the
//! pages they bring in) cost.
//!
//! Usage: `cargo run --release --example fresh_memory -- [MIB] [ROUNDS]` (default 64 MiB, 3
//! rounds). Each line gives milliseconds and milliseconds per MiB.

use std::alloc::{GlobalAlloc, Layout, System};
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOCATOR: glint::huge_pages::HugePages = glint::huge_pages::HugePages;

/// Writes `block` twice; the two times.
fn write_twice(block: &mut [u8]) -> (Duration, Duration) {
    let t = Instant::now();
    block.fill(1);
    let first = t.elapsed();
    std::hint::black_box(&block);
    let t = Instant::now();
    block.fill(2);
    let again = t.elapsed();
    std::hint::black_box(&block);
    (first, again)
}

fn report(what: &str, round: usize, mib: usize, (first, again): (Duration, Duration)) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{what}, round {round}: {mib} MiB, first write {:.1} ms ({:.3} ms/MiB), second write {:.1} ms ({:.3} ms/MiB)",
        ms(first),
        ms(first) / mib as f64,
        ms(again),
        ms(again) / mib as f64
    );
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mib: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(64);
    let rounds: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let len = mib.max(1) << 20;
    let layout = Layout::from_size_align(len, 64).expect("a block of that size");
    for round in 1..=rounds {
        // SAFETY: `layout` is not zero-sized; the block is written only within `len` bytes
        // and given back with the same layout.
        unsafe {
            let p = System.alloc(layout);
            assert!(!p.is_null(), "the system allocator refused {mib} MiB");
            let times = write_twice(std::slice::from_raw_parts_mut(p, len));
            System.dealloc(p, layout);
            report("system allocator", round, mib, times);
        }
    }
    for round in 1..=rounds {
        let mut block: Vec<u8> = Vec::with_capacity(len);
        // SAFETY: the capacity is `len`; `u8` has no invalid values, and the block is written
        // in full before it is read.
        let times = write_twice(unsafe { std::slice::from_raw_parts_mut(block.as_mut_ptr(), len) });
        drop(block);
        report("Glint's allocator", round, mib, times);
    }
}
