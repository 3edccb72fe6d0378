configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/engine/version.h @ONLY)

add_library(flowarrest_engine
  box.cc
  cell_dynamics.cc
  checkpoint.cc
  contact_forces.cc
  final_state.cc
  internal/lammps_text.cc
  internal/staged_judge.cc
  lammps_data.cc
  lammps_dump.cc
  lammps_log.cc
  neighbor_list.cc
  outcome.cc
  observables.cc
  particles.cc
  random_start.cc
  replicate.cc
  run.cc
  run_config.cc
  run_judge.cc
  simd_levels.cc
  simulation.cc
  steady_state.cc
  stress_schedule.cc
  thermo_samples.cc
)
# The batched contact loop vectorises only when sqrt need not set errno and a division may be
# computed where its result is then discarded. Neither changes any result: nothing reads errno
# or enables floating-point traps. No contraction into fused multiply-adds either, even with
# -march=native: the same sum then rounds the same wherever it is inlined, which checkpoint
# resume and the batched loop's reference test rely on.
target_compile_options(flowarrest_engine PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
target_include_directories(flowarrest_engine PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(flowarrest_engine PUBLIC Eigen3::Eigen flowarrest_fmt nlohmann_json::nlohmann_json flowarrest_spdlog)

# The plain pair loop, the oracle the batched one is tested against: test support, linked by the
# tests and the micro-benchmarks, never by the program. Compiled with the engine's options, so
# that the two round alike.
add_library(flowarrest_engine_testing testing/reference_contact_forces.cc)
target_compile_options(flowarrest_engine_testing PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)
target_link_libraries(flowarrest_engine_testing PUBLIC flowarrest_engine)
