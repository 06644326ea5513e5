# A tiny project that uses an installed terrafis through find_package(terrafis), built by
# run_consumer_test.cmake against a temporary install prefix: proves the installed headers,
# library and terrafisConfig.cmake are enough on their own.
cmake_minimum_required(VERSION 3.25)
# C as well: the terrain component finds PCL, whose VTK config needs MPI_C (a C-language package).
project(terrafis_consumer LANGUAGES C CXX)

find_package(terrafis 0.1 REQUIRED COMPONENTS fis OPTIONAL_COMPONENTS tuner terrain)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE terrafis::fis)

# The tuner is an optional component: built against when the installed tree has it.
if(terrafis_tuner_FOUND)
  add_executable(consumer_tuner tuner_main.cpp)
  target_link_libraries(consumer_tuner PRIVATE terrafis::tuner)
endif()

# The terrain component: scenario lookup in the installed tree.
if(terrafis_terrain_FOUND)
  add_executable(consumer_terrain terrain_main.cpp)
  target_link_libraries(consumer_terrain PRIVATE terrafis::sim)
endif()
