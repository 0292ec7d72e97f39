# The Python module ccplan._ccplan (pybind11). Off by default; pyproject.toml turns it on for
# `pip install .`. Works with pip's pybind11 (preferred: `python -m pybind11 --cmakedir`) and
# with Debian's pybind11-dev (2.10).
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_FOUND)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE CCPLAN_PIP_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _ccplan_pybind11_rc ERROR_QUIET)
  if(NOT _ccplan_pybind11_rc EQUAL 0)
    set(CCPLAN_PIP_PYBIND11_DIR "")
  endif()
  find_package(pybind11 2.10 CONFIG REQUIRED HINTS "${CCPLAN_PIP_PYBIND11_DIR}")
endif()

# One source per bound part of the library; ccplan_py.cpp holds the module definition.
file(GLOB CCPLAN_PY_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_py.cpp")
pybind11_add_module(_ccplan MODULE ${CCPLAN_PY_SOURCES})
target_link_libraries(_ccplan PRIVATE ccplan::ccplan ccplan_warnings)

# In the build tree, ccplan/ is a complete package next to the module, so
# `PYTHONPATH=<build>/python pytest tests/python` works without installing.
set(CCPLAN_PY_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/ccplan")
set_target_properties(_ccplan PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CCPLAN_PY_PACKAGE_DIR}")
file(GLOB CCPLAN_PY_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/python/ccplan/*")
add_custom_command(TARGET _ccplan POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CCPLAN_PY_FILES} "${CCPLAN_PY_PACKAGE_DIR}"
  COMMENT "Copying the ccplan Python package next to the module" VERBATIM)

# scikit-build-core installs into the wheel's platlib root: the module goes into the package
# directory (the .py/.pyi files come from wheel.packages). Elsewhere, a site-packages layout.
if(SKBUILD)
  install(TARGETS _ccplan LIBRARY DESTINATION ccplan COMPONENT python)
else()
  set(CCPLAN_PYTHON_INSTALL_DIR
      "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
      CACHE STRING "Where `cmake --install` puts the ccplan Python package")
  install(TARGETS _ccplan LIBRARY DESTINATION "${CCPLAN_PYTHON_INSTALL_DIR}/ccplan" COMPONENT python)
  install(FILES ${CCPLAN_PY_FILES} DESTINATION "${CCPLAN_PYTHON_INSTALL_DIR}/ccplan" COMPONENT python)
endif()
message(STATUS "ccplan Python module: pybind11 ${pybind11_VERSION}, Python ${Python_VERSION}")
