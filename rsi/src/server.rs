//! The RSI server: a UDP socket on a dedicated thread that answers each of the controller's
//! datagrams with the next sample's correction.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use thiserror::Error;

use crate::datagram::{format_sen, parse_rob, DatagramError, RobDatagram, MAX_DATAGRAM};
use crate::steps::StepChecker;
use crate::summary::{End, Histogram, SessionEnd, Summary};
use crate::{deg, Axes, Cycle, Mode, Trajectory, TrajectoryError, AXIS_NAMES};

/// How the server runs. Every field has a physical range, checked by [`Server::spawn`].
#[derive(Debug, Clone, PartialEq)]
pub struct ServerOptions {
    /// The address to listen on (the Ethernet configuration's `IP_NUMBER` and `PORT`).
    /// Default `0.0.0.0:49152`.
    pub listen: SocketAddr,
    /// How `AK` is meant; must match the KRL's `RSI_ON`. Default [`Mode::Absolute`].
    pub mode: Mode,
    /// The cycle; must match the KRL's `RSI_ON`. Default [`Cycle::Fast`] (4 ms).
    pub cycle: Cycle,
    /// How far the robot's actual position (and its set-point) may lie from the first sample
    /// on any axis for the stream to start \[rad\], in (0, 0.005]. Default 1e-4 rad (0.0057°).
    pub start_tolerance: f64,
    /// How long to wait for the controller's first datagram, in (0, 3600 s]. Default 120 s.
    pub first_datagram_timeout: Duration,
    /// Silence of the controller that ends the session, in [10 ms, 60 s]. Default 1 s.
    pub session_timeout: Duration,
    /// How long to hold the last sample after the stream before raising `Stop`, in
    /// [0, 10 s]. Default 0.2 s.
    pub settle: Duration,
    /// How long at most to hold after the stream while the controller goes on sending, in
    /// [settle, 600 s]. Default 30 s.
    pub max_hold: Duration,
    /// A reply slower than this ends the stream (the controller may not have taken it), in
    /// (0, 1 s]; `None`: the cycle. Default `None`. (Replies slower than the cycle are counted
    /// as late whatever this is.)
    pub late_after: Option<Duration>,
    /// Run the server thread under the real-time FIFO scheduler at this priority (1…99;
    /// Linux, needs CAP_SYS_NICE or root); `None` (the default): the normal scheduler.
    pub realtime_priority: Option<u8>,
}

impl Default for ServerOptions {
    fn default() -> Self {
        ServerOptions {
            listen: SocketAddr::from(([0, 0, 0, 0], 49152)),
            mode: Mode::Absolute,
            cycle: Cycle::Fast,
            start_tolerance: 1e-4,
            first_datagram_timeout: Duration::from_secs(120),
            session_timeout: Duration::from_secs(1),
            settle: Duration::from_millis(200),
            max_hold: Duration::from_secs(30),
            late_after: None,
            realtime_priority: None,
        }
    }
}

impl ServerOptions {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), StreamError> {
        let bad = |what: &'static str, value: f64, range: &'static str| {
            Err(StreamError::Option { what, value, range })
        };
        let s = |d: Duration| d.as_secs_f64();
        if !(self.start_tolerance > 0.0 && self.start_tolerance <= 0.005) {
            return bad("start tolerance [rad]", self.start_tolerance, "(0, 0.005]");
        }
        let first = s(self.first_datagram_timeout);
        if !(first > 0.0 && first <= 3600.0) {
            return bad("first datagram timeout [s]", first, "(0, 3600]");
        }
        let session = s(self.session_timeout);
        if !(0.01..=60.0).contains(&session) {
            return bad("session timeout [s]", session, "[0.01, 60]");
        }
        if s(self.settle) > 10.0 {
            return bad("settle time [s]", s(self.settle), "[0, 10]");
        }
        if self.max_hold < self.settle || s(self.max_hold) > 600.0 {
            return bad("longest hold [s]", s(self.max_hold), "[settle time, 600]");
        }
        if let Some(p) = self.realtime_priority {
            if !(1..=99).contains(&p) {
                return bad("real-time priority", f64::from(p), "[1, 99]");
            }
        }
        if let Some(late) = self.late_after {
            if late.is_zero() || s(late) > 1.0 {
                return bad("late reply threshold [s]", s(late), "(0, 1]");
            }
        }
        Ok(())
    }

    fn late_after(&self) -> Duration {
        self.late_after
            .unwrap_or(Duration::from_secs_f64(self.cycle.period()))
    }
}

/// Why a stream could not start or run.
#[non_exhaustive]
#[derive(Debug, Error)]
pub enum StreamError {
    /// The trajectory is refused before streaming.
    #[error(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// An option is outside its range.
    #[error("{what} {value} is outside {range}")]
    Option {
        /// The option.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The range accepted.
        range: &'static str,
    },
    /// The socket could not be opened.
    #[error("cannot listen on {address}: {source}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// Why.
        source: io::Error,
    },
    /// The socket failed while streaming.
    #[error("the RSI socket failed: {0}")]
    Io(#[from] io::Error),
    /// No datagram came.
    #[error("no RSI datagram from the controller on {address} within {waited:.1} s")]
    NoController {
        /// Where the server listened.
        address: SocketAddr,
        /// How long it waited \[s\].
        waited: f64,
    },
    /// The robot does not stand at the first sample.
    #[error(
        "refused to start: {axis} {which} is {found:.6}° but the trajectory starts at \
         {expected:.6}°, {difference:+.6} rad apart (tolerance {tolerance} rad); move the robot \
         to the first sample (PTP) before switching RSI on"
    )]
    StartRefused {
        /// The axis.
        axis: &'static str,
        /// `actual position` or `set-point`.
        which: &'static str,
        /// What the controller reported \[deg\].
        found: f64,
        /// The first sample \[deg\].
        expected: f64,
        /// Their difference, found − expected \[rad\].
        difference: f64,
        /// The start tolerance \[rad\].
        tolerance: f64,
    },
    /// The stop flag was raised before the controller's first datagram.
    #[error("stopped before the controller connected")]
    Stopped,
    /// The real-time scheduler was asked for and refused.
    #[error("cannot run the RSI server at real-time priority {priority}: {source}")]
    Realtime {
        /// The priority asked for.
        priority: u8,
        /// Why.
        source: io::Error,
    },
    /// The server thread ended abnormally.
    #[error("the RSI server thread ended abnormally")]
    Thread,
}

/// The RSI server (see [`Server::spawn`]).
#[derive(Debug)]
pub struct Server;

/// A server streaming on its own thread.
#[derive(Debug)]
pub struct RunningServer {
    local: SocketAddr,
    stop: Arc<AtomicBool>,
    handle: JoinHandle<Result<Summary, StreamError>>,
}

impl RunningServer {
    /// The address the socket listens on (its port when `listen` asked for port 0).
    pub fn local_addr(&self) -> SocketAddr {
        self.local
    }

    /// A flag that, raised, ends the stream: the server holds the last sample sent, raises
    /// `Stop` and ends as after the last sample.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// Waits for the session to end and returns its summary.
    pub fn join(self) -> Result<Summary, StreamError> {
        self.handle.join().map_err(|_| StreamError::Thread)?
    }
}

impl Server {
    /// Checks the trajectory and the options without touching the network: what
    /// [`Server::spawn`] checks before it opens the socket.
    pub fn check(trajectory: &Trajectory, options: &ServerOptions) -> Result<(), StreamError> {
        options.check()?;
        trajectory.check(options.cycle)?;
        Ok(())
    }

    /// Checks everything, opens the socket and streams on a new thread.
    pub fn spawn(
        trajectory: Trajectory,
        options: ServerOptions,
    ) -> Result<RunningServer, StreamError> {
        Server::check(&trajectory, &options)?;
        let socket = UdpSocket::bind(options.listen).map_err(|source| StreamError::Bind {
            address: options.listen,
            source,
        })?;
        let local = socket.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let handle = std::thread::Builder::new()
            .name("rsi-server".into())
            .spawn(move || serve(&socket, &trajectory, &options, &flag))?;
        Ok(RunningServer {
            local,
            stop,
            handle,
        })
    }
}

/// A datagram read from the socket.
enum Received {
    Rob(RobDatagram, SocketAddr, Instant),
    Nothing,
}

/// Counters of datagrams ignored.
#[derive(Default)]
struct Ignored {
    malformed: u64,
    oversized: u64,
    foreign: u64,
    stale: u64,
}

fn receive(
    socket: &UdpSocket,
    buffer: &mut [u8],
    peer: Option<SocketAddr>,
    ignored: &mut Ignored,
) -> Result<Received, StreamError> {
    let (n, from) = match socket.recv_from(buffer) {
        Ok(got) => got,
        Err(e) if is_timeout(&e) => return Ok(Received::Nothing),
        // An ICMP error from an earlier send; the next datagram decides.
        Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => return Ok(Received::Nothing),
        Err(e) => return Err(e.into()),
    };
    let received = Instant::now();
    if peer.is_some_and(|p| p != from) {
        ignored.foreign += 1;
        return Ok(Received::Nothing);
    }
    match parse_rob(&buffer[..n]) {
        Ok(rob) => Ok(Received::Rob(rob, from, received)),
        Err(DatagramError::Oversized { .. }) => {
            ignored.oversized += 1;
            Ok(Received::Nothing)
        }
        Err(_) => {
            ignored.malformed += 1;
            Ok(Received::Nothing)
        }
    }
}

fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
    )
}

/// Checks that the controller stands at the first sample; returns the reference position
/// \[deg\]: the set-point where RSI was switched on (the actual position if no set-point is
/// sent).
fn check_start(rob: &RobDatagram, first: &Axes, tolerance: f64) -> Result<Axes, StreamError> {
    let reference = rob.setpoint.unwrap_or(rob.actual);
    for (which, values) in [("actual position", &rob.actual), ("set-point", &reference)] {
        for axis in 0..6 {
            let expected = deg(first[axis]);
            let difference = (values[axis] - expected).to_radians();
            let within = difference.abs() <= tolerance; // false for NaN
            if !within {
                return Err(StreamError::StartRefused {
                    axis: AXIS_NAMES[axis],
                    which,
                    found: values[axis],
                    expected,
                    difference,
                    tolerance,
                });
            }
        }
    }
    Ok(reference)
}

/// A correction as written to 9 decimals and read back by the controller \[deg\].
fn quantize(value: f64) -> f64 {
    format!("{value:.9}").parse().unwrap_or(value)
}

/// The stream's state between cycles.
struct Stream<'t> {
    trajectory: &'t Trajectory,
    mode: Mode,
    reference: Axes,
    /// The correction the robot carries \[deg\] (the sum of `AK` in relative mode).
    total: Axes,
    steps: StepChecker,
    next: usize,
    end: Option<(End, Instant)>,
}

impl Stream<'_> {
    fn last_sample(&self) -> usize {
        self.next.saturating_sub(1)
    }

    fn finish(&mut self, end: End, now: Instant) {
        if self.end.is_none() {
            self.end = Some((end, now));
        }
    }

    /// The `AK` of this cycle: the next sample's if the stream goes on and the step keeps
    /// the limits, else the hold.
    fn correction(&mut self, now: Instant) -> Axes {
        if self.end.is_none() {
            let target = self.trajectory.positions[self.next];
            let mut ak = [0.0; 6];
            let mut commanded = [0.0; 6];
            for axis in 0..6 {
                let base = match self.mode {
                    Mode::Absolute => self.reference[axis],
                    Mode::Relative => self.reference[axis] + self.total[axis],
                };
                ak[axis] = quantize(deg(target[axis]) - base);
                commanded[axis] = (base + ak[axis]).to_radians();
            }
            match self.steps.step(self.next, &commanded) {
                Ok(()) => {
                    for (total, ak) in self.total.iter_mut().zip(ak) {
                        *total = match self.mode {
                            Mode::Absolute => ak,
                            Mode::Relative => *total + ak,
                        };
                    }
                    self.next += 1;
                    if self.next == self.trajectory.positions.len() {
                        self.finish(End::Complete, now);
                    }
                    return ak;
                }
                Err(violation) => self.finish(End::Limit { violation }, now),
            }
        }
        match self.mode {
            Mode::Absolute => self.total,
            Mode::Relative => [0.0; 6],
        }
    }
}

/// Waits for the controller's first readable datagram.
fn first_datagram(
    socket: &UdpSocket,
    options: &ServerOptions,
    stop: &AtomicBool,
    ignored: &mut Ignored,
) -> Result<(RobDatagram, SocketAddr, Instant), StreamError> {
    let started = Instant::now();
    let mut buffer = vec![0u8; MAX_DATAGRAM + 1];
    loop {
        let waited = started.elapsed();
        if waited >= options.first_datagram_timeout {
            return Err(StreamError::NoController {
                address: socket.local_addr()?,
                waited: waited.as_secs_f64(),
            });
        }
        if stop.load(Ordering::Relaxed) {
            return Err(StreamError::Stopped);
        }
        let left = options.first_datagram_timeout - waited;
        socket.set_read_timeout(Some(
            left.min(Duration::from_millis(50))
                .max(Duration::from_millis(1)),
        ))?;
        if let Received::Rob(rob, from, at) = receive(socket, &mut buffer, None, ignored)? {
            return Ok((rob, from, at));
        }
    }
}

/// Puts the calling thread under the FIFO real-time scheduler.
#[cfg(target_os = "linux")]
fn realtime(priority: u8) -> io::Result<()> {
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `param` is a valid sched_param; pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn realtime(_priority: u8) -> io::Result<()> {
    Err(io::Error::new(
        io::ErrorKind::Unsupported,
        "real-time scheduling is implemented for Linux only",
    ))
}

/// The whole session: wait, check the start, stream, hold, summarise.
fn serve(
    socket: &UdpSocket,
    trajectory: &Trajectory,
    options: &ServerOptions,
    stop: &AtomicBool,
) -> Result<Summary, StreamError> {
    if let Some(priority) = options.realtime_priority {
        realtime(priority).map_err(|source| StreamError::Realtime { priority, source })?;
    }
    let mut ignored = Ignored::default();
    let (first, peer, first_at) = first_datagram(socket, options, stop, &mut ignored)?;
    let reference = match check_start(&first, &trajectory.positions[0], options.start_tolerance) {
        Ok(reference) => reference,
        Err(refusal) => {
            // Answer once with no correction and Stop, so that the context ends at once.
            let _ = socket.send_to(format_sen(&[0.0; 6], true, first.ipoc).as_bytes(), peer);
            return Err(refusal);
        }
    };
    let mut stream = Stream {
        trajectory,
        mode: options.mode,
        reference,
        total: [0.0; 6],
        steps: StepChecker::at_rest(
            trajectory.limits,
            options.cycle.period(),
            reference.map(f64::to_radians),
        ),
        next: 0,
        end: None,
    };
    let mut run = Run {
        socket,
        options,
        stop,
        peer,
        histogram: Histogram::new(),
        counts: Counts::default(),
        last_ipoc: first.ipoc.wrapping_sub(options.cycle.ipoc_step()),
        last_delay: first.delay,
        stop_sent: false,
        last_datagram: first_at,
    };
    let session_end = run.session(&mut stream, first, first_at, &mut ignored)?;
    Ok(run.summary(&stream, session_end, first_at, ignored))
}

#[derive(Default)]
struct Counts {
    cycles: u64,
    hold_cycles: u64,
    late_replies: u64,
    missed_cycles: u64,
    controller_late: u64,
}

/// The session's socket, settings and counters.
struct Run<'a> {
    socket: &'a UdpSocket,
    options: &'a ServerOptions,
    stop: &'a AtomicBool,
    peer: SocketAddr,
    histogram: Histogram,
    counts: Counts,
    last_ipoc: u64,
    last_delay: Option<u64>,
    stop_sent: bool,
    last_datagram: Instant,
}

impl Run<'_> {
    fn session(
        &mut self,
        stream: &mut Stream<'_>,
        first: RobDatagram,
        first_at: Instant,
        ignored: &mut Ignored,
    ) -> Result<SessionEnd, StreamError> {
        let mut buffer = vec![0u8; MAX_DATAGRAM + 1];
        let poll = self.options.session_timeout.min(Duration::from_millis(20));
        self.socket.set_read_timeout(Some(poll))?;
        let mut pending = Some((first, first_at));
        loop {
            let now = Instant::now();
            if self.stop.load(Ordering::Relaxed) {
                if stream.end.is_none() {
                    let last_sample = stream.last_sample();
                    stream.finish(End::Stopped { last_sample }, now);
                } else if self.stop_sent {
                    return Ok(SessionEnd::StopFlag);
                }
            }
            if let Some((_, ended)) = &stream.end {
                if now.duration_since(*ended) > self.options.max_hold {
                    return Ok(SessionEnd::HoldLimit);
                }
            }
            let datagram = match pending.take() {
                Some(got) => Some(got),
                None => match receive(self.socket, &mut buffer, Some(self.peer), ignored)? {
                    Received::Rob(rob, _, at) => Some((rob, at)),
                    Received::Nothing => None,
                },
            };
            match datagram {
                Some((rob, at)) => self.answer(stream, &rob, at, ignored)?,
                None if now.duration_since(self.last_datagram) >= self.options.session_timeout => {
                    if stream.end.is_none() {
                        let silence = now.duration_since(self.last_datagram).as_secs_f64();
                        self.missed(stream, (silence / self.options.cycle.period()) as u64, now);
                    }
                    return Ok(SessionEnd::Silence);
                }
                None => {}
            }
        }
    }

    /// Counts `missed` cycles and ends the stream for them.
    fn missed(&mut self, stream: &mut Stream<'_>, missed: u64, at: Instant) {
        self.counts.missed_cycles = self.counts.missed_cycles.saturating_add(missed);
        let last_sample = stream.last_sample();
        stream.finish(
            End::Missed {
                last_sample,
                missed,
            },
            at,
        );
    }

    /// Answers one datagram: checks its stamp and the controller's late count, then sends
    /// the cycle's correction.
    fn answer(
        &mut self,
        stream: &mut Stream<'_>,
        rob: &RobDatagram,
        received: Instant,
        ignored: &mut Ignored,
    ) -> Result<(), StreamError> {
        if rob.ipoc <= self.last_ipoc && self.counts.cycles > 0 {
            ignored.stale += 1;
            return Ok(());
        }
        self.last_datagram = received;
        let step = self.options.cycle.ipoc_step();
        let cycles = rob
            .ipoc
            .wrapping_sub(self.last_ipoc)
            .saturating_add(step / 2)
            / step;
        self.last_ipoc = rob.ipoc;
        if cycles > 1 {
            self.missed(stream, cycles - 1, received);
        }
        if let (Some(before), Some(now)) = (self.last_delay, rob.delay) {
            if now > before {
                let late = now - before;
                self.counts.controller_late = self.counts.controller_late.saturating_add(late);
                let last_sample = stream.last_sample();
                stream.finish(End::ControllerLate { last_sample, late }, received);
            }
        }
        if rob.delay.is_some() {
            self.last_delay = rob.delay;
        }
        let holding = stream.end.is_some();
        let ak = stream.correction(received);
        let raise_stop = match &stream.end {
            Some((_, ended)) => received.duration_since(*ended) >= self.options.settle,
            None => false,
        };
        let text = format_sen(&ak, raise_stop, rob.ipoc);
        self.socket.send_to(text.as_bytes(), self.peer)?;
        let reply = received.elapsed();
        self.histogram.add(reply);
        self.stop_sent |= raise_stop;
        self.counts.cycles += 1;
        self.counts.hold_cycles += u64::from(holding);
        if reply > Duration::from_secs_f64(self.options.cycle.period()) {
            self.counts.late_replies += 1;
        }
        if reply > self.options.late_after() {
            let last_sample = stream.last_sample();
            let reply_us = u64::try_from(reply.as_micros()).unwrap_or(u64::MAX);
            stream.finish(
                End::LateReply {
                    last_sample,
                    reply_us,
                },
                received,
            );
        }
        Ok(())
    }

    fn summary(
        &self,
        stream: &Stream<'_>,
        session_end: SessionEnd,
        first_at: Instant,
        ignored: Ignored,
    ) -> Summary {
        let samples = stream.trajectory.positions.len();
        let end = stream.end.as_ref().map_or(
            End::Stopped {
                last_sample: stream.last_sample(),
            },
            |(end, _)| end.clone(),
        );
        Summary {
            mode: self.options.mode,
            cycle: self.options.cycle,
            controller: self.peer.to_string(),
            samples,
            samples_sent: stream.next,
            complete: stream.next == samples,
            end,
            session_end,
            cycles: self.counts.cycles,
            hold_cycles: self.counts.hold_cycles,
            late_replies: self.counts.late_replies,
            missed_cycles: self.counts.missed_cycles,
            controller_late: self.counts.controller_late,
            malformed: ignored.malformed,
            oversized: ignored.oversized,
            foreign: ignored.foreign,
            stale: ignored.stale,
            stop_sent: self.stop_sent,
            reply_time: self.histogram.summary(),
            duration: self.last_datagram.duration_since(first_at).as_secs_f64(),
        }
    }
}
