cmake_minimum_required(VERSION 3.25)
project(granular_rig VERSION 0.1.0 LANGUAGES CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3")

# CPU level for the hot loops. x86-64-v3 (AVX2, FMA) runs on every machine we use;
# 'generic' gives a portable binary. Note: FMA contraction changes rounding, so
# results are reproducible for a given binary, seed and thread count.
set(RIG_CPU_LEVEL "x86-64-v3" CACHE STRING "value for -march (x86-64, x86-64-v2, x86-64-v3, native, generic)")
if(NOT RIG_CPU_LEVEL STREQUAL "generic")
  add_compile_options(-march=${RIG_CPU_LEVEL})
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# std::sqrt without the errno branch and library fallback in the contact loop
# (nothing here reads errno; a negative argument still yields NaN, which the
# guards catch).
add_compile_options(-fno-math-errno)

find_package(OpenMP REQUIRED COMPONENTS CXX)
# OpenMPI: rig sweep under mpirun (rank 0 hands out the jobs).
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# Google Highway: the pair law compiled per x86 level, the widest chosen at run time.
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(GTest REQUIRED)

add_subdirectory(common)
add_subdirectory(lab_formats)
add_subdirectory(formats)
add_subdirectory(sim)
add_subdirectory(rig)
add_subdirectory(sensors)
add_subdirectory(protocols)
add_subdirectory(web)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
