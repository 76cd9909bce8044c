//! A coarser polyline through some vertices of a fine one, with a bound on how far the fine
//! polyline strays from it, so that a proof along the coarse one covers the fine one.
//!
//! A coarse segment from vertex `a` to vertex `b` of the fine path stands for the fine
//! vertices between: vertex `i` is matched with the coarse segment's state at the fraction
//! `t_i = (i − a)/(b − a)`, and `d_j` is the largest `|v_i,j − c_j(t_i)|` over them. A state of
//! the fine segment from `v_i` to `v_{i+1}`, `(1 − s) v_i + s v_{i+1}`, is then within
//! `(1 − s) d_i + s d_{i+1} ≤ d` (per joint) of `(1 − s) c(t_i) + s c(t_{i+1})`, which is the
//! coarse segment's state at `(1 − s) t_i + s t_{i+1}` (the segment is affine in `t`): every
//! state of the fine polyline, not only its vertices, is within the slack of a state of the
//! coarse one. [`CollisionWorld::certify_path_within`](super::CollisionWorld::certify_path_within)
//! proves every state within a slack of a segment free.

use super::Joints;

/// The vertices a coarser polyline through `path` keeps (indices into `path`: the first, the
/// last, and greedily as few as possible between, each coarse segment spanning at most
/// `max_run` fine segments and no fine vertex further than `tolerance` \[rad\] in any joint from
/// the coarse segment's state at its fraction of the way), and the slack: per joint, the
/// largest such distance over the whole path \[rad\] (at most `tolerance`; 0 for a path that
/// the coarse one follows exactly). Every state of `path` is within the slack, joint by joint,
/// of a state of the coarse polyline (the module docs). A path of fewer than two vertices is
/// kept whole.
pub fn coarse_polyline(path: &[Joints], tolerance: f64, max_run: usize) -> (Vec<usize>, Joints) {
    let mut slack = [0.0; 6];
    let n = path.len();
    if n < 2 {
        return ((0..n).collect(), slack);
    }
    // per joint, the largest distance of the vertices between `a` and `b` from the chord
    let deviation = |a: usize, b: usize| -> Joints {
        let mut d = [0.0f64; 6];
        for i in a + 1..b {
            let t = (i - a) as f64 / (b - a) as f64;
            for j in 0..6 {
                let chord = path[a][j] + t * (path[b][j] - path[a][j]);
                d[j] = d[j].max((path[i][j] - chord).abs());
            }
        }
        d
    };
    let mut kept = vec![0];
    let mut a = 0;
    while a < n - 1 {
        let mut b = a + 1;
        let mut dev = [0.0; 6];
        while b < n - 1 && b + 1 - a <= max_run.max(1) {
            let d = deviation(a, b + 1);
            if d.iter().any(|x| *x > tolerance) {
                break;
            }
            b += 1;
            dev = d;
        }
        for j in 0..6 {
            slack[j] = f64::max(slack[j], dev[j]);
        }
        kept.push(b);
        a = b;
    }
    (kept, slack)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_state_of_a_bent_path_is_within_the_slack_of_the_coarse_one() {
        // a bent path: joint 0 straight, joint 1 a parabola, joint 2 a kink
        let path: Vec<Joints> = (0..=40)
            .map(|i| {
                let x = i as f64 / 40.0;
                [
                    x,
                    0.01 * x * x,
                    if i < 20 { 0.0 } else { 1e-3 * (i - 20) as f64 },
                    0.0,
                    0.0,
                    0.0,
                ]
            })
            .collect();
        let (kept, slack) = coarse_polyline(&path, 1e-4, 16);
        assert_eq!((kept[0], *kept.last().unwrap()), (0, 40));
        assert!(kept.len() > 3 && kept.len() < 20, "{kept:?}");
        assert!(kept.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= 16));
        assert!(
            slack.iter().all(|s| *s <= 1e-4) && slack[1] > 0.0,
            "{slack:?}"
        );
        // each fine state (vertices and midpoints) near the coarse state at its fraction
        for w in kept.windows(2) {
            let (a, b) = (w[0], w[1]);
            for h in 2 * a..=2 * b {
                let i = h as f64 / 2.0;
                let t = (i - a as f64) / (b - a) as f64;
                let (lo, hi) = (h / 2, h.div_ceil(2));
                for j in 0..6 {
                    let fine = 0.5 * (path[lo][j] + path[hi][j]);
                    let coarse = path[a][j] + t * (path[b][j] - path[a][j]);
                    assert!((fine - coarse).abs() <= slack[j] + 1e-15, "{h} {j}");
                }
            }
        }
        // a straight path: one segment per run, no slack
        let line: Vec<Joints> = (0..=40).map(|i| [i as f64 * 0.01; 6]).collect();
        let (kept, slack) = coarse_polyline(&line, 1e-9, 16);
        assert_eq!(kept, vec![0, 16, 32, 40]);
        assert!(slack.iter().all(|s| *s < 1e-12));
        assert_eq!(coarse_polyline(&line[..1], 1e-9, 16).0, vec![0]);
    }
}

#[cfg(test)]
mod proof_tests {
    use super::*;
    use crate::world::box_proof::{wall_world, Q};

    #[test]
    fn a_proof_within_a_slack_covers_the_fine_path_and_refuses_a_state_the_chord_misses() {
        let w = wall_world();
        let q0 = Q;
        let mut q2 = Q;
        q2[0] += 0.05;
        let mid: Joints = std::array::from_fn(|j| 0.5 * (q0[j] + q2[j]));
        // the fine path's middle point pushed (by one joint) into the wall, between two
        // vertices a coarse polyline keeps
        let (joint, q1) = (1..3)
            .flat_map(|j| (1..=60).flat_map(move |s| [(j, 0.01 * s as f64), (j, -0.01 * s as f64)]))
            .map(|(j, d)| {
                let mut q = mid;
                q[j] += d;
                (j, q)
            })
            .find(|(_, q)| !w.is_free(q))
            .expect("a bend of the path into the wall");
        let fine = [q0, q1, q2];
        let (kept, slack) = coarse_polyline(&fine, 1.0, 16);
        assert_eq!(kept, vec![0, 2]);
        assert!((slack[joint] - (q1[joint] - mid[joint]).abs()).abs() < 1e-12);
        let coarse = [q0, q2];
        // the chord alone is proven free: a proof along it without the slack misses q1 ...
        let mut c = crate::world::PairCertificates::default();
        assert!(w.certify_path(&mut c, &coarse, 0).unwrap());
        // ... the fine path is not proven, and neither is the chord within the slack
        let mut c = crate::world::PairCertificates::default();
        assert!(!(0..2).all(|k| w.certify_path(&mut c, &fine, k).unwrap()));
        let mut c = crate::world::PairCertificates::default();
        assert!(!w.certify_path_within(&mut c, &coarse, 0, &slack).unwrap());
        // a small slack is proven, and every state tried within it is free
        let small = [2e-3; 6];
        let mut c = crate::world::PairCertificates::default();
        assert!(w.certify_path_within(&mut c, &coarse, 0, &small).unwrap());
        for t in [0.0, 0.3, 0.5, 1.0] {
            for k in 0..64u32 {
                let q: Joints = std::array::from_fn(|j| {
                    q0[j] + t * (q2[j] - q0[j]) + if k >> j & 1 == 1 { small[j] } else { -small[j] }
                });
                assert!(w.is_free(&q), "{t} {k}");
            }
        }
        assert!(w
            .certify_path_within(&mut c, &coarse, 0, &[-1e-3; 6])
            .is_err());
    }
}
