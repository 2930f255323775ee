//! The memory a prepared transfer holds (issue 25): an `InteractiveTransfer` of the letter W
//! with K = 8 and 200 output samples, boxed as the package's `Transfer` handle holds it
//! (src/wasm/transfer.rs; the handle keeps a copy of the model and the task only for a task
//! that re-times). Measured by a counting global allocator: the bytes still allocated after
//! the build, minus those before (a deterministic count, not a timing).
//! tests/js/package.test.mjs measures the same in the WASM module (memory growth over 10 000
//! forgotten handles).
//!
//! Issue 25 asks for at most 10 KB. What depends only on the model and the sample count (the
//! output times, the source mean, the n × K activations, the components: about 19 KB here) is
//! computed once per model and shared by all its transfers (`mkt_gmm::transfer::source_grid`,
//! kept in `Model::transfer_cache`); the update's buffers are made per call. What a transfer
//! holds of its own is sized by K, M and the pseudo via-points, not by the samples.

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

/// The most a prepared transfer of W (K = 8, 200 samples) may hold, any method, beside what
/// it shares with the other transfers of its model (issue 25's target: 10 KB). Measured:
/// 34 494 B for `auto` before issue 25, 20 382 B with the activations computed on each call,
/// 23 104 B once `auto`'s switches became blends (issue 23), and now, with the model's shared
/// source grid (activations included) and per-call update buffers, the figures printed below.
const HELD_MAX: isize = 10_000;

/// What the model's shared source grid may hold for W (K = 8, 200 samples): times (n), the
/// source mean (n × D), the activations (n × K), the components and the mixture itself.
const SHARED_MAX: isize = 21_000;

#[test]
fn a_prepared_transfer_of_w_with_k_8_holds_at_most_10_kb_beside_the_models_shared_grid() {
    // One test, so that no other test allocates while this one counts.
    let model = fit("data/letters/W.json", 8);
    let path = reproduction(&model, 200);
    let via = vec![path[0].clone(), path[100].clone(), path[199].clone()];
    let moved = vec![via[0].clone(), vec![via[1][0] + 2.0, via[1][1]], via[2].clone()];
    // The model's grid at 200 samples, made by its first transfer, shared by the rest.
    let (grid, shared) = held(|| model.transfer_cache.grid(&model.gmm, model.time_range, 200));
    println!("the model's shared source grid (200 samples) holds {shared} B");
    assert!(shared <= SHARED_MAX, "the shared grid holds {shared} B, over {SHARED_MAX} B");
    for method in ["auto", "mkt", "mkt-similarity", "affine", "direct"] {
        let task = task(via.clone(), moved.clone(), method);
        assert_eq!(task.samples, 200);
        // Boxed, as the package's handle is: its own bytes count too.
        let (engine, bytes) = held(|| Box::new(InteractiveTransfer::new(&model, &task).expect("transfer")));
        println!("{method}: a prepared transfer holds {bytes} B ({} B of them inline)", std::mem::size_of::<InteractiveTransfer>());
        assert!(bytes <= HELD_MAX, "{method}: a prepared transfer of W (K = 8, 200 samples) holds {bytes} B, over {HELD_MAX} B");
        drop(engine);
    }
    // 1000 transfers of one model: one grid between them.
    let task = task(via.clone(), moved, "auto");
    let (engines, bytes) = held(|| (0..1000).map(|_| InteractiveTransfer::new(&model, &task).expect("transfer")).collect::<Vec<_>>());
    let per = bytes as f64 / 1000.0;
    println!("1000 transfers (auto) of one model: {per:.0} B each");
    assert!(per <= HELD_MAX as f64, "{per} B a transfer");
    assert_eq!(model.transfer_cache.len(), 1, "one grid for every transfer of the model at 200 samples");
    drop((grid, engines));
}
