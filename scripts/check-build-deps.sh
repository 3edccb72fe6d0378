#!/usr/bin/env bash
# What the build needs, checked without a package manager: the tools on PATH, then the
# libraries by CMake's own find_package in a probe project. Prints each missing one with its
# package names for apt, dnf, Spack and conda, and exits 1 when any is missing.
# scripts/setup.sh runs it on a system without dpkg and apt; it can also be run by hand
# (for example after `module load ...` on a cluster).
#
#   scripts/check-build-deps.sh [--quiet]
set -uo pipefail
quiet=${1:-}

# need | apt | dnf | Spack | conda (conda-forge); "-" where the distribution has none known.
TABLE="\
cmake|cmake|cmake|cmake|cmake
c++|g++|gcc-c++|gcc|cxx-compiler
make|make|make|gmake|make
Eigen3|libeigen3-dev|eigen3-devel|eigen|eigen
nlohmann_json|nlohmann-json3-dev|json-devel|nlohmann-json|nlohmann_json
fmt|libfmt-dev|fmt-devel|fmt|fmt
spdlog|libspdlog-dev|spdlog-devel|spdlog|spdlog
CLI11|libcli11-dev|cli11-devel|cli11|cli11
SQLiteCpp|libsqlitecpp-dev|sqlitecpp-devel|-|-
Boost|libboost-math-dev|boost-devel|boost|boost-cpp
GSL|libgsl-dev|gsl-devel|gsl|gsl
cmark-gfm|libcmark-gfm-dev libcmark-gfm-extensions-dev|-|-|-
GTest|libgtest-dev|gtest-devel|googletest|gtest
gnuplot|gnuplot-nox|gnuplot|gnuplot|gnuplot"

missing=()
for tool in cmake c++ make; do command -v "$tool" >/dev/null || missing+=("$tool"); done
if [ ${#missing[@]} -eq 0 ]; then
  # CMake's own find_package, as the build calls it (CMakeLists.txt), in a throw-away project.
  probe=$(mktemp -d)
  trap 'rm -rf "$probe"' EXIT
  cat > "$probe/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(flowarrest_dependency_probe LANGUAGES CXX)
foreach(spec "Eigen3 3.4 NO_MODULE" "nlohmann_json 3" "fmt" "spdlog" "CLI11" "SQLiteCpp" "Boost 1.74" "GSL" "GTest")
  separate_arguments(args UNIX_COMMAND "${spec}")
  list(GET args 0 name)
  find_package(${args} QUIET)
  if(${name}_FOUND)
    message(STATUS "probe: ${name} found")
  else()
    message(STATUS "probe: ${name} missing")
  endif()
endforeach()
find_library(cmark_gfm cmark-gfm)
find_library(cmark_gfm_extensions cmark-gfm-extensions)
find_path(cmark_gfm_h cmark-gfm.h)
if(cmark_gfm AND cmark_gfm_extensions AND cmark_gfm_h)
  message(STATUS "probe: cmark-gfm found")
else()
  message(STATUS "probe: cmark-gfm missing")
endif()
CMAKE
  if ! cmake -S "$probe" -B "$probe/build" >"$probe/log" 2>&1; then
    grep -q 'CMake 3.25 or higher is required' "$probe/log" && missing+=("cmake")
    grep -qi 'compiler' "$probe/log" && missing+=("c++")
  fi
  while read -r name; do missing+=("$name"); done < <(sed -n 's/.*probe: \(.*\) missing$/\1/p' "$probe/log")
fi
command -v gnuplot >/dev/null || gnuplot_missing=1

if [ ${#missing[@]} -eq 0 ]; then
  [ -n "$quiet" ] || echo "==> everything the build needs is there"
  [ -z "${gnuplot_missing:-}" ] || echo "==> note: gnuplot is not on PATH: the reports' figures need it at run time"
  exit 0
fi
echo "error: the build needs what this system lacks (no dpkg/apt here to install it):" >&2
printf '  %-14s %-20s %-18s %-15s %s\n' "missing" "apt" "dnf" "Spack" "conda" >&2
for name in "${missing[@]}"; do
  row=$(grep "^$name|" <<<"$TABLE" || echo "$name|?|?|?|?")
  IFS='|' read -r need apt dnf spack conda <<<"$row"
  printf '  %-14s %-20s %-18s %-15s %s\n' "$need" "$apt" "$dnf" "$spack" "$conda" >&2
done
echo "  (\"-\": none known there; SQLiteCpp then builds from its source with CMake)" >&2
echo "Install or load those (e.g. module load ...), then run the script again." >&2
exit 1
