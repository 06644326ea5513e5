# The robot side of terrafis and the simulator it is tested in, as three libraries along the data
# flow image → features → fuzzy inputs → evaluator → decision:
#   core/        terrafis::terrain_core — images and their readers, the camera model and
#                calibration, pose/IMU/command types, atomic file writing (OpenCV, yaml-cpp
#                private; Eigen public);
#   perception/  terrafis::terrain — stereo terrain assessment, feature tracking, the motion
#                navigator, teach and replay and the Controller interface: what runs on a robot.
#                Depends on the core and terrafis::fis only (OpenCV, PCL, OpenSSL private);
#   sim/         terrafis::sim — the simulator (world, renderer, robot model, scenarios, the
#                closed-loop drive harness, labelled-set generation): depends on perception,
#                never the reverse (tests/terrain/CMakeLists.txt checks the headers).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d video features2d videoio)
# Tests and tools that check the simulator's images use OpenCV directly (e.g. stereo matching).
set_target_properties(${OpenCV_LIBS} PROPERTIES IMPORTED_GLOBAL TRUE)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_subdirectory(core)
add_subdirectory(perception)
add_subdirectory(sim)

terrafis_install_component(terrain TARGETS terrafis_terrain_core terrafis_terrain terrafis_sim
  DEPENDENCIES "Eigen3 NO_MODULE" "OpenCV COMPONENTS core imgproc imgcodecs calib3d video features2d videoio"
  "yaml-cpp" "nlohmann_json" "PCL COMPONENTS common filters sample_consensus segmentation"
  "OpenSSL COMPONENTS Crypto")
