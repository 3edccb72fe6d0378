# The default run, compiled in so that `flowarrest run` works with no file at hand.
file(READ ${PROJECT_SOURCE_DIR}/configs/demo.json FLOWARREST_DEMO_CONFIG)
configure_file(demo_config.h.in ${PROJECT_BINARY_DIR}/generated/campaign/demo_config.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/demo.json)

add_executable(flowarrest main.cc run_command.cc progress.cc)
target_link_libraries(flowarrest PRIVATE flowarrest_engine CLI11::CLI11 spdlog::spdlog)
