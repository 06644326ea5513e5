# terrafis::fis — the rule language, compiler, evaluator, interop and runtime (standard library only).
file(GLOB TERRAFIS_FIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The exported evaluator core (src/export_core.tfx, a C99 template) as a string constant.
set(TERRAFIS_EXPORT_CORE_CPP ${CMAKE_CURRENT_BINARY_DIR}/export_core.cpp)
add_custom_command(OUTPUT ${TERRAFIS_EXPORT_CORE_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/src/export_core.tfx
    -DOUTPUT=${TERRAFIS_EXPORT_CORE_CPP} "-DNAME=fis/src/export_core.tfx"
    "-DNAMESPACE=terrafis::fis::detail" "-DHEADER=export_internal.h" "-DPREFIX=kExportCore"
    -P ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/export_core.tfx
    ${TERRAFIS_SOURCE_DIR}/tools/cmake/TerrafisEmbedText.cmake
  COMMENT "Embedding the exported evaluator core")
add_library(terrafis_fis ${TERRAFIS_FIS_SOURCES} ${TERRAFIS_EXPORT_CORE_CPP})
target_include_directories(terrafis_fis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
add_library(terrafis::fis ALIAS terrafis_fis)
set_target_properties(terrafis_fis PROPERTIES EXPORT_NAME fis OUTPUT_NAME terrafis_fis
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_fis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_fis PUBLIC cxx_std_20)
terrafis_warnings(terrafis_fis)
terrafis_fuzz_coverage(terrafis_fis)
# The evaluator's row loops select between values computed on both sides; without this flag the
# compiler may not compute a side that could raise a floating-point flag, and keeps the branches.
# It changes no result (unlike -ffast-math, NaN and infinities keep their meaning); nothing here
# reads the floating-point flags.
set_source_files_properties(src/eval.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
install(TARGETS terrafis_fis EXPORT terrafisTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The header-only runtime loader of exported program images (fis/runtime/FORMAT.md).
install(FILES runtime/terrafis_runtime.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terrafis/runtime)
