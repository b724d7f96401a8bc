cmake_minimum_required(VERSION 3.20)
# C is enabled because FindHDF5 compiles C probes.
project(im3hrl VERSION 0.1.0 LANGUAGES C CXX)

# Simbody 3.7's headers do not compile as C++20 (ambiguous operator== on ContactGeometryTypeId).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# A fixed ISA level, never -march=native: the ISA changes floating-point bits, so it is part of
# the build fingerprint written into every result file. "auto" picks, once at configure time,
# x86-64-v4 (AVX-512: about 1.8x faster networks) when this machine has it, else x86-64-v3.
set(IM3HRL_ISA "auto" CACHE STRING "-march level: auto, x86-64-v3, x86-64-v4 (recorded in results)")
if(IM3HRL_ISA STREQUAL "auto")
  set(IM3HRL_ISA_RESOLVED "x86-64-v3")
  if(EXISTS /proc/cpuinfo)
    file(READ /proc/cpuinfo im3hrl_cpuinfo)
    set(im3hrl_has_v4 TRUE)
    foreach(flag avx512f avx512bw avx512cd avx512dq avx512vl)
      if(NOT im3hrl_cpuinfo MATCHES " ${flag}( |\n)")
        set(im3hrl_has_v4 FALSE)
      endif()
    endforeach()
    if(im3hrl_has_v4)
      set(IM3HRL_ISA_RESOLVED "x86-64-v4")
    endif()
  endif()
  set(IM3HRL_ISA "${IM3HRL_ISA_RESOLVED}" CACHE STRING
      "-march level: auto, x86-64-v3, x86-64-v4 (recorded in results)" FORCE)
endif()
message(STATUS "im3hrl ISA level: ${IM3HRL_ISA}")
set(IM3HRL_OPT_FLAGS "-O3 -march=${IM3HRL_ISA} -ffp-contract=off")
set(CMAKE_CXX_FLAGS_RELEASE "${IM3HRL_OPT_FLAGS} -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "${IM3HRL_OPT_FLAGS} -g -DNDEBUG")
set(CMAKE_CXX_FLAGS_DEBUG "-O0 -g -march=${IM3HRL_ISA} -ffp-contract=off")
add_compile_options(-Wall -Wextra)
if(IM3HRL_ISA STREQUAL "x86-64-v4" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Wmaybe-uninitialized inside its own AVX-512 intrinsics as Eigen inlines them
  # (a known false positive of the mask-register builtins); nothing of ours is involved.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# OpenMP spreads one trial's work over cores (--trial-threads); without it a trial uses one.
find_package(OpenMP COMPONENTS CXX QUIET)
# oneDNN (Debian's libdnnl-dev) is optional: without it the "onednn" GEMM backend is absent and a
# spec that names it is refused; everything else builds and tests the same.
option(IM3HRL_WITH_ONEDNN "use oneDNN when found" ON)
set(IM3HRL_HAVE_ONEDNN OFF)
set(IM3HRL_ONEDNN_VERSION "none")
if(IM3HRL_WITH_ONEDNN)
  # Debian's dnnl-config.cmake (built with the OpenCL GPU runtime) calls find_package(OpenCL
  # REQUIRED), which stops the configuration even under QUIET when ocl-icd-opencl-dev is missing
  # (it is only a Recommends of libdnnl-dev). So OpenCL is looked for first, and without it the
  # backend is left out with the reason.
  find_package(OpenCL QUIET)
  if(OpenCL_FOUND)
    find_package(dnnl CONFIG QUIET)
  else()
    message(STATUS "im3hrl oneDNN: not looked for without OpenCL (install ocl-icd-opencl-dev)")
  endif()
  find_package(OpenMP COMPONENTS CXX QUIET)
  if(dnnl_FOUND AND OpenMP_CXX_FOUND)
    set(IM3HRL_HAVE_ONEDNN ON)
    set(IM3HRL_ONEDNN_VERSION "${dnnl_VERSION}")
  endif()
endif()
message(STATUS "im3hrl oneDNN backend: ${IM3HRL_HAVE_ONEDNN} (${IM3HRL_ONEDNN_VERSION})")
# MPI (Debian's libopenmpi-dev) is optional: without it `run --mpi` is refused with the reason.
option(IM3HRL_WITH_MPI "use MPI when found" ON)
set(IM3HRL_HAVE_MPI OFF)
if(IM3HRL_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(IM3HRL_HAVE_MPI ON)
  endif()
endif()
message(STATUS "im3hrl MPI: ${IM3HRL_HAVE_MPI} (${MPIEXEC_EXECUTABLE})")
if(HDF5_IS_PARALLEL)
  message(FATAL_ERROR "im3hrl needs the serial HDF5 (libhdf5-dev), not an MPI variant")
endif()

# The build fingerprint (git commit, compiler, flags, ISA, library versions) is regenerated on
# every build so that it never goes stale; the file is rewritten only when its content changes.
set(IM3HRL_BUILD_INFO_CC ${CMAKE_BINARY_DIR}/generated/build_info.cc)
string(TOUPPER "${CMAKE_BUILD_TYPE}" IM3HRL_BUILD_TYPE_UPPER)
add_custom_target(im3hrl_build_info
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DOUTPUT=${IM3HRL_BUILD_INFO_CC}
    -DCOMPILER=${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}
    "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${IM3HRL_BUILD_TYPE_UPPER}}"
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DISA=${IM3HRL_ISA}
    -DEIGEN_VERSION=${Eigen3_VERSION}
    -DSIMBODY_VERSION=${Simbody_VERSION}
    -DHDF5_VERSION=${HDF5_VERSION}
    -DTOMLPP_VERSION=${tomlplusplus_VERSION}
    -DCLI11_VERSION=${CLI11_VERSION}
    -DONEDNN_VERSION=${IM3HRL_ONEDNN_VERSION}
    -P ${CMAKE_SOURCE_DIR}/cmake/GenerateBuildInfo.cmake
  BYPRODUCTS ${IM3HRL_BUILD_INFO_CC}
  COMMENT "Build fingerprint")

add_subdirectory(engine)
add_subdirectory(sim)
add_subdirectory(algorithms)
add_subdirectory(experiments)

# libFuzzer targets for the input readers (clang; scripts/fuzz.sh builds and runs them).
option(IM3HRL_FUZZ "build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(IM3HRL_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
