//! A simulator of the controller's side of Ethernet RSI, for tests only: on 127.0.0.1 it
//! sends `<Rob>` every cycle with the position it integrates from the corrections it gets,
//! can drop datagrams, lose replies and send garbage, and records what it got.
//!
//! Like the controller, a cycle without a timely reply carrying its `IPOC` (a datagram
//! dropped, a reply lost or late) keeps the previous correction and counts one in `Delay`;
//! a reply with `Stop` switches RSI off: the simulator stops sending.

#![allow(dead_code)]

use std::net::{SocketAddr, UdpSocket};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rsi::{format_rob, parse_sen, Axes, Mode};

/// What the simulator does.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// The server.
    pub server: SocketAddr,
    /// Where the robot stands when RSI is switched on \[rad\].
    pub start: Axes,
    /// How it applies `AK`.
    pub mode: Mode,
    /// The cycle.
    pub cycle: Duration,
    /// How `IPOC` grows per cycle.
    pub ipoc_step: u64,
    /// The most cycles it runs (a bound on every test).
    pub max_cycles: usize,
    /// How long it waits for each reply.
    pub reply_deadline: Duration,
    /// Datagrams not sent: `count` consecutive ones from cycle `from`.
    pub drop: Option<(usize, usize)>,
    /// Replies treated as lost (cycle numbers).
    pub lose_replies: Vec<usize>,
    /// Extra datagrams sent just before a cycle's `<Rob>`: (cycle, bytes).
    pub garbage: Vec<(usize, Vec<u8>)>,
}

impl SimOptions {
    /// A 4 ms controller at `start` talking to `server`, with generous reply deadlines so that
    /// a loaded test machine does not change what the tests see.
    pub fn new(server: SocketAddr, start: Axes) -> Self {
        SimOptions {
            server,
            start,
            mode: Mode::Absolute,
            cycle: Duration::from_millis(4),
            ipoc_step: 4,
            max_cycles: 20_000,
            reply_deadline: Duration::from_millis(200),
            drop: None,
            lose_replies: Vec::new(),
            garbage: Vec::new(),
        }
    }
}

/// What the simulator saw.
#[derive(Debug, Clone, Default)]
pub struct SimRecord {
    /// The position after each reply applied \[rad\], in order.
    pub applied: Vec<Axes>,
    /// The position at each cycle's end \[rad\], dropped and late cycles included.
    pub positions: Vec<Axes>,
    /// `<Rob>` datagrams sent.
    pub sent: usize,
    /// Cycles without a timely reply (the final `Delay`).
    pub late: u64,
    /// The cycle whose reply carried `Stop`.
    pub stop_at: Option<usize>,
    /// Replies that could not be read.
    pub unreadable: usize,
    /// Each applied reply's round trip, from sending `<Rob>` to reading its reply \[µs\].
    pub round_trips_us: Vec<u64>,
}

/// Starts the simulator on its own thread.
pub fn spawn(options: SimOptions) -> JoinHandle<SimRecord> {
    std::thread::spawn(move || run(&options))
}

fn degrees(q: &Axes) -> Axes {
    q.map(f64::to_degrees)
}

fn run(o: &SimOptions) -> SimRecord {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("the simulator binds a loopback port");
    let mut record = SimRecord::default();
    let switch_on = degrees(&o.start);
    let mut position = switch_on;
    let mut ipoc: u64 = 1_000_000;
    let mut buffer = [0u8; 2048];
    let t0 = Instant::now();
    for cycle in 0..o.max_cycles {
        let due = t0 + o.cycle * cycle as u32;
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        for (_, bytes) in o.garbage.iter().filter(|(c, _)| *c == cycle) {
            let _ = socket.send_to(bytes, o.server);
        }
        let dropped = o
            .drop
            .is_some_and(|(from, n)| (from..from + n).contains(&cycle));
        if dropped {
            record.late += 1;
        } else {
            let rob = format_rob(&position, &switch_on, record.late, ipoc);
            let sent_at = Instant::now();
            socket
                .send_to(rob.as_bytes(), o.server)
                .expect("the simulator sends on loopback");
            record.sent += 1;
            match reply(&socket, &mut buffer, ipoc, o.reply_deadline, &mut record) {
                Some(sen) if !o.lose_replies.contains(&cycle) => {
                    let trip = sent_at.elapsed().as_micros();
                    record
                        .round_trips_us
                        .push(u64::try_from(trip).unwrap_or(u64::MAX));
                    for axis in 0..6 {
                        position[axis] = match o.mode {
                            Mode::Absolute => switch_on[axis] + sen.correction[axis],
                            Mode::Relative => position[axis] + sen.correction[axis],
                        };
                    }
                    record.applied.push(position.map(f64::to_radians));
                    if sen.stop {
                        record.stop_at = Some(cycle);
                    }
                }
                _ => record.late += 1,
            }
        }
        record.positions.push(position.map(f64::to_radians));
        ipoc += o.ipoc_step;
        if record.stop_at.is_some() {
            break;
        }
    }
    record
}

/// Waits for the reply carrying `ipoc`, skipping stale ones, until the deadline.
fn reply(
    socket: &UdpSocket,
    buffer: &mut [u8],
    ipoc: u64,
    deadline: Duration,
    record: &mut SimRecord,
) -> Option<rsi::SenDatagram> {
    let until = Instant::now() + deadline;
    loop {
        let left = until.checked_duration_since(Instant::now())?;
        socket
            .set_read_timeout(Some(left.max(Duration::from_micros(100))))
            .ok()?;
        let n = socket.recv(buffer).ok()?;
        match parse_sen(&buffer[..n]) {
            Ok(sen) if sen.ipoc == ipoc => return Some(sen),
            Ok(_) => {}
            Err(_) => record.unreadable += 1,
        }
    }
}
