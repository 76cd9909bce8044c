//! The two datagrams of Ethernet RSI: the controller's `<Rob>` and the server's `<Sen>`.
//!
//! Both are one small XML element whose children are either empty elements carrying
//! attributes (`<AIPos A1="…" … A6="…"/>`) or elements holding a short text (`<IPOC>…</IPOC>`).
//! The parser reads exactly that subset, with strict bounds: at most [`MAX_DATAGRAM`] bytes,
//! UTF-8, one root element, children one level deep (a tag nested in a child is an error, not
//! something skipped), no text directly in the root, nothing but whitespace or comments after
//! it. Unknown children (`<RIst>`, `<Tech>`, `<DiL>` …) are accepted and ignored, so a
//! configuration that sends more than the server needs still works. It never panics, on any
//! bytes (property-tested).

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use thiserror::Error;

use crate::{Axes, AXIS_NAMES};

/// The largest datagram accepted \[bytes\]. The controller's `<Rob>` with every field of the
/// configurations in the crate docs is about 600 bytes; RSI's own receive buffer is smaller
/// than this.
pub const MAX_DATAGRAM: usize = 4096;

/// The most children the root may hold (the configurations here use six).
const MAX_CHILDREN: usize = 64;

/// What the controller sends every cycle, as far as the server reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct RobDatagram {
    /// `<AIPos>`: the actual axis positions A1…A6 \[deg\].
    pub actual: Axes,
    /// `<ASPos>`: the set-point axis positions A1…A6 \[deg\], if the configuration sends them.
    pub setpoint: Option<Axes>,
    /// `<Delay D="…"/>`: how many of the server's replies the controller has counted as late
    /// since RSI was switched on, if the configuration sends it.
    pub delay: Option<u64>,
    /// `<IPOC>`: the controller's cycle stamp, to be echoed in the reply.
    pub ipoc: u64,
}

/// The server's reply, as the simulator reads it back.
#[derive(Debug, Clone, PartialEq)]
pub struct SenDatagram {
    /// `<AK>`: the axis correction A1…A6 \[deg\].
    pub correction: Axes,
    /// `<Stop>`: true asks the RSI context to end (`RSI_MOVECORR()` returns).
    pub stop: bool,
    /// `<IPOC>`: the stamp of the `<Rob>` this answers.
    pub ipoc: u64,
}

/// Why a datagram was not read.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum DatagramError {
    /// Longer than [`MAX_DATAGRAM`].
    #[error("datagram of {size} bytes or more exceeds the limit of {limit} bytes")]
    Oversized {
        /// Its size (at least this) \[bytes\].
        size: usize,
        /// [`MAX_DATAGRAM`].
        limit: usize,
    },
    /// Not well-formed XML of the accepted subset.
    #[error("malformed datagram: {what}")]
    Malformed {
        /// What is wrong.
        what: &'static str,
    },
    /// A root other than the one expected.
    #[error("root element is not <{expected}>")]
    WrongRoot {
        /// The root expected.
        expected: &'static str,
    },
    /// A required element is missing.
    #[error("element <{element}> is missing")]
    Missing {
        /// Its name.
        element: &'static str,
    },
    /// An element appears twice.
    #[error("element <{element}> appears twice")]
    Duplicate {
        /// Its name.
        element: &'static str,
    },
    /// A value is not a number of the expected kind.
    #[error("<{element}> {field} is not a finite number of the expected kind")]
    BadValue {
        /// The element.
        element: &'static str,
        /// The attribute, or `text`.
        field: &'static str,
    },
}

fn malformed(what: &'static str) -> DatagramError {
    DatagramError::Malformed { what }
}

/// One child of the root: its name, attributes and text, all borrowed or copied from the
/// datagram (bounded by its size).
#[derive(Debug, Default)]
struct Child {
    name: String,
    attributes: Vec<(String, String)>,
    text: String,
}

impl Child {
    fn attribute(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

fn name_of(e: &BytesStart<'_>) -> Result<String, DatagramError> {
    std::str::from_utf8(e.name().as_ref())
        .map(str::to_owned)
        .map_err(|_| malformed("a tag name is not UTF-8"))
}

fn child_of(e: &BytesStart<'_>) -> Result<Child, DatagramError> {
    let mut child = Child {
        name: name_of(e)?,
        ..Child::default()
    };
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|_| malformed("an attribute is not well-formed"))?;
        let key = std::str::from_utf8(attribute.key.as_ref())
            .map_err(|_| malformed("an attribute name is not UTF-8"))?;
        let value = std::str::from_utf8(&attribute.value)
            .map_err(|_| malformed("an attribute value is not UTF-8"))?;
        child.attributes.push((key.to_owned(), value.to_owned()));
    }
    Ok(child)
}

/// The tree being read: the root's name, whether it is closed, the child being read and
/// the children read.
#[derive(Default)]
struct Tree {
    root: Option<String>,
    closed: bool,
    open: Option<Child>,
    children: Vec<Child>,
}

impl Tree {
    /// A start tag (`empty`: `<tag …/>`).
    fn element(&mut self, e: &BytesStart<'_>, empty: bool) -> Result<(), DatagramError> {
        if self.closed {
            return Err(malformed("a second root element"));
        }
        if self.root.is_none() {
            self.root = Some(name_of(e)?);
            self.closed = empty;
            return Ok(());
        }
        if self.open.is_some() {
            return Err(malformed("an element nested inside a child element"));
        }
        let child = child_of(e)?;
        if empty {
            self.children.push(child);
        } else {
            self.open = Some(child);
        }
        if self.children.len() > MAX_CHILDREN {
            return Err(malformed("too many child elements"));
        }
        Ok(())
    }

    fn end(&mut self) -> Result<(), DatagramError> {
        match self.open.take() {
            Some(child) => self.children.push(child),
            None if self.root.is_some() && !self.closed => self.closed = true,
            None => return Err(malformed("an end tag without a start tag")),
        }
        Ok(())
    }

    fn text(&mut self, text: &str) -> Result<(), DatagramError> {
        match self.open.as_mut() {
            Some(child) => child.text.push_str(text),
            None if text.trim().is_empty() => {}
            None => return Err(malformed("text outside a child element")),
        }
        Ok(())
    }
}

/// Reads the root's name and its children.
fn read_tree(bytes: &[u8]) -> Result<(String, Vec<Child>), DatagramError> {
    if bytes.len() > MAX_DATAGRAM {
        return Err(DatagramError::Oversized {
            size: bytes.len(),
            limit: MAX_DATAGRAM,
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|_| malformed("not UTF-8"))?;
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut tree = Tree::default();
    loop {
        match reader.read_event() {
            Err(_) => return Err(malformed("not well-formed XML")),
            Ok(Event::Eof) => break,
            Ok(Event::Comment(_) | Event::Decl(_)) => {}
            Ok(Event::PI(_) | Event::DocType(_) | Event::CData(_) | Event::GeneralRef(_)) => {
                return Err(malformed(
                    "processing instructions, DTDs, CDATA and entities are not accepted",
                ));
            }
            Ok(Event::Text(t)) => {
                tree.text(&t.decode().map_err(|_| malformed("text is not UTF-8"))?)?
            }
            Ok(Event::Start(e)) => tree.element(&e, false)?,
            Ok(Event::Empty(e)) => tree.element(&e, true)?,
            Ok(Event::End(_)) => tree.end()?,
        }
    }
    match tree.root {
        Some(name) if tree.closed && tree.open.is_none() => Ok((name, tree.children)),
        Some(_) => Err(malformed("truncated: the root element is not closed")),
        None => Err(malformed("no root element")),
    }
}

/// Finds the one child named `name`.
fn one<'c>(children: &'c [Child], name: &'static str) -> Result<Option<&'c Child>, DatagramError> {
    let mut found = children.iter().filter(|c| c.name == name);
    let first = found.next();
    if found.next().is_some() {
        return Err(DatagramError::Duplicate { element: name });
    }
    Ok(first)
}

fn axes(child: &Child, element: &'static str) -> Result<Axes, DatagramError> {
    let mut out = [0.0; 6];
    for (value, name) in out.iter_mut().zip(AXIS_NAMES) {
        let text = child.attribute(name).ok_or(DatagramError::BadValue {
            element,
            field: name,
        })?;
        *value = text
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or(DatagramError::BadValue {
                element,
                field: name,
            })?;
    }
    Ok(out)
}

fn ipoc(children: &[Child]) -> Result<u64, DatagramError> {
    let child = one(children, "IPOC")?.ok_or(DatagramError::Missing { element: "IPOC" })?;
    child
        .text
        .trim()
        .parse::<u64>()
        .map_err(|_| DatagramError::BadValue {
            element: "IPOC",
            field: "text",
        })
}

/// Reads the controller's `<Rob>` datagram.
///
/// # Example
/// ```
/// let xml = br#"<Rob Type="KUKA"><RIst X="0" Y="0" Z="0" A="0" B="0" C="0"/>
///   <AIPos A1="0.5" A2="-90" A3="90" A4="0" A5="0" A6="0"/>
///   <ASPos A1="0.5" A2="-90" A3="90" A4="0" A5="0" A6="0"/>
///   <Delay D="0"/><IPOC>4208915</IPOC></Rob>"#;
/// let rob = rsi::parse_rob(xml).unwrap();
/// assert_eq!(rob.actual[1], -90.0);
/// assert_eq!(rob.ipoc, 4208915);
/// ```
pub fn parse_rob(bytes: &[u8]) -> Result<RobDatagram, DatagramError> {
    let (root, children) = read_tree(bytes)?;
    if root != "Rob" {
        return Err(DatagramError::WrongRoot { expected: "Rob" });
    }
    let actual = one(&children, "AIPos")?.ok_or(DatagramError::Missing { element: "AIPos" })?;
    let setpoint = one(&children, "ASPos")?
        .map(|c| axes(c, "ASPos"))
        .transpose()?;
    let delay = one(&children, "Delay")?
        .map(|c| {
            c.attribute("D")
                .and_then(|d| d.trim().parse::<u64>().ok())
                .ok_or(DatagramError::BadValue {
                    element: "Delay",
                    field: "D",
                })
        })
        .transpose()?;
    Ok(RobDatagram {
        actual: axes(actual, "AIPos")?,
        setpoint,
        delay,
        ipoc: ipoc(&children)?,
    })
}

/// Reads a server's `<Sen>` datagram (the controller's side; the simulator uses it).
pub fn parse_sen(bytes: &[u8]) -> Result<SenDatagram, DatagramError> {
    let (root, children) = read_tree(bytes)?;
    if root != "Sen" {
        return Err(DatagramError::WrongRoot { expected: "Sen" });
    }
    let ak = one(&children, "AK")?.ok_or(DatagramError::Missing { element: "AK" })?;
    let stop = match one(&children, "Stop")?.map(|c| c.text.trim()) {
        None | Some("0") => false,
        Some("1") => true,
        Some(_) => {
            return Err(DatagramError::BadValue {
                element: "Stop",
                field: "text",
            })
        }
    };
    Ok(SenDatagram {
        correction: axes(ak, "AK")?,
        stop,
        ipoc: ipoc(&children)?,
    })
}

/// The `Type` attribute of `<Sen>`; the Ethernet configuration's `SENTYPE` names the same.
pub const SEN_TYPE: &str = "tamp";

/// Decimals of a correction in `<AK>` \[deg\]: 1e-9 deg is 1.7e-11 rad, far below what the
/// trajectory file resolves (1e-9 rad).
pub const CORRECTION_DECIMALS: usize = 9;

/// Writes the server's reply: the axis correction \[deg\], the stop flag and the echoed
/// `<IPOC>`. The corrections must be finite (the server checks them before).
///
/// # Example
/// ```
/// let text = rsi::format_sen(&[1.0, 0.0, 0.0, 0.0, 0.0, -2.5], false, 42);
/// assert!(text.starts_with("<Sen Type=\"tamp\"><AK A1=\"1.000000000\""));
/// let back = rsi::parse_sen(text.as_bytes()).unwrap();
/// assert_eq!(back.correction[5], -2.5);
/// assert_eq!(back.ipoc, 42);
/// ```
pub fn format_sen(correction: &Axes, stop: bool, ipoc: u64) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(200);
    let _ = write!(out, "<Sen Type=\"{SEN_TYPE}\"><AK");
    for (value, name) in correction.iter().zip(AXIS_NAMES) {
        let _ = write!(
            out,
            " {name}=\"{value:.prec$}\"",
            prec = CORRECTION_DECIMALS
        );
    }
    let _ = write!(
        out,
        "/><Stop>{}</Stop><IPOC>{ipoc}</IPOC></Sen>",
        u8::from(stop)
    );
    out
}

/// Writes a controller's `<Rob>` datagram (the simulator's side), with positions \[deg\]
/// written to 6 decimals, as an Ethernet object with `Precision` 6 would.
pub fn format_rob(actual: &Axes, setpoint: &Axes, delay: u64, ipoc: u64) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(400);
    out.push_str(
        "<Rob Type=\"KUKA\"><RIst X=\"0.0\" Y=\"0.0\" Z=\"0.0\" A=\"0.0\" B=\"0.0\" C=\"0.0\"/>",
    );
    for (tag, values) in [("AIPos", actual), ("ASPos", setpoint)] {
        let _ = write!(out, "<{tag}");
        for (value, name) in values.iter().zip(AXIS_NAMES) {
            let _ = write!(out, " {name}=\"{value:.6}\"");
        }
        out.push_str("/>");
    }
    let _ = write!(out, "<Delay D=\"{delay}\"/><IPOC>{ipoc}</IPOC></Rob>");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROB: &str = r#"<Rob Type="KUKA">
<RIst X="445.0" Y="0.0" Z="890.0" A="180.0" B="0.0" C="180.0" />
<RSol X="445.0" Y="0.0" Z="890.0" A="180.0" B="0.0" C="180.0" />
<AIPos A1="1.5" A2="-90.0" A3="90.0" A4="0.0" A5="45.0" A6="-0.25" />
<ASPos A1="1.5" A2="-90.0" A3="90.0" A4="0.0" A5="45.0" A6="-0.25" />
<Delay D="3" />
<IPOC>123456</IPOC>
</Rob>"#;

    #[test]
    fn reads_the_public_drivers_rob_shape() {
        let rob = parse_rob(ROB.as_bytes()).unwrap();
        assert_eq!(rob.actual, [1.5, -90.0, 90.0, 0.0, 45.0, -0.25]);
        assert_eq!(rob.setpoint, Some(rob.actual));
        assert_eq!(rob.delay, Some(3));
        assert_eq!(rob.ipoc, 123456);
    }

    #[test]
    fn optional_fields_may_be_absent_and_unknown_ones_are_ignored() {
        let xml = r#"<?xml version="1.0"?><Rob><!-- c --><EIPos E1="0"/><Tech C11="1"/>
            <AIPos A1="0" A2="0" A3="0" A4="0" A5="0" A6="7e-1"/><IPOC>9</IPOC></Rob>"#;
        let rob = parse_rob(xml.as_bytes()).unwrap();
        assert_eq!(rob.actual[5], 0.7);
        assert_eq!(rob.setpoint, None);
        assert_eq!(rob.delay, None);
    }

    #[test]
    fn rejects_what_is_not_the_subset() {
        let cases: &[(&str, DatagramError)] = &[
            ("", malformed("no root element")),
            ("<Rob>", malformed("truncated: the root element is not closed")),
            (
                &ROB[..ROB.len() - 3],
                malformed("not well-formed XML"),
            ),
            (
                "<Rob><AIPos A1=\"0\"><X/></AIPos></Rob>",
                malformed("an element nested inside a child element"),
            ),
            ("<Rob>text</Rob>", malformed("text outside a child element")),
            ("<Rob/><Rob/>", malformed("a second root element")),
            ("<Sen/>", DatagramError::WrongRoot { expected: "Rob" }),
            ("<Rob><IPOC>1</IPOC></Rob>", DatagramError::Missing { element: "AIPos" }),
            (
                "<Rob><AIPos A1=\"0\" A2=\"0\" A3=\"0\" A4=\"0\" A5=\"0\" A6=\"NaN\"/><IPOC>1</IPOC></Rob>",
                DatagramError::BadValue { element: "AIPos", field: "A6" },
            ),
            (
                "<Rob><AIPos A1=\"0\" A2=\"0\" A3=\"0\" A4=\"0\" A5=\"0\" A6=\"0\"/><IPOC>-1</IPOC></Rob>",
                DatagramError::BadValue { element: "IPOC", field: "text" },
            ),
            (
                "<Rob><AIPos A1=\"0\" A2=\"0\" A3=\"0\" A4=\"0\" A5=\"0\" A6=\"0\"/><IPOC>1</IPOC><IPOC>2</IPOC></Rob>",
                DatagramError::Duplicate { element: "IPOC" },
            ),
            ("<Rob>&amp;</Rob>", malformed("processing instructions, DTDs, CDATA and entities are not accepted")),
        ];
        for (xml, expected) in cases {
            assert_eq!(parse_rob(xml.as_bytes()).as_ref(), Err(expected), "{xml}");
        }
        let big = vec![b' '; MAX_DATAGRAM + 1];
        assert!(matches!(
            parse_rob(&big),
            Err(DatagramError::Oversized { size, .. }) if size == MAX_DATAGRAM + 1
        ));
    }

    #[test]
    fn sen_round_trips_and_rob_written_by_the_simulator_reads_back() {
        let ak = [0.1, -0.2, 1e-9, 170.0, -0.000000001, 3.0];
        let sen = parse_sen(format_sen(&ak, true, 77).as_bytes()).unwrap();
        assert_eq!(sen.correction, ak);
        assert!(sen.stop);
        assert_eq!(sen.ipoc, 77);
        let q = [10.0, -90.0, 90.0, 0.0, 1.25, -3.5];
        let rob = parse_rob(format_rob(&q, &q, 2, 8).as_bytes()).unwrap();
        assert_eq!(rob.actual, q);
        assert_eq!(rob.delay, Some(2));
    }
}
