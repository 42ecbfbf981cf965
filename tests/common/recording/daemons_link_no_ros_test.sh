#!/usr/bin/env bash
# The daemons do not link the ROS 1 libraries: common/recording (Debian's rosbag_storage)
# is linked by `fedec import` only, not gathered into fedec::common (common/CMakeLists.txt),
# so fedec-robot and fedec-server start on a robot or server without ROS installed.
# The `fedec` command does link them, which shows the check reads the right thing.
#   daemons_link_no_ros_test.sh FEDEC FEDEC_ROBOT FEDEC_SERVER
set -euo pipefail
ros='lib(rosbag_storage|roscpp_serialization|rostime|roslz4|cpp_common|console_bridge)\.so'
needed() { readelf -d "$1" | awk '/\(NEEDED\)/ {print $NF}'; }
if ! needed "$1" | grep -qE "$ros"; then
  echo "FAIL: $1 needs no ROS library; the check cannot see them"; exit 1
fi
status=0
for daemon in "$2" "$3"; do
  if found="$(needed "$daemon" | grep -E "$ros")"; then
    echo "FAIL: $daemon links ROS libraries: $found"; status=1
  else
    echo "ok   $daemon: $(needed "$daemon" | wc -l) shared libraries, none of ROS"
  fi
done
exit $status
