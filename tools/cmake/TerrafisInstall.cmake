# Installing terrafis libraries as components of the terrafis CMake package.
#
# terrafis::fis is the core: its export set `terrafisTargets` is always installed and always loaded
# by find_package(terrafis). Every other library (terrafis::tuner, …) is an optional component:
#
#   terrafis_install_component(tuner TARGETS terrafis_tuner DEPENDENCIES "NLopt CONFIG" nlohmann_json)
#
# installs the targets with their own export file terrafis-<component>-targets.cmake and a
# terrafis-<component>-dependencies.cmake that lists the packages the component's targets need.
# terrafisConfig.cmake loads every installed component (or just those named in COMPONENTS), so a
# tree installed without the tuner still works for users of terrafis::fis alone.
include_guard(GLOBAL)
include(GNUInstallDirs)

set(TERRAFIS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/terrafis)

function(terrafis_install_component component)
  cmake_parse_arguments(ARG "" "" "TARGETS;DEPENDENCIES" ${ARGN})
  if(NOT ARG_TARGETS)
    message(FATAL_ERROR "terrafis_install_component(${component}): no TARGETS")
  endif()
  install(TARGETS ${ARG_TARGETS} EXPORT terrafis-${component}-targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT terrafis-${component}-targets NAMESPACE terrafis::
    DESTINATION ${TERRAFIS_INSTALL_CMAKEDIR})
  # Each dependency is one find_package() argument list, e.g. "NLopt CONFIG" or
  # "OpenCV COMPONENTS core", or "pkg-config:PREFIX=module" for an IMPORTED_TARGET made by
  # pkg_check_modules(PREFIX IMPORTED_TARGET module) (PkgConfig::PREFIX, e.g. "pkg-config:OSMESA=osmesa").
  set(content "# Packages the terrafis ${component} component needs (written by TerrafisInstall.cmake).\n")
  string(APPEND content "set(_terrafis_component_dependencies)\n")
  foreach(dependency IN LISTS ARG_DEPENDENCIES)
    string(APPEND content "list(APPEND _terrafis_component_dependencies \"${dependency}\")\n")
  endforeach()
  set(file ${CMAKE_BINARY_DIR}/terrafis-${component}-dependencies.cmake)
  file(WRITE ${file} "${content}")
  install(FILES ${file} DESTINATION ${TERRAFIS_INSTALL_CMAKEDIR})
endfunction()
