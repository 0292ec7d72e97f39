# Install into a scratch prefix, then configure, build and run tests/package against it
# with find_package(ccplan CONFIG REQUIRED).
set(_ccplan_prefix "${PROJECT_BINARY_DIR}/package-test/prefix")
add_test(NAME package.install
         COMMAND ${CMAKE_COMMAND} --install "${PROJECT_BINARY_DIR}" --prefix "${_ccplan_prefix}")
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP ccplan_installed LABELS package)
add_test(NAME package.consumer
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test "${CMAKE_CURRENT_SOURCE_DIR}/package"
                 "${PROJECT_BINARY_DIR}/package-test/build" --build-generator "${CMAKE_GENERATOR}"
                 --build-options "-DCMAKE_PREFIX_PATH=${_ccplan_prefix}" -DCMAKE_BUILD_TYPE=Release
                 --test-command consumer)
set_tests_properties(package.consumer PROPERTIES FIXTURES_REQUIRED ccplan_installed LABELS package)
