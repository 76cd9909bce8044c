//! The subset of KRL tamp writes, as data: what [`super::writer`] prints and
//! [`super::reader`] reads back, in the controller's units (mm, degrees, %, m/s).

/// A KRL FRAME: X, Y, Z \[mm\], A, B, C \[deg\] (rotation Rz(A) · Ry(B) · Rx(C)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// X, Y, Z \[mm\].
    pub xyz: [f64; 3],
    /// A, B, C \[deg\].
    pub abc: [f64; 3],
}

impl Frame {
    /// The frame of an isometry given in metres.
    pub fn from_isometry(p: &nalgebra::Isometry3<f64>) -> Self {
        let t = p.translation.vector * 1e3;
        let (c, b, a) = p.rotation.euler_angles();
        Self {
            xyz: [t.x, t.y, t.z],
            abc: [a.to_degrees(), b.to_degrees(), c.to_degrees()],
        }
    }

    /// The isometry (metres) of the frame.
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        let [a, b, c] = self.abc.map(f64::to_radians);
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(self.xyz[0] * 1e-3, self.xyz[1] * 1e-3, self.xyz[2] * 1e-3),
            nalgebra::UnitQuaternion::from_euler_angles(c, b, a),
        )
    }
}

/// `$LOAD`: mass \[kg\], centre of mass (a frame in FLANGE) and inertia \[kg m²\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// `$LOAD.M` \[kg\].
    pub mass: f64,
    /// `$LOAD.CM`.
    pub center: Frame,
    /// `$LOAD.J` X, Y, Z \[kg m²\].
    pub inertia: [f64; 3],
}

/// Where a motion ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// An E6AXIS point: A1 … A6 \[deg\].
    Axis([f64; 6]),
    /// An E6POS point in `$BASE`, with Status and Turn.
    Pos {
        /// X … C.
        frame: Frame,
        /// Status.
        s: u32,
        /// Turn.
        t: u32,
    },
}

/// How a motion ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Approx {
    /// Exact stop.
    Exact,
    /// `C_PTP` with `$APO.CPTP` \[%\].
    Ptp(f64),
    /// `C_DIS` with `$APO.CDIS` \[mm\].
    Dis(f64),
}

/// What the program does after a gripper output: wait a time, or for an input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Wait {
    /// `WAIT SEC` \[s\].
    Sec(f64),
    /// `WAIT FOR $IN[input]`, halting after `timeout` \[s\].
    Input {
        /// The input.
        input: u32,
        /// The timeout \[s\].
        timeout: f64,
        /// The timer.
        timer: u32,
    },
}

/// One step of the program.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `PTP` (to an E6AXIS point) or `LIN` (to an E6POS point).
    Move {
        /// LIN when true.
        lin: bool,
        /// A PTP that is one segment of a vertical line written as short PTP motions (a line
        /// the controller's LIN cannot run: it changes the configuration): its point is named
        /// `XLn`, and it is checked as the line it stands for.
        on_line: bool,
        /// The target.
        target: Target,
        /// Approximation.
        approx: Approx,
        /// `$VEL_AXIS[1..6]` \[%\] (PTP).
        vel_axis: [f64; 6],
        /// `$VEL.CP` \[m/s\] (LIN).
        vel_cp: f64,
    },
    /// `$OUT[output] = close`, then the wait.
    Gripper {
        /// The output.
        output: u32,
        /// TRUE: close.
        close: bool,
        /// What follows.
        wait: Wait,
    },
}

/// A whole program: the main program's settings and HOME, then the steps of its modules in
/// call order.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The main program's name.
    pub name: String,
    /// `$BASE`.
    pub base: Frame,
    /// `$TOOL`.
    pub tool: Frame,
    /// `$LOAD`.
    pub load: Load,
    /// `$ACC.CP` \[m/s²\].
    pub acc_cp: f64,
    /// HOME \[deg\], the first PTP.
    pub home: [f64; 6],
    /// `$VEL_AXIS` of the first PTP \[%\].
    pub home_vel: f64,
    /// The modules: name and steps.
    pub modules: Vec<(String, Vec<Step>)>,
}

impl Program {
    /// Every step of every module, in order.
    pub fn steps(&self) -> impl Iterator<Item = &Step> {
        self.modules.iter().flat_map(|(_, s)| s.iter())
    }
}
