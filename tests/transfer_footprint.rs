//! The memory a prepared transfer holds (issue 25): an `InteractiveTransfer` of the letter W
//! with K = 8 and 200 output samples, with the task the package's `Transfer` handle keeps
//! beside it (src/wasm/transfer.rs; the handle keeps a copy of the model only for a task that
//! re-times). Measured by a counting global allocator: the bytes still allocated after the
//! build, minus those before (a deterministic count, not a timing). tests/js/package.test.mjs
//! measures the same in the WASM module (memory growth over 10 000 forgotten handles).
//!
//! Issue 25 asks for at most 10 KB. Before it, `auto` (the default) held 34 494 B, 12 800 of
//! them the n × K activations, now computed on each trajectory call; it holds 20 382 B now.
//! What is left (the largest parts: `auto`'s shape fit, about 6.5 KB of 2K × 2K matrices, and
//! the exact refinement, 1.6 KB) is sized by K and M, not by the samples. The bound asserted
//! here is what is met, [`HELD_MAX`]; the 10 KB target is not.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

use common::*;
use mkt_gmm::transfer::InteractiveTransfer;

struct Counting;
static LIVE: AtomicIsize = AtomicIsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size as isize - layout.size() as isize, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes `make` leaves allocated in what it returns.
fn held<T>(make: impl FnOnce() -> T) -> (T, isize) {
    let before = LIVE.load(Ordering::SeqCst);
    let value = make();
    (value, LIVE.load(Ordering::SeqCst) - before)
}

/// The most a prepared transfer of W (K = 8, 200 samples) may hold, any method: the bound the
/// tree reaches, as a guard (issue 25's target, 10 KB, is not met). Measured: 34 494 B for
/// `auto` before issue 25, 20 382 B after it, 23 104 B once `auto`'s switches became blends
/// (issue 23: it keeps what the blended variants need).
const HELD_MAX: isize = 24_000;

#[test]
fn a_prepared_transfer_of_w_with_k_8_holds_at_most_24_kb() {
    let model = fit("data/letters/W.json", 8);
    let path = reproduction(&model, 200);
    let via = vec![path[0].clone(), path[100].clone(), path[199].clone()];
    let moved = vec![via[0].clone(), vec![via[1][0] + 2.0, via[1][1]], via[2].clone()];
    for method in ["auto", "mkt", "mkt-similarity", "affine", "direct"] {
        let task = task(via.clone(), moved.clone(), method);
        assert_eq!(task.samples, 200);
        let ((engine, copy, kept), bytes) = held(|| {
            let engine = InteractiveTransfer::new(&model, &task).expect("transfer");
            (engine, (), task.clone())
        });
        println!("{method}: a prepared transfer holds {bytes} B (engine and task)");
        assert!(bytes <= HELD_MAX, "{method}: a prepared transfer of W (K = 8, 200 samples) holds {bytes} B, over {HELD_MAX} B");
        drop((engine, copy, kept));
    }
}
