# Policy of the robot: configuration, local training loop, uploader, model store.
fedec_add_library(NAME fedec_robot ALIAS fedec::robot
  SOURCES robot_config.cc
  DEPS fedec::common fedec::proto)

add_executable(fedec-robot main.cc)
target_link_libraries(fedec-robot PRIVATE fedec::robot)
install(TARGETS fedec-robot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_subdirectory(nav)
