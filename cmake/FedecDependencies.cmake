# Every third-party package fedec uses, found once for the whole tree. All of them are
# Debian packages; deploy/bootstrap.sh installs them.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
# libcrypto for SHA-256 only (proto_bin/sha256.h): its code uses the CPU's SHA instructions.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(SQLite3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# SuiteSparse 5 (Debian 12) ships no CMake config: find CHOLMOD and UMFPACK by hand.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(fedec_suitesparse INTERFACE)
target_include_directories(fedec_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(fedec_suitesparse INTERFACE ${CHOLMOD_LIBRARY} ${UMFPACK_LIBRARY}
                                                  ${SUITESPARSECONFIG_LIBRARY})
add_library(SuiteSparse::fedec ALIAS fedec_suitesparse)

# OpenCV 4: only the four modules fedec uses, found by hand like SuiteSparse. Debian's
# OpenCVConfig.cmake comes with libopencv-dev, which depends on every OpenCV module (VTK,
# GDAL, Qt, ...: about 200 packages and 130 MB more to download, docs/build-and-ci.md);
# deploy/bootstrap.sh installs only libopencv-{core,imgproc,imgcodecs,dnn}-dev, which ship
# the headers and libraries but no CMake config. Works the same when libopencv-dev is there.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
file(STRINGS "${OPENCV_INCLUDE_DIR}/opencv2/core/version.hpp" _fedec_cv_major
     REGEX "^#define CV_VERSION_MAJOR +[0-9]+")
string(REGEX MATCH "[0-9]+$" _fedec_cv_major "${_fedec_cv_major}")
if(NOT _fedec_cv_major EQUAL 4)
  message(FATAL_ERROR "fedec needs OpenCV 4; ${OPENCV_INCLUDE_DIR}/opencv2/core/version.hpp "
                      "says major version '${_fedec_cv_major}'")
endif()
add_library(fedec_opencv INTERFACE)
target_include_directories(fedec_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
foreach(module core imgproc imgcodecs dnn)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  target_link_libraries(fedec_opencv INTERFACE ${OPENCV_${module}_LIBRARY})
endforeach()
add_library(OpenCV::fedec ALIAS fedec_opencv)

if(FEDEC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

# ROS 1 bags (common/recording): Debian's rosbag_storage with roscpp_serialization and the
# message packages (librosbag-storage-dev, libsensor-msgs-dev, libnav-msgs-dev,
# libgeometry-msgs-dev). Its pkg-config file names pluginlib, which ships none, so the
# headers and libraries are found by hand. The generated message headers use
# std::allocator<void>::rebind, gone in C++20: only fedec_ros1bag's adapter includes them
# and it is compiled as C++17 (common/recording/CMakeLists.txt).
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(ROS_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(ROS_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader
          REQUIRED)
find_path(ROS_RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils REQUIRED)
find_path(ROS_RCPPUTILS_INCLUDE_DIR rcpputils/filesystem_helper.hpp PATH_SUFFIXES rcpputils
          REQUIRED)
find_path(ROS_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp
          PATH_SUFFIXES ament_index_cpp REQUIRED)
find_path(ROS_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h REQUIRED)
find_path(ROS_NAV_MSGS_INCLUDE_DIR nav_msgs/Odometry.h REQUIRED)
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage REQUIRED)
find_library(ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization REQUIRED)
find_library(ROSTIME_LIBRARY rostime REQUIRED)
find_library(ROS_CPP_COMMON_LIBRARY cpp_common REQUIRED)
find_library(ROS_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
find_library(ROS_BOOST_FILESYSTEM_LIBRARY boost_filesystem REQUIRED)
add_library(fedec_ros1_libs INTERFACE)
target_include_directories(fedec_ros1_libs SYSTEM INTERFACE
    ${ROSBAG_INCLUDE_DIR} ${ROS_PLUGINLIB_INCLUDE_DIR} ${ROS_CLASS_LOADER_INCLUDE_DIR}
    ${ROS_RCUTILS_INCLUDE_DIR} ${ROS_RCPPUTILS_INCLUDE_DIR} ${ROS_AMENT_INDEX_INCLUDE_DIR}
    ${ROS_SENSOR_MSGS_INCLUDE_DIR} ${ROS_NAV_MSGS_INCLUDE_DIR})
target_link_libraries(fedec_ros1_libs INTERFACE
    ${ROSBAG_STORAGE_LIBRARY} ${ROSCPP_SERIALIZATION_LIBRARY} ${ROSTIME_LIBRARY}
    ${ROS_CPP_COMMON_LIBRARY} ${ROS_CONSOLE_BRIDGE_LIBRARY} ${ROS_BOOST_FILESYSTEM_LIBRARY})
add_library(ROS1::rosbag_storage ALIAS fedec_ros1_libs)
