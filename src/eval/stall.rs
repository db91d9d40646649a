//! How long a trial stood without getting farther along its course: the longest stretch of
//! policy steps during which the farthest base x it had reached grew by no more than a
//! tolerance. A robot that freezes at a drop, or paws at a riser it cannot climb, shows a long
//! stall; a slow but steady climb shows none (docs/eval.md, "eval stairs").

/// The longest stall of the positions `x` (one per policy step), in steps: the most
/// consecutive steps after which the farthest position so far was still within `tolerance`
/// of where it stood when the stretch began. 0 for fewer than two samples.
pub fn longest_stall(x: impl IntoIterator<Item = f64>, tolerance: f64) -> usize {
    let mut samples = x.into_iter();
    let Some(first) = samples.next() else {
        return 0;
    };
    let (mut farthest, mut anchor) = (first, first);
    let (mut current, mut longest) = (0, 0);
    for xi in samples {
        farthest = farthest.max(xi);
        if farthest > anchor + tolerance {
            anchor = farthest;
            current = 0;
        } else {
            current += 1;
            longest = longest.max(current);
        }
    }
    longest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_progress_never_stalls_longer_than_the_tolerance_takes() {
        // 0.01 m per step against a 0.05 m tolerance: a new anchor every 6 steps, so the
        // longest stretch without 5 cm of new progress is 5 steps.
        let walk = (0..100).map(|k| 0.01 * k as f64);
        assert_eq!(longest_stall(walk, 0.05), 5);
    }

    #[test]
    fn standing_still_is_one_stall_of_every_step() {
        assert_eq!(longest_stall([1.0; 50], 0.05), 49);
    }

    #[test]
    fn swaying_back_and_forth_is_a_stall() {
        // A base rocking +-3 cm about x = 2 m for 40 steps, then walking on.
        let rock = (0..40).map(|k| 2.0 + if k % 2 == 0 { 0.03 } else { -0.03 });
        let on = (1..20).map(|k| 2.03 + 0.1 * k as f64);
        assert_eq!(longest_stall(rock.chain(on), 0.05), 39);
    }

    #[test]
    fn the_longest_of_several_stalls_counts() {
        let x = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0];
        assert_eq!(longest_stall(x, 0.05), 4);
        assert_eq!(longest_stall([], 0.05), 0);
        assert_eq!(longest_stall([3.0], 0.05), 0);
    }
}
