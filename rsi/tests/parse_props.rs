//! Property tests of the datagram parser (fixed seed): random bytes, truncated datagrams,
//! nested and repeated tags never panic and are never taken for a datagram they are not;
//! every datagram written reads back.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use rsi::{format_rob, format_sen, parse_rob, parse_sen, DatagramError, MAX_DATAGRAM};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5253_4921),
        failure_persistence: None,
        ..Config::default()
    }
}

fn axes() -> impl Strategy<Value = [f64; 6]> {
    prop::array::uniform6(-400.0f64..400.0)
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let _ = parse_rob(&bytes);
        let _ = parse_sen(&bytes);
    }

    #[test]
    fn random_tag_soup_never_panics(
        parts in prop::collection::vec(
            prop::sample::select(vec![
                "<Rob>", "</Rob>", "<Rob/>", "<AIPos A1=\"1\" A2=\"2\" A3=\"3\" A4=\"4\" A5=\"5\" A6=\"6\"/>",
                "<AIPos>", "</AIPos>", "<IPOC>", "</IPOC>", "12", "<Delay D=\"1\"/>", "<!--x-->",
                "<?xml version=\"1.0\"?>", "&amp;", "<![CDATA[1]]>", "\"", "=", " ", "<", ">", "/",
            ]),
            0..40,
        )
    ) {
        let text: String = parts.concat();
        if let Ok(rob) = parse_rob(text.as_bytes()) {
            // Whatever is accepted has the one shape: a root holding AIPos and IPOC.
            prop_assert!(text.contains("<AIPos A1="));
            prop_assert!(text.contains("<IPOC>"));
            prop_assert_eq!(rob.actual, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        }
    }

    #[test]
    fn every_truncation_of_a_datagram_is_refused(
        actual in axes(), setpoint in axes(), delay in 0u64..1000, ipoc in any::<u64>(),
        cut in 0.0f64..1.0,
    ) {
        let full = format_rob(&actual, &setpoint, delay, ipoc);
        let n = ((full.len() as f64) * cut) as usize;
        prop_assert!(parse_rob(&full.as_bytes()[..n]).is_err());
    }

    #[test]
    fn a_tag_nested_in_a_child_is_refused(
        actual in axes(), ipoc in any::<u64>(), at in 0usize..4,
    ) {
        let full = format_rob(&actual, &actual, 0, ipoc);
        let children = ["<RIst", "<AIPos", "<ASPos", "<Delay"];
        // Turn one empty child `<X …/>` into `<X …><X/></X>`.
        let start = full.find(children[at]).unwrap();
        let close = start + full[start..].find("/>").unwrap();
        let name = &children[at][1..];
        let nested = format!("{}><{name}/></{name}>{}", &full[..close], &full[close + 2..]);
        prop_assert_eq!(
            parse_rob(nested.as_bytes()),
            Err(DatagramError::Malformed { what: "an element nested inside a child element" })
        );
    }

    #[test]
    fn datagrams_read_back(actual in axes(), setpoint in axes(), delay in 0u64..1_000_000,
                           ipoc in any::<u64>(), stop in any::<bool>()) {
        let rob = parse_rob(format_rob(&actual, &setpoint, delay, ipoc).as_bytes()).unwrap();
        prop_assert_eq!(rob.ipoc, ipoc);
        prop_assert_eq!(rob.delay, Some(delay));
        let read_setpoint = rob.setpoint.unwrap();
        let read = rob.actual.iter().chain(&read_setpoint).copied();
        for (got, wrote) in read.zip(actual.iter().chain(&setpoint)) {
            prop_assert!((got - wrote).abs() <= 5e-7);
        }
        let sen = parse_sen(format_sen(&actual, stop, ipoc).as_bytes()).unwrap();
        prop_assert_eq!((sen.stop, sen.ipoc), (stop, ipoc));
        for (got, wrote) in sen.correction.iter().zip(actual) {
            prop_assert!((got - wrote).abs() <= 5e-10);
        }
    }
}

proptest! {
    #![proptest_config(config(50))]

    #[test]
    fn oversized_datagrams_are_refused_by_size(extra in 1usize..5000, fill in any::<u8>()) {
        let bytes = vec![fill; MAX_DATAGRAM + extra];
        let refused = matches!(parse_rob(&bytes), Err(DatagramError::Oversized { .. }));
        prop_assert!(refused);
    }
}
