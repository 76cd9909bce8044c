//! The server against the controller simulator, on 127.0.0.1: complete streams, refused
//! starts, dropped datagrams, lost replies, garbage, refused trajectories. Every test is
//! bounded (the simulator's cycle count, the server's timeouts).

mod support;

use std::time::Duration;

use rsi::{
    Axes, Cycle, End, Limits, Mode, Quantity, Server, ServerOptions, StreamError, Summary,
    Trajectory, TrajectoryError,
};
use support::sim::{self, SimOptions, SimRecord};

/// The KR 6 R900 sixx's limits (acceleration: twice the speed per second).
fn agilus() -> Limits {
    let max_velocity = [360.0, 300.0, 360.0, 381.0, 388.0, 615.0].map(|d: f64| d.to_radians());
    Limits {
        lower: [-170.0, -190.0, -120.0, -185.0, -120.0, -350.0].map(|d: f64| d.to_radians()),
        upper: [170.0, 45.0, 156.0, 185.0, 120.0, 350.0].map(|d: f64| d.to_radians()),
        max_velocity,
        max_acceleration: max_velocity.map(|v| 2.0 * v),
    }
}

const START: Axes = [0.1, -1.5, 1.4, 0.0, 0.6, -0.2];

/// A cosine move of every axis over `seconds`, sampled at `cycle`, at rest at both ends.
fn cosine_move(seconds: f64, cycle: Cycle) -> Trajectory {
    let dt = cycle.period();
    let n = (seconds / dt).round() as usize;
    let amplitude = [0.5, 0.3, -0.4, 0.8, -0.5, 1.0];
    let positions = (0..=n)
        .map(|k| {
            let s = 0.5 * (1.0 - (std::f64::consts::PI * k as f64 / n as f64).cos());
            let mut q = START;
            for axis in 0..6 {
                q[axis] += amplitude[axis] * s;
            }
            q
        })
        .collect();
    Trajectory {
        times: (0..=n).map(|k| k as f64 * dt).collect(),
        positions,
        limits: agilus(),
    }
}

fn options() -> ServerOptions {
    ServerOptions {
        listen: "127.0.0.1:0".parse().unwrap(),
        first_datagram_timeout: Duration::from_secs(10),
        session_timeout: Duration::from_millis(300),
        settle: Duration::from_millis(40),
        max_hold: Duration::from_secs(5),
        late_after: Some(Duration::from_millis(200)),
        ..ServerOptions::default()
    }
}

/// Runs a server with `options` and a simulator shaped by `shape`.
fn stream(
    trajectory: &Trajectory,
    options: ServerOptions,
    start: Axes,
    shape: impl FnOnce(&mut SimOptions),
) -> (Result<Summary, StreamError>, SimRecord) {
    let server = Server::spawn(trajectory.clone(), options.clone()).unwrap();
    let mut sim = SimOptions::new(server.local_addr(), start);
    sim.mode = options.mode;
    sim.max_cycles = trajectory.positions.len() + 400;
    shape(&mut sim);
    let record = sim::spawn(sim).join().unwrap();
    (server.join(), record)
}

fn distance(a: &Axes, b: &Axes) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The simulator landed on samples 0..=last in order, then stayed on `held`.
fn assert_prefix_then_hold(record: &SimRecord, t: &Trajectory, last: usize, held: usize) {
    assert!(
        record.applied.len() > last,
        "{} applied",
        record.applied.len()
    );
    for (k, q) in record.applied.iter().enumerate() {
        let expected = &t.positions[if k <= last { k } else { held }];
        assert!(
            distance(q, expected) < 1e-6,
            "cycle {k}: {q:?} vs {expected:?}"
        );
    }
}

#[test]
fn streams_completely_and_lands_on_every_sample() {
    let t = cosine_move(1.0, Cycle::Fast);
    let n = t.positions.len();
    let (summary, record) = stream(&t, options(), START, |_| {});
    let s = summary.unwrap();
    assert_eq!(s.end, End::Complete);
    assert!(s.complete);
    assert_eq!((s.samples, s.samples_sent), (n, n));
    assert!(s.stop_sent && record.stop_at.is_some());
    assert_eq!(s.cycles as usize, record.applied.len());
    assert_eq!(s.hold_cycles as usize, s.cycles as usize - n);
    assert_eq!((s.missed_cycles, s.controller_late, s.malformed), (0, 0, 0));
    assert_eq!(s.reply_time.count, s.cycles);
    assert_prefix_then_hold(&record, &t, n - 1, n - 1);
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["end"]["kind"], "complete");
    assert!(json["reply_time"]["bands"].as_array().unwrap().len() > 5);
}

#[test]
fn relative_mode_streams_completely_too() {
    let t = cosine_move(0.6, Cycle::Fast);
    let n = t.positions.len();
    let options = ServerOptions {
        mode: Mode::Relative,
        ..options()
    };
    let (summary, record) = stream(&t, options, START, |_| {});
    assert_eq!(summary.unwrap().end, End::Complete);
    assert_prefix_then_hold(&record, &t, n - 1, n - 1);
}

#[test]
fn twelve_millisecond_cycle() {
    let t = cosine_move(1.2, Cycle::Ipo);
    let n = t.positions.len();
    let options = ServerOptions {
        cycle: Cycle::Ipo,
        ..options()
    };
    let (summary, record) = stream(&t, options, START, |sim| {
        sim.cycle = Duration::from_millis(12);
        sim.ipoc_step = 12;
    });
    let s = summary.unwrap();
    assert_eq!((s.end, s.missed_cycles), (End::Complete, 0));
    assert_prefix_then_hold(&record, &t, n - 1, n - 1);
}

#[test]
fn a_start_off_by_a_hundredth_of_a_radian_is_refused() {
    let t = cosine_move(0.6, Cycle::Fast);
    let mut start = START;
    start[2] += 0.01;
    let (summary, record) = stream(&t, options(), start, |_| {});
    match summary {
        Err(StreamError::StartRefused {
            axis, difference, ..
        }) => {
            assert_eq!(axis, "A3");
            assert!((difference - 0.01).abs() < 1e-6, "{difference}");
        }
        other => panic!("{other:?}"),
    }
    // The one reply carried no correction and Stop: the robot did not move.
    assert_eq!(record.stop_at, Some(0));
    assert!(record.applied.iter().all(|q| distance(q, &start) < 1e-6));
}

fn dropping(count: usize) {
    let t = cosine_move(0.8, Cycle::Fast);
    let (summary, record) = stream(&t, options(), START, |sim| sim.drop = Some((100, count)));
    let s = summary.unwrap();
    assert_eq!(
        s.end,
        End::Missed {
            last_sample: 99,
            missed: count as u64
        }
    );
    assert!(!s.complete);
    assert_eq!((s.samples_sent, s.missed_cycles), (100, count as u64));
    assert_eq!(s.controller_late, count as u64);
    assert!(s.stop_sent);
    // Samples 0..=99 in order, then sample 99 held: none skipped, none after.
    assert_prefix_then_hold(&record, &t, 99, 99);
    assert!(record.applied.len() > 100);
}

#[test]
fn one_dropped_datagram_holds_and_reports() {
    dropping(1);
}

#[test]
fn five_dropped_datagrams_hold_and_report() {
    dropping(5);
}

#[test]
fn fifty_dropped_datagrams_hold_and_report() {
    dropping(50);
}

#[test]
fn a_lost_reply_holds_the_sample_it_carried() {
    let t = cosine_move(0.6, Cycle::Fast);
    let (summary, record) = stream(&t, options(), START, |sim| sim.lose_replies = vec![80]);
    let s = summary.unwrap();
    assert_eq!(
        s.end,
        End::ControllerLate {
            last_sample: 80,
            late: 1
        }
    );
    assert_eq!(s.samples_sent, 81);
    // The robot missed sample 80's reply, reached 79, then got 80 from the hold: in order.
    assert_prefix_then_hold(&record, &t, 79, 80);
}

#[test]
fn malformed_and_oversized_datagrams_are_ignored_and_counted() {
    let t = cosine_move(0.6, Cycle::Fast);
    let n = t.positions.len();
    let rob = rsi::format_rob(&[0.0; 6], &[0.0; 6], 0, 5);
    let garbage: Vec<(usize, Vec<u8>)> = vec![
        (10, vec![0xff, 0x00, 0x3c, 0x52, 0x6f]),
        (20, rob.as_bytes()[..rob.len() / 2].to_vec()),
        (
            30,
            b"<Rob><AIPos A1=\"0\"><AIPos/></AIPos><IPOC>5</IPOC></Rob>".to_vec(),
        ),
        (40, vec![b'<'; 5000]),
        (50, b"<Sen Type=\"x\"><AK A1=\"0\"/></Sen>".to_vec()),
    ];
    let (summary, record) = stream(&t, options(), START, |sim| sim.garbage = garbage);
    let s = summary.unwrap();
    assert_eq!(s.end, End::Complete);
    assert_eq!((s.malformed, s.oversized), (4, 1));
    assert_prefix_then_hold(&record, &t, n - 1, n - 1);
}

#[test]
fn a_velocity_violating_trajectory_is_refused_before_streaming() {
    let mut t = cosine_move(0.6, Cycle::Fast);
    // 0.05 rad in one 4 ms cycle is 12.5 rad/s on A2 (limit 5.24 rad/s).
    for q in &mut t.positions[50..] {
        q[1] += 0.05;
    }
    match Server::spawn(t.clone(), options()) {
        Err(StreamError::Trajectory(TrajectoryError::Limit(v))) => {
            assert_eq!((v.sample, v.axis, v.quantity), (50, 1, Quantity::Velocity));
        }
        other => panic!("{other:?}"),
    }
    assert!(Server::check(&t, &options()).is_err());
}

#[test]
fn a_step_beyond_a_limit_at_run_time_is_not_sent() {
    // The trajectory keeps 5 rad/s² everywhere, but the robot stands 9e-5 rad (within the
    // start tolerance) off the first sample on A2: stepping there in one cycle would take
    // 5.6 rad/s². The server holds the switch-on position instead.
    let mut t = cosine_move(1.2, Cycle::Fast);
    t.limits.max_acceleration = [5.0; 6];
    Server::check(&t, &options()).unwrap();
    let mut start = START;
    start[1] += 9e-5;
    let (summary, record) = stream(&t, options(), start, |_| {});
    let s = summary.unwrap();
    match s.end {
        End::Limit { violation } => {
            assert_eq!((violation.sample, violation.axis), (0, 1));
            assert_eq!(violation.quantity, Quantity::Acceleration);
            assert!(
                violation.value < -5.0 && violation.limit == -5.0,
                "{violation:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.samples_sent, 0);
    assert!(record.applied.iter().all(|q| distance(q, &start) < 1e-7));
}

#[test]
fn a_trajectory_sampled_at_another_period_is_refused() {
    let mut t = cosine_move(0.6, Cycle::Fast);
    for (k, time) in t.times.iter_mut().enumerate() {
        *time = k as f64 * 0.01;
    }
    let e = Server::check(&t, &options()).unwrap_err();
    assert!(
        e.to_string().contains("10.000 ms after the previous one"),
        "{e}"
    );
}

#[test]
fn options_out_of_range_and_an_absent_controller_are_errors() {
    let t = cosine_move(0.6, Cycle::Fast);
    let bad = ServerOptions {
        start_tolerance: 0.1,
        ..options()
    };
    let e = Server::check(&t, &bad).unwrap_err();
    assert!(
        e.to_string().starts_with("start tolerance [rad] 0.1"),
        "{e}"
    );
    let lonely = ServerOptions {
        first_datagram_timeout: Duration::from_millis(100),
        ..options()
    };
    let e = Server::spawn(t, lonely).unwrap().join().unwrap_err();
    assert!(matches!(e, StreamError::NoController { .. }), "{e}");
}

#[test]
fn the_stop_flag_ends_the_stream_holding_what_was_sent() {
    let t = cosine_move(2.0, Cycle::Fast);
    let server = Server::spawn(t.clone(), options()).unwrap();
    let flag = server.stop_flag();
    let sim = sim::spawn(SimOptions::new(server.local_addr(), START));
    std::thread::sleep(Duration::from_millis(300));
    flag.store(true, std::sync::atomic::Ordering::Relaxed);
    let record = sim.join().unwrap();
    let s = server.join().unwrap();
    let last = match s.end {
        End::Stopped { last_sample } => last_sample,
        other => panic!("{other:?}"),
    };
    assert!(last < t.positions.len() - 1 && s.samples_sent == last + 1);
    assert_prefix_then_hold(&record, &t, last, last);
}

/// The reply-time figures of the report: a 60 s stream. Run with
/// `cargo test -p tamp-rsi --release --test stream -- --ignored --nocapture`.
/// The simulator waits up to 1 s for each reply, so that a slow one is measured, not fatal;
/// the server counts replies slower than the cycle (`late_replies`) and goes on.
#[test]
#[ignore = "takes a minute; prints the reply-time distribution"]
fn sixty_second_stream_reply_times() {
    let t = cosine_move(60.0, Cycle::Fast);
    let n = t.positions.len();
    // RSI_PRIORITY=N: the server thread at real-time priority N.
    let priority = std::env::var("RSI_PRIORITY")
        .ok()
        .map(|p| p.parse().unwrap());
    let options = ServerOptions {
        late_after: Some(Duration::from_secs(1)),
        realtime_priority: priority,
        ..options()
    };
    let (summary, record) = stream(&t, options, START, |sim| {
        sim.reply_deadline = Duration::from_secs(1);
    });
    println!("real-time priority: {priority:?}");
    let s = summary.unwrap();
    println!("{s}");
    println!("{}", serde_json::to_string(&s.reply_time).unwrap());
    let mut trips = record.round_trips_us.clone();
    trips.sort_unstable();
    let at = |p: f64| trips[((p * trips.len() as f64) as usize).min(trips.len() - 1)];
    println!(
        "simulator round trips: {} replies, median {} µs, 99% {} µs, 99.9% {} µs, worst {} µs, \
         {} over 4 ms",
        trips.len(),
        at(0.5),
        at(0.99),
        at(0.999),
        trips.last().unwrap(),
        trips.iter().filter(|&&us| us > 4000).count()
    );
    assert_eq!((s.samples, s.samples_sent), (n, n));
    assert_prefix_then_hold(&record, &t, n - 1, n - 1);
}
