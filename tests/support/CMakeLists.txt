# fedec::test_support: what every test, bench and experiment that starts daemons shares:
# child processes that die with their owner, /proc samples of a process, a daemon under a
# fake systemd, the live fedec-server of the reliability runner and of the fleet bench,
# and veth network namespaces. It is evaluation code: the product never links it
# (tests/deploy/check_layering.py). The top-level CMakeLists.txt adds this folder before
# tools/, whose benches and experiment use it, so it builds with or without the tests.
fedec_add_library(NAME fedec_test_support ALIAS fedec::test_support
  SOURCES child_process.cc daemon_args.cc daemon_process.cc live_server.cc logged_daemon.cc
          process_sample.cc server_process.cc veth_namespace.cc
  DEPS fedec::base fedec::net fedec::proto nlohmann_json::nlohmann_json)
# LiveServer starts the build tree's fedec-server.
target_compile_definitions(fedec_test_support PRIVATE FEDEC_BINARY_DIR="${PROJECT_BINARY_DIR}")

if(FEDEC_BUILD_TESTS)
  include(GoogleTest)
  fedec_add_test(NAME test_support_test
    SOURCES child_process_test.cc daemon_args_test.cc daemon_process_test.cc
            logged_daemon_test.cc process_sample_test.cc server_process_test.cc veth_namespace_test.cc
    DEPS fedec::test_support
    RESOURCE_LOCK netns)  # veth_namespace_test leaks a namespace on purpose.
  # daemon_args_test reads the daemons' --help.
  add_dependencies(test_support_test fedec-server fedec-robot)
endif()
