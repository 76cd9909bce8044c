//! Checks of a URDF model beyond what the parser does: unique names, a tree without cycles, and
//! the numbers of the chain's joints within physical ranges.

use std::collections::BTreeMap;

use crate::KinematicsError;

/// Largest distance of a joint origin from its parent frame \[m\].
pub const MAX_ORIGIN_M: f64 = 100.0;
/// Largest magnitude of a revolute joint's position limit \[rad\] (two turns either way).
pub const MAX_REVOLUTE_LIMIT_RAD: f64 = 4.0 * std::f64::consts::PI;
/// Largest magnitude of a prismatic joint's position limit \[m\].
pub const MAX_PRISMATIC_LIMIT_M: f64 = 100.0;

/// Every joint and link name appears once.
pub(crate) fn unique_names(robot: &urdf_rs::Robot) -> Result<(), KinematicsError> {
    let mut count: BTreeMap<(&'static str, &str), usize> = BTreeMap::new();
    for j in &robot.joints {
        *count.entry(("joint", j.name.as_str())).or_default() += 1;
    }
    for l in &robot.links {
        *count.entry(("link", l.name.as_str())).or_default() += 1;
    }
    match count.into_iter().find(|(_, n)| *n > 1) {
        Some(((kind, name), n)) => Err(KinematicsError::DuplicateName {
            kind,
            name: name.to_string(),
            count: n,
        }),
        None => Ok(()),
    }
}

/// Going from child to parent ends at a root from every link (no cycle); each link has at most
/// one parent (checked before).
pub(crate) fn no_cycles(robot: &urdf_rs::Robot) -> Result<(), KinematicsError> {
    let parent: BTreeMap<&str, (&str, &str)> = robot
        .joints
        .iter()
        .map(|j| {
            (
                j.child.link.as_str(),
                (j.parent.link.as_str(), j.name.as_str()),
            )
        })
        .collect();
    for start in parent.keys() {
        let mut link = *start;
        let mut seen = vec![link];
        while let Some(&(up, joint)) = parent.get(link) {
            if seen.contains(&up) {
                return Err(KinematicsError::Cycle {
                    link: up.to_string(),
                    joint: joint.to_string(),
                });
            }
            seen.push(up);
            link = up;
        }
    }
    Ok(())
}

fn out_of_range(
    joint: &str,
    field: &'static str,
    value: f64,
    expected: &'static str,
) -> KinematicsError {
    if value.is_finite() {
        KinematicsError::OutOfRange {
            joint: joint.to_string(),
            field,
            value,
            expected,
        }
    } else {
        KinematicsError::NonFiniteUrdfValue {
            joint: joint.to_string(),
            field,
            value,
        }
    }
}

/// The origin of a joint of the chain: finite, within [`MAX_ORIGIN_M`], angles finite.
pub(crate) fn origin_in_range(j: &urdf_rs::Joint) -> Result<(), KinematicsError> {
    for (field, v) in [
        ("origin xyz x", j.origin.xyz.0[0]),
        ("origin xyz y", j.origin.xyz.0[1]),
        ("origin xyz z", j.origin.xyz.0[2]),
    ] {
        if !(..=MAX_ORIGIN_M).contains(&v.abs()) {
            return Err(out_of_range(&j.name, field, v, "|value| ≤ 100 m"));
        }
    }
    for (field, v) in [
        ("origin rpy roll", j.origin.rpy.0[0]),
        ("origin rpy pitch", j.origin.rpy.0[1]),
        ("origin rpy yaw", j.origin.rpy.0[2]),
    ] {
        if !(..=100.0).contains(&v.abs()) {
            return Err(out_of_range(&j.name, field, v, "|value| ≤ 100 rad"));
        }
    }
    Ok(())
}

/// The `<limit>` of a moving, non-continuous joint of the chain: present, finite, within range,
/// with a positive speed.
pub(crate) fn limit_in_range(j: &urdf_rs::Joint, prismatic: bool) -> Result<(), KinematicsError> {
    let l = &j.limit;
    // urdf-rs fills a missing tag with zeros; `velocity` is required in a tag that is there.
    if l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0 {
        return Err(KinematicsError::MissingLimit {
            joint: j.name.clone(),
        });
    }
    let (max, expected) = if prismatic {
        (MAX_PRISMATIC_LIMIT_M, "|value| ≤ 100 m")
    } else {
        (MAX_REVOLUTE_LIMIT_RAD, "|value| ≤ 4π rad (two turns)")
    };
    for (field, v) in [("limit lower", l.lower), ("limit upper", l.upper)] {
        if !(..=max).contains(&v.abs()) {
            return Err(out_of_range(&j.name, field, v, expected));
        }
    }
    if !(l.velocity.is_finite() && l.velocity > 0.0) {
        return Err(out_of_range(
            &j.name,
            "limit velocity",
            l.velocity,
            "a positive speed",
        ));
    }
    Ok(())
}
