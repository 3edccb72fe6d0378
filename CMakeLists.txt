cmake_minimum_required(VERSION 3.25)
project(flowarrest VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(FLOWARREST_NATIVE "Optimise for this machine's CPU (-march=native); results may then differ in the last bits from other builds" OFF)
option(FLOWARREST_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLOWARREST_STATIC "Link the program statically, libstdc++ and libc included: one file that runs on another Linux (a cluster's nodes)" OFF)

if(FLOWARREST_STATIC)
  # Every library found from here on is an archive; fmt and spdlog, which Debian ships as
  # shared libraries only, are compiled in from their headers (below).
  set(CMAKE_FIND_LIBRARY_SUFFIXES .a)
  set(CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS} -static")
  set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
endif()

# Every dependency is a Debian package; nothing is downloaded at build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# What the code links for fmt and spdlog: their shared libraries, or in a static build their
# header-only forms (FMT_HEADER_ONLY; spdlog without SPDLOG_COMPILED_LIB).
if(FLOWARREST_STATIC)
  add_library(flowarrest_fmt INTERFACE)
  target_link_libraries(flowarrest_fmt INTERFACE fmt::fmt-header-only)
  add_library(flowarrest_spdlog INTERFACE)
  get_target_property(FLOWARREST_SPDLOG_INCLUDES spdlog::spdlog_header_only INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(flowarrest_spdlog INTERFACE ${FLOWARREST_SPDLOG_INCLUDES})
  target_compile_definitions(flowarrest_spdlog INTERFACE SPDLOG_FMT_EXTERNAL)
  target_link_libraries(flowarrest_spdlog INTERFACE flowarrest_fmt Threads::Threads)
else()
  add_library(flowarrest_fmt INTERFACE)
  target_link_libraries(flowarrest_fmt INTERFACE fmt::fmt)
  add_library(flowarrest_spdlog INTERFACE)
  target_link_libraries(flowarrest_spdlog INTERFACE spdlog::spdlog)
endif()
find_package(CLI11 REQUIRED)
find_package(SQLiteCpp REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Math for the statistics
find_package(GSL REQUIRED)         # the arrest-time model's optimiser
# cmark-gfm renders a report's Markdown as its web page (Debian libcmark-gfm-dev and
# libcmark-gfm-extensions-dev; no CMake config of its own).
find_path(FLOWARREST_CMARK_GFM_INCLUDE_DIR cmark-gfm.h REQUIRED)
find_library(FLOWARREST_CMARK_GFM_LIBRARY cmark-gfm REQUIRED)
find_library(FLOWARREST_CMARK_GFM_EXTENSIONS_LIBRARY cmark-gfm-extensions REQUIRED)

include(GNUInstallDirs)

add_compile_options(-Wall -Wextra -Wpedantic)
if(FLOWARREST_NATIVE)
  add_compile_options(-march=native)
  add_compile_definitions(FLOWARREST_NATIVE_BUILD)
endif()

if(FLOWARREST_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()

add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(campaign)
add_subdirectory(cli)
# The benchmarks link Google Benchmark, which Debian ships shared only: not in a static build.
if(NOT FLOWARREST_STATIC)
  add_subdirectory(bench)
endif()

if(FLOWARREST_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# `cmake --install BUILD --prefix PREFIX`: the program and its man page (cli/), the example
# configs in share/flowarrest/configs/, and the READMEs as docs. The data file that
# configs/lammps_packing_shear.json starts from keeps its place relative to it.
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flowarrest/configs)
install(FILES tests/lammps/data.parity DESTINATION ${CMAKE_INSTALL_DATADIR}/flowarrest/tests/lammps)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES db/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/db)

# Packages (cpack in the build directory): the static build gives a .tar.gz to copy to a
# cluster (binary, configs, docs, man page); the dynamic build a .deb whose dependencies
# dpkg-shlibdeps reads off the binary.
set(CPACK_PACKAGE_NAME flowarrest)
set(CPACK_PACKAGE_VENDOR "the flowarrest developers")
set(CPACK_PACKAGE_CONTACT "the flowarrest developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Phase-diagram campaigns of where sheared granular materials flow and arrest, with a DEM engine")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_README ${PROJECT_SOURCE_DIR}/README.md)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "slurm-client")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
if(FLOWARREST_STATIC)
  set(CPACK_GENERATOR TGZ)
  set(CPACK_PACKAGE_FILE_NAME flowarrest-${PROJECT_VERSION}-linux-x86_64-static)
else()
  set(CPACK_GENERATOR DEB)
endif()
include(CPack)
