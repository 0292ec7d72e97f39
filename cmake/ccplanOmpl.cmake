# OMPL 1.5 (Debian 12) exports only variables; OMPL 1.7+ exports ompl::ompl. Give both the
# same target name. Installed with the package config, which includes it too.
if(NOT TARGET ompl::ompl)
  find_package(ompl REQUIRED)
  if(NOT TARGET ompl::ompl)
    add_library(ompl::ompl INTERFACE IMPORTED)
    set_target_properties(ompl::ompl PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
  endif()
endif()
