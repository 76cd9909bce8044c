//! Benchmarks: forward kinematics to the TCP, analytic IK with all solutions (ours and
//! rs-opw-kinematics on the same poses), and numeric IK.
//!
//! `cargo bench -p kinematics --bench kinematics -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use kinematics::{Chain, Joints, NumericIkOptions, Opw};
use nalgebra::{Isometry3, Translation3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

const AGILUS: &str = include_str!("../../robots/src/agilus/agilus.urdf");
const HOME: Joints = [
    0.0,
    -std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
    0.0,
    0.5,
    0.0,
];

fn configurations(n: usize) -> Vec<Joints> {
    let opw = Opw::kuka_kr6_r900_sixx();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..n)
        .map(|_| std::array::from_fn(|i| rng.gen_range(opw.lower[i]..=opw.upper[i])))
        .collect()
}

fn theirs(opw: &Opw) -> OPWKinematics {
    OPWKinematics::new(Parameters {
        a1: opw.a1,
        a2: opw.a2,
        b: opw.b,
        c1: opw.c1,
        c2: opw.c2,
        c3: opw.c3,
        c4: opw.c4,
        offsets: opw.offsets,
        sign_corrections: opw.sign_corrections,
        dof: 6,
    })
}

fn to_pose(p: &Isometry3<f64>) -> Pose {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    Pose::from_parts(
        DVec3::new(t.x, t.y, t.z),
        DQuat::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

/// CPU time of this thread [ns] (from /proc; wall-clock benches are inflated on a shared,
/// loaded machine, CPU time much less so).
fn cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Median over 11 rounds of the CPU time per call of `f` over `n` calls [ns] (the kernel updates
/// the figure at scheduler ticks: keep a round well above 10 ms).
fn cpu_per_call(n: usize, mut f: impl FnMut(usize)) -> Option<f64> {
    let mut rounds = Vec::new();
    for _ in 0..11 {
        let t0 = cpu_ns()?;
        for k in 0..n {
            f(k);
        }
        rounds.push((cpu_ns()? - t0) as f64 / n as f64);
    }
    rounds.sort_by(f64::total_cmp);
    Some(rounds[5])
}

/// The robots and the 1024 configurations and poses every benchmark uses.
struct Data {
    chain: Chain,
    tool: Isometry3<f64>,
    opw: Opw,
    rs: OPWKinematics,
    qs: Vec<Joints>,
    poses: Vec<Isometry3<f64>>,
    rs_poses: Vec<Pose>,
}

fn data() -> Data {
    let chain = Chain::from_urdf_str(AGILUS, "base_link", "tool0").unwrap();
    let tool = Isometry3::from(Translation3::new(0.0, 0.0, 0.11));
    let opw = Opw::kuka_kr6_r900_sixx();
    let rs = theirs(&opw);
    let qs = configurations(1024);
    let poses: Vec<Isometry3<f64>> = qs.iter().map(|q| chain.forward(q)).collect();
    let rs_poses: Vec<Pose> = poses.iter().map(to_pose).collect();

    Data {
        chain,
        tool,
        opw,
        rs,
        qs,
        poses,
        rs_poses,
    }
}

/// Checks that both libraries agree and prints the solution counts and CPU times per call.
fn compare(d: &Data) {
    let Data {
        chain,
        tool,
        opw,
        rs,
        qs,
        poses,
        rs_poses,
    } = d;
    // Both libraries agree on the forward kinematics with these parameters.
    for q in qs.iter().take(50) {
        let a = chain.forward(q);
        let b = rs.forward(q);
        let d = (DVec3::new(a.translation.x, a.translation.y, a.translation.z) - b.translation)
            .length();
        assert!(d < 1e-12, "rs-opw-kinematics disagrees by {d} m");
    }
    let ours_n: usize = poses.iter().map(|p| opw.inverse(p).len()).sum();
    let theirs_n: usize = rs_poses.iter().map(|p| rs.inverse(p).len()).sum();
    println!(
        "solutions per pose: ours {:.2} (within limits, with ±2π copies), rs-opw-kinematics {:.2} (no limits, no copies)",
        ours_n as f64 / poses.len() as f64,
        theirs_n as f64 / poses.len() as f64
    );

    // CPU time per call, median of 11 rounds.
    let fk = cpu_per_call(500_000, |k| {
        black_box(chain.forward(black_box(&qs[k & 1023])) * tool);
    });
    let rs_fk = cpu_per_call(500_000, |k| {
        black_box(rs.forward(black_box(&qs[k & 1023])));
    });
    let ik = cpu_per_call(50_000, |k| {
        black_box(opw.inverse(black_box(&poses[k & 1023])));
    });
    let rs_ik = cpu_per_call(50_000, |k| {
        black_box(rs.inverse(black_box(&rs_poses[k & 1023])));
    });
    if let (Some(fk), Some(rs_fk), Some(ik), Some(rs_ik)) = (fk, rs_fk, ik, rs_ik) {
        println!(
            "CPU time per call: FK to TCP {fk:.0} ns (rs-opw-kinematics {rs_fk:.0} ns, ratio {:.2}); \
             IK all solutions {ik:.0} ns (rs-opw-kinematics {rs_ik:.0} ns, ratio {:.2})",
            fk / rs_fk,
            ik / rs_ik
        );
    }
}

/// Forward kinematics and analytic IK with all solutions, ours and rs-opw-kinematics.
fn analytic(c: &mut Criterion, d: &Data) {
    let Data {
        chain,
        tool,
        opw,
        rs,
        qs,
        poses,
        rs_poses,
    } = d;
    let mut g = c.benchmark_group("fk");
    let mut i = 0;
    g.bench_function("chain_to_tcp", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(chain.forward(black_box(&qs[i])) * tool)
        })
    });
    g.bench_function("opw_to_tool0", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(opw.forward(black_box(&qs[i])))
        })
    });
    g.bench_function("rs_opw_kinematics", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(rs.forward(black_box(&qs[i])))
        })
    });
    let mut frames = Vec::with_capacity(9);
    g.bench_function("chain_all_frames", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            chain.frames(black_box(&qs[i]), &mut frames);
            black_box(&frames);
        })
    });
    g.bench_function("chain_jacobian", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(chain.jacobian(black_box(&qs[i])))
        })
    });
    g.finish();

    let mut g = c.benchmark_group("ik_all_solutions");
    g.bench_function("ours", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(opw.inverse(black_box(&poses[i])))
        })
    });
    g.bench_function("rs_opw_kinematics", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(rs.inverse(black_box(&rs_poses[i])))
        })
    });
    g.finish();
}

/// Numeric IK from HOME: the median over poses, then the criterion figure.
fn numeric(c: &mut Criterion, d: &Data) {
    let Data { chain, poses, .. } = d;
    let mut i = 0;
    // The median over poses of one numeric IK call, from HOME.
    let options = NumericIkOptions::default();
    let mut times: Vec<f64> = Vec::with_capacity(1000);
    let mut iterations: Vec<usize> = Vec::with_capacity(1000);
    for p in poses.iter().take(1000) {
        let t = Instant::now();
        let r = chain.inverse_numeric(p, &HOME, &options).unwrap();
        times.push(t.elapsed().as_secs_f64());
        iterations.push(r.iterations);
    }
    times.sort_by(f64::total_cmp);
    iterations.sort_unstable();
    println!(
        "numeric IK over 1000 poses: median {:.1} µs, 90th percentile {:.1} µs, median iterations {}",
        times[500] * 1e6,
        times[900] * 1e6,
        iterations[500]
    );
    let mut g = c.benchmark_group("ik_numeric");
    g.bench_function("from_home_mean_over_poses", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(
                chain
                    .inverse_numeric(black_box(&poses[i]), &HOME, &options)
                    .unwrap(),
            )
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let d = data();
    compare(&d);
    analytic(c, &d);
    numeric(c, &d);
}

criterion_group!(kinematics_benches, benches);
criterion_main!(kinematics_benches);
