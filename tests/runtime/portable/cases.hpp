#pragma once
// The portable runtime test cases, in run order. Each X(name) is a `void name()` defined in one
// of the test_*.cpp files beside this header.
#define GPSPLACE_PORTABLE_TESTS(X)                   \
  X(crc32_matches_reference_vector)                  \
  X(blob_round_trip_preserves_every_field)           \
  X(blob_rejects_container_errors)                   \
  X(blob_rejects_section_table_errors)               \
  X(blob_rejects_bad_dimensions)                     \
  X(blob_rejects_bad_values)                         \
  X(blob_rejects_inconsistent_sections)              \
  X(blob_error_reports_offending_offset)             \
  X(rng_matches_reference_xoshiro128ss)              \
  X(rng_same_seed_same_stream)                       \
  X(ziggurat_tables_are_consistent)                  \
  X(repro_exp_and_log_are_accurate)                  \
  X(gaussian_moments_match_standard_normal)          \
  X(tvlg_step_matches_double_reference)              \
  X(tvlg_generic_action_dim_matches_reference)       \
  X(tvlg_noise_statistics_match_covariance)          \
  X(tvlg_clamps_increment_then_position)             \
  X(tvlg_step_follows_documented_order_bit_for_bit)  \
  X(tvlg_refuses_an_action_that_overflows)           \
  X(tvlg_rejects_out_of_range_indices)               \
  X(arena_too_small_is_reported)                     \
  X(build_state_matches_double_reference)            \
  X(loop_runs_episode_to_done)                       \
  X(loop_faults_on_bad_frames_and_holds_setpoint)    \
  X(loop_faults_on_an_action_that_overflows)         \
  X(loop_watchdog_faults_when_frames_stop)           \
  X(loop_rejects_invalid_transitions)                \
  X(replay_hash_depends_on_every_output)

namespace gpsplace::testing {
#define GPSPLACE_DECLARE_TEST(name) void name();
GPSPLACE_PORTABLE_TESTS(GPSPLACE_DECLARE_TEST)
#undef GPSPLACE_DECLARE_TEST
}  // namespace gpsplace::testing
