//! Construction errors and the small public helpers.

use super::*;

#[test]
fn a_logger_needs_a_sink() {
    match Logger::new(options(), &[]) {
        Err(VizError::Rerun(m)) => assert!(m.contains("no sink"), "{m}"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a logger without a sink"),
    }
}

#[test]
fn a_viewer_address_that_does_not_parse_is_refused_before_any_connection() {
    match Logger::new(options(), &[Sink::Connect("not an address".into())]) {
        Err(VizError::Url { url, .. }) => assert_eq!(url, "not an address"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a logger with a bad address"),
    }
    // without a scheme there is nothing to probe
    assert!(crate::probe_viewer("no scheme").is_ok());
}

#[test]
fn entity_ids_are_lower_case_without_separators() {
    assert_eq!(crate::entity_id("3C65A1"), "3c65a1");
    assert_eq!(crate::entity_id("A1234#0"), "a1234_0");
    assert_eq!(crate::entity_id("a/b c"), "a_b_c");
}

#[test]
fn the_constants_of_the_recording() {
    assert_eq!(crate::APP_ID, "survfuse");
    assert_eq!(crate::TIMELINE, "time");
    assert_eq!(crate::DEFAULT_VIEWER, "rerun+http://127.0.0.1:9876/proxy");
    assert_eq!(crate::DELIVERY_TIMEOUT, std::time::Duration::from_secs(30));
}
