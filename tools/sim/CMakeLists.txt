# The synthetic world: terrain, obstacles, lighting, camera, renderer, robot, labels,
# environments and the fleet generator behind `fedec synth`.
fedec_add_library(NAME fedec_sim ALIAS fedec::sim
  SOURCES camera.cc environment.cc episode.cc fleet.cc labels.cc noise.cc obstacle.cc
          preview.cc renderer.cc robot.cc robot_data.cc terrain.cc world.cc
  DEPS fedec::base fedec::data nlohmann_json::nlohmann_json OpenCV::fedec Threads::Threads)

# A synthetic robot's raw log as the ROS 1 bag a real robot records, with the truth.
fedec_add_library(NAME fedec_raw_log ALIAS fedec::raw_log
  SOURCES raw_log.cc
  DEPS fedec::sim fedec::recording fedec::data fmt::fmt)
