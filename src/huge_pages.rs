//! The global allocator of the `glint` command: large blocks on huge pages.
//!
//! A scene's big arrays (the file's text, its parsed commands, triangles, BVH nodes, the film)
//! are fresh memory, and each 4 KiB page of it costs a page fault when first written. On the
//! virtual machines this project runs on a fault costs about 3.5 µs, so the 100k-triangle
//! scene7 spent some 25 ms of its 0.15 s in about 7,600 of them. A block of 2 MiB or more is
//! therefore mapped by itself, aligned to 2 MiB and marked for transparent huge pages
//! (`madvise(MADV_HUGEPAGE)`), so that the kernel can back it with 2 MiB pages, one fault each;
//! everything smaller goes to the system allocator as before. Where the kernel gives no huge
//! pages the block works all the same, on small pages.
//!
//! Even on huge pages, fresh memory is slow here: the kernel zeroes each page as it is first
//! touched, and on the 1M-triangle terrain that zeroing was a third of a one-thread load. So a
//! block given back is kept mapped (`Spare`, up to `SPARE_BYTES`) and the next big allocation
//! takes the smallest kept block it fits in, whose pages are already there; the file's text
//! and its parsed commands, let go before the BVHs are built, become the BVHs' arrays. A block
//! bigger than every kept one gets their pages moved into its mapping (`Spare::gather`). Blocks
//! asked for zeroed are always fresh mappings (those are zero), never kept ones.
//!
//! Only Linux on x86-64 and AArch64 (whose `mmap` constants are the ones below); elsewhere
//! every block goes to the system allocator.

use std::alloc::{GlobalAlloc, Layout, System};

/// The huge page size, and the smallest block mapped by itself.
const HUGE: usize = 2 << 20;

/// The allocator: `#[global_allocator] static A: HugePages = HugePages;`.
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

/// Whether a block of this layout is mapped by itself.
fn is_big(size: usize, align: usize) -> bool {
    cfg!(all(
        target_os = "linux",
        any(target_arch = "x86_64", target_arch = "aarch64")
    )) && size >= HUGE
        && align <= HUGE
}

/// `size` rounded up to whole huge pages (`None` past the address space).
fn mapped_len(size: usize) -> Option<usize> {
    size.checked_add(HUGE - 1).map(|s| s & !(HUGE - 1))
}

#[cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
mod os {
    use super::HUGE;
    use std::ffi::{c_int, c_void};

    unsafe extern "C" {
        fn mmap(
            addr: *mut c_void,
            len: usize,
            prot: c_int,
            flags: c_int,
            fd: c_int,
            offset: i64,
        ) -> *mut c_void;
        fn munmap(addr: *mut c_void, len: usize) -> c_int;
        fn madvise(addr: *mut c_void, len: usize, advice: c_int) -> c_int;
        fn mremap(
            old: *mut c_void,
            old_len: usize,
            new_len: usize,
            flags: c_int,
            ...
        ) -> *mut c_void;
    }
    const MREMAP_MAYMOVE: c_int = 1;
    const MREMAP_FIXED: c_int = 2;

    /// Moves the pages of `len` bytes at `from` to `to`, in place of what was mapped there
    /// (the kernel moves page tables; nothing is copied or faulted in). Whether it worked: if
    /// not, nothing moved.
    ///
    /// # Safety
    /// Both ranges must be this allocator's mappings (or parts of them), `HUGE`-aligned, not
    /// overlapping, and unused by anything else.
    pub unsafe fn move_pages(from: usize, len: usize, to: usize) -> bool {
        // SAFETY: the caller's promise; MREMAP_FIXED replaces only the range at `to`.
        unsafe {
            let p = mremap(
                from as *mut c_void,
                len,
                len,
                MREMAP_MAYMOVE | MREMAP_FIXED,
                to as *mut c_void,
            );
            p as usize == to
        }
    }
    const PROT_READ: c_int = 1;
    const PROT_WRITE: c_int = 2;
    const MAP_PRIVATE: c_int = 2;
    const MAP_ANONYMOUS: c_int = 0x20;
    const MADV_HUGEPAGE: c_int = 14;

    /// `len` bytes (a multiple of `HUGE`) of zeroed memory aligned to `HUGE`, or null.
    pub fn map(len: usize) -> *mut u8 {
        let Some(total) = len.checked_add(HUGE) else {
            return std::ptr::null_mut();
        };
        // SAFETY: an anonymous private mapping at an address of the kernel's choosing touches
        // no memory of this process; the two trims unmap only parts of that same mapping.
        unsafe {
            let p = mmap(
                std::ptr::null_mut(),
                total,
                PROT_READ | PROT_WRITE,
                MAP_PRIVATE | MAP_ANONYMOUS,
                -1,
                0,
            );
            if p as isize == -1 {
                return std::ptr::null_mut();
            }
            let start = p as usize;
            let aligned = (start + HUGE - 1) & !(HUGE - 1);
            let head = aligned - start;
            if head > 0 {
                munmap(p, head);
            }
            let tail = total - head - len;
            if tail > 0 {
                munmap((aligned + len) as *mut c_void, tail);
            }
            // Advice only: without huge pages the block is still good memory.
            madvise(aligned as *mut c_void, len, MADV_HUGEPAGE);
            aligned as *mut u8
        }
    }

    /// Gives back a block of `map(len)`.
    ///
    /// # Safety
    /// `p` must come from `map(len)` with this `len`, and not be used again.
    pub unsafe fn unmap(p: *mut u8, len: usize) {
        // SAFETY: the caller's promise.
        unsafe {
            munmap(p.cast(), len);
        }
    }
}

#[cfg(not(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
)))]
mod os {
    // Never called: `is_big` is false on these targets.
    pub fn map(_: usize) -> *mut u8 {
        std::ptr::null_mut()
    }
    pub unsafe fn unmap(_: *mut u8, _: usize) {}
    pub unsafe fn move_pages(_: usize, _: usize, _: usize) -> bool {
        false
    }
}

/// The most bytes `Spare` keeps mapped for reuse, and in how many blocks.
const SPARE_BYTES: usize = 1 << 30;
const SPARE_SLOTS: usize = 16;

/// Mapped blocks given back and kept for the next big allocations, as (address, length): each a
/// whole number of huge pages at a huge-page boundary, its pages touched already.
struct Spare {
    blocks: [(usize, usize); SPARE_SLOTS],
    bytes: usize,
}

impl Spare {
    const fn new() -> Spare {
        Spare {
            blocks: [(0, 0); SPARE_SLOTS],
            bytes: 0,
        }
    }

    /// The start of `len` bytes (a multiple of `HUGE`) from the smallest kept block that holds
    /// them; the rest of that block, past them, stays kept.
    fn take(&mut self, len: usize) -> Option<usize> {
        let i = self.smallest(len)?;
        Some(self.cut(i, len))
    }

    /// The slot of the smallest kept block of at least `len` bytes (`len` > 0).
    fn smallest(&self, len: usize) -> Option<usize> {
        (0..SPARE_SLOTS)
            .filter(|&i| self.blocks[i].1 >= len)
            .min_by_key(|&i| self.blocks[i].1)
    }

    /// Takes the first `len` bytes (at most all) of the block in slot `i`, the rest kept; their
    /// start.
    fn cut(&mut self, i: usize, len: usize) -> usize {
        let (at, have) = self.blocks[i];
        self.blocks[i] = if have > len {
            (at + len, have - len)
        } else {
            (0, 0)
        };
        self.bytes -= len;
        at
    }

    /// Fills the fresh mapping of `len` bytes at `at` from its start with the pages of kept
    /// blocks, smallest first (the part of a block past what is still needed stays kept),
    /// moved there by the kernel (`os::move_pages`): for a block bigger than every kept one,
    /// pages already there instead of fresh ones. What is not filled stays fresh; a move that
    /// fails ends it, leaving that block kept where it was.
    ///
    /// # Safety
    /// The `len` bytes at `at` must be a fresh mapping of this allocator that nothing uses, and
    /// every kept block a mapping of it.
    unsafe fn gather(&mut self, at: usize, len: usize) {
        let mut filled = 0;
        while filled < len {
            let Some(i) = self.smallest(1) else {
                return;
            };
            let (from, have) = self.blocks[i];
            let part = have.min(len - filled);
            // SAFETY: a kept block's first `part` bytes (whole huge pages) and a part of the
            // fresh mapping, both unused and distinct; the caller's promise.
            if !unsafe { os::move_pages(from, part, at + filled) } {
                return;
            }
            self.cut(i, part);
            filled += part;
        }
    }

    /// Keeps the block of `len` bytes at `at`, unless that would pass `SPARE_BYTES` or every
    /// slot is taken: then false, and the caller unmaps it.
    fn keep(&mut self, at: usize, len: usize) -> bool {
        if self.bytes + len > SPARE_BYTES {
            return false;
        }
        let Some(slot) = self.blocks.iter_mut().find(|b| b.1 == 0) else {
            return false;
        };
        *slot = (at, len);
        self.bytes += len;
        true
    }

    /// Unmaps every kept block; nothing is kept after.
    ///
    /// # Safety
    /// Every kept block must be a mapping of this allocator (as `keep` is told).
    unsafe fn release(&mut self) {
        for b in &mut self.blocks {
            if b.1 > 0 {
                // SAFETY: a kept block, which nothing uses; the caller's promise.
                unsafe { os::unmap(b.0 as *mut u8, b.1) };
                *b = (0, 0);
            }
        }
        self.bytes = 0;
    }
}

/// Gives the kept blocks back to the system: for a long-lived process (the preview window),
/// once a scene it replaced has been let go, so that its memory does not stay mapped (up to
/// 1 GiB) until the next scene is loaded. A one-shot render never needs it.
pub fn release_kept() {
    // SAFETY: the process's kept blocks are all this allocator's mappings.
    unsafe { spare().release() }
}

/// The process's kept blocks (the allocator's only state).
static SPARE: std::sync::Mutex<Spare> = std::sync::Mutex::new(Spare::new());

/// `SPARE`, locked (a panic elsewhere while holding it cannot leave it inconsistent: its
/// methods do not panic).
fn spare() -> std::sync::MutexGuard<'static, Spare> {
    SPARE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Gives back the block of `len` bytes at `p`: kept for reuse, or unmapped.
///
/// # Safety
/// `p` must be a mapped block of `len` bytes (a multiple of `HUGE`, at a `HUGE` boundary) that
/// nothing uses any more.
unsafe fn give_back(p: *mut u8, len: usize) {
    if !spare().keep(p as usize, len) {
        // SAFETY: the caller's promise.
        unsafe { os::unmap(p, len) }
    }
}

// SAFETY: every block is either the system allocator's, for the layouts `is_big` refuses, or
// `mapped_len(size)` bytes of a mapping at a `HUGE` boundary (so at any alignment up to it),
// given back by the same test on the same layout: a fresh mapping's (zeroed), or a kept
// block's (see `Spare`), which no other block overlaps.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if is_big(layout.size(), layout.align()) {
            match mapped_len(layout.size()) {
                Some(len) => {
                    let mut spare = spare();
                    if let Some(at) = spare.take(len) {
                        return at as *mut u8;
                    }
                    let p = os::map(len);
                    if !p.is_null() && spare.bytes > 0 {
                        // SAFETY: `p` is a fresh mapping of `len` bytes, not yet handed out.
                        unsafe { spare.gather(p as usize, len) };
                    }
                    p
                }
                None => std::ptr::null_mut(),
            }
        } else {
            // SAFETY: the caller's layout, passed on.
            unsafe { System.alloc(layout) }
        }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if is_big(layout.size(), layout.align()) {
            // A fresh mapping, which is zeroed (a kept block is not).
            match mapped_len(layout.size()) {
                Some(len) => os::map(len),
                None => std::ptr::null_mut(),
            }
        } else {
            // SAFETY: the caller's layout, passed on.
            unsafe { System.alloc_zeroed(layout) }
        }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if is_big(layout.size(), layout.align()) {
            if let Some(len) = mapped_len(layout.size()) {
                // SAFETY: `alloc` gave this block with this length.
                unsafe { give_back(ptr, len) }
            }
        } else {
            // SAFETY: the system allocator's block, with its layout.
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let (old_big, new_big) = (
            is_big(layout.size(), layout.align()),
            is_big(new_size, layout.align()),
        );
        if !old_big && !new_big {
            // SAFETY: the system allocator's block, with its layout.
            return unsafe { System.realloc(ptr, layout, new_size) };
        }
        if old_big && new_big {
            let (Some(old), Some(new)) = (mapped_len(layout.size()), mapped_len(new_size)) else {
                return std::ptr::null_mut();
            };
            if new == old {
                // The mapping already holds the new size.
                return ptr;
            }
            if new < old {
                // Shrinking: the block stays where it is, its pages past the new size given
                // back (they start at a huge-page boundary, as both lengths are whole pages).
                // SAFETY: those pages are this block's, and no longer part of it.
                unsafe { give_back(ptr.add(new), old - new) };
                return ptr;
            }
        }
        // SAFETY: `GlobalAlloc::realloc`'s contract makes this layout valid (a non-zero size
        // that does not overflow when rounded to the alignment); the old block holds at least
        // the bytes copied, the new one too, and they are distinct blocks.
        unsafe {
            let new_layout = Layout::from_size_align_unchecked(new_size, layout.align());
            let new = self.alloc(new_layout);
            if !new.is_null() {
                std::ptr::copy_nonoverlapping(ptr, new, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
            new
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIB: usize = 1 << 20;

    fn layout(size: usize) -> Layout {
        Layout::from_size_align(size, 8).unwrap()
    }

    /// Writes a pattern over `size` bytes at `p`.
    unsafe fn fill(p: *mut u8, size: usize) {
        for i in (0..size).step_by(4093) {
            unsafe { *p.add(i) = (i % 251) as u8 }
        }
        unsafe { *p.add(size - 1) = 7 }
    }

    /// Whether the pattern of `fill(_, size)` is there over the first `upto` bytes.
    unsafe fn holds(p: *const u8, size: usize, upto: usize) -> bool {
        (0..upto)
            .step_by(4093)
            .all(|i| unsafe { *p.add(i) } == (i % 251) as u8)
            && (upto < size || unsafe { *p.add(size - 1) } == 7)
    }

    #[test]
    fn big_blocks_are_aligned_zeroed_and_hold_what_is_written() {
        let a = HugePages;
        for size in [2 * MIB, 2 * MIB + 1, 5 * MIB + 3, 64 * MIB] {
            unsafe {
                let p = a.alloc_zeroed(layout(size));
                assert!(!p.is_null());
                if cfg!(target_os = "linux") {
                    assert_eq!(p as usize % HUGE, 0, "{size} bytes");
                }
                assert!((0..size).step_by(4096).all(|i| *p.add(i) == 0));
                assert_eq!(*p.add(size - 1), 0);
                fill(p, size);
                assert!(holds(p, size, size));
                a.dealloc(p, layout(size));
            }
        }
    }

    #[test]
    fn small_blocks_stay_with_the_system_allocator() {
        let a = HugePages;
        unsafe {
            let p = a.alloc(layout(1000));
            assert!(!p.is_null());
            fill(p, 1000);
            assert!(holds(p, 1000, 1000));
            a.dealloc(p, layout(1000));
        }
        assert!(!is_big(HUGE - 1, 8));
        assert!(!is_big(4 * MIB, 4 * MIB), "alignment beyond a huge page");
    }

    #[test]
    fn growing_and_shrinking_keeps_the_contents() {
        let a = HugePages;
        unsafe {
            // Small to small, small to big, within one mapping, to a bigger one, big to small.
            let mut size = 100_000;
            let mut p = a.alloc(layout(size));
            fill(p, size);
            for new in [1_500_000, 3 * MIB, 3 * MIB + 4000, 9 * MIB, 2 * MIB, 50_000] {
                let q = a.realloc(p, layout(size), new);
                assert!(!q.is_null());
                assert!(holds(q, size, size.min(new)), "{size} -> {new}");
                fill(q, new);
                p = q;
                size = new;
            }
            a.dealloc(p, layout(size));
        }
    }

    #[test]
    fn spare_blocks_are_taken_smallest_first_and_split() {
        let mut s = Spare::new();
        assert_eq!(s.take(HUGE), None, "nothing kept");
        assert!(s.keep(100 * HUGE, 4 * HUGE));
        assert!(s.keep(200 * HUGE, 2 * HUGE));
        assert!(s.keep(300 * HUGE, 8 * HUGE));
        assert_eq!(s.bytes, 14 * HUGE);
        // The smallest that holds it; what is left of a block stays kept, after the part taken.
        assert_eq!(s.take(3 * HUGE), Some(100 * HUGE));
        assert_eq!(s.take(HUGE), Some(103 * HUGE));
        assert_eq!(s.take(2 * HUGE), Some(200 * HUGE));
        assert_eq!(s.take(9 * HUGE), None, "no block holds it");
        assert_eq!(s.take(8 * HUGE), Some(300 * HUGE));
        assert_eq!((s.bytes, s.take(HUGE)), (0, None));
    }

    #[test]
    fn spare_blocks_are_bounded_in_bytes_and_slots() {
        let mut s = Spare::new();
        assert!(s.keep(HUGE, SPARE_BYTES - HUGE));
        assert!(!s.keep(1 << 40, 2 * HUGE), "past SPARE_BYTES");
        assert!(s.keep(1 << 40, HUGE));
        let mut s = Spare::new();
        for k in 0..SPARE_SLOTS {
            assert!(s.keep((k + 1) * 4 * HUGE, HUGE));
        }
        assert!(!s.keep(1 << 40, HUGE), "every slot taken");
        assert_eq!(s.take(HUGE), Some(4 * HUGE));
        assert!(s.keep(1 << 40, HUGE), "a slot free again");
    }

    #[test]
    fn a_block_given_back_is_reused_but_never_as_zeroed_memory() {
        let a = HugePages;
        unsafe {
            // A dirty block given back: the next one asked for zeroed is zero all the same.
            let p = a.alloc(layout(6 * MIB));
            fill(p, 6 * MIB);
            a.dealloc(p, layout(6 * MIB));
            let z = a.alloc_zeroed(layout(6 * MIB));
            assert!((0..6 * MIB).step_by(4093).all(|i| *z.add(i) == 0));
            assert_eq!(*z.add(6 * MIB - 1), 0);
            // Blocks taken from the kept ones are whole, aligned and separate from each other.
            let q = a.alloc(layout(2 * MIB + 7));
            let r = a.alloc(layout(3 * MIB));
            for (b, size) in [(q, 2 * MIB + 7), (r, 3 * MIB)] {
                assert!(!b.is_null());
                if cfg!(target_os = "linux") {
                    assert_eq!(b as usize % HUGE, 0);
                }
                fill(b, size);
            }
            assert!(holds(q, 2 * MIB + 7, 2 * MIB + 7) && holds(r, 3 * MIB, 3 * MIB));
            for (b, size) in [(q, 2 * MIB + 7), (r, 3 * MIB), (z, 6 * MIB)] {
                a.dealloc(b, layout(size));
            }
        }
    }

    /// Two fresh mappings of `a` and `b` huge pages, or `None` on systems where blocks are
    /// not mapped by themselves.
    fn two_blocks(a: usize, b: usize) -> Option<(*mut u8, *mut u8)> {
        if !is_big(HUGE, 8) {
            return None;
        }
        let (p, q) = (os::map(a * HUGE), os::map(b * HUGE));
        assert!(!p.is_null() && !q.is_null());
        Some((p, q))
    }

    #[test]
    fn a_block_bigger_than_every_kept_one_takes_their_pages() {
        // Two kept blocks of 2 and 4 huge pages, each written with its own byte.
        let Some((a, b)) = two_blocks(2, 4) else {
            return;
        };
        let mut s = Spare::new();
        unsafe {
            std::ptr::write_bytes(a, 0xA1, 2 * HUGE);
            std::ptr::write_bytes(b, 0xB2, 4 * HUGE);
            assert!(s.keep(a as usize, 2 * HUGE) && s.keep(b as usize, 4 * HUGE));
            // A block of 5 pages: the smaller kept block's 2 first, then 3 of the other's 4,
            // whose last page stays kept.
            let p = os::map(5 * HUGE);
            assert!(!p.is_null());
            s.gather(p as usize, 5 * HUGE);
            // Then a block of 3: that last page, and 2 fresh ones.
            let q = os::map(3 * HUGE);
            assert!(!q.is_null());
            s.gather(q as usize, 3 * HUGE);
            assert_eq!((s.bytes, s.take(HUGE)), (0, None), "every kept page taken");
            let pages = |at: *mut u8, want: &[u8]| {
                for (page, &w) in want.iter().enumerate() {
                    for byte in [0, 4097, HUGE - 1] {
                        assert_eq!(*at.add(page * HUGE + byte), w, "page {page}, byte {byte}");
                    }
                }
            };
            pages(p, &[0xA1, 0xA1, 0xB2, 0xB2, 0xB2]);
            pages(q, &[0xB2, 0, 0]);
            // Each is whole: written and read over its full length.
            for (at, len) in [(p, 5 * HUGE), (q, 3 * HUGE)] {
                fill(at, len);
                assert!(holds(at, len, len));
            }
            os::unmap(p, 5 * HUGE);
            os::unmap(q, 3 * HUGE);
        }
    }

    /// Whether some mapping of this process holds `at` (`/proc/self/maps`).
    fn mapped(at: usize) -> bool {
        let maps = std::fs::read_to_string("/proc/self/maps").unwrap();
        maps.lines().any(|l| {
            let range = l.split_whitespace().next().unwrap();
            let (lo, hi) = range.split_once('-').unwrap();
            let lo = usize::from_str_radix(lo, 16).unwrap();
            let hi = usize::from_str_radix(hi, 16).unwrap();
            (lo..hi).contains(&at)
        })
    }

    #[test]
    fn released_blocks_are_unmapped_and_no_longer_kept() {
        let Some((a, b)) = two_blocks(2, 1) else {
            return;
        };
        let mut s = Spare::new();
        unsafe {
            std::ptr::write_bytes(a, 1, 2 * HUGE);
            assert!(s.keep(a as usize, 2 * HUGE) && s.keep(b as usize, HUGE));
            assert!(mapped(a as usize) && mapped(b as usize + HUGE - 1));
            s.release();
            assert_eq!((s.bytes, s.take(HUGE)), (0, None));
            assert!(!mapped(a as usize) && !mapped(a as usize + HUGE) && !mapped(b as usize));
            // Nothing kept: a second release is harmless, and slots are free again.
            s.release();
            assert!(s.keep(1 << 40, HUGE));
        }
    }

    /// Marks a block of `size` bytes as `id`'s: its first and last bytes and one in every
    /// 64 KiB (which touches every huge page).
    unsafe fn mark(p: *mut u8, size: usize, id: u8) {
        for i in (0..size).step_by(1 << 16).chain([size - 1]) {
            unsafe { *p.add(i) = id ^ (i >> 16) as u8 }
        }
    }

    /// Whether the marks of `mark(_, size, id)` are there over the first `upto` bytes.
    unsafe fn marked(p: *const u8, size: usize, id: u8, upto: usize) -> bool {
        (0..upto)
            .step_by(1 << 16)
            .chain((upto == size).then_some(size - 1))
            .all(|i| unsafe { *p.add(i) } == id ^ (i >> 16) as u8)
    }

    /// Random big allocations, frees, growths and shrinks, from two threads at once (the kept
    /// blocks are shared): no block ever loses its contents or overlaps another, whether it
    /// came fresh, from a kept block, gathered from several, or grown or shrunk in place.
    #[test]
    fn random_big_blocks_keep_their_contents() {
        let run = |seed: u64| {
            let a = HugePages;
            let mut rng = crate::sampling::Rng::new(seed);
            let mut live: Vec<(*mut u8, usize, u8)> = Vec::new();
            let mut id = 0u8;
            for step in 0..400 {
                let size = HUGE + (rng.next_u64() % (22 * MIB as u64)) as usize;
                match rng.next_u64() % 4 {
                    0 | 1 if live.len() < 6 => unsafe {
                        id = id.wrapping_add(1);
                        let p = if step % 5 == 0 {
                            let p = a.alloc_zeroed(layout(size));
                            let zero = (0..size).step_by(4093).all(|i| *p.add(i) == 0);
                            assert!(zero && *p.add(size - 1) == 0, "zeroed at step {step}");
                            p
                        } else {
                            a.alloc(layout(size))
                        };
                        assert!(!p.is_null());
                        mark(p, size, id);
                        live.push((p, size, id));
                    },
                    2 if !live.is_empty() => unsafe {
                        let k = (rng.next_u64() % live.len() as u64) as usize;
                        let (p, old, me) = live[k];
                        let q = a.realloc(p, layout(old), size);
                        assert!(!q.is_null());
                        assert!(
                            marked(q, old, me, old.min(size) & !0xFFFF),
                            "kept across a resize"
                        );
                        mark(q, size, me);
                        live[k] = (q, size, me);
                    },
                    _ if !live.is_empty() => unsafe {
                        let k = (rng.next_u64() % live.len() as u64) as usize;
                        let (p, size, _) = live.swap_remove(k);
                        a.dealloc(p, layout(size));
                    },
                    _ => {}
                }
                for &(p, size, me) in &live {
                    assert!(
                        unsafe { marked(p, size, me, size) },
                        "block {me} at step {step}"
                    );
                }
                // No two live blocks overlap.
                let mut spans: Vec<(usize, usize)> = live
                    .iter()
                    .map(|&(p, s, _)| (p as usize, p as usize + s))
                    .collect();
                spans.sort_unstable();
                assert!(spans.windows(2).all(|w| w[0].1 <= w[1].0));
            }
            for (p, size, _) in live {
                unsafe { a.dealloc(p, layout(size)) };
            }
        };
        std::thread::scope(|s| {
            s.spawn(|| run(1));
            s.spawn(|| run(2));
        });
    }

    #[test]
    fn sizes_past_the_address_space_are_refused_not_wrapped() {
        assert_eq!(mapped_len(usize::MAX - 5), None);
        assert_eq!(mapped_len(HUGE + 1), Some(2 * HUGE));
        let a = HugePages;
        unsafe {
            let l = Layout::from_size_align(isize::MAX as usize - HUGE, 8).unwrap();
            assert!(a.alloc(l).is_null());
        }
    }
}
