//! The DDS domains of the tests: one allocation for every test binary. `cargo test` runs the
//! binaries one after another but a binary's tests side by side, and `cargo nextest` runs
//! everything side by side; two node sets on one domain hear each other (ingest's reports
//! counted twice, launches that exit 3), so no two tests may share a domain.
//! `dds::every_dds_test_has_a_domain_of_its_own` checks this table and that no test names a
//! domain by number.

/// `(who, domain)`: `who` is `<test file>::<test>`, with `/<part>` for a test that needs more
/// than one domain. ROS 2 domains are 0–232; 0 (the default) and 42 (the demo's) are left
/// out, for a user's node set running beside the tests.
pub const DOMAINS: &[(&str, u16)] = &[
    ("dds::processes_over_dds_match_the_in_process_run", 11),
    ("dds::the_joint_method_in_the_nodes_is_evals", 12),
    ("dds::reports_in_arrays_give_the_per_report_results", 13),
    ("dds::thesis_reference", 14),
    (
        "dds::a_restarted_corrector_gets_the_latched_events_and_bad_messages_are_skipped",
        15,
    ),
    (
        "dds::a_subscriber_stalled_for_ten_seconds_loses_nothing_or_says_why",
        16,
    ),
    ("dds::the_whole_thesis_feed_crosses_dds_without_loss", 17),
    (
        "dds::a_node_whose_dds_died_after_a_stop_says_so_and_exits",
        18,
    ),
    (
        "bag::replaying_the_recording_through_the_nodes_gives_the_direct_results",
        19,
    ),
    (
        "dds::a_restarted_bias_estimator_ends_with_the_undisturbed_results",
        20,
    ),
    (
        "dds::a_restarted_association_numbers_on_and_the_results_stay_close",
        21,
    ),
    (
        "dds::a_restarted_ingest_on_a_live_feed_and_the_results_stay_close",
        22,
    ),
    (
        "multihost::nodes_on_two_hosts_joined_by_a_veth_pair_give_the_one_process_results",
        23,
    ),
    (
        "dds::a_slow_subscriber_holds_ingest_and_gets_everything",
        24,
    ),
    (
        "dds::cyclone_dds_reads_our_results_and_feeds_our_ingest/results",
        25,
    ),
    (
        "dds::cyclone_dds_reads_our_results_and_feeds_our_ingest/packets",
        26,
    ),
    (
        "bag::a_killed_recorder_leaves_a_bag_whose_complete_chunks_come_back",
        27,
    ),
    ("bag::bad_bags_get_clear_errors", 29),
    (
        "ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/listen",
        31,
    ),
    (
        "ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/listen_again",
        32,
    ),
    (
        "viz::the_demo_runs_the_nodes_over_dds_and_agrees_with_eval",
        33,
    ),
    (
        "ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/publish",
        39,
    ),
    (
        "tracker::the_tracker_node_puts_out_evals_tracks_from_the_same_corrected_streams",
        41,
    ),
    (
        "dds::a_writer_without_readers_keeps_its_depth_and_no_more",
        44,
    ),
    (
        "examples::the_subscriber_example_gets_the_corrected_reports_of_a_launched_node_set",
        45,
    ),
    (
        "dds::two_ingests_on_one_domain_give_each_report_once_and_killing_one_loses_nothing",
        46,
    ),
];

/// A DDS domain from [`DOMAINS`]: the helpers that start node sets and peers take this, not a
/// number, so a test cannot pick one by hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Domain(u16);

impl Domain {
    /// The domain id.
    pub fn id(self) -> u16 {
        self.0
    }
}

impl std::fmt::Display for Domain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The domain of `who` (an entry of [`DOMAINS`]).
pub fn domain(who: &str) -> Domain {
    DOMAINS
        .iter()
        .find(|(w, _)| *w == who)
        .map(|(_, d)| Domain(*d))
        .unwrap_or_else(|| panic!("no DDS domain for '{who}' in tests/common/domains.rs"))
}
