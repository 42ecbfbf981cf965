fedec_add_library(NAME fedec_base ALIAS fedec::base
  SOURCES check.cc child_process.cc clock.cc config.cc descriptors.cc files.cc process_sample.cc log.cc net_address.cc service_notifier.cc
          shutdown.cc status.cc
  DEPS fmt::fmt spdlog::spdlog tomlplusplus::tomlplusplus CLI11::CLI11 Threads::Threads PkgConfig::SYSTEMD)
