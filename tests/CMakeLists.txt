# Unit tests mirror the source tree; integration tests start the real binaries.
include(GoogleTest)
fedec_add_subdirectories(common proto_bin server robot tools integration fuzz bench deploy reliability
                         cross_arch)

# `numerics_tests`: only what `ctest -L numerics` runs (deploy/numerics.sh builds it in each
# instruction-set build), with the binaries those tests start.
get_property(numerics_targets GLOBAL PROPERTY FEDEC_NUMERICS_TARGETS)
add_custom_target(numerics_tests)
add_dependencies(numerics_tests ${numerics_targets} fedec fedec-server fedec-robot)
