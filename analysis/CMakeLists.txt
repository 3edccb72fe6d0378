# The statistics: critical values from run records (the outcome model, the censored
# arrest-time model, ...). Pure functions with their tests on synthetic data beside them.
add_library(flowarrest_analysis
  arrest_time_model.cc
  boundary_models.cc
  bracket.cc
  critical_point.cc
  design.cc
  finite_size.cc
  line_fit.cc
  line_offset.cc
  outcome_model.cc
  state_point_groups.cc
)
target_include_directories(flowarrest_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flowarrest_analysis PUBLIC Boost::headers flowarrest_db PRIVATE GSL::gsl flowarrest_fmt)

if(FLOWARREST_BUILD_TESTS)
  add_executable(flowarrest_analysis_tests
    arrest_time_model_test.cc
    boundary_models_test.cc
    bracket_test.cc
    critical_point_test.cc
    design_test.cc
    finite_size_test.cc
    line_fit_test.cc
    line_offset_test.cc
    outcome_model_test.cc
  )
  target_link_libraries(flowarrest_analysis_tests PRIVATE flowarrest_analysis flowarrest_fmt GTest::gtest_main)
  gtest_discover_tests(flowarrest_analysis_tests DISCOVERY_TIMEOUT 60)
endif()
