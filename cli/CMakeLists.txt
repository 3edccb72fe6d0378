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
  help_text.cc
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
                      flowarrest_spdlog)
set_target_properties(flowarrest PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(flowarrest PRIVATE FLOWARREST_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

install(TARGETS flowarrest RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The man page, generated from the help text at build time (help2man, Debian help2man), so
# that the two never disagree.
find_program(FLOWARREST_HELP2MAN help2man)
if(FLOWARREST_HELP2MAN)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/flowarrest.1
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/man_page.sh $<TARGET_FILE:flowarrest> ${PROJECT_BINARY_DIR}/flowarrest.1
    DEPENDS flowarrest ${CMAKE_CURRENT_SOURCE_DIR}/man_page.sh
    COMMENT "flowarrest.1 from the help text")
  add_custom_target(flowarrest_man ALL DEPENDS ${PROJECT_BINARY_DIR}/flowarrest.1)
  install(FILES ${PROJECT_BINARY_DIR}/flowarrest.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(WARNING "help2man not found: no man page is built or installed (Debian: help2man)")
endif()
