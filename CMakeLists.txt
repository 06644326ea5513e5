# terrafis: design, tune and deploy fuzzy systems for outdoor robot terrain assessment and steering.
cmake_minimum_required(VERSION 3.25)
project(terrafis VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(TerrafisWarnings)
include(TerrafisInstall)  # terrafis_install_component() for optional components (tuner, …)
include(GNUInstallDirs)

option(TERRAFIS_BUILD_TESTS "Build the tests" ON)
option(TERRAFIS_BUILD_BENCHMARKS "Build the benchmarks" ON)
# Hardening builds (tools/run test, tools/fuzz.sh): every target under AddressSanitizer and
# UndefinedBehaviorSanitizer, and with TERRAFIS_FUZZ (clang only) the libFuzzer targets.
option(TERRAFIS_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
option(TERRAFIS_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies TERRAFIS_SANITIZE)" OFF)
if(TERRAFIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TERRAFIS_FUZZ needs clang (configure with CXX=clang++-14; see tools/fuzz.sh)")
  endif()
  set(TERRAFIS_SANITIZE ON)
endif()
# libFuzzer's coverage hooks, for the libraries the fuzz targets read with (fis, the tuner, the
# terrain core): the tests and the CLI built in the same tree do not need them.
function(terrafis_fuzz_coverage target)
  if(TERRAFIS_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
if(TERRAFIS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(TERRAFIS_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(fis)
add_subdirectory(tuner)
add_subdirectory(terrain)
add_subdirectory(tools)

if(TERRAFIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TERRAFIS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installation: headers, libraries and a terrafisConfig.cmake for find_package(terrafis). The core
# export set (terrafis::fis) is installed here; optional components install their own export files
# with terrafis_install_component() (tools/cmake/TerrafisInstall.cmake).
include(CMakePackageConfigHelpers)
install(EXPORT terrafisTargets NAMESPACE terrafis:: DESTINATION ${TERRAFIS_INSTALL_CMAKEDIR})
configure_package_config_file(tools/cmake/terrafisConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/terrafisConfig.cmake
  INSTALL_DESTINATION ${TERRAFIS_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/terrafisConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/terrafisConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/terrafisConfigVersion.cmake
  DESTINATION ${TERRAFIS_INSTALL_CMAKEDIR})
