# Build type, warnings. Release by default: CI has 2 cores and the planner is timed.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
include(GNUInstallDirs)

add_library(ccplan_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ccplan_warnings INTERFACE -Wall -Wextra -Wpedantic)
endif()

# Code for the CPU that builds it, by default: the collision test's kernel is a short SIMD
# chain (pcc.hpp's planarDistanceRange), and FMA, AVX and AVX-512VL's registers make it about
# a third faster than the baseline x86-64 ISA (docs/benchmarks.md, "Build flags"). ccplan is
# built from source where it runs (scripts/, pip install .); for a binary that must run on
# other CPUs set CCPLAN_ARCH to a -march value they all have (e.g. x86-64-v3) or to
# "portable" (no flag).
# Applies to this project's targets only, never to the targets of a project that links it.
set(CCPLAN_ARCH "native" CACHE STRING "CPU the code is built for: native, portable, or a -march value")
if(NOT CCPLAN_ARCH STREQUAL "portable" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=${CCPLAN_ARCH}" CCPLAN_HAS_MARCH_${CCPLAN_ARCH})
  if(NOT CCPLAN_HAS_MARCH_${CCPLAN_ARCH})
    message(FATAL_ERROR "CCPLAN_ARCH: the compiler refuses -march=${CCPLAN_ARCH} (use portable or another value)")
  endif()
  add_compile_options(-march=${CCPLAN_ARCH})
  # GCC 12 (Debian 12's) warns falsely in its own AVX intrinsics as Eigen uses them: "__Y may
  # be used uninitialized" (GCC bug 105593, fixed in 13) and masked loads "partly outside array
  # bounds". The sanitizer builds, which use the same flags, check the real accesses.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized -Wno-array-bounds)
  endif()
  # One Eigen ABI for ccplan and the code that links it, whatever that code's flags (PUBLIC):
  # - Eigen aligns fixed-size types (Matrix4d in Isometry3d, ...) to the widest SIMD register
  #   it sees (16 bytes with SSE2, 32 with AVX, 64 with AVX-512); pinned to 16, ccplan's
  #   structs are laid out as in code built without these flags (FCL's Debian build, a user's);
  # - the pin leaves Eigen's heap alignment at the register width, and at 16 Eigen frees with
  #   free() what at 64 it allocated with its own aligned allocator: a VectorXd made in the
  #   library and destroyed in a user's code built for another CPU would be freed wrongly.
  #   With EIGEN_MALLOC_ALREADY_ALIGNED=0 both sides use Eigen's allocator, whose free reads
  #   the original pointer back whatever the alignment (tests/package builds such a user).
  set(CCPLAN_EIGEN_ABI_DEFINITION EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=0)
endif()

# Sanitized builds for the test command (scripts/test-sanitizers.sh), in their own build
# directories: CCPLAN_SANITIZE=address;undefined (UBSan with float-cast-overflow, every error
# fatal) or thread. Applies to every target of this project, not to prebuilt dependencies.
set(CCPLAN_SANITIZE "" CACHE STRING "Sanitizers: empty, address;undefined, or thread")
if(CCPLAN_SANITIZE)
  set(_ccplan_sanitizers "")
  foreach(_s IN LISTS CCPLAN_SANITIZE)
    if(_s STREQUAL "address")
      list(APPEND _ccplan_sanitizers address)
    elseif(_s STREQUAL "undefined")
      list(APPEND _ccplan_sanitizers undefined float-cast-overflow)
    elseif(_s STREQUAL "thread")
      list(APPEND _ccplan_sanitizers thread)
    else()
      message(FATAL_ERROR "CCPLAN_SANITIZE: unknown sanitizer '${_s}' (address, undefined, thread)")
    endif()
  endforeach()
  list(JOIN _ccplan_sanitizers "," _ccplan_sanitize_flag)
  add_compile_options(-fsanitize=${_ccplan_sanitize_flag} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_ccplan_sanitize_flag})
endif()
