//! Bidirectional RRT-Connect.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::{lerp, PlanOptions, PlanStats};
use crate::world::{CollisionWorld, Joints};

struct Tree {
    nodes: Vec<Joints>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: Joints) -> Tree {
        Tree {
            nodes: vec![root],
            parents: vec![0],
        }
    }

    fn nearest(&self, world: &CollisionWorld, q: &Joints) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = world.displacement_bound(n, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    fn branch(&self, mut i: usize) -> Vec<Joints> {
        let mut out = vec![self.nodes[i]];
        while i != 0 {
            i = self.parents[i];
            out.push(self.nodes[i]);
        }
        out
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

fn extend(
    world: &CollisionWorld,
    tree: &mut Tree,
    target: &Joints,
    options: &PlanOptions,
    stats: &mut PlanStats,
) -> Extend {
    let near = tree.nearest(world, target);
    let from = tree.nodes[near];
    let d = world.displacement_bound(&from, target);
    let (to, reached) = if d <= options.step {
        (*target, true)
    } else {
        (lerp(&from, target, options.step / d), false)
    };
    stats.iterations += 1;
    if !world.motion_free(
        &from,
        &to,
        options.resolution,
        false,
        &mut stats.collision_checks,
    ) {
        return Extend::Trapped;
    }
    tree.nodes.push(to);
    tree.parents.push(near);
    let i = tree.nodes.len() - 1;
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// Grows trees from both ends until they connect; the path from start to goal.
pub(super) fn connect(
    world: &CollisionWorld,
    start: &Joints,
    goal: &Joints,
    options: &PlanOptions,
    rng: &mut ChaCha8Rng,
    stats: &mut PlanStats,
) -> Option<Vec<Joints>> {
    let lower = world.lower_limits();
    let upper = world.upper_limits();
    let mut a = Tree::new(*start);
    let mut b = Tree::new(*goal);
    let mut a_is_start = true;
    while stats.iterations < options.max_iterations {
        let sample: Joints = std::array::from_fn(|j| rng.gen_range(lower[j]..=upper[j]));
        if let Extend::Advanced(i) | Extend::Reached(i) =
            extend(world, &mut a, &sample, options, stats)
        {
            let target = a.nodes[i];
            loop {
                match extend(world, &mut b, &target, options, stats) {
                    Extend::Advanced(_) if stats.iterations < options.max_iterations => continue,
                    Extend::Reached(j) => {
                        stats.nodes = a.nodes.len() + b.nodes.len();
                        let mut from_a = a.branch(i);
                        from_a.reverse();
                        let from_b = b.branch(j);
                        from_a.extend_from_slice(&from_b[1..]);
                        if !a_is_start {
                            from_a.reverse();
                        }
                        return Some(from_a);
                    }
                    _ => break,
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    stats.nodes = a.nodes.len() + b.nodes.len();
    None
}
