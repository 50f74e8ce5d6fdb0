# Install rules and the CMake package (SHELLIK_INSTALL, ON when top level):
#   include/shellik/...                the public headers (+ the generated version.h)
#   lib/libshellik.{a,so.*}            shellik::runtime (pkg-config: shellik)
#   lib/libshellik_gpu.*, libshellik_baker.*   shellik::gpu, shellik::baker (when built)
#   bin/shellik-bake, bin/shellik-demo (when built)
#   lib/cmake/shellik/                 shellikConfig.cmake, shellikConfigVersion.cmake, shellikTargets.cmake,
#                                      ShellikBake.cmake (shellik_bake_asset)
#   lib/pkgconfig/shellik.pc
include(CMakePackageConfigHelpers)

set(SHELLIK_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/shellik" CACHE STRING
    "Where the CMake package files go, relative to the prefix")
mark_as_advanced(SHELLIK_INSTALL_CMAKEDIR)

set(shellik_installed_targets shellik_runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/runtime/include/shellik" "${PROJECT_BINARY_DIR}/include/shellik"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT shellik_development
        FILES_MATCHING PATTERN "*.h")
set(shellik_components runtime)
if(TARGET shellik_gpu)
  list(APPEND shellik_installed_targets shellik_gpu)
  list(APPEND shellik_components gpu)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/runtime/gpu/include/shellik" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
          COMPONENT shellik_development FILES_MATCHING PATTERN "*.h")
endif()
if(TARGET shellik_baker)
  list(APPEND shellik_installed_targets shellik_baker)
  list(APPEND shellik_components baker)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/baker/include/shellik" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
          COMPONENT shellik_development FILES_MATCHING PATTERN "*.h")
endif()

install(TARGETS ${shellik_installed_targets} EXPORT shellikTargets
  RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT shellik_runtime
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT shellik_runtime NAMELINK_COMPONENT shellik_development
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT shellik_development
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

# The baker is exported (shellik::shellik-bake, which shellik_bake_asset()
# runs); the demo is only installed.
if(TARGET shellik-bake)
  install(TARGETS shellik-bake EXPORT shellikTargets RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
          COMPONENT shellik_tools)
endif()
if(TARGET shellik-demo)
  install(TARGETS shellik-demo RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT shellik_tools)
endif()

install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" "${PROJECT_SOURCE_DIR}/THIRD_PARTY_LICENSES.md"
        DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/doc/shellik" COMPONENT shellik_runtime)

install(EXPORT shellikTargets NAMESPACE shellik:: DESTINATION "${SHELLIK_INSTALL_CMAKEDIR}"
        COMPONENT shellik_development)

# What the config must find again for the installed targets: a static
# library carries its private dependencies to the consumer's link.
get_target_property(shellik_runtime_type shellik_runtime TYPE)
set(SHELLIK_CONFIG_HAS_GPU OFF)
set(SHELLIK_CONFIG_HAS_BAKER OFF)
set(SHELLIK_CONFIG_BAKER_STATIC OFF)
if(TARGET shellik_gpu)
  set(SHELLIK_CONFIG_HAS_GPU ON)
endif()
if(TARGET shellik_baker)
  set(SHELLIK_CONFIG_HAS_BAKER ON)
  get_target_property(shellik_baker_type shellik_baker TYPE)
  if(shellik_baker_type STREQUAL "STATIC_LIBRARY")
    set(SHELLIK_CONFIG_BAKER_STATIC ON)
  endif()
endif()
# A static runtime built with CHOLMOD links it into the consumer.
set(SHELLIK_CONFIG_CHOLMOD OFF)
if(SHELLIK_HAVE_CHOLMOD AND shellik_runtime_type STREQUAL "STATIC_LIBRARY")
  set(SHELLIK_CONFIG_CHOLMOD ON)
endif()
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/shellikConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/shellikConfig.cmake" INSTALL_DESTINATION "${SHELLIK_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/shellikConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/shellikConfig.cmake" "${PROJECT_BINARY_DIR}/shellikConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/ShellikBake.cmake" "${PROJECT_SOURCE_DIR}/cmake/FindShellikCHOLMOD.cmake"
        DESTINATION "${SHELLIK_INSTALL_CMAKEDIR}" COMPONENT shellik_development)

# pkg-config, for the runtime only (the C API and the C++ API).
set(shellik_pc_cflags "")
set(shellik_pc_libs_private "")
if(shellik_runtime_type STREQUAL "STATIC_LIBRARY")
  set(shellik_pc_cflags " -DSHELLIK_STATIC")
  set(shellik_pc_libs_private "-lstdc++ -lm")
  if(SHELLIK_HAVE_CHOLMOD)
    string(APPEND shellik_pc_libs_private " -lcholmod")
  endif()
endif()
# Relocatable: the prefix is found from the .pc file's own place, so that
# `cmake --install --prefix P` gives a shellik.pc that points into P.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(shellik_pc_prefix "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH shellik_pc_up "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
  string(REGEX REPLACE "/$" "" shellik_pc_up "${shellik_pc_up}")
  set(shellik_pc_prefix "\${pcfiledir}/${shellik_pc_up}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(shellik_pc_includedir "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(shellik_pc_includedir "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(shellik_pc_libdir "${CMAKE_INSTALL_LIBDIR}")
else()
  set(shellik_pc_libdir "\${exec_prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
configure_file("${PROJECT_SOURCE_DIR}/cmake/shellik.pc.in" "${PROJECT_BINARY_DIR}/shellik.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/shellik.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig"
        COMPONENT shellik_development)
