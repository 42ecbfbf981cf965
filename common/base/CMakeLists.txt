fedec_add_library(NAME fedec_base ALIAS fedec::base
  SOURCES check.cc clock.cc config.cc cpu_check.cc cpu_features_built.cc
          allocator_policy.cc descriptors.cc files.cc log.cc net_address.cc
          service_notifier.cc shell_command.cc shutdown.cc stats.cc status.cc
  DEPS fmt::fmt spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11 Threads::Threads PkgConfig::SYSTEMD)
set_source_files_properties(cpu_features_built.cc PROPERTIES
    COMPILE_DEFINITIONS FEDEC_BUILT_FOR_ARCH="${FEDEC_ARCH}")

# The start-up CPU check (cpu_check.h), linked into each binary as an object so that its
# constructor is not dropped by the static-library linker.
add_library(fedec_cpu_check OBJECT cpu_check_main.cc)
target_include_directories(fedec_cpu_check PRIVATE ${PROJECT_SOURCE_DIR})
add_library(fedec::cpu_check ALIAS fedec_cpu_check)
# Whatever runs on a CPU that may lack the build's extensions is compiled for the x86-64
# baseline; -march given last wins.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set_source_files_properties(cpu_check.cc cpu_check_main.cc PROPERTIES
      COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()
