# cmake -P script behind the `consumer_find_package` test: installs the build tree into a temporary
# prefix, configures and builds tests/consumer against it with find_package(terrafis), runs the
# consumer and compares its output with hand-computed values.
# Arguments: BUILD_DIR (the terrafis build tree), SOURCE_DIR (tests/consumer), WORK_DIR (scratch),
# GENERATOR, CXX (the compiler the build tree uses).
foreach(argument BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR CXX)
  if(NOT DEFINED ${argument})
    message(FATAL_ERROR "run_consumer_test.cmake: -D${argument}=… is missing")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${result}): ${command}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

foreach(installed include/terrafis/fis/model.h include/terrafis/fis/rules.h
    include/terrafis/fis/program.h include/terrafis/fis/diagnostic.h)
  if(NOT EXISTS "${prefix}/${installed}")
    message(FATAL_ERROR "not installed: ${installed}")
  endif()
endforeach()

# Only the prefix is visible: no package registry, so the build tree cannot stand in for it.
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer")

# Hand computation: LOW(x) = 1 - x, HIGH(x) = x on [0, 1]; y = (LOW·0 + HIGH·10) / (LOW + HIGH),
# so y(0.25) = 2.5, y(0.5) = 5; at x = 1 only the HIGH rule fires (LOW = 0), y = 10.
set(expected "y(0.25) = 2.5\ny(0.5) = 5\ny(1) = 10\n")
if(NOT run_output STREQUAL expected)
  message(FATAL_ERROR "consumer printed:\n${run_output}\nexpected:\n${expected}")
endif()
# The tuner component, when installed as one (terrafis_install_component), must work too.
if(EXISTS "${prefix}/lib/cmake/terrafis/terrafis-tuner-targets.cmake")
  if(NOT EXISTS "${WORK_DIR}/build/consumer_tuner")
    message(FATAL_ERROR "the tuner component is installed but find_package did not provide it")
  endif()
  run("${WORK_DIR}/build/consumer_tuner")
  if(NOT run_output STREQUAL "default tuner options are valid\n")
    message(FATAL_ERROR "consumer_tuner printed:\n${run_output}")
  endif()
endif()
# The terrain component: a binary in <prefix>/bin finds the scenarios installed in
# <prefix>/share/terrafis/scenarios (not the source tree), and $TERRAFIS_SCENARIO_DIR overrides.
if(EXISTS "${prefix}/lib/cmake/terrafis/terrafis-terrain-targets.cmake")
  if(NOT EXISTS "${WORK_DIR}/build/consumer_terrain")
    message(FATAL_ERROR "the terrain component is installed but find_package did not provide it")
  endif()
  set(installed_dir "${prefix}/share/terrafis/scenarios")
  if(NOT EXISTS "${installed_dir}/mars_yard.yaml")
    message(FATAL_ERROR "not installed: ${installed_dir}/mars_yard.yaml")
  endif()
  file(COPY "${WORK_DIR}/build/consumer_terrain" DESTINATION "${prefix}/bin")
  run("${prefix}/bin/consumer_terrain")
  set(expected "scenario_dir=${installed_dir}\nmars_yard=${installed_dir}/mars_yard.yaml\nname=mars_yard\n")
  if(NOT run_output STREQUAL expected)
    message(FATAL_ERROR "consumer_terrain printed:\n${run_output}\nexpected:\n${expected}")
  endif()
  set(override "${WORK_DIR}/override")
  file(MAKE_DIRECTORY "${override}")
  file(WRITE "${override}/mars_yard.yaml" "name: overridden_yard\n")
  run(${CMAKE_COMMAND} -E env "TERRAFIS_SCENARIO_DIR=${override}" "${prefix}/bin/consumer_terrain")
  set(expected "scenario_dir=${override}\nmars_yard=${override}/mars_yard.yaml\nname=overridden_yard\n")
  if(NOT run_output STREQUAL expected)
    message(FATAL_ERROR "consumer_terrain with TERRAFIS_SCENARIO_DIR printed:\n${run_output}\nexpected:\n${expected}")
  endif()
endif()
# The installed CLI: `terrafis` runs the fis commands itself and hands the terrain commands over
# to terrafis-terrain, installed beside it (tools/terrafis/terrain_binary.h).
if(EXISTS "${prefix}/bin/terrafis")
  if(NOT EXISTS "${prefix}/bin/terrafis-terrain")
    message(FATAL_ERROR "terrafis is installed without terrafis-terrain beside it")
  endif()
  file(WRITE "${WORK_DIR}/tiny.rules"
    "system s {\n  input x [0, 1] { term LO triangle 0 0 1 }\n"
    "  output y [0, 1] { term Y triangle 0 0.5 1 }\n  rules { if x is LO then y is Y }\n}\n")
  run("${prefix}/bin/terrafis" eval "${WORK_DIR}/tiny.rules" --at x=0)
  if(NOT run_output STREQUAL "x,y\n0,0.5\n")
    message(FATAL_ERROR "installed `terrafis eval` printed:\n${run_output}")
  endif()
  run("${prefix}/bin/terrafis" terrain --help)
  if(NOT run_output MATCHES "Usage: terrafis terrain ")
    message(FATAL_ERROR "installed `terrafis terrain --help` printed:\n${run_output}")
  endif()
endif()
message(STATUS "consumer built against ${prefix} and printed the expected values")
