//! The controller's side of a stream: the RSI Ethernet object's configuration, the signal
//! flow of the RSI context (as text, to build in RSIVisual) and the KRL program that moves to
//! the start, runs the context and ends. Every name in them is fixed by this crate; the only
//! values written are numbers (the server's IPv4 address and port, positions, limits).

use std::fmt::Write;
use std::net::SocketAddrV4;

use crate::{deg, Axes, Cycle, Mode, Trajectory, AXIS_NAMES, SEN_TYPE};

/// The RSI context's name (`RSI_CREATE`), without extension.
pub const CONTEXT_NAME: &str = "tamp_rsi";

/// The Ethernet configuration's file name.
pub const ETHERNET_FILE: &str = "tamp_rsi_ethernet.xml";

/// The KRL program's file name.
pub const KRL_FILE: &str = "tamp_rsi.src";

/// The signal flow description's file name.
pub const SIGNAL_FLOW_FILE: &str = "tamp_rsi_context.txt";

/// How far beyond the trajectory's own range the context's `AXISCORR` limits lie \[deg\].
const CORRECTION_MARGIN: f64 = 1.0;

/// The Ethernet object's `Timeout`: late replies the controller accepts before it stops RSI.
const ETHERNET_TIMEOUT: u32 = 100;

/// The files the controller needs, with where each goes.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerFiles {
    /// [`ETHERNET_FILE`]: to `C:\KRC\ROBOTER\Config\User\Common\SensorInterface\`.
    pub ethernet_config: String,
    /// [`SIGNAL_FLOW_FILE`]: the context to build in RSIVisual (WorkVisual) and save there
    /// too, as `tamp_rsi.rsix` (RSI 4/5) or `tamp_rsi.rsi` + `.rsi.xml` + `.rsi.diagram`
    /// (RSI 3).
    pub signal_flow: String,
    /// [`KRL_FILE`]: to `KRC:\R1\Program\`.
    pub krl_program: String,
}

/// The server's address cannot be written into the controller's configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "the RSI configuration needs the PC's own IPv4 address as the controller reaches it, \
     not {0}"
)]
pub struct UnspecifiedAddress(pub SocketAddrV4);

impl ControllerFiles {
    /// The three files for streaming `trajectory` to the server at `server` (the PC's address
    /// on the controller's RSI network; neither 0.0.0.0 nor port 0).
    pub fn new(
        trajectory: &Trajectory,
        server: SocketAddrV4,
        mode: Mode,
        cycle: Cycle,
    ) -> Result<Self, UnspecifiedAddress> {
        if server.ip().is_unspecified() || server.port() == 0 {
            return Err(UnspecifiedAddress(server));
        }
        Ok(ControllerFiles {
            ethernet_config: ethernet_config(server),
            signal_flow: signal_flow(trajectory),
            krl_program: krl_program(trajectory, mode, cycle),
        })
    }

    /// The files as (name, text) pairs.
    pub fn files(&self) -> [(&'static str, &str); 3] {
        [
            (ETHERNET_FILE, &self.ethernet_config),
            (SIGNAL_FLOW_FILE, &self.signal_flow),
            (KRL_FILE, &self.krl_program),
        ]
    }
}

/// The Ethernet object's XML configuration: where the server listens, the fields the
/// controller sends (`DEF_AIPos`, `DEF_ASPos`, `DEF_Delay`) and those it reads (`Stop`,
/// `AK.A1`…`AK.A6`, kept on a missed cycle: `HOLDON="1"`, so that a lost reply holds the
/// robot where it is instead of jumping back to the switch-on position).
pub fn ethernet_config(server: SocketAddrV4) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<ROOT>\n  <CONFIG>");
    let _ = writeln!(out, "    <IP_NUMBER>{}</IP_NUMBER>", server.ip());
    let _ = writeln!(out, "    <PORT>{}</PORT>", server.port());
    let _ = writeln!(out, "    <SENTYPE>{SEN_TYPE}</SENTYPE>");
    let _ = writeln!(out, "    <ONLYSEND>FALSE</ONLYSEND>\n  </CONFIG>");
    out.push_str("  <SEND>\n    <ELEMENTS>\n");
    for tag in ["DEF_AIPos", "DEF_ASPos"] {
        let _ = writeln!(
            out,
            "      <ELEMENT TAG=\"{tag}\" TYPE=\"DOUBLE\" INDX=\"INTERNAL\" />"
        );
    }
    out.push_str("      <ELEMENT TAG=\"DEF_Delay\" TYPE=\"LONG\" INDX=\"INTERNAL\" />\n");
    out.push_str("    </ELEMENTS>\n  </SEND>\n  <RECEIVE>\n    <ELEMENTS>\n");
    out.push_str("      <ELEMENT TAG=\"Stop\" TYPE=\"BOOL\" INDX=\"1\" HOLDON=\"0\" />\n");
    for (i, axis) in AXIS_NAMES.iter().enumerate() {
        let _ = writeln!(
            out,
            "      <ELEMENT TAG=\"AK.{axis}\" TYPE=\"DOUBLE\" INDX=\"{}\" HOLDON=\"1\" />",
            i + 2
        );
    }
    out.push_str("    </ELEMENTS>\n  </RECEIVE>\n</ROOT>\n");
    out
}

/// Each axis's correction range over the trajectory, relative to its first sample, widened
/// by [`CORRECTION_MARGIN`] \[deg\].
fn correction_range(trajectory: &Trajectory) -> [(f64, f64); 6] {
    let first = trajectory.positions.first().copied().unwrap_or([0.0; 6]);
    let mut range = [(0.0f64, 0.0f64); 6];
    for q in &trajectory.positions {
        for (axis, (lo, hi)) in range.iter_mut().enumerate() {
            let c = deg(q[axis] - first[axis]);
            *lo = lo.min(c);
            *hi = hi.max(c);
        }
    }
    range.map(|(lo, hi)| {
        (
            (lo - CORRECTION_MARGIN).floor(),
            (hi + CORRECTION_MARGIN).ceil(),
        )
    })
}

/// The RSI context as text: its objects, their parameters and links, to build in RSIVisual.
pub fn signal_flow(trajectory: &Trajectory) -> String {
    let range = correction_range(trajectory);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "RSI context {CONTEXT_NAME} (written by tamp; build it in RSIVisual and save it as\n\
         {CONTEXT_NAME}.rsix for RSI 4.x/5.x, or {CONTEXT_NAME}.rsi + .rsi.xml + .rsi.diagram \
         for RSI 3.x,\n\
         in C:\\KRC\\ROBOTER\\Config\\User\\Common\\SensorInterface beside {ETHERNET_FILE})\n"
    );
    let _ = writeln!(
        out,
        "ETHERNET Ethernet_1\n  ConfigFile = {ETHERNET_FILE}\n  Timeout = {ETHERNET_TIMEOUT}\n  \
         Flag = 1\n  Precision = 6\n  outputs: 1 Stop, 2..7 AK.A1..AK.A6 (INDX of the \
         configuration)\n"
    );
    out.push_str(
        "AXISCORR AxisCorr_1 (axis correction [deg], relative to the switch-on position)\n",
    );
    for (i, axis) in AXIS_NAMES.iter().enumerate() {
        let _ = writeln!(out, "  input {} <- Ethernet_1 output {}", i + 1, i + 2);
        let _ = writeln!(
            out,
            "  LowerLim{axis} = {:.0}, UpperLim{axis} = {:.0}",
            range[i].0, range[i].1
        );
    }
    out.push_str("\nAXISCORRMON AxisCorrMon_1 (stops RSI if the whole correction exceeds)\n");
    for (i, axis) in AXIS_NAMES.iter().enumerate() {
        let max = range[i].0.abs().max(range[i].1.abs());
        let _ = writeln!(out, "  Max{axis} = {max:.0}");
    }
    out.push_str("\nSTOP Stop_1 (ends RSI_MOVECORR)\n  input 1 <- Ethernet_1 output 1\n");
    out
}

fn e6axis(q: &Axes) -> String {
    let mut out = String::from("{");
    for (i, (v, axis)) in q.iter().zip(AXIS_NAMES).enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(out, "{sep}{axis} {:.6}", deg(*v));
    }
    out.push('}');
    out
}

/// The KRL program: moves PTP (at 10 % of the axis speeds) to the trajectory's first sample,
/// creates and switches on the RSI context in `mode` at `cycle`, waits in `RSI_MOVECORR()`
/// until the server raises `Stop`, switches RSI off, deletes the context and returns,
/// leaving the robot at the last sample.
pub fn krl_program(trajectory: &Trajectory, mode: Mode, cycle: Cycle) -> String {
    let first = trajectory.positions.first().copied().unwrap_or([0.0; 6]);
    let mut out = String::new();
    out.push_str("&ACCESS RVP\n&REL 1\nDEF tamp_rsi( )\n");
    out.push_str(
        "; Written by tamp: streams the planned trajectory over RSI (`tamp rsi`).\n\
         ; Start `tamp rsi trajectory.json` on the PC first, then run this program.\n",
    );
    out.push_str("DECL INT ret\nDECL INT contid\n\n");
    out.push_str(";FOLD INI\n  BAS(#INITMOV, 0)\n  BAS(#PTP_PARAMS, 10)\n;ENDFOLD\n\n");
    let _ = writeln!(
        out,
        "; The trajectory's first sample [deg]\nPTP {}\n",
        e6axis(&first)
    );
    let _ = writeln!(out, "ret = RSI_CREATE(\"{CONTEXT_NAME}\", contid, TRUE)");
    out.push_str("IF (ret <> RSIOK) THEN\n  HALT\nENDIF\n");
    let _ = writeln!(out, "ret = RSI_ON({}, {})", mode.krl(), cycle.krl());
    out.push_str("IF (ret <> RSIOK) THEN\n  HALT\nENDIF\n\n");
    out.push_str("; Moves as the server commands until it raises Stop\nRSI_MOVECORR()\n\n");
    out.push_str("ret = RSI_OFF()\nIF (ret <> RSIOK) THEN\n  HALT\nENDIF\n");
    out.push_str("ret = RSI_DELETE(contid)\nIF (ret <> RSIOK) THEN\n  HALT\nENDIF\nEND\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Limits;

    fn trajectory() -> Trajectory {
        use std::f64::consts::FRAC_PI_2;
        Trajectory {
            times: vec![0.0, 0.004, 0.008],
            positions: vec![
                [0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, 0.5, 0.0],
                [0.01, -1.57, 1.57, 0.0, 0.5, 0.0],
                [0.2, -FRAC_PI_2, FRAC_PI_2, 0.0, 0.5, -0.1],
            ],
            limits: Limits::symmetric([3.0; 6], [6.0; 6], [12.0; 6]),
        }
    }

    #[test]
    fn the_ethernet_configuration_names_the_server_and_holds_corrections() {
        let xml = ethernet_config("192.168.1.20:49152".parse().unwrap());
        assert!(xml.contains("<IP_NUMBER>192.168.1.20</IP_NUMBER>"));
        assert!(xml.contains("<PORT>49152</PORT>"));
        assert!(xml.contains("<ELEMENT TAG=\"AK.A6\" TYPE=\"DOUBLE\" INDX=\"7\" HOLDON=\"1\" />"));
        assert!(xml.contains("TAG=\"DEF_ASPos\""));
        assert_eq!(xml.matches("HOLDON=\"1\"").count(), 6);
    }

    #[test]
    fn the_files_need_a_real_address() {
        let t = trajectory();
        let any = "0.0.0.0:49152".parse().unwrap();
        assert!(ControllerFiles::new(&t, any, Mode::Absolute, Cycle::Fast).is_err());
        let pc = "10.0.0.2:49152".parse().unwrap();
        let files = ControllerFiles::new(&t, pc, Mode::Absolute, Cycle::Fast).unwrap();
        let names: Vec<&str> = files.files().iter().map(|(n, _)| *n).collect();
        assert_eq!(names, [ETHERNET_FILE, SIGNAL_FLOW_FILE, KRL_FILE]);
    }

    #[test]
    fn the_context_limits_cover_the_trajectory() {
        let text = signal_flow(&trajectory());
        // A1 moves 0..11.46°: limits -1 and 13; A6 moves -5.73..0: -7 and 1.
        assert!(text.contains("LowerLimA1 = -1, UpperLimA1 = 13"), "{text}");
        assert!(text.contains("LowerLimA6 = -7, UpperLimA6 = 1"), "{text}");
        assert!(text.contains("MaxA1 = 13"));
    }

    #[test]
    fn the_krl_moves_to_the_start_and_switches_rsi_in_the_servers_mode() {
        let krl = krl_program(&trajectory(), Mode::Absolute, Cycle::Fast);
        assert!(krl.contains(
            "PTP {A1 0.000000, A2 -90.000000, A3 90.000000, A4 0.000000, A5 28.647890, A6 0.000000}"
        ));
        assert!(krl.contains("ret = RSI_ON(#ABSOLUTE, #IPO_FAST)"));
        let krl = krl_program(&trajectory(), Mode::Relative, Cycle::Ipo);
        assert!(krl.contains("ret = RSI_ON(#RELATIVE, #IPO)"));
        let order = [
            "PTP {",
            "RSI_CREATE",
            "RSI_ON",
            "RSI_MOVECORR",
            "RSI_OFF",
            "RSI_DELETE",
        ];
        let at: Vec<usize> = order.iter().map(|s| krl.find(s).unwrap()).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{krl}");
        assert!(krl.trim_end().ends_with("END"));
    }
}
