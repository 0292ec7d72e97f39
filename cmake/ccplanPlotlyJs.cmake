# Where `ccplan plan --out` finds plotly.min.js for view.html: plotly.js is not part of ccplan,
# it comes from a package. CCPLAN_PLOTLY_JS (cache) is the file; by default the copy inside the
# plotly Python package of the first python3 on PATH (pip install plotly), else the npm package
# plotly.js-dist-min installed globally. Empty when neither is there: the CLI then says so when
# asked for a view. The environment variable CCPLAN_PLOTLY_JS overrides it at run time.
if(NOT CCPLAN_PLOTLY_JS)
  find_program(CCPLAN_PLOTLY_PYTHON NAMES python3 python)
  set(_ccplan_js "")
  if(CCPLAN_PLOTLY_PYTHON)
    execute_process(
      COMMAND "${CCPLAN_PLOTLY_PYTHON}" -c
              "import os, plotly; print(os.path.join(os.path.dirname(plotly.__file__), 'package_data', 'plotly.min.js'))"
      OUTPUT_VARIABLE _ccplan_js OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _ccplan_rc)
    if(NOT _ccplan_rc EQUAL 0 OR NOT EXISTS "${_ccplan_js}")
      set(_ccplan_js "")
    endif()
  endif()
  if(NOT _ccplan_js)
    find_file(_ccplan_npm_js plotly.min.js PATHS /usr/local/lib/node_modules /usr/lib/node_modules
              PATH_SUFFIXES plotly.js-dist-min NO_DEFAULT_PATH NO_CACHE)
    if(_ccplan_npm_js)
      set(_ccplan_js "${_ccplan_npm_js}")
    endif()
  endif()
  set(CCPLAN_PLOTLY_JS "${_ccplan_js}" CACHE FILEPATH "plotly.min.js for ccplan plan's view.html" FORCE)
endif()
if(CCPLAN_PLOTLY_JS)
  message(STATUS "ccplan view.html: plotly.js from ${CCPLAN_PLOTLY_JS}")
else()
  message(STATUS "ccplan view.html: plotly.min.js not found (pip install plotly, or -DCCPLAN_PLOTLY_JS=...)")
endif()
target_compile_definitions(ccplan_cli PRIVATE CCPLAN_PLOTLY_JS_DEFAULT="${CCPLAN_PLOTLY_JS}")
