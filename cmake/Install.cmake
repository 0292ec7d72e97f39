include(CMakePackageConfigHelpers)
set(CCPLAN_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/ccplan")
install(TARGETS ccplan EXPORT ccplanTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ccplan DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET ccplan_cli)
  install(TARGETS ccplan_cli ccplan_emulator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT ccplanTargets NAMESPACE ccplan:: DESTINATION ${CCPLAN_CMAKE_DIR})
configure_package_config_file(cmake/ccplanConfig.cmake.in
  "${PROJECT_BINARY_DIR}/ccplanConfig.cmake" INSTALL_DESTINATION ${CCPLAN_CMAKE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/ccplanConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/ccplanConfig.cmake"
              "${PROJECT_BINARY_DIR}/ccplanConfigVersion.cmake"
              cmake/ccplanOmpl.cmake
        DESTINATION ${CCPLAN_CMAKE_DIR})
install(DIRECTORY scenes robots DESTINATION ${CMAKE_INSTALL_DATADIR}/ccplan)
