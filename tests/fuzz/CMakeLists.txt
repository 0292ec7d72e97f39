# libFuzzer target for the scene parser (CCPLAN_BUILD_FUZZERS=ON; needs clang and its
# libFuzzer runtime, Debian: clang libclang-rt-14-dev). The parser's sources are compiled into
# the target with the sanitizer flags (not linked from the gcc-built library); Eigen,
# nlohmann-json and assimp come from the system as for the library.
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCCPLAN_BUILD_FUZZERS=ON ...
#   cmake --build build-fuzz --target fuzz_scene && ctest --test-dir build-fuzz -L fuzz
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "fuzz_scene: skipped (libFuzzer needs clang; the C++ compiler is ${CMAKE_CXX_COMPILER_ID})")
  return()
endif()

set(CCPLAN_FUZZ_SECONDS 30 CACHE STRING "Seconds the fuzz_scene CTest case fuzzes for (-max_total_time)")
set(CCPLAN_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)

add_executable(fuzz_scene fuzz_scene.cpp ${PROJECT_SOURCE_DIR}/src/collision/scene.cpp ${PROJECT_SOURCE_DIR}/src/io/read_file.cpp)
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_compile_features(fuzz_scene PRIVATE cxx_std_17)
target_compile_definitions(fuzz_scene PRIVATE CCPLAN_FUZZ_MESH_DIR="${PROJECT_SOURCE_DIR}/scenes/meshes")
# -O1 -g and assertions on (Eigen's, nlohmann's) whatever the build type.
target_compile_options(fuzz_scene PRIVATE ${CCPLAN_FUZZ_FLAGS} -O1 -g -fno-omit-frame-pointer -UNDEBUG)
target_link_options(fuzz_scene PRIVATE ${CCPLAN_FUZZ_FLAGS})
target_link_libraries(fuzz_scene PRIVATE Eigen3::Eigen assimp::assimp nlohmann_json::nlohmann_json ccplan_warnings)

# CTest: fuzz a copy of the seed corpus (new inputs go to the build tree, never the sources)
# for CCPLAN_FUZZ_SECONDS; any crash, sanitizer report, timeout or unexpected exception fails
# the test and leaves the reproducer in artifacts/.
set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(_artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts/)
add_test(NAME fuzz_scene_corpus
         COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${_corpus})
add_test(NAME fuzz_scene_artifacts COMMAND ${CMAKE_COMMAND} -E make_directory ${_artifacts})
set_tests_properties(fuzz_scene_corpus fuzz_scene_artifacts PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_scene_dirs)
add_test(NAME fuzz_scene
         COMMAND fuzz_scene -max_total_time=${CCPLAN_FUZZ_SECONDS} -timeout=5 -rss_limit_mb=1024
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/scene.dict -artifact_prefix=${_artifacts}
                 -print_final_stats=1 ${_corpus})
math(EXPR _timeout "${CCPLAN_FUZZ_SECONDS} + 120")
set_tests_properties(fuzz_scene PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_scene_dirs TIMEOUT ${_timeout})
