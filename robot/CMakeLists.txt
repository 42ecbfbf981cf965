# Policy of the robot: configuration, local training loop, uploader, model store.
fedec_add_library(NAME fedec_robot ALIAS fedec::robot
  SOURCES retry_policy.cc robot_config.cc robot_daemon.cc robot_daemon_loop.cc robot_state.cc
          update_encoder.cc
  DEPS fedec::common fedec::proto fedec::models fedec::data fedec::embed
       nlohmann_json::nlohmann_json)

add_executable(fedec-robot main.cc)
target_link_libraries(fedec-robot PRIVATE fedec::robot fedec::cpu_check)
install(TARGETS fedec-robot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_subdirectory(nav)
