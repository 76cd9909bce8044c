//! Checks against the ROS-Industrial reference description in `../shared/reference`: forward
//! kinematics of every frame, and the collision geometry enclosing every vertex of the reference
//! collision meshes.

use std::path::{Path, PathBuf};

use kinematics::Chain;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robots::Robot;

fn reference_dir() -> Option<PathBuf> {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/reference/kuka_kr6r900sixx"
    ));
    if dir.join("kr6r900sixx.urdf").is_file() {
        Some(dir.to_path_buf())
    } else {
        println!(
            "SKIPPED: {} is absent (the repository is not beside shared/)",
            dir.display()
        );
        None
    }
}

#[test]
fn forward_kinematics_matches_the_reference_urdf_to_1e9() {
    let Some(dir) = reference_dir() else { return };
    let reference =
        Chain::from_urdf_file(dir.join("kr6r900sixx.urdf"), "base_link", "tool0").unwrap();
    let ours = Robot::agilus().chain;
    // The same frames in the same order, the same limits.
    assert_eq!(reference.frame_names(), ours.frame_names());
    for i in 0..6 {
        assert!((reference.lower_limits()[i] - ours.lower_limits()[i]).abs() < 1e-12);
        assert!((reference.upper_limits()[i] - ours.upper_limits()[i]).abs() < 1e-12);
        assert!((reference.velocity_limits()[i] - ours.velocity_limits()[i]).abs() < 1e-12);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    let (mut worst_m, mut worst_rad) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let q: Vec<f64> = (0..6)
            .map(|i| rng.gen_range(ours.lower_limits()[i]..=ours.upper_limits()[i]))
            .collect();
        reference.frames(&q, &mut fa);
        ours.frames(&q, &mut fb);
        for (a, b) in fa.iter().zip(&fb) {
            worst_m = worst_m.max((a.translation.vector - b.translation.vector).norm());
            worst_rad = worst_rad.max(a.rotation.angle_to(&b.rotation));
        }
    }
    println!("FK against the reference URDF, 2000 configurations × 9 frames: worst {worst_m:.2e} m, {worst_rad:.2e} rad");
    assert!(worst_m < 1e-9 && worst_rad < 1e-9);
}

/// Vertices of a binary or ASCII STL file [file units].
fn read_stl(path: &Path) -> Vec<Point3<f64>> {
    let bytes = std::fs::read(path).unwrap();
    let binary_len = |n: usize| 84 + 50 * n;
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == binary_len(n) {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let o = 84 + 50 * t + 12;
                for v in 0..3 {
                    let f = |k: usize| {
                        let s = o + 12 * v + 4 * k;
                        f32::from_le_bytes([bytes[s], bytes[s + 1], bytes[s + 2], bytes[s + 3]])
                            as f64
                    };
                    out.push(Point3::new(f(0), f(1), f(2)));
                }
            }
            return out;
        }
    }
    let text = String::from_utf8_lossy(&bytes);
    text.lines()
        .filter_map(|l| l.trim().strip_prefix("vertex"))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            Point3::new(v[0], v[1], v[2])
        })
        .collect()
}

fn pose(o: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(o.xyz.0)),
        UnitQuaternion::from_euler_angles(o.rpy.0[0], o.rpy.0[1], o.rpy.0[2]),
    )
}

#[test]
fn collision_geometry_encloses_every_vertex_of_the_reference_meshes() {
    let Some(dir) = reference_dir() else { return };
    let urdf = urdf_rs::read_file(dir.join("kr6r900sixx.urdf")).unwrap();
    let robot = Robot::agilus();
    let mut checked = 0;
    for link in &urdf.links {
        for col in &link.collision {
            let urdf_rs::Geometry::Mesh { filename, scale } = &col.geometry else {
                continue;
            };
            let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
            let file = dir.join(filename.trim_start_matches("package://"));
            // Mesh vertices → link frame via the collision origin.
            let origin = pose(&col.origin);
            let vertices: Vec<Point3<f64>> = read_stl(&file)
                .into_iter()
                .map(|p| origin * Point3::new(p.x * scale[0], p.y * scale[1], p.z * scale[2]))
                .collect();
            let geometry = robot
                .links
                .iter()
                .find(|g| g.link == link.name)
                .unwrap_or_else(|| panic!("no collision geometry for {}", link.name));
            let mut margin = f64::INFINITY;
            let mut worst = Point3::origin();
            for p in &vertices {
                let depth = geometry
                    .shapes
                    .iter()
                    .map(|s| s.depth(p))
                    .fold(f64::NEG_INFINITY, f64::max);
                if depth < margin {
                    margin = depth;
                    worst = *p;
                }
            }
            let (lo, hi) = vertices.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
            );
            // The bounding box grown by the 4 mm margin the shapes keep.
            let bbox = (hi - lo).add_scalar(0.008).product();
            let volume: f64 = geometry.shapes.iter().map(|s| s.volume()).sum();
            println!(
                "{:10} {:6} vertices, {} shapes: smallest margin {:5.2} mm; shapes {:.2} L = {:.2} × the mesh's bounding box grown by 4 mm",
                link.name,
                vertices.len(),
                geometry.shapes.len(),
                margin * 1000.0,
                volume * 1000.0,
                volume / bbox
            );
            assert!(
                margin > 0.0005,
                "{}: vertex {worst:?} is {:.2} mm outside",
                link.name,
                -margin * 1000.0
            );
            // Not grossly oversized: no more than 1.3 times that box.
            assert!(
                volume < 1.3 * bbox,
                "{}: {volume} vs bbox {bbox}",
                link.name
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 7, "every link mesh checked");
}
