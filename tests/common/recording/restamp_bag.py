#!/usr/bin/python3
"""Rewrites a bag the way many robots record theirs, with ROS's own Python rosbag.

Usage: restamp_bag.py IN.bag OUT.bag

  /odom (nav_msgs/Odometry)       -> /pose (geometry_msgs/PoseStamped), same header;
                                     and /pose_cov (geometry_msgs/PoseWithCovarianceStamped)
  /cmd_vel (geometry_msgs/Twist)  -> /cmd_vel_stamped (geometry_msgs/TwistStamped),
                                     stamped with the message's bag time
  /camera/color/image_raw (rgb8)  -> /camera/color/image_raw/compressed
                                     (sensor_msgs/CompressedImage, "rgb8; png compressed
                                     bgr8" as image_transport's png mode writes it)
  /camera/depth/image_rect_raw (32FC1 metres)
                                  -> /camera/depth/image_rect_raw/compressedDepth
                                     ("16UC1; compressedDepth png": a 12-byte header, then
                                     a 16-bit PNG of millimetres, 0 for no return)

Other topics are copied. The PNGs are written here with zlib (no OpenCV in Python), so
the test needs only what deploy/bootstrap.sh installs (python3-rosbag and the message
packages).
"""

import math
import struct
import sys
import zlib

import rosbag
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TwistStamped
from sensor_msgs.msg import CompressedImage


def png(width, height, bit_depth, color_type, rows):
    """A PNG of `rows` (bytes per row, no filter byte yet)."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    header = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    raw = b"".join(b"\x00" + row for row in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def compressed_color(img):
    assert img.encoding == "rgb8", img.encoding
    rows = [bytes(img.data[r * img.step:r * img.step + 3 * img.width]) for r in range(img.height)]
    out = CompressedImage()
    out.header = img.header
    out.format = "rgb8; png compressed bgr8"
    out.data = png(img.width, img.height, 8, 2, rows)  # PNG colour type 2: RGB.
    return out


def compressed_depth(img):
    assert img.encoding == "32FC1" and not img.is_bigendian, img.encoding
    rows = []
    for r in range(img.height):
        metres = struct.unpack_from("<%df" % img.width, img.data, r * img.step)
        mm = [0 if not math.isfinite(m) or m <= 0 else min(65535, int(round(m * 1000)))
              for m in metres]
        rows.append(struct.pack(">%dH" % img.width, *mm))  # PNG samples are big-endian.
    out = CompressedImage()
    out.header = img.header
    out.format = "16UC1; compressedDepth png"
    # compressed_depth_image_transport's ConfigHeader: the format enum and two depth
    # quantisation parameters (unused for 16UC1).
    out.data = struct.pack("<iff", 0, 0.0, 0.0) + png(img.width, img.height, 16, 0, rows)
    return out


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with rosbag.Bag(src) as inp, rosbag.Bag(dst, "w") as out:
        for topic, msg, t in inp.read_messages():
            if topic == "/odom":
                pose = PoseStamped(header=msg.header, pose=msg.pose.pose)
                out.write("/pose", pose, t)
                cov = PoseWithCovarianceStamped(header=msg.header)
                cov.pose.pose = msg.pose.pose
                out.write("/pose_cov", cov, t)
            elif topic == "/cmd_vel":
                stamped = TwistStamped(twist=msg)
                stamped.header.stamp = t
                out.write("/cmd_vel_stamped", stamped, t)
            elif topic == "/camera/color/image_raw":
                out.write(topic + "/compressed", compressed_color(msg), t)
            elif topic == "/camera/depth/image_rect_raw":
                out.write(topic + "/compressedDepth", compressed_depth(msg), t)
            else:
                out.write(topic, msg, t)


if __name__ == "__main__":
    main()
