//! The wall-clock runner under load from other processes: deadline misses
//! are counted and reported, never hidden.

use std::process::{Child, Command};
use std::time::Duration;

use zd_control::path::PathSample;
use zd_control::{
    example1, run_wall_clock, Algorithm, Derivative, Measured, SerialTracker, StepInfo, Tracker,
    TrackerReport,
};

/// A tracker that overruns its period on every `every`-th update (it sleeps
/// for three periods), so the test knows a lower bound of the misses.
struct Overrunning {
    inner: SerialTracker,
    every: usize,
    calls: usize,
}

impl Tracker for Overrunning {
    fn input_dim(&self) -> usize {
        self.inner.input_dim()
    }
    fn tau(&self) -> f64 {
        self.inner.tau()
    }
    fn algorithm(&self) -> &Algorithm {
        self.inner.algorithm()
    }
    fn step(
        &mut self,
        desired: &PathSample,
        x_k: &[f64],
        x_next: &mut [f64],
    ) -> zd_control::Result<StepInfo> {
        self.calls += 1;
        if self.calls.is_multiple_of(self.every) {
            std::thread::sleep(Duration::from_secs_f64(3.0 * self.tau()));
        }
        self.inner.step(desired, x_k, x_next)
    }
    fn pose_and_error(
        &mut self,
        x: &[f64],
        desired: &PathSample,
    ) -> zd_control::Result<(Measured, f64, f64)> {
        self.inner.pose_and_error(x, desired)
    }
    fn report(&self) -> TrackerReport {
        TrackerReport::new(self.inner.stats(), self.inner.gain_report())
    }
}

/// Busy loops in other processes, one per core and one more; killed on drop.
struct Load(Vec<Child>);

impl Load {
    fn start() -> Option<Self> {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        let children: Option<Vec<Child>> = (0..=cores)
            .map(|_| {
                Command::new("sh")
                    .args(["-c", "while :; do :; done"])
                    .spawn()
                    .ok()
            })
            .collect();
        children.map(Load)
    }
}

impl Drop for Load {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

#[test]
fn misses_under_load_are_counted() {
    let tau = 1e-3;
    let inner = SerialTracker::new(
        example1::chain(),
        example1::config(
            "ZD-III".parse::<Algorithm>().unwrap(),
            Derivative::Known,
            tau,
        ),
    )
    .unwrap();
    let mut tracker = Overrunning {
        inner,
        every: 25,
        calls: 0,
    };
    let load = Load::start().expect("sh is available to make load");
    let s = run_wall_clock(&mut tracker, &example1::path(), &example1::theta0(), 0.5).unwrap();
    drop(load);
    assert_eq!(s.steps, 500);
    // 20 updates overran by construction; the load may add more, never fewer.
    assert!(s.deadline_misses >= 20, "misses {}", s.deadline_misses);
    assert!(s.deadline_misses <= s.steps);
    // The overruns show in the compute times too.
    assert!(
        s.compute.max_ns >= 3.0 * tau * 1e9,
        "max compute {} ns",
        s.compute.max_ns
    );
    // The loop caught up after each overrun and kept tracking.
    assert!(s.max_error < 1e-3, "max error {}", s.max_error);
    println!(
        "under load: {} of {} updates missed their deadline; jitter median {:.0} ns, max {:.0} ns; compute p99 {:.0} ns",
        s.deadline_misses, s.steps, s.jitter.median_ns, s.jitter.max_ns, s.compute.p99_ns
    );
}
