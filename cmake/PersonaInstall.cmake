# `cmake --install`: libpersona.so with persona.h, its data (the reference head, the phone-to-units
# matrix, the face model) in <datadir>/persona, a CMake package (find_package(persona CONFIG) gives
# persona::persona) and a pkg-config file (persona.pc).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS persona_c EXPORT personaTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/runtime/include/persona/persona.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/persona)
install(FILES
  ${PROJECT_BINARY_DIR}/assets/reference_head.glb
  ${PROJECT_BINARY_DIR}/assets/face_model.bin
  ${PROJECT_SOURCE_DIR}/assets/phoneme_map/phone_to_units.json
  DESTINATION ${CMAKE_INSTALL_DATADIR}/persona)

set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/persona)
install(EXPORT personaTargets NAMESPACE persona:: DESTINATION ${_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/personaConfig.cmake.in
  ${PROJECT_BINARY_DIR}/personaConfig.cmake INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/personaConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/personaConfig.cmake ${PROJECT_BINARY_DIR}/personaConfigVersion.cmake
  DESTINATION ${_cmake_dir})

file(RELATIVE_PATH PERSONA_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/persona.pc.in ${PROJECT_BINARY_DIR}/persona.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/persona.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
