//! The update path allocates nothing: a counting global allocator around repeated updates at a
//! fixed contact point, for every preset and both load kinds.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{Point2, Vector3};
use skelbench_frame::*;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Bound: zero allocations in 100 updates at a fixed contact (after the rebuild of the first).
#[test]
fn update_allocates_nothing() {
    let (scene, mesh) = common::load("two_square_holes");
    for options in [Options::paper(), Options::corrected(), Options::stiffness()] {
        let mut model = FrameSkeleton::from_render_mesh(&scene, &mesh, options).unwrap();
        let point = Point2::new(0.038, 0.03);
        model.update(&ProbeState { point, load: ProbeLoad::Depth(1e-4) }).unwrap();
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let mut sink = 0.0;
        for i in 0..100 {
            let load = if i % 2 == 0 { ProbeLoad::Depth(1e-5 * i as f64) } else { ProbeLoad::Force(Vector3::new(0.0, 0.1, -0.02 * i as f64)) };
            let r = model.update(&ProbeState { point, load }).unwrap();
            sink += r.displacements[i].z + r.force.z;
        }
        let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
        println!("{:?}: {allocations} allocations in 100 updates (bound 0), checksum {sink:e}", options.combine);
        assert_eq!(allocations, 0);
    }
}
