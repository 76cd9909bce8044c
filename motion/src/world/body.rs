//! A body of the world as convex parts with its bounds, the pairs to test, and conversions.

use nalgebra::{Isometry3, Point3};

use super::{shape, Aabb, Part, Primitive, Shape, WorldError};

#[derive(Clone, Debug)]
pub(super) struct Body {
    pub(super) name: String,
    /// Owning frame; `None` for a static obstacle.
    pub(super) frame: Option<usize>,
    pub(super) parts: Vec<Part>,
    /// Bounding sphere of the body in its frame (moving bodies).
    pub(super) center: Point3<f64>,
    pub(super) radius: f64,
    /// Boxes in the base frame (static bodies): the body's and each part's.
    pub(super) aabb: Aabb,
    pub(super) part_aabbs: Vec<Aabb>,
    /// For a body of many parts (a ring), one box around them all in its frame.
    pub(super) hull: Option<Part>,
    /// Its geometry bit for bit (the frame, each part's pose, core and margin): two bodies
    /// with the same signature are the same solid in the same frame (the proof cache's key).
    pub(super) signature: Signature,
}

/// A body's geometry bit for bit, with a hash of it (computed once).
#[derive(Clone, Debug)]
pub(super) struct Signature {
    pub(super) bits: std::sync::Arc<[u64]>,
    pub(super) hash: u64,
}

impl PartialEq for Signature {
    fn eq(&self, other: &Self) -> bool {
        self.hash == other.hash
            && (std::sync::Arc::ptr_eq(&self.bits, &other.bits) || self.bits == other.bits)
    }
}

impl Eq for Signature {}

impl std::hash::Hash for Signature {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        state.write_u64(self.hash);
    }
}

impl Body {
    pub(super) fn new(
        name: &str,
        frame: Option<usize>,
        shapes: &[Shape],
    ) -> Result<Body, WorldError> {
        if shapes.is_empty() {
            return Err(WorldError::InvalidSize {
                body: name.to_string(),
                what: "number of shapes",
                value: 0.0,
            });
        }
        let parts = shapes
            .iter()
            .map(|s| Part::from_shape(name, s))
            .collect::<Result<Vec<_>, _>>()?;
        let part_aabbs: Vec<Aabb> = parts.iter().map(Aabb::of_part).collect();
        let aabb = part_aabbs
            .iter()
            .skip(1)
            .fold(part_aabbs[0], |acc, b| acc.merged(b));
        let center = nalgebra::center(&aabb.mins, &aabb.maxs);
        let radius = parts
            .iter()
            .map(|p| (p.center - center).norm() + p.radius)
            .fold(0.0, f64::max);
        let hull = if parts.len() >= 4 {
            Some(Part::from_shape(
                name,
                &Shape {
                    pose: Isometry3::translation(center.x, center.y, center.z),
                    primitive: Primitive::Cuboid {
                        half_extents: (aabb.maxs - aabb.mins) / 2.0,
                    },
                },
            )?)
        } else {
            None
        };
        Ok(Body {
            name: name.to_string(),
            frame,
            signature: signature(frame, &parts),
            parts,
            center,
            radius,
            aabb,
            part_aabbs,
            hull,
        })
    }

    /// The hull alone when there is one, else the parts.
    pub(super) fn proxies(&self) -> &[Part] {
        self.hull.as_ref().map_or(&self.parts, std::slice::from_ref)
    }

    /// Largest distance of a point of the body from its frame origin \[m\].
    pub(super) fn reach(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| p.center.coords.norm() + p.radius)
            .fold(0.0, f64::max)
    }
}

/// The geometry of a body in `frame` made of `parts`, bit for bit: the frame, and per part
/// its core's kind and sizes, its margin and its pose in the frame (everything else of a
/// body is computed from these).
fn signature(frame: Option<usize>, parts: &[Part]) -> Signature {
    use shape::Core;
    let mut v = vec![frame.map_or(u64::MAX, |f| f as u64), parts.len() as u64];
    for p in parts {
        let t = &p.local.translation.vector;
        let r = &p.local.rotation.coords;
        v.extend([t.x, t.y, t.z, r.x, r.y, r.z, r.w, p.margin].map(f64::to_bits));
        match &p.core {
            Core::Segment(s) => {
                v.push(0);
                v.extend([s.a.x, s.a.y, s.a.z, s.b.x, s.b.y, s.b.z].map(f64::to_bits));
            }
            Core::Cuboid(c) => {
                v.push(1);
                v.extend(c.half_extents.iter().map(|x| x.to_bits()));
            }
            Core::Cylinder(c) => {
                v.push(2);
                v.extend([c.half_height, c.radius].map(f64::to_bits));
            }
        }
    }
    // FNV-1a over the words (rotated, so that every bit mixes): a hash only sorts; equality compares the bits
    let hash = v.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, w| {
        (h ^ w).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(29)
    });
    Signature {
        bits: v.into(),
        hash,
    }
}

/// A pair to test: a moving body and a static or moving body.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pair {
    pub(super) a: usize,
    pub(super) b: usize,
    pub(super) clearance: f64,
}

pub(super) fn part_to_shape(p: &Part) -> Shape {
    use parry3d_f64::shape::Segment;
    use shape::Core;
    match &p.core {
        Core::Segment(Segment { a, b }) if a == b => Shape {
            pose: p.local * Isometry3::translation(a.x, a.y, a.z),
            primitive: Primitive::Sphere { radius: p.margin },
        },
        Core::Segment(s) => Shape {
            pose: p.local,
            primitive: Primitive::Capsule {
                a: s.a,
                b: s.b,
                radius: p.margin,
            },
        },
        Core::Cuboid(c) => Shape {
            pose: p.local,
            primitive: Primitive::Cuboid {
                half_extents: c.half_extents,
            },
        },
        Core::Cylinder(c) => Shape {
            // Back from parry's y axis to the description's z axis.
            pose: p.local
                * Isometry3::rotation(nalgebra::Vector3::x() * -std::f64::consts::FRAC_PI_2),
            primitive: Primitive::Cylinder {
                half_height: c.half_height,
                radius: c.radius,
            },
        },
    }
}

/// Penetration depth of two static bodies beyond a touching tolerance of 1 µm.
pub(super) fn static_overlap(a: &Body, b: &Body) -> Option<f64> {
    if a.aabb
        .sphere_gap(&nalgebra::center(&b.aabb.mins, &b.aabb.maxs), 0.0)
        > (b.aabb.maxs - b.aabb.mins).norm() / 2.0
    {
        return None;
    }
    // two solids that overlap by less than `w` along an axis are separated by a translation
    // of `w`, so their penetration depth is at most the overlap of their boxes along every
    // axis: parts whose boxes overlap by less than half the tolerance in one axis are not
    // deeper than it (half: room for the rounding of the boxes)
    let shallow = |p: &Aabb, q: &Aabb| {
        (0..3).any(|i| p.maxs[i].min(q.maxs[i]) - p.mins[i].max(q.mins[i]) < 0.5e-6)
    };
    if shallow(&a.aabb, &b.aabb) {
        return None;
    }
    let mut deepest: Option<f64> = None;
    for (pa, ba) in a.parts.iter().zip(&a.part_aabbs) {
        for (pb, bb) in b.parts.iter().zip(&b.part_aabbs) {
            if shallow(ba, bb) {
                continue;
            }
            // a lower bound on the signed distance (also below zero: the overlap along an
            // axis is at least the penetration depth) that rules out an overlap deeper than
            // the tolerance saves the exact query (stacked rings: their faces touch)
            if shape::projected_gap(pa, &pa.local, pb, &pb.local, -1e-6) >= -1e-6 {
                continue;
            }
            if let Some((d, _, _)) = pa.signed_distance(&pa.local, pb, &pb.local, 0.0) {
                if d < -1e-6 {
                    deepest = Some(deepest.map_or(-d, |x: f64| x.max(-d)));
                }
            }
        }
    }
    deepest
}
