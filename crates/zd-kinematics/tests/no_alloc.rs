//! FK and Jacobian do not allocate after setup (counting global allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use zd_kinematics::{samples, Task};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fk_and_jacobian_do_not_allocate() {
    let panda = samples::panda().unwrap();
    let planar = samples::planar_arm(5, 1.0).unwrap();
    let (mut dp, mut dq) = (panda.data(), planar.data());
    let mut q = samples::PANDA_READY;
    let mut pos = [0.0; 3];
    let mut sum = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for k in 0..10_000 {
        q[0] = 1e-4 * k as f64;
        panda.compute_jacobian(&mut dp, &q).unwrap();
        planar.compute_jacobian(&mut dq, &q[..5]).unwrap();
        dp.task_position(Task::Pose, &mut pos);
        sum += dp.task_jacobian(Task::Position)[0] + dq.jacobian()[0] + pos[2];
    }
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 0);
    assert!(sum.is_finite());
}
