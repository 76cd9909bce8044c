//! KUKA Ethernet RSI: stream a joint trajectory sampled at the RSI cycle to a KUKA controller,
//! one axis correction per cycle, and write the controller side that starts it.
//!
//! # The protocol
//! With the RSI context switched on (`RSI_ON`) the controller's Ethernet object sends one
//! UDP datagram per cycle (4 ms with `#IPO_FAST`, 12 ms with `#IPO`) to the server:
//!
//! ```xml
//! <Rob Type="KUKA"><RIst X=".." Y=".." Z=".." A=".." B=".." C=".."/>
//!   <AIPos A1=".." A2=".." A3=".." A4=".." A5=".." A6=".."/>
//!   <ASPos A1=".." … A6=".."/><Delay D="0"/><IPOC>4208915</IPOC></Rob>
//! ```
//!
//! `AIPos` is the actual axis position and `ASPos` the set-point position \[deg\] (fields
//! `DEF_AIPos`, `DEF_ASPos` of the configuration), `Delay` the number of late replies the
//! controller has counted (`DEF_Delay`), and `IPOC` the cycle's stamp, which grows by the
//! cycle in milliseconds. The server answers within the cycle with
//!
//! ```xml
//! <Sen Type="tamp"><AK A1=".." … A6=".."/><Stop>0</Stop><IPOC>4208915</IPOC></Sen>
//! ```
//!
//! echoing the `IPOC`; `AK` (`AK.A1`…`AK.A6` of the configuration) is the axis correction
//! \[deg\] fed to the context's `AXISCORR` object and `Stop` ends `RSI_MOVECORR()`. A reply
//! that misses its cycle is counted by the controller (`Delay`), which then keeps the last
//! correction (`HOLDON="1"`) and stops RSI after the Ethernet object's `Timeout` such cycles.
//!
//! # Which RSI this matches
//! The format is that of the Ethernet object of KUKA.RobotSensorInterface 3.x (KSS 8.2/8.3,
//! contexts as `.rsi` + `.rsi.xml` + `.rsi.diagram`), 4.x (KSS 8.5/8.6, `.rsix`) and 5.x
//! (KSS 8.7, `.rsix`) on a KR C4 or KR C5, as used by ROS-Industrial's
//! `kuka_rsi_hw_interface` (RSI 3.x/4.x configurations) and KUKA's own `kroshu/kuka_drivers`
//! (tested there with RSI 4.1.3 on KSS 8.6 and 5.0.2 on KSS 8.7, which adds the `Stop`
//! field). RSI 2.x on a KR C2 (`ST_ETHERNET`) and RSI 6 on iiQKA.OS2 are not targeted. This
//! crate has been tested against its own simulator of the controller side, not a
//! controller.
//!
//! # Modes
//! The names are those of `RSI_ON`'s first argument, which the KRL program must use alike:
//! - [`Mode::Absolute`] (`RSI_ON(#ABSOLUTE)`, the default and what both public drivers use):
//!   `AK` is the whole correction relative to the position where RSI was switched on, so the
//!   robot stands at the switch-on position plus `AK`.
//! - [`Mode::Relative`] (`RSI_ON(#RELATIVE)`): `AK` is added to the previous correction each
//!   cycle, so it carries the step since the previous cycle. A reply the controller never
//!   takes (lost or late) is a step the robot never makes: the server then holds (`AK` = 0)
//!   and the robot stands one step short of the sample the server last sent. Absolute mode
//!   has no such drift, which is why it is the default.
//!
//! The trajectory's positions are the controller's axis values A1…A6 (in radians); a
//! robot description whose joint values differ from them is mapped before (`tamp rsi` does).
//!
//! # Missed cycles and late replies
//! The server sends one sample per datagram, in order, and never jumps ahead: a gap in
//! `IPOC` (datagrams that never arrived), a growth of the controller's `Delay` (replies it
//! did not take in time), a reply slower than the late threshold, a step that would break a
//! limit, or the stop flag each end the stream. From then on the server answers every
//! datagram with the last sample sent (the robot stands still), raises `Stop` after a short
//! settling time and ends when the controller falls silent; the [`Summary`] says why and
//! counts every event.
//!
//! # The controller side
//! [`ControllerFiles`] writes what the controller needs: the Ethernet object's configuration
//! ([`ETHERNET_FILE`], to `C:\KRC\ROBOTER\Config\User\Common\SensorInterface\`), the
//! RSI context's signal flow as text ([`SIGNAL_FLOW_FILE`]: ETHERNET → AXISCORR, STOP,
//! AXISCORRMON, to build in RSIVisual and save beside it as `tamp_rsi.rsix`) and the KRL
//! program ([`KRL_FILE`], to `KRC:\R1\Program\`) that moves PTP to the first sample,
//! switches RSI on in the server's mode and cycle, waits in `RSI_MOVECORR()` for `Stop` and
//! switches RSI off. The corrections are kept on a missed cycle (`HOLDON="1"`): with
//! `HOLDON="0"`, as in some public configurations, a lost reply in absolute mode would send
//! the robot back to the switch-on position for one cycle.
//!
//! # Use
//! ```no_run
//! use rsi::{Cycle, Limits, Mode, Server, ServerOptions, Trajectory};
//! let limits = Limits::symmetric([3.0; 6], [6.0; 6], [12.0; 6]);
//! let trajectory = Trajectory::at_rest([0.0, -1.57, 1.57, 0.0, 0.0, 0.0], 100, Cycle::Fast, limits);
//! let options = ServerOptions { listen: "0.0.0.0:49152".parse().unwrap(), ..ServerOptions::default() };
//! let running = Server::spawn(trajectory, options).unwrap();
//! let summary = running.join().unwrap();
//! println!("{} cycles, worst reply {} µs", summary.cycles, summary.reply_time.worst_us);
//! ```
#![warn(missing_docs)]

mod controller;
mod datagram;
mod server;
mod steps;
mod summary;
mod trajectory;

pub use controller::{
    ethernet_config, krl_program, signal_flow, ControllerFiles, UnspecifiedAddress, CONTEXT_NAME,
    ETHERNET_FILE, KRL_FILE, SIGNAL_FLOW_FILE,
};
pub use datagram::{
    format_rob, format_sen, parse_rob, parse_sen, DatagramError, RobDatagram, SenDatagram,
    CORRECTION_DECIMALS, MAX_DATAGRAM, SEN_TYPE,
};
pub use server::{RunningServer, Server, ServerOptions, StreamError};
pub use steps::{LimitViolation, Quantity, StepChecker, POSITION_RESOLUTION};
pub use summary::{Band, End, ReplyTimes, SessionEnd, Summary};
pub use trajectory::{Limits, Trajectory, TrajectoryError, MAX_SAMPLES};

use serde::Serialize;

/// Six axis values, A1…A6 (unit given where used).
pub type Axes = [f64; 6];

/// The axis names as KUKA writes them.
pub const AXIS_NAMES: [&str; 6] = ["A1", "A2", "A3", "A4", "A5", "A6"];

/// How `AK` is meant (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// `RSI_ON(#ABSOLUTE)`: `AK` is the whole correction since RSI was switched on.
    #[default]
    Absolute,
    /// `RSI_ON(#RELATIVE)`: `AK` is the step since the previous cycle.
    Relative,
}

impl Mode {
    /// The KRL argument of `RSI_ON`.
    pub fn krl(self) -> &'static str {
        match self {
            Mode::Absolute => "#ABSOLUTE",
            Mode::Relative => "#RELATIVE",
        }
    }
}

/// The RSI cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Cycle {
    /// 4 ms (`RSI_ON(…, #IPO_FAST)`).
    #[default]
    Fast,
    /// 12 ms, the interpolation cycle (`RSI_ON(…, #IPO)`).
    Ipo,
}

impl Cycle {
    /// The period \[s\].
    pub fn period(self) -> f64 {
        match self {
            Cycle::Fast => 0.004,
            Cycle::Ipo => 0.012,
        }
    }

    /// How much `IPOC` grows from one cycle to the next (the cycle in milliseconds).
    pub fn ipoc_step(self) -> u64 {
        match self {
            Cycle::Fast => 4,
            Cycle::Ipo => 12,
        }
    }

    /// The KRL argument of `RSI_ON`.
    pub fn krl(self) -> &'static str {
        match self {
            Cycle::Fast => "#IPO_FAST",
            Cycle::Ipo => "#IPO",
        }
    }
}

/// Degrees of radians.
pub(crate) fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}
