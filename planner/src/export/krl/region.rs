//! The corner regions of the check (see [`check`](super::check)): a region `{a + b − P}` of
//! an approximated corner proven free by subdivision, each part within a box of joint values
//! around its centre.

use super::check::CheckError;
use crate::export::Joints;

/// Most parts a corner region is cut into before it counts as not proven.
const MAX_PARTS: usize = 4000;

/// The value of a polyline at parameter `u` ∈ \[0, 1\] (uniform over its segments).
pub fn at(poly: &[Joints], u: f64) -> Joints {
    let n = poly.len() - 1;
    if n == 0 {
        return poly[0];
    }
    let x = (u * n as f64).clamp(0.0, n as f64);
    let i = (x.floor() as usize).min(n - 1);
    let f = x - i as f64;
    std::array::from_fn(|j| poly[i][j] + f * (poly[i + 1][j] - poly[i][j]))
}

/// Per axis, how far the polyline strays from its value at `uc` over `[u0, u1]`.
pub fn spread(poly: &[Joints], u0: f64, u1: f64, uc: f64) -> Joints {
    let c = at(poly, uc);
    let n = (poly.len() - 1).max(1) as f64;
    let mut out = [0.0; 6];
    let mut visit = |q: Joints| {
        for j in 0..6 {
            out[j] = f64::max(out[j], (q[j] - c[j]).abs());
        }
    };
    visit(at(poly, u0));
    visit(at(poly, u1));
    let (i0, i1) = ((u0 * n).ceil() as usize, (u1 * n).floor() as usize);
    for q in poly.iter().take(i1 + 1).skip(i0) {
        visit(*q);
    }
    out
}

/// Whether every state `a + b − p` (`a` on `inc`, `b` on `out`) is free in `world` with its
/// clearances; `cache` keeps the pairs proven on each box (a corner that recurs past the same
/// bodies is proven by the same boxes).
pub fn region_free(
    world: &motion::world::CollisionWorld,
    cache: &mut motion::world::ProofCache,
    inc: &[Joints],
    out: &[Joints],
    p: &Joints,
    resolution: f64,
) -> Result<bool, CheckError> {
    let reach = world.joint_reach();
    // each part with the number of the pairs before which every pair is proven on its
    // states (by a box of a part it was cut from: its states are among that part's)
    let mut stack = vec![(0.0, 1.0, 0.0, 1.0, 0)];
    let mut parts = 0;
    while let Some((u0, u1, v0, v1, proven)) = stack.pop() {
        parts += 1;
        if parts > MAX_PARTS {
            return Ok(false);
        }
        let (uc, vc) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
        let (a, b) = (at(inc, uc), at(out, vc));
        let q: Joints = std::array::from_fn(|j| a[j] + b[j] - p[j]);
        let (sa, sb) = (spread(inc, u0, u1, uc), spread(out, v0, v1, vc));
        let ba: f64 = (0..6).map(|j| sa[j] * reach[j]).sum();
        let bb: f64 = (0..6).map(|j| sb[j] * reach[j]).sum();
        let bound = ba + bb;
        // every state of the part is within `sa + sb` of its centre, axis by axis: proven
        // free when at the centre each pair is further apart than its clearance plus how far
        // its bodies can approach within that box (`box_free`); proven so, the centre is free
        // too, and the collision test is only needed where the box is not proven; the pairs
        // the box proves before the first it does not are proven on the part's states, its
        // centre and the parts cut from it among them
        let box_spread: Joints = std::array::from_fn(|j| sa[j] + sb[j]);
        let mut proven = proven;
        if bound > resolution {
            match world.box_unproven_cached(cache, &q, &box_spread, proven)? {
                None => continue,
                Some(first) => proven = first,
            }
        }
        // the centre alone: a box of no spread (the same test as `in_collision`)
        if world
            .box_unproven_cached(cache, &q, &[0.0; 6], proven)?
            .is_some()
        {
            return Ok(false);
        }
        if bound <= resolution {
            continue;
        }
        if ba >= bb {
            stack.push((u0, uc, v0, v1, proven));
            stack.push((uc, u1, v0, v1, proven));
        } else {
            stack.push((u0, u1, v0, vc, proven));
            stack.push((u0, u1, vc, v1, proven));
        }
    }
    Ok(true)
}
