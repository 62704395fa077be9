//! The Pareto front of two metrics, both to be minimised (ride comfort against dynamic
//! tyre load, say): the cases no other case beats in both.

/// Indices of the non-dominated points of `(x, y)`, ordered by increasing `x`.
///
/// Point `a` dominates `b` when `a` is no worse in both coordinates and better in at
/// least one. Exact duplicates are all kept. Points with a NaN coordinate are ignored.
/// O(n log n): sort by `x` (then `y`), then sweep keeping the lowest `y` so far.
pub fn front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| !points[i].0.is_nan() && !points[i].1.is_nan())
        .collect();
    idx.sort_by(|&a, &b| {
        let (pa, pb) = (points[a], points[b]);
        pa.0.total_cmp(&pb.0).then(pa.1.total_cmp(&pb.1))
    });
    let mut out = Vec::new();
    let mut best_y = f64::INFINITY;
    let mut last: Option<(f64, f64)> = None;
    for i in idx {
        let p = points[i];
        if p.1 < best_y || last == Some(p) {
            out.push(i);
            best_y = best_y.min(p.1);
            last = Some(p);
        }
    }
    out
}

/// Keeps the front of a stream of points without holding the stream: insert points one
/// at a time; the front so far is kept (it is small for real trade-offs).
#[derive(Debug, Clone, Default)]
pub struct StreamingFront {
    points: Vec<(f64, f64, usize)>,
}

impl StreamingFront {
    /// An empty front.
    pub fn new() -> Self {
        Self::default()
    }

    /// Offer point `(x, y)` with identifier `id`.
    pub fn push(&mut self, x: f64, y: f64, id: usize) {
        if x.is_nan() || y.is_nan() {
            return;
        }
        let dominated = self
            .points
            .iter()
            .any(|&(a, b, _)| a <= x && b <= y && (a < x || b < y));
        if dominated {
            return;
        }
        self.points
            .retain(|&(a, b, _)| !(x <= a && y <= b && (x < a || y < b)));
        self.points.push((x, y, id));
    }

    /// The front, by increasing `x`, as `(x, y, id)`.
    pub fn into_sorted(mut self) -> Vec<(f64, f64, usize)> {
        self.points.sort_by(|a, b| {
            a.0.total_cmp(&b.0)
                .then(a.1.total_cmp(&b.1))
                .then(a.2.cmp(&b.2))
        });
        self.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_of_a_hand_made_set() {
        // 0 (1,5), 1 (2,3), 2 (3,4) dominated by 1, 3 (4,1), 4 (5,1) dominated by 3,
        // 5 (2,3) a duplicate of 1, 6 (0.5, 9), 7 (3, 3) dominated by 1, 8 NaN.
        let p = [
            (1.0, 5.0),
            (2.0, 3.0),
            (3.0, 4.0),
            (4.0, 1.0),
            (5.0, 1.0),
            (2.0, 3.0),
            (0.5, 9.0),
            (3.0, 3.0),
            (f64::NAN, 0.0),
        ];
        let mut f = front(&p);
        assert_eq!(f, vec![6, 0, 1, 5, 3]);
        let mut s = StreamingFront::new();
        for (i, &(x, y)) in p.iter().enumerate() {
            s.push(x, y, i);
        }
        let mut g: Vec<usize> = s.into_sorted().into_iter().map(|t| t.2).collect();
        f.sort_unstable();
        g.sort_unstable();
        assert_eq!(f, g);
    }

    #[test]
    fn front_matches_brute_force_on_a_pseudo_random_cloud() {
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            (state >> 33) as f64 / (1u64 << 31) as f64
        };
        let p: Vec<(f64, f64)> = (0..400).map(|_| (next(), next())).collect();
        let brute: Vec<usize> = (0..p.len())
            .filter(|&i| {
                !p.iter()
                    .any(|q| q.0 <= p[i].0 && q.1 <= p[i].1 && (q.0 < p[i].0 || q.1 < p[i].1))
            })
            .collect();
        let mut f = front(&p);
        f.sort_unstable();
        assert_eq!(f, brute);
        assert!(f.len() >= 3);
    }
}
