# terrafis::tuner — NLopt-based tuning of membership functions against labelled sets (issue 4):
# Howard et al. (2001)'s Design Optimization Procedure.
find_package(NLopt REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED)
# Eigen: the least-squares consequents of `terrafis learn --method subtractive` (private).
find_package(Eigen3 REQUIRED NO_MODULE)
file(GLOB TERRAFIS_TUNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(terrafis_tuner ${TERRAFIS_TUNER_SOURCES})
add_library(terrafis::tuner ALIAS terrafis_tuner)
set_target_properties(terrafis_tuner PROPERTIES EXPORT_NAME tuner OUTPUT_NAME terrafis_tuner
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(terrafis_tuner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(terrafis_tuner PUBLIC cxx_std_20)
target_link_libraries(terrafis_tuner PUBLIC terrafis::fis PRIVATE NLopt::nlopt
  nlohmann_json::nlohmann_json Eigen3::Eigen)
terrafis_warnings(terrafis_tuner)
terrafis_fuzz_coverage(terrafis_tuner)
terrafis_install_component(tuner TARGETS terrafis_tuner DEPENDENCIES "NLopt CONFIG" nlohmann_json
  "Eigen3 NO_MODULE")
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
