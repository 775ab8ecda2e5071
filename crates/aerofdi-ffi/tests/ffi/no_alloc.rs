//! No call of the C ABI allocates: size, init, steps through faults, declarations, clears,
//! skipped samples and segments, refused calls, reset. A counting global allocator counts the
//! allocations of this test's thread.

use crate::common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use aerofdi_ffi::*;
use common::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; counting touches only a const-initialised
// thread-local without destructor.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn nothing_allocates() {
    let model = model();
    let mut memory = buffer(4096);
    let before = allocations();
    let bytes = size(&model);
    assert!(bytes <= 4096 * 8);
    let monitor = init(&model, &mut memory);
    let mut kinds = 0;
    let mut t = 0.0;
    for k in 0..2000 {
        t += if k % 500 == 499 { 5.0 } else { 0.1 };
        let x0 = if (k / 50) % 4 == 1 { 3.0 } else { 0.0 };
        let x1 = if k % 97 == 0 { f64::NAN } else { 0.0 };
        let (status, event) = step(monitor, t, &[x0, x1], &[0.0]);
        assert_eq!(status, AEROFDI_STATUS_OK);
        kinds |= event.kinds;
        let (refused, _) = step(monitor, t, &[x0, x1], &[0.0]);
        assert_eq!(refused, AEROFDI_STATUS_TIME_ORDER);
    }
    assert_eq!(unsafe { aerofdi_monitor_reset(monitor) }, AEROFDI_STATUS_OK);
    let during = allocations() - before;
    assert_eq!(
        kinds,
        AEROFDI_EVENT_DETECTED | AEROFDI_EVENT_DECLARED | AEROFDI_EVENT_CLEARED,
        "the run went through every event"
    );
    assert_eq!(during, 0, "allocations by the C ABI");
    // The counter counts: one allocation is seen.
    let boxed = std::hint::black_box(Box::new(1u8));
    assert_eq!(allocations() - before, 1);
    drop(boxed);
}
