# terrafis::fis — the rule language, compiler, evaluator, interop and runtime (standard library only).
file(GLOB TERRAFIS_FIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terrafis_fis ${TERRAFIS_FIS_SOURCES})
add_library(terrafis::fis ALIAS terrafis_fis)
set_target_properties(terrafis_fis PROPERTIES EXPORT_NAME fis OUTPUT_NAME terrafis_fis
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_fis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_fis PUBLIC cxx_std_20)
terrafis_warnings(terrafis_fis)
install(TARGETS terrafis_fis EXPORT terrafisTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The header-only runtime loader of exported program images (fis/runtime/FORMAT.md).
install(FILES runtime/terrafis_runtime.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terrafis/runtime)
