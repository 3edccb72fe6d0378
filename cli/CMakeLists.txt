# The default run, compiled in so that `flowarrest run` works with no file at hand.
file(READ ${PROJECT_SOURCE_DIR}/configs/demo.json FLOWARREST_DEMO_CONFIG)
configure_file(demo_config.h.in ${PROJECT_BINARY_DIR}/generated/cli/demo_config.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/demo.json)

# The program: its entry point and one file a subcommand. It is written to the top of the
# build directory, build/flowarrest.
add_executable(flowarrest
  analyze_lammps_command.cc
  campaign_command.cc
  dump_command.cc
  judgement_text.cc
  main.cc
  progress.cc
  query_command.cc
  report_command.cc
  run_command.cc
  start_command.cc
  table_format.cc
  worker_command.cc
)
target_link_libraries(flowarrest PRIVATE flowarrest_campaign flowarrest_reports flowarrest_engine CLI11::CLI11
                      spdlog::spdlog)
set_target_properties(flowarrest PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
