//! The largest velocity, acceleration and jerk of a run's command stream,
//! per input: backward differences of the commands over the sampling gap,
//! with the commands before the first equal to the start (at rest).

/// Running per-input maxima of `|Δc|/τ`, `|Δ²c|/τ²`, `|Δ³c|/τ³`.
pub(crate) struct CommandPeaks {
    tau: f64,
    /// `c_{k−1}, c_{k−2}, c_{k−3}`.
    past: [Vec<f64>; 3],
    /// Velocity, acceleration and jerk peaks.
    pub peaks: [Vec<f64>; 3],
}

impl CommandPeaks {
    /// At rest at `start`.
    pub fn new(start: &[f64], tau: f64) -> Self {
        let n = start.len();
        Self {
            tau,
            past: [start.to_vec(), start.to_vec(), start.to_vec()],
            peaks: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        }
    }

    /// Takes the next command.
    pub fn push(&mut self, command: &[f64]) {
        let [p1, p2, p3] = &self.past;
        let per = [
            self.tau,
            self.tau * self.tau,
            self.tau * self.tau * self.tau,
        ];
        for (i, &c) in command.iter().enumerate() {
            let diffs = zd_core::command_differences(c, p1[i], p2[i], p3[i]);
            for ((peak, d), t) in self.peaks.iter_mut().zip(diffs).zip(per) {
                peak[i] = peak[i].max(d.abs() / t);
            }
        }
        self.past.rotate_right(1);
        self.past[0].copy_from_slice(command);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peaks_are_backward_differences_from_rest() {
        let mut p = CommandPeaks::new(&[1.0], 0.5);
        p.push(&[1.5]); // v 1, a 2, j 4
        p.push(&[2.0]); // v 1, a 0, j 4 (Δ³ = 0.5 − 1 + 0 = −0.5 → 4)
        assert_eq!(p.peaks, [vec![1.0], vec![2.0], vec![4.0]]);
    }
}
